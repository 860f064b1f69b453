/* The even 2 x 2 mip kernel on AVX-512F, sixteen output texels a vector, for
 * CPUs that run it (lib/mip_body.h over lib/simd_avx512.h). */
#include "mip_internal.h"

#include <float.h>

#if defined(TBNI_AVX512)
#include "simd_avx512.h"

/* The pair sums of a then b in the order of the in-lane shuffles: in 64-bit
 * units (two sums each) a0 b0 a1 b1 a2 b2 a3 b3; mip_pair_order puts the a
 * units first, once for the finished texels. */
KFN vi mip_pair_add(vi a, vi b)
{
    vf fa = CAST_IF(a), fb = CAST_IF(b);
    vi even = CAST_FI(_mm512_shuffle_ps(fa, fb, _MM_SHUFFLE(2, 0, 2, 0)));
    vi odd = CAST_FI(_mm512_shuffle_ps(fa, fb, _MM_SHUFFLE(3, 1, 3, 1)));
    return I_ADD(even, odd);
}

KFN vi mip_pair_order(vi v)
{
    return _mm512_permutexvar_epi64(_mm512_set_epi64(7, 5, 3, 1, 6, 4, 2, 0), v);
}

#include "mip_body.h"
#else
typedef int tbni_mip_avx512_not_built;
#endif
