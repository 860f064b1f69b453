/* A 5x7 bitmap font for the demo's panel labels. */
#ifndef TBN_TOOL_FONT_H
#define TBN_TOOL_FONT_H

#include <stdint.h>

/* Draws text (capital letters, digits, space and a few signs) into an RGB8
 * image of width x height at (x, y), each font pixel scale x scale. */
void cli_font_draw(unsigned char *rgb, uint32_t width, uint32_t height, int x, int y, int scale, const char *text,
               const unsigned char color[3]);

/* The width in pixels that cli_font_draw gives text at scale. */
int cli_font_text_width(const char *text, int scale);

#endif
