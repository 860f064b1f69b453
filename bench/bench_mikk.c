/* tbn_mikk_tangents on a curved, indexed grid, triangles in scan order and
 * shuffled. The reference mikktspace.c is a peer when configure was given
 * --with-mikktspace=DIR. */
#include "bench.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "mikk_internal.h"

#ifdef TBN_HAVE_MIKKTSPACE
#include "mikktspace.h"
#endif

typedef struct mikk_input {
    tbn_mesh mesh;
    float *out;
    void *scratch;
    size_t scratch_size;
    tbni_level level;
} mikk_input;

static void run_mikk(void *arg)
{
    mikk_input *in = (mikk_input *)arg;
    (void)tbni_mikk_tangents_path(&in->mesh, in->out, in->scratch, in->scratch_size, in->level, false);
    bench_sink(in->out, in->mesh.index_count * 4 * sizeof(float));
}

#ifdef TBN_HAVE_MIKKTSPACE
/* The reference through the thinnest interface it accepts: triangles only,
 * each callback one indexed load or store, so the row times the reference's
 * own work and its callback overhead, as any caller of it pays. */
typedef struct reference_input {
    const float *p, *n, *uv;
    const uint32_t *idx;
    int faces;
    float *out;
} reference_input;

static int reference_faces(const SMikkTSpaceContext *ctx)
{
    return ((const reference_input *)ctx->m_pUserData)->faces;
}

static int reference_face_size(const SMikkTSpaceContext *ctx, const int face)
{
    (void)ctx;
    (void)face;
    return 3;
}

static void reference_position(const SMikkTSpaceContext *ctx, float out[], const int face, const int vert)
{
    const reference_input *in = (const reference_input *)ctx->m_pUserData;
    memcpy(out, in->p + 3 * (size_t)in->idx[3 * (size_t)face + (size_t)vert], 3 * sizeof(float));
}

static void reference_normal(const SMikkTSpaceContext *ctx, float out[], const int face, const int vert)
{
    const reference_input *in = (const reference_input *)ctx->m_pUserData;
    memcpy(out, in->n + 3 * (size_t)in->idx[3 * (size_t)face + (size_t)vert], 3 * sizeof(float));
}

static void reference_texcoord(const SMikkTSpaceContext *ctx, float out[], const int face, const int vert)
{
    const reference_input *in = (const reference_input *)ctx->m_pUserData;
    memcpy(out, in->uv + 2 * (size_t)in->idx[3 * (size_t)face + (size_t)vert], 2 * sizeof(float));
}

static void reference_store(const SMikkTSpaceContext *ctx, const float t[], const float sign, const int face,
                            const int vert)
{
    const reference_input *in = (const reference_input *)ctx->m_pUserData;
    float *o = in->out + 4 * (3 * (size_t)face + (size_t)vert);
    o[0] = t[0];
    o[1] = t[1];
    o[2] = t[2];
    o[3] = sign;
}

static void run_reference(void *arg)
{
    reference_input *in = (reference_input *)arg;
    SMikkTSpaceInterface iface;
    SMikkTSpaceContext ctx;
    memset(&iface, 0, sizeof iface);
    iface.m_getNumFaces = reference_faces;
    iface.m_getNumVerticesOfFace = reference_face_size;
    iface.m_getPosition = reference_position;
    iface.m_getNormal = reference_normal;
    iface.m_getTexCoord = reference_texcoord;
    iface.m_setTSpaceBasic = reference_store;
    ctx.m_pInterface = &iface;
    ctx.m_pUserData = in;
    (void)genTangSpaceDefault(&ctx);
    bench_sink(in->out, (size_t)in->faces * 12 * sizeof(float));
}

/* Times the reference on the mesh libtbn just ran and counts the corners whose
 * four floats are bit-identical to libtbn's (ours). */
static void bench_reference(bench_ctx *ctx, const bench_row *libtbn_row, const float *p, const float *n,
                            const float *uv, const uint32_t *idx, size_t tris, const float *ours)
{
    reference_input in;
    bench_row row = *libtbn_row;
    size_t c, identical = 0;
    char note[96];
    in.p = p;
    in.n = n;
    in.uv = uv;
    in.idx = idx;
    in.faces = (int)tris;
    in.out = (float *)bench_alloc(tris * 48);
    /* One run before timing, for the note that goes on the row. */
    run_reference(&in);
    for (c = 0; c < 3 * tris; c++)
        identical += memcmp(in.out + 4 * c, ours + 4 * c, 16) == 0;
    snprintf(note, sizeof note, "%zu of %zu corners bit-identical to libtbn", identical, 3 * tris);
    row.candidate = "mikktspace.c";
    bench_run_note(ctx, &row, run_reference, &in, note);
    bench_check(ctx, identical == 3 * tris, "mikk tangents: libtbn bit-identical to mikktspace.c");
    bench_free(in.out);
}
#endif

/* A height-field grid of side x side quads: z = 0.05 sin(10x) cos(7y), its
 * analytic normals, and UVs with a slight shear so tangents vary. */
static void build_grid(size_t side, int shuffle, uint64_t *rng, float *p, float *n, float *uv, uint32_t *idx)
{
    size_t i, j, t = 0;
    for (j = 0; j <= side; j++) {
        for (i = 0; i <= side; i++) {
            size_t v = j * (side + 1) + i;
            float x = (float)i / (float)side, y = (float)j / (float)side;
            float dx = 0.5f * cosf(10 * x) * cosf(7 * y), dy = -0.35f * sinf(10 * x) * sinf(7 * y);
            float l = sqrtf(dx * dx + dy * dy + 1);
            p[3 * v] = x;
            p[3 * v + 1] = y;
            p[3 * v + 2] = 0.05f * sinf(10 * x) * cosf(7 * y);
            n[3 * v] = -dx / l;
            n[3 * v + 1] = -dy / l;
            n[3 * v + 2] = 1 / l;
            uv[2 * v] = 4 * x;
            uv[2 * v + 1] = 4 * y + 0.1f * x * x;
        }
    }
    for (j = 0; j < side; j++) {
        for (i = 0; i < side; i++) {
            uint32_t a = (uint32_t)(j * (side + 1) + i), b = a + 1, c = a + (uint32_t)side + 1, d = c + 1;
            uint32_t *o = idx + 6 * t++;
            o[0] = a; o[1] = b; o[2] = d;
            o[3] = a; o[4] = d; o[5] = c;
        }
    }
    if (shuffle) {
        for (t = side * side * 2; t > 1; t--) {
            size_t k = (size_t)(bench_rand(rng) % t);
            uint32_t tmp[3];
            memcpy(tmp, idx + 3 * (t - 1), sizeof tmp);
            memcpy(idx + 3 * (t - 1), idx + 3 * k, sizeof tmp);
            memcpy(idx + 3 * k, tmp, sizeof tmp);
        }
    }
}

void bench_mikk(bench_ctx *ctx)
{
    static const size_t full_sizes[] = { 10000, 100000, 1000000 };
    const char *group = "mikk_tangents";
    size_t s, nsizes = bench_quick(ctx) || bench_size_override(ctx) ? 1 : 3;
    uint64_t rng = 4242;
    int shuffle;
    if (!bench_selected(ctx, group))
        return;
    for (s = 0; s < nsizes; s++) {
        for (shuffle = 0; shuffle < 2; shuffle++) {
            size_t want = bench_quick(ctx) ? 1000 : (bench_size_override(ctx) ? bench_size_override(ctx) : full_sizes[s]);
            size_t side = (size_t)sqrt((double)want / 2.0), tris = side * side * 2, nv = (side + 1) * (side + 1);
            size_t ni = tris * 3, c, bytes;
            float *p = (float *)bench_alloc(nv * 12), *n = (float *)bench_alloc(nv * 12), *uv = (float *)bench_alloc(nv * 8);
            uint32_t *idx = (uint32_t *)bench_alloc(ni * 4);
            float *check;
            char label[48];
            mikk_input in;
            bench_row row;
            int ok = 1;
            build_grid(side, shuffle, &rng, p, n, uv, idx);
            memset(&in.mesh, 0, sizeof in.mesh);
            in.mesh.positions = p;
            in.mesh.normals = n;
            in.mesh.texcoords = uv;
            in.mesh.vertex_count = nv;
            in.mesh.indices = idx;
            in.mesh.index_count = ni;
            in.scratch_size = tbn_mikk_scratch_size(&in.mesh);
            in.scratch = bench_alloc(in.scratch_size);
            in.out = (float *)bench_alloc(ni * 16);
            check = (float *)bench_alloc(ni * 16);
            /* Bytes read and written once: the mesh arrays, the indices and the output. */
            bytes = nv * 32 + ni * 4 + ni * 16;
            if (tris >= 1000)
                snprintf(label, sizeof label, "%zuk tri %s", tris / 1000, shuffle ? "shuffled" : "ordered");
            else
                snprintf(label, sizeof label, "%zu tri %s", tris, shuffle ? "shuffled" : "ordered");
            bench_memcpy(ctx, group, label, (double)tris, "tri", bytes);
            row.group = group;
            row.size = label;
            row.items = (double)tris;
            row.unit = "tri";
            row.bytes = (double)bytes;
            row.candidate = "libtbn";
            in.level = TBNI_LEVEL_BEST;
            bench_run(ctx, &row, run_mikk, &in);
            memcpy(check, in.out, ni * 16);
            row.candidate = "scalar";
            in.level = TBNI_LEVEL_SCALAR;
            bench_run(ctx, &row, run_mikk, &in);
            /* Both paths bit-identical; every tangent unit length, w = +1 (the
             * grid's UVs are not mirrored), and orthogonal to its normal. */
            if (memcmp(check, in.out, ni * 16) != 0)
                ok = 0;
            for (c = 0; c < ni && ok; c++) {
                const float *t = check + 4 * c, *nn = n + 3 * (size_t)idx[c];
                float len = t[0] * t[0] + t[1] * t[1] + t[2] * t[2];
                float d = t[0] * nn[0] + t[1] * nn[1] + t[2] * nn[2];
                if (fabsf(len - 1) > 1e-5f || fabsf(d) > 1e-5f || t[3] != 1.0f)
                    ok = 0;
            }
            bench_check(ctx, ok, "mikk tangents: SIMD equals scalar, unit, tangent to N, w = +1");
#ifdef TBN_HAVE_MIKKTSPACE
            row.candidate = "libtbn";
            bench_reference(ctx, &row, p, n, uv, idx, tris, check);
#endif
            bench_free(p);
            bench_free(n);
            bench_free(uv);
            bench_free(idx);
            bench_free(in.scratch);
            bench_free(in.out);
            bench_free(check);
        }
    }
}
