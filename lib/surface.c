/*
 * A mesh as a renderer shades it (tbn_surface_point) and normal maps taken
 * between object space and tangent space through that surface's frames.
 *
 * - The MikkTSpace pixel frame is the one of Morten Mikkelsen's reference
 *   implementation ("the bitangent is computed in the pixel shader and
 *   nothing is normalised"); baking for it and shading with it are
 *   exact inverses only when the baker inverts the unnormalised frame itself,
 *   which is why the conversions solve the 3x3 system instead of applying the
 *   transpose.
 * - Everything is evaluated in double from the stored floats and rounded once,
 *   so the frame is the shader's expression correctly rounded, on every
 *   machine.
 */
#include "texel_internal.h"
#include "frame_internal.h"
#include "normal_texel.h"

#include <float.h>

tbn_status tbni_surface_check(const tbn_surface *surface, unsigned needs, bool scan, tbni_surface *out)
{
    tbn_status status;
    size_t count;
    if (!surface || !out)
        return TBN_E_NULL;
    needs |= TBNI_NEED_NORMALS;
    status = scan ? tbni_mesh_check(&surface->mesh, needs, &out->mesh)
                  : tbni_mesh_check_unscanned(&surface->mesh, needs, &out->mesh);
    if (status != TBN_OK)
        return status;
    if (!surface->tangents)
        return TBN_E_NULL;
    if (surface->tangents_per_corner != 0 && surface->tangents_per_corner != 1)
        return TBN_E_RANGE;
    if ((unsigned)surface->pixel_frame > (unsigned)TBN_PIXEL_VERTEX_BITANGENT)
        return TBN_E_RANGE;
    count = surface->tangents_per_corner ? out->mesh.corner_count : out->mesh.vertex_count;
    if (tbni_check_array(surface->tangents, count, surface->tangents_stride, 4 * sizeof(float)) != TBN_OK)
        return TBN_E_RANGE;
    out->tangents = (const unsigned char *)surface->tangents;
    out->tangents_stride = tbni_stride(surface->tangents_stride, 4 * sizeof(float));
    out->per_corner = surface->tangents_per_corner != 0;
    out->pixel_frame = surface->pixel_frame;
    return TBN_OK;
}

/* The normal and the tangent (xyz, w) of a corner, which is at vertex v. */
static void corner_frame(const tbni_surface *s, size_t corner, size_t v, float n[3], float t[4])
{
    tbni_load3(s->mesh.normals, s->mesh.normals_stride, v, n);
    memcpy(t, tbni_element(s->tangents, s->tangents_stride, s->per_corner ? corner : v), 4 * sizeof(float));
}

void tbni_surface_corners(const tbni_surface *s, size_t tri, tbni_corners *c)
{
    int k;
    c->has_positions = s->mesh.positions != NULL;
    for (k = 0; k < 3; k++) {
        size_t corner = 3 * tri + (size_t)k;
        size_t v = tbni_corner_vertex(&s->mesh, corner);
        double n[3], t[3], b[3];
        if (c->has_positions)
            tbni_load3(s->mesh.positions, s->mesh.positions_stride, v, c->p[k]);
        corner_frame(s, corner, v, c->n[k], c->t[k]);
        /* Only that frame reads the corners' bitangents. */
        if (s->pixel_frame != TBN_PIXEL_VERTEX_BITANGENT)
            continue;
        tbni_widen3(c->n[k], n);
        tbni_widen3(c->t[k], t);
        tbni_cross3d(n, t, b);
        c->b[k][0] = (float)((double)c->t[k][3] * b[0]);
        c->b[k][1] = (float)((double)c->t[k][3] * b[1]);
        c->b[k][2] = (float)((double)c->t[k][3] * b[2]);
    }
}

/* v scaled by a power of two (exact) so that its largest component is near 1
 * and it rounds to float without overflow; non-finite v is left alone for
 * tbni_frame_build's fallbacks. */
static void to_float_in_range(const double *v, int n, float *out)
{
    double m = 0.0;
    int j, e = 0;
    for (j = 0; j < n; j++)
        m = fabs(v[j]) > m ? fabs(v[j]) : m;
    /* The common case needs no scaling (and no libm call). */
    if (m > 0x1p-100 && m < 0x1p100) {
        for (j = 0; j < n; j++)
            out[j] = (float)v[j];
        return;
    }
    if (isfinite(m) && m > 0.0)
        (void)frexp(m, &e);
    for (j = 0; j < n; j++)
        out[j] = (float)ldexp(v[j], -e);
}

/* The TBN_PIXEL_ORTHONORMAL rows of interpolated n and t (w's sign), rounded
 * to float. Kept out of line: inlined beside frame_invertible, gcc 12 at -O3
 * vectorises the rounding of tbni_frame_build's doubles together with the
 * caller's widening of the stored floats, and then uses the unrounded
 * doubles, so that the solve works on rows that are not the frame's. */
static TBNI_NOINLINE void orthonormal_frame(const double n[3], const double t[3], double w, float frame[9])
{
    float nf[3], tf[4];
    double f[9];
    int k;
    to_float_in_range(n, 3, nf);
    to_float_in_range(t, 3, tf);
    tf[3] = w < 0.0 ? -1.0f : 1.0f;
    tbni_frame_build(nf, tf, f);
    for (k = 0; k < 9; k++)
        frame[k] = (float)f[k];
}

/* The pixel frames' one definition (tbni_surface_eval and the map loops
 * both inline it). */
static inline void surface_eval(const tbni_corners *c, tbn_pixel_frame pixel_frame, float b1, float b2,
                                float position[3], float frame[9])
{
    double w[3], n[3], t[4], b[3];
    int k;
    w[1] = (double)b1;
    w[2] = (double)b2;
    w[0] = 1.0 - w[1] - w[2];
    if (position) {
        double p[3];
        tbni_interpolate(w, c->p[0], c->p[1], c->p[2], 3, p);
        for (k = 0; k < 3; k++)
            position[k] = (float)p[k];
    }
    tbni_interpolate(w, c->n[0], c->n[1], c->n[2], 3, n);
    tbni_interpolate(w, c->t[0], c->t[1], c->t[2], 4, t);
    if (pixel_frame == TBN_PIXEL_MIKK) {
        /* The shader holds the interpolated N, T and w as floats and builds
         * B from those. */
        double nr[3], tr[3], wr;
        for (k = 0; k < 3; k++) {
            frame[k] = (float)t[k];
            frame[6 + k] = (float)n[k];
        }
        tbni_widen3(frame, tr);
        tbni_widen3(frame + 6, nr);
        wr = (double)(float)t[3];
        tbni_cross3d(nr, tr, b);
        for (k = 0; k < 3; k++)
            frame[3 + k] = (float)(wr * b[k]);
    } else if (pixel_frame == TBN_PIXEL_VERTEX_BITANGENT) {
        tbni_interpolate(w, c->b[0], c->b[1], c->b[2], 3, b);
        for (k = 0; k < 3; k++) {
            frame[k] = (float)t[k];
            frame[3 + k] = (float)b[k];
            frame[6 + k] = (float)n[k];
        }
    } else {
        orthonormal_frame(n, t, t[3], frame);
        return;
    }
    /* A sum of the rows is finite exactly when every row is (Inf - Inf is
     * NaN); the sum is formed in double, so finite floats cannot overflow it. */
    {
        double sum = 0.0;
        for (k = 0; k < 9; k++)
            sum += (double)frame[k];
        if (!isfinite(sum))
            orthonormal_frame(n, t, t[3], frame);
    }
}

void tbni_surface_eval(const tbni_corners *c, tbn_pixel_frame pixel_frame, float b1, float b2,
                       float position[3], float frame[9])
{
    surface_eval(c, pixel_frame, b1, b2, position, frame);
}

/* Whether float rows can be inverted well: |T . (B x N)| > 2^-20 |T| |B| |N|,
 * compared squared (every square of a float row fits in double). Also
 * writes B x N, which the solve reuses. */
static inline bool frame_invertible(const float frame[9], double bn[3], double *det)
{
    double t[3], b[3], n[3], d, scale;
    tbni_widen3(frame, t);
    tbni_widen3(frame + 3, b);
    tbni_widen3(frame + 6, n);
    tbni_cross3d(b, n, bn);
    d = tbni_dot3d(t, bn);
    scale = tbni_dot3d(t, t) * tbni_dot3d(b, b) * tbni_dot3d(n, n);
    *det = d;
    return d * d > 0x1p-40 * scale && isfinite(d);
}

static inline bool invertible_frame(const tbni_corners *c, tbn_pixel_frame pixel_frame, float b1, float b2,
                                    float frame[9], double bn[3], double *det)
{
    surface_eval(c, pixel_frame, b1, b2, NULL, frame);
    if (frame_invertible(frame, bn, det))
        return false;
    surface_eval(c, TBN_PIXEL_ORTHONORMAL, b1, b2, NULL, frame);
    (void)frame_invertible(frame, bn, det);
    return true;
}

bool tbni_surface_invertible_frame(const tbni_corners *c, tbn_pixel_frame pixel_frame, float b1, float b2,
                                   float frame[9])
{
    double bn[3], det;
    return invertible_frame(c, pixel_frame, b1, b2, frame, bn, &det);
}

tbn_status tbn_surface_point(const tbn_surface *surface, uint32_t triangle, float b1, float b2,
                             float position[3], float frame[9])
{
    tbni_surface s;
    tbni_corners c;
    tbn_status status;
    int k;
    if (!surface || !position || !frame)
        return TBN_E_NULL;
    status = tbni_surface_check(surface, TBNI_NEED_POSITIONS, false, &s);
    if (status != TBN_OK)
        return status;
    if ((size_t)triangle >= s.mesh.triangle_count || !isfinite(b1) || !isfinite(b2))
        return TBN_E_RANGE;
    for (k = 0; k < 3; k++)
        if (tbni_corner_vertex(&s.mesh, 3 * (size_t)triangle + (size_t)k) >= s.mesh.vertex_count)
            return TBN_E_RANGE;
    tbni_surface_corners(&s, triangle, &c);
    tbni_surface_eval(&c, s.pixel_frame, b1, b2, position, frame);
    return TBN_OK;
}

/* ---- Normal-map texels ---- */

static void narrow_or_z(double v[3], float out[3])
{
    if (tbni_normalize_fast_d(v)) {
        out[0] = (float)v[0];
        out[1] = (float)v[1];
        out[2] = (float)v[2];
    } else {
        out[0] = 0.0f;
        out[1] = 0.0f;
        out[2] = 1.0f;
    }
}

/* (x, y, z) with x T + y B + z N = n, by Cramer's rule: the cofactor rows
 * B x N, N x T, T x B over T . (B x N). Only the direction is kept, so the
 * determinant's sign replaces the division. */
static inline void solve_direction(const float frame[9], const double bn[3], double det, const double n[3],
                                   double v[3])
{
    double t[3], b[3], nn[3], c2[3], c3[3], sign = det < 0.0 ? -1.0 : 1.0;
    tbni_widen3(frame, t);
    tbni_widen3(frame + 3, b);
    tbni_widen3(frame + 6, nn);
    tbni_cross3d(nn, t, c2);
    tbni_cross3d(t, b, c3);
    v[0] = sign * tbni_dot3d(n, bn);
    v[1] = sign * tbni_dot3d(n, c2);
    v[2] = sign * tbni_dot3d(n, c3);
}

void tbni_surface_tangent_of(const tbni_corners *c, tbn_pixel_frame pixel_frame, float b1, float b2,
                             const double n[3], double out[3])
{
    float frame[9];
    double bn[3], det;
    (void)invertible_frame(c, pixel_frame, b1, b2, frame, bn, &det);
    solve_direction(frame, bn, det, n, out);
    if (!tbni_normalize_fast_d(out)) {
        out[0] = 0.0;
        out[1] = 0.0;
        out[2] = 1.0;
    }
}

static bool finite_vec(const double v[3])
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

/* x T + y B + z N through frame, not normalised, for tangent-space texel v
 * (its y times green first); +Z for a non-finite or zero texel. */
static void object_direction(const float frame[9], double green, double v[3], double d[3])
{
    int k;
    v[1] *= green;
    if (!finite_vec(v) || (v[0] == 0.0 && v[1] == 0.0 && v[2] == 0.0)) {
        v[0] = 0.0;
        v[1] = 0.0;
        v[2] = 1.0;
    }
    for (k = 0; k < 3; k++)
        d[k] = (double)frame[k] * v[0] + (double)frame[3 + k] * v[1] + (double)frame[6 + k] * v[2];
}

/* The normalised d narrowed (ok) or, where d could not be normalised, the
 * frame's N (+Z where that cannot be normalised either). */
static void object_narrow(bool ok, double d[3], const float frame[9], float out[3])
{
    if (ok) {
        tbni_narrow3(d, out);
    } else {
        tbni_widen3(frame + 6, d);
        narrow_or_z(d, out);
    }
}

typedef uint32_t (*space_kernel_fn)(const tbni_space_lanes *, size_t, tbni_space_out *);

typedef struct space_job {
    tbni_surface surface;
    const tbn_texel *texels;
    const unsigned char *src;
    unsigned char *dst;
    size_t src_stride, dst_stride, src_bytes, dst_bytes;
    tbn_format src_format, dst_format;
    uint32_t width;
    double green; /* -1 for TBN_GREEN_UP: the stored y is -y */
    bool to_tangent;
    /* The MikkTSpace-frame kernel of the conversion's direction, or NULL
     * for the reference alone. */
    space_kernel_fn kernel;
} space_job;

tbn_status tbni_texel_rows_check(const tbn_texel *texels, uint32_t width, uint32_t height, uint32_t row_begin,
                                 uint32_t row_end)
{
    size_t texel_count;
    if (row_begin > row_end || row_end > height)
        return TBN_E_RANGE;
    if (!tbni_size_mul(width, height, &texel_count) ||
        tbni_check_array(texels, texel_count, 0, sizeof(tbn_texel)) != TBN_OK)
        return TBN_E_RANGE;
    return TBN_OK;
}

static tbn_status prepare(tbni_level level, const tbn_surface *surface, const tbn_texel *texels, const tbn_image *src,
                          bool src_is_object, tbn_green green, const tbn_image *dst, uint32_t row_begin,
                          uint32_t row_end, space_job *job)
{
    tbn_status status;
    if (!surface || !texels || !src || !dst)
        return TBN_E_NULL;
    status = tbni_surface_check(surface, 0, true, &job->surface);
    if (status != TBN_OK)
        return status;
    status = tbni_image_check(src, &job->src_stride);
    if (status != TBN_OK)
        return status;
    status = tbni_image_check(dst, &job->dst_stride);
    if (status != TBN_OK)
        return status;
    if (!(src_is_object ? tbni_is_object_format(src->format) : tbni_is_normal_format(src->format)) ||
        !(src_is_object ? tbni_is_normal_format(dst->format) : tbni_is_object_format(dst->format)))
        return TBN_E_FORMAT;
    if ((unsigned)green > (unsigned)TBN_GREEN_DOWN)
        return TBN_E_RANGE;
    if (src->width != dst->width || src->height != dst->height)
        return TBN_E_RANGE;
    if (tbni_images_overlap(src, job->src_stride, dst, job->dst_stride))
        return TBN_E_RANGE;
    if (tbni_texel_rows_check(texels, src->width, src->height, row_begin, row_end) != TBN_OK)
        return TBN_E_RANGE;
    if (!tbni_texels_valid_at(level, texels + (size_t)row_begin * src->width,
                              (size_t)(row_end - row_begin) * src->width, job->surface.mesh.triangle_count))
        return TBN_E_RANGE;
    job->texels = texels;
    job->src = (const unsigned char *)src->pixels;
    job->dst = (unsigned char *)dst->pixels;
    job->src_format = src->format;
    job->dst_format = dst->format;
    job->src_bytes = tbni_format_bytes(src->format);
    job->dst_bytes = tbni_format_bytes(dst->format);
    job->width = src->width;
    job->green = green == TBN_GREEN_UP ? -1.0 : 1.0;
    return TBN_OK;
}

/* Texels converted per block: the stages below run over a whole block each,
 * so the long dependency chains of neighbouring texels (square roots,
 * divisions) overlap instead of waiting on one another. */
enum { SPACE_BLOCK = TBNI_SPACE_BLOCK };

/* tbni_normalize_fast_d on each v[i] with ok[i], in stages: the lengths, then
 * the reciprocal roots in a loop of their own, whose chains the processor
 * overlaps, then the scaling. ok[i] becomes the normalisation's result. */
static void normalize_block(double v[][3], bool ok[], int n)
{
    double l2[SPACE_BLOCK], inv[SPACE_BLOCK];
    int i;
    for (i = 0; i < n; i++)
        l2[i] = tbni_dot3d(v[i], v[i]);
    for (i = 0; i < n; i++)
        inv[i] = 1.0 / sqrt(l2[i] > 0.0 ? l2[i] : 1.0);
    for (i = 0; i < n; i++) {
        if (!ok[i])
            continue;
        if (l2[i] > 1e-280 && l2[i] < 1e280) {
            v[i][0] *= inv[i];
            v[i][1] *= inv[i];
            v[i][2] *= inv[i];
        } else {
            ok[i] = tbni_normalize_d(v[i]);
        }
    }
}

/* Triangle tri's corner values as the kernels take them
 * (TBNI_SPACE_CORNER): tbni_surface_corners' normals and tangents alone. */
static void kernel_corners(const tbni_surface *s, size_t tri, double out[TBNI_SPACE_CORNER])
{
    int k;
    for (k = 0; k < 3; k++) {
        size_t corner = 3 * tri + (size_t)k;
        float n[3], t[4];
        corner_frame(s, corner, tbni_corner_vertex(&s->mesh, corner), n, t);
        tbni_widen3(n, out + 3 * k);
        tbni_widen3(t, out + 9 + 4 * k);
        out[12 + 4 * k] = (double)t[3];
    }
}

/* One block of a conversion through the MikkTSpace frame on the kernel,
 * written to dst: the texels read and their triangles'
 * corners gathered here, the rest in the kernel's lanes (the block padded
 * to whole loop steps with copies of its last texel, which keeps the slots
 * in order), and the texels the kernel leaves, through the reference. */
static void mikk_block(const space_job *job, const tbn_texel *row, const unsigned char *src, unsigned char *dst,
                       const size_t *col, int n, tbni_corners *corners, uint32_t *last)
{
    tbni_space_lanes lanes;
    tbni_space_out res;
    uint32_t redo, nonfinite = 0, triangles[SPACE_BLOCK];
    int i, k, padded = n, slot = 0;
    /* The common case: a run of covered texels, whose texels are read and
     * written whole. */
    bool contiguous = n > 0 && col[n - 1] - col[0] == (size_t)(n - 1);
    if (n == 0)
        return;
    lanes.green = (float)job->green;
    lanes.packed = job->src_format == TBN_FORMAT_RGBA8 || job->src_format == TBN_FORMAT_RGB8;
    /* The slots without a branch, whose outcome, a triangle's end, no
     * predictor foresees. */
    triangles[0] = row[col[0]].triangle;
    for (i = 0; i < n; i++) {
        const tbn_texel *t = &row[col[i]];
        slot += t->triangle != triangles[slot];
        triangles[slot] = t->triangle;
        lanes.slot[i] = (float)slot;
        lanes.b1[i] = t->b1;
        lanes.b2[i] = t->b2;
    }
    for (k = 0; k <= slot; k++)
        kernel_corners(&job->surface, triangles[k], lanes.corner[k]);
    if (job->src_format == TBN_FORMAT_RGBA8 && contiguous) {
        /* The kernel reads the low three bytes alone. A whole block's copy
         * has a constant size, which compiles to vector moves instead of a
         * string copy's slow start. */
        if (n == SPACE_BLOCK)
            memcpy(lanes.texel, src + col[0] * 4, SPACE_BLOCK * 4);
        else
            memcpy(lanes.texel, src + col[0] * 4, (size_t)n * 4);
    } else {
        for (i = 0; i < n; i++) {
            const unsigned char *px = src + col[i] * job->src_bytes;
            if (lanes.packed) {
                lanes.texel[i] = (uint32_t)px[0] | (uint32_t)px[1] << 8 | (uint32_t)px[2] << 16;
            } else {
                double v[3];
                tbni_read_texel(px, job->src_format, v);
                if (!finite_vec(v)) {
                    nonfinite |= 1u << i;
                    v[0] = v[1] = v[2] = 0.0;
                }
                for (k = 0; k < 3; k++)
                    lanes.v[k][i] = v[k];
            }
        }
    }
    for (; padded % TBNI_SPACE_LANES_MAX != 0; padded++) {
        lanes.slot[padded] = lanes.slot[n - 1];
        lanes.b1[padded] = lanes.b1[n - 1];
        lanes.b2[padded] = lanes.b2[n - 1];
        if (lanes.packed)
            lanes.texel[padded] = lanes.texel[n - 1];
        else
            for (k = 0; k < 3; k++)
                lanes.v[k][padded] = lanes.v[k][n - 1];
    }
    redo = job->kernel(&lanes, (size_t)padded, &res) | nonfinite;
    if (job->dst_format == TBN_FORMAT_RGBA8 && contiguous && (redo & ((n < 32 ? 1u << n : 0u) - 1u)) == 0) {
        /* The kernels run on x86 alone, where the packed texel's low byte
         * is stored first. */
        if (n == SPACE_BLOCK)
            memcpy(dst + col[0] * 4, res.rgba8, SPACE_BLOCK * 4);
        else
            memcpy(dst + col[0] * 4, res.rgba8, (size_t)n * 4);
        return;
    }
    for (i = 0; i < n; i++) {
        unsigned char *px = dst + col[i] * job->dst_bytes;
        float out[3];
        if (!((redo >> i) & 1)) {
            if (job->dst_format == TBN_FORMAT_RGBA8) {
                memcpy(px, &res.rgba8[i], 4);
                continue;
            }
            for (k = 0; k < 3; k++)
                out[k] = res.f[k][i];
        } else {
            if (job->to_tangent && ((nonfinite >> i) & 1)) {
                out[0] = 0.0f;
                out[1] = 0.0f;
                out[2] = 1.0f;
                out[1] *= (float)job->green;
            } else {
                const tbn_texel *t = &row[col[i]];
                float frame[9];
                double bn[3], det, v[3], dir[3];
                if (t->triangle != *last) {
                    *last = t->triangle;
                    tbni_surface_corners(&job->surface, *last, corners);
                }
                (void)invertible_frame(corners, job->surface.pixel_frame, t->b1, t->b2, frame, bn, &det);
                tbni_read_texel(src + col[i] * job->src_bytes, job->src_format, v);
                if (job->to_tangent) {
                    solve_direction(frame, bn, det, v, dir); /* v is finite here */
                    narrow_or_z(dir, out);
                    out[1] *= (float)job->green;
                } else {
                    object_direction(frame, job->green, v, dir);
                    object_narrow(tbni_normalize_fast_d(dir), dir, frame, out);
                }
            }
        }
        tbni_write_texel(px, job->dst_format, out);
    }
}

static void run(const space_job *job, uint32_t row_begin, uint32_t row_end)
{
    tbni_corners corners;
    uint32_t last = TBN_NO_TRIANGLE;
    size_t r;
    for (r = row_begin; r < row_end; r++) {
        const tbn_texel *row = job->texels + r * job->width;
        const unsigned char *src = job->src + r * job->src_stride;
        unsigned char *dst = job->dst + r * job->dst_stride;
        size_t c = 0;
        while (c < job->width) {
            float frame[SPACE_BLOCK][9], out[SPACE_BLOCK][3];
            double v[SPACE_BLOCK][3], d[SPACE_BLOCK][3], bn[SPACE_BLOCK][3], det[SPACE_BLOCK];
            bool ok[SPACE_BLOCK];
            size_t col[SPACE_BLOCK];
            int n = 0, i;
            for (; c < job->width && n < SPACE_BLOCK; c++)
                if (row[c].triangle != TBN_NO_TRIANGLE)
                    col[n++] = c;
            if (job->kernel) {
                mikk_block(job, row, src, dst, col, n, &corners, &last);
                continue;
            }
            for (i = 0; i < n; i++) {
                const tbn_texel *t = &row[col[i]];
                if (t->triangle != last) {
                    last = t->triangle;
                    tbni_surface_corners(&job->surface, last, &corners);
                }
                (void)invertible_frame(&corners, job->surface.pixel_frame, t->b1, t->b2, frame[i], bn[i], &det[i]);
            }
            for (i = 0; i < n; i++)
                tbni_read_texel(src + col[i] * job->src_bytes, job->src_format, v[i]);
            if (job->to_tangent) {
                /* The solved direction, normalised; +Z for a non-finite texel or a
                 * zero direction. */
                for (i = 0; i < n; i++) {
                    ok[i] = finite_vec(v[i]);
                    if (ok[i])
                        solve_direction(frame[i], bn[i], det[i], v[i], d[i]);
                    else
                        d[i][0] = d[i][1] = d[i][2] = 0.0;
                }
                normalize_block(d, ok, n);
                for (i = 0; i < n; i++) {
                    if (ok[i]) {
                        tbni_narrow3(d[i], out[i]);
                    } else {
                        out[i][0] = 0.0f;
                        out[i][1] = 0.0f;
                        out[i][2] = 1.0f;
                    }
                    out[i][1] *= (float)job->green;
                }
            } else {
                /* x T + y B + z N normalised, a non-finite or zero texel
                 * read as +Z; where the sum cannot be normalised, the
                 * frame's N (or +Z). */
                for (i = 0; i < n; i++) {
                    object_direction(frame[i], job->green, v[i], d[i]);
                    ok[i] = true;
                }
                normalize_block(d, ok, n);
                for (i = 0; i < n; i++)
                    object_narrow(ok[i], d[i], frame[i], out[i]);
            }
            for (i = 0; i < n; i++)
                tbni_write_texel(dst + col[i] * job->dst_bytes, job->dst_format, out[i]);
        }
    }
}

static space_kernel_fn space_kernel_at(tbni_level level, bool to_tangent)
{
    (void)to_tangent; /* unused in a build without kernels */
    switch (tbni_level_have(level)) {
#if defined(TBNI_AVX512)
    case TBNI_LEVEL_AVX512: return to_tangent ? tbni_space_mikk_kernel_avx512 : tbni_space_mikk_object_kernel_avx512;
#endif
#if defined(TBNI_AVX2)
    case TBNI_LEVEL_AVX2: return to_tangent ? tbni_space_mikk_kernel_avx2 : tbni_space_mikk_object_kernel_avx2;
#endif
#if defined(TBNI_SSE2)
    case TBNI_LEVEL_SSE2: return to_tangent ? tbni_space_mikk_kernel_sse2 : tbni_space_mikk_object_kernel_sse2;
#endif
    default: return NULL;
    }
}

tbn_status tbni_space_map_at(tbni_level level, bool to_tangent, const tbn_surface *surface,
                             const tbn_texel *texels, const tbn_image *src, tbn_green green, tbn_image *dst,
                             uint32_t row_begin, uint32_t row_end)
{
    space_job job;
    tbn_status status = prepare(level, surface, texels, src, to_tangent, green, dst, row_begin, row_end, &job);
    if (status != TBN_OK)
        return status;
    job.to_tangent = to_tangent;
    job.kernel = job.surface.pixel_frame == TBN_PIXEL_MIKK ? space_kernel_at(level, to_tangent) : NULL;
    run(&job, row_begin, row_end);
    return TBN_OK;
}

tbn_status tbn_object_to_tangent_map(const tbn_surface *surface, const tbn_texel *texels,
                                     const tbn_image *object_map, tbn_green green, tbn_image *tangent_map,
                                     uint32_t row_begin, uint32_t row_end)
{
    return tbni_space_map_at(TBNI_LEVEL_BEST, true, surface, texels, object_map, green, tangent_map, row_begin,
                             row_end);
}

tbn_status tbn_tangent_to_object_map(const tbn_surface *surface, const tbn_texel *texels,
                                     const tbn_image *tangent_map, tbn_green green, tbn_image *object_map,
                                     uint32_t row_begin, uint32_t row_end)
{
    return tbni_space_map_at(TBNI_LEVEL_BEST, false, surface, texels, tangent_map, green, object_map, row_begin,
                             row_end);
}
