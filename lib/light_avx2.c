/* tbn_light_to_tangent's kernel on AVX2 with FMA, eight vertices a vector, for CPUs that run it
 * (lib/light_body.h over lib/simd_avx2.h). */
#include "light_internal.h"

#if defined(TBNI_AVX2)
#include "simd_avx2.h"
#include "light_body.h"
#else
typedef int tbni_light_avx2_not_built;
#endif
