/* tbn space --mesh M --to tangent|object IN.png OUT.png: the option parsing
 * and the calls into the library (texel map, padding, MikkTSpace tangents,
 * the conversion). */
#define _POSIX_C_SOURCE 200809L

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <tbn.h>

#include "cli.h"
#include "commands.h"
#include "mesh_io.h"
#include "png_io.h"
#include "threads.h"

static const char usage[] =
    "usage: tbn space [OPTIONS] --mesh MESH --to tangent|object IN.png OUT.png\n"
    "       tbn space [OPTIONS] --mesh MESH --to tangent|object -o DIR IN.png...\n"
    "A normal map between object and tangent space through a mesh's MikkTSpace tangents\n"
    "(- is standard input or output).\n"
    "  --mesh MESH      the mesh, read with Assimp (OBJ, glTF, FBX, PLY, ...)\n"
    "  --to SPACE       tangent or object: the space of the output\n"
    "  --pixel-frame PF mikk (default), orthonormal, vertex-bitangent\n"
    "  --green G        the tangent-space map's green: up (default) or down\n"
    "  --padding N      texels of edge padding around the UV islands (default 4)\n"
    "  -o, --output-dir DIR  write each input to DIR/NAME.png\n"
    "  -j, --jobs N     threads (default: the online cores)\n"
    "  --max-pixels N   refuse larger inputs (default 268435456)\n"
    "  -q, --quiet      no progress, only errors\n"
    "  -h, --help       this text\n";

enum { OPT_MESH = 1, OPT_TO, OPT_PIXEL_FRAME, OPT_GREEN, OPT_PADDING };

static const cli_option options[] = {
    { "mesh", 0, 1, OPT_MESH }, { "to", 0, 1, OPT_TO }, { "pixel-frame", 0, 1, OPT_PIXEL_FRAME },
    { "green", 0, 1, OPT_GREEN }, { "padding", 0, 1, OPT_PADDING }, CLI_IMAGE_OPTIONS, CLI_OPTIONS_END
};

static const char *const frame_names[] = { "mikk", "orthonormal", "vertex-bitangent", NULL };
static const tbn_pixel_frame frame_values[] = { TBN_PIXEL_MIKK, TBN_PIXEL_ORTHONORMAL,
                                                TBN_PIXEL_VERTEX_BITANGENT };

/* The library format of a PNG's layout: RGB or RGBA, 8 or 16 bits. */
static int png_format(const cli_png_layout *p, tbn_format *format)
{
    if (p->channels == 3)
        *format = p->bit_depth == 16 ? TBN_FORMAT_RGB16 : TBN_FORMAT_RGB8;
    else if (p->channels == 4)
        *format = p->bit_depth == 16 ? TBN_FORMAT_RGBA16 : TBN_FORMAT_RGBA8;
    else
        return -1;
    return 0;
}

typedef struct space_settings {
    const char *mesh_path;
    int to_tangent; /* -1: not given */
    tbn_pixel_frame pixel_frame;
    tbn_green green;
    uint32_t padding;
    cli_common common;
    cli_mesh mesh;  /* read once for every input */
} space_settings;

static int on_option(void *context, int id, const char *value)
{
    space_settings *s = (space_settings *)context;
    uint64_t n;
    int k;
    switch (id) {
    case OPT_MESH:
        s->mesh_path = value;
        return 0;
    case OPT_TO:
        if (strcmp(value, "tangent") != 0 && strcmp(value, "object") != 0)
            return cli_usage_error("space", "--to takes tangent or object, not '%s'", value);
        s->to_tangent = strcmp(value, "tangent") == 0;
        return 0;
    case OPT_PIXEL_FRAME:
        if ((k = cli_lookup(value, frame_names)) < 0)
            return cli_usage_error("space", "unknown pixel frame '%s' (mikk, orthonormal, vertex-bitangent)",
                                   value);
        s->pixel_frame = frame_values[k];
        return 0;
    case OPT_GREEN:
        if (strcmp(value, "up") != 0 && strcmp(value, "down") != 0)
            return cli_usage_error("space", "--green takes up or down, not '%s'", value);
        s->green = strcmp(value, "up") == 0 ? TBN_GREEN_UP : TBN_GREEN_DOWN;
        return 0;
    case OPT_PADDING:
        if (cli_parse_u64(value, 0, 65536, &n) != 0)
            return cli_usage_error("space", "--padding takes a number of texels from 0 to 65536, not '%s'", value);
        s->padding = (uint32_t)n;
        return 0;
    default:
        return cli_usage_error("space", "internal error: option %d", id);
    }
}

/* One input's work. The output starts as a copy of the input, so that texels
 * no triangle reaches, even padded, keep the input's value. */
typedef struct space_job {
    const space_settings *settings;
    tbn_mesh mesh;
    tbn_surface surface;
    cli_pixels in, out;
    tbn_image in_image, out_image;
    tbn_texel *texels;
    float *tangents;
    void *scratch;
    cli_progress progress;
    tbn_status status;
} space_job;

static int texel_rows(void *context, uint32_t row_begin, uint32_t row_end)
{
    space_job *job = (space_job *)context;
    tbn_status s = tbn_texel_map(&job->mesh, job->in.layout.width, job->in.layout.height, row_begin, row_end,
                                 job->texels);
    if (s != TBN_OK) {
        job->status = s;
        return 1;
    }
    return 0;
}

static int convert_rows(void *context, uint32_t row_begin, uint32_t row_end)
{
    space_job *job = (space_job *)context;
    const space_settings *st = job->settings;
    tbn_status s = st->to_tangent ? tbn_object_to_tangent_map(&job->surface, job->texels, &job->in_image, st->green,
                                                               &job->out_image, row_begin, row_end)
                                  : tbn_tangent_to_object_map(&job->surface, job->texels, &job->in_image, st->green,
                                                              &job->out_image, row_begin, row_end);
    if (s != TBN_OK) {
        job->status = s;
        return 1;
    }
    return 0;
}

static int space_one(void *context, const char *in_path, const char *out_path)
{
    const space_settings *settings = (const space_settings *)context;
    space_job job;
    cli_output out;
    tbn_format format;
    char error[512];
    size_t count, bytes, mikk_size, dilate_size;
    uint32_t height;
    int r;

    memset(&job, 0, sizeof job);
    job.settings = settings;
    job.mesh = cli_mesh_view(&settings->mesh);
    if ((r = cli_output_open(&out, out_path)) != 0)
        return r;
    if (cli_png_read_pixels(in_path, settings->common.max_pixels, &job.in, error, sizeof error) != 0) {
        cli_output_abort(&out);
        return cli_fail("%s", error);
    }
    if (png_format(&job.in.layout, &format) != 0) {
        r = cli_fail("%s: a normal map must be RGB or RGBA", in_path);
        goto done;
    }
    height = job.in.layout.height;
    count = (size_t)job.in.layout.width * height;
    bytes = cli_png_row_bytes(&job.in.layout) * height;
    mikk_size = tbn_mikk_scratch_size(&job.mesh);
    dilate_size = tbn_texel_dilate_scratch_size(job.in.layout.width, height);
    job.texels = count <= SIZE_MAX / sizeof(tbn_texel) ? (tbn_texel *)malloc(count * sizeof(tbn_texel)) : NULL;
    job.tangents = (float *)malloc(job.mesh.index_count * 4 * sizeof(float));
    job.scratch = mikk_size && dilate_size ? malloc(mikk_size > dilate_size ? mikk_size : dilate_size) : NULL;
    job.out.layout = job.in.layout;
    job.out.data = (unsigned char *)malloc(bytes);
    if (!job.texels || !job.tangents || !job.scratch || !job.out.data) {
        r = cli_fail("out of memory");
        goto done;
    }
    memcpy(job.out.data, job.in.data, bytes);
    /* Progress: texel map, conversion and writing, a unit a row each. */
    cli_progress_begin(&job.progress, out_path, 3 * (uint64_t)height);
    job.status = tbn_mikk_tangents(&job.mesh, job.tangents, job.scratch, mikk_size);
    if (job.status == TBN_OK)
        cli_run_rows(height, settings->common.jobs, texel_rows, &job, &job.progress);
    if (job.status == TBN_OK)
        job.status = tbn_texel_dilate(&job.mesh, job.texels, job.in.layout.width, height, settings->padding,
                                      job.scratch, dilate_size);
    job.surface.mesh = job.mesh;
    job.surface.tangents = job.tangents;
    job.surface.tangents_per_corner = 1;
    job.surface.pixel_frame = settings->pixel_frame;
    job.in_image.pixels = job.in.data;
    job.in_image.width = job.in.layout.width;
    job.in_image.height = height;
    job.in_image.row_stride = 0;
    job.in_image.format = format;
    job.out_image = job.in_image;
    job.out_image.pixels = job.out.data;
    if (job.status == TBN_OK)
        cli_run_rows(height, settings->common.jobs, convert_rows, &job, &job.progress);
    if (job.status != TBN_OK) {
        r = cli_fail("space: %s: %s", in_path, tbn_status_string(job.status));
        goto done;
    }
    free(job.texels);
    job.texels = NULL;
    cli_pixels_free(&job.in);
    if (cli_png_write_pixels(out.file, out_path, &job.out, cli_progress_row, &job.progress, error, sizeof error) != 0)
        r = cli_fail("%s", error);
done:
    r = cli_output_finish(&out, r, &job.progress);
    cli_pixels_free(&job.in);
    cli_pixels_free(&job.out);
    free(job.texels);
    free(job.tangents);
    free(job.scratch);
    return r;
}

int cli_cmd_space(int argc, char **argv)
{
    space_settings settings;
    char error[512];
    int r, operands;
    memset(&settings, 0, sizeof settings);
    settings.to_tangent = -1;
    settings.pixel_frame = TBN_PIXEL_MIKK;
    settings.green = TBN_GREEN_UP;
    settings.padding = 4;
    r = cli_parse("space", usage, options, argc, argv, on_option, &settings, &settings.common, &operands);
    if (r != 0)
        return r == CLI_PARSE_HELP ? CLI_EXIT_OK : r;
    if (!settings.mesh_path || settings.to_tangent < 0)
        return cli_usage_error("space", "needs --mesh MESH and --to tangent|object");
    if (!settings.common.output_dir && operands != 2)
        return cli_usage_error("space", "needs IN.png and OUT.png, or inputs and -o DIR");
    if (cli_mesh_read(settings.mesh_path, &settings.mesh, error, sizeof error) != 0)
        return cli_fail("%s", error);
    r = cli_run_inputs("space", &settings.common, argv, operands, space_one, &settings);
    cli_mesh_free(&settings.mesh);
    return r;
}
