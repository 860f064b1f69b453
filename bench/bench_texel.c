/* Texel maps and normal-map spaces: tbn_texel_map over a UV layout of about
 * 100k triangles (a grid with jittered inner vertices, so edges run at every
 * slope), and an RGBA8 object-space map taken to tangent space through
 * MikkTSpace frames and back, each beside a memcpy of the bytes it reads and
 * writes. On one thread, and on two through the rows forms, each thread
 * taking half the rows (the layout covers the map evenly); the way back also
 * on the library's scalar path. */
#include "bench.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"
#include "texel_internal.h"

typedef struct texel_case {
    tbn_mesh mesh;
    tbn_surface surface;
    tbn_texel *texels;
    tbn_image object, tangent;
    uint32_t side;
    int threads;
} texel_case;

typedef struct texel_part {
    texel_case *c;
    uint32_t row_begin, row_end;
    void (*rows)(texel_case *, uint32_t, uint32_t);
} texel_part;

static void map_rows(texel_case *c, uint32_t row_begin, uint32_t row_end)
{
    (void)tbn_texel_map(&c->mesh, c->side, c->side, row_begin, row_end, c->texels);
}

static void to_tangent_rows(texel_case *c, uint32_t row_begin, uint32_t row_end)
{
    (void)tbn_object_to_tangent_map(&c->surface, c->texels, &c->object, TBN_GREEN_UP, &c->tangent, row_begin,
                                    row_end);
}

static void to_object_rows(texel_case *c, uint32_t row_begin, uint32_t row_end)
{
    (void)tbn_tangent_to_object_map(&c->surface, c->texels, &c->tangent, TBN_GREEN_UP, &c->object, row_begin,
                                    row_end);
}

static void to_object_scalar_rows(texel_case *c, uint32_t row_begin, uint32_t row_end)
{
    (void)tbni_space_map_at(TBNI_LEVEL_SCALAR, false, &c->surface, c->texels, &c->tangent, TBN_GREEN_UP, &c->object,
                            row_begin, row_end);
}

static void *run_part(void *arg)
{
    texel_part *p = (texel_part *)arg;
    p->rows(p->c, p->row_begin, p->row_end);
    return NULL;
}

/* The whole map by rows(c, begin, end): one call, or one half a thread. */
static void run_rows(texel_case *c, void (*rows)(texel_case *, uint32_t, uint32_t))
{
    pthread_t ids[2];
    texel_part parts[2];
    int i;
    if (c->threads == 1) {
        rows(c, 0, c->side);
        return;
    }
    for (i = 0; i < 2; i++) {
        parts[i].c = c;
        parts[i].rows = rows;
        parts[i].row_begin = i == 0 ? 0 : c->side / 2;
        parts[i].row_end = i == 0 ? c->side / 2 : c->side;
        if (pthread_create(&ids[i], NULL, run_part, &parts[i]) != 0) {
            run_part(&parts[i]);
            ids[i] = pthread_self();
        }
    }
    for (i = 0; i < 2; i++)
        if (!pthread_equal(ids[i], pthread_self()))
            (void)pthread_join(ids[i], NULL);
}

static void run_texel_map(void *arg)
{
    texel_case *c = (texel_case *)arg;
    run_rows(c, map_rows);
    bench_sink(c->texels, (size_t)c->side * c->side * sizeof(tbn_texel));
}

static void run_to_tangent(void *arg)
{
    texel_case *c = (texel_case *)arg;
    run_rows(c, to_tangent_rows);
    bench_sink(c->tangent.pixels, (size_t)c->side * c->side * 4);
}

static void run_to_object(void *arg)
{
    texel_case *c = (texel_case *)arg;
    run_rows(c, to_object_rows);
    bench_sink(c->object.pixels, (size_t)c->side * c->side * 4);
}

static void run_to_object_scalar(void *arg)
{
    texel_case *c = (texel_case *)arg;
    run_rows(c, to_object_scalar_rows);
    bench_sink(c->object.pixels, (size_t)c->side * c->side * 4);
}

/* cells x cells quads of a gently curved height field, inner vertices
 * jittered by up to a third of a cell in UV (positions follow). */
static int build_grid(texel_case *c, unsigned cells, uint64_t *rng)
{
    size_t nv = (size_t)(cells + 1) * (cells + 1), ni = (size_t)cells * cells * 6, k = 0;
    float *p = (float *)bench_alloc(nv * 3 * sizeof(float));
    float *n = (float *)bench_alloc(nv * 3 * sizeof(float));
    float *uv = (float *)bench_alloc(nv * 2 * sizeof(float));
    uint32_t *ix = (uint32_t *)bench_alloc(ni * sizeof(uint32_t));
    unsigned i, j;
    for (j = 0; j <= cells; j++)
        for (i = 0; i <= cells; i++) {
            size_t v = (size_t)j * (cells + 1) + i;
            double u = (double)i / cells, t = (double)j / cells, h, hu, hv, len;
            if (i > 0 && i < cells && j > 0 && j < cells) {
                u += (bench_rand_unit(rng) - 0.5) * 0.66 / cells;
                t += (bench_rand_unit(rng) - 0.5) * 0.66 / cells;
            }
            h = 0.1 * sin(6.0 * u) * cos(5.0 * t);
            hu = 0.6 * cos(6.0 * u) * cos(5.0 * t);
            hv = -0.5 * sin(6.0 * u) * sin(5.0 * t);
            len = sqrt(hu * hu + hv * hv + 1.0);
            uv[2 * v] = (float)u;
            uv[2 * v + 1] = (float)t;
            p[3 * v] = (float)u;
            p[3 * v + 1] = (float)t;
            p[3 * v + 2] = (float)h;
            n[3 * v] = (float)(-hu / len);
            n[3 * v + 1] = (float)(-hv / len);
            n[3 * v + 2] = (float)(1.0 / len);
        }
    for (j = 0; j < cells; j++)
        for (i = 0; i < cells; i++) {
            uint32_t a = j * (cells + 1) + i, b = a + 1, d = a + cells + 1, e = d + 1;
            ix[k++] = a; ix[k++] = b; ix[k++] = e;
            ix[k++] = a; ix[k++] = e; ix[k++] = d;
        }
    memset(&c->mesh, 0, sizeof c->mesh);
    c->mesh.positions = p;
    c->mesh.normals = n;
    c->mesh.texcoords = uv;
    c->mesh.vertex_count = nv;
    c->mesh.indices = ix;
    c->mesh.index_count = ni;
    return 1;
}

static void free_grid(texel_case *c)
{
    bench_free((void *)(uintptr_t)c->mesh.positions);
    bench_free((void *)(uintptr_t)c->mesh.normals);
    bench_free((void *)(uintptr_t)c->mesh.texcoords);
    bench_free((void *)(uintptr_t)c->mesh.indices);
}

void bench_texel(bench_ctx *ctx)
{
    texel_case c;
    bench_row row;
    char label[48];
    uint64_t rng = 4096;
    unsigned cells;
    size_t count, i, covered = 0, scratch_size;
    float *tangents;
    void *scratch;
    int want_map = bench_selected(ctx, "texel/map"), want_space = bench_selected(ctx, "texel/object-to-tangent");
    int want_back = bench_selected(ctx, "texel/tangent-to-object");
    if (!want_map && !want_space && !want_back)
        return;
    memset(&c, 0, sizeof c);
    if (bench_quick(ctx)) {
        c.side = 64;
        cells = 16;
    } else {
        c.side = bench_size_override(ctx) ? (uint32_t)bench_size_override(ctx) : 4096;
        cells = 224; /* 2 x 224^2 = 100352 triangles */
    }
    build_grid(&c, cells, &rng);
    count = (size_t)c.side * c.side;
    c.texels = (tbn_texel *)bench_alloc(count * sizeof(tbn_texel));
    snprintf(label, sizeof label, "%u^2, %zu tri", c.side, c.mesh.index_count / 3);

    row.size = label;
    row.items = (double)count;
    row.unit = "texel";
    if (want_map) {
        row.group = "texel/map";
        row.bytes = (double)(count * sizeof(tbn_texel));
        bench_memcpy(ctx, row.group, label, (double)count, "texel", count * sizeof(tbn_texel));
        c.threads = 1;
        row.candidate = "libtbn";
        bench_run(ctx, &row, run_texel_map, &c);
        c.threads = 2;
        row.candidate = "libtbn 2 threads";
        bench_run(ctx, &row, run_texel_map, &c);
        c.threads = 1;
    } else {
        c.threads = 1;
        run_texel_map(&c);
    }
    /* The grid is watertight over [0,1]^2: every centre covered. */
    for (i = 0; i < count; i++)
        covered += c.texels[i].triangle != TBN_NO_TRIANGLE;
    bench_check(ctx, covered == count, "texel/map: a watertight layout covers every texel once");

    if (want_space || want_back) {
        scratch_size = tbn_mikk_scratch_size(&c.mesh);
        scratch = bench_alloc(scratch_size);
        tangents = (float *)bench_alloc(c.mesh.index_count * 4 * sizeof(float));
        bench_check(ctx, tbn_mikk_tangents(&c.mesh, tangents, scratch, scratch_size) == TBN_OK,
                    "texel: MikkTSpace tangents of the grid");
        memset(&c.surface, 0, sizeof c.surface);
        c.surface.mesh = c.mesh;
        c.surface.tangents = tangents;
        c.surface.tangents_per_corner = 1;
        c.surface.pixel_frame = TBN_PIXEL_MIKK;
        c.object.pixels = bench_alloc(count * 4);
        c.object.width = c.object.height = c.side;
        c.object.format = TBN_FORMAT_RGBA8;
        c.tangent = c.object;
        c.tangent.pixels = bench_alloc(count * 4);
        for (i = 0; i < count; i++) {
            unsigned char *px = (unsigned char *)c.object.pixels + 4 * i;
            double a = bench_rand_unit(&rng) * 6.283185307179586, z = 0.6 + 0.4 * bench_rand_unit(&rng);
            double r = sqrt(1.0 - z * z);
            px[0] = (unsigned char)lround((0.5 * r * cos(a) + 0.5) * 255.0);
            px[1] = (unsigned char)lround((0.5 * r * sin(a) + 0.5) * 255.0);
            px[2] = (unsigned char)lround((0.5 * z + 0.5) * 255.0);
            px[3] = 255;
        }
        snprintf(label, sizeof label, "%u^2 rgba8 mikk", c.side);
        row.bytes = (double)(count * (4 + 4 + sizeof(tbn_texel)));
        c.threads = 1;
        if (!want_space)
            run_to_tangent(&c);
    }
    if (want_space) {
        row.group = "texel/object-to-tangent";
        bench_memcpy(ctx, row.group, label, (double)count, "texel", count * (4 + 4 + sizeof(tbn_texel)));
        row.candidate = "libtbn";
        bench_run(ctx, &row, run_to_tangent, &c);
        bench_check(ctx, ((unsigned char *)c.tangent.pixels)[4 * (count / 2) + 3] == 255,
                    "texel/object-to-tangent: covered texels written");
        c.threads = 2;
        row.candidate = "libtbn 2 threads";
        memset(c.tangent.pixels, 0, count * 4);
        bench_run(ctx, &row, run_to_tangent, &c);
        bench_check(ctx, ((unsigned char *)c.tangent.pixels)[4 * (count / 2) + 3] == 255 &&
                             ((unsigned char *)c.tangent.pixels)[4 * (count - 1) + 3] == 255,
                    "texel/object-to-tangent: both halves written on two threads");
    }
    if (want_back) {
        /* Back from the tangent-space map just made. */
        static const char *const candidates[] = { "libtbn", "libtbn 2 threads", "libtbn-scalar" };
        unsigned char *object = (unsigned char *)c.object.pixels;
        int k;
        row.group = "texel/tangent-to-object";
        bench_memcpy(ctx, row.group, label, (double)count, "texel", count * (4 + 4 + sizeof(tbn_texel)));
        for (k = 0; k < 3; k++) {
            c.threads = k == 1 ? 2 : 1;
            row.candidate = candidates[k];
            memset(object, 0, count * 4);
            bench_run(ctx, &row, k == 2 ? run_to_object_scalar : run_to_object, &c);
            bench_check(ctx, object[4 * (count / 2) + 3] == 255 && object[4 * (count - 1) + 3] == 255,
                        "texel/tangent-to-object: covered texels written in both halves");
        }
        c.threads = 1;
    }
    if (want_space || want_back) {
        bench_free(c.object.pixels);
        bench_free(c.tangent.pixels);
        bench_free(tangents);
        bench_free(scratch);
    }
    bench_free(c.texels);
    free_grid(&c);
}
