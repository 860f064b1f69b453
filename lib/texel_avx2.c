/* tbn_texel_map's row kernel on AVX2, four texels a block
 * (lib/texel_body.h over lib/simd_avx2.h). */
#include "texel_internal.h"

#if defined(TBNI_AVX2)
#include "simd_avx2.h"

/* For each set of written texels (bit k for texel k), the dwords of the
 * four texels' 48 bytes that are written. */
#define T0(k) ((k) & 1 ? -1 : 0)
#define T1(k) ((k) & 2 ? -1 : 0)
#define T2(k) ((k) & 4 ? -1 : 0)
#define T3(k) ((k) & 8 ? -1 : 0)
#define LANE_MASK(k) {T0(k), T0(k), T0(k), T1(k), T1(k), T1(k), T2(k), T2(k), T2(k), T3(k), T3(k), T3(k)}
static const int32_t texel_masks[16][12] = {
    LANE_MASK(0), LANE_MASK(1), LANE_MASK(2), LANE_MASK(3), LANE_MASK(4), LANE_MASK(5), LANE_MASK(6), LANE_MASK(7),
    LANE_MASK(8), LANE_MASK(9), LANE_MASK(10), LANE_MASK(11), LANE_MASK(12), LANE_MASK(13), LANE_MASK(14),
    LANE_MASK(15),
};
#undef LANE_MASK
#undef T0
#undef T1
#undef T2
#undef T3

KFN vd v_d_iota(void)
{
    return _mm256_set_pd(3.0, 2.0, 1.0, 0.0);
}

KFN_LOOP void v_texel_store(tbn_texel *p, uint32_t tri, vd b1, vd b2, unsigned lanes)
{
    __m128i *q = (__m128i *)(void *)p, none = _mm_set1_epi32(-1);
    __m128i o0 = _mm_loadu_si128(q), o1 = _mm_loadu_si128(q + 1), o2 = _mm_loadu_si128(q + 2);
    /* The triangle fields are dwords 0 and 3, 6 and 9 of the 12; each
     * one's test is spread over its texel's three dwords. */
    __m128i e0 = _mm_cmpeq_epi32(o0, none), e1 = _mm_cmpeq_epi32(o1, none), e2 = _mm_cmpeq_epi32(o2, none);
    __m128i k0 = _mm_shuffle_epi32(e0, _MM_SHUFFLE(3, 0, 0, 0));
    __m128i k1 = _mm_castps_si128(_mm_shuffle_ps(_mm_castsi128_ps(e0), _mm_castsi128_ps(e1), _MM_SHUFFLE(2, 2, 3, 3)));
    __m128i k2 = _mm_shuffle_epi32(_mm_blend_epi32(e2, e1, 0x4), _MM_SHUFFLE(1, 1, 1, 2));
    __m128 f1 = _mm256_cvtpd_ps(b1), f2 = _mm256_cvtpd_ps(b2), ft = _mm_castsi128_ps(_mm_set1_epi32((int)tri));
    __m128 u = _mm_unpacklo_ps(f1, f2), v = _mm_unpackhi_ps(f1, f2); /* b1 b2 pairs of texels 0, 1 and 2, 3 */
    __m128 n0 = _mm_blend_ps(_mm_permute_ps(u, _MM_SHUFFLE(0, 1, 0, 0)), ft, 0x9);
    __m128 n1 = _mm_blend_ps(_mm_shuffle_ps(u, v, _MM_SHUFFLE(0, 0, 3, 2)), ft, 0x4);
    __m128 n2 = _mm_blend_ps(_mm_permute_ps(v, _MM_SHUFFLE(3, 2, 1, 1)), ft, 0x2);
    if (lanes != 15u) {
        const __m128i *mask = (const __m128i *)(const void *)texel_masks[lanes];
        k0 = _mm_and_si128(k0, _mm_loadu_si128(mask));
        k1 = _mm_and_si128(k1, _mm_loadu_si128(mask + 1));
        k2 = _mm_and_si128(k2, _mm_loadu_si128(mask + 2));
    }
    _mm_storeu_si128(q, _mm_blendv_epi8(o0, _mm_castps_si128(n0), k0));
    _mm_storeu_si128(q + 1, _mm_blendv_epi8(o1, _mm_castps_si128(n1), k1));
    _mm_storeu_si128(q + 2, _mm_blendv_epi8(o2, _mm_castps_si128(n2), k2));
}

#include "texel_body.h"
#else
typedef int tbni_texel_avx2_not_built;
#endif
