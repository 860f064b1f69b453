/*
 * Tangent frames, the TBN transform of light and view vectors, and bump
 * perturbation.
 *
 * - The frame is Gram-Schmidt orthonormalisation of the tangent against the
 *   normal, with the bitangent rebuilt as B = w (N x T) (the convention of
 *   MikkTSpace and glTF). A tangent with no usable direction is replaced by the
 *   branchless orthonormal basis of Duff, Burgess, Christensen, Hery, Kensler,
 *   Liani and Villemin, "Building an Orthonormal Basis, Revisited", JCGT 6(1),
 *   2017, which removes the loss of precision of Frisvad's 2012 method near
 *   n = -z.
 * - Bump mapping follows J. F. Blinn, "Simulation of Wrinkled Surfaces",
 *   SIGGRAPH 1978: N' = N + D with D = (Fu (N x Pv) - Fv (N x Pu)) / |N|.
 */
#include "frame_internal.h"

#include <float.h>

static const uint32_t no_indices[1] = { 0 };

tbn_status tbni_mesh_check_vertices(const tbn_mesh *mesh, unsigned needs, tbni_mesh *out)
{
    tbn_mesh vertices_only;
    if (!mesh)
        return TBN_E_NULL;
    /* An indexed mesh with no triangles: tbni_mesh_check then validates every
     * attribute over vertex_count and reads no index, whatever the caller's
     * indices and index_count hold, and accepts any vertex count. */
    tbn_status status;
    vertices_only = *mesh;
    vertices_only.indices = no_indices;
    vertices_only.index_count = 0;
    status = tbni_mesh_check(&vertices_only, needs, out);
    if (status == TBN_OK)
        out->indices = NULL; /* nothing may read no_indices */
    return status;
}

static double dot3d(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void widen3(const float v[3], double out[3])
{
    out[0] = (double)v[0];
    out[1] = (double)v[1];
    out[2] = (double)v[2];
}

static void narrow3(const double v[3], float out[3])
{
    out[0] = (float)v[0];
    out[1] = (float)v[1];
    out[2] = (float)v[2];
}

bool tbni_normalize_d(double v[3])
{
    double m = fmax(fabs(v[0]), fmax(fabs(v[1]), fabs(v[2])));
    double s[3], len;
    /* fmax drops NaN, so test every component, not only the maximum. */
    if (!(m > 0.0) || !isfinite(m) || isnan(v[0]) || isnan(v[1]) || isnan(v[2]))
        return false;
    /* Scaling by the largest component keeps the squares within range for
     * every finite double, including subnormals. */
    s[0] = v[0] / m;
    s[1] = v[1] / m;
    s[2] = v[2] / m;
    len = sqrt(dot3d(s, s));
    v[0] = s[0] / len;
    v[1] = s[1] / len;
    v[2] = s[2] / len;
    return true;
}

/* Duff et al. 2017: a unit vector orthogonal to the unit n, from the sign of
 * n.z (so it jumps where n.z changes sign, and nowhere else). */
static void duff_tangent(const double n[3], double t[3])
{
    double sign = copysign(1.0, n[2]);
    double a = -1.0 / (sign + n[2]);
    double b = n[0] * n[1] * a;
    t[0] = 1.0 + sign * n[0] * n[0] * a;
    t[1] = sign * b;
    t[2] = -sign * n[0];
}

void tbni_frame_build(const float *normal, const float *tangent, double frame[9])
{
    float nf[3], tf[4];
    double n[3], t[3], t_len2, perp[3], d, w;
    bool tangent_ok;

    tbni_getf(nf, normal, 3);
    tbni_getf(tf, tangent, 4);
    widen3(nf, n);
    if (!tbni_normalize_d(n)) {
        n[0] = 0.0;
        n[1] = 0.0;
        n[2] = 1.0;
    }
    widen3(tf, t);
    tangent_ok = tbni_normalize_d(t);
    if (tangent_ok) {
        /* t is unit now, so the rejection test below is relative to |T|. */
        d = dot3d(n, t);
        perp[0] = t[0] - n[0] * d;
        perp[1] = t[1] - n[1] * d;
        perp[2] = t[2] - n[2] * d;
        t_len2 = dot3d(perp, perp);
        tangent_ok = t_len2 > (double)FLT_EPSILON * (double)FLT_EPSILON && tbni_normalize_d(perp);
        if (tangent_ok) {
            t[0] = perp[0];
            t[1] = perp[1];
            t[2] = perp[2];
        }
    }
    if (!tangent_ok)
        duff_tangent(n, t);
    w = tf[3] < 0.0f ? -1.0 : 1.0;
    tbni_cross3d(n, t, frame + 3);
    frame[3] *= w;
    frame[4] *= w;
    frame[5] *= w;
    frame[0] = t[0];
    frame[1] = t[1];
    frame[2] = t[2];
    frame[6] = n[0];
    frame[7] = n[1];
    frame[8] = n[2];
}

/* The small-vector functions below read every input into locals before they
 * write, so an output may overlap any input in any way. */
void tbn_frame(const float normal[3], const float tangent[4], float frame[9])
{
    double f[9];
    float out[9];
    int k;
    tbni_frame_build(normal, tangent, f);
    for (k = 0; k < 9; k++)
        out[k] = (float)f[k];
    tbni_putf(frame, out, 9);
}

void tbn_to_tangent(const float frame[9], const float v[3], float out[3])
{
    float f[9], a[3], o[3];
    tbni_getf(f, frame, 9);
    tbni_getf(a, v, 3);
    o[0] = f[0] * a[0] + f[1] * a[1] + f[2] * a[2];
    o[1] = f[3] * a[0] + f[4] * a[1] + f[5] * a[2];
    o[2] = f[6] * a[0] + f[7] * a[1] + f[8] * a[2];
    tbni_putf(out, o, 3);
}

void tbn_from_tangent(const float frame[9], const float v[3], float out[3])
{
    float f[9], a[3], o[3];
    tbni_getf(f, frame, 9);
    tbni_getf(a, v, 3);
    o[0] = f[0] * a[0] + f[3] * a[1] + f[6] * a[2];
    o[1] = f[1] * a[0] + f[4] * a[1] + f[7] * a[2];
    o[2] = f[2] * a[0] + f[5] * a[1] + f[8] * a[2];
    tbni_putf(out, o, 3);
}

/* The fallbacks of the bump functions: the perturbed vector, else base, else +Z. */
static void normalize_or(double v[3], double base[3], float *out)
{
    static const float up[3] = { 0.0f, 0.0f, 1.0f };
    float o[3];
    if (tbni_normalize_d(v)) {
        narrow3(v, o);
        tbni_putf(out, o, 3);
    } else if (tbni_normalize_d(base)) {
        narrow3(base, o);
        tbni_putf(out, o, 3);
    } else {
        tbni_putf(out, up, 3);
    }
}

void tbn_bump_perturb(const float n[3], const float t[3], const float b[3], float bu, float bv, float out[3])
{
    float nf[3], tf[3], bf[3];
    double nd[3], v[3];
    int k;
    tbni_getf(nf, n, 3);
    tbni_getf(tf, t, 3);
    tbni_getf(bf, b, 3);
    widen3(nf, nd);
    for (k = 0; k < 3; k++)
        v[k] = nd[k] + (double)bu * (double)tf[k] + (double)bv * (double)bf[k];
    normalize_or(v, nd, out);
}

void tbn_bump_blinn(const float pu[3], const float pv[3], float fu, float fv, float out[3])
{
    static const float up[3] = { 0.0f, 0.0f, 1.0f };
    float puf[3], pvf[3];
    double u[3], v[3], n[3], n_len, n_x_pv[3], n_x_pu[3], perturbed[3];
    int k;
    tbni_getf(puf, pu, 3);
    tbni_getf(pvf, pv, 3);
    widen3(puf, u);
    widen3(pvf, v);
    tbni_cross3d(u, v, n);
    n_len = sqrt(dot3d(n, n));
    /* Squares of finite floats' products stay finite in double, so a zero or
     * non-finite n_len means a degenerate or non-finite surface. */
    if (!(n_len > 0.0) || !isfinite(n_len)) {
        tbni_putf(out, up, 3);
        return;
    }
    tbni_cross3d(n, v, n_x_pv);
    tbni_cross3d(n, u, n_x_pu);
    for (k = 0; k < 3; k++)
        perturbed[k] = n[k] + ((double)fu * n_x_pv[k] - (double)fv * n_x_pu[k]) / n_len;
    normalize_or(perturbed, n, out);
}

/* ---- Light and view vectors in tangent space ---- */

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
    widen3(light->xyz, l);
    if (light->point) {
        float p[3];
        tbni_load3(m->positions, m->positions_stride, i, p);
        l[0] -= (double)p[0];
        l[1] -= (double)p[1];
        l[2] -= (double)p[2];
    }
    v[0] = dot3d(frame, l);
    v[1] = dot3d(frame + 3, l);
    v[2] = dot3d(frame + 6, l);
    if (tbni_normalize_d(v)) {
        narrow3(v, o);
        tbni_putf(out + 3 * i, o, 3);
    } else {
        /* At the light, or a non-finite position. */
        tbni_putf(out + 3 * i, up, 3);
    }
}

void tbni_light_to_tangent_scalar(const tbni_mesh *m, const float *tangents, const tbni_light *light,
                                  float *out, size_t begin, size_t end)
{
    size_t i;
    for (i = begin; i < end; i++)
        light_vertex_reference(m, tangents, light, i, out);
}

/* Squared lengths in [TINY, HUGE] keep every float product below finite and
 * normal; outside, the vertex takes the double path. */
#define TBNI_LIGHT_TINY 1e-30f
#define TBNI_LIGHT_HUGE 1e30f
/* A tangent closer than about half a degree to the normal loses too much to
 * cancellation in float; the double path decides those. */
#define TBNI_LIGHT_PERP_MIN 1e-4f

void tbni_light_to_tangent_float(const tbni_mesh *m, const float *tangents, const tbni_light *light,
                                 float *out, size_t begin, size_t end)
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

#if defined(TBNI_SSE2)
#include <emmintrin.h>

/* SSE2 versions of the AVX2 helpers of frame_internal.h: 4 lanes, no FMA, no
 * gather (other strides load lane by lane). */
static inline __m128 rsqrt_nr_sse2(__m128 a)
{
    __m128 r = _mm_rsqrt_ps(a);
    __m128 half_arr = _mm_mul_ps(_mm_mul_ps(_mm_mul_ps(a, _mm_set1_ps(0.5f)), r), r);
    return _mm_mul_ps(r, _mm_sub_ps(_mm_set1_ps(1.5f), half_arr));
}

static inline __m128 dot_sse2(__m128 ax, __m128 ay, __m128 az, __m128 bx, __m128 by, __m128 bz)
{
    return _mm_add_ps(_mm_add_ps(_mm_mul_ps(ax, bx), _mm_mul_ps(ay, by)), _mm_mul_ps(az, bz));
}

static inline void load3_sse2(const unsigned char *base, size_t stride, int unused, __m128 *x, __m128 *y,
                              __m128 *z)
{
    (void)unused;
    if (stride == 12) {
        const float *f = (const float *)(const void *)base;
        __m128 m0 = _mm_loadu_ps(f), m1 = _mm_loadu_ps(f + 4), m2 = _mm_loadu_ps(f + 8);
        __m128 xy = _mm_shuffle_ps(m1, m2, _MM_SHUFFLE(2, 1, 3, 2));
        __m128 yz = _mm_shuffle_ps(m0, m1, _MM_SHUFFLE(1, 0, 2, 1));
        *x = _mm_shuffle_ps(m0, xy, _MM_SHUFFLE(2, 0, 3, 0));
        *y = _mm_shuffle_ps(yz, xy, _MM_SHUFFLE(3, 1, 2, 0));
        *z = _mm_shuffle_ps(yz, m2, _MM_SHUFFLE(3, 0, 3, 1));
    } else {
        float v[4][3];
        int k;
        for (k = 0; k < 4; k++)
            tbni_load3(base, stride, (size_t)k, v[k]);
        *x = _mm_setr_ps(v[0][0], v[1][0], v[2][0], v[3][0]);
        *y = _mm_setr_ps(v[0][1], v[1][1], v[2][1], v[3][1]);
        *z = _mm_setr_ps(v[0][2], v[1][2], v[2][2], v[3][2]);
    }
}

static inline void store3_sse2(float *out, __m128 x, __m128 y, __m128 z)
{
    __m128 rxy = _mm_shuffle_ps(x, y, _MM_SHUFFLE(2, 0, 2, 0));
    __m128 ryz = _mm_shuffle_ps(y, z, _MM_SHUFFLE(3, 1, 3, 1));
    __m128 rzx = _mm_shuffle_ps(z, x, _MM_SHUFFLE(3, 1, 2, 0));
    _mm_storeu_ps(out, _mm_shuffle_ps(rxy, rzx, _MM_SHUFFLE(2, 0, 2, 0)));
    _mm_storeu_ps(out + 4, _mm_shuffle_ps(ryz, rxy, _MM_SHUFFLE(3, 1, 2, 0)));
    _mm_storeu_ps(out + 8, _mm_shuffle_ps(rzx, ryz, _MM_SHUFFLE(3, 1, 3, 1)));
}

static inline void load_tangents_sse2(const float *t, __m128 *x, __m128 *y, __m128 *z, __m128 *w)
{
    __m128 t0 = _mm_loadu_ps(t), t1 = _mm_loadu_ps(t + 4), t2 = _mm_loadu_ps(t + 8), t3 = _mm_loadu_ps(t + 12);
    __m128 u0 = _mm_unpacklo_ps(t0, t1), u1 = _mm_unpacklo_ps(t2, t3);
    __m128 u2 = _mm_unpackhi_ps(t0, t1), u3 = _mm_unpackhi_ps(t2, t3);
    *x = _mm_movelh_ps(u0, u1);
    *y = _mm_movehl_ps(u1, u0);
    *z = _mm_movelh_ps(u2, u3);
    *w = _mm_movehl_ps(u3, u2);
}

#define KERNEL light_sse2
#define KERNEL_ATTR
#define VW 4
#define VF __m128
#define VO int
#define VSET1 _mm_set1_ps
#define VSUB _mm_sub_ps
#define VMUL _mm_mul_ps
#define VMAX _mm_max_ps
#define VAND _mm_and_ps
#define VXOR _mm_xor_ps
#define VCMPGE _mm_cmpge_ps
#define VCMPLE _mm_cmple_ps
#define VCMPLT _mm_cmplt_ps
#define VMOVEMASK _mm_movemask_ps
#define VFNMADD(a, b, c) _mm_sub_ps(c, _mm_mul_ps(a, b))
#define VFMSUB(a, b, c) _mm_sub_ps(_mm_mul_ps(a, b), c)
#define VDOT dot_sse2
#define VRSQRT_NR rsqrt_nr_sse2
#define VOFFSETS(stride) 0
#define VLOAD3 load3_sse2
#define VLOAD_TANGENTS load_tangents_sse2
#define VSTORE3 store3_sse2
#include "frame_light_kernel.h"
#undef KERNEL
#undef KERNEL_ATTR
#undef VW
#undef VF
#undef VO
#undef VSET1
#undef VSUB
#undef VMUL
#undef VMAX
#undef VAND
#undef VXOR
#undef VCMPGE
#undef VCMPLE
#undef VCMPLT
#undef VMOVEMASK
#undef VFNMADD
#undef VFMSUB
#undef VDOT
#undef VRSQRT_NR
#undef VOFFSETS
#undef VLOAD3
#undef VLOAD_TANGENTS
#undef VSTORE3

size_t tbni_light_to_tangent_sse2(const tbni_mesh *m, const float *tangents, const tbni_light *light,
                                  float *out, size_t begin, size_t end)
{
    return light_sse2(m, tangents, light, out, begin, end);
}
#endif

#if defined(TBNI_AVX2)
/* Eight tangents: a 4 x 4 transpose in each half. */
__attribute__((target("avx2,fma"))) static inline void load_tangents_avx2(const float *t, __m256 *x, __m256 *y,
                                                                         __m256 *z, __m256 *w)
{
    __m256 t0 = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(t)), _mm_loadu_ps(t + 16), 1);
    __m256 t1 = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(t + 4)), _mm_loadu_ps(t + 20), 1);
    __m256 t2 = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(t + 8)), _mm_loadu_ps(t + 24), 1);
    __m256 t3 = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(t + 12)), _mm_loadu_ps(t + 28), 1);
    __m256 u0 = _mm256_unpacklo_ps(t0, t1), u1 = _mm256_unpacklo_ps(t2, t3);
    __m256 u2 = _mm256_unpackhi_ps(t0, t1), u3 = _mm256_unpackhi_ps(t2, t3);
    *x = _mm256_shuffle_ps(u0, u1, _MM_SHUFFLE(1, 0, 1, 0));
    *y = _mm256_shuffle_ps(u0, u1, _MM_SHUFFLE(3, 2, 3, 2));
    *z = _mm256_shuffle_ps(u2, u3, _MM_SHUFFLE(1, 0, 1, 0));
    *w = _mm256_shuffle_ps(u2, u3, _MM_SHUFFLE(3, 2, 3, 2));
}

/* Gather offsets of the eight lanes, stride bytes apart. */
__attribute__((target("avx2,fma"))) static inline __m256i lane_offsets_avx2(size_t stride)
{
    return _mm256_mullo_epi32(_mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7), _mm256_set1_epi32((int)stride));
}

__attribute__((target("avx2,fma"))) static inline __m256 cmpge_avx2(__m256 a, __m256 b)
{
    return _mm256_cmp_ps(a, b, _CMP_GE_OQ);
}

__attribute__((target("avx2,fma"))) static inline __m256 cmple_avx2(__m256 a, __m256 b)
{
    return _mm256_cmp_ps(a, b, _CMP_LE_OQ);
}

__attribute__((target("avx2,fma"))) static inline __m256 cmplt_avx2(__m256 a, __m256 b)
{
    return _mm256_cmp_ps(a, b, _CMP_LT_OQ);
}

#define KERNEL light_avx2
#define KERNEL_ATTR __attribute__((target("avx2,fma")))
#define VW 8
#define VF __m256
#define VO __m256i
#define VSET1 _mm256_set1_ps
#define VSUB _mm256_sub_ps
#define VMUL _mm256_mul_ps
#define VMAX _mm256_max_ps
#define VAND _mm256_and_ps
#define VXOR _mm256_xor_ps
#define VCMPGE cmpge_avx2
#define VCMPLE cmple_avx2
#define VCMPLT cmplt_avx2
#define VMOVEMASK _mm256_movemask_ps
#define VFNMADD _mm256_fnmadd_ps
#define VFMSUB _mm256_fmsub_ps
#define VDOT tbni_dot_avx2
#define VRSQRT_NR tbni_rsqrt_nr_avx2
#define VOFFSETS lane_offsets_avx2
#define VLOAD3 tbni_load3_avx2
#define VLOAD_TANGENTS load_tangents_avx2
#define VSTORE3 tbni_store3_avx2
#include "frame_light_kernel.h"

size_t tbni_light_to_tangent_avx2(const tbni_mesh *m, const float *tangents, const tbni_light *light,
                                  float *out, size_t begin, size_t end)
{
    if (!tbni_have_avx2() || m->normals_stride > INT32_MAX / 8 ||
        (light->point && m->positions_stride > INT32_MAX / 8))
        return begin;
    return light_avx2(m, tangents, light, out, begin, end);
}
#endif

void tbni_light_to_tangent_fast(const tbni_mesh *m, const float *tangents, const tbni_light *light,
                                float *out, size_t begin, size_t end)
{
#if defined(TBNI_AVX2)
    begin = tbni_light_to_tangent_avx2(m, tangents, light, out, begin, end);
#endif
#if defined(TBNI_SSE2)
    begin = tbni_light_to_tangent_sse2(m, tangents, light, out, begin, end);
#endif
    tbni_light_to_tangent_float(m, tangents, light, out, begin, end);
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
    widen3(light, l);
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
        narrow3(l, resolved.xyz);
    }
    tbni_light_to_tangent_fast(&m, tangents, &resolved, out, 0, m.vertex_count);
    return TBN_OK;
}
