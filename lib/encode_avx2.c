/*
 * The normal-encoding kernels on AVX2, eight normals a step, chosen per call
 * when tbni_have_avx2() says the CPU runs them. The arithmetic is
 * encode_kernels.c, shared with the SSE2 build; this file supplies the
 * vector operations and the layout changes. Although the target includes FMA
 * (the library's AVX2 convention), no multiply-add is fused: the kernels use
 * separate multiplies and adds and lib/internal.h turns contraction off, which
 * is what keeps them bit-identical to the scalar reference.
 */
#include "encode_internal.h"

#if defined(TBNI_AVX2)

#include <float.h>
#include <immintrin.h>

#define TBNI_TARGET __attribute__((target("avx2,fma")))

typedef __m256 vf;
typedef __m256i vi;
#define W 8
#define KFN static inline TBNI_TARGET
#define KFN_LOOP static TBNI_ALWAYS_INLINE TBNI_TARGET
#define KFN_EXPORT TBNI_TARGET
#define KNAME(name) tbni_##name##_avx2

#define F_SET1 _mm256_set1_ps
#define F_LOADU _mm256_loadu_ps
#define F_STOREU _mm256_storeu_ps
#define F_ADD _mm256_add_ps
#define F_SUB _mm256_sub_ps
#define F_MUL _mm256_mul_ps
#define F_DIV _mm256_div_ps
#define F_SQRT _mm256_sqrt_ps
#define F_MIN _mm256_min_ps
#define F_MAX _mm256_max_ps
#define F_AND _mm256_and_ps
#define F_OR _mm256_or_ps
#define F_ANDNOT _mm256_andnot_ps
#define F_CMPLT(a, b) _mm256_cmp_ps((a), (b), _CMP_LT_OQ)
#define F_CMPLE(a, b) _mm256_cmp_ps((a), (b), _CMP_LE_OQ)
#define F_CMPGE(a, b) _mm256_cmp_ps((a), (b), _CMP_GE_OQ)
#define F_CMPGT(a, b) _mm256_cmp_ps((a), (b), _CMP_GT_OQ)
#define F_CMPEQ(a, b) _mm256_cmp_ps((a), (b), _CMP_EQ_OQ)
#define F_MOVEMASK _mm256_movemask_ps
#define F_CVTT _mm256_cvttps_epi32
#define I_CVT _mm256_cvtepi32_ps
#define CAST_FI _mm256_castps_si256
#define I_SET1 _mm256_set1_epi32
#define I_ADD _mm256_add_epi32
#define I_SUB _mm256_sub_epi32
#define I_AND _mm256_and_si256
#define I_OR _mm256_or_si256
#define I_XOR _mm256_xor_si256
#define I_ANDNOT _mm256_andnot_si256
#define I_SLLI _mm256_slli_epi32
#define I_SRAI _mm256_srai_epi32
#define I_SRLI _mm256_srli_epi32
#define I_CMPGT _mm256_cmpgt_epi32
#define I_CMPEQ _mm256_cmpeq_epi32
#define I_ABS _mm256_abs_epi32
#define I_SIGN _mm256_sign_epi32 /* t negated where a < 0, 0 where a = 0 */
#define I_MAX _mm256_max_epi32

/* Interleaved x, y, z of eight normals (three registers, in0 = floats 0-7,
 * ...) to one register per component and back, with one lane-crossing
 * permute per register and blends for the rest: blends run on three ports,
 * shuffles on one, so this beats the in-lane shuffle transpose of SSE2. In
 * register k, component c of normal i sits at lane (3 i + c) mod 8; the
 * blend masks pick those lanes, the permutes put the normals in order. */
#define MASK_147 0x92 /* lanes 1, 4, 7 */
#define MASK_25 0x24  /* lanes 2, 5 */
#define MASK_036 0x49 /* lanes 0, 3, 6 */

static inline TBNI_TARGET void load3_packed(const unsigned char *p, vf *x, vf *y, vf *z)
{
    const float *f = (const float *)(const void *)p;
    vf in0 = _mm256_loadu_ps(f), in1 = _mm256_loadu_ps(f + 8), in2 = _mm256_loadu_ps(f + 16);
    vf mx = _mm256_blend_ps(_mm256_blend_ps(in0, in1, MASK_147), in2, MASK_25);
    vf my = _mm256_blend_ps(_mm256_blend_ps(in0, in1, MASK_25), in2, MASK_036);
    vf mz = _mm256_blend_ps(_mm256_blend_ps(in0, in1, MASK_036), in2, MASK_147);
    *x = _mm256_permutevar8x32_ps(mx, _mm256_setr_epi32(0, 3, 6, 1, 4, 7, 2, 5));
    *y = _mm256_permutevar8x32_ps(my, _mm256_setr_epi32(1, 4, 7, 2, 5, 0, 3, 6));
    *z = _mm256_permutevar8x32_ps(mz, _mm256_setr_epi32(2, 5, 0, 3, 6, 1, 4, 7));
}

static inline TBNI_TARGET void interleave3(vf x, vf y, vf z, vf out[3])
{
    vf px = _mm256_permutevar8x32_ps(x, _mm256_setr_epi32(0, 3, 6, 1, 4, 7, 2, 5));
    vf py = _mm256_permutevar8x32_ps(y, _mm256_setr_epi32(5, 0, 3, 6, 1, 4, 7, 2));
    vf pz = _mm256_permutevar8x32_ps(z, _mm256_setr_epi32(2, 5, 0, 3, 6, 1, 4, 7));
    out[0] = _mm256_blend_ps(_mm256_blend_ps(px, py, MASK_147), pz, MASK_25);
    out[1] = _mm256_blend_ps(_mm256_blend_ps(px, py, MASK_25), pz, MASK_036);
    out[2] = _mm256_blend_ps(_mm256_blend_ps(px, py, MASK_036), pz, MASK_147);
}

/* streaming: non-temporal stores, p then 32-byte aligned. */
static inline TBNI_TARGET void store3_packed(unsigned char *p, vf x, vf y, vf z, int streaming)
{
    float *f = (float *)(void *)p;
    vf out[3];
    int k;
    interleave3(x, y, z, out);
    for (k = 0; k < 3; k++) {
        if (streaming)
            _mm256_stream_ps(f + 8 * k, out[k]);
        else
            _mm256_storeu_ps(f + 8 * k, out[k]);
    }
}

static inline TBNI_TARGET void load_words(size_t size, const unsigned char *in, vi *w0, vi *w1)
{
    uint32_t t0[W], t1[W];
    int j;
    *w1 = _mm256_setzero_si256();
    switch (size) {
    case 4:
        *w0 = _mm256_loadu_si256((const __m256i *)(const void *)in);
        return;
    case 2:
        *w0 = _mm256_cvtepu16_epi32(_mm_loadu_si128((const __m128i *)(const void *)in));
        return;
    case 3: {
        /* Bytes 0-15 and 8-23: the 24 bytes of the block without reading past it. */
        const __m256i spread = _mm256_setr_epi8(0, 1, 2, -1, 3, 4, 5, -1, 6, 7, 8, -1, 9, 10, 11, -1,
                                                4, 5, 6, -1, 7, 8, 9, -1, 10, 11, 12, -1, 13, 14, 15, -1);
        __m256i v = _mm256_inserti128_si256(
            _mm256_castsi128_si256(_mm_loadu_si128((const __m128i *)(const void *)in)),
            _mm_loadu_si128((const __m128i *)(const void *)(in + 8)), 1);
        *w0 = _mm256_shuffle_epi8(v, spread);
        return;
    }
    default:
        for (j = 0; j < W; j++) {
            memcpy(&t0[j], in + 6 * j, 4);
            t1[j] = (uint32_t)in[6 * j + 4] | (uint32_t)in[6 * j + 5] << 8;
        }
        *w0 = _mm256_loadu_si256((const __m256i *)(const void *)t0);
        *w1 = _mm256_loadu_si256((const __m256i *)(const void *)t1);
        return;
    }
}

static inline TBNI_TARGET void store_words(size_t size, unsigned char *out, vi w0, vi w1)
{
    uint32_t t0[W], t1[W];
    int j;
    switch (size) {
    case 4:
        _mm256_storeu_si256((__m256i *)(void *)out, w0);
        return;
    case 2: {
        /* Biased into int16 range so the signed saturating pack keeps every value. */
        vi biased = _mm256_sub_epi32(w0, _mm256_set1_epi32(32768));
        __m128i packed = _mm_packs_epi32(_mm256_castsi256_si128(biased), _mm256_extracti128_si256(biased, 1));
        _mm_storeu_si128((__m128i *)(void *)out, _mm_xor_si128(packed, _mm_set1_epi16(-32768)));
        return;
    }
    case 3: {
        const __m256i gather = _mm256_setr_epi8(0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1,
                                                0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1);
        unsigned char t[32];
        _mm256_storeu_si256((__m256i *)(void *)t, _mm256_shuffle_epi8(w0, gather));
        memcpy(out, t, 12);
        memcpy(out + 12, t + 16, 12);
        return;
    }
    default:
        _mm256_storeu_si256((__m256i *)(void *)t0, w0);
        _mm256_storeu_si256((__m256i *)(void *)t1, w1);
        for (j = 0; j < W; j++) {
            memcpy(out + 6 * j, &t0[j], 4);
            memcpy(out + 6 * j + 4, &t1[j], 2);
        }
        return;
    }
}

static inline TBNI_TARGET vf rg16_z(vi x, vi y)
{
    const __m256d m2 = _mm256_set1_pd(4294836225.0), zero = _mm256_setzero_pd();
    __m256d xl = _mm256_cvtepi32_pd(_mm256_castsi256_si128(x)), xh = _mm256_cvtepi32_pd(_mm256_extracti128_si256(x, 1));
    __m256d yl = _mm256_cvtepi32_pd(_mm256_castsi256_si128(y)), yh = _mm256_cvtepi32_pd(_mm256_extracti128_si256(y, 1));
    __m256d zl = _mm256_sub_pd(_mm256_sub_pd(m2, _mm256_mul_pd(xl, xl)), _mm256_mul_pd(yl, yl));
    __m256d zh = _mm256_sub_pd(_mm256_sub_pd(m2, _mm256_mul_pd(xh, xh)), _mm256_mul_pd(yh, yh));
    zl = _mm256_sqrt_pd(_mm256_max_pd(zl, zero));
    zh = _mm256_sqrt_pd(_mm256_max_pd(zh, zero));
    return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm256_cvtpd_ps(zl)), _mm256_cvtpd_ps(zh), 1);
}

#include "encode_kernels.c"

#else
typedef int tbni_encode_avx2_not_built;
#endif
