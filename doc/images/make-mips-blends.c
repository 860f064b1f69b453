/* Draws doc/images/mips.png (the mip levels of the demo's normal map under
 * fine ripples, made by averaging colours and by tbn_normal_mip, and
 * tbn_normal_mip's lengths)
 * and doc/images/blends.png (a base map, a detail map and the four blends of
 * tbn_blend_normal_maps). A development tool, not part of the build; from the
 * top of a built tree:
 *   cc -std=c11 -Iinclude -Itools doc/images/make-mips-blends.c tools/font.c .libs/libtbn.a -lpng -lm \
 *      -o /tmp/mips-blends
 *   /tmp/mips-blends doc/images/normal.png doc/images/mips.png doc/images/blends.png */
#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <tbn.h>

#include "font.h"

enum { N = 512, LEVELS = 6, PANEL = 112, GAP = 10, LABEL = 16 };
enum { MW = LEVELS * PANEL + (LEVELS + 1) * GAP + 120, MH = 3 * (PANEL + GAP + LABEL) + GAP };
enum { BS = 160, BW = 6 * BS + 7 * GAP, BH = BS + 2 * GAP + LABEL };

static const unsigned char white[3] = { 235, 235, 235 };

static int write_png(const char *path, const unsigned char *rgb, int w, int h)
{
    png_image png;
    memset(&png, 0, sizeof png);
    png.version = PNG_IMAGE_VERSION;
    png.width = (png_uint_32)w;
    png.height = (png_uint_32)h;
    png.format = PNG_FORMAT_RGB;
    return png_image_write_to_file(&png, path, 0, rgb, 0, NULL) ? 0 : 1;
}

/* Copies a w x h RGB8 image (or gray when gray) into the canvas at (x0, y0), scaled up to side. */
static void blit(unsigned char *canvas, int cw, int x0, int y0, const unsigned char *img, int w, int h, int gray,
                 int side)
{
    int x, y, k;
    for (y = 0; y < side; y++)
        for (x = 0; x < side; x++) {
            int sx = x * w / side, sy = y * h / side;
            for (k = 0; k < 3; k++)
                canvas[((size_t)(y0 + y) * cw + x0 + x) * 3 + k] =
                    gray ? img[sy * w + sx] : img[(sy * w + sx) * 3 + k];
        }
}

int main(int argc, char **argv)
{
    static unsigned char base[N * N * 3], naive[LEVELS][N * N * 3], mips[LEVELS][N * N * 3], lengths[LEVELS][N * N];
    static unsigned char canvas[MH * MW * 3], bcanvas[BH * BW * 3];
    static unsigned char crop[BS * BS * 3], detail[BS * BS * 3], blended[BS * BS * 3];
    static float heights[BS * BS];
    static const char *const rows[3] = { "COLOURS", "LIBTBN", "LENGTHS" };
    static const char *const names[6] = { "BASE", "DETAIL", "RNM", "UDN", "WHITEOUT", "LINEAR" };
    png_image png;
    int level, x, y, k, r;
    if (argc != 4) {
        fprintf(stderr, "usage: %s normal.png mips.png blends.png\n", argv[0]);
        return 2;
    }
    memset(&png, 0, sizeof png);
    png.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&png, argv[1]) || png.width != N || png.height != N)
        return 1;
    png.format = PNG_FORMAT_RGB;
    if (!png_image_finish_read(&png, NULL, base, 0, NULL))
        return 1;

    /* Mips: level 0 is the map with fine ripples laid over it (RNM), whose
     * vectors diverge within a few texels; the naive chain averages 2 x 2
     * colours. */
    {
        static float ripples[N * N];
        tbn_image h = { ripples, N, N, 0, TBN_FORMAT_R32F };
        tbn_image d = { naive[1], N, N, 0, TBN_FORMAT_RGB8 };
        tbn_image b = { base, N, N, 0, TBN_FORMAT_RGB8 }, o = { mips[0], N, N, 0, TBN_FORMAT_RGB8 };
        tbn_height_options options;
        for (y = 0; y < N; y++)
            for (x = 0; x < N; x++)
                ripples[y * N + x] = (float)(sin(1.3 * x) * cos(1.1 * y));
        tbn_height_options_default(&options);
        options.strength = 1.5f;
        if (tbn_height_to_normal(&h, &options, &d) != TBN_OK ||
            tbn_blend_normal_maps(TBN_BLEND_RNM, &b, &d, &o) != TBN_OK)
            return 1;
    }
    memcpy(naive[0], mips[0], sizeof base);
    memset(lengths[0], 255, sizeof lengths[0]);
    for (level = 1; level < LEVELS; level++) {
        int w = N >> level;
        tbn_image in = { mips[level - 1], (uint32_t)(2 * w), (uint32_t)(2 * w), 0, TBN_FORMAT_RGB8 };
        tbn_image out = { mips[level], (uint32_t)w, (uint32_t)w, 0, TBN_FORMAT_RGB8 };
        tbn_image len = { lengths[level], (uint32_t)w, (uint32_t)w, 0, TBN_FORMAT_R8 };
        if (tbn_normal_mip(&in, &out, &len) != TBN_OK)
            return 1;
        for (y = 0; y < w; y++)
            for (x = 0; x < w; x++)
                for (k = 0; k < 3; k++) {
                    const unsigned char *p = naive[level - 1];
                    int s = p[((2 * y) * 2 * w + 2 * x) * 3 + k] + p[((2 * y) * 2 * w + 2 * x + 1) * 3 + k] +
                            p[((2 * y + 1) * 2 * w + 2 * x) * 3 + k] + p[((2 * y + 1) * 2 * w + 2 * x + 1) * 3 + k];
                    naive[level][(y * w + x) * 3 + k] = (unsigned char)((s + 2) / 4);
                }
    }
    memset(canvas, 24, sizeof canvas);
    for (r = 0; r < 3; r++) {
        int y0 = GAP + r * (PANEL + GAP + LABEL);
        cli_font_draw(canvas, MW, MH, GAP, y0 + PANEL / 2, 2, rows[r], white);
        for (level = 0; level < LEVELS; level++) {
            int w = N >> level, x0 = 120 + GAP + level * (PANEL + GAP);
            char label[16];
            if (r == 0)
                blit(canvas, MW, x0, y0, naive[level], w, w, 0, PANEL);
            else if (r == 1)
                blit(canvas, MW, x0, y0, mips[level], w, w, 0, PANEL);
            else
                blit(canvas, MW, x0, y0, lengths[level], w, w, 1, PANEL);
            snprintf(label, sizeof label, "%d", w);
            cli_font_draw(canvas, MW, MH, x0, y0 + PANEL + 4, 1, label, white);
        }
    }
    if (write_png(argv[2], canvas, MW, MH) != 0)
        return 1;

    /* Blends: a crop of the map under a detail map of diagonal ripples. */
    for (y = 0; y < BS; y++) {
        memcpy(crop + (size_t)y * BS * 3, base + ((size_t)(y + 64) * N + 64) * 3, BS * 3);
        for (x = 0; x < BS; x++)
            heights[y * BS + x] = (float)(0.5 + 0.5 * sin(0.35 * (x + y)) * cos(0.21 * (x - y)));
    }
    {
        tbn_image h = { heights, BS, BS, 0, TBN_FORMAT_R32F };
        tbn_image d = { detail, BS, BS, 0, TBN_FORMAT_RGB8 };
        tbn_height_options options;
        tbn_height_options_default(&options);
        options.strength = 2.0f;
        if (tbn_height_to_normal(&h, &options, &d) != TBN_OK)
            return 1;
    }
    memset(bcanvas, 24, sizeof bcanvas);
    for (k = 0; k < 6; k++) {
        int x0 = GAP + k * (BS + GAP);
        const unsigned char *img = k == 0 ? crop : k == 1 ? detail : blended;
        if (k >= 2) {
            tbn_image b = { crop, BS, BS, 0, TBN_FORMAT_RGB8 }, d = { detail, BS, BS, 0, TBN_FORMAT_RGB8 };
            tbn_image o = { blended, BS, BS, 0, TBN_FORMAT_RGB8 };
            if (tbn_blend_normal_maps((tbn_blend)(k - 2), &b, &d, &o) != TBN_OK)
                return 1;
        }
        blit(bcanvas, BW, x0, GAP, img, BS, BS, 0, BS);
        cli_font_draw(bcanvas, BW, BH, x0, GAP + BS + 4, 1, names[k], white);
    }
    return write_png(argv[3], bcanvas, BW, BH);
}
