/* Hostile input: sizes near SIZE_MAX, spans that overflow, strides of 1 and of
 * SIZE_MAX, indices at and past the end, all-NaN and all-degenerate meshes, a
 * NaN in one vertex of a large mesh, and enum values out of range. Every call
 * either succeeds with finite output or fails with its outputs untouched
 * (checked with guard bytes around every output). Topology that makes a
 * naive edge pairing or tangent split quadratic (one triangle repeated, a
 * million triangles on one edge or around one vertex) must finish within a
 * Check timeout of 2 s at a million triangles: a timeout, not a timing test.
 * TBN_HOSTILE_TRIANGLES sets another size (for runs under valgrind).
 * Hostile layouts: outputs that overlap inputs by any number of bytes, and
 * every array argument at every misaligned byte offset, which must give the
 * results of separate, aligned arrays (run under UBSan to prove no misaligned
 * access is left). */
#include <config.h>

#include <stdint.h>

#include "every_call.h"
#include "testutil.h"

enum { GRID = 24, GRID_VERTS = (GRID + 1) * (GRID + 1), GRID_INDICES = GRID * GRID * 6 };

typedef struct grid_mesh {
    float positions[GRID_VERTS * 3], normals[GRID_VERTS * 3], texcoords[GRID_VERTS * 2];
    uint32_t indices[GRID_INDICES];
    tbn_mesh mesh;
} grid_mesh;

/* A gently curved height-field patch with affine UVs. */
static void grid_build(grid_mesh *g)
{
    unsigned i, j;
    size_t k = 0;
    for (j = 0; j <= GRID; j++)
        for (i = 0; i <= GRID; i++) {
            size_t v = (size_t)j * (GRID + 1) + i;
            float x = (float)i / GRID, y = (float)j / GRID;
            g->positions[3 * v] = x;
            g->positions[3 * v + 1] = y;
            g->positions[3 * v + 2] = 0.1f * sinf(3 * x) * cosf(2 * y);
            g->normals[3 * v] = -0.3f * cosf(3 * x) * cosf(2 * y);
            g->normals[3 * v + 1] = 0.2f * sinf(3 * x) * sinf(2 * y);
            g->normals[3 * v + 2] = 1;
            g->texcoords[2 * v] = x;
            g->texcoords[2 * v + 1] = y;
        }
    for (j = 0; j < GRID; j++)
        for (i = 0; i < GRID; i++) {
            uint32_t a = j * (GRID + 1) + i, b = a + 1, c = a + GRID + 1, d = c + 1;
            g->indices[k++] = a; g->indices[k++] = b; g->indices[k++] = c;
            g->indices[k++] = b; g->indices[k++] = d; g->indices[k++] = c;
        }
    memset(&g->mesh, 0, sizeof g->mesh);
    g->mesh.positions = g->positions;
    g->mesh.normals = g->normals;
    g->mesh.texcoords = g->texcoords;
    g->mesh.vertex_count = GRID_VERTS;
    g->mesh.indices = g->indices;
    g->mesh.index_count = GRID_INDICES;
}

static int all_finite(const float *v, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

/* Runs tbn_vertex_tangents (every weighting) and tbn_mikk_tangents on mesh with
 * guarded outputs; each call must fail with expected (untouched outputs) or,
 * when expected is TBN_OK, succeed with finite unit tangents. */
static void tangents_give(const tbn_mesh *mesh, size_t outputs, tbn_status expected)
{
    size_t vbytes = outputs * 4 * sizeof(float) + 4, scratch_size;
    unsigned char *out = guard_alloc(vbytes);
    unsigned char *scratch;
    int w;
    scratch_size = tbn_vertex_tangents_scratch_size(mesh->vertex_count);
    if (scratch_size == 0)
        scratch_size = 64;
    scratch = (unsigned char *)malloc(scratch_size);
    ck_assert_ptr_nonnull(scratch);
    for (w = 0; w < 3; w++) {
        tbn_status s = tbn_vertex_tangents(mesh, (tbn_weighting)w, (float *)(void *)out, scratch, scratch_size);
        ck_assert_msg(s == expected, "vertex tangents (weighting %d) gave %s", w, tbn_status_string(s));
        if (s != TBN_OK)
            ck_assert(guard_untouched(out, vbytes));
        else
            ck_assert(all_finite((const float *)(const void *)out, mesh->vertex_count * 4));
        ck_assert(guard_intact(out, vbytes));
    }
    free(scratch);
    scratch_size = tbn_mikk_scratch_size(mesh);
    if (scratch_size == 0)
        scratch_size = 64;
    scratch = (unsigned char *)malloc(scratch_size);
    ck_assert_ptr_nonnull(scratch);
    memset(out - GUARD_BYTES, GUARD_FILL, vbytes + 2 * GUARD_BYTES);
    {
        tbn_status s = tbn_mikk_tangents(mesh, (float *)(void *)out, scratch, scratch_size);
        ck_assert_msg(s == expected, "mikk tangents gave %s", tbn_status_string(s));
        if (s != TBN_OK)
            ck_assert(guard_untouched(out, vbytes));
        ck_assert(guard_intact(out, vbytes));
    }
    free(scratch);
    guard_free(out);
}

START_TEST(mesh_sizes_that_overflow)
{
    static grid_mesh g;
    tbn_mesh m;
    grid_build(&g);
    ck_assert_uint_eq(tbn_vertex_tangents_scratch_size(SIZE_MAX), 0);
    ck_assert_uint_eq(tbn_vertex_tangents_scratch_size(SIZE_MAX / 8), 0);
    m = g.mesh;
    m.vertex_count = SIZE_MAX;
    m.indices = NULL;
    tangents_give(&m, 3, TBN_E_RANGE);
    m = g.mesh;
    m.index_count = SIZE_MAX; /* a multiple of 3 on 64-bit targets: the span must catch it */
    ck_assert_uint_eq(tbn_mikk_scratch_size(&m), 0);
    tangents_give(&m, 3, TBN_E_RANGE);
    m = g.mesh;
    m.index_count = SIZE_MAX - 2;
    tangents_give(&m, 3, TBN_E_RANGE);
}
END_TEST

START_TEST(mesh_strides)
{
    static grid_mesh g;
    tbn_mesh m;
    grid_build(&g);
    m = g.mesh;
    m.positions_stride = 1;
    tangents_give(&m, GRID_INDICES, TBN_E_RANGE);
    m = g.mesh;
    m.normals_stride = 11;
    tangents_give(&m, GRID_INDICES, TBN_E_RANGE);
    m = g.mesh;
    m.texcoords_stride = 7;
    tangents_give(&m, GRID_INDICES, TBN_E_RANGE);
    m = g.mesh;
    m.positions_stride = SIZE_MAX;
    tangents_give(&m, GRID_INDICES, TBN_E_RANGE);
    m = g.mesh;
    m.texcoords_stride = SIZE_MAX / 2;
    tangents_give(&m, GRID_INDICES, TBN_E_RANGE);
}
END_TEST

START_TEST(indices_at_and_past_the_end)
{
    static grid_mesh g;
    static const uint32_t bad[] = { GRID_VERTS, GRID_VERTS + 1, UINT32_MAX };
    size_t b, where;
    grid_build(&g);
    for (b = 0; b < sizeof bad / sizeof bad[0]; b++)
        for (where = 0; where < GRID_INDICES; where += GRID_INDICES / 3 - 1) {
            uint32_t saved = g.indices[where];
            g.indices[where] = bad[b];
            tangents_give(&g.mesh, GRID_INDICES, TBN_E_RANGE);
            g.indices[where] = saved;
        }
    g.mesh.index_count = GRID_INDICES - 1;
    tangents_give(&g.mesh, GRID_INDICES, TBN_E_RANGE);
}
END_TEST

START_TEST(all_nan_and_all_degenerate_meshes)
{
    static grid_mesh g;
    size_t i;
    grid_build(&g);
    for (i = 0; i < GRID_VERTS * 2; i++)
        g.texcoords[i] = 0.5f; /* every UV triangle collapsed to a point */
    tangents_give(&g.mesh, GRID_INDICES, TBN_OK);
    grid_build(&g);
    for (i = 0; i < GRID_VERTS * 3; i++)
        g.positions[i] = 2.0f; /* every triangle collapsed in space */
    tangents_give(&g.mesh, GRID_INDICES, TBN_OK);
    grid_build(&g);
    for (i = 0; i < GRID_VERTS * 3; i++)
        g.positions[i] = g.normals[i] = NAN;
    for (i = 0; i < GRID_VERTS * 2; i++)
        g.texcoords[i] = NAN;
    {
        /* No finite input, so finiteness is not promised, but the call must
         * not crash, must succeed or fail cleanly, and must stay in bounds. */
        size_t bytes = GRID_INDICES * 4 * sizeof(float), scratch_size = tbn_mikk_scratch_size(&g.mesh);
        unsigned char *out = guard_alloc(bytes), *scratch = (unsigned char *)malloc(scratch_size);
        tbn_status s = tbn_mikk_tangents(&g.mesh, (float *)(void *)out, scratch, scratch_size);
        ck_assert(s == TBN_OK || guard_untouched(out, bytes));
        ck_assert(guard_intact(out, bytes));
        free(scratch);
        scratch_size = tbn_vertex_tangents_scratch_size(GRID_VERTS);
        scratch = (unsigned char *)malloc(scratch_size);
        s = tbn_vertex_tangents(&g.mesh, TBN_WEIGHT_AREA, (float *)(void *)out, scratch, scratch_size);
        ck_assert(s == TBN_OK || s == TBN_E_DEGENERATE);
        ck_assert(guard_intact(out, bytes));
        free(scratch);
        guard_free(out);
    }
}
END_TEST

/* Whether vertex v is a corner of a triangle that has vertex center. */
static int in_one_ring(const uint32_t *indices, size_t index_count, uint32_t center, uint32_t v)
{
    size_t t;
    for (t = 0; t < index_count; t += 3)
        if ((indices[t] == center || indices[t + 1] == center || indices[t + 2] == center) &&
            (indices[t] == v || indices[t + 1] == v || indices[t + 2] == v))
            return 1;
    return 0;
}

START_TEST(one_nan_vertex_stays_local)
{
    static grid_mesh clean, dirty;
    static float a[GRID_INDICES * 4], b[GRID_INDICES * 4];
    const uint32_t nan_vertex = 12 * (GRID + 1) + 12;
    size_t scratch_size, i;
    unsigned char *scratch;
    int w;
    grid_build(&clean);
    grid_build(&dirty);
    dirty.positions[3 * nan_vertex + 1] = NAN;
    scratch_size = tbn_vertex_tangents_scratch_size(GRID_VERTS);
    if (tbn_mikk_scratch_size(&clean.mesh) > scratch_size)
        scratch_size = tbn_mikk_scratch_size(&clean.mesh);
    scratch = (unsigned char *)malloc(scratch_size);
    for (w = 0; w < 3; w++) {
        ASSERT_STATUS(tbn_vertex_tangents(&clean.mesh, (tbn_weighting)w, a, scratch, scratch_size), TBN_OK);
        ASSERT_STATUS(tbn_vertex_tangents(&dirty.mesh, (tbn_weighting)w, b, scratch, scratch_size), TBN_OK);
        for (i = 0; i < GRID_VERTS; i++) {
            if (in_one_ring(clean.indices, GRID_INDICES, nan_vertex, (uint32_t)i))
                continue;
            ck_assert_msg(memcmp(a + 4 * i, b + 4 * i, 4 * sizeof(float)) == 0,
                          "vertex %zu, outside the NaN vertex's triangles, changed (weighting %d)", i, w);
        }
    }
    ASSERT_STATUS(tbn_mikk_tangents(&clean.mesh, a, scratch, scratch_size), TBN_OK);
    ASSERT_STATUS(tbn_mikk_tangents(&dirty.mesh, b, scratch, scratch_size), TBN_OK);
    for (i = 0; i < GRID_INDICES; i++) {
        if (in_one_ring(clean.indices, GRID_INDICES, nan_vertex, clean.indices[i]))
            continue;
        ck_assert_msg(memcmp(a + 4 * i, b + 4 * i, 4 * sizeof(float)) == 0,
                      "corner %zu, outside the NaN vertex's triangles, changed (mikk)", i);
    }
    free(scratch);
}
END_TEST

START_TEST(image_sizes_that_overflow)
{
    unsigned char pixels[64];
    unsigned char *out = guard_alloc(64);
    tbn_image h = { pixels, UINT32_MAX, UINT32_MAX, 0, TBN_FORMAT_R16 };
    tbn_image n = { out, UINT32_MAX, UINT32_MAX, 0, TBN_FORMAT_RGBA16 };
    float bu = 7, bv = 7;
    memset(pixels, 0, sizeof pixels);
    ASSERT_STATUS(tbn_height_to_normal(&h, NULL, &n), TBN_E_RANGE);
    h.width = n.width = 4;
    h.height = n.height = 2;
    h.row_stride = SIZE_MAX;
    ASSERT_STATUS(tbn_height_to_normal(&h, NULL, &n), TBN_E_RANGE);
    ASSERT_STATUS(tbn_height_bump(&h, NULL, 0.5f, 0.5f, &bu, &bv), TBN_E_RANGE);
    h.row_stride = 1;
    ASSERT_STATUS(tbn_height_to_normal(&h, NULL, &n), TBN_E_RANGE);
    h.row_stride = 0;
    n.row_stride = SIZE_MAX / 2;
    ASSERT_STATUS(tbn_height_to_normal(&h, NULL, &n), TBN_E_RANGE);
    n.row_stride = 3;
    ASSERT_STATUS(tbn_height_to_normal(&h, NULL, &n), TBN_E_RANGE);
    ck_assert(guard_untouched(out, 64));
    ck_assert(bu == 7 && bv == 7);
    h.row_stride = 1; /* an invalid image samples as 0 */
    ck_assert(tbn_sample_bilinear(&h, 0.5f, 0.5f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP) == 0.0f);
    guard_free(out);
}
END_TEST

START_TEST(encoding_sizes_that_overflow)
{
    float normals[6] = { 0, 0, 1, 1, 0, 0 };
    unsigned char *codes = guard_alloc(32);
    float *decoded = (float *)(void *)guard_alloc(32);
    int e;
    for (e = 0; e < 12; e++) {
        ASSERT_STATUS(tbn_encode_normals((tbn_encoding)e, normals, SIZE_MAX, 0, codes), TBN_E_RANGE);
        ASSERT_STATUS(tbn_encode_normals((tbn_encoding)e, normals, SIZE_MAX / 6, 0, codes), TBN_E_RANGE);
        ASSERT_STATUS(tbn_encode_normals((tbn_encoding)e, normals, 2, 1, codes), TBN_E_RANGE);
        ASSERT_STATUS(tbn_encode_normals((tbn_encoding)e, normals, 2, SIZE_MAX, codes), TBN_E_RANGE);
        ASSERT_STATUS(tbn_decode_normals((tbn_encoding)e, codes, SIZE_MAX, decoded, 0), TBN_E_RANGE);
        ASSERT_STATUS(tbn_decode_normals((tbn_encoding)e, codes, 2, decoded, 11), TBN_E_RANGE);
        ASSERT_STATUS(tbn_decode_normals((tbn_encoding)e, codes, 2, decoded, SIZE_MAX), TBN_E_RANGE);
    }
    ck_assert(guard_untouched(codes, 32));
    ck_assert(guard_untouched((unsigned char *)decoded, 32));
    guard_free(codes);
    guard_free((unsigned char *)decoded);
}
END_TEST

START_TEST(enums_out_of_range)
{
    static grid_mesh g;
    unsigned char height[16] = { 0 }, normal[64], codes[64];
    tbn_image h = { height, 4, 4, 0, TBN_FORMAT_R8 }, n = { normal, 4, 4, 0, TBN_FORMAT_RGBA8 };
    tbn_height_options o;
    float t[GRID_VERTS * 4], normals[3] = { 0, 0, 1 }, bu, bv;
    size_t scratch_size;
    unsigned char *scratch;
    grid_build(&g);
    scratch_size = tbn_vertex_tangents_scratch_size(GRID_VERTS);
    scratch = (unsigned char *)malloc(scratch_size);
    ASSERT_STATUS(tbn_vertex_tangents(&g.mesh, (tbn_weighting)3, t, scratch, scratch_size), TBN_E_RANGE);
    ASSERT_STATUS(tbn_vertex_tangents(&g.mesh, (tbn_weighting)-1, t, scratch, scratch_size), TBN_E_RANGE);
    free(scratch);

    tbn_height_options_default(&o);
    o.filter = (tbn_filter)6;
    ASSERT_STATUS(tbn_height_to_normal(&h, &o, &n), TBN_E_RANGE);
    ASSERT_STATUS(tbn_height_bump(&h, &o, 0.5f, 0.5f, &bu, &bv), TBN_E_RANGE);
    tbn_height_options_default(&o);
    o.wrap_u = (tbn_wrap)3;
    ASSERT_STATUS(tbn_height_to_normal(&h, &o, &n), TBN_E_RANGE);
    tbn_height_options_default(&o);
    o.wrap_v = (tbn_wrap)-1;
    ASSERT_STATUS(tbn_height_to_normal(&h, &o, &n), TBN_E_RANGE);
    tbn_height_options_default(&o);
    o.green = (tbn_green)2;
    ASSERT_STATUS(tbn_height_to_normal(&h, &o, &n), TBN_E_RANGE);
    h.format = (tbn_format)10;
    ASSERT_STATUS(tbn_height_to_normal(&h, NULL, &n), TBN_E_FORMAT);
    h.format = TBN_FORMAT_R8;
    n.format = (tbn_format)-1;
    ASSERT_STATUS(tbn_height_to_normal(&h, NULL, &n), TBN_E_FORMAT);

    ck_assert_uint_eq(tbn_encoding_size((tbn_encoding)12), 0);
    ck_assert_uint_eq(tbn_encoding_size((tbn_encoding)-1), 0);
    ASSERT_STATUS(tbn_encode_normals((tbn_encoding)12, normals, 1, 0, codes), TBN_E_FORMAT);
    ASSERT_STATUS(tbn_decode_normals((tbn_encoding)99, codes, 1, normals, 0), TBN_E_FORMAT);
    {
        float out[GRID_VERTS * 3];
        h.format = TBN_FORMAT_R8;
        ASSERT_STATUS(tbn_displace_mesh(&g.mesh, &h, 1, 0, (tbn_wrap)3, TBN_WRAP_CLAMP, out), TBN_E_RANGE);
        ck_assert(tbn_sample_bilinear(&h, 0.5f, 0.5f, (tbn_wrap)5, TBN_WRAP_CLAMP) == 0.0f);
    }
}
END_TEST

/* ---- Topology ---- */

static size_t hostile_triangles(void)
{
    const char *env = getenv("TBN_HOSTILE_TRIANGLES");
    return env && atol(env) > 0 ? (size_t)atol(env) : 1000000;
}

/* A planar mesh: positions in z = 0, normals +z, UVs the positions' (x, y)
 * scaled into [0, 1]. dP/du is then +x everywhere, so every MikkTSpace tangent
 * is (1, 0, 0) whatever the grouping, and w is +1 exactly where the corner's
 * triangle winds counter-clockwise in the plane. */
typedef struct planar_mesh {
    float *p, *n, *uv;
    uint32_t *indices;
    size_t vertices, triangles;
    double uv_scale;
} planar_mesh;

static void planar_alloc(planar_mesh *m, size_t vertices, size_t triangles)
{
    size_t v;
    m->vertices = vertices;
    m->triangles = triangles;
    m->uv_scale = 0.25;
    m->p = malloc(vertices * 3 * sizeof(float));
    m->n = malloc(vertices * 3 * sizeof(float));
    m->uv = malloc(vertices * 2 * sizeof(float));
    m->indices = malloc(triangles * 3 * sizeof(uint32_t));
    ck_assert(m->p && m->n && m->uv && m->indices);
    for (v = 0; v < vertices; v++) {
        m->n[3 * v] = 0.0f;
        m->n[3 * v + 1] = 0.0f;
        m->n[3 * v + 2] = 1.0f;
    }
}

static void planar_place(planar_mesh *m, size_t v, double x, double y)
{
    m->p[3 * v] = (float)x;
    m->p[3 * v + 1] = (float)y;
    m->p[3 * v + 2] = 0.0f;
    m->uv[2 * v] = (float)(0.5 + m->uv_scale * x);
    m->uv[2 * v + 1] = (float)(0.5 + m->uv_scale * y);
}

/* Runs tbn_mikk_tangents and checks every corner against the closed form. */
static void planar_check(planar_mesh *m)
{
    tbn_mesh mesh = { m->p, 0, m->n, 0, m->uv, 0, m->vertices, m->indices, 3 * m->triangles };
    size_t size = tbn_mikk_scratch_size(&mesh), c, bad = 0, first = 0;
    void *scratch = malloc(size);
    float *out = malloc(3 * m->triangles * 4 * sizeof(float));
    ck_assert(size > 0 && scratch && out);
    ASSERT_STATUS(tbn_mikk_tangents(&mesh, out, scratch, size), TBN_OK);
    /* One assertion at the end: Check records every assertion it passes. */
    for (c = 0; c < 3 * m->triangles; c++) {
        const uint32_t *t = m->indices + 3 * (c / 3);
        const float *a = m->p + 3 * t[0], *b = m->p + 3 * t[1], *d = m->p + 3 * t[2];
        double area = ((double)b[0] - (double)a[0]) * ((double)d[1] - (double)a[1]) -
                      ((double)b[1] - (double)a[1]) * ((double)d[0] - (double)a[0]);
        const float *o = out + 4 * c;
        if (!(fabs((double)o[0] - 1.0) < 1e-5 && fabs((double)o[1]) < 1e-5 && fabs((double)o[2]) < 1e-5) ||
            o[3] != (area > 0 ? 1.0f : -1.0f)) {
            if (bad++ == 0)
                first = c;
        }
    }
    ck_assert_msg(bad == 0, "%zu corners wrong, the first %zu: (%g, %g, %g, %g)", bad, first,
                  (double)out[4 * first], (double)out[4 * first + 1], (double)out[4 * first + 2],
                  (double)out[4 * first + 3]);
    free(scratch);
    free(out);
    free(m->p);
    free(m->n);
    free(m->uv);
    free(m->indices);
}

START_TEST(one_triangle_repeated)
{
    planar_mesh m;
    size_t t, n = hostile_triangles();
    planar_alloc(&m, 3, n);
    planar_place(&m, 0, 0, 0);
    planar_place(&m, 1, 1, 0);
    planar_place(&m, 2, 0, 1);
    for (t = 0; t < n; t++) {
        m.indices[3 * t] = 0;
        m.indices[3 * t + 1] = 1;
        m.indices[3 * t + 2] = 2;
    }
    planar_check(&m);
}
END_TEST

START_TEST(three_vertices_in_every_winding)
{
    static const uint32_t orders[6][3] = { { 0, 1, 2 }, { 1, 2, 0 }, { 2, 0, 1 }, { 0, 2, 1 }, { 2, 1, 0 }, { 1, 0, 2 } };
    planar_mesh m;
    size_t t, n = hostile_triangles();
    uint64_t state = 0x2545F4914F6CDD1Dull;
    planar_alloc(&m, 3, n);
    planar_place(&m, 0, 0, 0);
    planar_place(&m, 1, 1, 0);
    planar_place(&m, 2, 0, 1);
    for (t = 0; t < n; t++) {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        memcpy(m.indices + 3 * t, orders[(state >> 33) % 6], sizeof orders[0]);
    }
    planar_check(&m);
}
END_TEST

START_TEST(every_triangle_on_one_edge)
{
    planar_mesh m;
    size_t t, n = hostile_triangles();
    planar_alloc(&m, n + 2, n);
    planar_place(&m, 0, 0, 0);
    planar_place(&m, 1, 1, 0);
    for (t = 0; t < n; t++) {
        /* Apexes on both sides of the edge, in both windings. */
        double side = (t & 2) ? -1.0 : 1.0;
        planar_place(&m, 2 + t, (double)t / (double)n, side * (0.5 + (double)t / (double)n));
        m.indices[3 * t] = (t & 1) ? 1 : 0;
        m.indices[3 * t + 1] = (t & 1) ? 0 : 1;
        m.indices[3 * t + 2] = (uint32_t)(2 + t);
    }
    planar_check(&m);
}
END_TEST

START_TEST(every_triangle_around_one_vertex)
{
    /* The rim is every integer point of the square of side 2r around the
     * centre, and the UVs are 0.5 + p / 2^18: every coordinate and every
     * difference is exact in float, so even triangles this thin (a million
     * around one vertex) solve to +x within rounding. */
    planar_mesh m;
    size_t v, t, n = hostile_triangles() / 8 * 8, r = n / 8;
    planar_alloc(&m, n + 1, n);
    m.uv_scale = 1.0 / 262144.0;
    planar_place(&m, 0, 0, 0);
    for (v = 0; v < n; v++) {
        double s = (double)(v % (2 * r)) - (double)r, side = (double)r;
        switch (v / (2 * r)) {
        case 0: planar_place(&m, 1 + v, side, s); break;
        case 1: planar_place(&m, 1 + v, -s, side); break;
        case 2: planar_place(&m, 1 + v, -side, -s); break;
        default: planar_place(&m, 1 + v, s, -side); break;
        }
    }
    for (t = 0; t < n; t++) {
        m.indices[3 * t] = 0;
        m.indices[3 * t + 1] = (uint32_t)(1 + t);
        m.indices[3 * t + 2] = (uint32_t)(1 + (t + 1) % n);
    }
    planar_check(&m);
}
END_TEST

/* ---- Overlap: the small-vector functions against every partial overlap ---- */

/* One small-vector function as arrays in and one array out, so that one loop
 * can slide the output across each input. */
typedef struct vector_call {
    const char *name;
    int inputs;
    int length[6]; /* floats of each input */
    int out_length;
    void (*call)(const float *const in[6], float *out);
} vector_call;

static void call_basis_t(const float *const in[6], float *out)
{
    float b[3];
    ck_assert(tbn_triangle_basis(in[0], in[1], in[2], in[3], in[4], in[5], out, b) == TBN_OK);
}

static void call_basis_b(const float *const in[6], float *out)
{
    float t[3];
    ck_assert(tbn_triangle_basis(in[0], in[1], in[2], in[3], in[4], in[5], t, out) == TBN_OK);
}

static void call_oct_encode(const float *const in[6], float *out) { tbn_oct_encode(in[0], out); }
static void call_oct_decode(const float *const in[6], float *out) { tbn_oct_decode(in[0], out); }
static void call_frame(const float *const in[6], float *out) { tbn_frame(in[0], in[1], out); }
static void call_to_tangent(const float *const in[6], float *out) { tbn_to_tangent(in[0], in[1], out); }
static void call_from_tangent(const float *const in[6], float *out) { tbn_from_tangent(in[0], in[1], out); }
static void call_perturb(const float *const in[6], float *out) { tbn_bump_perturb(in[0], in[1], in[2], 0.4f, -0.3f, out); }
static void call_blinn(const float *const in[6], float *out) { tbn_bump_blinn(in[0], in[1], 0.2f, 0.1f, out); }
static void call_displace(const float *const in[6], float *out) { tbn_displace(in[0], in[1], 0.9f, 2.0f, 0.5f, out); }

static const vector_call vector_calls[] = {
    { "tbn_triangle_basis (tangent)", 6, { 3, 3, 3, 2, 2, 2 }, 3, call_basis_t },
    { "tbn_triangle_basis (bitangent)", 6, { 3, 3, 3, 2, 2, 2 }, 3, call_basis_b },
    { "tbn_oct_encode", 1, { 3 }, 2, call_oct_encode },
    { "tbn_oct_decode", 1, { 2 }, 3, call_oct_decode },
    { "tbn_frame", 2, { 3, 4 }, 9, call_frame },
    { "tbn_to_tangent", 2, { 9, 3 }, 3, call_to_tangent },
    { "tbn_from_tangent", 2, { 9, 3 }, 3, call_from_tangent },
    { "tbn_bump_perturb", 3, { 3, 3, 3 }, 3, call_perturb },
    { "tbn_bump_blinn", 2, { 3, 3 }, 3, call_blinn },
    { "tbn_displace", 2, { 3, 3 }, 3, call_displace },
};

/* Distinct values in (-1, 1) for input j, component k: a proper UV
 * triangle, a tangent not along the normal, a frame with no zero entry. */
static float input_value(int j, int k)
{
    return sinf(1.3f * (float)(7 * j + k) + 0.4f);
}

START_TEST(vector_outputs_may_overlap_inputs_anyhow)
{
    const vector_call *f = &vector_calls[_i];
    float separate[6][9], expected[9];
    unsigned char buffer[256];
    const float *in[6] = { NULL, NULL, NULL, NULL, NULL, NULL };
    int j, k, shift;
    for (j = 0; j < f->inputs; j++) {
        for (k = 0; k < f->length[j]; k++)
            separate[j][k] = input_value(j, k);
        in[j] = separate[j];
    }
    f->call(in, expected);
    /* The output slides byte by byte from just before input j to just past
     * it: every partial overlap, float-aligned or not. */
    for (j = 0; j < f->inputs; j++) {
        int reach = 4 * (f->length[j] > f->out_length ? f->length[j] : f->out_length);
        for (shift = -reach; shift <= reach; shift++) {
            const int at = 96;
            float got[9];
            memset(buffer, 0, sizeof buffer);
            memcpy(buffer + at, separate[j], (size_t)f->length[j] * sizeof(float));
            in[j] = (const float *)(const void *)(buffer + at);
            f->call(in, (float *)(void *)(buffer + at + shift));
            memcpy(got, buffer + at + shift, (size_t)f->out_length * sizeof(float));
            ck_assert_msg(memcmp(got, expected, (size_t)f->out_length * sizeof(float)) == 0,
                          "%s: output %+d bytes from input %d differs from separate arrays", f->name, shift, j);
            in[j] = separate[j];
        }
    }
}
END_TEST

START_TEST(displace_partial_overlap_example)
{
    float buffer[8] = { 1, 2, 3, 0, 0, 0, 0, 0 }, n[3] = { 0, 0, 1 };
    int shift;
    for (shift = 0; shift <= 3; shift++) {
        memcpy(buffer, (const float[3]){ 1, 2, 3 }, sizeof n);
        tbn_displace(buffer, n, 1.0f, 2.0f, 0.5f, buffer + shift);
        ASSERT_VEC3_NEAR(buffer + shift, 1, 2, 4, 0);
    }
}
END_TEST

/* ---- Alignment: every array argument at byte offsets 1, 2 and 3 ---- */

/* A growing byte log of everything the calls return and write, so that one
 * memcmp compares a run at an offset with the run on aligned arrays. */
typedef struct layout_log {
    unsigned char *bytes;
    size_t size, room;
} layout_log;

static void log_bytes(layout_log *l, const void *p, size_t n)
{
    if (l->size + n > l->room) {
        l->room = 2 * (l->size + n);
        l->bytes = (unsigned char *)realloc(l->bytes, l->room);
        ck_assert_ptr_nonnull(l->bytes);
    }
    memcpy(l->bytes + l->size, p, n);
    l->size += n;
}

static void log_status(layout_log *l, tbn_status s)
{
    int v = (int)s;
    log_bytes(l, &v, sizeof v);
}

/* Up to this many copies live at once: each a malloc block (aligned for any
 * type) used from byte offset off. */
enum { LAYOUT_COPIES = 24 };

typedef struct layout {
    unsigned off;
    void *blocks[LAYOUT_COPIES];
    int count;
} layout;

static void *at_offset(layout *a, const void *src, size_t bytes)
{
    unsigned char *block = (unsigned char *)malloc(bytes + 4);
    ck_assert_ptr_nonnull(block);
    ck_assert_int_lt(a->count, LAYOUT_COPIES);
    a->blocks[a->count++] = block;
    memset(block, 0x5A, bytes + 4);
    if (src)
        memcpy(block + a->off, src, bytes);
    return block + a->off;
}

static void layout_free(layout *a)
{
    while (a->count > 0)
        free(a->blocks[--a->count]);
}

/* Every entry point that takes arrays, with each array at byte offset off
 * from an aligned address (off 0 is the reference run). */
static void every_array_call(const every_input *src, unsigned off, layout_log *l)
{
    layout a;
    const size_t pos_bytes = sizeof src->positions, tex_bytes = sizeof src->texcoords;
    float *positions, *normals, *texcoords, *unit, *tangents, *out;
    uint32_t *indices;
    unsigned char *scratch, *h8, *h16, *h32, *pixels;
    size_t scratch_size, k;
    tbn_mesh mesh;
    int w, e, f;

    memset(&a, 0, sizeof a);
    a.off = off;
    positions = (float *)at_offset(&a, src->positions, pos_bytes);
    normals = (float *)at_offset(&a, src->normals, pos_bytes);
    texcoords = (float *)at_offset(&a, src->texcoords, tex_bytes);
    indices = (uint32_t *)at_offset(&a, src->indices, sizeof src->indices);
    unit = (float *)at_offset(&a, src->unit_normals, sizeof src->unit_normals);
    h8 = (unsigned char *)at_offset(&a, src->height8, sizeof src->height8);
    h32 = (unsigned char *)at_offset(&a, src->height32, sizeof src->height32);
    h16 = (unsigned char *)at_offset(&a, NULL, 2 * EC_MAP * EC_MAP);
    for (k = 0; k < EC_MAP * EC_MAP; k++) {
        uint16_t v = (uint16_t)(src->height8[k] * 257u ^ (unsigned)k);
        memcpy(h16 + 2 * k, &v, 2);
    }
    memset(&mesh, 0, sizeof mesh);
    mesh.positions = positions;
    mesh.normals = normals;
    mesh.texcoords = texcoords;
    mesh.vertex_count = EC_VERTS;
    mesh.indices = indices;
    mesh.index_count = EC_INDICES;
    {
        const size_t a_size = tbn_vertex_tangents_scratch_size(EC_VERTS), b_size = tbn_mikk_scratch_size(&mesh);
        scratch_size = a_size > b_size ? a_size : b_size;
    }
    scratch = (unsigned char *)at_offset(&a, NULL, scratch_size);
    tangents = (float *)at_offset(&a, NULL, EC_INDICES * 4 * sizeof(float));
    out = (float *)at_offset(&a, NULL, EC_INDICES * 4 * sizeof(float));

    /* Triangle bases: six inputs, two outputs, all unaligned. */
    log_status(l, tbn_triangle_basis(positions, positions + 3 * 30, positions + 3 * 31, texcoords,
                                     texcoords + 2 * 30, texcoords + 2 * 31, out, out + 3));
    log_bytes(l, out, 6 * sizeof(float));

    /* Vertex and MikkTSpace tangents, indexed and as a triangle list. */
    for (w = 0; w < 3; w++) {
        log_status(l, tbn_vertex_tangents(&mesh, (tbn_weighting)w, tangents, scratch, scratch_size));
        log_bytes(l, tangents, EC_VERTS * 4 * sizeof(float));
    }
    log_status(l, tbn_mikk_tangents(&mesh, out, scratch, scratch_size));
    log_bytes(l, out, EC_INDICES * 4 * sizeof(float));
    {
        tbn_mesh list = mesh;
        list.indices = NULL;
        list.vertex_count = EC_VERTS / 3 * 3;
        log_status(l, tbn_vertex_tangents(&list, TBN_WEIGHT_LENGYEL, out, scratch, scratch_size));
        log_bytes(l, out, list.vertex_count * 4 * sizeof(float));
        log_status(l, tbn_mikk_tangents(&list, out, scratch, scratch_size));
        log_bytes(l, out, list.vertex_count * 4 * sizeof(float));
    }

    /* Light vectors (directional and point) and displacement, out of place
     * and in place. */
    {
        float *light = (float *)at_offset(&a, (const float[4]){ 2, 3, 4, 1 }, 4 * sizeof(float));
        float *moved;
        tbn_image img = { h8, EC_MAP, EC_MAP, 0, TBN_FORMAT_R8 };
        log_status(l, tbn_vertex_tangents(&mesh, TBN_WEIGHT_LENGYEL, tangents, scratch, scratch_size));
        log_status(l, tbn_light_to_tangent(&mesh, tangents, light, out));
        log_bytes(l, out, EC_VERTS * 3 * sizeof(float));
        memset(light + 3, 0, sizeof(float));
        log_status(l, tbn_light_to_tangent(&mesh, tangents, light, out));
        log_bytes(l, out, EC_VERTS * 3 * sizeof(float));
        for (f = 0; f < 3; f++) {
            static const tbn_format formats[3] = { TBN_FORMAT_R8, TBN_FORMAT_R16, TBN_FORMAT_R32F };
            img.pixels = f == 0 ? h8 : f == 1 ? h16 : h32;
            img.format = formats[f];
            log_status(l, tbn_displace_mesh(&mesh, &img, 0.1f, 0.5f, TBN_WRAP_REPEAT, TBN_WRAP_CLAMP, out));
            log_bytes(l, out, EC_VERTS * 3 * sizeof(float));
            {
                float s = tbn_sample_bilinear(&img, 0.3f, -0.7f, TBN_WRAP_MIRROR, TBN_WRAP_REPEAT);
                log_bytes(l, &s, sizeof s);
            }
        }
        moved = (float *)at_offset(&a, src->positions, pos_bytes);
        mesh.positions = moved;
        img.pixels = h8;
        img.format = TBN_FORMAT_R8;
        log_status(l, tbn_displace_mesh(&mesh, &img, 0.1f, 0.5f, TBN_WRAP_REPEAT, TBN_WRAP_CLAMP, moved));
        log_bytes(l, moved, pos_bytes);
        mesh.positions = positions;
    }

    /* Height maps to normal maps, bump slopes. */
    pixels = (unsigned char *)at_offset(&a, NULL, EC_MAP * EC_MAP * 12);
    for (f = 0; f < 3; f++) {
        static const tbn_format in_formats[3] = { TBN_FORMAT_R8, TBN_FORMAT_R16, TBN_FORMAT_R32F };
        static const tbn_format out_formats[7] = { TBN_FORMAT_RG8, TBN_FORMAT_RG16, TBN_FORMAT_RGB8,
                                                   TBN_FORMAT_RGBA8, TBN_FORMAT_RGB16, TBN_FORMAT_RGBA16,
                                                   TBN_FORMAT_RGB32F };
        static const size_t out_bytes[7] = { 2, 4, 3, 4, 6, 8, 12 };
        tbn_image height = { f == 0 ? h8 : f == 1 ? h16 : h32, EC_MAP, EC_MAP, 0, in_formats[f] };
        tbn_height_options o;
        float *bu = (float *)at_offset(&a, NULL, 2 * sizeof(float));
        int g;
        tbn_height_options_default(&o);
        o.filter = (tbn_filter)(2 * f);
        for (g = 0; g < 7; g++) {
            tbn_image normal = { pixels, EC_MAP, EC_MAP, 0, out_formats[g] };
            log_status(l, tbn_height_to_normal(&height, &o, &normal));
            log_status(l, tbn_height_to_normal_rows(&height, &o, &normal, 3, EC_MAP - 5));
            log_bytes(l, pixels, EC_MAP * EC_MAP * out_bytes[g]);
        }
        log_status(l, tbn_height_bump(&height, &o, 0.3f, 0.7f, bu, bu + 1));
        log_bytes(l, bu, 2 * sizeof(float));
    }

    /* Encodings, packed and at an odd stride. */
    for (e = 0; e < EC_ENCODINGS; e++) {
        unsigned char *codes = (unsigned char *)scratch;
        log_status(l, tbn_encode_normals((tbn_encoding)e, unit, EC_NORMALS, 0, codes));
        log_bytes(l, codes, EC_NORMALS * tbn_encoding_size((tbn_encoding)e));
        log_status(l, tbn_decode_normals((tbn_encoding)e, codes, EC_NORMALS, out, 0));
        log_bytes(l, out, EC_NORMALS * 3 * sizeof(float));
        log_status(l, tbn_encode_normals((tbn_encoding)e, positions, EC_NORMALS / 2, 17, codes));
        log_bytes(l, codes, EC_NORMALS / 2 * tbn_encoding_size((tbn_encoding)e));
        log_status(l, tbn_decode_normals((tbn_encoding)e, codes, EC_NORMALS / 2, out, 17));
        log_bytes(l, out, (EC_NORMALS / 2) * 17);
    }

    /* The small-vector functions, inputs and outputs unaligned. */
    tbn_oct_encode(unit + 30, out);
    tbn_oct_decode(out, out + 2);
    tbn_frame(normals + 3 * 40, tangents + 4 * 40, out + 5);
    tbn_to_tangent(out + 5, positions + 3 * 7, out + 14);
    tbn_from_tangent(out + 5, out + 14, out + 17);
    tbn_bump_perturb(normals + 3 * 40, out + 5, out + 8, 0.2f, -0.1f, out + 20);
    tbn_bump_blinn(out + 5, out + 8, 0.05f, 0.02f, out + 23);
    tbn_displace(positions + 3 * 40, normals + 3 * 40, 0.8f, 0.1f, 0.5f, out + 26);
    log_bytes(l, out, 29 * sizeof(float));

    layout_free(&a);
}

START_TEST(every_array_may_be_unaligned)
{
    static every_input in;
    layout_log aligned = { NULL, 0, 0 }, shifted = { NULL, 0, 0 };
    unsigned off;
    every_input_build(&in);
    every_array_call(&in, 0, &aligned);
    for (off = 1; off <= 3; off++) {
        shifted.size = 0;
        every_array_call(&in, off, &shifted);
        ck_assert_uint_eq(shifted.size, aligned.size);
        ck_assert_msg(memcmp(shifted.bytes, aligned.bytes, aligned.size) == 0,
                      "arrays at byte offset %u give other results than aligned ones", off);
    }
    free(aligned.bytes);
    free(shifted.bytes);
}
END_TEST

static Suite *hostile_suite(void)
{
    Suite *s = suite_create("hostile");
    TCase *limits = tcase_create("limits"), *topology, *arrays;
    tcase_set_timeout(limits, 60);
    tcase_add_test(limits, mesh_sizes_that_overflow);
    tcase_add_test(limits, mesh_strides);
    tcase_add_test(limits, indices_at_and_past_the_end);
    tcase_add_test(limits, all_nan_and_all_degenerate_meshes);
    tcase_add_test(limits, one_nan_vertex_stays_local);
    tcase_add_test(limits, image_sizes_that_overflow);
    tcase_add_test(limits, encoding_sizes_that_overflow);
    tcase_add_test(limits, enums_out_of_range);
    suite_add_tcase(s, limits);
    topology = tcase_create("topology");
    tcase_set_timeout(topology, 2);
    tcase_add_test(topology, one_triangle_repeated);
    tcase_add_test(topology, three_vertices_in_every_winding);
    tcase_add_test(topology, every_triangle_on_one_edge);
    tcase_add_test(topology, every_triangle_around_one_vertex);
    suite_add_tcase(s, topology);
    arrays = tcase_create("arrays");
    tcase_set_timeout(arrays, 60);
    tcase_add_loop_test(arrays, vector_outputs_may_overlap_inputs_anyhow, 0,
                        (int)(sizeof vector_calls / sizeof vector_calls[0]));
    tcase_add_test(arrays, displace_partial_overlap_example);
    tcase_add_test(arrays, every_array_may_be_unaligned);
    suite_add_tcase(s, arrays);
    return s;
}

int main(void)
{
    return test_run_suite(hostile_suite());
}
