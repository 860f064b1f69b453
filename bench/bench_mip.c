/* Normal-map mip levels and blends on random RGBA8 maps: one mip level
 * (tbn_normal_mip) and one RNM blend (tbn_blend_normal_maps), each with
 * its scalar reference and beside a memcpy of the bytes it reads and
 * writes. */
#include "bench.h"

#include <stdio.h>
#include <string.h>

#include "mip_internal.h"
#include "blend_internal.h"

typedef struct mip_case {
    tbn_image in, out, detail;
    size_t out_bytes;
} mip_case;

static void run_mip(void *arg)
{
    mip_case *c = (mip_case *)arg;
    (void)tbn_normal_mip(&c->in, &c->out, NULL);
    bench_sink(c->out.pixels, c->out_bytes);
}

static void run_mip_scalar(void *arg)
{
    mip_case *c = (mip_case *)arg;
    (void)tbni_normal_mip_at(TBNI_LEVEL_SCALAR, &c->in, &c->out, NULL);
    bench_sink(c->out.pixels, c->out_bytes);
}

static void run_blend_scalar(void *arg)
{
    mip_case *c = (mip_case *)arg;
    (void)tbni_blend_normal_maps_at(TBNI_LEVEL_SCALAR, TBN_BLEND_RNM, &c->in, &c->detail, &c->out);
    bench_sink(c->out.pixels, c->out_bytes);
}

static void run_blend(void *arg)
{
    mip_case *c = (mip_case *)arg;
    (void)tbn_blend_normal_maps(TBN_BLEND_RNM, &c->in, &c->detail, &c->out);
    bench_sink(c->out.pixels, c->out_bytes);
}

/* Unit vectors with z > 0, as RGBA8 texels. */
static void fill_rgba8(unsigned char *p, size_t count, uint64_t seed)
{
    uint64_t rng = seed;
    size_t i;
    for (i = 0; i < count; i++) {
        float n[3] = { (float)(bench_rand_unit(&rng) - 0.5), (float)(bench_rand_unit(&rng) - 0.5), 1.0f };
        (void)tbn_encode_normals(TBN_ENC_UNORM8, n, 1, 0, p + 4 * i);
        p[4 * i + 3] = 255;
    }
}

void bench_mip(bench_ctx *ctx)
{
    size_t side = bench_quick(ctx) ? 64 : bench_size_override(ctx) ? bench_size_override(ctx) : 4096;
    size_t count = side * side, half = (side / 2) * (side / 2);
    char label[32];
    bench_row row;
    mip_case c;
    unsigned char *reference;
    snprintf(label, sizeof label, "%zu^2", side);
    memset(&c, 0, sizeof c);
    c.in.pixels = bench_alloc(4 * count);
    c.in.width = c.in.height = (uint32_t)side;
    c.in.format = TBN_FORMAT_RGBA8;
    c.detail = c.in;
    c.detail.pixels = bench_alloc(4 * count);
    fill_rgba8((unsigned char *)c.in.pixels, count, 2026);
    fill_rgba8((unsigned char *)c.detail.pixels, count, 7);
    c.out.format = TBN_FORMAT_RGBA8;
    c.out.pixels = bench_alloc(4 * count);
    reference = (unsigned char *)bench_alloc(4 * count);

    if (bench_selected(ctx, "mip/rgba8")) {
        c.out.width = c.out.height = (uint32_t)(side / 2);
        c.out_bytes = 4 * half;
        bench_memcpy(ctx, "mip/rgba8", label, (double)half, "px out", 4 * count + 4 * half);
        row.group = "mip/rgba8";
        row.size = label;
        row.items = (double)half;
        row.unit = "px out";
        row.bytes = (double)(4 * count + 4 * half);
        row.candidate = "libtbn";
        bench_run(ctx, &row, run_mip, &c);
        memcpy(reference, c.out.pixels, c.out_bytes);
        row.candidate = "scalar";
        bench_run(ctx, &row, run_mip_scalar, &c);
        bench_check(ctx, memcmp(reference, c.out.pixels, c.out_bytes) == 0,
                    "mip: libtbn and the scalar reference agree bit for bit");
    }
    if (bench_selected(ctx, "mip/blend-rnm")) {
        c.out.width = c.out.height = (uint32_t)side;
        c.out_bytes = 4 * count;
        bench_memcpy(ctx, "mip/blend-rnm", label, (double)count, "px", 12 * count);
        row.group = "mip/blend-rnm";
        row.size = label;
        row.items = (double)count;
        row.unit = "px";
        row.bytes = (double)(12 * count);
        row.candidate = "libtbn";
        bench_run(ctx, &row, run_blend, &c);
        memcpy(reference, c.out.pixels, c.out_bytes);
        row.candidate = "scalar";
        bench_run(ctx, &row, run_blend_scalar, &c);
        bench_check(ctx, memcmp(reference, c.out.pixels, c.out_bytes) == 0,
                    "blend: libtbn and the scalar reference agree bit for bit");
    }
    bench_free(c.in.pixels);
    bench_free(c.detail.pixels);
    bench_free(c.out.pixels);
    bench_free(reference);
}
