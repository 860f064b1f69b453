/* The normal-map space conversion kernels on AVX-512F, sixteen texels a
 * loop step (lib/surface_body.h over lib/simd_avx512.h). */
#include "texel_internal.h"

#include <float.h>

#if defined(TBNI_AVX512)
#include "simd_avx512.h"
#include "surface_body.h"
#else
typedef int tbni_surface_avx512_not_built;
#endif
