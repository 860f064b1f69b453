/*
 * Height maps as the library samples them (lib/sample.c): the checked map,
 * texel fetch, the axis taps of a texture coordinate and the bilinear blend,
 * shared by displacement, bump slopes and the height-to-normal conversion.
 */
#ifndef TBN_SAMPLE_H
#define TBN_SAMPLE_H

#include "internal.h"

/* Texel-space coordinates are clamped to this before floor and the cast to
 * int64_t: beyond it every double is an integer, and it leaves room for the
 * +1 of the second tap and for a filter's reach. */
#define TBNI_SAMPLE_COORD_LIMIT 1099511627776.0 /* 2^40 */

/* A checked height map, ready to sample. */
typedef struct tbni_height_map {
    const unsigned char *pixels;
    size_t row_stride;
    uint32_t width, height;
    tbn_format format;
    tbn_wrap wrap_u, wrap_v;
} tbni_height_map;

/* R8, R16 and R32F: the formats a height map may have. */
static inline bool tbni_is_height_format(tbn_format format)
{
    return format == TBN_FORMAT_R8 || format == TBN_FORMAT_R16 || format == TBN_FORMAT_R32F;
}

/* Checks image (tbni_image_check), a height format (TBN_E_FORMAT) and both
 * wraps (TBN_E_RANGE), and fills map. */
tbn_status tbni_height_map_check(const tbn_image *image, tbn_wrap wrap_u, tbn_wrap wrap_v,
                                 tbni_height_map *map);

/* The two taps of texel-space coordinate x (u size - 0.5) on an axis of size
 * texels, for any x: the first tap's index and the second's, wrapped, and the
 * second's weight in [0, 1). NaN reads as coordinate 0; x is clamped to
 * +-TBNI_SAMPLE_COORD_LIMIT. */
void tbni_sample_axis(double x, uint32_t size, tbn_wrap wrap, uint32_t *i0, uint32_t *i1, double *frac);

/* The bilinear blend of taps (x0, y0), (x1, y0), (x0, y1), (x1, y1). a + f (b -
 * a) gives a exactly at f = 0, so texel centres read back the stored value. */
static inline double tbni_sample_blend(const double tap[4], double fx, double fy)
{
    double top = tap[0] + fx * (tap[1] - tap[0]);
    double bottom = tap[2] + fx * (tap[3] - tap[2]);
    return top + fy * (bottom - top);
}

/* tbn_sample_bilinear on a checked map. */
double tbni_sample_bilinear(const tbni_height_map *map, float u, float v);

#endif /* TBN_SAMPLE_H */
