/*
 * The bilinear height sampler: the LINEAR filter of the OpenGL specification
 * (section "Texture Minification"), texel centres at (i + 0.5) / size, the
 * 2x2 footprint around u size - 0.5 wrapped per axis before it is read.
 */
#include "sample.h"

tbn_status tbni_height_map_check(const tbn_image *image, tbn_wrap wrap_u, tbn_wrap wrap_v, tbni_height_map *map)
{
    size_t row_stride;
    tbn_status status = tbni_image_check(image, &row_stride);
    if (status != TBN_OK)
        return status;
    if (!tbni_is_height_format(image->format))
        return TBN_E_FORMAT;
    if (!tbni_wrap_valid(wrap_u) || !tbni_wrap_valid(wrap_v))
        return TBN_E_RANGE;
    map->pixels = (const unsigned char *)image->pixels;
    map->row_stride = row_stride;
    map->width = image->width;
    map->height = image->height;
    map->format = image->format;
    map->wrap_u = wrap_u;
    map->wrap_v = wrap_v;
    return TBN_OK;
}

/* The four taps (x0, y0), (x1, y0), (x0, y1), (x1, y1) as heights. One
 * switch for the four, so the format costs one predictable branch. */
static inline void fetch4(const tbni_height_map *map, uint32_t x0, uint32_t x1, uint32_t y0, uint32_t y1,
                          double tap[4])
{
    const unsigned char *r0 = map->pixels + (size_t)y0 * map->row_stride;
    const unsigned char *r1 = map->pixels + (size_t)y1 * map->row_stride;
    switch (map->format) {
    case TBN_FORMAT_R8:
        tap[0] = (double)r0[x0] * (1.0 / 255.0);
        tap[1] = (double)r0[x1] * (1.0 / 255.0);
        tap[2] = (double)r1[x0] * (1.0 / 255.0);
        tap[3] = (double)r1[x1] * (1.0 / 255.0);
        break;
    case TBN_FORMAT_R16: {
        uint16_t c[4];
        memcpy(&c[0], r0 + 2 * (size_t)x0, 2);
        memcpy(&c[1], r0 + 2 * (size_t)x1, 2);
        memcpy(&c[2], r1 + 2 * (size_t)x0, 2);
        memcpy(&c[3], r1 + 2 * (size_t)x1, 2);
        tap[0] = (double)c[0] * (1.0 / 65535.0);
        tap[1] = (double)c[1] * (1.0 / 65535.0);
        tap[2] = (double)c[2] * (1.0 / 65535.0);
        tap[3] = (double)c[3] * (1.0 / 65535.0);
        break;
    }
    default: {
        float f[4];
        memcpy(&f[0], r0 + 4 * (size_t)x0, 4);
        memcpy(&f[1], r0 + 4 * (size_t)x1, 4);
        memcpy(&f[2], r1 + 4 * (size_t)x0, 4);
        memcpy(&f[3], r1 + 4 * (size_t)x1, 4);
        tap[0] = (double)f[0];
        tap[1] = (double)f[1];
        tap[2] = (double)f[2];
        tap[3] = (double)f[3];
        break;
    }
    }
}

void tbni_sample_axis(double x, uint32_t size, tbn_wrap wrap, uint32_t *i0, uint32_t *i1, double *frac)
{
    double base;
    int64_t i;
    if (x != x)
        x = -0.5; /* coordinate 0 */
    if (x < -TBNI_SAMPLE_COORD_LIMIT)
        x = -TBNI_SAMPLE_COORD_LIMIT;
    else if (x > TBNI_SAMPLE_COORD_LIMIT)
        x = TBNI_SAMPLE_COORD_LIMIT;
    base = floor(x);
    i = (int64_t)base;
    *frac = x - base;
    *i0 = tbni_wrap_index(i, size, wrap);
    *i1 = tbni_wrap_index(i + 1, size, wrap);
}

static inline double sample(const tbni_height_map *map, float u, float v)
{
    double x = (double)u * (double)map->width - 0.5, y = (double)v * (double)map->height - 0.5;
    double fx, fy, tap[4];
    uint32_t x0, x1, y0, y1;
    /* Inside, where no tap needs wrapping (NaN fails too), truncation is
     * floor and both taps are in range. */
    if (x >= 0.0 && x < (double)map->width - 1.0 && y >= 0.0 && y < (double)map->height - 1.0) {
        x0 = (uint32_t)x;
        y0 = (uint32_t)y;
        fx = x - (double)x0;
        fy = y - (double)y0;
        x1 = x0 + 1;
        y1 = y0 + 1;
    } else {
        tbni_sample_axis(x, map->width, map->wrap_u, &x0, &x1, &fx);
        tbni_sample_axis(y, map->height, map->wrap_v, &y0, &y1, &fy);
    }
    fetch4(map, x0, x1, y0, y1, tap);
    return tbni_sample_blend(tap, fx, fy);
}

double tbni_sample_bilinear(const tbni_height_map *map, float u, float v)
{
    return sample(map, u, v);
}

float tbn_sample_bilinear(const tbn_image *image, float u, float v, tbn_wrap wrap_u, tbn_wrap wrap_v)
{
    tbni_height_map map;
    if (tbni_height_map_check(image, wrap_u, wrap_v, &map) != TBN_OK)
        return 0.0f;
    return (float)sample(&map, u, v);
}
