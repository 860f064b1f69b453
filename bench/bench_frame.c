/* The streaming loops of the frame module: tbn_light_to_tangent (directional
 * and point lights) and tbn_displace_mesh, beside memcpy of the bytes they
 * read and write, the library's own scalar path (what --disable-simd builds
 * run) and a plain scalar loop of the per-vertex functions, as a caller
 * would write it. */
#include "bench.h"

#include <math.h>
#include <stdio.h>

#include "frame_internal.h"
#include "displace_internal.h"
#include "light_internal.h"

typedef struct frame_input {
    size_t count;
    float *pos, *nrm, *uv, *tan, *out;
    float light[4];
    tbn_image height;
    tbn_mesh mesh;
} frame_input;

static void run_light(void *arg)
{
    frame_input *in = (frame_input *)arg;
    (void)tbn_light_to_tangent(&in->mesh, in->tan, in->light, in->out);
    bench_sink(in->out, in->count * 3 * sizeof(float));
}

static void run_light_scalar_path(void *arg)
{
    frame_input *in = (frame_input *)arg;
    tbni_mesh m;
    tbni_light light;
    int k;
    if (tbni_mesh_check_vertices(&in->mesh, TBNI_NEED_POSITIONS | TBNI_NEED_NORMALS, &m) != TBN_OK)
        return;
    light.point = in->light[3] != 0.0f;
    for (k = 0; k < 3; k++)
        light.xyz[k] = in->light[k];  /* the bench's directions are unit already */
    tbni_light_to_tangent_at(TBNI_LEVEL_SCALAR, &m, in->tan, &light, in->out, 0, in->count);
    bench_sink(in->out, in->count * 3 * sizeof(float));
}

static void run_displace_scalar_path(void *arg)
{
    frame_input *in = (frame_input *)arg;
    tbni_mesh m;
    tbni_height_map map;
    if (tbni_mesh_check_vertices(&in->mesh, TBNI_NEED_POSITIONS | TBNI_NEED_NORMALS | TBNI_NEED_TEXCOORDS, &m) !=
            TBN_OK ||
        tbni_height_map_check(&in->height, TBN_WRAP_REPEAT, TBN_WRAP_REPEAT, &map) != TBN_OK)
        return;
    tbni_displace_mesh_at(TBNI_LEVEL_SCALAR, &m, &map, 0.1f, 0.5f, in->out, 0, in->count);
    bench_sink(in->out, in->count * 3 * sizeof(float));
}

/* What a caller would write with the per-vertex functions. */
static void plain_light_vertex(const frame_input *in, size_t i, float o[3])
{
    float f[9], l[3], s;
    int k;
    tbn_frame(in->nrm + 3 * i, in->tan + 4 * i, f);
    for (k = 0; k < 3; k++)
        l[k] = in->light[3] != 0.0f ? in->light[k] - in->pos[3 * i + k] : in->light[k];
    tbn_to_tangent(f, l, o);
    s = 1.0f / sqrtf(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
    o[0] *= s;
    o[1] *= s;
    o[2] *= s;
}

static void run_light_plain(void *arg)
{
    frame_input *in = (frame_input *)arg;
    size_t i;
    for (i = 0; i < in->count; i++)
        plain_light_vertex(in, i, in->out + 3 * i);
    bench_sink(in->out, in->count * 3 * sizeof(float));
}

static void run_displace(void *arg)
{
    frame_input *in = (frame_input *)arg;
    (void)tbn_displace_mesh(&in->mesh, &in->height, 0.1f, 0.5f, TBN_WRAP_REPEAT, TBN_WRAP_REPEAT, in->out);
    bench_sink(in->out, in->count * 3 * sizeof(float));
}

static void run_displace_plain(void *arg)
{
    frame_input *in = (frame_input *)arg;
    size_t i;
    for (i = 0; i < in->count; i++) {
        float h = tbn_sample_bilinear(&in->height, in->uv[2 * i], in->uv[2 * i + 1], TBN_WRAP_REPEAT,
                                      TBN_WRAP_REPEAT);
        tbn_displace(in->pos + 3 * i, in->nrm + 3 * i, h, 0.1f, 0.5f, in->out + 3 * i);
    }
    bench_sink(in->out, in->count * 3 * sizeof(float));
}

/* A wavy grid in UV order, unit normals, orthonormal tangents, as an engine's
 * vertex buffer would hold them. */
static void fill(frame_input *in, size_t n, uint64_t *rng)
{
    size_t side = (size_t)sqrt((double)n) + 1, i;
    for (i = 0; i < n; i++) {
        double u = (double)(i % side) / (double)side, v = (double)(i / side) / (double)side;
        double a = 0.3 * (bench_rand_unit(rng) - 0.5), c = cos(a), s = sin(a);
        in->pos[3 * i + 0] = (float)u;
        in->pos[3 * i + 1] = (float)v;
        in->pos[3 * i + 2] = (float)(0.1 * sin(6 * u) * cos(5 * v));
        /* N tilted about y by a, T the matching tilt of x. */
        in->nrm[3 * i + 0] = (float)s;
        in->nrm[3 * i + 1] = 0.0f;
        in->nrm[3 * i + 2] = (float)c;
        in->tan[4 * i + 0] = (float)c;
        in->tan[4 * i + 1] = 0.0f;
        in->tan[4 * i + 2] = (float)-s;
        in->tan[4 * i + 3] = (i & 1) ? 1.0f : -1.0f;
        in->uv[2 * i + 0] = (float)u;
        in->uv[2 * i + 1] = (float)v;
    }
}

static int check_light(const frame_input *in)
{
    size_t i, step = in->count / 97 + 1;
    for (i = 0; i < in->count; i += step) {
        float e[3];
        int k;
        plain_light_vertex(in, i, e);
        for (k = 0; k < 3; k++)
            if (!(fabsf(in->out[3 * i + k] - e[k]) <= 1e-5f))
                return 0;
    }
    return 1;
}

static int check_displace(const frame_input *in)
{
    size_t i, step = in->count / 97 + 1;
    for (i = 0; i < in->count; i += step) {
        float h = tbn_sample_bilinear(&in->height, in->uv[2 * i], in->uv[2 * i + 1], TBN_WRAP_REPEAT,
                                      TBN_WRAP_REPEAT), e[3];
        int k;
        tbn_displace(in->pos + 3 * i, in->nrm + 3 * i, h, 0.1f, 0.5f, e);
        for (k = 0; k < 3; k++)
            if (!(fabsf(in->out[3 * i + k] - e[k]) <= 1e-6f))
                return 0;
    }
    return 1;
}

static void row(bench_ctx *ctx, const char *group, const char *label, const char *candidate, size_t n,
                size_t bytes, bench_fn fn, void *arg)
{
    bench_row r;
    r.group = group;
    r.size = label;
    r.candidate = candidate;
    r.items = (double)n;
    r.unit = "vertex";
    r.bytes = (double)bytes;
    bench_run(ctx, &r, fn, arg);
}

void bench_frame(bench_ctx *ctx)
{
    static const size_t full_sizes[] = { 10000, 100000, 1000000 };
    static const char *const light_groups[2] = { "light_to_tangent/directional", "light_to_tangent/point" };
    const char *displace_group = "displace_mesh";
    enum { MAP_SIDE = 1024 };
    size_t s, i, nsizes = bench_quick(ctx) ? 1 : 3;
    uint64_t rng = 777;
    int g;
    uint16_t *map;
    if (!bench_selected(ctx, light_groups[0]) && !bench_selected(ctx, light_groups[1]) &&
        !bench_selected(ctx, displace_group))
        return;
    map = (uint16_t *)bench_alloc((size_t)MAP_SIDE * MAP_SIDE * sizeof(uint16_t));
    for (i = 0; i < (size_t)MAP_SIDE * MAP_SIDE; i++)
        map[i] = (uint16_t)(bench_rand(&rng) >> 48);
    for (s = 0; s < nsizes; s++) {
        size_t n = bench_quick(ctx) ? 1000 : (bench_size_override(ctx) ? bench_size_override(ctx) : full_sizes[s]);
        char label[32];
        frame_input in;
        in.count = n;
        in.pos = (float *)bench_alloc(n * 3 * sizeof(float));
        in.nrm = (float *)bench_alloc(n * 3 * sizeof(float));
        in.uv = (float *)bench_alloc(n * 2 * sizeof(float));
        in.tan = (float *)bench_alloc(n * 4 * sizeof(float));
        in.out = (float *)bench_alloc(n * 3 * sizeof(float));
        fill(&in, n, &rng);
        in.mesh.positions = in.pos;
        in.mesh.positions_stride = 0;
        in.mesh.normals = in.nrm;
        in.mesh.normals_stride = 0;
        in.mesh.texcoords = in.uv;
        in.mesh.texcoords_stride = 0;
        in.mesh.vertex_count = n;
        in.mesh.indices = NULL;
        in.mesh.index_count = 0;
        in.height.pixels = map;
        in.height.width = MAP_SIDE;
        in.height.height = MAP_SIDE;
        in.height.row_stride = 0;
        in.height.format = TBN_FORMAT_R16;
        if (n >= 1000000)
            snprintf(label, sizeof label, "%zuM vertex", n / 1000000);
        else
            snprintf(label, sizeof label, "%zuk vertex", n / 1000);
        for (g = 0; g < 2; g++) {
            /* Directional: normals, tangents in, out; point: positions too. */
            size_t bytes = n * ((g ? 3u : 0u) + 3u + 4u + 3u) * sizeof(float);
            if (!bench_selected(ctx, light_groups[g]))
                continue;
            in.light[0] = g ? 0.3f : 0.6f;  /* a unit direction, (0.6, 0, 0.8) */
            in.light[1] = g ? -0.4f : 0.0f;
            in.light[2] = g ? 2.0f : 0.8f;
            in.light[3] = g ? 1.0f : 0.0f;
            bench_memcpy(ctx, light_groups[g], label, (double)n, "vertex", bytes);
            row(ctx, light_groups[g], label, "libtbn", n, bytes, run_light, &in);
            bench_check(ctx, check_light(&in), "light_to_tangent matches tbn_frame + tbn_to_tangent");
            row(ctx, light_groups[g], label, "libtbn-scalar", n, bytes, run_light_scalar_path, &in);
            bench_check(ctx, check_light(&in), "scalar light path matches");
            row(ctx, light_groups[g], label, "scalar", n, bytes, run_light_plain, &in);
            bench_check(ctx, check_light(&in), "plain light loop matches");
        }
        if (bench_selected(ctx, displace_group)) {
            size_t bytes = n * (3u + 3u + 2u + 3u) * sizeof(float);
            bench_memcpy(ctx, displace_group, label, (double)n, "vertex", bytes);
            row(ctx, displace_group, label, "libtbn", n, bytes, run_displace, &in);
            bench_check(ctx, check_displace(&in), "displace_mesh matches tbn_displace");
            row(ctx, displace_group, label, "libtbn-scalar", n, bytes, run_displace_scalar_path, &in);
            bench_check(ctx, check_displace(&in), "scalar displace path matches");
            row(ctx, displace_group, label, "scalar", n, bytes, run_displace_plain, &in);
            bench_check(ctx, check_displace(&in), "plain displace loop matches");
        }
        bench_free(in.pos);
        bench_free(in.nrm);
        bench_free(in.uv);
        bench_free(in.tan);
        bench_free(in.out);
    }
    bench_free(map);
}
