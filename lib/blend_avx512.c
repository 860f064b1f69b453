/* The RGBA8 blend kernels on AVX-512F, sixteen texels a vector, for CPUs
 * that run it (lib/blend_body.h over lib/simd_avx512.h). */
#include "blend_internal.h"

#include <float.h>

#if defined(TBNI_AVX512)
#include "simd_avx512.h"
#include "blend_body.h"
#else
typedef int tbni_blend_avx512_not_built;
#endif
