/* tbn_vertex_tangents' kernels on SSE2: the x86-64 baseline
 * (lib/vertex_body.h over lib/simd_sse2.h). */
#include "vertex_internal.h"

#if defined(TBNI_SSE2)
#include <float.h>

#include "simd_sse2.h"

/* The sums (T.xyz, 0, B.xyz, 0) at sum plus t and b rounded to float. */
KFN void add_sums(float *sum, v3d t, v3d b)
{
    vf ft, fb;
    v3d_to_f4x2(t, b, &ft, &fb);
    _mm_storeu_ps(sum, _mm_add_ps(_mm_loadu_ps(sum), ft));
    _mm_storeu_ps(sum + 4, _mm_add_ps(_mm_loadu_ps(sum + 4), fb));
}

#include "vertex_body.h"
#else
typedef int tbni_vertex_sse2_not_built;
#endif
