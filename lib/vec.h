/*
 * The small vector helpers every module shares: float and double dot
 * products, widening and narrowing, the cross product, a normalisation that
 * cannot overflow, and the fallback basis of Duff, Burgess, Christensen,
 * Hery, Kensler, Liani and Villemin, "Building an Orthonormal Basis,
 * Revisited" (JCGT 6(1), 2017), which has no loss of precision near n = -z.
 * The scalar references of the SIMD kernels use these, so each helper's order
 * of operations is part of what the kernels repeat; change none of them
 * without the kernels.
 */
#ifndef TBN_VEC_H
#define TBN_VEC_H

#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <string.h>

/* (a0 b0 + a1 b1) + a2 b2 */
static inline float tbni_dot3f(const float a[3], const float b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline double tbni_dot3d(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline double tbni_length3d(const double v[3])
{
    return sqrt(tbni_dot3d(v, v));
}

static inline void tbni_widen3(const float v[3], double out[3])
{
    out[0] = (double)v[0];
    out[1] = (double)v[1];
    out[2] = (double)v[2];
}

static inline void tbni_narrow3(const double v[3], float out[3])
{
    out[0] = (float)v[0];
    out[1] = (float)v[1];
    out[2] = (float)v[2];
}

/* a x b in double; out may alias a or b. */
static inline void tbni_cross3d(const double a[3], const double b[3], double out[3])
{
    double x = a[1] * b[2] - a[2] * b[1];
    double y = a[2] * b[0] - a[0] * b[2];
    double z = a[0] * b[1] - a[1] * b[0];
    out[0] = x;
    out[1] = y;
    out[2] = z;
}

/* Normalises v in place, scaling first so that no finite input overflows or
 * underflows. Returns false (v untouched) when v is zero or not finite. */
static inline bool tbni_normalize_d(double v[3])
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
    len = sqrt(tbni_dot3d(s, s));
    v[0] = s[0] / len;
    v[1] = s[1] / len;
    v[2] = s[2] / len;
    return true;
}

/* tbni_normalize_d with one square root and one division where |v|^2 is
 * safely inside double range (every vector of float-range components that is
 * not tiny), the scaled path elsewhere. */
static inline bool tbni_normalize_fast_d(double v[3])
{
    double l2 = tbni_dot3d(v, v);
    if (l2 > 1e-280 && l2 < 1e280) {
        double inv = 1.0 / sqrt(l2);
        v[0] *= inv;
        v[1] *= inv;
        v[2] *= inv;
        return true;
    }
    return tbni_normalize_d(v);
}

/* Duff et al.'s first basis vector: a unit vector orthogonal to the unit n,
 * from the sign of n.z (so it jumps where n.z changes sign, and nowhere
 * else). */
static inline void tbni_duff_tangent_d(const double n[3], double t[3])
{
    double sign = copysign(1.0, n[2]);
    double a = -1.0 / (sign + n[2]);
    double b = n[0] * n[1] * a;
    t[0] = 1.0 + sign * n[0] * n[0] * a;
    t[1] = sign * b;
    t[2] = -sign * n[0];
}

/* The same in float, with the sign taken from n.z's sign bit (-0 counts as
 * negative, as copysign has it). */
static inline void tbni_duff_tangent_f(const float n[3], float t[3])
{
    uint32_t bits;
    float s, a, b;
    memcpy(&bits, &n[2], sizeof bits);
    s = (bits & 0x80000000u) ? -1.0f : 1.0f;
    a = -1.0f / (s + n[2]);
    b = n[0] * n[1] * a;
    t[0] = 1.0f + s * (n[0] * n[0]) * a;
    t[1] = s * b;
    t[2] = -s * n[0];
}

#endif /* TBN_VEC_H */
