/*
 * Light and view vectors in tangent space: each vertex's frame (Gram-Schmidt
 * of the tangent against the normal, B = w (N x T), as tbn_frame builds it)
 * applied to the direction toward the light. The reference works in double
 * through tbni_frame_build; the float path and the SIMD kernels
 * (lib/light_body.h) take the vertices whose inputs keep float exact enough,
 * and hand the rest to the reference.
 */
#include "light_internal.h"

#include <float.h>

/* One vertex in double precision, through tbni_frame_build: the reference
 * that the float fast path falls back on whenever its inputs leave the range
 * where float is exact enough. */
static void light_vertex_reference(const tbni_mesh *m, const float *tangents, const tbni_light *light,
                                   size_t i, float *out)
{
    static const float up[3] = { 0.0f, 0.0f, 1.0f };
    float n[3], o[3];
    double frame[9], l[3], v[3];
    tbni_load3(m->normals, m->normals_stride, i, n);
    tbni_frame_build(n, tangents + 4 * i, frame);
    tbni_widen3(light->xyz, l);
    if (light->point) {
        float p[3];
        tbni_load3(m->positions, m->positions_stride, i, p);
        l[0] -= (double)p[0];
        l[1] -= (double)p[1];
        l[2] -= (double)p[2];
    }
    v[0] = tbni_dot3d(frame, l);
    v[1] = tbni_dot3d(frame + 3, l);
    v[2] = tbni_dot3d(frame + 6, l);
    if (tbni_normalize_d(v)) {
        tbni_narrow3(v, o);
        tbni_putf(out + 3 * i, o, 3);
    } else {
        /* At the light, or a non-finite position. */
        tbni_putf(out + 3 * i, up, 3);
    }
}

void tbni_light_to_tangent_reference(const tbni_mesh *m, const float *tangents, const tbni_light *light,
                                     float *out, size_t begin, size_t end)
{
    size_t i;
    for (i = begin; i < end; i++)
        light_vertex_reference(m, tangents, light, i, out);
}

static void light_float(const tbni_mesh *m, const float *tangents, const tbni_light *light, float *out,
                        size_t begin, size_t end)
{
    size_t i;
    for (i = begin; i < end; i++) {
        float n[3], t[4], l[3], o[3], nn, tt, inv, d, pp, x, y, z, bx, by, bz, vv;
        tbni_load3(m->normals, m->normals_stride, i, n);
        tbni_getf(t, tangents + 4 * i, 4);
        if (light->point) {
            float p[3];
            tbni_load3(m->positions, m->positions_stride, i, p);
            l[0] = light->xyz[0] - p[0];
            l[1] = light->xyz[1] - p[1];
            l[2] = light->xyz[2] - p[2];
        } else {
            l[0] = light->xyz[0];
            l[1] = light->xyz[1];
            l[2] = light->xyz[2];
        }
        nn = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
        tt = t[0] * t[0] + t[1] * t[1] + t[2] * t[2];
        /* Written so that NaN fails the test. */
        if (!(nn >= TBNI_LIGHT_TINY && nn <= TBNI_LIGHT_HUGE && tt >= TBNI_LIGHT_TINY && tt <= TBNI_LIGHT_HUGE)) {
            light_vertex_reference(m, tangents, light, i, out);
            continue;
        }
        inv = 1.0f / sqrtf(nn);
        n[0] *= inv;
        n[1] *= inv;
        n[2] *= inv;
        d = n[0] * t[0] + n[1] * t[1] + n[2] * t[2];
        t[0] -= n[0] * d;
        t[1] -= n[1] * d;
        t[2] -= n[2] * d;
        pp = t[0] * t[0] + t[1] * t[1] + t[2] * t[2];
        if (!(pp >= TBNI_LIGHT_PERP_MIN * tt)) {
            light_vertex_reference(m, tangents, light, i, out);
            continue;
        }
        inv = 1.0f / sqrtf(pp);
        t[0] *= inv;
        t[1] *= inv;
        t[2] *= inv;
        bx = n[1] * t[2] - n[2] * t[1];
        by = n[2] * t[0] - n[0] * t[2];
        bz = n[0] * t[1] - n[1] * t[0];
        x = t[0] * l[0] + t[1] * l[1] + t[2] * l[2];
        y = bx * l[0] + by * l[1] + bz * l[2];
        if (t[3] < 0.0f)
            y = -y;
        z = n[0] * l[0] + n[1] * l[1] + n[2] * l[2];
        vv = x * x + y * y + z * z;
        if (!(vv >= TBNI_LIGHT_TINY && vv <= TBNI_LIGHT_HUGE)) {
            light_vertex_reference(m, tangents, light, i, out);
            continue;
        }
        inv = 1.0f / sqrtf(vv);
        o[0] = x * inv;
        o[1] = y * inv;
        o[2] = z * inv;
        tbni_putf(out + 3 * i, o, 3);
    }
}

typedef size_t (*light_kernel)(const tbni_mesh *, const float *, const tbni_light *, float *, size_t, size_t,
                               size_t *, size_t *);

static light_kernel light_kernel_at(tbni_level level)
{
    switch (tbni_level_have(level)) {
#if defined(TBNI_AVX2)
    case TBNI_LEVEL_AVX512:
    case TBNI_LEVEL_AVX2: return tbni_light_kernel_avx2;
#endif
#if defined(TBNI_SSE2)
    case TBNI_LEVEL_SSE2: return tbni_light_kernel_sse2;
#endif
    default: return NULL;
    }
}

void tbni_light_to_tangent_at(tbni_level level, const tbni_mesh *m, const float *tangents, const tbni_light *light,
                              float *out, size_t begin, size_t end)
{
    const light_kernel kernel = light_kernel_at(level);
    while (kernel && begin < end) {
        size_t redo[TBNI_REDO_CAPACITY], redo_count = 0, r, stop;
        stop = kernel(m, tangents, light, out, begin, end, redo, &redo_count);
        for (r = 0; r < redo_count; r++)
            light_vertex_reference(m, tangents, light, redo[r], out);
        if (stop == begin)
            break; /* less than a vector left */
        begin = stop;
    }
    light_float(m, tangents, light, out, begin, end);
}

tbn_status tbn_light_to_tangent(const tbn_mesh *mesh, const float *tangents, const float light_in[4], float *out)
{
    tbni_mesh m;
    tbni_light resolved;
    tbn_status status;
    float light[4];
    double l[3];

    if (!mesh || !tangents || !light_in || !out)
        return TBN_E_NULL;
    tbni_getf(light, light_in, 4);
    if (!isfinite(light[0]) || !isfinite(light[1]) || !isfinite(light[2]) || !isfinite(light[3]))
        return TBN_E_RANGE;
    resolved.point = light[3] != 0.0f;
    status = tbni_mesh_check_vertices(mesh, TBNI_NEED_NORMALS | (resolved.point ? TBNI_NEED_POSITIONS : 0u), &m);
    if (status != TBN_OK)
        return status;
    if (tbni_check_array(tangents, m.vertex_count, 0, 4 * sizeof(float)) != TBN_OK ||
        tbni_check_array(out, m.vertex_count, 0, 3 * sizeof(float)) != TBN_OK)
        return TBN_E_RANGE;
    tbni_widen3(light, l);
    if (resolved.point) {
        double w = (double)light[3];
        int k;
        for (k = 0; k < 3; k++) {
            double c = l[k] / w;
            if (!(fabs(c) <= (double)FLT_MAX))
                return TBN_E_RANGE;
            resolved.xyz[k] = (float)c;
        }
    } else {
        /* A unit direction keeps the fast path's squares in range. */
        if (!tbni_normalize_d(l))
            return TBN_E_DEGENERATE;
        tbni_narrow3(l, resolved.xyz);
    }
    tbni_light_to_tangent_at(TBNI_LEVEL_BEST, &m, tangents, &resolved, out, 0, m.vertex_count);
    return TBN_OK;
}
