/* OpenEXR output for the tbn command: one channel of 32-bit floats,
 * uncompressed scanlines, written by hand so that the command needs no
 * library for it. */
#ifndef TBN_TOOL_EXR_IO_H
#define TBN_TOOL_EXR_IO_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

/* Writes width x height floats (rows packed, row 0 the top) to file as a
 * single-part scanline OpenEXR image with the one FLOAT channel "Y"
 * (luminance: what image editors and DCC tools open as a gray image).
 * Returns 0, or -1 with a reason naming name in error. */
int cli_exr_write_gray(FILE *file, const char *name, const float *pixels, uint32_t width, uint32_t height,
                       char *error, size_t error_size);

#endif
