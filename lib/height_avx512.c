/* The height-to-normal kernels on AVX-512F, sixteen texels a vector, for CPUs that run it
 * (lib/height_body.h over lib/simd_avx512.h). */
#include "height_internal.h"

#if defined(TBNI_AVX512)
#include "simd_avx512.h"
#include "height_body.h"
#else
typedef int tbni_height_avx512_not_built;
#endif
