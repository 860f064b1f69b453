/*
 * The per-triangle solve of tbn_triangle_basis (lib/basis.c), inline so that
 * the vertex-tangent loops apply exactly the same degeneracy rule and produce
 * the same bits without a call per triangle. The SIMD triangle pass of
 * lib/vertex_body.h repeats these operations, in this order.
 */
#ifndef TBN_BASIS_INTERNAL_H
#define TBN_BASIS_INTERNAL_H

#include "internal.h"

#include <float.h>

/* Solves Q1 = s1 T + t1 B, Q2 = s2 T + t2 B in double and rounds T and B to
 * float. Returns false, writing nothing, when tbn_triangle_basis reports
 * TBN_E_DEGENERATE: collinear or coincident UVs, a determinant within rounding
 * of zero, a NaN or Inf input, or a T or B beyond float range. */
static inline bool tbni_basis_solve(const float p0[3], const float p1[3], const float p2[3],
                                    const float uv0[2], const float uv1[2], const float uv2[2],
                                    float tangent[3], float bitangent[3])
{
    double q1[3], q2[3], s1, t1, s2, t2, det, scale, t[3], b[3];
    int k;

    /* In double, the differences of floats and their pairwise products are
     * exact, so exactly collinear UVs give a determinant of exactly zero. */
    s1 = (double)uv1[0] - (double)uv0[0];
    t1 = (double)uv1[1] - (double)uv0[1];
    s2 = (double)uv2[0] - (double)uv0[0];
    t2 = (double)uv2[1] - (double)uv0[1];
    det = s1 * t2 - s2 * t1;
    /* A relative test: d and the bound both scale with the square of the UVs.
     * Below it the sign of d is within the rounding of the float inputs. The
     * negated comparison also rejects NaN. */
    if (!(fabs(det) > (double)FLT_EPSILON * (fabs(s1 * t2) + fabs(s2 * t1))))
        return false;
    if (!isfinite(det))
        return false;

    scale = 1.0 / det;
    for (k = 0; k < 3; k++) {
        q1[k] = (double)p1[k] - (double)p0[k];
        q2[k] = (double)p2[k] - (double)p0[k];
        /* [T; B] = 1/d [t2 -t1; -s2 s1] [Q1; Q2] */
        t[k] = (t2 * q1[k] - t1 * q2[k]) * scale;
        b[k] = (s1 * q2[k] - s2 * q1[k]) * scale;
        if (!(fabs(t[k]) <= (double)FLT_MAX) || !(fabs(b[k]) <= (double)FLT_MAX))
            return false;
    }
    for (k = 0; k < 3; k++) {
        tangent[k] = (float)t[k];
        bitangent[k] = (float)b[k];
    }
    return true;
}

#endif /* TBN_BASIS_INTERNAL_H */
