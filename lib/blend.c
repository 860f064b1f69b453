/*
 * Normal-map blending: tbn_blend_normal on one pair of vectors and
 * tbn_blend_normal_maps texel by texel, through one double-precision blend
 * (the formulas of tbn.h), or for two 8-bit maps its float twin, which the
 * RGBA8 kernels (lib/blend_body.h) repeat.
 */
#include "blend_internal.h"
#include "normal_texel.h"

#include <float.h>

/* The UDN, whiteout and linear vectors, written once for the double blend
 * and its float twin: the xy sums, and z as b.z, b.z d.z or b.z + d.z. */
#define SUM_BLEND(mode, b, d, o) \
    do { \
        (o)[0] = (b)[0] + (d)[0]; \
        (o)[1] = (b)[1] + (d)[1]; \
        (o)[2] = (mode) == TBN_BLEND_UDN        ? (b)[2] \
               : (mode) == TBN_BLEND_WHITEOUT ? (b)[2] * (d)[2] \
                                              : (b)[2] + (d)[2]; \
    } while (0)

/* The blended direction, normalised; +Z where the formula's vector is zero
 * or not finite. */
static void blend_d(tbn_blend mode, const double b[3], const double d[3], double o[3])
{
    switch (mode) {
    case TBN_BLEND_RNM: {
        double t[3], u[3], s;
        t[0] = b[0];
        t[1] = b[1];
        t[2] = b[2] + 1.0;
        u[0] = -d[0];
        u[1] = -d[1];
        u[2] = d[2];
        s = tbni_dot3d(t, u) / t[2];
        o[0] = t[0] * s - u[0];
        o[1] = t[1] * s - u[1];
        o[2] = t[2] * s - u[2];
        break;
    }
    default:
        SUM_BLEND(mode, b, d, o);
        break;
    }
    if (!tbni_normalize_d(o)) {
        o[0] = 0.0;
        o[1] = 0.0;
        o[2] = 1.0;
    }
}

/* blend_d in float for two 8-bit texels, decoded as c (2 / 255) - 1: the
 * mode's vector o (RNM's scaled by t.z), l2 = (o.x o.x + o.y o.y) + o.z o.z,
 * n = o (1 / sqrt(l2)) where l2 is positive and finite, else +Z. */
static void blend8(tbn_blend mode, const unsigned char *bp, const unsigned char *dp, float n[3])
{
    float b[3], d[3], o[3], l2;
    int k;
    for (k = 0; k < 3; k++) {
        b[k] = tbni_signed_from_unorm(bp[k], 255.0f);
        d[k] = tbni_signed_from_unorm(dp[k], 255.0f);
    }
    switch (mode) {
    case TBN_BLEND_RNM: {
        /* t (t . u) / t.z - u scaled by t.z > 0: the same direction without
         * the division. t.z = b.z + 1 is 0 only for code 0 (z = -1), which
         * has no answer. */
        float tz = b[2] + 1.0f, ux = -d[0], uy = -d[1];
        float s = b[0] * ux + b[1] * uy + tz * d[2];
        o[0] = b[0] * s - ux * tz;
        o[1] = b[1] * s - uy * tz;
        o[2] = tz * s - d[2] * tz;
        if (!(tz > 0.0f))
            o[0] = o[1] = o[2] = 0.0f;
        break;
    }
    default:
        SUM_BLEND(mode, b, d, o);
        break;
    }
    l2 = o[0] * o[0] + o[1] * o[1] + o[2] * o[2];
    if (l2 > 0.0f && l2 <= FLT_MAX) {
        float inv = 1.0f / sqrtf(l2);
        for (k = 0; k < 3; k++)
            n[k] = o[k] * inv;
    } else {
        n[0] = 0.0f;
        n[1] = 0.0f;
        n[2] = 1.0f;
    }
}

static bool is_8bit(tbn_format f)
{
    return f == TBN_FORMAT_RGB8 || f == TBN_FORMAT_RGBA8;
}

typedef size_t (*blend_kernel)(tbn_blend, const unsigned char *, const unsigned char *, size_t, unsigned char *);

static blend_kernel kernel_at(tbni_level level)
{
    switch (tbni_level_have(level)) {
#if defined(TBNI_AVX512)
    case TBNI_LEVEL_AVX512: return tbni_blend_rgba8_kernel_avx512;
#endif
#if defined(TBNI_AVX2)
    case TBNI_LEVEL_AVX2: return tbni_blend_rgba8_kernel_avx2;
#endif
#if defined(TBNI_SSE2)
    case TBNI_LEVEL_SSE2: return tbni_blend_rgba8_kernel_sse2;
#endif
    default: return NULL;
    }
}

static bool blend_valid(tbn_blend mode)
{
    return (unsigned)mode <= (unsigned)TBN_BLEND_LINEAR;
}

void tbn_blend_normal(tbn_blend mode, const float base[3], const float detail[3], float out[3])
{
    float bf[3], df[3], r[3];
    double b[3], d[3], o[3];
    if (!base || !detail || !out || !blend_valid(mode))
        return;
    tbni_getf(bf, base, 3);
    tbni_getf(df, detail, 3);
    tbni_widen3(bf, b);
    tbni_widen3(df, d);
    blend_d(mode, b, d, o);
    tbni_narrow3(o, r);
    tbni_putf(out, r, 3);
}

tbn_status tbni_blend_normal_maps_at(tbni_level level, tbn_blend mode, const tbn_image *base,
                                     const tbn_image *detail, tbn_image *out)
{
    size_t bs, ds, os, bb, db, ob;
    tbn_status status;
    blend_kernel kernel = NULL;
    bool eight;
    uint32_t x, y;
    if ((status = tbni_image_check(base, &bs)) != TBN_OK)
        return status;
    if ((status = tbni_image_check(detail, &ds)) != TBN_OK)
        return status;
    if ((status = tbni_image_check(out, &os)) != TBN_OK)
        return status;
    if (!tbni_is_normal_format(base->format) || !tbni_is_normal_format(detail->format) ||
        !tbni_is_normal_format(out->format))
        return TBN_E_FORMAT;
    if (!blend_valid(mode))
        return TBN_E_RANGE;
    if (base->width != out->width || base->height != out->height || detail->width != out->width ||
        detail->height != out->height)
        return TBN_E_RANGE;
    if (tbni_images_overlap(base, bs, out, os) || tbni_images_overlap(detail, ds, out, os))
        return TBN_E_RANGE;
    bb = tbni_format_bytes(base->format);
    db = tbni_format_bytes(detail->format);
    ob = tbni_format_bytes(out->format);
    eight = is_8bit(base->format) && is_8bit(detail->format);
    if (base->format == TBN_FORMAT_RGBA8 && detail->format == TBN_FORMAT_RGBA8 && out->format == TBN_FORMAT_RGBA8)
        kernel = kernel_at(level);
    for (y = 0; y < out->height; y++) {
        const unsigned char *brow = (const unsigned char *)base->pixels + (size_t)y * bs;
        const unsigned char *drow = (const unsigned char *)detail->pixels + (size_t)y * ds;
        unsigned char *orow = (unsigned char *)out->pixels + (size_t)y * os;
        x = kernel ? (uint32_t)kernel(mode, brow, drow, out->width, orow) : 0u;
        for (; x < out->width; x++) {
            float r[3];
            if (eight) {
                blend8(mode, brow + (size_t)x * bb, drow + (size_t)x * db, r);
            } else {
                double b[3], d[3], o[3];
                tbni_read_texel_d(brow + (size_t)x * bb, base->format, b);
                tbni_read_texel_d(drow + (size_t)x * db, detail->format, d);
                blend_d(mode, b, d, o);
                tbni_narrow3(o, r);
            }
            tbni_write_texel(orow + (size_t)x * ob, out->format, r);
        }
    }
    return TBN_OK;
}

tbn_status tbn_blend_normal_maps(tbn_blend mode, const tbn_image *base, const tbn_image *detail, tbn_image *out)
{
    return tbni_blend_normal_maps_at(TBNI_LEVEL_BEST, mode, base, detail, out);
}
