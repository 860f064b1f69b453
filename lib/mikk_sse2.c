/* MikkTSpace's triangle stage on SSE2, four triangles a vector: the x86-64
 * baseline (lib/mikk_body.h over lib/simd_sse2.h). */
#include "mikk_internal.h"

#if defined(TBNI_SSE2)
#include <float.h>

#include "simd_sse2.h"

KFN void store_records(float *f, const vf fields[8])
{
    vf r0 = fields[0], r1 = fields[1], r2 = fields[2], r3 = fields[3];
    vf q0 = fields[4], q1 = fields[5], q2 = fields[6], q3 = fields[7];
    _MM_TRANSPOSE4_PS(r0, r1, r2, r3);
    _MM_TRANSPOSE4_PS(q0, q1, q2, q3);
    _mm_storeu_ps(f, r0);
    _mm_storeu_ps(f + 4, q0);
    _mm_storeu_ps(f + 24, r1);
    _mm_storeu_ps(f + 28, q1);
    _mm_storeu_ps(f + 48, r2);
    _mm_storeu_ps(f + 52, q2);
    _mm_storeu_ps(f + 72, r3);
    _mm_storeu_ps(f + 76, q3);
}

#include "mikk_body.h"
#else
typedef int tbni_mikk_sse2_not_built;
#endif
