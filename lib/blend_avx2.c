/* The RGBA8 blend kernels on AVX2, eight texels a vector
 * (lib/blend_body.h over lib/simd_avx2.h). */
#include "blend_internal.h"

#include <float.h>

#if defined(TBNI_AVX2)
#include "simd_avx2.h"
#include "blend_body.h"
#else
typedef int tbni_blend_avx2_not_built;
#endif
