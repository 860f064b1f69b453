/*
 * Ray casting against a triangle mesh: a binary BVH in the caller's memory,
 * built top-down with binned SAH (lib/bvh_internal.h has the layout), and a
 * watertight ray-triangle test (Woop, Benthin and Wald, "Watertight
 * Ray/Triangle Intersection", JCGT 2013) evaluated in double precision on
 * the stored float corners.
 *
 * Why double: the test's edge functions are products of differences of the
 * corners; in double they neither overflow nor underflow for any finite float
 * corners, so huge and tiny triangles are handled like others, and the
 * watertightness argument of the paper holds unchanged (each edge function is
 * computed from per-vertex values shared by the two triangles of an edge, so
 * it is the exact negation of its neighbour's, and a ray through the edge or
 * a vertex gets a zero that both triangles accept). The box test is in double
 * too, widened by a relative margin far above its rounding, so that no box of
 * a triangle the exact test hits is ever skipped.
 */
#include "bvh_internal.h"

#include <float.h>

/* ---- Layout ---- */

static size_t triangle_count_of(const tbn_mesh *mesh)
{
    return (mesh->indices ? mesh->index_count : mesh->vertex_count) / 3;
}

static size_t bvh_size_for(size_t triangles)
{
    size_t nodes = triangles ? 2 * triangles - 1 : 0, size, part;
    if (triangles > TBNI_BVH_MAX_TRIANGLES)
        return 0;
    size = TBNI_BVH_HEADER + 63;
    if (!tbni_size_mul(nodes, sizeof(tbni_bvh_node), &part) || !tbni_size_add(size, part, &size))
        return 0;
    if (!tbni_size_mul(triangles, sizeof(tbni_bvh_triangle), &part) || !tbni_size_add(size, part, &size))
        return 0;
    return size;
}

size_t tbn_bvh_size(const tbn_mesh *mesh)
{
    if (!mesh)
        return 0;
    return bvh_size_for(triangle_count_of(mesh));
}

bool tbni_bvh_view_of(const void *bvh, tbni_bvh_view *view)
{
    const unsigned char *base = (const unsigned char *)bvh;
    const unsigned char *data;
    if (!bvh)
        return false;
    memcpy(&view->header, base, sizeof view->header);
    if (view->header.magic != TBNI_BVH_MAGIC || view->header.data_offset >= TBNI_BVH_HEADER + 64)
        return false;
    data = base + view->header.data_offset;
    /* A copy moved to an address of another residue modulo 4 cannot be read
     * as floats in place. */
    if ((uintptr_t)data % _Alignof(tbni_bvh_node) != 0)
        return false;
    view->nodes = (const tbni_bvh_node *)(const void *)data;
    view->triangles = (const tbni_bvh_triangle *)(const void *)(data + (size_t)view->header.node_count *
                                                                    sizeof(tbni_bvh_node));
    return true;
}

/* ---- Build ---- */

typedef struct cbounds {
    double lo[3], hi[3];
} cbounds;

/* A triangle while the tree is built: its box and its index in the mesh.
 * The corners are copied into the records once the order is final. */
typedef struct bref {
    float lo[3], hi[3];
    uint32_t id, pad;
} bref;

static void centroid(const bref *t, double c[3])
{
    c[0] = 0.5 * ((double)t->lo[0] + (double)t->hi[0]);
    c[1] = 0.5 * ((double)t->lo[1] + (double)t->hi[1]);
    c[2] = 0.5 * ((double)t->lo[2] + (double)t->hi[2]);
}

static void box_empty(float lo[3], float hi[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        lo[k] = FLT_MAX;
        hi[k] = -FLT_MAX;
    }
}

static void box_grow_box(float lo[3], float hi[3], const float blo[3], const float bhi[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        lo[k] = blo[k] < lo[k] ? blo[k] : lo[k];
        hi[k] = bhi[k] > hi[k] ? bhi[k] : hi[k];
    }
}

static void cb_empty(cbounds *c)
{
    int k;
    for (k = 0; k < 3; k++) {
        c->lo[k] = DBL_MAX;
        c->hi[k] = -DBL_MAX;
    }
}

static void cb_grow(cbounds *c, const double p[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        c->lo[k] = p[k] < c->lo[k] ? p[k] : c->lo[k];
        c->hi[k] = p[k] > c->hi[k] ? p[k] : c->hi[k];
    }
}

/* Half the surface area, in double (no overflow for float boxes). */
static double half_area(const float lo[3], const float hi[3])
{
    double dx = (double)hi[0] - (double)lo[0], dy = (double)hi[1] - (double)lo[1], dz = (double)hi[2] - (double)lo[2];
    if (dx < 0 || dy < 0 || dz < 0)
        return 0.0;
    return dx * dy + dy * dz + dz * dx;
}

/* Bounds of records [b, e), boxes and centroids. */
static void range_bounds(const bref *tri, size_t b, size_t e, float lo[3], float hi[3], cbounds *cb)
{
    size_t i;
    double c[3];
    box_empty(lo, hi);
    cb_empty(cb);
    for (i = b; i < e; i++) {
        box_grow_box(lo, hi, tri[i].lo, tri[i].hi);
        centroid(&tri[i], c);
        cb_grow(cb, c);
    }
}

typedef struct bin {
    float lo[3], hi[3];
    size_t count;
} bin;

static unsigned bin_of(double c, double cmin, double scale, unsigned nb)
{
    double x = (c - cmin) * scale;
    if (!(x > 0.0))
        return 0;
    if (x >= (double)(nb - 1))
        return nb - 1;
    return (unsigned)x;
}

typedef struct build_item {
    uint32_t node, depth;
    size_t begin, end;
    cbounds cb;
} build_item;

/* Splits records [b, e) of a node with centroid bounds cb by binned SAH
 * along the longest centroid axis. Returns false when SAH keeps it a leaf
 * (or cannot split); else the split index and the children's bounds. */
static bool sah_split(bref *tri, const tbni_bvh_node *node, size_t b, size_t e, const cbounds *cb,
                      size_t *mid, float lo[2][3], float hi[2][3], cbounds ccb[2])
{
    bin bins[TBNI_BVH_BINS];
    double right_area[TBNI_BVH_BINS], best_cost = DBL_MAX, extent = -1.0, scale, cmin, leaf_cost, c[3];
    size_t right_count[TBNI_BVH_BINS], count = e - b, i, j, left_n, right_n;
    float rlo[3], rhi[3], llo[3], lhi[3];
    unsigned best = 0, k, axis = 0, nb;
    for (k = 0; k < 3; k++)
        if (cb->hi[k] - cb->lo[k] > extent) {
            extent = cb->hi[k] - cb->lo[k];
            axis = k;
        }
    if (!(extent > 0.0))
        return false;
    /* As many bins as triangles up to TBNI_BVH_BINS (at least 4): small
     * nodes, the most numerous, do not pay for empty bins. */
    nb = count < 4 ? 4u : (count < TBNI_BVH_BINS ? (unsigned)count : TBNI_BVH_BINS);
    cmin = cb->lo[axis];
    scale = (double)nb / extent;
    for (k = 0; k < nb; k++) {
        box_empty(bins[k].lo, bins[k].hi);
        bins[k].count = 0;
    }
    /* Binning needs the centroid along the axis only; the children's
     * centroid bounds are gathered by the partition below. */
    for (i = b; i < e; i++) {
        bin *bn = &bins[bin_of(0.5 * ((double)tri[i].lo[axis] + (double)tri[i].hi[axis]), cmin, scale, nb)];
        bn->count++;
        box_grow_box(bn->lo, bn->hi, tri[i].lo, tri[i].hi);
    }
    /* right_count[k], right_area[k]: bins k + 1 and above. */
    box_empty(rlo, rhi);
    right_n = 0;
    right_count[nb - 1] = 0;
    right_area[nb - 1] = 0.0;
    for (k = nb - 1; k > 0; k--) {
        box_grow_box(rlo, rhi, bins[k].lo, bins[k].hi);
        right_n += bins[k].count;
        right_count[k - 1] = right_n;
        right_area[k - 1] = half_area(rlo, rhi);
    }
    box_empty(llo, lhi);
    left_n = 0;
    for (k = 0; k + 1 < nb; k++) {
        double cost;
        box_grow_box(llo, lhi, bins[k].lo, bins[k].hi);
        left_n += bins[k].count;
        if (left_n == 0 || right_count[k] == 0)
            continue;
        cost = half_area(llo, lhi) * (double)left_n + right_area[k] * (double)right_count[k];
        if (cost < best_cost) {
            best_cost = cost;
            best = k;
        }
    }
    if (best_cost == DBL_MAX)
        return false;
    /* Costs relative to one triangle test, a node visit costing as much. */
    leaf_cost = half_area(node->lo, node->hi) * (double)count;
    if (count <= TBNI_BVH_MAX_LEAF && leaf_cost <= half_area(node->lo, node->hi) + best_cost)
        return false;
    /* Partition in place: bins <= best to the left (the same expression of
     * the centroid as in the binning, so the same bins). */
    cb_empty(&ccb[0]);
    cb_empty(&ccb[1]);
    i = b;
    j = e;
    while (i < j) {
        centroid(&tri[i], c);
        if (bin_of(c[axis], cmin, scale, nb) <= best) {
            cb_grow(&ccb[0], c);
            i++;
        } else {
            bref t = tri[i];
            cb_grow(&ccb[1], c);
            tri[i] = tri[--j];
            tri[j] = t;
        }
    }
    *mid = i;
    box_empty(lo[0], hi[0]);
    box_empty(lo[1], hi[1]);
    for (k = 0; k < nb; k++) {
        unsigned side = k <= best ? 0u : 1u;
        if (bins[k].count == 0)
            continue;
        box_grow_box(lo[side], hi[side], bins[k].lo, bins[k].hi);
    }
    return true;
}

static void set_node(tbni_bvh_node *n, const float lo[3], const float hi[3])
{
    memcpy(n->lo, lo, sizeof n->lo);
    memcpy(n->hi, hi, sizeof n->hi);
    n->first = 0;
    n->count = 0;
}

tbn_status tbn_bvh_build(const tbn_mesh *mesh, void *bvh, size_t bvh_size)
{
    tbni_mesh m;
    tbni_bvh_header h;
    tbn_status status;
    unsigned char *base, *data;
    tbni_bvh_node *nodes;
    bref *tri;
    build_item stack[TBNI_BVH_MAX_DEPTH + 4];
    size_t need, n, kept = 0, i, sp = 0, node_count = 0, max_nodes;
    uint32_t depth = 0;

    if (!mesh || !bvh)
        return TBN_E_NULL;
    status = tbni_mesh_check(mesh, TBNI_NEED_POSITIONS, &m);
    if (status != TBN_OK)
        return status;
    n = m.triangle_count;
    need = bvh_size_for(n);
    if (need == 0)
        return TBN_E_RANGE;
    if (bvh_size < need)
        return TBN_E_RANGE;
    if (tbni_check_array(bvh, need, 1, 1) != TBN_OK)
        return TBN_E_RANGE;

    base = (unsigned char *)bvh;
    data = base + TBNI_BVH_HEADER;
    data += (64 - (uintptr_t)data % 64) % 64;
    max_nodes = n ? 2 * n - 1 : 0;
    nodes = (tbni_bvh_node *)(void *)data;
    /* The boxes first, where the records will be (after the largest node
     * array): 32 bytes a triangle where a record takes 40. */
    tri = (bref *)(void *)(data + max_nodes * sizeof(tbni_bvh_node));
    for (i = 0; i < n; i++) {
        float v[3][3];
        bref r;
        int j, k;
        bool finite = true;
        for (j = 0; j < 3; j++) {
            tbni_load3(m.positions, m.positions_stride, tbni_corner_vertex(&m, 3 * i + (size_t)j), v[j]);
            finite = finite && tbni_isfinite3(v[j]);
        }
        if (!finite)
            continue;
        for (k = 0; k < 3; k++) {
            float a = v[0][k], b = v[1][k], d = v[2][k];
            float lo = a < b ? a : b, hi = a < b ? b : a;
            r.lo[k] = d < lo ? d : lo;
            r.hi[k] = d > hi ? d : hi;
        }
        r.id = (uint32_t)i;
        r.pad = 0;
        tri[kept++] = r;
    }

    if (kept > 0) {
        float lo[3], hi[3];
        cbounds cb;
        range_bounds(tri, 0, kept, lo, hi, &cb);
        set_node(&nodes[0], lo, hi);
        node_count = 1;
        stack[0].node = 0;
        stack[0].depth = 0;
        stack[0].begin = 0;
        stack[0].end = kept;
        stack[0].cb = cb;
        sp = 1;
    }
    while (sp > 0) {
        build_item it = stack[--sp];
        for (;;) {
            tbni_bvh_node *node = &nodes[it.node];
            size_t count = it.end - it.begin, mid = 0;
            float clo[2][3], chi[2][3];
            cbounds ccb[2];
            bool split = false;
            build_item child[2];
            if (it.depth > depth)
                depth = it.depth;
            if (count > 1 && it.depth < TBNI_BVH_SAH_DEPTH)
                split = sah_split(tri, node, it.begin, it.end, &it.cb, &mid, clo, chi, ccb);
            if (!split && count > TBNI_BVH_MAX_LEAF) {
                /* No useful SAH split (or too deep): halve the range. */
                mid = it.begin + count / 2;
                range_bounds(tri, it.begin, mid, clo[0], chi[0], &ccb[0]);
                range_bounds(tri, mid, it.end, clo[1], chi[1], &ccb[1]);
                split = true;
            }
            if (!split) {
                node->first = (uint32_t)it.begin;
                node->count = (uint32_t)count;
                break;
            }
            node->first = (uint32_t)node_count;
            node->count = 0;
            set_node(&nodes[node_count], clo[0], chi[0]);
            set_node(&nodes[node_count + 1], clo[1], chi[1]);
            child[0].node = (uint32_t)node_count;
            child[1].node = (uint32_t)node_count + 1;
            node_count += 2;
            child[0].depth = child[1].depth = it.depth + 1;
            child[0].begin = it.begin;
            child[0].end = mid;
            child[1].begin = mid;
            child[1].end = it.end;
            child[0].cb = ccb[0];
            child[1].cb = ccb[1];
            /* Go on with the smaller child, keep the larger: the stack never
             * holds more than log2(n) + 1 items. */
            if (mid - it.begin > it.end - mid) {
                stack[sp++] = child[0];
                it = child[1];
            } else {
                stack[sp++] = child[1];
                it = child[0];
            }
        }
    }
    /* The records, in leaf order, from the last down: record i (40 bytes at
     * 40 i) covers only boxes at and after i, already read. Then they move
     * to follow the nodes actually made. */
    {
        unsigned char *records = (unsigned char *)(void *)tri;
        for (i = kept; i-- > 0;) {
            tbni_bvh_triangle t;
            int j;
            memset(&t, 0, sizeof t);
            t.id = tri[i].id;
            for (j = 0; j < 3; j++)
                tbni_load3(m.positions, m.positions_stride, tbni_corner_vertex(&m, 3 * (size_t)t.id + (size_t)j),
                           t.v[j]);
            memcpy(records + i * sizeof t, &t, sizeof t);
        }
        if (node_count < max_nodes && kept > 0)
            memmove(data + node_count * sizeof(tbni_bvh_node), records, kept * sizeof(tbni_bvh_triangle));
    }

    memset(&h, 0, sizeof h);
    if (node_count > 0) {
        memcpy(h.lo, nodes[0].lo, sizeof h.lo);
        memcpy(h.hi, nodes[0].hi, sizeof h.hi);
    } else {
        box_empty(h.lo, h.hi);
    }
    h.magic = TBNI_BVH_MAGIC;
    h.data_offset = (uint32_t)(data - base);
    h.node_count = (uint32_t)node_count;
    h.triangle_count = (uint32_t)kept;
    h.mesh_triangles = (uint32_t)n;
    h.depth = depth;
    h.size = (uint64_t)need;
    memcpy(base, &h, sizeof h);
    return TBN_OK;
}

/* ---- Queries ---- */

void tbni_bvh_ray_setup(const float origin[3], const float direction[3], tbni_bvh_ray *ray)
{
    int k, kz = 0;
    double best = -1.0;
    ray->zero_axes = 0;
    for (k = 0; k < 3; k++) {
        ray->o[k] = (double)origin[k];
        ray->d[k] = (double)direction[k];
        if (direction[k] == 0.0f) {
            ray->inv[k] = 0.0;
            ray->zero_axes |= 1u << k;
        } else {
            ray->inv[k] = 1.0 / ray->d[k];
        }
        if (fabs(ray->d[k]) > best) {
            best = fabs(ray->d[k]);
            kz = k;
        }
    }
    ray->kz = kz;
    ray->kx = (kz + 1) % 3;
    ray->ky = (kz + 2) % 3;
    if (ray->d[kz] < 0.0) {
        int s = ray->kx;
        ray->kx = ray->ky;
        ray->ky = s;
    }
    ray->sx = ray->d[ray->kx] / ray->d[kz];
    ray->sy = ray->d[ray->ky] / ray->d[kz];
    ray->sz = 1.0 / ray->d[kz];
}

static inline int triangle_test(const tbni_bvh_ray *ray, const float v[3][3], float *t_out, float *b1, float *b2)
{
    const int kx = ray->kx, ky = ray->ky, kz = ray->kz;
    double a[3], b[3], c[3], ax, ay, bx, by, cx, cy, u, vv, w, det, az, bz, cz, t;
    int k;
    for (k = 0; k < 3; k++) {
        a[k] = (double)v[0][k] - ray->o[k];
        b[k] = (double)v[1][k] - ray->o[k];
        c[k] = (double)v[2][k] - ray->o[k];
    }
    ax = a[kx] - ray->sx * a[kz];
    ay = a[ky] - ray->sy * a[kz];
    bx = b[kx] - ray->sx * b[kz];
    by = b[ky] - ray->sy * b[kz];
    cx = c[kx] - ray->sx * c[kz];
    cy = c[ky] - ray->sy * c[kz];
    u = cx * by - cy * bx;
    vv = ax * cy - ay * cx;
    w = bx * ay - by * ax;
    if ((u < 0.0 || vv < 0.0 || w < 0.0) && (u > 0.0 || vv > 0.0 || w > 0.0))
        return 0;
    det = u + vv + w;
    if (det == 0.0)
        return 0;
    az = ray->sz * a[kz];
    bz = ray->sz * b[kz];
    cz = ray->sz * c[kz];
    t = (u * az + vv * bz + w * cz) / det;
    *t_out = (float)t;
    *b1 = (float)(vv / det);
    *b2 = (float)(w / det);
    return 1;
}

int tbni_bvh_triangle_test(const tbni_bvh_ray *ray, const float v[3][3], float *t_out, float *b1, float *b2)
{
    return triangle_test(ray, v, t_out, b1, b2);
}

/* The box margin, relative: far above the double rounding of the slab test
 * and of the triangle test's t, and above the float rounding of t. */
#define BOX_MARGIN (1.0 / 1048576.0)

/* The ray's interval through a box, each end widened by BOX_MARGIN; false
 * when a zero direction component leaves the ray outside the box's slab. */
static bool box_interval(const tbni_bvh_ray *r, const float lo[3], const float hi[3], double *tn_out,
                         double *tf_out)
{
    double tn = -HUGE_VAL, tf = HUGE_VAL;
    int k;
    for (k = 0; k < 3; k++) {
        double t0, t1;
        if (r->zero_axes & (1u << k)) {
            if (r->o[k] < (double)lo[k] || r->o[k] > (double)hi[k])
                return false;
            continue;
        }
        t0 = ((double)lo[k] - r->o[k]) * r->inv[k];
        t1 = ((double)hi[k] - r->o[k]) * r->inv[k];
        if (r->inv[k] < 0.0) {
            double s = t0;
            t0 = t1;
            t1 = s;
        }
        tn = t0 > tn ? t0 : tn;
        tf = t1 < tf ? t1 : tf;
    }
    *tn_out = tn - fabs(tn) * BOX_MARGIN;
    *tf_out = tf + fabs(tf) * BOX_MARGIN;
    return true;
}

/* Whether the ray meets the box at some t in [t_lo, t_hi]; *near receives the
 * entry t (widened). Rays with a zero direction component take this path. */
static bool box_hit_slow(const tbni_bvh_ray *r, const tbni_bvh_node *n, double t_lo, double t_hi, double *near)
{
    double tn, tf;
    if (!box_interval(r, n->lo, n->hi, &tn, &tf) || tn > tf || tf < t_lo || tn > t_hi)
        return false;
    *near = tn;
    return true;
}

/* The same without branches, for rays with no zero direction component:
 * near[k] and far[k] index the box's six floats (lo then hi) by the sign of
 * the direction. */
static inline bool box_hit(const tbni_bvh_ray *r, const unsigned near_i[3], const unsigned far_i[3],
                           const tbni_bvh_node *n, double t_lo, double t_hi, double *near)
{
    float b[6]; /* lo[3] then hi[3] */
    double x0, x1, y0, y1, z0, z1, tn, tf;
    if (r->zero_axes)
        return box_hit_slow(r, n, t_lo, t_hi, near);
    memcpy(b, n, sizeof b);
    x0 = ((double)b[near_i[0]] - r->o[0]) * r->inv[0];
    x1 = ((double)b[far_i[0]] - r->o[0]) * r->inv[0];
    y0 = ((double)b[near_i[1]] - r->o[1]) * r->inv[1];
    y1 = ((double)b[far_i[1]] - r->o[1]) * r->inv[1];
    z0 = ((double)b[near_i[2]] - r->o[2]) * r->inv[2];
    z1 = ((double)b[far_i[2]] - r->o[2]) * r->inv[2];
    tn = x0 > y0 ? x0 : y0;
    tn = z0 > tn ? z0 : tn;
    tf = x1 < y1 ? x1 : y1;
    tf = z1 < tf ? z1 : tf;
    tn -= fabs(tn) * BOX_MARGIN;
    tf += fabs(tf) * BOX_MARGIN;
    *near = tn;
    return tn <= tf && tf >= t_lo && tn <= t_hi;
}

/* A hit counts only where its float t lies in the ray's interval through
 * the triangle's own box (widened as the nodes' are). That rejects the
 * meaningless hits that rounding can give a triangle far smaller than its
 * distance from the ray origin, and, since every node box holds its
 * triangles' boxes, no node around an accepted hit is ever skipped. */
static bool hit_in_triangle_box(const tbni_bvh_ray *r, const float v[3][3], float t)
{
    float lo[3], hi[3];
    double tn, tf;
    int k;
    for (k = 0; k < 3; k++) {
        float a = v[0][k], b = v[1][k], c = v[2][k];
        lo[k] = a < b ? a : b;
        hi[k] = a < b ? b : a;
        lo[k] = c < lo[k] ? c : lo[k];
        hi[k] = c > hi[k] ? c : hi[k];
    }
    if (!box_interval(r, lo, hi, &tn, &tf))
        return false;
    return tn <= (double)t && (double)t <= tf;
}

typedef struct stack_item {
    uint32_t node;
    double near;
} stack_item;

static int raycast_scalar(const tbni_bvh_view *view, const float origin[3], const float direction[3],
                          float t_min, float t_max, tbn_hit *hit)
{
    tbni_bvh_ray ray;
    stack_item stack[TBNI_BVH_MAX_DEPTH + 4];
    size_t sp = 0;
    uint32_t node = 0, best_id = UINT32_MAX;
    float best_t = t_max, best_b1 = 0.0f, best_b2 = 0.0f;
    double near;
    const tbni_bvh_node *nodes = view->nodes;

    unsigned near_i[3], far_i[3];
    int k;

    if (view->header.node_count == 0)
        return 0;
    tbni_bvh_ray_setup(origin, direction, &ray);
    for (k = 0; k < 3; k++) {
        near_i[k] = ray.inv[k] < 0.0 ? 3u + (unsigned)k : (unsigned)k;
        far_i[k] = ray.inv[k] < 0.0 ? (unsigned)k : 3u + (unsigned)k;
    }
    if (!box_hit(&ray, near_i, far_i, &nodes[0], (double)t_min, (double)t_max, &near))
        return 0;
    for (;;) {
        const tbni_bvh_node *n = &nodes[node];
        if (n->count == 0) {
            double near0, near1;
            bool h0 = box_hit(&ray, near_i, far_i, &nodes[n->first], (double)t_min, (double)best_t, &near0);
            bool h1 = box_hit(&ray, near_i, far_i, &nodes[n->first + 1], (double)t_min, (double)best_t, &near1);
            if (h0 && h1) {
                if (near0 <= near1) {
                    stack[sp].node = n->first + 1;
                    stack[sp++].near = near1;
                    node = n->first;
                } else {
                    stack[sp].node = n->first;
                    stack[sp++].near = near0;
                    node = n->first + 1;
                }
                continue;
            }
            if (h0 || h1) {
                node = h0 ? n->first : n->first + 1;
                continue;
            }
        } else {
            uint32_t i;
            for (i = n->first; i < n->first + n->count; i++) {
                const tbni_bvh_triangle *t = &view->triangles[i];
                float tt, b1, b2;
                if (!triangle_test(&ray, (const float(*)[3])t->v, &tt, &b1, &b2))
                    continue;
                if (!(tt >= t_min && tt <= best_t) || !isfinite(tt))
                    continue;
                if (tt == best_t && t->id >= best_id)
                    continue;
                if (!hit_in_triangle_box(&ray, (const float(*)[3])t->v, tt))
                    continue;
                best_t = tt;
                best_id = t->id;
                best_b1 = b1;
                best_b2 = b2;
            }
        }
        /* Pop the next node still in range. */
        for (;;) {
            if (sp == 0)
                goto done;
            sp--;
            if (stack[sp].near <= (double)best_t) {
                node = stack[sp].node;
                break;
            }
        }
    }
done:
    if (best_id == UINT32_MAX)
        return 0;
    hit->triangle = best_id;
    hit->t = best_t;
    hit->b1 = best_b1;
    hit->b2 = best_b2;
    return 1;
}

int tbni_bvh_raycast_at(tbni_level level, const void *bvh, const float origin[3], const float direction[3],
                        float t_min, float t_max, tbn_hit *hit)
{
    tbni_bvh_view view;
    float o[3], d[3];
    tbn_hit h;
    int r;
    (void)level; /* the scalar reference is the only kernel */
    /* A miss, as API users test the result for truth: no error value that
     * reads as a hit. */
    if (!bvh || !origin || !direction || !hit || !tbni_bvh_view_of(bvh, &view))
        return 0;
    tbni_getf(o, origin, 3);
    tbni_getf(d, direction, 3);
    if (!tbni_isfinite3(o) || !tbni_isfinite3(d) || (d[0] == 0.0f && d[1] == 0.0f && d[2] == 0.0f))
        return 0;
    if (isnan(t_min) || isnan(t_max) || !(t_min <= t_max))
        return 0;
    r = raycast_scalar(&view, o, d, t_min, t_max, &h);
    if (r == 1)
        memcpy(hit, &h, sizeof h);
    return r;
}

int tbn_bvh_raycast(const void *bvh, const float origin[3], const float direction[3], float t_min, float t_max,
                    tbn_hit *hit)
{
    return tbni_bvh_raycast_at(TBNI_LEVEL_BEST, bvh, origin, direction, t_min, t_max, hit);
}
