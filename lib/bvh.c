/*
 * Ray casting against a triangle mesh: a 4-wide BVH in the caller's memory,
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
 * a triangle the exact test hits is ever skipped; a double holds any float
 * difference exactly enough that the test needs no case for huge or tiny
 * boxes, which is also why the kernels keep it in double (4 lanes on AVX2).
 *
 * The answer is the least (float t, index) over every triangle accepted, so
 * the order in which nodes and triangles are visited changes only the time.
 */
#include "bvh_internal.h"

#include <float.h>

/* A node visit costs as much as this many triangle tests, in the SAH: the
 * kernels test a node's four boxes at once and a leaf's triangles several
 * at a time, and bigger leaves mean fewer nodes to fetch and build (with
 * leaves of up to 16, 8 timed faster than 1, 2 and 4 on a million-triangle
 * sphere, and as fast as 16). */
#define NODE_COST 8.0



/* ---- Layout ---- */

static size_t triangle_count_of(const tbn_mesh *mesh)
{
    return (mesh->indices ? mesh->index_count : mesh->vertex_count) / 3;
}

/* Every node but a root that is one leaf has at least two children, and
 * there are at most as many leaves as triangles: n - 1 nodes. */
static size_t max_nodes_for(size_t triangles)
{
    return triangles == 0 ? 0 : (triangles == 1 ? 1 : triangles - 1);
}

static size_t bvh_size_for(size_t triangles)
{
    size_t size, part;
    if (triangles > TBNI_BVH_MAX_TRIANGLES)
        return 0;
    size = TBNI_BVH_HEADER + 63 + TBNI_BVH_TAIL + 56;
    if (!tbni_size_mul(max_nodes_for(triangles), sizeof(tbni_bvh_node), &part) || !tbni_size_add(size, part, &size))
        return 0;
    if (!tbni_size_mul(triangles, TBNI_BVH_RECORD, &part) || !tbni_size_add(size, part, &size))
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
    view->records = (const float *)(const void *)data;
    view->nodes = (const tbni_bvh_node *)(const void *)(data + (size_t)view->header.nodes_offset);
    return true;
}

/* ---- Build ---- */

/* A triangle while the tree is built: its box (each corner with a fourth
 * lane, so that a box is two 4-float loads), its index in the mesh, and the
 * bin of the last binning (read back by the partition). The corners are
 * copied into the records once the order is final. */
typedef struct bref {
    float lo[3];
    uint32_t id;
    float hi[3];
    uint32_t bin;
} bref;

_Static_assert(sizeof(bref) == 32 && offsetof(bref, hi) == 16, "bref layout");

/* Records [begin, end), their box and the bounds of their centroids. */
typedef struct range {
    uint32_t begin, end, depth;
    float lo[3], hi[3];
    float clo[3], chi[3];
} range;

/* Four floats, for the boxes of the build; lane 3 is ignored. min(a, b) is
 * a < b ? a : b and max(a, b) a > b ? a : b, lane by lane, on every path,
 * so the boxes (and the tree) are the same bytes with or without SSE2. */
#if defined(TBNI_SSE2)
#include <emmintrin.h>
typedef __m128 b4;
static inline b4 b4_load(const float *p) { return _mm_loadu_ps(p); }
static inline void b4_store(float *p, b4 a) { _mm_storeu_ps(p, a); }
static inline b4 b4_set1(float x) { return _mm_set1_ps(x); }
static inline b4 b4_min(b4 a, b4 b) { return _mm_min_ps(a, b); }
static inline b4 b4_max(b4 a, b4 b) { return _mm_max_ps(a, b); }
/* 0.5 lo + 0.5 hi with lane 3 zero (it holds an index or a bin, which must
 * not reach the arithmetic as a float). */
static inline b4 b4_centroid(b4 lo, b4 hi)
{
    const b4 mask = _mm_castsi128_ps(_mm_set_epi32(0, -1, -1, -1)), half = _mm_set1_ps(0.5f);
    return _mm_add_ps(_mm_mul_ps(half, _mm_and_ps(lo, mask)), _mm_mul_ps(half, _mm_and_ps(hi, mask)));
}
#else
typedef struct b4 {
    float v[4];
} b4;
static inline b4 b4_load(const float *p)
{
    b4 r;
    memcpy(r.v, p, sizeof r.v);
    return r;
}
static inline void b4_store(float *p, b4 a) { memcpy(p, a.v, sizeof a.v); }
static inline b4 b4_set1(float x)
{
    b4 r;
    r.v[0] = r.v[1] = r.v[2] = r.v[3] = x;
    return r;
}
static inline b4 b4_min(b4 a, b4 b)
{
    int k;
    for (k = 0; k < 4; k++)
        a.v[k] = a.v[k] < b.v[k] ? a.v[k] : b.v[k];
    return a;
}
static inline b4 b4_max(b4 a, b4 b)
{
    int k;
    for (k = 0; k < 4; k++)
        a.v[k] = a.v[k] > b.v[k] ? a.v[k] : b.v[k];
    return a;
}
static inline b4 b4_centroid(b4 lo, b4 hi)
{
    b4 r;
    int k;
    for (k = 0; k < 3; k++)
        r.v[k] = 0.5f * lo.v[k] + 0.5f * hi.v[k];
    r.v[3] = 0.0f;
    return r;
}
#endif

/* Centroids in float, as halves summed: no overflow for any finite box. */
static inline float centroid(const bref *t, unsigned k)
{
    return 0.5f * t->lo[k] + 0.5f * t->hi[k];
}

static void box_empty(float lo[3], float hi[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        lo[k] = FLT_MAX;
        hi[k] = -FLT_MAX;
    }
}

static inline void box_grow(float lo[3], float hi[3], const float blo[3], const float bhi[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        lo[k] = blo[k] < lo[k] ? blo[k] : lo[k];
        hi[k] = bhi[k] > hi[k] ? bhi[k] : hi[k];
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

/* Boxes and centroid bounds of records [r->begin, r->end). */
static void range_bounds(const bref *tri, range *r)
{
    b4 lo = b4_set1(FLT_MAX), hi = b4_set1(-FLT_MAX), clo = lo, chi = hi;
    float t[4];
    uint32_t i;
    for (i = r->begin; i < r->end; i++) {
        b4 blo = b4_load(tri[i].lo), bhi = b4_load(tri[i].hi), c = b4_centroid(blo, bhi);
        lo = b4_min(blo, lo);
        hi = b4_max(bhi, hi);
        clo = b4_min(c, clo);
        chi = b4_max(c, chi);
    }
    b4_store(t, lo);
    memcpy(r->lo, t, sizeof r->lo);
    b4_store(t, hi);
    memcpy(r->hi, t, sizeof r->hi);
    b4_store(t, clo);
    memcpy(r->clo, t, sizeof r->clo);
    b4_store(t, chi);
    memcpy(r->chi, t, sizeof r->chi);
}

/* Splits r by binned SAH along its longest centroid axis, partitioning its
 * records in place: 1 with the halves, 0 when SAH keeps r a leaf, -1 when
 * binning cannot split it. */
static int sah_split(bref *tri, const range *r, range half[2])
{
    b4 blo[2 * TBNI_BVH_BINS], bhi[2 * TBNI_BVH_BINS], bclo[2 * TBNI_BVH_BINS], bchi[2 * TBNI_BVH_BINS];
    float lo[TBNI_BVH_BINS][4], hi[TBNI_BVH_BINS][4];
    double right_area[TBNI_BVH_BINS], best_cost = DBL_MAX, extent = -1.0, leaf_cost, area;
    uint32_t count_of[2 * TBNI_BVH_BINS], right_count[TBNI_BVH_BINS], count = r->end - r->begin, i, j, left_n, right_n;
    float rlo[3], rhi[3], llo[3], lhi[3], cmin, scale, last;
    unsigned best = 0, k, axis = 0, nb, s, sets;
    for (k = 0; k < 3; k++)
        if ((double)r->chi[k] - (double)r->clo[k] > extent) {
            extent = (double)r->chi[k] - (double)r->clo[k];
            axis = k;
        }
    if (!(extent > 0.0))
        return -1;
    /* Fewer bins for small ranges, the most numerous, whose cost is that of
     * the bins more than of the triangles: as many as triangles up to 8 (at
     * least 4), 8 below 32, TBNI_BVH_BINS above. */
    nb = count < 4 ? 4u : (count <= 8 ? (unsigned)count : (count < 32 ? 8u : TBNI_BVH_BINS));
    sets = count < 64 ? 1u : 2u;
    cmin = r->clo[axis];
    /* Huge for a tiny extent (even Inf): the bins then just clamp. */
    scale = (float)((double)nb / extent);
    last = (float)(nb - 1);
    for (k = 0; k < sets * nb; k++) {
        blo[k] = bclo[k] = b4_set1(FLT_MAX);
        bhi[k] = bchi[k] = b4_set1(-FLT_MAX);
        count_of[k] = 0;
    }
    /* Two sets of bins for large ranges, for even and odd positions:
     * neighbours, often in one bin, then do not wait for each other's
     * update. */
    for (i = r->begin; i < r->end; i++) {
        bref *t = &tri[i];
        b4 tlo = b4_load(t->lo), thi = b4_load(t->hi), c = b4_centroid(tlo, thi);
        float x = (centroid(t, axis) - cmin) * scale;
        unsigned b;
        x = x < last ? x : last;
        x = x > 0.0f ? x : 0.0f; /* a min and a max, no branch */
        b = (unsigned)x;
        t->bin = b;
        b += (i & (sets - 1u)) * nb;
        count_of[b]++;
        blo[b] = b4_min(tlo, blo[b]);
        bhi[b] = b4_max(thi, bhi[b]);
        bclo[b] = b4_min(c, bclo[b]);
        bchi[b] = b4_max(c, bchi[b]);
    }
    for (k = 0; k < nb && sets == 2; k++) {
        count_of[k] += count_of[nb + k];
        blo[k] = b4_min(blo[nb + k], blo[k]);
        bhi[k] = b4_max(bhi[nb + k], bhi[k]);
        bclo[k] = b4_min(bclo[nb + k], bclo[k]);
        bchi[k] = b4_max(bchi[nb + k], bchi[k]);
    }
    for (k = 0; k < nb; k++) {
        b4_store(lo[k], blo[k]);
        b4_store(hi[k], bhi[k]);
    }
    /* right_count[k], right_area[k]: bins k + 1 and above. */
    box_empty(rlo, rhi);
    right_n = 0;
    right_count[nb - 1] = 0;
    right_area[nb - 1] = 0.0;
    for (k = nb - 1; k > 0; k--) {
        box_grow(rlo, rhi, lo[k], hi[k]);
        right_n += count_of[k];
        right_count[k - 1] = right_n;
        right_area[k - 1] = half_area(rlo, rhi);
    }
    box_empty(llo, lhi);
    left_n = 0;
    for (k = 0; k + 1 < nb; k++) {
        double cost;
        box_grow(llo, lhi, lo[k], hi[k]);
        left_n += count_of[k];
        if (left_n == 0 || right_count[k] == 0)
            continue;
        cost = half_area(llo, lhi) * (double)left_n + right_area[k] * (double)right_count[k];
        if (cost < best_cost) {
            best_cost = cost;
            best = k;
        }
    }
    if (best_cost == DBL_MAX)
        return -1;
    /* Costs relative to one triangle test. */
    area = half_area(r->lo, r->hi);
    leaf_cost = area * (double)count;
    if (count <= TBNI_BVH_MAX_LEAF && leaf_cost <= NODE_COST * area + best_cost)
        return 0;
    /* Bins <= best to the left, from both ends. */
    i = r->begin;
    j = r->end;
    for (;;) {
        while (i < j && tri[i].bin <= best)
            i++;
        while (i < j && tri[j - 1].bin > best)
            j--;
        if (i >= j)
            break;
        {
            bref t = tri[i];
            tri[i] = tri[j - 1];
            tri[j - 1] = t;
        }
        i++;
        j--;
    }
    half[0].begin = r->begin;
    half[0].end = i;
    half[1].begin = i;
    half[1].end = r->end;
    for (s = 0; s < 2; s++) {
        b4 hlo = b4_set1(FLT_MAX), hhi = b4_set1(-FLT_MAX), hclo = hlo, hchi = hhi;
        float t[4];
        unsigned k0 = s == 0 ? 0u : best + 1, k1 = s == 0 ? best + 1 : nb;
        for (k = k0; k < k1; k++) {
            if (count_of[k] == 0)
                continue;
            hlo = b4_min(blo[k], hlo);
            hhi = b4_max(bhi[k], hhi);
            hclo = b4_min(bclo[k], hclo);
            hchi = b4_max(bchi[k], hchi);
        }
        b4_store(t, hlo);
        memcpy(half[s].lo, t, sizeof half[s].lo);
        b4_store(t, hhi);
        memcpy(half[s].hi, t, sizeof half[s].hi);
        b4_store(t, hclo);
        memcpy(half[s].clo, t, sizeof half[s].clo);
        b4_store(t, hchi);
        memcpy(half[s].chi, t, sizeof half[s].chi);
        half[s].depth = r->depth + 1;
    }
    return 1;
}

/* Whether r is split (into half): by SAH while shallow enough, else, or
 * when SAH cannot, at the middle when r is too large for a leaf. */
static bool split_range(bref *tri, const range *r, range half[2])
{
    uint32_t count = r->end - r->begin;
    int s = -1;
    /* A leaf costs at most count triangle tests, which no split of these
     * beats: the one visit it adds costs NODE_COST. */
    if (count <= 1 || (double)count <= NODE_COST)
        return false;
    if (r->depth < TBNI_BVH_SAH_DEPTH)
        s = sah_split(tri, r, half);
    if (s == 1)
        return true;
    if (count <= TBNI_BVH_MAX_LEAF)
        return false;
    half[0].begin = r->begin;
    half[0].end = r->begin + count / 2;
    half[1].begin = half[0].end;
    half[1].end = r->end;
    half[0].depth = half[1].depth = r->depth + 1;
    range_bounds(tri, &half[0]);
    range_bounds(tri, &half[1]);
    return true;
}

/* A range decided: a leaf, or split into halves. */
typedef struct entry {
    range r;
    bool leaf;
    range half[2];
} entry;

/* A node made but not yet filled holds, in its own memory, the split of its
 * range into the two halves it starts from. */
typedef struct pending {
    range half[2];
} pending;

_Static_assert(sizeof(pending) <= sizeof(tbni_bvh_node), "pending fits in a node");

/* Marks the first triangle of a leaf (with its count) once no binning
 * will read the bin again. */
#define LEAF_START 0x80000000u

typedef struct build_item {
    uint32_t node, depth;
} build_item;

/* Fills node from the halves of its range: the halves are split again, the
 * largest first, until there are 4 children or all are leaves. Children
 * that are nodes are made (their splits parked in them) and pushed. */
static void fill_node(bref *tri, tbni_bvh_node *nodes, uint32_t node, const range half[2], size_t *node_count,
                      build_item *stack, size_t *sp, uint32_t depth)
{
    entry e[TBNI_BVH_WIDTH];
    tbni_bvh_node n;
    unsigned m = 2, c, k;
    for (c = 0; c < 2; c++) {
        e[c].r = half[c];
        e[c].leaf = !split_range(tri, &e[c].r, e[c].half);
    }
    while (m < TBNI_BVH_WIDTH) {
        double best_area = -1.0;
        unsigned best = TBNI_BVH_WIDTH;
        for (c = 0; c < m; c++) {
            double a;
            if (e[c].leaf)
                continue;
            a = half_area(e[c].r.lo, e[c].r.hi);
            if (a > best_area) {
                best_area = a;
                best = c;
            }
        }
        if (best == TBNI_BVH_WIDTH)
            break;
        for (c = m; c > best + 1; c--)
            e[c] = e[c - 1];
        e[best + 1].r = e[best].half[1];
        e[best].r = e[best].half[0];
        e[best].leaf = !split_range(tri, &e[best].r, e[best].half);
        e[best + 1].leaf = !split_range(tri, &e[best + 1].r, e[best + 1].half);
        m++;
    }
    memset(&n, 0, sizeof n);
    for (c = 0; c < TBNI_BVH_WIDTH; c++) {
        for (k = 0; k < 3; k++) {
            n.box[TBNI_BVH_BOX(0u, k, c)] = c < m ? e[c].r.lo[k] : FLT_MAX;
            n.box[TBNI_BVH_BOX(1u, k, c)] = c < m ? e[c].r.hi[k] : -FLT_MAX;
        }
        if (c >= m) {
            n.ref[c] = 0;
            n.count[c] = TBNI_BVH_NONE;
        } else if (e[c].leaf) {
            n.ref[c] = e[c].r.begin;
            n.count[c] = e[c].r.end - e[c].r.begin;
            tri[e[c].r.begin].bin = LEAF_START | n.count[c];
        } else {
            pending p;
            uint32_t child = (uint32_t)(*node_count)++;
            p.half[0] = e[c].half[0];
            p.half[1] = e[c].half[1];
            memcpy(&nodes[child], &p, sizeof p);
            n.ref[c] = child;
            n.count[c] = 0;
            stack[*sp].node = child;
            stack[(*sp)++].depth = depth + 1;
        }
    }
    memcpy(&nodes[node], &n, sizeof n);
}

tbn_status tbn_bvh_build(const tbn_mesh *mesh, void *bvh, size_t bvh_size)
{
    tbni_mesh m;
    tbni_bvh_header h;
    tbn_status status;
    unsigned char *base, *data;
    tbni_bvh_node *nodes;
    bref *tri;
    build_item stack[TBNI_BVH_STACK];
    size_t need, n, kept = 0, i, sp = 0, node_count = 0, nodes_offset;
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

    memset(&h, 0, sizeof h);
    box_empty(h.lo, h.hi);
    base = (unsigned char *)bvh;
    data = base + TBNI_BVH_HEADER;
    data += (64 - (uintptr_t)data % 64) % 64;
    /* The boxes first, where the records will be: 32 bytes a triangle where
     * a record takes 40. */
    tri = (bref *)(void *)data;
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
        r.bin = 0;
        tri[kept++] = r;
    }

    nodes_offset = (kept * TBNI_BVH_RECORD + TBNI_BVH_TAIL + 63) / 64 * 64;
    nodes = (tbni_bvh_node *)(void *)(data + nodes_offset);
    if (kept > 0) {
        range root, half[2];
        root.begin = 0;
        root.end = (uint32_t)kept;
        root.depth = 0;
        range_bounds(tri, &root);
        memcpy(h.lo, root.lo, sizeof h.lo);
        memcpy(h.hi, root.hi, sizeof h.hi);
        node_count = 1;
        if (split_range(tri, &root, half)) {
            fill_node(tri, nodes, 0, half, &node_count, stack, &sp, 0);
        } else {
            /* One leaf under the root. */
            tbni_bvh_node r;
            unsigned c, k;
            memset(&r, 0, sizeof r);
            for (c = 0; c < TBNI_BVH_WIDTH; c++) {
                for (k = 0; k < 3; k++) {
                    r.box[TBNI_BVH_BOX(0u, k, c)] = c == 0 ? root.lo[k] : FLT_MAX;
                    r.box[TBNI_BVH_BOX(1u, k, c)] = c == 0 ? root.hi[k] : -FLT_MAX;
                }
                r.ref[c] = 0;
                r.count[c] = c == 0 ? (uint32_t)kept : TBNI_BVH_NONE;
            }
            memcpy(&nodes[0], &r, sizeof r);
            tri[0].bin = LEAF_START | (uint32_t)kept;
        }
    }
    while (sp > 0) {
        build_item it = stack[--sp];
        pending p;
        memcpy(&p, &nodes[it.node], sizeof p);
        if (it.depth > depth)
            depth = it.depth;
        fill_node(tri, nodes, it.node, p.half, &node_count, stack, &sp, it.depth);
    }
    /* The records, leaf by leaf from the last down: the leaf of triangles
     * [f, e) takes bytes [40 f, 40 e), which hold only boxes of index f and
     * above (32 bytes each), read before it is written or of leaves already
     * written. */
    {
        unsigned char *records = (unsigned char *)(void *)tri;
        size_t e = kept;
        while (e > 0) {
            uint32_t ids[TBNI_BVH_MAX_LEAF], c, j, q;
            float blk[10 * TBNI_BVH_MAX_LEAF];
            size_t f = e - 1;
            while (!(tri[f].bin & LEAF_START))
                f--;
            c = (uint32_t)(e - f);
            for (j = 0; j < c; j++)
                ids[j] = tri[f + j].id;
#if defined(TBNI_SSE2)
            /* The indices of the next leaves down, whose order is not the
             * mesh's: their misses overlap this leaf's work. */
            if (m.indices)
                for (j = 1; j <= 16 && j <= f; j++)
                    _mm_prefetch((const char *)(const void *)m.indices + 12 * (size_t)tri[f - j].id, _MM_HINT_T0);
#endif
            for (j = 0; j < c; j++) {
                float v[3][3];
                for (q = 0; q < 3; q++)
                    tbni_load3(m.positions, m.positions_stride, tbni_corner_vertex(&m, 3 * (size_t)ids[j] + q), v[q]);
                for (q = 0; q < 9; q++)
                    blk[q * c + j] = v[q / 3][q % 3];
            }
            memcpy(blk + 9 * c, ids, c * sizeof ids[0]);
            memcpy(records + f * TBNI_BVH_RECORD, blk, c * TBNI_BVH_RECORD);
            e = f;
        }
        memset(records + kept * TBNI_BVH_RECORD, 0, nodes_offset - kept * TBNI_BVH_RECORD);
    }

    h.magic = TBNI_BVH_MAGIC;
    h.data_offset = (uint32_t)(data - base);
    h.node_count = (uint32_t)node_count;
    h.triangle_count = (uint32_t)kept;
    h.mesh_triangles = (uint32_t)n;
    h.depth = depth;
    h.size = (uint64_t)need;
    h.nodes_offset = (uint64_t)nodes_offset;
    memcpy(base, &h, sizeof h);
    return TBN_OK;
}

/* ---- Queries ---- */

void tbni_bvh_ray_setup(const float origin[3], const float direction[3], tbni_bvh_ray *ray)
{
    tbni_bvh_ray_init(origin, direction, ray);
}

int tbni_bvh_triangle_test(const tbni_bvh_ray *ray, const float v[3][3], float *t_out, float *b1, float *b2)
{
    return tbni_bvh_triangle_hit(ray, v, t_out, b1, b2);
}

/* The reference: each child's box by tbni_bvh_child_hit_slow. */
static int raycast_scalar(const tbni_bvh_query *q, tbn_hit *hit)
{
    const tbni_bvh_view *view = q->view;
    tbni_bvh_ray ray;
    tbni_bvh_stack stack;
    tbni_bvh_best best;
    size_t sp = 0;
    uint32_t node = 0;

    if (view->header.node_count == 0)
        return 0;
    tbni_bvh_ray_init(q->origin, q->direction, &ray);
    tbni_bvh_best_init(&best, q->t_max);
    for (;;) {
        const tbni_bvh_node *n = &view->nodes[node];
        double near[4];
        unsigned c, mask = 0;
        for (c = 0; c < TBNI_BVH_WIDTH; c++)
            if (tbni_bvh_child_hit_slow(&ray, n, c, (double)q->t_min, (double)best.t, &near[c]))
                mask |= 1u << c;
        if (sp + TBNI_BVH_WIDTH > TBNI_BVH_STACK)
            return 0; /* not a tree tbn_bvh_build made */
        if (!tbni_bvh_advance(view, n, mask, near, &ray, q->t_min, tbni_bvh_leaf, &stack, &sp, &best, &node))
            break;
    }
    return tbni_bvh_report(&best, hit);
}

/* The reference's two queries: one after the other. */
static void raycast2_scalar(const tbni_bvh_query q[2], tbn_hit hit[2], int found[2])
{
    found[0] = raycast_scalar(&q[0], &hit[0]);
    found[1] = raycast_scalar(&q[1], &hit[1]);
}

tbni_bvh_kernel_fn tbni_bvh_kernel_of(tbni_level level)
{
    switch (tbni_level_have(level)) {
#if defined(TBNI_AVX2)
    case TBNI_LEVEL_AVX512:
    case TBNI_LEVEL_AVX2: return tbni_bvh_raycast_kernel_avx2;
#endif
#if defined(TBNI_SSE2)
    case TBNI_LEVEL_SSE2: return tbni_bvh_raycast_kernel_sse2;
#endif
    default: return raycast_scalar;
    }
}

tbni_bvh_kernel2_fn tbni_bvh_kernel2_of(tbni_level level)
{
    switch (tbni_level_have(level)) {
#if defined(TBNI_AVX2)
    case TBNI_LEVEL_AVX512:
    case TBNI_LEVEL_AVX2: return tbni_bvh_raycast2_kernel_avx2;
#endif
#if defined(TBNI_SSE2)
    case TBNI_LEVEL_SSE2: return tbni_bvh_raycast2_kernel_sse2;
#endif
    default: return raycast2_scalar;
    }
}

/* The query of a ray on a checked view; false when the ray is not one
 * (a non-finite origin or direction, a zero direction, an empty or NaN
 * interval) or the tree is empty: a miss. */
static bool query_of(const tbni_bvh_view *view, const float origin[3], const float direction[3], float t_min,
                     float t_max, tbni_bvh_query *q)
{
    tbni_getf(q->origin, origin, 3);
    tbni_getf(q->direction, direction, 3);
    if (!tbni_isfinite3(q->origin) || !tbni_isfinite3(q->direction) ||
        (q->direction[0] == 0.0f && q->direction[1] == 0.0f && q->direction[2] == 0.0f))
        return false;
    if (isnan(t_min) || isnan(t_max) || !(t_min <= t_max))
        return false;
    if (view->header.node_count == 0)
        return false;
    q->view = view;
    q->t_min = t_min;
    q->t_max = t_max;
    return true;
}

int tbni_bvh_cast(const tbni_bvh_view *view, tbni_bvh_kernel_fn kernel, const float origin[3],
                  const float direction[3], float t_min, float t_max, tbn_hit *hit)
{
    tbni_bvh_query q;
    tbn_hit h;
    int r;
    if (!query_of(view, origin, direction, t_min, t_max, &q))
        return 0;
    r = kernel(&q, &h);
    if (r == 1)
        memcpy(hit, &h, sizeof h);
    return r;
}

void tbni_bvh_cast2(const tbni_bvh_view *view, tbni_bvh_kernel_fn kernel, tbni_bvh_kernel2_fn kernel2,
                    const float origin[2][3], const float direction[2][3], float t_min, float t_max,
                    tbn_hit hit[2], int found[2])
{
    tbni_bvh_query q[2];
    tbn_hit h[2];
    int i, ok[2];
    for (i = 0; i < 2; i++)
        ok[i] = query_of(view, origin[i], direction[i], t_min, t_max, &q[i]);
    if (ok[0] && ok[1]) {
        kernel2(q, h, found);
    } else {
        for (i = 0; i < 2; i++)
            found[i] = ok[i] ? kernel(&q[i], &h[i]) : 0;
    }
    for (i = 0; i < 2; i++)
        if (found[i] == 1)
            memcpy(&hit[i], &h[i], sizeof h[i]);
}

int tbni_bvh_raycast_at(tbni_level level, const void *bvh, const float origin[3], const float direction[3],
                        float t_min, float t_max, tbn_hit *hit)
{
    tbni_bvh_view view;
    /* A miss, as API users test the result for truth: no error value that
     * reads as a hit. */
    if (!bvh || !origin || !direction || !hit || !tbni_bvh_view_of(bvh, &view))
        return 0;
    return tbni_bvh_cast(&view, tbni_bvh_kernel_of(level), origin, direction, t_min, t_max, hit);
}

int tbn_bvh_raycast(const void *bvh, const float origin[3], const float direction[3], float t_min, float t_max,
                    tbn_hit *hit)
{
    return tbni_bvh_raycast_at(TBNI_LEVEL_BEST, bvh, origin, direction, t_min, t_max, hit);
}
