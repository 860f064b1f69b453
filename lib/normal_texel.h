/*
 * Normal-map texels as vectors, shared by every function that reads or
 * writes a normal map texel by texel (the normal-map spaces, mip levels,
 * blends): the library's colour convention, colour = 0.5 n + 0.5, read as
 * 2 c / max - 1; two-channel formats with z rebuilt; RGB32F as stored.
 * Include after internal.h.
 */
#ifndef TBN_NORMAL_TEXEL_H
#define TBN_NORMAL_TEXEL_H

/* The formats a tangent-space normal map may have: every format but the
 * one-channel ones. */
static inline bool tbni_is_normal_format(tbn_format f)
{
    switch (f) {
    case TBN_FORMAT_RG8: case TBN_FORMAT_RG16: case TBN_FORMAT_RGB8: case TBN_FORMAT_RGBA8:
    case TBN_FORMAT_RGB16: case TBN_FORMAT_RGBA16: case TBN_FORMAT_RGB32F:
        return true;
    default:
        return false;
    }
}

/* The formats of an object-space map: three components stored. */
static inline bool tbni_is_object_format(tbn_format f)
{
    return tbni_is_normal_format(f) && f != TBN_FORMAT_RG8 && f != TBN_FORMAT_RG16;
}

static inline uint32_t tbni_load_u16(const unsigned char *p)
{
    uint16_t v;
    memcpy(&v, p, sizeof v);
    return v;
}

static inline void tbni_store_u16(unsigned char *p, uint32_t value)
{
    uint16_t v = (uint16_t)value;
    memcpy(p, &v, sizeof v);
}

/* A texel as a vector: unorm channels through the library's 2 c / max - 1,
 * two-channel formats with z = sqrt(max(0, 1 - x^2 - y^2)) rebuilt, RGB32F
 * as stored. */
static inline void tbni_read_texel(const unsigned char *px, tbn_format f, double v[3])
{
    float raw[3];
    int k;
    switch (f) {
    case TBN_FORMAT_RG8: case TBN_FORMAT_RG16: {
        double r;
        if (f == TBN_FORMAT_RG8) {
            v[0] = (double)tbni_signed_from_unorm(px[0], 255.0f);
            v[1] = (double)tbni_signed_from_unorm(px[1], 255.0f);
        } else {
            v[0] = (double)tbni_signed_from_unorm(tbni_load_u16(px), 65535.0f);
            v[1] = (double)tbni_signed_from_unorm(tbni_load_u16(px + 2), 65535.0f);
        }
        r = 1.0 - v[0] * v[0] - v[1] * v[1];
        v[2] = r > 0.0 ? sqrt(r) : 0.0;
        return;
    }
    case TBN_FORMAT_RGB8: case TBN_FORMAT_RGBA8:
        for (k = 0; k < 3; k++)
            v[k] = (double)tbni_signed_from_unorm(px[k], 255.0f);
        return;
    case TBN_FORMAT_RGB16: case TBN_FORMAT_RGBA16:
        for (k = 0; k < 3; k++)
            v[k] = (double)tbni_signed_from_unorm(tbni_load_u16(px + 2 * k), 65535.0f);
        return;
    default: /* TBN_FORMAT_RGB32F */
        memcpy(raw, px, sizeof raw);
        tbni_widen3(raw, v);
        return;
    }
}

/* tbni_read_texel with the unorm channels decoded in double,
 * c (2 / max) - 1, and z rebuilt from those: what the mip levels and the
 * blends read, where the float decoding's error would show in RGB32F
 * outputs and in z near the horizon. */
static inline void tbni_read_texel_d(const unsigned char *px, tbn_format f, double v[3])
{
    int k;
    switch (f) {
    case TBN_FORMAT_RG8: case TBN_FORMAT_RG16: {
        double r;
        if (f == TBN_FORMAT_RG8) {
            v[0] = (double)px[0] * (2.0 / 255.0) - 1.0;
            v[1] = (double)px[1] * (2.0 / 255.0) - 1.0;
        } else {
            v[0] = (double)tbni_load_u16(px) * (2.0 / 65535.0) - 1.0;
            v[1] = (double)tbni_load_u16(px + 2) * (2.0 / 65535.0) - 1.0;
        }
        r = 1.0 - v[0] * v[0] - v[1] * v[1];
        v[2] = r > 0.0 ? sqrt(r) : 0.0;
        return;
    }
    case TBN_FORMAT_RGB8: case TBN_FORMAT_RGBA8:
        for (k = 0; k < 3; k++)
            v[k] = (double)px[k] * (2.0 / 255.0) - 1.0;
        return;
    case TBN_FORMAT_RGB16: case TBN_FORMAT_RGBA16:
        for (k = 0; k < 3; k++)
            v[k] = (double)tbni_load_u16(px + 2 * k) * (2.0 / 65535.0) - 1.0;
        return;
    default:
        tbni_read_texel(px, f, v);
        return;
    }
}

/* Writes a unit vector (components in [-1, 1]) as f stores it: unorm
 * round((0.5 v + 0.5) max) with halves up, opaque alpha, x and y only for the
 * two-channel formats, floats for RGB32F. */
static inline void tbni_write_texel(unsigned char *px, tbn_format f, const float v[3])
{
    int k;
    switch (f) {
    case TBN_FORMAT_RG8:
        px[0] = (unsigned char)tbni_unorm_from_signed(v[0], 255.0f);
        px[1] = (unsigned char)tbni_unorm_from_signed(v[1], 255.0f);
        return;
    case TBN_FORMAT_RG16:
        tbni_store_u16(px, tbni_unorm_from_signed(v[0], 65535.0f));
        tbni_store_u16(px + 2, tbni_unorm_from_signed(v[1], 65535.0f));
        return;
    case TBN_FORMAT_RGB8: case TBN_FORMAT_RGBA8:
        for (k = 0; k < 3; k++)
            px[k] = (unsigned char)tbni_unorm_from_signed(v[k], 255.0f);
        if (f == TBN_FORMAT_RGBA8)
            px[3] = 255;
        return;
    case TBN_FORMAT_RGB16: case TBN_FORMAT_RGBA16:
        for (k = 0; k < 3; k++)
            tbni_store_u16(px + 2 * k, tbni_unorm_from_signed(v[k], 65535.0f));
        if (f == TBN_FORMAT_RGBA16)
            tbni_store_u16(px + 6, 65535u);
        return;
    default: /* TBN_FORMAT_RGB32F */
        memcpy(px, v, 3 * sizeof(float));
        return;
    }
}

/* Whether the pixel spans of two checked images (resolved row strides)
 * share a byte. */
static inline bool tbni_images_overlap(const tbn_image *a, size_t a_stride, const tbn_image *b, size_t b_stride)
{
    uintptr_t a0 = (uintptr_t)a->pixels, b0 = (uintptr_t)b->pixels;
    size_t a_span = (size_t)(a->height - 1) * a_stride + a->width * tbni_format_bytes(a->format);
    size_t b_span = (size_t)(b->height - 1) * b_stride + b->width * tbni_format_bytes(b->format);
    return a0 < b0 + b_span && b0 < a0 + a_span;
}

#endif /* TBN_NORMAL_TEXEL_H */
