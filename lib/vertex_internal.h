/*
 * Internals of tbn_vertex_tangents (lib/vertex.c), shared with its kernels
 * and tests: the scalar reference loops, the kernels, and the test seam that
 * runs a chosen level, so that the tests can prove the kernels give the
 * reference's bits.
 */
#ifndef TBN_VERTEX_INTERNAL_H
#define TBN_VERTEX_INTERNAL_H

#include "internal.h"

/* Scratch layout: per vertex 32 bytes, the float sums T.x T.y T.z 0 B.x B.y
 * B.z 0, starting at the first 64-byte boundary of the caller's buffer, so
 * that no vertex's sums straddle a cache line and one 32-byte add updates
 * them. */
enum {
    TBNI_VERTEX_ACC_FLOATS = 8,
    TBNI_VERTEX_SCRATCH_ALIGN = 64
};

/* The bit fields the vertex pass rescales with (lib/vertex.c). */
enum {
    TBNI_VERTEX_ABS_MASK = 0x7fffffff,
    TBNI_VERTEX_EXP_MASK = 0x7f800000,
    /* Exponent fields: 2^k has field (k + 127) << 23. */
    TBNI_VERTEX_EXP_CLAMP = 253 << 23,
    TBNI_VERTEX_EXP_INVERT = 254 << 23
};

/* The test seam: tbn_vertex_tangents with kernels of at most `level`
 * (TBNI_LEVEL_SCALAR: the reference); same checks, same contract, the same
 * bits at every level. */
tbn_status tbni_vertex_tangents_at(const tbn_mesh *mesh, tbn_weighting weighting, float *tangents, void *scratch,
                                   size_t scratch_size, tbni_level level);

/* Adds every solvable triangle's weighted T and B to its corners' sums in acc
 * (vertex_count * 8 floats, zeroed by the caller). */
void tbni_vertex_accumulate_scalar(const tbni_mesh *mesh, tbn_weighting weighting, float *acc);

/* Turns the sums of vertices [begin, end) into unit tangents and signs. */
void tbni_vertex_finish_scalar(const tbni_mesh *mesh, const float *acc, size_t begin, size_t end,
                               float *tangents);

/* The kernels (lib/vertex_body.h). The triangle pass, TBN_WEIGHT_LENGYEL
 * only: the reference's sums, bit for bit; acc need not be zeroed (the pass
 * zeroes it as it goes). The vertex pass: whole vectors of vertices from
 * begin, the reference's bits; returns where it stopped. */
#define TBNI_VERTEX_KERNELS(isa) \
    void tbni_vertex_accumulate_lengyel_##isa(const tbni_mesh *mesh, float *acc); \
    size_t tbni_vertex_finish_##isa(const tbni_mesh *mesh, const float *acc, size_t begin, size_t end, \
                                    float *tangents);
#if defined(TBNI_SSE2)
TBNI_VERTEX_KERNELS(sse2)
#endif
#if defined(TBNI_AVX2)
TBNI_VERTEX_KERNELS(avx2)
#endif
#undef TBNI_VERTEX_KERNELS

#endif /* TBN_VERTEX_INTERNAL_H */
