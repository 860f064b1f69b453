/* tbn convert: a tangent-space normal map between layouts (three or two
 * channels, 8 or 16 bits) and green conventions, alpha kept. Codes pass
 * through unchanged unless Z must be rebuilt or the bit depth changes; then
 * they go through the library's decoder and encoder, a band of rows at a
 * time. */
#define _POSIX_C_SOURCE 200809L

#include <stdlib.h>
#include <string.h>

#include <tbn.h>

#include "cli.h"
#include "commands.h"
#include "map_format.h"
#include "png_io.h"
#include "threads.h"

static const char usage[] =
    "usage: tbn convert [OPTIONS] IN.png OUT.png\n"
    "       tbn convert [OPTIONS] -o DIR IN.png...\n"
    "A tangent-space normal map in another layout or green convention (- is standard input or output).\n"
    "  --flip-green     negate Y (OpenGL <-> DirectX): each green code c becomes max - c\n"
    "  --to FMT         " CLI_MAP_FORMAT_NAMES "\n"
    "                   (default: the input's own layout, alpha included)\n"
    "  -o, --output-dir DIR  write each input to DIR/NAME.png\n"
    "  -j, --jobs N     threads (default: the online cores)\n"
    "  --max-pixels N   refuse larger inputs (default 268435456)\n"
    "  -q, --quiet      no progress, only errors\n"
    "  -h, --help       this text\n";

enum { OPT_FLIP_GREEN = 1, OPT_TO };

static const cli_option options[] = {
    { "flip-green", 0, 0, OPT_FLIP_GREEN }, { "to", 0, 1, OPT_TO }, CLI_IMAGE_OPTIONS, CLI_OPTIONS_END
};

typedef struct convert_settings {
    int flip_green;
    const cli_map_format *to; /* NULL: the input's own layout */
    cli_common common;
} convert_settings;

static int on_option(void *context, int id, const char *value)
{
    convert_settings *s = (convert_settings *)context;
    if (id == OPT_FLIP_GREEN) {
        s->flip_green = 1;
        return 0;
    }
    if (!(s->to = cli_map_format_find(value)))
        return cli_usage_error("convert", "unknown format '%s' (" CLI_MAP_FORMAT_NAMES ")", value);
    return 0;
}

typedef struct convert_job {
    const convert_settings *settings;
    const cli_map_format *format;
    cli_pixels in, out;
    int two_channel; /* X and Y only: gray+alpha, or RGB(A) whose blue is zero everywhere */
    int recode;      /* through the decoder and encoder */
    int keep_alpha;  /* RGBA in and out */
    cli_progress progress;
} convert_job;

static void store_code(unsigned char *pixels, size_t index, unsigned bit_depth, unsigned value)
{
    if (bit_depth == 16) {
        uint16_t v = (uint16_t)value;
        memcpy(pixels + 2 * index, &v, 2);
    } else {
        pixels[index] = (unsigned char)value;
    }
}

/* An alpha code at another bit depth, rounded to nearest. */
static unsigned rescale_alpha(unsigned value, unsigned from_depth, unsigned to_depth)
{
    if (from_depth == to_depth)
        return value;
    return to_depth == 16 ? value * 257u : (value * 255u + 32767u) / 65535u;
}

static int convert_rows(void *context, uint32_t row_begin, uint32_t row_end)
{
    convert_job *job = (convert_job *)context;
    const cli_png_layout *in = &job->in.layout, *out = &job->out.layout;
    const size_t width = in->width, in_bytes = in->bit_depth / 8, out_bytes = out->bit_depth / 8;
    const unsigned max = out->bit_depth == 16 ? 65535u : 255u, comps = job->two_channel ? 2u : 3u;
    unsigned char *codes = NULL, *encoded = NULL;
    float *normals = NULL;
    uint32_t y;
    if (job->recode) {
        codes = (unsigned char *)malloc(width * 3 * in_bytes);
        normals = (float *)malloc(width * 3 * sizeof(float));
        encoded = (unsigned char *)malloc(width * 3 * out_bytes);
        if (!codes || !normals || !encoded) {
            free(codes);
            free(normals);
            free(encoded);
            return 1;
        }
    }
    for (y = row_begin; y < row_end; y++) {
        const unsigned char *src = job->in.data + width * in->channels * in_bytes * y;
        unsigned char *dst = job->out.data + width * out->channels * out_bytes * y;
        size_t x;
        if (job->recode) {
            tbn_encoding dec = job->two_channel ? (in->bit_depth == 16 ? TBN_ENC_RG16 : TBN_ENC_RG8)
                                                : (in->bit_depth == 16 ? TBN_ENC_UNORM16 : TBN_ENC_UNORM8);
            tbn_encoding enc = out->bit_depth == 16 ? TBN_ENC_UNORM16 : TBN_ENC_UNORM8;
            unsigned c;
            for (x = 0; x < width; x++)
                for (c = 0; c < comps; c++)
                    memcpy(codes + (x * comps + c) * in_bytes, src + (x * in->channels + c) * in_bytes, in_bytes);
            if (tbn_decode_normals(dec, codes, width, normals, 0) != TBN_OK ||
                tbn_encode_normals(enc, normals, width, 0, encoded) != TBN_OK)
                break;
        }
        for (x = 0; x < width; x++) {
            unsigned c;
            for (c = 0; c < out->channels; c++) {
                unsigned value;
                if (c == 3)
                    value = job->keep_alpha ? rescale_alpha(cli_png_sample(src, x * 4 + 3, in->bit_depth), in->bit_depth,
                                                            out->bit_depth)
                                            : max;
                else if (c == 2 && job->format->stored_channels == 2)
                    value = 0;
                else if (job->recode)
                    value = cli_png_sample(encoded, x * 3 + c, out->bit_depth);
                else
                    value = cli_png_sample(src, x * in->channels + c, in->bit_depth);
                /* Negating the signed value 2c/max - 1 gives exactly max - c. */
                if (c == 1 && job->settings->flip_green)
                    value = max - value;
                store_code(dst, x * out->channels + c, out->bit_depth, value);
            }
        }
    }
    free(codes);
    free(normals);
    free(encoded);
    return y == row_end ? 0 : 1;
}

static int convert_one(void *context, const char *in_path, const char *out_path)
{
    const convert_settings *settings = (const convert_settings *)context;
    convert_job job;
    cli_output out;
    char error[512];
    size_t n, i;
    int r;

    memset(&job, 0, sizeof job);
    job.settings = settings;
    if ((r = cli_output_open(&out, out_path)) != 0)
        return r;
    if (cli_png_read_pixels(in_path, settings->common.max_pixels, &job.in, error, sizeof error) != 0) {
        cli_output_abort(&out);
        return cli_fail("%s", error);
    }
    if (job.in.layout.channels == 1) {
        r = cli_fail("%s: a one-channel image is a height map, not a normal map (use tbn normalmap)", in_path);
        goto done;
    }
    n = (size_t)job.in.layout.width * job.in.layout.height;
    job.two_channel = job.in.layout.channels == 2;
    if (job.in.layout.channels >= 3) {
        /* No tangent-space normal points straight into the surface, so a
         * blue that is zero everywhere marks a two-channel map. */
        job.two_channel = 1;
        for (i = 0; i < n && job.two_channel; i++)
            if (cli_png_sample(job.in.data, i * job.in.layout.channels + 2, job.in.layout.bit_depth) != 0)
                job.two_channel = 0;
    }
    job.format = settings->to;
    if (!job.format) {
        const int sixteen = job.in.layout.bit_depth == 16;
        job.format = cli_map_format_find(job.in.layout.channels == 4 ? (sixteen ? "rgba16" : "rgba8")
                                         : job.two_channel          ? (sixteen ? "rg16" : "rg8")
                                                                    : (sixteen ? "rgb16" : "rgb8"));
    }
    job.recode = job.in.layout.bit_depth != job.format->bit_depth ||
                 (job.two_channel && job.format->stored_channels >= 3);
    job.keep_alpha = job.in.layout.channels == 4 && job.format->png_channels == 4;
    job.out.layout = job.in.layout;
    job.out.layout.channels = job.format->png_channels;
    job.out.layout.bit_depth = job.format->bit_depth;
    job.out.data = (unsigned char *)malloc(cli_png_row_bytes(&job.out.layout) * job.out.layout.height);
    if (!job.out.data) {
        r = cli_fail("out of memory");
        goto done;
    }
    cli_progress_begin(&job.progress, out_path, 2 * (uint64_t)job.in.layout.height);
    if (cli_run_rows(job.in.layout.height, settings->common.jobs, convert_rows, &job, &job.progress) != 0) {
        r = cli_fail("convert: %s: could not convert", in_path);
        goto done;
    }
    cli_pixels_free(&job.in);
    if (cli_png_write_pixels(out.file, out_path, &job.out, cli_progress_row, &job.progress, error, sizeof error) != 0)
        r = cli_fail("%s", error);
done:
    r = cli_output_finish(&out, r, &job.progress);
    cli_pixels_free(&job.in);
    cli_pixels_free(&job.out);
    return r;
}

int cli_cmd_convert(int argc, char **argv)
{
    convert_settings settings;
    int r, operands;
    memset(&settings, 0, sizeof settings);
    r = cli_parse("convert", usage, options, argc, argv, on_option, &settings, &settings.common, &operands);
    if (r != 0)
        return r == CLI_PARSE_HELP ? CLI_EXIT_OK : r;
    return cli_run_inputs("convert", &settings.common, argv, operands, convert_one, &settings);
}
