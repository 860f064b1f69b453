/* Ray casting: tbn_bvh_build on a closed bumpy sphere of about 1M triangles
 * (ns per triangle), and tbn_bvh_raycast on two ray sets (rays per second):
 * "random", from random points inside in random directions (incoherent, each
 * crosses the whole BVH), and "bake", short rays from just outside the
 * surface toward the centre in a texel-like sweep (what a baker casts).
 * "libtbn pairs" casts the rays two at a time through the library's
 * interleaved two-ray walk, as tbn_bake_rows does (the same hits, checked).
 * Peer: Embree 3 (rtcCommitScene, rtcIntersect1) on the same triangles and
 * rays, on a device of one thread. Single thread. */
#include "bench.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"
#include "bvh_internal.h"

#if defined(TBN_HAVE_EMBREE)
#include <embree3/rtcore.h>
#endif

typedef struct bvh_case {
    tbn_mesh mesh;
    float *positions;
    uint32_t *indices;
    size_t nv, nt;
    void *bvh;
    size_t bvh_size;
    size_t nrays;
    float *org, *dir, *tmax;  /* one ray set: 3, 3 and 1 floats a ray */
    tbn_hit *hits, *pair_hits;
    int *hit, *pair_hit;
#if defined(TBN_HAVE_EMBREE)
    RTCDevice device;
    RTCScene scene;
    uint32_t *embree_prim;
    float *embree_t;
#endif
} bvh_case;

static void run_build(void *arg)
{
    bvh_case *c = (bvh_case *)arg;
    (void)tbn_bvh_build(&c->mesh, c->bvh, c->bvh_size);
    bench_sink(c->bvh, 64);
}

static void run_cast(void *arg)
{
    bvh_case *c = (bvh_case *)arg;
    size_t i;
    for (i = 0; i < c->nrays; i++)
        c->hit[i] = tbn_bvh_raycast(c->bvh, c->org + 3 * i, c->dir + 3 * i, 0.0f, c->tmax[i], &c->hits[i]);
    bench_sink(c->hits, c->nrays * sizeof(tbn_hit));
}

static void run_cast_pairs(void *arg)
{
    bvh_case *c = (bvh_case *)arg;
    tbni_bvh_view view;
    tbni_bvh_kernel_fn one = tbni_bvh_kernel_of(TBNI_LEVEL_BEST);
    tbni_bvh_kernel2_fn two = tbni_bvh_kernel2_of(TBNI_LEVEL_BEST);
    size_t i;
    if (!tbni_bvh_view_of(c->bvh, &view))
        return;
    for (i = 0; i + 2 <= c->nrays; i += 2) {
        const float o[2][3] = { { c->org[3 * i], c->org[3 * i + 1], c->org[3 * i + 2] },
                                { c->org[3 * i + 3], c->org[3 * i + 4], c->org[3 * i + 5] } };
        const float d[2][3] = { { c->dir[3 * i], c->dir[3 * i + 1], c->dir[3 * i + 2] },
                                { c->dir[3 * i + 3], c->dir[3 * i + 4], c->dir[3 * i + 5] } };
        /* One t_max for both: the bake's rays share theirs. */
        tbni_bvh_cast2(&view, one, two, o, d, 0.0f, c->tmax[i], &c->pair_hits[i], &c->pair_hit[i]);
    }
    bench_sink(c->pair_hits, c->nrays * sizeof(tbn_hit));
}

#if defined(TBN_HAVE_EMBREE)
static RTCScene embree_scene(bvh_case *c)
{
    RTCScene scene = rtcNewScene(c->device);
    RTCGeometry g = rtcNewGeometry(c->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, c->positions, 0, 12, c->nv);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, c->indices, 0, 12, c->nt);
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(scene);
    return scene;
}

static void run_embree_build(void *arg)
{
    bvh_case *c = (bvh_case *)arg;
    RTCScene s = embree_scene(c);
    rtcReleaseScene(s);
}

static void run_embree_cast(void *arg)
{
    bvh_case *c = (bvh_case *)arg;
    struct RTCIntersectContext ctx;
    size_t i;
    rtcInitIntersectContext(&ctx);
    for (i = 0; i < c->nrays; i++) {
        struct RTCRayHit rh;
        memset(&rh, 0, sizeof rh);
        rh.ray.org_x = c->org[3 * i];
        rh.ray.org_y = c->org[3 * i + 1];
        rh.ray.org_z = c->org[3 * i + 2];
        rh.ray.dir_x = c->dir[3 * i];
        rh.ray.dir_y = c->dir[3 * i + 1];
        rh.ray.dir_z = c->dir[3 * i + 2];
        rh.ray.tnear = 0.0f;
        rh.ray.tfar = c->tmax[i];
        rh.ray.mask = UINT32_MAX;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(c->scene, &ctx, &rh);
        c->embree_prim[i] = rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? UINT32_MAX : rh.hit.primID;
        c->embree_t[i] = rh.ray.tfar;
    }
    bench_sink(c->embree_prim, c->nrays * sizeof(uint32_t));
}
#endif

/* A lat-long sphere of rows x 2 rows quads (two triangles each), radius
 * 1 + bumps; the poles' degenerate triangles kept. */
static void build_sphere(bvh_case *c, unsigned rows)
{
    unsigned cols = 2 * rows, i, j;
    size_t k = 0;
    c->nv = (size_t)(rows + 1) * (cols + 1);
    c->nt = (size_t)rows * cols * 2;
    c->positions = (float *)bench_alloc((c->nv * 3 + 4) * sizeof(float)); /* Embree reads 16 bytes a vertex */
    c->indices = (uint32_t *)bench_alloc(c->nt * 3 * sizeof(uint32_t));
    for (j = 0; j <= rows; j++)
        for (i = 0; i <= cols; i++) {
            double th = 3.141592653589793 * j / rows, ph = 6.283185307179586 * i / cols;
            double r = 1.0 + 0.03 * sin(23.0 * th) * cos(19.0 * ph) + 0.01 * sin(97.0 * ph + 3.0 * th);
            float *p = c->positions + 3 * ((size_t)j * (cols + 1) + i);
            p[0] = (float)(r * sin(th) * cos(ph));
            p[1] = (float)(r * sin(th) * sin(ph));
            p[2] = (float)(r * cos(th));
        }
    for (j = 0; j < rows; j++)
        for (i = 0; i < cols; i++) {
            uint32_t a = j * (cols + 1) + i, b = a + 1, d = a + cols + 1, e = d + 1;
            c->indices[k++] = a; c->indices[k++] = d; c->indices[k++] = e;
            c->indices[k++] = a; c->indices[k++] = e; c->indices[k++] = b;
        }
    memset(&c->mesh, 0, sizeof c->mesh);
    c->mesh.positions = c->positions;
    c->mesh.vertex_count = c->nv;
    c->mesh.indices = c->indices;
    c->mesh.index_count = c->nt * 3;
}

static void rays_random(bvh_case *c, uint64_t *rng)
{
    size_t i;
    for (i = 0; i < c->nrays; i++) {
        double z = 2.0 * bench_rand_unit(rng) - 1.0, a = 6.283185307179586 * bench_rand_unit(rng);
        double s = sqrt(1.0 - z * z), r = 0.8 * cbrt(bench_rand_unit(rng));
        double z2 = 2.0 * bench_rand_unit(rng) - 1.0, a2 = 6.283185307179586 * bench_rand_unit(rng);
        double s2 = sqrt(1.0 - z2 * z2);
        c->org[3 * i] = (float)(r * s * cos(a));
        c->org[3 * i + 1] = (float)(r * s * sin(a));
        c->org[3 * i + 2] = (float)(r * z);
        c->dir[3 * i] = (float)(s2 * cos(a2));
        c->dir[3 * i + 1] = (float)(s2 * sin(a2));
        c->dir[3 * i + 2] = (float)z2;
        c->tmax[i] = INFINITY;
    }
}

/* A sweep of a side x side grid over (theta, phi), like the texels of a map:
 * from radius 1.06 toward the centre, over [0, 0.12]. */
static void rays_bake(bvh_case *c)
{
    size_t side = (size_t)sqrt((double)c->nrays), i;
    for (i = 0; i < c->nrays; i++) {
        double th = 3.141592653589793 * ((double)(i / side) + 0.5) / (double)side;
        double ph = 6.283185307179586 * ((double)(i % side) + 0.5) / (double)side;
        double n[3] = { sin(th) * cos(ph), sin(th) * sin(ph), cos(th) };
        int k;
        for (k = 0; k < 3; k++) {
            c->org[3 * i + (size_t)k] = (float)(1.06 * n[k]);
            c->dir[3 * i + (size_t)k] = (float)-n[k];
        }
        c->tmax[i] = 0.12f;
    }
}

static void bench_rays(bench_ctx *ctx, bvh_case *c, const char *group, const char *label)
{
    bench_row row;
    size_t i, hits = 0;
    char note[96];
    row.group = group;
    row.size = label;
    row.items = (double)c->nrays;
    row.unit = "ray";
    row.bytes = 0;
    row.candidate = "libtbn";
    bench_run(ctx, &row, run_cast, c);
    for (i = 0; i < c->nrays; i++)
        hits += c->hit[i] == 1;
    snprintf(note, sizeof note, "%zu of %zu rays hit", hits, c->nrays);
    bench_check(ctx, hits * 100 >= c->nrays * 99, "bvh: rays into a closed sphere hit");
    row.candidate = "libtbn pairs";
    bench_run(ctx, &row, run_cast_pairs, c);
    {
        size_t differ = 0;
        for (i = 0; i + 2 <= c->nrays; i++)
            differ += c->pair_hit[i] != c->hit[i] ||
                      (c->hit[i] == 1 && memcmp(&c->pair_hits[i], &c->hits[i], sizeof(tbn_hit)) != 0);
        bench_check(ctx, differ == 0, "bvh: two rays at once hit what each does alone");
    }
#if defined(TBN_HAVE_EMBREE)
    {
        size_t agree = 0;
        row.candidate = "embree3";
        run_embree_cast(c);
        for (i = 0; i < c->nrays; i++) {
            int eh = c->embree_prim[i] != UINT32_MAX;
            if (eh != (c->hit[i] == 1))
                continue;
            if (!eh || fabsf(c->embree_t[i] - c->hits[i].t) <= 1e-4f * (1.0f + c->hits[i].t))
                agree++;
        }
        snprintf(note, sizeof note, "same hit t as libtbn on %.4f%% of rays", 100.0 * (double)agree / (double)c->nrays);
        bench_check(ctx, agree * 1000 >= c->nrays * 999, "bvh: Embree and libtbn see the same surface");
        bench_run_note(ctx, &row, run_embree_cast, c, note);
    }
#else
    (void)note;
#endif
}

void bench_bvh(bench_ctx *ctx)
{
    bvh_case c;
    bench_row row;
    char label[48];
    uint64_t rng = 1717;
    unsigned rows;
    size_t tri;
    int want_build = bench_selected(ctx, "bvh/build"), want_cast = bench_selected(ctx, "bvh/raycast");
    if (!want_build && !want_cast)
        return;
    memset(&c, 0, sizeof c);
    tri = bench_quick(ctx) ? 20000 : (bench_size_override(ctx) ? bench_size_override(ctx) : 1000000);
    rows = (unsigned)ceil(sqrt((double)tri / 4.0));
    if (rows < 2)
        rows = 2;
    build_sphere(&c, rows);
    c.bvh_size = tbn_bvh_size(&c.mesh);
    c.bvh = bench_alloc(c.bvh_size);
    c.nrays = bench_quick(ctx) ? 4096 : 1u << 20;
    c.org = (float *)bench_alloc(c.nrays * 3 * sizeof(float));
    c.dir = (float *)bench_alloc(c.nrays * 3 * sizeof(float));
    c.tmax = (float *)bench_alloc(c.nrays * sizeof(float));
    c.hits = (tbn_hit *)bench_alloc(c.nrays * sizeof(tbn_hit));
    c.hit = (int *)bench_alloc(c.nrays * sizeof(int));
    c.pair_hits = (tbn_hit *)bench_alloc(c.nrays * sizeof(tbn_hit));
    c.pair_hit = (int *)bench_alloc(c.nrays * sizeof(int));
#if defined(TBN_HAVE_EMBREE)
    c.device = rtcNewDevice("threads=1");
    c.embree_prim = (uint32_t *)bench_alloc(c.nrays * sizeof(uint32_t));
    c.embree_t = (float *)bench_alloc(c.nrays * sizeof(float));
#endif
    snprintf(label, sizeof label, "%zuk tri sphere", c.nt / 1000);

    row.size = label;
    row.items = (double)c.nt;
    row.unit = "tri";
    row.bytes = 0;
    if (want_build) {
        row.group = "bvh/build";
        row.candidate = "libtbn";
        bench_run(ctx, &row, run_build, &c);
#if defined(TBN_HAVE_EMBREE)
        row.candidate = "embree3";
        bench_run(ctx, &row, run_embree_build, &c);
#endif
    }
    bench_check(ctx, tbn_bvh_build(&c.mesh, c.bvh, c.bvh_size) == TBN_OK, "bvh: build");
    if (want_cast) {
#if defined(TBN_HAVE_EMBREE)
        c.scene = embree_scene(&c);
#endif
        snprintf(label, sizeof label, "%zuk tri, %zuk", c.nt / 1000, c.nrays / 1024);
        rays_random(&c, &rng);
        bench_rays(ctx, &c, "bvh/raycast/random", label);
        rays_bake(&c);
        bench_rays(ctx, &c, "bvh/raycast/bake", label);
#if defined(TBN_HAVE_EMBREE)
        rtcReleaseScene(c.scene);
#endif
    }
#if defined(TBN_HAVE_EMBREE)
    rtcReleaseDevice(c.device);
    bench_free(c.embree_prim);
    bench_free(c.embree_t);
#endif
    bench_free(c.org);
    bench_free(c.dir);
    bench_free(c.tmax);
    bench_free(c.hits);
    bench_free(c.hit);
    bench_free(c.pair_hits);
    bench_free(c.pair_hit);
    bench_free(c.bvh);
    bench_free(c.positions);
    bench_free(c.indices);
}
