/* The BVH traversal kernel on AVX2, the four boxes of a node in four-double
 * vectors (lib/bvh_body.h over lib/simd_avx2.h). */
#include "bvh_internal.h"

#if defined(TBNI_AVX2)
#include "simd_avx2.h"
#include "bvh_body.h"
#else
typedef int tbni_bvh_avx2_not_built;
#endif
