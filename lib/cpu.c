/* Every CPU query of the library: which kernel levels this build has and
 * this CPU runs. */
#include "internal.h"

/* AMD family 19h (Zen 3 and 4) runs each 512-bit operation as two 256-bit
 * halves, and converts, divides and takes square roots of them more slowly:
 * there the AVX2 kernels are the faster ones (a 512^2 Sobel normal map in
 * cache, 1.05 against 1.75 ns a texel, measured on an EPYC of that family). */
static bool avx512_runs_split(void)
{
#if defined(TBNI_AVX512)
    return __builtin_cpu_is("amdfam19h");
#else
    return false;
#endif
}

tbni_level tbni_level_have(tbni_level at_most)
{
    tbni_level have = TBNI_LEVEL_SCALAR;
#if defined(TBNI_SSE2)
    have = TBNI_LEVEL_SSE2;
#endif
#if defined(TBNI_AVX2)
    /* libgcc fills the CPU model before main; reading it is thread-safe. Its
     * AVX and AVX-512 answers include the OS saving the wider registers. */
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
        have = TBNI_LEVEL_AVX2;
#if defined(TBNI_AVX512)
        if (__builtin_cpu_supports("avx512f"))
            have = TBNI_LEVEL_AVX512;
#endif
    }
#endif
    if (at_most == TBNI_LEVEL_BEST)
        return have == TBNI_LEVEL_AVX512 && avx512_runs_split() ? TBNI_LEVEL_AVX2 : have;
    return have < at_most ? have : at_most;
}

const char *tbni_level_name(tbni_level level)
{
    switch (level) {
    case TBNI_LEVEL_SCALAR: return "scalar";
    case TBNI_LEVEL_SSE2: return "sse2";
    case TBNI_LEVEL_AVX2: return "avx2+fma";
    case TBNI_LEVEL_AVX512: return "avx512f";
    default: return "unknown";
    }
}

const char *tbni_simd_name(void)
{
    if (tbni_level_have(TBNI_LEVEL_AVX512) == TBNI_LEVEL_AVX512 &&
        tbni_level_have(TBNI_LEVEL_BEST) != TBNI_LEVEL_AVX512)
        return "avx2+fma (avx512f present, not used: it runs 512-bit operations in halves; sse2 baseline)";
    switch (tbni_level_have(TBNI_LEVEL_BEST)) {
    case TBNI_LEVEL_AVX512: return "avx2+fma, avx512f for height maps, mip levels, blends and normal-map space conversions (sse2 baseline)";
    case TBNI_LEVEL_AVX2: return "avx2+fma (sse2 baseline)";
    case TBNI_LEVEL_SSE2: return "sse2";
    default: return "scalar";
    }
}

#if defined(TBNI_SSE2)
#include <emmintrin.h>
#endif

void tbni_store_fence(void)
{
#if defined(TBNI_SSE2)
    _mm_sfence();
#endif
}
