/*
 * Internals of tbn_light_to_tangent (lib/light.c), shared with its kernels,
 * tests and bench.
 */
#ifndef TBN_LIGHT_INTERNAL_H
#define TBN_LIGHT_INTERNAL_H

#include "internal.h"
#include "frame_internal.h"

/* The resolved light of tbn_light_to_tangent: for a directional light, the
 * unit direction toward it; for a point light, its position. */
typedef struct tbni_light {
    float xyz[3];
    bool point;
} tbni_light;

/* Squared lengths in [TINY, HUGE] keep every float product below finite and
 * normal; outside, the vertex takes the double path. */
#define TBNI_LIGHT_TINY 1e-30f
#define TBNI_LIGHT_HUGE 1e30f
/* A tangent closer than about half a degree to the normal loses too much to
 * cancellation in float; the double path decides those. */
#define TBNI_LIGHT_PERP_MIN 1e-4f

/* Vertices [begin, end) of tbn_light_to_tangent on a checked mesh, in double
 * precision through tbni_frame_build: the reference. */
void tbni_light_to_tangent_reference(const tbni_mesh *mesh, const float *tangents, const tbni_light *light,
                                     float *out, size_t begin, size_t end);

/* The test seam: vertices [begin, end) with kernels of at most `level`.
 * TBNI_LEVEL_SCALAR is the float path, which hands what float cannot do
 * exactly enough to the reference; TBNI_LEVEL_BEST is what
 * tbn_light_to_tangent runs. Every level agrees with the reference within
 * 4e-6 per component (float rounding and the kernels' 22-bit reciprocal
 * square roots; every result is a unit vector). */
void tbni_light_to_tangent_at(tbni_level level, const tbni_mesh *mesh, const float *tangents,
                              const tbni_light *light, float *out, size_t begin, size_t end);

/* The kernels (lib/light_body.h): whole vectors of vertices from begin; the
 * vertices outside the float-safe range are not written but appended to redo
 * (TBNI_REDO_CAPACITY entries, *redo_count used). Return where they stopped:
 * the last whole vector, or where redo could overflow. */
#define TBNI_LIGHT_KERNELS(isa) \
    size_t tbni_light_kernel_##isa(const tbni_mesh *m, const float *tangents, const tbni_light *light, \
                                   float *out, size_t begin, size_t end, size_t *redo, size_t *redo_count);
#if defined(TBNI_SSE2)
TBNI_LIGHT_KERNELS(sse2)
#endif
#if defined(TBNI_AVX2)
TBNI_LIGHT_KERNELS(avx2)
#endif
#undef TBNI_LIGHT_KERNELS

#endif /* TBN_LIGHT_INTERNAL_H */
