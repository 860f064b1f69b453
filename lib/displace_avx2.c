/* tbn_displace_mesh's kernel on AVX2 with FMA, eight vertices a vector, for CPUs that run it
 * (lib/displace_body.h over lib/simd_avx2.h). */
#include "displace_internal.h"

#if defined(TBNI_AVX2)
#include "simd_avx2.h"
#include "displace_body.h"
#else
typedef int tbni_displace_avx2_not_built;
#endif
