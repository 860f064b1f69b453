/* libFuzzer harness: tbn_vertex_tangents (every weighting) and tbn_mikk_tangents
 * on meshes whose counts, indices, strides and coordinates come from the input.
 * A call either succeeds with finite tangents of the promised length (for
 * finite input) or fails with every output byte untouched. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <tbn.h>

#define FUZZ_NAME "fuzz_tangents"
#include "fuzz_input.h"

#define FILL 0x5C

static int all_finite(const float *base, size_t stride, size_t n, size_t floats)
{
    size_t step = stride ? stride : floats * sizeof(float), i, k;
    for (i = 0; i < n; i++)
        for (k = 0; k < floats; k++) {
            float v;
            memcpy(&v, (const unsigned char *)base + i * step + k * sizeof(float), sizeof v);
            if (!isfinite(v))
                return 0;
        }
    return 1;
}

/* Vertex tangents are always unit. MikkTSpace's are what tbn.h promises: unit,
 * or, where the weighted sum a corner normalises is too short for float
 * (contributions that cancel), every component within FLT_MIN of zero, or a
 * length in [0.70, 1.59] (the sum's squared length rounded to a subnormal). */
static int mikk_length_promised(const float *v, double len)
{
    if (fabs(len - 1.0) < 1e-5)
        return 1;
    if (fabsf(v[0]) <= FLT_MIN && fabsf(v[1]) <= FLT_MIN && fabsf(v[2]) <= FLT_MIN)
        return 1;
    return len >= 0.70 && len <= 1.59;
}

static void check_tangents(const char *who, const float *t, size_t n, int mikk)
{
    size_t i;
    for (i = 0; i < n; i++) {
        float v[4];
        double len;
        int length_ok;
        memcpy(v, (const unsigned char *)(const void *)t + 16 * i, sizeof v);
        len = sqrt((double)v[0] * v[0] + (double)v[1] * v[1] + (double)v[2] * v[2]);
        length_ok = mikk ? mikk_length_promised(v, len) : fabs(len - 1.0) < 1e-5;
        if (!length_ok || !(v[3] == 1.0f || v[3] == -1.0f))
            fprintf(stderr, "%s: tangent %zu = (%a, %a, %a, %g), length %.9g\n", who, i, v[0], v[1], v[2], v[3],
                    len);
        check(isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]), "non-finite tangent for finite input");
        check(length_ok, mikk ? "tangent length outside the documented promise" : "tangent not unit length");
        check(v[3] == 1.0f || v[3] == -1.0f, "w is not +1 or -1");
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_input in = fuzz_begin(data, size);
    uint8_t flags = take_u8(&in);
    size_t vertex_count = take_u8(&in) % 48;
    size_t ps = take_stride(&in, 12), ns = take_stride(&in, 12), ts = take_stride(&in, 8);
    int indexed = flags & 1;
    size_t index_count = indexed ? take_u8(&in) % 96 : 0;
    uint32_t *indices = NULL;
    float *positions, *normals, *texcoords;
    tbn_mesh mesh;
    size_t corners, i, scratch_size, out_bytes;
    unsigned char *out, *scratch;
    int finite, weighting;
    tbn_status status;

    positions = take_float_array(&in, vertex_count, ps, 3);
    normals = take_float_array(&in, vertex_count, ns, 3);
    texcoords = take_float_array(&in, vertex_count, ts, 2);
    if (indexed) {
        indices = (uint32_t *)fuzz_malloc(index_count * sizeof(uint32_t) + 1);
        for (i = 0; i < index_count; i++) {
            /* Mostly valid, sometimes at or past the end. */
            uint8_t r = take_u8(&in);
            uint32_t index = vertex_count ? (uint32_t)(r % (vertex_count + (r > 250 ? 3 : 0))) : r;
            memcpy((unsigned char *)(void *)indices + 4 * i, &index, sizeof index);
        }
    }
    memset(&mesh, 0, sizeof mesh);
    mesh.positions = (flags & 2) ? NULL : positions;
    mesh.positions_stride = ps;
    mesh.normals = normals;
    mesh.normals_stride = ns;
    mesh.texcoords = texcoords;
    mesh.texcoords_stride = ts;
    mesh.vertex_count = vertex_count;
    mesh.indices = indices;
    mesh.index_count = index_count;
    if (flags & 4) /* a count whose byte span overflows: must be refused without reading */
        mesh.vertex_count = SIZE_MAX / 8 + vertex_count;
    finite = all_finite(positions, ps, vertex_count, 3) && all_finite(normals, ns, vertex_count, 3) &&
             all_finite(texcoords, ts, vertex_count, 2);

    /* Vertex tangents, each weighting (and an invalid one). */
    weighting = (flags >> 3) % 4;
    scratch_size = tbn_vertex_tangents_scratch_size(mesh.vertex_count);
    if (scratch_size && scratch_size < (1u << 20)) {
        size_t given = (flags & 0x80) ? scratch_size - 1 : scratch_size;
        out_bytes = vertex_count * 4 * sizeof(float) + 1;
        out = (unsigned char *)fuzz_malloc(out_bytes);
        scratch = (unsigned char *)fuzz_malloc(given + 1);
        memset(out, FILL, out_bytes);
        status = tbn_vertex_tangents(&mesh, (tbn_weighting)weighting, (float *)(void *)out, scratch, given);
        if (status == TBN_OK) {
            check(weighting < 3 && !(flags & 0x80), "accepted a bad weighting or short scratch");
            if (finite)
                check_tangents("vertex", (const float *)(const void *)out, vertex_count, 0);
            check(out[out_bytes - 1] == FILL, "wrote past the tangents");
        } else {
            check(untouched(out, out_bytes, FILL), "failed call wrote its output");
        }
        fuzz_free(out);
        fuzz_free(scratch);
    }

    /* MikkTSpace tangents, one per corner. */
    corners = indexed ? index_count : vertex_count;
    scratch_size = tbn_mikk_scratch_size(&mesh);
    if (scratch_size && scratch_size < (1u << 22)) {
        size_t given = (flags & 0x40) ? scratch_size / 2 : scratch_size;
        out_bytes = corners * 4 * sizeof(float) + 1;
        out = (unsigned char *)fuzz_malloc(out_bytes);
        scratch = (unsigned char *)fuzz_malloc(given + 1);
        memset(out, FILL, out_bytes);
        status = tbn_mikk_tangents(&mesh, (float *)(void *)out, scratch, given);
        if (status == TBN_OK) {
            if (finite)
                check_tangents("mikk", (const float *)(const void *)out, corners, 1);
            check(out[out_bytes - 1] == FILL, "wrote past the corner tangents");
        } else {
            check(untouched(out, out_bytes, FILL), "failed mikk call wrote its output");
        }
        fuzz_free(out);
        fuzz_free(scratch);
    }
    fuzz_free(positions);
    fuzz_free(normals);
    fuzz_free(texcoords);
    fuzz_free(indices);
    return 0;
}
