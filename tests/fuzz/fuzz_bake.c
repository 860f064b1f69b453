/* libFuzzer harness: tbn_bake_rows_with_misses and tbn_average_normals, with
 * low and detailed meshes, tangents, texel maps (the low mesh's own or raw
 * bytes), options and output images from the input (NaN, Inf, bad strides,
 * bad formats and sizes included). A failed call writes nothing; a
 * successful one writes only the texels with a triangle, stores finite
 * values (unit vectors in RGB32F, finite displacements, miss fractions in
 * [0, 1]), counts no more misses than texels, and gives the same bytes
 * when its rows are split in two. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <tbn.h>

#define FUZZ_NAME "fuzz_bake"
#include "fuzz_input.h"

#define FILL 0x3C

static size_t pixel_bytes(tbn_format f)
{
    static const size_t bytes[] = { 1, 2, 4, 2, 4, 3, 4, 6, 8, 12 };
    return (unsigned)f < sizeof bytes / sizeof bytes[0] ? bytes[f] : 4;
}

/* An output image of w x h from the input's choice: absent, or a format
 * (sometimes one the role does not take), sometimes a wrong size. */
static tbn_image *take_image(fuzz_input *in, tbn_image *im, uint32_t w, uint32_t h, tbn_format usual)
{
    uint8_t k = take_u8(in);
    size_t bytes;
    if (k % 3 == 0)
        return NULL;
    memset(im, 0, sizeof *im);
    im->format = (k & 4) ? (tbn_format)(take_u8(in) % 11) : usual;
    im->width = (k & 8) ? 1 + take_u8(in) % 8 : w;
    im->height = h;
    bytes = (size_t)im->width * im->height * pixel_bytes(im->format);
    im->pixels = fuzz_malloc(bytes + 1);
    memset(im->pixels, FILL, bytes + 1);
    return im;
}

static size_t image_bytes(const tbn_image *im)
{
    return (size_t)im->width * im->height * pixel_bytes(im->format);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_input in = fuzz_begin(data, size);
    uint8_t flags = take_u8(&in);
    size_t lv = take_u8(&in) % 16, li = 3 * (take_u8(&in) % 12), hv = take_u8(&in) % 24, hi = 3 * (take_u8(&in) % 16);
    size_t lps = take_stride(&in, 12), lns = take_stride(&in, 12), lts = take_stride(&in, 8);
    uint32_t w = 1 + take_u8(&in) % 8, h = 1 + take_u8(&in) % 8, split;
    float *lp = take_float_array(&in, lv, lps, 3), *ln = take_float_array(&in, lv, lns, 3);
    float *luv = take_float_array(&in, lv, lts, 2);
    float *hp = take_float_array(&in, hv, 12, 3), *hn = take_float_array(&in, hv, 12, 3);
    int per_corner = (flags & 1) != 0;
    size_t tangent_count = per_corner ? li : lv;
    float *tangents = take_float_array(&in, tangent_count, 16, 4);
    uint32_t *lidx = (uint32_t *)fuzz_malloc(li * sizeof(uint32_t) + 4);
    uint32_t *hidx = (uint32_t *)fuzz_malloc(hi * sizeof(uint32_t) + 4);
    /* 8 x 8 texels whatever w and h: the images may claim another width,
     * and the library cannot know the array's length. Structs: aligned. */
    tbn_texel *texels = (tbn_texel *)malloc(64 * sizeof(tbn_texel));
    tbn_mesh low_mesh, high;
    tbn_surface low;
    tbn_bake_options options;
    tbn_image images[4], *out[4], copies[4];
    const tbn_format usual[4] = { TBN_FORMAT_RGBA8, TBN_FORMAT_RGB32F, TBN_FORMAT_R32F, TBN_FORMAT_R8 };
    void *bvh = NULL;
    float *cage = NULL;
    size_t i, k, bvh_size, misses = 12345, covered = 0;
    tbn_status status;

    for (i = 0; i < li; i++) {
        uint32_t v = take_u8(&in);
        v = (flags & 2) ? v : (lv ? v % (uint32_t)lv : v);
        memcpy(lidx + i, &v, sizeof v);
    }
    for (i = 0; i < hi; i++) {
        uint32_t v = hv ? take_u8(&in) % (uint32_t)hv : 0;
        memcpy(hidx + i, &v, sizeof v);
    }
    memset(&low_mesh, 0, sizeof low_mesh);
    low_mesh.positions = lp;
    low_mesh.positions_stride = lps;
    low_mesh.normals = ln;
    low_mesh.normals_stride = lns;
    low_mesh.texcoords = luv;
    low_mesh.texcoords_stride = lts;
    low_mesh.vertex_count = lv;
    low_mesh.indices = lidx;
    low_mesh.index_count = li;
    memset(&high, 0, sizeof high);
    high.positions = hp;
    high.normals = (flags & 4) ? NULL : hn;
    high.vertex_count = hv;
    high.indices = hidx;
    high.index_count = hi;

    /* The texel map: the low mesh's own, or raw bytes. */
    for (i = 0; i < 64; i++)
        texels[i].triangle = TBN_NO_TRIANGLE;
    if ((flags & 8) || tbn_texel_map(&low_mesh, w, h, 0, h, texels) != TBN_OK)
        for (i = 0; i < (size_t)w * h; i++) {
            tbn_texel t;
            uint8_t kind = take_u8(&in);
            t.triangle = kind < 64 ? TBN_NO_TRIANGLE : kind < 250 ? (uint32_t)(kind % 16) : take_u32(&in);
            t.b1 = (kind & 1) ? take_float(&in) : (float)take_u8(&in) / 200.0f;
            t.b2 = (kind & 2) ? take_float(&in) : (float)take_u8(&in) / 200.0f;
            memcpy(texels + i, &t, sizeof t);
        }

    memset(&low, 0, sizeof low);
    low.mesh = low_mesh;
    low.tangents = tangents;
    low.tangents_per_corner = per_corner;
    low.pixel_frame = (tbn_pixel_frame)(take_u8(&in) % 4);

    bvh_size = tbn_bvh_size(&high);
    if (bvh_size) {
        bvh = fuzz_malloc(bvh_size);
        if (tbn_bvh_build(&high, bvh, bvh_size) != TBN_OK && !(flags & 16)) {
            fuzz_free(bvh);
            bvh = NULL;
        }
    }

    tbn_bake_options_default(&options);
    if (flags & 32) {
        options.max_front = take_float(&in);
        options.max_rear = take_float(&in);
    } else {
        options.max_front = (float)take_u8(&in) / 32.0f;
        options.max_rear = (float)take_u8(&in) / 32.0f;
    }
    options.smooth = take_u8(&in) % 3 == 0 ? 0 : 1;
    if (take_u8(&in) == 255)
        options.smooth = 2;
    options.green = (tbn_green)(take_u8(&in) % 3);
    options.supersample = take_u8(&in) % 5;
    if ((flags & 64) && lv > 0) {
        size_t scratch_size = tbn_average_normals_scratch_size(lv);
        void *scratch = fuzz_malloc(scratch_size + 1);
        cage = (float *)fuzz_malloc(3 * lv * sizeof(float));
        memset(cage, FILL, 3 * lv * sizeof(float));
        status = tbn_average_normals(&low_mesh, cage, scratch, scratch_size);
        if (status != TBN_OK) {
            check(untouched((const unsigned char *)cage, 3 * lv * sizeof(float), FILL),
                  "a failed tbn_average_normals wrote its output");
        } else {
            for (i = 0; i < 3 * lv; i++) {
                float c;
                memcpy(&c, cage + i, sizeof c);
                check(isfinite(c), "tbn_average_normals gave a non-finite normal");
            }
            options.ray_normals = cage;
        }
        fuzz_free(scratch);
    }

    for (k = 0; k < 4; k++) {
        out[k] = take_image(&in, &images[k], w, h, usual[k]);
        if (out[k]) {
            copies[k] = *out[k];
            copies[k].pixels = fuzz_malloc(image_bytes(out[k]) + 1);
            memset(copies[k].pixels, FILL, image_bytes(out[k]) + 1);
        }
    }
    status = tbn_bake_rows_with_misses(&low, texels, &high, bvh, &options, out[0], out[1], out[2], out[3], 0, h,
                                       &misses);
    if (status != TBN_OK) {
        check(misses == 12345, "a failed bake wrote its miss count");
        for (k = 0; k < 4; k++)
            if (out[k])
                check(untouched((const unsigned char *)out[k]->pixels, image_bytes(out[k]) + 1, FILL),
                      "a failed bake wrote an output");
    } else {
        const tbn_image *first = out[0] ? out[0] : out[1] ? out[1] : out[2] ? out[2] : out[3];
        check(first != NULL, "a bake without outputs succeeded");
        for (i = 0; i < (size_t)first->width * h; i++) {
            tbn_texel t;
            memcpy(&t, texels + i, sizeof t);
            covered += t.triangle != TBN_NO_TRIANGLE;
            for (k = 0; k < 4; k++) {
                const unsigned char *px;
                size_t b;
                if (!out[k])
                    continue;
                b = pixel_bytes(out[k]->format);
                px = (const unsigned char *)out[k]->pixels + i * b;
                if (t.triangle == TBN_NO_TRIANGLE) {
                    check(untouched(px, b, FILL), "a bake wrote a texel without a triangle");
                    continue;
                }
                if (out[k]->format == TBN_FORMAT_RGB32F) {
                    float v[3];
                    double l;
                    memcpy(v, px, sizeof v);
                    l = sqrt((double)v[0] * v[0] + (double)v[1] * v[1] + (double)v[2] * v[2]);
                    check(fabs(l - 1.0) < 1e-5, "a baked RGB32F normal is not a unit vector");
                } else if (out[k]->format == TBN_FORMAT_R32F) {
                    float v;
                    memcpy(&v, px, sizeof v);
                    check(isfinite(v), "a baked displacement or miss fraction is not finite");
                    check(k != 3 || (v >= 0.0f && v <= 1.0f), "a miss fraction outside [0, 1]");
                }
            }
        }
        check(misses <= covered, "more misses than texels with a triangle");
        for (k = 0; k < 4; k++)
            if (out[k])
                check(((const unsigned char *)out[k]->pixels)[image_bytes(out[k])] == FILL,
                      "a bake wrote past an image");
        /* The rows in two calls give the same bytes. */
        split = take_u8(&in) % (h + 1);
        {
            size_t m1 = 0, m2 = 0;
            check(tbn_bake_rows_with_misses(&low, texels, &high, bvh, &options, out[0] ? &copies[0] : NULL,
                                            out[1] ? &copies[1] : NULL, out[2] ? &copies[2] : NULL,
                                            out[3] ? &copies[3] : NULL, 0, split, &m1) == TBN_OK,
                  "the first rows of a bake failed");
            check(tbn_bake_rows_with_misses(&low, texels, &high, bvh, &options, out[0] ? &copies[0] : NULL,
                                            out[1] ? &copies[1] : NULL, out[2] ? &copies[2] : NULL,
                                            out[3] ? &copies[3] : NULL, split, h, &m2) == TBN_OK,
                  "the last rows of a bake failed");
            check(m1 + m2 == misses, "rows split in two counted other misses");
            for (k = 0; k < 4; k++)
                if (out[k])
                    check(memcmp(out[k]->pixels, copies[k].pixels, image_bytes(out[k])) == 0,
                          "rows split in two gave other bytes");
        }
    }
    for (k = 0; k < 4; k++)
        if (out[k]) {
            fuzz_free(out[k]->pixels);
            fuzz_free(copies[k].pixels);
        }
    fuzz_free(cage);
    fuzz_free(bvh);
    free(texels);
    fuzz_free(lidx);
    fuzz_free(hidx);
    fuzz_free(tangents);
    fuzz_free(lp);
    fuzz_free(ln);
    fuzz_free(luv);
    fuzz_free(hp);
    fuzz_free(hn);
    return 0;
}
