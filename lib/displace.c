/*
 * Displacement along the normal and the bilinear height sampler it reads.
 *
 * - Displacement follows Blender's Displace modifier (normal direction):
 *   P' = P + strength (h - midlevel) N/|N|, the texture read at each vertex's
 *   UV, as in R. L. Cook, "Shade Trees", SIGGRAPH 1984, where displacement
 *   maps were introduced.
 * - The sampler is the bilinear filter of the OpenGL specification (section
 *   "Texture Minification", LINEAR): texel centres at (i + 0.5) / size, the
 *   2x2 footprint around u size - 0.5 wrapped per axis before it is read.
 */
#include "frame_internal.h"

#include <float.h>

/* Coordinates are clamped to this many texels before floor and the cast to
 * int64_t: beyond it every double is an integer, and it leaves room for the
 * +1 of the second tap. */
#define TBNI_COORD_LIMIT 1099511627776.0 /* 2^40 */

tbn_status tbni_height_map_check(const tbn_image *image, tbn_wrap wrap_u, tbn_wrap wrap_v, tbni_height_map *map)
{
    size_t row_stride;
    tbn_status status = tbni_image_check(image, &row_stride);
    if (status != TBN_OK)
        return status;
    if (image->format != TBN_FORMAT_R8 && image->format != TBN_FORMAT_R16 && image->format != TBN_FORMAT_R32F)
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

/* Texel-space position x of a coordinate on an axis of size texels,
 * anywhere: the index of the first tap, wrapped, and the weight of the
 * second. */
static void axis_taps(double x, uint32_t size, tbn_wrap wrap, uint32_t *i0, uint32_t *i1, double *frac)
{
    double base;
    int64_t i;
    if (x != x)
        x = -0.5; /* coordinate 0 */
    if (x < -TBNI_COORD_LIMIT)
        x = -TBNI_COORD_LIMIT;
    else if (x > TBNI_COORD_LIMIT)
        x = TBNI_COORD_LIMIT;
    base = floor(x);
    i = (int64_t)base;
    *frac = x - base;
    *i0 = tbni_wrap_index(i, size, wrap);
    *i1 = tbni_wrap_index(i + 1, size, wrap);
}

static inline double sample(const tbni_height_map *map, float u, float v)
{
    double x = (double)u * (double)map->width - 0.5, y = (double)v * (double)map->height - 0.5;
    double fx, fy, tap[4], top, bottom;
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
        axis_taps(x, map->width, map->wrap_u, &x0, &x1, &fx);
        axis_taps(y, map->height, map->wrap_v, &y0, &y1, &fy);
    }
    fetch4(map, x0, x1, y0, y1, tap);
    /* a + f (b - a) returns a exactly at f = 0, so texel centres read back
     * the stored value. */
    top = tap[0] + fx * (tap[1] - tap[0]);
    bottom = tap[2] + fx * (tap[3] - tap[2]);
    return top + fy * (bottom - top);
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

/* In double precision, for the inputs the float path cannot take. */
static void displace_double(const float p[3], const float n[3], double h, double scale, double midlevel,
                            float out[3])
{
    double d = scale * (h - midlevel), nd[3];
    nd[0] = (double)n[0];
    nd[1] = (double)n[1];
    nd[2] = (double)n[2];
    if (!isfinite(d) || !tbni_normalize_d(nd)) {
        out[0] = p[0];
        out[1] = p[1];
        out[2] = p[2];
        return;
    }
    out[0] = (float)((double)p[0] + d * nd[0]);
    out[1] = (float)((double)p[1] + d * nd[1]);
    out[2] = (float)((double)p[2] + d * nd[2]);
}

/* Squared normal lengths in [1e-30, 1e30] and offsets up to 1e20 keep every
 * float product finite and normal. p, n and out are locals: the callers copy
 * the caller's arrays in and out, which makes any overlap and any alignment
 * safe. */
static inline void displace(const float p[3], const float n[3], float h, float scale, float midlevel, float out[3])
{
    float d = scale * (h - midlevel), nn = n[0] * n[0] + n[1] * n[1] + n[2] * n[2], k;
    if (!(nn >= 1e-30f && nn <= 1e30f && fabsf(d) <= 1e20f)) {
        displace_double(p, n, (double)h, (double)scale, (double)midlevel, out);
        return;
    }
    k = d / sqrtf(nn);
    out[0] = p[0] + k * n[0];
    out[1] = p[1] + k * n[1];
    out[2] = p[2] + k * n[2];
}

void tbn_displace(const float p[3], const float n[3], float h, float scale, float midlevel, float out[3])
{
    float pl[3], nl[3], o[3];
    tbni_getf(pl, p, 3);
    tbni_getf(nl, n, 3);
    displace(pl, nl, h, scale, midlevel, o);
    tbni_putf(out, o, 3);
}

static inline void displace_vertex(const tbni_mesh *m, const tbni_height_map *map, float scale, float midlevel,
                                   size_t i, float *out)
{
    float p[3], n[3], uv[2], o[3];
    tbni_load3(m->positions, m->positions_stride, i, p);
    tbni_load3(m->normals, m->normals_stride, i, n);
    tbni_load2(m->texcoords, m->texcoords_stride, i, uv);
    /* p is read in full before out is written, so out may be positions. The
     * height is rounded to float as tbn_sample_bilinear returns it, so each
     * vertex is exactly tbn_displace of that sample. */
    displace(p, n, (float)sample(map, uv[0], uv[1]), scale, midlevel, o);
    tbni_putf(out, o, 3);
}

void tbni_displace_mesh_scalar(const tbni_mesh *m, const tbni_height_map *map, float scale, float midlevel,
                               float *out, size_t begin, size_t end)
{
    size_t i;
    for (i = begin; i < end; i++)
        displace_vertex(m, map, scale, midlevel, i, out + 3 * i);
}

#if defined(TBNI_AVX2)
/* One axis of eight coordinates: x = c size - 0.5 in double (exact, as in the
 * scalar sampler), its floor as int32 and its fraction as float. Returns the
 * lanes whose taps need no wrapping as a bit mask; the others get index and
 * weight 0, so that every gather stays inside the image, and are redone by
 * the scalar code. */
__attribute__((target("avx2,fma"))) static inline int axis_avx2(__m256 c, uint32_t size, __m256i *i0,
                                                                __m256 *frac)
{
    const __m256d s = _mm256_set1_pd((double)size), half = _mm256_set1_pd(0.5);
    const __m256d zero = _mm256_setzero_pd(), last = _mm256_set1_pd((double)size - 1.0);
    __m256d lo = _mm256_sub_pd(_mm256_mul_pd(_mm256_cvtps_pd(_mm256_castps256_ps128(c)), s), half);
    __m256d hi = _mm256_sub_pd(_mm256_mul_pd(_mm256_cvtps_pd(_mm256_extractf128_ps(c, 1)), s), half);
    __m256d in_lo = _mm256_and_pd(_mm256_cmp_pd(lo, zero, _CMP_GE_OQ), _mm256_cmp_pd(lo, last, _CMP_LT_OQ));
    __m256d in_hi = _mm256_and_pd(_mm256_cmp_pd(hi, zero, _CMP_GE_OQ), _mm256_cmp_pd(hi, last, _CMP_LT_OQ));
    __m256d f_lo, f_hi;
    lo = _mm256_and_pd(lo, in_lo);
    hi = _mm256_and_pd(hi, in_hi);
    f_lo = _mm256_floor_pd(lo);
    f_hi = _mm256_floor_pd(hi);
    *i0 = _mm256_set_m128i(_mm256_cvttpd_epi32(f_hi), _mm256_cvttpd_epi32(f_lo));
    *frac = _mm256_set_m128(_mm256_cvtpd_ps(_mm256_sub_pd(hi, f_hi)), _mm256_cvtpd_ps(_mm256_sub_pd(lo, f_lo)));
    return _mm256_movemask_pd(in_lo) | (_mm256_movemask_pd(in_hi) << 4);
}

/* Eight vertices a step. The four taps are gathered: two floats a row for
 * R32F, one 32-bit word holding both texels of a row for R16, and for R8 the
 * word of the four bytes at min(x0, width - 4), shifted, so that no read
 * leaves the row. The blend is in float (taps and weights rounded to float). */
__attribute__((target("avx2,fma"))) static size_t displace_avx2(const tbni_mesh *m, const tbni_height_map *map,
                                                                float scale, float midlevel, float *out,
                                                                size_t begin, size_t end)
{
    const __m256i lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    const __m256i p_off = _mm256_mullo_epi32(lanes, _mm256_set1_epi32((int)m->positions_stride));
    const __m256i n_off = _mm256_mullo_epi32(lanes, _mm256_set1_epi32((int)m->normals_stride));
    const __m256i uv_off = _mm256_mullo_epi32(lanes, _mm256_set1_epi32((int)m->texcoords_stride));
    const __m256i row = _mm256_set1_epi32((int)map->row_stride);
    const __m256i r8_last = _mm256_set1_epi32((int)map->width - 4);
    const __m256 vscale = _mm256_set1_ps(scale), vmid = _mm256_set1_ps(midlevel);
    const __m256 nn_min = _mm256_set1_ps(1e-30f), nn_max = _mm256_set1_ps(1e30f), d_max = _mm256_set1_ps(1e20f);
    const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff));
    const int *pixels = (const int *)(const void *)map->pixels;
    const tbn_format format = map->format;
    size_t i = begin;
    for (; i + 8 <= end; i += 8) {
        __m256 px, py, pz, nx, ny, nz, u, v, fx, fy, t00, t10, t01, t11, top, bottom, h, d, nn, k, ok;
        __m256i x0, y0, off0, off1;
        int inside, bad, lane;
        tbni_load3_avx2(m->positions + i * m->positions_stride, m->positions_stride, p_off, &px, &py, &pz);
        tbni_load3_avx2(m->normals + i * m->normals_stride, m->normals_stride, n_off, &nx, &ny, &nz);
        if (m->texcoords_stride == 8) {
            const float *f = (const float *)(const void *)(m->texcoords + i * 8);
            __m256 a = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(f)), _mm_loadu_ps(f + 8), 1);
            __m256 b = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(f + 4)), _mm_loadu_ps(f + 12), 1);
            u = _mm256_shuffle_ps(a, b, _MM_SHUFFLE(2, 0, 2, 0));
            v = _mm256_shuffle_ps(a, b, _MM_SHUFFLE(3, 1, 3, 1));
        } else {
            const float *f = (const float *)(const void *)(m->texcoords + i * m->texcoords_stride);
            u = _mm256_i32gather_ps(f, uv_off, 1);
            v = _mm256_i32gather_ps(f + 1, uv_off, 1);
        }
        inside = axis_avx2(u, map->width, &x0, &fx) & axis_avx2(v, map->height, &y0, &fy);
        off0 = _mm256_mullo_epi32(y0, row);
        if (format == TBN_FORMAT_R32F) {
            off0 = _mm256_add_epi32(off0, _mm256_slli_epi32(x0, 2));
            off1 = _mm256_add_epi32(off0, row);
            t00 = _mm256_i32gather_ps((const float *)(const void *)pixels, off0, 1);
            t10 = _mm256_i32gather_ps((const float *)(const void *)pixels + 1, off0, 1);
            t01 = _mm256_i32gather_ps((const float *)(const void *)pixels, off1, 1);
            t11 = _mm256_i32gather_ps((const float *)(const void *)pixels + 1, off1, 1);
        } else if (format == TBN_FORMAT_R16) {
            const __m256 unit = _mm256_set1_ps(1.0f / 65535.0f);
            const __m256i low = _mm256_set1_epi32(0xffff);
            __m256i g0, g1;
            off0 = _mm256_add_epi32(off0, _mm256_slli_epi32(x0, 1));
            off1 = _mm256_add_epi32(off0, row);
            g0 = _mm256_i32gather_epi32(pixels, off0, 1);
            g1 = _mm256_i32gather_epi32(pixels, off1, 1);
            t00 = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_and_si256(g0, low)), unit);
            t10 = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_srli_epi32(g0, 16)), unit);
            t01 = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_and_si256(g1, low)), unit);
            t11 = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_srli_epi32(g1, 16)), unit);
        } else {
            const __m256 unit = _mm256_set1_ps(1.0f / 255.0f);
            const __m256i low = _mm256_set1_epi32(0xff);
            __m256i start = _mm256_min_epi32(x0, r8_last);
            __m256i shift = _mm256_slli_epi32(_mm256_sub_epi32(x0, start), 3), g0, g1;
            off0 = _mm256_add_epi32(off0, start);
            off1 = _mm256_add_epi32(off0, row);
            g0 = _mm256_srlv_epi32(_mm256_i32gather_epi32(pixels, off0, 1), shift);
            g1 = _mm256_srlv_epi32(_mm256_i32gather_epi32(pixels, off1, 1), shift);
            t00 = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_and_si256(g0, low)), unit);
            t10 = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_and_si256(_mm256_srli_epi32(g0, 8), low)), unit);
            t01 = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_and_si256(g1, low)), unit);
            t11 = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_and_si256(_mm256_srli_epi32(g1, 8), low)), unit);
        }
        top = _mm256_fmadd_ps(fx, _mm256_sub_ps(t10, t00), t00);
        bottom = _mm256_fmadd_ps(fx, _mm256_sub_ps(t11, t01), t01);
        h = _mm256_fmadd_ps(fy, _mm256_sub_ps(bottom, top), top);
        d = _mm256_mul_ps(vscale, _mm256_sub_ps(h, vmid));
        nn = tbni_dot_avx2(nx, ny, nz, nx, ny, nz);
        ok = _mm256_and_ps(_mm256_cmp_ps(nn, nn_min, _CMP_GE_OQ), _mm256_cmp_ps(nn, nn_max, _CMP_LE_OQ));
        ok = _mm256_and_ps(ok, _mm256_cmp_ps(_mm256_and_ps(d, abs_mask), d_max, _CMP_LE_OQ));
        k = _mm256_div_ps(d, _mm256_sqrt_ps(nn));
        px = _mm256_add_ps(px, _mm256_mul_ps(k, nx));
        py = _mm256_add_ps(py, _mm256_mul_ps(k, ny));
        pz = _mm256_add_ps(pz, _mm256_mul_ps(k, nz));
        /* The lanes the kernel cannot do are done by the scalar code before
         * the store, while their positions are unchanged (out may be the
         * positions themselves). */
        bad = ~(_mm256_movemask_ps(ok) & inside) & 0xff;
        if (bad) {
            float fix[8][3];
            int todo = bad;
            while (todo) {
                lane = __builtin_ctz((unsigned)todo);
                todo &= todo - 1;
                displace_vertex(m, map, scale, midlevel, i + (size_t)lane, fix[lane]);
            }
            tbni_store3_avx2(out + 3 * i, px, py, pz);
            while (bad) {
                lane = __builtin_ctz((unsigned)bad);
                bad &= bad - 1;
                memcpy(out + 3 * (i + (size_t)lane), fix[lane], sizeof fix[lane]);
            }
        } else {
            tbni_store3_avx2(out + 3 * i, px, py, pz);
        }
    }
    return i;
}
#endif

void tbni_displace_mesh_fast(const tbni_mesh *m, const tbni_height_map *map, float scale, float midlevel,
                             float *out, size_t begin, size_t end)
{
#if defined(TBNI_AVX2)
    size_t span;
    /* Gather offsets are int32: the image and seven vertex strides must fit.
     * Every lane reads two rows and two columns, even the lanes redone by
     * the scalar code, so the map needs both; the R8 window needs four
     * texels a row. */
    if (tbni_have_avx2() && m->positions_stride <= INT32_MAX / 8 && m->normals_stride <= INT32_MAX / 8 &&
        m->texcoords_stride <= INT32_MAX / 8 && tbni_size_mul(map->height, map->row_stride, &span) &&
        span <= INT32_MAX && map->width >= 2 && map->height >= 2 &&
        (map->format != TBN_FORMAT_R8 || map->width >= 4))
        begin = displace_avx2(m, map, scale, midlevel, out, begin, end);
#endif
    tbni_displace_mesh_scalar(m, map, scale, midlevel, out, begin, end);
}

tbn_status tbn_displace_mesh(const tbn_mesh *mesh, const tbn_image *height, float scale, float midlevel,
                             tbn_wrap wrap_u, tbn_wrap wrap_v, float *out_positions)
{
    tbni_mesh m;
    tbni_height_map map;
    tbn_status status;

    if (!mesh || !height || !out_positions)
        return TBN_E_NULL;
    status = tbni_mesh_check_vertices(mesh, TBNI_NEED_POSITIONS | TBNI_NEED_NORMALS | TBNI_NEED_TEXCOORDS, &m);
    if (status != TBN_OK)
        return status;
    status = tbni_height_map_check(height, wrap_u, wrap_v, &map);
    if (status != TBN_OK)
        return status;
    if (!isfinite(scale) || !isfinite(midlevel))
        return TBN_E_RANGE;
    if (tbni_check_array(out_positions, m.vertex_count, 0, 3 * sizeof(float)) != TBN_OK)
        return TBN_E_RANGE;
    tbni_displace_mesh_fast(&m, &map, scale, midlevel, out_positions, 0, m.vertex_count);
    return TBN_OK;
}
