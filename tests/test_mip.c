/* Normal-map mip levels and blends: tbn_normal_mip against a double-precision
 * box filter written here, the kernels against the scalar reference, the
 * blends against their formulas, and hostile input. */
/* gcc 12's basic-block (SLP) vectorizer at -O3 changes this file's double
 * reference values of the blend formulas by up to 3 float ulps on some inputs
 * (the library's own results were checked equal to the formula on those
 * inputs, in every build). The reference must be the plain arithmetic, so
 * this file keeps that pass off. */
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("no-tree-slp-vectorize")
#endif
#include "testutil.h"

#include "mip_internal.h"
#include "blend_internal.h"

static const tbn_format normal_formats[] = { TBN_FORMAT_RG8, TBN_FORMAT_RG16, TBN_FORMAT_RGB8, TBN_FORMAT_RGBA8,
                                             TBN_FORMAT_RGB16, TBN_FORMAT_RGBA16, TBN_FORMAT_RGB32F };
#define NFORMATS ((int)(sizeof normal_formats / sizeof normal_formats[0]))

static size_t bytes_of(tbn_format f)
{
    switch (f) {
    case TBN_FORMAT_R8: return 1;
    case TBN_FORMAT_R16: case TBN_FORMAT_RG8: return 2;
    case TBN_FORMAT_R32F: case TBN_FORMAT_RG16: case TBN_FORMAT_RGBA8: return 4;
    case TBN_FORMAT_RGB8: return 3;
    case TBN_FORMAT_RGB16: return 6;
    case TBN_FORMAT_RGBA16: return 8;
    default: return 12;
    }
}

static int channels_of(tbn_format f)
{
    return f == TBN_FORMAT_RG8 || f == TBN_FORMAT_RG16 ? 2 : 3;
}

static double max_of(tbn_format f)
{
    switch (f) {
    case TBN_FORMAT_RG8: case TBN_FORMAT_RGB8: case TBN_FORMAT_RGBA8: case TBN_FORMAT_R8: return 255.0;
    case TBN_FORMAT_RG16: case TBN_FORMAT_RGB16: case TBN_FORMAT_RGBA16: case TBN_FORMAT_R16: return 65535.0;
    default: return 0.0;
    }
}

static unsigned code_at(const unsigned char *px, tbn_format f, int k)
{
    if (max_of(f) == 255.0)
        return px[k];
    return (unsigned)px[2 * k] | (unsigned)px[2 * k + 1] << 8;
}

/* The texel as the library's convention defines it, in double. */
static void decode(const unsigned char *px, tbn_format f, double v[3])
{
    double max = max_of(f);
    int k;
    if (max == 0.0) {
        float raw[3];
        memcpy(raw, px, sizeof raw);
        for (k = 0; k < 3; k++)
            v[k] = isfinite(raw[0]) && isfinite(raw[1]) && isfinite(raw[2]) ? (double)raw[k] : 0.0;
        return;
    }
    for (k = 0; k < channels_of(f); k++)
        v[k] = 2.0 * code_at(px, f, k) / max - 1.0;
    if (channels_of(f) == 2) {
        double r = 1.0 - v[0] * v[0] - v[1] * v[1];
        v[2] = r > 0.0 ? sqrt(r) : 0.0;
    }
}

/* |stored - ideal| in codes (unorm) or in value (RGB32F), the worst component. */
static double texel_error(const unsigned char *px, tbn_format f, const double n[3])
{
    double max = max_of(f), worst = 0.0;
    int k;
    for (k = 0; k < channels_of(f); k++) {
        double e;
        if (max == 0.0) {
            float raw[3];
            memcpy(raw, px, sizeof raw);
            e = fabs((double)raw[k] - n[k]);
        } else {
            e = fabs((double)code_at(px, f, k) - (0.5 * n[k] + 0.5) * max);
        }
        if (e > worst)
            worst = e;
    }
    return worst;
}

/* The allowed error: half a code (rounding) and a little slack for float
 * rounding (the stored vector is rounded to float before quantising). */
static double texel_tolerance(tbn_format f)
{
    double max = max_of(f);
    return max == 0.0 ? 1e-6 : 0.5 + 4e-7 * max;
}

static void fill_random(unsigned char *p, size_t bytes, tbn_format f, uint64_t *rng)
{
    size_t i;
    if (f == TBN_FORMAT_RGB32F) {
        for (i = 0; i + 12 <= bytes; i += 12) {
            float v[3];
            v[0] = (float)(2.0 * test_rand_unit(rng) - 1.0);
            v[1] = (float)(2.0 * test_rand_unit(rng) - 1.0);
            v[2] = (float)test_rand_unit(rng);
            memcpy(p + i, v, sizeof v);
        }
        return;
    }
    for (i = 0; i < bytes; i++)
        p[i] = (unsigned char)test_rand_next(rng);
}

/* The reference mip: real-interval overlaps in double. */
static void reference_mip(const tbn_image *in, uint32_t ox, uint32_t oy, double n[3], double *len)
{
    uint32_t ow = in->width > 1 ? in->width / 2 : 1, oh = in->height > 1 ? in->height / 2 : 1;
    double x0 = (double)ox * in->width / ow, x1 = (double)(ox + 1) * in->width / ow;
    double y0 = (double)oy * in->height / oh, y1 = (double)(oy + 1) * in->height / oh;
    double acc[3] = { 0, 0, 0 }, total = 0, l;
    size_t stride = in->row_stride ? in->row_stride : in->width * bytes_of(in->format);
    uint32_t i, j;
    int k;
    for (j = 0; j < in->height; j++) {
        double wy = fmin(j + 1.0, y1) - fmax((double)j, y0);
        if (wy <= 0)
            continue;
        for (i = 0; i < in->width; i++) {
            double wx = fmin(i + 1.0, x1) - fmax((double)i, x0), v[3];
            if (wx <= 0)
                continue;
            decode((const unsigned char *)in->pixels + j * stride + i * bytes_of(in->format), in->format, v);
            for (k = 0; k < 3; k++)
                acc[k] += wx * wy * v[k];
            total += wx * wy;
        }
    }
    for (k = 0; k < 3; k++)
        acc[k] /= total;
    l = sqrt(acc[0] * acc[0] + acc[1] * acc[1] + acc[2] * acc[2]);
    *len = l;
    if (l == 0) {
        n[0] = 0;
        n[1] = 0;
        n[2] = 1;
    } else {
        for (k = 0; k < 3; k++)
            n[k] = acc[k] / l;
    }
}

static const uint32_t sizes[][2] = { { 1, 1 }, { 1, 7 }, { 7, 1 }, { 2, 2 }, { 5, 5 }, { 5, 3 }, { 6, 4 },
                                     { 7, 9 }, { 16, 2 }, { 33, 17 }, { 3, 1 }, { 4, 11 } };
#define NSIZES ((int)(sizeof sizes / sizeof sizes[0]))

/* Every size, every input format, every output format, R32F lengths. */
START_TEST(random_maps_match_the_double_reference)
{
    int s = _i / NFORMATS, fi = _i % NFORMATS, fo;
    uint32_t w = sizes[s][0], h = sizes[s][1], ow = w > 1 ? w / 2 : 1, oh = h > 1 ? h / 2 : 1, x, y;
    uint64_t rng = 99 + (uint64_t)_i;
    tbn_image in = { NULL, w, h, 0, normal_formats[fi] };
    size_t in_bytes = (size_t)w * h * bytes_of(in.format);
    in.pixels = malloc(in_bytes);
    fill_random((unsigned char *)in.pixels, in_bytes, in.format, &rng);
    for (fo = 0; fo < NFORMATS; fo++) {
        tbn_image out = { NULL, ow, oh, 0, normal_formats[fo] };
        float *lengths = (float *)malloc((size_t)ow * oh * sizeof(float));
        tbn_image len = { lengths, ow, oh, 0, TBN_FORMAT_R32F };
        out.pixels = malloc((size_t)ow * oh * bytes_of(out.format));
        ASSERT_STATUS(tbn_normal_mip(&in, &out, &len), TBN_OK);
        for (y = 0; y < oh; y++)
            for (x = 0; x < ow; x++) {
                double n[3], l;
                size_t t = (size_t)y * ow + x;
                reference_mip(&in, x, y, n, &l);
                ck_assert_msg(texel_error((unsigned char *)out.pixels + t * bytes_of(out.format), out.format, n) <=
                                  texel_tolerance(out.format),
                              "size %ux%u, formats %d -> %d, texel %u,%u: error %g, length %g", w, h,
                              (int)in.format, (int)out.format, x, y,
                              texel_error((unsigned char *)out.pixels + t * bytes_of(out.format), out.format, n), l);
                ASSERT_NEAR(lengths[t], l, 1e-6 * (1 + l));
            }
        free(out.pixels);
        free(lengths);
    }
    free(in.pixels);
}
END_TEST

/* The documented example: a 5 x 1 row halves to 2 with weights 1, 1, 1/2 and
 * 1/2, 1, 1; R16 and R8 lengths are round(|mean| max). */
START_TEST(odd_row_weights_and_integer_lengths)
{
    float v[5][3] = { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 }, { 0, -1, 0 }, { 0.6f, 0, 0.8f } };
    float out[2][3];
    uint16_t l16[2];
    unsigned char l8[2];
    tbn_image in = { v, 5, 1, 0, TBN_FORMAT_RGB32F }, o = { out, 2, 1, 0, TBN_FORMAT_RGB32F };
    tbn_image len16 = { l16, 2, 1, 0, TBN_FORMAT_R16 }, len8 = { l8, 2, 1, 0, TBN_FORMAT_R8 };
    double m0[3] = { 1.0 / 2.5, 1.0 / 2.5, 0.5 / 2.5 }, m1[3] = { 0.6 / 2.5, -1.0 / 2.5, (0.5 + 0.8) / 2.5 };
    double l0 = sqrt(m0[0] * m0[0] + m0[1] * m0[1] + m0[2] * m0[2]);
    double l1 = sqrt(m1[0] * m1[0] + m1[1] * m1[1] + m1[2] * m1[2]);
    ASSERT_STATUS(tbn_normal_mip(&in, &o, &len16), TBN_OK);
    ASSERT_VEC3_NEAR(out[0], m0[0] / l0, m0[1] / l0, m0[2] / l0, 1e-7);
    ASSERT_VEC3_NEAR(out[1], m1[0] / l1, m1[1] / l1, m1[2] / l1, 1e-7);
    ck_assert_uint_eq(l16[0], (unsigned)floor(l0 * 65535 + 0.5));
    ck_assert_uint_eq(l16[1], (unsigned)floor(l1 * 65535 + 0.5));
    ASSERT_STATUS(tbn_normal_mip(&in, &o, &len8), TBN_OK);
    ck_assert_uint_eq(l8[0], (unsigned)floor(l0 * 255 + 0.5));
    ck_assert_uint_eq(l8[1], (unsigned)floor(l1 * 255 + 0.5));
}
END_TEST

/* A constant map gives a constant level: the normalised decoded texel, length
 * its decoded length. */
START_TEST(constant_map_stays_constant)
{
    tbn_format f = normal_formats[_i];
    uint32_t w = 9, h = 6, ow = 4, oh = 3, t;
    size_t b = bytes_of(f);
    unsigned char texel[12], *in_px = (unsigned char *)malloc(w * h * b), *out_px = (unsigned char *)malloc(ow * oh * b);
    float n[3] = { 0.36f, -0.48f, 0.8f }, lengths[12];
    double d[3], l;
    tbn_image in = { in_px, w, h, 0, f }, out = { out_px, ow, oh, 0, f }, len = { lengths, ow, oh, 0, TBN_FORMAT_R32F };
    if (f == TBN_FORMAT_RGB32F) {
        memcpy(texel, n, sizeof n);
    } else {
        int k;
        for (k = 0; k < channels_of(f); k++) {
            unsigned c = (unsigned)floor((0.5 * (double)n[k] + 0.5) * max_of(f) + 0.5);
            if (max_of(f) == 255.0) {
                texel[k] = (unsigned char)c;
            } else {
                texel[2 * k] = (unsigned char)c;
                texel[2 * k + 1] = (unsigned char)(c >> 8);
            }
        }
        if (f == TBN_FORMAT_RGBA8)
            texel[3] = 255;
        if (f == TBN_FORMAT_RGBA16)
            texel[6] = texel[7] = 255;
    }
    for (t = 0; t < w * h; t++)
        memcpy(in_px + t * b, texel, b);
    decode(texel, f, d);
    l = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    ASSERT_STATUS(tbn_normal_mip(&in, &out, &len), TBN_OK);
    for (t = 0; t < ow * oh; t++) {
        double u[3] = { d[0] / l, d[1] / l, d[2] / l };
        ck_assert(memcmp(out_px + t * b, out_px, b) == 0);
        ck_assert(texel_error(out_px + t * b, f, u) <= texel_tolerance(f));
        ASSERT_NEAR(lengths[t], l, 1e-6);
    }
    if (f == TBN_FORMAT_RGB32F)
        ck_assert(memcmp(out_px, n, sizeof n) == 0 || texel_error(out_px, f, d) <= 1.2e-7);
    free(in_px);
    free(out_px);
}
END_TEST

/* A checker of (s, 0, c) and (-s, 0, c): every 2 x 2 mean is (0, 0, c), so
 * the level is +Z with length c exactly. */
START_TEST(checker_of_opposite_tilts)
{
    enum { N = 8 };
    float in_px[N][N][3], out_px[N / 2][N / 2][3], lengths[N / 2][N / 2];
    double angle = 0.3 + 0.2 * _i, s = sin(angle), c = cos(angle);
    tbn_image in = { in_px, N, N, 0, TBN_FORMAT_RGB32F }, out = { out_px, N / 2, N / 2, 0, TBN_FORMAT_RGB32F };
    tbn_image len = { lengths, N / 2, N / 2, 0, TBN_FORMAT_R32F };
    int x, y;
    for (y = 0; y < N; y++)
        for (x = 0; x < N; x++) {
            in_px[y][x][0] = (float)((x + y) % 2 ? -s : s);
            in_px[y][x][1] = 0.0f;
            in_px[y][x][2] = (float)c;
        }
    ASSERT_STATUS(tbn_normal_mip(&in, &out, &len), TBN_OK);
    for (y = 0; y < N / 2; y++)
        for (x = 0; x < N / 2; x++) {
            ASSERT_VEC3_NEAR(out_px[y][x], 0.0, 0.0, 1.0, 0.0);
            ASSERT_NEAR(lengths[y][x], (float)c, 0.0);
        }
}
END_TEST

/* The same in RGBA8: x codes 128 + k and 127 - k average to x = 0 exactly; y
 * code 128 and z code cz stay, so the level is normalize(0, 1/255, zc) and
 * the length |(0, 1/255, zc)|. */
START_TEST(checker_of_opposite_tilts_rgba8)
{
    enum { N = 6 };
    unsigned char in_px[N][N][4], out_px[N / 2][N / 2][4];
    uint16_t lengths[N / 2][N / 2];
    unsigned k = 10 + 20 * (unsigned)_i, cz = 255 - 8 * (unsigned)_i;
    double yv = 2.0 * 128 / 255 - 1, zv = 2.0 * cz / 255 - 1, l = sqrt(yv * yv + zv * zv);
    double n[3] = { 0, yv / l, zv / l };
    tbn_image in = { in_px, N, N, 0, TBN_FORMAT_RGBA8 }, out = { out_px, N / 2, N / 2, 0, TBN_FORMAT_RGBA8 };
    tbn_image len = { lengths, N / 2, N / 2, 0, TBN_FORMAT_R16 };
    int x, y;
    for (y = 0; y < N; y++)
        for (x = 0; x < N; x++) {
            in_px[y][x][0] = (unsigned char)((x + y) % 2 ? 127 - k : 128 + k);
            in_px[y][x][1] = 128;
            in_px[y][x][2] = (unsigned char)cz;
            in_px[y][x][3] = 255;
        }
    ASSERT_STATUS(tbn_normal_mip(&in, &out, NULL), TBN_OK);
    for (y = 0; y < N / 2; y++)
        for (x = 0; x < N / 2; x++) {
            ck_assert(texel_error(out_px[y][x], TBN_FORMAT_RGBA8, n) <= texel_tolerance(TBN_FORMAT_RGBA8));
            ck_assert_uint_eq(out_px[y][x][0], 128);
            ck_assert_uint_eq(out_px[y][x][3], 255);
        }
    ASSERT_STATUS(tbn_normal_mip(&in, &out, &len), TBN_OK);
    for (y = 0; y < N / 2; y++)
        for (x = 0; x < N / 2; x++)
            ck_assert_uint_eq(lengths[y][x], (unsigned)floor(fmin(l, 1.0) * 65535 + 0.5));
}
END_TEST

/* Vectors that cancel give +Z and length 0; so do NaN and infinite texels,
 * which count as zero. */
START_TEST(zero_mean_is_plus_z_with_length_zero)
{
    float in_px[2][4][3] = { { { 1, 0, 0 }, { -1, 0, 0 }, { NAN, 0, 1 }, { INFINITY, 0, 1 } },
                             { { 0, 1, 0 }, { 0, -1, 0 }, { 0, 0, -INFINITY }, { NAN, NAN, NAN } } };
    float out_px[2][3], lengths[2];
    unsigned char rgba[4][4] = { { 255, 0, 255, 9 }, { 0, 255, 0, 9 }, { 0, 0, 255, 9 }, { 255, 255, 0, 9 } };
    unsigned char rgba_out[4];
    tbn_image in = { in_px, 4, 2, 0, TBN_FORMAT_RGB32F }, out = { out_px, 2, 1, 0, TBN_FORMAT_RGB32F };
    tbn_image len = { lengths, 2, 1, 0, TBN_FORMAT_R32F };
    tbn_image in8 = { rgba, 2, 2, 0, TBN_FORMAT_RGBA8 }, out8 = { rgba_out, 1, 1, 0, TBN_FORMAT_RGBA8 };
    int level;
    ASSERT_STATUS(tbn_normal_mip(&in, &out, &len), TBN_OK);
    ASSERT_VEC3_NEAR(out_px[0], 0, 0, 1, 0);
    ASSERT_VEC3_NEAR(out_px[1], 0, 0, 1, 0);
    ASSERT_NEAR(lengths[0], 0, 0);
    ASSERT_NEAR(lengths[1], 0, 0);
    /* Codes that add up to 510 in every channel: a mean of exactly zero. */
    for (level = 0; level <= (int)TBNI_LEVEL_BEST; level++) {
        if ((int)tbni_level_have((tbni_level)level) != level)
            continue;
        ASSERT_STATUS(tbni_normal_mip_at((tbni_level)level, &in8, &out8, NULL), TBN_OK);
        ck_assert_uint_eq(rgba_out[0], 128);
        ck_assert_uint_eq(rgba_out[1], 128);
        ck_assert_uint_eq(rgba_out[2], 255);
        ck_assert_uint_eq(rgba_out[3], 255);
    }
}
END_TEST

/* Every level's kernels write the scalar reference's bytes, at every row
 * length, at byte offsets 0 to 3, with padded rows, on random codes and on
 * codes from {0, 127, 128, 255} (rounding ties, zero means). */
START_TEST(simd_matches_scalar)
{
    uint64_t rng = 7 + (uint64_t)_i;
    int offset = _i % 4, sparse = _i % 2, level;
    uint32_t ow, oh = 3;
    for (ow = 1; ow <= 37; ow++) {
        uint32_t w = 2 * ow, h = 2 * oh;
        size_t in_stride = 4 * w + 4 * (size_t)(_i % 3), out_stride = 4 * ow + (size_t)(_i % 5);
        unsigned char *in_block = (unsigned char *)malloc(in_stride * h + 4);
        unsigned char *ref_block = (unsigned char *)malloc(out_stride * oh + 4);
        unsigned char *out_block = (unsigned char *)malloc(out_stride * oh + 4);
        tbn_image in = { in_block + offset, w, h, in_stride, TBN_FORMAT_RGBA8 };
        tbn_image ref = { ref_block + offset, ow, oh, out_stride, TBN_FORMAT_RGBA8 };
        tbn_image out = { out_block + (3 - offset), ow, oh, out_stride, TBN_FORMAT_RGBA8 };
        size_t i;
        static const unsigned char few[4] = { 0, 127, 128, 255 };
        for (i = 0; i < in_stride * h + 4; i++)
            in_block[i] = sparse ? few[test_rand_next(&rng) % 4] : (unsigned char)test_rand_next(&rng);
        memset(ref_block, 0, out_stride * oh + 4);
        ASSERT_STATUS(tbni_normal_mip_at(TBNI_LEVEL_SCALAR, &in, &ref, NULL), TBN_OK);
        for (level = 1; level <= (int)TBNI_LEVEL_BEST; level++) {
            uint32_t y;
            if ((int)tbni_level_have((tbni_level)level) != level)
                continue;
            memset(out_block, 0, out_stride * oh + 4);
            ASSERT_STATUS(tbni_normal_mip_at((tbni_level)level, &in, &out, NULL), TBN_OK);
            for (y = 0; y < oh; y++)
                ck_assert_msg(memcmp((unsigned char *)out.pixels + y * out_stride,
                                     (unsigned char *)ref.pixels + y * out_stride, 4 * (size_t)ow) == 0,
                              "level %s, width %u, row %u", tbni_level_name((tbni_level)level), ow, y);
        }
        free(in_block);
        free(ref_block);
        free(out_block);
    }
}
END_TEST

/* ---- Blends ---- */

static void formula(tbn_blend mode, const double b[3], const double d[3], double o[3])
{
    double l;
    int k;
    if (mode == TBN_BLEND_RNM) {
        double t[3] = { b[0], b[1], b[2] + 1 }, u[3] = { -d[0], -d[1], d[2] };
        double tu = t[0] * u[0] + t[1] * u[1] + t[2] * u[2];
        for (k = 0; k < 3; k++)
            o[k] = t[k] * tu / t[2] - u[k];
    } else if (mode == TBN_BLEND_UDN) {
        o[0] = b[0] + d[0];
        o[1] = b[1] + d[1];
        o[2] = b[2];
    } else if (mode == TBN_BLEND_WHITEOUT) {
        o[0] = b[0] + d[0];
        o[1] = b[1] + d[1];
        o[2] = b[2] * d[2];
    } else {
        for (k = 0; k < 3; k++)
            o[k] = b[k] + d[k];
    }
    l = sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
    for (k = 0; k < 3; k++)
        o[k] /= l;
}

static void random_unit(uint64_t *rng, float v[3])
{
    double x = 2 * test_rand_unit(rng) - 1, y = 2 * test_rand_unit(rng) - 1, z = 0.05 + test_rand_unit(rng);
    double l = sqrt(x * x + y * y + z * z);
    v[0] = (float)(x / l);
    v[1] = (float)(y / l);
    v[2] = (float)(z / l);
}

START_TEST(blend_matches_the_formulas)
{
    tbn_blend mode = (tbn_blend)_i;
    uint64_t rng = 5;
    int n;
    for (n = 0; n < 2000; n++) {
        float b[3], d[3], o[3], fb[3], fd[3], fo[3];
        double bd[3], dd[3], od[3];
        int k;
        random_unit(&rng, b);
        random_unit(&rng, d);
        for (k = 0; k < 3; k++) {
            bd[k] = (double)b[k];
            dd[k] = (double)d[k];
        }
        formula(mode, bd, dd, od);
        tbn_blend_normal(mode, b, d, o);
        ASSERT_VEC3_NEAR(o, od[0], od[1], od[2], 1e-7);
        /* Flipping green in both inputs flips it in the result, exactly. */
        memcpy(fb, b, sizeof b);
        memcpy(fd, d, sizeof d);
        fb[1] = -fb[1];
        fd[1] = -fd[1];
        tbn_blend_normal(mode, fb, fd, fo);
        ck_assert(fo[0] == o[0] && fo[1] == -o[1] && fo[2] == o[2]);
        /* In place. */
        tbn_blend_normal(mode, b, d, b);
        ck_assert(memcmp(b, o, sizeof o) == 0);
    }
}
END_TEST

START_TEST(rnm_flat_detail_and_flat_base)
{
    uint64_t rng = 11;
    const float flat[3] = { 0, 0, 1 };
    int n;
    for (n = 0; n < 2000; n++) {
        float v[3], o[3];
        random_unit(&rng, v);
        tbn_blend_normal(TBN_BLEND_RNM, v, flat, o);
        ASSERT_VEC3_NEAR(o, v[0], v[1], v[2], 2e-7);
        tbn_blend_normal(TBN_BLEND_RNM, flat, v, o);
        ASSERT_VEC3_NEAR(o, v[0], v[1], v[2], 2e-7);
    }
}
END_TEST

START_TEST(blend_degenerate_and_null)
{
    float b[3] = { 0, 0, -1 }, d[3] = { 0.6f, 0, 0.8f }, o[3] = { 7, 7, 7 };
    float nan_v[3] = { NAN, 0, 1 };
    tbn_blend_normal(TBN_BLEND_RNM, b, d, o);
    ASSERT_VEC3_NEAR(o, 0, 0, 1, 0);
    tbn_blend_normal(TBN_BLEND_LINEAR, nan_v, d, o);
    ASSERT_VEC3_NEAR(o, 0, 0, 1, 0);
    o[0] = 7;
    tbn_blend_normal((tbn_blend)9, d, d, o);
    tbn_blend_normal(TBN_BLEND_UDN, NULL, d, o);
    tbn_blend_normal(TBN_BLEND_UDN, d, NULL, o);
    tbn_blend_normal(TBN_BLEND_UDN, d, d, NULL);
    ASSERT_NEAR(o[0], 7, 0);
}
END_TEST

/* Maps: every mode, every pair of formats, against decode, formula, store. */
START_TEST(blend_maps_match_the_formulas)
{
    tbn_blend mode = (tbn_blend)(_i % 4);
    tbn_format fb = normal_formats[(_i / 4) % NFORMATS], fo = normal_formats[(_i / 4 / NFORMATS) % NFORMATS];
    tbn_format fd = normal_formats[(_i / 4 + 3) % NFORMATS];
    uint32_t w = 7, h = 5, t;
    uint64_t rng = 3 + (uint64_t)_i;
    unsigned char *bp = (unsigned char *)malloc(w * h * 12), *dp = (unsigned char *)malloc(w * h * 12);
    unsigned char *op = (unsigned char *)malloc(w * h * 12);
    tbn_image base = { bp, w, h, 0, fb }, detail = { dp, w, h, 0, fd }, out = { op, w, h, 0, fo };
    /* Texels near unit with z > 0: random unit vectors stored per format. */
    for (t = 0; t < w * h; t++) {
        float v[3];
        int which;
        for (which = 0; which < 2; which++) {
            tbn_format f = which ? fd : fb;
            unsigned char *px = (which ? dp : bp) + t * bytes_of(f);
            int k;
            random_unit(&rng, v);
            if (f == TBN_FORMAT_RGB32F) {
                memcpy(px, v, sizeof v);
                continue;
            }
            memset(px, 255, bytes_of(f));
            for (k = 0; k < channels_of(f); k++) {
                unsigned c = (unsigned)floor((0.5 * (double)v[k] + 0.5) * max_of(f) + 0.5);
                if (max_of(f) == 255.0) {
                    px[k] = (unsigned char)c;
                } else {
                    px[2 * k] = (unsigned char)c;
                    px[2 * k + 1] = (unsigned char)(c >> 8);
                }
            }
        }
    }
    ASSERT_STATUS(tbn_blend_normal_maps(mode, &base, &detail, &out), TBN_OK);
    for (t = 0; t < w * h; t++) {
        double b[3], d[3], o[3];
        decode(bp + t * bytes_of(fb), fb, b);
        decode(dp + t * bytes_of(fd), fd, d);
        formula(mode, b, d, o);
        ck_assert_msg(texel_error(op + t * bytes_of(fo), fo, o) <= texel_tolerance(fo), "mode %d formats %d %d %d",
                      (int)mode, (int)fb, (int)fd, (int)fo);
    }
    free(bp);
    free(dp);
    free(op);
}
END_TEST

/* The RGBA8 blend kernels write the scalar reference's bytes in every mode,
 * at every row length and byte offset, on random codes and on codes from
 * {0, 1, 127, 128, 254, 255} (base z = -1, where RNM falls back to +Z;
 * cancelling sums). */
START_TEST(blend_simd_matches_scalar)
{
    tbn_blend mode = (tbn_blend)(_i % 4);
    int offset = (_i / 4) % 4, sparse = _i / 16, level;
    uint64_t rng = 77 + (uint64_t)_i;
    uint32_t w, h = 3;
    static const unsigned char few[6] = { 0, 1, 127, 128, 254, 255 };
    for (w = 1; w <= 37; w++) {
        size_t stride = 4 * (size_t)w + (size_t)(_i % 3), size = stride * h + 4, i;
        unsigned char *bp = (unsigned char *)malloc(size), *dp = (unsigned char *)malloc(size);
        unsigned char *ref_px = (unsigned char *)calloc(size, 1), *out_px = (unsigned char *)malloc(size);
        tbn_image base = { bp + offset, w, h, stride, TBN_FORMAT_RGBA8 };
        tbn_image detail = { dp + (3 - offset), w, h, stride, TBN_FORMAT_RGBA8 };
        tbn_image ref = { ref_px + offset, w, h, stride, TBN_FORMAT_RGBA8 };
        tbn_image out = { out_px + (3 - offset), w, h, stride, TBN_FORMAT_RGBA8 };
        for (i = 0; i < size; i++) {
            bp[i] = sparse ? few[test_rand_next(&rng) % 6] : (unsigned char)test_rand_next(&rng);
            dp[i] = sparse ? few[test_rand_next(&rng) % 6] : (unsigned char)test_rand_next(&rng);
        }
        ASSERT_STATUS(tbni_blend_normal_maps_at(TBNI_LEVEL_SCALAR, mode, &base, &detail, &ref), TBN_OK);
        for (level = 1; level <= (int)TBNI_LEVEL_BEST; level++) {
            uint32_t y;
            if ((int)tbni_level_have((tbni_level)level) != level)
                continue;
            memset(out_px, 0, size);
            ASSERT_STATUS(tbni_blend_normal_maps_at((tbni_level)level, mode, &base, &detail, &out), TBN_OK);
            for (y = 0; y < h; y++)
                ck_assert_msg(memcmp((unsigned char *)out.pixels + y * stride, (unsigned char *)ref.pixels + y * stride,
                                     4 * (size_t)w) == 0,
                              "mode %d, level %s, width %u, row %u", (int)mode, tbni_level_name((tbni_level)level), w,
                              y);
        }
        free(bp);
        free(dp);
        free(ref_px);
        free(out_px);
    }
}
END_TEST

/* A base texel of z code 0 (z = -1) has no RNM answer: +Z, at every level. */
START_TEST(blend_rnm_base_facing_down_is_plus_z)
{
    unsigned char b[4] = { 128, 128, 0, 255 }, d[4] = { 200, 90, 230, 255 }, o[4];
    tbn_image base = { b, 1, 1, 0, TBN_FORMAT_RGBA8 }, detail = { d, 1, 1, 0, TBN_FORMAT_RGBA8 };
    tbn_image out = { o, 1, 1, 0, TBN_FORMAT_RGBA8 };
    ASSERT_STATUS(tbn_blend_normal_maps(TBN_BLEND_RNM, &base, &detail, &out), TBN_OK);
    ck_assert_uint_eq(o[0], 128);
    ck_assert_uint_eq(o[1], 128);
    ck_assert_uint_eq(o[2], 255);
}
END_TEST

/* ---- Hostile input ---- */

enum { HW = 6, HH = 4 };

/* Runs the call and checks its status and that nothing was written. */
#define MIP_WRITES_NOTHING(in, out, len, expected) do { \
        ASSERT_STATUS(tbn_normal_mip((in), (out), (len)), (expected)); \
        ck_assert(guard_untouched(out_px, out_size)); \
        ck_assert(guard_untouched(len_px, len_size)); \
    } while (0)

START_TEST(mip_bad_arguments_write_nothing)
{
    size_t in_size = HW * HH * 4, out_size = (HW / 2) * (HH / 2) * 4, len_size = (HW / 2) * (HH / 2) * 4;
    unsigned char *in_px = guard_alloc(in_size), *out_px = guard_alloc(out_size), *len_px = guard_alloc(len_size);
    tbn_image in = { in_px, HW, HH, 0, TBN_FORMAT_RGBA8 }, out = { out_px, HW / 2, HH / 2, 0, TBN_FORMAT_RGBA8 };
    tbn_image len = { len_px, HW / 2, HH / 2, 0, TBN_FORMAT_R32F }, bad;
    MIP_WRITES_NOTHING(NULL, &out, &len, TBN_E_NULL);
    MIP_WRITES_NOTHING(&in, NULL, &len, TBN_E_NULL);
    bad = in; bad.pixels = NULL;
    MIP_WRITES_NOTHING(&bad, &out, &len, TBN_E_NULL);
    bad = out; bad.pixels = NULL;
    MIP_WRITES_NOTHING(&in, &bad, &len, TBN_E_NULL);
    bad = len; bad.pixels = NULL;
    MIP_WRITES_NOTHING(&in, &out, &bad, TBN_E_NULL);
    bad = in; bad.format = TBN_FORMAT_R8;
    MIP_WRITES_NOTHING(&bad, &out, &len, TBN_E_FORMAT);
    bad = in; bad.format = (tbn_format)99;
    MIP_WRITES_NOTHING(&bad, &out, &len, TBN_E_FORMAT);
    bad = out; bad.format = TBN_FORMAT_R16;
    MIP_WRITES_NOTHING(&in, &bad, &len, TBN_E_FORMAT);
    bad = len; bad.format = TBN_FORMAT_RG8;
    MIP_WRITES_NOTHING(&in, &out, &bad, TBN_E_FORMAT);
    bad = out; bad.width = HW / 2 + 1;
    MIP_WRITES_NOTHING(&in, &bad, &len, TBN_E_RANGE);
    bad = out; bad.height = HH;
    MIP_WRITES_NOTHING(&in, &bad, &len, TBN_E_RANGE);
    bad = len; bad.width = 1;
    MIP_WRITES_NOTHING(&in, &out, &bad, TBN_E_RANGE);
    bad = in; bad.width = 0;
    MIP_WRITES_NOTHING(&bad, &out, &len, TBN_E_RANGE);
    bad = in; bad.row_stride = 4 * HW - 1;
    MIP_WRITES_NOTHING(&bad, &out, &len, TBN_E_RANGE);
    bad = in; bad.row_stride = SIZE_MAX / 2;
    MIP_WRITES_NOTHING(&bad, &out, &len, TBN_E_RANGE);
    bad = out; bad.row_stride = 3;
    MIP_WRITES_NOTHING(&in, &bad, &len, TBN_E_RANGE);
    /* Overlaps: out inside in, lengths over out. */
    {
        tbn_image inside = { out_px, HW, HH, 0, TBN_FORMAT_RG8 };
        tbn_image out_rg = { out_px + 4, HW / 2, HH / 2, 0, TBN_FORMAT_RG8 };
        tbn_image len_over = { out_px, HW / 2, HH / 2, 0, TBN_FORMAT_R8 };
        tbn_image out_rg_at = { out_px, HW / 2, HH / 2, 0, TBN_FORMAT_RG8 };
        MIP_WRITES_NOTHING(&inside, &out_rg, NULL, TBN_E_RANGE);
        MIP_WRITES_NOTHING(&in, &out_rg_at, &len_over, TBN_E_RANGE);
        (void)inside;
    }
    /* The lengths' image over the input (written nowhere). */
    {
        tbn_image len_in = { in_px, HW / 2, HH / 2, 0, TBN_FORMAT_R8 };
        MIP_WRITES_NOTHING(&in, &out, &len_in, TBN_E_RANGE);
    }
    /* And a good call writes only inside the images. */
    ASSERT_STATUS(tbn_normal_mip(&in, &out, &len), TBN_OK);
    ck_assert(guard_intact(out_px, out_size));
    ck_assert(guard_intact(len_px, len_size));
    guard_free(in_px);
    guard_free(out_px);
    guard_free(len_px);
}
END_TEST

START_TEST(blend_maps_bad_arguments_write_nothing)
{
    size_t size = HW * HH * 4;
    unsigned char *bp = guard_alloc(size), *dp = guard_alloc(size), *op = guard_alloc(size);
    tbn_image base = { bp, HW, HH, 0, TBN_FORMAT_RGBA8 }, detail = { dp, HW, HH, 0, TBN_FORMAT_RGBA8 };
    tbn_image out = { op, HW, HH, 0, TBN_FORMAT_RGBA8 }, bad;
#define BLEND_WRITES_NOTHING(mode, b, d, o, expected) do { \
        ASSERT_STATUS(tbn_blend_normal_maps((mode), (b), (d), (o)), (expected)); \
        ck_assert(guard_untouched(op, size)); \
    } while (0)
    BLEND_WRITES_NOTHING(TBN_BLEND_RNM, NULL, &detail, &out, TBN_E_NULL);
    BLEND_WRITES_NOTHING(TBN_BLEND_RNM, &base, NULL, &out, TBN_E_NULL);
    ASSERT_STATUS(tbn_blend_normal_maps(TBN_BLEND_RNM, &base, &detail, NULL), TBN_E_NULL);
    bad = out; bad.pixels = NULL;
    ASSERT_STATUS(tbn_blend_normal_maps(TBN_BLEND_RNM, &base, &detail, &bad), TBN_E_NULL);
    BLEND_WRITES_NOTHING((tbn_blend)4, &base, &detail, &out, TBN_E_RANGE);
    BLEND_WRITES_NOTHING((tbn_blend)-1, &base, &detail, &out, TBN_E_RANGE);
    bad = detail; bad.format = TBN_FORMAT_R32F;
    BLEND_WRITES_NOTHING(TBN_BLEND_UDN, &base, &bad, &out, TBN_E_FORMAT);
    bad = out; bad.format = (tbn_format)42;
    ASSERT_STATUS(tbn_blend_normal_maps(TBN_BLEND_UDN, &base, &detail, &bad), TBN_E_FORMAT);
    ck_assert(guard_untouched(op, size));
    bad = detail; bad.width = HW - 1;
    BLEND_WRITES_NOTHING(TBN_BLEND_WHITEOUT, &base, &bad, &out, TBN_E_RANGE);
    bad = base; bad.height = HH - 1;
    BLEND_WRITES_NOTHING(TBN_BLEND_WHITEOUT, &bad, &detail, &out, TBN_E_RANGE);
    bad = base; bad.row_stride = 5;
    BLEND_WRITES_NOTHING(TBN_BLEND_LINEAR, &bad, &detail, &out, TBN_E_RANGE);
    bad = out; bad.pixels = op + 4; bad.width = HW - 1; bad.format = TBN_FORMAT_RGBA8;
    {
        tbn_image b2 = base, d2 = detail;
        b2.pixels = op; b2.width = HW - 1; d2.width = HW - 1;
        BLEND_WRITES_NOTHING(TBN_BLEND_LINEAR, &b2, &d2, &bad, TBN_E_RANGE);
    }
    /* base and detail may be one image. */
    ASSERT_STATUS(tbn_blend_normal_maps(TBN_BLEND_RNM, &base, &base, &out), TBN_OK);
    ck_assert(guard_intact(op, size));
#undef BLEND_WRITES_NOTHING
    guard_free(bp);
    guard_free(dp);
    guard_free(op);
}
END_TEST

static Suite *mip_suite(void)
{
    Suite *s = suite_create("mip");
    TCase *core = tcase_create("core");
    TCase *limits = tcase_create("limits");
    tcase_set_timeout(core, 60);
    tcase_add_loop_test(core, random_maps_match_the_double_reference, 0, NSIZES * NFORMATS);
    tcase_add_test(core, odd_row_weights_and_integer_lengths);
    tcase_add_loop_test(core, constant_map_stays_constant, 0, NFORMATS);
    tcase_add_loop_test(core, checker_of_opposite_tilts, 0, 4);
    tcase_add_loop_test(core, checker_of_opposite_tilts_rgba8, 0, 4);
    tcase_add_test(core, zero_mean_is_plus_z_with_length_zero);
    tcase_add_loop_test(core, simd_matches_scalar, 0, 12);
    tcase_add_loop_test(core, blend_matches_the_formulas, 0, 4);
    tcase_add_test(core, rnm_flat_detail_and_flat_base);
    tcase_add_test(core, blend_degenerate_and_null);
    tcase_add_loop_test(core, blend_maps_match_the_formulas, 0, 4 * NFORMATS * NFORMATS);
    tcase_add_loop_test(core, blend_simd_matches_scalar, 0, 32);
    tcase_add_test(core, blend_rnm_base_facing_down_is_plus_z);
    tcase_add_test(limits, mip_bad_arguments_write_nothing);
    tcase_add_test(limits, blend_maps_bad_arguments_write_nothing);
    suite_add_tcase(s, core);
    suite_add_tcase(s, limits);
    return s;
}

int main(void)
{
    return test_run_suite(mip_suite());
}
