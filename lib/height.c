/*
 * Height maps to tangent-space normal maps, and the per-texel bump slopes.
 *
 * The normal of a height field z = s h(x, y) is normalize(-s dh/dx, -s dh/dy, 1)
 * (Blinn 1978, "Simulation of wrinkled surfaces"); the slopes come from the
 * classic derivative filters, each a separable pair of a derivative and a
 * smoothing kernel: central and forward differences, Sobel (Sobel and Feldman
 * 1968), Scharr's rotation-optimised 3x3 (Scharr 2000, "Optimale Operatoren in
 * der digitalen Bildverarbeitung"), Prewitt (Prewitt 1970) and the 5x5 Sobel
 * built from binomial kernels. Every kernel is divided by its response to a
 * unit ramp, so one strength means one slope whatever the filter.
 *
 * The conversion slides down each strip of columns keeping the few input rows
 * the filter needs as padded float rows: the horizontal wrap is resolved once
 * per row into the pads, the vertical wrap by which input row fills a slot, so
 * the kernels have no edge cases at all. This file holds the driver, the
 * validation and the scalar reference kernels; lib/height_body.h holds the
 * SSE2, AVX2 and AVX-512F kernels, which compute the same expressions in the
 * same order.
 */
#include "height_internal.h"
#include "sample.h"

#include <float.h>

unsigned tbni_height_radius(tbn_filter filter)
{
    return filter == TBN_FILTER_SOBEL5 ? 2u : 1u;
}

/* The factor that makes the filter's raw sum on a unit ramp equal 1. */
static double filter_normalisation(tbn_filter filter)
{
    switch (filter) {
    case TBN_FILTER_CENTRAL: return 1.0 / 2.0;
    case TBN_FILTER_FORWARD: return 1.0;
    case TBN_FILTER_SOBEL:   return 1.0 / 8.0;
    case TBN_FILTER_SCHARR:  return 1.0 / 32.0;
    case TBN_FILTER_PREWITT: return 1.0 / 6.0;
    case TBN_FILTER_SOBEL5:  return 1.0 / 128.0;
    }
    return 1.0;
}

/* ---- Scalar reference stages ---- */

static float sanitise_height(float h)
{
    if (!isfinite(h))
        return 0.0f;
    return h < -TBNI_HEIGHT_VALUE_LIMIT ? -TBNI_HEIGHT_VALUE_LIMIT
         : h > TBNI_HEIGHT_VALUE_LIMIT ? TBNI_HEIGHT_VALUE_LIMIT : h;
}

size_t tbni_height_load_scalar(tbn_format format, const unsigned char *src_row, size_t first, size_t count,
                               float *out)
{
    size_t i;
    switch (format) {
    case TBN_FORMAT_R8:
        for (i = 0; i < count; i++)
            out[i] = (float)src_row[first + i];
        break;
    case TBN_FORMAT_R16:
        for (i = 0; i < count; i++) {
            uint16_t v;
            memcpy(&v, src_row + 2 * (first + i), sizeof v);
            out[i] = (float)v;
        }
        break;
    default:
        for (i = 0; i < count; i++) {
            float v;
            memcpy(&v, src_row + 4 * (first + i), sizeof v);
            out[i] = sanitise_height(v);
        }
        break;
    }
    return count;
}

/* The filters in two stages, each input row's part computed once when the
 * row enters the window: rowprep gives every row its derivative d and its
 * smoothing s along the row; slopes combines them down the rows,
 *   x slope: the rows' d smoothed down the column,
 *   y slope: the rows' s differenced down the column.
 * R8 and R16 sums are integers below 2^24, exact in any order; for R32F the
 * vector kernels keep this order. */
#define SCALAR_ROWPREP(dexpr, sexpr) \
    for (i = 0; i < (ptrdiff_t)n; i++) { \
        d[i] = (dexpr); \
        s[i] = (sexpr); \
    }

void tbni_height_rowprep_scalar(tbn_filter filter, const float *p, size_t n, float *d, float *s)
{
    ptrdiff_t i;
    switch (filter) {
    case TBN_FILTER_CENTRAL: SCALAR_ROWPREP(p[i + 1] - p[i - 1], p[i]) break;
    case TBN_FILTER_FORWARD: SCALAR_ROWPREP(p[i + 1] - p[i], p[i]) break;
    case TBN_FILTER_SOBEL:
        SCALAR_ROWPREP(p[i + 1] - p[i - 1], 1.0f * (p[i - 1] + p[i + 1]) + 2.0f * p[i]) break;
    case TBN_FILTER_SCHARR:
        SCALAR_ROWPREP(p[i + 1] - p[i - 1], 3.0f * (p[i - 1] + p[i + 1]) + 10.0f * p[i]) break;
    case TBN_FILTER_PREWITT:
        SCALAR_ROWPREP(p[i + 1] - p[i - 1], 1.0f * (p[i - 1] + p[i + 1]) + 1.0f * p[i]) break;
    case TBN_FILTER_SOBEL5:
    default:
        SCALAR_ROWPREP(2.0f * (p[i + 1] - p[i - 1]) + (p[i + 2] - p[i - 2]),
                       (p[i - 2] + p[i + 2]) + 4.0f * (p[i - 1] + p[i + 1]) + 6.0f * p[i])
        break;
    }
}

#undef SCALAR_ROWPREP

#define SCALAR_SLOPES(gxexpr, gyexpr) \
    for (i = 0; i < (ptrdiff_t)n; i++) { \
        sx[i] = (gxexpr) * kx; \
        sy[i] = (gyexpr) * ky; \
    }

void tbni_height_slopes_scalar(tbn_filter filter, const float *const *d, const float *const *s, size_t n,
                               float kx, float ky, int clamp, float *sx, float *sy)
{
    ptrdiff_t i;
    switch (filter) {
    case TBN_FILTER_CENTRAL: SCALAR_SLOPES(d[1][i], s[2][i] - s[0][i]) break;
    case TBN_FILTER_FORWARD: SCALAR_SLOPES(d[1][i], s[2][i] - s[1][i]) break;
    case TBN_FILTER_SOBEL:
        SCALAR_SLOPES(1.0f * (d[0][i] + d[2][i]) + 2.0f * d[1][i], s[2][i] - s[0][i]) break;
    case TBN_FILTER_SCHARR:
        SCALAR_SLOPES(3.0f * (d[0][i] + d[2][i]) + 10.0f * d[1][i], s[2][i] - s[0][i]) break;
    case TBN_FILTER_PREWITT:
        SCALAR_SLOPES(1.0f * (d[0][i] + d[2][i]) + 1.0f * d[1][i], s[2][i] - s[0][i]) break;
    case TBN_FILTER_SOBEL5:
    default:
        SCALAR_SLOPES((d[0][i] + d[4][i]) + 4.0f * (d[1][i] + d[3][i]) + 6.0f * d[2][i],
                      2.0f * (s[3][i] - s[1][i]) + (s[4][i] - s[0][i]))
        break;
    }
    if (clamp)
        for (i = 0; i < (ptrdiff_t)n; i++) {
            sx[i] = tbni_height_clamp_slope(sx[i]);
            sy[i] = tbni_height_clamp_slope(sy[i]);
        }
}

#undef SCALAR_SLOPES

static inline void normalise_slopes(float sx, float sy, float n[3])
{
    float inv = 1.0f / sqrtf((sx * sx + sy * sy) + 1.0f);
    n[0] = sx * inv;
    n[1] = sy * inv;
    n[2] = inv;
}

static inline void store_u16(unsigned char *out, uint32_t value)
{
    uint16_t v = (uint16_t)value;
    memcpy(out, &v, sizeof v);
}

size_t tbni_height_encode_scalar(tbn_format format, const float *sx, const float *sy, size_t n, int stream,
                                 unsigned char *out)
{
    size_t i;
    (void)stream;
    for (i = 0; i < n; i++) {
        float v[3];
        normalise_slopes(sx[i], sy[i], v);
        switch (format) {
        case TBN_FORMAT_RG8:
            out[2 * i] = (unsigned char)tbni_unorm_from_signed(v[0], 255.0f);
            out[2 * i + 1] = (unsigned char)tbni_unorm_from_signed(v[1], 255.0f);
            break;
        case TBN_FORMAT_RGB8:
            out[3 * i] = (unsigned char)tbni_unorm_from_signed(v[0], 255.0f);
            out[3 * i + 1] = (unsigned char)tbni_unorm_from_signed(v[1], 255.0f);
            out[3 * i + 2] = (unsigned char)tbni_unorm_from_signed(v[2], 255.0f);
            break;
        case TBN_FORMAT_RGBA8:
            out[4 * i] = (unsigned char)tbni_unorm_from_signed(v[0], 255.0f);
            out[4 * i + 1] = (unsigned char)tbni_unorm_from_signed(v[1], 255.0f);
            out[4 * i + 2] = (unsigned char)tbni_unorm_from_signed(v[2], 255.0f);
            out[4 * i + 3] = 255;
            break;
        case TBN_FORMAT_RG16:
            store_u16(out + 4 * i, tbni_unorm_from_signed(v[0], 65535.0f));
            store_u16(out + 4 * i + 2, tbni_unorm_from_signed(v[1], 65535.0f));
            break;
        case TBN_FORMAT_RGB16:
            store_u16(out + 6 * i, tbni_unorm_from_signed(v[0], 65535.0f));
            store_u16(out + 6 * i + 2, tbni_unorm_from_signed(v[1], 65535.0f));
            store_u16(out + 6 * i + 4, tbni_unorm_from_signed(v[2], 65535.0f));
            break;
        case TBN_FORMAT_RGBA16:
            store_u16(out + 8 * i, tbni_unorm_from_signed(v[0], 65535.0f));
            store_u16(out + 8 * i + 2, tbni_unorm_from_signed(v[1], 65535.0f));
            store_u16(out + 8 * i + 4, tbni_unorm_from_signed(v[2], 65535.0f));
            store_u16(out + 8 * i + 6, 65535u);
            break;
        default: /* TBN_FORMAT_RGB32F */
            memcpy(out + 12 * i, v, sizeof v);
            break;
        }
    }
    return n;
}

const tbni_height_kernels tbni_height_scalar = {
    tbni_height_load_scalar, tbni_height_rowprep_scalar, tbni_height_slopes_scalar, tbni_height_encode_scalar,
    NULL
};

/* ---- The driver ---- */

/* Fills one working row: columns [x0 - radius, x0 + n + radius) of input row
 * src_y, the ones past an edge brought back by wrap_u, then zeroed slack. */
static void load_working_row(const tbni_height_job *job, const tbni_height_kernels *kernels, unsigned radius,
                             uint32_t src_y, uint32_t x0, size_t n, float *buf)
{
    const unsigned char *row = job->src + (size_t)src_y * job->src_stride;
    int64_t lo = (int64_t)x0 - (int64_t)radius, hi = (int64_t)x0 + (int64_t)n + (int64_t)radius;
    int64_t a = lo < 0 ? 0 : lo, b = hi > (int64_t)job->width ? (int64_t)job->width : hi, c;
    size_t done = kernels->load(job->src_format, row, (size_t)a, (size_t)(b - a), buf + (a - lo));
    tbni_height_load_scalar(job->src_format, row, (size_t)a + done, (size_t)(b - a) - done, buf + (a - lo) + done);
    for (c = lo; c < a; c++)
        tbni_height_load_scalar(job->src_format, row, tbni_wrap_index(c, job->width, job->wrap_u), 1,
                                buf + (c - lo));
    for (c = b; c < hi; c++)
        tbni_height_load_scalar(job->src_format, row, tbni_wrap_index(c, job->width, job->wrap_u), 1,
                                buf + (c - lo));
    /* Zero what whole-vector reads past the row may touch (widest vector: 16). */
    memset(buf + (hi - lo), 0, 16 * sizeof(float));
}

/* The sliding window's storage: every slot holds one input row's d and s
 * over the strip. Sized for three slots of a full tile; the 5x5 filter's five
 * slots take narrower strips from the same space. Each d and s row starts
 * WINDOW_SKEW floats past the end of the one before: rows a multiple of
 * 4 KiB apart (a full tile is 4 KiB) make every load from the window wait
 * on the store just made into the bottom slot, which the processor cannot
 * tell apart from it by the address bits it compares first (4K aliasing).
 * 176 floats spreads the six rows of three slots evenly over 4 KiB. */
#define WINDOW_SKEW 176
#define WINDOW_FLOATS (2 * 3 * (TBNI_HEIGHT_TILE + WINDOW_SKEW))

static size_t strip_columns(unsigned slots)
{
    size_t columns = WINDOW_FLOATS / (2 * slots) - WINDOW_SKEW;
    columns -= columns % 16; /* whole vectors of every width */
    return columns < TBNI_HEIGHT_TILE ? columns : TBNI_HEIGHT_TILE;
}

/* Asks for the strip's part of input row src_y, which the next output row
 * loads: each row's first touch otherwise waits on memory at the start of
 * the row, where nothing else is in flight (7% of a 4096^2 R8 conversion). */
static void prefetch_row(const tbni_height_job *job, uint32_t src_y, uint32_t x0, size_t n)
{
    size_t bytes = tbni_format_bytes(job->src_format), end = n * bytes, at;
    const unsigned char *row = job->src + (size_t)src_y * job->src_stride + (size_t)x0 * bytes;
    for (at = 0; at < end; at += 64)
        TBNI_PREFETCH(row + at);
}

static void fill_slot(const tbni_height_job *job, const tbni_height_kernels *kernels, unsigned radius,
                      int64_t src_y, uint32_t x0, size_t n, float *row, float *d, float *s)
{
    load_working_row(job, kernels, radius, tbni_wrap_index(src_y, job->height, job->wrap_v), x0, n, row);
    kernels->rowprep(job->filter, row + radius, n, d, s);
}

void tbni_height_run(const tbni_height_job *job, const tbni_height_kernels *kernels, uint32_t row_begin,
                     uint32_t row_end)
{
    enum { SLOTS = 2 * TBNI_HEIGHT_MAX_RADIUS + 1 };
    float window[WINDOW_FLOATS];
    float row[TBNI_HEIGHT_ROW_FLOATS];
    float sx[TBNI_HEIGHT_TILE], sy[TBNI_HEIGHT_TILE];
    unsigned radius = tbni_height_radius(job->filter), last = 2 * radius, k;
    size_t pixel_bytes = tbni_format_bytes(job->dst_format), tile = strip_columns(last + 1), x0;
    uint32_t y;
    for (x0 = 0; x0 < job->width && row_begin < row_end; x0 += tile) {
        size_t n = job->width - x0 < tile ? job->width - x0 : tile;
        float *d[SLOTS], *s[SLOTS];
        /* The window's top rows; each output row then brings in its bottom one. */
        for (k = 0; k <= last; k++) {
            d[k] = window + 2 * k * (tile + WINDOW_SKEW);
            s[k] = d[k] + tile + WINDOW_SKEW;
        }
        for (k = 0; k < last; k++)
            fill_slot(job, kernels, radius, (int64_t)row_begin - (int64_t)radius + (int64_t)k, (uint32_t)x0, n,
                      row, d[k], s[k]);
        for (y = row_begin; y < row_end; y++) {
            unsigned char *out = job->dst + (size_t)y * job->dst_stride + x0 * pixel_bytes;
            int64_t bottom = (int64_t)y + (int64_t)radius;
            float *oldest_d, *oldest_s;
            load_working_row(job, kernels, radius, tbni_wrap_index(bottom, job->height, job->wrap_v),
                             (uint32_t)x0, n, row);
            prefetch_row(job, tbni_wrap_index(bottom + 1, job->height, job->wrap_v), (uint32_t)x0, n);
            size_t done;
            if (kernels->fused && kernels->fused(job->filter, job->dst_format, row + radius, d, s, n, job->kx,
                                                 job->ky, job->clamp, job->stream, out, &done)) {
                if (done < n) {
                    const float *dt[SLOTS], *st[SLOTS];
                    for (k = 0; k <= last; k++) {
                        dt[k] = d[k] + done;
                        st[k] = s[k] + done;
                    }
                    tbni_height_slopes_scalar(job->filter, dt, st, n - done, job->kx, job->ky, job->clamp, sx,
                                              sy);
                    tbni_height_encode_scalar(job->dst_format, sx, sy, n - done, 0, out + done * pixel_bytes);
                }
            } else {
                kernels->rowprep(job->filter, row + radius, n, d[last], s[last]);
                kernels->slopes(job->filter, (const float *const *)d, (const float *const *)s, n, job->kx,
                                job->ky, job->clamp, sx, sy);
                done = kernels->encode(job->dst_format, sx, sy, n, job->stream, out);
                tbni_height_encode_scalar(job->dst_format, sx + done, sy + done, n - done, 0,
                                          out + done * pixel_bytes);
            }
            /* Slide down one row: the oldest slot becomes the next bottom one. */
            oldest_d = d[0];
            oldest_s = s[0];
            for (k = 0; k < last; k++) {
                d[k] = d[k + 1];
                s[k] = s[k + 1];
            }
            d[last] = oldest_d;
            s[last] = oldest_s;
        }
    }
    if (job->stream)
        tbni_store_fence();
}

#undef WINDOW_FLOATS
#undef WINDOW_SKEW

/* ---- Validation and the entry points ---- */

void tbn_height_options_default(tbn_height_options *options)
{
    if (!options)
        return;
    options->strength = 1.0f;
    options->filter = TBN_FILTER_CENTRAL;
    options->wrap_u = TBN_WRAP_REPEAT;
    options->wrap_v = TBN_WRAP_REPEAT;
    options->green = TBN_GREEN_UP;
}

static tbn_status check_options(const tbn_height_options *options)
{
    if ((unsigned)options->filter > (unsigned)TBN_FILTER_SOBEL5 || !tbni_wrap_valid(options->wrap_u) ||
        !tbni_wrap_valid(options->wrap_v) || (unsigned)options->green > (unsigned)TBN_GREEN_DOWN ||
        !isfinite(options->strength))
        return TBN_E_RANGE;
    return TBN_OK;
}

/* -strength * normalisation / max, clamped into float range (an infinite
 * factor would turn a zero sum into NaN). */
static float slope_factor(const tbn_height_options *options, tbn_format height_format)
{
    double max = height_format == TBN_FORMAT_R8 ? 255.0 : height_format == TBN_FORMAT_R16 ? 65535.0 : 1.0;
    double k = -(double)options->strength * filter_normalisation(options->filter) / max;
    if (k > (double)FLT_MAX)
        k = (double)FLT_MAX;
    if (k < -(double)FLT_MAX)
        k = -(double)FLT_MAX;
    return (float)k;
}

static tbn_status check_height(const tbn_image *height, const tbn_height_options *options, size_t *stride)
{
    tbni_height_map map;
    tbn_status status = tbni_height_map_check(height, options->wrap_u, options->wrap_v, &map);
    if (status != TBN_OK)
        return status;
    *stride = map.row_stride;
    return check_options(options);
}

static bool spans_overlap(const tbn_image *a, size_t a_stride, const tbn_image *b, size_t b_stride)
{
    uintptr_t a0 = (uintptr_t)a->pixels, b0 = (uintptr_t)b->pixels;
    size_t a_span = (size_t)(a->height - 1) * a_stride + a->width * tbni_format_bytes(a->format);
    size_t b_span = (size_t)(b->height - 1) * b_stride + b->width * tbni_format_bytes(b->format);
    return a0 < b0 + b_span && b0 < a0 + a_span;
}

tbn_status tbni_height_source(const tbn_image *height, const tbn_height_options *options, tbni_height_job *job)
{
    size_t src_stride;
    tbn_status status = check_height(height, options, &src_stride);
    if (status != TBN_OK)
        return status;
    memset(job, 0, sizeof *job);
    job->src = (const unsigned char *)height->pixels;
    job->src_stride = src_stride;
    job->src_format = height->format;
    job->width = height->width;
    job->height = height->height;
    job->filter = options->filter;
    job->wrap_u = options->wrap_u;
    job->wrap_v = options->wrap_v;
    job->kx = slope_factor(options, height->format);
    job->ky = options->green == TBN_GREEN_DOWN ? job->kx : -job->kx;
    /* Integer sums stay below 2^22, so with |k| <= 2^30 no slope nears 2^60. */
    job->clamp = height->format == TBN_FORMAT_R32F || fabsf(job->kx) > 1073741824.0f;
    return TBN_OK;
}

tbn_status tbni_height_prepare(const tbn_image *height, const tbn_height_options *options,
                               const tbn_image *normal, tbni_height_job *job)
{
    tbn_height_options defaults;
    tbni_height_job j;
    size_t dst_stride;
    tbn_status status;
    if (!options) {
        tbn_height_options_default(&defaults);
        options = &defaults;
    }
    status = tbni_height_source(height, options, &j);
    if (status != TBN_OK)
        return status;
    status = tbni_image_check(normal, &dst_stride);
    if (status != TBN_OK)
        return status;
    if (tbni_is_height_format(normal->format))
        return TBN_E_FORMAT;
    if (height->width != normal->width || height->height != normal->height)
        return TBN_E_RANGE;
    if (spans_overlap(height, j.src_stride, normal, dst_stride))
        return TBN_E_RANGE;
    j.dst = (unsigned char *)normal->pixels;
    j.dst_stride = dst_stride;
    j.dst_format = normal->format;
    j.stream = (size_t)normal->height * dst_stride >= TBNI_HEIGHT_STREAM_BYTES;
    *job = j;
    return TBN_OK;
}

const tbni_height_kernels *tbni_height_kernels_at(tbni_level level)
{
    switch (tbni_level_have(level)) {
#if defined(TBNI_AVX512)
    case TBNI_LEVEL_AVX512: return &tbni_height_avx512;
#endif
#if defined(TBNI_AVX2)
    case TBNI_LEVEL_AVX2: return &tbni_height_avx2;
#endif
#if defined(TBNI_SSE2)
    case TBNI_LEVEL_SSE2: return &tbni_height_sse2;
#endif
    default: return &tbni_height_scalar;
    }
}

tbn_status tbn_height_to_normal_rows(const tbn_image *height, const tbn_height_options *options,
                                     tbn_image *normal, uint32_t row_begin, uint32_t row_end)
{
    tbni_height_job job;
    tbn_status status = tbni_height_prepare(height, options, normal, &job);
    if (status != TBN_OK)
        return status;
    if (row_begin > row_end || row_end > job.height)
        return TBN_E_RANGE;
    tbni_height_run(&job, tbni_height_kernels_at(TBNI_LEVEL_BEST), row_begin, row_end);
    return TBN_OK;
}

tbn_status tbn_height_to_normal(const tbn_image *height, const tbn_height_options *options, tbn_image *normal)
{
    tbni_height_job job;
    tbn_status status = tbni_height_prepare(height, options, normal, &job);
    if (status != TBN_OK)
        return status;
    tbni_height_run(&job, tbni_height_kernels_at(TBNI_LEVEL_BEST), 0, job.height);
    return TBN_OK;
}
