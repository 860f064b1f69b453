/* The BVH traversal kernel on SSE2, the four boxes of a node in two-double
 * vectors (lib/bvh_body.h over lib/simd_sse2.h). */
#include "bvh_internal.h"

#if defined(TBNI_SSE2)
#include "simd_sse2.h"
#include "bvh_body.h"
#else
typedef int tbni_bvh_sse2_not_built;
#endif
