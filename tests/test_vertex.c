/* tbn_vertex_tangents: closed forms, symmetry properties, three.js reference
 * vectors, the SIMD kernels against the scalar reference, and bad inputs. */
#include <config.h>

#include <float.h>

#include "testutil.h"
#include "vertex_internal.h"

/* The expected values are worked in double from the float inputs on purpose. */
#if defined(__GNUC__)
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#endif

#define PI 3.14159265358979323846

/* A mesh owned by the test: packed arrays. */
typedef struct test_mesh {
    size_t vertex_count, index_count;
    float *p, *n, *uv;
    uint32_t *idx;
} test_mesh;

static test_mesh mesh_new(size_t vertices, size_t indices)
{
    test_mesh m;
    m.vertex_count = vertices;
    m.index_count = indices;
    /* Exact sizes, so that a sanitizer sees any read past the last vertex. */
    m.p = (float *)calloc(vertices ? vertices * 3 : 1, sizeof(float));
    m.n = (float *)calloc(vertices ? vertices * 3 : 1, sizeof(float));
    m.uv = (float *)calloc(vertices ? vertices * 2 : 1, sizeof(float));
    m.idx = (uint32_t *)calloc(indices ? indices : 1, sizeof(uint32_t));
    ck_assert(m.p && m.n && m.uv && m.idx);
    return m;
}

static void mesh_free(test_mesh *m)
{
    free(m->p);
    free(m->n);
    free(m->uv);
    free(m->idx);
}

static tbn_mesh view(const test_mesh *m)
{
    tbn_mesh v;
    memset(&v, 0, sizeof v);
    v.positions = m->p;
    v.normals = m->n;
    v.texcoords = m->uv;
    v.vertex_count = m->vertex_count;
    v.indices = m->idx;
    v.index_count = m->index_count;
    return v;
}

/* Runs a path with a fresh scratch buffer; returns tangents (caller frees). */
static float *tangents_path(const tbn_mesh *mesh, tbn_weighting w, tbni_level level)
{
    size_t size = tbn_vertex_tangents_scratch_size(mesh->vertex_count);
    void *scratch = malloc(size);
    float *out = (float *)malloc(mesh->vertex_count * 4 * sizeof(float) + 1);
    ck_assert(scratch && out);
    /* Scratch holds 0.747f everywhere on entry: every sum must be zeroed before use. */
    memset(scratch, 0x3F, size);
    ASSERT_STATUS(tbni_vertex_tangents_at(mesh, w, out, scratch, size, level), TBN_OK);
    free(scratch);
    return out;
}

static float *tangents_of(const tbn_mesh *mesh, tbn_weighting w)
{
    return tangents_path(mesh, w, TBNI_LEVEL_BEST);
}

/* Every output a unit vector orthogonal to the unit normal, w = +-1. */
static void assert_frames_valid(const tbn_mesh *mesh, const float *t)
{
    size_t v;
    for (v = 0; v < mesh->vertex_count; v++) {
        const float *o = t + 4 * v;
        const float *nn = (const float *)(const void *)((const unsigned char *)mesh->normals +
                                                         v * (mesh->normals_stride ? mesh->normals_stride : 12));
        double n[3] = { nn[0], nn[1], nn[2] }, len, dot;
        len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        ck_assert(isfinite(o[0]) && isfinite(o[1]) && isfinite(o[2]));
        ck_assert(o[3] == 1.0f || o[3] == -1.0f);
        ASSERT_NEAR(sqrt((double)o[0] * o[0] + (double)o[1] * o[1] + (double)o[2] * o[2]), 1.0, 1e-6);
        if (len > 1e-30 && isfinite(len)) {
            dot = (o[0] * n[0] + o[1] * n[1] + o[2] * n[2]) / len;
            ASSERT_NEAR(dot, 0.0, 2e-6);
        }
    }
}

/* A (cols+1) x (rows+1) grid of quads, two triangles each, with a chosen
 * diagonal; callers fill the attributes. */
static test_mesh grid_new(size_t cols, size_t rows)
{
    test_mesh m = mesh_new((cols + 1) * (rows + 1), 6 * cols * rows);
    size_t i, j;
    for (j = 0; j < rows; j++) {
        for (i = 0; i < cols; i++) {
            uint32_t a = (uint32_t)(j * (cols + 1) + i), b = a + 1, c = a + (uint32_t)(cols + 1), d = c + 1;
            uint32_t *q = m.idx + 6 * (j * cols + i);
            q[0] = a; q[1] = b; q[2] = d;
            q[3] = a; q[4] = d; q[5] = c;
        }
    }
    return m;
}

/* ---- Closed forms ---- */

/* A plane z = 0 with affine UVs [u; v] = M [x; y] + c: dP/du and dP/dv are the
 * columns of M^-1, the same on every triangle, so every weighting gives
 * T' = normalize(first column), w = sign(det M) (N = +z), exactly. The plane
 * is then rotated (positions and normals) and the answer rotated alike. */
static const double affine_maps[][6] = {
    { 1, 0, 0, 1, 0, 0 },           /* identity */
    { 2, 0.5, -0.25, 1.5, 0.3, -7 },
    { -1, 0, 0, 1, 0.5, 0.5 },      /* mirrored u: w = -1 */
    { 0.3, -2, 1.1, 0.4, 2, 3 },
    { 0, 1, 1, 0, 0, 0 },           /* u along y, v along x: a reflection, w = -1 */
};

START_TEST(plane_affine_uvs)
{
    const double *M = affine_maps[_i / 3];
    tbn_weighting w = (tbn_weighting)(_i % 3);
    const double rot[3][3] = { { 0.36, 0.48, -0.8 }, { -0.8, 0.6, 0 }, { 0.48, 0.64, 0.6 } }; /* orthonormal */
    test_mesh g = grid_new(5, 4);
    tbn_mesh mesh;
    double det = M[0] * M[3] - M[1] * M[2], tcol[2], bcol[2], t3[3], len;
    float *out;
    size_t v;
    int k;

    for (v = 0; v < g.vertex_count; v++) {
        double x = (double)(v % 6) * 0.25 - 0.4, y = (double)(v / 6) * 0.3 + 0.1, local[3] = { x, y, 0 };
        for (k = 0; k < 3; k++) {
            g.p[3 * v + k] = (float)(rot[k][0] * local[0] + rot[k][1] * local[1] + rot[k][2] * local[2]);
            g.n[3 * v + k] = (float)rot[k][2];
        }
        g.uv[2 * v] = (float)(M[0] * x + M[1] * y + M[4]);
        g.uv[2 * v + 1] = (float)(M[2] * x + M[3] * y + M[5]);
    }
    /* M^-1 = [M3 -M1; -M2 M0] / det: T = (M3, -M2) / det, B = (-M1, M0) / det. */
    tcol[0] = M[3] / det;
    tcol[1] = -M[2] / det;
    bcol[0] = -M[1] / det;
    bcol[1] = M[0] / det;
    (void)bcol;
    len = sqrt(tcol[0] * tcol[0] + tcol[1] * tcol[1]);
    for (k = 0; k < 3; k++)
        t3[k] = (rot[k][0] * tcol[0] + rot[k][1] * tcol[1]) / len;
    mesh = view(&g);
    out = tangents_of(&mesh, w);
    for (v = 0; v < g.vertex_count; v++) {
        ASSERT_VEC3_NEAR(out + 4 * v, t3[0], t3[1], t3[2], 2e-6);
        ASSERT_NEAR(out[4 * v + 3], det > 0 ? 1.0 : -1.0, 0);
    }
    free(out);
    mesh_free(&g);
}
END_TEST

/* A cylinder of radius r, height h: u = phi / 2pi, v = z / h. dP/du is
 * 2 pi r (-sin phi, cos phi, 0) and dP/dv = (0, 0, h): T' = (-sin phi, cos phi, 0)
 * and (N x T) . B = h > 0, w = +1. The facet tangents are horizontal chords
 * from phi - step/2 and phi + step/2 directions, in the plane of N and e_phi,
 * so whatever their weights, Gram-Schmidt against N leaves exactly e_phi: on
 * every vertex, seam columns (u = 0 and u = 1, not shared) included. */
START_TEST(cylinder_analytic)
{
    const size_t cols = 24, rows = 5;
    const double r = 1.7, h = 3.0;
    tbn_weighting w = (tbn_weighting)_i;
    test_mesh g = grid_new(cols, rows);
    tbn_mesh mesh;
    float *out;
    size_t i, j;
    for (j = 0; j <= rows; j++) {
        for (i = 0; i <= cols; i++) {
            size_t v = j * (cols + 1) + i;
            double phi = 2 * PI * (double)i / (double)cols;
            g.p[3 * v] = (float)(r * cos(phi));
            g.p[3 * v + 1] = (float)(r * sin(phi));
            g.p[3 * v + 2] = (float)(h * (double)j / (double)rows);
            g.n[3 * v] = (float)cos(phi);
            g.n[3 * v + 1] = (float)sin(phi);
            g.n[3 * v + 2] = 0.0f;
            g.uv[2 * v] = (float)((double)i / (double)cols);
            g.uv[2 * v + 1] = (float)((double)j / (double)rows);
        }
    }
    mesh = view(&g);
    out = tangents_of(&mesh, w);
    assert_frames_valid(&mesh, out);
    for (j = 0; j <= rows; j++) {
        for (i = 0; i <= cols; i++) {
            size_t v = j * (cols + 1) + i;
            double phi = 2 * PI * (double)i / (double)cols;
            const float *o = out + 4 * v;
            ASSERT_NEAR(o[3], 1.0, 0);
            ASSERT_VEC3_NEAR(o, -sin(phi), cos(phi), 0.0, 2e-6);
        }
    }
    free(out);
    mesh_free(&g);
}
END_TEST

/* A sphere band (theta in [0.3, pi - 0.3], no poles): u = phi / 2pi,
 * v = theta / pi (v grows southward, as image rows do). dP/du is along
 * e_phi = (-sin phi, cos phi, 0) and dP/dv along +e_theta; N = e_r and
 * e_r x e_phi = -e_theta, so w = -1 everywhere. Each facet tangent is a
 * horizontal chord at phi - h or phi + h (h = half a step), so the sum is
 * a e_phi + b e_rho (e_rho the horizontal radial) with |b| <= a tan h, and
 * Gram-Schmidt against e_r turns b e_rho into b cos(theta) e_theta: T' is
 * within angle h of e_phi. On the equator (rows symmetric above and below,
 * cos theta = 0) it is e_phi exactly. */
START_TEST(sphere_analytic)
{
    const size_t cols = 40, rows = 16;
    const double theta0 = 0.3, theta1 = PI - 0.3;
    const double dphi = 2 * PI / (double)cols, dtheta = (theta1 - theta0) / (double)rows;
    tbn_weighting w = (tbn_weighting)_i;
    test_mesh g = grid_new(cols, rows);
    tbn_mesh mesh;
    float *out;
    size_t i, j;
    for (j = 0; j <= rows; j++) {
        for (i = 0; i <= cols; i++) {
            size_t v = j * (cols + 1) + i;
            double phi = dphi * (double)i, theta = theta0 + dtheta * (double)j;
            double e[3] = { sin(theta) * cos(phi), sin(theta) * sin(phi), cos(theta) };
            int k;
            for (k = 0; k < 3; k++) {
                g.p[3 * v + k] = (float)(2.5 * e[k]);
                g.n[3 * v + k] = (float)e[k];
            }
            g.uv[2 * v] = (float)(phi / (2 * PI));
            g.uv[2 * v + 1] = (float)(theta / PI);
        }
    }
    mesh = view(&g);
    out = tangents_of(&mesh, w);
    assert_frames_valid(&mesh, out);
    for (j = 0; j <= rows; j++) {
        for (i = 0; i <= cols; i++) {
            size_t v = j * (cols + 1) + i;
            double phi = dphi * (double)i;
            const float *o = out + 4 * v;
            ASSERT_NEAR(o[3], -1.0, 0);
            ck_assert(-sin(phi) * o[0] + cos(phi) * o[1] >= cos(dphi / 2) - 1e-6);
            if (2 * j == rows)
                ASSERT_VEC3_NEAR(o, -sin(phi), cos(phi), 0.0, 2e-6);
        }
    }
    free(out);
    mesh_free(&g);
}
END_TEST

/* Two planes side by side in z = 0, the left with u = -x (mirrored), the right
 * with u = x, v = y on both, seam vertices not shared. Left: T = (-1, 0, 0),
 * N x T = (0, -1, 0) against B = (0, 1, 0): w = -1. Right: T = (1, 0, 0), w = +1.
 * Exact for every weighting. */
START_TEST(mirrored_left_half)
{
    tbn_weighting w = (tbn_weighting)_i;
    const size_t cols = 4, rows = 3, half_vertices = (cols + 1) * (rows + 1);
    test_mesh left = grid_new(cols, rows), g = mesh_new(2 * half_vertices, 2 * left.index_count);
    tbn_mesh mesh;
    float *out;
    size_t v, k;
    for (k = 0; k < left.index_count; k++) {
        g.idx[k] = left.idx[k];
        g.idx[left.index_count + k] = left.idx[k] + (uint32_t)half_vertices;
    }
    for (v = 0; v < 2 * half_vertices; v++) {
        size_t local = v % half_vertices;
        int is_left = v < half_vertices;
        double x = (double)(local % (cols + 1)) * 0.25, y = (double)(local / (cols + 1)) * 0.5;
        if (is_left)
            x -= 1.0; /* [-1, 0] */
        g.p[3 * v] = (float)x;
        g.p[3 * v + 1] = (float)y;
        g.n[3 * v + 2] = 1.0f;
        g.uv[2 * v] = (float)(is_left ? -x : x);
        g.uv[2 * v + 1] = (float)y;
    }
    mesh = view(&g);
    out = tangents_of(&mesh, w);
    for (v = 0; v < 2 * half_vertices; v++) {
        const float *o = out + 4 * v;
        if (v < half_vertices) {
            ASSERT_VEC3_NEAR(o, -1, 0, 0, 1e-7);
            ASSERT_NEAR(o[3], -1, 0);
        } else {
            ASSERT_VEC3_NEAR(o, 1, 0, 0, 1e-7);
            ASSERT_NEAR(o[3], 1, 0);
        }
    }
    free(out);
    mesh_free(&left);
    mesh_free(&g);
}
END_TEST

/* Vertex 0 shared by two triangles in z = 0 (N = +z) with different maps.
 * A: (0,0) (1,0) (1,1), UVs (0,0) (1,0) (1,1): T = (1,0,0), B = (0,1,0),
 *    area 1/2, angle at vertex 0 pi/4.
 * B: (0,0) (0,-3) (-3,0), UVs (0,0) (-1,0) (0,1): T = (0,3,0), B = (-3,0,0),
 *    area 9/2, angle pi/2. (N x T) . B = 3 * 3 > 0 for B too.
 * Vertex 0 sums: Lengyel (1, 3); area 1/2 (1, 0) + 9/2 (0, 1) ~ (1, 9);
 * angle pi/4 (1, 0) + pi/2 (0, 1) ~ (1, 2). */
START_TEST(weightings_by_hand)
{
    static const float p[5][3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 1, 1, 0 }, { 0, -3, 0 }, { -3, 0, 0 } };
    static const float uv[5][2] = { { 0, 0 }, { 1, 0 }, { 1, 1 }, { -1, 0 }, { 0, 1 } };
    static const uint32_t idx[6] = { 0, 1, 2, 0, 3, 4 };
    static const double expected[3][2] = { { 1, 3 }, { 1, 9 }, { 1, 2 } };
    tbn_weighting w = (tbn_weighting)_i;
    test_mesh g = mesh_new(5, 6);
    tbn_mesh mesh;
    float *out;
    double len = sqrt(expected[w][0] * expected[w][0] + expected[w][1] * expected[w][1]);
    size_t v;
    memcpy(g.p, p, sizeof p);
    memcpy(g.uv, uv, sizeof uv);
    memcpy(g.idx, idx, sizeof idx);
    for (v = 0; v < 5; v++)
        g.n[3 * v + 2] = 1.0f;
    mesh = view(&g);
    out = tangents_of(&mesh, w);
    ASSERT_VEC3_NEAR(out, expected[w][0] / len, expected[w][1] / len, 0, 1e-6);
    ASSERT_NEAR(out[3], 1, 0);
    ASSERT_VEC3_NEAR(out + 4, 1, 0, 0, 1e-6);   /* A alone */
    ASSERT_VEC3_NEAR(out + 12, 0, 1, 0, 1e-6);  /* B alone */
    ASSERT_NEAR(out[15], 1, 0);
    free(out);
    mesh_free(&g);
}
END_TEST

/* ---- Properties ---- */

/* A bumpy, irregular grid with arbitrary smooth UVs and normals. */
static test_mesh bumpy_mesh(size_t cols, size_t rows, uint64_t seed)
{
    test_mesh g = grid_new(cols, rows);
    uint64_t rng = seed;
    size_t v;
    for (v = 0; v < g.vertex_count; v++) {
        double x = (double)(v % (cols + 1)) + 0.3 * test_rand_unit(&rng);
        double y = (double)(v / (cols + 1)) + 0.3 * test_rand_unit(&rng);
        double z = 0.4 * sin(0.7 * x) * cos(0.5 * y), nx = -0.28 * cos(0.7 * x) * cos(0.5 * y),
               ny = 0.2 * sin(0.7 * x) * sin(0.5 * y), len = sqrt(nx * nx + ny * ny + 1);
        g.p[3 * v] = (float)x;
        g.p[3 * v + 1] = (float)y;
        g.p[3 * v + 2] = (float)z;
        g.n[3 * v] = (float)(nx / len);
        g.n[3 * v + 1] = (float)(ny / len);
        g.n[3 * v + 2] = (float)(1 / len);
        g.uv[2 * v] = (float)(0.1 * x + 0.02 * y * y);
        g.uv[2 * v + 1] = (float)(0.1 * y - 0.01 * x);
    }
    return g;
}

/* Which corner a triangle starts at does not matter: within rounding. */
START_TEST(corner_rotation_invariance)
{
    tbn_weighting w = (tbn_weighting)_i;
    test_mesh g = bumpy_mesh(9, 7, 42);
    tbn_mesh mesh = view(&g);
    float *before = tangents_of(&mesh, w), *after;
    size_t t, v;
    for (t = 0; t < g.index_count / 3; t++) {
        uint32_t *q = g.idx + 3 * t, first = q[0];
        if (t % 3 == 0)
            continue; /* leave some as they were */
        q[0] = q[1];
        q[1] = q[2];
        q[2] = first;
        if (t % 3 == 2) { /* rotate twice */
            first = q[0];
            q[0] = q[1];
            q[1] = q[2];
            q[2] = first;
        }
    }
    after = tangents_of(&mesh, w);
    for (v = 0; v < g.vertex_count; v++) {
        ASSERT_VEC3_NEAR(after + 4 * v, before[4 * v], before[4 * v + 1], before[4 * v + 2], 1e-5);
        ASSERT_NEAR(after[4 * v + 3], before[4 * v + 3], 0);
    }
    free(before);
    free(after);
    mesh_free(&g);
}
END_TEST

/* The same mesh as interleaved structs, and at an odd, unaligned stride: the
 * same bits as packed arrays. */
START_TEST(interleaved_matches_packed)
{
    static const size_t strides[] = { 32, 37, 12 + 12 + 8 + 64 };
    tbn_weighting w = (tbn_weighting)(_i % 3);
    size_t stride = strides[_i / 3];
    test_mesh g = bumpy_mesh(8, 6, 7);
    tbn_mesh packed = view(&g), inter = packed;
    unsigned char *block = (unsigned char *)malloc(g.vertex_count * stride + 1);
    float *a, *b;
    size_t v;
    ck_assert_ptr_nonnull(block);
    /* Offset by one byte: every element is misaligned. */
    for (v = 0; v < g.vertex_count; v++) {
        memcpy(block + 1 + v * stride, g.p + 3 * v, 12);
        memcpy(block + 1 + v * stride + 12, g.n + 3 * v, 12);
        memcpy(block + 1 + v * stride + 24, g.uv + 2 * v, 8);
    }
    inter.positions = (const float *)(const void *)(block + 1);
    inter.normals = (const float *)(const void *)(block + 13);
    inter.texcoords = (const float *)(const void *)(block + 25);
    inter.positions_stride = inter.normals_stride = inter.texcoords_stride = stride;
    inter.vertex_count = g.vertex_count; /* the last struct is cut short after its UVs */
    a = tangents_of(&packed, w);
    b = tangents_of(&inter, w);
    ck_assert(memcmp(a, b, g.vertex_count * 4 * sizeof(float)) == 0);
    free(a);
    free(b);
    free(block);
    mesh_free(&g);
}
END_TEST

/* Without indices each vertex belongs to its one triangle: the result is that
 * triangle's tbn_triangle_basis T, Gram-Schmidt against N, and the sign, worked
 * here in double; and the same bits as identity indices. */
START_TEST(non_indexed_is_one_triangle_each)
{
    test_mesh g = bumpy_mesh(5, 4, 99), flat = mesh_new(g.index_count, g.index_count);
    tbn_mesh mesh, with_identity;
    float *out, *out_identity;
    size_t c, t;
    for (c = 0; c < g.index_count; c++) {
        memcpy(flat.p + 3 * c, g.p + 3 * g.idx[c], 12);
        memcpy(flat.n + 3 * c, g.n + 3 * g.idx[c], 12);
        memcpy(flat.uv + 2 * c, g.uv + 2 * g.idx[c], 8);
        flat.idx[c] = (uint32_t)c;
    }
    with_identity = view(&flat);
    mesh = with_identity;
    mesh.indices = NULL;
    mesh.index_count = 12345; /* ignored without indices */
    out = tangents_of(&mesh, TBN_WEIGHT_LENGYEL);
    out_identity = tangents_of(&with_identity, TBN_WEIGHT_LENGYEL);
    ck_assert(memcmp(out, out_identity, flat.vertex_count * 4 * sizeof(float)) == 0);
    for (t = 0; t < flat.vertex_count / 3; t++) {
        float tt[3], bb[3];
        ASSERT_STATUS(tbn_triangle_basis(flat.p + 9 * t, flat.p + 9 * t + 3, flat.p + 9 * t + 6, flat.uv + 6 * t,
                                         flat.uv + 6 * t + 2, flat.uv + 6 * t + 4, tt, bb), TBN_OK);
        for (c = 3 * t; c < 3 * t + 3; c++) {
            const float *n = flat.n + 3 * c;
            double nl = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
            double nd[3] = { n[0] / nl, n[1] / nl, n[2] / nl };
            double d = nd[0] * tt[0] + nd[1] * tt[1] + nd[2] * tt[2], p[3], pl, cross[3], test;
            int k;
            for (k = 0; k < 3; k++)
                p[k] = tt[k] - nd[k] * d;
            pl = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
            cross[0] = nd[1] * tt[2] - nd[2] * tt[1];
            cross[1] = nd[2] * tt[0] - nd[0] * tt[2];
            cross[2] = nd[0] * tt[1] - nd[1] * tt[0];
            test = cross[0] * bb[0] + cross[1] * bb[1] + cross[2] * bb[2];
            ASSERT_VEC3_NEAR(out + 4 * c, p[0] / pl, p[1] / pl, p[2] / pl, 1e-6);
            ASSERT_NEAR(out[4 * c + 3], test < 0 ? -1 : 1, 0);
        }
    }
    free(out);
    free(out_identity);
    mesh_free(&g);
    mesh_free(&flat);
}
END_TEST

/* Normals of any length give the unit normal's answer: scaled by a power of
 * two, the same bits; by 1000 or 1e-3, within rounding. Scaling every
 * position by a power of two scales every T and B exactly: the same bits. */
START_TEST(scale_invariance)
{
    static const float normal_scales[] = { 1024.0f, 0x1p-20f, 1000.0f, 1e-3f };
    /* 2^100 only under Lengyel: areas (scale squared) would overflow float. */
    static const float position_scales[] = { 0x1p40f, 0x1p-40f, 0x1p100f };
    tbn_weighting w = (tbn_weighting)_i;
    test_mesh g = bumpy_mesh(6, 5, 5);
    tbn_mesh mesh = view(&g);
    float *base = tangents_of(&mesh, w), *out, *saved = (float *)malloc(g.vertex_count * 12);
    size_t s, v, k;
    ck_assert_ptr_nonnull(saved);
    memcpy(saved, g.n, g.vertex_count * 12);
    for (s = 0; s < 4; s++) {
        for (k = 0; k < 3 * g.vertex_count; k++)
            g.n[k] = saved[k] * normal_scales[s];
        out = tangents_of(&mesh, w);
        for (v = 0; v < 4 * g.vertex_count; v++)
            ASSERT_NEAR(out[v], base[v], s < 2 ? 0.0 : 1e-6);
        free(out);
    }
    memcpy(g.n, saved, g.vertex_count * 12);
    memcpy(saved, g.p, g.vertex_count * 12);
    for (s = 0; s < (w == TBN_WEIGHT_LENGYEL ? 3u : 2u); s++) {
        for (k = 0; k < 3 * g.vertex_count; k++)
            g.p[k] = saved[k] * position_scales[s];
        out = tangents_of(&mesh, w);
        if (w == TBN_WEIGHT_LENGYEL) {
            ck_assert(memcmp(out, base, g.vertex_count * 16) == 0);
        } else {
            /* The weights scale exactly too, but atan2 of scaled arguments
             * need not round alike. */
            for (v = 0; v < 4 * g.vertex_count; v++)
                ASSERT_NEAR(out[v], base[v], 1e-6);
        }
        free(out);
    }
    free(saved);
    free(base);
    mesh_free(&g);
}
END_TEST

/* ---- three.js reference vectors ---- */

typedef struct three_case {
    test_mesh mesh;
    float *expected; /* 4 floats a vertex */
} three_case;

static three_case three_load(const char *name)
{
    char path[512], line[512];
    FILE *f;
    three_case c;
    size_t v, t, vertices = 0, triangles = 0;
    snprintf(path, sizeof path, "%s/three_%s.txt", TBN_TEST_DATA, name);
    f = fopen(path, "r");
    ck_assert_msg(f != NULL, "cannot open %s", path);
    while (fgets(line, sizeof line, f) && line[0] == '#')
        ;
    ck_assert(sscanf(line, "vertices %zu", &vertices) == 1);
    c.mesh = mesh_new(vertices, 0);
    c.expected = (float *)malloc(vertices * 16 + 1);
    ck_assert_ptr_nonnull(c.expected);
    for (v = 0; v < vertices; v++) {
        float *p = c.mesh.p + 3 * v, *n = c.mesh.n + 3 * v, *uv = c.mesh.uv + 2 * v, *e = c.expected + 4 * v;
        ck_assert(fscanf(f, "%f %f %f %f %f %f %f %f %f %f %f %f", p, p + 1, p + 2, n, n + 1, n + 2, uv, uv + 1,
                         e, e + 1, e + 2, e + 3) == 12);
    }
    ck_assert(fscanf(f, " triangles %zu", &triangles) == 1);
    free(c.mesh.idx);
    c.mesh.index_count = 3 * triangles;
    c.mesh.idx = (uint32_t *)malloc(3 * triangles * sizeof(uint32_t) + 1);
    ck_assert_ptr_nonnull(c.mesh.idx);
    for (t = 0; t < 3 * triangles; t++)
        ck_assert(fscanf(f, "%u", &c.mesh.idx[t]) == 1);
    fclose(f);
    return c;
}

/* On every vertex some solvable triangle uses (tbn_triangle_basis decides),
 * the tangent agrees with three.js's to 1e-5 per component, and w is the same.
 * Why 1e-5: three.js sums in double and rounds once; libtbn rounds each
 * triangle's T to float and sums in float, about 1e-7 relative for the handful
 * of triangles a vertex has, and orthonormalises in float: a few 1e-7 in all,
 * which 1e-5 covers with room (about 1.2e-7 was seen on these files), while a
 * real difference (a wrong weight, a missed triangle, a sign) moves a unit
 * vector by far more. */
static const char *const three_names[] = { "sphere", "torusknot", "cylinder", "mirrored" };

START_TEST(three_reference)
{
    three_case c = three_load(three_names[_i]);
    tbn_mesh mesh = view(&c.mesh);
    float *out = tangents_of(&mesh, TBN_WEIGHT_LENGYEL);
    unsigned char *used = (unsigned char *)calloc(c.mesh.vertex_count, 1);
    size_t t, v, compared = 0, negative = 0;
    ck_assert_ptr_nonnull(used);
    for (t = 0; t < c.mesh.index_count / 3; t++) {
        const uint32_t *q = c.mesh.idx + 3 * t;
        float tt[3], bb[3];
        if (tbn_triangle_basis(c.mesh.p + 3 * q[0], c.mesh.p + 3 * q[1], c.mesh.p + 3 * q[2], c.mesh.uv + 2 * q[0],
                               c.mesh.uv + 2 * q[1], c.mesh.uv + 2 * q[2], tt, bb) == TBN_OK)
            used[q[0]] = used[q[1]] = used[q[2]] = 1;
    }
    for (v = 0; v < c.mesh.vertex_count; v++) {
        const float *e = c.expected + 4 * v, *o = out + 4 * v;
        if (!used[v])
            continue;
        ck_assert_msg(fabs(o[0] - e[0]) <= 1e-5 && fabs(o[1] - e[1]) <= 1e-5 && fabs(o[2] - e[2]) <= 1e-5 &&
                          o[3] == e[3],
                      "%s vertex %zu: (%.8g %.8g %.8g %g), three.js (%.8g %.8g %.8g %g)", three_names[_i], v, o[0],
                      o[1], o[2], o[3], e[0], e[1], e[2], e[3]);
        compared++;
        negative += o[3] < 0;
    }
    /* Nearly every vertex has a contribution; the test cannot pass empty. */
    ck_assert_msg(compared * 100 >= c.mesh.vertex_count * 95, "%zu of %zu compared", compared, c.mesh.vertex_count);
    if (strcmp(three_names[_i], "mirrored") == 0)
        ck_assert_uint_eq(negative, c.mesh.vertex_count / 2);
    free(used);
    free(out);
    free(c.expected);
    mesh_free(&c.mesh);
}
END_TEST

/* ---- SIMD kernels against the scalar reference ---- */

/* A hostile mesh: degenerate UV triangles, repeated indices, NaN and Inf
 * inputs, zero and huge normals, unused vertices, tiny and huge scales. */
static test_mesh hostile_mesh(uint64_t seed)
{
    test_mesh g = bumpy_mesh(13, 11, seed);
    uint64_t rng = seed * 31 + 1;
    size_t i;
    for (i = 0; i < g.vertex_count; i++) {
        double r = test_rand_unit(&rng);
        if (r < 0.03)
            g.uv[2 * i] = g.uv[2 * i + 1] = 0.5f; /* coincident UVs around it */
        else if (r < 0.04)
            g.p[3 * i + (i % 3)] = NAN;
        else if (r < 0.05)
            g.uv[2 * i + (i % 2)] = INFINITY;
        else if (r < 0.07)
            g.n[3 * i] = g.n[3 * i + 1] = g.n[3 * i + 2] = 0.0f;
        else if (r < 0.08)
            g.n[3 * i + 1] = NAN;
        else if (r < 0.10)
            g.n[3 * i] *= 1e30f;
        else if (r < 0.12) {
            g.p[3 * i] *= 1e30f;
            g.p[3 * i + 1] *= -1e30f;
        } else if (r < 0.14) {
            g.p[3 * i] *= 1e-30f;
        }
    }
    for (i = 0; i < g.index_count; i++) {
        double r = test_rand_unit(&rng);
        if (r < 0.02)
            g.idx[i] = g.idx[i - i % 3]; /* a repeated corner */
        else if (r < 0.04)
            g.idx[i] = (uint32_t)(test_rand_next(&rng) % g.vertex_count);
    }
    /* The last vertex is used (the padded-copy path) and one is never used. */
    g.idx[0] = (uint32_t)(g.vertex_count - 1);
    return g;
}

/* Every kernel level this build and CPU have gives the reference's bits. */
static void assert_levels_match(const tbn_mesh *mesh, tbn_weighting w, const float *scalar)
{
    int level;
    for (level = TBNI_LEVEL_SSE2; level <= TBNI_LEVEL_BEST; level++) {
        float *got;
        if ((int)tbni_level_have((tbni_level)level) != level)
            continue;
        got = tangents_path(mesh, w, (tbni_level)level);
        ck_assert_msg(memcmp(scalar, got, mesh->vertex_count * 4 * sizeof(float)) == 0, "level %s, weighting %d",
                      tbni_level_name((tbni_level)level), (int)w);
        free(got);
    }
}

START_TEST(simd_matches_scalar)
{
    tbn_weighting w = (tbn_weighting)(_i % 3);
    test_mesh g = _i < 3 ? bumpy_mesh(17, 13, 3) : hostile_mesh((uint64_t)_i);
    tbn_mesh mesh = view(&g);
    float *scalar = tangents_path(&mesh, w, TBNI_LEVEL_SCALAR);
    float *simd = tangents_path(&mesh, w, TBNI_LEVEL_BEST);
    size_t v;
    /* Bit for bit: the kernels repeat the reference's operations in order. */
    for (v = 0; v < 4 * g.vertex_count; v++)
        ck_assert_msg(memcmp(scalar + v, simd + v, sizeof(float)) == 0, "float %zu: scalar %.9g, %s %.9g", v,
                      scalar[v], tbni_level_name(tbni_level_have(TBNI_LEVEL_BEST)), simd[v]);
    assert_levels_match(&mesh, w, scalar);
    assert_frames_valid(&mesh, scalar);
    free(scalar);
    free(simd);
    mesh_free(&g);
}
END_TEST

/* The same without indices: corners in order, the last vertex in the last
 * triangle; and over 64 triangles, so that whole blocks are taken. */
START_TEST(simd_matches_scalar_non_indexed)
{
    tbn_weighting w = (tbn_weighting)_i;
    test_mesh g = hostile_mesh(77), flat = mesh_new(g.index_count, 0);
    tbn_mesh mesh;
    float *scalar, *simd;
    size_t c;
    for (c = 0; c < g.index_count; c++) {
        memcpy(flat.p + 3 * c, g.p + 3 * g.idx[c], 12);
        memcpy(flat.n + 3 * c, g.n + 3 * g.idx[c], 12);
        memcpy(flat.uv + 2 * c, g.uv + 2 * g.idx[c], 8);
    }
    mesh = view(&flat);
    mesh.indices = NULL;
    scalar = tangents_path(&mesh, w, TBNI_LEVEL_SCALAR);
    simd = tangents_path(&mesh, w, TBNI_LEVEL_BEST);
    ck_assert(memcmp(scalar, simd, flat.vertex_count * 4 * sizeof(float)) == 0);
    assert_levels_match(&mesh, w, scalar);
    assert_frames_valid(&mesh, simd);
    free(scalar);
    free(simd);
    mesh_free(&g);
    mesh_free(&flat);
}
END_TEST

/* A large mesh with its triangles shuffled: blocks of triangles that span
 * many vertices take the prefetching loop. */
START_TEST(simd_matches_scalar_scattered)
{
    test_mesh g = bumpy_mesh(160, 150, 21);
    uint64_t rng = 5;
    tbn_mesh mesh;
    float *scalar, *simd;
    size_t t, triangles = g.index_count / 3;
    for (t = triangles; t > 1; t--) {
        size_t j = (size_t)(test_rand_next(&rng) % t);
        uint32_t tmp[3];
        memcpy(tmp, g.idx + 3 * (t - 1), sizeof tmp);
        memcpy(g.idx + 3 * (t - 1), g.idx + 3 * j, sizeof tmp);
        memcpy(g.idx + 3 * j, tmp, sizeof tmp);
    }
    mesh = view(&g);
    scalar = tangents_path(&mesh, TBN_WEIGHT_LENGYEL, TBNI_LEVEL_SCALAR);
    simd = tangents_path(&mesh, TBN_WEIGHT_LENGYEL, TBNI_LEVEL_BEST);
    ck_assert(memcmp(scalar, simd, g.vertex_count * 4 * sizeof(float)) == 0);
    assert_levels_match(&mesh, TBN_WEIGHT_LENGYEL, scalar);
    free(scalar);
    free(simd);
    mesh_free(&g);
}
END_TEST

/* ---- Fallback, NaN and Inf ---- */

/* Duff et al. 2017's b1 for a unit n, in double, as the header states it. */
static void duff_tangent(const double n[3], double out[3])
{
    double s = signbit(n[2]) ? -1.0 : 1.0, a = -1.0 / (s + n[2]);
    out[0] = 1.0 + s * n[0] * n[0] * a;
    out[1] = s * n[0] * n[1] * a;
    out[2] = -s * n[0];
}

START_TEST(fallback_for_unused_vertices)
{
    static const double normals[][3] = { { 0, 0, 1 }, { 0, 0, -1 }, { 0.6, 0, 0.8 }, { 0.36, -0.48, -0.8 },
                                         { 1, 0, 0 }, { 0, 0, -0.0 }, { 2, 3, 6 } };
    const size_t count = sizeof normals / sizeof normals[0];
    test_mesh g = mesh_new(count, 0);
    tbn_mesh mesh;
    float *out;
    size_t v;
    for (v = 0; v < count; v++) {
        int k;
        for (k = 0; k < 3; k++)
            g.n[3 * v + k] = (float)normals[v][k];
    }
    mesh = view(&g);
    out = tangents_of(&mesh, TBN_WEIGHT_LENGYEL);
    for (v = 0; v < count; v++) {
        double n[3], len, e[3];
        len = sqrt(normals[v][0] * normals[v][0] + normals[v][1] * normals[v][1] + normals[v][2] * normals[v][2]);
        if (len == 0) {
            n[0] = 0; n[1] = 0; n[2] = 1; /* a zero normal is taken as +z */
        } else {
            n[0] = normals[v][0] / len; n[1] = normals[v][1] / len; n[2] = normals[v][2] / len;
        }
        duff_tangent(n, e);
        ASSERT_VEC3_NEAR(out + 4 * v, e[0], e[1], e[2], 1e-6);
        ASSERT_NEAR(out[4 * v + 3], 1, 0);
    }
    /* The named cases: +-z give +x. */
    ASSERT_VEC3_NEAR(out, 1, 0, 0, 0);
    ASSERT_VEC3_NEAR(out + 4, 1, 0, 0, 0);
    assert_frames_valid(&mesh, out);
    free(out);
    mesh_free(&g);
}
END_TEST

/* A tangent parallel to the normal within rounding gets the fallback; one
 * just clear of it does not. Zero and NaN normals count as +z. */
START_TEST(parallel_and_bad_normals)
{
    static const float p[3][3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 } };
    static const float uv[3][2] = { { 0, 0 }, { 1, 0 }, { 0, 1 } }; /* T = +x, B = +y */
    test_mesh g = mesh_new(3, 3);
    tbn_mesh mesh;
    float *out;
    double e[3];
    const double nx[3] = { 1, 0, 0 };
    memcpy(g.p, p, sizeof p);
    memcpy(g.uv, uv, sizeof uv);
    g.idx[0] = 0; g.idx[1] = 1; g.idx[2] = 2;
    g.n[0] = 1.0f;                          /* vertex 0: N = +x = T: fallback */
    g.n[3] = 1.0f; g.n[5] = 0.01f;          /* vertex 1: N close to T, not parallel */
    g.n[6] = NAN;                           /* vertex 2: N taken as +z */
    mesh = view(&g);
    out = tangents_of(&mesh, TBN_WEIGHT_LENGYEL);
    duff_tangent(nx, e);
    ASSERT_VEC3_NEAR(out, e[0], e[1], e[2], 1e-6); /* (0, 0, -1) */
    ASSERT_NEAR(out[3], 1, 0);
    /* T - N (N . T) with N = (1, 0, 0.01) / |N|: (0.01^2, 0, -0.01) / ... ~ (0.01, 0, -1). */
    ASSERT_VEC3_NEAR(out + 4, 0.01 / sqrt(1.0001), 0, -1 / sqrt(1.0001), 1e-5);
    ASSERT_VEC3_NEAR(out + 8, 1, 0, 0, 0);
    ASSERT_NEAR(out[11], 1, 0);
    free(out);
    mesh_free(&g);
}
END_TEST

/* Sums that overflow float, NaN and Inf positions and UVs: triangles that
 * cannot be solved contribute nothing and the output stays finite. */
START_TEST(non_finite_and_overflow)
{
    tbn_weighting w = (tbn_weighting)_i;
    test_mesh g = grid_new(2, 1); /* 6 vertices, 4 triangles */
    tbn_mesh mesh;
    float *out;
    size_t v;
    for (v = 0; v < 6; v++) {
        g.p[3 * v] = (float)(v % 3);
        g.p[3 * v + 1] = (float)(v / 3);
        g.n[3 * v + 2] = 1.0f;
        g.uv[2 * v] = (float)(v % 3);
        g.uv[2 * v + 1] = (float)(v / 3);
    }
    g.p[3 * 2] = NAN; /* vertex 2: its only triangles cannot be solved */
    mesh = view(&g);
    out = tangents_of(&mesh, w);
    assert_frames_valid(&mesh, out);
    ASSERT_VEC3_NEAR(out + 4 * 0, 1, 0, 0, 1e-6); /* from the good quad */
    ASSERT_VEC3_NEAR(out + 4 * 2, 1, 0, 0, 0);    /* fallback for N = +z */
    free(out);
    /* dP/du near FLT_MAX on every triangle: the Lengyel sums overflow. */
    g.p[3 * 2] = 2.0f;
    for (v = 0; v < 6; v++)
        g.p[3 * v] = (float)(v % 3) * 1.5e38f;
    out = tangents_of(&mesh, w);
    assert_frames_valid(&mesh, out);
    free(out);
    mesh_free(&g);
}
END_TEST

/* The same bits in every build, for each weighting: meshes with random
 * indices (repeats make degenerate triangles), positions and UVs from tiny
 * to large, random normals. The hashes of the tangents are those of builds
 * that agree, gcc and clang at -O2 and clang at -std=gnu17 -O3 -march=native
 * -ffp-contract=fast; a compiler that changes a rounding on any path changes
 * them (gcc 12 at -O3 once did, in the area and angle weightings). */
START_TEST(same_bits_in_every_build)
{
    enum { V = 40, T = 64, CASES = 16 };
    static const uint64_t want[3] = { 0x920d56b3c951f723u, 0xb473e80b2fadc9d8u, 0x72082d1c809778acu };
    tbn_weighting w = (tbn_weighting)_i;
    uint64_t got = TEST_HASH_START, rng = 20261224 + (uint64_t)_i;
    int c;
    for (c = 0; c < CASES; c++) {
        static const int ranges[4][2] = { { -60, 60 }, { -20, 20 }, { -3, 2 }, { -100, -80 } };
        int emin = ranges[c % 4][0], emax = ranges[c % 4][1];
        float p[3 * V], n[3 * V], uv[2 * V], out[4 * V];
        uint32_t idx[3 * T];
        size_t size = tbn_vertex_tangents_scratch_size(V), i;
        void *scratch = malloc(size);
        test_mesh g = { V, 3 * T, p, n, uv, idx };
        tbn_mesh mesh = view(&g);
        ck_assert(scratch != NULL);
        for (i = 0; i < 3 * V; i++) {
            p[i] = test_hostile_float(&rng, emin, emax);
            n[i] = (float)(test_rand_unit(&rng) * 2 - 1);
        }
        for (i = 0; i < 2 * V; i++)
            uv[i] = c % 2 == 0 ? (float)test_rand_unit(&rng) : test_hostile_float(&rng, -12, 2);
        for (i = 0; i < 3 * T; i++)
            idx[i] = (uint32_t)(test_rand_next(&rng) % V);
        ASSERT_STATUS(tbn_vertex_tangents(&mesh, w, out, scratch, size), TBN_OK);
        got = test_hash_words(got, out, 4 * V);
        free(scratch);
    }
    ck_assert_msg(got == want[_i] || test_fp_emulated(), "weighting %d: hash 0x%016llx", _i,
                  (unsigned long long)got);
}
END_TEST

/* ---- Limits: every bad input, outputs untouched ---- */

static void expect_failure(const tbn_mesh *mesh, tbn_weighting w, size_t out_floats, void *scratch,
                           size_t scratch_size, tbn_status expected)
{
    unsigned char *out = guard_alloc(out_floats * sizeof(float) + 16);
    ASSERT_STATUS(tbn_vertex_tangents(mesh, w, (float *)(void *)out, scratch, scratch_size), expected);
    ck_assert(guard_untouched(out, out_floats * sizeof(float) + 16));
    guard_free(out);
}

START_TEST(bad_inputs)
{
    test_mesh g = bumpy_mesh(3, 2, 1);
    tbn_mesh good = view(&g), m;
    size_t n = g.vertex_count, size = tbn_vertex_tangents_scratch_size(n);
    void *scratch = malloc(size);
    float *out = (float *)malloc(n * 16);
    ck_assert(scratch && out);

    ASSERT_STATUS(tbn_vertex_tangents(NULL, TBN_WEIGHT_LENGYEL, out, scratch, size), TBN_E_NULL);
    m = good; m.positions = NULL; expect_failure(&m, TBN_WEIGHT_LENGYEL, 4 * n, scratch, size, TBN_E_NULL);
    m = good; m.normals = NULL; expect_failure(&m, TBN_WEIGHT_LENGYEL, 4 * n, scratch, size, TBN_E_NULL);
    m = good; m.texcoords = NULL; expect_failure(&m, TBN_WEIGHT_LENGYEL, 4 * n, scratch, size, TBN_E_NULL);
    ASSERT_STATUS(tbn_vertex_tangents(&good, TBN_WEIGHT_LENGYEL, NULL, scratch, size), TBN_E_NULL);

    expect_failure(&good, (tbn_weighting)3, 4 * n, scratch, size, TBN_E_RANGE);
    expect_failure(&good, (tbn_weighting)-1, 4 * n, scratch, size, TBN_E_RANGE);
    m = good; m.index_count -= 1; expect_failure(&m, TBN_WEIGHT_LENGYEL, 4 * n, scratch, size, TBN_E_RANGE);
    m = good; m.indices = NULL; /* 12 vertices would pass; make it 11 */
    m.vertex_count = n - 1; expect_failure(&m, TBN_WEIGHT_LENGYEL, 4 * n, scratch, size, TBN_E_RANGE);
    g.idx[g.index_count - 1] = (uint32_t)n; /* one past the end, in the last triangle */
    expect_failure(&good, TBN_WEIGHT_AREA, 4 * n, scratch, size, TBN_E_RANGE);
    g.idx[g.index_count - 1] = UINT32_MAX;
    expect_failure(&good, TBN_WEIGHT_ANGLE, 4 * n, scratch, size, TBN_E_RANGE);
    g.idx[g.index_count - 1] = 0;
    m = good; m.positions_stride = 11; expect_failure(&m, TBN_WEIGHT_LENGYEL, 4 * n, scratch, size, TBN_E_RANGE);
    m = good; m.normals_stride = 4; expect_failure(&m, TBN_WEIGHT_LENGYEL, 4 * n, scratch, size, TBN_E_RANGE);
    m = good; m.texcoords_stride = 7; expect_failure(&m, TBN_WEIGHT_LENGYEL, 4 * n, scratch, size, TBN_E_RANGE);
    m = good; m.positions_stride = SIZE_MAX / 2;
    expect_failure(&m, TBN_WEIGHT_LENGYEL, 4 * n, scratch, size, TBN_E_RANGE);

    expect_failure(&good, TBN_WEIGHT_LENGYEL, 4 * n, NULL, size, TBN_E_SCRATCH);
    expect_failure(&good, TBN_WEIGHT_LENGYEL, 4 * n, scratch, size - 1, TBN_E_SCRATCH);
    expect_failure(&good, TBN_WEIGHT_LENGYEL, 4 * n, scratch, 0, TBN_E_SCRATCH);

    /* After all that, the good mesh still works. */
    ASSERT_STATUS(tbn_vertex_tangents(&good, TBN_WEIGHT_LENGYEL, out, scratch, size), TBN_OK);
    free(scratch);
    free(out);
    mesh_free(&g);
}
END_TEST

/* A vertex count whose scratch size overflows: scratch_size says 0 and the
 * call gives TBN_E_RANGE (the arrays need not exist: nothing is read). */
START_TEST(scratch_size_overflow)
{
    static float dummy[4];
    tbn_mesh m;
    size_t huge = SIZE_MAX / 32;
    unsigned char scratch[128];
    ck_assert_uint_eq(tbn_vertex_tangents_scratch_size(0), 64);
    ck_assert_uint_eq(tbn_vertex_tangents_scratch_size(1), 32 + 64);
    ck_assert_uint_eq(tbn_vertex_tangents_scratch_size(1000), 32000 + 64);
    ck_assert_uint_eq(tbn_vertex_tangents_scratch_size(huge), 0); /* 32 huge + 64 > SIZE_MAX */
    ck_assert_uint_eq(tbn_vertex_tangents_scratch_size(SIZE_MAX), 0);
    ck_assert_uint_eq(tbn_vertex_tangents_scratch_size((SIZE_MAX - 64) / 32), (SIZE_MAX - 64) / 32 * 32 + 64);
    memset(&m, 0, sizeof m);
    /* Strides of 1 byte per element would be refused; use overlapping 0-size
     * spans instead: packed positions of a huge count overflow their span
     * first, so pass the smallest count that overflows the scratch only. */
    m.positions = m.normals = m.texcoords = dummy;
    m.vertex_count = huge / 3 * 3; /* non-indexed: a multiple of 3 */
    ck_assert_uint_eq(tbn_vertex_tangents_scratch_size(m.vertex_count), 0);
    expect_failure(&m, TBN_WEIGHT_LENGYEL, 4, scratch, sizeof scratch, TBN_E_RANGE);
}
END_TEST

/* Any alignment works and nothing outside the scratch is written. */
START_TEST(scratch_any_alignment)
{
    test_mesh g = bumpy_mesh(4, 3, 11);
    tbn_mesh mesh = view(&g);
    size_t size = tbn_vertex_tangents_scratch_size(g.vertex_count), offset = (size_t)_i;
    float *reference = tangents_of(&mesh, TBN_WEIGHT_LENGYEL), *out = (float *)malloc(g.vertex_count * 16);
    unsigned char *block = guard_alloc(size + 64);
    ck_assert_ptr_nonnull(out);
    /* The scratch is [block + offset, block + offset + size): mark the rest. */
    ASSERT_STATUS(tbn_vertex_tangents(&mesh, TBN_WEIGHT_LENGYEL, out, block + offset, size), TBN_OK);
    ck_assert(memcmp(out, reference, g.vertex_count * 16) == 0);
    {
        size_t i;
        for (i = 0; i < offset; i++)
            ck_assert_uint_eq(block[i], GUARD_FILL);
        for (i = offset + size; i < size + 64; i++)
            ck_assert_uint_eq(block[i], GUARD_FILL);
    }
    ck_assert(guard_intact(block, size + 64));
    guard_free(block);
    free(out);
    free(reference);
    mesh_free(&g);
}
END_TEST

/* No triangles: every vertex gets the fallback; no vertices: nothing to do. */
START_TEST(empty_meshes)
{
    test_mesh g = bumpy_mesh(2, 2, 3);
    tbn_mesh mesh = view(&g);
    float *out;
    size_t v;
    unsigned char scratch[64];
    float none[4] = { 7, 7, 7, 7 };
    mesh.index_count = 0;
    out = tangents_of(&mesh, TBN_WEIGHT_AREA);
    for (v = 0; v < g.vertex_count; v++) {
        double n[3] = { g.n[3 * v], g.n[3 * v + 1], g.n[3 * v + 2] }, len, e[3];
        len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        n[0] /= len; n[1] /= len; n[2] /= len;
        duff_tangent(n, e);
        ASSERT_VEC3_NEAR(out + 4 * v, e[0], e[1], e[2], 1e-6);
        ASSERT_NEAR(out[4 * v + 3], 1, 0);
    }
    free(out);
    mesh.vertex_count = 0;
    mesh.indices = NULL;
    ASSERT_STATUS(tbn_vertex_tangents(&mesh, TBN_WEIGHT_LENGYEL, none, scratch, sizeof scratch), TBN_OK);
    ASSERT_NEAR(none[0], 7, 0);
    mesh_free(&g);
}
END_TEST

/* Each path (scalar and SIMD), each weighting, indexed and as a triangle
 * list, with positions, normals, UVs, indices, tangents and scratch all at
 * byte offset 1, 2 or 3 (_i + 1): the bits of aligned arrays, and under UBSan
 * no misaligned access. The grid is large enough for the AVX2 blocks of 64
 * triangles and their prefetches. */
START_TEST(paths_take_unaligned_arrays)
{
    const size_t off = (size_t)_i + 1;
    test_mesh g = bumpy_mesh(60, 40, 3);
    const size_t vb = g.vertex_count * 12, ub = g.vertex_count * 8, ib = g.index_count * 4;
    const size_t tb = g.vertex_count * 16, sb = tbn_vertex_tangents_scratch_size(g.vertex_count);
    unsigned char *block = (unsigned char *)malloc(2 * vb + ub + ib + tb + sb + 6 * 8);
    unsigned char *p = block + off, *n = p + vb + 8, *uv = n + vb + 8, *idx = uv + ub + 8, *out = idx + ib + 8;
    unsigned char *scratch = out + tb + 8;
    tbn_mesh mesh, aligned = view(&g);
    int path, w, list;
    ck_assert_ptr_nonnull(block);
    memcpy(p, g.p, vb);
    memcpy(n, g.n, vb);
    memcpy(uv, g.uv, ub);
    memcpy(idx, g.idx, ib);
    memset(&mesh, 0, sizeof mesh);
    mesh.positions = (const float *)(const void *)p;
    mesh.normals = (const float *)(const void *)n;
    mesh.texcoords = (const float *)(const void *)uv;
    for (list = 0; list < 2; list++) {
        mesh.vertex_count = aligned.vertex_count = list ? g.vertex_count / 3 * 3 : g.vertex_count;
        mesh.indices = list ? NULL : (const uint32_t *)(const void *)idx;
        aligned.indices = list ? NULL : g.idx;
        mesh.index_count = aligned.index_count = list ? 0 : g.index_count;
        for (path = TBNI_LEVEL_SCALAR; path <= TBNI_LEVEL_BEST; path++)
            for (w = 0; w < 3; w++) {
                float *want = tangents_path(&aligned, (tbn_weighting)w, (tbni_level)path);
                ASSERT_STATUS(tbni_vertex_tangents_at(&mesh, (tbn_weighting)w, (float *)(void *)out, scratch, sb,
                                                      (tbni_level)path),
                              TBN_OK);
                ck_assert_msg(memcmp(out, want, mesh.vertex_count * 16) == 0,
                              "path %d, weighting %d, %s, offset %u", path, w, list ? "list" : "indexed",
                              (unsigned)off);
                free(want);
            }
    }
    free(block);
    mesh_free(&g);
}
END_TEST

static Suite *vertex_suite(void)
{
    Suite *s = suite_create("vertex");
    TCase *core = tcase_create("core");
    TCase *limits = tcase_create("limits");
    tcase_set_timeout(core, 60);
    tcase_add_loop_test(core, plane_affine_uvs, 0, (int)(3 * (sizeof affine_maps / sizeof affine_maps[0])));
    tcase_add_loop_test(core, cylinder_analytic, 0, 3);
    tcase_add_loop_test(core, sphere_analytic, 0, 3);
    tcase_add_loop_test(core, mirrored_left_half, 0, 3);
    tcase_add_loop_test(core, weightings_by_hand, 0, 3);
    tcase_add_loop_test(core, corner_rotation_invariance, 0, 3);
    tcase_add_loop_test(core, interleaved_matches_packed, 0, 9);
    tcase_add_test(core, non_indexed_is_one_triangle_each);
    tcase_add_loop_test(core, scale_invariance, 0, 3);
    tcase_add_loop_test(core, three_reference, 0, (int)(sizeof three_names / sizeof three_names[0]));
    tcase_add_loop_test(core, simd_matches_scalar, 0, 12);
    tcase_add_loop_test(core, simd_matches_scalar_non_indexed, 0, 3);
    tcase_add_test(core, simd_matches_scalar_scattered);
    tcase_add_test(core, fallback_for_unused_vertices);
    tcase_add_test(core, parallel_and_bad_normals);
    tcase_add_loop_test(limits, non_finite_and_overflow, 0, 3);
    tcase_add_loop_test(limits, same_bits_in_every_build, 0, 3);
    tcase_add_test(limits, bad_inputs);
    tcase_add_test(limits, scratch_size_overflow);
    tcase_add_loop_test(limits, scratch_any_alignment, 0, 64);
    tcase_add_loop_test(limits, paths_take_unaligned_arrays, 0, 3);
    tcase_add_test(limits, empty_meshes);
    suite_add_tcase(s, core);
    suite_add_tcase(s, limits);
    return s;
}

int main(void)
{
    return test_run_suite(vertex_suite());
}
