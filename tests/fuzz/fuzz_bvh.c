/* libFuzzer harness: tbn_bvh_size, tbn_bvh_build and tbn_bvh_raycast, with
 * meshes, strides, indices and rays from the input (NaN and Inf included).
 * Nothing is read or written out of bounds (the BVH buffer is exactly as
 * large as the call is told); a failed build leaves the buffer untouched; a
 * hit names a triangle of the mesh, lies in the ray's interval, has
 * barycentrics in [0, 1] up to rounding, and matches the mesh's triangle: the
 * point it names is on the ray. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <tbn.h>

#define FUZZ_NAME "fuzz_bvh"
#include "fuzz_input.h"

#define FILL 0x3C

static void corner(const float *positions, size_t stride, const uint32_t *indices, size_t c, double out[3])
{
    size_t v = indices ? (size_t)indices[c] : c, k;
    float p[3];
    memcpy(p, (const unsigned char *)positions + v * (stride ? stride : 12), sizeof p);
    for (k = 0; k < 3; k++)
        out[k] = (double)p[k];
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_input in = fuzz_begin(data, size);
    uint8_t flags = take_u8(&in);
    size_t vertex_count = take_u8(&in) % 40, index_count = take_u8(&in) % 64;
    size_t ps = take_stride(&in, 12), need, given, i, rays;
    float *positions = take_float_array(&in, vertex_count, ps, 3);
    uint32_t *indices = NULL, *index_copy = NULL;
    size_t position_bytes = vertex_count ? (vertex_count - 1) * (ps ? ps : 12) + 12 : 1;
    float *position_copy = (float *)malloc(position_bytes);
    unsigned char *bvh;
    tbn_mesh mesh;
    tbn_status status;

    if (flags & 1) {
        indices = (uint32_t *)fuzz_malloc(index_count * sizeof(uint32_t) + 1);
        index_copy = (uint32_t *)malloc(index_count * sizeof(uint32_t) + 1);
        for (i = 0; i < index_count; i++) {
            uint32_t v = take_u8(&in);
            v = (flags & 2) ? v : (vertex_count ? v % (uint32_t)vertex_count : v);
            memcpy(indices + i, &v, sizeof v);
            index_copy[i] = v;
        }
    }
    memset(&mesh, 0, sizeof mesh);
    mesh.positions = positions;
    mesh.positions_stride = ps;
    mesh.vertex_count = vertex_count;
    mesh.indices = indices;
    mesh.index_count = indices ? index_count : 0;

    need = tbn_bvh_size(&mesh);
    given = need;
    if ((flags & 4) && given > 0)
        given -= 1 + take_u8(&in) % given;
    bvh = (unsigned char *)fuzz_malloc(given + 1);
    memset(bvh, FILL, given + 1);
    status = tbn_bvh_build(&mesh, bvh, given);
    if (status != TBN_OK) {
        check(untouched(bvh, given + 1, FILL), "a failed build wrote its buffer");
    } else {
        size_t triangles = (indices ? index_count : vertex_count) / 3;
        check(given >= need && need > 0, "a build accepted a short buffer");
        check(bvh[given] == FILL, "a build wrote past its buffer");
        /* The mesh may change after the build: the BVH keeps its own copy. */
        memcpy(position_copy, positions, position_bytes);
        memset(positions, 0xFF, position_bytes);
        rays = 1 + take_u8(&in) % 16;
        for (i = 0; i < rays; i++) {
            float o[3], d[3], t_min, t_max;
            tbn_hit hit;
            int k, r;
            for (k = 0; k < 3; k++) {
                o[k] = take_coordinate(&in);
                d[k] = take_coordinate(&in);
            }
            t_min = (flags & 8) ? take_float(&in) : 0.0f;
            t_max = (flags & 16) ? take_float(&in) : INFINITY;
            memset(&hit, FILL, sizeof hit);
            r = tbn_bvh_raycast(bvh, o, d, t_min, t_max, &hit);
            check(r == 0 || r == 1, "a ray cast into a built BVH failed");
            if (r == 0) {
                check(untouched((const unsigned char *)&hit, sizeof hit, FILL), "a miss wrote its hit");
                continue;
            }
            check(hit.triangle < triangles, "a hit names no triangle of the mesh");
            check(hit.t >= t_min && hit.t <= t_max, "a hit outside the ray's interval");
            check(hit.b1 >= -1e-6f && hit.b2 >= -1e-6f && hit.b1 + hit.b2 <= 1.0f + 1e-6f,
                  "a hit's barycentrics outside the triangle");
            {
                /* On tame input the hit's point, from the barycentrics, is the
                 * ray's point at t. */
                double a[3], b[3], c[3], scale = 1.0, err = 0.0;
                int tame = 1;
                corner(position_copy, ps, indices ? index_copy : NULL, 3 * (size_t)hit.triangle, a);
                corner(position_copy, ps, indices ? index_copy : NULL, 3 * (size_t)hit.triangle + 1, b);
                corner(position_copy, ps, indices ? index_copy : NULL, 3 * (size_t)hit.triangle + 2, c);
                for (k = 0; k < 3; k++) {
                    double on_ray = (double)o[k] + (double)hit.t * (double)d[k];
                    double on_tri = (1.0 - (double)hit.b1 - (double)hit.b2) * a[k] + (double)hit.b1 * b[k] +
                                    (double)hit.b2 * c[k];
                    tame &= fabs(a[k]) < 1e3 && fabs(b[k]) < 1e3 && fabs(c[k]) < 1e3 && fabs((double)o[k]) < 1e3 &&
                            fabs((double)d[k]) < 1e3 && fabs(on_ray) < 1e4;
                    scale = fmax(scale, fmax(fabs(on_ray), fmax(fabs(a[k]), fmax(fabs(b[k]), fabs(c[k])))));
                    err = fmax(err, fabs(on_ray - on_tri));
                }
                if (tame)
                    check(err <= 1e-4 * scale, "a hit's point is not on the ray");
            }
        }
    }
    check(tbn_bvh_raycast(NULL, (const float[3]){ 0, 0, 0 }, (const float[3]){ 0, 0, 1 }, 0, 1,
                          &(tbn_hit){ 0, 0, 0, 0 }) == 0, "a NULL BVH gave a hit");
    fuzz_free(bvh);
    fuzz_free(positions);
    fuzz_free(indices);
    free(index_copy);
    free(position_copy);
    return 0;
}
