/*
 * Texel maps: a mesh's UV layout rasterised, and edge padding.
 *
 * - Coverage follows the rules GPUs use for watertight rasterisation
 *   (Pineda, "A Parallel Algorithm for Polygon Rasterization", SIGGRAPH
 *   1988; the top-left fill convention of Direct3D): corners snapped to a
 *   fixed-point sub-texel grid, edge functions evaluated exactly in integers,
 *   ties on an edge given to one side only.
 * - Edge padding is a multi-source breadth-first search over the 8-connected
 *   texel grid, whose ring number is exactly the Chebyshev distance to the
 *   nearest covered texel, so each texel is visited once whatever the radius.
 */
#include "texel_internal.h"

#include <float.h>

/* ---- Rasterisation ---- */

/* Exactness: snapped coordinates lie in [-2^29, 2^28 + 2^29] (the map is at
 * most 2^20 texels of 256 sub-units; the clip box adds 2^21 texels each way),
 * so every coordinate difference is below 2^31 in magnitude, each product of
 * two below 2^62 and an edge function, a difference of two products, below
 * 2^63: int64_t holds every value the rasteriser forms. */
typedef struct raster {
    tbn_texel *texels;
    uint32_t width, row_begin, row_end;
    /* Rows [row_begin, ready) are initialised: rows are emptied just before
     * the first triangle reaches them, so that a layout rasterised roughly
     * in row order finds its rows still in the cache. */
    uint32_t ready;
    double inv_w, inv_h; /* 1 / width, 1 / height */
    void (*rows)(tbni_texel_tri *t);
} raster;

static void clear_rows(tbn_texel *texels, size_t width, uint32_t begin, uint32_t end)
{
    /* Whole blocks of a constant copy, which compilers store as full
     * vectors rather than as three stores a texel. */
    tbn_texel blank[16], *p = texels + (size_t)begin * width;
    size_t n = (size_t)(end - begin) * width, i;
    for (i = 0; i < 16; i++) {
        blank[i].triangle = TBN_NO_TRIANGLE;
        blank[i].b1 = 0.0f;
        blank[i].b2 = 0.0f;
    }
    for (; n >= 16; n -= 16, p += 16)
        memcpy(p, blank, sizeof blank);
    for (i = 0; i < n; i++)
        p[i] = blank[0];
}

/* floor(a / b) for b > 0. */
static int64_t floor_div(int64_t a, int64_t b)
{
    int64_t q = a / b;
    return (a % b != 0 && a < 0) ? q - 1 : q;
}

/* The top-left rule, for an edge a -> b of a triangle wound so that its
 * interior has positive edge functions (rows grow downwards): horizontal
 * edges with the interior below, and edges with the interior to their right,
 * keep the centres on them. Reversing an edge flips this, so two triangles
 * sharing an edge never both keep a centre on it. */
static int64_t edge_bias(int64_t dx, int64_t dy)
{
    return (dy < 0 || (dy == 0 && dx > 0)) ? 0 : 1;
}

/* The first column of the row at or right of which an edge function that
 * grows by step > 0 a column is >= 0, as an offset from the column where it
 * is e: ceil(-e / step), and its change as e changes by de a row. */
static tbni_edge_step edge_lower(int64_t e, int64_t de, int64_t step)
{
    tbni_edge_step s;
    /* c = ceil(a / den) and t = c den - a in [0, den) for a = -e; adding A
     * = -de to a adds ceil(A / den) to c and c' den - A to t, which
     * overflows by at most one den. */
    s.den = step;
    s.q = -floor_div(e, step);
    s.rem = s.q * step + e;
    s.dq = -floor_div(de, step);
    s.dr = s.dq * step + de;
    return s;
}

/* The last column at or left of which an edge function that falls by den > 0
 * a column is >= 0, as an offset: floor(e / den). */
static tbni_edge_step edge_upper(int64_t e, int64_t de, int64_t den)
{
    tbni_edge_step s;
    s.den = den;
    s.q = floor_div(e, den);
    s.rem = e - s.q * den;
    s.dq = floor_div(de, den);
    s.dr = de - s.dq * den;
    return s;
}

/* The reference of the kernels' rows. */
static void texel_rows_scalar(tbni_texel_tri *tri)
{
    /* A copy the texel stores cannot alias, so that it stays in registers. */
    tbni_texel_tri t = *tri;
    const tbni_bary_map *m = &t.m;
    int64_t row;
    for (row = t.r0; row <= t.r1; row++) {
        tbn_texel *out = t.texels + (size_t)row * t.width;
        double b1_row = m->b1_0 + m->b1_r * (double)row, b2_row = m->b2_0 + m->b2_r * (double)row;
        int64_t lo, hi, col;
        tbni_texel_span(&t, &lo, &hi);
        for (col = lo; col <= hi; col++)
            tbni_texel_put(out, col, b1_row, b2_row, m, t.tri);
    }
}

/* Writes tri into every still empty texel of the band whose centre the
 * snapped triangle (x[k], y[k]) covers. */
static void raster_triangle(raster *r, const int64_t xs[3], const int64_t ys[3], uint32_t tri,
                            const tbni_bary_map *m)
{
    int64_t x[3], y[3], area, dx[3], dy[3], bias[3];
    int64_t xmin, xmax, ymin, ymax, c0, c1, r0, r1, k;
    const int64_t sub = TBNI_TEXEL_SUB, half = TBNI_TEXEL_SUB / 2;
    tbni_texel_tri t;
    int nl = 0, nu = 0;
    x[0] = xs[0]; y[0] = ys[0];
    area = (xs[1] - xs[0]) * (ys[2] - ys[0]) - (xs[2] - xs[0]) * (ys[1] - ys[0]);
    if (area == 0)
        return;
    /* Wind positively; the barycentrics keep the caller's corner order. */
    if (area > 0) {
        x[1] = xs[1]; y[1] = ys[1]; x[2] = xs[2]; y[2] = ys[2];
    } else {
        x[1] = xs[2]; y[1] = ys[2]; x[2] = xs[1]; y[2] = ys[1];
    }
    xmin = x[0] < x[1] ? x[0] : x[1]; xmin = xmin < x[2] ? xmin : x[2];
    xmax = x[0] > x[1] ? x[0] : x[1]; xmax = xmax > x[2] ? xmax : x[2];
    ymin = y[0] < y[1] ? y[0] : y[1]; ymin = ymin < y[2] ? ymin : y[2];
    ymax = y[0] > y[1] ? y[0] : y[1]; ymax = ymax > y[2] ? ymax : y[2];
    /* Centres c sub + half inside [min, max]. */
    c0 = -floor_div(half - xmin, sub);
    c1 = floor_div(xmax - half, sub);
    r0 = -floor_div(half - ymin, sub);
    r1 = floor_div(ymax - half, sub);
    if (c0 < 0) c0 = 0;
    if (c1 > (int64_t)r->width - 1) c1 = (int64_t)r->width - 1;
    if (r0 < (int64_t)r->row_begin) r0 = r->row_begin;
    if (r1 > (int64_t)r->row_end - 1) r1 = (int64_t)r->row_end - 1;
    if (c0 > c1 || r0 > r1)
        return;
    if (r1 >= (int64_t)r->ready) {
        clear_rows(r->texels, r->width, r->ready, (uint32_t)r1 + 1);
        r->ready = (uint32_t)r1 + 1;
    }
    for (k = 0; k < 3; k++) {
        int64_t j = (k + 1) % 3;
        dx[k] = x[j] - x[k];
        dy[k] = y[j] - y[k];
        bias[k] = edge_bias(dx[k], dy[k]);
    }
    /* Each edge function is linear along the row, e + j step at column
     * c0 + j: the columns where it is >= 0 are a half-line, found by exact
     * integer division. Their intersection is the row's span. A horizontal
     * edge's function is constant along a row and linear down the rows, so
     * it bounds the rows instead, the same way. */
    for (k = 0; k < 3; k++) {
        int64_t py = r0 * sub + half, de = dx[k] * sub;
        int64_t e = dx[k] * (py - y[k]) - bias[k];
        if (dy[k] != 0)
            continue;
        if (de > 0) {
            if (e < 0)
                r0 -= floor_div(e, de); /* ceil(-e / de) */
        } else {
            if (e < 0)
                return;
            r1 = r0 + e / -de < r1 ? r0 + e / -de : r1;
        }
    }
    if (r0 > r1)
        return;
    for (k = 0; k < 3; k++) {
        int64_t py = r0 * sub + half, px = c0 * sub + half;
        int64_t e = dx[k] * (py - y[k]) - dy[k] * (px - x[k]) - bias[k];
        if (dy[k] < 0)
            t.lower[nl++] = edge_lower(e, dx[k] * sub, -dy[k] * sub);
        else if (dy[k] > 0)
            t.upper[nu++] = edge_upper(e, dx[k] * sub, dy[k] * sub);
    }
    /* The edges' dy sum to 0 and not all are 0, so each side has one or
     * two. */
    if (nl == 1)
        t.lower[1] = t.lower[0];
    if (nu == 1)
        t.upper[1] = t.upper[0];
    t.texels = r->texels;
    t.width = r->width;
    t.r0 = r0;
    t.r1 = r1;
    t.c0 = c0;
    t.c1 = c1;
    t.m = *m;
    t.tri = tri;
    r->rows(&t);
}

typedef struct point2 { double x, y; } point2;

/* The point where segment p-q crosses the line x = value (axis 0) or
 * y = value (axis 1), computed from the lexicographically smaller end so that
 * two triangles sharing the edge get the same point, snapped to the grid. */
static point2 crossing(point2 p, point2 q, int axis, double value)
{
    point2 out;
    double t;
    if (q.x < p.x || (q.x == p.x && q.y < p.y)) {
        point2 s = p;
        p = q;
        q = s;
    }
    if (axis == 0) {
        t = (value - p.x) / (q.x - p.x);
        out.x = value;
        out.y = round(p.y + t * (q.y - p.y));
    } else {
        t = (value - p.y) / (q.y - p.y);
        out.x = round(p.x + t * (q.x - p.x));
        out.y = value;
    }
    return out;
}

/* Sutherland-Hodgman against one side of the box: keeps sign * (coordinate -
 * value) >= 0. in and out hold up to 9 points. */
static int clip_side(const point2 *in, int n, int axis, double value, double sign, point2 *out)
{
    int i, m = 0;
    for (i = 0; i < n; i++) {
        point2 p = in[i], q = in[(i + 1) % n];
        double dp = sign * ((axis == 0 ? p.x : p.y) - value);
        double dq = sign * ((axis == 0 ? q.x : q.y) - value);
        if (dp >= 0)
            out[m++] = p;
        if ((dp >= 0) != (dq >= 0))
            out[m++] = crossing(p, q, axis, value);
    }
    return m;
}

static void raster_clipped(raster *r, const double xs[3], const double ys[3], const double box[4],
                           uint32_t tri, const tbni_bary_map *m)
{
    point2 a[9], b[9];
    int n = 3, k;
    for (k = 0; k < 3; k++) {
        a[k].x = xs[k];
        a[k].y = ys[k];
    }
    n = clip_side(a, n, 0, box[0], 1.0, b);
    n = clip_side(b, n, 0, box[1], -1.0, a);
    n = clip_side(a, n, 1, box[2], 1.0, b);
    n = clip_side(b, n, 1, box[3], -1.0, a);
    /* A fan over the convex polygon: its inner edges are shared by
     * neighbouring fan triangles of the same index, so the top-left rule
     * keeps them watertight too. */
    for (k = 1; k + 1 < n; k++) {
        int64_t x[3], y[3];
        x[0] = (int64_t)a[0].x; y[0] = (int64_t)a[0].y;
        x[1] = (int64_t)a[k].x; y[1] = (int64_t)a[k].y;
        x[2] = (int64_t)a[k + 1].x; y[2] = (int64_t)a[k + 1].y;
        raster_triangle(r, x, y, tri, m);
    }
}

bool tbni_texels_valid_at(tbni_level level, const tbn_texel *texels, size_t count, size_t triangle_count)
{
    /* A count of 2^32 or more triangles leaves every index valid. */
    uint32_t limit = triangle_count < UINT32_MAX ? (uint32_t)triangle_count : UINT32_MAX;
    bool bad = false;
    size_t i = 0;
    switch (tbni_level_have(level)) {
#if defined(TBNI_AVX2)
    case TBNI_LEVEL_AVX512:
    case TBNI_LEVEL_AVX2: i = tbni_texels_check_avx2(texels, count, limit, &bad); break;
#endif
#if defined(TBNI_SSE2)
    case TBNI_LEVEL_SSE2: i = tbni_texels_check_sse2(texels, count, limit, &bad); break;
#endif
    default: break;
    }
    if (bad)
        return false;
    for (; i < count; i++) {
        const tbn_texel *t = &texels[i];
        if (t->triangle != TBN_NO_TRIANGLE && (t->triangle >= limit || !isfinite(t->b1) || !isfinite(t->b2)))
            return false;
    }
    return true;
}

tbn_status tbni_texel_map_at(tbni_level level, const tbn_mesh *mesh, uint32_t width, uint32_t height,
                             uint32_t row_begin, uint32_t row_end, tbn_texel *texels)
{
    tbni_mesh mm;
    tbn_status status;
    raster r;
    size_t count, t;
    double sx, sy, box[4], band_lo, band_hi;
    if (!mesh || !texels)
        return TBN_E_NULL;
    status = tbni_mesh_check(mesh, TBNI_NEED_TEXCOORDS, &mm);
    if (status != TBN_OK)
        return status;
    if (width == 0 || height == 0 || width > TBN_TEXEL_MAP_MAX_SIZE || height > TBN_TEXEL_MAP_MAX_SIZE)
        return TBN_E_RANGE;
    if (row_begin > row_end || row_end > height)
        return TBN_E_RANGE;
    if (!tbni_size_mul(width, height, &count) || tbni_check_array(texels, count, 0, sizeof(tbn_texel)) != TBN_OK)
        return TBN_E_RANGE;

    if (row_begin == row_end)
        return TBN_OK;
    r.texels = texels;
    r.ready = row_begin;
    r.width = width;
    r.row_begin = row_begin;
    r.row_end = row_end;
    r.inv_w = 1.0 / (double)width;
    r.inv_h = 1.0 / (double)height;
    switch (tbni_level_have(level)) {
#if defined(TBNI_AVX2)
    case TBNI_LEVEL_AVX512:
    case TBNI_LEVEL_AVX2: r.rows = tbni_texel_rows_avx2; break;
#endif
#if defined(TBNI_SSE2)
    case TBNI_LEVEL_SSE2: r.rows = tbni_texel_rows_sse2; break;
#endif
    default: r.rows = texel_rows_scalar; break;
    }
    sx = (double)width * TBNI_TEXEL_SUB;
    sy = (double)height * TBNI_TEXEL_SUB;
    box[0] = -TBNI_TEXEL_GUARD * TBNI_TEXEL_SUB;
    box[1] = sx + TBNI_TEXEL_GUARD * TBNI_TEXEL_SUB;
    box[2] = -TBNI_TEXEL_GUARD * TBNI_TEXEL_SUB;
    box[3] = sy + TBNI_TEXEL_GUARD * TBNI_TEXEL_SUB;
    /* A triangle whose rows all miss the band is dropped before snapping. */
    band_lo = (double)row_begin * TBNI_TEXEL_SUB - TBNI_TEXEL_SUB;
    band_hi = (double)row_end * TBNI_TEXEL_SUB + TBNI_TEXEL_SUB;

    for (t = 0; t < mm.triangle_count; t++) {
        float uv[3][2];
        double xs[3], ys[3], ylo, yhi;
        tbni_bary_map m;
        bool inside = true;
        int k;
        for (k = 0; k < 3; k++)
            tbni_load2(mm.texcoords, mm.texcoords_stride, tbni_corner_vertex(&mm, 3 * t + (size_t)k), uv[k]);
        /* u * width * 256 is exact in double (24 + 20 + 8 bits). */
        for (k = 0; k < 3; k++)
            ys[k] = (double)uv[k][1] * sy;
        ylo = fmin(ys[0], fmin(ys[1], ys[2]));
        yhi = fmax(ys[0], fmax(ys[1], ys[2]));
        /* NaN fails both comparisons and is caught below. */
        if (ylo > band_hi || yhi < band_lo)
            continue;
        if (!isfinite(uv[0][0]) || !isfinite(uv[1][0]) || !isfinite(uv[2][0]) || !isfinite(uv[0][1]) ||
            !isfinite(uv[1][1]) || !isfinite(uv[2][1]))
            continue;
        if (!tbni_bary_map_of((const float(*)[2])uv, r.inv_w, r.inv_h, &m))
            continue;
        for (k = 0; k < 3; k++) {
            xs[k] = round((double)uv[k][0] * sx);
            ys[k] = round(ys[k]);
            inside = inside && xs[k] >= box[0] && xs[k] <= box[1] && ys[k] >= box[2] && ys[k] <= box[3];
        }
        if (inside) {
            int64_t x[3], y[3];
            for (k = 0; k < 3; k++) {
                x[k] = (int64_t)xs[k];
                y[k] = (int64_t)ys[k];
            }
            raster_triangle(&r, x, y, (uint32_t)t, &m);
        } else {
            raster_clipped(&r, xs, ys, box, (uint32_t)t, &m);
        }
    }
    clear_rows(texels, width, r.ready, row_end);
    return TBN_OK;
}

tbn_status tbn_texel_map(const tbn_mesh *mesh, uint32_t width, uint32_t height,
                         uint32_t row_begin, uint32_t row_end, tbn_texel *texels)
{
    return tbni_texel_map_at(TBNI_LEVEL_BEST, mesh, width, height, row_begin, row_end, texels);
}

/* ---- Edge padding ---- */

#define UNSET UINT32_MAX
#define PENDING (UINT32_MAX - 1u)

size_t tbn_texel_dilate_scratch_size(uint32_t width, uint32_t height)
{
    size_t count, bytes;
    if (width == 0 || height == 0)
        return 0;
    if (!tbni_size_mul(width, height, &count) || count >= (size_t)PENDING)
        return 0;
    if (!tbni_size_mul(count, 2 * sizeof(uint32_t), &bytes) || !tbni_size_add(bytes, 64, &bytes))
        return 0;
    return bytes;
}

void tbni_texel_closest(const float a[2], const float b[2], const float c[2], const double p[2], float *b1,
                        float *b2)
{
    double q[3][2], best = (double)INFINITY, d, e1u, e1v, e2u, e2v;
    float best1 = 0.0f, best2 = 0.0f;
    int k;
    if (!isfinite(a[0]) || !isfinite(a[1]) || !isfinite(b[0]) || !isfinite(b[1]) || !isfinite(c[0]) ||
        !isfinite(c[1])) {
        *b1 = 0.0f;
        *b2 = 0.0f;
        return;
    }
    q[0][0] = (double)a[0]; q[0][1] = (double)a[1];
    q[1][0] = (double)b[0]; q[1][1] = (double)b[1];
    q[2][0] = (double)c[0]; q[2][1] = (double)c[1];
    e1u = q[1][0] - q[0][0];
    e1v = q[1][1] - q[0][1];
    e2u = q[2][0] - q[0][0];
    e2v = q[2][1] - q[0][1];
    d = e1u * e2v - e2u * e1v;
    if (d != 0.0 && isfinite(d)) {
        double pu = p[0] - q[0][0], pv = p[1] - q[0][1];
        double l1 = (pu * e2v - pv * e2u) / d, l2 = (e1u * pv - e1v * pu) / d;
        if (l1 >= 0.0 && l2 >= 0.0 && l1 + l2 <= 1.0) {
            *b1 = (float)l1;
            *b2 = (float)l2;
            return;
        }
    }
    /* Outside (or a zero-area triangle): the nearest point of the three
     * edges, the first edge winning a tie. */
    for (k = 0; k < 3; k++) {
        const double *s = q[k], *e = q[(k + 1) % 3];
        double du = e[0] - s[0], dv = e[1] - s[1];
        double len2 = du * du + dv * dv, t = 0.0, ru, rv, dist;
        if (len2 > 0.0 && isfinite(len2)) {
            t = ((p[0] - s[0]) * du + (p[1] - s[1]) * dv) / len2;
            t = t < 0.0 ? 0.0 : t > 1.0 ? 1.0 : t;
        }
        ru = s[0] + t * du - p[0];
        rv = s[1] + t * dv - p[1];
        dist = ru * ru + rv * rv;
        if (dist < best || k == 0) {
            float ft = (float)t, fs = (float)(1.0 - t);
            best = dist;
            /* Edge k runs from corner k to corner k + 1, weight t at its end. */
            if (k == 0) {
                best1 = ft;
                best2 = 0.0f;
            } else if (k == 1) {
                best1 = fs;
                best2 = ft;
            } else {
                best1 = 0.0f;
                best2 = fs;
            }
        }
    }
    *b1 = best1;
    *b2 = best2;
}

tbn_status tbn_texel_dilate(const tbn_mesh *mesh, tbn_texel *texels, uint32_t width, uint32_t height,
                            uint32_t radius, void *scratch, size_t scratch_size)
{
    tbni_mesh mm;
    tbn_status status;
    size_t count, i, need, head, tail, ring_end, seeds;
    uint32_t *source, *queue, ring;
    uintptr_t base;
    if (!mesh || !texels)
        return TBN_E_NULL;
    status = tbni_mesh_check(mesh, TBNI_NEED_TEXCOORDS, &mm);
    if (status != TBN_OK)
        return status;
    if (width == 0 || height == 0 || !tbni_size_mul(width, height, &count) || count >= (size_t)PENDING ||
        tbni_check_array(texels, count, 0, sizeof(tbn_texel)) != TBN_OK)
        return TBN_E_RANGE;
    for (i = 0; i < count; i++)
        if (texels[i].triangle != TBN_NO_TRIANGLE && (size_t)texels[i].triangle >= mm.triangle_count)
            return TBN_E_RANGE;
    need = tbn_texel_dilate_scratch_size(width, height);
    if (!scratch || scratch_size < need)
        return TBN_E_SCRATCH;
    if (radius == 0)
        return TBN_OK;
    base = ((uintptr_t)scratch + 63u) & ~(uintptr_t)63u;
    source = (uint32_t *)base;
    queue = source + count;

    /* Ring 0: the covered texels, in index order. */
    tail = 0;
    for (i = 0; i < count; i++) {
        if (texels[i].triangle != TBN_NO_TRIANGLE) {
            source[i] = (uint32_t)i;
            queue[tail++] = (uint32_t)i;
        } else {
            source[i] = UNSET;
        }
    }
    seeds = tail;
    head = 0;
    for (ring = 0; ring < radius && head < tail; ring++) {
        size_t next_begin = tail, q;
        ring_end = tail;
        /* The next ring: every unvisited neighbour of this one. */
        for (; head < ring_end; head++) {
            uint32_t p = queue[head], pc = p % width, pr = p / width;
            uint32_t r0 = pr ? pr - 1 : 0, r1 = pr + 1 < height ? pr + 1 : pr;
            uint32_t c0 = pc ? pc - 1 : 0, c1 = pc + 1 < width ? pc + 1 : pc, rr, cc;
            for (rr = r0; rr <= r1; rr++)
                for (cc = c0; cc <= c1; cc++) {
                    size_t n = (size_t)rr * width + cc;
                    if (source[n] == UNSET) {
                        source[n] = PENDING;
                        queue[tail++] = (uint32_t)n;
                    }
                }
        }
        /* Each new texel picks among its neighbours' sources (all one ring
         * nearer: the others are still PENDING), keeping its choice in its
         * own texel until the ring is done. */
        for (q = next_begin; q < tail; q++) {
            uint32_t n = queue[q], nc = n % width, nr = n / width;
            uint32_t r0 = nr ? nr - 1 : 0, r1 = nr + 1 < height ? nr + 1 : nr;
            uint32_t c0 = nc ? nc - 1 : 0, c1 = nc + 1 < width ? nc + 1 : nc, rr, cc;
            uint32_t best = UNSET;
            uint64_t best_d2 = UINT64_MAX;
            for (rr = r0; rr <= r1; rr++)
                for (cc = c0; cc <= c1; cc++) {
                    uint32_t s = source[(size_t)rr * width + cc];
                    int64_t du, dv;
                    uint64_t d2;
                    if (s >= PENDING)
                        continue;
                    du = (int64_t)(s % width) - (int64_t)nc;
                    dv = (int64_t)(s / width) - (int64_t)nr;
                    d2 = (uint64_t)(du * du) + (uint64_t)(dv * dv);
                    if (d2 < best_d2 || (d2 == best_d2 && s < best)) {
                        best_d2 = d2;
                        best = s;
                    }
                }
            texels[n].triangle = best;
        }
        for (q = next_begin; q < tail; q++)
            source[queue[q]] = texels[queue[q]].triangle;
    }
    /* The padded texels take their source's triangle and the nearest point
     * of its footprint. */
    for (i = seeds; i < tail; i++) {
        uint32_t n = queue[i], s = source[n], tri = texels[s].triangle;
        float uv[3][2];
        double p[2];
        int k;
        for (k = 0; k < 3; k++)
            tbni_load2(mm.texcoords, mm.texcoords_stride, tbni_corner_vertex(&mm, 3 * (size_t)tri + (size_t)k),
                       uv[k]);
        p[0] = ((double)(n % width) + 0.5) / (double)width;
        p[1] = ((double)(n / width) + 0.5) / (double)height;
        texels[n].triangle = tri;
        tbni_texel_closest(uv[0], uv[1], uv[2], p, &texels[n].b1, &texels[n].b2);
    }
    return TBN_OK;
}
