/* Tests of displacement (tbn_displace, tbn_displace_mesh) and of the
 * bilinear height sampler it reads (tbn_sample_bilinear). */
#include <config.h>

#include <float.h>

#include "testutil.h"
#include "fixtures.h"
#include "displace_internal.h"

START_TEST(displace_by_hand)
{
    const float p[3] = { 1, 2, 3 }, n[3] = { 0, 0, 2 }, n2[3] = { 3, 0, 4 };
    float out[3];
    tbn_displace(p, n, 0.75f, 2, 0.5f, out);   /* 2 (0.75 - 0.5) = 0.5 along z */
    ASSERT_VEC3_NEAR(out, 1, 2, 3.5, 0);
    tbn_displace(p, n2, 0, 5, 0.5f, out);      /* -2.5 along (0.6, 0, 0.8) */
    ASSERT_VEC3_NEAR(out, -0.5, 2, 1, 1e-6);
    tbn_displace(p, n, 0.5f, 100, 0.5f, out);  /* at the midlevel: stays */
    ASSERT_VEC3_NEAR(out, 1, 2, 3, 0);
}
END_TEST

/* A 4 x 2 R32F map with distinct texels:
 *   row 0: 0 1 2 3
 *   row 1: 4 5 6 7 */
static float grid[8] = { 0, 1, 2, 3, 4, 5, 6, 7 };
static tbn_image grid_image(void)
{
    tbn_image im = { grid, 4, 2, 0, TBN_FORMAT_R32F };
    return im;
}

START_TEST(bilinear_centres_and_midpoints)
{
    tbn_image im = grid_image();
    int i, j;
    for (j = 0; j < 2; j++)
        for (i = 0; i < 4; i++)
            ASSERT_NEAR(tbn_sample_bilinear(&im, (i + 0.5f) / 4, (j + 0.5f) / 2, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP),
                        4 * j + i, 0);
    /* Between centres 1 and 2 on row 0 (u = 0.5): 1.5; between rows at u of
     * texel 1: (1 + 5)/2; the middle of the map: (1 + 2 + 5 + 6)/4 = 3.5. */
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0.5f, 0.25f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 1.5, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0.375f, 0.5f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 3, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0.5f, 0.5f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 3.5, 1e-6);
    /* A quarter of the way from centre 0 to centre 1 (x = 0.25 texel): 0.25. */
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0.1875f, 0.25f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 0.25, 1e-6);
}
END_TEST

START_TEST(bilinear_wraps)
{
    tbn_image im = grid_image();
    /* u = 0 is half a texel left of centre 0: taps -1 and 0, weight 1/2 each.
     *   clamp: -1 -> 0, (0 + 0)/2 = 0; repeat: -1 -> 3, (3 + 0)/2 = 1.5;
     *   mirror: -1 -> 0, 0. */
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0, 0.25f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 0, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0, 0.25f, TBN_WRAP_REPEAT, TBN_WRAP_CLAMP), 1.5, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0, 0.25f, TBN_WRAP_MIRROR, TBN_WRAP_CLAMP), 0, 1e-6);
    /* u = 1.125: x = 4.0, taps 4 and 5 with weight 0 for 5.
     *   clamp: 3; repeat: 4 -> 0; mirror: 4 -> 3. */
    ASSERT_NEAR(tbn_sample_bilinear(&im, 1.125f, 0.25f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 3, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 1.125f, 0.25f, TBN_WRAP_REPEAT, TBN_WRAP_CLAMP), 0, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 1.125f, 0.25f, TBN_WRAP_MIRROR, TBN_WRAP_CLAMP), 3, 1e-6);
    /* u = 1.375: x = 5, tap 5: clamp 3, repeat 5 -> 1, mirror 5 -> 2. */
    ASSERT_NEAR(tbn_sample_bilinear(&im, 1.375f, 0.25f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 3, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 1.375f, 0.25f, TBN_WRAP_REPEAT, TBN_WRAP_CLAMP), 1, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 1.375f, 0.25f, TBN_WRAP_MIRROR, TBN_WRAP_CLAMP), 2, 1e-6);
    /* u = -0.125: x = -1, tap -1 -> clamp 0, repeat 3, mirror 0; u = -0.375:
     * x = -2, tap -2 -> clamp 0, repeat 2, mirror 1. */
    ASSERT_NEAR(tbn_sample_bilinear(&im, -0.125f, 0.25f, TBN_WRAP_REPEAT, TBN_WRAP_CLAMP), 3, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, -0.375f, 0.25f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 0, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, -0.375f, 0.25f, TBN_WRAP_REPEAT, TBN_WRAP_CLAMP), 2, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, -0.375f, 0.25f, TBN_WRAP_MIRROR, TBN_WRAP_CLAMP), 1, 1e-6);
    /* v = 0 at u of texel 2: rows -1 and 0, half each. clamp: 2; repeat: row
     * -1 -> 1, (6 + 2)/2 = 4; mirror: 2. v = 1: rows 1 and 2: clamp 6, repeat
     * (6 + 2)/2 = 4, mirror 6. */
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0.625f, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 2, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0.625f, 0, TBN_WRAP_CLAMP, TBN_WRAP_REPEAT), 4, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0.625f, 0, TBN_WRAP_CLAMP, TBN_WRAP_MIRROR), 2, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0.625f, 1, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 6, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0.625f, 1, TBN_WRAP_CLAMP, TBN_WRAP_REPEAT), 4, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0.625f, 1, TBN_WRAP_CLAMP, TBN_WRAP_MIRROR), 6, 1e-6);
    /* The corner (0, 0) under repeat on both axes: texels (3, 1), (0, 1), (3, 0),
     * (0, 0) a quarter each: (7 + 4 + 3 + 0)/4 = 3.5. */
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0, 0, TBN_WRAP_REPEAT, TBN_WRAP_REPEAT), 3.5, 1e-6);
}
END_TEST

START_TEST(bilinear_integer_formats)
{
    /* 2 x 1 maps holding 0.2 and 0.6 of full scale: 51/255, 153/255 and
     * 13107/65535, 39321/65535. Midpoint 0.4. A row stride with padding. */
    unsigned char r8[2 * 5] = { 51, 153, 9, 9, 9, 153, 51, 9, 9, 9 };
    uint16_t r16[2] = { 13107, 39321 };
    tbn_image a = { r8, 2, 2, 5, TBN_FORMAT_R8 };
    tbn_image b = { r16, 2, 1, 0, TBN_FORMAT_R16 };
    ASSERT_NEAR(tbn_sample_bilinear(&a, 0.25f, 0.25f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 0.2, 1e-7);
    ASSERT_NEAR(tbn_sample_bilinear(&a, 0.75f, 0.25f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 0.6, 1e-7);
    ASSERT_NEAR(tbn_sample_bilinear(&a, 0.5f, 0.25f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 0.4, 1e-7);
    ASSERT_NEAR(tbn_sample_bilinear(&a, 0.25f, 0.75f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 0.6, 1e-7);
    ASSERT_NEAR(tbn_sample_bilinear(&a, 0.5f, 0.5f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 0.4, 1e-7);
    ASSERT_NEAR(tbn_sample_bilinear(&b, 0.25f, 0.5f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 0.2, 1e-7);
    ASSERT_NEAR(tbn_sample_bilinear(&b, 0.75f, 0.5f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 0.6, 1e-7);
    ASSERT_NEAR(tbn_sample_bilinear(&b, 0.5f, 0.9f, TBN_WRAP_CLAMP, TBN_WRAP_REPEAT), 0.4, 1e-7);
    ASSERT_NEAR(tbn_sample_bilinear(&b, 0, 0.5f, TBN_WRAP_REPEAT, TBN_WRAP_CLAMP), 0.4, 1e-7);
}
END_TEST

START_TEST(displaced_sphere_is_a_sphere)
{
    /* Radius 2, normals 2 P^ (not unit), constant maps: the result is a sphere
     * of radius 2 + scale (h - midlevel). */
    static float pos[3 * SPHERE_N], nrm[3 * SPHERE_N], uv[2 * SPHERE_N], out[3 * SPHERE_N];
    unsigned char r8[9];
    uint16_t r16[6];
    float r32[4] = { -0.25f, -0.25f, -0.25f, -0.25f };
    tbn_image maps[3] = { { r8, 3, 3, 0, TBN_FORMAT_R8 }, { r16, 3, 2, 0, TBN_FORMAT_R16 },
                          { r32, 2, 2, 0, TBN_FORMAT_R32F } };
    const double expect_h[3] = { 1.0, 0.2, -0.25 };
    const float scales[2] = { 0.5f, -1.5f }, mids[2] = { 0.5f, 0 };
    tbn_mesh mesh = { pos, 0, nrm, 0, uv, 0, SPHERE_N, NULL, 0 };
    int m, s, k;
    memset(r8, 255, sizeof r8);
    for (k = 0; k < 6; k++)
        r16[k] = 13107;
    sphere(2.0, pos, nrm, NULL, uv, NULL);
    for (m = 0; m < 3; m++) {
        for (s = 0; s < 2; s++) {
            double r = 2 + (double)scales[s] * (expect_h[m] - (double)mids[s]);
            ASSERT_STATUS(tbn_displace_mesh(&mesh, &maps[m], scales[s], mids[s], TBN_WRAP_REPEAT, TBN_WRAP_CLAMP,
                                            out), TBN_OK);
            for (k = 0; k < SPHERE_N; k++) {
                ASSERT_NEAR(len3(out + 3 * k), r, 2e-6);
                /* Still on the ray through the vertex. */
                ASSERT_NEAR(dot3(out + 3 * k, pos + 3 * k), r * 2, 1e-5);
            }
        }
    }
}
END_TEST

START_TEST(displace_mesh_samples_at_uv)
{
    /* Each vertex moves by its own bilinear sample: compare with the single-point
     * functions, in place too. */
    enum { N = 200 };
    static float pos[3 * N], nrm[3 * N], uv[2 * N], out[3 * N];
    tbn_image im = grid_image();
    tbn_mesh mesh = { pos, 0, nrm, 0, uv, 0, N, NULL, 0 };
    uint64_t rng = 3;
    int i, k;
    for (i = 0; i < N; i++) {
        for (k = 0; k < 3; k++) {
            pos[3 * i + k] = (float)(test_rand_unit(&rng) - 0.5);
            nrm[3 * i + k] = (float)(test_rand_unit(&rng) - 0.5);
        }
        uv[2 * i] = (float)(3 * test_rand_unit(&rng) - 1);
        uv[2 * i + 1] = (float)(3 * test_rand_unit(&rng) - 1);
    }
    ASSERT_STATUS(tbn_displace_mesh(&mesh, &im, 0.1f, 2, TBN_WRAP_MIRROR, TBN_WRAP_REPEAT, out), TBN_OK);
    for (i = 0; i < N; i++) {
        float h = tbn_sample_bilinear(&im, uv[2 * i], uv[2 * i + 1], TBN_WRAP_MIRROR, TBN_WRAP_REPEAT), e[3];
        tbn_displace(pos + 3 * i, nrm + 3 * i, h, 0.1f, 2, e);
        ASSERT_VEC3_NEAR(out + 3 * i, e[0], e[1], e[2], 1e-6);
    }
    ASSERT_STATUS(tbn_displace_mesh(&mesh, &im, 0.1f, 2, TBN_WRAP_MIRROR, TBN_WRAP_REPEAT, pos), TBN_OK);
    for (i = 0; i < 3 * N; i++)
        ck_assert(pos[i] == out[i]);
}
END_TEST

/* The float spacing at |x|. */
static double ulp(double x)
{
    int e;
    frexp(fabs(x) > 1e-30 ? x : 1e-30, &e);
    return ldexp(1.0, e - 24);
}

static const tbn_format map_formats[3] = { TBN_FORMAT_R8, TBN_FORMAT_R16, TBN_FORMAT_R32F };

static const uint32_t map_widths[3] = { 4, 37, 256 };

START_TEST(displace_kernel_matches_scalar)
{
    /* Every format, wrap pair and a few map widths (4: the R8 window at its
     * narrowest), UVs in [-1, 2] so that many lanes wrap, packed and
     * interleaved vertices, non-unit and some zero normals. Each kernel
     * level this build and CPU have against the reference, within the bound
     * of displace_internal.h, in place too. */
    enum { N = 517 };
    struct vertex { float p[3]; float n[3]; float uv[2]; };
    static struct vertex iv[N];
    static float pos[3 * N], nrm[3 * N], uv[2 * N], fast[3 * N], ref[3 * N];
    static unsigned char pixels[256 * 9 * 4 + 64];
    uint64_t rng = (uint64_t)_i + 1;
    tbn_format format = map_formats[_i % 3];
    uint32_t width = map_widths[(_i / 3) % 3], height = 9;
    tbn_wrap wu = (tbn_wrap)((_i / 9) % 3), wv = (tbn_wrap)((_i / 27) % 3);
    size_t bpp = format == TBN_FORMAT_R8 ? 1 : format == TBN_FORMAT_R16 ? 2 : 4, row = width * bpp + 3, j;
    tbn_image im = { pixels, width, height, row, format };
    tbni_height_map map;
    tbni_mesh m;
    double max_tap = 1.0, scale = 0.75;
    int i, k, layout, level;
    for (j = 0; j < height; j++) {
        size_t x;
        for (x = 0; x < width; x++) {
            unsigned char *t = pixels + j * row + x * bpp;
            if (format == TBN_FORMAT_R8) {
                *t = (unsigned char)(test_rand_next(&rng) >> 56);
            } else if (format == TBN_FORMAT_R16) {
                uint16_t c = (uint16_t)(test_rand_next(&rng) >> 48);
                memcpy(t, &c, 2);
            } else {
                float f = (float)(8 * test_rand_unit(&rng) - 4);
                memcpy(t, &f, 4);
            }
        }
    }
    if (format == TBN_FORMAT_R32F)
        max_tap = 4;
    for (i = 0; i < N; i++) {
        for (k = 0; k < 3; k++) {
            pos[3 * i + k] = (float)(10 * test_rand_unit(&rng) - 5);
            nrm[3 * i + k] = (float)(3 * test_rand_unit(&rng) - 1.5);
        }
        if (i % 29 == 0)
            set3(nrm + 3 * i, 0, 0, 0);
        uv[2 * i] = (float)(3 * test_rand_unit(&rng) - 1);
        uv[2 * i + 1] = (float)(3 * test_rand_unit(&rng) - 1);
        memcpy(iv[i].p, pos + 3 * i, sizeof iv[i].p);
        memcpy(iv[i].n, nrm + 3 * i, sizeof iv[i].n);
        memcpy(iv[i].uv, uv + 2 * i, sizeof iv[i].uv);
    }
    ASSERT_STATUS(tbni_height_map_check(&im, wu, wv, &map), TBN_OK);
    for (layout = 0; layout < 2; layout++) {
        tbn_mesh packed = { pos, 0, nrm, 0, uv, 0, N, NULL, 0 };
        tbn_mesh inter = { iv[0].p, sizeof iv[0], iv[0].n, sizeof iv[0], iv[0].uv, sizeof iv[0], N, NULL, 0 };
        ASSERT_STATUS(tbni_mesh_check_vertices(layout ? &inter : &packed,
                                               TBNI_NEED_POSITIONS | TBNI_NEED_NORMALS | TBNI_NEED_TEXCOORDS, &m),
                      TBN_OK);
        tbni_displace_mesh_at(TBNI_LEVEL_SCALAR, &m, &map, (float)scale, 0.5f, ref, 0, N);
        for (level = TBNI_LEVEL_SSE2; level <= TBNI_LEVEL_BEST; level++) {
            if ((int)tbni_level_have((tbni_level)level) != level)
                continue;
            tbni_displace_mesh_at((tbni_level)level, &m, &map, (float)scale, 0.5f, fast, 0, N);
            if (layout == 0) {
                /* In place, with fallback lanes among the kernel's: the same result. */
                static float again[3 * N];
                tbn_mesh in_place = packed;
                tbni_mesh mi;
                memcpy(again, pos, sizeof again);
                in_place.positions = again;
                ASSERT_STATUS(tbni_mesh_check_vertices(&in_place, TBNI_NEED_POSITIONS | TBNI_NEED_NORMALS |
                                                       TBNI_NEED_TEXCOORDS, &mi), TBN_OK);
                tbni_displace_mesh_at((tbni_level)level, &mi, &map, (float)scale, 0.5f, again, 0, N);
                for (i = 0; i < 3 * N; i++)
                    ck_assert(again[i] == fast[i]);
            }
            for (i = 0; i < N; i++) {
                double offset = scale * (max_tap + 0.5);
                for (k = 0; k < 3; k++)
                    ASSERT_NEAR(fast[3 * i + k], ref[3 * i + k],
                                4 * ulp(max_tap) * scale + 2 * ulp(fabs((double)pos[3 * i + k]) + offset));
            }
        }
    }
}
END_TEST

START_TEST(displace_thin_maps_stay_in_bounds)
{
    /* Maps one texel wide or high, in buffers of exactly their size (so a
     * read past them shows under valgrind or ASan): enough vertices for the
     * kernel, compared with the scalar reference. */
    enum { N = 40 };
    static const uint32_t sizes[4][2] = { { 1, 1 }, { 5, 1 }, { 1, 6 }, { 3, 2 } };
    static float pos[3 * N], nrm[3 * N], uv[2 * N], fast[3 * N], ref[3 * N];
    tbn_mesh mesh = { pos, 0, nrm, 0, uv, 0, N, NULL, 0 };
    uint64_t rng = 77;
    int i, f, z, k;
    for (i = 0; i < N; i++) {
        set3(pos + 3 * i, i, 0, 0);
        set3(nrm + 3 * i, 0, 0, 1);
        uv[2 * i] = (float)test_rand_unit(&rng);
        uv[2 * i + 1] = (float)test_rand_unit(&rng);
    }
    for (f = 0; f < 3; f++) {
        for (z = 0; z < 4; z++) {
            size_t bpp = f == 0 ? 1 : f == 1 ? 2 : 4, bytes = sizes[z][0] * sizes[z][1] * bpp;
            unsigned char *px = (unsigned char *)malloc(bytes);
            tbn_image im = { px, sizes[z][0], sizes[z][1], 0, map_formats[f] };
            tbni_height_map map;
            tbni_mesh m;
            for (k = 0; k < (int)bytes; k++)
                px[k] = (unsigned char)(f == 2 ? (k % 4 == 3 ? 0x3f : 0) : 17 * k + 1);  /* R32F: 0.5 .. 0.75 */
            ASSERT_STATUS(tbni_height_map_check(&im, TBN_WRAP_REPEAT, TBN_WRAP_MIRROR, &map), TBN_OK);
            ASSERT_STATUS(tbni_mesh_check_vertices(&mesh, TBNI_NEED_POSITIONS | TBNI_NEED_NORMALS |
                                                   TBNI_NEED_TEXCOORDS, &m), TBN_OK);
            ASSERT_STATUS(tbn_displace_mesh(&mesh, &im, 1, 0, TBN_WRAP_REPEAT, TBN_WRAP_MIRROR, fast), TBN_OK);
            tbni_displace_mesh_at(TBNI_LEVEL_SCALAR, &m, &map, 1, 0, ref, 0, N);
            for (k = 0; k < 3 * N; k++)
                ASSERT_NEAR(fast[k], ref[k], 1e-6);
            free(px);
        }
    }
}
END_TEST

/* Each displacement path alone (the reference and each kernel level) with
 * its arrays at byte offsets 1, 2 and 3 gives the bits it gives on aligned
 * arrays; under UBSan this proves that no path dereferences a misaligned
 * pointer. */
START_TEST(displace_takes_unaligned_arrays)
{
    static shifted_vertices aligned, shifted;
    static unsigned char out_block[2][3 * UNALIGNED_N * sizeof(float) + 4], pixels[2][16 * 16 * 4 + 4];
    float *want = (float *)(void *)out_block[0];
    uint64_t rng = 5;
    size_t i;
    int off, f, level;
    shifted_build(&aligned, 0, 5);
    for (i = 0; i < sizeof pixels[0]; i++)
        pixels[0][i] = (unsigned char)(test_rand_next(&rng) >> 56);
    for (off = 1; off <= 3; off++) {
        float *out = (float *)(void *)(out_block[1] + off);
        shifted_build(&shifted, off, 5);
        memcpy(pixels[1] + off, pixels[0], sizeof pixels[0] - 4);
        for (f = 0; f < 3; f++)
            for (level = TBNI_LEVEL_SCALAR; level <= TBNI_LEVEL_BEST; level++) {
                static const tbn_format formats[3] = { TBN_FORMAT_R8, TBN_FORMAT_R16, TBN_FORMAT_R32F };
                tbn_image a = { pixels[0], 16, 16, 0, formats[f] }, s = { pixels[1] + off, 16, 16, 0, formats[f] };
                tbni_height_map am, sm;
                a.width = s.width = f == 2 ? 12 : 16;
                ASSERT_STATUS(tbni_height_map_check(&a, TBN_WRAP_REPEAT, TBN_WRAP_MIRROR, &am), TBN_OK);
                ASSERT_STATUS(tbni_height_map_check(&s, TBN_WRAP_REPEAT, TBN_WRAP_MIRROR, &sm), TBN_OK);
                tbni_displace_mesh_at((tbni_level)level, &aligned.m, &am, 0.3f, 0.5f, want, 0, UNALIGNED_N);
                tbni_displace_mesh_at((tbni_level)level, &shifted.m, &sm, 0.3f, 0.5f, out, 0, UNALIGNED_N);
                ck_assert_msg(memcmp(out, want, 3 * UNALIGNED_N * sizeof(float)) == 0,
                              "displace level %d, format %d, offset %d", level, f, off);
            }
    }
}
END_TEST

/* ---- Limits ---- */

START_TEST(displace_non_finite_and_zero)
{
    const float p[3] = { 1, 2, 3 }, n[3] = { 0, 0, 1 }, zero[3] = { 0, 0, 0 }, nan3[3] = { 0, NAN, 1 };
    const float pnan[3] = { NAN, 2, 3 };
    float out[3];
    tbn_displace(p, zero, 1, 1, 0, out);
    ASSERT_VEC3_NEAR(out, 1, 2, 3, 0);
    tbn_displace(p, nan3, 1, 1, 0, out);
    ASSERT_VEC3_NEAR(out, 1, 2, 3, 0);
    tbn_displace(p, n, NAN, 1, 0, out);
    ASSERT_VEC3_NEAR(out, 1, 2, 3, 0);
    tbn_displace(p, n, 1, INFINITY, 0, out);
    ASSERT_VEC3_NEAR(out, 1, 2, 3, 0);
    tbn_displace(p, n, 1, 1, -INFINITY, out);
    ASSERT_VEC3_NEAR(out, 1, 2, 3, 0);
    tbn_displace(p, n, 3e38f, 3e38f, 0, out);   /* finite in double, Inf in float */
    ck_assert(out[0] == 1 && out[1] == 2 && out[2] == INFINITY);
    tbn_displace(pnan, n, 1, 1, 0, out);
    ck_assert(isnan(out[0]) && out[1] == 2 && out[2] == 4);
}
END_TEST

START_TEST(bilinear_invalid_and_non_finite)
{
    tbn_image im = grid_image();
    tbn_image bad;
    /* 3 x 1 map for the +-Inf cases: 2^40 mod 3 = 1 and -2^40 mod 3 = 2; under
     * mirror (period 6) 2^40 mod 6 = 4 -> 6 - 1 - 4 = 1 and -2^40 -> 2 -> 2. */
    float three[3] = { 10, 20, 30 };
    tbn_image t3 = { three, 3, 1, 0, TBN_FORMAT_R32F };
    unsigned char rg[8] = { 1, 2, 3, 4, 5, 6, 7, 8 };
    ck_assert(tbn_sample_bilinear(NULL, 0.5f, 0.5f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP) == 0.0f);
    bad = im; bad.pixels = NULL;
    ck_assert(tbn_sample_bilinear(&bad, 0.5f, 0.5f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP) == 0.0f);
    bad = im; bad.width = 0;
    ck_assert(tbn_sample_bilinear(&bad, 0.5f, 0.5f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP) == 0.0f);
    bad = im; bad.row_stride = 8;  /* less than a row of 16 bytes */
    ck_assert(tbn_sample_bilinear(&bad, 0.5f, 0.5f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP) == 0.0f);
    bad.pixels = rg; bad.width = 2; bad.height = 2; bad.row_stride = 0; bad.format = TBN_FORMAT_RG8;
    ck_assert(tbn_sample_bilinear(&bad, 0.5f, 0.5f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP) == 0.0f);
    bad.format = (tbn_format)99;
    ck_assert(tbn_sample_bilinear(&bad, 0.5f, 0.5f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP) == 0.0f);
    ck_assert(tbn_sample_bilinear(&im, 0.5f, 0.5f, (tbn_wrap)3, TBN_WRAP_CLAMP) == 0.0f);
    ck_assert(tbn_sample_bilinear(&im, 0.5f, 0.5f, TBN_WRAP_CLAMP, (tbn_wrap)-1) == 0.0f);
    /* NaN coordinates are 0: (0, 0) under clamp is texel 0, under repeat 3.5. */
    ASSERT_NEAR(tbn_sample_bilinear(&im, NAN, 0.25f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 0, 0);
    ASSERT_NEAR(tbn_sample_bilinear(&im, NAN, NAN, TBN_WRAP_REPEAT, TBN_WRAP_REPEAT), 3.5, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0.375f, NAN, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 1, 0);
    /* +-Inf and huge values: edges under clamp. */
    ASSERT_NEAR(tbn_sample_bilinear(&im, INFINITY, 0.25f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 3, 0);
    ASSERT_NEAR(tbn_sample_bilinear(&im, -INFINITY, 0.25f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 0, 0);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 1e30f, INFINITY, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 7, 0);
    ASSERT_NEAR(tbn_sample_bilinear(&im, -FLT_MAX, -INFINITY, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 0, 0);
    ASSERT_NEAR(tbn_sample_bilinear(&t3, INFINITY, 0.5f, TBN_WRAP_REPEAT, TBN_WRAP_CLAMP), 20, 0);
    ASSERT_NEAR(tbn_sample_bilinear(&t3, -INFINITY, 0.5f, TBN_WRAP_REPEAT, TBN_WRAP_CLAMP), 30, 0);
    ASSERT_NEAR(tbn_sample_bilinear(&t3, INFINITY, 0.5f, TBN_WRAP_MIRROR, TBN_WRAP_CLAMP), 20, 0);
    ASSERT_NEAR(tbn_sample_bilinear(&t3, -INFINITY, 0.5f, TBN_WRAP_MIRROR, TBN_WRAP_CLAMP), 30, 0);
    ck_assert(isfinite(tbn_sample_bilinear(&t3, 1e30f, -1e30f, TBN_WRAP_MIRROR, TBN_WRAP_REPEAT)));
}
END_TEST

START_TEST(displace_mesh_validation)
{
    const float pos[6] = { 0, 0, 0, 1, 0, 0 }, nrm[6] = { 0, 0, 1, 0, 0, 1 }, uv[4] = { 0, 0, 1, 1 };
    const uint32_t bogus[1] = { 1000 };
    tbn_mesh mesh = { pos, 0, nrm, 0, uv, 0, 2, NULL, 0 }, bad;
    tbn_image im = grid_image(), badim;
    unsigned char rg[8] = { 0 };
    unsigned char *out = guard_alloc(6 * sizeof(float));
    float *o = (float *)out;
    ASSERT_STATUS(tbn_displace_mesh(NULL, &im, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, o), TBN_E_NULL);
    ASSERT_STATUS(tbn_displace_mesh(&mesh, NULL, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, o), TBN_E_NULL);
    ASSERT_STATUS(tbn_displace_mesh(&mesh, &im, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, NULL), TBN_E_NULL);
    bad = mesh; bad.positions = NULL;
    ASSERT_STATUS(tbn_displace_mesh(&bad, &im, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, o), TBN_E_NULL);
    bad = mesh; bad.normals = NULL;
    ASSERT_STATUS(tbn_displace_mesh(&bad, &im, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, o), TBN_E_NULL);
    bad = mesh; bad.texcoords = NULL;
    ASSERT_STATUS(tbn_displace_mesh(&bad, &im, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, o), TBN_E_NULL);
    bad = mesh; bad.texcoords_stride = 4;
    ASSERT_STATUS(tbn_displace_mesh(&bad, &im, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, o), TBN_E_RANGE);
    badim = im; badim.pixels = NULL;
    ASSERT_STATUS(tbn_displace_mesh(&mesh, &badim, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, o), TBN_E_NULL);
    badim = im; badim.height = 0;
    ASSERT_STATUS(tbn_displace_mesh(&mesh, &badim, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, o), TBN_E_RANGE);
    badim.pixels = rg; badim.width = 2; badim.height = 2; badim.format = TBN_FORMAT_RG8;
    ASSERT_STATUS(tbn_displace_mesh(&mesh, &badim, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, o), TBN_E_FORMAT);
    badim.format = (tbn_format)42;
    ASSERT_STATUS(tbn_displace_mesh(&mesh, &badim, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, o), TBN_E_FORMAT);
    ASSERT_STATUS(tbn_displace_mesh(&mesh, &im, 1, 0, (tbn_wrap)3, TBN_WRAP_CLAMP, o), TBN_E_RANGE);
    ASSERT_STATUS(tbn_displace_mesh(&mesh, &im, 1, 0, TBN_WRAP_CLAMP, (tbn_wrap)7, o), TBN_E_RANGE);
    ASSERT_STATUS(tbn_displace_mesh(&mesh, &im, NAN, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, o), TBN_E_RANGE);
    ASSERT_STATUS(tbn_displace_mesh(&mesh, &im, 1, INFINITY, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, o), TBN_E_RANGE);
    ck_assert(guard_untouched(out, 6 * sizeof(float)));
    /* Indices are ignored, even invalid ones, and any vertex count works. */
    bad = mesh; bad.indices = bogus; bad.index_count = 1;
    ASSERT_STATUS(tbn_displace_mesh(&bad, &im, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, o), TBN_OK);
    ASSERT_VEC3_NEAR(o, 0, 0, 0, 0);       /* texel 0 holds 0 */
    ASSERT_VEC3_NEAR(o + 3, 1, 0, 7, 0);   /* (1, 1) clamps to texel 7 */
    ck_assert(guard_intact(out, 6 * sizeof(float)));
    guard_free(out);
}
END_TEST

START_TEST(displace_mesh_nan_vertices)
{
    /* A NaN texel, a zero normal and a NaN UV: the first two stay, the NaN UV
     * reads (0, 0). */
    float map[2] = { NAN, 1 };
    tbn_image im = { map, 2, 1, 0, TBN_FORMAT_R32F };
    const float pos[9] = { 1, 1, 1, 2, 2, 2, 3, 3, 3 }, nrm[9] = { 0, 0, 1, 0, 0, 0, 0, 0, 1 };
    const float uv[6] = { 0.25f, 0.5f, 0.75f, 0.5f, NAN, 0.5f };
    tbn_mesh mesh = { pos, 0, nrm, 0, uv, 0, 3, NULL, 0 };
    float out[9];
    ASSERT_STATUS(tbn_displace_mesh(&mesh, &im, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, out), TBN_OK);
    ASSERT_VEC3_NEAR(out, 1, 1, 1, 0);
    ASSERT_VEC3_NEAR(out + 3, 2, 2, 2, 0);
    /* u = 0 under clamp: texel 0 (NaN): stays too. With a finite texel 0 it moves. */
    ASSERT_VEC3_NEAR(out + 6, 3, 3, 3, 0);
    map[0] = 0.5f;
    ASSERT_STATUS(tbn_displace_mesh(&mesh, &im, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, out), TBN_OK);
    ASSERT_VEC3_NEAR(out, 1, 1, 1.5, 0);
    ASSERT_VEC3_NEAR(out + 6, 3, 3, 3.5, 0);
}
END_TEST

static Suite *displace_suite(void)
{
    Suite *s = suite_create("displace");
    TCase *core = tcase_create("core");
    TCase *limits = tcase_create("limits");
    tcase_set_timeout(core, 30);
    tcase_add_test(core, displace_by_hand);
    tcase_add_test(core, bilinear_centres_and_midpoints);
    tcase_add_test(core, bilinear_wraps);
    tcase_add_test(core, bilinear_integer_formats);
    tcase_add_test(core, displaced_sphere_is_a_sphere);
    tcase_add_test(core, displace_mesh_samples_at_uv);
    tcase_add_loop_test(core, displace_kernel_matches_scalar, 0, 81);
    tcase_add_test(core, displace_takes_unaligned_arrays);
    tcase_add_test(limits, displace_thin_maps_stay_in_bounds);
    tcase_add_test(limits, displace_non_finite_and_zero);
    tcase_add_test(limits, bilinear_invalid_and_non_finite);
    tcase_add_test(limits, displace_mesh_validation);
    tcase_add_test(limits, displace_mesh_nan_vertices);
    suite_add_tcase(s, core);
    suite_add_tcase(s, limits);
    return s;
}

int main(void)
{
    return test_run_suite(displace_suite());
}
