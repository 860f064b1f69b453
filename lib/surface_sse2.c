/* The normal-map space conversion kernels on SSE2, four texels a loop step
 * (lib/surface_body.h over lib/simd_sse2.h). */
#include "texel_internal.h"

#include <float.h>

#if defined(TBNI_SSE2)
#include "simd_sse2.h"
#include "surface_body.h"
#else
typedef int tbni_surface_sse2_not_built;
#endif
