/*
 * The BVH traversal kernel, written once over the SIMD vocabulary and
 * instantiated by lib/bvh_sse2.c and lib/bvh_avx2.c. It is the reference's
 * traversal (lib/bvh.c) with the four box tests of a node done together in
 * double lanes (W / 2 of them): the same operations, so the same entry t
 * (up to the sign of a zero, which no comparison sees) and the same verdict
 * for every child, hence the same visits and the same hit; and the hit
 * depends only on which triangles are tested anyway (tbni_bvh_try). The
 * leaves' edge functions are computed several triangles at a time the same
 * way. Rays with a zero direction component take the reference's box test,
 * whose slab rule for them needs a branch per axis.
 * Never compiled alone.
 */

#define DW (W / 2)

typedef struct kray {
    vd o[3], inv[3], margin, abs_mask;
    unsigned near_off[3], far_off[3];
} kray;

/* Bit c: the ray meets child c's box at some t in [t_lo, t_hi]; near[c] its
 * widened entry t (for the children hit). */
KFN unsigned node_hits(const kray *r, const tbni_bvh_node *n, double t_lo, double t_hi, double near[4])
{
    const vd lo = D_SET1(t_lo), hi = D_SET1(t_hi);
    unsigned mask = 0, h;
    for (h = 0; h < 4; h += DW) {
        vd x0 = D_MUL(D_SUB(D_LOAD_F(n->box + r->near_off[0] + h), r->o[0]), r->inv[0]);
        vd x1 = D_MUL(D_SUB(D_LOAD_F(n->box + r->far_off[0] + h), r->o[0]), r->inv[0]);
        vd y0 = D_MUL(D_SUB(D_LOAD_F(n->box + r->near_off[1] + h), r->o[1]), r->inv[1]);
        vd y1 = D_MUL(D_SUB(D_LOAD_F(n->box + r->far_off[1] + h), r->o[1]), r->inv[1]);
        vd z0 = D_MUL(D_SUB(D_LOAD_F(n->box + r->near_off[2] + h), r->o[2]), r->inv[2]);
        vd z1 = D_MUL(D_SUB(D_LOAD_F(n->box + r->far_off[2] + h), r->o[2]), r->inv[2]);
        /* max(a, b) is a > b ? a : b and min(a, b) a < b ? a : b, lane by
         * lane: the reference's values, its operands in another order
         * changing at most the sign of a zero. */
        vd tn = D_MAX(z0, D_MAX(x0, y0));
        vd tf = D_MIN(z1, D_MIN(x1, y1));
        vd ok;
        tn = D_SUB(tn, D_MUL(D_AND(tn, r->abs_mask), r->margin));
        tf = D_ADD(tf, D_MUL(D_AND(tf, r->abs_mask), r->margin));
        ok = D_AND(D_AND(D_CMPLE(tn, tf), D_CMPGE(tf, lo)), D_CMPLE(tn, hi));
        D_STOREU(near + h, tn);
        mask |= (unsigned)D_MOVEMASK(ok) << h;
    }
    return mask;
}

/* The leaf's triangles W / 2 at a time: the reference's edge functions
 * u, v, w, by the same operations in double lanes (so the same numbers),
 * and its sign test; the few that pass get the reference's whole test. */
KFN void leaf_hits(const tbni_bvh_ray *ray, const float *blk, uint32_t count, float t_min, tbni_bvh_best *best)
{
    const unsigned kx = (unsigned)ray->kx, ky = (unsigned)ray->ky, kz = (unsigned)ray->kz;
    const vd ox = D_SET1(ray->o[kx]), oy = D_SET1(ray->o[ky]), oz = D_SET1(ray->o[kz]);
    const vd sx = D_SET1(ray->sx), sy = D_SET1(ray->sy), zero = D_ZERO();
    uint32_t i;
    for (i = 0; i < count; i += DW) {
        const float *p = blk + i;
        vd az = D_SUB(D_LOAD_F(p + kz * count), oz);
        vd bz = D_SUB(D_LOAD_F(p + (3 + kz) * count), oz);
        vd cz = D_SUB(D_LOAD_F(p + (6 + kz) * count), oz);
        vd ax = D_SUB(D_SUB(D_LOAD_F(p + kx * count), ox), D_MUL(sx, az));
        vd ay = D_SUB(D_SUB(D_LOAD_F(p + ky * count), oy), D_MUL(sy, az));
        vd bx = D_SUB(D_SUB(D_LOAD_F(p + (3 + kx) * count), ox), D_MUL(sx, bz));
        vd by = D_SUB(D_SUB(D_LOAD_F(p + (3 + ky) * count), oy), D_MUL(sy, bz));
        vd cx = D_SUB(D_SUB(D_LOAD_F(p + (6 + kx) * count), ox), D_MUL(sx, cz));
        vd cy = D_SUB(D_SUB(D_LOAD_F(p + (6 + ky) * count), oy), D_MUL(sy, cz));
        vd u = D_SUB(D_MUL(cx, by), D_MUL(cy, bx));
        vd v = D_SUB(D_MUL(ax, cy), D_MUL(ay, cx));
        vd w = D_SUB(D_MUL(bx, ay), D_MUL(by, ax));
        vd neg = D_OR(D_OR(D_CMPLT(u, zero), D_CMPLT(v, zero)), D_CMPLT(w, zero));
        vd pos = D_OR(D_OR(D_CMPLT(zero, u), D_CMPLT(zero, v)), D_CMPLT(zero, w));
        unsigned n = count - i < DW ? (unsigned)(count - i) : DW, b;
        unsigned mask = (unsigned)D_MOVEMASK(D_ANDNOT(D_AND(neg, pos), D_CMPLE(zero, zero))) & ((1u << n) - 1u);
        while (mask) {
            b = tbni_lowest_bit4[mask];
            mask &= mask - 1u;
            tbni_bvh_try(ray, blk, count, i + b, t_min, best);
        }
    }
}

/* Starts fetching what the children of mask will need: every line of an
 * inner node, the first lines of a leaf; misses then overlap instead of
 * following each other down the tree. */
KFN void prefetch_children(const tbni_bvh_view *view, const tbni_bvh_node *n, unsigned mask)
{
    unsigned c;
    for (c = 0; c < 4; c++) {
        if (!((mask >> c) & 1u))
            continue;
        if (n->count[c] == 0) {
            const unsigned char *p = (const unsigned char *)(const void *)&view->nodes[n->ref[c]];
            V_PREFETCH(p);
            V_PREFETCH(p + 64);
        } else {
            const unsigned char *p = (const unsigned char *)(const void *)(view->records + 10 * (size_t)n->ref[c]);
            V_PREFETCH(p);
            V_PREFETCH(p + 64);
            if (n->count[c] > 3)
                V_PREFETCH(p + 128);
        }
    }
}

/* One ray's traversal, stepped a node at a time, so that two of them can
 * be interleaved: live is 1 while nodes are left, 0 once done, -1 when the
 * tree is not one tbn_bvh_build made. */
typedef struct kwalk {
    const tbni_bvh_query *q;
    tbni_bvh_ray ray;
    kray kr;
    tbni_bvh_best best;
    size_t sp;
    uint32_t node;
    int live;
    tbni_bvh_stack stack;
} kwalk;

KFN_LOOP void walk_init(kwalk *w, const tbni_bvh_query *q)
{
    uint64_t abs_bits = 0x7FFFFFFFFFFFFFFFull;
    double abs_mask;
    unsigned k;
    w->q = q;
    tbni_bvh_ray_init(q->origin, q->direction, &w->ray);
    memcpy(&abs_mask, &abs_bits, sizeof abs_mask);
    for (k = 0; k < 3; k++) {
        unsigned neg = w->ray.inv[k] < 0.0 ? 1u : 0u;
        w->kr.o[k] = D_SET1(w->ray.o[k]);
        w->kr.inv[k] = D_SET1(w->ray.inv[k]);
        w->kr.near_off[k] = TBNI_BVH_BOX(neg, k, 0u);
        w->kr.far_off[k] = TBNI_BVH_BOX(1u - neg, k, 0u);
    }
    w->kr.margin = D_SET1(TBNI_BVH_BOX_MARGIN);
    w->kr.abs_mask = D_SET1(abs_mask);
    tbni_bvh_best_init(&w->best, q->t_max);
    w->sp = 0;
    w->node = 0;
    w->live = 1;
}

/* The walk's current node: its boxes tested, then the next node found. */
KFN_LOOP void walk_step(kwalk *w)
{
    const tbni_bvh_view *view = w->q->view;
    const tbni_bvh_node *n = &view->nodes[w->node];
    double near[4];
    unsigned c, mask = 0;
    if (w->ray.zero_axes == 0) {
        mask = node_hits(&w->kr, n, (double)w->q->t_min, (double)w->best.t, near);
    } else {
        for (c = 0; c < 4; c++)
            if (tbni_bvh_child_hit_slow(&w->ray, n, c, (double)w->q->t_min, (double)w->best.t, &near[c]))
                mask |= 1u << c;
    }
    if (w->sp + 4 > TBNI_BVH_STACK) {
        w->live = -1;
        return;
    }
    if (mask)
        prefetch_children(view, n, mask);
    if (!tbni_bvh_advance(view, n, mask, near, &w->ray, w->q->t_min, leaf_hits, &w->stack, &w->sp, &w->best,
                          &w->node))
        w->live = 0;
}

KFN int walk_report(const kwalk *w, tbn_hit *hit)
{
    return w->live < 0 ? 0 : tbni_bvh_report(&w->best, hit);
}

KFN_EXPORT int KNAME(tbni_bvh_raycast_kernel)(const tbni_bvh_query *q, tbn_hit *hit)
{
    kwalk w;
    walk_init(&w, q);
    while (w.live > 0)
        walk_step(&w);
    return walk_report(&w, hit);
}

/* Two rays, their node steps interleaved: each step is a chain of
 * dependent loads and compares, and two independent chains keep the core
 * busy where one leaves it waiting. Each walk is the one-ray kernel's, so
 * each answer is the same. */
KFN_EXPORT void KNAME(tbni_bvh_raycast2_kernel)(const tbni_bvh_query q[2], tbn_hit hit[2], int found[2])
{
    kwalk w[2];
    walk_init(&w[0], &q[0]);
    walk_init(&w[1], &q[1]);
    while (w[0].live > 0 && w[1].live > 0) {
        walk_step(&w[0]);
        walk_step(&w[1]);
    }
    while (w[0].live > 0)
        walk_step(&w[0]);
    while (w[1].live > 0)
        walk_step(&w[1]);
    found[0] = walk_report(&w[0], &hit[0]);
    found[1] = walk_report(&w[1], &hit[1]);
}

#undef DW
