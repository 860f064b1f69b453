/* tbn: normal maps from the shell, and a demo of the library. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <tbn.h>

#include "demo.h"
#include "png_io.h"
#if defined(TBN_TOOL_SPACE)
#include "cmd_space.h"
#endif

static const char usage_text[] =
    "usage: tbn normalmap HEIGHT.png OUT.png [--filter sobel|scharr|prewitt|central|forward|sobel5]\n"
    "                     [--strength S] [--wrap repeat|clamp|mirror] [--green up|down]\n"
    "                     [--format rgb8|rgba8|rg8|rg16|rgb16|rgba16] [--channel r|g|b|a]\n"
    "       tbn convert IN.png OUT.png [--flip-green] [--to rgb8|rgba8|rg8|rg16|rgb16|rgba16]\n"
    "       tbn space --mesh MESH --to tangent|object IN.png OUT.png\n"
    "                 [--pixel-frame mikk|orthonormal|vertex-bitangent] [--green up|down] [--padding N]\n"
    "       tbn demo [DIR]\n"
    "       tbn --version | --help\n";

/* Prints one line "tbn: ..." to stderr and gives the exit status 1. */
static int fail(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int fail(const char *fmt, ...)
{
    va_list args;
    fputs("tbn: ", stderr);
    va_start(args, fmt);
    vfprintf(stderr, fmt, args);
    va_end(args);
    fputc('\n', stderr);
    return 1;
}

/* Looks word up in names (NULL-terminated); returns its index or -1. */
static int lookup(const char *word, const char *const *names)
{
    int i;
    for (i = 0; names[i]; i++)
        if (strcmp(word, names[i]) == 0)
            return i;
    return -1;
}

static const char *const filter_names[] = { "central", "forward", "sobel", "scharr", "prewitt", "sobel5", NULL };
static const tbn_filter filter_values[] = { TBN_FILTER_CENTRAL, TBN_FILTER_FORWARD, TBN_FILTER_SOBEL,
                                            TBN_FILTER_SCHARR, TBN_FILTER_PREWITT, TBN_FILTER_SOBEL5 };
static const char *const wrap_names[] = { "clamp", "repeat", "mirror", NULL };
static const tbn_wrap wrap_values[] = { TBN_WRAP_CLAMP, TBN_WRAP_REPEAT, TBN_WRAP_MIRROR };
static const char *const green_names[] = { "up", "down", NULL };
static const tbn_green green_values[] = { TBN_GREEN_UP, TBN_GREEN_DOWN };
static const char *const channel_names[] = { "r", "g", "b", "a", NULL };

/* Output layouts: the library format, and how the PNG stores it. RG maps are
 * written as RGB with blue 0, since PNG has no two-channel colour type. */
typedef struct map_format {
    const char *name;
    tbn_format format;
    unsigned png_channels, bit_depth, stored_channels;
} map_format;

static const map_format map_formats[] = {
    { "rgb8", TBN_FORMAT_RGB8, 3, 8, 3 },     { "rgba8", TBN_FORMAT_RGBA8, 4, 8, 4 },
    { "rg8", TBN_FORMAT_RG8, 3, 8, 2 },       { "rg16", TBN_FORMAT_RG16, 3, 16, 2 },
    { "rgb16", TBN_FORMAT_RGB16, 3, 16, 3 },  { "rgba16", TBN_FORMAT_RGBA16, 4, 16, 4 },
};

static const map_format *find_map_format(const char *name)
{
    size_t i;
    for (i = 0; i < sizeof map_formats / sizeof map_formats[0]; i++)
        if (strcmp(map_formats[i].name, name) == 0)
            return &map_formats[i];
    return NULL;
}

/* Widens library pixels of stored_channels to the PNG's channels (blue 0). */
static int to_png_layout(const unsigned char *src, const map_format *f, uint32_t width, uint32_t height,
                         png_pixels *out)
{
    size_t bytes = f->bit_depth / 8, n = (size_t)width * height, i;
    unsigned c;
    out->width = width;
    out->height = height;
    out->channels = f->png_channels;
    out->bit_depth = f->bit_depth;
    out->data = (unsigned char *)calloc(n, f->png_channels * bytes);
    if (!out->data)
        return -1;
    for (i = 0; i < n; i++)
        for (c = 0; c < f->stored_channels; c++)
            memcpy(out->data + (i * f->png_channels + c) * bytes, src + (i * f->stored_channels + c) * bytes,
                   bytes);
    return 0;
}

static double sample_value(const png_pixels *p, size_t index)
{
    if (p->bit_depth == 16) {
        uint16_t v;
        memcpy(&v, p->data + 2 * index, 2);
        return v;
    }
    return p->data[index];
}

/* The height field of a PNG: a gray image or one named channel as it is
 * (R8 or R16), colour through its luminance (Rec. 709 weights on the stored
 * values, as R32F in [0, 1]). */
static int height_from_png(const png_pixels *p, int channel, tbn_image *height, char *error, size_t error_size)
{
    const size_t n = (size_t)p->width * p->height, bytes = p->bit_depth / 8;
    const double max = p->bit_depth == 16 ? 65535.0 : 255.0;
    size_t i;
    unsigned index = 0;
    int luminance = channel < 0 && p->channels >= 3;
    unsigned char *values;
    if (channel >= 0) {
        index = (unsigned)channel;
        if (p->channels <= 2) /* gray (+ alpha): r, g and b all name the gray */
            index = channel == 3 ? (p->channels == 2 ? 1u : 99u) : 0u;
        if (index >= p->channels) {
            snprintf(error, error_size, "the image has no %s channel", channel_names[channel]);
            return -1;
        }
    }
    values = (unsigned char *)malloc(n * (luminance ? sizeof(float) : bytes));
    if (!values) {
        snprintf(error, error_size, "out of memory");
        return -1;
    }
    for (i = 0; i < n; i++) {
        const size_t base = i * p->channels;
        if (luminance) {
            float v = (float)((0.2126 * sample_value(p, base) + 0.7152 * sample_value(p, base + 1) +
                               0.0722 * sample_value(p, base + 2)) / max);
            memcpy(values + i * sizeof(float), &v, sizeof v);
        } else {
            memcpy(values + i * bytes, p->data + (base + index) * bytes, bytes);
        }
    }
    height->pixels = values;
    height->width = p->width;
    height->height = p->height;
    height->row_stride = 0;
    height->format = luminance ? TBN_FORMAT_R32F : p->bit_depth == 16 ? TBN_FORMAT_R16 : TBN_FORMAT_R8;
    return 0;
}

static int parse_strength(const char *text, float *out)
{
    char *end;
    double v;
    errno = 0;
    v = strtod(text, &end);
    if (*text == '\0' || *end != '\0' || errno || !isfinite(v) || fabs(v) > 1e30)
        return -1;
    *out = (float)v;
    return 0;
}

static int cmd_normalmap(int argc, char **argv)
{
    tbn_height_options options;
    const map_format *format = find_map_format("rgb8");
    const char *in_path = NULL, *out_path = NULL;
    int channel = -1, a, k;
    char error[512];
    png_pixels in, out;
    tbn_image height, normal;
    tbn_status status;
    unsigned char *normal_pixels;
    size_t pixel_bytes;

    tbn_height_options_default(&options);
    for (a = 0; a < argc; a++) {
        const char *opt = argv[a], *val = a + 1 < argc ? argv[a + 1] : NULL;
        if (opt[0] != '-' || opt[1] != '-') {
            if (!in_path)
                in_path = opt;
            else if (!out_path)
                out_path = opt;
            else
                return fail("normalmap: unexpected argument '%s'", opt);
            continue;
        }
        if (!val)
            return fail("normalmap: %s needs a value", opt);
        a++;
        if (strcmp(opt, "--filter") == 0) {
            if ((k = lookup(val, filter_names)) < 0)
                return fail("normalmap: unknown filter '%s' (sobel, scharr, prewitt, central, forward, sobel5)",
                            val);
            options.filter = filter_values[k];
        } else if (strcmp(opt, "--strength") == 0) {
            if (parse_strength(val, &options.strength) != 0)
                return fail("normalmap: --strength takes a finite number, not '%s'", val);
        } else if (strcmp(opt, "--wrap") == 0) {
            if ((k = lookup(val, wrap_names)) < 0)
                return fail("normalmap: unknown wrap '%s' (repeat, clamp, mirror)", val);
            options.wrap_u = options.wrap_v = wrap_values[k];
        } else if (strcmp(opt, "--green") == 0) {
            if ((k = lookup(val, green_names)) < 0)
                return fail("normalmap: unknown green convention '%s' (up, down)", val);
            options.green = green_values[k];
        } else if (strcmp(opt, "--format") == 0) {
            if (!(format = find_map_format(val)))
                return fail("normalmap: unknown format '%s' (rgb8, rgba8, rg8, rg16, rgb16, rgba16)", val);
        } else if (strcmp(opt, "--channel") == 0) {
            if ((channel = lookup(val, channel_names)) < 0)
                return fail("normalmap: unknown channel '%s' (r, g, b, a)", val);
        } else {
            return fail("normalmap: unknown option '%s'", opt);
        }
    }
    if (!in_path || !out_path)
        return fail("normalmap: needs HEIGHT.png and OUT.png");
    if (png_read_file(in_path, &in, error, sizeof error) != 0)
        return fail("%s", error);
    if (height_from_png(&in, channel, &height, error, sizeof error) != 0) {
        png_pixels_free(&in);
        return fail("%s: %s", in_path, error);
    }
    png_pixels_free(&in);
    pixel_bytes = (size_t)format->stored_channels * (format->bit_depth / 8);
    normal_pixels = (unsigned char *)malloc((size_t)height.width * height.height * pixel_bytes);
    if (!normal_pixels) {
        free(height.pixels);
        return fail("out of memory");
    }
    normal.pixels = normal_pixels;
    normal.width = height.width;
    normal.height = height.height;
    normal.row_stride = 0;
    normal.format = format->format;
    status = tbn_height_to_normal(&height, &options, &normal);
    free(height.pixels);
    if (status != TBN_OK) {
        free(normal_pixels);
        return fail("normalmap: %s", tbn_status_string(status));
    }
    if (to_png_layout(normal_pixels, format, normal.width, normal.height, &out) != 0) {
        free(normal_pixels);
        return fail("out of memory");
    }
    free(normal_pixels);
    if (png_write_file(out_path, &out, error, sizeof error) != 0) {
        png_pixels_free(&out);
        return fail("%s", error);
    }
    png_pixels_free(&out);
    return 0;
}

/* A normal map's codes, one texel at a time: x, y, and z (z is only read
 * from three-channel maps). */
static unsigned read_code(const png_pixels *p, size_t texel, unsigned c)
{
    return (unsigned)sample_value(p, texel * p->channels + c);
}

static int cmd_convert(int argc, char **argv)
{
    const char *in_path = NULL, *out_path = NULL, *to = NULL;
    int flip = 0, a, two_channel;
    const map_format *format;
    char error[512];
    png_pixels in, out;
    size_t n, i, bytes;
    unsigned max;
    float *normals = NULL;

    for (a = 0; a < argc; a++) {
        const char *opt = argv[a];
        if (strcmp(opt, "--flip-green") == 0) {
            flip = 1;
        } else if (strcmp(opt, "--to") == 0) {
            if (a + 1 >= argc)
                return fail("convert: --to needs a value");
            to = argv[++a];
        } else if (opt[0] == '-' && opt[1] == '-') {
            return fail("convert: unknown option '%s'", opt);
        } else if (!in_path) {
            in_path = opt;
        } else if (!out_path) {
            out_path = opt;
        } else {
            return fail("convert: unexpected argument '%s'", opt);
        }
    }
    if (!in_path || !out_path)
        return fail("convert: needs IN.png and OUT.png");
    if (to && !find_map_format(to))
        return fail("convert: unknown format '%s' (rgb8, rgba8, rg8, rg16, rgb16, rgba16)", to);
    if (png_read_file(in_path, &in, error, sizeof error) != 0)
        return fail("%s", error);
    if (in.channels == 1) {
        png_pixels_free(&in);
        return fail("%s: a one-channel image is a height map, not a normal map (use tbn normalmap)", in_path);
    }
    n = (size_t)in.width * in.height;
    /* A two-channel map is gray+alpha, or RGB whose blue is zero everywhere:
     * no tangent-space normal points straight into the surface. */
    two_channel = in.channels == 2;
    if (in.channels >= 3) {
        two_channel = 1;
        for (i = 0; i < n && two_channel; i++)
            if (read_code(&in, i, 2) != 0)
                two_channel = 0;
    }
    if (!to)
        to = in.bit_depth == 16 ? (two_channel ? "rg16" : "rgb16") : (two_channel ? "rg8" : "rgb8");
    format = find_map_format(to);
    max = format->bit_depth == 16 ? 65535u : 255u;
    bytes = format->bit_depth / 8;

    /* Z is rebuilt by the library's decoder for two-channel input, or when the
     * bit depth changes; otherwise the stored codes pass through unchanged. */
    if (in.bit_depth != format->bit_depth || (two_channel && format->stored_channels >= 3)) {
        const size_t in_bytes = in.bit_depth / 8;
        unsigned char *codes = (unsigned char *)malloc(n * 3 * in_bytes);
        tbn_encoding dec = two_channel ? (in.bit_depth == 16 ? TBN_ENC_RG16 : TBN_ENC_RG8)
                                       : (in.bit_depth == 16 ? TBN_ENC_UNORM16 : TBN_ENC_UNORM8);
        unsigned comps = two_channel ? 2u : 3u, c;
        normals = (float *)malloc(n * 3 * sizeof(float));
        if (!codes || !normals) {
            free(codes);
            free(normals);
            png_pixels_free(&in);
            return fail("out of memory");
        }
        for (i = 0; i < n; i++)
            for (c = 0; c < comps; c++)
                memcpy(codes + (i * comps + c) * in_bytes, in.data + (i * in.channels + c) * in_bytes, in_bytes);
        if (tbn_decode_normals(dec, codes, n, normals, 0) != TBN_OK) {
            free(codes);
            free(normals);
            png_pixels_free(&in);
            return fail("convert: could not decode %s", in_path);
        }
        free(codes);
    }

    out.width = in.width;
    out.height = in.height;
    out.channels = format->png_channels;
    out.bit_depth = format->bit_depth;
    out.data = (unsigned char *)calloc(n, out.channels * bytes);
    if (!out.data) {
        free(normals);
        png_pixels_free(&in);
        return fail("out of memory");
    }
    {
        tbn_encoding enc = format->bit_depth == 16 ? TBN_ENC_UNORM16 : TBN_ENC_UNORM8;
        unsigned char *encoded = normals ? (unsigned char *)malloc(n * 3 * bytes) : NULL;
        if (normals && (!encoded || tbn_encode_normals(enc, normals, n, 0, encoded) != TBN_OK)) {
            free(encoded);
            free(normals);
            free(out.data);
            png_pixels_free(&in);
            return fail("convert: could not encode %s", out_path);
        }
        for (i = 0; i < n; i++) {
            unsigned c;
            for (c = 0; c < out.channels; c++) {
                unsigned value;
                if (c == 3)
                    value = max;
                else if (c == 2 && format->stored_channels == 2)
                    value = 0;
                else if (encoded) {
                    uint16_t v16;
                    if (bytes == 2) {
                        memcpy(&v16, encoded + (i * 3 + c) * 2, 2);
                        value = v16;
                    } else {
                        value = encoded[i * 3 + c];
                    }
                } else {
                    value = read_code(&in, i, c);
                }
                /* Negating the signed value 2c/max - 1 gives exactly max - c. */
                if (c == 1 && flip)
                    value = max - value;
                if (bytes == 2) {
                    uint16_t v16 = (uint16_t)value;
                    memcpy(out.data + (i * out.channels + c) * 2, &v16, 2);
                } else {
                    out.data[i * out.channels + c] = (unsigned char)value;
                }
            }
        }
        free(encoded);
    }
    free(normals);
    png_pixels_free(&in);
    if (png_write_file(out_path, &out, error, sizeof error) != 0) {
        png_pixels_free(&out);
        return fail("%s", error);
    }
    png_pixels_free(&out);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 2 || strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0) {
        fputs(usage_text, argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    if (strcmp(argv[1], "--version") == 0) {
        printf("tbn %s\n", tbn_version_string());
        return 0;
    }
    if (strcmp(argv[1], "normalmap") == 0)
        return cmd_normalmap(argc - 2, argv + 2);
    if (strcmp(argv[1], "convert") == 0)
        return cmd_convert(argc - 2, argv + 2);
    if (strcmp(argv[1], "space") == 0) {
#if defined(TBN_TOOL_SPACE)
        return cmd_space(argc - 2, argv + 2);
#else
        return fail("space: this tbn was built without Assimp, so it cannot read meshes");
#endif
    }
    if (strcmp(argv[1], "demo") == 0) {
        if (argc > 3)
            return fail("demo: takes at most one folder");
        return tbn_demo(argc == 3 ? argv[2] : ".");
    }
    fprintf(stderr, "tbn: unknown command '%s'\n%s", argv[1], usage_text);
    return 2;
}
