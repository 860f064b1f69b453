/* libFuzzer harness: tbn_sample_bilinear, tbn_displace_mesh,
 * tbn_light_to_tangent and the frame and bump functions, with images, meshes,
 * coordinates and vectors from the input. Nothing is read or written out of
 * bounds; failed calls leave their outputs untouched; tame finite input gives
 * finite output. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <tbn.h>

#define FUZZ_NAME "fuzz_sample"
#include "fuzz_input.h"

#define FILL 0x6E

static int tame(const float *v, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        if (!isfinite(v[i]) || fabsf(v[i]) > 1e6f)
            return 0;
    return 1;
}

static int finite(const float *v, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const size_t bytes[] = { 1, 2, 4 };
    fuzz_input in = fuzz_begin(data, size);
    uint8_t flags = take_u8(&in);
    uint32_t w = take_u8(&in) % 20, h = take_u8(&in) % 20;
    unsigned format = take_u8(&in) % 12;
    size_t bpp = format < 3 ? bytes[format] : 4, row = w * bpp;
    size_t stride = (flags & 1) ? 0 : row + take_u8(&in) % 5, pixel_bytes, i;
    size_t vertex_count = take_u8(&in) % 32, ps = take_stride(&in, 12), ns = take_stride(&in, 12);
    size_t ts = take_stride(&in, 8);
    float *positions, *normals, *texcoords, *tangents, value, light[4], scale, midlevel;
    unsigned char *pixels, *out;
    tbn_wrap wu = (tbn_wrap)(take_u8(&in) % 4), wv = (tbn_wrap)(take_u8(&in) % 4);
    tbn_image image;
    tbn_mesh mesh;
    tbn_status status;
    int image_finite = 1;

    pixel_bytes = (h ? (h - 1) * (stride ? stride : row) + row : 0) + 1;
    pixels = (unsigned char *)fuzz_malloc(pixel_bytes);
    take_bytes(&in, pixels, pixel_bytes);
    if (format == TBN_FORMAT_R32F) {
        /* Texel by texel at the image's own stride, which need not be a
         * multiple of 4. */
        size_t y, x;
        for (y = 0; y < h; y++)
            for (x = 0; x < w; x++) {
                float v;
                memcpy(&v, pixels + y * (stride ? stride : row) + 4 * x, 4);
                if (!isfinite(v) || fabsf(v) > 1e6f)
                    image_finite = 0;
            }
    }
    image.pixels = pixels;
    image.width = w;
    image.height = h;
    image.row_stride = stride;
    image.format = (tbn_format)format;

    {
        float u = take_float(&in), v = take_float(&in);
        value = tbn_sample_bilinear(&image, u, v, wu, wv);
        if (image_finite)
            check(isfinite(value), "non-finite sample of a finite image");
    }

    positions = take_float_array(&in, vertex_count, ps, 3);
    normals = take_float_array(&in, vertex_count, ns, 3);
    texcoords = take_float_array(&in, vertex_count, ts, 2);
    tangents = take_float_array(&in, vertex_count, 0, 4);
    memset(&mesh, 0, sizeof mesh);
    mesh.positions = positions;
    mesh.positions_stride = ps;
    mesh.normals = normals;
    mesh.normals_stride = ns;
    mesh.texcoords = texcoords;
    mesh.texcoords_stride = ts;
    mesh.vertex_count = (flags & 2) ? SIZE_MAX / 4 : vertex_count;
    out = (unsigned char *)fuzz_malloc(vertex_count * 12 + 1);

    scale = take_coordinate(&in);
    midlevel = take_coordinate(&in);
    memset(out, FILL, vertex_count * 12 + 1);
    status = tbn_displace_mesh(&mesh, &image, scale, midlevel, wu, wv, (float *)(void *)out);
    if (status != TBN_OK)
        check(untouched(out, vertex_count * 12 + 1, FILL), "failed displace_mesh wrote its output");
    else
        check(out[vertex_count * 12] == FILL, "displace_mesh wrote past its output");

    for (i = 0; i < 4; i++)
        light[i] = take_coordinate(&in);
    memset(out, FILL, vertex_count * 12 + 1);
    status = tbn_light_to_tangent(&mesh, (flags & 4) ? NULL : tangents, light, (float *)(void *)out);
    if (status != TBN_OK) {
        check(untouched(out, vertex_count * 12 + 1, FILL), "failed light_to_tangent wrote its output");
    } else {
        check(out[vertex_count * 12] == FILL, "light_to_tangent wrote past its output");
        for (i = 0; i < vertex_count; i++) {
            float l[3];
            memcpy(l, out + 12 * i, 12);
            check(finite(l, 3), "light vector not finite");
        }
    }

    {
        float n[3], t[4], v[3], frame[9], o[3], o2[3], p[3], bu, bv;
        for (i = 0; i < 3; i++)
            n[i] = take_coordinate(&in);
        for (i = 0; i < 4; i++)
            t[i] = take_coordinate(&in);
        for (i = 0; i < 3; i++)
            v[i] = take_coordinate(&in);
        bu = take_coordinate(&in);
        bv = take_coordinate(&in);
        tbn_frame(n, t, frame);
        if (tame(n, 3) && tame(t, 4))
            check(finite(frame, 9), "frame not finite for tame input");
        tbn_to_tangent(frame, v, o);
        tbn_from_tangent(frame, o, o2);
        tbn_bump_perturb(n, t, v, bu, bv, o);
        if (tame(n, 3) && tame(t, 3) && tame(v, 3) && tame(&bu, 1) && tame(&bv, 1))
            check(finite(o, 3), "bump_perturb not finite for tame input");
        tbn_bump_blinn(n, t, bu, bv, o);
        if (tame(n, 3) && tame(t, 3) && tame(&bu, 1) && tame(&bv, 1))
            check(finite(o, 3), "bump_blinn not finite for tame input");
        for (i = 0; i < 3; i++)
            p[i] = take_coordinate(&in);
        tbn_displace(p, n, bu, bv, scale, o);
        if (tame(p, 3) && tame(n, 3) && tame(&bu, 1) && tame(&bv, 1) && tame(&scale, 1))
            check(finite(o, 3), "displace not finite for tame input");
    }
    fuzz_free(pixels);
    fuzz_free(positions);
    fuzz_free(normals);
    fuzz_free(texcoords);
    fuzz_free(tangents);
    fuzz_free(out);
    return 0;
}
