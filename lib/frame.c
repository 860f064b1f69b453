/*
 * Tangent frames and the TBN transform of vectors into tangent space and
 * back. The frame is Gram-Schmidt orthonormalisation of the tangent against
 * the normal, with the bitangent rebuilt as B = w (N x T) (the convention of
 * MikkTSpace and glTF). A tangent with no usable direction is replaced by
 * Duff et al.'s orthonormal basis (lib/vec.h), which removes the loss of
 * precision of Frisvad's 2012 method near n = -z.
 */
#include "frame_internal.h"

#include <float.h>

void tbni_frame_build(const float *normal, const float *tangent, double frame[9])
{
    float nf[3], tf[4];
    double n[3], t[3], t_len2, perp[3], d, w;
    bool tangent_ok;

    tbni_getf(nf, normal, 3);
    tbni_getf(tf, tangent, 4);
    tbni_widen3(nf, n);
    if (!tbni_normalize_d(n)) {
        n[0] = 0.0;
        n[1] = 0.0;
        n[2] = 1.0;
    }
    tbni_widen3(tf, t);
    tangent_ok = tbni_normalize_d(t);
    if (tangent_ok) {
        /* t is unit now, so the rejection test below is relative to |T|. */
        d = tbni_dot3d(n, t);
        perp[0] = t[0] - n[0] * d;
        perp[1] = t[1] - n[1] * d;
        perp[2] = t[2] - n[2] * d;
        t_len2 = tbni_dot3d(perp, perp);
        tangent_ok = t_len2 > (double)FLT_EPSILON * (double)FLT_EPSILON && tbni_normalize_d(perp);
        if (tangent_ok) {
            t[0] = perp[0];
            t[1] = perp[1];
            t[2] = perp[2];
        }
    }
    if (!tangent_ok)
        tbni_duff_tangent_d(n, t);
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
