/* tbn_displace_mesh's kernel on SSE2, four vertices a vector: the x86-64 baseline
 * (lib/displace_body.h over lib/simd_sse2.h). */
#include "displace_internal.h"

#if defined(TBNI_SSE2)
#include "simd_sse2.h"
#include "displace_body.h"
#else
typedef int tbni_displace_sse2_not_built;
#endif
