/*
 * Displacement along the normal, following Blender's Displace modifier
 * (normal direction): P' = P + strength (h - midlevel) N/|N|, the height map
 * read at each vertex's UV by the bilinear sampler of lib/sample.c, as in
 * R. L. Cook, "Shade Trees", SIGGRAPH 1984, where displacement maps were
 * introduced. The SIMD kernels are lib/displace_body.h.
 */
#include "displace_internal.h"

#include <float.h>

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
    displace(p, n, (float)tbni_sample_bilinear(map, uv[0], uv[1]), scale, midlevel, o);
    tbni_putf(out, o, 3);
}

static void displace_scalar(const tbni_mesh *m, const tbni_height_map *map, float scale, float midlevel,
                            float *out, size_t begin, size_t end)
{
    size_t i;
    for (i = begin; i < end; i++)
        displace_vertex(m, map, scale, midlevel, i, out + 3 * i);
}

typedef size_t (*displace_kernel)(const tbni_mesh *, const tbni_height_map *, float, float, float *, size_t,
                                  size_t, size_t *, size_t *);

/* The kernels address the map and seven vertex strides with int32 offsets,
 * and every lane reads two rows and two columns (R8: a window of four texels
 * a row), even the lanes they leave to the reference. */
static bool kernel_fits(const tbni_mesh *m, const tbni_height_map *map)
{
    size_t span;
    return m->positions_stride <= INT32_MAX / 16 && m->normals_stride <= INT32_MAX / 16 &&
           m->texcoords_stride <= INT32_MAX / 16 && tbni_size_mul(map->height, map->row_stride, &span) &&
           span <= INT32_MAX && map->width >= 2 && map->height >= 2 &&
           (map->format != TBN_FORMAT_R8 || map->width >= 4);
}

static displace_kernel displace_kernel_at(tbni_level level)
{
    switch (tbni_level_have(level)) {
#if defined(TBNI_AVX2)
    case TBNI_LEVEL_AVX512:
    case TBNI_LEVEL_AVX2: return tbni_displace_kernel_avx2;
#endif
#if defined(TBNI_SSE2)
    case TBNI_LEVEL_SSE2: return tbni_displace_kernel_sse2;
#endif
    default: return NULL;
    }
}

void tbni_displace_mesh_at(tbni_level level, const tbni_mesh *m, const tbni_height_map *map, float scale,
                           float midlevel, float *out, size_t begin, size_t end)
{
    const displace_kernel kernel = kernel_fits(m, map) ? displace_kernel_at(level) : NULL;
    while (kernel && begin < end) {
        size_t redo[TBNI_REDO_CAPACITY], redo_count = 0, r, stop;
        stop = kernel(m, map, scale, midlevel, out, begin, end, redo, &redo_count);
        for (r = 0; r < redo_count; r++)
            displace_vertex(m, map, scale, midlevel, redo[r], out + 3 * redo[r]);
        if (stop == begin)
            break; /* less than a vector left */
        begin = stop;
    }
    displace_scalar(m, map, scale, midlevel, out, begin, end);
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
    tbni_displace_mesh_at(TBNI_LEVEL_BEST, &m, &map, scale, midlevel, out_positions, 0, m.vertex_count);
    return TBN_OK;
}
