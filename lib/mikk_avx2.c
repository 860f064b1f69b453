/* MikkTSpace's triangle stage on AVX2, eight triangles a vector, for CPUs
 * that run it (lib/mikk_body.h over lib/simd_avx2.h). */
#include "mikk_internal.h"

#if defined(TBNI_AVX2)
#include <float.h>

#include "simd_avx2.h"

KFN void store_records(float *f, const vf r[8])
{
    vf t0 = _mm256_unpacklo_ps(r[0], r[1]), t1 = _mm256_unpackhi_ps(r[0], r[1]);
    vf t2 = _mm256_unpacklo_ps(r[2], r[3]), t3 = _mm256_unpackhi_ps(r[2], r[3]);
    vf t4 = _mm256_unpacklo_ps(r[4], r[5]), t5 = _mm256_unpackhi_ps(r[4], r[5]);
    vf t6 = _mm256_unpacklo_ps(r[6], r[7]), t7 = _mm256_unpackhi_ps(r[6], r[7]);
    vf u0 = _mm256_shuffle_ps(t0, t2, 0x44), u1 = _mm256_shuffle_ps(t0, t2, 0xEE);
    vf u2 = _mm256_shuffle_ps(t1, t3, 0x44), u3 = _mm256_shuffle_ps(t1, t3, 0xEE);
    vf u4 = _mm256_shuffle_ps(t4, t6, 0x44), u5 = _mm256_shuffle_ps(t4, t6, 0xEE);
    vf u6 = _mm256_shuffle_ps(t5, t7, 0x44), u7 = _mm256_shuffle_ps(t5, t7, 0xEE);
    _mm256_storeu_ps(f, _mm256_permute2f128_ps(u0, u4, 0x20));
    _mm256_storeu_ps(f + 24, _mm256_permute2f128_ps(u1, u5, 0x20));
    _mm256_storeu_ps(f + 48, _mm256_permute2f128_ps(u2, u6, 0x20));
    _mm256_storeu_ps(f + 72, _mm256_permute2f128_ps(u3, u7, 0x20));
    _mm256_storeu_ps(f + 96, _mm256_permute2f128_ps(u0, u4, 0x31));
    _mm256_storeu_ps(f + 120, _mm256_permute2f128_ps(u1, u5, 0x31));
    _mm256_storeu_ps(f + 144, _mm256_permute2f128_ps(u2, u6, 0x31));
    _mm256_storeu_ps(f + 168, _mm256_permute2f128_ps(u3, u7, 0x31));
}

#include "mikk_body.h"
#else
typedef int tbni_mikk_avx2_not_built;
#endif
