/*
 * Per-triangle tangent basis: the 2x2 UV system of
 *   E. Lengyel, "Computing Tangent Space Basis Vectors for an Arbitrary Mesh",
 *   Terathon Software, 2001.
 * The solve itself is tbni_basis_solve (lib/basis_internal.h), shared with the
 * vertex-tangent loops.
 */
#include "basis_internal.h"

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
    if (!tbni_basis_solve(p[0], p[1], p[2], uv[0], uv[1], uv[2], t, b))
        return TBN_E_DEGENERATE;
    tbni_putf(tangent, t, 3);
    tbni_putf(bitangent, b, 3);
    return TBN_OK;
}
