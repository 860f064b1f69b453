/*
 * Internals of the MikkTSpace module (lib/mikk.c), shared with its tests.
 */
#ifndef TBN_MIKK_INTERNAL_H
#define TBN_MIKK_INTERNAL_H

#include "internal.h"

/* (float)acos((double)x) for x in [-1, 1], bit for bit: the reference rounds
 * a double arc cosine to float. A fast polynomial answers unless its result
 * lies too close to a float rounding boundary, where libm's acos decides. */
float tbni_mikk_acos(float x);

/* The same through libm alone: the definition the fast path must equal. */
float tbni_mikk_acos_libm(float x);

/* The test seam: tbn_mikk_tangents with kernels of at most `level`; walk
 * pairs edges one by one in face order and grows groups by the reference's
 * walk even where the per-fan solution applies (meshes without "group with
 * any" triangles). Every level, walking or not, gives bit-identical results. */
tbn_status tbni_mikk_tangents_path(const tbn_mesh *mesh, float *corner_tangents, void *scratch, size_t scratch_size,
                                   tbni_level level, bool walk);

/* ---- What the triangle kernels (lib/mikk_body.h) share with lib/mikk.c ---- */

enum {
    TRI_DEGENERATE = 1u,   /* two positions equal: left out until stage 6 */
    TRI_ANY = 4u,          /* no usable UV derivative: joins any group */
    TRI_PRESERVING = 8u    /* UV area > 0 */
};

/* Everything about one triangle that the walks over neighbours read, in one
 * 32-byte record: w[k] is corner k's welded vertex, nb[k] the triangle across
 * the edge from corner k to the next (NONE if unpaired), flags the TRI_* bits
 * and, from bit 16, which corners a group has taken. */
typedef struct mikk_tri {
    uint32_t w[3];
    uint32_t nb[3];
    uint32_t flags;
    uint32_t pad;
} mikk_tri;


/* asin(sqrt z) / sqrt z on [0, 1/4]: a degree-13 Chebyshev interpolant in z
 * turned into monomial form, relative error below 3e-15 (13 ulps of double),
 * evaluated by Estrin's scheme for a short dependency chain. */
#define ASIN_C0 0.9999999999999972
#define ASIN_C1 0.1666666666684282
#define ASIN_C2 0.07499999970330683
#define ASIN_C3 0.04464287887608836
#define ASIN_C4 0.030381094609644957
#define ASIN_C5 0.02239229512779822
#define ASIN_C6 0.01704065805854807
#define ASIN_C7 0.017271534746962445
#define ASIN_C8 (-0.01289668240738309)
#define ASIN_C9 0.13608924108207646
#define ASIN_C10 (-0.4392471411977255)
#define ASIN_C11 1.0445313153134033
#define ASIN_C12 (-1.4103104649382951)
#define ASIN_C13 0.8740216479596066
#define ACOS_PI 3.141592653589793
#define ACOS_HALF_PI 1.5707963267948966


/* r is within 2^-46 relative of acos x. Rounding it to float gives the
 * correctly rounded answer unless acos x is that close to a midpoint between
 * two floats: the 29 fraction bits a float drops then lie near 2^28, and
 * (about once in 30000 calls) libm decides. */
static inline bool acos_rounding_is_safe(double r)
{
    uint64_t bits;
    memcpy(&bits, &r, sizeof bits);
    return (uint32_t)(bits & 0x1FFFFFFFu) - (0x10000000u - 0x1000u) >= 0x2000u;
}


/* Stage 2 (each triangle's flags, and its corners' records of 8 floats in
 * cf: the projected s and t directions, the corner angle, the "any" mark) for
 * triangles [begin, end) in whole vectors; returns where it stopped, and
 * lib/mikk.c's scalar reference does the rest. */
#define TBNI_MIKK_KERNELS(isa) \
    size_t tbni_mikk_triangles_##isa(const tbni_mesh *m, mikk_tri *tri, float *cf, size_t begin, size_t end);
#if defined(TBNI_SSE2)
TBNI_MIKK_KERNELS(sse2)
#endif
#if defined(TBNI_AVX2)
TBNI_MIKK_KERNELS(avx2)
#endif
#undef TBNI_MIKK_KERNELS

#endif
