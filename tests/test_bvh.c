/* Ray casting. Every answer of tbn_bvh_raycast is compared with a brute
 * force written here: each triangle of the mesh tested in turn with the
 * watertight test of Woop, Benthin and Wald (JCGT 2013) typed out from the
 * paper, in double precision, the nearest float t kept and ties going to the
 * lowest index. The test itself is checked against the Moller-Trumbore
 * formula, and watertightness on closed meshes with rays aimed exactly at
 * their shared edges and vertices. */
#include "bvh_internal.h" /* first: the library's contraction pragmas apply here too */

#include <float.h>

#include "testutil.h"

#pragma GCC diagnostic ignored "-Wdouble-promotion"

/* ---- Meshes ---- */

typedef struct soup {
    float *p;
    uint32_t *ix;
    size_t nv, ni;
} soup;

static tbn_mesh mesh_of(const soup *s)
{
    tbn_mesh m;
    memset(&m, 0, sizeof m);
    m.positions = s->p;
    m.vertex_count = s->nv;
    m.indices = s->ix;
    m.index_count = s->ni;
    return m;
}

static void soup_alloc(soup *s, size_t nv, size_t ni)
{
    s->p = (float *)calloc(nv * 3 + 1, sizeof(float));
    s->ix = (uint32_t *)calloc(ni + 1, sizeof(uint32_t));
    s->nv = nv;
    s->ni = ni;
}

static void soup_free(soup *s)
{
    free(s->p);
    free(s->ix);
}

/* n random triangles in [0,1]^3, each with its corners within `size` of a
 * random centre. */
static void random_soup(soup *s, size_t n, double size, uint64_t *rng)
{
    size_t i, k;
    soup_alloc(s, 3 * n, 3 * n);
    for (i = 0; i < n; i++) {
        double c[3];
        for (k = 0; k < 3; k++)
            c[k] = test_rand_unit(rng);
        for (k = 0; k < 9; k++)
            s->p[9 * i + k] = (float)(c[k % 3] + (test_rand_unit(rng) - 0.5) * size);
        for (k = 0; k < 3; k++)
            s->ix[3 * i + k] = (uint32_t)(3 * i + k);
    }
}

/* Rays per soup, 25000 unless TBN_BVH_TEST_RAYS says fewer: the valgrind
 * pass of CI runs the brute force on a smaller sample. */
static size_t test_rays(void)
{
    const char *env = getenv("TBN_BVH_TEST_RAYS");
    long n = env ? atol(env) : 0;
    return n > 0 && n < 25000 ? (size_t)n : 25000;
}

/* The icosahedron subdivided `levels` times, vertices shared (welded by
 * construction through an edge-midpoint table), projected onto the unit
 * sphere: closed, every edge shared by two triangles. */
static void icosphere(soup *s, unsigned levels)
{
    static const int faces[20][3] = {
        { 0, 11, 5 }, { 0, 5, 1 }, { 0, 1, 7 }, { 0, 7, 10 }, { 0, 10, 11 }, { 1, 5, 9 }, { 5, 11, 4 },
        { 11, 10, 2 }, { 10, 7, 6 }, { 7, 1, 8 }, { 3, 9, 4 }, { 3, 4, 2 }, { 3, 2, 6 }, { 3, 6, 8 },
        { 3, 8, 9 }, { 4, 9, 5 }, { 2, 4, 11 }, { 6, 2, 10 }, { 8, 6, 7 }, { 9, 8, 1 }
    };
    double g = (1.0 + sqrt(5.0)) / 2.0;
    double base[12][3] = { { -1, g, 0 }, { 1, g, 0 }, { -1, -g, 0 }, { 1, -g, 0 }, { 0, -1, g }, { 0, 1, g },
                           { 0, -1, -g }, { 0, 1, -g }, { g, 0, -1 }, { g, 0, 1 }, { -g, 0, -1 }, { -g, 0, 1 } };
    size_t nt = 20, nv = 12, l, i, maxv, maxt;
    double *v;
    uint32_t *t;
    maxt = 20;
    for (l = 0; l < levels; l++)
        maxt *= 4;
    maxv = maxt / 2 + 2;
    v = (double *)malloc(maxv * 3 * sizeof(double));
    t = (uint32_t *)malloc(maxt * 3 * sizeof(uint32_t));
    for (i = 0; i < 12; i++)
        memcpy(v + 3 * i, base[i], sizeof base[i]);
    for (i = 0; i < 20; i++) {
        t[3 * i] = (uint32_t)faces[i][0];
        t[3 * i + 1] = (uint32_t)faces[i][1];
        t[3 * i + 2] = (uint32_t)faces[i][2];
    }
    for (l = 0; l < levels; l++) {
        /* Midpoints found by a linear search over a per-vertex list of
         * (neighbour, midpoint) pairs: small meshes only. */
        uint32_t *nt3 = (uint32_t *)malloc(nt * 4 * 3 * sizeof(uint32_t));
        uint32_t *pairs = (uint32_t *)malloc(nt * 3 * 3 * sizeof(uint32_t));
        size_t np = 0, f;
        for (f = 0; f < nt; f++) {
            uint32_t c[3] = { t[3 * f], t[3 * f + 1], t[3 * f + 2] }, m[3];
            int e;
            for (e = 0; e < 3; e++) {
                uint32_t a = c[e], b = c[(e + 1) % 3], lo = a < b ? a : b, hi = a < b ? b : a;
                size_t q;
                for (q = 0; q < np; q++)
                    if (pairs[3 * q] == lo && pairs[3 * q + 1] == hi)
                        break;
                if (q == np) {
                    int k;
                    for (k = 0; k < 3; k++)
                        v[3 * nv + k] = 0.5 * (v[3 * a + k] + v[3 * b + k]);
                    pairs[3 * np] = lo;
                    pairs[3 * np + 1] = hi;
                    pairs[3 * np + 2] = (uint32_t)nv++;
                    np++;
                }
                m[e] = pairs[3 * q + 2];
            }
            {
                uint32_t out[12] = { c[0], m[0], m[2], c[1], m[1], m[0], c[2], m[2], m[1], m[0], m[1], m[2] };
                memcpy(nt3 + 12 * f, out, sizeof out);
            }
        }
        nt *= 4;
        memcpy(t, nt3, nt * 3 * sizeof(uint32_t));
        free(nt3);
        free(pairs);
    }
    soup_alloc(s, nv, nt * 3);
    for (i = 0; i < nv; i++) {
        double len = sqrt(v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1] + v[3 * i + 2] * v[3 * i + 2]);
        int k;
        for (k = 0; k < 3; k++)
            s->p[3 * i + k] = (float)(v[3 * i + k] / len);
    }
    memcpy(s->ix, t, nt * 3 * sizeof(uint32_t));
    free(v);
    free(t);
}

/* The surface of the cube [-1,1]^3, each face an n x n grid of cells split
 * along a diagonal; grid vertices shared between faces. Coordinates are
 * multiples of 2/n, exact in float for n a power of two. */
static void cube_grid(soup *s, unsigned n)
{
    size_t nv = 6 * (size_t)(n + 1) * (n + 1), ni = 6 * (size_t)n * n * 6, k = 0, vi = 0;
    int face;
    soup_alloc(s, nv, ni);
    for (face = 0; face < 6; face++) {
        int axis = face / 2, u = (axis + 1) % 3, w = (axis + 2) % 3;
        float side = (face % 2) ? 1.0f : -1.0f;
        unsigned i, j;
        size_t first = vi;
        for (j = 0; j <= n; j++)
            for (i = 0; i <= n; i++) {
                float *p = s->p + 3 * vi++;
                p[axis] = side;
                p[u] = -1.0f + 2.0f * (float)i / (float)n;
                p[w] = -1.0f + 2.0f * (float)j / (float)n;
            }
        for (j = 0; j < n; j++)
            for (i = 0; i < n; i++) {
                uint32_t a = (uint32_t)(first + j * (n + 1) + i), b = a + 1, c = a + n + 1, d = c + 1;
                uint32_t q[6] = { a, b, d, a, d, c };
                memcpy(s->ix + k, q, sizeof q);
                k += 6;
            }
    }
    /* Faces repeat the vertices of their borders; weld them by position so
     * that neighbouring faces share corners through one index. */
    {
        size_t a, b;
        for (a = 0; a < ni; a++) {
            uint32_t x = s->ix[a];
            for (b = 0; b < x; b++)
                if (memcmp(s->p + 3 * b, s->p + 3 * (size_t)x, 3 * sizeof(float)) == 0) {
                    s->ix[a] = (uint32_t)b;
                    break;
                }
        }
    }
}

/* ---- The brute force ---- */

/* Woop, Benthin and Wald's watertight test as the paper gives it, with every
 * step in double. */
static int woop(const double o[3], const double d[3], const float *v0, const float *v1, const float *v2,
                double *t, double *u_out, double *v_out)
{
    int kz = 0, kx, ky, k;
    double sx, sy, sz, a[3], b[3], c[3], ax, ay, bx, by, cx, cy, u, v, w, det;
    if (fabs(d[1]) > fabs(d[kz]))
        kz = 1;
    if (fabs(d[2]) > fabs(d[kz]))
        kz = 2;
    kx = kz + 1 == 3 ? 0 : kz + 1;
    ky = kx + 1 == 3 ? 0 : kx + 1;
    if (d[kz] < 0.0) {
        k = kx;
        kx = ky;
        ky = k;
    }
    sx = d[kx] / d[kz];
    sy = d[ky] / d[kz];
    sz = 1.0 / d[kz];
    for (k = 0; k < 3; k++) {
        a[k] = (double)v0[k] - o[k];
        b[k] = (double)v1[k] - o[k];
        c[k] = (double)v2[k] - o[k];
    }
    ax = a[kx] - sx * a[kz];
    ay = a[ky] - sy * a[kz];
    bx = b[kx] - sx * b[kz];
    by = b[ky] - sy * b[kz];
    cx = c[kx] - sx * c[kz];
    cy = c[ky] - sy * c[kz];
    u = cx * by - cy * bx;
    v = ax * cy - ay * cx;
    w = bx * ay - by * ax;
    if ((u < 0 || v < 0 || w < 0) && (u > 0 || v > 0 || w > 0))
        return 0;
    det = u + v + w;
    if (det == 0)
        return 0;
    *t = (u * (sz * a[kz]) + v * (sz * b[kz]) + w * (sz * c[kz])) / det;
    *u_out = v / det;
    *v_out = w / det;
    return 1;
}

/* The rule the library states: a hit counts only where its float t lies in
 * the ray's slab interval through the triangle's bounding box, each end
 * widened by 2^-20 of its magnitude (zero direction components: the origin
 * must lie within that axis's extent). */
static int in_box(const double o[3], const double d[3], const float *v0, const float *v1, const float *v2, float t)
{
    double tn = -HUGE_VAL, tf = HUGE_VAL;
    int k;
    for (k = 0; k < 3; k++) {
        double lo = fmin(fmin(v0[k], v1[k]), v2[k]), hi = fmax(fmax(v0[k], v1[k]), v2[k]), inv, a, b;
        if (d[k] == 0.0) {
            if (o[k] < lo || o[k] > hi)
                return 0;
            continue;
        }
        inv = 1.0 / d[k];
        a = (lo - o[k]) * inv;
        b = (hi - o[k]) * inv;
        tn = fmax(tn, fmin(a, b));
        tf = fmin(tf, fmax(a, b));
    }
    tn -= fabs(tn) / 1048576.0;
    tf += fabs(tf) / 1048576.0;
    return tn <= t && t <= tf;
}

static int brute(const soup *s, const float o[3], const float d[3], float t_min, float t_max, tbn_hit *hit)
{
    double od[3] = { o[0], o[1], o[2] }, dd[3] = { d[0], d[1], d[2] };
    size_t nt = s->ni / 3, i;
    int found = 0;
    float best = t_max;
    if (!isfinite(o[0]) || !isfinite(o[1]) || !isfinite(o[2]) || !isfinite(d[0]) || !isfinite(d[1]) ||
        !isfinite(d[2]) || (d[0] == 0 && d[1] == 0 && d[2] == 0) || isnan(t_min) || isnan(t_max) ||
        t_min > t_max)
        return 0;
    for (i = 0; i < nt; i++) {
        const float *v[3];
        double t, b1, b2;
        float tf;
        int k, finite = 1;
        for (k = 0; k < 3; k++) {
            v[k] = s->p + 3 * (size_t)s->ix[3 * i + k];
            finite = finite && isfinite(v[k][0]) && isfinite(v[k][1]) && isfinite(v[k][2]);
        }
        if (!finite || !woop(od, dd, v[0], v[1], v[2], &t, &b1, &b2))
            continue;
        tf = (float)t;
        if (!isfinite(tf) || tf < t_min || tf > best || (found && tf == best))
            continue;
        if (!in_box(od, dd, v[0], v[1], v[2], tf))
            continue;
        best = tf;
        found = 1;
        hit->triangle = (uint32_t)i;
        hit->t = tf;
        hit->b1 = (float)b1;
        hit->b2 = (float)b2;
    }
    return found;
}

static void *build(const soup *s, size_t *size_out)
{
    tbn_mesh m = mesh_of(s);
    size_t size = tbn_bvh_size(&m);
    void *bvh;
    ck_assert_uint_gt(size, 0);
    bvh = malloc(size);
    ck_assert_ptr_nonnull(bvh);
    ASSERT_STATUS(tbn_bvh_build(&m, bvh, size), TBN_OK);
    if (size_out)
        *size_out = size;
    return bvh;
}

/* Casts through the BVH and through the brute force and asserts the same
 * answer, bit for bit. Returns whether it hit. */
static int same_answer(const void *bvh, const soup *s, const float o[3], const float d[3], float t_min,
                       float t_max)
{
    tbn_hit a, b;
    int ra, rb;
    memset(&a, 0, sizeof a);
    memset(&b, 0, sizeof b);
    ra = tbn_bvh_raycast(bvh, o, d, t_min, t_max, &a);
    rb = brute(s, o, d, t_min, t_max, &b);
    ck_assert_msg(ra == rb, "ray (%.9g %.9g %.9g) + t (%.9g %.9g %.9g): bvh %d, brute force %d (triangle %u t %.9g)",
                  o[0], o[1], o[2], d[0], d[1], d[2], ra, rb, b.triangle, b.t);
    if (ra == 1) {
        ck_assert_msg(a.triangle == b.triangle && a.t == b.t,
                      "ray (%.9g %.9g %.9g) + t (%.9g %.9g %.9g): bvh triangle %u t %.9g, brute force %u t %.9g",
                      o[0], o[1], o[2], d[0], d[1], d[2], a.triangle, a.t, b.triangle, b.t);
        ck_assert(a.b1 == b.b1 && a.b2 == b.b2);
    }
    return ra == 1;
}

static void random_direction(uint64_t *rng, float d[3])
{
    double z = 2.0 * test_rand_unit(rng) - 1.0, a = 2.0 * 3.14159265358979 * test_rand_unit(rng);
    double r = sqrt(1.0 - z * z);
    d[0] = (float)(r * cos(a));
    d[1] = (float)(r * sin(a));
    d[2] = (float)z;
}

/* ---- Tests ---- */

/* 100k rays into random soups of small, mixed and long thin triangles: random
 * rays, and rays aimed at random points of random triangles (so most hit),
 * some with short t ranges. */
START_TEST(soup_matches_brute_force)
{
    static const double sizes[4] = { 0.05, 0.2, 0.8, 0.02 };
    uint64_t rng = 0x5EED0000u + (uint64_t)_i;
    soup s;
    void *bvh;
    size_t r, hits = 0, rays = test_rays(), nt = _i == 3 ? 4000 : 1500;
    random_soup(&s, nt, sizes[_i], &rng);
    bvh = build(&s, NULL);
    for (r = 0; r < rays; r++) {
        float o[3], d[3], t_min = 0.0f, t_max = INFINITY;
        int k;
        for (k = 0; k < 3; k++)
            o[k] = (float)(test_rand_unit(&rng) * 3.0 - 1.0);
        if (r % 2 == 0) {
            random_direction(&rng, d);
        } else {
            size_t tri = (size_t)(test_rand_unit(&rng) * (double)nt);
            double b1 = test_rand_unit(&rng), b2 = test_rand_unit(&rng), scale = 0.5 + test_rand_unit(&rng);
            if (b1 + b2 > 1.0) {
                b1 = 1.0 - b1;
                b2 = 1.0 - b2;
            }
            for (k = 0; k < 3; k++) {
                const float *p = s.p + 9 * tri;
                double target = (1.0 - b1 - b2) * p[k] + b1 * p[3 + k] + b2 * p[6 + k];
                d[k] = (float)((target - o[k]) * scale);
            }
        }
        if (r % 7 == 3) {
            t_min = (float)test_rand_unit(&rng);
            t_max = t_min + (float)test_rand_unit(&rng);
        }
        hits += (size_t)same_answer(bvh, &s, o, d, t_min, t_max);
    }
    ck_assert_uint_gt(hits, rays / 4);
    free(bvh);
    soup_free(&s);
}
END_TEST

/* The brute force's test against an independent formula (Moller and
 * Trumbore 1997) on hits well inside triangles. */
START_TEST(woop_agrees_with_moller_trumbore)
{
    uint64_t rng = 77;
    int i, checked = 0;
    for (i = 0; i < 100000; i++) {
        float v[3][3], o[3], d[3];
        double od[3], dd[3], e1[3], e2[3], pv[3], tv[3], qv[3], det, u, w, t, tw, uw, ww;
        int k;
        for (k = 0; k < 9; k++)
            v[k / 3][k % 3] = (float)(test_rand_unit(&rng) * 2.0 - 1.0);
        for (k = 0; k < 3; k++)
            o[k] = (float)(test_rand_unit(&rng) * 4.0 - 2.0);
        random_direction(&rng, d);
        for (k = 0; k < 3; k++) {
            od[k] = o[k];
            dd[k] = d[k];
            e1[k] = (double)v[1][k] - v[0][k];
            e2[k] = (double)v[2][k] - v[0][k];
            tv[k] = od[k] - v[0][k];
        }
        pv[0] = dd[1] * e2[2] - dd[2] * e2[1];
        pv[1] = dd[2] * e2[0] - dd[0] * e2[2];
        pv[2] = dd[0] * e2[1] - dd[1] * e2[0];
        det = e1[0] * pv[0] + e1[1] * pv[1] + e1[2] * pv[2];
        if (fabs(det) < 1e-3)
            continue;
        u = (tv[0] * pv[0] + tv[1] * pv[1] + tv[2] * pv[2]) / det;
        qv[0] = tv[1] * e1[2] - tv[2] * e1[1];
        qv[1] = tv[2] * e1[0] - tv[0] * e1[2];
        qv[2] = tv[0] * e1[1] - tv[1] * e1[0];
        w = (dd[0] * qv[0] + dd[1] * qv[1] + dd[2] * qv[2]) / det;
        t = (e2[0] * qv[0] + e2[1] * qv[1] + e2[2] * qv[2]) / det;
        if (u < 1e-4 || w < 1e-4 || u + w > 1.0 - 1e-4) {
            ck_assert_int_eq(woop(od, dd, v[0], v[1], v[2], &tw, &uw, &ww) && (uw < -1e-9 || ww < -1e-9), 0);
            continue;
        }
        ck_assert_int_eq(woop(od, dd, v[0], v[1], v[2], &tw, &uw, &ww), 1);
        ASSERT_NEAR(tw, t, 1e-9 * (1.0 + fabs(t)));
        ASSERT_NEAR(uw, u, 1e-9);
        ASSERT_NEAR(ww, w, 1e-9);
        checked++;
    }
    ck_assert_int_gt(checked, 1000);
}
END_TEST

/* Rays from inside a closed icosphere through each vertex exactly and through
 * points of each edge: every one hits, and as the brute force says; the same
 * from outside, aimed at the centre. */
START_TEST(closed_icosphere_has_no_cracks)
{
    soup s;
    void *bvh;
    size_t e, nt, misses = 0, rays = 0, step = 25000 / test_rays();
    uint64_t rng = 1234;
    static const float inner[4][3] = { { 0, 0, 0 }, { 0.1f, -0.2f, 0.05f }, { -0.3f, 0.3f, 0.3f },
                                       { 0.5f, 0.01f, -0.4f } };
    icosphere(&s, 4); /* 5120 triangles */
    nt = s.ni / 3;
    bvh = build(&s, NULL);
    /* Every edge, or every step-th on a smaller sample. */
    for (e = 0; e < s.ni; e += step) {
        const float *a = s.p + 3 * (size_t)s.ix[e];
        const float *b = s.p + 3 * (size_t)s.ix[e / 3 * 3 + (e + 1) % 3];
        int q, f;
        for (q = 0; q < 4; q++) {
            const float *o = inner[q];
            for (f = 0; f < 4; f++) {
                /* f = 0: the vertex itself; else a point of the edge. */
                double l = f == 0 ? 0.0 : (f == 1 ? 0.5 : test_rand_unit(&rng));
                float d[3], oo[3];
                tbn_hit h;
                int k;
                for (k = 0; k < 3; k++)
                    d[k] = (float)((1.0 - l) * a[k] + l * b[k] - o[k]);
                rays++;
                if (tbn_bvh_raycast(bvh, o, d, 0.0f, INFINITY, &h) != 1)
                    misses++;
                if (f < 2 && e % 3 == 0)
                    same_answer(bvh, &s, o, d, 0.0f, INFINITY);
                /* From outside, through the same point, toward the origin. */
                for (k = 0; k < 3; k++) {
                    oo[k] = 3.0f * d[k] + o[k];
                    d[k] = -d[k];
                }
                rays++;
                if (tbn_bvh_raycast(bvh, oo, d, 0.0f, INFINITY, &h) != 1)
                    misses++;
            }
        }
    }
    ck_assert_uint_eq(misses, 0);
    ck_assert_uint_gt(rays, 20 * nt / step);
    free(bvh);
    soup_free(&s);
}
END_TEST

/* Axis-aligned rays along the grid lines of a cube made of grid faces, so
 * that they pass exactly through shared edges and vertices (and have zero
 * direction components); diagonal rays through grid vertices too. */
START_TEST(cube_grid_edges_and_vertices)
{
    soup s;
    void *bvh;
    unsigned n = 8, i, j;
    size_t misses = 0;
    cube_grid(&s, n);
    bvh = build(&s, NULL);
    for (j = 0; j <= 2 * n; j++)
        for (i = 0; i <= 2 * n; i++) {
            /* Half-cell steps: grid vertices, edge midpoints and cell centres. */
            float x = -1.0f + (float)i / (float)n, y = -1.0f + (float)j / (float)n;
            float o[3] = { x, y, 0.0f }, d[3] = { 0, 0, 1 }, dn[3] = { 0, 0, -1 };
            float od[3] = { 0.0f, 0.0f, 0.0f }, dd[3] = { x, y, 1.0f };
            float ox[3] = { 0.0f, x * 0.999f, y * 0.999f }, dx[3] = { 1, 0, 0 };
            tbn_hit h;
            misses += (size_t)(tbn_bvh_raycast(bvh, o, d, 0.0f, INFINITY, &h) != 1);
            ck_assert(h.t == 1.0f);
            misses += (size_t)(tbn_bvh_raycast(bvh, o, dn, 0.0f, INFINITY, &h) != 1);
            ck_assert(h.t == 1.0f);
            misses += (size_t)(tbn_bvh_raycast(bvh, od, dd, 0.0f, INFINITY, &h) != 1);
            misses += (size_t)(tbn_bvh_raycast(bvh, ox, dx, 0.0f, INFINITY, &h) != 1);
            same_answer(bvh, &s, o, d, 0.0f, INFINITY);
            same_answer(bvh, &s, o, dn, -INFINITY, INFINITY);
            same_answer(bvh, &s, od, dd, 0.0f, INFINITY);
        }
    ck_assert_uint_eq(misses, 0);
    free(bvh);
    soup_free(&s);
}
END_TEST

/* Both faces hit; t ranges are closed; negative ranges look behind. */
START_TEST(faces_and_t_ranges)
{
    float p[9] = { -1, -1, 0, 1, -1, 0, 0, 1, 0 }, q[9];
    uint32_t ix[3] = { 0, 1, 2 };
    soup s = { p, ix, 3, 3 };
    void *bvh;
    float o[3] = { 0, 0, -2 }, d[3] = { 0, 0, 1 }, back[3] = { 0, 0, -1 }, o2[3] = { 0, 0, 2 };
    tbn_hit h;
    int k;
    bvh = build(&s, NULL);
    ck_assert_int_eq(tbn_bvh_raycast(bvh, o, d, 0.0f, INFINITY, &h), 1);
    ck_assert(h.t == 2.0f && h.triangle == 0);
    ASSERT_NEAR(h.b1, 0.25, 1e-7);
    ASSERT_NEAR(h.b2, 0.5, 1e-7);
    ck_assert_int_eq(tbn_bvh_raycast(bvh, o2, back, 0.0f, INFINITY, &h), 1); /* the other face */
    ck_assert(h.t == 2.0f);
    ck_assert_int_eq(tbn_bvh_raycast(bvh, o, d, 2.0f, 2.0f, &h), 1); /* closed at both ends */
    ck_assert_int_eq(tbn_bvh_raycast(bvh, o, d, 0.0f, nextafterf(2.0f, 0.0f), &h), 0);
    ck_assert_int_eq(tbn_bvh_raycast(bvh, o, d, nextafterf(2.0f, 3.0f), 9.0f, &h), 0);
    ck_assert_int_eq(tbn_bvh_raycast(bvh, o, back, 0.0f, INFINITY, &h), 0);   /* behind */
    ck_assert_int_eq(tbn_bvh_raycast(bvh, o, back, -INFINITY, 0.0f, &h), 1);
    ck_assert(h.t == -2.0f);
    ck_assert_int_eq(tbn_bvh_raycast(bvh, o, d, 3.0f, 1.0f, &h), 0);          /* empty range */
    /* Direction scale: t in its units. */
    {
        float d4[3] = { 0, 0, 4 };
        ck_assert_int_eq(tbn_bvh_raycast(bvh, o, d4, 0.0f, INFINITY, &h), 1);
        ck_assert(h.t == 0.5f);
    }
    /* In the plane: no hit. */
    {
        float op[3] = { -5, 0, 0 }, dp[3] = { 1, 0, 0 };
        ck_assert_int_eq(tbn_bvh_raycast(bvh, op, dp, -INFINITY, INFINITY, &h), 0);
    }
    /* The mesh may change after the build: the BVH has its own copy. */
    memcpy(q, p, sizeof p);
    for (k = 0; k < 9; k++)
        p[k] = NAN;
    ck_assert_int_eq(tbn_bvh_raycast(bvh, o, d, 0.0f, INFINITY, &h), 1);
    ck_assert(h.t == 2.0f);
    memcpy(p, q, sizeof p);
    free(bvh);
}
END_TEST

/* NaN and Inf rays miss; NaN t bounds miss. */
START_TEST(non_finite_rays_miss)
{
    uint64_t rng = 5;
    soup s;
    void *bvh;
    float o[3] = { 0.5f, 0.5f, -1.0f }, d[3] = { 0.0f, 0.0f, 1.0f };
    tbn_hit h;
    int k;
    random_soup(&s, 300, 0.5, &rng);
    bvh = build(&s, NULL);
    ck_assert_int_eq(tbn_bvh_raycast(bvh, o, d, 0.0f, INFINITY, &h), 1);
    for (k = 0; k < 6; k++) {
        float oo[3], dd[3], bad[3] = { NAN, INFINITY, -INFINITY };
        int b;
        for (b = 0; b < 3; b++) {
            memcpy(oo, o, sizeof oo);
            memcpy(dd, d, sizeof dd);
            if (k < 3)
                oo[k] = bad[b];
            else
                dd[k - 3] = bad[b];
            memset(&h, 0x5A, sizeof h);
            ck_assert_int_eq(tbn_bvh_raycast(bvh, oo, dd, 0.0f, INFINITY, &h), 0);
            ck_assert_int_eq(((unsigned char *)&h)[0], 0x5A); /* untouched */
            ck_assert_int_eq(brute(&s, oo, dd, 0.0f, INFINITY, &h), 0);
        }
    }
    {
        float zero[3] = { 0, 0, 0 };
        ck_assert_int_eq(tbn_bvh_raycast(bvh, o, zero, -INFINITY, INFINITY, &h), 0);
    }
    ck_assert_int_eq(tbn_bvh_raycast(bvh, o, d, NAN, INFINITY, &h), 0);
    ck_assert_int_eq(tbn_bvh_raycast(bvh, o, d, 0.0f, NAN, &h), 0);
    ck_assert_int_eq(tbn_bvh_raycast(bvh, o, d, -INFINITY, INFINITY, &h), 1);
    free(bvh);
    soup_free(&s);
}
END_TEST

/* Zero-area triangles are never hit; triangles with non-finite corners are
 * left out; huge triangles (corners near FLT_MAX) and tiny ones (subnormal
 * extents) are hit where the brute force says. */
START_TEST(degenerate_huge_and_tiny)
{
    float big = FLT_MAX / 2, tiny = 1e-42f;
    float p[] = {
        0, 0, 0, 1, 1, 1, 2, 2, 2,                   /* collinear */
        0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, /* a point */
        NAN, 0, 0, 1, 0, 0, 0, 1, 0,                 /* not finite */
        -big, -big, 5, big, -big, 5, 0, big, 5,      /* huge, in the plane z = 5 */
        0, 0, 3, tiny, 0, 3, 0, tiny, 3,             /* tiny, at z = 3 */
        -big, -big, 200, big, -big, 200, 0, big, 0,  /* huge and slanted: z = 100 at y = 0 */
        INFINITY, 0, 0, 0, 1, 0, 0, 0, 1             /* not finite */
    };
    uint32_t ix[21];
    soup s = { p, ix, 21, 21 };
    void *bvh;
    tbn_hit h;
    uint64_t rng = 99;
    int i;
    tbni_bvh_view view;
    for (i = 0; i < 21; i++)
        ix[i] = (uint32_t)i;
    bvh = build(&s, NULL);
    ck_assert(tbni_bvh_view_of(bvh, &view));
    ck_assert_uint_eq(view.header.triangle_count, 5); /* two left out */
    {
        float o[3] = { 0, 0, 0 }, d[3] = { 0, 0, 1 };
        /* Along the collinear triangle's line and through the point: the
         * first hit is the tiny triangle's corner at z = 3 (a vertex). */
        ck_assert_int_eq(tbn_bvh_raycast(bvh, o, d, 0.0f, INFINITY, &h), 1);
        ck_assert_uint_eq(h.triangle, 4);
        ck_assert(h.t == 3.0f);
    }
    {
        float o[3] = { 0.5f, 0.5f, 0.0f }, d[3] = { 0, 0, 1 };
        ck_assert_int_eq(tbn_bvh_raycast(bvh, o, d, 0.0f, 4.0f, &h), 0); /* through the point: no hit */
        ck_assert_int_eq(tbn_bvh_raycast(bvh, o, d, 0.0f, INFINITY, &h), 1);
        ck_assert_uint_eq(h.triangle, 3);
        ck_assert(h.t == 5.0f);
    }
    {
        float o[3] = { 1e-43f, 1e-43f, 0 }, d[3] = { 0, 0, 1 };
        ck_assert_int_eq(tbn_bvh_raycast(bvh, o, d, 0.0f, INFINITY, &h), 1);
        ck_assert_uint_eq(h.triangle, 4);
    }
    for (i = 0; i < 20000; i++) {
        float o[3], d[3];
        int k;
        for (k = 0; k < 3; k++)
            o[k] = (float)((test_rand_unit(&rng) - 0.5) * (i % 2 ? 1e38 : 10.0));
        random_direction(&rng, d);
        same_answer(bvh, &s, o, d, -INFINITY, INFINITY);
    }
    free(bvh);
}
END_TEST

/* The tree: every stored triangle once, every child's box inside its
 * node's, every triangle inside its leaf's box, leaves of at most 16, nodes
 * of 2 to 4 children (the root may be one leaf), unused children last with
 * the empty box, the depth within the bound; a mesh of equal triangles (no
 * SAH split) and one of a million-to-one size spread still build so. */
static void check_tree(const void *bvh, size_t finite_triangles)
{
    tbni_bvh_view v;
    unsigned char *seen;
    uint32_t stack[512], depth[512], sp = 0, i, max_depth = 0;
    float plo[512][3], phi[512][3];
    size_t stored = 0, nodes_seen = 0;
    ck_assert(tbni_bvh_view_of(bvh, &v));
    ck_assert_uint_eq(v.header.triangle_count, finite_triangles);
    if (finite_triangles == 0) {
        ck_assert_uint_eq(v.header.node_count, 0);
        return;
    }
    ck_assert_uint_le(v.header.node_count, finite_triangles > 1 ? finite_triangles - 1 : 1);
    seen = (unsigned char *)calloc(v.header.mesh_triangles + 1, 1);
    stack[sp] = 0;
    depth[sp] = 0;
    for (i = 0; i < 3; i++) {
        plo[sp][i] = -INFINITY;
        phi[sp][i] = INFINITY;
    }
    sp++;
    while (sp > 0) {
        uint32_t n, dp, c, used = 0;
        const tbni_bvh_node *node;
        float lo[3], hi[3];
        sp--;
        n = stack[sp];
        dp = depth[sp];
        memcpy(lo, plo[sp], sizeof lo);
        memcpy(hi, phi[sp], sizeof hi);
        ck_assert_uint_lt(n, v.header.node_count);
        node = &v.nodes[n];
        nodes_seen++;
        max_depth = dp > max_depth ? dp : max_depth;
        ck_assert_uint_le(dp, TBNI_BVH_MAX_DEPTH);
        for (c = 0; c < 4; c++) {
            int k;
            if (node->count[c] == TBNI_BVH_NONE) {
                for (k = 0; k < 3; k++) {
                    ck_assert(node->box[TBNI_BVH_BOX(0, k, c)] == FLT_MAX);
                    ck_assert(node->box[TBNI_BVH_BOX(1, k, c)] == -FLT_MAX);
                }
                continue;
            }
            ck_assert_uint_eq(used, c); /* the used children first */
            used++;
            for (k = 0; k < 3; k++)
                ck_assert(node->box[TBNI_BVH_BOX(0, k, c)] >= lo[k] && node->box[TBNI_BVH_BOX(1, k, c)] <= hi[k]);
            if (node->count[c] == 0) {
                ck_assert_uint_lt(sp, 512);
                stack[sp] = node->ref[c];
                depth[sp] = dp + 1;
                for (k = 0; k < 3; k++) {
                    plo[sp][k] = node->box[TBNI_BVH_BOX(0, k, c)];
                    phi[sp][k] = node->box[TBNI_BVH_BOX(1, k, c)];
                }
                sp++;
            } else {
                ck_assert_uint_le(node->count[c], TBNI_BVH_MAX_LEAF);
                ck_assert_uint_le((size_t)node->ref[c] + node->count[c], v.header.triangle_count);
                for (i = 0; i < node->count[c]; i++) {
                    const float *blk = v.records + 10 * (size_t)node->ref[c];
                    float tv[3][3];
                    uint32_t id;
                    int j;
                    tbni_bvh_record(blk, node->count[c], i, tv, &id);
                    ck_assert_uint_lt(id, v.header.mesh_triangles);
                    ck_assert_int_eq(seen[id], 0);
                    seen[id] = 1;
                    stored++;
                    for (j = 0; j < 3; j++)
                        for (k = 0; k < 3; k++)
                            ck_assert(tv[j][k] >= node->box[TBNI_BVH_BOX(0, k, c)] &&
                                      tv[j][k] <= node->box[TBNI_BVH_BOX(1, k, c)]);
                }
            }
        }
        ck_assert(used >= 2 || (n == 0 && used == 1 && node->count[0] != 0));
    }
    ck_assert_uint_eq(stored, finite_triangles);
    ck_assert_uint_eq(nodes_seen, v.header.node_count);
    ck_assert_uint_eq(max_depth, v.header.depth);
    free(seen);
}

START_TEST(tree_is_well_formed)
{
    uint64_t rng = 3;
    soup s;
    void *bvh;
    size_t i;
    random_soup(&s, 5000, 0.1, &rng);
    bvh = build(&s, NULL);
    check_tree(bvh, 5000);
    free(bvh);
    soup_free(&s);
    /* 1000 copies of one triangle. */
    soup_alloc(&s, 3, 3000);
    s.p[3] = 1.0f;
    s.p[7] = 1.0f;
    for (i = 0; i < 3000; i++)
        s.ix[i] = (uint32_t)(i % 3);
    bvh = build(&s, NULL);
    check_tree(bvh, 1000);
    {
        float o[3] = { 0.2f, 0.2f, -1.0f }, d[3] = { 0, 0, 1 };
        tbn_hit h;
        ck_assert_int_eq(tbn_bvh_raycast(bvh, o, d, 0.0f, INFINITY, &h), 1);
        ck_assert_uint_eq(h.triangle, 0); /* the lowest of equal hits */
    }
    free(bvh);
    soup_free(&s);
    /* Sizes from 1e-6 to 1: one triangle in each decade, many of the small. */
    random_soup(&s, 4000, 1.0, &rng);
    for (i = 0; i < 4000; i++) {
        double scale = pow(10.0, -6.0 * test_rand_unit(&rng));
        int k;
        for (k = 3; k < 9; k++)
            s.p[9 * i + k] = (float)(s.p[9 * i + k % 3] + (s.p[9 * i + k] - s.p[9 * i + k % 3]) * scale);
    }
    bvh = build(&s, NULL);
    check_tree(bvh, 4000);
    for (i = 0; i < 5000; i++) {
        float o[3], d[3];
        int k;
        for (k = 0; k < 3; k++)
            o[k] = (float)(test_rand_unit(&rng) * 3.0 - 1.0);
        random_direction(&rng, d);
        same_answer(bvh, &s, o, d, 0.0f, INFINITY);
    }
    free(bvh);
    soup_free(&s);
}
END_TEST

/* A copy of the built bytes at another address (same residue modulo 4)
 * answers the same; the build is deterministic; unindexed and strided meshes
 * give the same BVH bytes as indexed packed ones. */
START_TEST(copies_and_layouts)
{
    uint64_t rng = 11;
    soup s;
    void *bvh, *bvh2;
    unsigned char *copy;
    size_t size, i;
    float *strided;
    tbn_mesh m;
    random_soup(&s, 800, 0.2, &rng);
    bvh = build(&s, &size);
    bvh2 = build(&s, NULL);
    {
        tbni_bvh_view va, vb;
        ck_assert(tbni_bvh_view_of(bvh, &va) && tbni_bvh_view_of(bvh2, &vb));
        ck_assert_uint_eq(va.header.node_count, vb.header.node_count);
        ck_assert_int_eq(memcmp(va.nodes, vb.nodes, va.header.node_count * sizeof(tbni_bvh_node)), 0);
        ck_assert_int_eq(memcmp(va.records, vb.records, va.header.triangle_count * TBNI_BVH_RECORD), 0);
    }
    copy = (unsigned char *)malloc(size + 16);
    memcpy(copy + 4, bvh, size); /* malloc's alignment plus 4: another residue mod 64 */
    strided = (float *)malloc(s.nv * 5 * sizeof(float));
    for (i = 0; i < s.nv; i++) {
        memcpy(strided + 5 * i, s.p + 3 * i, 12);
        strided[5 * i + 3] = strided[5 * i + 4] = NAN;
    }
    m = mesh_of(&s);
    m.positions = strided;
    m.positions_stride = 20;
    m.indices = NULL;
    memset(bvh2, 0, size);
    ASSERT_STATUS(tbn_bvh_build(&m, bvh2, size), TBN_OK);
    for (i = 0; i < 3000; i++) {
        float o[3], d[3];
        tbn_hit a, b, c;
        int ra, rb, rc, k;
        for (k = 0; k < 3; k++)
            o[k] = (float)(test_rand_unit(&rng) * 3.0 - 1.0);
        random_direction(&rng, d);
        ra = tbn_bvh_raycast(bvh, o, d, 0.0f, INFINITY, &a);
        rb = tbn_bvh_raycast(copy + 4, o, d, 0.0f, INFINITY, &b);
        rc = tbn_bvh_raycast(bvh2, o, d, 0.0f, INFINITY, &c);
        ck_assert_int_eq(ra, rb);
        ck_assert_int_eq(ra, rc);
        if (ra == 1) {
            ck_assert(memcmp(&a, &b, sizeof a) == 0);
            ck_assert(memcmp(&a, &c, sizeof a) == 0);
        }
        ck_assert_int_eq(tbni_bvh_raycast_at(TBNI_LEVEL_SCALAR, bvh, o, d, 0.0f, INFINITY, &b), ra);
    }
    free(strided);
    free(copy);
    free(bvh);
    free(bvh2);
    soup_free(&s);
}
END_TEST

START_TEST(empty_meshes)
{
    soup s = { NULL, NULL, 0, 0 };
    float p[3] = { 0, 0, 0 }, nanp[9] = { NAN, NAN, NAN, 0, 0, 0, 1, 1, 1 };
    uint32_t ix[3] = { 0, 1, 2 };
    tbn_mesh m;
    unsigned char buf[512];
    float o[3] = { 0, 0, -1 }, d[3] = { 0, 0, 1 };
    tbn_hit h;
    memset(&m, 0, sizeof m);
    m.positions = p;
    ck_assert_uint_gt(tbn_bvh_size(&m), 0);
    ck_assert_uint_le(tbn_bvh_size(&m), sizeof buf);
    ASSERT_STATUS(tbn_bvh_build(&m, buf, sizeof buf), TBN_OK);
    ck_assert_int_eq(tbn_bvh_raycast(buf, o, d, -INFINITY, INFINITY, &h), 0);
    check_tree(buf, 0);
    m.indices = ix; /* indexed, no indices */
    m.vertex_count = 1;
    ASSERT_STATUS(tbn_bvh_build(&m, buf, sizeof buf), TBN_OK);
    ck_assert_int_eq(tbn_bvh_raycast(buf, o, d, -INFINITY, INFINITY, &h), 0);
    /* Every triangle non-finite: nothing stored. */
    m.positions = nanp;
    m.vertex_count = 3;
    m.index_count = 3;
    ASSERT_STATUS(tbn_bvh_build(&m, buf, sizeof buf), TBN_OK);
    check_tree(buf, 0);
    ck_assert_int_eq(tbn_bvh_raycast(buf, o, d, -INFINITY, INFINITY, &h), 0);
    (void)s;
}
END_TEST

START_TEST(validation)
{
    float p[9] = { 0, 0, 0, 1, 0, 0, 0, 1, 0 };
    uint32_t ix[3] = { 0, 1, 2 }, bad[3] = { 0, 1, 3 };
    tbn_mesh m;
    size_t size;
    unsigned char *g;
    float o[3] = { 0.2f, 0.2f, -1 }, d[3] = { 0, 0, 1 };
    tbn_hit h;
    memset(&m, 0, sizeof m);
    m.positions = p;
    m.vertex_count = 3;
    m.indices = ix;
    m.index_count = 3;
    size = tbn_bvh_size(&m);
    ck_assert_uint_eq(size, 64 + 63 + 40 + 16 + 56 + 128);
    g = guard_alloc(size);
    ASSERT_STATUS(tbn_bvh_build(NULL, g, size), TBN_E_NULL);
    ASSERT_STATUS(tbn_bvh_build(&m, NULL, size), TBN_E_NULL);
    ASSERT_STATUS(tbn_bvh_build(&m, g, size - 1), TBN_E_RANGE);
    ASSERT_STATUS(tbn_bvh_build(&m, g, 0), TBN_E_RANGE);
    m.positions = NULL;
    ASSERT_STATUS(tbn_bvh_build(&m, g, size), TBN_E_NULL);
    m.positions = p;
    m.positions_stride = 11;
    ASSERT_STATUS(tbn_bvh_build(&m, g, size), TBN_E_RANGE);
    m.positions_stride = SIZE_MAX / 2;
    ASSERT_STATUS(tbn_bvh_build(&m, g, size), TBN_E_RANGE);
    m.positions_stride = 0;
    m.indices = bad;
    ASSERT_STATUS(tbn_bvh_build(&m, g, size), TBN_E_RANGE);
    m.indices = ix;
    m.index_count = 2;
    ASSERT_STATUS(tbn_bvh_build(&m, g, size), TBN_E_RANGE);
    m.index_count = 3;
    m.indices = NULL;
    m.vertex_count = 4;
    ASSERT_STATUS(tbn_bvh_build(&m, g, size), TBN_E_RANGE);
    m.vertex_count = 3;
    m.indices = ix;
    ck_assert(guard_untouched(g, size));
    /* Not a BVH yet. */
    ck_assert_int_eq(tbn_bvh_raycast(g, o, d, 0.0f, INFINITY, &h), 0);
    ASSERT_STATUS(tbn_bvh_build(&m, g, size), TBN_OK);
    ck_assert(guard_intact(g, size));
    ck_assert_int_eq(tbn_bvh_raycast(g, o, d, 0.0f, INFINITY, &h), 1);
    ck_assert_int_eq(tbn_bvh_raycast(NULL, o, d, 0.0f, INFINITY, &h), 0);
    ck_assert_int_eq(tbn_bvh_raycast(g, NULL, d, 0.0f, INFINITY, &h), 0);
    ck_assert_int_eq(tbn_bvh_raycast(g, o, NULL, 0.0f, INFINITY, &h), 0);
    ck_assert_int_eq(tbn_bvh_raycast(g, o, d, 0.0f, INFINITY, NULL), 0);
    guard_free(g);
    /* Hostile sizes: the size function refuses, nothing is read. */
    ck_assert_uint_eq(tbn_bvh_size(NULL), 0);
    m.positions = NULL;
    m.indices = NULL;
    m.index_count = 3 * (size_t)TBNI_BVH_MAX_TRIANGLES + 3;
    m.indices = ix;
    ck_assert_uint_eq(tbn_bvh_size(&m), 0);
    m.index_count = SIZE_MAX;
    ck_assert_uint_eq(tbn_bvh_size(&m), 0);
    m.indices = NULL;
    m.vertex_count = SIZE_MAX - 2;
    ck_assert_uint_eq(tbn_bvh_size(&m), 0);
    m.vertex_count = 3 * (size_t)TBNI_BVH_MAX_TRIANGLES;
    if (SIZE_MAX / 128 > (size_t)TBNI_BVH_MAX_TRIANGLES)
        ck_assert_uint_gt(tbn_bvh_size(&m), 0);
    /* A mesh too large for the size function is refused by the build before
     * anything is read. */
    {
        unsigned char small[256];
        m.positions = p;
        m.vertex_count = SIZE_MAX - 2;
        ASSERT_STATUS(tbn_bvh_build(&m, small, sizeof small), TBN_E_RANGE);
    }
}
END_TEST

/* Arrays at odd byte addresses (positions, indices and the BVH itself) give
 * the same answers as aligned ones. */
START_TEST(unaligned_arrays)
{
    uint64_t rng = 21;
    soup s;
    void *bvh;
    unsigned char *pos, *idx, *buf;
    size_t size, i;
    tbn_mesh m;
    random_soup(&s, 600, 0.3, &rng);
    bvh = build(&s, &size);
    pos = (unsigned char *)malloc(s.nv * 12 + 1);
    idx = (unsigned char *)malloc(s.ni * 4 + 3);
    buf = (unsigned char *)malloc(size + 1);
    memcpy(pos + 1, s.p, s.nv * 12);
    memcpy(idx + 3, s.ix, s.ni * 4);
    m = mesh_of(&s);
    m.positions = (const float *)(const void *)(pos + 1);
    m.indices = (const uint32_t *)(const void *)(idx + 3);
    ASSERT_STATUS(tbn_bvh_build(&m, buf + 1, size), TBN_OK);
    for (i = 0; i < 3000; i++) {
        unsigned char ray[25];
        float o[3], d[3];
        tbn_hit a, b;
        int k, ra, rb;
        for (k = 0; k < 3; k++)
            o[k] = (float)(test_rand_unit(&rng) * 3.0 - 1.0);
        random_direction(&rng, d);
        memcpy(ray + 1, o, 12);
        memcpy(ray + 13, d, 12);
        ra = tbn_bvh_raycast(bvh, o, d, 0.0f, INFINITY, &a);
        rb = tbn_bvh_raycast(buf + 1, (const float *)(const void *)(ray + 1), (const float *)(const void *)(ray + 13),
                             0.0f, INFINITY, &b);
        ck_assert_int_eq(ra, rb);
        if (ra == 1)
            ck_assert(memcmp(&a, &b, sizeof a) == 0);
    }
    free(pos);
    free(idx);
    free(buf);
    free(bvh);
    soup_free(&s);
}
END_TEST

/* Inputs that make SAH peel one triangle a level (sizes and positions in a
 * geometric series) still build within the depth bound, quickly, and answer
 * as the brute force does. */
START_TEST(geometric_series_is_depth_bounded)
{
    uint64_t rng = 8;
    soup s;
    void *bvh;
    size_t n = 6000, i;
    tbni_bvh_view v;
    soup_alloc(&s, 3 * n, 3 * n);
    for (i = 0; i < n; i++) {
        double x = pow(2.0, (double)(i % 200) - 100.0) * (1.0 + (double)i / (double)n);
        float t[9] = { (float)x, 0, 0, (float)(x * 1.5), 0, 0, (float)x, (float)(x * 0.5), (float)(x * 0.01) };
        size_t k;
        memcpy(s.p + 9 * i, t, sizeof t);
        for (k = 0; k < 3; k++)
            s.ix[3 * i + k] = (uint32_t)(3 * i + k);
    }
    bvh = build(&s, NULL);
    check_tree(bvh, n);
    ck_assert(tbni_bvh_view_of(bvh, &v));
    ck_assert_uint_le(v.header.depth, TBNI_BVH_MAX_DEPTH);
    for (i = 0; i < 3000; i++) {
        double x = pow(2.0, (double)(i % 200) - 100.0) * 1.2;
        float o[3] = { (float)x, (float)(x * 0.1), -1.0f }, d[3];
        random_direction(&rng, d);
        d[2] = fabsf(d[2]) + 0.1f;
        same_answer(bvh, &s, o, d, 0.0f, INFINITY);
        o[2] = (float)(x * 0.001);
        d[0] = 0.0f;
        d[1] = 0.0f;
        d[2] = -1.0f;
        same_answer(bvh, &s, o, d, -INFINITY, INFINITY);
    }
    free(bvh);
    soup_free(&s);
}
END_TEST

/* Every level's node kernels give the scalar reference's answer, bit for
 * bit: random soups at several scales (from subnormal to near FLT_MAX
 * corners), rays with zero direction components, axis-aligned and
 * grazing rays, and short, negative and infinite t ranges. The two-ray
 * traversal (this ray with the one before it) gives each ray's answer. */
static void levels_agree_on(const void *bvh, const soup *s, uint64_t *rng, size_t rays, double scale)
{
    size_t r;
    float prev_o[3] = { 0.0f, 0.0f, 0.0f }, prev_d[3] = { 0.0f, 0.0f, 1.0f };
    tbni_bvh_view view;
    ck_assert(tbni_bvh_view_of(bvh, &view));
    for (r = 0; r < rays; r++) {
        float o[3], d[3], t_min = 0.0f, t_max = INFINITY;
        int k, level;
        tbn_hit ref, got;
        int rr;
        for (k = 0; k < 3; k++)
            o[k] = (float)((test_rand_unit(rng) * 3.0 - 1.0) * scale);
        if (r % 3 == 1 && s->ni > 0) {
            size_t tri = (size_t)(test_rand_unit(rng) * (double)(s->ni / 3));
            double b1 = test_rand_unit(rng), b2 = test_rand_unit(rng);
            if (b1 + b2 > 1.0) {
                b1 = 1.0 - b1;
                b2 = 1.0 - b2;
            }
            for (k = 0; k < 3; k++) {
                const float *p0 = s->p + 3 * s->ix[3 * tri], *p1 = s->p + 3 * s->ix[3 * tri + 1];
                const float *p2 = s->p + 3 * s->ix[3 * tri + 2];
                double target = (1.0 - b1 - b2) * p0[k] + b1 * p1[k] + b2 * p2[k];
                d[k] = (float)(target - o[k]);
            }
        } else {
            random_direction(rng, d);
        }
        if (r % 5 == 2)
            d[r % 3] = 0.0f; /* a zero component */
        if (r % 11 == 4) {
            d[(r + 1) % 3] = 0.0f; /* along an axis */
            d[r % 3] = 0.0f;
            if (d[(r + 2) % 3] == 0.0f)
                d[(r + 2) % 3] = 1.0f;
        }
        if (r % 7 == 3) {
            t_min = (float)(test_rand_unit(rng) * scale);
            t_max = t_min + (float)(test_rand_unit(rng) * scale);
        } else if (r % 7 == 5) {
            t_min = -INFINITY;
        }
        memset(&ref, 0, sizeof ref);
        rr = tbni_bvh_raycast_at(TBNI_LEVEL_SCALAR, bvh, o, d, t_min, t_max, &ref);
        for (level = 1; level <= (int)TBNI_LEVEL_BEST; level++) {
            int rg;
            if ((int)tbni_level_have((tbni_level)level) != level && level != (int)TBNI_LEVEL_BEST)
                continue;
            memset(&got, 0, sizeof got);
            rg = tbni_bvh_raycast_at((tbni_level)level, bvh, o, d, t_min, t_max, &got);
            ck_assert_msg(rg == rr, "level %d: ray (%.9g %.9g %.9g) + t (%.9g %.9g %.9g): %d, scalar %d", level,
                          o[0], o[1], o[2], d[0], d[1], d[2], rg, rr);
            if (rr == 1)
                ck_assert_msg(memcmp(&got, &ref, sizeof got) == 0, "level %d: another hit than the scalar level's",
                              level);
        }
        {
            const float pair_o[2][3] = { { o[0], o[1], o[2] }, { prev_o[0], prev_o[1], prev_o[2] } };
            const float pair_d[2][3] = { { d[0], d[1], d[2] }, { prev_d[0], prev_d[1], prev_d[2] } };
            tbn_hit prev_ref, pair[2];
            int prev_rr = tbni_bvh_raycast_at(TBNI_LEVEL_SCALAR, bvh, prev_o, prev_d, t_min, t_max, &prev_ref);
            for (level = 0; level <= (int)TBNI_LEVEL_BEST; level++) {
                int found[2] = { -5, -5 };
                if ((int)tbni_level_have((tbni_level)level) != level && level != (int)TBNI_LEVEL_BEST)
                    continue;
                memset(pair, 0, sizeof pair);
                tbni_bvh_cast2(&view, tbni_bvh_kernel_of((tbni_level)level), tbni_bvh_kernel2_of((tbni_level)level),
                               pair_o, pair_d, t_min, t_max, pair, found);
                ck_assert_msg(found[0] == rr && found[1] == prev_rr, "level %d pair: %d %d, alone %d %d", level,
                              found[0], found[1], rr, prev_rr);
                if (rr == 1)
                    ck_assert(memcmp(&pair[0], &ref, sizeof ref) == 0);
                if (prev_rr == 1)
                    ck_assert(memcmp(&pair[1], &prev_ref, sizeof prev_ref) == 0);
            }
        }
        memcpy(prev_o, o, sizeof prev_o);
        memcpy(prev_d, d, sizeof prev_d);
    }
}

START_TEST(levels_agree)
{
    static const double scales[4] = { 1.0, 1e-40, 1e36, 1e-20 };
    uint64_t rng = 0x1E7E1u + (uint64_t)_i;
    soup s;
    void *bvh;
    size_t i, rays = test_rays() / 4;
    random_soup(&s, 3000, 0.1, &rng);
    for (i = 0; i < s.nv * 3; i++)
        s.p[i] = (float)((double)s.p[i] * scales[_i]);
    bvh = build(&s, NULL);
    levels_agree_on(bvh, &s, &rng, rays, scales[_i]);
    free(bvh);
    soup_free(&s);
    /* A closed mesh: rays through its shared edges and vertices. */
    icosphere(&s, 4);
    bvh = build(&s, NULL);
    levels_agree_on(bvh, &s, &rng, rays / 4, 1.0);
    free(bvh);
    soup_free(&s);
}
END_TEST

static Suite *bvh_suite(void)
{
    Suite *s = suite_create("bvh");
    TCase *core = tcase_create("core");
    TCase *limits = tcase_create("limits");
    tcase_set_timeout(core, 120);
    tcase_set_timeout(limits, 60);
    tcase_add_loop_test(core, soup_matches_brute_force, 0, 4);
    tcase_add_test(core, woop_agrees_with_moller_trumbore);
    tcase_add_test(core, closed_icosphere_has_no_cracks);
    tcase_add_test(core, cube_grid_edges_and_vertices);
    tcase_add_test(core, faces_and_t_ranges);
    tcase_add_test(core, tree_is_well_formed);
    tcase_add_test(core, copies_and_layouts);
    tcase_add_loop_test(core, levels_agree, 0, 4);
    tcase_add_test(limits, non_finite_rays_miss);
    tcase_add_test(limits, degenerate_huge_and_tiny);
    tcase_add_test(limits, empty_meshes);
    tcase_add_test(limits, validation);
    tcase_add_test(limits, unaligned_arrays);
    tcase_add_test(limits, geometric_series_is_depth_bounded);
    suite_add_tcase(s, core);
    suite_add_tcase(s, limits);
    return s;
}

int main(void)
{
    return test_run_suite(bvh_suite());
}
