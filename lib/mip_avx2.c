/* The even 2 x 2 mip kernel on AVX2, eight output texels a vector, for CPUs
 * that run it (lib/mip_body.h over lib/simd_avx2.h). */
#include "mip_internal.h"

#include <float.h>

#if defined(TBNI_AVX2)
#include "simd_avx2.h"

/* The pair sums of a then b in the order of the in-lane shuffles,
 * a0 a2 b0 b2 | a4 a6 b4 b6 (lane k holding pair k); mip_pair_order puts
 * the a lanes first, once for the finished texels. */
KFN vi mip_pair_add(vi a, vi b)
{
    vf fa = CAST_IF(a), fb = CAST_IF(b);
    vi even = CAST_FI(_mm256_shuffle_ps(fa, fb, _MM_SHUFFLE(2, 0, 2, 0)));
    vi odd = CAST_FI(_mm256_shuffle_ps(fa, fb, _MM_SHUFFLE(3, 1, 3, 1)));
    return I_ADD(even, odd);
}

KFN vi mip_pair_order(vi v)
{
    return _mm256_permute4x64_epi64(v, _MM_SHUFFLE(3, 1, 2, 0));
}

#include "mip_body.h"
#else
typedef int tbni_mip_avx2_not_built;
#endif
