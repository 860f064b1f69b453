/*
 * Normal-map mip levels: tbn_normal_mip, its validation, the scalar
 * reference (an exact box filter by overlap, accumulated in double) and the
 * dispatch of the even 2 x 2 RGBA8 kernels (lib/mip_body.h).
 */
#include "mip_internal.h"
#include "normal_texel.h"

#include <float.h>

/* The input texels under output texel o of an axis of n texels halved to
 * on: input texel i covers [i on, (i + 1) on) and output texel o covers
 * [o n, (o + 1) n) in units of 1 / on of a texel; each weight is their
 * overlap divided by g = gcd(n, on), so that the weights of an even axis are
 * 1 and 1, and those of every output texel add up to n / g. At most three
 * taps: n / on < 3. */
typedef struct axis_taps {
    uint32_t first;
    unsigned count;
    double w[3];
} axis_taps;

static uint32_t gcd32(uint32_t a, uint32_t b)
{
    while (b) {
        uint32_t t = a % b;
        a = b;
        b = t;
    }
    return a;
}

static void axis_footprint(uint32_t o, uint32_t n, uint32_t on, uint32_t g, axis_taps *t)
{
    uint64_t lo = (uint64_t)o * n, hi = lo + n;
    uint64_t i = lo / on, last = (hi - 1) / on;
    t->first = (uint32_t)i;
    t->count = 0;
    for (; i <= last; i++) {
        uint64_t a = i * on, b = a + on;
        uint64_t overlap = (b < hi ? b : hi) - (a > lo ? a : lo);
        t->w[t->count++] = (double)(overlap / g);
    }
}

static double unorm_max(tbn_format f)
{
    switch (f) {
    case TBN_FORMAT_RG8: case TBN_FORMAT_RGB8: case TBN_FORMAT_RGBA8: return 255.0;
    case TBN_FORMAT_RG16: case TBN_FORMAT_RGB16: case TBN_FORMAT_RGBA16: return 65535.0;
    default: return 0.0; /* RGB32F: not unorm */
    }
}

typedef struct mip_job {
    const unsigned char *src;
    unsigned char *dst, *len;
    size_t src_stride, dst_stride, len_stride, src_bytes, dst_bytes, len_bytes;
    tbn_format src_format, dst_format, len_format;
    uint32_t w, h, ow, oh, gx, gy;
    double tx, ty; /* the weight sums of an output texel along each axis */
    bool even8;    /* 8-bit codes, both sizes even: length and direction in float */
} mip_job;

/* The codes (unorm) or values (RGB32F) of one texel, weighted, into acc. A
 * two-channel texel adds its rebuilt z; an RGB32F texel with a NaN or
 * infinite component adds nothing. */
static inline void accumulate(const mip_job *job, const unsigned char *px, double wxy, double acc[3])
{
    switch (job->src_format) {
    case TBN_FORMAT_RG8: case TBN_FORMAT_RG16: {
        double v[3];
        bool eight = job->src_format == TBN_FORMAT_RG8;
        tbni_read_texel_d(px, job->src_format, v);
        acc[0] += wxy * (double)(eight ? px[0] : tbni_load_u16(px));
        acc[1] += wxy * (double)(eight ? px[1] : tbni_load_u16(px + 2));
        acc[2] += wxy * v[2];
        return;
    }
    case TBN_FORMAT_RGB8: case TBN_FORMAT_RGBA8:
        acc[0] += wxy * (double)px[0];
        acc[1] += wxy * (double)px[1];
        acc[2] += wxy * (double)px[2];
        return;
    case TBN_FORMAT_RGB16: case TBN_FORMAT_RGBA16:
        acc[0] += wxy * (double)tbni_load_u16(px);
        acc[1] += wxy * (double)tbni_load_u16(px + 2);
        acc[2] += wxy * (double)tbni_load_u16(px + 4);
        return;
    default: { /* TBN_FORMAT_RGB32F */
        float f[3];
        memcpy(f, px, sizeof f);
        if (!tbni_isfinite3(f))
            return;
        acc[0] += wxy * (double)f[0];
        acc[1] += wxy * (double)f[1];
        acc[2] += wxy * (double)f[2];
        return;
    }
    }
}

static void write_length(const mip_job *job, unsigned char *px, double len)
{
    double max, v;
    uint32_t c;
    if (job->len_format == TBN_FORMAT_R32F) {
        float f = (float)len;
        memcpy(px, &f, sizeof f);
        return;
    }
    max = job->len_format == TBN_FORMAT_R8 ? 255.0 : 65535.0;
    v = (len < 1.0 ? len : 1.0) * max;
    c = (uint32_t)v;
    c += (uint32_t)(v - (double)c >= 0.5);
    if (job->len_format == TBN_FORMAT_R8)
        px[0] = (unsigned char)c;
    else
        tbni_store_u16(px, c);
}

/* The 2 x 2 footprint of 8-bit codes, whose sums acc are exact integers:
 * in float, m = acc q - 1, l2 = (x x + y y) + z z, n = m (1 / sqrt(l2)), or
 * +Z with length 0 where l2 is 0. The kernels repeat these operations. */
static double direction8(const double acc[3], float n[3])
{
    float m[3], l2, len, inv;
    int k;
    for (k = 0; k < 3; k++)
        m[k] = (float)acc[k] * TBNI_MIP_Q8F - 1.0f;
    l2 = m[0] * m[0] + m[1] * m[1] + m[2] * m[2];
    if (!(l2 > 0.0f)) {
        n[0] = 0.0f;
        n[1] = 0.0f;
        n[2] = 1.0f;
        return 0.0;
    }
    len = sqrtf(l2);
    inv = 1.0f / len;
    for (k = 0; k < 3; k++)
        n[k] = m[k] * inv;
    return (double)len;
}

/* Every other case, in double: m = acc q - 1 for unorm channels (q > 0)
 * and acc / T for RGB32F and a rebuilt z, l2 = (x x + y y) + z z,
 * n = m (1 / sqrt(l2)) rounded to float, or +Z with length 0 where l2 is 0. */
static double direction_d(const double acc[3], double q, double total, bool rebuilt_z, float n[3])
{
    double m[3], l2, len, inv;
    if (q > 0.0) {
        m[0] = acc[0] * q - 1.0;
        m[1] = acc[1] * q - 1.0;
        m[2] = rebuilt_z ? acc[2] / total : acc[2] * q - 1.0;
    } else {
        m[0] = acc[0] / total;
        m[1] = acc[1] / total;
        m[2] = acc[2] / total;
    }
    l2 = tbni_dot3d(m, m);
    if (!(l2 > 0.0)) {
        n[0] = 0.0f;
        n[1] = 0.0f;
        n[2] = 1.0f;
        return 0.0;
    }
    if (l2 > DBL_MAX) {
        /* Beyond double range only from huge RGB32F values: scale first. */
        double s[3] = { m[0] * 0x1p-600, m[1] * 0x1p-600, m[2] * 0x1p-600 };
        len = tbni_length3d(s) * 0x1p600;
        tbni_normalize_d(m);
        tbni_narrow3(m, n);
        return len;
    }
    len = sqrt(l2);
    inv = 1.0 / len;
    n[0] = (float)(m[0] * inv);
    n[1] = (float)(m[1] * inv);
    n[2] = (float)(m[2] * inv);
    return len;
}

/* Output texels [x0, x1) of row oy: the weighted sums acc over the
 * footprint, then the direction by direction8 or direction_d, with
 * q = 2 / (max T) and T = tx ty the weight sum. */
static void mip_reference(const mip_job *job, uint32_t oy, const axis_taps *ty, uint32_t x0, uint32_t x1)
{
    double total = job->tx * job->ty, max = unorm_max(job->src_format);
    double q = max > 0.0 ? 2.0 / (max * total) : 0.0;
    bool rebuilt_z = job->src_format == TBN_FORMAT_RG8 || job->src_format == TBN_FORMAT_RG16;
    uint32_t ox;
    for (ox = x0; ox < x1; ox++) {
        axis_taps tx;
        double acc[3] = { 0.0, 0.0, 0.0 }, len;
        float n[3];
        unsigned a, b;
        axis_footprint(ox, job->w, job->ow, job->gx, &tx);
        for (b = 0; b < ty->count; b++) {
            const unsigned char *row = job->src + (size_t)(ty->first + b) * job->src_stride;
            for (a = 0; a < tx.count; a++)
                accumulate(job, row + (size_t)(tx.first + a) * job->src_bytes, ty->w[b] * tx.w[a], acc);
        }
        len = job->even8 ? direction8(acc, n) : direction_d(acc, max > 0.0 ? q : 0.0, total, rebuilt_z, n);
        tbni_write_texel(job->dst + (size_t)oy * job->dst_stride + (size_t)ox * job->dst_bytes, job->dst_format,
                         n);
        if (job->len)
            write_length(job, job->len + (size_t)oy * job->len_stride + (size_t)ox * job->len_bytes, len);
    }
}

typedef size_t (*mip_kernel)(const unsigned char *, const unsigned char *, size_t, unsigned char *);

static mip_kernel kernel_at(tbni_level level)
{
    switch (tbni_level_have(level)) {
#if defined(TBNI_AVX512)
    case TBNI_LEVEL_AVX512: return tbni_mip_rgba8_kernel_avx512;
#endif
#if defined(TBNI_AVX2)
    case TBNI_LEVEL_AVX2: return tbni_mip_rgba8_kernel_avx2;
#endif
#if defined(TBNI_SSE2)
    case TBNI_LEVEL_SSE2: return tbni_mip_rgba8_kernel_sse2;
#endif
    default: return NULL;
    }
}

static bool is_length_format(tbn_format f)
{
    return f == TBN_FORMAT_R8 || f == TBN_FORMAT_R16 || f == TBN_FORMAT_R32F;
}

tbn_status tbni_normal_mip_at(tbni_level level, const tbn_image *in, tbn_image *out, tbn_image *lengths)
{
    mip_job job;
    tbn_status status;
    mip_kernel kernel = NULL;
    uint32_t oy;
    if ((status = tbni_image_check(in, &job.src_stride)) != TBN_OK)
        return status;
    if ((status = tbni_image_check(out, &job.dst_stride)) != TBN_OK)
        return status;
    if (!tbni_is_normal_format(in->format) || !tbni_is_normal_format(out->format))
        return TBN_E_FORMAT;
    job.w = in->width;
    job.h = in->height;
    job.ow = job.w > 1 ? job.w / 2 : 1;
    job.oh = job.h > 1 ? job.h / 2 : 1;
    if (out->width != job.ow || out->height != job.oh)
        return TBN_E_RANGE;
    if (tbni_images_overlap(in, job.src_stride, out, job.dst_stride))
        return TBN_E_RANGE;
    job.len = NULL;
    job.len_stride = 0;
    job.len_bytes = 0;
    job.len_format = TBN_FORMAT_R32F;
    if (lengths) {
        if ((status = tbni_image_check(lengths, &job.len_stride)) != TBN_OK)
            return status;
        if (!is_length_format(lengths->format))
            return TBN_E_FORMAT;
        if (lengths->width != job.ow || lengths->height != job.oh)
            return TBN_E_RANGE;
        if (tbni_images_overlap(in, job.src_stride, lengths, job.len_stride) ||
            tbni_images_overlap(out, job.dst_stride, lengths, job.len_stride))
            return TBN_E_RANGE;
        job.len = (unsigned char *)lengths->pixels;
        job.len_format = lengths->format;
        job.len_bytes = tbni_format_bytes(lengths->format);
    }
    job.src = (const unsigned char *)in->pixels;
    job.dst = (unsigned char *)out->pixels;
    job.src_format = in->format;
    job.dst_format = out->format;
    job.src_bytes = tbni_format_bytes(in->format);
    job.dst_bytes = tbni_format_bytes(out->format);
    job.gx = gcd32(job.w, job.ow);
    job.gy = gcd32(job.h, job.oh);
    job.tx = (double)(job.w / job.gx);
    job.ty = (double)(job.h / job.gy);
    job.even8 = (in->format == TBN_FORMAT_RGB8 || in->format == TBN_FORMAT_RGBA8) && job.w == 2 * job.ow &&
                job.h == 2 * job.oh;
    if (in->format == TBN_FORMAT_RGBA8 && out->format == TBN_FORMAT_RGBA8 && !lengths && job.w == 2 * job.ow &&
        job.h == 2 * job.oh)
        kernel = kernel_at(level);
    for (oy = 0; oy < job.oh; oy++) {
        axis_taps ty;
        size_t done = 0;
        axis_footprint(oy, job.h, job.oh, job.gy, &ty);
        if (kernel) {
            const unsigned char *row0 = job.src + (size_t)ty.first * job.src_stride;
            done = kernel(row0, row0 + job.src_stride, job.ow, job.dst + (size_t)oy * job.dst_stride);
        }
        mip_reference(&job, oy, &ty, (uint32_t)done, job.ow);
    }
    return TBN_OK;
}

tbn_status tbn_normal_mip(const tbn_image *in, tbn_image *out, tbn_image *lengths)
{
    return tbni_normal_mip_at(TBNI_LEVEL_BEST, in, out, lengths);
}
