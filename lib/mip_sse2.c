/* The even 2 x 2 mip kernel on SSE2, four output texels a vector
 * (lib/mip_body.h over lib/simd_sse2.h). */
#include "mip_internal.h"

#include <float.h>

#if defined(TBNI_SSE2)
#include "simd_sse2.h"

/* Lane j: a[2j] + a[2j+1] for j < 2, then the same of b. */
KFN vi mip_pair_add(vi a, vi b)
{
    vf fa = CAST_IF(a), fb = CAST_IF(b);
    vi even = CAST_FI(_mm_shuffle_ps(fa, fb, _MM_SHUFFLE(2, 0, 2, 0)));
    vi odd = CAST_FI(_mm_shuffle_ps(fa, fb, _MM_SHUFFLE(3, 1, 3, 1)));
    return I_ADD(even, odd);
}

/* The sums above are already in order. */
KFN vi mip_pair_order(vi v)
{
    return v;
}

#include "mip_body.h"
#else
typedef int tbni_mip_sse2_not_built;
#endif
