/*
 * Internals of the surface, texel-map and normal-map-space module
 * (lib/surface.c, lib/texel.c), shared with its tests and bench.
 */
#ifndef TBN_TEXEL_INTERNAL_H
#define TBN_TEXEL_INTERNAL_H

#include "internal.h"

/* A validated surface: the mesh checked for the attributes asked, strides
 * resolved, the tangent array checked over its count. */
typedef struct tbni_surface {
    tbni_mesh mesh;
    const unsigned char *tangents;
    size_t tangents_stride;
    bool per_corner;
    tbn_pixel_frame pixel_frame;
} tbni_surface;

/* Checks a surface: the mesh attributes in needs (TBNI_NEED_NORMALS is always
 * added), the tangents, tangents_per_corner and pixel_frame. With scan, every
 * index is checked against vertex_count (tbni_mesh_check); without, only the
 * index array's span is, and the caller must check the indices it reads. */
tbn_status tbni_surface_check(const tbn_surface *surface, unsigned needs, bool scan, tbni_surface *out);

/* The data of one triangle's three corners, loaded once so that many points
 * of the triangle are cheap: positions (when the surface has them), normals,
 * tangents, and the per-corner bitangents w (N x T) of
 * TBN_PIXEL_VERTEX_BITANGENT (rounded to float, as a vertex shader outputs
 * them; filled only for a surface with that frame). */
typedef struct tbni_corners {
    float p[3][3], n[3][3], t[3][4], b[3][3];
    bool has_positions;
} tbni_corners;

/* The affine map from a texel's (column, row) to the barycentrics of its
 * centre in the float UV triangle, for a map of texel size inv_w x inv_h in
 * UV (1 / width, 1 / height): b1 = b1_0 + b1_c column + b1_r row, and b2
 * alike. False when the UV triangle has no inverse or the map is not
 * finite. */
typedef struct tbni_bary_map {
    double b1_0, b1_c, b1_r, b2_0, b2_c, b2_r;
} tbni_bary_map;

static inline bool tbni_bary_map_of(const float uv[3][2], double inv_w, double inv_h, tbni_bary_map *m)
{
    double u0 = (double)uv[0][0], v0 = (double)uv[0][1];
    double su1 = (double)uv[1][0] - u0, sv1 = (double)uv[1][1] - v0;
    double su2 = (double)uv[2][0] - u0, sv2 = (double)uv[2][1] - v0;
    double d = su1 * sv2 - su2 * sv1;
    double cu, cv;
    if (!(d != 0.0) || !isfinite(d))
        return false;
    /* Centre (U, V) = ((c + 0.5) / W, (r + 0.5) / H):
     * b1 = ((U - u0) sv2 - (V - v0) su2) / d, b2 = (su1 (V - v0) - sv1 (U - u0)) / d. */
    cu = 0.5 * inv_w - u0;
    cv = 0.5 * inv_h - v0;
    m->b1_0 = (cu * sv2 - cv * su2) / d;
    m->b1_c = inv_w * sv2 / d;
    m->b1_r = -inv_h * su2 / d;
    m->b2_0 = (su1 * cv - sv1 * cu) / d;
    m->b2_c = -inv_w * sv1 / d;
    m->b2_r = inv_h * su1 / d;
    return isfinite(m->b1_0) && isfinite(m->b1_c) && isfinite(m->b1_r) && isfinite(m->b2_0) &&
           isfinite(m->b2_c) && isfinite(m->b2_r);
}

/* ---- Rasterisation, shared by tbn_texel_map's reference and kernels ---- */

/* One edge's bound on a row's columns, stepped from row to row without
 * dividing: q is the bound's offset from column c0 and rem the remainder of
 * the exact quotient it came from, kept in [0, den); each row adds dq and dr
 * and carries rem's overflow into q, by -1 for the ceiling of a left bound
 * and by 1 for the floor of a right one. */
typedef struct tbni_edge_step {
    int64_t q, rem, dq, dr, den;
} tbni_edge_step;

/* Without a branch: the carry depends on the edge's slope and the row, so a
 * branch on it is mispredicted about as often as not. */
static inline void tbni_edge_next(tbni_edge_step *s, int64_t inc)
{
    int64_t rem = s->rem + s->dr, carry = -(int64_t)(rem >= s->den);
    s->rem = rem - (carry & s->den);
    s->q += s->dq + (carry & inc);
}

/* A snapped triangle's rows [r0, r1] of the map, within columns [c0, c1]:
 * its edges' column bounds at the next row to fill, those that bound a row on
 * the left (lower) and on the right (upper), each side's one or two edges (a
 * lone edge repeated, which bounds the row the same way twice), and the
 * barycentric map of its float UVs. */
typedef struct tbni_texel_tri {
    tbn_texel *texels;
    size_t width;
    int64_t r0, r1, c0, c1;
    tbni_edge_step lower[2], upper[2];
    tbni_bary_map m;
    uint32_t tri;
} tbni_texel_tri;

/* The columns [*lo, *hi] of the next row whose centres the triangle covers
 * (none when *lo > *hi); the edges move on to the row after. */
static inline void tbni_texel_span(tbni_texel_tri *t, int64_t *lo, int64_t *hi)
{
    int64_t l = t->c0, h = t->c1, c0 = t->c0;
    l = c0 + t->lower[0].q > l ? c0 + t->lower[0].q : l;
    l = c0 + t->lower[1].q > l ? c0 + t->lower[1].q : l;
    h = c0 + t->upper[0].q < h ? c0 + t->upper[0].q : h;
    h = c0 + t->upper[1].q < h ? c0 + t->upper[1].q : h;
    tbni_edge_next(&t->lower[0], -1);
    tbni_edge_next(&t->lower[1], -1);
    tbni_edge_next(&t->upper[0], 1);
    tbni_edge_next(&t->upper[1], 1);
    *lo = l;
    *hi = h;
}

/* The texel at column col of a row whose barycentrics start at b1_row and
 * b2_row (b1_0 + b1_r row, b2 alike): tri and the barycentrics of its
 * centre when it is still empty, the lowest index winning an overlap. */
static inline void tbni_texel_put(tbn_texel *out, int64_t col, double b1_row, double b2_row,
                                  const tbni_bary_map *m, uint32_t tri)
{
    tbn_texel *t = &out[col];
    if (t->triangle == TBN_NO_TRIANGLE) {
        /* Clamped into the triangle: the centre is inside the snapped
         * footprint, which rounding (or clipping a corner far outside the
         * map) can leave a hair outside the float triangle's. */
        double b1 = b1_row + m->b1_c * (double)col, b2 = b2_row + m->b2_c * (double)col;
        b1 = b1 > 0.0 ? b1 : 0.0;
        b2 = b2 > 0.0 ? b2 : 0.0;
        if (b1 + b2 > 1.0) {
            double sum = b1 + b2;
            b1 /= sum;
            b2 /= sum;
        }
        t->triangle = tri;
        t->b1 = (float)b1;
        t->b2 = (float)b2;
    }
}

/* Every row of t, from t->r0 to t->r1, each texel as tbni_texel_put writes
 * it: whole blocks of W / 2 texels, the texels of a block outside the row's
 * span or already covered left as they are. */
#define TBNI_TEXEL_KERNELS(isa) \
    void tbni_texel_rows_##isa(tbni_texel_tri *t); \
    size_t tbni_texels_check_##isa(const tbn_texel *texels, size_t count, uint32_t limit, bool *bad);
#if defined(TBNI_SSE2)
TBNI_TEXEL_KERNELS(sse2)
#endif
#if defined(TBNI_AVX2)
TBNI_TEXEL_KERNELS(avx2)
#endif
#undef TBNI_TEXEL_KERNELS

/* Whether each of texels[0, count) is uncovered or names a triangle below
 * triangle_count with finite weights, on the kernels of the highest level
 * at most `level`: the check the conversions and the bake make before they
 * write anything. */
bool tbni_texels_valid_at(tbni_level level, const tbn_texel *texels, size_t count, size_t triangle_count);
_Static_assert(sizeof(tbn_texel) == 3 * sizeof(uint32_t), "the check's kernels read a texel as three words");

/* tbn_texel_map on the kernels of the highest level at most `level`. */
tbn_status tbni_texel_map_at(tbni_level level, const tbn_mesh *mesh, uint32_t width, uint32_t height,
                             uint32_t row_begin, uint32_t row_end, tbn_texel *texels);

/* ---- The conversions through the MikkTSpace frame, shared with their kernels ---- */

/* Texels converted a block at a time, and the most texels a kernel takes a
 * loop step (AVX-512's sixteen float lanes, two vectors of eight doubles):
 * blocks are padded to a multiple of it. */
#define TBNI_SPACE_BLOCK 32
#define TBNI_SPACE_LANES_MAX 16
_Static_assert(TBNI_SPACE_BLOCK % TBNI_SPACE_LANES_MAX == 0, "blocks hold whole padded vectors");
_Static_assert(TBNI_SPACE_BLOCK <= 32, "a block's redo lanes are the bits of a uint32_t");

/* The corner values of one triangle for the kernels, widened to double: the
 * normals of corners 0, 1, 2 (three each), then their tangents (four each). */
#define TBNI_SPACE_CORNER 21

/* A block's texels for the MikkTSpace-frame kernels, one array entry each:
 * the barycentrics b1 and b2, the slot holding the corner values of the
 * texel's triangle (as a float; slots never decrease along a block), and
 * the source texel's vector (object space on the way to tangent space,
 * tangent space on the way back): with packed, an 8-bit RGB texel, red in
 * the low byte, which the kernel decodes as tbni_read_texel does; otherwise
 * v, finite. Then the slots' corner values, and the green factor: the output's
 * y is multiplied by it on the way to tangent space, the texel's y on the
 * way to object space. */
typedef struct tbni_space_lanes {
    float b1[TBNI_SPACE_BLOCK], b2[TBNI_SPACE_BLOCK], slot[TBNI_SPACE_BLOCK];
    double v[3][TBNI_SPACE_BLOCK];
    uint32_t texel[TBNI_SPACE_BLOCK];
    double corner[TBNI_SPACE_BLOCK][TBNI_SPACE_CORNER];
    float green;
    bool packed;
} tbni_space_lanes;

/* A block's results: the direction as the reference narrows it (in
 * tangent space, y times green), and that direction as an RGBA8 texel, x in
 * the low byte. */
typedef struct tbni_space_out {
    float f[3][TBNI_SPACE_BLOCK];
    uint32_t rgba8[TBNI_SPACE_BLOCK];
} tbni_space_out;

/* Texels [0, count) of a block taken to tangent space (..._kernel) or to
 * object space (..._object_kernel) through the MikkTSpace pixel frame, as
 * the reference computes them (corner interpolation, frame, the solve or
 * x T + y B + z N, tbni_normalize_fast_d, narrowing, the RGBA8 quantiser);
 * bit i of the result is set where the reference leaves that path (a
 * non-finite or singular frame, a length outside tbni_normalize_fast_d's
 * fast range), whose out is then meaningless. count is at most
 * TBNI_SPACE_BLOCK and a multiple of TBNI_SPACE_LANES_MAX (lanes past the
 * kernel's whole vectors would be marked to redo). */
#define TBNI_SPACE_KERNELS(isa)                                                                                   \
    uint32_t tbni_space_mikk_kernel_##isa(const tbni_space_lanes *in, size_t count, tbni_space_out *out);         \
    uint32_t tbni_space_mikk_object_kernel_##isa(const tbni_space_lanes *in, size_t count, tbni_space_out *out);
#if defined(TBNI_SSE2)
TBNI_SPACE_KERNELS(sse2)
#endif
#if defined(TBNI_AVX2)
TBNI_SPACE_KERNELS(avx2)
#endif
#if defined(TBNI_AVX512)
TBNI_SPACE_KERNELS(avx512)
#endif
#undef TBNI_SPACE_KERNELS

/* tbn_object_to_tangent_map and tbn_tangent_to_object_map with the kernels
 * of the highest level at most `level` (TBNI_LEVEL_SCALAR: the reference). */
tbn_status tbni_space_map_at(tbni_level level, bool to_tangent, const tbn_surface *surface,
                             const tbn_texel *texels, const tbn_image *src, tbn_green green, tbn_image *dst,
                             uint32_t row_begin, uint32_t row_end);

/* sum_k w[k] v_k[j] in double, for j < n: a point of a triangle's corner
 * values at barycentric weights w. */
static inline void tbni_interpolate(const double w[3], const float *v0, const float *v1, const float *v2, int n,
                                    double *out)
{
    int j;
    for (j = 0; j < n; j++)
        out[j] = w[0] * (double)v0[j] + w[1] * (double)v1[j] + w[2] * (double)v2[j];
}

/* Loads triangle tri of a checked surface whose indices are known valid. */
void tbni_surface_corners(const tbni_surface *surface, size_t tri, tbni_corners *c);

/* The one definition of the pixel frames: rows T, B, N at (b1, b2) as
 * tbn_surface_point documents them, and the position when position is not
 * NULL. */
void tbni_surface_eval(const tbni_corners *c, tbn_pixel_frame pixel_frame, float b1, float b2,
                       float position[3], float frame[9]);

/* The frame the map conversions invert: the pixel frame, or, when it is
 * singular or nearly so (|T . (B x N)| <= 2^-20 |T| |B| |N|), the
 * TBN_PIXEL_ORTHONORMAL frame of the same point. Returns true when the
 * fallback was taken. */
bool tbni_surface_invertible_frame(const tbni_corners *c, tbn_pixel_frame pixel_frame, float b1, float b2,
                                   float frame[9]);

/* The checks of a texel map that images of width x height read in rows
 * [row_begin, row_end): the rows within height, the array's span within the
 * address space. TBN_E_RANGE otherwise. */
tbn_status tbni_texel_rows_check(const tbn_texel *texels, uint32_t width, uint32_t height, uint32_t row_begin,
                                 uint32_t row_end);

/* The tangent-space unit vector of object-space n at (b1, b2): the solve of
 * the map conversions (x T + y B + z N = n on the invertible frame),
 * normalised in double and not rounded; (0, 0, 1) when the solution is zero
 * or not finite. */
void tbni_surface_tangent_of(const tbni_corners *c, tbn_pixel_frame pixel_frame, float b1, float b2,
                             const double n[3], double out[3]);

/* The sub-texel grid of tbn_texel_map: UVs are snapped to 1/TBNI_TEXEL_SUB
 * texel. */
#define TBNI_TEXEL_SUB 256
/* Corners farther than this many texels outside the map are clipped first. */
#define TBNI_TEXEL_GUARD 2097152.0 /* 2^21 */

/* The closest point of the UV triangle (a, b, c) to p, as barycentrics of
 * corners 1 and 2, both in [0, 1] with b1 + b2 <= 1 (see tbn_texel_dilate). */
void tbni_texel_closest(const float a[2], const float b[2], const float c[2], const double p[2], float *b1,
                        float *b2);

#endif /* TBN_TEXEL_INTERNAL_H */
