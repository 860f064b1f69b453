/* The even 2 x 2 mip kernel on AVX2, eight output texels a vector, for CPUs
 * that run it (lib/mip_body.h over lib/simd_avx2.h). */
#include "mip_internal.h"

#if defined(TBNI_AVX2)
#include "simd_avx2.h"

/* Lane j: a[2j] + a[2j+1] for j < 4, then the same of b. The in-lane
 * shuffles give a0 a2 b0 b2 | a4 a6 b4 b6; the permute puts the a lanes
 * first. */
KFN vi mip_pair_add(vi a, vi b)
{
    vf fa = CAST_IF(a), fb = CAST_IF(b);
    vi even = CAST_FI(_mm256_shuffle_ps(fa, fb, _MM_SHUFFLE(2, 0, 2, 0)));
    vi odd = CAST_FI(_mm256_shuffle_ps(fa, fb, _MM_SHUFFLE(3, 1, 3, 1)));
    return _mm256_permute4x64_epi64(I_ADD(even, odd), _MM_SHUFFLE(3, 1, 2, 0));
}

#include "mip_body.h"
#else
typedef int tbni_mip_avx2_not_built;
#endif
