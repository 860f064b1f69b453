/*
 * Per-vertex tangent frames.
 *   E. Lengyel, "Computing Tangent Space Basis Vectors for an Arbitrary Mesh",
 *   Terathon Software, 2001: sum each triangle's unnormalised T and B into its
 *   corners, Gram-Schmidt T against N, handedness from the sign of
 *   (N x T) . B. three.js BufferGeometry.computeTangents implements the same.
 *   Area and corner-angle weights of unit directions follow the vertex-normal
 *   weightings compared by G. Thurmer and C. A. Wuthrich, "Computing Vertex
 *   Normals from Polygonal Facets", JGT 3(1), 1998 (angle weights) and
 *   N. Max, "Weights for Computing Vertex Normals from Facet Normals", JGT
 *   4(2), 1999 (area weights among others).
 *   The fallback tangent is the first vector of T. Duff, J. Burgess,
 *   P. Christensen, C. Hery, A. Kensler, M. Liani, R. Villemin, "Building an
 *   Orthonormal Basis, Revisited", JCGT 6(1), 2017.
 *
 * Passes: validation (tbni_mesh_check reads every index), zeroing the sums
 * (folded into the triangle pass of the kernels), one pass over the
 * triangles adding into the sums, one pass over the vertices finishing them.
 * Each triangle is solved in double exactly as tbn_triangle_basis solves it
 * (lib/basis_internal.h) and rounded to float.
 * The sums are floats: a vertex has a handful of contributions, so float sums
 * stay within a few float ulps of three.js's double sums (the reference files
 * agree to 1.2e-7 per component, against the 1e-5 the tests ask), at half the
 * scratch and memory traffic of doubles. A vertex's sums are 32 bytes (T, pad,
 * B, pad), 64-byte aligned: one 256-bit add per corner, no cache-line splits,
 * and the vertex pass reads them with aligned-size loads and transposes.
 * On meshes without locality (shuffled triangles) the triangle pass is bound
 * by cache misses and prefetches a few triangles ahead.
 */
#include "vertex_internal.h"

#include "basis_internal.h"

size_t tbn_vertex_tangents_scratch_size(size_t vertex_count)
{
    size_t bytes;
    if (!tbni_size_mul(vertex_count, TBNI_VERTEX_ACC_FLOATS * sizeof(float), &bytes) ||
        !tbni_size_add(bytes, TBNI_VERTEX_SCRATCH_ALIGN, &bytes))
        return 0;
    return bytes;
}

/* ---- The triangle pass ---- */

static inline void add_contribution(float *acc, size_t vertex, const float t[3], const float b[3])
{
    float *sum = acc + TBNI_VERTEX_ACC_FLOATS * vertex;
    sum[0] += t[0];
    sum[1] += t[1];
    sum[2] += t[2];
    sum[4] += b[0];
    sum[5] += b[1];
    sum[6] += b[2];
}

/* Corner angle between edges e1 and e2; atan2 of |e1 x e2| and e1 . e2 keeps
 * full precision at angles near 0 and pi, where acos of a cosine does not.
 * Zero-length edges give 0. */
static double corner_angle(const double e1[3], const double e2[3])
{
    double c[3];
    c[0] = e1[1] * e2[2] - e1[2] * e2[1];
    c[1] = e1[2] * e2[0] - e1[0] * e2[2];
    c[2] = e1[0] * e2[1] - e1[1] * e2[0];
    return atan2(tbni_length3d(c), e1[0] * e2[0] + e1[1] * e2[1] + e1[2] * e2[2]);
}

/* Unit T and B of a solved triangle scaled by weight, rounded to float. */
static void weighted_directions(const float t[3], const float b[3], double t_len, double b_len,
                                double weight, float wt[3], float wb[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        wt[k] = (float)(weight * ((double)t[k] / t_len));
        wb[k] = (float)(weight * ((double)b[k] / b_len));
    }
}

void tbni_vertex_accumulate_scalar(const tbni_mesh *mesh, tbn_weighting weighting, float *acc)
{
    size_t tri;
    for (tri = 0; tri < mesh->triangle_count; tri++) {
        size_t v[3];
        float p[3][3], uv[3][2], t[3], b[3];
        double q[3][3], t_len, b_len;
        int c, k;

        for (c = 0; c < 3; c++) {
            v[c] = tbni_corner_vertex(mesh, 3 * tri + (size_t)c);
            tbni_load3(mesh->positions, mesh->positions_stride, v[c], p[c]);
            tbni_load2(mesh->texcoords, mesh->texcoords_stride, v[c], uv[c]);
        }
        if (!tbni_basis_solve(p[0], p[1], p[2], uv[0], uv[1], uv[2], t, b))
            continue;
        if (weighting == TBN_WEIGHT_LENGYEL) {
            for (c = 0; c < 3; c++)
                add_contribution(acc, v[c], t, b);
            continue;
        }

        {
            double td[3], bd[3];
            for (k = 0; k < 3; k++) {
                td[k] = (double)t[k];
                bd[k] = (double)b[k];
            }
            t_len = tbni_length3d(td);
            b_len = tbni_length3d(bd);
        }
        if (!(t_len > 0.0) || !(b_len > 0.0))
            continue;
        /* Edges out of each corner, in double: the differences of floats are
         * exact there. */
        for (c = 0; c < 3; c++)
            for (k = 0; k < 3; k++)
                q[c][k] = (double)p[(c + 1) % 3][k] - (double)p[c][k];
        if (weighting == TBN_WEIGHT_AREA) {
            double e2[3], cross[3], area;
            float wt[3], wb[3];
            for (k = 0; k < 3; k++)
                e2[k] = -q[2][k]; /* p2 - p0 */
            cross[0] = q[0][1] * e2[2] - q[0][2] * e2[1];
            cross[1] = q[0][2] * e2[0] - q[0][0] * e2[2];
            cross[2] = q[0][0] * e2[1] - q[0][1] * e2[0];
            area = 0.5 * tbni_length3d(cross);
            weighted_directions(t, b, t_len, b_len, area, wt, wb);
            for (c = 0; c < 3; c++)
                add_contribution(acc, v[c], wt, wb);
        } else {
            for (c = 0; c < 3; c++) {
                /* At corner c: toward the next corner, and toward the previous. */
                double back[3];
                float wt[3], wb[3];
                for (k = 0; k < 3; k++)
                    back[k] = -q[(c + 2) % 3][k];
                weighted_directions(t, b, t_len, b_len, corner_angle(q[c], back), wt, wb);
                add_contribution(acc, v[c], wt, wb);
            }
        }
    }
}

/* ---- The vertex pass ---- */

static inline uint32_t float_bits(float x)
{
    uint32_t u;
    memcpy(&u, &x, sizeof u);
    return u;
}

static inline float bits_float(uint32_t u)
{
    float x;
    memcpy(&x, &u, sizeof x);
    return x;
}

enum {
    ABS_MASK = TBNI_VERTEX_ABS_MASK,
    EXP_MASK = TBNI_VERTEX_EXP_MASK,
    EXP_CLAMP = TBNI_VERTEX_EXP_CLAMP,
    EXP_INVERT = TBNI_VERTEX_EXP_INVERT
};

/* The bits of a vector's largest |component| (integer order is float order for
 * non-negative floats); EXP_MASK or more means a NaN or Inf component. */
static inline uint32_t max_abs_bits(const float v[3])
{
    uint32_t a = float_bits(v[0]) & ABS_MASK, b = float_bits(v[1]) & ABS_MASK,
             c = float_bits(v[2]) & ABS_MASK;
    uint32_t m = a > b ? a : b;
    return m > c ? m : c;
}

/* A power of two that brings the largest component m of a finite vector into
 * [1, 4): multiplying by it is exact (barring components far below m), so the
 * result is that of the unscaled arithmetic, without its overflow and
 * underflow. A subnormal m (field 0) gets 2^127. */
static inline float rescale_factor(uint32_t max_bits)
{
    uint32_t e = max_bits & EXP_MASK;
    if (e > EXP_CLAMP)
        e = EXP_CLAMP;
    return bits_float(EXP_INVERT - e);
}

static inline void scale3(float v[3], float s)
{
    v[0] *= s;
    v[1] *= s;
    v[2] *= s;
}

/* The kernels below repeat these operations in this order, lane by lane. */
static void finish_vertex(const float sums[8], const float normal[3], float *tangent)
{
    float out[4], n[3], t[3], b[3], p[3], cross[3], inv, d, pp, tt, test;
    uint32_t nbits, tbits, bbits;
    bool t_ok, b_ok;

    memcpy(n, normal, sizeof n);
    nbits = max_abs_bits(n);
    if (nbits == 0 || nbits >= EXP_MASK) {
        n[0] = 0.0f;
        n[1] = 0.0f;
        n[2] = 1.0f;
    } else {
        scale3(n, rescale_factor(nbits));
    }
    inv = 1.0f / sqrtf(tbni_dot3f(n, n));
    scale3(n, inv);

    memcpy(t, sums, sizeof t);
    memcpy(b, sums + 4, sizeof b);
    tbits = max_abs_bits(t);
    bbits = max_abs_bits(b);
    scale3(t, rescale_factor(tbits));
    scale3(b, rescale_factor(bbits));

    d = tbni_dot3f(n, t);
    p[0] = t[0] - n[0] * d;
    p[1] = t[1] - n[1] * d;
    p[2] = t[2] - n[2] * d;
    pp = tbni_dot3f(p, p);
    tt = tbni_dot3f(t, t);
    t_ok = tbits < EXP_MASK && pp > 0x1p-40f * tt;
    b_ok = bbits < EXP_MASK;

    if (t_ok) {
        inv = 1.0f / sqrtf(pp);
        cross[0] = n[1] * t[2] - n[2] * t[1];
        cross[1] = n[2] * t[0] - n[0] * t[2];
        cross[2] = n[0] * t[1] - n[1] * t[0];
        test = tbni_dot3f(cross, b);
        out[0] = p[0] * inv;
        out[1] = p[1] * inv;
        out[2] = p[2] * inv;
        out[3] = (b_ok && test < 0.0f) ? -1.0f : 1.0f;
        tbni_putf(tangent, out, 4);
        return;
    }
    tbni_duff_tangent_f(n, out);
    out[3] = 1.0f;
    tbni_putf(tangent, out, 4);
}

void tbni_vertex_finish_scalar(const tbni_mesh *mesh, const float *acc, size_t begin, size_t end,
                               float *tangents)
{
    size_t v;
    for (v = begin; v < end; v++) {
        float n[3];
        tbni_load3(mesh->normals, mesh->normals_stride, v, n);
        finish_vertex(acc + TBNI_VERTEX_ACC_FLOATS * v, n, tangents + 4 * v);
    }
}

/* ---- Entry points ---- */

typedef void (*accumulate_kernel)(const tbni_mesh *, float *);
typedef size_t (*finish_kernel)(const tbni_mesh *, const float *, size_t, size_t, float *);

static void kernels_at(tbni_level level, accumulate_kernel *accumulate, finish_kernel *finish)
{
    *accumulate = NULL;
    *finish = NULL;
    switch (tbni_level_have(level)) {
#if defined(TBNI_AVX2)
    case TBNI_LEVEL_AVX512:
    case TBNI_LEVEL_AVX2:
        *accumulate = tbni_vertex_accumulate_lengyel_avx2;
        *finish = tbni_vertex_finish_avx2;
        break;
#endif
#if defined(TBNI_SSE2)
    case TBNI_LEVEL_SSE2:
        *accumulate = tbni_vertex_accumulate_lengyel_sse2;
        *finish = tbni_vertex_finish_sse2;
        break;
#endif
    default:
        break;
    }
}

tbn_status tbni_vertex_tangents_at(const tbn_mesh *mesh, tbn_weighting weighting, float *tangents, void *scratch,
                                   size_t scratch_size, tbni_level level)
{
    tbni_mesh m;
    tbn_status status;
    size_t need, v = 0;
    float *acc;
    accumulate_kernel accumulate;
    finish_kernel finish;

    status = tbni_mesh_check(mesh, TBNI_NEED_POSITIONS | TBNI_NEED_NORMALS | TBNI_NEED_TEXCOORDS, &m);
    if (status != TBN_OK)
        return status;
    if (!tangents)
        return TBN_E_NULL;
    if ((unsigned)weighting > (unsigned)TBN_WEIGHT_ANGLE)
        return TBN_E_RANGE;
    if (tbni_check_array(tangents, m.vertex_count, 0, 4 * sizeof(float)) != TBN_OK)
        return TBN_E_RANGE;
    need = tbn_vertex_tangents_scratch_size(m.vertex_count);
    if (need == 0)
        return TBN_E_RANGE;
    if (!scratch || scratch_size < need)
        return TBN_E_SCRATCH;

    /* The caller's buffer may have any alignment; the spare bytes cover the
     * step to the next 64-byte boundary. */
    acc = (float *)(void *)((unsigned char *)scratch +
                            ((TBNI_VERTEX_SCRATCH_ALIGN - (uintptr_t)scratch % TBNI_VERTEX_SCRATCH_ALIGN) %
                             TBNI_VERTEX_SCRATCH_ALIGN));
    kernels_at(level, &accumulate, &finish);
    if (accumulate && weighting == TBN_WEIGHT_LENGYEL) {
        accumulate(&m, acc);
    } else {
        memset(acc, 0, m.vertex_count * TBNI_VERTEX_ACC_FLOATS * sizeof(float));
        tbni_vertex_accumulate_scalar(&m, weighting, acc);
    }
    if (finish)
        v = finish(&m, acc, 0, m.vertex_count, tangents);
    tbni_vertex_finish_scalar(&m, acc, v, m.vertex_count, tangents);
    return TBN_OK;
}

tbn_status tbn_vertex_tangents(const tbn_mesh *mesh, tbn_weighting weighting, float *tangents, void *scratch,
                               size_t scratch_size)
{
    return tbni_vertex_tangents_at(mesh, weighting, tangents, scratch, scratch_size, TBNI_LEVEL_BEST);
}
