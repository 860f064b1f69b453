/* Surfaces, texel maps and normal-map spaces. Coverage is checked against
 * expectations worked out by hand (grid cells split along their diagonals)
 * and against an exact integer point-in-triangle test written here; frames
 * against the shader formulas written out in the tests. */
#include <config.h>

#include <float.h>

#include "testutil.h"
#include "texel_internal.h"

/* The references here are double expressions over the library's float
 * outputs: every such promotion is intended. */
#pragma GCC diagnostic ignored "-Wdouble-promotion"

#define PI 3.14159265358979323846

/* ---- Meshes ---- */

typedef struct test_mesh {
    float *positions, *normals, *texcoords;
    uint32_t *indices;
    size_t vertex_count, index_count;
} test_mesh;

static tbn_mesh as_mesh(const test_mesh *m)
{
    tbn_mesh mesh;
    memset(&mesh, 0, sizeof mesh);
    mesh.positions = m->positions;
    mesh.normals = m->normals;
    mesh.texcoords = m->texcoords;
    mesh.vertex_count = m->vertex_count;
    mesh.indices = m->indices;
    mesh.index_count = m->index_count;
    return mesh;
}

static void mesh_alloc(test_mesh *m, size_t vertices, size_t indices)
{
    m->positions = (float *)calloc(vertices * 3 + 1, sizeof(float));
    m->normals = (float *)calloc(vertices * 3 + 1, sizeof(float));
    m->texcoords = (float *)calloc(vertices * 2 + 1, sizeof(float));
    m->indices = (uint32_t *)calloc(indices + 1, sizeof(uint32_t));
    m->vertex_count = vertices;
    m->index_count = indices;
}

static void mesh_free(test_mesh *m)
{
    free(m->positions);
    free(m->normals);
    free(m->texcoords);
    free(m->indices);
}

/* An (n+1) x (n+1) vertex grid over [0,1]^2 in UV (and in the plane z = 0),
 * each cell (i, j) split into triangle 2 (j n + i), corners (i,j) (i+1,j)
 * (i+1,j+1), and triangle 2 (j n + i) + 1, corners (i,j) (i+1,j+1) (i,j+1). */
static void grid_mesh(test_mesh *m, unsigned n)
{
    unsigned i, j;
    size_t k = 0;
    mesh_alloc(m, (size_t)(n + 1) * (n + 1), (size_t)n * n * 6);
    for (j = 0; j <= n; j++)
        for (i = 0; i <= n; i++) {
            size_t v = (size_t)j * (n + 1) + i;
            m->texcoords[2 * v] = (float)i / (float)n;
            m->texcoords[2 * v + 1] = (float)j / (float)n;
            m->positions[3 * v] = (float)i / (float)n;
            m->positions[3 * v + 1] = (float)j / (float)n;
            m->normals[3 * v + 2] = 1.0f;
        }
    for (j = 0; j < n; j++)
        for (i = 0; i < n; i++) {
            uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
            m->indices[k++] = a; m->indices[k++] = b; m->indices[k++] = d;
            m->indices[k++] = a; m->indices[k++] = d; m->indices[k++] = c;
        }
}

/* A latitude-longitude sphere (radius 1), u around, v from pole to pole, the
 * seam and the poles split so that UVs are continuous per triangle. */
static void sphere_mesh(test_mesh *m, unsigned seg_u, unsigned seg_v)
{
    unsigned i, j;
    size_t k = 0;
    mesh_alloc(m, (size_t)(seg_u + 1) * (seg_v + 1), (size_t)seg_u * seg_v * 6);
    for (j = 0; j <= seg_v; j++)
        for (i = 0; i <= seg_u; i++) {
            size_t v = (size_t)j * (seg_u + 1) + i;
            double u = (i + (j == 0 || j == seg_v ? 0.5 : 0.0)) / seg_u, t = (double)j / seg_v;
            double phi = 2 * PI * u, theta = PI * t;
            m->positions[3 * v] = (float)(sin(theta) * cos(phi));
            m->positions[3 * v + 1] = (float)cos(theta);
            m->positions[3 * v + 2] = (float)(sin(theta) * sin(phi));
            memcpy(m->normals + 3 * v, m->positions + 3 * v, 3 * sizeof(float));
            m->texcoords[2 * v] = (float)u;
            m->texcoords[2 * v + 1] = (float)(0.02 + 0.96 * t);
        }
    for (j = 0; j < seg_v; j++)
        for (i = 0; i < seg_u; i++) {
            uint32_t a = j * (seg_u + 1) + i, b = a + 1, c = a + seg_u + 1, d = c + 1;
            if (j != 0) {
                m->indices[k++] = a; m->indices[k++] = c; m->indices[k++] = b;
            }
            if (j != seg_v - 1) {
                m->indices[k++] = b; m->indices[k++] = c; m->indices[k++] = d;
            }
        }
    m->index_count = k;
}

/* A torus (radii 1 and 0.35), u around the ring, v around the tube. */
static void torus_mesh(test_mesh *m, unsigned seg_u, unsigned seg_v)
{
    unsigned i, j;
    size_t k = 0;
    mesh_alloc(m, (size_t)(seg_u + 1) * (seg_v + 1), (size_t)seg_u * seg_v * 6);
    for (j = 0; j <= seg_v; j++)
        for (i = 0; i <= seg_u; i++) {
            size_t v = (size_t)j * (seg_u + 1) + i;
            double u = (double)i / seg_u, t = (double)j / seg_v;
            double a = 2 * PI * u, b = 2 * PI * t, r = 1 + 0.35 * cos(b);
            m->positions[3 * v] = (float)(r * cos(a));
            m->positions[3 * v + 1] = (float)(0.35 * sin(b));
            m->positions[3 * v + 2] = (float)(r * sin(a));
            m->normals[3 * v] = (float)(cos(b) * cos(a));
            m->normals[3 * v + 1] = (float)sin(b);
            m->normals[3 * v + 2] = (float)(cos(b) * sin(a));
            m->texcoords[2 * v] = (float)u;
            m->texcoords[2 * v + 1] = (float)t;
        }
    for (j = 0; j < seg_v; j++)
        for (i = 0; i < seg_u; i++) {
            uint32_t a = j * (seg_u + 1) + i, b = a + 1, c = a + seg_u + 1, d = c + 1;
            m->indices[k++] = a; m->indices[k++] = c; m->indices[k++] = b;
            m->indices[k++] = b; m->indices[k++] = c; m->indices[k++] = d;
        }
}

static tbn_texel *texel_map(const test_mesh *m, uint32_t w, uint32_t h)
{
    tbn_mesh mesh = as_mesh(m);
    tbn_texel *t = (tbn_texel *)malloc((size_t)w * h * sizeof(tbn_texel));
    ck_assert_ptr_nonnull(t);
    ASSERT_STATUS(tbn_texel_map(&mesh, w, h, 0, h, t), TBN_OK);
    return t;
}

/* The centre's UV from a texel's barycentrics, against the centre itself. */
static void assert_reproduces_centre(const test_mesh *m, const tbn_texel *t, uint32_t c, uint32_t r, uint32_t w,
                                     uint32_t h, double tol)
{
    const uint32_t *ix = m->indices + 3 * (size_t)t->triangle;
    double w0 = 1.0 - (double)t->b1 - (double)t->b2, k;
    for (k = 0; k < 2; k++) {
        int a = (int)k;
        double uv = w0 * m->texcoords[2 * ix[0] + a] + (double)t->b1 * m->texcoords[2 * ix[1] + a] +
                    (double)t->b2 * m->texcoords[2 * ix[2] + a];
        double centre = a == 0 ? (c + 0.5) / w : (r + 0.5) / h;
        ASSERT_NEAR(uv, centre, tol);
    }
}

/* ---- tbn_texel_map ---- */

/* Texel (c, r) of a w x h map over the n-cell grid: its centre in cell units
 * is ((2c + 1) n / 2w, (2r + 1) n / 2h). Writing X = (2c + 1) n and
 * Y = (2r + 1) n, the cell is (X div 2w, Y div 2h) and the fractions are
 * fx = (X mod 2w) / 2w, fy = (Y mod 2h) / 2h. Each cell's first triangle
 * (corners (0,0) (1,0) (1,1)) holds fy <= fx: its edges from (1,0) to (1,1)
 * and along the bottom are the ones the top-left rule gives away, and the
 * diagonal is its top-left edge (rows grow downwards), so a centre on the
 * diagonal is the first triangle's. Fractions are never 0 here (centres are
 * off the grid lines when 2w does not divide X, checked below). */
static void check_grid_map(unsigned n, uint32_t w, uint32_t h)
{
    test_mesh m;
    tbn_texel *t;
    uint32_t c, r;
    grid_mesh(&m, n);
    t = texel_map(&m, w, h);
    for (r = 0; r < h; r++)
        for (c = 0; c < w; c++) {
            uint64_t X = (2ull * c + 1) * n, Y = (2ull * r + 1) * n;
            uint64_t ci = X / (2ull * w), ri = Y / (2ull * h), fx = X % (2ull * w), fy = Y % (2ull * h);
            uint32_t want;
            const tbn_texel *got = &t[(size_t)r * w + c];
            if (fx == 0 || fy == 0)
                continue; /* on a grid line: the other tests cover shared edges */
            /* fy / 2h <= fx / 2w */
            want = (uint32_t)(2 * (ri * n + ci) + (fy * w <= fx * h ? 0 : 1));
            ck_assert_msg(got->triangle == want, "%ux%u map over %u cells: texel (%u, %u) is %u, expected %u", w,
                          h, n, c, r, got->triangle, want);
            assert_reproduces_centre(&m, got, c, r, w, h, 1e-6);
        }
    free(t);
    mesh_free(&m);
}

START_TEST(grid_covers_every_centre_once)
{
    check_grid_map(64, 128, 128);
    check_grid_map(64, 256, 256);
    check_grid_map(64, 200, 200);
    check_grid_map(64, 97, 131);
    check_grid_map(64, 1, 300);
    check_grid_map(64, 300, 1);
    check_grid_map(3, 7, 5);
}
END_TEST

/* Rasterises each triangle of m alone and counts, per texel, how many
 * claim it: the double coverage that the lowest-index rule would hide. */
static unsigned *coverage_counts(const test_mesh *m, uint32_t w, uint32_t h)
{
    unsigned *count = (unsigned *)calloc((size_t)w * h, sizeof(unsigned));
    tbn_texel *t = (tbn_texel *)malloc((size_t)w * h * sizeof(tbn_texel));
    tbn_mesh one = as_mesh(m);
    size_t tri, i;
    ck_assert_ptr_nonnull(count);
    ck_assert_ptr_nonnull(t);
    for (tri = 0; tri < m->index_count / 3; tri++) {
        one.indices = m->indices + 3 * tri;
        one.index_count = 3;
        ASSERT_STATUS(tbn_texel_map(&one, w, h, 0, h, t), TBN_OK);
        for (i = 0; i < (size_t)w * h; i++)
            count[i] += t[i].triangle == 0;
    }
    free(t);
    return count;
}

/* A 15 x 15 grid whose vertices sit on texel centres two texels apart, so
 * that every grid line and every diagonal runs through centres. */
START_TEST(grid_lines_through_centres)
{
    test_mesh m;
    unsigned n = 15, i, j;
    uint32_t w = 32, h = 32, c, r;
    unsigned *count;
    grid_mesh(&m, n);
    for (j = 0; j <= n; j++)
        for (i = 0; i <= n; i++) {
            size_t v = (size_t)j * (n + 1) + i;
            m.texcoords[2 * v] = (float)((2.0 * i + 0.5) / w);
            m.texcoords[2 * v + 1] = (float)((2.0 * j + 0.5) / h);
        }
    count = coverage_counts(&m, w, h);
    /* The union runs from centre 0 to centre 30 on each axis: the centres
     * between are inside, every one exactly once. */
    for (r = 0; r < h; r++)
        for (c = 0; c < w; c++) {
            unsigned k = count[(size_t)r * w + c];
            ck_assert_msg(k <= 1, "texel (%u, %u) covered %u times", c, r, k);
            if (c >= 1 && c <= 29 && r >= 1 && r <= 29)
                ck_assert_msg(k == 1, "texel (%u, %u) inside the grid covered %u times", c, r, k);
            if (c == 31 || r == 31)
                ck_assert_uint_eq(k, 0);
        }
    free(count);
    mesh_free(&m);
}
END_TEST

/* Exact: is the centre of texel (c, r) of a w x h map strictly inside (1),
 * on the boundary (0) or outside (-1) of the triangle with UVs on the
 * 1/512-texel grid, given in those units? */
static int exact_side(const int64_t x[3], const int64_t y[3], uint32_t c, uint32_t r)
{
    int64_t px = 512 * (int64_t)c + 256, py = 512 * (int64_t)r + 256, e[3];
    int k, pos = 0, neg = 0, zero = 0;
    for (k = 0; k < 3; k++) {
        int j = (k + 1) % 3;
        e[k] = (x[j] - x[k]) * (py - y[k]) - (y[j] - y[k]) * (px - x[k]);
        pos += e[k] > 0;
        neg += e[k] < 0;
        zero += e[k] == 0;
    }
    if (pos == 3 || neg == 3)
        return 1;
    if ((pos > 0 && neg > 0) || zero == 3)
        return -1;
    return 0;
}

/* Fans of random triangles around texel centres, corners on texel centres,
 * wound either way: every spoke runs through centres at its own slope.
 * Every centre strictly inside a triangle or on an inner spoke is covered
 * exactly once; no centre twice. */
START_TEST(fans_share_awkward_edges)
{
    enum { W = 256, H = 256, FANS = 36 };
    test_mesh m;
    uint64_t rng = 77;
    unsigned f, total = 0;
    unsigned *count;
    int64_t (*fan_x)[14] = calloc(FANS, sizeof *fan_x), (*fan_y)[14] = calloc(FANS, sizeof *fan_y);
    int spokes[FANS];
    uint32_t c, r;
    mesh_alloc(&m, FANS * 14, FANS * 13 * 3);
    m.index_count = 0;
    for (f = 0; f < FANS; f++) {
        /* Centre of fan f on a 6 x 6 lattice of 40-texel cells. */
        int cx = 20 + 40 * (int)(f % 6), cy = 20 + 40 * (int)(f / 6), n, k, mirror = (int)(f % 2);
        double angles[13];
        int ok = 0;
        uint32_t base = (uint32_t)(f * 14);
        while (!ok) {
            n = 5 + (int)(test_rand_next(&rng) % 8);
            for (k = 0; k < n; k++)
                angles[k] = 2 * PI * test_rand_unit(&rng);
            /* sort */
            for (k = 1; k < n; k++) {
                double a = angles[k];
                int j = k - 1;
                while (j >= 0 && angles[j] > a) {
                    angles[j + 1] = angles[j];
                    j--;
                }
                angles[j + 1] = a;
            }
            ok = 1;
            for (k = 0; k < n; k++) {
                double gap = (k + 1 < n ? angles[k + 1] : angles[0] + 2 * PI) - angles[k];
                if (gap > 0.9 * PI || gap < 0.05)
                    ok = 0;
            }
            if (!ok)
                continue;
            spokes[f] = n;
            fan_x[f][0] = cx;
            fan_y[f][0] = cy;
            for (k = 0; k < n; k++) {
                double len = 6 + 12 * test_rand_unit(&rng);
                fan_x[f][k + 1] = cx + (int64_t)lround(len * cos(angles[k]));
                fan_y[f][k + 1] = cy + (int64_t)lround(len * sin(angles[k]));
                if (fan_x[f][k + 1] == cx && fan_y[f][k + 1] == cy)
                    ok = 0;
            }
            /* Consecutive spokes must turn the same way (no fold). */
            for (k = 0; ok && k < n; k++) {
                int64_t ax = fan_x[f][k + 1] - cx, ay = fan_y[f][k + 1] - cy;
                int64_t bx = fan_x[f][(k + 1) % n + 1] - cx, by = fan_y[f][(k + 1) % n + 1] - cy;
                if (ax * by - ay * bx <= 0)
                    ok = 0;
            }
        }
        for (k = 0; k <= spokes[f]; k++) {
            /* Centres (c + 0.5) / 256 are exact in float. */
            m.texcoords[2 * (base + (uint32_t)k)] = (float)((fan_x[f][k] + 0.5) / W);
            m.texcoords[2 * (base + (uint32_t)k) + 1] = (float)((fan_y[f][k] + 0.5) / H);
        }
        for (k = 0; k < spokes[f]; k++) {
            uint32_t a = base + 1 + (uint32_t)k, b = base + 1 + (uint32_t)((k + 1) % spokes[f]);
            m.indices[m.index_count++] = base;
            m.indices[m.index_count++] = mirror ? b : a;
            m.indices[m.index_count++] = mirror ? a : b;
        }
        total += (unsigned)spokes[f];
    }
    ck_assert_uint_eq(m.index_count, 3 * total);
    count = coverage_counts(&m, W, H);
    for (r = 0; r < H; r++)
        for (c = 0; c < W; c++) {
            unsigned k = count[(size_t)r * W + c];
            int must = 0, s;
            ck_assert_msg(k <= 1, "texel (%u, %u) covered %u times", c, r, k);
            for (f = 0; f < FANS && !must; f++) {
                int nspokes = spokes[f];
                for (s = 0; s < nspokes && !must; s++) {
                    int64_t x[3], y[3];
                    int side;
                    x[0] = 512 * fan_x[f][0] + 256; y[0] = 512 * fan_y[f][0] + 256;
                    x[1] = 512 * fan_x[f][s + 1] + 256; y[1] = 512 * fan_y[f][s + 1] + 256;
                    x[2] = 512 * fan_x[f][(s + 1) % nspokes + 1] + 256;
                    y[2] = 512 * fan_y[f][(s + 1) % nspokes + 1] + 256;
                    side = exact_side(x, y, c, r);
                    if (side == 1)
                        must = 1;
                    else if (side == 0) {
                        /* On spoke 0-1 (shared with the previous triangle)
                         * strictly between its ends, or the fan's centre. */
                        int64_t px = 512 * (int64_t)c + 256, py = 512 * (int64_t)r + 256;
                        int64_t cr = (x[1] - x[0]) * (py - y[0]) - (y[1] - y[0]) * (px - x[0]);
                        int64_t dt = (x[1] - x[0]) * (px - x[0]) + (y[1] - y[0]) * (py - y[0]);
                        int64_t l2 = (x[1] - x[0]) * (x[1] - x[0]) + (y[1] - y[0]) * (y[1] - y[0]);
                        if ((cr == 0 && dt >= 0 && dt < l2) )
                            must = 1;
                    }
                }
            }
            if (must)
                ck_assert_msg(k == 1, "texel (%u, %u) inside a fan covered %u times", c, r, k);
        }
    free(count);
    free(fan_x);
    free(fan_y);
    mesh_free(&m);
}
END_TEST

START_TEST(overlap_lowest_index_wins)
{
    /* Two copies of one triangle and a third overlapping half of it. */
    static const float uv[] = { 0.1f, 0.1f, 0.9f, 0.1f, 0.1f, 0.9f, 0.3f, 0.0f, 1.0f, 0.0f, 1.0f, 1.0f };
    uint32_t idx[] = { 3, 4, 5, 0, 1, 2, 0, 1, 2 };
    test_mesh m;
    tbn_texel *t;
    uint32_t c, r, n = 64;
    mesh_alloc(&m, 6, 9);
    memcpy(m.texcoords, uv, sizeof uv);
    memcpy(m.indices, idx, sizeof idx);
    t = texel_map(&m, n, n);
    for (r = 0; r < n; r++)
        for (c = 0; c < n; c++) {
            double u = (c + 0.5) / n, v = (r + 0.5) / n;
            /* Triangle 0: (0.3,0) (1,0) (1,1): v < u and above the line from
             * (0.3, 0) to (1, 1); triangle 1: u > 0.1, v > 0.1, u + v < 1. */
            int in0 = v < (u - 0.3) / 0.7 - 1e-9, in1 = u > 0.1 + 1e-9 && v > 0.1 + 1e-9 && u + v < 1.0 - 1e-9;
            int out0 = v > (u - 0.3) / 0.7 + 1e-9 || u > 1.0, out1 = u < 0.1 - 1e-9 || v < 0.1 - 1e-9 ||
                                                                    u + v > 1.0 + 1e-9;
            uint32_t got = t[r * n + c].triangle;
            if (in0)
                ck_assert_uint_eq(got, 0);
            else if (out0 && in1)
                ck_assert_uint_eq(got, 1);
            else if (out0 && out1)
                ck_assert_uint_eq(got, TBN_NO_TRIANGLE);
            ck_assert(got != 2);
        }
    free(t);
    mesh_free(&m);
}
END_TEST

START_TEST(slivers_and_single_centres)
{
    enum { N = 64 };
    test_mesh m;
    tbn_texel *t;
    uint64_t rng = 5;
    int trial;
    mesh_alloc(&m, 3, 3);
    m.indices[0] = 0; m.indices[1] = 1; m.indices[2] = 2;
    /* A triangle around one centre only: texel (5, 7). */
    m.texcoords[0] = 5.3f / N; m.texcoords[1] = 7.2f / N;
    m.texcoords[2] = 5.8f / N; m.texcoords[3] = 7.3f / N;
    m.texcoords[4] = 5.5f / N; m.texcoords[5] = 7.9f / N;
    t = texel_map(&m, N, N);
    {
        size_t i, covered = 0;
        for (i = 0; i < N * N; i++)
            covered += t[i].triangle != TBN_NO_TRIANGLE;
        ck_assert_uint_eq(covered, 1);
        ck_assert_uint_eq(t[7 * N + 5].triangle, 0);
        assert_reproduces_centre(&m, &t[7 * N + 5], 5, 7, N, N, 1e-6);
    }
    free(t);
    /* Slivers: long, thinner than a texel, corners on the 1/256-texel grid
     * (so snapping keeps them), against the exact test. */
    for (trial = 0; trial < 200; trial++) {
        int64_t x[3], y[3];
        uint32_t c, r;
        int k;
        x[0] = (int64_t)(test_rand_next(&rng) % (N * 256));
        y[0] = (int64_t)(test_rand_next(&rng) % (N * 256));
        x[1] = (int64_t)(test_rand_next(&rng) % (N * 256));
        y[1] = (int64_t)(test_rand_next(&rng) % (N * 256));
        /* The third corner a fraction of a texel off the midpoint. */
        x[2] = (x[0] + x[1]) / 2 + (int64_t)(test_rand_next(&rng) % 150) - 75;
        y[2] = (y[0] + y[1]) / 2 + (int64_t)(test_rand_next(&rng) % 150) - 75;
        for (k = 0; k < 3; k++) {
            m.texcoords[2 * k] = (float)((double)x[k] / (256.0 * N));
            m.texcoords[2 * k + 1] = (float)((double)y[k] / (256.0 * N));
            /* exact_side works in 1/512 texel */
            x[k] *= 2;
            y[k] *= 2;
        }
        t = texel_map(&m, N, N);
        for (r = 0; r < N; r++)
            for (c = 0; c < N; c++) {
                int side = exact_side(x, y, c, r);
                const tbn_texel *got = &t[r * N + c];
                if (side == 1) {
                    ck_assert_msg(got->triangle == 0, "sliver %d misses texel (%u, %u)", trial, c, r);
                    assert_reproduces_centre(&m, got, c, r, N, N, 1e-6);
                    ck_assert(got->b1 >= 0 && got->b2 >= 0 && got->b1 + got->b2 <= 1.000001f);
                } else if (side == -1) {
                    ck_assert_msg(got->triangle == TBN_NO_TRIANGLE, "sliver %d covers texel (%u, %u)", trial, c,
                                  r);
                }
            }
        free(t);
    }
    mesh_free(&m);
}
END_TEST

START_TEST(degenerate_and_non_finite_cover_nothing)
{
    const float bad[][6] = {
        { 0.1f, 0.1f, 0.5f, 0.5f, 0.9f, 0.9f },      /* collinear */
        { 0.3f, 0.3f, 0.3f, 0.3f, 0.3f, 0.3f },      /* one point */
        { NAN, 0.1f, 0.9f, 0.1f, 0.1f, 0.9f },
        { 0.1f, 0.1f, INFINITY, 0.1f, 0.1f, 0.9f },
        { 0.1f, 0.1f, 0.9f, 0.1f, 0.1f, -INFINITY },
        { 0.5f, 0.5f, 0.5f + 1e-9f, 0.5f, 0.5f, 0.5f + 1e-9f }, /* zero after snapping */
    };
    test_mesh m;
    size_t k, i;
    mesh_alloc(&m, 3, 3);
    m.indices[0] = 0; m.indices[1] = 1; m.indices[2] = 2;
    for (k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        tbn_texel *t;
        memcpy(m.texcoords, bad[k], sizeof bad[k]);
        t = texel_map(&m, 32, 32);
        for (i = 0; i < 32 * 32; i++)
            ck_assert_uint_eq(t[i].triangle, TBN_NO_TRIANGLE);
        free(t);
    }
    mesh_free(&m);
}
END_TEST

START_TEST(outside_the_map_is_clipped)
{
    /* A big square split along its diagonal, close and then far beyond the
     * clip box: every texel once, barycentrics reproduce the centres. */
    static const double scale[] = { 3.0, 1e4, 1e9, 1e30 };
    test_mesh m;
    size_t s, i;
    mesh_alloc(&m, 4, 6);
    m.indices[0] = 0; m.indices[1] = 1; m.indices[2] = 2;
    m.indices[3] = 0; m.indices[4] = 2; m.indices[5] = 3;
    for (s = 0; s < sizeof scale / sizeof scale[0]; s++) {
        unsigned *count;
        tbn_texel *t;
        float a = (float)-scale[s], b = (float)scale[s] * 0.75f;
        m.texcoords[0] = a; m.texcoords[1] = a * 0.5f;
        m.texcoords[2] = b; m.texcoords[3] = a;
        m.texcoords[4] = b; m.texcoords[5] = b;
        m.texcoords[6] = a; m.texcoords[7] = b * 1.25f;
        count = coverage_counts(&m, 40, 24);
        for (i = 0; i < 40 * 24; i++)
            ck_assert_msg(count[i] == 1, "scale %g: texel %zu covered %u times", scale[s], i, count[i]);
        free(count);
        t = texel_map(&m, 40, 24);
        if (scale[s] < 1e5)
            for (i = 0; i < 40 * 24; i++)
                assert_reproduces_centre(&m, &t[i], (uint32_t)(i % 40), (uint32_t)(i / 40), 40, 24,
                                         1e-6 * scale[s]);
        free(t);
    }
    mesh_free(&m);
}
END_TEST

START_TEST(rows_split_any_way)
{
    test_mesh m;
    tbn_texel *whole, *parts;
    uint64_t rng = 11;
    uint32_t w = 75, h = 61;
    int trial;
    torus_mesh(&m, 13, 7);
    whole = texel_map(&m, w, h);
    parts = (tbn_texel *)malloc((size_t)w * h * sizeof(tbn_texel));
    for (trial = 0; trial < 20; trial++) {
        tbn_mesh mesh = as_mesh(&m);
        uint32_t row = 0;
        memset(parts, 0x5A, (size_t)w * h * sizeof(tbn_texel));
        while (row < h) {
            uint32_t end = row + (uint32_t)(test_rand_next(&rng) % 9);
            if (end > h)
                end = h;
            ASSERT_STATUS(tbn_texel_map(&mesh, w, h, row, end, parts), TBN_OK);
            row = end;
        }
        ck_assert(memcmp(whole, parts, (size_t)w * h * sizeof(tbn_texel)) == 0);
    }
    free(whole);
    free(parts);
    mesh_free(&m);
}
END_TEST

/* Layouts for the kernels: random triangles overlapping each other (some
 * reaching far past the map, so that they are clipped), slivers, and a
 * jittered grid whose spans start and end at every column. */
static void kernel_mesh(test_mesh *m, int kind, uint64_t *rng)
{
    size_t n = kind == 2 ? 0 : 300, t, k;
    if (kind == 2) {
        unsigned cells = 9, i, j;
        grid_mesh(m, cells);
        for (j = 1; j < cells; j++)
            for (i = 1; i < cells; i++) {
                size_t v = (size_t)j * (cells + 1) + i;
                m->texcoords[2 * v] += (float)((test_rand_unit(rng) - 0.5) * 0.6 / cells);
                m->texcoords[2 * v + 1] += (float)((test_rand_unit(rng) - 0.5) * 0.6 / cells);
            }
        return;
    }
    mesh_alloc(m, 3 * n, 3 * n);
    for (t = 0; t < n; t++) {
        double cu = test_rand_unit(rng) * 1.4 - 0.2, cv = test_rand_unit(rng) * 1.4 - 0.2;
        double a = test_rand_unit(rng) * 6.283185307179586, len = test_rand_unit(rng) * 0.9;
        for (k = 0; k < 3; k++) {
            double u, v;
            if (kind == 0) {
                double reach = t % 17 == 0 ? 3e6 : 1.0;
                u = cu + (test_rand_unit(rng) - 0.5) * reach;
                v = cv + (test_rand_unit(rng) - 0.5) * reach;
            } else {
                u = cu + (k == 0 ? 0.0 : len * cos(a) + (k == 2 ? 1e-4 * test_rand_unit(rng) : 0.0));
                v = cv + (k == 0 ? 0.0 : len * sin(a) + (k == 2 ? 1e-4 * test_rand_unit(rng) : 0.0));
            }
            m->texcoords[2 * (3 * t + k)] = (float)u;
            m->texcoords[2 * (3 * t + k) + 1] = (float)v;
            m->indices[3 * t + k] = (uint32_t)(3 * t + k);
        }
    }
}

/* Every kernel level this build and CPU have gives the reference's bits,
 * over maps narrower than a block, odd widths, and rows split at random. */
START_TEST(kernels_match_scalar)
{
    static const uint32_t sizes[][2] = {{1, 37}, {2, 9}, {3, 40}, {5, 5}, {64, 64}, {97, 61}, {250, 3}};
    uint64_t rng = 101 + (uint64_t)_i;
    test_mesh m;
    size_t s;
    kernel_mesh(&m, _i, &rng);
    for (s = 0; s < sizeof sizes / sizeof sizes[0]; s++) {
        tbn_mesh mesh = as_mesh(&m);
        uint32_t w = sizes[s][0], h = sizes[s][1], row;
        size_t bytes = (size_t)w * h * sizeof(tbn_texel);
        tbn_texel *scalar = (tbn_texel *)malloc(bytes), *got = (tbn_texel *)malloc(bytes);
        int level;
        ck_assert_ptr_nonnull(scalar);
        ck_assert_ptr_nonnull(got);
        ASSERT_STATUS(tbni_texel_map_at(TBNI_LEVEL_SCALAR, &mesh, w, h, 0, h, scalar), TBN_OK);
        for (level = TBNI_LEVEL_SSE2; level <= TBNI_LEVEL_BEST; level++) {
            if (level != TBNI_LEVEL_BEST && (int)tbni_level_have((tbni_level)level) != level)
                continue;
            memset(got, 0x5A, bytes);
            for (row = 0; row < h;) {
                uint32_t end = row + 1 + (uint32_t)(test_rand_next(&rng) % 12);
                end = end > h ? h : end;
                ASSERT_STATUS(tbni_texel_map_at((tbni_level)level, &mesh, w, h, row, end, got), TBN_OK);
                row = end;
            }
            ck_assert_msg(memcmp(scalar, got, bytes) == 0, "layout %d, %ux%u, level %s", _i, w, h,
                          tbni_level_name(tbni_level_have((tbni_level)level)));
        }
        free(scalar);
        free(got);
    }
    mesh_free(&m);
}
END_TEST

/* The check of a texel map's entries, at every level this build and CPU
 * have, against what each planted entry is: counts around every vector
 * width, each entry kind at each position. */
START_TEST(texel_checks_at_every_level)
{
    enum { MAX = 70, KINDS = 11 };
    static const size_t triangles = 1000;
    tbn_texel t[MAX];
    uint64_t rng = 77;
    size_t count, at, i;
    int kind, level;
    for (count = 1; count <= MAX; count++)
        for (kind = 0; kind < KINDS; kind++)
            for (at = 0; at < count; at++) {
                bool valid = true;
                size_t limit = triangles;
                for (i = 0; i < count; i++) {
                    /* The background: covered texels, and uncovered ones
                     * whose weights are anything. */
                    uint64_t r = test_rand_next(&rng);
                    t[i].triangle = r % 5 == 0 ? TBN_NO_TRIANGLE : (uint32_t)(r % triangles);
                    t[i].b1 = t[i].triangle == TBN_NO_TRIANGLE && r % 3 == 0 ? NAN : 0.25f;
                    t[i].b2 = t[i].triangle == TBN_NO_TRIANGLE && r % 7 == 0 ? -INFINITY : 0.5f;
                }
                /* Each kind plants a covered texel with finite weights
                 * but for what it changes. */
                t[at].b1 = 0.125f;
                t[at].b2 = 0.75f;
                switch (kind) {
                case 0: t[at].triangle = (uint32_t)triangles; valid = false; break;
                case 1: t[at].triangle = UINT32_MAX - 1u; valid = false; break;
                case 2: t[at].triangle = 3; t[at].b1 = NAN; valid = false; break;
                case 3: t[at].triangle = 3; t[at].b2 = INFINITY; valid = false; break;
                case 4: t[at].triangle = 3; t[at].b1 = -INFINITY; valid = false; break;
                case 5: t[at].triangle = 3; t[at].b2 = FLT_MAX; t[at].b1 = -FLT_MAX; break;
                case 6: t[at].triangle = TBN_NO_TRIANGLE; t[at].b1 = NAN; t[at].b2 = INFINITY; break;
                case 7: t[at].triangle = (uint32_t)triangles - 1u; break;
                case 8: t[at].triangle = 0; t[at].b1 = FLT_TRUE_MIN; t[at].b2 = -0.0f; break;
                case 9: t[at].triangle = 0; t[at].b2 = NAN; limit = 0; valid = false; break;
                default: /* Past 2^32 - 1 triangles, every index is below the count. */
                    t[at].triangle = UINT32_MAX - 1u;
                    limit = SIZE_MAX;
                    break;
                }
                if (limit == 0)
                    for (i = 0; i < count; i++)
                        t[i].triangle = i == at ? 0 : TBN_NO_TRIANGLE;
                for (level = TBNI_LEVEL_SCALAR; level <= TBNI_LEVEL_BEST; level++) {
                    if (level != TBNI_LEVEL_BEST && (int)tbni_level_have((tbni_level)level) != level)
                        continue;
                    ck_assert_msg(tbni_texels_valid_at((tbni_level)level, t, count, limit) == valid,
                                  "count %zu, kind %d at %zu, level %s", count, kind, at,
                                  tbni_level_name(tbni_level_have((tbni_level)level)));
                }
            }
}
END_TEST

START_TEST(texel_map_validation)
{
    test_mesh m;
    tbn_mesh mesh;
    size_t bytes = 16 * 16 * sizeof(tbn_texel);
    unsigned char *g = guard_alloc(bytes);
    tbn_texel *t = (tbn_texel *)g;
    grid_mesh(&m, 4);
    mesh = as_mesh(&m);
    ASSERT_STATUS(tbn_texel_map(NULL, 16, 16, 0, 16, t), TBN_E_NULL);
    ASSERT_STATUS(tbn_texel_map(&mesh, 16, 16, 0, 16, NULL), TBN_E_NULL);
    ASSERT_STATUS(tbn_texel_map(&mesh, 0, 16, 0, 16, t), TBN_E_RANGE);
    ASSERT_STATUS(tbn_texel_map(&mesh, 16, 0, 0, 0, t), TBN_E_RANGE);
    ASSERT_STATUS(tbn_texel_map(&mesh, TBN_TEXEL_MAP_MAX_SIZE + 1, 1, 0, 1, t), TBN_E_RANGE);
    ASSERT_STATUS(tbn_texel_map(&mesh, 16, 16, 5, 4, t), TBN_E_RANGE);
    ASSERT_STATUS(tbn_texel_map(&mesh, 16, 16, 0, 17, t), TBN_E_RANGE);
    mesh.texcoords_stride = 4;
    ASSERT_STATUS(tbn_texel_map(&mesh, 16, 16, 0, 16, t), TBN_E_RANGE);
    mesh = as_mesh(&m);
    mesh.texcoords = NULL;
    ASSERT_STATUS(tbn_texel_map(&mesh, 16, 16, 0, 16, t), TBN_E_NULL);
    mesh = as_mesh(&m);
    m.indices[7] = (uint32_t)m.vertex_count;
    ASSERT_STATUS(tbn_texel_map(&mesh, 16, 16, 0, 16, t), TBN_E_RANGE);
    m.indices[7] = 0;
    mesh.index_count = 7;
    ASSERT_STATUS(tbn_texel_map(&mesh, 16, 16, 0, 16, t), TBN_E_RANGE);
    mesh = as_mesh(&m);
    mesh.indices = NULL;
    mesh.vertex_count = 25; /* not a multiple of 3 */
    ASSERT_STATUS(tbn_texel_map(&mesh, 16, 16, 0, 16, t), TBN_E_RANGE);
    ASSERT_STATUS(tbn_texel_map(&mesh, 1u << 20, 1u << 20, 0, 0, (tbn_texel *)(UINTPTR_MAX - 64)), TBN_E_RANGE);
    ck_assert(guard_untouched(g, bytes));
    mesh = as_mesh(&m);
    ASSERT_STATUS(tbn_texel_map(&mesh, 16, 16, 3, 3, t), TBN_OK);
    ck_assert(guard_untouched(g, bytes));
    ASSERT_STATUS(tbn_texel_map(&mesh, 16, 16, 3, 5, t), TBN_OK);
    ck_assert(guard_intact(g, bytes));
    ck_assert(g[0] == GUARD_FILL && g[3 * 16 * sizeof(tbn_texel) - 1] == GUARD_FILL);
    ck_assert(g[5 * 16 * sizeof(tbn_texel)] == GUARD_FILL);
    guard_free(g);
    mesh_free(&m);
}
END_TEST

/* ---- tbn_texel_dilate ---- */

static void dilate(const test_mesh *m, tbn_texel *t, uint32_t w, uint32_t h, uint32_t radius)
{
    tbn_mesh mesh = as_mesh(m);
    size_t size = tbn_texel_dilate_scratch_size(w, h);
    void *scratch = malloc(size);
    ck_assert_ptr_nonnull(scratch);
    ASSERT_STATUS(tbn_texel_dilate(&mesh, t, w, h, radius, scratch, size), TBN_OK);
    free(scratch);
}

/* Islands, then padding by radius, against a brute-force search: every empty
 * texel within the radius takes a triangle of a covered texel at the least
 * Chebyshev distance, with weights in [0, 1] at the footprint's nearest point
 * (no sampled point of the triangle nearer); farther texels stay empty. */
START_TEST(dilate_matches_brute_force)
{
    enum { W = 48, H = 40 };
    static const float uv[] = { 0.10f, 0.10f, 0.30f, 0.12f, 0.15f, 0.35f,
                                0.70f, 0.20f, 0.90f, 0.60f, 0.60f, 0.45f,
                                0.40f, 0.80f, 0.55f, 0.82f, 0.41f, 0.95f };
    static const uint32_t radii[] = { 1, 2, 5, 40 };
    test_mesh m;
    tbn_texel *base, *t;
    size_t ri;
    mesh_alloc(&m, 9, 9);
    memcpy(m.texcoords, uv, sizeof uv);
    for (ri = 0; ri < 9; ri++)
        m.indices[ri] = (uint32_t)ri;
    base = texel_map(&m, W, H);
    t = (tbn_texel *)malloc(sizeof(tbn_texel) * W * H);
    for (ri = 0; ri < sizeof radii / sizeof radii[0]; ri++) {
        uint32_t radius = radii[ri];
        int c, r;
        memcpy(t, base, sizeof(tbn_texel) * W * H);
        dilate(&m, t, W, H, radius);
        for (r = 0; r < H; r++)
            for (c = 0; c < W; c++) {
                const tbn_texel *got = &t[r * W + c];
                int best = INT32_MAX, cc, rr, ok = 0;
                if (base[r * W + c].triangle != TBN_NO_TRIANGLE) {
                    ck_assert(memcmp(got, &base[r * W + c], sizeof *got) == 0);
                    continue;
                }
                for (rr = 0; rr < H; rr++)
                    for (cc = 0; cc < W; cc++)
                        if (base[rr * W + cc].triangle != TBN_NO_TRIANGLE) {
                            int d = abs(cc - c) > abs(rr - r) ? abs(cc - c) : abs(rr - r);
                            best = d < best ? d : best;
                        }
                if (best > (int)radius) {
                    ck_assert_uint_eq(got->triangle, TBN_NO_TRIANGLE);
                    continue;
                }
                ck_assert_msg(got->triangle != TBN_NO_TRIANGLE, "radius %u: texel (%d, %d) at %d not padded",
                              radius, c, r, best);
                for (rr = 0; rr < H && !ok; rr++)
                    for (cc = 0; cc < W && !ok; cc++) {
                        int d = abs(cc - c) > abs(rr - r) ? abs(cc - c) : abs(rr - r);
                        ok = d == best && base[rr * W + cc].triangle == got->triangle;
                    }
                ck_assert_msg(ok, "texel (%d, %d) took triangle %u, no nearest covered texel has it", c, r,
                              got->triangle);
                ck_assert(got->b1 >= 0.0f && got->b1 <= 1.0f && got->b2 >= 0.0f && got->b2 <= 1.0f &&
                          got->b1 + got->b2 <= 1.0f + 1e-6f);
                {
                    /* No point of the triangle nearer than the chosen one. */
                    const float *a = m.texcoords + 6 * got->triangle;
                    double pu = (c + 0.5) / W, pv = (r + 0.5) / H, w0 = 1.0 - got->b1 - got->b2;
                    double qu = w0 * a[0] + got->b1 * a[2] + got->b2 * a[4];
                    double qv = w0 * a[1] + got->b1 * a[3] + got->b2 * a[5];
                    double d2 = (qu - pu) * (qu - pu) + (qv - pv) * (qv - pv);
                    int i, j;
                    for (i = 0; i <= 40; i++)
                        for (j = 0; i + j <= 40; j++) {
                            double s1 = i / 40.0, s2 = j / 40.0, s0 = 1 - s1 - s2;
                            double su = s0 * a[0] + s1 * a[2] + s2 * a[4], sv = s0 * a[1] + s1 * a[3] + s2 * a[5];
                            ck_assert(sqrt((su - pu) * (su - pu) + (sv - pv) * (sv - pv)) >= sqrt(d2) - 1e-6);
                        }
                }
            }
    }
    free(base);
    free(t);
    mesh_free(&m);
}
END_TEST

/* A big map, one small island, a radius far beyond the map: breadth-first,
 * this is one visit a texel (a search per radius would take minutes). */
START_TEST(dilate_is_linear)
{
    enum { N = 2048 };
    test_mesh m;
    tbn_texel *t;
    size_t i, empty = 0;
    mesh_alloc(&m, 3, 3);
    m.indices[1] = 1;
    m.indices[2] = 2;
    m.texcoords[0] = 0.5f; m.texcoords[1] = 0.5f;
    m.texcoords[2] = 0.51f; m.texcoords[3] = 0.5f;
    m.texcoords[4] = 0.5f; m.texcoords[5] = 0.51f;
    t = texel_map(&m, N, N);
    dilate(&m, t, N, N, 1000000);
    for (i = 0; i < (size_t)N * N; i++)
        empty += t[i].triangle != 0;
    ck_assert_uint_eq(empty, 0);
    free(t);
    mesh_free(&m);
}
END_TEST

START_TEST(dilate_validation)
{
    enum { N = 8 };
    test_mesh m;
    tbn_mesh mesh;
    size_t bytes = N * N * sizeof(tbn_texel), size = tbn_texel_dilate_scratch_size(N, N);
    unsigned char *g = guard_alloc(bytes), *scratch = (unsigned char *)malloc(size);
    tbn_texel *t = (tbn_texel *)g;
    grid_mesh(&m, 1);
    m.texcoords[6] = 0.2f; /* a small island */
    m.texcoords[7] = 0.2f;
    mesh = as_mesh(&m);
    ck_assert_uint_eq(size, 8 * N * N + 64);
    ck_assert_uint_eq(tbn_texel_dilate_scratch_size(0, 5), 0);
    ck_assert_uint_eq(tbn_texel_dilate_scratch_size(65536, 65536), 0);
    ck_assert_uint_eq(tbn_texel_dilate_scratch_size(65535, 65535), 8 * (size_t)65535 * 65535 + 64);
    ASSERT_STATUS(tbn_texel_map(&mesh, N, N, 0, N, t), TBN_OK);
    {
        unsigned char *copy = (unsigned char *)malloc(bytes);
        memcpy(copy, g, bytes);
        ASSERT_STATUS(tbn_texel_dilate(NULL, t, N, N, 2, scratch, size), TBN_E_NULL);
        ASSERT_STATUS(tbn_texel_dilate(&mesh, NULL, N, N, 2, scratch, size), TBN_E_NULL);
        ASSERT_STATUS(tbn_texel_dilate(&mesh, t, N, N, 2, NULL, size), TBN_E_SCRATCH);
        ASSERT_STATUS(tbn_texel_dilate(&mesh, t, N, N, 2, scratch, size - 1), TBN_E_SCRATCH);
        ASSERT_STATUS(tbn_texel_dilate(&mesh, t, 0, N, 2, scratch, size), TBN_E_RANGE);
        ASSERT_STATUS(tbn_texel_dilate(&mesh, t, 65536, 65536, 2, scratch, size), TBN_E_RANGE);
        t[3].triangle = 2; /* the mesh has 2 triangles */
        ASSERT_STATUS(tbn_texel_dilate(&mesh, t, N, N, 2, scratch, size), TBN_E_RANGE);
        t[3] = ((tbn_texel *)copy)[3];
        mesh.texcoords_stride = 7;
        ASSERT_STATUS(tbn_texel_dilate(&mesh, t, N, N, 2, scratch, size), TBN_E_RANGE);
        mesh = as_mesh(&m);
        ck_assert(memcmp(copy, g, bytes) == 0);
        ASSERT_STATUS(tbn_texel_dilate(&mesh, t, N, N, 0, NULL, 0), TBN_E_SCRATCH);
        ASSERT_STATUS(tbn_texel_dilate(&mesh, t, N, N, 0, scratch, size), TBN_OK);
        ck_assert(memcmp(copy, g, bytes) == 0);
        ASSERT_STATUS(tbn_texel_dilate(&mesh, t, N, N, 1, scratch + 1, size), TBN_OK);
        ck_assert(guard_intact(g, bytes));
        free(copy);
    }
    free(scratch);
    guard_free(g);
    mesh_free(&m);
}
END_TEST

/* The tie rules, by hand: covered texels A at (0, 0) and B at (8, 4) of a
 * 12 x 8 map (a tiny triangle around each centre). Texel (4, 4) is 4 from
 * both in Chebyshev distance, but B is nearer in Euclidean distance (16
 * against 32): B. Texel (4, 2) is 4 from both, and 20 from both squared:
 * the lower texel index, A. Texel (2, 2) is nearer A: A. */
START_TEST(dilate_ties_by_hand)
{
    enum { W = 12, H = 8 };
    test_mesh m;
    tbn_texel *t;
    int k;
    mesh_alloc(&m, 6, 6);
    for (k = 0; k < 6; k++)
        m.indices[k] = (uint32_t)k;
    for (k = 0; k < 2; k++) {
        double cx = k == 0 ? 0.5 : 8.5, cy = k == 0 ? 0.5 : 4.5;
        m.texcoords[6 * k + 0] = (float)((cx - 0.2) / W); m.texcoords[6 * k + 1] = (float)((cy - 0.2) / H);
        m.texcoords[6 * k + 2] = (float)((cx + 0.3) / W); m.texcoords[6 * k + 3] = (float)((cy - 0.1) / H);
        m.texcoords[6 * k + 4] = (float)((cx - 0.1) / W); m.texcoords[6 * k + 5] = (float)((cy + 0.3) / H);
    }
    t = texel_map(&m, W, H);
    ck_assert_uint_eq(t[0].triangle, 0);
    ck_assert_uint_eq(t[4 * W + 8].triangle, 1);
    dilate(&m, t, W, H, 10);
    ck_assert_uint_eq(t[4 * W + 4].triangle, 1);
    ck_assert_uint_eq(t[2 * W + 4].triangle, 0);
    ck_assert_uint_eq(t[2 * W + 2].triangle, 0);
    free(t);
    mesh_free(&m);
}
END_TEST

/* ---- Surfaces ---- */

static float *mikk(const test_mesh *m)
{
    tbn_mesh mesh = as_mesh(m);
    size_t size = tbn_mikk_scratch_size(&mesh);
    void *scratch = malloc(size);
    float *t = (float *)malloc(m->index_count * 4 * sizeof(float));
    ASSERT_STATUS(tbn_mikk_tangents(&mesh, t, scratch, size), TBN_OK);
    free(scratch);
    return t;
}

static float *vertex_tangents(const test_mesh *m)
{
    tbn_mesh mesh = as_mesh(m);
    size_t size = tbn_vertex_tangents_scratch_size(m->vertex_count);
    void *scratch = malloc(size);
    float *t = (float *)malloc(m->vertex_count * 4 * sizeof(float));
    ASSERT_STATUS(tbn_vertex_tangents(&mesh, TBN_WEIGHT_LENGYEL, t, scratch, size), TBN_OK);
    free(scratch);
    return t;
}

static tbn_surface make_surface(const test_mesh *m, const float *tangents, int per_corner, tbn_pixel_frame pf)
{
    tbn_surface s;
    memset(&s, 0, sizeof s);
    s.mesh = as_mesh(m);
    s.tangents = tangents;
    s.tangents_per_corner = per_corner;
    s.pixel_frame = pf;
    return s;
}

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross3(const double a[3], const double b[3], double o[3])
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

static void normalize3(double v[3])
{
    double l = sqrt(dot3(v, v));
    v[0] /= l;
    v[1] /= l;
    v[2] /= l;
}

/* The shader formulas on one triangle, written out: MikkTSpace (nothing
 * normalised, B = w N x T), orthonormal (Gram-Schmidt, B = sign(w) N x T),
 * vertex bitangents (B_k = w_k N_k x T_k interpolated). */
START_TEST(surface_point_shader_formulas)
{
    static const float p[] = { 0, 0, 0, 2, 0, 0, 0, 3, 0 };
    static const float n[] = { 0, 0, 1, 0.6f, 0, 0.8f, 0, 0.28f, 0.96f };
    static const float uv[] = { 0, 0, 1, 0, 0, 1 };
    static const float tan[] = { 1, 0, 0, 1, 0.8f, 0, -0.6f, 1, 1, 0.1f, 0, -1 };
    static const float bary[][2] = { { 0.2f, 0.3f }, { 0.0f, 0.0f }, { 1.0f, 0.0f }, { 0.7f, 0.7f },
                                     { -0.5f, 2.0f } };
    test_mesh m;
    size_t k, j;
    mesh_alloc(&m, 3, 3);
    memcpy(m.positions, p, sizeof p);
    memcpy(m.normals, n, sizeof n);
    memcpy(m.texcoords, uv, sizeof uv);
    m.indices[1] = 1;
    m.indices[2] = 2;
    for (k = 0; k < sizeof bary / sizeof bary[0]; k++) {
        double w[3], N[3] = { 0, 0, 0 }, T[3] = { 0, 0, 0 }, W = 0, B[3], Bv[3] = { 0, 0, 0 }, P[3] = { 0, 0, 0 };
        float pos[3], f[9];
        int pf;
        w[1] = bary[k][0];
        w[2] = bary[k][1];
        w[0] = 1 - w[1] - w[2];
        for (j = 0; j < 3; j++) {
            int a;
            double nj[3], tj[3], bj[3];
            for (a = 0; a < 3; a++) {
                nj[a] = n[3 * j + (size_t)a];
                tj[a] = tan[4 * j + (size_t)a];
                N[a] += w[j] * nj[a];
                T[a] += w[j] * tj[a];
                P[a] += w[j] * p[3 * j + (size_t)a];
            }
            W += w[j] * tan[4 * j + 3];
            cross3(nj, tj, bj);
            for (a = 0; a < 3; a++)
                Bv[a] += w[j] * tan[4 * j + 3] * bj[a];
        }
        for (pf = 0; pf < 3; pf++) {
            tbn_surface s = make_surface(&m, tan, 0, (tbn_pixel_frame)pf);
            ASSERT_STATUS(tbn_surface_point(&s, 0, bary[k][0], bary[k][1], pos, f), TBN_OK);
            ASSERT_VEC3_NEAR(pos, P[0], P[1], P[2], 1e-6);
            if (pf == TBN_PIXEL_MIKK) {
                cross3(N, T, B);
                ASSERT_VEC3_NEAR(f, T[0], T[1], T[2], 1e-6);
                ASSERT_VEC3_NEAR(f + 3, W * B[0], W * B[1], W * B[2], 1e-5);
                ASSERT_VEC3_NEAR(f + 6, N[0], N[1], N[2], 1e-6);
            } else if (pf == TBN_PIXEL_VERTEX_BITANGENT) {
                ASSERT_VEC3_NEAR(f, T[0], T[1], T[2], 1e-6);
                ASSERT_VEC3_NEAR(f + 3, Bv[0], Bv[1], Bv[2], 1e-6);
                ASSERT_VEC3_NEAR(f + 6, N[0], N[1], N[2], 1e-6);
            } else {
                double Nn[3], Tn[3], d;
                memcpy(Nn, N, sizeof Nn);
                normalize3(Nn);
                d = dot3(T, Nn);
                for (j = 0; j < 3; j++)
                    Tn[j] = T[j] - d * Nn[j];
                normalize3(Tn);
                cross3(Nn, Tn, B);
                if (W < 0)
                    for (j = 0; j < 3; j++)
                        B[j] = -B[j];
                ASSERT_VEC3_NEAR(f, Tn[0], Tn[1], Tn[2], 1e-6);
                ASSERT_VEC3_NEAR(f + 3, B[0], B[1], B[2], 1e-6);
                ASSERT_VEC3_NEAR(f + 6, Nn[0], Nn[1], Nn[2], 1e-6);
            }
        }
    }
    mesh_free(&m);
}
END_TEST

START_TEST(surface_point_fallbacks_and_validation)
{
    static const float tan[] = { 1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1 };
    test_mesh m;
    tbn_surface s;
    float pos[3], f[9], copy[12];
    int pf, k;
    grid_mesh(&m, 1); /* 4 vertices, 2 triangles, normals +z */
    for (pf = 0; pf < 3; pf++) {
        /* A NaN normal, huge values: a finite frame. */
        s = make_surface(&m, tan, 0, (tbn_pixel_frame)pf);
        m.normals[0] = NAN;
        ASSERT_STATUS(tbn_surface_point(&s, 0, 0.2f, 0.2f, pos, f), TBN_OK);
        for (k = 0; k < 9; k++)
            ck_assert(isfinite(f[k]));
        m.normals[0] = 3e38f;
        m.normals[2] = 3e38f;
        m.normals[5] = 3e38f;
        ASSERT_STATUS(tbn_surface_point(&s, 0, 0.2f, 0.2f, pos, f), TBN_OK);
        for (k = 0; k < 9; k++)
            ck_assert(isfinite(f[k]));
        m.normals[0] = 0;
        m.normals[2] = 1;
        m.normals[5] = 1;
    }
    s = make_surface(&m, tan, 0, TBN_PIXEL_MIKK);
    memset(pos, 0x5A, sizeof pos);
    memset(f, 0x5A, sizeof f);
    memcpy(copy, pos, sizeof pos);
    memcpy(copy + 3, f, sizeof f);
    ASSERT_STATUS(tbn_surface_point(NULL, 0, 0, 0, pos, f), TBN_E_NULL);
    ASSERT_STATUS(tbn_surface_point(&s, 0, 0, 0, NULL, f), TBN_E_NULL);
    ASSERT_STATUS(tbn_surface_point(&s, 0, 0, 0, pos, NULL), TBN_E_NULL);
    ASSERT_STATUS(tbn_surface_point(&s, 2, 0, 0, pos, f), TBN_E_RANGE);
    ASSERT_STATUS(tbn_surface_point(&s, 0, NAN, 0, pos, f), TBN_E_RANGE);
    ASSERT_STATUS(tbn_surface_point(&s, 0, 0, INFINITY, pos, f), TBN_E_RANGE);
    s.pixel_frame = (tbn_pixel_frame)3;
    ASSERT_STATUS(tbn_surface_point(&s, 0, 0, 0, pos, f), TBN_E_RANGE);
    s = make_surface(&m, tan, 2, TBN_PIXEL_MIKK);
    ASSERT_STATUS(tbn_surface_point(&s, 0, 0, 0, pos, f), TBN_E_RANGE);
    s = make_surface(&m, tan, 0, TBN_PIXEL_MIKK);
    s.tangents_stride = 12;
    ASSERT_STATUS(tbn_surface_point(&s, 0, 0, 0, pos, f), TBN_E_RANGE);
    s.tangents_stride = SIZE_MAX / 2;
    ASSERT_STATUS(tbn_surface_point(&s, 0, 0, 0, pos, f), TBN_E_RANGE);
    s = make_surface(&m, NULL, 0, TBN_PIXEL_MIKK);
    ASSERT_STATUS(tbn_surface_point(&s, 0, 0, 0, pos, f), TBN_E_NULL);
    s = make_surface(&m, tan, 0, TBN_PIXEL_MIKK);
    s.mesh.normals = NULL;
    ASSERT_STATUS(tbn_surface_point(&s, 0, 0, 0, pos, f), TBN_E_NULL);
    s = make_surface(&m, tan, 0, TBN_PIXEL_MIKK);
    s.mesh.positions = NULL;
    ASSERT_STATUS(tbn_surface_point(&s, 0, 0, 0, pos, f), TBN_E_NULL);
    s = make_surface(&m, tan, 0, TBN_PIXEL_MIKK);
    m.indices[4] = 4;
    ASSERT_STATUS(tbn_surface_point(&s, 1, 0, 0, pos, f), TBN_E_RANGE);
    m.indices[4] = 3;
    s.mesh.index_count = 5;
    ASSERT_STATUS(tbn_surface_point(&s, 0, 0, 0, pos, f), TBN_E_RANGE);
    ck_assert(memcmp(pos, copy, sizeof pos) == 0 && memcmp(f, copy + 3, sizeof f) == 0);
    s.mesh.index_count = 6;
    m.indices[4] = 4;
    ASSERT_STATUS(tbn_surface_point(&s, 0, 0, 0, pos, f), TBN_OK); /* only the triangle's own indices */
    m.indices[4] = 3;
    memcpy(pos, copy, sizeof pos);
    memcpy(f, copy + 3, sizeof f);
    ck_assert(memcmp(pos, copy, sizeof pos) == 0 && memcmp(f, copy + 3, sizeof f) == 0);
    /* Per corner, the tangent array is checked over the corners (6 here): a
     * span that overflows is refused. */
    s = make_surface(&m, tan, 1, TBN_PIXEL_MIKK);
    s.tangents_stride = SIZE_MAX / 4;
    ASSERT_STATUS(tbn_surface_point(&s, 1, 0, 0, pos, f), TBN_E_RANGE);
    ck_assert(memcmp(pos, copy, sizeof pos) == 0 && memcmp(f, copy + 3, sizeof f) == 0);
    mesh_free(&m);
}
END_TEST

/* ---- Normal-map spaces ---- */

static size_t format_bytes(tbn_format f)
{
    switch (f) {
    case TBN_FORMAT_RG8: return 2;
    case TBN_FORMAT_RG16: return 4;
    case TBN_FORMAT_RGB8: return 3;
    case TBN_FORMAT_RGBA8: return 4;
    case TBN_FORMAT_RGB16: return 6;
    case TBN_FORMAT_RGBA16: return 8;
    case TBN_FORMAT_RGB32F: return 12;
    default: return 1;
    }
}

static tbn_image image_new(uint32_t w, uint32_t h, tbn_format f)
{
    tbn_image im;
    im.pixels = calloc((size_t)w * h, format_bytes(f));
    ck_assert_ptr_nonnull(im.pixels);
    im.width = w;
    im.height = h;
    im.row_stride = 0;
    im.format = f;
    return im;
}

/* Decodes texel i of an image written here (unorm 2c/max - 1, RG with z
 * rebuilt, RGB32F raw). */
static void texel_get(const tbn_image *im, size_t i, double v[3])
{
    const unsigned char *p = (const unsigned char *)im->pixels + i * format_bytes(im->format);
    int k;
    uint16_t u;
    float f[3];
    switch (im->format) {
    case TBN_FORMAT_RG8: case TBN_FORMAT_RG16:
        for (k = 0; k < 2; k++) {
            if (im->format == TBN_FORMAT_RG8) {
                v[k] = p[k] * (2.0 / 255.0) - 1.0;
            } else {
                memcpy(&u, p + 2 * k, 2);
                v[k] = u * (2.0 / 65535.0) - 1.0;
            }
        }
        v[2] = sqrt(fmax(0.0, 1.0 - v[0] * v[0] - v[1] * v[1]));
        return;
    case TBN_FORMAT_RGB8: case TBN_FORMAT_RGBA8:
        for (k = 0; k < 3; k++)
            v[k] = p[k] * (2.0 / 255.0) - 1.0;
        return;
    case TBN_FORMAT_RGB16: case TBN_FORMAT_RGBA16:
        for (k = 0; k < 3; k++) {
            memcpy(&u, p + 2 * k, 2);
            v[k] = u * (2.0 / 65535.0) - 1.0;
        }
        return;
    default:
        memcpy(f, p, sizeof f);
        for (k = 0; k < 3; k++)
            v[k] = f[k];
        return;
    }
}

static void texel_put(tbn_image *im, size_t i, const double v[3])
{
    unsigned char *p = (unsigned char *)im->pixels + i * format_bytes(im->format);
    int k;
    uint16_t u;
    float f[3];
    switch (im->format) {
    case TBN_FORMAT_RGB8: case TBN_FORMAT_RGBA8:
        for (k = 0; k < 3; k++)
            p[k] = (unsigned char)lround((0.5 * v[k] + 0.5) * 255.0);
        if (im->format == TBN_FORMAT_RGBA8)
            p[3] = 255;
        return;
    case TBN_FORMAT_RGB16: case TBN_FORMAT_RGBA16:
        for (k = 0; k < 3; k++) {
            u = (uint16_t)lround((0.5 * v[k] + 0.5) * 65535.0);
            memcpy(p + 2 * k, &u, 2);
        }
        return;
    default:
        for (k = 0; k < 3; k++)
            f[k] = (float)v[k];
        memcpy(p, f, sizeof f);
        return;
    }
}

/* The low surface's own unit normal at a texel: normalize(sum w_k n_k). */
static void interpolated_normal(const test_mesh *m, const tbn_texel *t, double n[3])
{
    const uint32_t *ix = m->indices + 3 * (size_t)t->triangle;
    double w[3];
    int k, a;
    w[1] = t->b1;
    w[2] = t->b2;
    w[0] = 1 - w[1] - w[2];
    for (a = 0; a < 3; a++) {
        n[a] = 0;
        for (k = 0; k < 3; k++)
            n[a] += w[k] * m->normals[3 * ix[k] + (size_t)a];
    }
    normalize3(n);
}

/* A detailed normal: the surface's own, tilted by a smooth field. */
static void detail_normal(const test_mesh *m, const tbn_texel *t, size_t i, double n[3])
{
    double a = 0.37 * (double)(i % 101), b = 0.23 * (double)(i % 89);
    interpolated_normal(m, t, n);
    n[0] += 0.45 * sin(a);
    n[1] += 0.45 * cos(b);
    n[2] += 0.3 * sin(a + b);
    normalize3(n);
}

static double max_error(const tbn_image *a, const tbn_image *b, const tbn_texel *t)
{
    size_t i;
    double e = 0;
    for (i = 0; i < (size_t)a->width * a->height; i++) {
        double va[3], vb[3];
        int k;
        if (t[i].triangle == TBN_NO_TRIANGLE)
            continue;
        texel_get(a, i, va);
        texel_get(b, i, vb);
        for (k = 0; k < 3; k++)
            e = fmax(e, fabs(va[k] - vb[k]));
    }
    return e;
}

enum { MAP = 128 };

typedef struct space_case {
    const char *name;
    test_mesh mesh;
    float *tangents;
    int per_corner;
} space_case;

static void space_case_build(space_case *c, int which)
{
    memset(c, 0, sizeof *c);
    if (which / 2 == 0)
        sphere_mesh(&c->mesh, 24, 12);
    else
        torus_mesh(&c->mesh, 24, 12);
    c->per_corner = which % 2 == 0;
    c->tangents = c->per_corner ? mikk(&c->mesh) : vertex_tangents(&c->mesh);
    c->name = which == 0 ? "sphere, MikkTSpace" : which == 1 ? "sphere, vertex tangents"
            : which == 2 ? "torus, MikkTSpace" : "torus, vertex tangents";
}

static void space_case_free(space_case *c)
{
    free(c->tangents);
    mesh_free(&c->mesh);
}

/* Object -> tangent -> object for each mesh, tangent kind, pixel frame and
 * format: to float rounding in RGB32F, to the quantisation in 8 and 16 bits;
 * and the exact-inverse property through tbn_surface_point with the shader's
 * formula written out. */
START_TEST(round_trips)
{
    static const tbn_format formats[] = { TBN_FORMAT_RGB32F, TBN_FORMAT_RGBA8, TBN_FORMAT_RGB8,
                                          TBN_FORMAT_RGBA16, TBN_FORMAT_RGB16 };
    /* One code of the format (2 / max) once quantised twice; float rounding in RGB32F. */
    static const double bounds[] = { 2e-7, 2.0 / 255 + 1e-9, 2.0 / 255 + 1e-9, 2.0 / 65535 + 1e-9,
                                     2.0 / 65535 + 1e-9 };
    int which = _i / 3, pf = _i % 3;
    space_case sc;
    tbn_texel *t;
    size_t fi, i;
    space_case_build(&sc, which);
    t = texel_map(&sc.mesh, MAP, MAP);
    for (fi = 0; fi < sizeof formats / sizeof formats[0]; fi++) {
        tbn_surface s = make_surface(&sc.mesh, sc.tangents, sc.per_corner, (tbn_pixel_frame)pf);
        tbn_image obj = image_new(MAP, MAP, formats[fi]), tan = image_new(MAP, MAP, formats[fi]);
        tbn_image back = image_new(MAP, MAP, formats[fi]);
        double e;
        for (i = 0; i < MAP * MAP; i++)
            if (t[i].triangle != TBN_NO_TRIANGLE) {
                double n[3];
                detail_normal(&sc.mesh, &t[i], i, n);
                texel_put(&obj, i, n);
            }
        ASSERT_STATUS(tbn_object_to_tangent_map(&s, t, &obj, TBN_GREEN_DOWN, &tan, 0, MAP), TBN_OK);
        ASSERT_STATUS(tbn_tangent_to_object_map(&s, t, &tan, TBN_GREEN_DOWN, &back, 0, MAP), TBN_OK);
        e = max_error(&obj, &back, t);
        printf("round trip, %s, pixel frame %d, format %d: max component error %.3g\n", sc.name, pf,
               (int)formats[fi], e);
        ck_assert_msg(e <= bounds[fi], "%s, pixel frame %d, format %d: round-trip error %g", sc.name, pf,
                      (int)formats[fi], e);
        if (formats[fi] == TBN_FORMAT_RGB32F)
            for (i = 0; i < MAP * MAP; i += 7) {
                float pos[3], f[9];
                double x[3], n[3], o[3];
                int k;
                if (t[i].triangle == TBN_NO_TRIANGLE)
                    continue;
                ASSERT_STATUS(tbn_surface_point(&s, t[i].triangle, t[i].b1, t[i].b2, pos, f), TBN_OK);
                texel_get(&tan, i, x);
                texel_get(&obj, i, n);
                /* The shader: normalize(x T + y B + z N). */
                for (k = 0; k < 3; k++)
                    o[k] = x[0] * f[k] + x[1] * f[3 + k] + x[2] * f[6 + k];
                normalize3(o);
                ASSERT_VEC3_NEAR(o, n[0], n[1], n[2], 2e-6);
            }
        free(obj.pixels);
        free(tan.pixels);
        free(back.pixels);
    }
    free(t);
    space_case_free(&sc);
}
END_TEST

/* The low surface's own interpolated normals are (0, 0, 1) in its tangent
 * space, in every pixel frame. */
START_TEST(own_normals_are_up)
{
    int which = _i / 3, pf = _i % 3;
    space_case sc;
    tbn_texel *t;
    size_t i;
    tbn_image obj = image_new(MAP, MAP, TBN_FORMAT_RGB32F), tan = image_new(MAP, MAP, TBN_FORMAT_RGB32F);
    tbn_surface s;
    space_case_build(&sc, which);
    s = make_surface(&sc.mesh, sc.tangents, sc.per_corner, (tbn_pixel_frame)pf);
    t = texel_map(&sc.mesh, MAP, MAP);
    for (i = 0; i < MAP * MAP; i++)
        if (t[i].triangle != TBN_NO_TRIANGLE) {
            double n[3];
            interpolated_normal(&sc.mesh, &t[i], n);
            texel_put(&obj, i, n);
        }
    ASSERT_STATUS(tbn_object_to_tangent_map(&s, t, &obj, TBN_GREEN_UP, &tan, 0, MAP), TBN_OK);
    for (i = 0; i < MAP * MAP; i++)
        if (t[i].triangle != TBN_NO_TRIANGLE) {
            double v[3];
            texel_get(&tan, i, v);
            ASSERT_VEC3_NEAR(v, 0, 0, 1, 1e-6);
        }
    free(t);
    free(obj.pixels);
    free(tan.pixels);
    space_case_free(&sc);
}
END_TEST

/* Two quads of the plane z = 0, the second's UVs mirrored in u: the same
 * object normal has its tangent x negated there, in every pixel frame, with
 * MikkTSpace and with vertex tangents. */
START_TEST(mirrored_island)
{
    test_mesh m;
    int q, k, pf, kind;
    double n[3] = { 0.3, -0.2, 0.9 };
    normalize3(n);
    mesh_alloc(&m, 8, 12);
    for (q = 0; q < 2; q++)
        for (k = 0; k < 4; k++) {
            size_t v = (size_t)(4 * q + k);
            double x = k & 1, y = k >> 1;
            m.positions[3 * v] = (float)x;
            m.positions[3 * v + 1] = (float)y;
            m.normals[3 * v + 2] = 1.0f;
            m.texcoords[2 * v] = (float)(q == 0 ? 0.05 + 0.4 * x : 0.95 - 0.4 * x);
            m.texcoords[2 * v + 1] = (float)(0.05 + 0.4 * y);
        }
    for (q = 0; q < 2; q++) {
        uint32_t b = (uint32_t)(4 * q);
        uint32_t ix[6] = { b, b + 1, b + 3, b, b + 3, b + 2 };
        memcpy(m.indices + 6 * q, ix, sizeof ix);
    }
    for (kind = 0; kind < 2; kind++) {
        float *tangents = kind == 0 ? mikk(&m) : vertex_tangents(&m);
        tbn_texel *t = texel_map(&m, 32, 32);
        for (pf = 0; pf < 3; pf++) {
            tbn_surface s = make_surface(&m, tangents, kind == 0, (tbn_pixel_frame)pf);
            tbn_image obj = image_new(32, 32, TBN_FORMAT_RGB32F), tan = image_new(32, 32, TBN_FORMAT_RGB32F);
            size_t i, seen[2] = { 0, 0 };
            for (i = 0; i < 32 * 32; i++)
                texel_put(&obj, i, n);
            ASSERT_STATUS(tbn_object_to_tangent_map(&s, t, &obj, TBN_GREEN_DOWN, &tan, 0, 32), TBN_OK);
            for (i = 0; i < 32 * 32; i++) {
                double v[3];
                int island;
                if (t[i].triangle == TBN_NO_TRIANGLE)
                    continue;
                island = t[i].triangle >= 2;
                seen[island]++;
                texel_get(&tan, i, v);
                ASSERT_VEC3_NEAR(v, island ? -n[0] : n[0], n[1], n[2], 1e-6);
            }
            ck_assert(seen[0] > 100 && seen[1] > 100);
            free(obj.pixels);
            free(tan.pixels);
        }
        free(t);
        free(tangents);
    }
    mesh_free(&m);
}
END_TEST

/* TBN_GREEN_UP stores -y; each convention read back with itself gives the
 * same object map. Two-channel formats keep x and y. */
START_TEST(greens_and_formats)
{
    static const tbn_format formats[] = { TBN_FORMAT_RG8, TBN_FORMAT_RG16, TBN_FORMAT_RGB8, TBN_FORMAT_RGBA8,
                                          TBN_FORMAT_RGB16, TBN_FORMAT_RGBA16, TBN_FORMAT_RGB32F };
    space_case sc;
    tbn_texel *t;
    tbn_surface s;
    tbn_image obj = image_new(MAP, MAP, TBN_FORMAT_RGB32F), up = image_new(MAP, MAP, TBN_FORMAT_RGB32F);
    tbn_image down = image_new(MAP, MAP, TBN_FORMAT_RGB32F);
    tbn_image back_up = image_new(MAP, MAP, TBN_FORMAT_RGB32F), back_down = image_new(MAP, MAP, TBN_FORMAT_RGB32F);
    size_t i, fi;
    space_case_build(&sc, 0);
    s = make_surface(&sc.mesh, sc.tangents, 1, TBN_PIXEL_MIKK);
    t = texel_map(&sc.mesh, MAP, MAP);
    for (i = 0; i < MAP * MAP; i++)
        if (t[i].triangle != TBN_NO_TRIANGLE) {
            double n[3];
            detail_normal(&sc.mesh, &t[i], i, n);
            texel_put(&obj, i, n);
        }
    ASSERT_STATUS(tbn_object_to_tangent_map(&s, t, &obj, TBN_GREEN_UP, &up, 0, MAP), TBN_OK);
    ASSERT_STATUS(tbn_object_to_tangent_map(&s, t, &obj, TBN_GREEN_DOWN, &down, 0, MAP), TBN_OK);
    ASSERT_STATUS(tbn_tangent_to_object_map(&s, t, &up, TBN_GREEN_UP, &back_up, 0, MAP), TBN_OK);
    ASSERT_STATUS(tbn_tangent_to_object_map(&s, t, &down, TBN_GREEN_DOWN, &back_down, 0, MAP), TBN_OK);
    for (i = 0; i < MAP * MAP; i++) {
        double a[3], b[3];
        if (t[i].triangle == TBN_NO_TRIANGLE)
            continue;
        texel_get(&up, i, a);
        texel_get(&down, i, b);
        ASSERT_VEC3_NEAR(a, b[0], -b[1], b[2], 0);
    }
    ck_assert(max_error(&back_up, &back_down, t) == 0);
    ck_assert(max_error(&back_up, &obj, t) <= 2e-6);
    for (fi = 0; fi < sizeof formats / sizeof formats[0]; fi++) {
        tbn_image tan = image_new(MAP, MAP, formats[fi]), q = image_new(MAP, MAP, formats[fi]);
        ASSERT_STATUS(tbn_object_to_tangent_map(&s, t, &obj, TBN_GREEN_UP, &tan, 0, MAP), TBN_OK);
        /* The same vectors quantised here, from the RGB32F result. */
        for (i = 0; i < MAP * MAP; i++) {
            double v[3], got[3];
            if (t[i].triangle == TBN_NO_TRIANGLE)
                continue;
            texel_get(&up, i, v);
            texel_get(&tan, i, got);
            if (formats[fi] == TBN_FORMAT_RG8 || formats[fi] == TBN_FORMAT_RG16) {
                ASSERT_NEAR(got[0], v[0], formats[fi] == TBN_FORMAT_RG8 ? 1.01 / 255 : 1.01 / 65535);
                ASSERT_NEAR(got[1], v[1], formats[fi] == TBN_FORMAT_RG8 ? 1.01 / 255 : 1.01 / 65535);
            } else {
                ASSERT_VEC3_NEAR(got, v[0], v[1], v[2],
                                 formats[fi] == TBN_FORMAT_RGB8 || formats[fi] == TBN_FORMAT_RGBA8 ? 1.01 / 255
                                 : formats[fi] == TBN_FORMAT_RGB32F ? 0 : 1.01 / 65535);
            }
            if (formats[fi] == TBN_FORMAT_RGBA8)
                ck_assert_uint_eq(((unsigned char *)tan.pixels)[4 * i + 3], 255);
        }
        /* Back to object space through the two-channel formats too. */
        ASSERT_STATUS(tbn_tangent_to_object_map(&s, t, &tan, TBN_GREEN_UP, &back_up, 0, MAP), TBN_OK);
        ck_assert(max_error(&back_up, &obj, t) <= (formats[fi] == TBN_FORMAT_RGB32F ? 2e-6 : 0.02));
        free(tan.pixels);
        free(q.pixels);
    }
    free(t);
    free(obj.pixels);
    free(up.pixels);
    free(down.pixels);
    free(back_up.pixels);
    free(back_down.pixels);
    space_case_free(&sc);
}
END_TEST

/* The conversions' rows forms, split any way, give the whole map. */
START_TEST(space_rows_split_any_way)
{
    space_case sc;
    tbn_texel *t;
    tbn_surface s;
    tbn_image obj = image_new(MAP, MAP, TBN_FORMAT_RGBA16), whole = image_new(MAP, MAP, TBN_FORMAT_RGB8);
    tbn_image parts = image_new(MAP, MAP, TBN_FORMAT_RGB8);
    uint64_t rng = 3;
    size_t i;
    int trial;
    space_case_build(&sc, 2);
    s = make_surface(&sc.mesh, sc.tangents, 1, TBN_PIXEL_VERTEX_BITANGENT);
    t = texel_map(&sc.mesh, MAP, MAP);
    for (i = 0; i < MAP * MAP; i++)
        if (t[i].triangle != TBN_NO_TRIANGLE) {
            double n[3];
            detail_normal(&sc.mesh, &t[i], i, n);
            texel_put(&obj, i, n);
        }
    ASSERT_STATUS(tbn_object_to_tangent_map(&s, t, &obj, TBN_GREEN_DOWN, &whole, 0, MAP), TBN_OK);
    for (trial = 0; trial < 5; trial++) {
        uint32_t row = 0;
        memset(parts.pixels, 0, MAP * MAP * 3);
        while (row < MAP) {
            uint32_t end = row + (uint32_t)(test_rand_next(&rng) % 20);
            if (end > MAP)
                end = MAP;
            ASSERT_STATUS(tbn_object_to_tangent_map(&s, t, &obj, TBN_GREEN_DOWN, &parts, row, end), TBN_OK);
            row = end;
        }
        ck_assert(memcmp(whole.pixels, parts.pixels, MAP * MAP * 3) == 0);
    }
    free(t);
    free(obj.pixels);
    free(whole.pixels);
    free(parts.pixels);
    space_case_free(&sc);
}
END_TEST

/* An n x n grid whose normals and per-vertex tangents are random, with
 * zero tangents, tangents parallel to the normal, zero normals and huge
 * components mixed in: frames that are singular, not finite or fine. */
static float *hostile_frames(test_mesh *m, unsigned n, uint64_t *rng)
{
    float *tangents;
    size_t i;
    grid_mesh(m, n);
    tangents = (float *)malloc(m->vertex_count * 4 * sizeof(float));
    for (i = 0; i < m->vertex_count; i++) {
        int k;
        for (k = 0; k < 3; k++) {
            m->normals[3 * i + (size_t)k] = (float)(test_rand_unit(rng) * 2 - 1);
            tangents[4 * i + (size_t)k] = (float)(test_rand_unit(rng) * 2 - 1);
        }
        tangents[4 * i + 3] = test_rand_unit(rng) < 0.5 ? -1.0f : 1.0f;
        if (i % 5 == 0)
            memset(tangents + 4 * i, 0, 3 * sizeof(float));
        if (i % 7 == 0)
            memcpy(tangents + 4 * i, m->normals + 3 * i, 3 * sizeof(float));
        if (i % 11 == 0)
            memset(m->normals + 3 * i, 0, 3 * sizeof(float));
        if (i % 13 == 0) {
            m->normals[3 * i] = 3e38f;
            tangents[4 * i + 1] = -3e38f;
        }
    }
    return tangents;
}

/* Random finite frames, zero and parallel tangents, zero and huge object
 * vectors: every written texel is finite, in both directions, every frame. */
START_TEST(no_nan_for_finite_input)
{
    enum { N = 32 };
    test_mesh m;
    float *tangents;
    tbn_texel *t;
    uint64_t rng = 99;
    size_t i;
    int pf;
    tangents = hostile_frames(&m, 6, &rng);
    t = texel_map(&m, N, N);
    for (pf = 0; pf < 3; pf++) {
        tbn_surface s = make_surface(&m, tangents, 0, (tbn_pixel_frame)pf);
        tbn_image obj = image_new(N, N, TBN_FORMAT_RGB32F), tan = image_new(N, N, TBN_FORMAT_RGB32F);
        tbn_image back = image_new(N, N, TBN_FORMAT_RGB32F);
        for (i = 0; i < N * N; i++) {
            double v[3];
            v[0] = (test_rand_unit(&rng) * 2 - 1) * (i % 3 == 0 ? 1e30 : 1);
            v[1] = i % 4 == 0 ? 0 : test_rand_unit(&rng);
            v[2] = i % 4 == 0 ? 0 : test_rand_unit(&rng) - 0.5;
            if (i % 8 == 0)
                v[0] = 0;
            texel_put(&obj, i, v);
        }
        ASSERT_STATUS(tbn_object_to_tangent_map(&s, t, &obj, TBN_GREEN_UP, &tan, 0, N), TBN_OK);
        ASSERT_STATUS(tbn_tangent_to_object_map(&s, t, &tan, TBN_GREEN_UP, &back, 0, N), TBN_OK);
        for (i = 0; i < N * N; i++) {
            double a[3], b[3];
            texel_get(&tan, i, a);
            texel_get(&back, i, b);
            ck_assert(isfinite(a[0]) && isfinite(a[1]) && isfinite(a[2]));
            ck_assert(isfinite(b[0]) && isfinite(b[1]) && isfinite(b[2]));
        }
        free(obj.pixels);
        free(tan.pixels);
        free(back.pixels);
    }
    free(t);
    free(tangents);
    mesh_free(&m);
}
END_TEST

/* A source map for the kernel comparisons: RGB32F random vectors with zero,
 * huge and non-finite ones among them; the other formats random bytes, the
 * alpha channel (which is not read) too. */
static void source_fill(tbn_image *obj, uint64_t *rng)
{
    size_t i, count = (size_t)obj->width * obj->height;
    if (obj->format != TBN_FORMAT_RGB32F) {
        for (i = 0; i < count * format_bytes(obj->format); i++)
            ((unsigned char *)obj->pixels)[i] = (unsigned char)(test_rand_unit(rng) * 256);
        return;
    }
    for (i = 0; i < count; i++) {
        double v[3];
        v[0] = test_rand_unit(rng) * 2 - 1;
        v[1] = test_rand_unit(rng) * 2 - 1;
        v[2] = test_rand_unit(rng) * 2 - 1;
        if (i % 17 == 0)
            v[0] = v[1] = v[2] = 0;
        if (i % 19 == 0)
            v[1] = 1e300;
        texel_put(obj, i, v);
    }
    ((float *)obj->pixels)[3 * 5] = NAN;
    ((float *)obj->pixels)[3 * 9 + 2] = INFINITY;
}

/* Every level's kernels write the scalar reference's bytes, both ways,
 * through the MikkTSpace frame and the others, on the test meshes and on
 * hostile frames (zero, parallel and huge normals and tangents) with NaN,
 * infinite, zero and huge texels, from and to every format. A change of a
 * double rounding before the narrowing to float (the order of a sum, a
 * fused product) almost never shows in these bytes: the kernels' order of
 * operations is the reference's by reading, and these compare what the
 * reader cannot. */
START_TEST(space_kernels_match_scalar)
{
    enum { N = 61 };
    /* The kernels decode 8-bit RGB sources themselves, the others arrive
     * decoded. */
    static const tbn_format object_formats[] = { TBN_FORMAT_RGB32F, TBN_FORMAT_RGBA8, TBN_FORMAT_RGB8,
                                                 TBN_FORMAT_RGB16, TBN_FORMAT_RGBA16 };
    static const tbn_format normal_formats[] = { TBN_FORMAT_RGBA8, TBN_FORMAT_RGB8, TBN_FORMAT_RG8,
                                                 TBN_FORMAT_RG16, TBN_FORMAT_RGB16, TBN_FORMAT_RGBA16,
                                                 TBN_FORMAT_RGB32F };
    enum { OBJECTS = sizeof object_formats / sizeof object_formats[0],
           NORMALS = sizeof normal_formats / sizeof normal_formats[0] };
    test_mesh m;
    float *tangents;
    tbn_texel *t;
    uint64_t rng = 1234 + (uint64_t)_i;
    int pf, f, level, green, sf, way;
    if (_i == 0) {
        sphere_mesh(&m, 24, 12);
        tangents = mikk(&m);
    } else {
        tangents = hostile_frames(&m, 7, &rng);
    }
    t = texel_map(&m, N, N);
    for (way = 0; way < 2; way++) {
        bool to_tangent = way == 0;
        const tbn_format *sources = to_tangent ? object_formats : normal_formats;
        const tbn_format *formats = to_tangent ? normal_formats : object_formats;
        int source_count = to_tangent ? OBJECTS : NORMALS, format_count = to_tangent ? NORMALS : OBJECTS;
        for (pf = 0; pf < 3; pf++)
            for (f = 0; f < format_count; f++)
                for (green = 0; green < 2; green++)
                    for (sf = 0; sf < source_count; sf++) {
                        tbn_surface s = make_surface(&m, tangents, _i == 0, (tbn_pixel_frame)pf);
                        tbn_image in = image_new(N, N, sources[sf]), want = image_new(N, N, formats[f]);
                        tbn_image got = image_new(N, N, formats[f]);
                        size_t bytes = (size_t)N * N * format_bytes(formats[f]);
                        source_fill(&in, &rng);
                        ASSERT_STATUS(tbni_space_map_at(TBNI_LEVEL_SCALAR, to_tangent, &s, t, &in, (tbn_green)green,
                                                        &want, 0, N),
                                      TBN_OK);
                        for (level = 1; level <= (int)TBNI_LEVEL_BEST; level++) {
                            if ((int)tbni_level_have((tbni_level)level) != level)
                                continue;
                            memset(got.pixels, 0, bytes);
                            ASSERT_STATUS(tbni_space_map_at((tbni_level)level, to_tangent, &s, t, &in,
                                                            (tbn_green)green, &got, 0, N),
                                          TBN_OK);
                            ck_assert_msg(memcmp(got.pixels, want.pixels, bytes) == 0,
                                          "to %s, frame %d, format %d, green %d, source %d, level %s",
                                          to_tangent ? "tangent" : "object", pf, (int)formats[f], green,
                                          (int)sources[sf], tbni_level_name((tbni_level)level));
                        }
                        free(in.pixels);
                        free(want.pixels);
                        free(got.pixels);
                    }
    }
    free(t);
    free(tangents);
    mesh_free(&m);
}
END_TEST

/* The same bits in every build. Small meshes with random indices and with
 * normals and tangents from subnormal to near the float limit, texel maps of
 * every weight kind, RGB32F maps converted both ways through every pixel
 * frame: frames singular, non-finite (replaced by the orthonormal frame),
 * tiny and huge. The hashes of the outputs are those of builds that agree,
 * gcc and clang at -O2 and clang at -std=gnu17 -O3 -march=native
 * -ffp-contract=fast; a compiler that changes a rounding on any path changes
 * them (gcc 12 at -O3 does, through the orthonormal frame, where that
 * frame's rounding is not kept out of line). */
START_TEST(space_same_bits_in_every_build)
{
    enum { V = 12, T = 20, N = 29, CASES = 24 };
    static const uint64_t want[3][2] = {
        { 0xa49f5276989c037fu, 0xbf048e2c2423e03cu },
        { 0x2c6626de462f97dfu, 0xfae5a51118238836u },
        { 0x7f81f86669f4bc30u, 0x37b0ffc5256616f9u },
    };
    uint64_t got[3][2], rng = 20261224;
    int pf, dir, c, mismatches = 0;
    for (pf = 0; pf < 3; pf++)
        for (dir = 0; dir < 2; dir++)
            got[pf][dir] = TEST_HASH_START;
    for (c = 0; c < CASES; c++) {
        static const int ranges[4][2] = { { -149, 127 }, { -30, 30 }, { -3, 2 }, { -140, -100 } };
        int emin = ranges[c % 4][0], emax = ranges[c % 4][1], weights = (c / 4) % 3;
        float positions[3 * V] = { 0 }, normals[3 * V], tangents[4 * V];
        uint32_t indices[3 * T];
        tbn_texel texels[N * N];
        tbn_image src = image_new(N, N, TBN_FORMAT_RGB32F), dst = image_new(N, N, TBN_FORMAT_RGB32F);
        test_mesh m = { positions, normals, NULL, indices, V, 3 * T };
        tbn_surface s;
        size_t i;
        for (i = 0; i < 3 * V; i++)
            normals[i] = test_hostile_float(&rng, emin, emax);
        for (i = 0; i < 4 * V; i++)
            tangents[i] = test_hostile_float(&rng, emin, emax);
        for (i = 0; i < 3 * T; i++)
            indices[i] = (uint32_t)(test_rand_next(&rng) % V);
        for (i = 0; i < N * N; i++) {
            uint32_t tri = (uint32_t)(test_rand_next(&rng) % T);
            /* Runs of one triangle, as a layout gives, and uncovered texels. */
            if (i > 0 && texels[i - 1].triangle != TBN_NO_TRIANGLE && test_rand_next(&rng) % 4 != 0)
                tri = texels[i - 1].triangle;
            texels[i].triangle = test_rand_next(&rng) % 13 == 0 ? TBN_NO_TRIANGLE : tri;
            texels[i].b1 = weights == 0 ? test_hostile_float(&rng, -149, 3)
                         : weights == 1 ? (float)test_rand_unit(&rng) : -(float)test_rand_unit(&rng);
            texels[i].b2 = weights == 0 ? test_hostile_float(&rng, -149, 3)
                         : weights == 1 ? (float)test_rand_unit(&rng) * (1.0f - texels[i].b1)
                                        : (float)test_rand_unit(&rng);
        }
        for (i = 0; i < 3 * N * N; i++)
            ((float *)src.pixels)[i] = test_rand_next(&rng) % 3 != 0 ? test_hostile_float(&rng, -20, 2)
                                                                      : (float)(test_rand_unit(&rng) * 2 - 1);
        for (pf = 0; pf < 3; pf++)
            for (dir = 0; dir < 2; dir++) {
                s = make_surface(&m, tangents, 0, (tbn_pixel_frame)pf);
                memset(dst.pixels, 0, (size_t)N * N * 12);
                ASSERT_STATUS((dir == 0 ? tbn_object_to_tangent_map : tbn_tangent_to_object_map)(
                                  &s, texels, &src, TBN_GREEN_UP, &dst, 0, N),
                              TBN_OK);
                got[pf][dir] = test_hash_words(got[pf][dir], dst.pixels, (size_t)N * N * 3);
            }
        free(src.pixels);
        free(dst.pixels);
    }
    for (pf = 0; pf < 3; pf++)
        for (dir = 0; dir < 2; dir++)
            if (got[pf][dir] != want[pf][dir]) {
                printf("pixel frame %d, %s: hash 0x%016llx\n", pf, dir == 0 ? "object to tangent" : "tangent to object",
                       (unsigned long long)got[pf][dir]);
                mismatches++;
            }
    fflush(stdout);
    ck_assert_msg(mismatches == 0 || test_fp_emulated(), "%d of the 6 hashes differ (printed above)", mismatches);
}
END_TEST

START_TEST(space_validation)
{
    enum { N = 16 };
    test_mesh m;
    float *tangents;
    tbn_texel *t;
    tbn_surface s;
    tbn_image obj = image_new(N, N, TBN_FORMAT_RGBA8), bad;
    size_t bytes = N * N * 4;
    unsigned char *g = guard_alloc(bytes);
    tbn_image tan = { g, N, N, 0, TBN_FORMAT_RGBA8 };
    int dir;
    grid_mesh(&m, 2);
    tangents = vertex_tangents(&m);
    t = texel_map(&m, N, N);
    s = make_surface(&m, tangents, 0, TBN_PIXEL_MIKK);
    for (dir = 0; dir < 2; dir++) {
        /* dir 0: object -> tangent into the guarded map; dir 1: tangent ->
         * object into it. */
        tbn_status (*fn)(const tbn_surface *, const tbn_texel *, const tbn_image *, tbn_green, tbn_image *,
                         uint32_t, uint32_t) = dir == 0 ? tbn_object_to_tangent_map : tbn_tangent_to_object_map;
        tbn_surface s2 = s;
        tbn_texel saved;
        ASSERT_STATUS(fn(NULL, t, &obj, TBN_GREEN_UP, &tan, 0, N), TBN_E_NULL);
        ASSERT_STATUS(fn(&s, NULL, &obj, TBN_GREEN_UP, &tan, 0, N), TBN_E_NULL);
        ASSERT_STATUS(fn(&s, t, NULL, TBN_GREEN_UP, &tan, 0, N), TBN_E_NULL);
        ASSERT_STATUS(fn(&s, t, &obj, TBN_GREEN_UP, NULL, 0, N), TBN_E_NULL);
        bad = obj;
        bad.pixels = NULL;
        ASSERT_STATUS(fn(&s, t, &bad, TBN_GREEN_UP, &tan, 0, N), TBN_E_NULL);
        s2.mesh.normals = NULL;
        ASSERT_STATUS(fn(&s2, t, &obj, TBN_GREEN_UP, &tan, 0, N), TBN_E_NULL);
        s2 = s;
        s2.tangents = NULL;
        ASSERT_STATUS(fn(&s2, t, &obj, TBN_GREEN_UP, &tan, 0, N), TBN_E_NULL);
        s2 = s;
        s2.tangents_stride = 8;
        ASSERT_STATUS(fn(&s2, t, &obj, TBN_GREEN_UP, &tan, 0, N), TBN_E_RANGE);
        s2 = s;
        s2.tangents_per_corner = -1;
        ASSERT_STATUS(fn(&s2, t, &obj, TBN_GREEN_UP, &tan, 0, N), TBN_E_RANGE);
        s2 = s;
        s2.pixel_frame = (tbn_pixel_frame)7;
        ASSERT_STATUS(fn(&s2, t, &obj, TBN_GREEN_UP, &tan, 0, N), TBN_E_RANGE);
        s2 = s;
        m.indices[3] = 99;
        ASSERT_STATUS(fn(&s2, t, &obj, TBN_GREEN_UP, &tan, 0, N), TBN_E_RANGE);
        m.indices[3] = 0;
        ASSERT_STATUS(fn(&s, t, &obj, (tbn_green)2, &tan, 0, N), TBN_E_RANGE);
        ASSERT_STATUS(fn(&s, t, &obj, TBN_GREEN_UP, &tan, 3, 2), TBN_E_RANGE);
        ASSERT_STATUS(fn(&s, t, &obj, TBN_GREEN_UP, &tan, 0, N + 1), TBN_E_RANGE);
        bad = obj;
        bad.width = N - 1;
        ASSERT_STATUS(fn(&s, t, &bad, TBN_GREEN_UP, &tan, 0, N), TBN_E_RANGE);
        bad = obj;
        bad.row_stride = N * 4 - 1;
        ASSERT_STATUS(fn(&s, t, &bad, TBN_GREEN_UP, &tan, 0, N), TBN_E_RANGE);
        bad = obj;
        bad.format = TBN_FORMAT_R8;
        ASSERT_STATUS(fn(&s, t, &bad, TBN_GREEN_UP, &tan, 0, N), TBN_E_FORMAT);
        bad.format = (tbn_format)99;
        ASSERT_STATUS(fn(&s, t, &bad, TBN_GREEN_UP, &tan, 0, N), TBN_E_FORMAT);
        /* A two-channel object map: the source of dir 0, the output of dir 1. */
        bad = obj;
        bad.format = TBN_FORMAT_RG16;
        ASSERT_STATUS(fn(&s, t, dir == 0 ? &bad : &obj, TBN_GREEN_UP, dir == 0 ? &tan : &bad, 0, N),
                      TBN_E_FORMAT);
        bad = tan;
        bad.format = TBN_FORMAT_RG8;
        ASSERT_STATUS(fn(&s, t, &obj, TBN_GREEN_UP, &bad, 0, N), dir == 0 ? TBN_OK : TBN_E_FORMAT);
        memset(g, GUARD_FILL, bytes);
        /* Overlapping images. */
        bad = tan;
        bad.pixels = g + 8;
        ASSERT_STATUS(fn(&s, t, &tan, TBN_GREEN_UP, &bad, 0, N - 1), TBN_E_RANGE);
        saved = t[5 * N + 3];
        t[5 * N + 3].triangle = 8; /* the mesh has 8 */
        ASSERT_STATUS(fn(&s, t, &obj, TBN_GREEN_UP, &tan, 0, N), TBN_E_RANGE);
        ASSERT_STATUS(fn(&s, t, &obj, TBN_GREEN_UP, &tan, 6, N), TBN_OK); /* the rows not read */
        memset(g, GUARD_FILL, bytes);
        t[5 * N + 3] = saved;
        t[5 * N + 3].b2 = NAN;
        ASSERT_STATUS(fn(&s, t, &obj, TBN_GREEN_UP, &tan, 0, N), TBN_E_RANGE);
        t[5 * N + 3] = saved;
        ck_assert(guard_untouched(g, bytes));
        /* Uncovered texels are not written. */
        t[0].triangle = TBN_NO_TRIANGLE;
        ASSERT_STATUS(fn(&s, t, &obj, TBN_GREEN_UP, &tan, 0, 2), TBN_OK);
        ck_assert(guard_intact(g, bytes));
        ck_assert(g[0] == GUARD_FILL && g[3] == GUARD_FILL && g[4] != GUARD_FILL);
        ck_assert(g[2 * N * 4] == GUARD_FILL);
        memset(g, GUARD_FILL, bytes);
        t[0] = saved;
    }
    free(obj.pixels);
    guard_free(g);
    free(t);
    free(tangents);
    mesh_free(&m);
}
END_TEST

static Suite *texel_suite(void)
{
    Suite *s = suite_create("texel");
    TCase *core = tcase_create("core");
    TCase *limits = tcase_create("limits");
    tcase_set_timeout(core, 60);
    tcase_set_timeout(limits, 60);
    tcase_add_test(core, grid_covers_every_centre_once);
    tcase_add_test(core, grid_lines_through_centres);
    tcase_add_test(core, fans_share_awkward_edges);
    tcase_add_test(core, overlap_lowest_index_wins);
    tcase_add_test(core, slivers_and_single_centres);
    tcase_add_test(core, outside_the_map_is_clipped);
    tcase_add_test(core, rows_split_any_way);
    tcase_add_loop_test(core, kernels_match_scalar, 0, 3);
    tcase_add_test(core, dilate_matches_brute_force);
    tcase_add_test(core, dilate_ties_by_hand);
    tcase_add_test(core, space_rows_split_any_way);
    tcase_add_test(core, surface_point_shader_formulas);
    tcase_add_loop_test(core, round_trips, 0, 12);
    tcase_add_loop_test(core, own_normals_are_up, 0, 12);
    tcase_add_test(core, mirrored_island);
    tcase_add_test(core, greens_and_formats);
    tcase_add_test(limits, degenerate_and_non_finite_cover_nothing);
    tcase_add_test(limits, texel_map_validation);
    tcase_add_test(limits, texel_checks_at_every_level);
    tcase_add_test(limits, dilate_is_linear);
    tcase_add_test(limits, dilate_validation);
    tcase_add_test(limits, surface_point_fallbacks_and_validation);
    tcase_add_test(limits, no_nan_for_finite_input);
    tcase_add_test(limits, space_validation);
    tcase_add_test(limits, space_same_bits_in_every_build);
    tcase_add_loop_test(limits, space_kernels_match_scalar, 0, 2);
    suite_add_tcase(s, core);
    suite_add_tcase(s, limits);
    return s;
}

int main(void)
{
    return test_run_suite(texel_suite());
}
