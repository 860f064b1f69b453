/*
 * The normal-encoding kernels on AVX2, eight normals a step, for CPUs that
 * run it. The arithmetic is lib/encode_body.h over lib/simd_avx2.h; this file
 * adds the code-word layout and RG16's z. No multiply-add is fused (the body
 * uses none of the F_MULADD family, and lib/internal.h turns contraction off),
 * which keeps the kernels bit-identical to the scalar reference.
 */
#include "encode_internal.h"

#if defined(TBNI_AVX2)

#include <float.h>

#include "simd_avx2.h"

/* Codes of 2, 3 or 4 bytes to little-endian words (x86 is little-endian) and
 * back; lib/encode_body.h does the 6-byte codes. */
KFN vi load_words(size_t size, const unsigned char *in)
{
    switch (size) {
    case 4:
        return _mm256_loadu_si256((const __m256i *)(const void *)in);
    case 2:
        return _mm256_cvtepu16_epi32(_mm_loadu_si128((const __m128i *)(const void *)in));
    case 3: {
        /* Bytes 0-15 and 8-23: the 24 bytes of the block without reading past it. */
        const __m256i spread = _mm256_setr_epi8(0, 1, 2, -1, 3, 4, 5, -1, 6, 7, 8, -1, 9, 10, 11, -1,
                                                4, 5, 6, -1, 7, 8, 9, -1, 10, 11, 12, -1, 13, 14, 15, -1);
        __m256i v = _mm256_inserti128_si256(
            _mm256_castsi128_si256(_mm_loadu_si128((const __m128i *)(const void *)in)),
            _mm_loadu_si128((const __m128i *)(const void *)(in + 8)), 1);
        return _mm256_shuffle_epi8(v, spread);
    }
    default:
        return _mm256_setzero_si256();
    }
}

KFN void store_words(size_t size, unsigned char *out, vi w0)
{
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
    }
}

KFN vf rg16_z(vi x, vi y)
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

#include "encode_body.h"

#else
typedef int tbni_encode_avx2_not_built;
#endif
