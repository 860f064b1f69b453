/* libFuzzer harness: tbn_surface_point, tbn_texel_map, tbn_texel_dilate and
 * the two normal-map space conversions, on meshes, texel maps, tangents and
 * images whose counts, indices, strides, sizes, formats, frames and row
 * ranges come from the input. A call either succeeds with in-range results
 * (texels naming real triangles, barycentrics inside them) and nothing written
 * past its outputs or outside its rows, or fails with every output byte
 * untouched. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <tbn.h>

#define FUZZ_NAME "fuzz_texel"
#include "fuzz_input.h"

#define FILL 0x5C

static const tbn_format formats[] = { TBN_FORMAT_R8, TBN_FORMAT_RG8, TBN_FORMAT_RG16, TBN_FORMAT_RGB8,
                                      TBN_FORMAT_RGBA8, TBN_FORMAT_RGB16, TBN_FORMAT_RGBA16, TBN_FORMAT_RGB32F };
static const size_t format_bytes[] = { 1, 2, 4, 3, 4, 6, 8, 12 };

/* An image of w x h texels of a format from the input, row stride packed or
 * padded, filled from the input (or with FILL for an output). */
static unsigned char *take_image(fuzz_input *in, uint32_t w, uint32_t h, int output, tbn_image *image,
                                 size_t *bytes)
{
    uint8_t f = take_u8(in);
    size_t k = f % (sizeof formats / sizeof formats[0]), row = (size_t)w * format_bytes[k], i;
    unsigned char *p;
    image->format = (f & 0x80) ? (tbn_format)(40 + (f & 3)) : formats[k];
    image->width = w;
    image->height = h;
    image->row_stride = (f & 0x40) ? row + (f & 7) : 0;
    *bytes = (image->row_stride ? image->row_stride : row) * h + 1;
    p = (unsigned char *)fuzz_malloc(*bytes);
    if (!p)
        abort();
    if (output)
        memset(p, FILL, *bytes);
    else
        for (i = 0; i < *bytes; i++)
            p[i] = take_u8(in);
    image->pixels = (take_u8(in) == 0xFF) ? NULL : p;
    return p;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_input in = fuzz_begin(data, size);
    uint8_t flags = take_u8(&in);
    size_t vertex_count = take_u8(&in) % 24;
    size_t ps = take_stride(&in, 12), ns = take_stride(&in, 12), ts = take_stride(&in, 8);
    int indexed = flags & 1;
    size_t index_count = indexed ? take_u8(&in) % 48 : 0, corners, triangles, i, texel_bytes, tangent_count;
    uint32_t *indices = NULL, w = 1 + take_u8(&in) % 24, h = 1 + take_u8(&in) % 24, r0, r1;
    float *positions, *normals, *texcoords, *tangents;
    tbn_mesh mesh;
    tbn_surface surface;
    tbn_texel *texels;
    unsigned char *scratch, *a_bytes, *b_bytes;
    size_t scratch_size, a_size, b_size;
    tbn_image a, b;
    tbn_status status;

    positions = take_float_array(&in, vertex_count, ps, 3);
    normals = take_float_array(&in, vertex_count, ns, 3);
    texcoords = take_float_array(&in, vertex_count, ts, 2);
    if (indexed) {
        indices = (uint32_t *)fuzz_malloc(index_count * sizeof(uint32_t) + 1);
        for (i = 0; i < index_count; i++) {
            uint8_t r = take_u8(&in);
            uint32_t index = vertex_count ? (uint32_t)(r % (vertex_count + (r > 250 ? 3 : 0))) : r;
            memcpy(indices + i, &index, sizeof index); /* the array may be misaligned */
        }
    }
    memset(&mesh, 0, sizeof mesh);
    mesh.positions = positions;
    mesh.positions_stride = ps;
    mesh.normals = normals;
    mesh.normals_stride = ns;
    mesh.texcoords = (flags & 2) ? NULL : texcoords;
    mesh.texcoords_stride = ts;
    mesh.vertex_count = vertex_count;
    mesh.indices = indices;
    mesh.index_count = index_count;
    corners = indexed ? index_count : vertex_count;
    triangles = corners / 3;

    /* Tangents: per vertex or per corner (the count the surface implies: no
     * function can tell a shorter array), packed or with a stride. */
    tangent_count = (flags & 4) ? corners : vertex_count;
    tangents = take_float_array(&in, tangent_count ? tangent_count : 1, (flags & 8) ? 20 : 0, 4);
    memset(&surface, 0, sizeof surface);
    surface.mesh = mesh;
    surface.tangents = (flags & 0x10) ? NULL : tangents;
    surface.tangents_stride = (flags & 8) ? 20 : 0;
    surface.tangents_per_corner = (flags & 4) != 0;
    surface.pixel_frame = (tbn_pixel_frame)(take_u8(&in) % 4);

    /* One surface point. */
    {
        float pos[4], frame[10];
        uint32_t t = take_u8(&in) % (triangles + 2);
        float b1 = take_coordinate(&in), b2 = take_coordinate(&in);
        memset(pos, FILL, sizeof pos);
        memset(frame, FILL, sizeof frame);
        status = tbn_surface_point(&surface, t, b1, b2, pos, frame);
        if (status == TBN_OK) {
            unsigned char fill4[4];
            memset(fill4, FILL, 4);
            check(memcmp(pos + 3, fill4, 4) == 0 && memcmp(frame + 9, fill4, 4) == 0, "wrote past the point");
        } else {
            check(untouched((unsigned char *)pos, sizeof pos, FILL) &&
                      untouched((unsigned char *)frame, sizeof frame, FILL),
                  "failed tbn_surface_point wrote its output");
        }
    }

    /* A texel map over some rows. */
    texel_bytes = (size_t)w * h * sizeof(tbn_texel) + 1;
    texels = (tbn_texel *)malloc(texel_bytes); /* read back as structs here: aligned */
    memset(texels, FILL, texel_bytes);
    r0 = take_u8(&in) % (h + 2);
    r1 = take_u8(&in) % (h + 2);
    if (flags & 0x20) {
        r0 = 0;
        r1 = h;
    }
    status = tbn_texel_map(&mesh, w, h, r0, r1, texels);
    if (status == TBN_OK) {
        check(r0 <= r1 && r1 <= h, "accepted a bad row range");
        check(((unsigned char *)texels)[texel_bytes - 1] == FILL, "wrote past the texel map");
        check(untouched((unsigned char *)texels, (size_t)r0 * w * sizeof(tbn_texel), FILL) &&
                  untouched((unsigned char *)(texels + (size_t)r1 * w), (size_t)(h - r1) * w * sizeof(tbn_texel),
                            FILL),
              "wrote outside its rows");
        for (i = (size_t)r0 * w; i < (size_t)r1 * w; i++)
            if (texels[i].triangle != TBN_NO_TRIANGLE) {
                check(texels[i].triangle < triangles, "texel names a triangle past the mesh");
                check(texels[i].b1 >= 0.0f && texels[i].b2 >= 0.0f && texels[i].b1 + texels[i].b2 <= 1.0f,
                      "texel barycentrics outside the triangle");
            }
    } else {
        check(untouched((unsigned char *)texels, texel_bytes, FILL), "failed tbn_texel_map wrote its output");
    }

    /* Dilation of the whole map (a map of all rows, or what the fill left). */
    if (status != TBN_OK || r0 != 0 || r1 != h) {
        for (i = 0; i < (size_t)w * h; i++) {
            texels[i].triangle = TBN_NO_TRIANGLE;
            texels[i].b1 = texels[i].b2 = 0.0f;
        }
    }
    scratch_size = tbn_texel_dilate_scratch_size(w, h);
    if (scratch_size && scratch_size < (1u << 22)) {
        size_t given = (flags & 0x40) ? scratch_size - 1 : scratch_size;
        tbn_texel *before = (tbn_texel *)malloc(texel_bytes);
        scratch = (unsigned char *)fuzz_malloc(given + 1);
        memcpy(before, texels, texel_bytes);
        status = tbn_texel_dilate(&mesh, texels, w, h, take_u8(&in) % 8, scratch, given);
        if (status == TBN_OK) {
            check(!(flags & 0x40), "accepted a short scratch");
            for (i = 0; i < (size_t)w * h; i++)
                if (texels[i].triangle != TBN_NO_TRIANGLE && before[i].triangle == TBN_NO_TRIANGLE) {
                    check(texels[i].triangle < triangles, "dilated texel names a triangle past the mesh");
                    check(texels[i].b1 >= 0.0f && texels[i].b2 >= 0.0f && texels[i].b1 <= 1.0f &&
                              texels[i].b2 <= 1.0f,
                          "padded barycentrics outside [0, 1]");
                }
        } else {
            check(memcmp(before, texels, texel_bytes) == 0, "failed tbn_texel_dilate changed the map");
        }
        free(before);
        fuzz_free(scratch);
    }

    /* The two conversions: the output has the texel map's size, the input
     * that size or one column more (which must be refused). */
    {
        uint32_t iw = (flags & 0x80) ? w + 1 : w;
        tbn_green green = (tbn_green)(take_u8(&in) % 3);
        int to_tangent = take_u8(&in) & 1;
        a_bytes = take_image(&in, iw, h, 0, &a, &a_size);
        b_bytes = take_image(&in, w, h, 1, &b, &b_size); /* the texel map's size; a may differ */
        r0 = take_u8(&in) % (h + 2);
        r1 = take_u8(&in) % (h + 2);
        status = to_tangent ? tbn_object_to_tangent_map(&surface, texels, &a, green, &b, r0, r1)
                            : tbn_tangent_to_object_map(&surface, texels, &a, green, &b, r0, r1);
        if (status == TBN_OK) {
            check(iw == w && r0 <= r1 && r1 <= h, "accepted a size or row range that does not fit");
            check(b_bytes[b_size - 1] == FILL, "wrote past the output map");
        } else {
            check(untouched(b_bytes, b_size, FILL), "failed conversion wrote its output");
        }
        fuzz_free(a_bytes);
        fuzz_free(b_bytes);
    }

    free(texels);
    fuzz_free(tangents);
    fuzz_free(positions);
    fuzz_free(normals);
    fuzz_free(texcoords);
    fuzz_free(indices);
    return 0;
}
