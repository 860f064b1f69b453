/* tbn_height_to_normal, tbn_height_to_normal_rows and tbn_height_bump: ramps,
 * waves and edges derived by hand, an independent double-precision oracle,
 * DirectXTex's documented formula, bands, and the SIMD kernels against the
 * scalar reference. */
#include <config.h>

#include <float.h>

#include "testutil.h"
#include "height_internal.h"

static const tbn_filter all_filters[] = { TBN_FILTER_CENTRAL, TBN_FILTER_FORWARD, TBN_FILTER_SOBEL,
                                          TBN_FILTER_SCHARR, TBN_FILTER_PREWITT, TBN_FILTER_SOBEL5 };
enum { FILTER_COUNT = 6 };
static const tbn_format output_formats[] = { TBN_FORMAT_RG8, TBN_FORMAT_RG16, TBN_FORMAT_RGB8, TBN_FORMAT_RGBA8,
                                             TBN_FORMAT_RGB16, TBN_FORMAT_RGBA16, TBN_FORMAT_RGB32F };
enum { OUTPUT_COUNT = 7 };

static size_t format_bytes(tbn_format f)
{
    switch (f) {
    case TBN_FORMAT_R8: return 1;
    case TBN_FORMAT_R16: return 2;
    case TBN_FORMAT_R32F: return 4;
    case TBN_FORMAT_RG8: return 2;
    case TBN_FORMAT_RG16: return 4;
    case TBN_FORMAT_RGB8: return 3;
    case TBN_FORMAT_RGBA8: return 4;
    case TBN_FORMAT_RGB16: return 6;
    case TBN_FORMAT_RGBA16: return 8;
    case TBN_FORMAT_RGB32F: return 12;
    }
    return 0;
}

static int format_channels(tbn_format f)
{
    switch (f) {
    case TBN_FORMAT_RG8: case TBN_FORMAT_RG16: return 2;
    case TBN_FORMAT_RGB8: case TBN_FORMAT_RGB16: case TBN_FORMAT_RGB32F: return 3;
    case TBN_FORMAT_RGBA8: case TBN_FORMAT_RGBA16: return 4;
    default: return 1;
    }
}

static int format_is16(tbn_format f)
{
    return f == TBN_FORMAT_R16 || f == TBN_FORMAT_RG16 || f == TBN_FORMAT_RGB16 || f == TBN_FORMAT_RGBA16;
}

/* A guarded, packed (or padded by pad bytes a row) image. */
static tbn_image make_image(tbn_format f, uint32_t w, uint32_t h, size_t pad)
{
    tbn_image img;
    img.width = w;
    img.height = h;
    img.format = f;
    img.row_stride = pad ? w * format_bytes(f) + pad : 0;
    img.pixels = guard_alloc((size_t)h * (w * format_bytes(f) + pad));
    return img;
}

static size_t image_size(const tbn_image *img)
{
    size_t row = img->width * format_bytes(img->format);
    return (size_t)img->height * (img->row_stride ? img->row_stride : row);
}

static unsigned char *texel(const tbn_image *img, uint32_t x, uint32_t y)
{
    size_t row = img->width * format_bytes(img->format);
    return (unsigned char *)img->pixels + (size_t)y * (img->row_stride ? img->row_stride : row) +
           (size_t)x * format_bytes(img->format);
}

static void free_image(tbn_image *img)
{
    guard_free((unsigned char *)img->pixels);
}

static void set_height(tbn_image *img, uint32_t x, uint32_t y, double value)
{
    unsigned char *p = texel(img, x, y);
    if (img->format == TBN_FORMAT_R8) {
        *p = (unsigned char)value;
    } else if (img->format == TBN_FORMAT_R16) {
        uint16_t v = (uint16_t)value;
        memcpy(p, &v, 2);
    } else {
        float v = (float)value;
        memcpy(p, &v, 4);
    }
}

/* A height as the documentation says it is read: value / max, or as given. */
static double get_height(const tbn_image *img, uint32_t x, uint32_t y)
{
    const unsigned char *p = texel(img, x, y);
    if (img->format == TBN_FORMAT_R8)
        return *p / 255.0;
    if (img->format == TBN_FORMAT_R16) {
        uint16_t v;
        memcpy(&v, p, 2);
        return v / 65535.0;
    } else {
        float v;
        memcpy(&v, p, 4);
        return isfinite(v) ? (double)v : 0.0;
    }
}

static void fill_random(tbn_image *img, uint64_t *rng)
{
    uint32_t x, y;
    for (y = 0; y < img->height; y++)
        for (x = 0; x < img->width; x++) {
            double r = test_rand_unit(rng);
            if (img->format == TBN_FORMAT_R8)
                set_height(img, x, y, floor(r * 256));
            else if (img->format == TBN_FORMAT_R16)
                set_height(img, x, y, floor(r * 65536));
            else
                set_height(img, x, y, r * 4 - 2);
        }
}

/* Component c of a written normal, decoded to [-1, 1] (RG formats: z rebuilt). */
static double get_component(const tbn_image *img, uint32_t x, uint32_t y, int c)
{
    const unsigned char *p = texel(img, x, y);
    if (img->format == TBN_FORMAT_RGB32F) {
        float v[3];
        memcpy(v, p, sizeof v);
        return (double)v[c];
    }
    if (format_channels(img->format) == 2 && c == 2) {
        double a = get_component(img, x, y, 0), b = get_component(img, x, y, 1);
        return sqrt(fmax(0.0, 1 - a * a - b * b));
    }
    if (format_is16(img->format)) {
        uint16_t v;
        memcpy(&v, p + 2 * c, 2);
        return v / 65535.0 * 2 - 1;
    }
    return p[c] / 255.0 * 2 - 1;
}

static tbn_height_options make_options(float strength, tbn_filter filter, tbn_wrap wu, tbn_wrap wv, tbn_green g)
{
    tbn_height_options o;
    o.strength = strength;
    o.filter = filter;
    o.wrap_u = wu;
    o.wrap_v = wv;
    o.green = g;
    return o;
}

/* ---- An independent oracle: full 2D kernels in double, its own wrap ---- */

static int64_t oracle_wrap(int64_t i, int64_t n, tbn_wrap wrap)
{
    if (wrap == TBN_WRAP_CLAMP)
        return i < 0 ? 0 : i >= n ? n - 1 : i;
    if (wrap == TBN_WRAP_REPEAT)
        return ((i % n) + n) % n;
    /* Mirror with the edge repeated: reflect about -0.5 and n - 0.5 until inside. */
    while (i < 0 || i >= n)
        i = i < 0 ? -1 - i : 2 * n - 1 - i;
    return i;
}

/* The x-derivative kernel of each filter as a full matrix (rows top to bottom),
 * already divided by the ramp response; the y kernel is its transpose. */
static void oracle_kernel(tbn_filter f, double k[5][5], int *radius)
{
    static const double smooth3[3][3] = { { 1, 2, 1 }, { 3, 10, 3 }, { 1, 1, 1 } };
    static const double deriv5[5] = { -1, -2, 0, 2, 1 }, smooth5[5] = { 1, 4, 6, 4, 1 };
    int i, j;
    memset(k, 0, 25 * sizeof(double));
    *radius = f == TBN_FILTER_SOBEL5 ? 2 : 1;
    if (f == TBN_FILTER_CENTRAL) {
        k[1][0] = -0.5;
        k[1][2] = 0.5;
    } else if (f == TBN_FILTER_FORWARD) {
        k[1][1] = -1;
        k[1][2] = 1;
    } else if (f == TBN_FILTER_SOBEL5) {
        for (j = 0; j < 5; j++)
            for (i = 0; i < 5; i++)
                k[j][i] = smooth5[j] * deriv5[i] / 128.0;
    } else {
        const double *s = smooth3[f == TBN_FILTER_SOBEL ? 0 : f == TBN_FILTER_SCHARR ? 1 : 2];
        double norm = 2 * (s[0] + s[1] + s[2]);
        for (j = 0; j < 3; j++) {
            k[j][0] = -s[j] / norm;
            k[j][2] = s[j] / norm;
        }
    }
}

static void oracle_slopes(const tbn_image *h, const tbn_height_options *o, int64_t x, int64_t y, double *dx,
                          double *dy)
{
    double k[5][5];
    int r, i, j;
    oracle_kernel(o->filter, k, &r);
    *dx = *dy = 0;
    for (j = -r; j <= r; j++)
        for (i = -r; i <= r; i++) {
            /* x kernel at (row j, column i); the y kernel is the transpose. */
            double hx = get_height(h, (uint32_t)oracle_wrap(x + i, h->width, o->wrap_u),
                                   (uint32_t)oracle_wrap(y + j, h->height, o->wrap_v));
            *dx += k[j + r][i + r] * hx;
            *dy += k[i + r][j + r] * hx;
        }
}

static void oracle_normal(const tbn_image *h, const tbn_height_options *o, int64_t x, int64_t y, double n[3])
{
    double dx, dy, len;
    oracle_slopes(h, o, x, y, &dx, &dy);
    n[0] = -(double)o->strength * dx;
    n[1] = -(double)o->strength * dy * (o->green == TBN_GREEN_UP ? -1 : 1);
    n[2] = 1;
    len = sqrt(n[0] * n[0] + n[1] * n[1] + 1);
    n[0] /= len;
    n[1] /= len;
    n[2] /= len;
}

/* ---- core ---- */

START_TEST(options_default)
{
    tbn_height_options o;
    memset(&o, 0x5a, sizeof o);
    tbn_height_options_default(&o);
    ck_assert(o.strength == 1.0f);
    ck_assert_int_eq(o.filter, TBN_FILTER_CENTRAL);
    ck_assert_int_eq(o.wrap_u, TBN_WRAP_REPEAT);
    ck_assert_int_eq(o.wrap_v, TBN_WRAP_REPEAT);
    ck_assert_int_eq(o.green, TBN_GREEN_UP);
    tbn_height_options_default(NULL);
}
END_TEST

/* Flat: (0, 0, 1) encodes as 127.5 -> 128 (halves up) and max, alpha max. */
START_TEST(flat_map_every_filter_and_format)
{
    tbn_filter f = all_filters[_i % FILTER_COUNT];
    tbn_format of = output_formats[_i / FILTER_COUNT];
    tbn_height_options o = make_options(3, f, TBN_WRAP_CLAMP, TBN_WRAP_MIRROR, (tbn_green)(_i & 1));
    tbn_image h = make_image(TBN_FORMAT_R16, 9, 5, 0), n = make_image(of, 9, 5, 0);
    uint32_t x, y;
    int c;
    for (y = 0; y < 5; y++)
        for (x = 0; x < 9; x++)
            set_height(&h, x, y, 40000);
    ASSERT_STATUS(tbn_height_to_normal(&h, &o, &n), TBN_OK);
    for (y = 0; y < 5; y++)
        for (x = 0; x < 9; x++)
            for (c = 0; c < format_channels(of); c++) {
                const unsigned char *p = texel(&n, x, y);
                if (of == TBN_FORMAT_RGB32F) {
                    float v[3];
                    memcpy(v, p, sizeof v);
                    ck_assert(v[c] == (c == 2 ? 1.0f : 0.0f));
                } else if (format_is16(of)) {
                    uint16_t v;
                    memcpy(&v, p + 2 * c, 2);
                    ck_assert_uint_eq(v, c >= 2 ? 65535 : 32768);
                } else {
                    ck_assert_uint_eq(p[c], c >= 2 ? 255 : 128);
                }
            }
    ck_assert(guard_intact((unsigned char *)n.pixels, image_size(&n)));
    free_image(&h);
    free_image(&n);
}
END_TEST

/* On h = a * column every filter sees slope a: n = (-s a, 0, 1) / sqrt(1 + (s a)^2). */
START_TEST(ramp_along_x_every_filter)
{
    tbn_filter f = all_filters[_i / 2];
    tbn_green g = (tbn_green)(_i % 2);
    const double a = 0.375, s = 2;
    tbn_height_options o = make_options((float)s, f, TBN_WRAP_CLAMP, TBN_WRAP_REPEAT, g);
    tbn_image h = make_image(TBN_FORMAT_R32F, 12, 6, 0), n = make_image(TBN_FORMAT_RGB32F, 12, 6, 0);
    uint32_t x, y, r = f == TBN_FILTER_SOBEL5 ? 2 : 1;
    for (y = 0; y < 6; y++)
        for (x = 0; x < 12; x++)
            set_height(&h, x, y, a * x);
    ASSERT_STATUS(tbn_height_to_normal(&h, &o, &n), TBN_OK);
    for (y = 0; y < 6; y++)
        for (x = r; x + r < 12; x++) {
            double len = sqrt(1 + s * s * a * a);
            ASSERT_NEAR(get_component(&n, x, y, 0), -s * a / len, 1e-6);
            ASSERT_NEAR(get_component(&n, x, y, 1), 0, 0);
            ASSERT_NEAR(get_component(&n, x, y, 2), 1 / len, 1e-6);
        }
    free_image(&h);
    free_image(&n);
}
END_TEST

/* On h = a * row the slope is a down the image: y = -s a / len with green down
 * (Y along increasing rows), +s a / len with green up. */
START_TEST(ramp_along_y_every_filter)
{
    tbn_filter f = all_filters[_i / 2];
    tbn_green g = (tbn_green)(_i % 2);
    const double a = -0.625, s = 1.5;
    tbn_height_options o = make_options((float)s, f, TBN_WRAP_REPEAT, TBN_WRAP_CLAMP, g);
    tbn_image h = make_image(TBN_FORMAT_R32F, 5, 11, 0), n = make_image(TBN_FORMAT_RGB32F, 5, 11, 0);
    uint32_t x, y, r = f == TBN_FILTER_SOBEL5 ? 2 : 1;
    for (y = 0; y < 11; y++)
        for (x = 0; x < 5; x++)
            set_height(&h, x, y, a * y);
    ASSERT_STATUS(tbn_height_to_normal(&h, &o, &n), TBN_OK);
    for (y = r; y + r < 11; y++)
        for (x = 0; x < 5; x++) {
            double len = sqrt(1 + s * s * a * a), expect_y = (g == TBN_GREEN_DOWN ? -1 : 1) * s * a / len;
            ASSERT_NEAR(get_component(&n, x, y, 0), 0, 0);
            ASSERT_NEAR(get_component(&n, x, y, 1), expect_y, 1e-6);
            ASSERT_NEAR(get_component(&n, x, y, 2), 1 / len, 1e-6);
        }
    free_image(&h);
    free_image(&n);
}
END_TEST

/* R8 value v reads as v / 255 and R16 as v / 65535: a ramp of 3 codes a texel
 * in R8 is a slope of 3/255. */
START_TEST(r8_and_r16_scaling)
{
    static const tbn_format inputs[] = { TBN_FORMAT_R8, TBN_FORMAT_R16 };
    static const double step[] = { 3, 700 }, max[] = { 255, 65535 };
    int k;
    for (k = 0; k < 2; k++) {
        tbn_height_options o = make_options(10, TBN_FILTER_SOBEL, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, TBN_GREEN_UP);
        tbn_image h = make_image(inputs[k], 8, 4, 3), n = make_image(TBN_FORMAT_RGB32F, 8, 4, 0);
        uint32_t x, y;
        double slope = 10 * step[k] / max[k], len = sqrt(1 + slope * slope);
        for (y = 0; y < 4; y++)
            for (x = 0; x < 8; x++)
                set_height(&h, x, y, step[k] * x);
        ASSERT_STATUS(tbn_height_to_normal(&h, &o, &n), TBN_OK);
        for (y = 0; y < 4; y++)
            for (x = 1; x < 7; x++) {
                ASSERT_NEAR(get_component(&n, x, y, 0), -slope / len, 1e-6);
                ASSERT_NEAR(get_component(&n, x, y, 2), 1 / len, 1e-6);
            }
        free_image(&h);
        free_image(&n);
    }
}
END_TEST

/* h = sin(2 pi c / W) tiles across the repeat seam. The filters' slopes, by
 * hand (smoothing across rows of a function of x alone changes nothing):
 *   central, 3x3: (h(c+1) - h(c-1)) / 2 = cos(w c) sin(w)
 *   forward:      h(c+1) - h(c) = sin(w (c+1)) - sin(w c)
 *   Sobel 5x5:    (2 (h(c+1) - h(c-1)) + h(c+2) - h(c-2)) / 8 = cos(w c) (4 sin w + 2 sin 2w) / 8. */
START_TEST(periodic_wave_across_repeat_seam)
{
    tbn_filter f = all_filters[_i];
    enum { W = 16 };
    const double w = 2 * 3.14159265358979323846 / W;
    tbn_height_options o = make_options(1, f, TBN_WRAP_REPEAT, TBN_WRAP_CLAMP, TBN_GREEN_UP);
    tbn_image h = make_image(TBN_FORMAT_R32F, W, 3, 0), n = make_image(TBN_FORMAT_RGB32F, W, 3, 0);
    uint32_t x, y;
    for (y = 0; y < 3; y++)
        for (x = 0; x < W; x++)
            set_height(&h, x, y, sin(w * x));
    ASSERT_STATUS(tbn_height_to_normal(&h, &o, &n), TBN_OK);
    for (x = 0; x < W; x++) {
        double d;
        if (f == TBN_FILTER_FORWARD)
            d = sin(w * (x + 1)) - sin(w * x);
        else if (f == TBN_FILTER_SOBEL5)
            d = cos(w * x) * (4 * sin(w) + 2 * sin(2 * w)) / 8;
        else
            d = cos(w * x) * sin(w);
        for (y = 0; y < 3; y++)
            ASSERT_NEAR(get_component(&n, x, y, 0), -d / sqrt(1 + d * d), 2e-6);
    }
    free_image(&h);
    free_image(&n);
}
END_TEST

/* Heights 0, 1, 3, 6 along one axis. Slopes at the first and last texel and at
 * texel 1, worked by hand for each wrap (x(-1) etc. as each mode defines them):
 *   central col 0: clamp, mirror (h1 - h0)/2 = 0.5; repeat (h1 - h3)/2 = -2.5
 *   central col 3: clamp, mirror (h3 - h2)/2 = 1.5; repeat (h0 - h2)/2 = -1.5
 *   forward col 3: clamp, mirror h3 - h3 = 0; repeat h0 - h3 = -6
 *   Sobel 5x5 = (2 (h(c+1) - h(c-1)) + h(c+2) - h(c-2)) / 8:
 *     col 0: clamp (2*1 + 3)/8 = 0.625; mirror (2*1 + 3 - 1)/8 = 0.5; repeat (2*(1-6) + 0)/8 = -1.25
 *     col 1: clamp, mirror (2*3 + 6)/8 = 1.5; repeat (2*3 + 6 - 6)/8 = 0.75
 *     col 3: clamp (2*3 + 5)/8 = 1.375; mirror (2*3 + 3 - 1)/8 = 1; repeat (2*(0-3) + 0)/8 = -0.75 */
typedef struct edge_case {
    tbn_filter filter;
    tbn_wrap wrap;
    uint32_t index;
    double slope;
} edge_case;

static const edge_case edge_cases[] = {
    { TBN_FILTER_CENTRAL, TBN_WRAP_CLAMP, 0, 0.5 },   { TBN_FILTER_CENTRAL, TBN_WRAP_MIRROR, 0, 0.5 },
    { TBN_FILTER_CENTRAL, TBN_WRAP_REPEAT, 0, -2.5 }, { TBN_FILTER_CENTRAL, TBN_WRAP_CLAMP, 3, 1.5 },
    { TBN_FILTER_CENTRAL, TBN_WRAP_MIRROR, 3, 1.5 },  { TBN_FILTER_CENTRAL, TBN_WRAP_REPEAT, 3, -1.5 },
    { TBN_FILTER_FORWARD, TBN_WRAP_CLAMP, 3, 0 },     { TBN_FILTER_FORWARD, TBN_WRAP_MIRROR, 3, 0 },
    { TBN_FILTER_FORWARD, TBN_WRAP_REPEAT, 3, -6 },   { TBN_FILTER_SOBEL5, TBN_WRAP_CLAMP, 0, 0.625 },
    { TBN_FILTER_SOBEL5, TBN_WRAP_MIRROR, 0, 0.5 },   { TBN_FILTER_SOBEL5, TBN_WRAP_REPEAT, 0, -1.25 },
    { TBN_FILTER_SOBEL5, TBN_WRAP_CLAMP, 1, 1.5 },    { TBN_FILTER_SOBEL5, TBN_WRAP_MIRROR, 1, 1.5 },
    { TBN_FILTER_SOBEL5, TBN_WRAP_REPEAT, 1, 0.75 },  { TBN_FILTER_SOBEL5, TBN_WRAP_CLAMP, 3, 1.375 },
    { TBN_FILTER_SOBEL5, TBN_WRAP_MIRROR, 3, 1.0 },   { TBN_FILTER_SOBEL5, TBN_WRAP_REPEAT, 3, -0.75 },
};

START_TEST(clamp_mirror_repeat_edges_by_hand)
{
    static const double heights[4] = { 0, 1, 3, 6 };
    const edge_case *e = &edge_cases[_i / 2];
    int vertical = _i % 2;
    uint32_t w = vertical ? 3 : 4, hgt = vertical ? 4 : 3, x, y;
    /* The other axis gets a different wrap, which must not matter. */
    tbn_wrap other = e->wrap == TBN_WRAP_REPEAT ? TBN_WRAP_MIRROR : TBN_WRAP_REPEAT;
    tbn_height_options o = make_options(1, e->filter, vertical ? other : e->wrap, vertical ? e->wrap : other,
                                        TBN_GREEN_DOWN);
    tbn_image h = make_image(TBN_FORMAT_R32F, w, hgt, 0), n = make_image(TBN_FORMAT_RGB32F, w, hgt, 0);
    double expect = -e->slope / sqrt(1 + e->slope * e->slope);
    for (y = 0; y < hgt; y++)
        for (x = 0; x < w; x++)
            set_height(&h, x, y, heights[vertical ? y : x]);
    ASSERT_STATUS(tbn_height_to_normal(&h, &o, &n), TBN_OK);
    for (x = 0; x < 3; x++) {
        uint32_t tx = vertical ? x : e->index, ty = vertical ? e->index : x;
        ASSERT_NEAR(get_component(&n, tx, ty, vertical ? 1 : 0), expect, 1e-6);
        ASSERT_NEAR(get_component(&n, tx, ty, vertical ? 0 : 1), 0, 0);
    }
    free_image(&h);
    free_image(&n);
}
END_TEST

/* Every integer output is round((0.5 n + 0.5) max), halves up, of the unit
 * vector the float output holds: checked on the products the documentation
 * names, evaluated in float as the library does. */
static uint32_t expected_code(float n, float max)
{
    float v = (0.5f * n + 0.5f) * max;
    double f = floor((double)v);
    if (v <= 0)
        return 0;
    if (v >= max)
        return (uint32_t)max;
    return (uint32_t)f + ((double)v - f >= 0.5 ? 1u : 0u);
}

START_TEST(integer_outputs_round_the_unit_vector)
{
    tbn_filter f = all_filters[_i];
    uint64_t rng = 77 + (uint64_t)_i;
    tbn_height_options o = make_options(4, f, TBN_WRAP_MIRROR, TBN_WRAP_REPEAT, TBN_GREEN_UP);
    tbn_image h = make_image(TBN_FORMAT_R8, 23, 9, 1), ref = make_image(TBN_FORMAT_RGB32F, 23, 9, 0);
    int k;
    fill_random(&h, &rng);
    ASSERT_STATUS(tbn_height_to_normal(&h, &o, &ref), TBN_OK);
    for (k = 0; k < OUTPUT_COUNT - 1; k++) {
        tbn_format of = output_formats[k];
        tbn_image n = make_image(of, 23, 9, 5);
        float max = format_is16(of) ? 65535.0f : 255.0f;
        uint32_t x, y;
        int c;
        ASSERT_STATUS(tbn_height_to_normal(&h, &o, &n), TBN_OK);
        for (y = 0; y < 9; y++)
            for (x = 0; x < 23; x++) {
                float v[3];
                const unsigned char *p = texel(&n, x, y);
                memcpy(v, texel(&ref, x, y), sizeof v);
                for (c = 0; c < format_channels(of); c++) {
                    uint32_t want = c == 3 ? (uint32_t)max : expected_code(v[c], max), got;
                    if (format_is16(of)) {
                        uint16_t g16;
                        memcpy(&g16, p + 2 * c, 2);
                        got = g16;
                    } else {
                        got = p[c];
                    }
                    ck_assert_msg(got == want, "format %d texel (%u, %u) channel %d: %u, expected %u", (int)of,
                                  x, y, c, got, want);
                }
            }
        free_image(&n);
    }
    free_image(&h);
    free_image(&ref);
}
END_TEST

/* The green flip negates the signed value: G(up) and G(down) are codes of y
 * and -y, which sum to 255 (both 128 where y = 0), never 255 - g of a flat 128. */
START_TEST(green_flip_acts_on_the_signed_value)
{
    uint64_t rng = 5;
    tbn_height_options up = make_options(2, TBN_FILTER_SCHARR, TBN_WRAP_REPEAT, TBN_WRAP_REPEAT, TBN_GREEN_UP);
    tbn_height_options down = up;
    tbn_image h = make_image(TBN_FORMAT_R16, 17, 13, 0);
    tbn_image a = make_image(TBN_FORMAT_RGBA8, 17, 13, 0), b = make_image(TBN_FORMAT_RGBA8, 17, 13, 0);
    tbn_image fa = make_image(TBN_FORMAT_RGB32F, 17, 13, 0), fb = make_image(TBN_FORMAT_RGB32F, 17, 13, 0);
    uint32_t x, y;
    down.green = TBN_GREEN_DOWN;
    fill_random(&h, &rng);
    for (x = 0; x < 17; x++)
        set_height(&h, x, 6, 1000); /* a flat row pair gives y = 0 on row 6 */
    for (x = 0; x < 17; x++) {
        set_height(&h, x, 5, 1000);
        set_height(&h, x, 7, 1000);
    }
    ASSERT_STATUS(tbn_height_to_normal(&h, &up, &a), TBN_OK);
    ASSERT_STATUS(tbn_height_to_normal(&h, &down, &b), TBN_OK);
    ASSERT_STATUS(tbn_height_to_normal(&h, &up, &fa), TBN_OK);
    ASSERT_STATUS(tbn_height_to_normal(&h, &down, &fb), TBN_OK);
    for (y = 0; y < 13; y++)
        for (x = 0; x < 17; x++) {
            const unsigned char *p = texel(&a, x, y), *q = texel(&b, x, y);
            ck_assert_uint_eq(p[0], q[0]);
            ck_assert_uint_eq(p[2], q[2]);
            if (y == 6)
                ck_assert(p[1] == 128 && q[1] == 128);
            else
                ck_assert_uint_eq(p[1] + q[1], 255);
            ck_assert(get_component(&fa, x, y, 1) == -get_component(&fb, x, y, 1));
        }
    free_image(&h);
    free_image(&a);
    free_image(&b);
    free_image(&fa);
    free_image(&fb);
}
END_TEST

/* Every filter and wrap against the oracle's full 2D kernels in double. */
START_TEST(random_maps_match_the_oracle)
{
    tbn_filter f = all_filters[_i % FILTER_COUNT];
    tbn_wrap wu = (tbn_wrap)((_i / FILTER_COUNT) % 3), wv = (tbn_wrap)((_i / FILTER_COUNT / 3) % 3);
    static const tbn_format inputs[] = { TBN_FORMAT_R8, TBN_FORMAT_R16, TBN_FORMAT_R32F };
    int k;
    for (k = 0; k < 3; k++) {
        uint64_t rng = 1000 + (uint64_t)_i * 3 + (uint64_t)k;
        tbn_height_options o = make_options(k == 2 ? 0.75f : 3.0f, f, wu, wv, (tbn_green)(_i % 2));
        tbn_image h = make_image(inputs[k], 9, 7, 2), n = make_image(TBN_FORMAT_RGB32F, 9, 7, 4);
        uint32_t x, y;
        fill_random(&h, &rng);
        ASSERT_STATUS(tbn_height_to_normal(&h, &o, &n), TBN_OK);
        for (y = 0; y < 7; y++)
            for (x = 0; x < 9; x++) {
                double e[3];
                int c;
                oracle_normal(&h, &o, x, y, e);
                for (c = 0; c < 3; c++)
                    ASSERT_NEAR(get_component(&n, x, y, c), e[c], 2e-6);
            }
        free_image(&h);
        free_image(&n);
    }
}
END_TEST

/* DirectXTex's ComputeNormalMap, from its description: with the 3x3 row and
 * column sums of height differences, dzx = A/6 * sum(h(x-1) - h(x+1)),
 * dzy = A/6 * sum(h(y-1) - h(y+1)), the normal is the normalised cross product
 * of (-1, 0, dzx) and (0, -1, dzy), i.e. (dzx, dzy, 1) / len, with Y down the
 * image. It wraps by default and mirrors (edge repeated) with CNMAP_MIRROR. */
START_TEST(prewitt_green_down_is_directxtex)
{
    int mirror = _i;
    uint64_t rng = 99;
    const double amplitude = 2.5;
    tbn_wrap wrap = mirror ? TBN_WRAP_MIRROR : TBN_WRAP_REPEAT;
    tbn_height_options o = make_options((float)amplitude, TBN_FILTER_PREWITT, wrap, wrap, TBN_GREEN_DOWN);
    tbn_image h = make_image(TBN_FORMAT_R8, 10, 6, 0), n = make_image(TBN_FORMAT_RGB32F, 10, 6, 0);
    int64_t x, y, d;
    fill_random(&h, &rng);
    ASSERT_STATUS(tbn_height_to_normal(&h, &o, &n), TBN_OK);
    for (y = 0; y < 6; y++)
        for (x = 0; x < 10; x++) {
            double sx = 0, sy = 0, ax, ay, az, len;
            for (d = -1; d <= 1; d++) {
                uint32_t col = (uint32_t)oracle_wrap(x + d, 10, wrap), row = (uint32_t)oracle_wrap(y + d, 6, wrap);
                uint32_t l = (uint32_t)oracle_wrap(x - 1, 10, wrap), r = (uint32_t)oracle_wrap(x + 1, 10, wrap);
                uint32_t t = (uint32_t)oracle_wrap(y - 1, 6, wrap), b = (uint32_t)oracle_wrap(y + 1, 6, wrap);
                sx += get_height(&h, l, row) - get_height(&h, r, row);
                sy += get_height(&h, col, t) - get_height(&h, col, b);
            }
            sx *= amplitude / 6;
            sy *= amplitude / 6;
            /* (-1, 0, sx) x (0, -1, sy) */
            ax = 0 * sy - sx * -1;
            ay = sx * 0 - -1 * sy;
            az = -1 * -1 - 0 * 0;
            len = sqrt(ax * ax + ay * ay + az * az);
            ASSERT_NEAR(get_component(&n, (uint32_t)x, (uint32_t)y, 0), ax / len, 1e-6);
            ASSERT_NEAR(get_component(&n, (uint32_t)x, (uint32_t)y, 1), ay / len, 1e-6);
            ASSERT_NEAR(get_component(&n, (uint32_t)x, (uint32_t)y, 2), az / len, 1e-6);
        }
    free_image(&h);
    free_image(&n);
}
END_TEST

/* Bands computed by separate _rows calls are bit for bit the whole map, and a
 * _rows call writes its rows only. */
START_TEST(bands_equal_the_whole_map)
{
    tbn_filter f = all_filters[_i % FILTER_COUNT];
    tbn_format of = _i / FILTER_COUNT ? TBN_FORMAT_RGB32F : TBN_FORMAT_RGBA8;
    static const uint32_t widths[] = { 37, 1100 }, heights[] = { 29, 9 };
    int s;
    for (s = 0; s < 2; s++) {
        uint32_t w = widths[s], hh = heights[s], y0, y1;
        uint64_t rng = 31 + (uint64_t)_i;
        tbn_height_options o = make_options(5, f, TBN_WRAP_MIRROR, TBN_WRAP_CLAMP, TBN_GREEN_DOWN);
        tbn_image h = make_image(TBN_FORMAT_R32F, w, hh, 0);
        tbn_image whole = make_image(of, w, hh, 0), bands = make_image(of, w, hh, 0);
        tbn_image part = make_image(of, w, hh, 0);
        size_t row = w * format_bytes(of);
        fill_random(&h, &rng);
        ASSERT_STATUS(tbn_height_to_normal(&h, &o, &whole), TBN_OK);
        for (y0 = 0; y0 < hh; y0 = y1) {
            y1 = y0 + 1 + (uint32_t)(test_rand_next(&rng) % 5);
            if (y1 > hh)
                y1 = hh;
            ASSERT_STATUS(tbn_height_to_normal_rows(&h, &o, &bands, y0, y1), TBN_OK);
        }
        ck_assert(memcmp(whole.pixels, bands.pixels, image_size(&whole)) == 0);
        ck_assert(guard_intact((unsigned char *)bands.pixels, image_size(&bands)));
        /* Rows 3..5 only: everything else keeps the sentinel. */
        ASSERT_STATUS(tbn_height_to_normal_rows(&h, &o, &part, 3, 6), TBN_OK);
        ck_assert(memcmp((unsigned char *)part.pixels + 3 * row, (unsigned char *)whole.pixels + 3 * row,
                         3 * row) == 0);
        memset((unsigned char *)part.pixels + 3 * row, GUARD_FILL, 3 * row);
        ck_assert(guard_untouched((unsigned char *)part.pixels, image_size(&part)));
        free_image(&h);
        free_image(&whole);
        free_image(&bands);
        free_image(&part);
    }
}
END_TEST

/* Every kernel set this build has and this CPU runs, against the scalar
 * reference, on random maps of awkward widths (tails, strips), every input
 * and output format and filter; R32F maps include NaN, Inf and huge values and
 * some strengths are huge, to reach the clamps. Integer outputs must be
 * identical, floats within 1e-6; both are in fact bit-identical, which is
 * checked too (the kernels round each operation as the reference does). */
START_TEST(simd_matches_scalar)
{
    static const uint32_t widths[] = { 1, 2, 3, 5, 8, 13, 31, 64, 513, 1030 };
    static const tbn_format inputs[] = { TBN_FORMAT_R8, TBN_FORMAT_R16, TBN_FORMAT_R32F };
    static const float strengths[] = { 1.0f, 37.0f, -0.3f, 1e30f };
    const tbni_height_kernels *sets[TBNI_LEVEL_BEST];
    int nsets = 0, s, fi, ii, oi;
    uint32_t w = widths[_i];
    uint64_t rng = 4242 + (uint64_t)_i;
    {
        int level;
        for (level = TBNI_LEVEL_SSE2; level <= TBNI_LEVEL_BEST; level++)
            if ((int)tbni_level_have((tbni_level)level) == level)
                sets[nsets++] = tbni_height_kernels_at((tbni_level)level);
    }
    for (ii = 0; ii < 3; ii++)
        for (fi = 0; fi < FILTER_COUNT; fi++) {
            uint32_t hh = 1 + (uint32_t)(test_rand_next(&rng) % 6), x, y;
            tbn_image h = make_image(inputs[ii], w, hh, 0);
            tbn_height_options o = make_options(strengths[(fi + ii) % 4], all_filters[fi],
                                                (tbn_wrap)(test_rand_next(&rng) % 3),
                                                (tbn_wrap)(test_rand_next(&rng) % 3),
                                                (tbn_green)(test_rand_next(&rng) % 2));
            fill_random(&h, &rng);
            if (inputs[ii] == TBN_FORMAT_R32F)
                for (y = 0; y < hh; y++)
                    for (x = 0; x < w; x++) {
                        uint64_t r = test_rand_next(&rng) % 16;
                        float special[4] = { NAN, INFINITY, -INFINITY, (r & 1) ? 3e38f : -2e35f };
                        if (r < 4)
                            memcpy(texel(&h, x, y), &special[r], 4);
                    }
            for (oi = 0; oi < OUTPUT_COUNT; oi++) {
                tbn_image ref = make_image(output_formats[oi], w, hh, 0), got = make_image(output_formats[oi], w, hh, 0);
                tbni_height_job job;
                memset(&job, 0, sizeof job);
                job.src = (const unsigned char *)h.pixels;
                job.src_stride = w * format_bytes(inputs[ii]);
                job.src_format = inputs[ii];
                job.dst = (unsigned char *)ref.pixels;
                job.dst_stride = w * format_bytes(output_formats[oi]);
                job.dst_format = output_formats[oi];
                job.width = w;
                job.height = hh;
                job.filter = o.filter;
                job.wrap_u = o.wrap_u;
                job.wrap_v = o.wrap_v;
                job.kx = -o.strength / 8.0f;
                job.ky = o.green == TBN_GREEN_UP ? -job.kx : job.kx;
                job.clamp = 1;
                tbni_height_run(&job, &tbni_height_scalar, 0, hh);
                for (s = 0; s < nsets; s++) {
                    job.dst = (unsigned char *)got.pixels;
                    /* Skipping the clamp where it cannot act, and streaming
                     * stores, must change nothing. */
                    job.clamp = inputs[ii] == TBN_FORMAT_R32F || fabsf(job.kx) > 1e9f;
                    job.stream = (s + oi) % 2;
                    tbni_height_run(&job, sets[s], 0, hh);
                    if (output_formats[oi] == TBN_FORMAT_RGB32F) {
                        size_t k, count = (size_t)w * hh * 3;
                        for (k = 0; k < count; k++) {
                            float a, b;
                            memcpy(&a, (unsigned char *)ref.pixels + 4 * k, 4);
                            memcpy(&b, (unsigned char *)got.pixels + 4 * k, 4);
                            ck_assert(isfinite(a));
                            ASSERT_NEAR(b, a, 1e-6);
                        }
                    }
                    /* Every output, floats included, is in fact the same bytes. */
                    ck_assert_msg(memcmp(ref.pixels, got.pixels, image_size(&ref)) == 0,
                                  "kernel set %d differs: width %u, input %d, filter %d, output %d", s, w,
                                  (int)inputs[ii], fi, (int)output_formats[oi]);
                    ck_assert(guard_intact((unsigned char *)got.pixels, image_size(&got)));
                }
                free_image(&ref);
                free_image(&got);
            }
            free_image(&h);
        }
}
END_TEST

/* The encoders alone on many slopes: wide magnitudes, exact zeros, and slopes
 * whose x lands on or next to the half-way point between two 8- and 16-bit
 * codes, where a rounding shortcut would show. Every kernel set against the
 * scalar reference, every output format. */
START_TEST(encoders_match_scalar_at_rounding_boundaries)
{
    enum { COUNT = 20000 };
    static float sx[COUNT], sy[COUNT];
    static unsigned char want[COUNT * 12], got[COUNT * 12];
    const tbni_height_kernels *sets[TBNI_LEVEL_BEST];
    int nsets = 0, s, oi;
    uint64_t rng = 777;
    size_t i;
    {
        int level;
        for (level = TBNI_LEVEL_SSE2; level <= TBNI_LEVEL_BEST; level++)
            if ((int)tbni_level_have((tbni_level)level) == level)
                sets[nsets++] = tbni_height_kernels_at((tbni_level)level);
    }
    for (i = 0; i < COUNT; i++) {
        uint64_t kind = test_rand_next(&rng) % 4;
        double r = test_rand_unit(&rng);
        if (kind == 0) {
            sx[i] = (float)(pow(10, 16 * r - 8) * (test_rand_next(&rng) & 1 ? 1 : -1));
            sy[i] = (float)(pow(10, 16 * test_rand_unit(&rng) - 8) * (test_rand_next(&rng) & 1 ? 1 : -1));
        } else if (kind == 1) {
            sx[i] = 0;
            sy[i] = (float)(4 * r - 2);
        } else {
            /* x = (c + 0.5) / (max / 2) - 1 for a random code c, nudged by a few ulps. */
            double max = kind == 2 ? 255 : 65535, c = floor(r * (max - 1));
            double x = (c + 0.5) / (max / 2) - 1, t = x / sqrt(1 - x * x);
            int nudge = (int)(test_rand_next(&rng) % 7) - 3;
            float f = (float)t;
            while (nudge > 0) { f = nextafterf(f, INFINITY); nudge--; }
            while (nudge < 0) { f = nextafterf(f, -INFINITY); nudge++; }
            sx[i] = f;
            sy[i] = 0;
        }
    }
    for (oi = 0; oi < OUTPUT_COUNT; oi++) {
        tbn_format of = output_formats[oi];
        tbni_height_encode_scalar(of, sx, sy, COUNT, 0, want);
        for (s = 0; s < nsets; s++) {
            memset(got, 0, sizeof got);
            size_t done = sets[s]->encode(of, sx, sy, COUNT, s % 2, got);
            tbni_store_fence();
            tbni_height_encode_scalar(of, sx + done, sy + done, COUNT - done, 0, got + done * format_bytes(of));
            ck_assert_msg(memcmp(want, got, COUNT * format_bytes(of)) == 0, "kernel set %d, format %d", s, (int)of);
        }
    }
}
END_TEST

/* The vector encoders round v >= 0 half up as (uint32_t)(v + 0.49999997f).
 * Checked here on every float within 64 ulps of each half-way point k + 0.5
 * of the 16-bit range (the 8-bit range is inside it), near 0, and on whole
 * numbers, against the rule written out: floor(v), plus 1 when v - floor(v)
 * >= 0.5. (A development run checked every float in [0, 65536).) */
START_TEST(half_up_rounding_shortcut)
{
    uint32_t k, bad = 0;
    float first_bad = 0;
    int step;
    for (k = 0; k <= 65535; k++) {
        float centres[2], v;
        int c;
        centres[0] = (float)k + 0.5f;
        centres[1] = (float)k;
        for (c = 0; c < 2; c++) {
            v = centres[c];
            for (step = 0; step < 64; step++)
                v = nextafterf(v, 0.0f);
            for (step = -64; step <= 64; step++) {
                double f = floor((double)v);
                uint32_t want = (uint32_t)f + ((double)v - f >= 0.5 ? 1u : 0u);
                uint32_t got = (uint32_t)(v + TBNI_HEIGHT_HALF_BELOW);
                if (v >= 0 && got != want && bad++ == 0)
                    first_bad = v;
                v = nextafterf(v, INFINITY);
            }
        }
    }
    ck_assert_msg(bad == 0, "%u values round wrongly, the first %.9g", bad, (double)first_bad);
}
END_TEST

/* NaN and Inf heights read as 0. */
START_TEST(r32f_non_finite_heights_read_as_zero)
{
    uint64_t rng = 8;
    tbn_height_options o = make_options(1, TBN_FILTER_SOBEL5, TBN_WRAP_REPEAT, TBN_WRAP_REPEAT, TBN_GREEN_UP);
    tbn_image a = make_image(TBN_FORMAT_R32F, 11, 8, 0), b = make_image(TBN_FORMAT_R32F, 11, 8, 0);
    tbn_image na = make_image(TBN_FORMAT_RGB32F, 11, 8, 0), nb = make_image(TBN_FORMAT_RGB32F, 11, 8, 0);
    const float bad[3] = { NAN, INFINITY, -INFINITY };
    int k;
    fill_random(&a, &rng);
    memcpy(b.pixels, a.pixels, image_size(&a));
    for (k = 0; k < 3; k++) {
        memcpy(texel(&a, (uint32_t)(2 + 3 * k), (uint32_t)(1 + 2 * k)), &bad[k], 4);
        set_height(&b, (uint32_t)(2 + 3 * k), (uint32_t)(1 + 2 * k), 0);
    }
    ASSERT_STATUS(tbn_height_to_normal(&a, &o, &na), TBN_OK);
    ASSERT_STATUS(tbn_height_to_normal(&b, &o, &nb), TBN_OK);
    ck_assert(memcmp(na.pixels, nb.pixels, image_size(&na)) == 0);
    free_image(&a);
    free_image(&b);
    free_image(&na);
    free_image(&nb);
}
END_TEST

/* ---- bump slopes ---- */

/* At texel centres normalize(bu, bv, 1) is the green-down map's texel, and the
 * green-up map's with y negated; options->green leaves bu, bv alone. */
START_TEST(bump_matches_normal_map_at_centres)
{
    tbn_filter f = all_filters[_i % FILTER_COUNT];
    tbn_format in = _i / FILTER_COUNT ? TBN_FORMAT_R32F : TBN_FORMAT_R16;
    uint64_t rng = 600 + (uint64_t)_i;
    tbn_height_options down = make_options(2.5f, f, (tbn_wrap)(_i % 3), (tbn_wrap)((_i + 1) % 3), TBN_GREEN_DOWN);
    tbn_height_options up = down;
    tbn_image h = make_image(in, 11, 9, 0);
    tbn_image nd = make_image(TBN_FORMAT_RGB32F, 11, 9, 0), nu = make_image(TBN_FORMAT_RGB32F, 11, 9, 0);
    uint32_t x, y;
    up.green = TBN_GREEN_UP;
    fill_random(&h, &rng);
    ASSERT_STATUS(tbn_height_to_normal(&h, &down, &nd), TBN_OK);
    ASSERT_STATUS(tbn_height_to_normal(&h, &up, &nu), TBN_OK);
    for (y = 0; y < 9; y++)
        for (x = 0; x < 11; x++) {
            float u = (float)((x + 0.5) / 11), v = (float)((y + 0.5) / 9), bu, bv, bu2, bv2;
            double len, du, dv;
            ASSERT_STATUS(tbn_height_bump(&h, &down, u, v, &bu, &bv), TBN_OK);
            ASSERT_STATUS(tbn_height_bump(&h, &up, u, v, &bu2, &bv2), TBN_OK);
            ck_assert(bu == bu2 && bv == bv2);
            du = (double)bu;
            dv = (double)bv;
            len = sqrt(du * du + dv * dv + 1);
            ASSERT_NEAR(du / len, get_component(&nd, x, y, 0), 1e-6);
            ASSERT_NEAR(dv / len, get_component(&nd, x, y, 1), 1e-6);
            ASSERT_NEAR(1 / len, get_component(&nd, x, y, 2), 1e-6);
            ASSERT_NEAR(du / len, get_component(&nu, x, y, 0), 1e-6);
            ASSERT_NEAR(-dv / len, get_component(&nu, x, y, 1), 1e-6);
        }
    free_image(&h);
    free_image(&nd);
    free_image(&nu);
}
END_TEST

/* Between centres: the bilinear blend of the neighbours, found by the wraps. */
START_TEST(bump_between_centres_is_bilinear)
{
    uint64_t rng = 12;
    tbn_image h = make_image(TBN_FORMAT_R32F, 6, 5, 0);
    double c[5][6][2];
    uint32_t x, y;
    int wrap;
    fill_random(&h, &rng);
    for (wrap = 0; wrap < 3; wrap++) {
        tbn_height_options o = make_options(1.5f, TBN_FILTER_SOBEL, (tbn_wrap)wrap, (tbn_wrap)wrap, TBN_GREEN_UP);
        float bu, bv;
        uint32_t last_x = wrap == TBN_WRAP_REPEAT ? 5 : 0, last_y = wrap == TBN_WRAP_REPEAT ? 4 : 0;
        for (y = 0; y < 5; y++)
            for (x = 0; x < 6; x++) {
                ASSERT_STATUS(tbn_height_bump(&h, &o, (float)((x + 0.5) / 6), (float)((y + 0.5) / 5), &bu, &bv),
                              TBN_OK);
                c[y][x][0] = (double)bu;
                c[y][x][1] = (double)bv;
            }
        /* A quarter of the way from texel (2, 1) to (3, 1), and a point amid four texels. */
        ASSERT_STATUS(tbn_height_bump(&h, &o, 2.75f / 6, 1.5f / 5, &bu, &bv), TBN_OK);
        ASSERT_NEAR(bu, 0.75 * c[1][2][0] + 0.25 * c[1][3][0], 1e-6);
        ASSERT_NEAR(bv, 0.75 * c[1][2][1] + 0.25 * c[1][3][1], 1e-6);
        ASSERT_STATUS(tbn_height_bump(&h, &o, 4.0f / 6, 3.0f / 5, &bu, &bv), TBN_OK);
        ASSERT_NEAR(bu, 0.25 * (c[2][3][0] + c[2][4][0] + c[3][3][0] + c[3][4][0]), 1e-6);
        /* u = v = 0 is the corner between texel (-1, -1) and (0, 0): the last
         * texel under repeat, texel 0 itself under clamp and mirror. */
        ASSERT_STATUS(tbn_height_bump(&h, &o, 0, 0, &bu, &bv), TBN_OK);
        ASSERT_NEAR(bu, 0.25 * (c[0][0][0] + c[0][last_x][0] + c[last_y][0][0] + c[last_y][last_x][0]), 1e-6);
        ASSERT_NEAR(bv, 0.25 * (c[0][0][1] + c[0][last_x][1] + c[last_y][0][1] + c[last_y][last_x][1]), 1e-6);
        /* Repeat is periodic in u and v; far coordinates stay finite. */
        if (wrap == TBN_WRAP_REPEAT) {
            ASSERT_STATUS(tbn_height_bump(&h, &o, 2.75f / 6 + 3, 1.5f / 5 - 2, &bu, &bv), TBN_OK);
            ASSERT_NEAR(bu, 0.75 * c[1][2][0] + 0.25 * c[1][3][0], 1e-5);
        }
        ASSERT_STATUS(tbn_height_bump(&h, &o, 3e38f, -3e38f, &bu, &bv), TBN_OK);
        ck_assert(isfinite(bu) && isfinite(bv));
    }
    free_image(&h);
}
END_TEST

/* ---- limits ---- */

/* Returns the status of a call on copies of the given images, and checks the
 * output stayed untouched. */
static tbn_status call_untouched(const tbn_image *h, const tbn_height_options *o, const tbn_image *n,
                                 int rows, uint32_t y0, uint32_t y1)
{
    tbn_image out = *n;
    tbn_status s = rows ? tbn_height_to_normal_rows(h, o, &out, y0, y1) : tbn_height_to_normal(h, o, &out);
    ck_assert(out.pixels == n->pixels && out.width == n->width && out.height == n->height &&
              out.row_stride == n->row_stride && out.format == n->format);
    return s;
}

START_TEST(bad_arguments_write_nothing)
{
    tbn_image h = make_image(TBN_FORMAT_R8, 8, 6, 0), n = make_image(TBN_FORMAT_RGBA8, 8, 6, 0), bad;
    tbn_height_options o;
    size_t nsize = image_size(&n);
    int r;
    tbn_height_options_default(&o);
    for (r = 0; r < 2; r++) {
        ASSERT_STATUS(call_untouched(NULL, &o, &n, r, 0, 6), TBN_E_NULL);
        ck_assert_int_eq(r ? tbn_height_to_normal_rows(&h, &o, NULL, 0, 6) : tbn_height_to_normal(&h, &o, NULL),
                         TBN_E_NULL);
        bad = h; bad.pixels = NULL;
        ASSERT_STATUS(call_untouched(&bad, &o, &n, r, 0, 6), TBN_E_NULL);
        bad = n; bad.pixels = NULL;
        ASSERT_STATUS(call_untouched(&h, &o, &bad, r, 0, 6), TBN_E_NULL);
        /* zero and mismatched sizes, short strides */
        bad = h; bad.width = 0;
        ASSERT_STATUS(call_untouched(&bad, &o, &n, r, 0, 6), TBN_E_RANGE);
        bad = n; bad.height = 0;
        ASSERT_STATUS(call_untouched(&h, &o, &bad, r, 0, 0), TBN_E_RANGE);
        bad = n; bad.width = 7;
        ASSERT_STATUS(call_untouched(&h, &o, &bad, r, 0, 6), TBN_E_RANGE);
        bad = n; bad.height = 5;
        ASSERT_STATUS(call_untouched(&h, &o, &bad, r, 0, 5), TBN_E_RANGE);
        bad = h; bad.row_stride = 7;
        ASSERT_STATUS(call_untouched(&bad, &o, &n, r, 0, 6), TBN_E_RANGE);
        bad = n; bad.row_stride = 31;
        ASSERT_STATUS(call_untouched(&h, &o, &bad, r, 0, 6), TBN_E_RANGE);
        /* a span that overflows the address space */
        bad = n; bad.width = UINT32_MAX; bad.height = UINT32_MAX;
        ASSERT_STATUS(call_untouched(&h, &o, &bad, r, 0, 6), TBN_E_RANGE);
        /* formats that do not fit the role, and unknown ones */
        bad = h; bad.format = TBN_FORMAT_RGBA8;
        ASSERT_STATUS(call_untouched(&bad, &o, &n, r, 0, 6), TBN_E_FORMAT);
        bad = h; bad.format = TBN_FORMAT_RG8;
        ASSERT_STATUS(call_untouched(&bad, &o, &n, r, 0, 6), TBN_E_FORMAT);
        bad = n; bad.format = TBN_FORMAT_R32F;
        ASSERT_STATUS(call_untouched(&h, &o, &bad, r, 0, 6), TBN_E_FORMAT);
        bad = n; bad.format = (tbn_format)99;
        ASSERT_STATUS(call_untouched(&h, &o, &bad, r, 0, 6), TBN_E_FORMAT);
        bad = h; bad.format = (tbn_format)-1;
        ASSERT_STATUS(call_untouched(&bad, &o, &n, r, 0, 6), TBN_E_FORMAT);
        /* overlapping images: the output's first row over the input */
        bad = n; bad.pixels = (unsigned char *)h.pixels + 4; bad.height = 1;
        {
            tbn_image small = h;
            small.height = 1;
            ASSERT_STATUS(call_untouched(&small, &o, &bad, r, 0, 1), TBN_E_RANGE);
        }
    }
    ck_assert(guard_untouched((unsigned char *)n.pixels, nsize));
    free_image(&h);
    free_image(&n);
}
END_TEST

START_TEST(bad_options_and_rows_write_nothing)
{
    tbn_image h = make_image(TBN_FORMAT_R16, 5, 4, 0), n = make_image(TBN_FORMAT_RGB32F, 5, 4, 0);
    tbn_height_options o, bad;
    const float strengths[3] = { NAN, INFINITY, -INFINITY };
    int r, k;
    tbn_height_options_default(&o);
    for (r = 0; r < 2; r++) {
        bad = o; bad.filter = (tbn_filter)6;
        ASSERT_STATUS(call_untouched(&h, &bad, &n, r, 0, 4), TBN_E_RANGE);
        bad = o; bad.filter = (tbn_filter)-1;
        ASSERT_STATUS(call_untouched(&h, &bad, &n, r, 0, 4), TBN_E_RANGE);
        bad = o; bad.wrap_u = (tbn_wrap)3;
        ASSERT_STATUS(call_untouched(&h, &bad, &n, r, 0, 4), TBN_E_RANGE);
        bad = o; bad.wrap_v = (tbn_wrap)7;
        ASSERT_STATUS(call_untouched(&h, &bad, &n, r, 0, 4), TBN_E_RANGE);
        bad = o; bad.green = (tbn_green)2;
        ASSERT_STATUS(call_untouched(&h, &bad, &n, r, 0, 4), TBN_E_RANGE);
        for (k = 0; k < 3; k++) {
            bad = o; bad.strength = strengths[k];
            ASSERT_STATUS(call_untouched(&h, &bad, &n, r, 0, 4), TBN_E_RANGE);
        }
    }
    ASSERT_STATUS(call_untouched(&h, &o, &n, 1, 3, 2), TBN_E_RANGE);
    ASSERT_STATUS(call_untouched(&h, &o, &n, 1, 0, 5), TBN_E_RANGE);
    ASSERT_STATUS(call_untouched(&h, &o, &n, 1, 5, 5), TBN_E_RANGE);
    ASSERT_STATUS(call_untouched(&h, &o, &n, 1, UINT32_MAX, UINT32_MAX), TBN_E_RANGE);
    ASSERT_STATUS(call_untouched(&h, &o, &n, 1, 2, 2), TBN_OK); /* empty band */
    ASSERT_STATUS(call_untouched(&h, &o, &n, 1, 4, 4), TBN_OK);
    ck_assert(guard_untouched((unsigned char *)n.pixels, image_size(&n)));
    /* NULL options are the defaults */
    {
        tbn_image a = make_image(TBN_FORMAT_RGB32F, 5, 4, 0);
        uint64_t rng = 3;
        fill_random(&h, &rng);
        ASSERT_STATUS(tbn_height_to_normal(&h, NULL, &n), TBN_OK);
        ASSERT_STATUS(tbn_height_to_normal(&h, &o, &a), TBN_OK);
        ck_assert(memcmp(a.pixels, n.pixels, image_size(&n)) == 0);
        free_image(&a);
    }
    free_image(&h);
    free_image(&n);
}
END_TEST

/* Huge strengths and heights give edge-on unit normals, never NaN; zero
 * strength is flat; negative strength mirrors x and y. */
START_TEST(extreme_strengths)
{
    uint64_t rng = 21;
    static const float strengths[] = { FLT_MAX, -FLT_MAX, 1e-30f };
    tbn_image h = make_image(TBN_FORMAT_R32F, 7, 6, 0), n = make_image(TBN_FORMAT_RGB32F, 7, 6, 0);
    tbn_image m = make_image(TBN_FORMAT_RGB32F, 7, 6, 0), e = make_image(TBN_FORMAT_RGBA16, 7, 6, 0);
    uint32_t x, y;
    int k, c;
    fill_random(&h, &rng);
    set_height(&h, 3, 3, 3e38);
    set_height(&h, 4, 3, -3e38);
    for (k = 0; k < 3; k++) {
        tbn_height_options o = make_options(strengths[k], TBN_FILTER_SOBEL5, TBN_WRAP_REPEAT, TBN_WRAP_REPEAT,
                                            TBN_GREEN_UP);
        ASSERT_STATUS(tbn_height_to_normal(&h, &o, &n), TBN_OK);
        ASSERT_STATUS(tbn_height_to_normal(&h, &o, &e), TBN_OK);
        for (y = 0; y < 6; y++)
            for (x = 0; x < 7; x++) {
                double len = 0;
                for (c = 0; c < 3; c++) {
                    double v = get_component(&n, x, y, c);
                    ck_assert(isfinite(v));
                    len += v * v;
                }
                ASSERT_NEAR(len, 1, 1e-6);
            }
    }
    {
        tbn_height_options o = make_options(0, TBN_FILTER_SCHARR, TBN_WRAP_REPEAT, TBN_WRAP_REPEAT, TBN_GREEN_UP);
        tbn_height_options neg = make_options(-2, TBN_FILTER_SCHARR, TBN_WRAP_REPEAT, TBN_WRAP_REPEAT, TBN_GREEN_UP);
        tbn_height_options pos = neg;
        pos.strength = 2;
        set_height(&h, 3, 3, 0.5);
        set_height(&h, 4, 3, 0.25);
        ASSERT_STATUS(tbn_height_to_normal(&h, &o, &n), TBN_OK);
        for (y = 0; y < 6; y++)
            for (x = 0; x < 7; x++)
                ASSERT_VEC3_NEAR((const float *)(const void *)texel(&n, x, y), 0, 0, 1, 0);
        ASSERT_STATUS(tbn_height_to_normal(&h, &neg, &n), TBN_OK);
        ASSERT_STATUS(tbn_height_to_normal(&h, &pos, &m), TBN_OK);
        for (y = 0; y < 6; y++)
            for (x = 0; x < 7; x++) {
                ck_assert(get_component(&n, x, y, 0) == -get_component(&m, x, y, 0));
                ck_assert(get_component(&n, x, y, 1) == -get_component(&m, x, y, 1));
                ck_assert(get_component(&n, x, y, 2) == get_component(&m, x, y, 2));
            }
    }
    free_image(&h);
    free_image(&n);
    free_image(&m);
    free_image(&e);
}
END_TEST

START_TEST(bump_bad_arguments)
{
    tbn_image h = make_image(TBN_FORMAT_R8, 4, 4, 0), bad;
    tbn_height_options o, bo;
    float bu = 7, bv = 7;
    memset(h.pixels, 9, 16);
    tbn_height_options_default(&o);
    ASSERT_STATUS(tbn_height_bump(NULL, &o, 0.5f, 0.5f, &bu, &bv), TBN_E_NULL);
    ASSERT_STATUS(tbn_height_bump(&h, &o, 0.5f, 0.5f, NULL, &bv), TBN_E_NULL);
    ASSERT_STATUS(tbn_height_bump(&h, &o, 0.5f, 0.5f, &bu, NULL), TBN_E_NULL);
    bad = h; bad.pixels = NULL;
    ASSERT_STATUS(tbn_height_bump(&bad, &o, 0.5f, 0.5f, &bu, &bv), TBN_E_NULL);
    bad = h; bad.format = TBN_FORMAT_RGB8;
    ASSERT_STATUS(tbn_height_bump(&bad, &o, 0.5f, 0.5f, &bu, &bv), TBN_E_FORMAT);
    bad = h; bad.width = 0;
    ASSERT_STATUS(tbn_height_bump(&bad, &o, 0.5f, 0.5f, &bu, &bv), TBN_E_RANGE);
    bo = o; bo.filter = (tbn_filter)9;
    ASSERT_STATUS(tbn_height_bump(&h, &bo, 0.5f, 0.5f, &bu, &bv), TBN_E_RANGE);
    bo = o; bo.strength = NAN;
    ASSERT_STATUS(tbn_height_bump(&h, &bo, 0.5f, 0.5f, &bu, &bv), TBN_E_RANGE);
    bo = o; bo.green = (tbn_green)5;
    ASSERT_STATUS(tbn_height_bump(&h, &bo, 0.5f, 0.5f, &bu, &bv), TBN_E_RANGE);
    ASSERT_STATUS(tbn_height_bump(&h, &o, NAN, 0.5f, &bu, &bv), TBN_E_RANGE);
    ASSERT_STATUS(tbn_height_bump(&h, &o, 0.5f, INFINITY, &bu, &bv), TBN_E_RANGE);
    ASSERT_STATUS(tbn_height_bump(&h, &o, -INFINITY, 0.5f, &bu, &bv), TBN_E_RANGE);
    ck_assert(bu == 7 && bv == 7);
    /* a flat map: zero slopes, with NULL options too */
    ASSERT_STATUS(tbn_height_bump(&h, NULL, 0.3f, 0.9f, &bu, &bv), TBN_OK);
    ck_assert(bu == 0 && bv == 0);
    free_image(&h);
}
END_TEST

static Suite *height_suite(void)
{
    Suite *s = suite_create("height");
    TCase *core = tcase_create("core");
    TCase *limits = tcase_create("limits");
    tcase_set_timeout(core, 60);
    tcase_add_test(core, options_default);
    tcase_add_loop_test(core, flat_map_every_filter_and_format, 0, FILTER_COUNT * OUTPUT_COUNT);
    tcase_add_loop_test(core, ramp_along_x_every_filter, 0, 2 * FILTER_COUNT);
    tcase_add_loop_test(core, ramp_along_y_every_filter, 0, 2 * FILTER_COUNT);
    tcase_add_test(core, r8_and_r16_scaling);
    tcase_add_loop_test(core, periodic_wave_across_repeat_seam, 0, FILTER_COUNT);
    tcase_add_loop_test(core, clamp_mirror_repeat_edges_by_hand, 0,
                        (int)(2 * (sizeof edge_cases / sizeof edge_cases[0])));
    tcase_add_loop_test(core, integer_outputs_round_the_unit_vector, 0, FILTER_COUNT);
    tcase_add_test(core, green_flip_acts_on_the_signed_value);
    tcase_add_loop_test(core, random_maps_match_the_oracle, 0, FILTER_COUNT * 9);
    tcase_add_loop_test(core, prewitt_green_down_is_directxtex, 0, 2);
    tcase_add_loop_test(core, bands_equal_the_whole_map, 0, 2 * FILTER_COUNT);
    tcase_add_loop_test(core, simd_matches_scalar, 0, 10);
    tcase_add_test(core, r32f_non_finite_heights_read_as_zero);
    tcase_add_test(core, encoders_match_scalar_at_rounding_boundaries);
    tcase_add_test(core, half_up_rounding_shortcut);
    tcase_add_loop_test(core, bump_matches_normal_map_at_centres, 0, 2 * FILTER_COUNT);
    tcase_add_test(core, bump_between_centres_is_bilinear);
    tcase_add_test(limits, bad_arguments_write_nothing);
    tcase_add_test(limits, bad_options_and_rows_write_nothing);
    tcase_add_test(limits, extreme_strengths);
    tcase_add_test(limits, bump_bad_arguments);
    suite_add_tcase(s, core);
    suite_add_tcase(s, limits);
    return s;
}

int main(void)
{
    return test_run_suite(height_suite());
}
