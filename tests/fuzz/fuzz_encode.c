/* libFuzzer harness: tbn_encode_normals and tbn_decode_normals for every
 * encoding (and unknown ones) with counts, strides and data from the input,
 * plus tbn_oct_encode and tbn_oct_decode on any float pattern. Decoded
 * normals are unit length; failed calls leave their output untouched. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <tbn.h>

#define FUZZ_NAME "fuzz_encode"
#include "fuzz_input.h"

#define FILL 0xC3

static int unit(const float *n)
{
    double len = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
    return isfinite(n[0]) && isfinite(n[1]) && isfinite(n[2]) && fabs(len - 1) < 1e-5;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_input in = fuzz_begin(data, size);
    unsigned encoding = take_u8(&in) % 14;
    size_t count = take_u8(&in) % 70, stride = take_stride(&in, 12), code_size = tbn_encoding_size((tbn_encoding)encoding);
    size_t step = stride ? stride : 12, float_bytes = (count ? (count - 1) * step + 12 : 0) + 1;
    size_t code_bytes = count * (code_size ? code_size : 4) + 1, i;
    unsigned char *floats = (unsigned char *)fuzz_malloc(float_bytes);
    unsigned char *codes = (unsigned char *)fuzz_malloc(code_bytes);
    unsigned char *decoded = (unsigned char *)fuzz_malloc(float_bytes);
    tbn_status status;

    for (i = 0; i < float_bytes; i++)
        floats[i] = take_u8(&in);
    memset(codes, FILL, code_bytes);
    status = tbn_encode_normals((tbn_encoding)encoding, (const float *)(const void *)floats, count, stride, codes);
    if (status != TBN_OK) {
        check(untouched(codes, code_bytes, FILL), "failed encode wrote its output");
        for (i = 0; i < code_bytes; i++)
            codes[i] = take_u8(&in);
    } else {
        check(code_size != 0, "encoded with an unknown encoding");
        check(codes[code_bytes - 1] == FILL, "encode wrote past its output");
        if (take_u8(&in) & 1) /* also decode arbitrary codes, not only well-formed ones */
            for (i = 0; i + 1 < code_bytes; i++)
                codes[i] = take_u8(&in);
    }
    memset(decoded, FILL, float_bytes);
    status = tbn_decode_normals((tbn_encoding)encoding, codes, count, (float *)(void *)decoded, stride);
    if (status != TBN_OK) {
        check(untouched(decoded, float_bytes, FILL), "failed decode wrote its output");
    } else {
        check(decoded[float_bytes - 1] == FILL, "decode wrote past its output");
        for (i = 0; i < count; i++) {
            float n[3];
            memcpy(n, decoded + i * step, 12);
            check(unit(n), "decoded normal not unit length");
        }
    }

    {
        float v[3] = { take_float(&in), take_float(&in), take_float(&in) }, e[2], n[3];
        tbn_oct_encode(v, e);
        check(isfinite(e[0]) && isfinite(e[1]) && fabsf(e[0]) <= 1 && fabsf(e[1]) <= 1, "oct_encode out of range");
        e[0] = take_float(&in);
        e[1] = take_float(&in);
        tbn_oct_decode(e, n);
        check(unit(n), "oct_decode not unit length");
    }
    fuzz_free(floats);
    fuzz_free(codes);
    fuzz_free(decoded);
    return 0;
}
