/* tbn normalmap: a height map PNG to a tangent-space normal map PNG through
 * tbn_height_to_normal_rows. The command holds the height field (read into
 * its library format row by row), the normal map, and one PNG row. */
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
    "usage: tbn normalmap [OPTIONS] HEIGHT.png OUT.png\n"
    "       tbn normalmap [OPTIONS] -o DIR HEIGHT.png...\n"
    "A tangent-space normal map from a height map (8- or 16-bit PNG; - is standard input or output).\n"
    "  --filter F       sobel, scharr, prewitt, central (default), forward, sobel5\n"
    "  --strength S     slope scale (default 1): normalize(-S dh/dx, -S dh/dy, 1), heights in [0, 1]\n"
    "  --wrap W         repeat (default), clamp, mirror: how the filter reads past the edges\n"
    "  --green G        up (default: OpenGL, Blender, glTF) or down (DirectX, Unreal)\n"
    "  --format FMT     " CLI_MAP_FORMAT_NAMES " (default rgb8)\n"
    "  --channel C      r, g, b, a: read heights from one channel (default: gray, or colour luminance)\n"
    "  -o, --output-dir DIR  write each input to DIR/NAME.png\n"
    "  -j, --jobs N     threads (default: the online cores)\n"
    "  --max-pixels N   refuse larger inputs (default 268435456)\n"
    "  -q, --quiet      no progress, only errors\n"
    "  -h, --help       this text\n";

enum { OPT_FILTER = 1, OPT_STRENGTH, OPT_WRAP, OPT_GREEN, OPT_FORMAT, OPT_CHANNEL };

static const cli_option options[] = {
    { "filter", 0, 1, OPT_FILTER }, { "strength", 0, 1, OPT_STRENGTH }, { "wrap", 0, 1, OPT_WRAP },
    { "green", 0, 1, OPT_GREEN },   { "format", 0, 1, OPT_FORMAT },     { "channel", 0, 1, OPT_CHANNEL },
    CLI_IMAGE_OPTIONS,              CLI_OPTIONS_END
};

static const char *const filter_names[] = { "central", "forward", "sobel", "scharr", "prewitt", "sobel5", NULL };
static const tbn_filter filter_values[] = { TBN_FILTER_CENTRAL, TBN_FILTER_FORWARD, TBN_FILTER_SOBEL,
                                            TBN_FILTER_SCHARR, TBN_FILTER_PREWITT, TBN_FILTER_SOBEL5 };
static const char *const wrap_names[] = { "clamp", "repeat", "mirror", NULL };
static const tbn_wrap wrap_values[] = { TBN_WRAP_CLAMP, TBN_WRAP_REPEAT, TBN_WRAP_MIRROR };
static const char *const green_names[] = { "up", "down", NULL };
static const tbn_green green_values[] = { TBN_GREEN_UP, TBN_GREEN_DOWN };
static const char *const channel_names[] = { "r", "g", "b", "a", NULL };

typedef struct normalmap_settings {
    tbn_height_options height_options;
    const cli_map_format *format;
    int channel; /* -1: gray, or the luminance of colour */
    cli_common common;
} normalmap_settings;

static int on_option(void *context, int id, const char *value)
{
    normalmap_settings *s = (normalmap_settings *)context;
    int k;
    switch (id) {
    case OPT_FILTER:
        if ((k = cli_lookup(value, filter_names)) < 0)
            return cli_usage_error("normalmap", "unknown filter '%s' (sobel, scharr, prewitt, central, forward, "
                                   "sobel5)", value);
        s->height_options.filter = filter_values[k];
        return 0;
    case OPT_STRENGTH:
        if (cli_parse_float(value, &s->height_options.strength) != 0)
            return cli_usage_error("normalmap", "--strength takes a finite number, not '%s'", value);
        return 0;
    case OPT_WRAP:
        if ((k = cli_lookup(value, wrap_names)) < 0)
            return cli_usage_error("normalmap", "unknown wrap '%s' (repeat, clamp, mirror)", value);
        s->height_options.wrap_u = s->height_options.wrap_v = wrap_values[k];
        return 0;
    case OPT_GREEN:
        if ((k = cli_lookup(value, green_names)) < 0)
            return cli_usage_error("normalmap", "unknown green convention '%s' (up, down)", value);
        s->height_options.green = green_values[k];
        return 0;
    case OPT_FORMAT:
        if (!(s->format = cli_map_format_find(value)))
            return cli_usage_error("normalmap", "unknown format '%s' (" CLI_MAP_FORMAT_NAMES ")", value);
        return 0;
    case OPT_CHANNEL:
        if ((s->channel = cli_lookup(value, channel_names)) < 0)
            return cli_usage_error("normalmap", "unknown channel '%s' (r, g, b, a)", value);
        return 0;
    default:
        return cli_usage_error("normalmap", "internal error: option %d", id);
    }
}

/* One input's work: the images, where the height field's values come from,
 * and the first failure of a band. */
typedef struct normalmap_job {
    const normalmap_settings *settings;
    tbn_image height, normal;
    int luminance;           /* colour in: R32F heights from Rec. 709 luminance */
    unsigned source_channel; /* otherwise: this channel as it is (R8 or R16) */
    cli_png_layout in_layout;
    cli_progress progress;
    tbn_status status;
} normalmap_job;

static int height_begin(void *context, const cli_png_layout *layout, char *error, size_t error_size)
{
    normalmap_job *job = (normalmap_job *)context;
    const int channel = job->settings->channel;
    const cli_map_format *format = job->settings->format;
    const size_t texels = (size_t)layout->width * layout->height;
    size_t height_bytes, normal_bytes = (size_t)format->stored_channels * (format->bit_depth / 8);
    job->in_layout = *layout;
    job->progress.total = 3 * (uint64_t)layout->height; /* read, compute, write */
    job->luminance = channel < 0 && layout->channels >= 3;
    job->source_channel = 0;
    if (channel >= 0) {
        job->source_channel = (unsigned)channel;
        if (layout->channels <= 2) /* gray (+ alpha): r, g and b all name the gray */
            job->source_channel = channel == 3 ? (layout->channels == 2 ? 1u : 99u) : 0u;
        if (job->source_channel >= layout->channels) {
            snprintf(error, error_size, "the image has no %s channel", channel_names[channel]);
            return -1;
        }
    }
    height_bytes = job->luminance ? sizeof(float) : layout->bit_depth / 8;
    job->height.width = job->normal.width = layout->width;
    job->height.height = job->normal.height = layout->height;
    job->height.row_stride = job->normal.row_stride = 0;
    job->height.format = job->luminance ? TBN_FORMAT_R32F : layout->bit_depth == 16 ? TBN_FORMAT_R16 : TBN_FORMAT_R8;
    job->normal.format = format->format;
    if (texels > SIZE_MAX / 16) {
        snprintf(error, error_size, "image too large");
        return -1;
    }
    job->height.pixels = malloc(texels * height_bytes);
    job->normal.pixels = malloc(texels * normal_bytes);
    if (!job->height.pixels || !job->normal.pixels) {
        snprintf(error, error_size, "out of memory");
        return -1;
    }
    return 0;
}

/* A PNG row into the height field: one channel as stored, or colour through
 * its luminance (Rec. 709 weights on the stored values, in [0, 1]). */
static void height_row(void *context, uint32_t y, const unsigned char *row)
{
    normalmap_job *job = (normalmap_job *)context;
    const cli_png_layout *in = &job->in_layout;
    const size_t width = in->width, bytes = in->bit_depth / 8;
    size_t x;
    if (job->luminance) {
        const double max = in->bit_depth == 16 ? 65535.0 : 255.0;
        float *out = (float *)job->height.pixels + width * y;
        for (x = 0; x < width; x++) {
            const size_t base = x * in->channels;
            out[x] = (float)((0.2126 * (double)cli_png_sample(row, base, in->bit_depth) +
                              0.7152 * (double)cli_png_sample(row, base + 1, in->bit_depth) +
                              0.0722 * (double)cli_png_sample(row, base + 2, in->bit_depth)) / max);
        }
    } else {
        unsigned char *out = (unsigned char *)job->height.pixels + width * bytes * y;
        if (in->channels == 1) {
            memcpy(out, row, width * bytes);
        } else {
            for (x = 0; x < width; x++)
                memcpy(out + x * bytes, row + (x * in->channels + job->source_channel) * bytes, bytes);
        }
    }
    cli_progress_add(&job->progress, 1);
}

static int normal_rows(void *context, uint32_t row_begin, uint32_t row_end)
{
    normalmap_job *job = (normalmap_job *)context;
    tbn_status s = tbn_height_to_normal_rows(&job->height, &job->settings->height_options, &job->normal, row_begin,
                                             row_end);
    if (s != TBN_OK) {
        job->status = s;
        return 1;
    }
    return 0;
}

/* A normal-map row in the PNG's layout: as computed, or RG widened to RGB
 * with blue 0. */
static const unsigned char *normal_source(void *context, uint32_t y, unsigned char *buffer)
{
    const normalmap_job *job = (const normalmap_job *)context;
    const cli_map_format *f = job->settings->format;
    const size_t bytes = f->bit_depth / 8, width = job->normal.width;
    const unsigned char *row = (const unsigned char *)job->normal.pixels + width * f->stored_channels * bytes * y;
    size_t x;
    if (f->stored_channels == f->png_channels)
        return row;
    memset(buffer, 0, width * f->png_channels * bytes);
    for (x = 0; x < width; x++)
        memcpy(buffer + x * f->png_channels * bytes, row + x * f->stored_channels * bytes,
               f->stored_channels * bytes);
    return buffer;
}

static void written_rows(void *context, uint32_t rows)
{
    (void)rows;
    cli_progress_add(&((normalmap_job *)context)->progress, 1);
}

static int normalmap_one(void *context, const char *in_path, const char *out_path)
{
    static const cli_png_sink sink = { height_begin, height_row };
    const normalmap_settings *settings = (const normalmap_settings *)context;
    normalmap_job job;
    cli_output out;
    cli_png_layout layout;
    char error[512];
    int r;

    memset(&job, 0, sizeof job);
    job.settings = settings;
    if ((r = cli_output_open(&out, out_path)) != 0)
        return r;
    cli_progress_begin(&job.progress, out_path, 0);
    if (cli_png_read(in_path, settings->common.max_pixels, &sink, &job, error, sizeof error) != 0) {
        r = cli_fail("%s", error);
        goto done;
    }
    job.status = TBN_OK;
    if (cli_run_rows(job.height.height, settings->common.jobs, normal_rows, &job, &job.progress) != 0) {
        r = cli_fail("normalmap: %s: %s", in_path, tbn_status_string(job.status));
        goto done;
    }
    free(job.height.pixels);
    job.height.pixels = NULL;
    layout.width = job.normal.width;
    layout.height = job.normal.height;
    layout.channels = settings->format->png_channels;
    layout.bit_depth = settings->format->bit_depth;
    if (cli_png_write(out.file, out_path, &layout, normal_source, &job, written_rows, error, sizeof error) != 0)
        r = cli_fail("%s", error);
done:
    r = cli_output_finish(&out, r, &job.progress);
    free(job.height.pixels);
    free(job.normal.pixels);
    return r;
}

int cli_cmd_normalmap(int argc, char **argv)
{
    normalmap_settings settings;
    int r, operands;
    tbn_height_options_default(&settings.height_options);
    settings.format = cli_map_format_find("rgb8");
    settings.channel = -1;
    r = cli_parse("normalmap", usage, options, argc, argv, on_option, &settings, &settings.common, &operands);
    if (r != 0)
        return r == CLI_PARSE_HELP ? CLI_EXIT_OK : r;
    return cli_run_inputs("normalmap", &settings.common, argv, operands, normalmap_one, &settings);
}
