/* tbn space --mesh M --to tangent|object IN.png OUT.png: the option parsing
 * and the calls into the library (texel map, padding, MikkTSpace tangents,
 * the conversion). */
#include "cmd_space.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <tbn.h>

#include "mesh_io.h"
#include "png_io.h"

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

static const char *const frame_names[] = { "mikk", "orthonormal", "vertex-bitangent", NULL };
static const tbn_pixel_frame frame_values[] = { TBN_PIXEL_MIKK, TBN_PIXEL_ORTHONORMAL,
                                                TBN_PIXEL_VERTEX_BITANGENT };

static int lookup(const char *word, const char *const *names)
{
    int i;
    for (i = 0; names[i]; i++)
        if (strcmp(word, names[i]) == 0)
            return i;
    return -1;
}

static int parse_padding(const char *text, uint32_t *out)
{
    char *end;
    unsigned long v = strtoul(text, &end, 10);
    if (*text == '\0' || *end != '\0' || text[0] == '-' || v > 65536)
        return -1;
    *out = (uint32_t)v;
    return 0;
}

/* The library format of a PNG's layout: RGB or RGBA, 8 or 16 bits. */
static int png_format(const png_pixels *p, tbn_format *format)
{
    if (p->channels == 3)
        *format = p->bit_depth == 16 ? TBN_FORMAT_RGB16 : TBN_FORMAT_RGB8;
    else if (p->channels == 4)
        *format = p->bit_depth == 16 ? TBN_FORMAT_RGBA16 : TBN_FORMAT_RGBA8;
    else
        return -1;
    return 0;
}

typedef struct space_job {
    tool_mesh mesh;
    png_pixels in, out;
    tbn_texel *texels;
    float *tangents;
    void *scratch;
} space_job;

static void job_free(space_job *job)
{
    mesh_free(&job->mesh);
    png_pixels_free(&job->in);
    png_pixels_free(&job->out);
    free(job->texels);
    free(job->tangents);
    free(job->scratch);
}

int cmd_space(int argc, char **argv)
{
    const char *mesh_path = NULL, *to = NULL, *in_path = NULL, *out_path = NULL;
    tbn_pixel_frame pixel_frame = TBN_PIXEL_MIKK;
    tbn_green green = TBN_GREEN_UP;
    uint32_t padding = 4;
    int a, to_tangent;
    char error[512];
    space_job job;
    tbn_mesh mesh;
    tbn_surface surface;
    tbn_image in, out;
    tbn_format format;
    tbn_status s;
    size_t count, bytes, mikk_size, dilate_size;

    for (a = 0; a < argc; a++) {
        const char *opt = argv[a];
        const char *value = a + 1 < argc ? argv[a + 1] : NULL;
        if (strcmp(opt, "--mesh") == 0 || strcmp(opt, "--to") == 0 || strcmp(opt, "--pixel-frame") == 0 ||
            strcmp(opt, "--green") == 0 || strcmp(opt, "--padding") == 0) {
            if (!value)
                return fail("space: %s needs a value", opt);
            a++;
            if (strcmp(opt, "--mesh") == 0) {
                mesh_path = value;
            } else if (strcmp(opt, "--to") == 0) {
                if (strcmp(value, "tangent") != 0 && strcmp(value, "object") != 0)
                    return fail("space: --to takes tangent or object, not '%s'", value);
                to = value;
            } else if (strcmp(opt, "--pixel-frame") == 0) {
                int k = lookup(value, frame_names);
                if (k < 0)
                    return fail("space: unknown pixel frame '%s' (mikk, orthonormal, vertex-bitangent)", value);
                pixel_frame = frame_values[k];
            } else if (strcmp(opt, "--green") == 0) {
                if (strcmp(value, "up") != 0 && strcmp(value, "down") != 0)
                    return fail("space: --green takes up or down, not '%s'", value);
                green = strcmp(value, "up") == 0 ? TBN_GREEN_UP : TBN_GREEN_DOWN;
            } else if (parse_padding(value, &padding) != 0) {
                return fail("space: --padding takes a number of texels from 0 to 65536, not '%s'", value);
            }
        } else if (opt[0] == '-' && opt[1] == '-') {
            return fail("space: unknown option '%s'", opt);
        } else if (!in_path) {
            in_path = opt;
        } else if (!out_path) {
            out_path = opt;
        } else {
            return fail("space: unexpected argument '%s'", opt);
        }
    }
    if (!mesh_path || !to)
        return fail("space: needs --mesh MESH and --to tangent|object");
    if (!in_path || !out_path)
        return fail("space: needs IN.png and OUT.png");
    to_tangent = strcmp(to, "tangent") == 0;

    memset(&job, 0, sizeof job);
    if (mesh_read_file(mesh_path, &job.mesh, error, sizeof error) != 0)
        return fail("%s", error);
    if (png_read_file(in_path, &job.in, error, sizeof error) != 0) {
        job_free(&job);
        return fail("%s", error);
    }
    if (png_format(&job.in, &format) != 0) {
        job_free(&job);
        return fail("%s: a normal map must be RGB or RGBA", in_path);
    }
    count = (size_t)job.in.width * job.in.height;
    bytes = count * job.in.channels * (job.in.bit_depth / 8);
    mesh = mesh_view(&job.mesh);
    mikk_size = tbn_mikk_scratch_size(&mesh);
    dilate_size = tbn_texel_dilate_scratch_size(job.in.width, job.in.height);
    job.texels = (tbn_texel *)malloc(count * sizeof(tbn_texel));
    job.tangents = (float *)malloc(job.mesh.index_count * 4 * sizeof(float));
    job.scratch = malloc(mikk_size > dilate_size ? mikk_size : dilate_size);
    job.out = job.in;
    /* Texels no triangle reaches, even padded, keep the input's value. */
    job.out.data = (unsigned char *)malloc(bytes);
    if (!job.texels || !job.tangents || !job.scratch || !job.out.data || mikk_size == 0 || dilate_size == 0) {
        job_free(&job);
        return fail("out of memory");
    }
    memcpy(job.out.data, job.in.data, bytes);

    s = tbn_mikk_tangents(&mesh, job.tangents, job.scratch, mikk_size);
    if (s == TBN_OK)
        s = tbn_texel_map(&mesh, job.in.width, job.in.height, 0, job.in.height, job.texels);
    if (s == TBN_OK)
        s = tbn_texel_dilate(&mesh, job.texels, job.in.width, job.in.height, padding, job.scratch, dilate_size);
    memset(&surface, 0, sizeof surface);
    surface.mesh = mesh;
    surface.tangents = job.tangents;
    surface.tangents_per_corner = 1;
    surface.pixel_frame = pixel_frame;
    in.pixels = job.in.data;
    in.width = job.in.width;
    in.height = job.in.height;
    in.row_stride = 0;
    in.format = format;
    out = in;
    out.pixels = job.out.data;
    if (s == TBN_OK)
        s = to_tangent ? tbn_object_to_tangent_map(&surface, job.texels, &in, green, &out, 0, in.height)
                       : tbn_tangent_to_object_map(&surface, job.texels, &in, green, &out, 0, in.height);
    if (s != TBN_OK) {
        job_free(&job);
        return fail("space: %s", tbn_status_string(s));
    }
    if (png_write_file(out_path, &job.out, error, sizeof error) != 0) {
        job_free(&job);
        return fail("%s", error);
    }
    job_free(&job);
    return 0;
}
