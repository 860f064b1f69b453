/* PNG streams for the tbn command: 8- and 16-bit gray, gray+alpha, RGB and
 * RGBA, read and written a row at a time so that a command holds its input
 * and output images and no third copy. */
#ifndef TBN_TOOL_PNG_IO_H
#define TBN_TOOL_PNG_IO_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <stdio.h>

/* The layout of a PNG as the command sees it: channels 1 (gray), 2 (gray,
 * alpha), 3 (RGB) or 4 (RGBA), 8 or 16 bits each; 16-bit samples in host
 * (little-endian) order. */
typedef struct cli_png_layout {
    uint32_t width, height;
    unsigned channels, bit_depth;
} cli_png_layout;

/* A whole decoded image, rows packed. */
typedef struct cli_pixels {
    unsigned char *data;
    cli_png_layout layout;
} cli_pixels;

/* The bytes of one row of layout. */
size_t cli_png_row_bytes(const cli_png_layout *layout);

/* Where the rows of a PNG being read go: begin sees the layout before any
 * pixel is allocated (it may refuse it: return nonzero after writing a
 * reason to error); row then receives each row, top to bottom. */
typedef struct cli_png_sink {
    int (*begin)(void *context, const cli_png_layout *layout, char *error, size_t error_size);
    void (*row)(void *context, uint32_t y, const unsigned char *pixels);
} cli_png_sink;

/* Reads the PNG at path ("-": standard input). Palette images and samples of
 * fewer than 8 bits are refused; tRNS becomes an alpha channel; an image of
 * more than max_pixels pixels is refused from its header, before anything is
 * allocated. Interlaced images are decoded whole first (one more copy of
 * the image). Returns 0, or -1 with a one-line reason in error (no trailing
 * newline) naming path. */
int cli_png_read(const char *path, uint64_t max_pixels, const cli_png_sink *sink, void *context, char *error,
                 size_t error_size);

/* Reads the whole image at path into pixels (freed with cli_pixels_free). */
int cli_png_read_pixels(const char *path, uint64_t max_pixels, cli_pixels *pixels, char *error,
                        size_t error_size);

/* Gives row y of the image being written, in layout: either a pointer into
 * the caller's own image or buffer (cli_png_row_bytes long) filled. */
typedef const unsigned char *(*cli_png_source)(void *context, uint32_t y, unsigned char *buffer);

/* Writes a PNG of layout to file, row by row from source; progress_rows, when
 * not NULL, is called after every row with the count written so far. Returns
 * 0 or -1 with a reason in error naming name. */
int cli_png_write(FILE *file, const char *name, const cli_png_layout *layout, cli_png_source source,
                  void *context, void (*progress_rows)(void *context, uint32_t rows), char *error,
                  size_t error_size);

/* A tEXt chunk: keyword (1 to 79 Latin-1 characters) and text. */
typedef struct cli_png_text {
    const char *keyword, *text;
} cli_png_text;

/* cli_png_write with text_count tEXt chunks before the pixels. */
int cli_png_write_text(FILE *file, const char *name, const cli_png_layout *layout, const cli_png_text *texts,
                       size_t text_count, cli_png_source source, void *context,
                       void (*progress_rows)(void *context, uint32_t rows), char *error, size_t error_size);

/* Writes a whole image to file; progress_rows as for cli_png_write (it gets
 * progress_context). */
int cli_png_write_pixels(FILE *file, const char *name, const cli_pixels *pixels,
                         void (*progress_rows)(void *context, uint32_t rows), void *progress_context, char *error,
                         size_t error_size);

/* Sample index of a row or image of bit_depth 8 or 16 (host order). */
static inline unsigned cli_png_sample(const unsigned char *pixels, size_t index, unsigned bit_depth)
{
    if (bit_depth == 16) {
        uint16_t v;
        memcpy(&v, pixels + 2 * index, 2);
        return v;
    }
    return pixels[index];
}

void cli_pixels_free(cli_pixels *pixels);

#endif
