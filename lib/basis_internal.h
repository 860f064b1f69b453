/*
 * The per-triangle solve of tbn_triangle_basis (lib/basis.c), shared with the
 * scalar vertex-tangent loop so that both apply exactly the same degeneracy
 * rule and produce the same bits. The SIMD triangle pass of
 * lib/vertex_body.h repeats these operations, in this order.
 */
#ifndef TBN_BASIS_INTERNAL_H
#define TBN_BASIS_INTERNAL_H

#include "internal.h"

/* Solves Q1 = s1 T + t1 B, Q2 = s2 T + t2 B in double and rounds T and B to
 * float. Returns false, writing nothing, when tbn_triangle_basis reports
 * TBN_E_DEGENERATE: collinear or coincident UVs, a determinant within rounding
 * of zero, a NaN or Inf input, or a T or B beyond float range. Out of line
 * (lib/basis.c): inlined into a caller that widens T and B again, gcc 12 at
 * -O3 vectorises the rounding together with the widening and uses the
 * unrounded doubles, which gave the area and angle weightings of
 * tbn_vertex_tangents other bits than every other build. */
bool tbni_basis_solve(const float p0[3], const float p1[3], const float p2[3], const float uv0[2],
                      const float uv1[2], const float uv2[2], float tangent[3], float bitangent[3]);

#endif /* TBN_BASIS_INTERNAL_H */
