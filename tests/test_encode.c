/* Normal encodings: hand-derived codes, measured accuracy, every code of the
 * small encodings, validation, and the SIMD kernels against the scalar
 * reference. */
#include <config.h>

#include <float.h>

#include "testutil.h"
#include "encode_internal.h"

#define N_ENC 12
#define PI 3.14159265358979323846
#define DEG (180.0 / PI)

static const tbn_encoding all_encodings[N_ENC] = {
    TBN_ENC_UNORM8, TBN_ENC_UNORM16, TBN_ENC_SNORM8, TBN_ENC_SNORM16, TBN_ENC_RG8, TBN_ENC_RG16,
    TBN_ENC_OCT16, TBN_ENC_OCT24, TBN_ENC_OCT32, TBN_ENC_OCT16_PRECISE, TBN_ENC_OCT24_PRECISE,
    TBN_ENC_OCT32_PRECISE
};

static int is_rg(tbn_encoding e)
{
    return e == TBN_ENC_RG8 || e == TBN_ENC_RG16;
}

/* Angle in radians between two vectors, in double: atan2 keeps small angles accurate. */
static double angle_between(const float a[3], const double b[3])
{
    double x = (double)a[0], y = (double)a[1], z = (double)a[2], c[3];
    c[0] = y * b[2] - z * b[1];
    c[1] = z * b[0] - x * b[2];
    c[2] = x * b[1] - y * b[0];
    return atan2(sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]), x * b[0] + y * b[1] + z * b[2]);
}

/* A unit vector uniform on the sphere (upper hemisphere only if upper). */
static void random_unit(uint64_t *rng, int upper, float out[3])
{
    double z = upper ? test_rand_unit(rng) : 2.0 * test_rand_unit(rng) - 1.0;
    double phi = 2.0 * PI * test_rand_unit(rng), r = sqrt(1.0 - z * z);
    out[0] = (float)(r * cos(phi));
    out[1] = (float)(r * sin(phi));
    out[2] = (float)z;
}

/* ---- Hand-derived codes ----
 * Each row follows from API.md's byte layouts in exact arithmetic, e.g.
 * UNORM8 of +X: x = round((0.5 + 0.5) 255) = 255, y = z = round(127.5) = 128;
 * OCT16 of D2 = (1, -1, 0)/sqrt 2: e = (1/2, -1/2), 63.5 rounds away to 64 = 0x40
 * and -64 = 0xC0; OCT16 of -Z: e folds to (1, 1), so (127, 127); OCT24 of D1
 * = (1, 1, 1)/sqrt 3: e = (1/3, 1/3), 2047 / 3 = 682.3 -> 682 = 0x2AA in both
 * fields: word 0x2AA2AA, bytes AA A2 2A. The precise rows compare the four
 * neighbours' decoded angles in double; rows where two neighbours tie (the
 * symmetric diagonals D1-D3) are left out. D6 and D7 are vectors where the
 * precise OCT16 code differs from the rounded one:
 * D6 (-9, -8, -4)/sqrt 161 rounds to (-79, -73), 0.711 deg off; (-79, -72) is 0.526 deg off.
 * D7 (-9, -8, 2)/sqrt 149 rounds to (-60, -53), 0.520 deg off; (-60, -54) is 0.448 deg off. */
enum { V_PX, V_NX, V_PY, V_NY, V_PZ, V_NZ, V_D1, V_D2, V_D3, V_D4, V_D5, V_D6, V_D7, V_COUNT };
static const double hand_vectors[V_COUNT][3] = {
    { 1, 0, 0 }, { -1, 0, 0 }, { 0, 1, 0 }, { 0, -1, 0 }, { 0, 0, 1 }, { 0, 0, -1 },
    { 1, 1, 1 }, { 1, -1, 0 }, { -1, -1, -1 }, { 3, 2, 6 }, { -2, 3, -6 }, { -9, -8, -4 }, { -9, -8, 2 }
};

typedef struct hand_code {
    tbn_encoding encoding;
    int vector;
    unsigned char bytes[6];
} hand_code;

static const hand_code hand_codes[] = {
    /* TBN_ENC_UNORM8 */
    { TBN_ENC_UNORM8, V_PX, { 0xFF, 0x80, 0x80 } },
    { TBN_ENC_UNORM8, V_NX, { 0x00, 0x80, 0x80 } },
    { TBN_ENC_UNORM8, V_PY, { 0x80, 0xFF, 0x80 } },
    { TBN_ENC_UNORM8, V_NY, { 0x80, 0x00, 0x80 } },
    { TBN_ENC_UNORM8, V_PZ, { 0x80, 0x80, 0xFF } },
    { TBN_ENC_UNORM8, V_NZ, { 0x80, 0x80, 0x00 } },
    { TBN_ENC_UNORM8, V_D1, { 0xC9, 0xC9, 0xC9 } },
    { TBN_ENC_UNORM8, V_D2, { 0xDA, 0x25, 0x80 } },
    { TBN_ENC_UNORM8, V_D3, { 0x36, 0x36, 0x36 } },
    { TBN_ENC_UNORM8, V_D4, { 0xB6, 0xA4, 0xED } },
    { TBN_ENC_UNORM8, V_D5, { 0x5B, 0xB6, 0x12 } },
    { TBN_ENC_UNORM8, V_D6, { 0x25, 0x2F, 0x57 } },
    { TBN_ENC_UNORM8, V_D7, { 0x21, 0x2C, 0x94 } },
    /* TBN_ENC_UNORM16 */
    { TBN_ENC_UNORM16, V_PX, { 0xFF, 0xFF, 0x00, 0x80, 0x00, 0x80 } },
    { TBN_ENC_UNORM16, V_NX, { 0x00, 0x00, 0x00, 0x80, 0x00, 0x80 } },
    { TBN_ENC_UNORM16, V_PY, { 0x00, 0x80, 0xFF, 0xFF, 0x00, 0x80 } },
    { TBN_ENC_UNORM16, V_NY, { 0x00, 0x80, 0x00, 0x00, 0x00, 0x80 } },
    { TBN_ENC_UNORM16, V_PZ, { 0x00, 0x80, 0x00, 0x80, 0xFF, 0xFF } },
    { TBN_ENC_UNORM16, V_NZ, { 0x00, 0x80, 0x00, 0x80, 0x00, 0x00 } },
    { TBN_ENC_UNORM16, V_D1, { 0xE6, 0xC9, 0xE6, 0xC9, 0xE6, 0xC9 } },
    { TBN_ENC_UNORM16, V_D2, { 0x82, 0xDA, 0x7D, 0x25, 0x00, 0x80 } },
    { TBN_ENC_UNORM16, V_D3, { 0x19, 0x36, 0x19, 0x36, 0x19, 0x36 } },
    { TBN_ENC_UNORM16, V_D4, { 0xDB, 0xB6, 0x92, 0xA4, 0xB6, 0xED } },
    { TBN_ENC_UNORM16, V_D5, { 0x6D, 0x5B, 0xDB, 0xB6, 0x49, 0x12 } },
    { TBN_ENC_UNORM16, V_D6, { 0x36, 0x25, 0x4C, 0x2F, 0xA6, 0x57 } },
    { TBN_ENC_UNORM16, V_D7, { 0xA0, 0x21, 0x1C, 0x2C, 0xF8, 0x94 } },
    /* TBN_ENC_SNORM8 */
    { TBN_ENC_SNORM8, V_PX, { 0x7F, 0x00, 0x00 } },
    { TBN_ENC_SNORM8, V_NX, { 0x81, 0x00, 0x00 } },
    { TBN_ENC_SNORM8, V_PY, { 0x00, 0x7F, 0x00 } },
    { TBN_ENC_SNORM8, V_NY, { 0x00, 0x81, 0x00 } },
    { TBN_ENC_SNORM8, V_PZ, { 0x00, 0x00, 0x7F } },
    { TBN_ENC_SNORM8, V_NZ, { 0x00, 0x00, 0x81 } },
    { TBN_ENC_SNORM8, V_D1, { 0x49, 0x49, 0x49 } },
    { TBN_ENC_SNORM8, V_D2, { 0x5A, 0xA6, 0x00 } },
    { TBN_ENC_SNORM8, V_D3, { 0xB7, 0xB7, 0xB7 } },
    { TBN_ENC_SNORM8, V_D4, { 0x36, 0x24, 0x6D } },
    { TBN_ENC_SNORM8, V_D5, { 0xDC, 0x36, 0x93 } },
    { TBN_ENC_SNORM8, V_D6, { 0xA6, 0xB0, 0xD8 } },
    { TBN_ENC_SNORM8, V_D7, { 0xA2, 0xAD, 0x15 } },
    /* TBN_ENC_SNORM16 */
    { TBN_ENC_SNORM16, V_PX, { 0xFF, 0x7F, 0x00, 0x00, 0x00, 0x00 } },
    { TBN_ENC_SNORM16, V_NX, { 0x01, 0x80, 0x00, 0x00, 0x00, 0x00 } },
    { TBN_ENC_SNORM16, V_PY, { 0x00, 0x00, 0xFF, 0x7F, 0x00, 0x00 } },
    { TBN_ENC_SNORM16, V_NY, { 0x00, 0x00, 0x01, 0x80, 0x00, 0x00 } },
    { TBN_ENC_SNORM16, V_PZ, { 0x00, 0x00, 0x00, 0x00, 0xFF, 0x7F } },
    { TBN_ENC_SNORM16, V_NZ, { 0x00, 0x00, 0x00, 0x00, 0x01, 0x80 } },
    { TBN_ENC_SNORM16, V_D1, { 0xE6, 0x49, 0xE6, 0x49, 0xE6, 0x49 } },
    { TBN_ENC_SNORM16, V_D2, { 0x82, 0x5A, 0x7E, 0xA5, 0x00, 0x00 } },
    { TBN_ENC_SNORM16, V_D3, { 0x1A, 0xB6, 0x1A, 0xB6, 0x1A, 0xB6 } },
    { TBN_ENC_SNORM16, V_D4, { 0xDB, 0x36, 0x92, 0x24, 0xB6, 0x6D } },
    { TBN_ENC_SNORM16, V_D5, { 0x6E, 0xDB, 0xDB, 0x36, 0x4A, 0x92 } },
    { TBN_ENC_SNORM16, V_D6, { 0x36, 0xA5, 0x4D, 0xAF, 0xA6, 0xD7 } },
    { TBN_ENC_SNORM16, V_D7, { 0xA1, 0xA1, 0x1D, 0xAC, 0xF9, 0x14 } },
    /* TBN_ENC_RG8 */
    { TBN_ENC_RG8, V_PX, { 0xFF, 0x80 } },
    { TBN_ENC_RG8, V_NX, { 0x00, 0x80 } },
    { TBN_ENC_RG8, V_PY, { 0x80, 0xFF } },
    { TBN_ENC_RG8, V_NY, { 0x80, 0x00 } },
    { TBN_ENC_RG8, V_PZ, { 0x80, 0x80 } },
    { TBN_ENC_RG8, V_NZ, { 0x80, 0x80 } },
    { TBN_ENC_RG8, V_D1, { 0xC9, 0xC9 } },
    { TBN_ENC_RG8, V_D2, { 0xDA, 0x25 } },
    { TBN_ENC_RG8, V_D3, { 0x36, 0x36 } },
    { TBN_ENC_RG8, V_D4, { 0xB6, 0xA4 } },
    { TBN_ENC_RG8, V_D5, { 0x5B, 0xB6 } },
    { TBN_ENC_RG8, V_D6, { 0x25, 0x2F } },
    { TBN_ENC_RG8, V_D7, { 0x21, 0x2C } },
    /* TBN_ENC_RG16 */
    { TBN_ENC_RG16, V_PX, { 0xFF, 0xFF, 0x00, 0x80 } },
    { TBN_ENC_RG16, V_NX, { 0x00, 0x00, 0x00, 0x80 } },
    { TBN_ENC_RG16, V_PY, { 0x00, 0x80, 0xFF, 0xFF } },
    { TBN_ENC_RG16, V_NY, { 0x00, 0x80, 0x00, 0x00 } },
    { TBN_ENC_RG16, V_PZ, { 0x00, 0x80, 0x00, 0x80 } },
    { TBN_ENC_RG16, V_NZ, { 0x00, 0x80, 0x00, 0x80 } },
    { TBN_ENC_RG16, V_D1, { 0xE6, 0xC9, 0xE6, 0xC9 } },
    { TBN_ENC_RG16, V_D2, { 0x82, 0xDA, 0x7D, 0x25 } },
    { TBN_ENC_RG16, V_D3, { 0x19, 0x36, 0x19, 0x36 } },
    { TBN_ENC_RG16, V_D4, { 0xDB, 0xB6, 0x92, 0xA4 } },
    { TBN_ENC_RG16, V_D5, { 0x6D, 0x5B, 0xDB, 0xB6 } },
    { TBN_ENC_RG16, V_D6, { 0x36, 0x25, 0x4C, 0x2F } },
    { TBN_ENC_RG16, V_D7, { 0xA0, 0x21, 0x1C, 0x2C } },
    /* TBN_ENC_OCT16 */
    { TBN_ENC_OCT16, V_PX, { 0x7F, 0x00 } },
    { TBN_ENC_OCT16, V_NX, { 0x81, 0x00 } },
    { TBN_ENC_OCT16, V_PY, { 0x00, 0x7F } },
    { TBN_ENC_OCT16, V_NY, { 0x00, 0x81 } },
    { TBN_ENC_OCT16, V_PZ, { 0x00, 0x00 } },
    { TBN_ENC_OCT16, V_NZ, { 0x7F, 0x7F } },
    { TBN_ENC_OCT16, V_D1, { 0x2A, 0x2A } },
    { TBN_ENC_OCT16, V_D2, { 0x40, 0xC0 } },
    { TBN_ENC_OCT16, V_D3, { 0xAB, 0xAB } },
    { TBN_ENC_OCT16, V_D4, { 0x23, 0x17 } },
    { TBN_ENC_OCT16, V_D5, { 0xA4, 0x68 } },
    { TBN_ENC_OCT16, V_D6, { 0xB1, 0xB7 } },
    { TBN_ENC_OCT16, V_D7, { 0xC4, 0xCB } },
    /* TBN_ENC_OCT24 */
    { TBN_ENC_OCT24, V_PX, { 0xFF, 0x07, 0x00 } },
    { TBN_ENC_OCT24, V_NX, { 0x01, 0x08, 0x00 } },
    { TBN_ENC_OCT24, V_PY, { 0x00, 0xF0, 0x7F } },
    { TBN_ENC_OCT24, V_NY, { 0x00, 0x10, 0x80 } },
    { TBN_ENC_OCT24, V_PZ, { 0x00, 0x00, 0x00 } },
    { TBN_ENC_OCT24, V_NZ, { 0xFF, 0xF7, 0x7F } },
    { TBN_ENC_OCT24, V_D1, { 0xAA, 0xA2, 0x2A } },
    { TBN_ENC_OCT24, V_D2, { 0x00, 0x04, 0xC0 } },
    { TBN_ENC_OCT24, V_D3, { 0xAB, 0xBA, 0xAA } },
    { TBN_ENC_OCT24, V_D4, { 0x2E, 0x42, 0x17 } },
    { TBN_ENC_OCT24, V_D5, { 0x2F, 0xBA, 0x68 } },
    { TBN_ENC_OCT24, V_D6, { 0x0D, 0xEB, 0xB6 } },
    { TBN_ENC_OCT24, V_D7, { 0x36, 0x2C, 0xCA } },
    /* TBN_ENC_OCT32 */
    { TBN_ENC_OCT32, V_PX, { 0xFF, 0x7F, 0x00, 0x00 } },
    { TBN_ENC_OCT32, V_NX, { 0x01, 0x80, 0x00, 0x00 } },
    { TBN_ENC_OCT32, V_PY, { 0x00, 0x00, 0xFF, 0x7F } },
    { TBN_ENC_OCT32, V_NY, { 0x00, 0x00, 0x01, 0x80 } },
    { TBN_ENC_OCT32, V_PZ, { 0x00, 0x00, 0x00, 0x00 } },
    { TBN_ENC_OCT32, V_NZ, { 0xFF, 0x7F, 0xFF, 0x7F } },
    { TBN_ENC_OCT32, V_D1, { 0xAA, 0x2A, 0xAA, 0x2A } },
    { TBN_ENC_OCT32, V_D2, { 0x00, 0x40, 0x00, 0xC0 } },
    { TBN_ENC_OCT32, V_D3, { 0xAB, 0xAA, 0xAB, 0xAA } },
    { TBN_ENC_OCT32, V_D4, { 0xE8, 0x22, 0x46, 0x17 } },
    { TBN_ENC_OCT32, V_D5, { 0xE9, 0xA2, 0xB9, 0x68 } },
    { TBN_ENC_OCT32, V_D6, { 0xC4, 0xB0, 0xDC, 0xB6 } },
    { TBN_ENC_OCT32, V_D7, { 0x5F, 0xC3, 0x1B, 0xCA } },
    /* TBN_ENC_OCT16_PRECISE */
    { TBN_ENC_OCT16_PRECISE, V_PX, { 0x7F, 0x00 } },
    { TBN_ENC_OCT16_PRECISE, V_NX, { 0x81, 0x00 } },
    { TBN_ENC_OCT16_PRECISE, V_PY, { 0x00, 0x7F } },
    { TBN_ENC_OCT16_PRECISE, V_NY, { 0x00, 0x81 } },
    { TBN_ENC_OCT16_PRECISE, V_PZ, { 0x00, 0x00 } },
    { TBN_ENC_OCT16_PRECISE, V_NZ, { 0x7F, 0x7F } },
    /* D1: tie between neighbours, not checked */
    /* D2: tie between neighbours, not checked */
    /* D3: tie between neighbours, not checked */
    { TBN_ENC_OCT16_PRECISE, V_D4, { 0x23, 0x17 } },
    { TBN_ENC_OCT16_PRECISE, V_D5, { 0xA4, 0x68 } },
    { TBN_ENC_OCT16_PRECISE, V_D6, { 0xB1, 0xB8 } },
    { TBN_ENC_OCT16_PRECISE, V_D7, { 0xC4, 0xCA } },
    /* TBN_ENC_OCT24_PRECISE */
    { TBN_ENC_OCT24_PRECISE, V_PX, { 0xFF, 0x07, 0x00 } },
    { TBN_ENC_OCT24_PRECISE, V_NX, { 0x01, 0x08, 0x00 } },
    { TBN_ENC_OCT24_PRECISE, V_PY, { 0x00, 0xF0, 0x7F } },
    { TBN_ENC_OCT24_PRECISE, V_NY, { 0x00, 0x10, 0x80 } },
    { TBN_ENC_OCT24_PRECISE, V_PZ, { 0x00, 0x00, 0x00 } },
    { TBN_ENC_OCT24_PRECISE, V_NZ, { 0xFF, 0xF7, 0x7F } },
    /* D1: tie between neighbours, not checked */
    /* D2: tie between neighbours, not checked */
    /* D3: tie between neighbours, not checked */
    { TBN_ENC_OCT24_PRECISE, V_D4, { 0x2E, 0x42, 0x17 } },
    { TBN_ENC_OCT24_PRECISE, V_D5, { 0x2F, 0xBA, 0x68 } },
    { TBN_ENC_OCT24_PRECISE, V_D6, { 0x0D, 0xEB, 0xB6 } },
    { TBN_ENC_OCT24_PRECISE, V_D7, { 0x36, 0x2C, 0xCA } },
    /* TBN_ENC_OCT32_PRECISE */
    { TBN_ENC_OCT32_PRECISE, V_PX, { 0xFF, 0x7F, 0x00, 0x00 } },
    { TBN_ENC_OCT32_PRECISE, V_NX, { 0x01, 0x80, 0x00, 0x00 } },
    { TBN_ENC_OCT32_PRECISE, V_PY, { 0x00, 0x00, 0xFF, 0x7F } },
    { TBN_ENC_OCT32_PRECISE, V_NY, { 0x00, 0x00, 0x01, 0x80 } },
    { TBN_ENC_OCT32_PRECISE, V_PZ, { 0x00, 0x00, 0x00, 0x00 } },
    { TBN_ENC_OCT32_PRECISE, V_NZ, { 0xFF, 0x7F, 0xFF, 0x7F } },
    /* D1: tie between neighbours, not checked */
    /* D2: tie between neighbours, not checked */
    /* D3: tie between neighbours, not checked */
    { TBN_ENC_OCT32_PRECISE, V_D4, { 0xE8, 0x22, 0x46, 0x17 } },
    { TBN_ENC_OCT32_PRECISE, V_D5, { 0xE9, 0xA2, 0xB9, 0x68 } },
    { TBN_ENC_OCT32_PRECISE, V_D6, { 0xC4, 0xB0, 0xDC, 0xB6 } },
    { TBN_ENC_OCT32_PRECISE, V_D7, { 0x5F, 0xC3, 0x1B, 0xCA } },
};

START_TEST(hand_derived_codes)
{
    const hand_code *h = &hand_codes[_i];
    const double *v = hand_vectors[h->vector];
    double len = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    float n[3] = { (float)(v[0] / len), (float)(v[1] / len), (float)(v[2] / len) }, back[3];
    unsigned char out[6] = { 0 };
    size_t size = tbn_encoding_size(h->encoding), k;
    double unit[3] = { v[0] / len, v[1] / len, v[2] / len };
    ASSERT_STATUS(tbn_encode_normals(h->encoding, n, 1, 0, out), TBN_OK);
    for (k = 0; k < size; k++)
        ck_assert_msg(out[k] == h->bytes[k], "encoding %d vector %d byte %zu: 0x%02X, expected 0x%02X",
                      (int)h->encoding, h->vector, k, out[k], h->bytes[k]);
    /* Decoding the expected bytes comes back within the encoding's half step. */
    ASSERT_STATUS(tbn_decode_normals(h->encoding, h->bytes, 1, back, 0), TBN_OK);
    if (!(is_rg(h->encoding) && v[2] < 0))
        ck_assert_msg(angle_between(back, unit) * DEG < 7.0, "decoded %g %g %g", (double)back[0], (double)back[1],
                      (double)back[2]);
}
END_TEST

START_TEST(axes_decode_exactly)
{
    /* Codes on an axis decode to the exact axis: the integer-scale vector has
     * two zero components. */
    const tbn_encoding e = all_encodings[_i];
    size_t i;
    for (i = 0; i < sizeof hand_codes / sizeof hand_codes[0]; i++) {
        const hand_code *h = &hand_codes[i];
        float back[3];
        if (h->encoding != e || h->vector > V_NZ || (is_rg(e) && h->vector == V_NZ))
            continue;
        if (e == TBN_ENC_UNORM8 || e == TBN_ENC_UNORM16 || is_rg(e))
            continue; /* the unorm midpoint 128 is not exactly 0 */
        ASSERT_STATUS(tbn_decode_normals(e, h->bytes, 1, back, 0), TBN_OK);
        ASSERT_VEC3_NEAR(back, hand_vectors[h->vector][0], hand_vectors[h->vector][1],
                         hand_vectors[h->vector][2], 0);
    }
}
END_TEST

START_TEST(sizes)
{
    static const size_t expected[N_ENC] = { 3, 6, 3, 6, 2, 4, 2, 3, 4, 2, 3, 4 };
    int i;
    for (i = 0; i < N_ENC; i++)
        ck_assert_uint_eq(tbn_encoding_size(all_encodings[i]), expected[i]);
    ck_assert_uint_eq(tbn_encoding_size((tbn_encoding)12), 0);
    ck_assert_uint_eq(tbn_encoding_size((tbn_encoding)-1), 0);
}
END_TEST

/* ---- Accuracy over random vectors ----
 * Maximum bounds, from the layouts (h is half a quantisation step):
 * UNORM, SNORM: each component is off by at most h (1 / max, resp.
 * 0.5 / max), so the error vector is at most h sqrt 3 long and the angle at
 * most asin(h sqrt 3): 0.3891, 0.001514, 0.3906, 0.001514 deg.
 * RG (upper hemisphere, the only one it holds): near the equator the
 * rebuilt z = sqrt(1 - x^2 - y^2) is off by up to sqrt(2 sqrt 2 h) with
 * h = 1 / max, plus h sqrt 2 from x and y: 6.48 and 0.378 deg.
 * OCT rounded: e is off by at most (h, h), h = 0.5 / M, and the map from e
 * to the sphere stretches most, by 3, along the diagonal at the face centres
 * e = (+-1/3, +-1/3): 3 sqrt 2 h = 2.1213 / M rad: 0.9570, 0.05938, 0.003709 deg
 * (first order; the maxima of a 4M-vector sample, 0.95, 0.059 and 0.0037,
 * sit just under these).
 * OCT precise: no closed form; the maxima of a 4M-vector sample (0.64,
 * 0.039, 0.0025) with 1% allowed (a different million vectors reaches a
 * slightly different maximum of the same function).
 * Mean bounds: for a point uniform in a square quantisation cell the mean
 * distance to the centre is 0.54 of the maximum (0.556 in a cube), so
 * 0.6 of the maximum bound. RG: the rebuilt z amplifies an x, y error of
 * about h by 1 / z; integrated over the hemisphere (z uniform) down to where
 * the square root takes over, that is of order h ln(1 / h): 0.6 h ln(1 / h). */
static const double max_bound_deg[N_ENC] = { 0.3891, 0.001514, 0.3906, 0.001515, 6.48, 0.378,
                                             0.9570, 0.05938, 0.003709, 0.64 * 1.01, 0.039 * 1.01,
                                             0.0025 * 1.01 };

static double mean_bound_deg(int i)
{
    if (i == 4 || i == 5) {
        double h = i == 4 ? 1.0 / 255 : 1.0 / 65535;
        return 0.6 * h * log(1.0 / h) * DEG;
    }
    return 0.6 * max_bound_deg[i];
}

enum { ACCURACY_VECTORS = 1 << 20, CHUNK = 1 << 14 };

START_TEST(accuracy_over_a_million_vectors)
{
    const tbn_encoding e = all_encodings[_i];
    const size_t size = tbn_encoding_size(e);
    static float in[CHUNK][3], out[CHUNK][3];
    static unsigned char codes[CHUNK * 6];
    uint64_t rng = 0x9E3779B97F4A7C15ULL;
    double sum = 0, worst = 0;
    size_t done, i;
    for (done = 0; done < ACCURACY_VECTORS; done += CHUNK) {
        for (i = 0; i < CHUNK; i++)
            random_unit(&rng, is_rg(e), in[i]);
        ASSERT_STATUS(tbn_encode_normals(e, &in[0][0], CHUNK, 0, codes), TBN_OK);
        ASSERT_STATUS(tbn_decode_normals(e, codes, CHUNK, &out[0][0], 0), TBN_OK);
        for (i = 0; i < CHUNK; i++) {
            double ref[3] = { (double)in[i][0], (double)in[i][1], (double)in[i][2] };
            double a = angle_between(out[i], ref) * DEG;
            sum += a;
            if (a > worst)
                worst = a;
        }
    }
    (void)size;
    ck_assert_msg(worst <= max_bound_deg[_i], "encoding %d: max %.6g deg > %.6g", (int)e, worst,
                  max_bound_deg[_i]);
    ck_assert_msg(sum / ACCURACY_VECTORS <= mean_bound_deg(_i), "encoding %d: mean %.6g deg > %.6g", (int)e,
                  sum / ACCURACY_VECTORS, mean_bound_deg(_i));
    /* Not vacuous: a real quantiser has some error. */
    ck_assert(worst > 0);
}
END_TEST

/* ---- Every code decodes to a unit vector ---- */

/* Check records every assertion it runs, so loops over millions of codes test
 * with plain comparisons and assert once on the worst case. */
static void check_unit_lengths(const float *n, size_t count, const char *what)
{
    size_t i, worst_i = 0;
    double worst = 0;
    for (i = 0; i < count; i++) {
        double x = (double)n[3 * i], y = (double)n[3 * i + 1], z = (double)n[3 * i + 2];
        double l = sqrt(x * x + y * y + z * z);
        if (!(fabs(l - 1.0) <= worst)) {
            worst = fabs(l - 1.0);
            worst_i = i;
        }
    }
    ck_assert_msg(worst <= 4e-7, "%s code %zu: length off by %.3g", what, worst_i, worst);
}

/* All 2^16 codes of the 2-byte encodings, all 2^24 of the 3-byte ones; for
 * the 4- and 6-byte ones every value of the first 16-bit field against 64
 * stratified values of the rest. */
START_TEST(every_code_is_unit_length)
{
    const tbn_encoding e = all_encodings[_i];
    const size_t size = tbn_encoding_size(e);
    static unsigned char codes[65536 * 6];
    static float out[65536 * 3];
    uint64_t rng = 77;
    uint32_t outer, outer_count = size == 2 ? 1 : (size == 3 ? 256 : 64), i;
    for (outer = 0; outer < outer_count; outer++) {
        for (i = 0; i < 65536; i++) {
            unsigned char *c = codes + i * size;
            if (size == 2) {
                c[0] = (unsigned char)i; c[1] = (unsigned char)(i >> 8);
            } else if (size == 3) {
                c[0] = (unsigned char)i; c[1] = (unsigned char)(i >> 8); c[2] = (unsigned char)outer;
            } else {
                uint32_t rest = outer * 1024u + (uint32_t)(test_rand_next(&rng) % 1024u);
                c[0] = (unsigned char)i; c[1] = (unsigned char)(i >> 8);
                c[2] = (unsigned char)rest; c[3] = (unsigned char)(rest >> 8);
                if (size == 6) {
                    uint32_t z = (uint32_t)test_rand_next(&rng);
                    c[4] = (unsigned char)z; c[5] = (unsigned char)(z >> 8);
                }
            }
        }
        ASSERT_STATUS(tbn_decode_normals(e, codes, 65536, out, 0), TBN_OK);
        check_unit_lengths(out, 65536, "code");
    }
}
END_TEST

START_TEST(most_negative_field_reads_as_minus_one)
{
    /* int8 -128 = 0x80 reads as -127; int16 -32768 as -32767; OCT24 -2048 as -2047. */
    const unsigned char s8[2][3] = { { 0x80, 0, 0 }, { 0x81, 0, 0 } };
    const unsigned char s16[2][6] = { { 0, 0x80, 0, 0, 0, 0 }, { 1, 0x80, 0, 0, 0, 0 } };
    const unsigned char o16[2][2] = { { 0x80, 0x10 }, { 0x81, 0x10 } };
    const unsigned char o24[2][3] = { { 0x00, 0x08, 0x01 }, { 0x01, 0x08, 0x01 } };
    const unsigned char o32[2][4] = { { 0, 0x80, 5, 0 }, { 1, 0x80, 5, 0 } };
    float a[3], b[3];
    ASSERT_STATUS(tbn_decode_normals(TBN_ENC_SNORM8, s8[0], 1, a, 0), TBN_OK);
    ASSERT_STATUS(tbn_decode_normals(TBN_ENC_SNORM8, s8[1], 1, b, 0), TBN_OK);
    ck_assert(memcmp(a, b, sizeof a) == 0);
    ASSERT_VEC3_NEAR(a, -1, 0, 0, 0);
    ASSERT_STATUS(tbn_decode_normals(TBN_ENC_SNORM16, s16[0], 1, a, 0), TBN_OK);
    ASSERT_STATUS(tbn_decode_normals(TBN_ENC_SNORM16, s16[1], 1, b, 0), TBN_OK);
    ck_assert(memcmp(a, b, sizeof a) == 0);
    ASSERT_STATUS(tbn_decode_normals(TBN_ENC_OCT16, o16[0], 1, a, 0), TBN_OK);
    ASSERT_STATUS(tbn_decode_normals(TBN_ENC_OCT16, o16[1], 1, b, 0), TBN_OK);
    ck_assert(memcmp(a, b, sizeof a) == 0);
    ASSERT_STATUS(tbn_decode_normals(TBN_ENC_OCT24, o24[0], 1, a, 0), TBN_OK);
    ASSERT_STATUS(tbn_decode_normals(TBN_ENC_OCT24, o24[1], 1, b, 0), TBN_OK);
    ck_assert(memcmp(a, b, sizeof a) == 0);
    ASSERT_STATUS(tbn_decode_normals(TBN_ENC_OCT32, o32[0], 1, a, 0), TBN_OK);
    ASSERT_STATUS(tbn_decode_normals(TBN_ENC_OCT32, o32[1], 1, b, 0), TBN_OK);
    ck_assert(memcmp(a, b, sizeof a) == 0);
}
END_TEST

START_TEST(snorm_zero_code_decodes_as_plus_z)
{
    const unsigned char zero[6] = { 0 };
    float n[3];
    ASSERT_STATUS(tbn_decode_normals(TBN_ENC_SNORM8, zero, 1, n, 0), TBN_OK);
    ASSERT_VEC3_NEAR(n, 0, 0, 1, 0);
    ASSERT_STATUS(tbn_decode_normals(TBN_ENC_SNORM16, zero, 1, n, 0), TBN_OK);
    ASSERT_VEC3_NEAR(n, 0, 0, 1, 0);
}
END_TEST

START_TEST(rg_codes_outside_the_disc_land_on_the_equator)
{
    /* (255, 255): x = y = 1, 1 - x^2 - y^2 < 0, so z = 0 and (1, 1, 0) normalised. */
    const unsigned char c[2] = { 255, 255 };
    float n[3];
    ASSERT_STATUS(tbn_decode_normals(TBN_ENC_RG8, c, 1, n, 0), TBN_OK);
    ASSERT_VEC3_NEAR(n, 0.70710678, 0.70710678, 0, 1e-7);
}
END_TEST

/* ---- Inputs that are not unit vectors ---- */

START_TEST(length_does_not_matter)
{
    const tbn_encoding e = all_encodings[_i];
    static const float scales[] = { 3.0f, 1e-3f, 1e-20f, 1e-40f, 1e20f, 3e38f };
    uint64_t rng = 99;
    int r;
    size_t s, size = tbn_encoding_size(e);
    for (r = 0; r < 200; r++) {
        float n[3], m[3];
        unsigned char a[6], b[6];
        random_unit(&rng, 0, n);
        /* Dyadic components scale exactly, so every scale names the same direction. */
        n[0] = ldexpf(roundf(ldexpf(n[0], 10)), -10);
        n[1] = ldexpf(roundf(ldexpf(n[1], 10)), -10);
        n[2] = ldexpf(roundf(ldexpf(n[2], 10)), -10);
        ASSERT_STATUS(tbn_encode_normals(e, n, 1, 0, a), TBN_OK);
        for (s = 0; s < sizeof scales / sizeof scales[0]; s++) {
            float p = ldexpf(1.0f, ilogbf(scales[s]));
            m[0] = n[0] * p; m[1] = n[1] * p; m[2] = n[2] * p;
            if (scales[s] == 1e-40f && (m[0] * 0x1p40f != n[0] * p * 0x1p40f))
                continue;
            ASSERT_STATUS(tbn_encode_normals(e, m, 1, 0, b), TBN_OK);
            if (e >= TBN_ENC_OCT16 && e <= TBN_ENC_OCT32) {
                /* The L1 projection is exact for dyadic inputs at any scale. */
                ck_assert_msg(memcmp(a, b, size) == 0, "encoding %d, scale %g: codes differ", (int)e,
                              (double)scales[s]);
            } else if (memcmp(a, b, size) != 0) {
                /* Normalisation (and the precise search) round differently at each scale:
                 * the two codes must then be equally good, within float resolution. */
                float da[3], db[3];
                double ref[3] = { (double)n[0], (double)n[1], (double)n[2] }, ea, eb;
                ASSERT_STATUS(tbn_decode_normals(e, a, 1, da, 0), TBN_OK);
                ASSERT_STATUS(tbn_decode_normals(e, b, 1, db, 0), TBN_OK);
                ea = angle_between(da, ref);
                eb = angle_between(db, ref);
                if (e >= TBN_ENC_OCT16_PRECISE)
                    ck_assert_msg(fabs(ea - eb) <= 2e-7, "encoding %d scale %g: %g vs %g rad", (int)e,
                                  (double)scales[s], ea, eb);
                else
                    ck_assert(eb * DEG <= max_bound_deg[_i]);
            }
        }
    }
}
END_TEST

START_TEST(zero_nan_and_inf_encode_as_plus_z)
{
    const tbn_encoding e = all_encodings[_i];
    const float bad[][3] = {
        { 0, 0, 0 }, { -0.0f, -0.0f, -0.0f }, { NAN, 0, 1 }, { 0, NAN, 0 }, { 1, 0, NAN },
        { INFINITY, 0, 0 }, { 0, -INFINITY, 0 }, { 1, 1, INFINITY }, { NAN, NAN, NAN }
    };
    const float plus_z[3] = { 0, 0, 1 };
    unsigned char expected[6], got[6];
    size_t i, size = tbn_encoding_size(e);
    ASSERT_STATUS(tbn_encode_normals(e, plus_z, 1, 0, expected), TBN_OK);
    for (i = 0; i < sizeof hand_codes / sizeof hand_codes[0]; i++)
        if (hand_codes[i].encoding == e && hand_codes[i].vector == V_PZ)
            ck_assert(memcmp(expected, hand_codes[i].bytes, size) == 0);
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        memset(got, 0x5A, sizeof got);
        ASSERT_STATUS(tbn_encode_normals(e, bad[i], 1, 0, got), TBN_OK);
        ck_assert_msg(memcmp(got, expected, size) == 0, "encoding %d, input %zu", (int)e, i);
    }
}
END_TEST

START_TEST(rg_mirrors_the_lower_hemisphere)
{
    uint64_t rng = 5;
    int r, e;
    for (e = TBN_ENC_RG8; e <= TBN_ENC_RG16; e++) {
        for (r = 0; r < 1000; r++) {
            float n[3], m[3], back[3];
            unsigned char a[4], b[4];
            double ref[3];
            random_unit(&rng, 1, n);
            m[0] = n[0]; m[1] = n[1]; m[2] = -n[2];
            ASSERT_STATUS(tbn_encode_normals((tbn_encoding)e, n, 1, 0, a), TBN_OK);
            ASSERT_STATUS(tbn_encode_normals((tbn_encoding)e, m, 1, 0, b), TBN_OK);
            ck_assert(memcmp(a, b, tbn_encoding_size((tbn_encoding)e)) == 0);
            ASSERT_STATUS(tbn_decode_normals((tbn_encoding)e, b, 1, back, 0), TBN_OK);
            ck_assert(back[2] >= 0);
            ref[0] = (double)n[0]; ref[1] = (double)n[1]; ref[2] = (double)n[2];
            ck_assert(angle_between(back, ref) * DEG <= max_bound_deg[e]);
        }
    }
}
END_TEST

/* ---- The precise search ---- */

/* Decoded direction of octahedral fields (a, b) of maximum m, in double, from the definition. */
static void oracle_oct_decode(long a, long b, long m, double out[3])
{
    double x = (double)a / (double)m, y = (double)b / (double)m, z = 1.0 - fabs(x) - fabs(y), l;
    if (z < 0) {
        double fx = (1.0 - fabs(y)) * (x < 0 ? -1 : 1), fy = (1.0 - fabs(x)) * (y < 0 ? -1 : 1);
        x = fx; y = fy;
    }
    l = sqrt(x * x + y * y + z * z);
    out[0] = x / l; out[1] = y / l; out[2] = z / l;
}

static double oracle_angle(const float n[3], long a, long b, long m)
{
    double d[3];
    float f[3];
    oracle_oct_decode(a, b, m, d);
    f[0] = n[0]; f[1] = n[1]; f[2] = n[2];
    return angle_between(f, d);
}

static void read_fields(tbn_encoding e, const unsigned char *c, long *a, long *b)
{
    if (tbn_encoding_size(e) == 2) {
        *a = (signed char)c[0]; *b = (signed char)c[1];
    } else if (tbn_encoding_size(e) == 3) {
        long w = (long)c[0] | (long)c[1] << 8 | (long)c[2] << 16;
        *a = w & 0xFFF; *b = w >> 12;
        if (*a >= 2048) *a -= 4096;
        if (*b >= 2048) *b -= 4096;
    } else {
        *a = (int16_t)(c[0] | c[1] << 8); *b = (int16_t)(c[2] | c[3] << 8);
    }
}

/* Vectors where the fold makes the search subtle: lower hemisphere, near the
 * fold lines x = 0 and y = 0 (where sign flips the folded field), near the
 * equator (where the fold starts) and near -Z (the four corners). */
static void tricky_vector(uint64_t *rng, int kind, float n[3])
{
    double t = 0.02 * (test_rand_unit(rng) - 0.5), v[3], l;
    random_unit(rng, 0, n);
    v[0] = (double)n[0]; v[1] = (double)n[1]; v[2] = -fabs((double)n[2]);
    switch (kind % 5) {
    case 1: v[0] = t; break;
    case 2: v[1] = t; break;
    case 3: v[2] = t; break;
    case 4: v[0] *= 0.02; v[1] *= 0.02; break;
    default: break;
    }
    l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    n[0] = (float)(v[0] / l); n[1] = (float)(v[1] / l); n[2] = (float)(v[2] / l);
}

START_TEST(precise_is_best_of_four_and_never_worse)
{
    static const tbn_encoding pairs[3][2] = { { TBN_ENC_OCT16, TBN_ENC_OCT16_PRECISE },
                                              { TBN_ENC_OCT24, TBN_ENC_OCT24_PRECISE },
                                              { TBN_ENC_OCT32, TBN_ENC_OCT32_PRECISE } };
    static const long maxes[3] = { 127, 2047, 32767 };
    const tbn_encoding nearest = pairs[_i][0], precise = pairs[_i][1];
    const long m = maxes[_i];
    uint64_t rng = 31337;
    double worst_precise = 0;
    int r, improved = 0;
    for (r = 0; r < 200000; r++) {
        float n[3], en[2];
        unsigned char cn[4], cp[4];
        long an, bn, ap, bp, k;
        double a_near, a_prec, best = 10, e2[2];
        tricky_vector(&rng, r, n);
        (void)tbn_encode_normals(nearest, n, 1, 0, cn);
        (void)tbn_encode_normals(precise, n, 1, 0, cp);
        read_fields(nearest, cn, &an, &bn);
        read_fields(precise, cp, &ap, &bp);
        a_near = oracle_angle(n, an, bn, m);
        a_prec = oracle_angle(n, ap, bp, m);
        if (!(a_prec <= a_near + 2e-7))
            ck_abort_msg("precise %ld %ld worse than nearest %ld %ld", ap, bp, an, bn);
        /* Best of the four neighbours of the folded point, found in double. */
        tbn_oct_encode(n, en);
        e2[0] = (double)en[0] * (double)m;
        e2[1] = (double)en[1] * (double)m;
        for (k = 0; k < 4; k++) {
            long a = (long)((k & 1) ? ceil(e2[0]) : floor(e2[0])), b = (long)((k & 2) ? ceil(e2[1]) : floor(e2[1]));
            double ang = oracle_angle(n, a, b, m);
            if (ang < best)
                best = ang;
        }
        if (!(a_prec <= best + 2e-7))
            ck_abort_msg("precise %.9g deg, best neighbour %.9g deg", a_prec * DEG, best * DEG);
        improved += a_prec < a_near - 1e-12;
        if (a_prec > worst_precise)
            worst_precise = a_prec;
    }
    ck_assert(improved > 1000);
    ck_assert_msg(worst_precise * DEG <= max_bound_deg[9 + _i], "worst %.6g deg", worst_precise * DEG);
}
END_TEST

/* ---- Unquantised octahedral map ---- */

START_TEST(oct_map_by_hand)
{
    const float px[3] = { 1, 0, 0 }, nz[3] = { 0, 0, -2 }, d[3] = { 1, -1, 2 }, low[3] = { 1, 2, -1 };
    float e[2], n[3];
    tbn_oct_encode(px, e);
    ASSERT_NEAR(e[0], 1, 0); ASSERT_NEAR(e[1], 0, 0);
    tbn_oct_encode(nz, e);
    ASSERT_NEAR(e[0], 1, 0); ASSERT_NEAR(e[1], 1, 0);
    tbn_oct_encode(d, e);                   /* (1, -1, 2) / 4 */
    ASSERT_NEAR(e[0], 0.25, 0); ASSERT_NEAR(e[1], -0.25, 0);
    tbn_oct_encode(low, e);                 /* p = (1, 2, -1)/4 folds to ((1 - 1/2), (1 - 1/4)) */
    ASSERT_NEAR(e[0], 0.5, 0); ASSERT_NEAR(e[1], 0.75, 0);
    tbn_oct_decode(e, n);
    ASSERT_VEC3_NEAR(n, 1 / sqrt(6.0), 2 / sqrt(6.0), -1 / sqrt(6.0), 2e-7);
    e[0] = 0; e[1] = 0;
    tbn_oct_decode(e, n);
    ASSERT_VEC3_NEAR(n, 0, 0, 1, 0);
    e[0] = NAN; e[1] = 5;                   /* NaN reads as 0, 5 clamps to 1: +Y */
    tbn_oct_decode(e, n);
    ASSERT_VEC3_NEAR(n, 0, 1, 0, 0);
    e[0] = NAN; e[1] = NAN;
    tbn_oct_decode(e, n);
    ASSERT_VEC3_NEAR(n, 0, 0, 1, 0);
    n[0] = NAN; n[1] = 0; n[2] = 0;
    tbn_oct_encode(n, e);
    ASSERT_NEAR(e[0], 0, 0); ASSERT_NEAR(e[1], 0, 0);
    tbn_oct_encode(NULL, e);
    tbn_oct_decode(NULL, n);
    tbn_oct_encode(px, NULL);
    tbn_oct_decode(e, NULL);
}
END_TEST

START_TEST(oct_map_round_trip)
{
    uint64_t rng = 4242;
    int r;
    for (r = 0; r < 100000; r++) {
        float n[3], e[2], back[3];
        double ref[3];
        random_unit(&rng, 0, n);
        tbn_oct_encode(n, e);
        if (!(e[0] >= -1 && e[0] <= 1 && e[1] >= -1 && e[1] <= 1))
            ck_abort_msg("e = %g %g", (double)e[0], (double)e[1]);
        tbn_oct_decode(e, back);
        ref[0] = (double)n[0]; ref[1] = (double)n[1]; ref[2] = (double)n[2];
        if (!(angle_between(back, ref) < 1e-6))
            ck_abort_msg("%g %g %g", (double)n[0], (double)n[1], (double)n[2]);
    }
}
END_TEST

/* ---- SIMD against the scalar reference ---- */

static void fill_inputs(uint64_t *rng, float *v, size_t count)
{
    static const float specials[][3] = {
        { 0, 0, 0 }, { -0.0f, 0, -0.0f }, { NAN, 1, 0 }, { 1, INFINITY, 0 }, { 0, 0, -INFINITY },
        { 1e-40f, 0, 0 }, { 1e-20f, -1e-20f, 1e-20f }, { 3e38f, 3e38f, -3e38f }, { 1, 0, 0 }, { 0, 0, -1 },
        { -0.0f, 0.5f, -0.5f }, { 0.5f, -0.0f, -0.5f }, { 0.70710677f, -0.70710677f, 0 }, { 1, 1, 1 },
        { 0, 0, 1 }, { 0.25f, 0.25f, -0.5f }
    };
    size_t i;
    for (i = 0; i < count; i++) {
        uint64_t pick = test_rand_next(rng) % 8;
        if (pick == 0) {
            memcpy(v + 3 * i, specials[test_rand_next(rng) % (sizeof specials / sizeof specials[0])],
                   3 * sizeof(float));
        } else {
            random_unit(rng, 0, v + 3 * i);
            if (pick == 1) {
                v[3 * i] *= 7.5f; v[3 * i + 1] *= 7.5f; v[3 * i + 2] *= 7.5f;
            }
        }
    }
}

/* level < 0: the public entry points. */
static void enc(int level, tbn_encoding e, const void *n, size_t count, size_t stride, unsigned char *out)
{
    if (level < 0)
        ck_assert_int_eq(tbn_encode_normals(e, (const float *)n, count, stride, out), TBN_OK);
    else
        tbni_encode_at((tbni_level)level, e, n, count, stride, out);
}

static void dec(int level, tbn_encoding e, const unsigned char *in, size_t count, void *n, size_t stride)
{
    if (level < 0)
        ck_assert_int_eq(tbn_decode_normals(e, in, count, (float *)n, stride), TBN_OK);
    else
        tbni_decode_at((tbni_level)level, e, in, count, n, stride);
}

static void compare_kernels(int level, const char *name)
{
    enum { COUNT = 4099 };
    static const size_t strides[] = { 12, 16, 13, 24 };
    uint64_t rng = 2024;
    int ei;
    size_t si, i;
    for (ei = 0; ei < N_ENC; ei++) {
        const tbn_encoding e = all_encodings[ei];
        const size_t size = tbn_encoding_size(e);
        for (si = 0; si < sizeof strides / sizeof strides[0]; si++) {
            const size_t stride = strides[si];
            unsigned char *packed_in = malloc(COUNT * 12), *strided = malloc(COUNT * stride + 1);
            unsigned char *ref = malloc(COUNT * size), *got = malloc(COUNT * size);
            unsigned char *fref = malloc(COUNT * stride + 1), *fgot = malloc(COUNT * stride + 1);
            size_t count;
            fill_inputs(&rng, (float *)packed_in, COUNT);
            for (i = 0; i < COUNT; i++)
                memcpy(strided + 1 + i * stride, packed_in + 12 * i, 12);
            for (count = COUNT; count + 40 > COUNT; count--) {
                const unsigned char *src = stride == 12 ? packed_in : strided + 1;
                tbni_encode_scalar(e, src, count, stride, ref);
                enc(level, e, src, count, stride, got);
                ck_assert_msg(memcmp(ref, got, count * size) == 0, "%s encode, encoding %d, stride %zu, count %zu",
                              name, (int)e, stride, count);
            }
            /* Decode random bytes, so every code pattern appears, -max - 1 included. */
            for (i = 0; i < COUNT * size; i++)
                ref[i] = (unsigned char)test_rand_next(&rng);
            for (count = COUNT; count + 20 > COUNT; count--) {
                memset(fref, 0x33, COUNT * stride + 1);
                memset(fgot, 0x33, COUNT * stride + 1);
                tbni_decode_scalar(e, ref, count, fref + 1, stride);
                dec(level, e, ref, count, fgot + 1, stride);
                ck_assert_msg(memcmp(fref, fgot, COUNT * stride + 1) == 0,
                              "%s decode, encoding %d, stride %zu, count %zu", name, (int)e, stride, count);
            }
            free(packed_in); free(strided); free(ref); free(got); free(fref); free(fgot);
        }
    }
}

START_TEST(simd_matches_scalar_bit_for_bit)
{
    int level;
    /* Each level this build and CPU have, then the public entry points. */
    for (level = TBNI_LEVEL_SSE2; level <= TBNI_LEVEL_BEST; level++)
        if ((int)tbni_level_have((tbni_level)level) == level)
            compare_kernels(level, tbni_level_name((tbni_level)level));
    compare_kernels(-1, "public");
#if defined(TBNI_SSE2)
    ck_assert(tbni_level_have(TBNI_LEVEL_BEST) >= TBNI_LEVEL_SSE2);
#endif
}
END_TEST

/* Arrays of 2M normals and more are decoded with streaming stores after a
 * scalar peel to the store alignment: the same bits, whatever the alignment. */
START_TEST(large_arrays_decode_identically)
{
    static const tbn_encoding which[] = { TBN_ENC_OCT16, TBN_ENC_OCT32, TBN_ENC_UNORM8 };
    const size_t count = ((size_t)1 << 21) + 13;
    const tbn_encoding e = which[_i % 3];
    const size_t size = tbn_encoding_size(e), offset = 4 * (size_t)(_i / 3);
    unsigned char *codes = malloc(count * size), *ref = malloc(count * 12 + 64), *got = malloc(count * 12 + 64);
    uint64_t rng = 1234;
    size_t i;
    ck_assert(codes && ref && got);
    for (i = 0; i < count * size; i++)
        codes[i] = (unsigned char)test_rand_next(&rng);
    memset(ref, 0x44, count * 12 + 64);
    memset(got, 0x44, count * 12 + 64);
    tbni_decode_scalar(e, codes, count, ref + offset, 12);
    ASSERT_STATUS(tbn_decode_normals(e, codes, count, (float *)(void *)(got + offset), 0), TBN_OK);
    ck_assert(memcmp(ref, got, count * 12 + 64) == 0);
    free(codes); free(ref); free(got);
}
END_TEST

START_TEST(strided_equals_packed)
{
    enum { COUNT = 333 };
    const tbn_encoding e = all_encodings[_i];
    const size_t size = tbn_encoding_size(e), stride = 32;
    static float packed[COUNT][3], back[COUNT][3];
    static unsigned char wide[COUNT * 32], wide_back[COUNT * 32], a[COUNT * 6], b[COUNT * 6];
    uint64_t rng = 8;
    size_t i;
    for (i = 0; i < COUNT; i++) {
        random_unit(&rng, 0, packed[i]);
        memcpy(wide + i * stride, packed[i], 12);
    }
    ASSERT_STATUS(tbn_encode_normals(e, &packed[0][0], COUNT, 0, a), TBN_OK);
    ASSERT_STATUS(tbn_encode_normals(e, (const float *)(const void *)wide, COUNT, stride, b), TBN_OK);
    ck_assert(memcmp(a, b, COUNT * size) == 0);
    memset(wide_back, 0x77, sizeof wide_back);
    ASSERT_STATUS(tbn_decode_normals(e, a, COUNT, &back[0][0], 12), TBN_OK);
    ASSERT_STATUS(tbn_decode_normals(e, a, COUNT, (float *)(void *)wide_back, stride), TBN_OK);
    for (i = 0; i < COUNT; i++) {
        size_t k;
        ck_assert(memcmp(wide_back + i * stride, back[i], 12) == 0);
        for (k = 12; k < stride; k++)
            ck_assert(wide_back[i * stride + k] == 0x77);
    }
}
END_TEST

/* ---- Validation ---- */

START_TEST(validation_writes_nothing)
{
    const tbn_encoding e = all_encodings[_i];
    const size_t size = tbn_encoding_size(e);
    float normals[4][3] = { { 0, 0, 1 }, { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, -1 } };
    unsigned char codes[4 * 6] = { 0 };
    unsigned char *out = guard_alloc(4 * 6);
    unsigned char *fout = guard_alloc(4 * 12 * 2);
    size_t s;
    /* NULL pointers, even with nothing to do. */
    ASSERT_STATUS(tbn_encode_normals(e, NULL, 4, 0, out), TBN_E_NULL);
    ASSERT_STATUS(tbn_encode_normals(e, &normals[0][0], 4, 0, NULL), TBN_E_NULL);
    ASSERT_STATUS(tbn_encode_normals(e, NULL, 0, 0, out), TBN_E_NULL);
    ASSERT_STATUS(tbn_decode_normals(e, NULL, 4, (float *)(void *)fout, 0), TBN_E_NULL);
    ASSERT_STATUS(tbn_decode_normals(e, codes, 4, NULL, 0), TBN_E_NULL);
    ASSERT_STATUS(tbn_decode_normals(e, codes, 0, NULL, 0), TBN_E_NULL);
    /* Strides shorter than three floats. */
    for (s = 1; s < 12; s++) {
        ASSERT_STATUS(tbn_encode_normals(e, &normals[0][0], 4, s, out), TBN_E_RANGE);
        ASSERT_STATUS(tbn_decode_normals(e, codes, 4, (float *)(void *)fout, s), TBN_E_RANGE);
    }
    /* Sizes that overflow: count * size, and the float span. */
    ASSERT_STATUS(tbn_encode_normals(e, &normals[0][0], SIZE_MAX / size + 1, 12, out), TBN_E_RANGE);
    ASSERT_STATUS(tbn_decode_normals(e, codes, SIZE_MAX / size + 1, (float *)(void *)fout, 12), TBN_E_RANGE);
    ASSERT_STATUS(tbn_encode_normals(e, &normals[0][0], SIZE_MAX / 12 + 1, 0, out), TBN_E_RANGE);
    ASSERT_STATUS(tbn_decode_normals(e, codes, SIZE_MAX / 16, (float *)(void *)fout, 16), TBN_E_RANGE);
    /* Nothing to do is fine and writes nothing. */
    ASSERT_STATUS(tbn_encode_normals(e, &normals[0][0], 0, 0, out), TBN_OK);
    ASSERT_STATUS(tbn_decode_normals(e, codes, 0, (float *)(void *)fout, 0), TBN_OK);
    ck_assert(guard_untouched(out, 4 * 6));
    ck_assert(guard_untouched(fout, 4 * 12 * 2));
    /* A good call writes exactly its bytes. */
    ASSERT_STATUS(tbn_encode_normals(e, &normals[0][0], 4, 0, out), TBN_OK);
    ck_assert(guard_intact(out, 4 * size));
    ASSERT_STATUS(tbn_decode_normals(e, out, 4, (float *)(void *)fout, 24), TBN_OK);
    ck_assert(guard_intact(fout, 3 * 24 + 12));
    guard_free(out);
    guard_free(fout);
}
END_TEST

START_TEST(unknown_encoding)
{
    static const int bad[] = { -1, 12, 13, 1000 };
    float n[3] = { 0, 0, 1 };
    unsigned char *out = guard_alloc(16);
    float back[3] = { 7, 7, 7 };
    size_t i;
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        ASSERT_STATUS(tbn_encode_normals((tbn_encoding)bad[i], n, 1, 0, out), TBN_E_FORMAT);
        ASSERT_STATUS(tbn_decode_normals((tbn_encoding)bad[i], out, 1, back, 0), TBN_E_FORMAT);
        /* The encoding is judged before the pointers. */
        ASSERT_STATUS(tbn_encode_normals((tbn_encoding)bad[i], NULL, 1, 0, NULL), TBN_E_FORMAT);
    }
    ck_assert(guard_untouched(out, 16));
    ASSERT_VEC3_NEAR(back, 7, 7, 7, 0);
    guard_free(out);
}
END_TEST

static Suite *encode_suite(void)
{
    Suite *s = suite_create("encode");
    TCase *core = tcase_create("core");
    TCase *limits = tcase_create("limits");
    tcase_set_timeout(core, 120);
    tcase_set_timeout(limits, 120);
    tcase_add_test(core, sizes);
    tcase_add_loop_test(core, hand_derived_codes, 0, (int)(sizeof hand_codes / sizeof hand_codes[0]));
    tcase_add_loop_test(core, axes_decode_exactly, 0, N_ENC);
    tcase_add_loop_test(core, accuracy_over_a_million_vectors, 0, N_ENC);
    tcase_add_loop_test(core, precise_is_best_of_four_and_never_worse, 0, 3);
    tcase_add_test(core, oct_map_by_hand);
    tcase_add_test(core, oct_map_round_trip);
    tcase_add_test(core, rg_mirrors_the_lower_hemisphere);
    tcase_add_loop_test(core, strided_equals_packed, 0, N_ENC);
    tcase_add_loop_test(core, large_arrays_decode_identically, 0, 9);
    tcase_add_test(core, simd_matches_scalar_bit_for_bit);
    tcase_add_loop_test(limits, every_code_is_unit_length, 0, N_ENC);
    tcase_add_test(limits, most_negative_field_reads_as_minus_one);
    tcase_add_test(limits, snorm_zero_code_decodes_as_plus_z);
    tcase_add_test(limits, rg_codes_outside_the_disc_land_on_the_equator);
    tcase_add_loop_test(limits, length_does_not_matter, 0, N_ENC);
    tcase_add_loop_test(limits, zero_nan_and_inf_encode_as_plus_z, 0, N_ENC);
    tcase_add_loop_test(limits, validation_writes_nothing, 0, N_ENC);
    tcase_add_test(limits, unknown_encoding);
    suite_add_tcase(s, core);
    suite_add_tcase(s, limits);
    return s;
}

int main(void)
{
    return test_run_suite(encode_suite());
}
