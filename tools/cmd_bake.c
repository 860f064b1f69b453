/* tbn bake --high HIGH --low LOW --size N -o NORMAL.png: the option parsing,
 * the calls into the library (tangents, texel map, padding, BVH, the bake
 * over threads) and the outputs: normal maps, the displacement as a 16-bit
 * PNG with its range or as an OpenEXR of floats, and a picture of the
 * misses. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <tbn.h>

#include "cli.h"
#include "commands.h"
#include "exr_io.h"
#include "map_format.h"
#include "mesh_io.h"
#include "png_io.h"
#include "threads.h"

static const char usage[] =
    "usage: tbn bake [OPTIONS] --high HIGH --low LOW --size N -o NORMAL.png\n"
    "Bakes a detailed mesh into the maps of a simple one: rays along the simple mesh's normals find\n"
    "the detailed surface, whose normal is stored in the simple mesh's MikkTSpace tangent space, over\n"
    "its first UV set (- as an output is standard output).\n"
    "  --high MESH      the detailed mesh, read with Assimp (OBJ, PLY, glTF, FBX, ...)\n"
    "  --low MESH       the simple mesh the maps belong to (needs texture coordinates)\n"
    "  --size N         the maps' width and height in texels\n"
    "  -o, --output FILE     the tangent-space normal map (.png)\n"
    "  --object-space FILE   the object-space normal map (.png)\n"
    "  --displacement FILE   the distance from LOW to HIGH: .png (16-bit gray, its range in the\n"
    "                   file's text and printed) or .exr (32-bit float, position units)\n"
    "  --misses FILE    where rays missed (.png): magenta over the islands (grey) and padding\n"
    "  --front D        search from D outside LOW (position units; default 1% of HIGH's diagonal)\n"
    "  --rear D         search to D inside LOW (default: the same)\n"
    "  --average-rays   rays along LOW's averaged normals, so hard edges and seams leave no gaps\n"
    "  --face-normals   store HIGH's face normals instead of its smooth vertex normals\n"
    "  --supersample N  N x N rays a texel, averaged (1 to 16, default 1)\n"
    "  --tangents-from-file  LOW's tangents from its file when it has them (default: MikkTSpace)\n"
    "  --pixel-frame PF mikk (default), orthonormal, vertex-bitangent\n"
    "  --green G        up (default: OpenGL, Blender, glTF) or down (DirectX, Unreal)\n"
    "  --format FMT     " CLI_MAP_FORMAT_NAMES " (default rgb8)\n"
    "  --padding N      texels of edge padding around the UV islands (default: N/256, at least 4)\n"
    "  -j, --jobs N     threads (default: the online cores)\n"
    "  --max-pixels N   refuse larger maps (default 268435456)\n"
    "  -q, --quiet      no progress and no report, only errors\n"
    "  -h, --help       this text\n";

enum {
    OPT_HIGH = 1, OPT_LOW, OPT_SIZE, OPT_OUTPUT, OPT_OBJECT, OPT_DISPLACEMENT, OPT_MISSES, OPT_FRONT, OPT_REAR,
    OPT_AVERAGE, OPT_FACE, OPT_SUPERSAMPLE, OPT_FILE_TANGENTS, OPT_PIXEL_FRAME, OPT_GREEN, OPT_FORMAT, OPT_PADDING
};

static const cli_option options[] = {
    { "high", 0, 1, OPT_HIGH },
    { "low", 0, 1, OPT_LOW },
    { "size", 0, 1, OPT_SIZE },
    { "output", 'o', 1, OPT_OUTPUT },
    { "object-space", 0, 1, OPT_OBJECT },
    { "displacement", 0, 1, OPT_DISPLACEMENT },
    { "misses", 0, 1, OPT_MISSES },
    { "front", 0, 1, OPT_FRONT },
    { "rear", 0, 1, OPT_REAR },
    { "average-rays", 0, 0, OPT_AVERAGE },
    { "face-normals", 0, 0, OPT_FACE },
    { "supersample", 0, 1, OPT_SUPERSAMPLE },
    { "tangents-from-file", 0, 0, OPT_FILE_TANGENTS },
    { "pixel-frame", 0, 1, OPT_PIXEL_FRAME },
    { "green", 0, 1, OPT_GREEN },
    { "format", 0, 1, OPT_FORMAT },
    { "padding", 0, 1, OPT_PADDING },
    CLI_OPTION_HELP,
    CLI_OPTION_QUIET,
    { "jobs", 'j', 1, CLI_OPT_JOBS },
    { "max-pixels", 0, 1, CLI_OPT_MAX_PIXELS },
    CLI_OPTIONS_END
};

static const char *const frame_names[] = { "mikk", "orthonormal", "vertex-bitangent", NULL };
static const tbn_pixel_frame frame_values[] = { TBN_PIXEL_MIKK, TBN_PIXEL_ORTHONORMAL,
                                                TBN_PIXEL_VERTEX_BITANGENT };
static const char *const green_names[] = { "up", "down", NULL };
static const tbn_green green_values[] = { TBN_GREEN_UP, TBN_GREEN_DOWN };

typedef struct bake_settings {
    const char *high_path, *low_path;
    const char *normal_path, *object_path, *displacement_path, *misses_path;
    uint32_t size;    /* 0: not given */
    int64_t padding;  /* -1: the default */
    tbn_bake_options bake;
    tbn_pixel_frame pixel_frame;
    const cli_map_format *format;
    int average_rays, tangents_from_file;
    cli_common common;
} bake_settings;

static int on_option(void *context, int id, const char *value)
{
    bake_settings *s = (bake_settings *)context;
    uint64_t n;
    float f;
    int k;
    switch (id) {
    case OPT_HIGH: s->high_path = value; return 0;
    case OPT_LOW: s->low_path = value; return 0;
    case OPT_OUTPUT: s->normal_path = value; return 0;
    case OPT_OBJECT: s->object_path = value; return 0;
    case OPT_DISPLACEMENT: s->displacement_path = value; return 0;
    case OPT_MISSES: s->misses_path = value; return 0;
    case OPT_SIZE:
        if (cli_parse_u64(value, 1, TBN_TEXEL_MAP_MAX_SIZE, &n) != 0)
            return cli_usage_error("bake", "--size takes a number of texels from 1 to %u, not '%s'",
                                   (unsigned)TBN_TEXEL_MAP_MAX_SIZE, value);
        s->size = (uint32_t)n;
        return 0;
    case OPT_FRONT:
    case OPT_REAR:
        if (cli_parse_float(value, &f) != 0 || !(f >= 0))
            return cli_usage_error("bake", "%s takes a distance of 0 or more (0: the default), not '%s'",
                                   id == OPT_FRONT ? "--front" : "--rear", value);
        if (id == OPT_FRONT)
            s->bake.max_front = f;
        else
            s->bake.max_rear = f;
        return 0;
    case OPT_AVERAGE: s->average_rays = 1; return 0;
    case OPT_FACE: s->bake.smooth = 0; return 0;
    case OPT_FILE_TANGENTS: s->tangents_from_file = 1; return 0;
    case OPT_SUPERSAMPLE:
        if (cli_parse_u64(value, 1, TBN_BAKE_MAX_SUPERSAMPLE, &n) != 0)
            return cli_usage_error("bake", "--supersample takes a number from 1 to %u, not '%s'",
                                   (unsigned)TBN_BAKE_MAX_SUPERSAMPLE, value);
        s->bake.supersample = (uint32_t)n;
        return 0;
    case OPT_PIXEL_FRAME:
        if ((k = cli_lookup(value, frame_names)) < 0)
            return cli_usage_error("bake", "unknown pixel frame '%s' (mikk, orthonormal, vertex-bitangent)", value);
        s->pixel_frame = frame_values[k];
        return 0;
    case OPT_GREEN:
        if ((k = cli_lookup(value, green_names)) < 0)
            return cli_usage_error("bake", "--green takes up or down, not '%s'", value);
        s->bake.green = green_values[k];
        return 0;
    case OPT_FORMAT:
        if (!(s->format = cli_map_format_find(value)))
            return cli_usage_error("bake", "unknown format '%s' (" CLI_MAP_FORMAT_NAMES ")", value);
        return 0;
    case OPT_PADDING:
        if (cli_parse_u64(value, 0, 65536, &n) != 0)
            return cli_usage_error("bake", "--padding takes a number of texels from 0 to 65536, not '%s'", value);
        s->padding = (int64_t)n;
        return 0;
    default:
        return cli_usage_error("bake", "internal error: option %d", id);
    }
}

/* Everything the bands share. The images not asked for have NULL pixels. */
typedef struct bake_job {
    const bake_settings *settings;
    tbn_mesh low, high;
    tbn_surface surface;
    tbn_texel *texels;
    void *bvh;
    tbn_bake_options options;
    tbn_image tangent, object, displacement, misses;
    pthread_mutex_t lock;
    size_t missed;
    tbn_status status;
    cli_progress progress;
} bake_job;

/* Progress units: a texel-map row is one, a baked row BAKE_WEIGHT (the
 * rays are most of the time), a written row one per output. */
#define BAKE_WEIGHT 16u

static void job_fail(bake_job *job, tbn_status s)
{
    pthread_mutex_lock(&job->lock);
    if (job->status == TBN_OK)
        job->status = s;
    pthread_mutex_unlock(&job->lock);
}

static int texel_rows(void *context, uint32_t row_begin, uint32_t row_end)
{
    bake_job *job = (bake_job *)context;
    tbn_status s = tbn_texel_map(&job->low, job->settings->size, job->settings->size, row_begin, row_end,
                                 job->texels);
    if (s != TBN_OK) {
        job_fail(job, s);
        return 1;
    }
    cli_progress_add(&job->progress, row_end - row_begin);
    return 0;
}

static tbn_image *given(tbn_image *image)
{
    return image->pixels ? image : NULL;
}

static int bake_rows(void *context, uint32_t row_begin, uint32_t row_end)
{
    bake_job *job = (bake_job *)context;
    size_t missed = 0;
    tbn_status s = tbn_bake_rows_with_misses(&job->surface, job->texels, &job->high, job->bvh, &job->options,
                                             given(&job->tangent), given(&job->object), given(&job->displacement),
                                             given(&job->misses), row_begin, row_end, &missed);
    if (s != TBN_OK) {
        job_fail(job, s);
        return 1;
    }
    pthread_mutex_lock(&job->lock);
    job->missed += missed;
    pthread_mutex_unlock(&job->lock);
    cli_progress_add(&job->progress, (uint64_t)BAKE_WEIGHT * (row_end - row_begin));
    return 0;
}

/* ---- Outputs ---- */

/* An image of format, every texel the codes of vector (x, y, z) (-1 to 1,
 * or 0 for a channel blank) and alpha 0: what texels that no triangle
 * reaches keep. */
static int image_alloc(tbn_image *image, uint32_t size, tbn_format format, const double fill[3])
{
    unsigned channels = (unsigned)(format == TBN_FORMAT_RG8 || format == TBN_FORMAT_RG16 ? 2
                                   : format == TBN_FORMAT_RGBA8 || format == TBN_FORMAT_RGBA16 ? 4
                                   : format == TBN_FORMAT_R32F || format == TBN_FORMAT_R8 ? 1 : 3);
    int wide = format == TBN_FORMAT_RG16 || format == TBN_FORMAT_RGB16 || format == TBN_FORMAT_RGBA16;
    size_t component = format == TBN_FORMAT_R32F || format == TBN_FORMAT_RGB32F ? 4 : wide ? 2 : 1;
    size_t bytes = channels * component, n = (size_t)size * size, i;
    unsigned char texel[16];
    unsigned c;
    memset(image, 0, sizeof *image);
    if (n > SIZE_MAX / bytes)
        return -1;
    image->pixels = malloc(n * bytes);
    if (!image->pixels)
        return -1;
    image->width = image->height = size;
    image->format = format;
    if (format == TBN_FORMAT_R32F || format == TBN_FORMAT_R8) {
        memset(image->pixels, 0, n * bytes);
        return 0;
    }
    for (c = 0; c < channels; c++) {
        double max = wide ? 65535.0 : 255.0;
        unsigned code = c == 3 ? 0u : (unsigned)floor((0.5 * fill[c] + 0.5) * max + 0.5);
        if (wide) {
            uint16_t v = (uint16_t)code;
            memcpy(texel + 2 * c, &v, 2);
        } else {
            texel[c] = (unsigned char)code;
        }
    }
    for (i = 0; i < n; i++)
        memcpy((unsigned char *)image->pixels + i * bytes, texel, bytes);
    return 0;
}

/* A normal map's rows as PNG rows: two-channel maps get a blue of 0. */
typedef struct map_rows {
    bake_job *job; /* first, as in every rows context: written_row reads it */
    const tbn_image *image;
    unsigned stored, png, sample_bytes;
} map_rows;

static const unsigned char *map_source(void *context, uint32_t y, unsigned char *buffer)
{
    const map_rows *m = (const map_rows *)context;
    const unsigned char *row = (const unsigned char *)m->image->pixels +
                               (size_t)y * m->image->width * m->stored * m->sample_bytes;
    uint32_t x;
    if (m->stored == m->png)
        return row;
    for (x = 0; x < m->image->width; x++) {
        memcpy(buffer + (size_t)x * m->png * m->sample_bytes, row + (size_t)x * m->stored * m->sample_bytes,
               m->stored * m->sample_bytes);
        memset(buffer + ((size_t)x * m->png + m->stored) * m->sample_bytes, 0,
               (m->png - m->stored) * m->sample_bytes);
    }
    return buffer;
}

/* The progress of any output's rows: every rows context starts with its
 * job. */
static void written_row(void *context, uint32_t rows)
{
    (void)rows;
    cli_progress_add(&(*(bake_job **)context)->progress, 1);
}

/* Opens path, writes it through write, commits it: one output pending at a
 * time, so that a signal removes the one being written. */
typedef int (*output_writer)(void *context, FILE *file, const char *path, char *error, size_t error_size);

static int write_output(const char *path, unsigned formats, output_writer write, void *context)
{
    cli_output out;
    char error[512];
    int r;
    if ((r = cli_output_open_as(&out, path, formats)) != 0)
        return r;
    if (write(context, out.file, path, error, sizeof error) != 0) {
        cli_output_abort(&out);
        return cli_fail("%s", error);
    }
    return cli_output_commit(&out);
}

static int write_map(void *context, FILE *file, const char *path, char *error, size_t error_size)
{
    map_rows *m = (map_rows *)context;
    cli_png_layout layout;
    layout.width = m->image->width;
    layout.height = m->image->height;
    layout.channels = m->png;
    layout.bit_depth = 8 * m->sample_bytes;
    return cli_png_write(file, path, &layout, map_source, m, written_row, error, error_size);
}

/* The displacement as 16-bit codes over [lo, hi] of the covered texels. */
typedef struct displacement_rows {
    bake_job *job;
    double lo, hi;
} displacement_rows;

static const unsigned char *displacement_source(void *context, uint32_t y, unsigned char *buffer)
{
    const displacement_rows *d = (const displacement_rows *)context;
    const float *row = (const float *)d->job->displacement.pixels + (size_t)y * d->job->displacement.width;
    double scale = d->hi > d->lo ? 65535.0 / (d->hi - d->lo) : 0.0;
    uint32_t x;
    for (x = 0; x < d->job->displacement.width; x++) {
        double code = floor(((double)row[x] - d->lo) * scale + 0.5);
        uint16_t v = (uint16_t)(code < 0 ? 0 : code > 65535 ? 65535 : code);
        memcpy(buffer + 2 * x, &v, 2);
    }
    return buffer;
}

static int write_displacement(void *context, FILE *file, const char *path, char *error, size_t error_size)
{
    displacement_rows *d = (displacement_rows *)context;
    const tbn_image *image = &d->job->displacement;
    char range[96], comment[160];
    cli_png_text texts[2];
    cli_png_layout layout;
    if (cli_output_format(path) == CLI_FILE_EXR) {
        int r = cli_exr_write_gray(file, path, (const float *)image->pixels, image->width, image->height, error,
                                   error_size);
        cli_progress_add(&d->job->progress, image->height);
        return r;
    }
    snprintf(range, sizeof range, "%.9g %.9g", d->lo, d->hi);
    snprintf(comment, sizeof comment,
             "displacement = %.9g + %.9g * value / 65535 in position units, outward from the low mesh", d->lo,
             d->hi - d->lo);
    texts[0].keyword = "displacement-range";
    texts[0].text = range;
    texts[1].keyword = "Comment";
    texts[1].text = comment;
    layout.width = image->width;
    layout.height = image->height;
    layout.channels = 1;
    layout.bit_depth = 16;
    return cli_png_write_text(file, path, &layout, texts, 2, displacement_source, d, written_row, error,
                              error_size);
}

/* Where rays missed, from the miss fractions and the coverage before
 * padding: black where no triangle reaches, dark grey padding, grey
 * islands, and magenta (strongest where every ray missed) over both. */
typedef struct misses_rows {
    bake_job *job;
    const unsigned char *island;
} misses_rows;

static const unsigned char *misses_source(void *context, uint32_t y, unsigned char *buffer)
{
    const misses_rows *m = (const misses_rows *)context;
    const tbn_image *map = &m->job->misses;
    size_t base = (size_t)y * map->width;
    uint32_t x;
    for (x = 0; x < map->width; x++) {
        const tbn_texel *t = &m->job->texels[base + x];
        unsigned fraction = ((const unsigned char *)map->pixels)[base + x];
        unsigned grey = t->triangle == TBN_NO_TRIANGLE ? 0u : m->island[base + x] ? 128u : 60u;
        unsigned char *px = buffer + 3 * (size_t)x;
        if (t->triangle != TBN_NO_TRIANGLE && fraction > 0) {
            /* Half magenta for a single missed ray of many, full when all missed. */
            double a = 0.5 + 0.5 * fraction / 255.0;
            px[0] = (unsigned char)(grey + (255 - grey) * a + 0.5);
            px[1] = (unsigned char)(grey * (1 - a) + 0.5);
            px[2] = px[0];
        } else {
            px[0] = px[1] = px[2] = (unsigned char)grey;
        }
    }
    return buffer;
}

static int write_misses(void *context, FILE *file, const char *path, char *error, size_t error_size)
{
    misses_rows *m = (misses_rows *)context;
    cli_png_layout layout;
    layout.width = m->job->misses.width;
    layout.height = m->job->misses.height;
    layout.channels = 3;
    layout.bit_depth = 8;
    return cli_png_write(file, path, &layout, misses_source, m, written_row, error, error_size);
}

/* ---- The command ---- */

static FILE *report_stream(const bake_settings *s)
{
    const char *outs[4] = { s->normal_path, s->object_path, s->displacement_path, s->misses_path };
    int i;
    for (i = 0; i < 4; i++)
        if (outs[i] && cli_is_stdio(outs[i]))
            return stderr; /* standard output carries the PNG */
    return stdout;
}

/* The object-space layout that goes with the tangent map's: RGB or RGBA at
 * its depth (object-space vectors need all three channels). */
static tbn_format object_format(const cli_map_format *f)
{
    if (f->bit_depth == 16)
        return f->png_channels == 4 ? TBN_FORMAT_RGBA16 : TBN_FORMAT_RGB16;
    return f->png_channels == 4 ? TBN_FORMAT_RGBA8 : TBN_FORMAT_RGB8;
}

static int bake_run(const bake_settings *st)
{
    static const double flat[3] = { 0, 0, 1 }, zero[3] = { 0, 0, 0 };
    const uint32_t size = st->size;
    const size_t texel_count = (size_t)size * size;
    FILE *report = report_stream(st);
    cli_mesh high, low;
    bake_job job;
    char error[512];
    float *tangents = NULL, *ray_normals = NULL;
    unsigned char *island = NULL;
    void *scratch = NULL;
    size_t scratch_size = 0, bvh_size, covered = 0, i;
    uint32_t padding = st->padding >= 0 ? (uint32_t)st->padding : size / 256 > 4 ? size / 256 : 4;
    unsigned what = CLI_MESH_TEXCOORDS | (st->tangents_from_file ? CLI_MESH_TANGENTS : 0u);
    int r = CLI_EXIT_FAILURE, lock_made = 0;

    memset(&job, 0, sizeof job);
    memset(&high, 0, sizeof high);
    memset(&low, 0, sizeof low);
    job.settings = st;
    if (cli_mesh_read_with(st->low_path, what, &low, error, sizeof error) != 0)
        return cli_fail("%s", error);
    if (cli_mesh_read_with(st->high_path, 0, &high, error, sizeof error) != 0) {
        cli_mesh_free(&low);
        return cli_fail("%s", error);
    }
    if (pthread_mutex_init(&job.lock, NULL) != 0)
        goto out_of_memory;
    lock_made = 1;
    job.low = cli_mesh_view(&low);
    job.high = cli_mesh_view(&high);
    job.options = st->bake;

    job.texels = texel_count <= SIZE_MAX / sizeof(tbn_texel) ? (tbn_texel *)malloc(texel_count * sizeof(tbn_texel))
                                                             : NULL;
    if (!job.texels)
        goto out_of_memory;
    if (st->normal_path && image_alloc(&job.tangent, size, st->format->format, flat) != 0)
        goto out_of_memory;
    if (st->object_path && image_alloc(&job.object, size, object_format(st->format), zero) != 0)
        goto out_of_memory;
    if (st->displacement_path && image_alloc(&job.displacement, size, TBN_FORMAT_R32F, zero) != 0)
        goto out_of_memory;
    if (st->misses_path && (image_alloc(&job.misses, size, TBN_FORMAT_R8, zero) != 0 ||
                            !(island = (unsigned char *)malloc(texel_count))))
        goto out_of_memory;

    /* The low surface's tangents: the file's per vertex, or MikkTSpace's per
     * corner. */
    job.surface.mesh = job.low;
    job.surface.pixel_frame = st->pixel_frame;
    if (low.tangents) {
        job.surface.tangents = low.tangents;
        job.surface.tangents_per_corner = 0;
    } else {
        size_t mikk = tbn_mikk_scratch_size(&job.low);
        if (st->tangents_from_file && !cli_is_quiet())
            fprintf(report, "tbn: bake: %s has no tangents; using MikkTSpace's\n", st->low_path);
        tangents = (float *)malloc(job.low.index_count * 4 * sizeof(float));
        scratch_size = mikk;
        scratch = mikk ? malloc(mikk) : NULL;
        if (!tangents || !scratch)
            goto out_of_memory;
        if ((job.status = tbn_mikk_tangents(&job.low, tangents, scratch, mikk)) != TBN_OK)
            goto library_failed;
        job.surface.tangents = tangents;
        job.surface.tangents_per_corner = 1;
    }
    if (st->average_rays) {
        size_t need = tbn_average_normals_scratch_size(job.low.vertex_count);
        if (need > scratch_size) {
            free(scratch);
            scratch_size = need;
            scratch = need ? malloc(need) : NULL;
        }
        ray_normals = (float *)malloc(job.low.vertex_count * 3 * sizeof(float));
        if (!ray_normals || !scratch)
            goto out_of_memory;
        if ((job.status = tbn_average_normals(&job.low, ray_normals, scratch, need)) != TBN_OK)
            goto library_failed;
        job.options.ray_normals = ray_normals;
        job.options.ray_normals_stride = 0;
    }

    bvh_size = tbn_bvh_size(&job.high);
    job.bvh = bvh_size ? malloc(bvh_size) : NULL;
    if (!job.bvh)
        goto out_of_memory;
    cli_progress_begin(&job.progress, "bake",
                       (uint64_t)size * (1 + BAKE_WEIGHT + (st->normal_path != NULL) + (st->object_path != NULL) +
                                         (st->displacement_path != NULL) + (st->misses_path != NULL)));
    if ((job.status = tbn_bvh_build(&job.high, job.bvh, bvh_size)) != TBN_OK)
        goto library_failed;

    cli_run_rows(size, st->common.jobs, texel_rows, &job, NULL);
    if (job.status != TBN_OK)
        goto library_failed;
    for (i = 0; i < texel_count; i++)
        if (job.texels[i].triangle != TBN_NO_TRIANGLE) {
            covered++;
            if (island)
                island[i] = 1;
        } else if (island) {
            island[i] = 0;
        }
    if (covered == 0) {
        r = cli_fail("bake: %s: its UV layout covers no texel of a %ux%u map", st->low_path, (unsigned)size,
                     (unsigned)size);
        goto done;
    }
    if (padding > 0) {
        size_t need = tbn_texel_dilate_scratch_size(size, size);
        if (need > scratch_size) {
            free(scratch);
            scratch_size = need;
            scratch = need ? malloc(need) : NULL;
        }
        if (!scratch)
            goto out_of_memory;
        if ((job.status = tbn_texel_dilate(&job.low, job.texels, size, size, padding, scratch, need)) != TBN_OK)
            goto library_failed;
    }
    free(scratch);
    scratch = NULL;

    cli_run_rows(size, st->common.jobs, bake_rows, &job, NULL);
    if (job.status != TBN_OK)
        goto library_failed;

    /* The outputs, one after the other: each is whole or absent. */
    r = 0;
    if (st->normal_path) {
        map_rows m;
        m.image = &job.tangent;
        m.stored = st->format->stored_channels;
        m.png = st->format->png_channels;
        m.sample_bytes = st->format->bit_depth / 8;
        m.job = &job;
        r = write_output(st->normal_path, CLI_FILE_PNG, write_map, &m);
    }
    if (r == 0 && st->object_path) {
        map_rows m;
        tbn_format f = object_format(st->format);
        m.image = &job.object;
        m.stored = m.png = f == TBN_FORMAT_RGBA8 || f == TBN_FORMAT_RGBA16 ? 4u : 3u;
        m.sample_bytes = st->format->bit_depth / 8;
        m.job = &job;
        r = write_output(st->object_path, CLI_FILE_PNG, write_map, &m);
    }
    if (r == 0 && st->displacement_path) {
        displacement_rows d;
        const float *values = (const float *)job.displacement.pixels;
        double lo = HUGE_VAL, hi = -HUGE_VAL;
        for (i = 0; i < texel_count; i++)
            if (job.texels[i].triangle != TBN_NO_TRIANGLE) {
                lo = fmin(lo, (double)values[i]);
                hi = fmax(hi, (double)values[i]);
            }
        d.job = &job;
        d.lo = lo;
        d.hi = hi;
        r = write_output(st->displacement_path, CLI_FILE_PNG | CLI_FILE_EXR, write_displacement, &d);
        if (r == 0 && !cli_is_quiet())
            fprintf(report, "tbn: bake: displacement from %.9g to %.9g (position units, outward positive)\n", lo,
                    hi);
    }
    if (r == 0 && st->misses_path) {
        misses_rows m;
        m.job = &job;
        m.island = island;
        r = write_output(st->misses_path, CLI_FILE_PNG, write_misses, &m);
    }
    cli_progress_end(&job.progress);
    if (r == 0 && !cli_is_quiet()) {
        size_t baked = 0;
        for (i = 0; i < texel_count; i++)
            baked += job.texels[i].triangle != TBN_NO_TRIANGLE;
        fprintf(report, "tbn: bake: %zu of %zu texels missed (%.2f%%)%s\n", job.missed, baked,
                100.0 * (double)job.missed / (double)baked,
                job.missed ? "; a longer --front or --rear, or --average-rays at hard edges, finds them" : "");
    }
    goto done;

out_of_memory:
    r = cli_fail("bake: out of memory");
    goto done;
library_failed:
    r = cli_fail("bake: %s", tbn_status_string(job.status));
done:
    cli_progress_end(&job.progress);
    if (lock_made)
        pthread_mutex_destroy(&job.lock);
    free(job.texels);
    free(job.bvh);
    free(job.tangent.pixels);
    free(job.object.pixels);
    free(job.displacement.pixels);
    free(job.misses.pixels);
    free(island);
    free(tangents);
    free(ray_normals);
    free(scratch);
    cli_mesh_free(&high);
    cli_mesh_free(&low);
    return r;
}

int cli_cmd_bake(int argc, char **argv)
{
    bake_settings s;
    const char *outs[4];
    unsigned formats[4] = { CLI_FILE_PNG, CLI_FILE_PNG, CLI_FILE_PNG | CLI_FILE_EXR, CLI_FILE_PNG };
    int r, operands, i, j, to_stdout = 0;
    memset(&s, 0, sizeof s);
    s.padding = -1;
    s.pixel_frame = TBN_PIXEL_MIKK;
    s.format = cli_map_format_find("rgb8");
    tbn_bake_options_default(&s.bake);
    r = cli_parse("bake", usage, options, argc, argv, on_option, &s, &s.common, &operands);
    if (r != 0)
        return r == CLI_PARSE_HELP ? CLI_EXIT_OK : r;
    if (operands > 0)
        return cli_usage_error("bake", "takes no operands, but got '%s' (the normal map is -o FILE)", argv[0]);
    if (!s.high_path || !s.low_path || s.size == 0)
        return cli_usage_error("bake", "needs --high MESH, --low MESH and --size N");
    outs[0] = s.normal_path;
    outs[1] = s.object_path;
    outs[2] = s.displacement_path;
    outs[3] = s.misses_path;
    if (!outs[0] && !outs[1] && !outs[2] && !outs[3])
        return cli_usage_error("bake", "needs an output: -o NORMAL.png, --object-space, --displacement or --misses");
    for (i = 0; i < 4; i++) {
        if (!outs[i])
            continue;
        if (cli_is_stdio(outs[i]) && to_stdout++)
            return cli_usage_error("bake", "only one output can be standard output (-)");
        for (j = 0; j < i; j++)
            if (outs[j] && !cli_is_stdio(outs[i]) && strcmp(outs[i], outs[j]) == 0)
                return cli_usage_error("bake", "two outputs are both %s", outs[i]);
    }
    if ((uint64_t)s.size * s.size > s.common.max_pixels)
        return cli_fail("bake: a %ux%u map is over --max-pixels %llu", (unsigned)s.size, (unsigned)s.size,
                        (unsigned long long)s.common.max_pixels);
    /* Every output is checked before the meshes are read and the rays cast. */
    for (i = 0; i < 4; i++)
        if (outs[i] && (r = cli_output_check_as(outs[i], formats[i])) != 0)
            return r;
    return bake_run(&s);
}
