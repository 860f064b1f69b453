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

KFN_EXPORT int KNAME(tbni_bvh_raycast_kernel)(const tbni_bvh_query *q, tbn_hit *hit)
{
    const tbni_bvh_view *view = q->view;
    tbni_bvh_ray ray;
    tbni_bvh_stack stack;
    tbni_bvh_best best;
    kray kr;
    size_t sp = 0;
    uint32_t node = 0;
    unsigned k;
    uint64_t abs_bits = 0x7FFFFFFFFFFFFFFFull;
    double abs_mask;

    tbni_bvh_ray_init(q->origin, q->direction, &ray);
    memcpy(&abs_mask, &abs_bits, sizeof abs_mask);
    for (k = 0; k < 3; k++) {
        unsigned neg = ray.inv[k] < 0.0 ? 1u : 0u;
        kr.o[k] = D_SET1(ray.o[k]);
        kr.inv[k] = D_SET1(ray.inv[k]);
        kr.near_off[k] = TBNI_BVH_BOX(neg, k, 0u);
        kr.far_off[k] = TBNI_BVH_BOX(1u - neg, k, 0u);
    }
    kr.margin = D_SET1(TBNI_BVH_BOX_MARGIN);
    kr.abs_mask = D_SET1(abs_mask);
    tbni_bvh_best_init(&best, q->t_max);
    for (;;) {
        const tbni_bvh_node *n = &view->nodes[node];
        double near[4];
        unsigned c, mask = 0;
        if (ray.zero_axes == 0) {
            mask = node_hits(&kr, n, (double)q->t_min, (double)best.t, near);
        } else {
            for (c = 0; c < 4; c++)
                if (tbni_bvh_child_hit_slow(&ray, n, c, (double)q->t_min, (double)best.t, &near[c]))
                    mask |= 1u << c;
        }
        if (sp + 4 > TBNI_BVH_STACK)
            return 0; /* not a tree tbn_bvh_build made */
        if (mask)
            prefetch_children(view, n, mask);
        if (!tbni_bvh_advance(view, n, mask, near, &ray, q->t_min, leaf_hits, &stack, &sp, &best, &node))
            break;
    }
    return tbni_bvh_report(&best, hit);
}

#undef DW
