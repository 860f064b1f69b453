/*
 * The SSE2, AVX2 and AVX-512F kernels of the height-to-normal conversion (lib/height.c
 * explains the design). One body, lib/height_simd_body.c, is compiled once per
 * instruction set through the small vector vocabulary defined here; every
 * kernel computes the scalar reference's expressions in the same order, with
 * IEEE sqrt and division, so integer outputs are bit-identical to it and
 * floats identical too. Vector tails are finished by the scalar stages.
 */
#include "height_internal.h"

/* The per-vector helpers are inlined with a constant filter so that their
 * switch disappears; plain inline is only a hint. */
#if defined(__GNUC__) || defined(__clang__)
#define TBNI_HEIGHT_INLINE inline __attribute__((always_inline))
#else
#define TBNI_HEIGHT_INLINE inline
#endif

#if defined(TBNI_SSE2)
#include <emmintrin.h>

#define TBNI_TARGET
#define VW 4
#define VF __m128
#define VI __m128i
#define F_LOAD(p) _mm_loadu_ps(p)
#define F_STORE(p, v) _mm_storeu_ps((p), (v))
#define F_SET1(x) _mm_set1_ps(x)
#define F_ZERO() _mm_setzero_ps()
#define F_ADD(a, b) _mm_add_ps((a), (b))
#define F_SUB(a, b) _mm_sub_ps((a), (b))
#define F_MUL(a, b) _mm_mul_ps((a), (b))
#define F_DIV(a, b) _mm_div_ps((a), (b))
#define F_SQRT(a) _mm_sqrt_ps(a)
#define F_MIN(a, b) _mm_min_ps((a), (b))
#define F_MAX(a, b) _mm_max_ps((a), (b))
#define F_KEEP_FINITE(h, zero) _mm_and_ps(_mm_cmpeq_ps(_mm_sub_ps((h), (h)), (zero)), (h))
#define F_CVTT(a) _mm_cvttps_epi32(a)
#define I_SET1(x) _mm_set1_epi32(x)
#define I_OR(a, b) _mm_or_si128((a), (b))
#define I_SLLI(a, n) _mm_slli_epi32((a), (n))
#define I_STORE(p, v) _mm_storeu_si128((__m128i *)(void *)(p), (v))
#define I_STREAM(p, v) _mm_stream_si128((__m128i *)(void *)(p), (v))
#define HK(name) name##_sse2

static inline VF load_u8_sse2(const unsigned char *p)
{
    int32_t word;
    __m128i zero = _mm_setzero_si128(), v;
    memcpy(&word, p, sizeof word);
    v = _mm_unpacklo_epi8(_mm_cvtsi32_si128(word), zero);
    return _mm_cvtepi32_ps(_mm_unpacklo_epi16(v, zero));
}

static inline VF load_u16_sse2(const unsigned char *p)
{
    __m128i v = _mm_loadl_epi64((const __m128i *)(const void *)p);
    return _mm_cvtepi32_ps(_mm_unpacklo_epi16(v, _mm_setzero_si128()));
}

/* Four 32-bit lanes, each holding a 16-bit value, stored as four uint16. */
static inline void store_low16_sse2(unsigned char *out, VI v)
{
    v = _mm_srai_epi32(_mm_slli_epi32(v, 16), 16);
    _mm_storel_epi64((__m128i *)(void *)out, _mm_packs_epi32(v, v));
}

/* Lane pairs (a0, b0), (a1, b1), ... stored as consecutive 32-bit words. */
static inline void store_interleaved32_sse2(unsigned char *out, VI a, VI b)
{
    _mm_storeu_si128((__m128i *)(void *)out, _mm_unpacklo_epi32(a, b));
    _mm_storeu_si128((__m128i *)(void *)(out + 16), _mm_unpackhi_epi32(a, b));
}

/* Four unit vectors from three lane vectors to x, y, z triples (48 bytes). */
static inline void store_xyz4(unsigned char *out, __m128 x, __m128 y, __m128 z)
{
    __m128 xy_lo = _mm_unpacklo_ps(x, y), xy_hi = _mm_unpackhi_ps(x, y);        /* x0 y0 x1 y1, x2 y2 x3 y3 */
    __m128 zx = _mm_shuffle_ps(z, x, _MM_SHUFFLE(1, 1, 0, 0));                  /* z0 z0 x1 x1 */
    __m128 yz = _mm_shuffle_ps(xy_lo, z, _MM_SHUFFLE(1, 1, 3, 3));              /* y1 y1 z1 z1 */
    __m128 zxy = _mm_shuffle_ps(z, xy_hi, _MM_SHUFFLE(3, 2, 3, 2));             /* z2 z3 x3 y3 */
    _mm_storeu_ps((float *)(void *)out, _mm_shuffle_ps(xy_lo, zx, _MM_SHUFFLE(2, 0, 1, 0)));
    _mm_storeu_ps((float *)(void *)(out + 16), _mm_shuffle_ps(yz, xy_hi, _MM_SHUFFLE(1, 0, 2, 0)));
    _mm_storeu_ps((float *)(void *)(out + 32), _mm_shuffle_ps(zxy, zxy, _MM_SHUFFLE(1, 3, 2, 0)));
}

static inline void store_xyz_sse2(unsigned char *out, VF x, VF y, VF z)
{
    store_xyz4(out, x, y, z);
}

#include "height_simd_body.c"

#undef TBNI_TARGET
#undef VW
#undef VF
#undef VI
#undef F_LOAD
#undef F_STORE
#undef F_SET1
#undef F_ZERO
#undef F_ADD
#undef F_SUB
#undef F_MUL
#undef F_DIV
#undef F_SQRT
#undef F_MIN
#undef F_MAX
#undef F_KEEP_FINITE
#undef F_CVTT
#undef I_SET1
#undef I_OR
#undef I_SLLI
#undef I_STORE
#undef I_STREAM
#undef HK
#endif /* TBNI_SSE2 */

#if defined(TBNI_AVX2)
#include <immintrin.h>

#define TBNI_TARGET __attribute__((target("avx2,fma")))
#define VW 8
#define VF __m256
#define VI __m256i
#define F_LOAD(p) _mm256_loadu_ps(p)
#define F_STORE(p, v) _mm256_storeu_ps((p), (v))
#define F_SET1(x) _mm256_set1_ps(x)
#define F_ZERO() _mm256_setzero_ps()
#define F_ADD(a, b) _mm256_add_ps((a), (b))
#define F_SUB(a, b) _mm256_sub_ps((a), (b))
#define F_MUL(a, b) _mm256_mul_ps((a), (b))
#define F_DIV(a, b) _mm256_div_ps((a), (b))
#define F_SQRT(a) _mm256_sqrt_ps(a)
#define F_MIN(a, b) _mm256_min_ps((a), (b))
#define F_MAX(a, b) _mm256_max_ps((a), (b))
#define F_KEEP_FINITE(h, zero) _mm256_and_ps(_mm256_cmp_ps(_mm256_sub_ps((h), (h)), (zero), _CMP_EQ_OQ), (h))
#define F_CVTT(a) _mm256_cvttps_epi32(a)
#define I_SET1(x) _mm256_set1_epi32(x)
#define I_OR(a, b) _mm256_or_si256((a), (b))
#define I_SLLI(a, n) _mm256_slli_epi32((a), (n))
#define I_STORE(p, v) _mm256_storeu_si256((__m256i *)(void *)(p), (v))
#define I_STREAM(p, v) _mm256_stream_si256((__m256i *)(void *)(p), (v))
#define HK(name) name##_avx2

TBNI_TARGET static inline VF load_u8_avx2(const unsigned char *p)
{
    return _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(_mm_loadl_epi64((const __m128i *)(const void *)p)));
}

TBNI_TARGET static inline VF load_u16_avx2(const unsigned char *p)
{
    return _mm256_cvtepi32_ps(_mm256_cvtepu16_epi32(_mm_loadu_si128((const __m128i *)(const void *)p)));
}

TBNI_TARGET static inline void store_low16_avx2(unsigned char *out, VI v)
{
    v = _mm256_srai_epi32(_mm256_slli_epi32(v, 16), 16);
    v = _mm256_permute4x64_epi64(_mm256_packs_epi32(v, v), 0x08);
    _mm_storeu_si128((__m128i *)(void *)out, _mm256_castsi256_si128(v));
}

TBNI_TARGET static inline void store_xyz_avx2(unsigned char *out, VF x, VF y, VF z)
{
    store_xyz4(out, _mm256_castps256_ps128(x), _mm256_castps256_ps128(y), _mm256_castps256_ps128(z));
    store_xyz4(out + 48, _mm256_extractf128_ps(x, 1), _mm256_extractf128_ps(y, 1), _mm256_extractf128_ps(z, 1));
}

TBNI_TARGET static inline void store_interleaved32_avx2(unsigned char *out, VI a, VI b)
{
    __m256i lo = _mm256_unpacklo_epi32(a, b), hi = _mm256_unpackhi_epi32(a, b);
    _mm256_storeu_si256((__m256i *)(void *)out, _mm256_permute2x128_si256(lo, hi, 0x20));
    _mm256_storeu_si256((__m256i *)(void *)(out + 32), _mm256_permute2x128_si256(lo, hi, 0x31));
}

#include "height_simd_body.c"

/* AVX-512F: the same body sixteen lanes wide, for the CPUs that have it. */
#undef TBNI_TARGET
#undef VW
#undef VF
#undef VI
#undef F_LOAD
#undef F_STORE
#undef F_SET1
#undef F_ZERO
#undef F_ADD
#undef F_SUB
#undef F_MUL
#undef F_DIV
#undef F_SQRT
#undef F_MIN
#undef F_MAX
#undef F_KEEP_FINITE
#undef F_CVTT
#undef I_SET1
#undef I_OR
#undef I_SLLI
#undef I_STORE
#undef I_STREAM
#undef HK

#define TBNI_TARGET __attribute__((target("avx512f,avx2,fma")))
#define VW 16
#define VF __m512
#define VI __m512i
#define F_LOAD(p) _mm512_loadu_ps(p)
#define F_STORE(p, v) _mm512_storeu_ps((p), (v))
#define F_SET1(x) _mm512_set1_ps(x)
#define F_ZERO() _mm512_setzero_ps()
#define F_ADD(a, b) _mm512_add_ps((a), (b))
#define F_SUB(a, b) _mm512_sub_ps((a), (b))
#define F_MUL(a, b) _mm512_mul_ps((a), (b))
#define F_DIV(a, b) _mm512_div_ps((a), (b))
#define F_SQRT(a) _mm512_sqrt_ps(a)
#define F_MIN(a, b) _mm512_min_ps((a), (b))
#define F_MAX(a, b) _mm512_max_ps((a), (b))
#define F_KEEP_FINITE(h, zero) \
    _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(_mm512_sub_ps((h), (h)), (zero), _CMP_EQ_OQ), (h))
#define F_CVTT(a) _mm512_cvttps_epi32(a)
#define I_SET1(x) _mm512_set1_epi32(x)
#define I_OR(a, b) _mm512_or_si512((a), (b))
#define I_SLLI(a, n) _mm512_slli_epi32((a), (n))
#define I_STORE(p, v) _mm512_storeu_si512((void *)(p), (v))
#define I_STREAM(p, v) _mm512_stream_si512((void *)(p), (v))
#define HK(name) name##_avx512

TBNI_TARGET static inline VF load_u8_avx512(const unsigned char *p)
{
    return _mm512_cvtepi32_ps(_mm512_cvtepu8_epi32(_mm_loadu_si128((const __m128i *)(const void *)p)));
}

TBNI_TARGET static inline VF load_u16_avx512(const unsigned char *p)
{
    return _mm512_cvtepi32_ps(_mm512_cvtepu16_epi32(_mm256_loadu_si256((const __m256i *)(const void *)p)));
}

TBNI_TARGET static inline void store_low16_avx512(unsigned char *out, VI v)
{
    _mm256_storeu_si256((__m256i *)(void *)out, _mm512_cvtepi32_epi16(v));
}

TBNI_TARGET static inline void store_xyz_avx512(unsigned char *out, VF x, VF y, VF z)
{
    store_xyz4(out, _mm512_extractf32x4_ps(x, 0), _mm512_extractf32x4_ps(y, 0), _mm512_extractf32x4_ps(z, 0));
    store_xyz4(out + 48, _mm512_extractf32x4_ps(x, 1), _mm512_extractf32x4_ps(y, 1),
               _mm512_extractf32x4_ps(z, 1));
    store_xyz4(out + 96, _mm512_extractf32x4_ps(x, 2), _mm512_extractf32x4_ps(y, 2),
               _mm512_extractf32x4_ps(z, 2));
    store_xyz4(out + 144, _mm512_extractf32x4_ps(x, 3), _mm512_extractf32x4_ps(y, 3),
               _mm512_extractf32x4_ps(z, 3));
}

TBNI_TARGET static inline void store_interleaved32_avx512(unsigned char *out, VI a, VI b)
{
    /* unpack works within 128-bit lanes: reorder the 64-bit pairs after it. */
    __m512i lo = _mm512_unpacklo_epi32(a, b), hi = _mm512_unpackhi_epi32(a, b);
    __m512i first = _mm512_set_epi64(11, 10, 3, 2, 9, 8, 1, 0), second = _mm512_set_epi64(15, 14, 7, 6, 13, 12, 5, 4);
    _mm512_storeu_si512((void *)out, _mm512_permutex2var_epi64(lo, first, hi));
    _mm512_storeu_si512((void *)(out + 64), _mm512_permutex2var_epi64(lo, second, hi));
}

#include "height_simd_body.c"

bool tbni_height_have_avx512(void)
{
    /* libgcc's check includes the OS saving the AVX-512 state. */
    return __builtin_cpu_supports("avx512f") && tbni_have_avx2();
}
#endif /* TBNI_AVX2 */

#if !defined(TBNI_AVX2)
bool tbni_height_have_avx512(void)
{
    return false;
}
#endif

void tbni_height_store_fence(void)
{
#if defined(TBNI_SSE2)
    _mm_sfence();
#endif
}
