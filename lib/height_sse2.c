/* The height-to-normal kernels on SSE2, four texels a vector: the x86-64 baseline
 * (lib/height_body.h over lib/simd_sse2.h). */
#include "height_internal.h"

#if defined(TBNI_SSE2)
#include "simd_sse2.h"
#include "height_body.h"
#else
typedef int tbni_height_sse2_not_built;
#endif
