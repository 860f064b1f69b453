/*
 * The kernel vocabulary on AVX2 with FMA: 8 float lanes (4 double lanes),
 * the names of lib/simd_sse2.h (which says what they promise). Every function
 * carries the AVX2 target attribute: a kernel of this unit may run only where
 * tbni_level_have(TBNI_LEVEL_AVX2) says so. Multiply and add stay separate
 * (lib/internal.h turns contraction off) except in the F_MULADD family.
 */
#ifndef TBN_SIMD_VOCABULARY
#define TBN_SIMD_VOCABULARY "avx2"

#include <immintrin.h>

typedef __m256 vf;
typedef __m256i vi;
typedef __m256d vd;
#define W 8

#define KATTR TBNI_TARGET_AVX2
#define KFN static inline TBNI_TARGET_AVX2
#define KFN_LOOP static TBNI_ALWAYS_INLINE TBNI_TARGET_AVX2
#define KFN_EXPORT TBNI_TARGET_AVX2
#define KNAME(name) name##_avx2
#define KLEVEL TBNI_LEVEL_AVX2

#define F_SET1 _mm256_set1_ps
#define F_ZERO _mm256_setzero_ps
#define F_LOADU _mm256_loadu_ps
#define F_STOREU _mm256_storeu_ps
#define F_STREAM _mm256_stream_ps
#define F_ADD _mm256_add_ps
#define F_SUB _mm256_sub_ps
#define F_MUL _mm256_mul_ps
#define F_DIV _mm256_div_ps
#define F_SQRT _mm256_sqrt_ps
#define F_MIN _mm256_min_ps
#define F_MAX _mm256_max_ps
#define F_AND _mm256_and_ps
#define F_OR _mm256_or_ps
#define F_XOR _mm256_xor_ps
#define F_ANDNOT _mm256_andnot_ps
#define F_CMPLT(a, b) _mm256_cmp_ps((a), (b), _CMP_LT_OQ)
#define F_CMPLE(a, b) _mm256_cmp_ps((a), (b), _CMP_LE_OQ)
#define F_CMPGE(a, b) _mm256_cmp_ps((a), (b), _CMP_GE_OQ)
#define F_CMPGT(a, b) _mm256_cmp_ps((a), (b), _CMP_GT_OQ)
#define F_CMPEQ(a, b) _mm256_cmp_ps((a), (b), _CMP_EQ_OQ)
#define F_MOVEMASK _mm256_movemask_ps
#define F_CVTT _mm256_cvttps_epi32
#define F_MULADD _mm256_fmadd_ps
#define F_NMULADD _mm256_fnmadd_ps
#define F_MULSUB _mm256_fmsub_ps
#define CAST_FI _mm256_castps_si256
#define CAST_IF _mm256_castsi256_ps
#define CAST_DI _mm256_castpd_si256 /* a double vector's bits as 32-bit integers, low half first */

#define I_SET1 _mm256_set1_epi32
#define I_ZERO _mm256_setzero_si256
#define I_CVT _mm256_cvtepi32_ps
#define I_ADD _mm256_add_epi32
#define I_SUB _mm256_sub_epi32
#define I_AND _mm256_and_si256
#define I_OR _mm256_or_si256
#define I_XOR _mm256_xor_si256
#define I_ANDNOT _mm256_andnot_si256
/* a where mask (a compare's result) is all ones, else b. */
#define I_SELECT(mask, a, b) _mm256_blendv_epi8((b), (a), (mask))
#define I_SLLI _mm256_slli_epi32
#define I_SRAI _mm256_srai_epi32
#define I_SRLI _mm256_srli_epi32
#define I_CMPGT _mm256_cmpgt_epi32
#define I_CMPEQ _mm256_cmpeq_epi32
#define I_ABS _mm256_abs_epi32
#define I_SIGN _mm256_sign_epi32 /* t negated where a < 0, 0 where a = 0 */
#define I_MAX _mm256_max_epi32
#define I_LOADU(p) _mm256_loadu_si256((const __m256i *)(const void *)(p))
#define I_STOREU(p, v) _mm256_storeu_si256((__m256i *)(void *)(p), (v))
#define I_STREAM(p, v) _mm256_stream_si256((__m256i *)(void *)(p), (v))

#define D_SET1 _mm256_set1_pd
#define D_ZERO _mm256_setzero_pd
#define D_STOREU _mm256_storeu_pd
#define D_LOADU _mm256_loadu_pd
/* Rounded to float and widened back: the value a float variable holds. */
#define D_ROUND_F(v) _mm256_cvtps_pd(_mm256_cvtpd_ps(v))
#define D_ADD _mm256_add_pd
#define D_SUB _mm256_sub_pd
#define D_MUL _mm256_mul_pd
/* For exact products only, as in lib/simd_sse2.h. */
#define D_MULADD(a, b, c) _mm256_fmadd_pd((a), (b), (c))
#define D_MULSUB(a, b, c) _mm256_fmsub_pd((a), (b), (c))
#define D_DIV _mm256_div_pd
#define D_SQRT _mm256_sqrt_pd
#define D_MAX _mm256_max_pd
#define D_MIN _mm256_min_pd
#define D_AND _mm256_and_pd
#define D_OR _mm256_or_pd
#define D_ANDNOT _mm256_andnot_pd
#define D_CMPLE(a, b) _mm256_cmp_pd((a), (b), _CMP_LE_OQ)
#define D_CMPLT(a, b) _mm256_cmp_pd((a), (b), _CMP_LT_OQ)
#define F_TO_D_LO(v) _mm256_cvtps_pd(_mm256_castps256_ps128(v))
#define F_TO_D_HI(v) _mm256_cvtps_pd(_mm256_extractf128_ps((v), 1))
/* W / 2 floats at p (any alignment), widened. */
#define D_LOAD_F(p) _mm256_cvtps_pd(_mm_loadu_ps(p))

#define D_CMPGE(a, b) _mm256_cmp_pd((a), (b), _CMP_GE_OQ)
#define D_SELECT(mask, a, b) _mm256_blendv_pd((b), (a), (mask))
#define D_MOVEMASK _mm256_movemask_pd
#define I_TO_D_LO(v) _mm256_cvtepi32_pd(_mm256_castsi256_si128(v))
#define I_TO_D_HI(v) _mm256_cvtepi32_pd(_mm256_extracti128_si256((v), 1))
#define I_MULLO _mm256_mullo_epi32
#define I_MIN _mm256_min_epi32
#define I_SRLV _mm256_srlv_epi32

KFN vi v_d_cvtt_i(vd lo, vd hi)
{
    return _mm256_set_m128i(_mm256_cvttpd_epi32(hi), _mm256_cvttpd_epi32(lo));
}

KFN vf v_d_to_f(vd lo, vd hi)
{
    return _mm256_set_m128(_mm256_cvtpd_ps(hi), _mm256_cvtpd_ps(lo));
}

KFN vf v_gather_f32(const void *base, vi byte_offsets)
{
    return _mm256_i32gather_ps((const float *)base, byte_offsets, 1);
}

KFN vi v_gather_i32(const void *base, vi byte_offsets)
{
    return _mm256_i32gather_epi32((const int *)base, byte_offsets, 1);
}

KFN vf F_RSQRT_NR(vf a)
{
    vf r = _mm256_rsqrt_ps(a);
    vf half_ar = _mm256_mul_ps(_mm256_mul_ps(a, _mm256_set1_ps(0.5f)), r);
    return _mm256_mul_ps(r, _mm256_fnmadd_ps(half_ar, r, _mm256_set1_ps(1.5f)));
}

KFN vf v_load_u8(const unsigned char *p)
{
    return _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(_mm_loadl_epi64((const __m128i *)(const void *)p)));
}

KFN vf v_load_u16(const unsigned char *p)
{
    return _mm256_cvtepi32_ps(_mm256_cvtepu16_epi32(_mm_loadu_si128((const __m128i *)(const void *)p)));
}

KFN void v_store_low16(unsigned char *out, vi v)
{
    v = _mm256_srai_epi32(_mm256_slli_epi32(v, 16), 16);
    v = _mm256_permute4x64_epi64(_mm256_packs_epi32(v, v), 0x08);
    _mm_storeu_si128((__m128i *)(void *)out, _mm256_castsi256_si128(v));
}

KFN void v_store_interleaved32(unsigned char *out, vi a, vi b)
{
    __m256i lo = _mm256_unpacklo_epi32(a, b), hi = _mm256_unpackhi_epi32(a, b);
    _mm256_storeu_si256((__m256i *)(void *)out, _mm256_permute2x128_si256(lo, hi, 0x20));
    _mm256_storeu_si256((__m256i *)(void *)(out + 32), _mm256_permute2x128_si256(lo, hi, 0x31));
}

/* Interleaved x, y, z of eight triples (three registers) to one register per
 * component and back, with one lane-crossing permute per register and blends
 * for the rest: blends run on three ports, shuffles on one, so this beats an
 * in-lane shuffle transpose. In register k, component c of triple i sits at
 * lane (3 i + c) mod 8; the blend masks pick those lanes, the permutes put
 * the triples in order. */
#define V_MASK_147 0x92 /* lanes 1, 4, 7 */
#define V_MASK_25 0x24  /* lanes 2, 5 */
#define V_MASK_036 0x49 /* lanes 0, 3, 6 */

KFN void v_load3(const unsigned char *p, vf *x, vf *y, vf *z)
{
    const float *f = (const float *)(const void *)p;
    vf in0 = _mm256_loadu_ps(f), in1 = _mm256_loadu_ps(f + 8), in2 = _mm256_loadu_ps(f + 16);
    vf mx = _mm256_blend_ps(_mm256_blend_ps(in0, in1, V_MASK_147), in2, V_MASK_25);
    vf my = _mm256_blend_ps(_mm256_blend_ps(in0, in1, V_MASK_25), in2, V_MASK_036);
    vf mz = _mm256_blend_ps(_mm256_blend_ps(in0, in1, V_MASK_036), in2, V_MASK_147);
    *x = _mm256_permutevar8x32_ps(mx, _mm256_setr_epi32(0, 3, 6, 1, 4, 7, 2, 5));
    *y = _mm256_permutevar8x32_ps(my, _mm256_setr_epi32(1, 4, 7, 2, 5, 0, 3, 6));
    *z = _mm256_permutevar8x32_ps(mz, _mm256_setr_epi32(2, 5, 0, 3, 6, 1, 4, 7));
}

KFN void v_interleave3(vf x, vf y, vf z, vf out[3])
{
    vf px = _mm256_permutevar8x32_ps(x, _mm256_setr_epi32(0, 3, 6, 1, 4, 7, 2, 5));
    vf py = _mm256_permutevar8x32_ps(y, _mm256_setr_epi32(5, 0, 3, 6, 1, 4, 7, 2));
    vf pz = _mm256_permutevar8x32_ps(z, _mm256_setr_epi32(2, 5, 0, 3, 6, 1, 4, 7));
    out[0] = _mm256_blend_ps(_mm256_blend_ps(px, py, V_MASK_147), pz, V_MASK_25);
    out[1] = _mm256_blend_ps(_mm256_blend_ps(px, py, V_MASK_25), pz, V_MASK_036);
    out[2] = _mm256_blend_ps(_mm256_blend_ps(px, py, V_MASK_036), pz, V_MASK_147);
}

#include "simd_generic.h"

/* Other strides gather, where the lanes' byte offsets fit the gather's
 * 32-bit indices. */
KFN void v_load3_strided(const unsigned char *base, size_t stride, vf *x, vf *y, vf *z)
{
    if (stride == 12) {
        v_load3(base, x, y, z);
    } else if (stride <= INT32_MAX / W) {
        const float *f = (const float *)(const void *)base;
        __m256i offsets = _mm256_mullo_epi32(_mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7), _mm256_set1_epi32((int)stride));
        *x = _mm256_i32gather_ps(f, offsets, 1);
        *y = _mm256_i32gather_ps(f + 1, offsets, 1);
        *z = _mm256_i32gather_ps(f + 2, offsets, 1);
    } else {
        v_load3_lanes(base, stride, x, y, z);
    }
}

KFN void v_load2_strided(const unsigned char *base, size_t stride, vf *u, vf *v)
{
    const float *f = (const float *)(const void *)base;
    if (stride == 8) {
        vf a = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(f)), _mm_loadu_ps(f + 8), 1);
        vf b = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(f + 4)), _mm_loadu_ps(f + 12), 1);
        *u = _mm256_shuffle_ps(a, b, _MM_SHUFFLE(2, 0, 2, 0));
        *v = _mm256_shuffle_ps(a, b, _MM_SHUFFLE(3, 1, 3, 1));
    } else if (stride <= INT32_MAX / W) {
        __m256i offsets = _mm256_mullo_epi32(_mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7), _mm256_set1_epi32((int)stride));
        *u = _mm256_i32gather_ps(f, offsets, 1);
        *v = _mm256_i32gather_ps(f + 1, offsets, 1);
    } else {
        v_load2_lanes(base, stride, u, v);
    }
}

/* A 4 x 4 transpose in each half. */
KFN void v_load4(const float *t, vf *x, vf *y, vf *z, vf *w)
{
    vf t0 = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(t)), _mm_loadu_ps(t + 16), 1);
    vf t1 = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(t + 4)), _mm_loadu_ps(t + 20), 1);
    vf t2 = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(t + 8)), _mm_loadu_ps(t + 24), 1);
    vf t3 = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(t + 12)), _mm_loadu_ps(t + 28), 1);
    vf u0 = _mm256_unpacklo_ps(t0, t1), u1 = _mm256_unpacklo_ps(t2, t3);
    vf u2 = _mm256_unpackhi_ps(t0, t1), u3 = _mm256_unpackhi_ps(t2, t3);
    *x = _mm256_shuffle_ps(u0, u1, _MM_SHUFFLE(1, 0, 1, 0));
    *y = _mm256_shuffle_ps(u0, u1, _MM_SHUFFLE(3, 2, 3, 2));
    *z = _mm256_shuffle_ps(u2, u3, _MM_SHUFFLE(1, 0, 1, 0));
    *w = _mm256_shuffle_ps(u2, u3, _MM_SHUFFLE(3, 2, 3, 2));
}

KFN vf v_finite_or_zero(vf h)
{
    return _mm256_and_ps(_mm256_cmp_ps(_mm256_sub_ps(h, h), _mm256_setzero_ps(), _CMP_EQ_OQ), h);
}

/* ---- xyz triples in double, one triple a value ---- */

typedef __m256d v3d;

KFN v3d v3d_load_f(const unsigned char *p)
{
    return _mm256_cvtps_pd(_mm_loadu_ps((const float *)(const void *)p));
}

KFN v3d v3d_load_f_exact(const unsigned char *p)
{
    __m128 xy = _mm_castsi128_ps(_mm_loadl_epi64((const __m128i *)(const void *)p));
    float z;
    memcpy(&z, p + 8, sizeof z);
    return _mm256_cvtps_pd(_mm_insert_ps(xy, _mm_set_ss(z), 0x20));
}

#define v3d_sub _mm256_sub_pd
#define v3d_mul _mm256_mul_pd
#define v3d_set1 _mm256_set1_pd

KFN int v3d_both_within(v3d a, v3d b, double limit)
{
    const __m256d abs_mask = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
    __m256d m = _mm256_max_pd(_mm256_and_pd(a, abs_mask), _mm256_and_pd(b, abs_mask));
    return (_mm256_movemask_pd(_mm256_cmp_pd(m, _mm256_set1_pd(limit), _CMP_LE_OQ)) & 7) == 7;
}

/* Both triples rounded to float in one register: (a.xyz 0 | b.xyz 0). */
KFN vf v3d_to_f8(v3d a, v3d b)
{
    const vf keep = _mm256_castsi256_ps(_mm256_setr_epi32(-1, -1, -1, 0, -1, -1, -1, 0));
    return _mm256_and_ps(_mm256_insertf128_ps(_mm256_castps128_ps256(_mm256_cvtpd_ps(a)), _mm256_cvtpd_ps(b), 1),
                         keep);
}

#define I_MAXU _mm256_max_epu32
#define I_MINU _mm256_min_epu32

/* Transposes the 4 x 4 blocks in each 128-bit half. */
KFN void v_transpose_halves(vf r0, vf r1, vf r2, vf r3, vf *c0, vf *c1, vf *c2, vf *c3)
{
    vf t0 = _mm256_unpacklo_ps(r0, r1), t1 = _mm256_unpackhi_ps(r0, r1);
    vf t2 = _mm256_unpacklo_ps(r2, r3), t3 = _mm256_unpackhi_ps(r2, r3);
    *c0 = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(1, 0, 1, 0));
    *c1 = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(3, 2, 3, 2));
    *c2 = _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(1, 0, 1, 0));
    *c3 = _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(3, 2, 3, 2));
}

KFN void v_load8_fields(const float *p, vf f[8])
{
    vf a0, a1, a2, a3, b0, b1, b2, b3;
    v_transpose_halves(_mm256_loadu_ps(p), _mm256_loadu_ps(p + 8), _mm256_loadu_ps(p + 16), _mm256_loadu_ps(p + 24),
                       &a0, &a1, &a2, &a3); /* field k of records 0-3 | field k + 4 of records 0-3 */
    v_transpose_halves(_mm256_loadu_ps(p + 32), _mm256_loadu_ps(p + 40), _mm256_loadu_ps(p + 48),
                       _mm256_loadu_ps(p + 56), &b0, &b1, &b2, &b3);
    f[0] = _mm256_permute2f128_ps(a0, b0, 0x20);
    f[4] = _mm256_permute2f128_ps(a0, b0, 0x31);
    f[1] = _mm256_permute2f128_ps(a1, b1, 0x20);
    f[5] = _mm256_permute2f128_ps(a1, b1, 0x31);
    f[2] = _mm256_permute2f128_ps(a2, b2, 0x20);
    f[6] = _mm256_permute2f128_ps(a2, b2, 0x31);
    f[3] = _mm256_permute2f128_ps(a3, b3, 0x20);
    f[7] = _mm256_permute2f128_ps(a3, b3, 0x31);
}

KFN void v_store4(float *t, vf x, vf y, vf z, vf w)
{
    vf l0, l1, l2, l3;
    v_transpose_halves(x, y, z, w, &l0, &l1, &l2, &l3);
    _mm256_storeu_ps(t, _mm256_permute2f128_ps(l0, l1, 0x20));
    _mm256_storeu_ps(t + 8, _mm256_permute2f128_ps(l2, l3, 0x20));
    _mm256_storeu_ps(t + 16, _mm256_permute2f128_ps(l0, l1, 0x31));
    _mm256_storeu_ps(t + 24, _mm256_permute2f128_ps(l2, l3, 0x31));
}

#define V_PREFETCH(p) _mm_prefetch((const char *)(p), _MM_HINT_T0)

#else
#error "one SIMD vocabulary per translation unit"
#endif
