/* tbn_light_to_tangent's kernel on SSE2, four vertices a vector: the x86-64 baseline
 * (lib/light_body.h over lib/simd_sse2.h). */
#include "light_internal.h"

#if defined(TBNI_SSE2)
#include "simd_sse2.h"
#include "light_body.h"
#else
typedef int tbni_light_sse2_not_built;
#endif
