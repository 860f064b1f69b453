/* tbn_vertex_tangents' kernels on AVX2, for CPUs that run it
 * (lib/vertex_body.h over lib/simd_avx2.h): one 256-bit add per corner. */
#include "vertex_internal.h"

#if defined(TBNI_AVX2)
#include <float.h>

#include "simd_avx2.h"

KFN void add_sums(float *sum, v3d t, v3d b)
{
    _mm256_storeu_ps(sum, _mm256_add_ps(_mm256_loadu_ps(sum), v3d_to_f8(t, b)));
}

#include "vertex_body.h"
#else
typedef int tbni_vertex_avx2_not_built;
#endif
