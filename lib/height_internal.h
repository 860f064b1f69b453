/*
 * Internals of the height-to-normal conversion (lib/height.c and the
 * kernels of lib/height_body.h), shared with the tests so that they can run the scalar
 * reference and each SIMD kernel set on the same input and compare.
 */
#ifndef TBN_HEIGHT_INTERNAL_H
#define TBN_HEIGHT_INTERNAL_H

#include "internal.h"

/* Columns converted per strip: the working rows live on the stack. A multiple
 * of every vector width. */
#define TBNI_HEIGHT_TILE 1024
/* The widest filter reaches this many texels each way. */
#define TBNI_HEIGHT_MAX_RADIUS 2
/* Floats in one working row: the left pad, the tile, the right pad, and
 * slack so that a vector kernel may read whole vectors past the tile. */
#define TBNI_HEIGHT_ROW_FLOATS (TBNI_HEIGHT_TILE + 2 * TBNI_HEIGHT_MAX_RADIUS + 16)

/* Slopes beyond this (after the strength) are clamped: their squares stay
 * finite, and the normal is edge-on to float precision anyway. */
#define TBNI_HEIGHT_SLOPE_LIMIT 1152921504606846976.0f /* 2^60 */
/* Outputs at least this large are written with non-temporal stores: they
 * would not stay in the caches anyway, and streaming saves reading each line
 * before overwriting it. */
#define TBNI_HEIGHT_STREAM_BYTES ((size_t)32 << 20)
/* R32F heights are clamped to this so that no filter sum can overflow. */
#define TBNI_HEIGHT_VALUE_LIMIT 1e30f
/* The largest float below 0.5. For v >= 0, (uint32_t)(v + this) rounds v
 * half up exactly as tbni_unorm_from_signed does (checked over every float in
 * [0, 65536)); plain v + 0.5 would round 0.49999997 up. */
#define TBNI_HEIGHT_HALF_BELOW 0.49999997f

/* A validated conversion: everything a kernel needs. */
typedef struct tbni_height_job {
    const unsigned char *src;
    size_t src_stride;
    tbn_format src_format;
    unsigned char *dst;
    size_t dst_stride;
    tbn_format dst_format;
    uint32_t width, height;
    tbn_filter filter;
    tbn_wrap wrap_u, wrap_v;
    /* The filter's raw sums times these give the signed slopes written:
     * -strength * normalisation (/ max for R8, R16), y with the green sign. */
    float kx, ky;
    /* 0 when no slope can reach TBNI_HEIGHT_SLOPE_LIMIT (integer heights and
     * a moderate factor), so the clamp may be skipped: it would change nothing. */
    int clamp;
    /* Non-zero for outputs much larger than the caches: vector kernels may then
     * write with non-temporal stores (tbni_height_run fences after them). */
    int stream;
} tbni_height_job;

/* One kernel set: the stages of a strip row. Vector kernels may run whole
 * vectors past n: working rows have slack after them, and d, s, sx and sy
 * arrays hold a whole tile. */
typedef struct tbni_height_kernels {
    /* Converts count samples of src_row from column first on into floats;
     * returns how many (the vector kernels: whole vectors). */
    size_t (*load)(tbn_format format, const unsigned char *src_row, size_t first, size_t count, float *out);
    /* Each row's part of the filter, once per input row: d the derivative
     * along the row, s the smoothing along it, of n texels of the working row
     * p (indexable from -radius to n + radius - 1). */
    void (*rowprep)(tbn_filter filter, const float *p, size_t n, float *d, float *s);
    /* The filter's signed, scaled slopes of n texels from the window's rows
     * (d[k], s[k] of input row y - radius + k), clamped if clamp. */
    void (*slopes)(tbn_filter filter, const float *const *d, const float *const *s, size_t n, float kx,
                   float ky, int clamp, float *sx, float *sy);
    /* Normalises (sx, sy, 1) and stores n texels of format at out; stream
     * allows non-temporal stores. Returns how many it stored (whole vectors). */
    size_t (*encode)(tbn_format format, const float *sx, const float *sy, size_t n, int stream,
                   unsigned char *out);
    /* Optional (NULL in the scalar set): the three steps above for one strip
     * row in a single pass, rowprep writing the bottom slot d[2 radius],
     * s[2 radius] for all n texels, the slopes and codes of the first *done.
     * Returns 0, having done nothing, for formats it leaves to the separate
     * steps. */
    int (*fused)(tbn_filter filter, tbn_format format, const float *p, float *const *d, float *const *s,
                 size_t n, float kx, float ky, int clamp, int stream, unsigned char *out, size_t *done);
} tbni_height_kernels;

extern const tbni_height_kernels tbni_height_scalar;
#if defined(TBNI_SSE2)
extern const tbni_height_kernels tbni_height_sse2;
#endif
#if defined(TBNI_AVX2)
extern const tbni_height_kernels tbni_height_avx2;
#endif
#if defined(TBNI_AVX512)
extern const tbni_height_kernels tbni_height_avx512;
#endif

/* The test seam: the kernels of the highest level at most `level` that this
 * build and CPU have. */
const tbni_height_kernels *tbni_height_kernels_at(tbni_level level);

/* The height map and options of a conversion or a bump lookup, checked, into
 * the source half of a job (the rest zeroed). options must not be NULL. */
tbn_status tbni_height_source(const tbn_image *height, const tbn_height_options *options, tbni_height_job *job);

/* Everything tbn_height_to_normal checks, then the job it runs (rows aside). */
tbn_status tbni_height_prepare(const tbn_image *height, const tbn_height_options *options,
                               const tbn_image *normal, tbni_height_job *job);

/* Texels the filter reaches each way (1 or 2). */
unsigned tbni_height_radius(tbn_filter filter);

/* Writes rows [row_begin, row_end) of the job's output with the given kernels. */
void tbni_height_run(const tbni_height_job *job, const tbni_height_kernels *kernels, uint32_t row_begin,
                     uint32_t row_end);

/* The scalar stages, which the vector kernels use for their tails. */
size_t tbni_height_load_scalar(tbn_format format, const unsigned char *src_row, size_t first, size_t count,
                               float *out);
void tbni_height_rowprep_scalar(tbn_filter filter, const float *p, size_t n, float *d, float *s);
void tbni_height_slopes_scalar(tbn_filter filter, const float *const *d, const float *const *s, size_t n,
                               float kx, float ky, int clamp, float *sx, float *sy);
size_t tbni_height_encode_scalar(tbn_format format, const float *sx, const float *sy, size_t n, int stream,
                                 unsigned char *out);

/* A clamped slope, as every path computes it. */
static inline float tbni_height_clamp_slope(float s)
{
    return s < -TBNI_HEIGHT_SLOPE_LIMIT ? -TBNI_HEIGHT_SLOPE_LIMIT
         : s > TBNI_HEIGHT_SLOPE_LIMIT ? TBNI_HEIGHT_SLOPE_LIMIT : s;
}

#endif /* TBN_HEIGHT_INTERNAL_H */
