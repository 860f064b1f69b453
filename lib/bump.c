/*
 * Bump mapping: J. F. Blinn, "Simulation of Wrinkled Surfaces", SIGGRAPH
 * 1978. tbn_bump_perturb takes the perturbation in the tangent frame,
 * N' = N + bu T + bv B; tbn_bump_blinn takes the surface derivatives,
 * N' = N + D with D = (Fu (N x Pv) - Fv (N x Pu)) / |N|; tbn_height_bump reads
 * bu and bv off a height map with the filters of the height-to-normal
 * conversion, so that they match its texels exactly.
 */
#include "height_internal.h"
#include "sample.h"

/* The fallbacks of the bump functions: the perturbed vector, else base, else +Z. */
static void normalize_or(double v[3], double base[3], float *out)
{
    static const float up[3] = { 0.0f, 0.0f, 1.0f };
    float o[3];
    if (tbni_normalize_d(v)) {
        tbni_narrow3(v, o);
        tbni_putf(out, o, 3);
    } else if (tbni_normalize_d(base)) {
        tbni_narrow3(base, o);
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
    tbni_widen3(nf, nd);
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
    tbni_widen3(puf, u);
    tbni_widen3(pvf, v);
    tbni_cross3d(u, v, n);
    n_len = sqrt(tbni_dot3d(n, n));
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

/* The reference filter at one texel: the same working-row layout and the same
 * scalar kernel as the conversion, so the slopes match its texels exactly. */
static void texel_slopes(const tbni_height_job *job, uint32_t x, uint32_t y, float *bu, float *bv)
{
    enum { SPAN = 2 * TBNI_HEIGHT_MAX_RADIUS + 1 };
    float p[SPAN], ds[SPAN][2];
    const float *d[SPAN], *s[SPAN];
    unsigned radius = tbni_height_radius(job->filter), k, c;
    uint32_t col = tbni_wrap_index(x, job->width, job->wrap_u);
    uint32_t row_index = tbni_wrap_index(y, job->height, job->wrap_v);
    for (k = 0; k < 2 * radius + 1; k++) {
        int64_t src_y = (int64_t)row_index - (int64_t)radius + (int64_t)k;
        const unsigned char *row =
            job->src + (size_t)tbni_wrap_index(src_y, job->height, job->wrap_v) * job->src_stride;
        for (c = 0; c < 2 * radius + 1; c++) {
            int64_t src_x = (int64_t)col - (int64_t)radius + (int64_t)c;
            tbni_height_load_scalar(job->src_format, row, tbni_wrap_index(src_x, job->width, job->wrap_u), 1,
                                    &p[c]);
        }
        tbni_height_rowprep_scalar(job->filter, p + radius, 1, &ds[k][0], &ds[k][1]);
        d[k] = &ds[k][0];
        s[k] = &ds[k][1];
    }
    tbni_height_slopes_scalar(job->filter, d, s, 1, job->kx, job->kx, 1, bu, bv);
}

tbn_status tbn_height_bump(const tbn_image *height, const tbn_height_options *options, float u, float v,
                           float *bu, float *bv)
{
    tbn_height_options defaults;
    tbni_height_job job;
    tbn_status status;
    double fx, fy;
    uint32_t x[2], y[2];
    float b[2][2][2];
    int i, j;
    if (!options) {
        tbn_height_options_default(&defaults);
        options = &defaults;
    }
    if (!bu || !bv)
        return TBN_E_NULL;
    status = tbni_height_source(height, options, &job);
    if (status != TBN_OK)
        return status;
    if (!isfinite(u) || !isfinite(v))
        return TBN_E_RANGE;
    /* Slopes along +u and +v: the green convention is the normal map's, not
     * the bump's, and the clamp always applies. */
    job.ky = job.kx;
    job.clamp = 1;
    /* Texel centres sit at half-integers of u * width. The four texels'
     * slopes are blended as tbn_sample_bilinear blends heights. */
    tbni_sample_axis((double)u * (double)job.width - 0.5, job.width, job.wrap_u, &x[0], &x[1], &fx);
    tbni_sample_axis((double)v * (double)job.height - 0.5, job.height, job.wrap_v, &y[0], &y[1], &fy);
    for (j = 0; j < 2; j++)
        for (i = 0; i < 2; i++)
            texel_slopes(&job, x[i], y[j], &b[j][i][0], &b[j][i][1]);
    for (i = 0; i < 2; i++) {
        double tap[4];
        tap[0] = (double)b[0][0][i];
        tap[1] = (double)b[0][1][i];
        tap[2] = (double)b[1][0][i];
        tap[3] = (double)b[1][1][i];
        b[0][0][i] = (float)tbni_sample_blend(tap, fx, fy);
    }
    tbni_putf(bu, &b[0][0][0], 1);
    tbni_putf(bv, &b[0][0][1], 1);
    return TBN_OK;
}
