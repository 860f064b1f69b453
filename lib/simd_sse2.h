/*
 * The kernel vocabulary on SSE2: 4 float lanes (2 double lanes). Included by
 * a module's SSE2 translation unit, lib/M_sse2.c, before its kernel body
 * lib/M_body.h; lib/simd_avx2.h and lib/simd_avx512.h define the same names
 * for their ISAs, and doc/internals.md lists them. Each per-ISA unit holds
 * one ISA, which is why the names need no undoing.
 *
 * Every operation is the IEEE operation of its scalar name, lane by lane, so
 * a body that repeats a scalar reference's operations in its order gives its
 * bits. The exceptions say so: F_RSQRT_NR (an estimate) and the multiply-adds
 * F_MULADD, F_NMULADD and F_MULSUB, which round once on ISAs with FMA and
 * twice here, for kernels whose results are not promised bit for bit, or
 * for products that are exact (a float times a power of two, far from
 * overflow and from the subnormal range), where both forms round once, at
 * the same place.
 */
#ifndef TBN_SIMD_VOCABULARY
#define TBN_SIMD_VOCABULARY "sse2"

#include <emmintrin.h>

typedef __m128 vf;   /* W floats */
typedef __m128i vi;  /* W 32-bit integers */
typedef __m128d vd;  /* W / 2 doubles */
#define W 4

#define KATTR
#define KFN static inline
#define KFN_LOOP static TBNI_ALWAYS_INLINE
#define KFN_EXPORT
#define KNAME(name) name##_sse2
#define KLEVEL TBNI_LEVEL_SSE2

#define F_SET1 _mm_set1_ps
#define F_ZERO _mm_setzero_ps
#define F_LOADU _mm_loadu_ps
#define F_STOREU _mm_storeu_ps
#define F_STREAM _mm_stream_ps
#define F_ADD _mm_add_ps
#define F_SUB _mm_sub_ps
#define F_MUL _mm_mul_ps
#define F_DIV _mm_div_ps
#define F_SQRT _mm_sqrt_ps
#define F_MIN _mm_min_ps
#define F_MAX _mm_max_ps
#define F_AND _mm_and_ps
#define F_OR _mm_or_ps
#define F_XOR _mm_xor_ps
#define F_ANDNOT _mm_andnot_ps
#define F_CMPLT _mm_cmplt_ps
#define F_CMPLE _mm_cmple_ps
#define F_CMPGE _mm_cmpge_ps
#define F_CMPGT _mm_cmpgt_ps
#define F_CMPEQ _mm_cmpeq_ps
#define F_MOVEMASK _mm_movemask_ps
#define F_CVTT _mm_cvttps_epi32
#define F_MULADD(a, b, c) _mm_add_ps(_mm_mul_ps((a), (b)), (c))
#define F_NMULADD(a, b, c) _mm_sub_ps((c), _mm_mul_ps((a), (b)))
#define F_MULSUB(a, b, c) _mm_sub_ps(_mm_mul_ps((a), (b)), (c))
#define CAST_FI _mm_castps_si128
#define CAST_IF _mm_castsi128_ps
#define CAST_DI _mm_castpd_si128 /* a double vector's bits as 32-bit integers, low half first */

#define I_SET1 _mm_set1_epi32
#define I_ZERO _mm_setzero_si128
#define I_CVT _mm_cvtepi32_ps
#define I_ADD _mm_add_epi32
#define I_SUB _mm_sub_epi32
#define I_AND _mm_and_si128
#define I_OR _mm_or_si128
#define I_XOR _mm_xor_si128
#define I_ANDNOT _mm_andnot_si128
/* a where mask (a compare's result) is all ones, else b. */
#define I_SELECT(mask, a, b) _mm_or_si128(_mm_and_si128((mask), (a)), _mm_andnot_si128((mask), (b)))
#define I_SLLI _mm_slli_epi32
#define I_SRAI _mm_srai_epi32
#define I_SRLI _mm_srli_epi32
#define I_CMPGT _mm_cmpgt_epi32
#define I_CMPEQ _mm_cmpeq_epi32
#define I_LOADU(p) _mm_loadu_si128((const __m128i *)(const void *)(p))
#define I_STOREU(p, v) _mm_storeu_si128((__m128i *)(void *)(p), (v))
#define I_STREAM(p, v) _mm_stream_si128((__m128i *)(void *)(p), (v))

#define D_SET1 _mm_set1_pd
#define D_ZERO _mm_setzero_pd
#define D_STOREU _mm_storeu_pd
#define D_LOADU _mm_loadu_pd
/* Rounded to float and widened back: the value a float variable holds. */
#define D_ROUND_F(v) _mm_cvtps_pd(_mm_cvtpd_ps(v))
#define D_ADD _mm_add_pd
#define D_SUB _mm_sub_pd
#define D_MUL _mm_mul_pd
/* a b + c and a b - c for a product a b that double holds exactly, as it
 * holds any two floats' product: rounded once, so fusing it (as the FMA
 * ISAs do) or not (here) gives the same bits. */
#define D_MULADD(a, b, c) _mm_add_pd(_mm_mul_pd((a), (b)), (c))
#define D_MULSUB(a, b, c) _mm_sub_pd(_mm_mul_pd((a), (b)), (c))
#define D_DIV _mm_div_pd
#define D_SQRT _mm_sqrt_pd
#define D_MAX _mm_max_pd
#define D_MIN _mm_min_pd
#define D_AND _mm_and_pd
#define D_OR _mm_or_pd
#define D_ANDNOT _mm_andnot_pd
#define D_CMPLE _mm_cmple_pd
#define D_CMPLT _mm_cmplt_pd
/* Lanes 0 .. W/2 - 1 and W/2 .. W - 1 of a float vector, widened. */
#define F_TO_D_LO(v) _mm_cvtps_pd(v)
#define F_TO_D_HI(v) _mm_cvtps_pd(_mm_movehl_ps((v), (v)))
/* W / 2 floats at p (any alignment), widened. */
#define D_LOAD_F(p) _mm_cvtps_pd(_mm_castsi128_ps(_mm_loadl_epi64((const __m128i *)(const void *)(p))))

#define D_CMPGE _mm_cmpge_pd
#define D_SELECT(mask, a, b) _mm_or_pd(_mm_and_pd((mask), (a)), _mm_andnot_pd((mask), (b)))
#define D_MOVEMASK _mm_movemask_pd

/* Lanes 0 .. W/2 - 1 and W/2 .. W - 1 of an integer vector as doubles. */
#define I_TO_D_LO(v) _mm_cvtepi32_pd(v)
#define I_TO_D_HI(v) _mm_cvtepi32_pd(_mm_shuffle_epi32((v), _MM_SHUFFLE(3, 2, 3, 2)))

/* Two double vectors (lanes 0 .. W/2 - 1, then the rest) truncated to one
 * integer vector, or rounded to one float vector. */
KFN vi v_d_cvtt_i(vd lo, vd hi)
{
    return _mm_unpacklo_epi64(_mm_cvttpd_epi32(lo), _mm_cvttpd_epi32(hi));
}

KFN vf v_d_to_f(vd lo, vd hi)
{
    return _mm_movelh_ps(_mm_cvtpd_ps(lo), _mm_cvtpd_ps(hi));
}

/* SSE2 has no 32-bit multiply, min or variable shift: from the 64-bit
 * multiply, a compare, and lane by lane. */
KFN vi I_MULLO(vi a, vi b)
{
    vi even = _mm_mul_epu32(a, b);
    vi odd = _mm_mul_epu32(_mm_srli_si128(a, 4), _mm_srli_si128(b, 4));
    return _mm_unpacklo_epi32(_mm_shuffle_epi32(even, _MM_SHUFFLE(0, 0, 2, 0)),
                              _mm_shuffle_epi32(odd, _MM_SHUFFLE(0, 0, 2, 0)));
}

KFN vi I_MIN(vi a, vi b)
{
    vi a_greater = _mm_cmpgt_epi32(a, b);
    return _mm_or_si128(_mm_and_si128(a_greater, b), _mm_andnot_si128(a_greater, a));
}

/* Each lane shifted right by its own count (0 to 31). */
KFN vi I_SRLV(vi a, vi counts)
{
    uint32_t v[W], c[W];
    int j;
    _mm_storeu_si128((__m128i *)(void *)v, a);
    _mm_storeu_si128((__m128i *)(void *)c, counts);
    for (j = 0; j < W; j++)
        v[j] >>= c[j];
    return _mm_loadu_si128((const __m128i *)(const void *)v);
}

/* The 32-bit words at base + byte_offsets (each non-negative), lane by lane. */
KFN vf v_gather_f32(const void *base, vi byte_offsets)
{
    int32_t o[W];
    float v[W];
    int j;
    _mm_storeu_si128((__m128i *)(void *)o, byte_offsets);
    for (j = 0; j < W; j++)
        memcpy(&v[j], (const unsigned char *)base + o[j], sizeof v[j]);
    return _mm_loadu_ps(v);
}

KFN vi v_gather_i32(const void *base, vi byte_offsets)
{
    return _mm_castps_si128(v_gather_f32(base, byte_offsets));
}

/* SSE2 has no 32-bit integer abs, sign or max: shifts and masks. */
KFN vi I_ABS(vi v)
{
    vi s = _mm_srai_epi32(v, 31);
    return _mm_sub_epi32(_mm_xor_si128(v, s), s);
}

/* t negated where a < 0. */
KFN vi I_SIGN(vi t, vi a)
{
    vi s = _mm_srai_epi32(a, 31);
    return _mm_sub_epi32(_mm_xor_si128(t, s), s);
}

KFN vi I_MAX(vi a, vi b)
{
    vi a_greater = _mm_cmpgt_epi32(a, b);
    return _mm_or_si128(_mm_and_si128(a_greater, a), _mm_andnot_si128(a_greater, b));
}

/* 1/sqrt(a) to about 22 bits: the hardware estimate and one Newton step. */
KFN vf F_RSQRT_NR(vf a)
{
    vf r = _mm_rsqrt_ps(a);
    vf half_arr = _mm_mul_ps(_mm_mul_ps(_mm_mul_ps(a, _mm_set1_ps(0.5f)), r), r);
    return _mm_mul_ps(r, _mm_sub_ps(_mm_set1_ps(1.5f), half_arr));
}

/* W bytes, W uint16 (little-endian), as floats. */
KFN vf v_load_u8(const unsigned char *p)
{
    int32_t word;
    vi zero = _mm_setzero_si128(), v;
    memcpy(&word, p, sizeof word);
    v = _mm_unpacklo_epi8(_mm_cvtsi32_si128(word), zero);
    return _mm_cvtepi32_ps(_mm_unpacklo_epi16(v, zero));
}

KFN vf v_load_u16(const unsigned char *p)
{
    vi v = _mm_loadl_epi64((const __m128i *)(const void *)p);
    return _mm_cvtepi32_ps(_mm_unpacklo_epi16(v, _mm_setzero_si128()));
}

/* The low 16 bits of each lane, stored as W uint16. */
KFN void v_store_low16(unsigned char *out, vi v)
{
    v = _mm_srai_epi32(_mm_slli_epi32(v, 16), 16);
    _mm_storel_epi64((__m128i *)(void *)out, _mm_packs_epi32(v, v));
}

/* Lane pairs (a0, b0), (a1, b1), ... stored as 2 W consecutive 32-bit words. */
KFN void v_store_interleaved32(unsigned char *out, vi a, vi b)
{
    _mm_storeu_si128((__m128i *)(void *)out, _mm_unpacklo_epi32(a, b));
    _mm_storeu_si128((__m128i *)(void *)(out + 16), _mm_unpackhi_epi32(a, b));
}

/* W packed x, y, z triples (x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3) to one
 * vector per component. */
KFN void v_load3(const unsigned char *p, vf *x, vf *y, vf *z)
{
    const float *f = (const float *)(const void *)p;
    vf in0 = _mm_loadu_ps(f), in1 = _mm_loadu_ps(f + 4), in2 = _mm_loadu_ps(f + 8);
    vf px = _mm_shuffle_ps(in1, in2, _MM_SHUFFLE(0, 1, 0, 2));
    vf sy = _mm_shuffle_ps(in0, in1, _MM_SHUFFLE(0, 0, 0, 1));
    vf qy = _mm_shuffle_ps(in1, in2, _MM_SHUFFLE(0, 2, 0, 3));
    vf sz = _mm_shuffle_ps(in0, in1, _MM_SHUFFLE(0, 1, 0, 2));
    vf qz = _mm_shuffle_ps(in2, in2, _MM_SHUFFLE(0, 3, 0, 0));
    *x = _mm_shuffle_ps(in0, px, _MM_SHUFFLE(2, 0, 3, 0));
    *y = _mm_shuffle_ps(sy, qy, _MM_SHUFFLE(2, 0, 2, 0));
    *z = _mm_shuffle_ps(sz, qz, _MM_SHUFFLE(2, 0, 2, 0));
}

/* The inverse of v_load3 into three vectors, what v_store3 writes. */
KFN void v_interleave3(vf x, vf y, vf z, vf out[3])
{
    vf a = _mm_unpacklo_ps(x, y), b = _mm_unpackhi_ps(x, y);   /* x0 y0 x1 y1, x2 y2 x3 y3 */
    vf t = _mm_shuffle_ps(z, a, _MM_SHUFFLE(2, 2, 0, 0));      /* z0 z0 x1 x1 */
    vf u = _mm_shuffle_ps(a, z, _MM_SHUFFLE(1, 1, 3, 3));      /* y1 y1 z1 z1 */
    vf v = _mm_shuffle_ps(z, b, _MM_SHUFFLE(3, 2, 3, 2));      /* z2 z3 x3 y3 */
    out[0] = _mm_shuffle_ps(a, t, _MM_SHUFFLE(2, 0, 1, 0));
    out[1] = _mm_shuffle_ps(u, b, _MM_SHUFFLE(1, 0, 2, 0));
    out[2] = _mm_shuffle_ps(v, v, _MM_SHUFFLE(1, 3, 2, 0));
}

#include "simd_generic.h"

/* W triples stride bytes apart (12 = packed) to one vector per component. */
KFN void v_load3_strided(const unsigned char *base, size_t stride, vf *x, vf *y, vf *z)
{
    if (stride == 12) {
        v_load3(base, x, y, z);
    } else {
        v_load3_lanes(base, stride, x, y, z);
    }
}

/* W pairs (u, v) stride bytes apart (8 = packed) to one vector each. */
KFN void v_load2_strided(const unsigned char *base, size_t stride, vf *u, vf *v)
{
    if (stride == 8) {
        const float *f = (const float *)(const void *)base;
        vf a = _mm_loadu_ps(f), b = _mm_loadu_ps(f + 4);
        *u = _mm_shuffle_ps(a, b, _MM_SHUFFLE(2, 0, 2, 0));
        *v = _mm_shuffle_ps(a, b, _MM_SHUFFLE(3, 1, 3, 1));
    } else {
        v_load2_lanes(base, stride, u, v);
    }
}

/* W packed x, y, z, w quadruples to one vector per component. */
KFN void v_load4(const float *t, vf *x, vf *y, vf *z, vf *w)
{
    vf t0 = _mm_loadu_ps(t), t1 = _mm_loadu_ps(t + 4), t2 = _mm_loadu_ps(t + 8), t3 = _mm_loadu_ps(t + 12);
    vf u0 = _mm_unpacklo_ps(t0, t1), u1 = _mm_unpacklo_ps(t2, t3);
    vf u2 = _mm_unpackhi_ps(t0, t1), u3 = _mm_unpackhi_ps(t2, t3);
    *x = _mm_movelh_ps(u0, u1);
    *y = _mm_movehl_ps(u1, u0);
    *z = _mm_movelh_ps(u2, u3);
    *w = _mm_movehl_ps(u3, u2);
}

/* h where it is finite, else 0 (x - x is 0 exactly for finite x and NaN for
 * NaN and Inf). */
KFN vf v_finite_or_zero(vf h)
{
    return _mm_and_ps(_mm_cmpeq_ps(_mm_sub_ps(h, h), _mm_setzero_ps()), h);
}

/* Unsigned 32-bit max and min: the signed ones on values biased by 2^31. */
KFN vi I_MAXU(vi a, vi b)
{
    const vi bias = _mm_set1_epi32((int)0x80000000u);
    return _mm_xor_si128(I_MAX(_mm_xor_si128(a, bias), _mm_xor_si128(b, bias)), bias);
}

KFN vi I_MINU(vi a, vi b)
{
    const vi bias = _mm_set1_epi32((int)0x80000000u);
    return _mm_xor_si128(I_MIN(_mm_xor_si128(a, bias), _mm_xor_si128(b, bias)), bias);
}

/* W records of 8 floats (p, 32 bytes each) to one vector per field. */
KFN void v_load8_fields(const float *p, vf f[8])
{
    vf r0 = _mm_loadu_ps(p), r1 = _mm_loadu_ps(p + 8), r2 = _mm_loadu_ps(p + 16), r3 = _mm_loadu_ps(p + 24);
    vf q0 = _mm_loadu_ps(p + 4), q1 = _mm_loadu_ps(p + 12), q2 = _mm_loadu_ps(p + 20), q3 = _mm_loadu_ps(p + 28);
    _MM_TRANSPOSE4_PS(r0, r1, r2, r3);
    _MM_TRANSPOSE4_PS(q0, q1, q2, q3);
    f[0] = r0;
    f[1] = r1;
    f[2] = r2;
    f[3] = r3;
    f[4] = q0;
    f[5] = q1;
    f[6] = q2;
    f[7] = q3;
}

/* The inverse of v_load4: W records (x, y, z, w) to t. */
KFN void v_store4(float *t, vf x, vf y, vf z, vf w)
{
    _MM_TRANSPOSE4_PS(x, y, z, w);
    _mm_storeu_ps(t, x);
    _mm_storeu_ps(t + 4, y);
    _mm_storeu_ps(t + 8, z);
    _mm_storeu_ps(t + 12, w);
}

#define V_PREFETCH(p) _mm_prefetch((const char *)(p), _MM_HINT_T0)

/* ---- xyz triples in double, one triple a value ---- */

typedef struct v3d {
    __m128d xy, zw;
} v3d;

/* x, y, z widened; reads the 4 bytes after z too (w, ignored). */
KFN v3d v3d_load_f(const unsigned char *p)
{
    __m128 f = _mm_loadu_ps((const float *)(const void *)p);
    v3d r;
    r.xy = _mm_cvtps_pd(f);
    r.zw = _mm_cvtps_pd(_mm_movehl_ps(f, f));
    return r;
}

/* The same reading exactly 12 bytes (w reads as 0). */
KFN v3d v3d_load_f_exact(const unsigned char *p)
{
    float z;
    v3d r;
    memcpy(&z, p + 8, sizeof z);
    r.xy = _mm_cvtps_pd(_mm_castsi128_ps(_mm_loadl_epi64((const __m128i *)(const void *)p)));
    r.zw = _mm_cvtps_pd(_mm_set_ss(z));
    return r;
}

KFN v3d v3d_sub(v3d a, v3d b)
{
    v3d r;
    r.xy = _mm_sub_pd(a.xy, b.xy);
    r.zw = _mm_sub_pd(a.zw, b.zw);
    return r;
}

KFN v3d v3d_mul(v3d a, v3d b)
{
    v3d r;
    r.xy = _mm_mul_pd(a.xy, b.xy);
    r.zw = _mm_mul_pd(a.zw, b.zw);
    return r;
}

KFN v3d v3d_set1(double s)
{
    v3d r;
    r.xy = _mm_set1_pd(s);
    r.zw = r.xy;
    return r;
}

/* True when max(|a|, |b|) <= limit in x, y and z. maxpd returns its second
 * operand when either is NaN: a caller whose b is non-finite wherever a is
 * gets false for every NaN and Inf. */
KFN int v3d_both_within(v3d a, v3d b, double limit)
{
    const __m128d abs_mask = _mm_castsi128_pd(_mm_set1_epi64x(0x7fffffffffffffffLL)), l = _mm_set1_pd(limit);
    __m128d mxy = _mm_max_pd(_mm_and_pd(a.xy, abs_mask), _mm_and_pd(b.xy, abs_mask));
    __m128d mzw = _mm_max_pd(_mm_and_pd(a.zw, abs_mask), _mm_and_pd(b.zw, abs_mask));
    return (_mm_movemask_pd(_mm_cmple_pd(mxy, l)) & 3) == 3 && (_mm_movemask_pd(_mm_cmple_pd(mzw, l)) & 1);
}

/* (x, y, z) of each, rounded to float, as (a.x a.y a.z 0) and (b.x b.y b.z 0). */
KFN void v3d_to_f4x2(v3d a, v3d b, vf *fa, vf *fb)
{
    const vf keep = _mm_castsi128_ps(_mm_setr_epi32(-1, -1, -1, 0));
    *fa = _mm_and_ps(_mm_movelh_ps(_mm_cvtpd_ps(a.xy), _mm_cvtpd_ps(a.zw)), keep);
    *fb = _mm_and_ps(_mm_movelh_ps(_mm_cvtpd_ps(b.xy), _mm_cvtpd_ps(b.zw)), keep);
}

#else
#error "one SIMD vocabulary per translation unit"
#endif
