/* The whole bake: tbn_bake_rows of a low sphere of 960 triangles (MikkTSpace
 * tangents, a 2048 x 2048 texel map padded by 4 texels) from a bumpy sphere
 * of about 1M triangles through its BVH, into an RGBA8 tangent-space map
 * (ns per covered texel, one ray each), on one thread and on two (rows
 * interleaved in blocks of 16). Then supersample 2 and 4 beside 1 on a
 * 512 x 512 map, one thread: their cost relative to one ray a texel. The
 * BVH build and the texel map are not timed (the bvh and texel rows time
 * them). Every buffer is written before timing. */
#include "bench.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"
#include "../tests/lat_long.h"

typedef mesh_arrays bake_mesh;

static void bumpy_sphere(bake_mesh *m, int seg, int ring, double bump)
{
    size_t nv = (size_t)(seg + 1) * (size_t)(ring + 1);
    int i, j;
    m->nv = nv;
    m->pos = (float *)bench_alloc(3 * nv * sizeof(float));
    m->nrm = (float *)bench_alloc(3 * nv * sizeof(float));
    m->uv = (float *)bench_alloc(2 * nv * sizeof(float));
    m->idx = (uint32_t *)bench_alloc((size_t)seg * (size_t)ring * 6 * sizeof(uint32_t));
    m->tan = NULL;
    for (i = 0; i <= ring; i++)
        for (j = 0; j <= seg; j++) {
            size_t v = (size_t)i * (size_t)(seg + 1) + (size_t)j;
            double u[3], r, k = 24.0;
            lat_long_direction(seg, ring, i, j, u);
            r = 1.0 + bump * sin(k * u[0]) * sin(k * u[1]) * sin(k * u[2]);
            m->pos[3 * v] = (float)(r * u[0]);
            m->pos[3 * v + 1] = (float)(r * u[1]);
            m->pos[3 * v + 2] = (float)(r * u[2]);
            /* The radial direction: the bench times the bake, not the
             * detailed mesh's shading. */
            m->nrm[3 * v] = (float)u[0];
            m->nrm[3 * v + 1] = (float)u[1];
            m->nrm[3 * v + 2] = (float)u[2];
            m->uv[2 * v] = (float)((double)j / seg);
            m->uv[2 * v + 1] = (float)((double)i / ring);
        }
    m->ni = lat_long_indices(seg, ring, m->idx);
}

static tbn_mesh mesh_of(const bake_mesh *m)
{
    return mesh_arrays_view(m);
}

static void bake_mesh_free(bake_mesh *m)
{
    bench_free(m->pos);
    bench_free(m->nrm);
    bench_free(m->uv);
    bench_free(m->idx);
    bench_free(m->tan);
}

typedef struct bake_case {
    tbn_surface low;
    tbn_mesh high;
    const void *bvh;
    tbn_texel *texels;
    tbn_image out;
    tbn_bake_options options;
    uint32_t size;
    int threads;
    size_t misses;
} bake_case;

typedef struct bake_thread {
    bake_case *c;
    int index;
} bake_thread;

enum { ROW_BLOCK = 16 };

static void *bake_part(void *arg)
{
    bake_thread *t = (bake_thread *)arg;
    bake_case *c = t->c;
    uint32_t r;
    for (r = (uint32_t)t->index * ROW_BLOCK; r < c->size; r += (uint32_t)c->threads * ROW_BLOCK) {
        uint32_t end = r + ROW_BLOCK > c->size ? c->size : r + ROW_BLOCK;
        (void)tbn_bake_rows(&c->low, c->texels, &c->high, c->bvh, &c->options, &c->out, NULL, NULL, r, end, NULL);
    }
    return NULL;
}

static void run_bake(void *arg)
{
    bake_case *c = (bake_case *)arg;
    if (c->threads == 1) {
        (void)tbn_bake_rows(&c->low, c->texels, &c->high, c->bvh, &c->options, &c->out, NULL, NULL, 0, c->size,
                            &c->misses);
    } else {
        pthread_t ids[2];
        bake_thread parts[2];
        int i;
        for (i = 0; i < 2; i++) {
            parts[i].c = c;
            parts[i].index = i;
            if (pthread_create(&ids[i], NULL, bake_part, &parts[i]) != 0)
                bake_part(&parts[i]);
        }
        for (i = 0; i < 2; i++)
            (void)pthread_join(ids[i], NULL);
    }
    bench_sink(c->out.pixels, 64);
}

static tbn_texel *texel_map(const tbn_mesh *low, uint32_t size, size_t *covered)
{
    tbn_texel *t = (tbn_texel *)bench_alloc((size_t)size * size * sizeof(tbn_texel));
    size_t scratch_size = tbn_texel_dilate_scratch_size(size, size), i;
    void *scratch = bench_alloc(scratch_size);
    (void)tbn_texel_map(low, size, size, 0, size, t);
    (void)tbn_texel_dilate(low, t, size, size, 4, scratch, scratch_size);
    bench_free(scratch);
    *covered = 0;
    for (i = 0; i < (size_t)size * size; i++)
        *covered += t[i].triangle != TBN_NO_TRIANGLE;
    return t;
}

void bench_bake(bench_ctx *ctx)
{
    bake_mesh low, high;
    tbn_mesh low_mesh, high_mesh;
    void *bvh, *scratch;
    size_t bvh_size, scratch_size, covered;
    bake_case c;
    bench_row row;
    char label[64];
    int quick = bench_quick(ctx);
    uint32_t big = quick ? 64 : 2048, small = quick ? 32 : 512, ss[3] = { 1, 2, 4 };
    int k;

    if (!bench_selected(ctx, "bake"))
        return;
    bumpy_sphere(&low, 32, 16, 0.0);
    bumpy_sphere(&high, quick ? 64 : 1024, quick ? 32 : 512, 0.02);
    low_mesh = mesh_of(&low);
    high_mesh = mesh_of(&high);
    low.tan = (float *)bench_alloc(4 * low.ni * sizeof(float));
    scratch_size = tbn_mikk_scratch_size(&low_mesh);
    scratch = bench_alloc(scratch_size);
    bench_check(ctx, tbn_mikk_tangents(&low_mesh, low.tan, scratch, scratch_size) == TBN_OK, "bake: low tangents");
    bench_free(scratch);
    bvh_size = tbn_bvh_size(&high_mesh);
    bvh = bench_alloc(bvh_size);
    bench_check(ctx, tbn_bvh_build(&high_mesh, bvh, bvh_size) == TBN_OK, "bake: BVH");

    memset(&c, 0, sizeof c);
    c.low.mesh = low_mesh;
    c.low.tangents = low.tan;
    c.low.tangents_per_corner = 1;
    c.low.pixel_frame = TBN_PIXEL_MIKK;
    c.high = high_mesh;
    c.bvh = bvh;
    tbn_bake_options_default(&c.options);
    /* The low sphere's facets lie up to 0.025 inside the unit sphere and the
     * bumps reach 0.02 either side of it. */
    c.options.max_front = 0.1f;
    c.options.max_rear = 0.1f;

    c.size = big;
    c.texels = texel_map(&low_mesh, big, &covered);
    c.out.width = c.out.height = big;
    c.out.format = TBN_FORMAT_RGBA8;
    c.out.pixels = bench_alloc((size_t)big * big * 4);
    snprintf(label, sizeof label, "%u^2 from %zuk tri", big, high.ni / 3 / 1000);
    memset(&row, 0, sizeof row);
    row.group = "bake/tangent rgba8";
    row.size = label;
    row.items = (double)covered;
    row.unit = "texel";
    row.bytes = (double)big * big * (4 + sizeof(tbn_texel));
    c.threads = 1;
    row.candidate = "libtbn";
    bench_run(ctx, &row, run_bake, &c);
    bench_check(ctx, c.misses == 0, "bake: no misses on the sphere");
    c.threads = 2;
    row.candidate = "libtbn 2 threads";
    bench_run(ctx, &row, run_bake, &c);
    bench_free(c.texels);
    bench_free(c.out.pixels);

    c.size = small;
    c.threads = 1;
    c.texels = texel_map(&low_mesh, small, &covered);
    c.out.width = c.out.height = small;
    c.out.pixels = bench_alloc((size_t)small * small * 4);
    snprintf(label, sizeof label, "%u^2 from %zuk tri", small, high.ni / 3 / 1000);
    row.group = "bake/supersample";
    row.size = label;
    row.items = (double)covered;
    row.bytes = (double)small * small * (4 + sizeof(tbn_texel));
    for (k = 0; k < 3; k++) {
        char name[32];
        c.options.supersample = ss[k];
        snprintf(name, sizeof name, k == 0 ? "libtbn" : "supersample %u", ss[k]);
        row.candidate = name;
        bench_run(ctx, &row, run_bake, &c);
    }
    bench_free(c.texels);
    bench_free(c.out.pixels);
    bench_free(bvh);
    bake_mesh_free(&low);
    bake_mesh_free(&high);
}
