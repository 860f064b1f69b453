/*
 * The kernel vocabulary on AVX-512F: 16 float lanes, the names of
 * lib/simd_sse2.h (which says what they promise) that AVX-512F gives without
 * the DQ or BW extensions. Comparisons return a vector of lane masks, as on
 * the other ISAs, so that bodies are written once; the compiler folds the
 * round trip through the mask registers where it can. Doubles (vd, the D_
 * names) have W / 2 lanes; there are no gathering loads yet: no AVX-512
 * kernel needs them.
 */
#ifndef TBN_SIMD_VOCABULARY
#define TBN_SIMD_VOCABULARY "avx512"

#include <immintrin.h>

typedef __m512 vf;
typedef __m512i vi;
#define W 16

#define KATTR TBNI_TARGET_AVX512
#define KFN static inline TBNI_TARGET_AVX512
#define KFN_LOOP static TBNI_ALWAYS_INLINE TBNI_TARGET_AVX512
#define KFN_EXPORT TBNI_TARGET_AVX512
#define KNAME(name) name##_avx512
#define KLEVEL TBNI_LEVEL_AVX512

#define F_SET1 _mm512_set1_ps
#define F_ZERO _mm512_setzero_ps
#define F_LOADU _mm512_loadu_ps
#define F_STOREU _mm512_storeu_ps
#define F_STREAM _mm512_stream_ps
#define F_ADD _mm512_add_ps
#define F_SUB _mm512_sub_ps
#define F_MUL _mm512_mul_ps
#define F_DIV _mm512_div_ps
#define F_SQRT _mm512_sqrt_ps
#define F_MIN _mm512_min_ps
#define F_MAX _mm512_max_ps
#define F_CVTT _mm512_cvttps_epi32
#define F_MULADD _mm512_fmadd_ps
#define F_NMULADD _mm512_fnmadd_ps
#define F_MULSUB _mm512_fmsub_ps
#define CAST_FI _mm512_castps_si512
#define CAST_IF _mm512_castsi512_ps
/* AVX-512F has the bitwise operations on integers only. */
#define F_AND(a, b) _mm512_castsi512_ps(_mm512_and_si512(_mm512_castps_si512(a), _mm512_castps_si512(b)))
#define F_OR(a, b) _mm512_castsi512_ps(_mm512_or_si512(_mm512_castps_si512(a), _mm512_castps_si512(b)))
#define F_XOR(a, b) _mm512_castsi512_ps(_mm512_xor_si512(_mm512_castps_si512(a), _mm512_castps_si512(b)))
#define F_ANDNOT(a, b) _mm512_castsi512_ps(_mm512_andnot_si512(_mm512_castps_si512(a), _mm512_castps_si512(b)))
#define V_MASK_TO_F(m) _mm512_castsi512_ps(_mm512_maskz_mov_epi32((m), _mm512_set1_epi32(-1)))
#define F_CMPLT(a, b) V_MASK_TO_F(_mm512_cmp_ps_mask((a), (b), _CMP_LT_OQ))
#define F_CMPLE(a, b) V_MASK_TO_F(_mm512_cmp_ps_mask((a), (b), _CMP_LE_OQ))
#define F_CMPGE(a, b) V_MASK_TO_F(_mm512_cmp_ps_mask((a), (b), _CMP_GE_OQ))
#define F_CMPGT(a, b) V_MASK_TO_F(_mm512_cmp_ps_mask((a), (b), _CMP_GT_OQ))
#define F_CMPEQ(a, b) V_MASK_TO_F(_mm512_cmp_ps_mask((a), (b), _CMP_EQ_OQ))
#define F_MOVEMASK(v) ((int)_mm512_cmplt_epi32_mask(_mm512_castps_si512(v), _mm512_setzero_si512()))

#define I_SET1 _mm512_set1_epi32
#define I_ZERO _mm512_setzero_si512
#define I_CVT _mm512_cvtepi32_ps
#define I_ADD _mm512_add_epi32
#define I_SUB _mm512_sub_epi32
#define I_AND _mm512_and_si512
#define I_OR _mm512_or_si512
#define I_XOR _mm512_xor_si512
#define I_ANDNOT _mm512_andnot_si512
/* a where mask (a compare's result) is all ones, else b: bitwise mask ? a : b. */
#define I_SELECT(mask, a, b) _mm512_ternarylogic_epi32((mask), (a), (b), 0xca)
/* The shift counts are unsigned here, int on the other ISAs. */
#define I_SLLI(v, n) _mm512_slli_epi32((v), (unsigned)(n))
#define I_SRAI(v, n) _mm512_srai_epi32((v), (unsigned)(n))
#define I_SRLI(v, n) _mm512_srli_epi32((v), (unsigned)(n))
#define I_ABS _mm512_abs_epi32
#define I_MAX _mm512_max_epi32
#define I_LOADU(p) _mm512_loadu_si512((const void *)(p))
#define I_STOREU(p, v) _mm512_storeu_si512((void *)(p), (v))
#define V_PREFETCH(p) _mm_prefetch((const char *)(p), _MM_HINT_T0)
#define I_STREAM(p, v) _mm512_stream_si512((void *)(p), (v))

KFN vf v_load_u8(const unsigned char *p)
{
    return _mm512_cvtepi32_ps(_mm512_cvtepu8_epi32(_mm_loadu_si128((const __m128i *)(const void *)p)));
}

KFN vf v_load_u16(const unsigned char *p)
{
    return _mm512_cvtepi32_ps(_mm512_cvtepu16_epi32(_mm256_loadu_si256((const __m256i *)(const void *)p)));
}

KFN void v_store_low16(unsigned char *out, vi v)
{
    _mm256_storeu_si256((__m256i *)(void *)out, _mm512_cvtepi32_epi16(v));
}

KFN void v_store_interleaved32(unsigned char *out, vi a, vi b)
{
    /* unpack works within 128-bit lanes: reorder the 64-bit pairs after it. */
    __m512i lo = _mm512_unpacklo_epi32(a, b), hi = _mm512_unpackhi_epi32(a, b);
    __m512i first = _mm512_set_epi64(11, 10, 3, 2, 9, 8, 1, 0), second = _mm512_set_epi64(15, 14, 7, 6, 13, 12, 5, 4);
    _mm512_storeu_si512((void *)out, _mm512_permutex2var_epi64(lo, first, hi));
    _mm512_storeu_si512((void *)(out + 64), _mm512_permutex2var_epi64(lo, second, hi));
}

/* Four triples per 128-bit quarter, as lib/simd_sse2.h interleaves them. */
#define TBNI_V_OWN_STORE3 1
KFN void v_store3(unsigned char *p, vf x, vf y, vf z, int streaming)
{
    int q;
    (void)streaming; /* 48-byte quarters: never aligned for streaming */
    for (q = 0; q < 4; q++) {
        __m128 qx, qy, qz, a, b, t, u, v;
        float *f = (float *)(void *)(p + 48 * q);
        switch (q) {
        case 0:
            qx = _mm512_extractf32x4_ps(x, 0), qy = _mm512_extractf32x4_ps(y, 0), qz = _mm512_extractf32x4_ps(z, 0);
            break;
        case 1:
            qx = _mm512_extractf32x4_ps(x, 1), qy = _mm512_extractf32x4_ps(y, 1), qz = _mm512_extractf32x4_ps(z, 1);
            break;
        case 2:
            qx = _mm512_extractf32x4_ps(x, 2), qy = _mm512_extractf32x4_ps(y, 2), qz = _mm512_extractf32x4_ps(z, 2);
            break;
        default:
            qx = _mm512_extractf32x4_ps(x, 3), qy = _mm512_extractf32x4_ps(y, 3), qz = _mm512_extractf32x4_ps(z, 3);
            break;
        }
        a = _mm_unpacklo_ps(qx, qy);
        b = _mm_unpackhi_ps(qx, qy);
        t = _mm_shuffle_ps(qz, a, _MM_SHUFFLE(2, 2, 0, 0));
        u = _mm_shuffle_ps(a, qz, _MM_SHUFFLE(1, 1, 3, 3));
        v = _mm_shuffle_ps(qz, b, _MM_SHUFFLE(3, 2, 3, 2));
        _mm_storeu_ps(f, _mm_shuffle_ps(a, t, _MM_SHUFFLE(2, 0, 1, 0)));
        _mm_storeu_ps(f + 4, _mm_shuffle_ps(u, b, _MM_SHUFFLE(1, 0, 2, 0)));
        _mm_storeu_ps(f + 8, _mm_shuffle_ps(v, v, _MM_SHUFFLE(1, 3, 2, 0)));
    }
}

KFN vf v_finite_or_zero(vf h)
{
    return _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(_mm512_sub_ps(h, h), _mm512_setzero_ps(), _CMP_EQ_OQ), h);
}

/* ---- Doubles: W / 2 lanes, the D_ names of lib/simd_sse2.h ---- */

typedef __m512d vd;

#define CAST_DI _mm512_castpd_si512 /* a double vector's bits as 32-bit integers, low half first */
#define CAST_ID _mm512_castsi512_pd
#define D_SET1 _mm512_set1_pd
#define D_ZERO _mm512_setzero_pd
#define D_STOREU _mm512_storeu_pd
#define D_LOADU _mm512_loadu_pd
#define D_ROUND_F(v) _mm512_cvtps_pd(_mm512_cvtpd_ps(v))
#define D_ADD _mm512_add_pd
#define D_SUB _mm512_sub_pd
#define D_MUL _mm512_mul_pd
/* For exact products only, as in lib/simd_sse2.h. */
#define D_MULADD(a, b, c) _mm512_fmadd_pd((a), (b), (c))
#define D_MULSUB(a, b, c) _mm512_fmsub_pd((a), (b), (c))
#define D_DIV _mm512_div_pd
#define D_SQRT _mm512_sqrt_pd
/* AVX-512F's bitwise operations are on integers (the pd forms are DQ's). */
#define D_AND(a, b) CAST_ID(_mm512_and_si512(CAST_DI(a), CAST_DI(b)))
#define D_OR(a, b) CAST_ID(_mm512_or_si512(CAST_DI(a), CAST_DI(b)))
#define D_ANDNOT(a, b) CAST_ID(_mm512_andnot_si512(CAST_DI(a), CAST_DI(b)))
#define V_MASK_TO_D(m) CAST_ID(_mm512_maskz_mov_epi64((m), _mm512_set1_epi64(-1)))
#define D_CMPLE(a, b) V_MASK_TO_D(_mm512_cmp_pd_mask((a), (b), _CMP_LE_OQ))
#define D_CMPLT(a, b) V_MASK_TO_D(_mm512_cmp_pd_mask((a), (b), _CMP_LT_OQ))
#define D_SELECT(mask, a, b) CAST_ID(_mm512_ternarylogic_epi64(CAST_DI(mask), CAST_DI(a), CAST_DI(b), 0xca))
#define D_MOVEMASK(v) ((int)_mm512_cmplt_epi64_mask(CAST_DI(v), _mm512_setzero_si512()))
#define F_TO_D_LO(v) _mm512_cvtps_pd(_mm512_castps512_ps256(v))
#define F_TO_D_HI(v) _mm512_cvtps_pd(_mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(v), 1)))
#define D_LOAD_F(p) _mm512_cvtps_pd(_mm256_loadu_ps(p))

KFN vf v_d_to_f(vd lo, vd hi)
{
    __m512d l = _mm512_castps_pd(_mm512_castps256_ps512(_mm512_cvtpd_ps(lo)));
    return _mm512_castpd_ps(_mm512_insertf64x4(l, _mm256_castps_pd(_mm512_cvtpd_ps(hi)), 1));
}

/* ---- End of the doubles ---- */

#include "simd_generic.h"

#else
#error "one SIMD vocabulary per translation unit"
#endif
