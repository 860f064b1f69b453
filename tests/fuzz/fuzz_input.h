/* Each harness defines FUZZ_NAME (its name in reports) before including this.
 *
 * Reading a fuzzer's bytes as the arguments of a call: each take_* consumes
 * bytes from the front and gives 0 when the input has run out, so every
 * input, however short, makes a complete call. */
#ifndef TBN_FUZZ_INPUT_H
#define TBN_FUZZ_INPUT_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct fuzz_input {
    const uint8_t *data;
    size_t size;
} fuzz_input;

/* The byte offset, 0 to 3, at which every array of the current input starts:
 * the header lets any array have any alignment, so the harnesses hand the
 * library misaligned arrays too. It comes from the input's length, so the
 * corpus keeps its meaning. Harnesses read their arrays back with memcpy. */
static size_t fuzz_offset;

static inline fuzz_input fuzz_begin(const uint8_t *data, size_t size)
{
    fuzz_input in;
    in.data = data;
    in.size = size;
    fuzz_offset = size % 4;
    return in;
}

static inline void *fuzz_malloc(size_t n)
{
    unsigned char *block = (unsigned char *)malloc(n + 4);
    if (!block)
        abort();
    return block + fuzz_offset;
}

static inline void fuzz_free(void *p)
{
    if (p)
        free((unsigned char *)p - fuzz_offset);
}

static inline void take_bytes(fuzz_input *in, void *out, size_t n)
{
    size_t k = n < in->size ? n : in->size;
    memset(out, 0, n);
    memcpy(out, in->data, k);
    in->data += k;
    in->size -= k;
}

static inline uint8_t take_u8(fuzz_input *in)
{
    uint8_t v;
    take_bytes(in, &v, 1);
    return v;
}

static inline uint32_t take_u32(fuzz_input *in)
{
    uint32_t v;
    take_bytes(in, &v, 4);
    return v;
}

/* Any float bit pattern: NaN, Inf, subnormals and huge values included. */
static inline float take_float(fuzz_input *in)
{
    float v;
    take_bytes(in, &v, 4);
    return v;
}

/* A float that is usually tame: the fuzzer still reaches every pattern
 * through the first byte, but most values are small, so that meshes have
 * real geometry rather than only NaN soup. */
static inline float take_coordinate(fuzz_input *in)
{
    uint8_t kind = take_u8(in);
    if (kind < 200)
        return (float)((int)take_u8(in) - 128) / 16.0f;
    return take_float(in);
}

/* A stride in bytes: 0 (packed), the element size, or something odd,
 * including ones smaller than the element (which must be refused). */
static inline size_t take_stride(fuzz_input *in, size_t element)
{
    uint8_t s = take_u8(in);
    switch (s & 3) {
    case 0: return 0;
    case 1: return element;
    case 2: return element + (s >> 2);
    default: return s >> 2;
    }
}

/* A buffer of n strided elements of floats floats each, filled from the input. */
static inline float *take_float_array(fuzz_input *in, size_t n, size_t stride, size_t floats)
{
    size_t step = stride ? stride : floats * sizeof(float), bytes = n ? (n - 1) * step + floats * sizeof(float) : 1;
    unsigned char *buf = (unsigned char *)fuzz_malloc(bytes);
    size_t i, k;
    memset(buf, 0, bytes);
    for (i = 0; i < n; i++)
        for (k = 0; k < floats; k++) {
            float v = take_coordinate(in);
            memcpy(buf + i * step + k * sizeof(float), &v, sizeof v);
        }
    return (float *)(void *)buf;
}

/* A broken promise: name it and abort, which libFuzzer reports as a crash. */
static inline void check(int ok, const char *what)
{
    if (!ok) {
        fprintf(stderr, "%s: %s\n", FUZZ_NAME, what);
        abort();
    }
}

/* True when all n bytes still hold the fill the harness wrote before a call. */
static inline int untouched(const unsigned char *p, size_t n, unsigned char fill)
{
    size_t i;
    for (i = 0; i < n; i++)
        if (p[i] != fill)
            return 0;
    return 1;
}

#endif
