/* tbn_mikk_tangents: the reference vectors of both npm ports and of the
 * reference mikktspace.c, indexing independence, hand-derived frames,
 * degenerate input and validation. */
#include <config.h>

#include <float.h>

#include "testutil.h"
#include "mikk_internal.h"

/* ---- Meshes as corner lists ---- */

typedef struct corners {
    size_t n;
    float *p, *nrm, *uv;     /* 3, 3, 2 floats a corner */
    float *three, *wasm;     /* 4 floats a corner: the ports' answers */
} corners;

static void corners_alloc(corners *m, size_t n)
{
    m->n = n;
    m->p = calloc(n * 3 + 1, sizeof(float));
    m->nrm = calloc(n * 3 + 1, sizeof(float));
    m->uv = calloc(n * 2 + 1, sizeof(float));
    m->three = calloc(n * 4 + 1, sizeof(float));
    m->wasm = calloc(n * 4 + 1, sizeof(float));
    ck_assert(m->p && m->nrm && m->uv && m->three && m->wasm);
}

static void corners_free(corners *m)
{
    free(m->p);
    free(m->nrm);
    free(m->uv);
    free(m->three);
    free(m->wasm);
}

static float float_from_bits(uint32_t b)
{
    float f;
    memcpy(&f, &b, sizeof f);
    return f;
}

static uint32_t bits_of(float f)
{
    uint32_t b;
    memcpy(&b, &f, sizeof b);
    return b;
}

static void load_vectors(const char *name, corners *m)
{
    char path[512], line[512];
    size_t count = 0, c = 0;
    FILE *f;
    snprintf(path, sizeof path, "%s/mikk_%s.txt", TBN_TEST_DATA, name);
    f = fopen(path, "r");
    ck_assert_msg(f != NULL, "cannot open %s", path);
    while (fgets(line, sizeof line, f))
        if (line[0] != '#')
            count++;
    corners_alloc(m, count);
    rewind(f);
    while (fgets(line, sizeof line, f)) {
        unsigned v[16];
        int k;
        if (line[0] == '#')
            continue;
        ck_assert_int_eq(sscanf(line, "%x %x %x %x %x %x %x %x %x %x %x %x %x %x %x %x", &v[0], &v[1], &v[2], &v[3],
                                &v[4], &v[5], &v[6], &v[7], &v[8], &v[9], &v[10], &v[11], &v[12], &v[13], &v[14],
                                &v[15]), 16);
        for (k = 0; k < 3; k++) {
            m->p[3 * c + k] = float_from_bits(v[k]);
            m->nrm[3 * c + k] = float_from_bits(v[3 + k]);
        }
        m->uv[2 * c] = float_from_bits(v[6]);
        m->uv[2 * c + 1] = float_from_bits(v[7]);
        for (k = 0; k < 4; k++) {
            m->three[4 * c + k] = float_from_bits(v[8 + k]);
            m->wasm[4 * c + k] = float_from_bits(v[12 + k]);
        }
        c++;
    }
    fclose(f);
    ck_assert(c == count && count % 3 == 0);
}

/* Runs tbn_mikk_tangents with exactly the scratch it asks for. */
static tbn_status run_mikk(const tbn_mesh *mesh, float *out)
{
    size_t size = tbn_mikk_scratch_size(mesh);
    void *scratch;
    tbn_status status;
    ck_assert(size > 0);
    scratch = malloc(size);
    ck_assert_ptr_nonnull(scratch);
    status = tbn_mikk_tangents(mesh, out, scratch, size);
    free(scratch);
    return status;
}

static tbn_mesh mesh_of(const corners *m)
{
    tbn_mesh mesh;
    memset(&mesh, 0, sizeof mesh);
    mesh.positions = m->p;
    mesh.normals = m->nrm;
    mesh.texcoords = m->uv;
    mesh.vertex_count = m->n;
    return mesh;
}

typedef struct vertex8 {
    float p[3], n[3], uv[2];
} vertex8;

static tbn_mesh mesh_of_vertices(const vertex8 *v, size_t vertex_count, const uint32_t *indices, size_t index_count)
{
    tbn_mesh mesh;
    mesh.positions = v[0].p;
    mesh.positions_stride = sizeof(vertex8);
    mesh.normals = v[0].n;
    mesh.normals_stride = sizeof(vertex8);
    mesh.texcoords = v[0].uv;
    mesh.texcoords_stride = sizeof(vertex8);
    mesh.vertex_count = vertex_count;
    mesh.indices = indices;
    mesh.index_count = index_count;
    return mesh;
}

/* ---- Reference vectors ---- */

static const char *const vector_names[] = {
    "box", "sphere", "torusknot", "cylinder", "mirror", "degenerate", "nonmanifold", "duplicated", "split", "noise",
};

/* Compares against one port: every w equal, every xyz within 1e-6. Returns
 * the number of corners whose four floats are bit-identical. */
static size_t compare_port(const char *name, const char *port, const float *ours, const float *theirs, size_t n)
{
    size_t c, identical = 0;
    for (c = 0; c < n; c++) {
        const float *a = ours + 4 * c, *b = theirs + 4 * c;
        int k, same = 1;
        ck_assert_msg(a[3] == b[3], "%s, %s: corner %zu w = %g, expected %g", name, port, c, (double)a[3], (double)b[3]);
        for (k = 0; k < 3; k++) {
            ck_assert_msg(fabs((double)a[k] - (double)b[k]) <= 1e-6,
                          "%s, %s: corner %zu component %d = %.9g, expected %.9g", name, port, c, k, (double)a[k], (double)b[k]);
            ck_assert_msg(isfinite(a[k]), "%s: corner %zu not finite", name, c);
        }
        for (k = 0; k < 4; k++)
            if (bits_of(a[k]) != bits_of(b[k]))
                same = 0;
        identical += (size_t)same;
    }
    return identical;
}

START_TEST(reference_vectors)
{
    const char *name = vector_names[_i];
    corners m;
    tbn_mesh mesh;
    float *out;
    size_t same_three, same_wasm;
    load_vectors(name, &m);
    mesh = mesh_of(&m);
    out = malloc(m.n * 4 * sizeof(float));
    ck_assert_ptr_nonnull(out);
    ASSERT_STATUS(run_mikk(&mesh, out), TBN_OK);
    same_three = compare_port(name, "three.js", out, m.three, m.n);
    same_wasm = compare_port(name, "mikktspace-wasm", out, m.wasm, m.n);
    printf("mikk %-12s %5zu corners: %5zu bit-identical to three.js, %5zu to mikktspace-wasm\n", name, m.n,
           same_three, same_wasm);
    free(out);
    corners_free(&m);
}
END_TEST

/* The vectors of the reference mikktspace.c itself (mikk_reference.txt):
 * hundreds of small meshes aimed at the tail of its edge sort, each fed
 * unindexed and compared bit for bit. Every differing corner is printed
 * (up to a limit) before the test fails, so one run shows how far apart the
 * two are. */
typedef struct ref_set {
    size_t meshes, corners;
    size_t *first, *count; /* per mesh: its first corner and its corner count */
    size_t *declared;      /* per mesh: the count its header states */
    char (*kind)[32];
    corners c;             /* c.three holds the reference's tangents */
} ref_set;

static void load_reference_set(ref_set *r)
{
    char path[512], line[512];
    size_t mesh_cap = 0, m = (size_t)-1, c = 0;
    FILE *f;
    memset(r, 0, sizeof *r);
    snprintf(path, sizeof path, "%s/mikk_reference.txt", TBN_TEST_DATA);
    f = fopen(path, "r");
    ck_assert_msg(f != NULL, "cannot open %s", path);
    while (fgets(line, sizeof line, f)) {
        if (strncmp(line, "# mesh ", 7) == 0)
            mesh_cap++;
        else if (line[0] != '#')
            r->corners++;
    }
    ck_assert(mesh_cap > 0);
    corners_alloc(&r->c, r->corners);
    r->first = calloc(mesh_cap, sizeof *r->first);
    r->count = calloc(mesh_cap, sizeof *r->count);
    r->declared = calloc(mesh_cap, sizeof *r->declared);
    r->kind = calloc(mesh_cap, sizeof *r->kind);
    ck_assert(r->first && r->count && r->declared && r->kind);
    rewind(f);
    while (fgets(line, sizeof line, f)) {
        unsigned v[12], number;
        size_t declared;
        int k;
        if (strncmp(line, "# mesh ", 7) == 0) {
            if (m != (size_t)-1)
                ck_assert_msg(r->count[m] == r->declared[m], "mesh %zu: %zu corners, header says %zu", m, r->count[m],
                              r->declared[m]);
            m++;
            ck_assert_int_eq(sscanf(line, "# mesh %u %31s %zu corners", &number, r->kind[m], &declared), 3);
            ck_assert_msg(number == m && declared % 3 == 0 && declared > 0, "mesh header: %s", line);
            r->kind[m][strcspn(r->kind[m], ":")] = 0;
            r->first[m] = c;
            r->count[m] = 0;
            r->declared[m] = declared;
            continue;
        }
        if (line[0] == '#')
            continue;
        ck_assert_msg(m != (size_t)-1, "corner before the first mesh header");
        ck_assert_int_eq(sscanf(line, "%x %x %x %x %x %x %x %x %x %x %x %x", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5],
                                &v[6], &v[7], &v[8], &v[9], &v[10], &v[11]), 12);
        for (k = 0; k < 3; k++) {
            r->c.p[3 * c + k] = float_from_bits(v[k]);
            r->c.nrm[3 * c + k] = float_from_bits(v[3 + k]);
        }
        r->c.uv[2 * c] = float_from_bits(v[6]);
        r->c.uv[2 * c + 1] = float_from_bits(v[7]);
        for (k = 0; k < 4; k++)
            r->c.three[4 * c + k] = float_from_bits(v[8 + k]);
        r->count[m]++;
        c++;
    }
    fclose(f);
    ck_assert(m != (size_t)-1 && r->count[m] == r->declared[m]);
    r->meshes = m + 1;
    ck_assert(c == r->corners);
}

static void free_reference_set(ref_set *r)
{
    corners_free(&r->c);
    free(r->first);
    free(r->count);
    free(r->declared);
    free(r->kind);
}

START_TEST(reference_source_vectors)
{
    enum { PRINT_LIMIT = 200 };
    ref_set r;
    size_t m, printed = 0, identical = 0, differing_meshes = 0;
    load_reference_set(&r);
    for (m = 0; m < r.meshes; m++) {
        size_t n = r.count[m], c, first = r.first[m], differing = 0;
        tbn_mesh mesh;
        float *out = malloc(n * 4 * sizeof(float));
        ck_assert_ptr_nonnull(out);
        memset(&mesh, 0, sizeof mesh);
        mesh.positions = r.c.p + 3 * first;
        mesh.normals = r.c.nrm + 3 * first;
        mesh.texcoords = r.c.uv + 2 * first;
        mesh.vertex_count = n;
        ASSERT_STATUS(run_mikk(&mesh, out), TBN_OK);
        for (c = 0; c < n; c++) {
            const float *a = out + 4 * c, *b = r.c.three + 4 * (first + c);
            int k, same = 1;
            for (k = 0; k < 4; k++)
                if (bits_of(a[k]) != bits_of(b[k]))
                    same = 0;
            identical += (size_t)same;
            if (same)
                continue;
            differing++;
            if (printed++ < PRINT_LIMIT)
                printf("mikk reference mesh %zu (%s) corner %zu: libtbn %08x %08x %08x %08x (%.9g %.9g %.9g %g), "
                       "reference %08x %08x %08x %08x (%.9g %.9g %.9g %g)\n",
                       m, r.kind[m], c, (unsigned)bits_of(a[0]), (unsigned)bits_of(a[1]), (unsigned)bits_of(a[2]),
                       (unsigned)bits_of(a[3]), (double)a[0], (double)a[1], (double)a[2], (double)a[3],
                       (unsigned)bits_of(b[0]), (unsigned)bits_of(b[1]), (unsigned)bits_of(b[2]),
                       (unsigned)bits_of(b[3]), (double)b[0], (double)b[1], (double)b[2], (double)b[3]);
        }
        if (differing)
            printf("mikk reference mesh %zu (%s): %zu of %zu corners differ\n", m, r.kind[m], differing, n);
        differing_meshes += differing != 0;
        free(out);
    }
    printf("mikk reference.c  %zu meshes, %zu corners: %zu bit-identical; %zu meshes differ\n", r.meshes, r.corners,
           identical, differing_meshes);
    fflush(stdout); /* a failing check ends the test's process without flushing */
    ck_assert_msg(identical == r.corners, "%zu of %zu corners in %zu of %zu meshes differ from the reference",
                  r.corners - identical, r.corners, differing_meshes, r.meshes);
    free_reference_set(&r);
}
END_TEST

/* The SIMD kernels against the scalar reference: bit-identical, on the
 * reference meshes and on a random soup with shared, degenerate and
 * zero-UV-area triangles. */
static void expect_paths_agree(const tbn_mesh *mesh, size_t n, const char *what)
{
    size_t size = tbn_mikk_scratch_size(mesh);
    void *scratch = malloc(size);
    float *a = malloc(n * 16 + 16), *b = malloc(n * 16 + 16);
    int level;
    ck_assert(scratch && a && b);
    ASSERT_STATUS(tbni_mikk_tangents_path(mesh, a, scratch, size, TBNI_LEVEL_SCALAR, false), TBN_OK);
    for (level = TBNI_LEVEL_SSE2; level <= TBNI_LEVEL_BEST; level++) {
        ASSERT_STATUS(tbni_mikk_tangents_path(mesh, b, scratch, size, (tbni_level)level, false), TBN_OK);
        ck_assert_msg(memcmp(a, b, n * 16) == 0, "%s: kernel level %d and scalar differ", what, level);
    }
    /* The per-fan groups against the reference's walk. */
    ASSERT_STATUS(tbni_mikk_tangents_path(mesh, b, scratch, size, TBNI_LEVEL_BEST, true), TBN_OK);
    ck_assert_msg(memcmp(a, b, n * 16) == 0, "%s: fan groups and walk differ", what);
    free(scratch);
    free(a);
    free(b);
}

START_TEST(simd_matches_scalar)
{
    if (_i < (int)(sizeof vector_names / sizeof vector_names[0])) {
        corners m;
        tbn_mesh mesh;
        load_vectors(vector_names[_i], &m);
        mesh = mesh_of(&m);
        expect_paths_agree(&mesh, m.n, vector_names[_i]);
        corners_free(&m);
    } else if (_i == (int)(sizeof vector_names / sizeof vector_names[0]) + 1) {
        /* A cone of 150 triangles around one welded apex: fans beyond the
         * per-fan solver's limit. Half the fan has its UVs turned 180 degrees,
         * so the apex has two groups. */
        enum { SIDES = 150 };
        static vertex8 v[2 * (SIDES + 1) + 1];
        static uint32_t idx[3 * SIDES];
        size_t i;
        tbn_mesh mesh;
        v[0] = (vertex8){ { 0, 0, 0.5f }, { 0, 0, 1 }, { 0.5f, 0.5f } };
        for (i = 0; i <= SIDES; i++) {
            float a = (float)(6.283185307179586 * (double)i / SIDES), x = cosf(a), y = sinf(a);
            v[1 + 2 * i] = (vertex8){ { x, y, 0 }, { 0.6f * x, 0.6f * y, 0.8f }, { 0.5f + 0.25f * x, 0.5f + 0.25f * y } };
            v[2 + 2 * i] = (vertex8){ { x, y, 0 }, { 0.6f * x, 0.6f * y, 0.8f }, { 0.5f - 0.25f * x, 0.5f - 0.25f * y } };
        }
        for (i = 0; i < SIDES; i++) {
            uint32_t off = i < SIDES / 2 ? 1u : 2u;
            idx[3 * i] = 0;
            idx[3 * i + 1] = off + 2 * (uint32_t)i;
            idx[3 * i + 2] = off + 2 * (uint32_t)(i + 1);
        }
        mesh = mesh_of_vertices(v, 2 * (SIDES + 1) + 1, idx, 3 * SIDES);
        expect_paths_agree(&mesh, 3 * SIDES, "cone");
    } else {
        /* 3000 random triangles over 400 vertices on a 4-level lattice, so
         * that positions and UVs repeat (degenerate and zero-area cases). */
        enum { V = 400, N = 9000 };
        static vertex8 v[V];
        static uint32_t idx[N];
        uint64_t state = 7;
        size_t i;
        tbn_mesh mesh;
        for (i = 0; i < V; i++) {
            int k;
            float n[3], l;
            for (k = 0; k < 3; k++)
                v[i].p[k] = (float)(test_rand_next(&state) % 4) * 0.5f;
            for (k = 0; k < 3; k++)
                n[k] = (float)test_rand_unit(&state) - 0.5f;
            n[2] += 1.0f;
            l = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            for (k = 0; k < 3; k++)
                v[i].n[k] = n[k] / l;
            v[i].uv[0] = (float)(test_rand_next(&state) % 4) * 0.25f;
            v[i].uv[1] = (float)(test_rand_next(&state) % 4) * 0.25f;
        }
        for (i = 0; i < N; i++)
            idx[i] = (uint32_t)(test_rand_next(&state) % V);
        mesh = mesh_of_vertices(v, V, idx, N);
        expect_paths_agree(&mesh, N, "random lattice soup");
        /* Again with UVs in general position: no zero UV areas, so the
         * per-fan groups run on this tangle of non-manifold edges. */
        for (i = 0; i < V; i++) {
            v[i].uv[0] = (float)test_rand_unit(&state);
            v[i].uv[1] = (float)test_rand_unit(&state);
        }
        expect_paths_agree(&mesh, N, "random soup, general UVs");
    }
}
END_TEST

/* ---- Indexing independence ---- */

/* Builds an indexed copy: vertices in a shuffled order, each distinct corner
 * stored `copies` times (the copies chosen at random per corner). */
static void index_corners(const corners *m, unsigned copies, uint64_t seed, float **vp, float **vn, float **vuv,
                          uint32_t **indices, size_t *vertex_count)
{
    size_t n = m->n, c, unique = 0, v;
    uint32_t *first = malloc(n * sizeof(uint32_t)), *perm;
    size_t *slot_of = malloc(n * sizeof(size_t));
    ck_assert(first && slot_of);
    /* Group bitwise-identical corners (quadratic, fine for test meshes). */
    for (c = 0; c < n; c++) {
        size_t d;
        first[c] = (uint32_t)c;
        for (d = 0; d < c; d++) {
            if (first[d] == d && memcmp(m->p + 3 * d, m->p + 3 * c, 12) == 0 &&
                memcmp(m->nrm + 3 * d, m->nrm + 3 * c, 12) == 0 && memcmp(m->uv + 2 * d, m->uv + 2 * c, 8) == 0) {
                first[c] = (uint32_t)d;
                break;
            }
        }
        if (first[c] == c)
            slot_of[c] = unique++;
        else
            slot_of[c] = slot_of[first[c]];
    }
    *vertex_count = unique * copies;
    perm = malloc(*vertex_count * sizeof(uint32_t));
    ck_assert_ptr_nonnull(perm);
    for (v = 0; v < *vertex_count; v++)
        perm[v] = (uint32_t)v;
    for (v = *vertex_count; v > 1; v--) {
        size_t j = (size_t)(test_rand_next(&seed) % v);
        uint32_t tmp = perm[v - 1];
        perm[v - 1] = perm[j];
        perm[j] = tmp;
    }
    *vp = malloc(*vertex_count * 12 + 4);
    *vn = malloc(*vertex_count * 12 + 4);
    *vuv = malloc(*vertex_count * 8 + 4);
    *indices = malloc(n * sizeof(uint32_t));
    ck_assert(*vp && *vn && *vuv && *indices);
    for (c = 0; c < n; c++) {
        unsigned k = (unsigned)(test_rand_next(&seed) % copies);
        uint32_t dst = perm[slot_of[c] * copies + k];
        if (first[c] == c) {
            unsigned j;
            for (j = 0; j < copies; j++) {
                uint32_t d2 = perm[slot_of[c] * copies + j];
                memcpy(*vp + 3 * (size_t)d2, m->p + 3 * c, 12);
                memcpy(*vn + 3 * (size_t)d2, m->nrm + 3 * c, 12);
                memcpy(*vuv + 2 * (size_t)d2, m->uv + 2 * c, 8);
            }
        }
        (*indices)[c] = dst;
    }
    free(first);
    free(slot_of);
    free(perm);
}

START_TEST(indexing_does_not_matter)
{
    const char *name = vector_names[_i];
    corners m;
    tbn_mesh flat, indexed;
    float *expected, *out, *vp, *vn, *vuv;
    uint32_t *indices;
    size_t vertex_count;
    unsigned copies;
    load_vectors(name, &m);
    flat = mesh_of(&m);
    expected = malloc(m.n * 16);
    out = malloc(m.n * 16);
    ck_assert(expected && out);
    ASSERT_STATUS(run_mikk(&flat, expected), TBN_OK);
    for (copies = 1; copies <= 3; copies++) {
        index_corners(&m, copies, 1234 + copies, &vp, &vn, &vuv, &indices, &vertex_count);
        memset(&indexed, 0, sizeof indexed);
        indexed.positions = vp;
        indexed.normals = vn;
        indexed.texcoords = vuv;
        indexed.vertex_count = vertex_count;
        indexed.indices = indices;
        indexed.index_count = m.n;
        ASSERT_STATUS(run_mikk(&indexed, out), TBN_OK);
        ck_assert_msg(memcmp(out, expected, m.n * 16) == 0, "%s: indexed with %u copies differs", name, copies);
        free(vp);
        free(vn);
        free(vuv);
        free(indices);
    }
    free(expected);
    free(out);
    corners_free(&m);
}
END_TEST

/* ---- Hand-derived frames ---- */

START_TEST(planar_quad_follows_u)
{
    /* u runs along +x, v along +y, normal +z: T = +x, w = +1 at every corner. */
    const vertex8 v[4] = {
        { { 0, 0, 0 }, { 0, 0, 1 }, { 0, 0 } }, { { 2, 0, 0 }, { 0, 0, 1 }, { 1, 0 } },
        { { 2, 2, 0 }, { 0, 0, 1 }, { 1, 1 } }, { { 0, 2, 0 }, { 0, 0, 1 }, { 0, 1 } },
    };
    const uint32_t idx[6] = { 0, 1, 2, 0, 2, 3 };
    tbn_mesh mesh = mesh_of_vertices(v, 4, idx, 6);
    float out[24];
    int c;
    ASSERT_STATUS(run_mikk(&mesh, out), TBN_OK);
    for (c = 0; c < 6; c++) {
        ASSERT_VEC3_NEAR(out + 4 * c, 1, 0, 0, 0);
        ASSERT_NEAR(out[4 * c + 3], 1, 0);
    }
}
END_TEST

START_TEST(rotated_uvs_rotate_the_tangent)
{
    /* u along the direction (3, 4)/5 in the plane: T = (0.6, 0.8, 0). */
    const float s = 0.6f, k = 0.8f;
    vertex8 v[3];
    const float pos[3][2] = { { 0, 0 }, { 1, 0 }, { 0, 1 } };
    tbn_mesh mesh;
    float out[12];
    int c;
    for (c = 0; c < 3; c++) {
        v[c].p[0] = pos[c][0];
        v[c].p[1] = pos[c][1];
        v[c].p[2] = 0;
        v[c].n[0] = 0;
        v[c].n[1] = 0;
        v[c].n[2] = 1;
        /* (u, v) = R^T (x, y) with R the rotation taking +x to (s, k). */
        v[c].uv[0] = s * pos[c][0] + k * pos[c][1];
        v[c].uv[1] = -k * pos[c][0] + s * pos[c][1];
    }
    mesh = mesh_of_vertices(v, 3, NULL, 0);
    ASSERT_STATUS(run_mikk(&mesh, out), TBN_OK);
    for (c = 0; c < 3; c++) {
        ASSERT_VEC3_NEAR(out + 4 * c, 0.6, 0.8, 0, 1e-6);
        ASSERT_NEAR(out[4 * c + 3], 1, 0);
    }
}
END_TEST

START_TEST(tangent_is_projected_onto_the_normal_plane)
{
    /* dP/du = +x but the vertex normals lean: n = (sin a, 0, cos a). The
     * projection of x onto n's plane, normalised, is (cos a, 0, -sin a). */
    const double a = 0.3;
    const float sn = (float)sin(a), cs = (float)cos(a);
    const vertex8 v[3] = {
        { { 0, 0, 0 }, { sn, 0, cs }, { 0, 0 } },
        { { 1, 0, 0 }, { sn, 0, cs }, { 1, 0 } },
        { { 0, 1, 0 }, { sn, 0, cs }, { 0, 1 } },
    };
    tbn_mesh mesh = mesh_of_vertices(v, 3, NULL, 0);
    float out[12];
    int c;
    ASSERT_STATUS(run_mikk(&mesh, out), TBN_OK);
    for (c = 0; c < 3; c++) {
        ASSERT_VEC3_NEAR(out + 4 * c, cos(a), 0, -sin(a), 1e-6);
        ASSERT_NEAR(out[4 * c + 3], 1, 0);
    }
}
END_TEST

START_TEST(tiny_sums_are_left_as_the_reference_leaves_them)
{
    /* dP/du = (1, 0, 0) exactly and every normal n = (1, 2^-140, 0), unit in
     * float: the projection (1, 0, 0) - (n . x) n = (0, -2^-140, 0) has every
     * component below FLT_MIN, so it is not normalised, and neither is its
     * angle-weighted sum. Corners 0 and 1 see a right angle in n's plane and
     * keep a subnormal tangent along -y; corner 2's projected edges are
     * parallel (angle 0), so its sum is zero. */
    const float tiny = ldexpf(1.0f, -140);
    const vertex8 v[3] = {
        { { 0, 0, 0 }, { 1, tiny, 0 }, { 0, 0 } },
        { { 1, 0, 0 }, { 1, tiny, 0 }, { 1, 0 } },
        { { 0, 1, 0 }, { 1, tiny, 0 }, { 0, 1 } },
    };
    tbn_mesh mesh = mesh_of_vertices(v, 3, NULL, 0);
    float out[12];
    int c;
    ASSERT_STATUS(run_mikk(&mesh, out), TBN_OK);
    for (c = 0; c < 3; c++) {
        const float *t = out + 4 * c;
        ck_assert_msg(t[0] == 0.0f && t[2] == 0.0f && t[1] <= 0.0f && fabsf(t[1]) <= FLT_MIN,
                      "corner %d: (%a, %a, %a)", c, (double)t[0], (double)t[1], (double)t[2]);
        ck_assert_msg((t[1] != 0.0f) == (c != 2), "corner %d: y = %a", c, (double)t[1]);
        ASSERT_NEAR(t[3], 1, 0);
    }
}
END_TEST

START_TEST(mirrored_uvs_give_negative_w_and_split)
{
    /* Two triangles sharing the edge x = 0; u = |x| mirrors the left one. The
     * shared vertices weld (same UV), but orientation splits them: right
     * side T = +x, w = +1; left side dP/du = -x, and w = -1. */
    const vertex8 v[4] = {
        { { 0, 0, 0 }, { 0, 0, 1 }, { 0, 0 } },  { { 0, 1, 0 }, { 0, 0, 1 }, { 0, 1 } },
        { { 1, 0, 0 }, { 0, 0, 1 }, { 1, 0 } },  { { -1, 0, 0 }, { 0, 0, 1 }, { 1, 0 } },
    };
    const uint32_t idx[6] = { 0, 2, 1, 0, 1, 3 };
    tbn_mesh mesh = mesh_of_vertices(v, 4, idx, 6);
    float out[24];
    int c;
    ASSERT_STATUS(run_mikk(&mesh, out), TBN_OK);
    for (c = 0; c < 3; c++) {
        ASSERT_VEC3_NEAR(out + 4 * c, 1, 0, 0, 0);
        ASSERT_NEAR(out[4 * c + 3], 1, 0);
        ASSERT_VEC3_NEAR(out + 12 + 4 * c, -1, 0, 0, 0);
        ASSERT_NEAR(out[12 + 4 * c + 3], -1, 0);
    }
}
END_TEST

START_TEST(angle_weighted_average)
{
    /* Triangles A = (0, 1, 2) and B = (0, 3, 1) in the z = 0 plane share the
     * welded edge 0-1. Their affine UV maps give, by hand:
     *   A: u = x, v = x + y     -> dP/du = (1, -1), corner angles 90 (at 0), 45 (at 1)
     *   B: u = x - y, v = x     -> dP/du = (0, -1), corner angles 45 (at 0), 90 (at 1)
     * both with positive UV area. At vertex 0 the tangent is
     * (pi/2) (1, -1)/sqrt2 + (pi/4) (0, -1), normalised: (sqrt2, -sqrt2 - 1) / sqrt(5 + 2 sqrt2);
     * at vertex 1, (pi/4) (1, -1)/sqrt2 + (pi/2) (0, -1): (1/sqrt2, -1/sqrt2 - 2) / sqrt(5 + 2 sqrt2). */
    const vertex8 v[4] = {
        { { 0, 0, 0 }, { 0, 0, 1 }, { 0, 0 } },
        { { 1, 0, 0 }, { 0, 0, 1 }, { 1, 1 } },
        { { 0, 1, 0 }, { 0, 0, 1 }, { 0, 1 } },
        { { 1, -1, 0 }, { 0, 0, 1 }, { 2, 1 } },
    };
    const uint32_t idx[6] = { 0, 1, 2, 0, 3, 1 };
    tbn_mesh mesh = mesh_of_vertices(v, 4, idx, 6);
    const double r2 = sqrt(2.0), len = sqrt(5.0 + 2.0 * r2);
    float out[24];
    int c;
    ASSERT_STATUS(run_mikk(&mesh, out), TBN_OK);
    ASSERT_VEC3_NEAR(out + 0, r2 / len, -(r2 + 1) / len, 0, 1e-6);     /* A, vertex 0 */
    ASSERT_VEC3_NEAR(out + 4, (1 / r2) / len, -(1 / r2 + 2) / len, 0, 1e-6); /* A, vertex 1 */
    ASSERT_VEC3_NEAR(out + 8, 1 / r2, -1 / r2, 0, 1e-6);               /* A, vertex 2 alone */
    ck_assert(memcmp(out + 12, out + 0, 16) == 0);                     /* B, vertex 0 */
    ASSERT_VEC3_NEAR(out + 16, 0, -1, 0, 1e-6);                        /* B, vertex 3 alone */
    ck_assert(memcmp(out + 20, out + 4, 16) == 0);                     /* B, vertex 1 */
    for (c = 0; c < 6; c++)
        ASSERT_NEAR(out[4 * c + 3], 1, 0);
}
END_TEST

START_TEST(opposite_tangents_split_the_vertex)
{
    /* Two triangles around vertex 0 with UV maps turned 180 degrees from
     * each other (orientation kept): dP/du = +x and -x exactly, so the
     * 180-degree threshold keeps each corner of vertex 0 on its own. */
    const vertex8 v[5] = {
        { { 0, 0, 0 }, { 0, 0, 1 }, { 0.5f, 0.5f } },
        { { 1, 0, 0 }, { 0, 0, 1 }, { 0.75f, 0.5f } },
        { { 0, 1, 0 }, { 0, 0, 1 }, { 0.5f, 0.25f } },   /* used by B: uv = 0.5 - 0.25 p */
        { { -1, 0, 0 }, { 0, 0, 1 }, { 0.75f, 0.5f } },
        { { 0, 1, 0 }, { 0, 0, 1 }, { 0.5f, 0.75f } },   /* used by A: uv = 0.5 + 0.25 p */
    };
    /* A = (0, 1, 4): T = +x; B = (0, 4', 3) with 4' = vertex 2 (same position,
     * other UV), T = -x. The edge 0-(0,1) is not welded (UVs differ), so the
     * groups are joined only if something else joined them: they are not,
     * and each keeps its own tangent. */
    const uint32_t idx[6] = { 0, 1, 4, 0, 2, 3 };
    tbn_mesh mesh = mesh_of_vertices(v, 5, idx, 6);
    float out[24];
    int c;
    ASSERT_STATUS(run_mikk(&mesh, out), TBN_OK);
    for (c = 0; c < 3; c++) {
        ASSERT_VEC3_NEAR(out + 4 * c, 1, 0, 0, 1e-7);
        ASSERT_VEC3_NEAR(out + 12 + 4 * c, -1, 0, 0, 1e-7);
        ASSERT_NEAR(out[4 * c + 3], 1, 0);
        ASSERT_NEAR(out[12 + 4 * c + 3], 1, 0);
    }
}
END_TEST

START_TEST(degenerate_triangle_inherits)
{
    /* A good quad plus a collapsed triangle (0, 0, 2) whose corners weld to the
     * quad's vertices 0 and 2: they take those corners' tangents. A second
     * collapsed triangle on its own vertices gets the default (1, 0, 0, -1). */
    const vertex8 v[7] = {
        { { 0, 0, 0 }, { 0, 0, 1 }, { 0, 0 } }, { { 0, 2, 0 }, { 0, 0, 1 }, { 1, 0 } },
        { { -2, 2, 0 }, { 0, 0, 1 }, { 1, 1 } }, { { -2, 0, 0 }, { 0, 0, 1 }, { 0, 1 } },
        { { 5, 5, 5 }, { 0, 0, 1 }, { 0, 0 } }, { { 5, 5, 5 }, { 0, 0, 1 }, { 1, 0 } },
        { { 6, 5, 5 }, { 0, 0, 1 }, { 1, 1 } },
    };
    const uint32_t idx[12] = { 0, 1, 2, 0, 2, 3, 0, 0, 2, 4, 5, 6 };
    tbn_mesh mesh = mesh_of_vertices(v, 7, idx, 12);
    float out[48];
    int c;
    ASSERT_STATUS(run_mikk(&mesh, out), TBN_OK);
    /* u runs along +y here: T = (0, 1, 0), and (N x T) = -x = dP/dv: w = +1. */
    for (c = 0; c < 6; c++) {
        ASSERT_VEC3_NEAR(out + 4 * c, 0, 1, 0, 1e-7);
        ASSERT_NEAR(out[4 * c + 3], 1, 0);
    }
    ck_assert(memcmp(out + 24, out + 0, 16) == 0);
    ck_assert(memcmp(out + 28, out + 0, 16) == 0);
    ck_assert(memcmp(out + 32, out + 8, 16) == 0);
    for (c = 9; c < 12; c++) {
        ASSERT_VEC3_NEAR(out + 4 * c, 1, 0, 0, 0);
        ASSERT_NEAR(out[4 * c + 3], -1, 0);
    }
}
END_TEST

START_TEST(zero_uv_area_joins_without_contributing)
{
    /* Triangle B = (0, 3, 4) has uv (0, 0) at every corner (zero UV area) and
     * is welded to A = (0, 1, 2) at vertex 0 alone: the two share no edge, so
     * no group reaches B. A keeps its own tangent, undisturbed by B, and all of
     * B's corners keep the reference's default (1, 0, 0, -1). */
    const vertex8 v[4] = {
        { { 0, 0, 0 }, { 0, 0, 1 }, { 0, 0 } }, { { 1, 0, 0 }, { 0, 0, 1 }, { 1, 0 } },
        { { 0, 1, 0 }, { 0, 0, 1 }, { 0, 1 } }, { { 1, -1, 0 }, { 0, 0, 1 }, { 0, 0 } },
    };
    vertex8 w[5];
    const uint32_t idx[6] = { 0, 1, 2, 0, 3, 4 };
    tbn_mesh mesh;
    float out[24];
    int c;
    memcpy(w, v, sizeof v);
    w[4] = (vertex8){ { 1, 0, 0 }, { 0, 0, 1 }, { 0, 0 } };
    mesh = mesh_of_vertices(w, 5, idx, 6);
    ASSERT_STATUS(run_mikk(&mesh, out), TBN_OK);
    for (c = 0; c < 3; c++) {
        ASSERT_VEC3_NEAR(out + 4 * c, 1, 0, 0, 0);
        ASSERT_NEAR(out[4 * c + 3], 1, 0);
    }
    for (c = 3; c < 6; c++) {
        ASSERT_VEC3_NEAR(out + 4 * c, 1, 0, 0, 0);
        ASSERT_NEAR(out[4 * c + 3], -1, 0);
    }
}
END_TEST

START_TEST(zero_uv_area_neighbour_takes_the_group)
{
    /* Now B = (0, 3, 1) shares A's edge 0-1 (welded: same UVs (0,0) and (1,0)),
     * while its third vertex has uv (0.5, 0): collinear UVs, zero area. B joins
     * the groups at vertices 0 and 1 and takes A's tangent there with A's sign;
     * B adds no weight, so the tangent stays exactly +x. Its corner 3 is
     * reached by no group: (1, 0, 0, -1). */
    const vertex8 v[4] = {
        { { 0, 0, 0 }, { 0, 0, 1 }, { 0, 0 } }, { { 1, 0, 0 }, { 0, 0, 1 }, { 1, 0 } },
        { { 0, 1, 0 }, { 0, 0, 1 }, { 0, 1 } }, { { 1, -1, 0 }, { 0, 0, 1 }, { 0.5f, 0 } },
    };
    const uint32_t idx[6] = { 0, 1, 2, 0, 3, 1 };
    tbn_mesh mesh = mesh_of_vertices(v, 4, idx, 6);
    float out[24];
    int c;
    ASSERT_STATUS(run_mikk(&mesh, out), TBN_OK);
    for (c = 0; c < 3; c++) {
        ASSERT_VEC3_NEAR(out + 4 * c, 1, 0, 0, 0);
        ASSERT_NEAR(out[4 * c + 3], 1, 0);
    }
    ck_assert(memcmp(out + 12, out + 0, 16) == 0);
    ck_assert(memcmp(out + 20, out + 4, 16) == 0);
    ASSERT_VEC3_NEAR(out + 16, 1, 0, 0, 0);
    ASSERT_NEAR(out[19], -1, 0);
}
END_TEST

START_TEST(all_degenerate_mesh)
{
    /* Every triangle has repeated positions: every corner gets (1, 0, 0, -1). */
    const vertex8 v[3] = {
        { { 1, 2, 3 }, { 0, 1, 0 }, { 0, 0 } }, { { 1, 2, 3 }, { 0, 1, 0 }, { 1, 0 } },
        { { 4, 2, 3 }, { 0, 1, 0 }, { 0, 1 } },
    };
    const uint32_t idx[9] = { 0, 1, 2, 2, 2, 2, 0, 0, 1 };
    tbn_mesh mesh = mesh_of_vertices(v, 3, idx, 9);
    float out[36];
    int c;
    ASSERT_STATUS(run_mikk(&mesh, out), TBN_OK);
    for (c = 0; c < 9; c++) {
        ASSERT_VEC3_NEAR(out + 4 * c, 1, 0, 0, 0);
        ASSERT_NEAR(out[4 * c + 3], -1, 0);
    }
}
END_TEST

START_TEST(interleaved_and_packed_agree)
{
    corners m;
    tbn_mesh flat, strided;
    vertex8 *v;
    float *a, *b;
    size_t c;
    load_vectors("noise", &m);
    flat = mesh_of(&m);
    v = malloc(m.n * sizeof *v);
    a = malloc(m.n * 16);
    b = malloc(m.n * 16);
    ck_assert(v && a && b);
    for (c = 0; c < m.n; c++) {
        memcpy(v[c].p, m.p + 3 * c, 12);
        memcpy(v[c].n, m.nrm + 3 * c, 12);
        memcpy(v[c].uv, m.uv + 2 * c, 8);
    }
    strided = mesh_of_vertices(v, m.n, NULL, 0);
    ASSERT_STATUS(run_mikk(&flat, a), TBN_OK);
    ASSERT_STATUS(run_mikk(&strided, b), TBN_OK);
    ck_assert(memcmp(a, b, m.n * 16) == 0);
    free(v);
    free(a);
    free(b);
    corners_free(&m);
}
END_TEST

START_TEST(gltf_sign_routes_agree)
{
    /* glTF route 1: the file's (downward) UVs, store -w. Route 2: flipped
     * UVs 1 - v, store w. Flipping v reverses every UV orientation, so w must
     * be exactly negated and T unchanged up to the rounding of 1 - v. */
    const char *name = _i ? "mirror" : "noise";
    corners m;
    tbn_mesh mesh;
    float *a, *b;
    size_t c;
    load_vectors(name, &m);
    mesh = mesh_of(&m);
    a = malloc(m.n * 16);
    b = malloc(m.n * 16);
    ck_assert(a && b);
    ASSERT_STATUS(run_mikk(&mesh, a), TBN_OK);
    for (c = 0; c < m.n; c++)
        m.uv[2 * c + 1] = 1.0f - m.uv[2 * c + 1];
    ASSERT_STATUS(run_mikk(&mesh, b), TBN_OK);
    for (c = 0; c < m.n; c++) {
        ASSERT_NEAR(b[4 * c + 3], -a[4 * c + 3], 0);
        ASSERT_VEC3_NEAR(b + 4 * c, a[4 * c], a[4 * c + 1], a[4 * c + 2], 1e-5);
    }
    free(a);
    free(b);
    corners_free(&m);
}
END_TEST

/* ---- Limits ---- */

START_TEST(acos_matches_libm)
{
    /* Every float in [-1, 1] at a stride, and the ends and zero. */
    uint64_t state = 99;
    size_t i;
    const float fixed[] = { -1.0f, 1.0f, 0.0f, -0.0f, 0.5f, -0.5f, 1e-30f, -1e-30f, 0.99999994f, -0.99999994f };
    for (i = 0; i < sizeof fixed / sizeof fixed[0]; i++)
        ck_assert(bits_of(tbni_mikk_acos(fixed[i])) == bits_of(tbni_mikk_acos_libm(fixed[i])));
    for (i = 0; i < 2000000; i++) {
        float x = (float)(2.0 * test_rand_unit(&state) - 1.0);
        ck_assert_msg(bits_of(tbni_mikk_acos(x)) == bits_of(tbni_mikk_acos_libm(x)), "acos(%a)", (double)x);
    }
}
END_TEST

static const vertex8 quad[4] = {
    { { 0, 0, 0 }, { 0, 0, 1 }, { 0, 0 } }, { { 2, 0, 0 }, { 0, 0, 1 }, { 1, 0 } },
    { { 2, 2, 0 }, { 0, 0, 1 }, { 1, 1 } }, { { 0, 2, 0 }, { 0, 0, 1 }, { 0, 1 } },
};
static const uint32_t quad_idx[6] = { 0, 1, 2, 0, 2, 3 };

START_TEST(bad_arguments_write_nothing)
{
    tbn_mesh good = mesh_of_vertices(quad, 4, quad_idx, 6), bad;
    size_t size = tbn_mikk_scratch_size(&good), out_size = 6 * 16;
    unsigned char *out = guard_alloc(out_size), *scratch = malloc(size);
    const uint32_t bad_idx[6] = { 0, 1, 2, 0, 2, 4 };
    ck_assert_ptr_nonnull(scratch);
    ASSERT_STATUS(tbn_mikk_tangents(NULL, (float *)out, scratch, size), TBN_E_NULL);
    ASSERT_STATUS(tbn_mikk_tangents(&good, NULL, scratch, size), TBN_E_NULL);
    bad = good; bad.positions = NULL;
    ASSERT_STATUS(tbn_mikk_tangents(&bad, (float *)out, scratch, size), TBN_E_NULL);
    bad = good; bad.normals = NULL;
    ASSERT_STATUS(tbn_mikk_tangents(&bad, (float *)out, scratch, size), TBN_E_NULL);
    bad = good; bad.texcoords = NULL;
    ASSERT_STATUS(tbn_mikk_tangents(&bad, (float *)out, scratch, size), TBN_E_NULL);
    bad = good; bad.index_count = 5;
    ASSERT_STATUS(tbn_mikk_tangents(&bad, (float *)out, scratch, size), TBN_E_RANGE);
    bad = good; bad.indices = bad_idx;
    ASSERT_STATUS(tbn_mikk_tangents(&bad, (float *)out, scratch, size), TBN_E_RANGE);
    bad = good; bad.normals_stride = 8;
    ASSERT_STATUS(tbn_mikk_tangents(&bad, (float *)out, scratch, size), TBN_E_RANGE);
    bad = good; bad.texcoords_stride = 4;
    ASSERT_STATUS(tbn_mikk_tangents(&bad, (float *)out, scratch, size), TBN_E_RANGE);
    bad = good; bad.indices = NULL; bad.vertex_count = 4;
    ASSERT_STATUS(tbn_mikk_tangents(&bad, (float *)out, scratch, size), TBN_E_RANGE);
    ASSERT_STATUS(tbn_mikk_tangents(&good, (float *)out, NULL, size), TBN_E_SCRATCH);
    ASSERT_STATUS(tbn_mikk_tangents(&good, (float *)out, scratch, size - 1), TBN_E_SCRATCH);
    ASSERT_STATUS(tbn_mikk_tangents(&good, (float *)out, scratch, 0), TBN_E_SCRATCH);
    ck_assert(guard_untouched(out, out_size));
    /* The exact size works and writes only the output. */
    ASSERT_STATUS(tbn_mikk_tangents(&good, (float *)out, scratch, size), TBN_OK);
    ck_assert(guard_intact(out, out_size));
    guard_free(out);
    free(scratch);
}
END_TEST

START_TEST(scratch_size_is_exact_and_overflows_to_zero)
{
    tbn_mesh mesh = mesh_of_vertices(quad, 4, quad_idx, 6);
    size_t size = tbn_mikk_scratch_size(&mesh);
    unsigned char *scratch = guard_alloc(size);
    float out[24];
    ck_assert(size > 0);
    ASSERT_STATUS(tbn_mikk_tangents(&mesh, out, scratch, size), TBN_OK);
    ck_assert(guard_intact(scratch, size));
    guard_free(scratch);
    ck_assert_uint_eq(tbn_mikk_scratch_size(NULL), 0);
    mesh.index_count = (size_t)0xFFFFFFF3u;  /* more corners than 32-bit indices address */
    ck_assert_uint_eq(tbn_mikk_scratch_size(&mesh), 0);
    mesh.index_count = SIZE_MAX - 2;
    ck_assert_uint_eq(tbn_mikk_scratch_size(&mesh), 0);
    mesh.vertex_count = SIZE_MAX / 2;
    mesh.index_count = 6;
    ck_assert_uint_eq(tbn_mikk_scratch_size(&mesh), 0);
    /* The size depends on the counts only. */
    mesh = mesh_of_vertices(quad, 4, quad_idx, 6);
    mesh.positions = NULL;
    ck_assert_uint_eq(tbn_mikk_scratch_size(&mesh), size);
}
END_TEST

START_TEST(empty_mesh)
{
    tbn_mesh mesh = mesh_of_vertices(quad, 0, NULL, 0);
    size_t size = tbn_mikk_scratch_size(&mesh);
    unsigned char *scratch = malloc(size);
    float out[4] = { 7, 7, 7, 7 };
    ck_assert(size > 0 && scratch);
    ASSERT_STATUS(tbn_mikk_tangents(&mesh, out, scratch, size), TBN_OK);
    ASSERT_NEAR(out[0], 7, 0);
    ASSERT_STATUS(tbn_mikk_tangents(&mesh, out, NULL, size), TBN_E_SCRATCH);
    free(scratch);
}
END_TEST

START_TEST(non_finite_and_huge_inputs_give_finite_outputs)
{
    const float specials[] = { NAN, INFINITY, -INFINITY, 3e38f, -3e38f, 1e30f, 1e-40f };
    size_t s, vtx, k;
    for (s = 0; s < sizeof specials / sizeof specials[0]; s++) {
        for (vtx = 0; vtx < 4; vtx++) {
            for (k = 0; k < 8; k++) {
                vertex8 v[4];
                tbn_mesh mesh;
                float out[24];
                int c, j;
                memcpy(v, quad, sizeof v);
                ((float *)&v[vtx])[k] = specials[s];
                mesh = mesh_of_vertices(v, 4, quad_idx, 6);
                ASSERT_STATUS(run_mikk(&mesh, out), TBN_OK);
                for (c = 0; c < 6; c++) {
                    for (j = 0; j < 3; j++)
                        ck_assert_msg(isfinite(out[4 * c + j]), "special %zu at vertex %zu float %zu", s, vtx, k);
                    ck_assert(out[4 * c + 3] == 1.0f || out[4 * c + 3] == -1.0f);
                }
            }
        }
    }
}
END_TEST

START_TEST(unused_vertices_are_allowed)
{
    /* An index buffer that uses 3 of 200 vertices: the weld still sees every
     * vertex (a hash table sized by the corners alone filled up and never
     * returned; found by fuzz_tangents). The tangents equal those of the
     * triangle alone. */
    enum { VERTS = 200 };
    static vertex8 v[VERTS];
    const uint32_t used[3] = { 7, 150, 199 }, alone_idx[3] = { 0, 1, 2 };
    vertex8 alone[3];
    tbn_mesh mesh, small;
    float out[12], expected[12];
    int i;
    for (i = 0; i < VERTS; i++) {
        v[i].p[0] = (float)i;
        v[i].p[1] = (float)(i % 7);
        v[i].p[2] = 0;
        v[i].n[0] = 0;
        v[i].n[1] = 0;
        v[i].n[2] = 1;
        v[i].uv[0] = (float)i / VERTS;
        v[i].uv[1] = (float)(i % 7) / 7;
    }
    for (i = 0; i < 3; i++)
        alone[i] = v[used[i]];
    mesh = mesh_of_vertices(v, VERTS, used, 3);
    small = mesh_of_vertices(alone, 3, alone_idx, 3);
    ASSERT_STATUS(run_mikk(&small, expected), TBN_OK);
    ASSERT_STATUS(run_mikk(&mesh, out), TBN_OK);
    ck_assert_int_eq(memcmp(out, expected, sizeof out), 0);
}
END_TEST

static Suite *mikk_suite(void)
{
    Suite *s = suite_create("mikk");
    TCase *core = tcase_create("core");
    TCase *limits = tcase_create("limits");
    int nvec = (int)(sizeof vector_names / sizeof vector_names[0]);
    tcase_set_timeout(core, 60);
    tcase_set_timeout(limits, 60);
    tcase_add_loop_test(core, reference_vectors, 0, nvec);
    tcase_add_test(core, reference_source_vectors);
    tcase_add_loop_test(core, indexing_does_not_matter, 0, nvec);
    tcase_add_loop_test(core, simd_matches_scalar, 0, nvec + 2);
    tcase_add_test(core, planar_quad_follows_u);
    tcase_add_test(core, rotated_uvs_rotate_the_tangent);
    tcase_add_test(core, tangent_is_projected_onto_the_normal_plane);
    tcase_add_test(core, tiny_sums_are_left_as_the_reference_leaves_them);
    tcase_add_test(core, mirrored_uvs_give_negative_w_and_split);
    tcase_add_test(core, angle_weighted_average);
    tcase_add_test(core, opposite_tangents_split_the_vertex);
    tcase_add_test(core, degenerate_triangle_inherits);
    tcase_add_test(core, zero_uv_area_joins_without_contributing);
    tcase_add_test(core, zero_uv_area_neighbour_takes_the_group);
    tcase_add_test(core, all_degenerate_mesh);
    tcase_add_test(core, interleaved_and_packed_agree);
    tcase_add_loop_test(core, gltf_sign_routes_agree, 0, 2);
    tcase_add_test(limits, acos_matches_libm);
    tcase_add_test(limits, bad_arguments_write_nothing);
    tcase_add_test(limits, scratch_size_is_exact_and_overflows_to_zero);
    tcase_add_test(limits, empty_mesh);
    tcase_add_test(limits, unused_vertices_are_allowed);
    tcase_add_test(limits, non_finite_and_huge_inputs_give_finite_outputs);
    suite_add_tcase(s, core);
    suite_add_tcase(s, limits);
    return s;
}

int main(void)
{
    return test_run_suite(mikk_suite());
}
