/* tbn_texel_map's row kernel on SSE2, two texels a block
 * (lib/texel_body.h over lib/simd_sse2.h). */
#include "texel_internal.h"

#if defined(TBNI_SSE2)
#include "simd_sse2.h"

KFN vd v_d_iota(void)
{
    return _mm_set_pd(1.0, 0.0);
}

KFN_LOOP void v_texel_store(tbn_texel *p, uint32_t tri, vd b1, vd b2, unsigned lanes)
{
    float f1[4], f2[4];
    int i;
    _mm_storeu_ps(f1, _mm_cvtpd_ps(b1));
    _mm_storeu_ps(f2, _mm_cvtpd_ps(b2));
    for (i = 0; i < 2; i++)
        if ((lanes >> i & 1u) && p[i].triangle == TBN_NO_TRIANGLE) {
            p[i].triangle = tri;
            p[i].b1 = f1[i];
            p[i].b2 = f2[i];
        }
}

#include "texel_body.h"
#else
typedef int tbni_texel_sse2_not_built;
#endif
