/*
 * The normal-encoding kernels on SSE2, four normals a step: the x86-64
 * baseline. The arithmetic is lib/encode_body.h over lib/simd_sse2.h; this
 * file adds the code-word layout (packed codes to 32-bit lanes and back) and
 * RG16's z. SSE2 has no byte shuffle, so odd code sizes go through memory.
 */
#include "encode_internal.h"

#if defined(TBNI_SSE2)

#include <float.h>

#include "simd_sse2.h"

/* Codes of 2, 3 or 4 bytes to little-endian words (x86 is little-endian) and
 * back; lib/encode_body.h does the 6-byte codes. */
KFN vi load_words(size_t size, const unsigned char *in)
{
    uint32_t t0[W];
    int j;
    switch (size) {
    case 4:
        return _mm_loadu_si128((const __m128i *)(const void *)in);
    case 2:
        return _mm_unpacklo_epi16(_mm_loadl_epi64((const __m128i *)(const void *)in), _mm_setzero_si128());
    case 3:
        for (j = 0; j < W; j++)
            t0[j] = (uint32_t)in[3 * j] | (uint32_t)in[3 * j + 1] << 8 | (uint32_t)in[3 * j + 2] << 16;
        return _mm_loadu_si128((const __m128i *)(const void *)t0);
    default:
        return _mm_setzero_si128();
    }
}

KFN void store_words(size_t size, unsigned char *out, vi w0)
{
    uint32_t t0[W];
    int j;
    switch (size) {
    case 4:
        _mm_storeu_si128((__m128i *)(void *)out, w0);
        return;
    case 2: {
        /* Biased into int16 range so the signed saturating pack keeps every value. */
        vi biased = _mm_sub_epi32(w0, _mm_set1_epi32(32768));
        vi packed = _mm_xor_si128(_mm_packs_epi32(biased, biased), _mm_set1_epi16(-32768));
        _mm_storel_epi64((__m128i *)(void *)out, packed);
        return;
    }
    case 3:
        _mm_storeu_si128((__m128i *)(void *)t0, w0);
        for (j = 0; j < W; j++)
            memcpy(out + 3 * j, &t0[j], 3);
        return;
    }
}

/* RG16's z on the scale X = 2c - 65535, in double where the squares are exact. */
KFN vf rg16_z(vi x, vi y)
{
    const __m128d m2 = _mm_set1_pd(4294836225.0), zero = _mm_setzero_pd();
    __m128d xl = _mm_cvtepi32_pd(x), xh = _mm_cvtepi32_pd(_mm_shuffle_epi32(x, _MM_SHUFFLE(3, 2, 3, 2)));
    __m128d yl = _mm_cvtepi32_pd(y), yh = _mm_cvtepi32_pd(_mm_shuffle_epi32(y, _MM_SHUFFLE(3, 2, 3, 2)));
    __m128d zl = _mm_sub_pd(_mm_sub_pd(m2, _mm_mul_pd(xl, xl)), _mm_mul_pd(yl, yl));
    __m128d zh = _mm_sub_pd(_mm_sub_pd(m2, _mm_mul_pd(xh, xh)), _mm_mul_pd(yh, yh));
    zl = _mm_sqrt_pd(_mm_max_pd(zl, zero));
    zh = _mm_sqrt_pd(_mm_max_pd(zh, zero));
    return _mm_movelh_ps(_mm_cvtpd_ps(zl), _mm_cvtpd_ps(zh));
}

#include "encode_body.h"

#else
typedef int tbni_encode_sse2_not_built;
#endif
