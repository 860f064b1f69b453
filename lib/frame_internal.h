/*
 * Internals of the frame module (lib/frame.c, lib/displace.c), shared with its
 * tests and bench: the scalar reference paths of the streaming loops, so the
 * tests can compare them with the dispatched ones.
 */
#ifndef TBN_FRAME_INTERNAL_H
#define TBN_FRAME_INTERNAL_H

#include "internal.h"

/* tbn_frame in double precision: rows T, B, N, orthonormal and finite for any
 * input (the fallbacks are tbn_frame's). normal (3 floats) and tangent (4) are
 * the caller's and may have any alignment. */
void tbni_frame_build(const float *normal, const float *tangent, double frame[9]);

/* Normalises v in place, scaling first so that no finite input overflows or
 * underflows. Returns false (v untouched) when v is zero or not finite. */
bool tbni_normalize_d(double v[3]);

/* The resolved light of tbn_light_to_tangent: for a directional light, the
 * unit direction toward it; for a point light, its position. */
typedef struct tbni_light {
    float xyz[3];
    bool point;
} tbni_light;

/* Vertices [begin, end) of tbn_light_to_tangent on a checked mesh: the scalar
 * reference (double precision through tbni_frame_build), the scalar float
 * path (which hands the vertices float cannot do exactly enough to the
 * reference), and the path tbn_light_to_tangent takes (the AVX2 kernel when
 * built and the CPU has it, then the SSE2 kernel, then the float path for
 * the tail). All agree
 * within 4e-6 per component (float rounding and the 22-bit reciprocal square
 * roots of the kernel; every result is a unit vector). */
void tbni_light_to_tangent_scalar(const tbni_mesh *mesh, const float *tangents, const tbni_light *light,
                                  float *out, size_t begin, size_t end);
void tbni_light_to_tangent_float(const tbni_mesh *mesh, const float *tangents, const tbni_light *light,
                                 float *out, size_t begin, size_t end);
/* The SIMD kernels alone: each does whole groups of 4 (SSE2) or 8 (AVX2)
 * vertices from begin and returns where it stopped (begin itself when the
 * CPU, or a stride too large for 32-bit gather offsets, rules AVX2 out). */
#if defined(TBNI_SSE2)
size_t tbni_light_to_tangent_sse2(const tbni_mesh *mesh, const float *tangents, const tbni_light *light,
                                  float *out, size_t begin, size_t end);
#endif
#if defined(TBNI_AVX2)
size_t tbni_light_to_tangent_avx2(const tbni_mesh *mesh, const float *tangents, const tbni_light *light,
                                  float *out, size_t begin, size_t end);
#endif
void tbni_light_to_tangent_fast(const tbni_mesh *mesh, const float *tangents, const tbni_light *light,
                                float *out, size_t begin, size_t end);

/* A checked height map, ready to sample. */
typedef struct tbni_height_map {
    const unsigned char *pixels;
    size_t row_stride;
    uint32_t width, height;
    tbn_format format;
    tbn_wrap wrap_u, wrap_v;
} tbni_height_map;

/* Checks image, format and wraps as tbn_displace_mesh does and fills map. */
tbn_status tbni_height_map_check(const tbn_image *image, tbn_wrap wrap_u, tbn_wrap wrap_v,
                                 tbni_height_map *map);

/* tbn_sample_bilinear on a checked map. */
double tbni_sample_bilinear(const tbni_height_map *map, float u, float v);

/* Vertices [begin, end) of tbn_displace_mesh on a checked mesh and map: the
 * scalar reference (each vertex exactly tbn_displace of tbn_sample_bilinear),
 * and the path tbn_displace_mesh takes (the AVX2 kernel when built and the CPU
 * has it, the scalar reference for the tail and for vertices whose taps wrap).
 * The kernel blends in float: its heights are within 4 float ulps of the
 * largest tap of the scalar ones, so positions agree within
 * 4 ulp(max tap) |scale| + 2 ulp(|p| + |offset|). */
void tbni_displace_mesh_scalar(const tbni_mesh *mesh, const tbni_height_map *map, float scale,
                               float midlevel, float *out, size_t begin, size_t end);
void tbni_displace_mesh_fast(const tbni_mesh *mesh, const tbni_height_map *map, float scale,
                             float midlevel, float *out, size_t begin, size_t end);

/* A mesh check for the functions that ignore indices: every attribute in needs
 * over vertex_count vertices, and no index at all (any vertex count). */
tbn_status tbni_mesh_check_vertices(const tbn_mesh *mesh, unsigned needs, tbni_mesh *out);

#if defined(TBNI_AVX2)
#include <immintrin.h>

/* AVX2 helpers of the frame module's kernels. */

/* 1/sqrt(a) to about 22 bits: the hardware estimate and one Newton step. */
__attribute__((target("avx2,fma"))) static inline __m256 tbni_rsqrt_nr_avx2(__m256 a)
{
    __m256 r = _mm256_rsqrt_ps(a);
    __m256 half_ar = _mm256_mul_ps(_mm256_mul_ps(a, _mm256_set1_ps(0.5f)), r);
    return _mm256_mul_ps(r, _mm256_fnmadd_ps(half_ar, r, _mm256_set1_ps(1.5f)));
}

__attribute__((target("avx2,fma"))) static inline __m256 tbni_dot_avx2(__m256 ax, __m256 ay, __m256 az, __m256 bx,
                                                               __m256 by, __m256 bz)
{
    return _mm256_fmadd_ps(ax, bx, _mm256_fmadd_ps(ay, by, _mm256_mul_ps(az, bz)));
}

/* Eight xyz triples, stride bytes apart, as x, y, z vectors. Packed triples
 * are loaded whole and deinterleaved in registers (the three-shuffle-pairs
 * scheme of Intel's "3D Vector Normalization Using 256-Bit Intel AVX"), others
 * are gathered. Lanes hold vertices 0-3 in the low half and 4-7 in the high. */
__attribute__((target("avx2,fma"))) static inline void tbni_load3_avx2(const unsigned char *base, size_t stride,
                                                                 __m256i offsets, __m256 *x, __m256 *y,
                                                                 __m256 *z)
{
    const float *f = (const float *)(const void *)base;
    if (stride == 12) {
        __m256 m03 = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(f)), _mm_loadu_ps(f + 12), 1);
        __m256 m14 = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(f + 4)), _mm_loadu_ps(f + 16), 1);
        __m256 m25 = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(f + 8)), _mm_loadu_ps(f + 20), 1);
        __m256 xy = _mm256_shuffle_ps(m14, m25, _MM_SHUFFLE(2, 1, 3, 2));
        __m256 yz = _mm256_shuffle_ps(m03, m14, _MM_SHUFFLE(1, 0, 2, 1));
        *x = _mm256_shuffle_ps(m03, xy, _MM_SHUFFLE(2, 0, 3, 0));
        *y = _mm256_shuffle_ps(yz, xy, _MM_SHUFFLE(3, 1, 2, 0));
        *z = _mm256_shuffle_ps(yz, m25, _MM_SHUFFLE(3, 0, 3, 1));
    } else {
        *x = _mm256_i32gather_ps(f, offsets, 1);
        *y = _mm256_i32gather_ps(f + 1, offsets, 1);
        *z = _mm256_i32gather_ps(f + 2, offsets, 1);
    }
}

/* The inverse of the packed tbni_load3_avx2: eight packed xyz triples to out. */
__attribute__((target("avx2,fma"))) static inline void tbni_store3_avx2(float *out, __m256 x, __m256 y, __m256 z)
{
    __m256 rxy = _mm256_shuffle_ps(x, y, _MM_SHUFFLE(2, 0, 2, 0));
    __m256 ryz = _mm256_shuffle_ps(y, z, _MM_SHUFFLE(3, 1, 3, 1));
    __m256 rzx = _mm256_shuffle_ps(z, x, _MM_SHUFFLE(3, 1, 2, 0));
    __m256 m03 = _mm256_shuffle_ps(rxy, rzx, _MM_SHUFFLE(2, 0, 2, 0));
    __m256 m14 = _mm256_shuffle_ps(ryz, rxy, _MM_SHUFFLE(3, 1, 2, 0));
    __m256 m25 = _mm256_shuffle_ps(rzx, ryz, _MM_SHUFFLE(3, 1, 3, 1));
    _mm_storeu_ps(out, _mm256_castps256_ps128(m03));
    _mm_storeu_ps(out + 4, _mm256_castps256_ps128(m14));
    _mm_storeu_ps(out + 8, _mm256_castps256_ps128(m25));
    _mm_storeu_ps(out + 12, _mm256_extractf128_ps(m03, 1));
    _mm_storeu_ps(out + 16, _mm256_extractf128_ps(m14, 1));
    _mm_storeu_ps(out + 20, _mm256_extractf128_ps(m25, 1));
}
#endif

#endif /* TBN_FRAME_INTERNAL_H */
