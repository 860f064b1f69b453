/* libFuzzer harness: tbn_normal_mip, tbn_blend_normal and
 * tbn_blend_normal_maps, with images of any size, format and stride, and
 * vectors from the input. Nothing is read or written out of bounds (the
 * buffers are exactly as large as the images the calls are given); failed
 * calls leave their outputs untouched; blends of finite vectors are finite
 * and unit. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <tbn.h>

#define FUZZ_NAME "fuzz_mip"
#include "fuzz_input.h"

#define FILL 0x5A

/* An image of w x h texels of format (any value, valid or not) at a stride
 * from the input, in a buffer of exactly its bytes, filled from the input
 * (or with FILL for outputs). */
static tbn_image take_image(fuzz_input *in, uint32_t w, uint32_t h, int output, size_t *bytes)
{
    static const size_t texel_bytes[] = { 1, 2, 4, 2, 4, 3, 4, 6, 8, 12 };
    tbn_image image;
    unsigned format = take_u8(in) % 12;
    uint8_t s = take_u8(in);
    size_t bpp = format < 10 ? texel_bytes[format] : 4, row = (size_t)w * bpp;
    size_t stride = (s & 1) ? 0 : row + (s >> 1) % 7;
    *bytes = (h ? (h - 1) * (stride ? stride : row) + row : 0) + 1;
    image.pixels = fuzz_malloc(*bytes);
    if (output)
        memset(image.pixels, FILL, *bytes);
    else
        take_bytes(in, image.pixels, *bytes);
    image.width = w;
    image.height = h;
    image.row_stride = stride;
    image.format = (tbn_format)format;
    return image;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_input in = fuzz_begin(data, size);
    uint8_t flags = take_u8(&in);
    uint32_t w = take_u8(&in) % 24, h = take_u8(&in) % 24;
    uint32_t ow = w / 2 ? w / 2 : 1, oh = h / 2 ? h / 2 : 1;
    size_t in_bytes, out_bytes, len_bytes, detail_bytes;
    tbn_image src, out, lengths, detail;
    tbn_status status;
    tbn_blend mode = (tbn_blend)(take_u8(&in) % 5);
    float base[3], det[3], blended[3];
    int k;

    (void)detail_bytes;
    /* Sizes are mostly the ones a call needs, sometimes not. */
    if (flags & 2)
        ow = take_u8(&in) % 24;
    if (flags & 4)
        oh = take_u8(&in) % 24;
    src = take_image(&in, w, h, 0, &in_bytes);
    out = take_image(&in, ow, oh, 1, &out_bytes);
    lengths = take_image(&in, ow, oh, 1, &len_bytes);
    status = tbn_normal_mip(&src, &out, (flags & 8) ? &lengths : NULL);
    if (status != TBN_OK) {
        check(untouched((const unsigned char *)out.pixels, out_bytes, FILL), "a failed mip level wrote its output");
        check(untouched((const unsigned char *)lengths.pixels, len_bytes, FILL), "a failed mip level wrote lengths");
    }
    if (!(flags & 8))
        check(untouched((const unsigned char *)lengths.pixels, len_bytes, FILL), "lengths written when not asked");
    check(tbn_normal_mip(NULL, &out, NULL) == TBN_E_NULL, "a NULL input accepted");

    /* Blends: base and detail of src's size, the output fresh. */
    fuzz_free(lengths.pixels);
    memset(out.pixels, FILL, out_bytes);
    detail = take_image(&in, (flags & 16) ? w : ow, (flags & 16) ? h : oh, 0, &detail_bytes);
    fuzz_free(out.pixels);
    out = take_image(&in, w, h, 1, &out_bytes);
    status = tbn_blend_normal_maps(mode, &src, &detail, &out);
    if (status != TBN_OK)
        check(untouched((const unsigned char *)out.pixels, out_bytes, FILL), "a failed blend wrote its output");

    for (k = 0; k < 3; k++) {
        base[k] = take_coordinate(&in);
        det[k] = take_coordinate(&in);
    }
    memset(blended, FILL, sizeof blended);
    tbn_blend_normal(mode, base, det, blended);
    if ((unsigned)mode <= (unsigned)TBN_BLEND_LINEAR) {
        /* Any input, NaN and Inf included, gives a unit vector ((0, 0, 1)
         * where the formula's vector is zero or not finite). */
        double len = sqrt((double)blended[0] * blended[0] + (double)blended[1] * blended[1] +
                          (double)blended[2] * blended[2]);
        check(isfinite(blended[0]) && isfinite(blended[1]) && isfinite(blended[2]) && fabs(len - 1.0) < 1e-6,
              "a blend is not a finite unit vector");
    } else {
        check(untouched((const unsigned char *)blended, sizeof blended, FILL), "a bad blend mode wrote its output");
    }
    fuzz_free(src.pixels);
    fuzz_free(detail.pixels);
    fuzz_free(out.pixels);
    return 0;
}
