/* libFuzzer harness: tbn_height_to_normal, tbn_height_to_normal_rows and
 * tbn_height_bump with sizes, strides, formats, options and heights from the
 * input. A call succeeds (float outputs finite and unit for finite heights)
 * or fails with the output untouched; nothing is read or written out of
 * bounds. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <tbn.h>

#define FUZZ_NAME "fuzz_height"
#include "fuzz_input.h"

#define FILL 0x3A

static size_t bytes_per_pixel(unsigned format)
{
    static const size_t bytes[] = { 1, 2, 4, 2, 4, 3, 4, 6, 8, 12 };
    return format < 10 ? bytes[format] : 4;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_input in = fuzz_begin(data, size);
    uint8_t flags = take_u8(&in);
    uint32_t w = take_u8(&in) % 40, h = take_u8(&in) % 40;
    unsigned in_format = take_u8(&in) % 12, out_format = take_u8(&in) % 12;
    size_t in_pad = take_u8(&in) % 9, out_pad = take_u8(&in) % 9;
    size_t in_row = w * bytes_per_pixel(in_format), out_row = w * bytes_per_pixel(out_format);
    size_t in_stride = (flags & 1) ? 0 : in_row + in_pad, out_stride = (flags & 2) ? 0 : out_row + out_pad;
    size_t in_bytes, out_bytes, i;
    unsigned char *pixels, *out, *copy;
    tbn_height_options options, *opts = NULL;
    tbn_image height, normal;
    uint32_t row_begin, row_end;
    tbn_status status;
    int finite = 1;

    if (flags & 4) /* a stride one byte short of a row must be refused */
        in_stride = in_row ? in_row - 1 : 1;
    in_bytes = (h ? (h - 1) * (in_stride ? in_stride : in_row) + in_row : 0) + 1;
    out_bytes = (h ? (h - 1) * (out_stride ? out_stride : out_row) + out_row : 0) + 1;
    pixels = (unsigned char *)fuzz_malloc(in_bytes);
    out = (unsigned char *)fuzz_malloc(out_bytes);
    copy = (unsigned char *)fuzz_malloc(out_bytes);
    take_bytes(&in, pixels, in_bytes);
    if (in_format == TBN_FORMAT_R32F) {
        for (i = 0; i + 4 <= in_bytes; i += 4) {
            float v;
            memcpy(&v, pixels + i, 4);
            if (!isfinite(v))
                finite = 0;
        }
    }
    memset(out, FILL, out_bytes);

    height.pixels = pixels;
    height.width = w;
    height.height = (flags & 8) ? h + 1 : h; /* sometimes the sizes do not match */
    height.row_stride = in_stride;
    height.format = (tbn_format)in_format;
    normal.pixels = out;
    normal.width = w;
    normal.height = h;
    normal.row_stride = out_stride;
    normal.format = (tbn_format)out_format;
    if (flags & 16) {
        tbn_height_options_default(&options);
        options.strength = take_float(&in);
        options.filter = (tbn_filter)(take_u8(&in) % 7);
        options.wrap_u = (tbn_wrap)(take_u8(&in) % 4);
        options.wrap_v = (tbn_wrap)(take_u8(&in) % 4);
        options.green = (tbn_green)(take_u8(&in) % 3);
        opts = &options;
        if (!isfinite(options.strength) || fabsf(options.strength) > 1e6f)
            finite = 0;
    }
    row_begin = take_u8(&in) % 44;
    row_end = take_u8(&in) % 44;

    if (flags & 32)
        status = tbn_height_to_normal_rows(&height, opts, &normal, row_begin, row_end);
    else
        status = tbn_height_to_normal(&height, opts, &normal);
    if (status != TBN_OK) {
        check(untouched(out, out_bytes, FILL), "failed call wrote its output");
    } else {
        check(out[out_bytes - 1] == FILL, "wrote past the output image");
        if (finite && out_format == TBN_FORMAT_RGB32F && !(flags & 32)) {
            uint32_t x, y;
            for (y = 0; y < h; y++)
                for (x = 0; x < w; x++) {
                    float n[3];
                    memcpy(n, out + y * (out_stride ? out_stride : out_row) + x * 12, 12);
                    check(isfinite(n[0]) && isfinite(n[1]) && isfinite(n[2]), "non-finite normal");
                    check(fabs(sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]) - 1) < 1e-4,
                          "normal not unit length");
                }
        }
    }

    /* The bump helper at a coordinate from the input (NaN and Inf included). */
    {
        float u = take_float(&in), v = take_float(&in), bu = 7, bv = 7;
        height.height = h; /* the image as allocated: a mismatch only concerns the normal map */
        status = tbn_height_bump(&height, opts, u, v, &bu, &bv);
        if (status != TBN_OK)
            check(bu == 7 && bv == 7, "failed bump call wrote its output");
        else if (finite && isfinite(u) && isfinite(v) && fabsf(u) < 1e6f && fabsf(v) < 1e6f)
            check(isfinite(bu) && isfinite(bv), "non-finite bump for finite input");
    }
    memcpy(copy, out, out_bytes);
    fuzz_free(pixels);
    fuzz_free(out);
    fuzz_free(copy);
    return 0;
}
