/* Every CPU query of the library: which kernel levels this build has and
 * this CPU runs. */
#include "internal.h"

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
    switch (tbni_level_have(TBNI_LEVEL_BEST)) {
    case TBNI_LEVEL_AVX512: return "avx2+fma, avx512f for height maps (sse2 baseline)";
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
