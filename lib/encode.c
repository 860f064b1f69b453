/*
 * Normal encodings: unorm (colour = 0.5 n + 0.5), snorm, two-channel with z
 * rebuilt, and octahedral.
 *
 * The octahedral map is the one of Meyer, Sander, Evans, Kavan and Hoppe,
 * "On Floating-Point Normal Vectors" (EGSR 2010), as surveyed by Cigolle,
 * Donow, Evangelakos, Mara, McGuire and Meyer, "A Survey of Efficient
 * Representations for Independent Unit Vectors" (JCGT 3(2), 2014); the
 * PRECISE variants are that survey's float32x3_to_octn_precise: of the four
 * codes around the projected point (floor and ceiling of each field) keep the
 * one whose decoded vector is closest to the input.
 *
 * This file holds the public entry points and the scalar reference. The SIMD
 * kernels (encode_sse2.c, encode_avx2.c, both built from encode_body.h)
 * repeat its arithmetic operation for operation, so every path writes the same
 * bits (lib/internal.h keeps compilers from fusing a multiply and an add on
 * one path and not on another).
 */
#include "encode_internal.h"

#include <float.h>

/* ---- Shared scalar steps (the kernels mirror each one) ---- */

/* round(v) with halves away from zero, for |v| < 2^23 (v - trunc(v) is exact there). */
static int32_t round_away(float v)
{
    int32_t i = (int32_t)v;
    float f = v - (float)i;
    return i + (f >= 0.5f) - (f <= -0.5f);
}

static int32_t floor_small(float v)
{
    int32_t i = (int32_t)v;
    return i - ((float)i > v);
}

static float clamp_unit(float v)
{
    return v < -1.0f ? -1.0f : (v > 1.0f ? 1.0f : v);
}

static float sign_not_zero(float v)
{
    return v < 0.0f ? -1.0f : 1.0f;
}

/* Brings a vector that is not a plain finite vector of normal length into
 * range: returns false for zero, NaN and Inf vectors (which encode as +Z),
 * otherwise divides by the largest magnitude so that the fast path applies. */
static bool rescale(float v[3])
{
    float m = fabsf(v[0]);
    if (!tbni_isfinite3(v))
        return false;
    if (fabsf(v[1]) > m)
        m = fabsf(v[1]);
    if (fabsf(v[2]) > m)
        m = fabsf(v[2]);
    if (m == 0.0f)
        return false;
    v[0] /= m;
    v[1] /= m;
    v[2] /= m;
    return true;
}

/* Unit vector of v; +Z for zero, NaN and Inf. */
static TBNI_ALWAYS_INLINE void unit_vector(const float v[3], float n[3])
{
    float w[3] = { v[0], v[1], v[2] };
    float len2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
    float inv;
    if (!(len2 >= FLT_MIN && len2 <= FLT_MAX)) {
        if (!rescale(w)) {
            n[0] = 0.0f; n[1] = 0.0f; n[2] = 1.0f;
            return;
        }
        len2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
    }
    inv = 1.0f / sqrtf(len2);
    n[0] = w[0] * inv;
    n[1] = w[1] * inv;
    n[2] = w[2] * inv;
}

/* The octahedral projection: p = v / |v|_1 (all three, the precise search
 * scores against it) and e, folded when v.z < 0. Zero, NaN and Inf give
 * p = +Z, e = (0, 0). */
static TBNI_ALWAYS_INLINE void oct_project(const float v[3], float p[3], float e[2])
{
    float w[3] = { v[0], v[1], v[2] };
    float s = fabsf(w[0]) + fabsf(w[1]) + fabsf(w[2]);
    if (!(s >= FLT_MIN && s <= FLT_MAX)) {
        if (!rescale(w)) {
            p[0] = 0.0f; p[1] = 0.0f; p[2] = 1.0f;
            e[0] = 0.0f; e[1] = 0.0f;
            return;
        }
        s = fabsf(w[0]) + fabsf(w[1]) + fabsf(w[2]);
    }
    p[0] = w[0] / s;
    p[1] = w[1] / s;
    p[2] = w[2] / s;
    if (w[2] < 0.0f) {
        e[0] = (1.0f - fabsf(p[1])) * sign_not_zero(p[0]);
        e[1] = (1.0f - fabsf(p[0])) * sign_not_zero(p[1]);
    } else {
        e[0] = p[0];
        e[1] = p[1];
    }
}

/* The unnormalised decoded vector of octahedral fields a, b in [-m, m], in
 * exact integer arithmetic: (a, b, m - |a| - |b|), unfolded when that z < 0. */
static void oct_unfold(int32_t a, int32_t b, int32_t m, float out[3])
{
    int32_t abs_a = a < 0 ? -a : a, abs_b = b < 0 ? -b : b;
    int32_t z = m - abs_a - abs_b;
    if (z < 0) {
        int32_t x = m - abs_b, y = m - abs_a;
        a = a < 0 ? -x : x;
        b = b < 0 ? -y : y;
    }
    out[0] = (float)a;
    out[1] = (float)b;
    out[2] = (float)z;
}

/* Of the four codes around e * m, the one whose decoded vector is closest to
 * the direction of p; ties go to the earlier of (floor, floor), (ceil, floor),
 * (floor, ceil), (ceil, ceil).
 * Closeness is the distance between unit vectors, not their dot product:
 * near 1 a float cosine cannot tell angles less than about 0.02 degree apart,
 * while the distance resolves about 1e-7 rad. For a candidate d (integers,
 * |d| = sqrt(len2)) the squared distance |u - d / |d||^2 is
 * |u |d| - d|^2 / len2, so candidates are compared by cross-multiplying
 * those two terms: one square root a candidate and no division. */
static TBNI_ALWAYS_INLINE void oct_precise(const float p[3], const float e[2], int32_t m, int32_t code[2])
{
    float mf = (float)m, u[3], inv_p, best_num = 0.0f, best_len2 = 1.0f;
    int32_t lo[2], hi[2], k;
    inv_p = 1.0f / sqrtf(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    u[0] = p[0] * inv_p;
    u[1] = p[1] * inv_p;
    u[2] = p[2] * inv_p;
    for (k = 0; k < 2; k++) {
        float v = clamp_unit(e[k]) * mf;
        lo[k] = floor_small(v);
        hi[k] = lo[k] + (v > (float)lo[k]);
    }
    code[0] = lo[0];
    code[1] = lo[1];
    for (k = 0; k < 4; k++) {
        int32_t a = (k & 1) ? hi[0] : lo[0], b = (k & 2) ? hi[1] : lo[1];
        float d[3], len2, len, dx, dy, dz, num;
        oct_unfold(a, b, m, d);
        len2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        len = sqrtf(len2);
        dx = u[0] * len - d[0];
        dy = u[1] * len - d[1];
        dz = u[2] * len - d[2];
        num = dx * dx + dy * dy + dz * dz;
        {
            /* Written as selects so that compilers need not branch on a coin toss. */
            int better = k == 0 || num * best_len2 < best_num * len2;
            best_num = better ? num : best_num;
            best_len2 = better ? len2 : best_len2;
            code[0] = better ? a : code[0];
            code[1] = better ? b : code[1];
        }
    }
}

static void put16(unsigned char *out, uint32_t c)
{
    out[0] = (unsigned char)(c & 0xFFu);
    out[1] = (unsigned char)((c >> 8) & 0xFFu);
}

static uint32_t get16(const unsigned char *in)
{
    return (uint32_t)in[0] | (uint32_t)in[1] << 8;
}

static int32_t sign_extend(uint32_t bits, unsigned width)
{
    uint32_t sign = 1u << (width - 1u);
    return (int32_t)(bits ^ sign) - (int32_t)sign;
}

/* ---- Scalar reference ---- */

static TBNI_ALWAYS_INLINE void encode_one(tbn_encoding encoding, const float v[3], unsigned char *out)
{
    tbni_enc_family family = tbni_enc_family_of(encoding);
    int32_t m = tbni_enc_max(encoding);
    float mf = (float)m;
    if (family == TBNI_FAMILY_OCT) {
        float p[3], e[2];
        int32_t c[2];
        uint32_t word;
        oct_project(v, p, e);
        if (tbni_enc_precise(encoding)) {
            oct_precise(p, e, m, c);
        } else {
            c[0] = round_away(clamp_unit(e[0]) * mf);
            c[1] = round_away(clamp_unit(e[1]) * mf);
        }
        switch (m) {
        case 127:
            out[0] = (unsigned char)((uint32_t)c[0] & 0xFFu);
            out[1] = (unsigned char)((uint32_t)c[1] & 0xFFu);
            break;
        case 2047:
            word = ((uint32_t)c[0] & 0xFFFu) | ((uint32_t)c[1] & 0xFFFu) << 12;
            out[0] = (unsigned char)(word & 0xFFu);
            out[1] = (unsigned char)((word >> 8) & 0xFFu);
            out[2] = (unsigned char)(word >> 16);
            break;
        default:
            put16(out, (uint32_t)c[0]);
            put16(out + 2, (uint32_t)c[1]);
            break;
        }
    } else {
        float n[3];
        int k, components = family == TBNI_FAMILY_RG ? 2 : 3;
        unit_vector(v, n);
        for (k = 0; k < components; k++) {
            uint32_t c = family == TBNI_FAMILY_SNORM ? (uint32_t)round_away(n[k] * mf)
                                                     : tbni_unorm_from_signed(n[k], mf);
            if (m == 255 || m == 127)
                out[k] = (unsigned char)(c & 0xFFu);
            else
                put16(out + 2 * k, c);
        }
    }
}

static TBNI_ALWAYS_INLINE void normalise_to(const float d[3], unsigned char *out)
{
    float len2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    float n[3], inv;
    if (len2 == 0.0f) {
        n[0] = 0.0f; n[1] = 0.0f; n[2] = 1.0f;
    } else {
        inv = 1.0f / sqrtf(len2);
        n[0] = d[0] * inv;
        n[1] = d[1] * inv;
        n[2] = d[2] * inv;
    }
    memcpy(out, n, sizeof n);
}

static TBNI_ALWAYS_INLINE void decode_one(tbn_encoding encoding, const unsigned char *in, unsigned char *out)
{
    tbni_enc_family family = tbni_enc_family_of(encoding);
    int32_t m = tbni_enc_max(encoding);
    int32_t c[3] = { 0, 0, 0 };
    float d[3];
    int k;
    if (family == TBNI_FAMILY_OCT) {
        uint32_t word;
        switch (m) {
        case 127:
            c[0] = sign_extend(in[0], 8);
            c[1] = sign_extend(in[1], 8);
            break;
        case 2047:
            word = (uint32_t)in[0] | (uint32_t)in[1] << 8 | (uint32_t)in[2] << 16;
            c[0] = sign_extend(word & 0xFFFu, 12);
            c[1] = sign_extend(word >> 12, 12);
            break;
        default:
            c[0] = sign_extend(get16(in), 16);
            c[1] = sign_extend(get16(in + 2), 16);
            break;
        }
        for (k = 0; k < 2; k++)
            c[k] = c[k] < -m ? -m : c[k];
        oct_unfold(c[0], c[1], m, d);
    } else {
        int components = family == TBNI_FAMILY_RG ? 2 : 3;
        for (k = 0; k < components; k++) {
            uint32_t raw = (m == 255 || m == 127) ? in[k] : get16(in + 2 * k);
            if (family == TBNI_FAMILY_SNORM) {
                c[k] = sign_extend(raw, m == 127 ? 8 : 16);
                c[k] = c[k] < -m ? -m : c[k];
            } else {
                c[k] = 2 * (int32_t)raw - m;
            }
            d[k] = (float)c[k];
        }
        if (family == TBNI_FAMILY_RG) {
            /* z = sqrt(m^2 - X^2 - Y^2) on the scale of X = 2c - m: exact in float for 8 bits
             * (at most 65025) and in double for 16 bits, so only the square root rounds. */
            if (m == 255) {
                float z2 = (65025.0f - d[0] * d[0]) - d[1] * d[1];
                d[2] = sqrtf(z2 > 0.0f ? z2 : 0.0f);
            } else {
                double x = (double)c[0], y = (double)c[1];
                double z2 = (4294836225.0 - x * x) - y * y;
                d[2] = (float)sqrt(z2 > 0.0 ? z2 : 0.0);
            }
        }
    }
    normalise_to(d, out);
}

static TBNI_ALWAYS_INLINE void encode_run(tbn_encoding encoding, const void *normals, size_t count, size_t stride,
                                           unsigned char *out)
{
    size_t i, size = tbn_encoding_size(encoding);
    for (i = 0; i < count; i++) {
        float v[3];
        tbni_load3(normals, stride, i, v);
        encode_one(encoding, v, out + i * size);
    }
}

static TBNI_ALWAYS_INLINE void decode_run(tbn_encoding encoding, const unsigned char *in, size_t count,
                                           void *normals, size_t stride)
{
    size_t i, size = tbn_encoding_size(encoding);
    for (i = 0; i < count; i++)
        decode_one(encoding, in + i * size, (unsigned char *)normals + i * stride);
}

/* One loop per encoding, so that each is compiled with its constants folded in. */
void tbni_encode_scalar(tbn_encoding encoding, const void *normals, size_t count, size_t stride,
                        unsigned char *out)
{
    switch (encoding) {
#define RUN_CASE(e) case e: encode_run(e, normals, count, stride, out); break;
    TBNI_EACH_ENCODING(RUN_CASE)
#undef RUN_CASE
    default:
        break;
    }
}

void tbni_decode_scalar(tbn_encoding encoding, const unsigned char *in, size_t count, void *normals,
                        size_t stride)
{
    switch (encoding) {
#define RUN_CASE(e) case e: decode_run(e, in, count, normals, stride); break;
    TBNI_EACH_ENCODING(RUN_CASE)
#undef RUN_CASE
    default:
        break;
    }
}

/* ---- Public entry points ---- */

size_t tbn_encoding_size(tbn_encoding encoding)
{
    switch (encoding) {
    case TBN_ENC_UNORM8: case TBN_ENC_SNORM8: case TBN_ENC_OCT24: case TBN_ENC_OCT24_PRECISE:
        return 3;
    case TBN_ENC_UNORM16: case TBN_ENC_SNORM16:
        return 6;
    case TBN_ENC_RG8: case TBN_ENC_OCT16: case TBN_ENC_OCT16_PRECISE:
        return 2;
    case TBN_ENC_RG16: case TBN_ENC_OCT32: case TBN_ENC_OCT32_PRECISE:
        return 4;
    default:
        return 0;
    }
}

static tbn_status check_call(tbn_encoding encoding, const void *encoded, const float *normals, size_t count,
                             size_t stride)
{
    size_t size = tbn_encoding_size(encoding);
    tbn_status status;
    if (size == 0)
        return TBN_E_FORMAT;
    if (!encoded || !normals)
        return TBN_E_NULL;
    status = tbni_check_array(normals, count, stride, 3 * sizeof(float));
    if (status != TBN_OK)
        return status;
    return tbni_check_array(encoded, count, 0, size);
}

/* A kernel stops at a block holding a vector it leaves to the reference (or
 * at a tail shorter than a vector): the reference takes the next
 * RESUME_AFTER normals, which covers the widest block, and the kernel goes on. */
#define RESUME_AFTER 16

typedef size_t (*encode_kernel)(tbn_encoding, const void *, size_t, size_t, unsigned char *);
typedef size_t (*decode_kernel)(tbn_encoding, const unsigned char *, size_t, void *, size_t);

static encode_kernel encode_kernel_at(tbni_level level)
{
    switch (tbni_level_have(level)) {
#if defined(TBNI_AVX2)
    case TBNI_LEVEL_AVX512:
    case TBNI_LEVEL_AVX2: return tbni_encode_avx2;
#endif
#if defined(TBNI_SSE2)
    case TBNI_LEVEL_SSE2: return tbni_encode_sse2;
#endif
    default: return NULL;
    }
}

static decode_kernel decode_kernel_at(tbni_level level)
{
    switch (tbni_level_have(level)) {
#if defined(TBNI_AVX2)
    case TBNI_LEVEL_AVX512:
    case TBNI_LEVEL_AVX2: return tbni_decode_avx2;
#endif
#if defined(TBNI_SSE2)
    case TBNI_LEVEL_SSE2: return tbni_decode_sse2;
#endif
    default: return NULL;
    }
}

void tbni_encode_at(tbni_level level, tbn_encoding encoding, const void *normals, size_t count, size_t stride,
                    unsigned char *out)
{
    const encode_kernel kernel = encode_kernel_at(level);
    const size_t size = tbn_encoding_size(encoding);
    const unsigned char *src = (const unsigned char *)normals;
    size_t i = 0;
    while (kernel && i < count) {
        size_t k;
        i += kernel(encoding, src + i * stride, count - i, stride, out + i * size);
        k = count - i < RESUME_AFTER ? count - i : RESUME_AFTER;
        tbni_encode_scalar(encoding, src + i * stride, k, stride, out + i * size);
        i += k;
    }
    if (i < count)
        tbni_encode_scalar(encoding, src + i * stride, count - i, stride, out + i * size);
}

void tbni_decode_at(tbni_level level, tbn_encoding encoding, const unsigned char *in, size_t count,
                    void *normals, size_t stride)
{
    const decode_kernel kernel = decode_kernel_at(level);
    const size_t size = tbn_encoding_size(encoding);
    unsigned char *dst = (unsigned char *)normals;
    size_t i = 0, done;
    if (!kernel) {
        tbni_decode_scalar(encoding, in, count, normals, stride);
        return;
    }
    if (stride == 12 && count >= TBNI_ENCODE_STREAM_MIN) {
        /* Up to the first aligned normal, so that the kernel may stream. */
        while (i < count && (uintptr_t)(dst + 12 * i) % TBNI_ENCODE_STREAM_ALIGN != 0 &&
               i < TBNI_ENCODE_STREAM_ALIGN)
            i++;
        if (i == TBNI_ENCODE_STREAM_ALIGN)
            i = 0; /* not 4-byte aligned: never aligns, so no streaming */
        tbni_decode_scalar(encoding, in, i, normals, stride);
    }
    done = kernel(encoding, in + i * size, count - i, dst + i * stride, stride);
    i += done;
    tbni_decode_scalar(encoding, in + i * size, count - i, dst + i * stride, stride);
}

tbn_status tbn_encode_normals(tbn_encoding encoding, const float *normals, size_t count, size_t stride, void *out)
{
    tbn_status status = check_call(encoding, out, normals, count, stride);
    if (status != TBN_OK)
        return status;
    tbni_encode_at(TBNI_LEVEL_BEST, encoding, normals, count, tbni_stride(stride, 3 * sizeof(float)),
                   (unsigned char *)out);
    return TBN_OK;
}

tbn_status tbn_decode_normals(tbn_encoding encoding, const void *in, size_t count, float *normals, size_t stride)
{
    tbn_status status = check_call(encoding, in, normals, count, stride);
    if (status != TBN_OK)
        return status;
    tbni_decode_at(TBNI_LEVEL_BEST, encoding, (const unsigned char *)in, count, normals,
                   tbni_stride(stride, 3 * sizeof(float)));
    return TBN_OK;
}

void tbn_oct_encode(const float n[3], float e[2])
{
    float v[3], p[3], out[2];
    if (!n || !e)
        return;
    tbni_getf(v, n, 3);
    oct_project(v, p, out);
    tbni_putf(e, out, 2);
}

void tbn_oct_decode(const float e[2], float n[3])
{
    float x, y, z, d[3], c[2];
    if (!e || !n)
        return;
    tbni_getf(c, e, 2);
    x = c[0] != c[0] ? 0.0f : clamp_unit(c[0]);
    y = c[1] != c[1] ? 0.0f : clamp_unit(c[1]);
    z = 1.0f - fabsf(x) - fabsf(y);
    if (z < 0.0f) {
        d[0] = (1.0f - fabsf(y)) * sign_not_zero(x);
        d[1] = (1.0f - fabsf(x)) * sign_not_zero(y);
    } else {
        d[0] = x;
        d[1] = y;
    }
    d[2] = z;
    normalise_to(d, (unsigned char *)n);
}
