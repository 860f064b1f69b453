/* The RGBA8 blend kernels on SSE2, four texels a vector
 * (lib/blend_body.h over lib/simd_sse2.h). */
#include "blend_internal.h"

#include <float.h>

#if defined(TBNI_SSE2)
#include "simd_sse2.h"
#include "blend_body.h"
#else
typedef int tbni_blend_sse2_not_built;
#endif
