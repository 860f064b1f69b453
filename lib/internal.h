/*
 * Helpers shared by the library's modules. Nothing here is installed or
 * exported: internal functions are named tbni_*, which the export list
 * (-export-symbols-regex '^tbn_') leaves out of the shared library.
 */
#ifndef TBN_INTERNAL_H
#define TBN_INTERNAL_H

/*
 * Floating-point contraction is off for the whole translation unit, which is
 * why this header comes first in every source file. The library's results are
 * specified bit for bit (each SIMD kernel against its scalar reference,
 * MikkTSpace against the reference implementation), which holds only where a
 * multiply and an add are rounded separately on every path. Left to
 * themselves, compilers fuse them into FMAs wherever the target has one: gcc
 * in its default gnu dialects and under -ffp-contract=fast (inside the
 * avx2,fma kernels, and everywhere with -march=native), clang within each
 * expression by default. Engines compile these sources with their own flags,
 * so the sources must say it, not the build. The FMAs the library does want
 * are written as intrinsics, which no pragma changes.
 *
 * gcc ignores the STDC pragma; its optimize pragma is added to the command
 * line's options (the -O level, -march) rather than replacing them. clang
 * honours the STDC pragma except under -ffp-contract=fast, which fuses in the
 * code generator whatever the source says; constrained floating-point
 * operations are the ones it leaves alone, and exceptions(maytrap) asks for
 * them while keeping round-to-nearest, at some cost in speed in every clang
 * build (the pragma is clang 12's; Apple numbers that clang 13).
 * doc/internals.md says what a build may pass.
 */
#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#if defined(__apple_build_version__) ? __clang_major__ >= 13 : __clang_major__ >= 12
#pragma clang fp exceptions(maytrap)
#endif
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif

#if defined(HAVE_CONFIG_H)
#include <config.h>
#endif

#include <limits.h>
#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "tbn.h"

#include "simd.h"
#include "vec.h"

/* A function the compiler must not inline into its callers, where inlining
 * has been seen to change results (each use says why). */
#if defined(__GNUC__) || defined(__clang__)
#define TBNI_NOINLINE __attribute__((noinline))
#elif defined(_MSC_VER)
#define TBNI_NOINLINE __declspec(noinline)
#else
#define TBNI_NOINLINE
#endif

/* ---- CPU features (lib/cpu.c) ---- */

/* The SIMD path this build takes on this CPU, for reports: "scalar", "sse2", ... */
const char *tbni_simd_name(void);

/* ---- Size arithmetic: each returns false when the result overflows. ---- */

static inline bool tbni_size_mul(size_t a, size_t b, size_t *out)
{
    if (a != 0 && b > SIZE_MAX / a)
        return false;
    *out = a * b;
    return true;
}

static inline bool tbni_size_add(size_t a, size_t b, size_t *out)
{
    if (b > SIZE_MAX - a)
        return false;
    *out = a + b;
    return true;
}

/* ---- Strided arrays ---- */

static inline size_t tbni_stride(size_t stride, size_t element_size)
{
    return stride ? stride : element_size;
}

/* Checks an array of count elements of element_size bytes, stride bytes apart
 * (0 = packed): the stride must be 0 or at least element_size, and the byte
 * span (count - 1) * stride + element_size must not overflow size_t nor run
 * past the end of the address space from base. Does not check base for NULL. */
tbn_status tbni_check_array(const void *base, size_t count, size_t stride, size_t element_size);

/* Element i of a strided array, read with memcpy so that any stride and any
 * alignment is valid. */
static inline const unsigned char *tbni_element(const void *base, size_t stride, size_t i)
{
    return (const unsigned char *)base + i * stride;
}

static inline void tbni_load2(const void *base, size_t stride, size_t i, float out[2])
{
    memcpy(out, tbni_element(base, stride, i), 2 * sizeof(float));
}

static inline void tbni_load3(const void *base, size_t stride, size_t i, float out[3])
{
    memcpy(out, tbni_element(base, stride, i), 3 * sizeof(float));
}

/* Every array a caller passes may have any alignment (tbn.h, conventions), so
 * nothing is read or written through the caller's float or uint32_t pointers
 * themselves: these copy count floats through void pointers, which a compiler
 * cannot assume aligned, and fixed-size copies compile to plain loads and
 * stores. */
static inline void tbni_getf(float *dst, const void *src, size_t count)
{
    memcpy(dst, src, count * sizeof(float));
}

static inline void tbni_putf(void *dst, const float *src, size_t count)
{
    memcpy(dst, src, count * sizeof(float));
}

/* Index i of a caller's index array, which may have any alignment. */
static inline uint32_t tbni_index(const uint32_t *indices, size_t i)
{
    uint32_t v;
    memcpy(&v, (const unsigned char *)(const void *)indices + i * sizeof v, sizeof v);
    return v;
}

static inline bool tbni_isfinite3(const float v[3])
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

/* ---- Meshes ---- */

enum {
    TBNI_NEED_POSITIONS = 1u,
    TBNI_NEED_NORMALS = 2u,
    TBNI_NEED_TEXCOORDS = 4u
};

/* A validated mesh: strides resolved (never 0), corner_count = index_count for
 * indexed meshes, vertex_count otherwise. Attributes not asked for are NULL. */
typedef struct tbni_mesh {
    const unsigned char *positions, *normals, *texcoords;
    size_t positions_stride, normals_stride, texcoords_stride;
    size_t vertex_count;
    const uint32_t *indices;
    size_t corner_count;
    size_t triangle_count;
} tbni_mesh;

/* Validates everything a mesh function must check before writing anything:
 * mesh and the attributes in needs non-NULL (TBN_E_NULL); strides 0 or at
 * least the element and spans that do not overflow (TBN_E_RANGE); a corner
 * count that is a multiple of 3; every index < vertex_count (TBN_E_RANGE).
 * Reads every index once. */
tbn_status tbni_mesh_check(const tbn_mesh *mesh, unsigned needs, tbni_mesh *out);

/* tbni_mesh_check without reading the indices: the index array's span and
 * shape only. For functions that read few of a large mesh's indices; they
 * must check each index they read against vertex_count. */
tbn_status tbni_mesh_check_unscanned(const tbn_mesh *mesh, unsigned needs, tbni_mesh *out);

/* The check of the functions that ignore indices: every attribute in needs
 * over vertex_count vertices, and no index at all (any vertex count). */
tbn_status tbni_mesh_check_vertices(const tbn_mesh *mesh, unsigned needs, tbni_mesh *out);

static inline size_t tbni_corner_vertex(const tbni_mesh *m, size_t corner)
{
    return m->indices ? (size_t)tbni_index(m->indices, corner) : corner;
}

/* ---- Images ---- */

/* Bytes a pixel of format, or 0 for an unknown format. */
size_t tbni_format_bytes(tbn_format format);
/* Channels a pixel of format, or 0 for an unknown format. */
unsigned tbni_format_channels(tbn_format format);

/* Validates an image: non-NULL image and pixels (TBN_E_NULL); a known format
 * (TBN_E_FORMAT); non-zero width and height, a row stride of 0 or at least a
 * row, a total span that does not overflow (TBN_E_RANGE). Writes the resolved
 * row stride. Checking that the format suits the role is the caller's job. */
tbn_status tbni_image_check(const tbn_image *image, size_t *row_stride);

static inline bool tbni_wrap_valid(tbn_wrap wrap)
{
    return (unsigned)wrap <= (unsigned)TBN_WRAP_MIRROR;
}

/* Brings texel index i into [0, n) (n > 0) by the wrap mode. Defined for every
 * int64_t i. */
static inline uint32_t tbni_wrap_index(int64_t i, uint32_t n, tbn_wrap wrap)
{
    if (i >= 0 && i < (int64_t)n)
        return (uint32_t)i;
    switch (wrap) {
    case TBN_WRAP_REPEAT: {
        int64_t r = i % (int64_t)n;
        return (uint32_t)(r < 0 ? r + (int64_t)n : r);
    }
    case TBN_WRAP_MIRROR: {
        /* Period 2n: [0, n) forwards, then [n, 2n) backwards. */
        int64_t period = 2 * (int64_t)n;
        int64_t r = i % period;
        if (r < 0)
            r += period;
        return (uint32_t)(r < (int64_t)n ? r : period - 1 - r);
    }
    case TBN_WRAP_CLAMP:
    default:
        return i < 0 ? 0u : n - 1u;
    }
}

/* ---- Quantisation shared by the normal-map writers and the encoders ---- */

/* round((0.5 x + 0.5) * max) with halves rounded up, for x in [-1, 1];
 * values outside are clamped and NaN gives the middle code (x = 0). The
 * rounding is exact: v - trunc(v) is computed without error, so no value just
 * below a half is pushed up by the addition that floor(v + 0.5) would do. */
static inline uint32_t tbni_unorm_from_signed(float x, float max)
{
    float v;
    uint32_t i;
    if (x != x)
        x = 0.0f;
    v = (0.5f * x + 0.5f) * max;
    if (!(v > 0.0f))
        return 0u;
    if (v >= max)
        return (uint32_t)max;
    i = (uint32_t)v;
    /* Added, not branched on: the comparison is a coin toss for real data. */
    return i + (uint32_t)(v - (float)i >= 0.5f);
}

/* The inverse of tbni_unorm_from_signed: 2 c / max - 1. */
static inline float tbni_signed_from_unorm(uint32_t c, float max)
{
    return (float)c * (2.0f / max) - 1.0f;
}

#endif /* TBN_INTERNAL_H */
