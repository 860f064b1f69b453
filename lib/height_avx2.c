/* The height-to-normal kernels on AVX2, eight texels a vector, for CPUs that run it
 * (lib/height_body.h over lib/simd_avx2.h). */
#include "height_internal.h"

#if defined(TBNI_AVX2)
#include "simd_avx2.h"
#include "height_body.h"
#else
typedef int tbni_height_avx2_not_built;
#endif
