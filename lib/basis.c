/*
 * Per-triangle tangent basis: the 2x2 UV system of
 *   E. Lengyel, "Computing Tangent Space Basis Vectors for an Arbitrary Mesh",
 *   Terathon Software, 2001.
 * The solve itself, basis_solve, serves the scalar vertex-tangent loop too,
 * through tbni_basis_solve (lib/basis_internal.h).
 */
#include "basis_internal.h"

#include <float.h>

static inline bool basis_solve(const float p0[3], const float p1[3], const float p2[3], const float uv0[2],
                               const float uv1[2], const float uv2[2], float tangent[3], float bitangent[3])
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

/* Out of line for the other modules (lib/basis_internal.h says why);
 * tbn_triangle_basis, which stores the floats and widens nothing, inlines
 * the solve. */
TBNI_NOINLINE bool tbni_basis_solve(const float p0[3], const float p1[3], const float p2[3], const float uv0[2],
                                    const float uv1[2], const float uv2[2], float tangent[3], float bitangent[3])
{
    return basis_solve(p0, p1, p2, uv0, uv1, uv2, tangent, bitangent);
}

tbn_status tbn_triangle_basis(const float p0[3], const float p1[3], const float p2[3],
                              const float uv0[2], const float uv1[2], const float uv2[2],
                              float tangent[3], float bitangent[3])
{
    float p[3][3], uv[3][2], t[3], b[3];

    if (!p0 || !p1 || !p2 || !uv0 || !uv1 || !uv2 || !tangent || !bitangent)
        return TBN_E_NULL;
    /* Read into locals and solved into locals: the outputs may overlap the
     * inputs, and every array may have any alignment. */
    tbni_getf(p[0], p0, 3);
    tbni_getf(p[1], p1, 3);
    tbni_getf(p[2], p2, 3);
    tbni_getf(uv[0], uv0, 2);
    tbni_getf(uv[1], uv1, 2);
    tbni_getf(uv[2], uv2, 2);
    if (!basis_solve(p[0], p[1], p[2], uv[0], uv[1], uv[2], t, b))
        return TBN_E_DEGENERATE;
    tbni_putf(tangent, t, 3);
    tbni_putf(bitangent, b, 3);
    return TBN_OK;
}
