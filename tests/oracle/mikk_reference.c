/* Reference vectors for tbn_mikk_tangents from genTangSpaceDefault of the
 * reference mikktspace.c itself, linked in by mikk_reference.sh from a
 * checkout the caller names. Dev-only: make check reads what this writes and
 * never builds it.
 *
 *   mikk_reference OUT COMMIT
 *
 * The meshes aim at the tail of the reference's edge sort: its edges are keyed
 * by welded index, the weld's representative of a group of equal corners being
 * the first corner of the group it meets (face * 4 + corner in the face), and
 * the edges whose smaller index is the largest are the ones the sort treats
 * last. Most structured meshes therefore introduce a fan's apex after
 * everything around it (filler faces first, the fan last), so that the apex
 * holds that final run. The positions of distinct vertices are kept apart
 * along the longest axis so that the weld's grid leaves its groups in corner
 * order. The random soups on small vertex pools cover what the design misses.
 *
 * Output: comment lines (#); per mesh a header "# mesh N KIND: K corners",
 * then one line per corner of 12 IEEE-754 binary32 bit patterns in hex:
 * position xyz, normal xyz, uv, tangent xyz, sign. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mikktspace.h"

typedef struct vtx {
    float p[3], n[3], uv[2];
} vtx;

typedef struct mesh {
    vtx *c;      /* corners, three a triangle */
    float *t;    /* 4 floats a corner: the reference's answer */
    size_t n, cap;
} mesh;

static uint64_t rng_state = 0x9e3779b97f4a7c15u;

/* splitmix64: fixed seed, so every run writes the same file. */
static uint64_t rnd(void)
{
    uint64_t z = (rng_state += 0x9e3779b97f4a7c15u);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
    return z ^ (z >> 31);
}

static int rnd_int(int n)
{
    return (int)(rnd() % (uint64_t)n);
}

static float rnd_unit(void)
{
    return (float)(rnd() >> 40) / 16777216.0f;
}

static void push(mesh *m, vtx v)
{
    if (m->n == m->cap) {
        m->cap = m->cap ? 2 * m->cap : 64;
        m->c = realloc(m->c, m->cap * sizeof *m->c);
        if (!m->c)
            abort();
    }
    m->c[m->n++] = v;
}

static void tri(mesh *m, vtx a, vtx b, vtx c)
{
    push(m, a);
    push(m, b);
    push(m, c);
}

static void normalize3(float v[3])
{
    float l = sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (l > 0) {
        v[0] /= l;
        v[1] /= l;
        v[2] /= l;
    }
}

static vtx make(float x, float y, float z, float nx, float ny, float nz, float u, float v)
{
    vtx r = { { x, y, z }, { nx, ny, nz }, { u, v } };
    normalize3(r.n);
    return r;
}

/* ---- The reference's interface over a corner list ---- */

static int get_num_faces(const SMikkTSpaceContext *ctx)
{
    return (int)(((const mesh *)ctx->m_pUserData)->n / 3);
}

static int get_num_vertices_of_face(const SMikkTSpaceContext *ctx, const int face)
{
    (void)ctx;
    (void)face;
    return 3;
}

static void get_position(const SMikkTSpaceContext *ctx, float out[], const int face, const int vert)
{
    memcpy(out, ((const mesh *)ctx->m_pUserData)->c[3 * face + vert].p, 3 * sizeof(float));
}

static void get_normal(const SMikkTSpaceContext *ctx, float out[], const int face, const int vert)
{
    memcpy(out, ((const mesh *)ctx->m_pUserData)->c[3 * face + vert].n, 3 * sizeof(float));
}

static void get_texcoord(const SMikkTSpaceContext *ctx, float out[], const int face, const int vert)
{
    memcpy(out, ((const mesh *)ctx->m_pUserData)->c[3 * face + vert].uv, 2 * sizeof(float));
}

static void set_basic(const SMikkTSpaceContext *ctx, const float t[], const float sign, const int face, const int vert)
{
    float *o = ((mesh *)ctx->m_pUserData)->t + 4 * (3 * face + vert);
    o[0] = t[0];
    o[1] = t[1];
    o[2] = t[2];
    o[3] = sign;
}

static FILE *out;
static int mesh_count;
static size_t corner_total;

static uint32_t bits(float f)
{
    uint32_t b;
    memcpy(&b, &f, sizeof b);
    return b;
}

/* Runs the reference on m, writes the block, and empties m. */
static void emit(mesh *m, const char *kind)
{
    SMikkTSpaceInterface iface = { 0 };
    SMikkTSpaceContext ctx = { 0 };
    size_t c;
    iface.m_getNumFaces = get_num_faces;
    iface.m_getNumVerticesOfFace = get_num_vertices_of_face;
    iface.m_getPosition = get_position;
    iface.m_getNormal = get_normal;
    iface.m_getTexCoord = get_texcoord;
    iface.m_setTSpaceBasic = set_basic;
    ctx.m_pInterface = &iface;
    ctx.m_pUserData = m;
    m->t = calloc(m->n * 4 + 1, sizeof(float));
    if (!m->t || m->n == 0 || m->n % 3 != 0)
        abort();
    if (!genTangSpaceDefault(&ctx)) {
        fprintf(stderr, "genTangSpaceDefault failed on mesh %d (%s)\n", mesh_count, kind);
        exit(1);
    }
    fprintf(out, "# mesh %d %s: %zu corners\n", mesh_count, kind, m->n);
    for (c = 0; c < m->n; c++) {
        const vtx *v = &m->c[c];
        const float *t = m->t + 4 * c;
        fprintf(out, "%08x %08x %08x %08x %08x %08x %08x %08x %08x %08x %08x %08x\n", bits(v->p[0]), bits(v->p[1]),
                bits(v->p[2]), bits(v->n[0]), bits(v->n[1]), bits(v->n[2]), bits(v->uv[0]), bits(v->uv[1]), bits(t[0]),
                bits(t[1]), bits(t[2]), bits(t[3]));
    }
    mesh_count++;
    corner_total += m->n;
    free(m->t);
    m->t = NULL;
    m->n = 0;
}

/* ---- Structured meshes around one apex ---- */

enum {
    FAN_CLOSED = 1,      /* the rim wraps around */
    FAN_MIXED_UV = 2,    /* some rim UVs mirrored: triangles of negative UV area */
    FAN_BUTTERFLY = 4,   /* extra pages on apex edges: three or more faces an edge */
    FAN_DUPLICATE = 8,   /* whole fan faces repeated */
    FAN_DEGENERATE = 16, /* rim corners that repeat a neighbour's position */
    FAN_ZERO_UV = 32,    /* rim UVs equal to the apex's or collinear with it */
    FAN_SEAM = 64,       /* the apex split by a UV seam: two welded vertices, one position */
    FAN_SHUFFLE = 128,   /* fan faces in random order and rotation */
    FAN_APEX_FIRST = 256 /* no filler: the apex is the first vertex met */
};

typedef struct fan_spec {
    int rim;      /* rim vertices */
    int flags;
    int pages;    /* butterfly pages per chosen edge */
} fan_spec;

/* Rim vertex i: on a slightly irregular helix, tilted normal, UV on a circle
 * in the same turning sense unless mirrored. z is every fan mesh's longest
 * axis and each distinct position has a z of its own, so the weld's grid puts
 * each in a cell of its own and picks the first corner of each group. */
static vtx rim_vertex(int i, int count, int closed, int mirrored, float jitter)
{
    double span = closed ? 6.283185307179586 : 3.9;
    double a = span * (double)i / (closed ? count : count - 1) + (double)jitter;
    float x = (float)cos(a), y = (float)sin(a), r = 0.4f;
    float u = 0.5f + r * x, v = 0.5f + r * (mirrored ? -y : y);
    return make(x, y, -1.5f + 3.0f * (float)i / (float)count, 0.5f * x, 0.5f * y, 1.0f, u, v);
}

static void fan(const char *kind, fan_spec s)
{
    mesh m = { 0 };
    enum { MAXR = 64 };
    vtx r[MAXR], apex, apex2, page[8];
    int i, count = s.rim < MAXR ? s.rim : MAXR, closed = (s.flags & FAN_CLOSED) != 0;
    int faces = closed ? count : count - 1;
    int order[MAXR], rot[MAXR];
    int mirror_from = count, mirror_to = count;

    if (s.flags & FAN_MIXED_UV) {
        mirror_from = 1 + rnd_int(count - 1);
        mirror_to = mirror_from + 1 + rnd_int(count - mirror_from);
    }
    for (i = 0; i < count; i++) {
        float jitter = 0.02f * (rnd_unit() - 0.5f);
        r[i] = rim_vertex(i, count, closed, i >= mirror_from && i < mirror_to, jitter);
    }
    if (s.flags & FAN_ZERO_UV) {
        /* One rim UV on the apex's, another on the line through the apex
         * and its neighbour's UV. */
        int a = rnd_int(count), b = rnd_int(count);
        r[a].uv[0] = 0.5f;
        r[a].uv[1] = 0.5f;
        if (b != a) {
            int nb = (b + 1) % count;
            r[b].uv[0] = 0.5f + 0.5f * (r[nb].uv[0] - 0.5f);
            r[b].uv[1] = 0.5f + 0.5f * (r[nb].uv[1] - 0.5f);
        }
    }
    if (s.flags & FAN_DEGENERATE) {
        /* A rim vertex moved onto its neighbour's position, keeping its own
         * normal and UV: the faces between them are degenerate. */
        int a = rnd_int(count - 1);
        memcpy(r[a + 1].p, r[a].p, sizeof r[a].p);
    }
    apex = make(0.013f, -0.007f, 2.2f, 0.0f, 0.0f, 1.0f, 0.5f, 0.5f);
    apex2 = apex;
    apex2.uv[0] = 0.5f + 0.25f;
    for (i = 0; i < 8; i++)
        page[i] = make(0.3f * (float)i - 1.1f, 1.3f + 0.1f * (float)i, -2.5f + 0.1f * (float)i, 0.0f, 1.0f, 1.0f,
                       rnd_unit(), rnd_unit());

    if (!(s.flags & FAN_APEX_FIRST)) {
        /* Filler: every odd rim vertex and the butterfly pages are met before
         * the apex, so only the even rim vertices weld above it and the apex
         * holds the final run of the edge sort. */
        vtx far1 = make(-0.5f, -1.5f, -3.0f, 0, 0, 1, 0.1f, 0.9f);
        vtx far2 = make(0.6f, -1.6f, 3.2f, 0, 0, 1, 0.9f, 0.1f);
        for (i = 1; i < count; i += 2)
            tri(&m, far1, r[i], far2);
        for (i = 0; i < 8 && (s.flags & FAN_BUTTERFLY); i++)
            tri(&m, far1, far2, page[i]);
    }

    for (i = 0; i < faces; i++) {
        order[i] = i;
        rot[i] = 0;
    }
    if (s.flags & FAN_SHUFFLE) {
        for (i = faces - 1; i > 0; i--) {
            int j = rnd_int(i + 1), t = order[i];
            order[i] = order[j];
            order[j] = t;
        }
        for (i = 0; i < faces; i++)
            rot[i] = rnd_int(3);
    }
    for (i = 0; i < faces; i++) {
        int f = order[i];
        vtx c[3];
        c[0] = (s.flags & FAN_SEAM) && f >= faces / 2 ? apex2 : apex;
        c[1] = r[f];
        c[2] = r[(f + 1) % count];
        tri(&m, c[rot[i]], c[(rot[i] + 1) % 3], c[(rot[i] + 2) % 3]);
        if ((s.flags & FAN_DUPLICATE) && rnd_int(3) == 0)
            tri(&m, c[rot[i]], c[(rot[i] + 1) % 3], c[(rot[i] + 2) % 3]);
    }
    if (s.flags & FAN_BUTTERFLY) {
        /* Pages on the edge from the apex to rim vertex 0 and on one more
         * apex edge, in both windings. */
        int e2 = rnd_int(count), p;
        for (p = 0; p < s.pages && p < 8; p++) {
            if (p % 2)
                tri(&m, apex, page[p], r[0]);
            else
                tri(&m, apex, r[0], page[p]);
        }
        for (p = 0; p < s.pages / 2 && p < 8; p++)
            tri(&m, r[e2], apex, page[7 - p]);
    }
    emit(&m, kind);
    free(m.c);
}

/* Two faces on one edge at the very end: the final run is a single welded
 * pair, already in order. */
static void single_pair(int both_windings)
{
    mesh m = { 0 };
    vtx a = make(-2, 0, 0, 0, 0, 1, 0, 0), b = make(-1, 1, 0, 0, 0, 1, 1, 0), c = make(0, 0.2f, 0, 0, 0, 1, 0, 1);
    vtx d = make(1, 0.1f, 0.3f, 0, 0.2f, 1, 0.2f, 0.7f), e = make(2, -0.5f, 0, 0, 0, 1, 0.9f, 0.9f);
    tri(&m, a, b, c);
    tri(&m, b, c, a);
    tri(&m, d, c, e);
    if (both_windings)
        tri(&m, c, d, e);
    else
        tri(&m, e, d, c);
    emit(&m, both_windings ? "final-pair-same-winding" : "final-pair");
}

/* The last face shares no edge: its final run is one edge. */
static void single_edge(void)
{
    mesh m = { 0 };
    vtx a = make(-2, 0, 0, 0, 0, 1, 0, 0), b = make(-1, 1, 0, 0, 0, 1, 1, 0), c = make(0, 0.2f, 0, 0, 0, 1, 0, 1);
    vtx d = make(1, 0.1f, 0.3f, 0, 0.2f, 1, 0.2f, 0.7f), e = make(2, -0.5f, 0, 0, 0, 1, 0.9f, 0.9f);
    tri(&m, a, b, c);
    tri(&m, c, b, d);
    tri(&m, d, b, e);
    emit(&m, "final-single-edge");
}

/* Many faces on one edge whose endpoints weld last: a final run of many
 * equal i1. */
static void book(int pages, int wind_mix)
{
    mesh m = { 0 };
    /* z is the longest axis and every position has its own z, as in the fans. */
    vtx a = make(-0.05f, 0, 2.5f, 0, 0, 1, 0.5f, 0.1f), b = make(0.05f, 0, 3, 0, 0, 1, 0.5f, 0.9f);
    vtx far = make(-1, -1, -4, 0, 0, 1, 0, 0);
    int i;
    vtx p[40];
    for (i = 0; i < pages && i < 40; i++) {
        double ang = 6.283185307179586 * i / pages + 0.01 * i;
        float x = (float)cos(ang) * (1.0f + 0.01f * (float)i), y = (float)sin(ang);
        p[i] = make(x, y, -2.0f + 0.1f * (float)i, x, y, 0.3f, 0.5f + 0.4f * x, 0.5f + 0.2f * y);
        tri(&m, far, p[i], far); /* puts each page vertex below the edge's ends */
    }
    for (i = 0; i < pages && i < 40; i++) {
        if (wind_mix && rnd_int(2))
            tri(&m, b, a, p[i]);
        else
            tri(&m, a, b, p[i]);
    }
    emit(&m, wind_mix ? "book-mixed" : "book");
}

/* ---- Random soups ---- */

/* Triangles on a small pool of vertices with quantised coordinates, so that
 * vertices collide, edges are shared by one, two or more faces, and degenerate
 * and zero-UV-area triangles occur. Some corners get a variant UV or normal of
 * their pool vertex (seams). */
static vtx variant(vtx c, int variant_pct)
{
    if (rnd_int(100) < variant_pct) {
        if (rnd_int(2))
            c.uv[rnd_int(2)] += 0.5f;
        else
            c.n[rnd_int(3)] *= -1.0f;
    }
    return c;
}

/* hub > 0: after the random faces, faces (hub, leaf, pool vertex) on a hub
 * vertex met first there and hub leaves never in one face together, so that
 * the final run holds every hub-leaf edge, many with equal i1. */
static void soup(int pool, int triangles, int levels, int variant_pct, int hub)
{
    mesh m = { 0 };
    vtx v[32 + 1 + 8 + 3];
    int i, k;
    float q = 1.0f / (float)(levels - 1);
    pool = pool < 32 ? pool : 32;
    hub = hub < 8 ? hub : 8;
    for (i = 0; i < pool + 1 + hub + (hub ? 3 : 0); i++) {
        float n[3];
        for (k = 0; k < 3; k++)
            v[i].p[k] = (float)rnd_int(levels) * q;
        for (k = 0; k < 3; k++)
            n[k] = (float)(rnd_int(5) - 2) * 0.25f;
        n[2] += 1.0f;
        memcpy(v[i].n, n, sizeof n);
        normalize3(v[i].n);
        v[i].uv[0] = (float)rnd_int(levels + 1) / (float)levels;
        v[i].uv[1] = (float)rnd_int(levels + 1) / (float)levels;
        for (k = 0; i >= pool && k < 3; k++) {
            /* Off the lattice on every axis and apart from each other, so that
             * the hub's faces are not degenerate and the weld's grid gives the
             * hub, each leaf and each anchor a cell of their own: the first
             * corner of each is its representative. */
            int j = i - pool;
            v[i].p[k] += (j == 0 ? 0.3f : j <= hub ? 0.5f + 0.03f * (float)j : 0.1f + 0.03f * (float)(j - hub)) * q;
        }
    }
    for (i = 0; i < triangles; i++) {
        vtx c[3];
        for (k = 0; k < 3; k++) {
            c[k] = variant(v[rnd_int(pool)], variant_pct);
        }
        if (rnd_int(8) == 0 && m.n >= 3) {
            /* Repeat an earlier face, possibly rotated or flipped. */
            size_t f = (size_t)rnd_int((int)(m.n / 3)) * 3;
            int s = rnd_int(3), flip = rnd_int(2);
            c[0] = m.c[f + (size_t)s];
            c[1] = m.c[f + (size_t)((s + (flip ? 2 : 1)) % 3)];
            c[2] = m.c[f + (size_t)((s + (flip ? 1 : 2)) % 3)];
        }
        tri(&m, c[0], c[1], c[2]);
    }
    /* The anchors, met before the hub and so welded below it, are the hub
     * faces' third corners: pool vertices share the grid's cells, and the
     * weld may pick any corner of theirs as the representative. */
    for (i = 0; hub > 0 && i < 3; i++)
        tri(&m, v[pool + 1 + hub + i], v[rnd_int(pool)], v[rnd_int(pool)]);
    for (i = 0; hub > 0 && i < 2 * hub + 2; i++) {
        vtx c[3];
        int s = i == 0 ? 0 : rnd_int(3), flip = rnd_int(2);
        c[0] = v[pool];
        c[1] = v[pool + 1 + rnd_int(hub)];
        c[2] = v[pool + 1 + hub + rnd_int(3)];
        tri(&m, c[s], c[(s + (flip ? 2 : 1)) % 3], c[(s + (flip ? 1 : 2)) % 3]);
    }
    emit(&m, hub > 0 ? "soup-hub" : "soup");
    free(m.c);
}

int main(int argc, char **argv)
{
    int i, rep;
    if (argc != 3) {
        fprintf(stderr, "usage: %s OUT COMMIT\n", argv[0]);
        return 2;
    }
    out = fopen(argv[1], "w");
    if (!out) {
        perror(argv[1]);
        return 1;
    }
    fprintf(out, "# MikkTSpace reference vectors: genTangSpaceDefault through SMikkTSpaceInterface\n");
    fprintf(out, "# written by tests/oracle/mikk_reference.sh (tests/oracle/mikk_reference.c) with\n");
    fprintf(out, "# mikktspace.c from a checkout of the public reference repository, commit %s,\n", argv[2]);
    fprintf(out, "# compiled with -std=c11 -O2 -ffp-contract=off\n");
    fprintf(out, "# per mesh a line \"# mesh N KIND: K corners\", then K corner lines (three a triangle,\n");
    fprintf(out, "# unindexed) of 12 binary32 bit patterns in hex:\n");
    fprintf(out, "# px py pz nx ny nz u v | tx ty tz sign\n");

    /* Each structured kind several times: the rim count, the mirrored span,
     * the shuffles and the pages vary with the generator. */
    for (rep = 0; rep < 5; rep++) {
        int r = 3 + rnd_int(14);
        int even = 4 + 2 * rnd_int(8);
        fan("fan-closed", (fan_spec){ even, FAN_CLOSED, 0 });
        fan("fan-closed-odd", (fan_spec){ even + 1, FAN_CLOSED, 0 });
        fan("fan-open", (fan_spec){ r, 0, 0 });
        fan("fan-closed-apex-first", (fan_spec){ even, FAN_CLOSED | FAN_APEX_FIRST, 0 });
        fan("fan-open-apex-first", (fan_spec){ r, FAN_APEX_FIRST, 0 });
        fan("fan-closed-mixed-uv", (fan_spec){ even, FAN_CLOSED | FAN_MIXED_UV, 0 });
        fan("fan-open-mixed-uv", (fan_spec){ r, FAN_MIXED_UV, 0 });
        fan("fan-closed-butterfly", (fan_spec){ even, FAN_CLOSED | FAN_BUTTERFLY, 1 + rnd_int(6) });
        fan("fan-open-butterfly", (fan_spec){ r, FAN_BUTTERFLY, 1 + rnd_int(6) });
        fan("fan-butterfly-mixed-uv", (fan_spec){ even, FAN_CLOSED | FAN_BUTTERFLY | FAN_MIXED_UV, 2 + rnd_int(5) });
        fan("fan-duplicated", (fan_spec){ even, FAN_CLOSED | FAN_DUPLICATE, 0 });
        fan("fan-open-duplicated", (fan_spec){ r, FAN_DUPLICATE | FAN_MIXED_UV, 0 });
        fan("fan-degenerate", (fan_spec){ even, FAN_CLOSED | FAN_DEGENERATE, 0 });
        fan("fan-open-degenerate", (fan_spec){ r + 1, FAN_DEGENERATE, 0 });
        fan("fan-zero-uv", (fan_spec){ even, FAN_CLOSED | FAN_ZERO_UV, 0 });
        fan("fan-open-zero-uv", (fan_spec){ r, FAN_ZERO_UV | FAN_MIXED_UV, 0 });
        fan("fan-seam", (fan_spec){ even, FAN_CLOSED | FAN_SEAM, 0 });
        fan("fan-seam-mixed-uv", (fan_spec){ even, FAN_CLOSED | FAN_SEAM | FAN_MIXED_UV, 0 });
        fan("fan-shuffled", (fan_spec){ even, FAN_CLOSED | FAN_SHUFFLE, 0 });
        fan("fan-shuffled-mixed-uv", (fan_spec){ even, FAN_CLOSED | FAN_SHUFFLE | FAN_MIXED_UV, 0 });
        fan("fan-shuffled-butterfly", (fan_spec){ even, FAN_CLOSED | FAN_SHUFFLE | FAN_BUTTERFLY, 1 + rnd_int(6) });
        fan("fan-everything",
            (fan_spec){ even, FAN_CLOSED | FAN_MIXED_UV | FAN_BUTTERFLY | FAN_DUPLICATE | FAN_DEGENERATE | FAN_ZERO_UV |
                                  FAN_SHUFFLE, 1 + rnd_int(6) });
        fan("fan-open-everything",
            (fan_spec){ r + 1, FAN_MIXED_UV | FAN_BUTTERFLY | FAN_DUPLICATE | FAN_DEGENERATE | FAN_ZERO_UV | FAN_SHUFFLE,
                        1 + rnd_int(6) });
        book(3 + rnd_int(20), 0);
        book(3 + rnd_int(20), 1);
    }
    single_pair(0);
    single_pair(1);
    single_edge();
    fan("fan-large", (fan_spec){ 64, FAN_CLOSED | FAN_MIXED_UV, 0 });
    fan("fan-large-shuffled", (fan_spec){ 64, FAN_CLOSED | FAN_SHUFFLE | FAN_BUTTERFLY | FAN_MIXED_UV, 7 });

    for (i = 0; i < 340; i++) {
        int pool = 3 + rnd_int(10);
        int levels = 2 + rnd_int(3);
        soup(pool, 2 + rnd_int(pool + 8), levels, rnd_int(4) == 0 ? 0 : 15, i % 2 ? 1 + rnd_int(8) : 0);
    }
    fprintf(out, "# end: %d meshes, %zu corners\n", mesh_count, corner_total);
    if (fclose(out) != 0) {
        perror(argv[1]);
        return 1;
    }
    fprintf(stderr, "%s: %d meshes, %zu corners\n", argv[1], mesh_count, corner_total);
    return 0;
}
