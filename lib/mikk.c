/*
 * MikkTSpace tangents: M. S. Mikkelsen, "Simulation of Wrinkled Surfaces
 * Revisited", MSc thesis, University of Copenhagen, 2008, as its reference
 * implementation mikktspace.c computes them with genTangSpaceDefault
 * (180-degree threshold, one tangent and sign per triangle corner).
 *
 * The stages are the reference's, reached with different data structures:
 *   1. weld corners whose position, normal and UV compare equal (a hash table
 *      instead of the reference's grid and recursive split);
 *   2. drop triangles with two equal positions ("degenerate"); give the rest
 *      their normalised first-order derivatives dP/ds, dP/dt (thesis eq. 18,
 *      19), their orientation (sign of the UV area) and the "group with any"
 *      mark when the UV area or a derivative vanishes;
 *   3. pair edges between triangles (per-vertex corner lists built by counting
 *      instead of the reference's sorted edge list; each vertex pair is
 *      settled in the list of its smaller vertex, in face order, which is the
 *      reference with its BuildNeighborsFast defect mended, as both ports on
 *      the npm registry agree);
 *   4. grow, around every welded vertex, the groups of triangles that are
 *      connected through paired edges and share an orientation: by the
 *      reference's walk in its seed order when a "group with any" triangle
 *      exists (it takes the orientation of the first group that reaches it),
 *      otherwise by a union-find inside each vertex's corner list, where the
 *      order cannot matter;
 *   5. per group, average the derivatives projected onto the vertex normal's
 *      plane, weighted by the corner angle in that plane, in ascending face
 *      order; split a group only where two projected derivatives are exactly
 *      opposite (the 180-degree threshold);
 *   6. give degenerate triangles' corners the result of the first good corner
 *      welded to them (a per-vertex table instead of the reference's O(N^2)
 *      search), or (1, 0, 0, -1).
 * Stage 2 and the per-corner part of 5 run as one pass of SIMD kernels
 * (lib/mikk_body.h). Every float operation is the reference's, in its
 * order and precision (no contraction into fused multiply-adds; the corner
 * angle is (float)acos((double)cos) from an exact-rounding polynomial), so
 * results agree bit for bit.
 */
#include "mikk_internal.h"

#include <float.h>

#define NONE UINT32_MAX

#if defined(__GNUC__) || defined(__clang__)
#define TBNI_MIKK_PREFETCH(p) __builtin_prefetch(p)
#else
#define TBNI_MIKK_PREFETCH(p) ((void)(p))
#endif

/* Largest corner or vertex count: indices and NONE must fit in uint32_t. */
#define MIKK_MAX_COUNT ((size_t)0xFFFFFFF0u)

#define TRI_ASSIGNED(k) (1u << (16 + (k)))

/* The reference's weld sorts corners into REF_CELLS cells along the longest
 * axis of the bounding box, then splits each cell recursively; one ref_vert a
 * corner holds what the split reads. The same region holds, while large fans
 * are paired, their edges keyed by vertex pair, and later the edge list of
 * the reference's sort: 64-bit words, key << 32 | edge (3 t + i: edge i of
 * triangle t, from corner i to the next). */
enum { REF_CELLS = 2048 };
typedef struct ref_vert {
    float p[3];
    uint32_t corner;
    uint32_t vertex; /* the corner's welded vertex (class) */
} ref_vert;

/* ---- Scratch layout ---- */

typedef struct mikk_layout {
    size_t vclass, table, tri, cf, fan_off, fan, stack, members, order, cells;
    size_t table_slots;
    size_t total;
} mikk_layout;

static bool layout_region(size_t *cursor, size_t count, size_t element, size_t *offset)
{
    size_t bytes, aligned;
    if (!tbni_size_mul(count, element, &bytes) || !tbni_size_add(*cursor, 63, &aligned))
        return false;
    aligned &= ~(size_t)63;
    *offset = aligned;
    return tbni_size_add(aligned, bytes, cursor);
}

static bool mikk_layout_compute(size_t vertex_count, size_t corner_count, mikk_layout *L)
{
    size_t triangles = corner_count / 3, cursor = 0;
    size_t slots = 16;
    if (vertex_count > MIKK_MAX_COUNT || corner_count > MIKK_MAX_COUNT)
        return false;
    /* The weld hashes every vertex, used by a corner or not, so the table
     * must have room for all of them (at most half full). Its 2 * slots >=
     * 4V words later hold the final run's first, last and cell_of (3V words;
     * build_fans, ref_final_run_paired). */
    while (slots < 2 * vertex_count)
        slots *= 2;
    L->table_slots = slots;
    if (!layout_region(&cursor, vertex_count, sizeof(uint32_t), &L->vclass) ||
        !layout_region(&cursor, slots, 2 * sizeof(uint32_t), &L->table) ||
        !layout_region(&cursor, triangles, sizeof(mikk_tri), &L->tri) ||
        !layout_region(&cursor, corner_count, 8 * sizeof(float), &L->cf) ||
        !layout_region(&cursor, vertex_count + 2, sizeof(uint32_t), &L->fan_off) ||
        !layout_region(&cursor, corner_count, sizeof(uint32_t), &L->fan) ||

        !layout_region(&cursor, triangles + 1, sizeof(uint32_t), &L->stack) ||
        !layout_region(&cursor, triangles, sizeof(uint32_t), &L->members) ||
        !layout_region(&cursor, corner_count, sizeof(ref_vert), &L->order) ||
        !layout_region(&cursor, REF_CELLS + 1, sizeof(uint32_t), &L->cells))
        return false;
    /* Slack to align the caller's pointer. */
    return tbni_size_add(cursor, 64, &L->total);
}

size_t tbn_mikk_scratch_size(const tbn_mesh *mesh)
{
    mikk_layout L;
    size_t corners;
    if (!mesh)
        return 0;
    corners = mesh->indices ? mesh->index_count : mesh->vertex_count;
    if (!mikk_layout_compute(mesh->vertex_count, corners, &L))
        return 0;
    return L.total;
}

/* ---- Float helpers with the reference's operation order ---- */

static inline bool not_zero(float x)
{
    return fabsf(x) > FLT_MIN;
}

static inline bool vnot_zero(const float v[3])
{
    return not_zero(v[0]) || not_zero(v[1]) || not_zero(v[2]);
}

static inline bool eq3(const float a[3], const float b[3])
{
    return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}

/* v scaled by 1 / |v| unless every component is within FLT_MIN of zero. */
static inline void normalize_if_nonzero(float v[3])
{
    if (vnot_zero(v)) {
        float k = 1.0f / sqrtf(tbni_dot3f(v, v));
        v[0] = k * v[0];
        v[1] = k * v[1];
        v[2] = k * v[2];
    }
}

/* v - (n . v) n: the projection onto the normal's plane. */
static inline void project(const float n[3], const float v[3], float out[3])
{
    float d = tbni_dot3f(n, v);
    out[0] = v[0] - d * n[0];
    out[1] = v[1] - d * n[1];
    out[2] = v[2] - d * n[2];
}

static inline void project_normalize(const float n[3], const float v[3], float out[3])
{
    project(n, v, out);
    normalize_if_nonzero(out);
}

float tbni_mikk_acos_libm(float x)
{
    return (float)acos((double)x);
}

static inline double asin_ratio(double z)
{
    double z2 = z * z, z4 = z2 * z2, z8 = z4 * z4;
    double q0 = (ASIN_C0 + ASIN_C1 * z) + (ASIN_C2 + ASIN_C3 * z) * z2;
    double q1 = (ASIN_C4 + ASIN_C5 * z) + (ASIN_C6 + ASIN_C7 * z) * z2;
    double q2 = (ASIN_C8 + ASIN_C9 * z) + (ASIN_C10 + ASIN_C11 * z) * z2;
    double q3 = ASIN_C12 + ASIN_C13 * z;
    return (q0 + q1 * z4) + (q2 + q3 * z4) * z8;
}

static inline double acos_double(double x)
{
    double a = fabs(x), r;
    if (a <= 0.5)
        return ACOS_HALF_PI - x * asin_ratio(x * x);
    /* acos |x| = 2 asin sqrt((1 - |x|) / 2); (1 - |x|) / 2 is exact. */
    {
        double z = (1.0 - a) * 0.5, s = sqrt(z);
        r = 2.0 * s * asin_ratio(z);
    }
    return x < 0 ? ACOS_PI - r : r;
}

float tbni_mikk_acos(float xf)
{
    double r = acos_double((double)xf);
    return acos_rounding_is_safe(r) ? (float)r : tbni_mikk_acos_libm(xf);
}

/* ---- Stage 1: weld ---- */

typedef struct mikk_ctx {
    tbni_mesh m;
    uint32_t *vclass, *table, *fan_off, *fan, *stack, *members, *cells;
    ref_vert *order;
    mikk_tri *tri;
    float *cf;
    size_t table_mask;
    float *out;
    unsigned seen;      /* the union of the triangles' flags */
    uint32_t run_bound; /* the final run's lower bound (build_fans) */
    bool run_edges;     /* whether there is a good triangle */
} mikk_ctx;

static inline void load_key(const mikk_ctx *x, size_t v, float key[8])
{
    tbni_load3(x->m.positions, x->m.positions_stride, v, key);
    tbni_load3(x->m.normals, x->m.normals_stride, v, key + 3);
    tbni_load2(x->m.texcoords, x->m.texcoords_stride, v, key + 6);
}

static inline uint32_t load_u32(const unsigned char *p)
{
    uint32_t u;
    memcpy(&u, p, sizeof u);
    return (u << 1) ? u : 0u; /* equal floats hash alike: -0 as +0 */
}

static inline uint64_t load_pair(const unsigned char *lo, const unsigned char *hi)
{
    return ((uint64_t)load_u32(hi) << 32) | load_u32(lo);
}

/* Hashes vertex v's attributes, read straight from the mesh as integers. */
static inline uint32_t hash_vertex(const mikk_ctx *x, size_t v)
{
    const unsigned char *p = tbni_element(x->m.positions, x->m.positions_stride, v);
    const unsigned char *n = tbni_element(x->m.normals, x->m.normals_stride, v);
    const unsigned char *t = tbni_element(x->m.texcoords, x->m.texcoords_stride, v);
    /* Independent products, so the chain is short; then one avalanche. */
    uint64_t h = load_pair(p, p + 4) * 0x9E3779B97F4A7C15ull + load_pair(p + 8, n) * 0xC2B2AE3D27D4EB4Full +
                 load_pair(n + 4, n + 8) * 0x165667B19E3779F9ull + load_pair(t, t + 4) * 0xD6E8FEB86659FD93ull;
    h ^= h >> 31;
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 29;
    return (uint32_t)h;
}

static inline bool key_equal(const float a[8], const float b[8])
{
    int k;
    for (k = 0; k < 8; k++)
        if (!(a[k] == b[k]))
            return false;
    return true;
}

/* Whether u and v's attributes are the same bits, not just equal floats (-0
 * and +0 compare equal). */
static bool same_bits(const mikk_ctx *x, size_t u, size_t v)
{
    return memcmp(tbni_element(x->m.positions, x->m.positions_stride, u),
                  tbni_element(x->m.positions, x->m.positions_stride, v), 12) == 0 &&
           memcmp(tbni_element(x->m.normals, x->m.normals_stride, u),
                  tbni_element(x->m.normals, x->m.normals_stride, v), 12) == 0 &&
           memcmp(tbni_element(x->m.texcoords, x->m.texcoords_stride, u),
                  tbni_element(x->m.texcoords, x->m.texcoords_stride, v), 8) == 0;
}

/* Inserts vertex v (hash h) or finds the earlier vertex equal to it. Returns
 * false when that vertex is equal but not bitwise the same. */
static bool weld_vertex(mikk_ctx *x, size_t v, uint32_t h)
{
    size_t mask = x->table_mask, slot = h & mask;
    float key[8];
    load_key(x, v, key);
    for (;;) {
        uint32_t *entry = x->table + 2 * slot;
        if (entry[0] == NONE) {
            entry[0] = (uint32_t)v;
            entry[1] = h;
            x->vclass[v] = (uint32_t)v;
            return true;
        }
        if (entry[1] == h) {
            float other[8];
            load_key(x, entry[0], other);
            if (key_equal(key, other)) {
                x->vclass[v] = entry[0];
                return same_bits(x, v, entry[0]);
            }
        }
        slot = (slot + 1) & mask;
    }
}

/* vclass[v] = a vertex whose attributes compare equal to v's; all of them
 * share it. Vertices are hashed in order (sequential reads; the table slots,
 * random accesses, are prefetched a few vertices ahead). The reference takes
 * a welded vertex's values from one of its corners, which matters only for
 * the sign of zeros: when equal vertices differ in bits, each class is moved
 * to the vertex of its first corner, so the result does not depend on how the
 * caller indexed the mesh. */
static void weld(mikk_ctx *x)
{
    enum { AHEAD = 16 };
    uint32_t ahead[AHEAD];
    size_t c, v, mask = x->table_mask, V = x->m.vertex_count, C = x->m.corner_count;
    bool bitwise = true;
    memset(x->table, 0xFF, (mask + 1) * 2 * sizeof(uint32_t));
    for (v = 0; v < V + AHEAD; v++) {
        if (v >= AHEAD)
            bitwise &= weld_vertex(x, v - AHEAD, ahead[(v - AHEAD) % AHEAD]);
        if (v < V) {
            uint32_t h = hash_vertex(x, v);
            ahead[v % AHEAD] = h;
            TBNI_MIKK_PREFETCH(x->table + 2 * (h & mask));
        }
    }
    if (!bitwise) {
        /* The corner lists are not built yet: borrow their offsets array. */
        uint32_t *first = x->fan_off;
        memset(first, 0xFF, V * sizeof(uint32_t));
        for (c = 0; c < C; c++) {
            size_t u = tbni_corner_vertex(&x->m, c);
            if (first[x->vclass[u]] == NONE)
                first[x->vclass[u]] = (uint32_t)u;
        }
        for (v = 0; v < V; v++)
            if (first[x->vclass[v]] != NONE)
                x->vclass[v] = first[x->vclass[v]];
    }
    for (c = 0; c < C; c += 3) {
        mikk_tri *r = x->tri + c / 3;
        int k;
        for (k = 0; k < 3; k++) {
            r->w[k] = x->vclass[tbni_corner_vertex(&x->m, c + (size_t)k)];
            r->nb[k] = NONE;
        }
    }
}

/* ---- Stage 2: triangle derivatives and corner frames ---- */

static inline void position(const mikk_ctx *x, uint32_t v, float p[3])
{
    tbni_load3(x->m.positions, x->m.positions_stride, v, p);
}

static inline void normal(const mikk_ctx *x, uint32_t v, float n[3])
{
    tbni_load3(x->m.normals, x->m.normals_stride, v, n);
}

static inline void texcoord(const mikk_ctx *x, uint32_t v, float t[2])
{
    tbni_load2(x->m.texcoords, x->m.texcoords_stride, v, t);
}

/* One triangle's stage 2, the scalar reference of the SIMD kernels: its
 * flags, and for each corner c of a good triangle the corner frame
 * cf[8c .. 8c + 7] = dP/ds and dP/dt projected onto the plane of c's welded
 * normal and normalised, then the corner angle in that plane. Everything
 * here depends on the triangle and its welded vertices only, not on groups,
 * so it runs as one sequential pass. */
static void triangle_scalar(mikk_ctx *x, size_t t)
{
    const uint32_t *w = x->tri[t].w;
    float p[3][3], uv[3][2], d1[3], d2[3], os[3], ot[3], ds[3] = { 0, 0, 0 }, dt[3] = { 0, 0, 0 }, area;
    unsigned flags;
    int k;
    for (k = 0; k < 3; k++)
        position(x, w[k], p[k]);
    if (eq3(p[0], p[1]) || eq3(p[0], p[2]) || eq3(p[1], p[2])) {
        x->tri[t].flags = TRI_DEGENERATE;
        return;
    }
    for (k = 0; k < 3; k++)
        texcoord(x, w[k], uv[k]);
    {
        float t21x = uv[1][0] - uv[0][0], t21y = uv[1][1] - uv[0][1];
        float t31x = uv[2][0] - uv[0][0], t31y = uv[2][1] - uv[0][1];
        for (k = 0; k < 3; k++) {
            d1[k] = p[1][k] - p[0][k];
            d2[k] = p[2][k] - p[0][k];
        }
        area = t21x * t31y - t21y * t31x;
        for (k = 0; k < 3; k++) {
            os[k] = t31y * d1[k] - t21y * d2[k];       /* thesis eq. 18 */
            ot[k] = -t31x * d1[k] + t21x * d2[k];      /* thesis eq. 19 */
        }
    }
    flags = TRI_ANY | (area > 0 ? TRI_PRESERVING : 0u);
    if (not_zero(area)) {
        float abs_area = fabsf(area);
        float len_s = sqrtf(tbni_dot3f(os, os)), len_t = sqrtf(tbni_dot3f(ot, ot));
        float sign = (flags & TRI_PRESERVING) ? 1.0f : -1.0f;
        if (not_zero(len_s)) {
            float k_s = sign / len_s;
            for (k = 0; k < 3; k++)
                ds[k] = k_s * os[k];
        }
        if (not_zero(len_t)) {
            float k_t = sign / len_t;
            for (k = 0; k < 3; k++)
                dt[k] = k_t * ot[k];
        }
        if (not_zero(len_s / abs_area) && not_zero(len_t / abs_area))
            flags &= ~(unsigned)TRI_ANY;
    }
    x->tri[t].flags = flags;
    for (k = 0; k < 3; k++) {
        float *f = x->cf + 8 * (3 * t + (size_t)k), n[3], e1[3], e2[3], v1[3], v2[3], cosine;
        const float *here = p[k], *before = p[(k + 2) % 3], *after = p[(k + 1) % 3];
        int j;
        normal(x, w[k], n);
        project_normalize(n, ds, f);
        project(n, dt, f + 3); /* normalised only where a split is tested */
        for (j = 0; j < 3; j++) {
            e1[j] = before[j] - here[j];
            e2[j] = after[j] - here[j];
        }
        project_normalize(n, e1, v1);
        project_normalize(n, e2, v2);
        cosine = tbni_dot3f(v1, v2);
        cosine = cosine > 1.0f ? 1.0f : (cosine < -1.0f ? -1.0f : cosine);
        f[6] = tbni_mikk_acos(cosine);
        f[7] = (flags & TRI_ANY) ? 1.0f : 0.0f;
    }
}

/* Stage 2 over every triangle, with the widest kernel `level` allows. */
static void triangle_pass(mikk_ctx *x, tbni_level level)
{
    size_t t = 0, T = x->m.triangle_count;
    const tbni_level have = tbni_level_have(level);
#if defined(TBNI_AVX2)
    if (have >= TBNI_LEVEL_AVX2)
        t = tbni_mikk_triangles_avx2(&x->m, x->tri, x->cf, t, T);
#endif
#if defined(TBNI_SSE2)
    if (have >= TBNI_LEVEL_SSE2)
        t = tbni_mikk_triangles_sse2(&x->m, x->tri, x->cf, t, T);
#endif
    (void)have;
    for (; t < T; t++)
        triangle_scalar(x, t);
}

/* ---- Stage 3: edge pairing ---- */

/* fan(v) = fan[fan_off[v] .. fan_off[v + 1]): the corners of good triangles
 * welded to v, in ascending order (a counting sort, one pass each way).
 * Returns the union of the triangles' flags. Its pass over the triangles
 * also finds, for the final run (ref_final_run_paired), each class's first
 * and last corner (in the region `table`, unused after the weld) and the
 * largest of the edges' smaller first corners: a triangle's ends' first
 * corners are known once the triangle is seen. */
static unsigned build_fans(mikk_ctx *x)
{
    size_t t, v, V = x->m.vertex_count;
    uint32_t *off = x->fan_off, *first = x->table, *last = first + V, bound = 0;
    unsigned seen = 0;
    bool edges = false;
    memset(off, 0, (V + 2) * sizeof(uint32_t));
    memset(first, 0xFF, V * sizeof(uint32_t));
    for (t = 0; t < x->m.triangle_count; t++) {
        const mikk_tri *r = x->tri + t;
        int k;
        seen |= r->flags;
        for (k = 0; k < 3; k++) {
            uint32_t c = (uint32_t)(3 * t + (size_t)k);
            if (first[r->w[k]] == NONE)
                first[r->w[k]] = c;
            last[r->w[k]] = c;
        }
        if (r->flags & TRI_DEGENERATE)
            continue;
        for (k = 0; k < 3; k++) {
            uint32_t a = first[r->w[k]], b = first[r->w[k == 2 ? 0 : k + 1]], low = a < b ? a : b;
            if (low > bound)
                bound = low;
            off[r->w[k] + 2]++;
        }
        edges = true;
    }
    x->seen = seen;
    x->run_bound = bound;
    x->run_edges = edges;
    for (v = 2; v < V + 2; v++)
        off[v] += off[v - 1];
    for (t = 0; t < x->m.triangle_count; t++) {
        int k;
        if (x->tri[t].flags & TRI_DEGENERATE)
            continue;
        for (k = 0; k < 3; k++)
            x->fan[off[x->tri[t].w[k] + 1]++] = (uint32_t)(3 * t + (size_t)k);
    }
    return seen;
}

static inline uint32_t next_corner(uint32_t c)
{
    return c % 3 == 2 ? c - 2 : c + 1;
}

static inline uint32_t prev_corner(uint32_t c)
{
    return c % 3 == 0 ? c + 2 : c - 1;
}

/* First entry of fan[begin, end) after corner c's triangle. */
static inline uint32_t fan_after(const uint32_t *fan, uint32_t begin, uint32_t end, uint32_t triangle)
{
    uint32_t limit = 3 * triangle + 2;
    while (end - begin > 8) {
        uint32_t mid = begin + (end - begin) / 2;
        if (fan[mid] <= limit)
            begin = mid + 1;
        else
            end = mid;
    }
    while (begin < end && fan[begin] <= limit)
        begin++;
    return begin;
}

/* nb[k] of a triangle = the triangle across the edge from corner k to the
 * next. Edges are taken in face order; each unpaired one pairs with the first
 * later unpaired edge that runs between the same welded vertices the other
 * way. Pairs of different vertex pairs never interact, so each vertex pair
 * {a, b}, a < b, is settled in the fan of a, where its edges appear in face
 * order. */

/* Pairs a run of edges that join the same two welded vertices, listed in the
 * order the reference's pairing loop meets them: each edge not yet paired
 * takes the first later unpaired edge that runs the other way. At most one
 * direction has edges waiting at a time, and they are taken first come,
 * first served, so a queue kept in the part of the run already passed gives
 * the same pairs in linear time, however many triangles share the edge.
 * run[j] holds an edge 3 t + i in its low 32 bits; the edge runs "out" when
 * it starts at vertex `from`. */
static void pair_run(mikk_tri *tri, uint64_t *run, size_t n, uint32_t from)
{
    size_t head = 0, tail = 0, j;
    bool waiting_out = false;
    for (j = 0; j < n; j++) {
        uint32_t e = (uint32_t)run[j], t = e / 3, i = e % 3;
        bool out = tri[t].w[i] == from;
        if (head < tail && waiting_out != out) {
            uint32_t q = (uint32_t)run[head++];
            tri[t].nb[i] = q / 3;
            tri[q / 3].nb[q % 3] = t;
        } else {
            if (head == tail)
                head = tail = 0;
            waiting_out = out;
            run[tail++] = e;
        }
    }
}

/* A fan too large for the local search: its edges toward larger vertices,
 * grouped by the other vertex with a counting sort that keeps face order
 * (a triangle has one edge per vertex pair), each group paired as one run.
 * count (vclass, all zero between calls) counts per vertex; a fan holds at
 * most one corner per triangle, so its 2k edges, their grouped copy and the
 * list of distinct vertices fit in the order region. */
static void pair_large_fan(mikk_ctx *x, uint32_t v, const uint32_t *f, size_t k)
{
    mikk_tri *tri = x->tri;
    uint64_t *edges = (uint64_t *)(void *)x->order, *grouped = edges + 2 * k;
    uint32_t *count = x->vclass, *seen = (uint32_t *)(void *)(grouped + 2 * k);
    size_t n = 0, distinct = 0, i, begin;
    uint32_t running = 0;
    for (i = 0; i < k; i++) {
        uint32_t t = f[i] / 3, j = f[i] % 3, in = j == 0 ? 2 : j - 1;
        uint32_t next = tri[t].w[j == 2 ? 0 : j + 1], prev = tri[t].w[in];
        if (next > v) {
            edges[n++] = (uint64_t)next << 32 | (3 * t + j);
            if (count[next]++ == 0)
                seen[distinct++] = next;
        }
        if (prev > v) {
            edges[n++] = (uint64_t)prev << 32 | (3 * t + in);
            if (count[prev]++ == 0)
                seen[distinct++] = prev;
        }
    }
    for (i = 0; i < distinct; i++) {
        uint32_t c = count[seen[i]];
        count[seen[i]] = running;
        running += c;
    }
    for (i = 0; i < n; i++)
        grouped[count[edges[i] >> 32]++] = edges[i];
    for (i = 0, begin = 0; i < distinct; i++) {
        size_t end = count[seen[i]];
        pair_run(tri, grouped + begin, end - begin, v);
        count[seen[i]] = 0;
        begin = end;
    }
}

enum { FAN_LOCAL = 64 };

/* In a fan of k corners: pairs edge my_edge of entry i's triangle, which runs
 * to (or from) vertex target, with the first later entry q whose edge
 * their_edge[q] runs the other way (their_vertex[q] == target), both unpaired. */
static void pair_forward(mikk_tri *tri, const uint32_t *t_of, unsigned i, unsigned k, unsigned my_edge, uint32_t target,
                         const uint32_t *their_vertex, const unsigned char *their_edge)
{
    mikk_tri *r = tri + t_of[i];
    unsigned q;
    if (r->nb[my_edge] != NONE)
        return;
    for (q = i + 1; q < k; q++) {
        mikk_tri *o = tri + t_of[q];
        if (their_vertex[q] == target && o->nb[their_edge[q]] == NONE) {
            r->nb[my_edge] = t_of[q];
            o->nb[their_edge[q]] = t_of[i];
            return;
        }
    }
}

static void pair_edges(mikk_ctx *x)
{
    const uint32_t *off = x->fan_off, *fan = x->fan;
    mikk_tri *tri = x->tri;
    size_t v;
    memset(x->vclass, 0, x->m.vertex_count * sizeof(uint32_t));
    for (v = 0; v < x->m.vertex_count; v++) {
        uint32_t t_of[FAN_LOCAL], next[FAN_LOCAL], prev[FAN_LOCAL];
        unsigned char out_edge[FAN_LOCAL], in_edge[FAN_LOCAL];
        const uint32_t *f = fan + off[v];
        unsigned k = off[v + 1] - off[v], i;
        if (k > FAN_LOCAL) {
            pair_large_fan(x, (uint32_t)v, f, k);
            continue;
        }
        for (i = 0; i < k; i++) {
            uint32_t c = f[i], j = c % 3;
            t_of[i] = c / 3;
            out_edge[i] = (unsigned char)j;                  /* corner -> next */
            in_edge[i] = (unsigned char)(j == 0 ? 2 : j - 1); /* prev -> corner */
            next[i] = tri[t_of[i]].w[j == 2 ? 0 : j + 1];
            prev[i] = tri[t_of[i]].w[in_edge[i]];
        }
        for (i = 0; i < k; i++) {
            if (next[i] > v)
                pair_forward(tri, t_of, i, k, out_edge[i], next[i], prev, in_edge);
            if (prev[i] > v)
                pair_forward(tri, t_of, i, k, in_edge[i], prev[i], next, out_edge);
        }
    }
}

/* Insertion sort for short arrays, heapsort beyond: O(n log n) at worst. */
static void sort_u32(uint32_t *a, size_t n)
{
    size_t i;
    if (n <= 32) {
        for (i = 1; i < n; i++) {
            uint32_t v = a[i];
            size_t j = i;
            while (j > 0 && a[j - 1] > v) {
                a[j] = a[j - 1];
                j--;
            }
            a[j] = v;
        }
        return;
    }
    /* Heapsort: large fans are rare and must not cost O(n^2). */
    for (i = n / 2; i-- > 0;) {
        size_t r = i;
        for (;;) {
            size_t child = 2 * r + 1;
            uint32_t tmp;
            if (child >= n)
                break;
            if (child + 1 < n && a[child + 1] > a[child])
                child++;
            if (a[r] >= a[child])
                break;
            tmp = a[r]; a[r] = a[child]; a[child] = tmp;
            r = child;
        }
    }
    for (i = n; i-- > 1;) {
        uint32_t tmp = a[0];
        size_t r = 0;
        a[0] = a[i]; a[i] = tmp;
        for (;;) {
            size_t child = 2 * r + 1;
            if (child >= i)
                break;
            if (child + 1 < i && a[child + 1] > a[child])
                child++;
            if (a[r] >= a[child])
                break;
            tmp = a[r]; a[r] = a[child]; a[child] = tmp;
            r = child;
        }
    }
}

/* ---- Stage 3b: the reference's final run ----
 *
 * The reference pairs edges by sorting the list of (i0, i1, f) (i0 < i1 the
 * welded indices of the ends, f the face) by i0, then each run of equal i0 by
 * i1, then each run of equal (i0, i1) by f; but both sub-sorts sort a run only
 * when the next begins, so the final run (largest i0) keeps the order its
 * first sort, a quicksort with a fixed seed, left it in, and only its
 * stretches of equal i1 that are followed by another are sorted by f. Edges
 * pair only within one stretch, so there the reference may leave edges that
 * the face-order rule pairs unpaired. Everything else is sorted completely,
 * so any correct sort gives the same order there. Reproducing the final run
 * takes the reference's own welded indices: the corner (face * 4 + corner, in
 * the order of corner indices here) that its weld picks for each vertex, the
 * first of the vertex's corners in the order its split leaves them in. */

static inline void corner_position(const mikk_ctx *x, size_t c, float p[3])
{
    tbni_load3(x->m.positions, x->m.positions_stride, tbni_corner_vertex(&x->m, c), p);
}

/* The reference's FindGridCell; the cast of NaN (0 / 0 when the box is flat)
 * gives cell 0 on every platform the reference runs on once clamped. */
static inline size_t ref_cell(float lo, float hi, float v)
{
    float f = (float)REF_CELLS * ((v - lo) / (hi - lo));
    if (!(f >= 0.0f))
        return 0;
    return f < (float)REF_CELLS ? (size_t)f : REF_CELLS - 1;
}

/* A range [lo, hi] of one of the reference's recursive splits, with the seed
 * its quicksort hands to the range's calls. */
typedef struct ref_range {
    size_t lo, hi;
    uint32_t seed;
} ref_range;

enum { REF_STACK = 64 };

/* After a split of *r into [lo, ir] and [il, hi]: continues in *r with the
 * wanted part, or the smaller of the two when both are wanted while the
 * larger waits on the stack (so it holds at most log2(n) ranges); else pops
 * the next range. Returns false when nothing is left (or the stack is full,
 * which the halving rules out). */
static bool ref_next_range(ref_range *r, ref_range *stack, size_t *top, ptrdiff_t il, ptrdiff_t ir, bool left,
                           bool right)
{
    if (left && right) {
        ref_range *wait = stack + *top;
        if (*top == REF_STACK)
            return false;
        ++*top;
        *wait = *r;
        if ((size_t)ir - r->lo > r->hi - (size_t)il) {
            wait->hi = (size_t)ir;
            r->lo = (size_t)il;
        } else {
            wait->lo = (size_t)il;
            r->hi = (size_t)ir;
        }
        return true;
    }
    if (left) {
        r->hi = (size_t)ir;
        return true;
    }
    if (right) {
        r->lo = (size_t)il;
        return true;
    }
    if (*top == 0)
        return false;
    *r = stack[--*top];
    return true;
}

/* Entries of the split's lists at a time (a macro, so that a test build can
 * make every chunk boundary occur). */
#ifndef REF_SPLIT_CHUNK
#define REF_SPLIT_CHUNK 256
#endif

/* The reference's split of v[lo .. hi] at sep along axis ch, with its
 * swaps; returns where the part at or above sep begins. Its loop swaps the
 * first element from the left that is not below sep with the first from the
 * right that is, and so on while the one lies left of the other: that is,
 * the elements not below sep left of the split point with those below it
 * right of it, in order, pair by pair. Here they are listed a chunk at a
 * time without a branch on the data, which the reference's loop takes on
 * every element and no predictor foresees. */
static size_t ref_partition(ref_vert *v, size_t lo, size_t hi, int ch, float sep)
{
    uint32_t left[REF_SPLIT_CHUNK], right[REF_SPLIT_CHUNK];
    size_t i, split = lo, a = lo, b = hi + 1;
    for (i = lo; i <= hi; i++)
        split += v[i].p[ch] < sep;
    /* As many misplaced elements on each side, so the lists fill alike. */
    for (;;) {
        size_t nl = 0, nr = 0, j;
        for (; nl < REF_SPLIT_CHUNK && a < split; a++) {
            left[nl] = (uint32_t)a;
            nl += !(v[a].p[ch] < sep);
        }
        for (; nr < REF_SPLIT_CHUNK && b > split; b--) {
            right[nr] = (uint32_t)(b - 1);
            nr += v[b - 1].p[ch] < sep;
        }
        for (j = 0; j < nl && j < nr; j++) {
            ref_vert tmp = v[left[j]];
            v[left[j]] = v[right[j]];
            v[right[j]] = tmp;
        }
        if (a >= split && b <= split)
            return split;
    }
}

/* The reference's MergeVertsFast over one cell: split at the middle of the
 * bounding box's longest side, with its swaps, until a range's values along
 * that side no longer straddle the middle; there, each vertex's first corner
 * in range order becomes its index (vclass[class]). A range whose middle is
 * not finite is not welded. The larger part waits on the stack, so it holds
 * at most log2(n) ranges. */
static void ref_weld_cell(mikk_ctx *x, ref_vert *v, size_t n)
{
    ref_range stack[REF_STACK], r = { 0, n - 1, 0 };
    size_t top = 0;
    for (;;) {
        size_t lo = r.lo, hi = r.hi;
        ptrdiff_t il = 0, ir = 0;
        bool has_left = false, has_right = false;
        float mn[3], mx[3], sep;
        float mn0 = v[lo].p[0], mn1 = v[lo].p[1], mn2 = v[lo].p[2], mx0 = mn0, mx1 = mn1, mx2 = mn2;
        int ch = 0;
        size_t l;
        /* The reference's "if (min > p) min = p", as selects on registers. */
        for (l = lo + 1; l <= hi; l++) {
            float q0 = v[l].p[0], q1 = v[l].p[1], q2 = v[l].p[2];
            mn0 = q0 < mn0 ? q0 : mn0;
            mn1 = q1 < mn1 ? q1 : mn1;
            mn2 = q2 < mn2 ? q2 : mn2;
            mx0 = mx0 < q0 ? q0 : mx0;
            mx1 = mx1 < q1 ? q1 : mx1;
            mx2 = mx2 < q2 ? q2 : mx2;
        }
        mn[0] = mn0, mn[1] = mn1, mn[2] = mn2;
        mx[0] = mx0, mx[1] = mx1, mx[2] = mx2;
        if (mx[1] - mn[1] > mx[0] - mn[0] && mx[1] - mn[1] > mx[2] - mn[2])
            ch = 1;
        else if (mx[2] - mn[2] > mx[0] - mn[0])
            ch = 2;
        sep = 0.5f * (mx[ch] + mn[ch]);
        if (isfinite(sep) && (sep >= mx[ch] || sep <= mn[ch])) {
            for (l = lo; l <= hi; l++) {
                uint32_t *key = x->vclass + v[l].vertex;
                if (*key == NONE)
                    *key = v[l].corner;
            }
        } else if (isfinite(sep)) {
            il = (ptrdiff_t)ref_partition(v, lo, hi, ch, sep);
            ir = il - 1;
            has_left = (ptrdiff_t)lo < ir;
            has_right = il < (ptrdiff_t)hi;
        }
        if (!ref_next_range(&r, stack, &top, il, ir, has_left, has_right))
            return;
    }
}

/* The reference's first-level grid: the bounding box of every corner (with
 * its min/max update, which skips the max test when the min moved) and its
 * longest side. The box is taken over corner 0 and then each used class once
 * (first[class] != NONE): the members of a class compare equal, so only the
 * sign of a zero can differ, which neither the box's comparisons nor a cell
 * index sees, and a NaN counts only as corner 0's own, as in the reference. */
typedef struct ref_grid {
    float lo, hi;
    int ch;
} ref_grid;

static ref_grid ref_grid_of(const mikk_ctx *x, const uint32_t *first)
{
    float lo[3], hi[3], p[3];
    ref_grid g;
    size_t v;
    int k;
    corner_position(x, 0, lo);
    memcpy(hi, lo, sizeof hi);
    for (v = 0; v < x->m.vertex_count; v++) {
        if (first[v] == NONE)
            continue;
        position(x, (uint32_t)v, p);
        for (k = 0; k < 3; k++) {
            if (lo[k] > p[k])
                lo[k] = p[k];
            else if (hi[k] < p[k])
                hi[k] = p[k];
        }
    }
    g.ch = 0;
    if (hi[1] - lo[1] > hi[0] - lo[0] && hi[1] - lo[1] > hi[2] - lo[2])
        g.ch = 1;
    else if (hi[2] - lo[2] > hi[0] - lo[0])
        g.ch = 2;
    g.lo = lo[g.ch];
    g.hi = hi[g.ch];
    return g;
}

/* vclass[class] = the reference's welded index, as a corner index, for the
 * classes of the cells marked in `want` (cell_of[class] is a class's cell):
 * each such cell's corners, in corner order, split as the reference splits
 * them. A class whose cell holds one corner, or whose range was not welded,
 * keeps NONE, which stands for its first corner. */
static void ref_weld_cells(mikk_ctx *x, const uint32_t *cell_of, const unsigned char *want)
{
    size_t C = x->m.corner_count, V = x->m.vertex_count, c, i, v, n = 0, room = C / 5 * 4;
    uint32_t *cells = x->cells;
    /* The wanted corners, listed where their records will not reach while
     * they are at most 4/5 of all (a record is 5 words); else found again. */
    uint32_t *list = (uint32_t *)(void *)x->order + 4 * C;
    bool listed = false;
    memset(cells, 0, (REF_CELLS + 1) * sizeof(uint32_t));
    if (!(x->seen & TRI_DEGENERATE)) {
        /* Then the fans hold every corner: when the wanted cells hold few,
         * their classes' fans list them, sorted here into corner order. */
        const uint32_t *off = x->fan_off;
        for (v = 0; v < V; v++)
            if (off[v + 1] > off[v] && want[cell_of[v]])
                n += off[v + 1] - off[v];
        if (n <= C / 64) {
            n = 0;
            for (v = 0; v < V; v++)
                if (off[v + 1] > off[v] && want[cell_of[v]]) {
                    memcpy(list + n, x->fan + off[v], (off[v + 1] - off[v]) * sizeof(uint32_t));
                    n += off[v + 1] - off[v];
                }
            sort_u32(list, n);
            for (i = 0; i < n; i++)
                cells[cell_of[x->tri[list[i] / 3].w[list[i] % 3]] + 1]++;
            listed = true;
        }
    }
    if (!listed) {
        n = 0;
        for (c = 0; c < C; c++) {
            uint32_t cell = cell_of[x->tri[c / 3].w[c % 3]];
            if (want[cell]) {
                cells[cell + 1]++;
                if (n < room)
                    list[n] = (uint32_t)c;
                n++;
            }
        }
        listed = n <= room;
    }
    for (i = 1; i <= REF_CELLS; i++)
        cells[i] += cells[i - 1];
    for (i = 0, c = 0; listed ? i < n : c < C; i++, c++) {
        uint32_t corner = listed ? list[i] : (uint32_t)c, w = x->tri[corner / 3].w[corner % 3], cell = cell_of[w];
        ref_vert *r;
        if (!want[cell])
            continue;
        r = x->order + cells[cell]++;
        corner_position(x, corner, r->p);
        r->corner = corner;
        r->vertex = w;
    }
    /* cells[i] is now where cell i ends. */
    for (i = 0; i < REF_CELLS; i++) {
        size_t begin = i ? cells[i - 1] : 0;
        if (want[i] && cells[i] - begin >= 2)
            ref_weld_cell(x, x->order + begin, cells[i] - begin);
    }
}

/* The reference's welded index of a class: a corner of it, so between its
 * first and last corner. */
static inline uint32_t ref_key(const mikk_ctx *x, const uint32_t *first, uint32_t v)
{
    return x->vclass[v] != NONE ? x->vclass[v] : first[v];
}

/* Finds the reference's largest edge key (the larger of its ends' welded
 * indices is not part of it: the smaller end's) and whether the face-order
 * rule paired an edge of that key, welding as the reference does only the
 * cells that can decide it. A class's index lies between its first and last
 * corner, so an edge's key lies between the smaller of its ends' first
 * corners and the smaller of their last ones: edges whose upper bound is
 * below the largest lower bound cannot hold the largest key. In a mesh
 * whose triangles are in a coherent order, the others are few. The first
 * and last corners and the lower bound are build_fans'; adds each class's
 * cell (cell_of) to them in the region `table`, and leaves `want` the cells
 * welded. */
static bool ref_final_run_paired(mikk_ctx *x, unsigned char *want)
{
    const mikk_tri *tri = x->tri;
    size_t V = x->m.vertex_count, T = x->m.triangle_count, v, t, n = 0, j;
    uint32_t *first = x->table, *last = first + V, *cell_of = last + V, *candidates = x->members,
             bound = x->run_bound, largest = 0;
    bool any = false, paired = false;
    ref_grid g;
    int i;
    if (!x->run_edges)
        return false;
    memset(x->vclass, 0xFF, V * sizeof(uint32_t));
    g = ref_grid_of(x, first);
    for (v = 0; v < V; v++)
        if (first[v] != NONE) {
            float p[3];
            position(x, (uint32_t)v, p);
            cell_of[v] = (uint32_t)ref_cell(g.lo, g.hi, p[g.ch]);
        }
    /* The edges that can hold the largest key, listed while members (T
     * words) has room for them; else found again. */
    memset(want, 0, REF_CELLS);
    for (t = 0; t < T; t++)
        if (!(tri[t].flags & TRI_DEGENERATE))
            for (i = 0; i < 3; i++) {
                uint32_t wa = tri[t].w[i], wb = tri[t].w[i == 2 ? 0 : i + 1];
                if (last[wa] >= bound && last[wb] >= bound) {
                    want[cell_of[wa]] = want[cell_of[wb]] = 1;
                    if (n < T)
                        candidates[n] = (uint32_t)(3 * t + (size_t)i);
                    n++;
                }
            }
    ref_weld_cells(x, cell_of, want);
    /* Every edge that can hold the largest key now has its ends' indices. */
    any = false;
    for (j = 0; j < (n <= T ? n : 3 * T); j++) {
        uint32_t e = n <= T ? candidates[j] : (uint32_t)j, te = e / 3, ie = e % 3, wa, wb, a, b, low;
        if (tri[te].flags & TRI_DEGENERATE)
            continue;
        wa = tri[te].w[ie];
        wb = tri[te].w[ie == 2 ? 0 : ie + 1];
        if (last[wa] < bound || last[wb] < bound)
            continue;
        a = ref_key(x, first, wa);
        b = ref_key(x, first, wb);
        low = a < b ? a : b;
        if (!any || low > largest) {
            largest = low;
            paired = false;
        }
        any = true;
        if (low == largest)
            paired |= tri[te].nb[ie] != NONE;
    }
    return paired;
}

/* vclass[class] = the reference's welded index of every class, after
 * ref_final_run_paired welded the cells in `want`: the other cells, then
 * each class left NONE gets its first corner. */
static void ref_indices(mikk_ctx *x, unsigned char *want)
{
    size_t V = x->m.vertex_count, v, i;
    const uint32_t *first = x->table, *cell_of = first + 2 * V;
    for (i = 0; i < REF_CELLS; i++)
        want[i] = !want[i];
    ref_weld_cells(x, cell_of, want);
    for (v = 0; v < V; v++)
        if (x->vclass[v] == NONE)
            x->vclass[v] = first[v];
}

static inline uint32_t ref_next_seed(uint32_t seed)
{
    /* The reference rotates by seed & 31 with two shifts, one of them by 32
     * when that is 0, which its platforms execute as no shift: the seed. */
    uint32_t r = seed & 31, t = r ? (seed << r) | (seed >> (32 - r)) : seed;
    return seed + t + 3;
}

#define REF_SORT_SEED 39871946u

static inline uint32_t edge_key(uint64_t e)
{
    return (uint32_t)(e >> 32);
}

static bool holds_key(const uint64_t *a, size_t lo, size_t hi, uint32_t key)
{
    size_t i;
    for (i = lo; i <= hi; i++)
        if (edge_key(a[i]) == key)
            return true;
    return false;
}

/* The reference's QuickSortEdges on the key, followed only into the parts
 * that hold `largest` (the largest key): a quickselect-like walk, linear in
 * expectation. Both parts of a call get the seed the call moved to. Returns
 * false, with the order unfinished, when the walk outgrows its budget (an
 * input built against the reference's pivots would make it quadratic). */
static bool ref_sort_toward_largest(uint64_t *a, size_t n, uint32_t largest)
{
    ref_range stack[REF_STACK], r = { 0, n - 1, REF_SORT_SEED };
    size_t top = 0, spent = 0, budget = 64 * n + 65536;
    if (n < 2)
        return true;
    for (;;) {
        size_t lo = r.lo, hi = r.hi, count = hi - lo + 1;
        ptrdiff_t il = 0, ir = 0;
        bool has_left = false, has_right = false;
        if (count == 2) {
            if (edge_key(a[lo]) > edge_key(a[hi])) {
                uint64_t tmp = a[lo];
                a[lo] = a[hi];
                a[hi] = tmp;
            }
        } else {
            uint32_t pivot;
            il = (ptrdiff_t)lo;
            ir = (ptrdiff_t)hi;
            r.seed = ref_next_seed(r.seed);
            pivot = edge_key(a[lo + r.seed % (uint32_t)count]);
            do {
                while (edge_key(a[il]) < pivot)
                    ++il;
                while (edge_key(a[ir]) > pivot)
                    --ir;
                if (il <= ir) {
                    uint64_t tmp = a[il];
                    a[il] = a[ir];
                    a[ir] = tmp;
                    ++il;
                    --ir;
                }
            } while (il <= ir);
            spent += count;
            if (spent > budget)
                return false;
            /* A pivot below the largest key sends every copy of it right. */
            has_right = il < (ptrdiff_t)hi;
            has_left = (ptrdiff_t)lo < ir && pivot == largest && holds_key(a, lo, (size_t)ir, largest);
        }
        if (!ref_next_range(&r, stack, &top, il, ir, has_left, has_right))
            return top == 0;
    }
}

/* Re-pairs the final run's edges as the reference does. Nothing to do when
 * the face-order rule paired none of them: the reference pairs within the
 * same vertex pairs, in stretches of them. */
static void pair_final_run(mikk_ctx *x)
{
    mikk_tri *tri = x->tri;
    uint64_t *edges = (uint64_t *)(void *)x->order, *run;
    const uint32_t *key = x->vclass;
    size_t T = x->m.triangle_count, t, n = 0, m = 0, begin;
    uint32_t largest = 0;
    bool paired = false;
    unsigned char want[REF_CELLS];
    int i;
    if (!ref_final_run_paired(x, want))
        return;
    ref_indices(x, want);
    for (t = 0; t < T; t++)
        if (!(tri[t].flags & TRI_DEGENERATE))
            for (i = 0; i < 3; i++) {
                uint32_t a = key[tri[t].w[i]], b = key[tri[t].w[i == 2 ? 0 : i + 1]], low = a < b ? a : b;
                if (n == 0 || low > largest)
                    largest = low;
                n++;
            }
    if (n == 0)
        return;
    n = 0;
    for (t = 0; t < T; t++)
        if (!(tri[t].flags & TRI_DEGENERATE))
            for (i = 0; i < 3; i++) {
                uint32_t a = key[tri[t].w[i]], b = key[tri[t].w[i == 2 ? 0 : i + 1]], low = a < b ? a : b;
                edges[n++] = (uint64_t)low << 32 | (3 * t + (size_t)i);
                if (low == largest) {
                    m++;
                    paired |= tri[t].nb[i] != NONE;
                }
            }
    if (!paired || !ref_sort_toward_largest(edges, n, largest))
        return;
    run = edges + n - m;
    for (begin = 0; begin < m; begin++) {
        uint32_t e = (uint32_t)run[begin];
        tri[e / 3].nb[e % 3] = NONE;
    }
    for (begin = 0; begin < m;) {
        uint32_t e = (uint32_t)run[begin], t0 = e / 3, i0 = e % 3;
        uint32_t a = tri[t0].w[i0], b = tri[t0].w[i0 == 2 ? 0 : i0 + 1];
        uint32_t from = key[a] == largest ? a : b, to = from == a ? b : a;
        size_t end = begin + 1;
        for (; end < m; end++) {
            uint32_t f = (uint32_t)run[end], ta = tri[f / 3].w[f % 3], tb = tri[f / 3].w[f % 3 == 2 ? 0 : f % 3 + 1];
            if (ta != to && tb != to)
                break;
        }
        if (end < m) {
            /* A run holds at most one edge a triangle: members has room. */
            size_t j;
            for (j = begin; j < end; j++)
                x->members[j - begin] = (uint32_t)run[j];
            sort_u32(x->members, end - begin);
            for (j = begin; j < end; j++)
                run[j] = x->members[j - begin];
        }
        pair_run(tri, run + begin, end - begin, from);
        begin = end;
    }
}

/* ---- Stages 4 and 5: groups and their tangents ---- */

/* Sum of angle * projected dP/ds over the members with a usable derivative
 * (and, when `with` is given, compatible with it), in member order,
 * normalised; (1, 0, 0) if the result is not finite. */
static void weighted_tangent(const mikk_ctx *x, size_t k, const float *with, float out[3]);

/* The threshold of genTangSpaceDefault: (float)cos(180 degrees) = -1. Two
 * members stay together unless one of their projected derivatives' cosines
 * is at or below it. */
#define MIKK_THRESHOLD_COS (-1.0f)

/* a and b are corner frames: normalised dP/ds, then projected dP/dt, which
 * is normalised here with the reference's operations. */
static bool compatible(const float *a, const float *b)
{
    float ta[3], tb[3];
    memcpy(ta, a + 3, sizeof ta);
    memcpy(tb, b + 3, sizeof tb);
    normalize_if_nonzero(ta);
    normalize_if_nonzero(tb);
    return tbni_dot3f(a, b) > MIKK_THRESHOLD_COS && tbni_dot3f(ta, tb) > MIKK_THRESHOLD_COS;
}

/* Whether u and v (not normalised) are less than 89.4 degrees apart. */
static inline bool within_89_degrees(const float u[3], const float v[3])
{
    float d = tbni_dot3f(u, v);
    return d > 0.0f && d * d > 1e-4f * (tbni_dot3f(u, u) * tbni_dot3f(v, v));
}

/* The same, given u . u. */
static inline bool within_89_degrees_of(const float u[3], float uu, const float v[3])
{
    float d = tbni_dot3f(u, v);
    return d > 0.0f && d * d > 1e-4f * (uu * tbni_dot3f(v, v));
}

/* Normalises a sum of weighted derivatives; (1, 0, 0) if it is not finite,
 * which only input overflowing float arithmetic reaches (the reference then
 * answers NaN). */
static void finish_tangent(float acc[3])
{
    normalize_if_nonzero(acc);
    if (!tbni_isfinite3(acc)) {
        acc[0] = 1.0f;
        acc[1] = 0.0f;
        acc[2] = 0.0f;
    }
}

static void weighted_tangent(const mikk_ctx *x, size_t k, const float *with, float out[3])
{
    float acc[3] = { 0.0f, 0.0f, 0.0f };
    size_t j;
    for (j = 0; j < k; j++) {
        uint32_t c = x->members[j];
        const float *d = x->cf + 8 * (size_t)c;
        if (d[7] != 0.0f)
            continue;
        if (with && with != d && !compatible(with, d))
            continue;
        acc[0] = acc[0] + d[6] * d[0];
        acc[1] = acc[1] + d[6] * d[1];
        acc[2] = acc[2] + d[6] * d[2];
    }
    finish_tangent(acc);
    memcpy(out, acc, sizeof acc);
}

/* Cells of 1/256 along each axis for the search of opposite derivatives.
 * For vectors whose squared length is within 2^-20 of 1 (every vector that
 * was normalised in float), a float dot product at or below -1 means
 * |u + v| < 1.7e-3: v lies in the cell of -u or a neighbour along each axis. */
#define SPLIT_CELLS 256.0f
#define SPLIT_UNIT_SLACK (1.0f / 1048576.0f)

static inline uint32_t split_cell(const float v[3], float sign, int dx, int dy, int dz)
{
    uint32_t x = (uint32_t)((int)floorf(sign * v[0] * SPLIT_CELLS) + 512 + dx);
    uint32_t y = (uint32_t)((int)floorf(sign * v[1] * SPLIT_CELLS) + 512 + dy);
    uint32_t z = (uint32_t)((int)floorf(sign * v[2] * SPLIT_CELLS) + 512 + dz);
    return x << 20 | y << 10 | z;
}

static inline uint32_t split_slot(uint32_t cell, uint32_t mask)
{
    cell ^= cell >> 16;
    cell *= 0x85EBCA6Bu;
    cell ^= cell >> 13;
    cell *= 0xC2B2AE35u;
    cell ^= cell >> 16;
    return cell & mask;
}

static inline bool near_unit(const float v[3])
{
    float d = tbni_dot3f(v, v);
    return d > 1.0f - SPLIT_UNIT_SLACK && d < 1.0f + SPLIT_UNIT_SLACK;
}

/* Member j's vector of one kind: the normalised dP/ds (kind 0) or dP/dt
 * projected and normalised as compatible() normalises it (kind 1). */
static inline void split_vector(const mikk_ctx *x, size_t j, int kind, float v[3])
{
    const float *d = x->cf + 8 * (size_t)x->members[j];
    memcpy(v, d + 3 * kind, 3 * sizeof(float));
    if (kind)
        normalize_if_nonzero(v);
}

static inline void mark_if_incompatible(const mikk_ctx *x, size_t i, size_t j, uint32_t *split)
{
    if (i != j && !compatible(x->cf + 8 * (size_t)x->members[i], x->cf + 8 * (size_t)x->members[j]))
        split[i] = split[j] = 1;
}

static inline bool usable(const mikk_ctx *x, size_t j)
{
    return x->cf[8 * (size_t)x->members[j] + 7] == 0.0f;
}

/* The slot of a cell in an open-addressing table of (cell, first member)
 * pairs: its own, or the empty one where it would go. */
static inline uint32_t *split_find(uint32_t *table, uint32_t mask, uint32_t cell)
{
    uint32_t h = split_slot(cell, mask);
    while (table[2 * (size_t)h] != NONE && table[2 * (size_t)h] != cell)
        h = (h + 1) & mask;
    return table + 2 * (size_t)h;
}

/* Marks (split[j] = 1) each member with a usable derivative that is
 * incompatible with another; returns whether any is. The reference compares
 * every pair, which is quadratic in a large group. Here, for each of the two
 * vectors in turn, members go into cells, and a member is compared only with
 * the members of the cells around its opposite; members whose vectors are
 * not unit, which no cell bounds, are compared with everyone. The order
 * region holds the cells (a power of two of at least 2k (cell, first member)
 * slots) and the members' links. */
static bool mark_split(const mikk_ctx *x, size_t k, uint32_t *split)
{
    uint32_t *table = (uint32_t *)(void *)x->order, *link, slots = 1, mask;
    size_t i, j;
    int kind;
    bool any = false;
    memset(split, 0, k * sizeof(uint32_t));
    if (k <= 32) {
        for (i = 0; i < k; i++)
            if (usable(x, i))
                for (j = i + 1; j < k; j++)
                    if (usable(x, j))
                        mark_if_incompatible(x, i, j, split);
    } else {
        while (slots < 2 * k)
            slots *= 2;
        mask = slots - 1;
        link = table + 2 * (size_t)slots;
        for (i = 0; i < k; i++) {
            float s[3], t[3];
            if (!usable(x, i))
                continue;
            split_vector(x, i, 0, s);
            split_vector(x, i, 1, t);
            if (!near_unit(s) || !near_unit(t))
                for (j = 0; j < k; j++)
                    if (usable(x, j))
                        mark_if_incompatible(x, i, j, split);
        }
        for (kind = 0; kind < 2; kind++) {
            memset(table, 0xFF, 2 * (size_t)slots * sizeof(uint32_t));
            for (j = 0; j < k; j++) {
                float v[3];
                uint32_t *slot;
                if (!usable(x, j))
                    continue;
                split_vector(x, j, kind, v);
                if (!near_unit(v))
                    continue;
                slot = split_find(table, mask, split_cell(v, 1.0f, 0, 0, 0));
                slot[0] = split_cell(v, 1.0f, 0, 0, 0);
                link[j] = slot[1];
                slot[1] = (uint32_t)j;
            }
            for (i = 0; i < k; i++) {
                float v[3];
                int dx, dy, dz;
                if (!usable(x, i))
                    continue;
                split_vector(x, i, kind, v);
                if (!near_unit(v))
                    continue;
                for (dx = -1; dx <= 1; dx++)
                    for (dy = -1; dy <= 1; dy++)
                        for (dz = -1; dz <= 1; dz++) {
                            uint32_t m = split_find(table, mask, split_cell(v, -1.0f, dx, dy, dz))[1];
                            for (; m != NONE; m = link[m])
                                mark_if_incompatible(x, i, m, split);
                        }
            }
        }
    }
    for (i = 0; i < k; i++)
        any |= split[i] != 0;
    return any;
}

static inline void put(float *o, const float t[3], float sign)
{
    const float v[4] = { t[0], t[1], t[2], sign };
    tbni_putf(o, v, 4);
}

/* The members' tangents, summed in ascending face order as the reference
 * does. The same loop tries a cheap proof that no two members' projected
 * derivatives are opposite: two unit vectors whose float dot product is <= -1
 * sum to less than 3e-3 in length, so they cannot both lie within 89.4
 * degrees of a third unit vector (dot > 0.01 each). */
static void evaluate_group(mikk_ctx *x, bool preserving, size_t k)
{
    float acc[3] = { 0.0f, 0.0f, 0.0f }, tangent[3], sign = preserving ? 1.0f : -1.0f;
    const float *ref = NULL;
    bool surely_unsplit = true;
    size_t i;
    sort_u32(x->members, k);
    for (i = 0; i < k; i++) {
        uint32_t c = x->members[i];
        const float *d = x->cf + 8 * (size_t)c;
        if (d[7] != 0.0f)
            continue;
        acc[0] = acc[0] + d[6] * d[0];
        acc[1] = acc[1] + d[6] * d[1];
        acc[2] = acc[2] + d[6] * d[2];
        if (!ref)
            ref = d;
        else if (!(tbni_dot3f(ref, d) > 0.01f && within_89_degrees(ref + 3, d + 3)))
            surely_unsplit = false;
    }
    finish_tangent(acc);
    if (surely_unsplit || !mark_split(x, k, x->stack)) {
        for (i = 0; i < k; i++)
            put(x->out + 4 * (size_t)x->members[i], acc, sign);
        return;
    }
    /* Rare: each member's subgroup is every member compatible with it: all
     * of them (the sum above, in the same order) unless it is marked. The
     * group walk is over, so its stack holds the marks. */
    for (i = 0; i < k; i++) {
        uint32_t c = x->members[i];
        if (x->stack[i]) {
            weighted_tangent(x, k, x->cf + 8 * (size_t)c, tangent);
            put(x->out + 4 * (size_t)c, tangent, sign);
        } else {
            put(x->out + 4 * (size_t)c, acc, sign);
        }
    }
}

/* Grows the group seeded at corner k of triangle seed_tri by the reference's
 * walk over paired edges, and gives its members their tangents. */
static void group_from_seed(mikk_ctx *x, size_t seed_tri, int seed_k)
{
    mikk_tri *tri = x->tri;
    size_t depth = 0, k = 0;
    uint32_t rep = tri[seed_tri].w[seed_k], orientation = tri[seed_tri].flags & TRI_PRESERVING;
    x->stack[depth++] = (uint32_t)seed_tri;
    while (depth) {
        uint32_t t = x->stack[--depth], left, right;
        mikk_tri *r = tri + t;
        int j = r->w[0] == rep ? 0 : (r->w[1] == rep ? 1 : 2);
        if (r->flags & TRI_ASSIGNED(j))
            continue;
        if ((r->flags & TRI_ANY) && !(r->flags & (TRI_ASSIGNED(0) | TRI_ASSIGNED(1) | TRI_ASSIGNED(2))))
            r->flags = (r->flags & ~(uint32_t)TRI_PRESERVING) | orientation;
        if ((r->flags & TRI_PRESERVING) != orientation)
            continue;
        r->flags |= TRI_ASSIGNED(j);
        x->members[k++] = 3 * t + (uint32_t)j;
        left = r->nb[j];
        right = r->nb[j == 0 ? 2 : j - 1];
        /* The walk chases pointers: start fetching both records now. */
        if (right != NONE) {
            TBNI_MIKK_PREFETCH(tri + right);
            x->stack[depth++] = right;
        }
        if (left != NONE) {
            TBNI_MIKK_PREFETCH(tri + left);
            x->stack[depth++] = left;
        }
    }
    evaluate_group(x, orientation != 0, k);
}

/* The reference's order: seeds in face order, each grown to its whole group
 * before the next. Needed when "group with any" triangles exist, since they
 * take the orientation of the first group that reaches them. */
static void groups_by_walk(mikk_ctx *x)
{
    size_t t;
    for (t = 0; t < x->m.triangle_count; t++) {
        int k;
        for (k = 0; k < 3; k++)
            if (!(x->tri[t].flags & (TRI_ANY | TRI_DEGENERATE | TRI_ASSIGNED(k))))
                group_from_seed(x, t, k);
    }
}

static inline unsigned uf_find(unsigned char *parent, unsigned i)
{
    while (parent[i] != i) {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    return i;
}

/* Pairs edge i of triangle t (if still unpaired) by searching the shorter of
 * its two vertices' fans: the rule stated directly, quadratic where many
 * triangles share an edge, kept for the tests to hold pair_edges to. */
static void pair_one_edge(mikk_ctx *x, size_t t, int i)
{
    const uint32_t *off = x->fan_off, *fan = x->fan;
    mikk_tri *tri = x->tri;
    uint32_t a = tri[t].w[i], b = tri[t].w[i == 2 ? 0 : i + 1], found = NONE, j, end;
    if (tri[t].nb[i] != NONE)
        return;
    if (off[b + 1] - off[b] <= off[a + 1] - off[a]) {
        end = off[b + 1];
        for (j = fan_after(fan, off[b], end, (uint32_t)t); j < end; j++) {
            uint32_t c = fan[j];
            const mikk_tri *r = tri + c / 3;
            if (r->w[next_corner(c) % 3] == a && r->nb[c % 3] == NONE) {
                found = c;
                break;
            }
        }
    } else {
        end = off[a + 1];
        for (j = fan_after(fan, off[a], end, (uint32_t)t); j < end; j++) {
            uint32_t c = prev_corner(fan[j]);
            const mikk_tri *r = tri + c / 3;
            if (r->w[c % 3] == b && r->nb[c % 3] == NONE) {
                found = c;
                break;
            }
        }
    }
    if (found != NONE) {
        tri[t].nb[i] = found / 3;
        tri[found / 3].nb[found % 3] = (uint32_t)t;
    }
}

/* Every edge in face order by the per-edge search: the direct statement of
 * the rule, which the tests hold pair_edges to. */
static void pair_edges_in_face_order(mikk_ctx *x)
{
    size_t t;
    int i;
    for (t = 0; t < x->m.triangle_count; t++)
        if (!(x->tri[t].flags & TRI_DEGENERATE))
            for (i = 0; i < 3; i++)
                pair_one_edge(x, t, i);
}

/* Without "group with any" triangles a group is a connected component of
 * same-orientation triangles within one vertex's fan, whatever the seed
 * order, and the fan lists its corners in ascending face order, the order
 * the sums need. So each fan is solved on its own: no walk from triangle to
 * triangle, and the loads of different members overlap. Fans larger than
 * FAN_LOCAL take the walk. */
static void groups_by_fan(mikk_ctx *x)
{
    const uint32_t *off = x->fan_off, *fan = x->fan;
    mikk_tri *tri = x->tri;
    size_t v;
    for (v = 0; v < x->m.vertex_count; v++) {
        unsigned char parent[FAN_LOCAL], root[FAN_LOCAL], unsplit[FAN_LOCAL], orient[FAN_LOCAL];
        uint32_t left[FAN_LOCAL];
        float acc[FAN_LOCAL][3], ref_tt[FAN_LOCAL];
        const float *ref[FAN_LOCAL];
        const uint32_t *f = fan + off[v];
        unsigned k = off[v + 1] - off[v], i, q;
        if (k == 0)
            continue;
        if (k > FAN_LOCAL) {
            for (i = 0; i < k; i++)
                if (!(tri[f[i] / 3].flags & TRI_ASSIGNED(f[i] % 3)))
                    group_from_seed(x, f[i] / 3, (int)(f[i] % 3));
            continue;
        }
        for (i = 0; i < k; i++) {
            uint32_t t = f[i] / 3;
            parent[i] = (unsigned char)i;
            left[i] = tri[t].nb[f[i] % 3];
            orient[i] = (unsigned char)(tri[t].flags & TRI_PRESERVING);
        }
        /* Each link is the edge from a corner to the next: seen once, from one side. */
        for (i = 0; i < k; i++) {
            unsigned a, b;
            uint32_t first = 3 * left[i];
            if (left[i] == NONE)
                continue;
            for (q = 0; f[q] - first >= 3; q++)
                ;
            if (orient[q] != orient[i])
                continue;
            a = uf_find(parent, i);
            b = uf_find(parent, q);
            /* The smaller index roots the set: the first member in face order. */
            if (a < b)
                parent[b] = (unsigned char)a;
            else
                parent[a] = (unsigned char)b;
        }
        /* A parent is never after its child (the unions and the halving
         * keep that), so in ascending order the parent's root is known. */
        for (i = 0; i < k; i++) {
            unsigned r = root[i] = parent[i] == i ? (unsigned char)i : root[parent[i]];
            const float *d = x->cf + 8 * (size_t)f[i];
            if (r == i) {
                acc[r][0] = acc[r][1] = acc[r][2] = 0.0f;
                ref[r] = d;
                ref_tt[r] = tbni_dot3f(d + 3, d + 3);
                unsplit[r] = 1;
            } else if (!(tbni_dot3f(ref[r], d) > 0.01f && within_89_degrees_of(ref[r] + 3, ref_tt[r], d + 3))) {
                unsplit[r] = 0;
            }
            acc[r][0] = acc[r][0] + d[6] * d[0];
            acc[r][1] = acc[r][1] + d[6] * d[1];
            acc[r][2] = acc[r][2] + d[6] * d[2];
        }
        for (i = 0; i < k; i++) {
            unsigned r = root[i];
            float sign = orient[i] ? 1.0f : -1.0f;
            if (r == i) {
                if (unsplit[r]) {
                    finish_tangent(acc[r]);
                } else {
                    /* Rare: let the general evaluation test and split the group. */
                    size_t m = 0;
                    for (q = i; q < k; q++)
                        if (root[q] == r)
                            x->members[m++] = f[q];
                    evaluate_group(x, sign > 0, m);
                }
            }
            if (unsplit[r])
                put(x->out + 4 * (size_t)f[i], acc[r], sign);
        }
    }
}

/* ---- Stage 6: degenerate triangles ---- */

static const float mikk_unreached[4] = { 1.0f, 0.0f, 0.0f, -1.0f };

/* Corners no group reaches keep the reference's initial space. */
static void put_unreached(float *o)
{
    tbni_putf(o, mikk_unreached, 4);
}

/* Gives degenerate triangles' corners their tangents; `fill` gives the
 * others (1, 0, 0, -1) too, when nothing wrote them before. */
static void inherit_degenerate(mikk_ctx *x, bool fill)
{
    size_t t;
    /* The weld's classes are in the triangle records now: reuse their array
     * for the first good corner welded to each vertex. */
    uint32_t *first = x->vclass;
    memset(first, 0xFF, x->m.vertex_count * sizeof(uint32_t));
    for (t = 0; t < x->m.triangle_count; t++) {
        int k;
        if (x->tri[t].flags & TRI_DEGENERATE)
            continue;
        for (k = 0; k < 3; k++)
            if (first[x->tri[t].w[k]] == NONE)
                first[x->tri[t].w[k]] = (uint32_t)(3 * t + (size_t)k);
    }
    for (t = 0; t < x->m.triangle_count; t++) {
        int k;
        if (!(x->tri[t].flags & TRI_DEGENERATE))
            continue;
        for (k = 0; k < 3; k++) {
            size_t c = 3 * t + (size_t)k;
            uint32_t src = first[x->tri[t].w[k]];
            if (src != NONE)
                memcpy(x->out + 4 * c, x->out + 4 * (size_t)src, 4 * sizeof(float));
            else if (fill)
                put_unreached(x->out + 4 * c);
        }
    }
}

tbn_status tbni_mikk_tangents_path(const tbn_mesh *mesh, float *corner_tangents, void *scratch, size_t scratch_size,
                                   tbni_level level, bool walk)
{
    mikk_ctx x;
    mikk_layout L;
    tbn_status status;
    unsigned char *base;
    size_t c;
    unsigned seen;
    bool by_walk;

    status = tbni_mesh_check(mesh, TBNI_NEED_POSITIONS | TBNI_NEED_NORMALS | TBNI_NEED_TEXCOORDS, &x.m);
    if (status != TBN_OK)
        return status;
    if (!corner_tangents)
        return TBN_E_NULL;
    if (!mikk_layout_compute(x.m.vertex_count, x.m.corner_count, &L))
        return TBN_E_RANGE;
    if (tbni_check_array(corner_tangents, x.m.corner_count, 0, 4 * sizeof(float)) != TBN_OK)
        return TBN_E_RANGE;
    if (!scratch || scratch_size < L.total)
        return TBN_E_SCRATCH;
    if (x.m.corner_count == 0)
        return TBN_OK;

    base = (unsigned char *)(((uintptr_t)scratch + 63) & ~(uintptr_t)63);
    x.vclass = (uint32_t *)(void *)(base + L.vclass);
    x.table = (uint32_t *)(void *)(base + L.table);
    x.tri = (mikk_tri *)(void *)(base + L.tri);
    x.cf = (float *)(void *)(base + L.cf);
    x.fan_off = (uint32_t *)(void *)(base + L.fan_off);
    x.fan = (uint32_t *)(void *)(base + L.fan);
    x.stack = (uint32_t *)(void *)(base + L.stack);
    x.members = (uint32_t *)(void *)(base + L.members);
    x.order = (ref_vert *)(void *)(base + L.order);
    x.cells = (uint32_t *)(void *)(base + L.cells);
    x.table_mask = L.table_slots - 1;
    x.out = corner_tangents;

    weld(&x);
    triangle_pass(&x, level);
    seen = build_fans(&x);
    /* The walk may leave corners of "group with any" triangles unreached;
     * the fans reach every corner of a good triangle, so there only the
     * degenerate triangles' corners are filled, after the groups. */
    by_walk = walk || (seen & TRI_ANY);
    if (by_walk)
        for (c = 0; c < x.m.corner_count; c++)
            put_unreached(corner_tangents + 4 * c);
    if (walk)
        pair_edges_in_face_order(&x);
    else
        pair_edges(&x);
    pair_final_run(&x);
    if (by_walk)
        groups_by_walk(&x);
    else
        groups_by_fan(&x);
    if (seen & TRI_DEGENERATE)
        inherit_degenerate(&x, !by_walk);
    return TBN_OK;
}

tbn_status tbn_mikk_tangents(const tbn_mesh *mesh, float *corner_tangents, void *scratch, size_t scratch_size)
{
    return tbni_mikk_tangents_path(mesh, corner_tangents, scratch, scratch_size, TBNI_LEVEL_BEST, false);
}
