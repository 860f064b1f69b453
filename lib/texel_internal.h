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
 * them). */
typedef struct tbni_corners {
    float p[3][3], n[3][3], t[3][4], b[3][3];
    bool has_positions;
} tbni_corners;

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
