/* The normal-map space conversion kernels on AVX2, eight texels a loop step
 * (lib/surface_body.h over lib/simd_avx2.h). */
#include "texel_internal.h"

#include <float.h>

#if defined(TBNI_AVX2)
#include "simd_avx2.h"
#include "surface_body.h"
#else
typedef int tbni_surface_avx2_not_built;
#endif
