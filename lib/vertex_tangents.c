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
 * (folded into the triangle pass on the AVX2 path), one pass over the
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

#if defined(TBNI_SSE2)
#include <immintrin.h>
#endif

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
    ABS_MASK = 0x7fffffff,
    EXP_MASK = 0x7f800000,
    /* Exponent fields: 2^k has field (k + 127) << 23. */
    EXP_CLAMP = 253 << 23,
    EXP_INVERT = 254 << 23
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

/* ---- AVX2 kernels ---- */

#if defined(TBNI_AVX2)

#define TBNI_TARGET __attribute__((target("avx2,fma")))

/* (x, y, z, then whatever follows) in double; callers never pass the last
 * vertex, whose 16 bytes could run past the end of the caller's array. */
static TBNI_TARGET inline __attribute__((always_inline)) __m256d load_position(const unsigned char *positions,
                                                                               size_t stride, size_t v)
{
    return _mm256_cvtps_pd(_mm_loadu_ps((const float *)(const void *)(positions + v * stride)));
}

/* The same without reading past z, for the last vertex. */
static TBNI_TARGET inline __attribute__((always_inline)) __m256d load_position_exact(const unsigned char *positions,
                                                                                     size_t stride, size_t v)
{
    const unsigned char *src = positions + v * stride;
    __m128 xy = _mm_castsi128_ps(_mm_loadl_epi64((const __m128i *)(const void *)src));
    float z;
    memcpy(&z, src + 8, sizeof z);
    return _mm256_cvtps_pd(_mm_insert_ps(xy, _mm_set_ss(z), 0x20));
}

static TBNI_TARGET inline __attribute__((always_inline)) __m128d load_texcoord(const unsigned char *texcoords,
                                                                               size_t stride, size_t v)
{
    return _mm_cvtps_pd(_mm_castsi128_ps(_mm_loadl_epi64((const __m128i *)(const void *)(texcoords + v * stride))));
}

static TBNI_TARGET inline __attribute__((always_inline)) void add_sums(float *acc, size_t v, __m256 tb)
{
    float *sum = acc + TBNI_VERTEX_ACC_FLOATS * v;
    _mm256_storeu_ps(sum, _mm256_add_ps(_mm256_loadu_ps(sum), tb));
}

/* One triangle, tbni_basis_solve's operations in 4-lane double (x, y, z, 0). */
static TBNI_TARGET inline __attribute__((always_inline)) void
lengyel_triangle_avx2(const unsigned char *positions, size_t ps, const unsigned char *texcoords, size_t ts,
                      float *acc, bool exact_loads, size_t a, size_t b, size_t c)
{
    const __m256 pad_mask = _mm256_castsi256_ps(_mm256_setr_epi32(-1, -1, -1, 0, -1, -1, -1, 0));
    const __m256d abs_mask = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
    const __m256d flt_max = _mm256_set1_pd((double)FLT_MAX);
    __m256d pa, pb, pc, q1, q2, tv, bv, s1, t1, s2, t2, inv;
    __m128d ua, ub, uc, d1, d2, prod, det, bound;
    __m256 tb;

    ua = load_texcoord(texcoords, ts, a);
    ub = load_texcoord(texcoords, ts, b);
    uc = load_texcoord(texcoords, ts, c);
    /* (s1, t1) and (s2, t2); det = s1 t2 - s2 t1. */
    d1 = _mm_sub_pd(ub, ua);
    d2 = _mm_sub_pd(uc, ua);
    prod = _mm_mul_pd(d1, _mm_shuffle_pd(d2, d2, 1)); /* (s1 t2, t1 s2) */
    det = _mm_sub_sd(prod, _mm_unpackhi_pd(prod, prod));
    prod = _mm_and_pd(prod, _mm256_castpd256_pd128(abs_mask));
    bound = _mm_mul_sd(_mm_set_sd((double)FLT_EPSILON), _mm_add_sd(prod, _mm_unpackhi_pd(prod, prod)));
    /* The scalar solve's isfinite(det) is implied here: a NaN fails the
     * comparison, and an infinite det needs an infinite product, which makes
     * the bound infinite too. */
    if (!_mm_comigt_sd(_mm_and_pd(det, _mm256_castpd256_pd128(abs_mask)), bound))
        return;
    inv = _mm256_broadcastsd_pd(_mm_div_sd(_mm_set_sd(1.0), det));
    if (!exact_loads) {
        pa = load_position(positions, ps, a);
        pb = load_position(positions, ps, b);
        pc = load_position(positions, ps, c);
    } else {
        pa = load_position_exact(positions, ps, a);
        pb = load_position_exact(positions, ps, b);
        pc = load_position_exact(positions, ps, c);
    }
    s1 = _mm256_broadcastsd_pd(d1);
    t1 = _mm256_permute4x64_pd(_mm256_castpd128_pd256(d1), _MM_SHUFFLE(1, 1, 1, 1));
    s2 = _mm256_broadcastsd_pd(d2);
    t2 = _mm256_permute4x64_pd(_mm256_castpd128_pd256(d2), _MM_SHUFFLE(1, 1, 1, 1));
    q1 = _mm256_sub_pd(pb, pa);
    q2 = _mm256_sub_pd(pc, pa);
    tv = _mm256_mul_pd(_mm256_sub_pd(_mm256_mul_pd(t2, q1), _mm256_mul_pd(t1, q2)), inv);
    bv = _mm256_mul_pd(_mm256_sub_pd(_mm256_mul_pd(s1, q2), _mm256_mul_pd(s2, q1)), inv);
    /* |T| and |B| within float range in x, y, z (lane 3 is padding). One
     * max serves both: vmaxpd returns its second operand when either is NaN,
     * and T has a non-finite component only where B has one too (both come
     * from the same non-finite q1 or q2 component), so a NaN or Inf in T or
     * B always reaches the comparison, which fails for it. */
    if ((_mm256_movemask_pd(_mm256_cmp_pd(_mm256_max_pd(_mm256_and_pd(tv, abs_mask), _mm256_and_pd(bv, abs_mask)),
                                          flt_max, _CMP_LE_OQ)) & 7) != 7)
        return;
    /* The sums' layout: T.xyz, 0, B.xyz, 0. */
    tb = _mm256_and_ps(_mm256_insertf128_ps(_mm256_castps128_ps256(_mm256_cvtpd_ps(tv)), _mm256_cvtpd_ps(bv), 1),
                       pad_mask);
    add_sums(acc, a, tb);
    add_sums(acc, b, tb);
    add_sums(acc, c, tb);
}

/* The sums are zeroed just ahead of the highest vertex used so far, a chunk
 * at a time, instead of in a pass of their own: on a cache-ordered mesh each
 * chunk is still in cache when its vertices are first added to, which saves
 * writing the whole scratch out to memory and reading it back. Every vertex
 * below the mark was zeroed once, before any triangle could use it. */
enum { ZERO_AHEAD_VERTICES = 512 };

static size_t zero_ahead(float *acc, size_t zeroed, size_t needed, size_t vertex_count)
{
    size_t mark = needed + ZERO_AHEAD_VERTICES;
    if (mark > vertex_count)
        mark = vertex_count;
    memset(acc + TBNI_VERTEX_ACC_FLOATS * zeroed, 0, (mark - zeroed) * TBNI_VERTEX_ACC_FLOATS * sizeof(float));
    return mark;
}

/* The largest and smallest of count indices (count a multiple of 8, at
 * least 8). */
static TBNI_TARGET inline __attribute__((always_inline)) void
index_range_avx2(const uint32_t *indices, size_t count, size_t *low, size_t *high)
{
    __m256i hi = _mm256_loadu_si256((const __m256i *)(const void *)indices), lo = hi;
    __m128i h, l;
    size_t i;
    for (i = 8; i < count; i += 8) {
        __m256i x = _mm256_loadu_si256((const __m256i *)(const void *)(indices + i));
        hi = _mm256_max_epu32(hi, x);
        lo = _mm256_min_epu32(lo, x);
    }
    h = _mm_max_epu32(_mm256_castsi256_si128(hi), _mm256_extracti128_si256(hi, 1));
    h = _mm_max_epu32(h, _mm_shuffle_epi32(h, _MM_SHUFFLE(1, 0, 3, 2)));
    h = _mm_max_epu32(h, _mm_shuffle_epi32(h, _MM_SHUFFLE(2, 3, 0, 1)));
    l = _mm_min_epu32(_mm256_castsi256_si128(lo), _mm256_extracti128_si256(lo, 1));
    l = _mm_min_epu32(l, _mm_shuffle_epi32(l, _MM_SHUFFLE(1, 0, 3, 2)));
    l = _mm_min_epu32(l, _mm_shuffle_epi32(l, _MM_SHUFFLE(2, 3, 0, 1)));
    *high = (size_t)(uint32_t)_mm_cvtsi128_si32(h);
    *low = (size_t)(uint32_t)_mm_cvtsi128_si32(l);
}

/* Asks for the vertex data of a triangle PREFETCH_TRIANGLES ahead: on a mesh
 * without locality each corner misses the cache three times (position, UV,
 * sums), and the out-of-order window alone cannot overlap enough of them. */
enum { PREFETCH_TRIANGLES = 8, SCATTERED_SPAN = 16384 };

static TBNI_TARGET inline __attribute__((always_inline)) void
prefetch_triangle(const unsigned char *positions, size_t ps, const unsigned char *texcoords, size_t ts,
                  const float *acc, const uint32_t *corners)
{
    int k;
    for (k = 0; k < 3; k++) {
        size_t v = tbni_index(corners, (size_t)k);
        _mm_prefetch((const char *)(positions + v * ps), _MM_HINT_T0);
        _mm_prefetch((const char *)(texcoords + v * ts), _MM_HINT_T0);
        _mm_prefetch((const char *)(acc + TBNI_VERTEX_ACC_FLOATS * v), _MM_HINT_T0);
    }
}

/* Triangles are taken in blocks whose index range is found first, with a
 * few vector minima and maxima: the largest index moves the zeroing mark and
 * tells whether the block uses the last vertex, whose 16-byte position load
 * could run past the caller's array (then the block takes exact loads); a
 * block spanning many vertices prefetches ahead. */
enum { BLOCK_TRIANGLES = 64 };

/* Instantiated with constant strides for packed arrays, so that the address
 * arithmetic folds into the loads. */
static TBNI_TARGET inline __attribute__((always_inline)) void
lengyel_loop_avx2(const tbni_mesh *mesh, float *acc, size_t ps, size_t ts)
{
    const unsigned char *positions = mesh->positions, *texcoords = mesh->texcoords;
    const uint32_t *indices = mesh->indices;
    size_t tri = 0, count = mesh->triangle_count, vertex_count = mesh->vertex_count, zeroed = 0;
    size_t last = vertex_count - 1;
    while (tri < count) {
        size_t end = count - tri >= BLOCK_TRIANGLES ? tri + BLOCK_TRIANGLES : count, high = 0, low = 0, k;
        if (!indices)
            high = 3 * end - 1;
        else if (end - tri == BLOCK_TRIANGLES)
            index_range_avx2(indices + 3 * tri, 3 * BLOCK_TRIANGLES, &low, &high);
        else
            for (k = 3 * tri; k < 3 * end; k++) {
                size_t x = tbni_index(indices, k);
                high = x > high ? x : high;
            }
        if (high >= zeroed)
            zeroed = zero_ahead(acc, zeroed, high, vertex_count);
        if (indices && high != last && high - low > SCATTERED_SPAN && end + PREFETCH_TRIANGLES <= count) {
            for (; tri < end; tri++) {
                prefetch_triangle(positions, ps, texcoords, ts, acc, indices + 3 * (tri + PREFETCH_TRIANGLES));
                lengyel_triangle_avx2(positions, ps, texcoords, ts, acc, false, tbni_index(indices, 3 * tri),
                                      tbni_index(indices, 3 * tri + 1), tbni_index(indices, 3 * tri + 2));
            }
        } else if (indices && high != last) {
            for (; tri < end; tri++)
                lengyel_triangle_avx2(positions, ps, texcoords, ts, acc, false, tbni_index(indices, 3 * tri),
                                      tbni_index(indices, 3 * tri + 1), tbni_index(indices, 3 * tri + 2));
        } else if (indices) {
            for (; tri < end; tri++)
                lengyel_triangle_avx2(positions, ps, texcoords, ts, acc, true, tbni_index(indices, 3 * tri),
                                      tbni_index(indices, 3 * tri + 1), tbni_index(indices, 3 * tri + 2));
        } else if (high != last) {
            for (; tri < end; tri++)
                lengyel_triangle_avx2(positions, ps, texcoords, ts, acc, false, 3 * tri, 3 * tri + 1, 3 * tri + 2);
        } else {
            for (; tri < end; tri++)
                lengyel_triangle_avx2(positions, ps, texcoords, ts, acc, true, 3 * tri, 3 * tri + 1, 3 * tri + 2);
        }
    }
    /* Vertices no triangle uses are read by the vertex pass too. */
    memset(acc + TBNI_VERTEX_ACC_FLOATS * zeroed, 0, (vertex_count - zeroed) * TBNI_VERTEX_ACC_FLOATS * sizeof(float));
}

/* acc need not be zeroed: the loop zeroes it as it goes. */
TBNI_TARGET void tbni_vertex_accumulate_lengyel_avx2(const tbni_mesh *mesh, float *acc)
{
    if (mesh->positions_stride == 12 && mesh->texcoords_stride == 8)
        lengyel_loop_avx2(mesh, acc, 12, 8);
    else
        lengyel_loop_avx2(mesh, acc, mesh->positions_stride, mesh->texcoords_stride);
}

static TBNI_TARGET inline __m256 dot8(__m256 ax, __m256 ay, __m256 az, __m256 bx, __m256 by, __m256 bz)
{
    return _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(ax, bx), _mm256_mul_ps(ay, by)), _mm256_mul_ps(az, bz));
}

/* max_abs_bits, rescale_factor and scale3 on eight vectors. */
static TBNI_TARGET inline __m256i rescale8(__m256 *x, __m256 *y, __m256 *z)
{
    const __m256i abs_mask = _mm256_set1_epi32(ABS_MASK);
    __m256i m = _mm256_max_epu32(_mm256_max_epu32(_mm256_and_si256(_mm256_castps_si256(*x), abs_mask),
                                                  _mm256_and_si256(_mm256_castps_si256(*y), abs_mask)),
                                 _mm256_and_si256(_mm256_castps_si256(*z), abs_mask));
    __m256i e = _mm256_min_epu32(_mm256_and_si256(m, _mm256_set1_epi32(EXP_MASK)), _mm256_set1_epi32(EXP_CLAMP));
    __m256 s = _mm256_castsi256_ps(_mm256_sub_epi32(_mm256_set1_epi32(EXP_INVERT), e));
    *x = _mm256_mul_ps(*x, s);
    *y = _mm256_mul_ps(*y, s);
    *z = _mm256_mul_ps(*z, s);
    return m;
}

/* Transposes the 4 x 4 blocks in each 128-bit half: row r, column c of the
 * input becomes row c, column r. */
static TBNI_TARGET inline __attribute__((always_inline)) void
transpose_halves(__m256 r0, __m256 r1, __m256 r2, __m256 r3, __m256 *c0, __m256 *c1, __m256 *c2, __m256 *c3)
{
    __m256 t0 = _mm256_unpacklo_ps(r0, r1), t1 = _mm256_unpackhi_ps(r0, r1);
    __m256 t2 = _mm256_unpacklo_ps(r2, r3), t3 = _mm256_unpackhi_ps(r2, r3);
    *c0 = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(1, 0, 1, 0));
    *c1 = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(3, 2, 3, 2));
    *c2 = _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(1, 0, 1, 0));
    *c3 = _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(3, 2, 3, 2));
}

TBNI_TARGET void tbni_vertex_finish_avx2(const tbni_mesh *mesh, const float *acc, size_t begin, size_t end,
                                         float *tangents)
{
    const size_t ns = mesh->normals_stride;
    const __m256i finite_limit = _mm256_set1_epi32(EXP_MASK - 1);
    const __m256 one = _mm256_set1_ps(1.0f), zero = _mm256_setzero_ps();
    const __m256 sign_mask = _mm256_set1_ps(-0.0f);
    /* Normals are read 16 bytes at a time, so the last vertex is left to the
     * scalar tail. */
    size_t v = begin, simd_end = end;
    if (simd_end == mesh->vertex_count && simd_end > 0)
        simd_end--;

    for (; v + 8 <= simd_end; v += 8) {
        const unsigned char *n_base = mesh->normals + v * ns;
        const float *s_base = acc + TBNI_VERTEX_ACC_FLOATS * v;
        __m256 r0, r1, r2, r3, r4, r5, r6, r7, m0, m1, m2, m3, pad;
        __m256 nx, ny, nz, tx, ty, tz, bx, by, bz;
        __m256i nbits, tbits, bbits;
        __m256 n_bad, inv, d, px, py, pz, pp, tt, t_ok, b_ok, cx, cy, cz, test, w;
        __m256 s, a, fb, fx, fy, fz, ox, oy, oz, l0, l1, l2, l3;
#define TBNI_NORMAL(i) _mm_loadu_ps((const float *)(const void *)(n_base + (i) * ns))
        /* Normals (x, y, z, next) of vertices i and i + 4 per register, then a
         * 4 x 4 transpose within each half. */
        m0 = _mm256_insertf128_ps(_mm256_castps128_ps256(TBNI_NORMAL(0)), TBNI_NORMAL(4), 1);
        m1 = _mm256_insertf128_ps(_mm256_castps128_ps256(TBNI_NORMAL(1)), TBNI_NORMAL(5), 1);
        m2 = _mm256_insertf128_ps(_mm256_castps128_ps256(TBNI_NORMAL(2)), TBNI_NORMAL(6), 1);
        m3 = _mm256_insertf128_ps(_mm256_castps128_ps256(TBNI_NORMAL(3)), TBNI_NORMAL(7), 1);
#undef TBNI_NORMAL
        transpose_halves(m0, m1, m2, m3, &nx, &ny, &nz, &pad);
        /* Sums (T.xyz, 0, B.xyz, 0) of eight vertices: an 8 x 8 transpose,
         * keeping six rows. */
        r0 = _mm256_loadu_ps(s_base);
        r1 = _mm256_loadu_ps(s_base + 8);
        r2 = _mm256_loadu_ps(s_base + 16);
        r3 = _mm256_loadu_ps(s_base + 24);
        r4 = _mm256_loadu_ps(s_base + 32);
        r5 = _mm256_loadu_ps(s_base + 40);
        r6 = _mm256_loadu_ps(s_base + 48);
        r7 = _mm256_loadu_ps(s_base + 56);
        {
            __m256 x03, y03, z03, x47, y47, z47;
            transpose_halves(r0, r1, r2, r3, &x03, &y03, &z03, &pad); /* T.x 0-3 | B.x 0-3, ... */
            transpose_halves(r4, r5, r6, r7, &x47, &y47, &z47, &pad);
            tx = _mm256_permute2f128_ps(x03, x47, 0x20);
            bx = _mm256_permute2f128_ps(x03, x47, 0x31);
            ty = _mm256_permute2f128_ps(y03, y47, 0x20);
            by = _mm256_permute2f128_ps(y03, y47, 0x31);
            tz = _mm256_permute2f128_ps(z03, z47, 0x20);
            bz = _mm256_permute2f128_ps(z03, z47, 0x31);
        }

        nbits = rescale8(&nx, &ny, &nz);
        /* Zero (bits 0) or NaN/Inf (bits > finite_limit): (0, 0, 1). */
        n_bad = _mm256_castsi256_ps(_mm256_or_si256(_mm256_cmpeq_epi32(nbits, _mm256_setzero_si256()),
                                                    _mm256_cmpgt_epi32(nbits, finite_limit)));
        nx = _mm256_andnot_ps(n_bad, nx);
        ny = _mm256_andnot_ps(n_bad, ny);
        nz = _mm256_blendv_ps(nz, one, n_bad);
        inv = _mm256_div_ps(one, _mm256_sqrt_ps(dot8(nx, ny, nz, nx, ny, nz)));
        nx = _mm256_mul_ps(nx, inv);
        ny = _mm256_mul_ps(ny, inv);
        nz = _mm256_mul_ps(nz, inv);

        tbits = rescale8(&tx, &ty, &tz);
        bbits = rescale8(&bx, &by, &bz);
        d = dot8(nx, ny, nz, tx, ty, tz);
        px = _mm256_sub_ps(tx, _mm256_mul_ps(nx, d));
        py = _mm256_sub_ps(ty, _mm256_mul_ps(ny, d));
        pz = _mm256_sub_ps(tz, _mm256_mul_ps(nz, d));
        pp = dot8(px, py, pz, px, py, pz);
        tt = dot8(tx, ty, tz, tx, ty, tz);
        /* Signed compares are right: bits are at most 0x7fffffff. */
        t_ok = _mm256_andnot_ps(_mm256_castsi256_ps(_mm256_cmpgt_epi32(tbits, finite_limit)),
                                _mm256_cmp_ps(pp, _mm256_mul_ps(_mm256_set1_ps(0x1p-40f), tt), _CMP_GT_OQ));
        b_ok = _mm256_castsi256_ps(_mm256_cmpgt_epi32(_mm256_set1_epi32(EXP_MASK), bbits));

        inv = _mm256_div_ps(one, _mm256_sqrt_ps(pp));
        cx = _mm256_sub_ps(_mm256_mul_ps(ny, tz), _mm256_mul_ps(nz, ty));
        cy = _mm256_sub_ps(_mm256_mul_ps(nz, tx), _mm256_mul_ps(nx, tz));
        cz = _mm256_sub_ps(_mm256_mul_ps(nx, ty), _mm256_mul_ps(ny, tx));
        test = dot8(cx, cy, cz, bx, by, bz);
        w = _mm256_or_ps(one, _mm256_and_ps(sign_mask,
                                            _mm256_and_ps(_mm256_and_ps(t_ok, b_ok),
                                                          _mm256_cmp_ps(test, zero, _CMP_LT_OQ))));

        s = _mm256_or_ps(one, _mm256_and_ps(nz, sign_mask));
        a = _mm256_div_ps(_mm256_set1_ps(-1.0f), _mm256_add_ps(s, nz));
        fb = _mm256_mul_ps(_mm256_mul_ps(nx, ny), a);
        fx = _mm256_add_ps(one, _mm256_mul_ps(_mm256_mul_ps(s, _mm256_mul_ps(nx, nx)), a));
        fy = _mm256_mul_ps(s, fb);
        fz = _mm256_mul_ps(_mm256_xor_ps(s, sign_mask), nx);

        ox = _mm256_blendv_ps(fx, _mm256_mul_ps(px, inv), t_ok);
        oy = _mm256_blendv_ps(fy, _mm256_mul_ps(py, inv), t_ok);
        oz = _mm256_blendv_ps(fz, _mm256_mul_ps(pz, inv), t_ok);

        /* Eight (x, y, z, w) columns to rows. */
        transpose_halves(ox, oy, oz, w, &l0, &l1, &l2, &l3);
        _mm256_storeu_ps(tangents + 4 * v, _mm256_permute2f128_ps(l0, l1, 0x20));
        _mm256_storeu_ps(tangents + 4 * v + 8, _mm256_permute2f128_ps(l2, l3, 0x20));
        _mm256_storeu_ps(tangents + 4 * v + 16, _mm256_permute2f128_ps(l0, l1, 0x31));
        _mm256_storeu_ps(tangents + 4 * v + 24, _mm256_permute2f128_ps(l2, l3, 0x31));
    }
    tbni_vertex_finish_scalar(mesh, acc, v, end, tangents);
}

#endif /* TBNI_AVX2 */

/* ---- Entry points ---- */

const char *tbni_vertex_simd_name(const tbni_mesh *mesh, tbn_weighting weighting)
{
#if defined(TBNI_AVX2)
    (void)mesh;
    if (tbni_have_avx2())
        return weighting == TBN_WEIGHT_LENGYEL ? "avx2" : "avx2 (vertex pass only)";
#else
    (void)mesh;
    (void)weighting;
#endif
    return "scalar";
}

tbn_status tbni_vertex_tangents_path(const tbn_mesh *mesh, tbn_weighting weighting, float *tangents,
                                     void *scratch, size_t scratch_size, tbni_vertex_path path)
{
    tbni_mesh m;
    tbn_status status;
    size_t need, sum_bytes;
    float *acc;
    bool simd;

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
    sum_bytes = m.vertex_count * TBNI_VERTEX_ACC_FLOATS * sizeof(float);

    simd = path != TBNI_VERTEX_PATH_SCALAR;
#if defined(TBNI_AVX2)
    if (simd && tbni_have_avx2() && weighting == TBN_WEIGHT_LENGYEL) {
        tbni_vertex_accumulate_lengyel_avx2(&m, acc);
    } else {
        memset(acc, 0, sum_bytes);
        tbni_vertex_accumulate_scalar(&m, weighting, acc);
    }
    if (simd && tbni_have_avx2())
        tbni_vertex_finish_avx2(&m, acc, 0, m.vertex_count, tangents);
    else
        tbni_vertex_finish_scalar(&m, acc, 0, m.vertex_count, tangents);
#else
    (void)simd;
    memset(acc, 0, sum_bytes);
    tbni_vertex_accumulate_scalar(&m, weighting, acc);
    tbni_vertex_finish_scalar(&m, acc, 0, m.vertex_count, tangents);
#endif
    return TBN_OK;
}

tbn_status tbn_vertex_tangents(const tbn_mesh *mesh, tbn_weighting weighting, float *tangents, void *scratch,
                               size_t scratch_size)
{
    return tbni_vertex_tangents_path(mesh, weighting, tangents, scratch, scratch_size, TBNI_VERTEX_PATH_AUTO);
}
