/*
 * Internals of the BVH module (lib/bvh.c), shared with its kernels
 * (lib/bvh_body.h), tests and bench: the layout of a built BVH in the
 * caller's memory, the ray-triangle test, and the test seam.
 *
 * Layout (tbn_bvh_size gives the bound):
 *   - a header of TBNI_BVH_HEADER bytes at the start of the caller's buffer,
 *     read and written with memcpy (the buffer may have any alignment);
 *   - up to 63 bytes of padding, so that the data start on a 64-byte
 *     boundary (the header records how many);
 *   - the triangles, 40 bytes each, leaf by leaf: the leaf whose first
 *     triangle is i (of count) takes bytes [40 i, 40 (i + count)) of the
 *     records, laid out by field: row q = 3 corner + axis (9 rows) holds that
 *     coordinate of the leaf's triangles, count floats as stored in the mesh
 *     (bit for bit), then a row of their indices in the mesh; so that a
 *     vector load takes one coordinate of several triangles;
 *   - TBNI_BVH_TAIL bytes of zeros, so that such a load may run past the
 *     last leaf, and zeros up to the next 64-byte boundary (at most 56
 *     bytes: the records and the tail are a multiple of 8);
 *   - node_count nodes of 128 bytes (two cache lines), the root first: each
 *     holds the boxes of up to 4 children side by side (structure of arrays,
 *     so that one vector operation does an axis of all four) and what each
 *     child is: an inner node, a leaf's range of records, or nothing.
 * The records come first so that the build writes them where its triangle
 * boxes were, and nothing moves once the node count is known.
 * Triangles with a NaN or Inf coordinate are not stored (no ray hits them),
 * so triangle_count may be less than the mesh's.
 */
#ifndef TBN_BVH_INTERNAL_H
#define TBN_BVH_INTERNAL_H

#include "internal.h"

#define TBNI_BVH_MAGIC 0x34564254u /* "TBV4" */
#define TBNI_BVH_HEADER 64u
/* Children of a node. */
#define TBNI_BVH_WIDTH 4u
/* Leaves hold at most this many triangles. */
#define TBNI_BVH_MAX_LEAF 16u
/* Below this depth of binary splits ranges are split by the surface area
 * heuristic; deeper ones (and those SAH cannot split) at the middle of their
 * triangle range, which bounds the depth by TBNI_BVH_SAH_DEPTH + 32 and the
 * build time by O(n log n). A node's children are one or two binary splits
 * below it, so the node depth has the same bound. */
#define TBNI_BVH_SAH_DEPTH 64u
#define TBNI_BVH_MAX_DEPTH (TBNI_BVH_SAH_DEPTH + 34u)
#define TBNI_BVH_BINS 16u
/* The largest mesh: triangle and node indices fit in 32 bits. */
#define TBNI_BVH_MAX_TRIANGLES 0x7FFFFFFFu
/* A traversal keeps at most 3 waiting children per level, plus the 4 of the
 * node just opened. */
#define TBNI_BVH_STACK (3u * TBNI_BVH_MAX_DEPTH + 8u)

typedef struct tbni_bvh_header {
    uint32_t magic;
    uint32_t data_offset;     /* bytes from the buffer's start to the first record */
    uint32_t node_count;
    uint32_t triangle_count;  /* records stored (finite triangles) */
    uint32_t mesh_triangles;  /* triangles of the mesh built from */
    uint32_t depth;           /* node levels below the root */
    uint64_t size;            /* tbn_bvh_size of the mesh */
    uint64_t nodes_offset;    /* bytes from the first record to the first node */
    float lo[3], hi[3];       /* the stored triangles' bounding box; lo > hi when there are none */
} tbni_bvh_header;

_Static_assert(sizeof(tbni_bvh_header) <= TBNI_BVH_HEADER, "tbni_bvh_header fits its space");

/* box[TBNI_BVH_BOX(side, axis, child)]: side 0 the low corner, 1 the high.
 * Child c is, by count[c]: 0, the inner node ref[c]; 1 to
 * TBNI_BVH_MAX_LEAF, a leaf over records [ref[c], ref[c] + count[c]);
 * TBNI_BVH_NONE, no child (the children used come first). An unused child
 * has the empty box (lo FLT_MAX, hi -FLT_MAX), which no ray meets: on an
 * axis the ray moves along, its entry is >= 0 and its exit <= 0, not both
 * 0, and the widening keeps their signs; on one it does not, no origin is
 * inside. */
#define TBNI_BVH_BOX(side, axis, child) (((side) * 3u + (axis)) * 4u + (child))
#define TBNI_BVH_NONE 0xFFFFFFFFu
typedef struct tbni_bvh_node {
    float box[24];
    uint32_t ref[4];
    uint32_t count[4];
} tbni_bvh_node;

_Static_assert(sizeof(tbni_bvh_node) == 128, "tbni_bvh_node layout");

/* Bytes a triangle takes in the records. */
#define TBNI_BVH_RECORD 40u
#define TBNI_BVH_TAIL 16u

/* A checked view of a built BVH; false when bvh holds none. */
typedef struct tbni_bvh_view {
    tbni_bvh_header header;
    const tbni_bvh_node *nodes;
    const float *records;     /* the leaf of first triangle i at records + 10 i */
    /* (nodes follow the records) */
} tbni_bvh_view;

bool tbni_bvh_view_of(const void *bvh, tbni_bvh_view *view);

/* The test seam: tbn_bvh_raycast with the node kernels of the highest level
 * at most `level` (TBNI_LEVEL_SCALAR: the reference). The ray is checked
 * (finite, non-zero direction, t_min <= t_max) as the public function does. */
int tbni_bvh_raycast_at(tbni_level level, const void *bvh, const float origin[3], const float direction[3],
                        float t_min, float t_max, tbn_hit *hit);

/* The watertight ray-triangle test of the module (Woop, Benthin and Wald,
 * JCGT 2013), in double precision on the float corners: 1 with the float t
 * and the barycentrics of corners 1 and 2 when the ray crosses the triangle
 * (either face; edges and corners included), else 0. The ray's permutation
 * and shear come from tbni_bvh_ray_setup. */
typedef struct tbni_bvh_ray {
    double o[3], d[3];
    double inv[3];            /* 1 / d per axis; 0 where d is 0 */
    int kx, ky, kz;           /* the axis of the largest |d| is kz */
    double sx, sy, sz;        /* the shear */
    unsigned zero_axes;       /* bit k: d[k] == 0 */
} tbni_bvh_ray;

void tbni_bvh_ray_setup(const float origin[3], const float direction[3], tbni_bvh_ray *ray);
int tbni_bvh_triangle_test(const tbni_bvh_ray *ray, const float v[3][3], float *t, float *b1, float *b2);

/* The node kernels: tbn_bvh_raycast on a checked view and a checked ray,
 * writing *hit on a hit. */
typedef struct tbni_bvh_query {
    const tbni_bvh_view *view;
    float origin[3], direction[3];
    float t_min, t_max;
} tbni_bvh_query;

typedef int (*tbni_bvh_kernel_fn)(const tbni_bvh_query *q, tbn_hit *hit);
/* Two queries at once: found[i] and hit[i] as the one-query kernel's. */
typedef void (*tbni_bvh_kernel2_fn)(const tbni_bvh_query q[2], tbn_hit hit[2], int found[2]);

/* The traversals of the highest level at most `level` that runs here. */
tbni_bvh_kernel_fn tbni_bvh_kernel_of(tbni_level level);
tbni_bvh_kernel2_fn tbni_bvh_kernel2_of(tbni_level level);

/* A ray on a view already checked: tbni_bvh_raycast_at without the BVH's
 * checks, through the kernel chosen once (tbni_bvh_kernel_of). The ray is
 * checked as there. */
int tbni_bvh_cast(const tbni_bvh_view *view, tbni_bvh_kernel_fn kernel, const float origin[3],
                  const float direction[3], float t_min, float t_max, tbn_hit *hit);

/* Two rays as tbni_bvh_cast casts them (same t_min and t_max), the kernel's
 * two walks interleaved: found[i] is ray i's result, hit[i] written where
 * it is 1. */
void tbni_bvh_cast2(const tbni_bvh_view *view, tbni_bvh_kernel_fn kernel, tbni_bvh_kernel2_fn kernel2,
                    const float origin[2][3], const float direction[2][3], float t_min, float t_max,
                    tbn_hit hit[2], int found[2]);

#define TBNI_BVH_KERNELS(isa)                                                                  \
    int tbni_bvh_raycast_kernel_##isa(const tbni_bvh_query *q, tbn_hit *hit);                  \
    void tbni_bvh_raycast2_kernel_##isa(const tbni_bvh_query q[2], tbn_hit hit[2], int found[2]);
#if defined(TBNI_SSE2)
TBNI_BVH_KERNELS(sse2)
#endif
#if defined(TBNI_AVX2)
TBNI_BVH_KERNELS(avx2)
#endif
#undef TBNI_BVH_KERNELS

/* ---- What the reference and the kernels share ---- */

static inline void tbni_bvh_ray_init(const float origin[3], const float direction[3], tbni_bvh_ray *ray)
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

/* The box margin, relative: far above the double rounding of the slab test
 * and of the triangle test's t, and above the float rounding of t. */
#define TBNI_BVH_BOX_MARGIN (1.0 / 1048576.0)

static TBNI_ALWAYS_INLINE int tbni_bvh_triangle_hit(const tbni_bvh_ray *ray, const float v[3][3], float *t_out, float *b1,
                                        float *b2)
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

/* The ray's interval through a box, each end widened by the margin; false
 * when a zero direction component leaves the ray outside the box's slab. */
static inline bool tbni_bvh_box_interval(const tbni_bvh_ray *r, const float lo[3], const float hi[3], double *tn_out,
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
    *tn_out = tn - fabs(tn) * TBNI_BVH_BOX_MARGIN;
    *tf_out = tf + fabs(tf) * TBNI_BVH_BOX_MARGIN;
    return true;
}

/* Child c of node n as a box: whether the ray meets it at some t in
 * [t_lo, t_hi], with its widened entry t in *near. The kernels compute the
 * same doubles by the same operations for rays with no zero direction
 * component, and call this for the others. */
static inline bool tbni_bvh_child_hit_slow(const tbni_bvh_ray *r, const tbni_bvh_node *n, unsigned c, double t_lo,
                                           double t_hi, double *near)
{
    float lo[3], hi[3];
    double tn, tf;
    unsigned k;
    for (k = 0; k < 3; k++) {
        lo[k] = n->box[TBNI_BVH_BOX(0u, k, c)];
        hi[k] = n->box[TBNI_BVH_BOX(1u, k, c)];
    }
    if (!tbni_bvh_box_interval(r, lo, hi, &tn, &tf) || tn > tf || tf < t_lo || tn > t_hi)
        return false;
    *near = tn;
    return true;
}

/* A hit counts only where its float t lies in the ray's interval through
 * the triangle's own box (widened as the nodes' are). That rejects the
 * meaningless hits that rounding can give a triangle far smaller than its
 * distance from the ray origin, and, since every node box holds its
 * triangles' boxes, no node around an accepted hit is ever skipped. */
static inline bool tbni_bvh_hit_in_triangle_box(const tbni_bvh_ray *r, const float v[3][3], float t)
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
    if (!tbni_bvh_box_interval(r, lo, hi, &tn, &tf))
        return false;
    return tn <= (double)t && (double)t <= tf;
}

/* The nearest accepted hit so far; id UINT32_MAX while there is none. */
typedef struct tbni_bvh_best {
    float t, b1, b2;
    uint32_t id;
} tbni_bvh_best;

/* Triangle i of the leaf at blk (of count): corners and index. */
static inline void tbni_bvh_record(const float *blk, uint32_t count, uint32_t i, float v[3][3], uint32_t *id)
{
    const float *p = blk + i;
    v[0][0] = p[0];
    v[0][1] = p[count];
    v[0][2] = p[2 * count];
    v[1][0] = p[3 * count];
    v[1][1] = p[4 * count];
    v[1][2] = p[5 * count];
    v[2][0] = p[6 * count];
    v[2][1] = p[7 * count];
    v[2][2] = p[8 * count];
    memcpy(id, p + 9 * count, sizeof *id);
}

/* One triangle against the ray. Which hit is kept depends only on the set
 * of triangles tried, not their order: the least float t in range, then the
 * least index. */
static TBNI_ALWAYS_INLINE void tbni_bvh_try(const tbni_bvh_ray *ray, const float *blk, uint32_t count, uint32_t i,
                                            float t_min, tbni_bvh_best *best)
{
    float v[3][3], tt, b1, b2;
    uint32_t id;
    tbni_bvh_record(blk, count, i, v, &id);
    if (!tbni_bvh_triangle_hit(ray, (const float(*)[3])v, &tt, &b1, &b2))
        return;
    if (!(tt >= t_min && tt <= best->t) || !isfinite(tt))
        return;
    if (tt == best->t && id >= best->id)
        return;
    if (!tbni_bvh_hit_in_triangle_box(ray, (const float(*)[3])v, tt))
        return;
    best->t = tt;
    best->id = id;
    best->b1 = b1;
    best->b2 = b2;
}

static inline void tbni_bvh_leaf(const tbni_bvh_ray *ray, const float *blk, uint32_t count, float t_min,
                                 tbni_bvh_best *best)
{
    uint32_t i;
    for (i = 0; i < count; i++)
        tbni_bvh_try(ray, blk, count, i, t_min, best);
}

/* The lowest bit set of a non-zero 4-bit mask, without branches. */
static const unsigned char tbni_lowest_bit4[16] = { 0, 0, 1, 0, 2, 0, 1, 0, 3, 0, 1, 0, 2, 0, 1, 0 };

/* The children waiting to be visited, with their widened entry t; one
 * array per field, so that each is written and read at its own width. */
typedef struct tbni_bvh_stack {
    double near[TBNI_BVH_STACK];
    uint32_t ref[TBNI_BVH_STACK], count[TBNI_BVH_STACK];
} tbni_bvh_stack;

/* Orders the children of mask (bit c: child c hit, entry near[c]; not
 * empty) by near, ties to the lower child, pushes all but the nearest so
 * that the nearer are popped first, and returns the nearest. */
static inline unsigned tbni_bvh_order(const tbni_bvh_node *n, unsigned mask, const double near[4], tbni_bvh_stack *s,
                                      size_t *sp)
{
    unsigned idx[4], m = 0, c, i;
    if ((mask & (mask - 1u)) == 0)
        return tbni_lowest_bit4[mask];
    for (c = 0; c < 4; c++) {
        if (!((mask >> c) & 1u))
            continue;
        i = m++;
        while (i > 0 && near[idx[i - 1]] > near[c]) {
            idx[i] = idx[i - 1];
            i--;
        }
        idx[i] = c;
    }
    for (i = m; i-- > 1;) {
        s->near[*sp] = near[idx[i]];
        s->ref[*sp] = n->ref[idx[i]];
        s->count[*sp] = n->count[idx[i]];
        (*sp)++;
    }
    return idx[0];
}

/* No hit yet, over [t_min, t_max]. */
static inline void tbni_bvh_best_init(tbni_bvh_best *best, float t_max)
{
    best->t = t_max;
    best->id = UINT32_MAX;
    best->b1 = best->b2 = 0.0f;
}

/* A leaf test: tbni_bvh_leaf, or a kernel's. */
typedef void (*tbni_bvh_leaf_fn)(const tbni_bvh_ray *ray, const float *blk, uint32_t count, float t_min,
                                 tbni_bvh_best *best);

/* The traversal's step after node n's boxes were tested (mask, near), shared
 * by the reference and the kernels: the nearest child hit is entered, or
 * tested with leaf when it is a leaf; then the waiting children are popped,
 * those out of range dropped and leaves tested, until an inner node is
 * reached (*node, true) or none is left (false). Always inlined, so that a
 * kernel's leaf test is called directly. */
static TBNI_ALWAYS_INLINE bool tbni_bvh_advance(const tbni_bvh_view *view, const tbni_bvh_node *n, unsigned mask,
                                                const double near[4], const tbni_bvh_ray *ray, float t_min,
                                                tbni_bvh_leaf_fn leaf, tbni_bvh_stack *stack, size_t *sp,
                                                tbni_bvh_best *best, uint32_t *node)
{
    if (mask) {
        unsigned c = tbni_bvh_order(n, mask, near, stack, sp);
        if (n->count[c] == 0) {
            *node = n->ref[c];
            return true;
        }
        leaf(ray, view->records + 10 * (size_t)n->ref[c], n->count[c], t_min, best);
    }
    for (;;) {
        if (*sp == 0)
            return false;
        (*sp)--;
        if (!(stack->near[*sp] <= (double)best->t))
            continue;
        if (stack->count[*sp] == 0) {
            *node = stack->ref[*sp];
            return true;
        }
        leaf(ray, view->records + 10 * (size_t)stack->ref[*sp], stack->count[*sp], t_min, best);
    }
}

/* The query's answer from the best hit: 1 and *hit, or 0. */
static inline int tbni_bvh_report(const tbni_bvh_best *best, tbn_hit *hit)
{
    if (best->id == UINT32_MAX)
        return 0;
    hit->triangle = best->id;
    hit->t = best->t;
    hit->b1 = best->b1;
    hit->b2 = best->b2;
    return 1;
}

#endif /* TBN_BVH_INTERNAL_H */
