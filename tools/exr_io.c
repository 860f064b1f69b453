/* The OpenEXR layout (the file format's own specification, version 2,
 * single-part scanline): magic and version, the header's attributes as
 * name, type, size and value, a null byte, the offset table of the
 * scanline blocks, then each block as its y, its byte count and its
 * channels' samples. Every number is little-endian, whatever the host. */
#include "exr_io.h"

#include <string.h>

typedef struct exr_writer {
    FILE *file;
} exr_writer;

static void put_bytes(exr_writer *w, const void *bytes, size_t n)
{
    fwrite(bytes, 1, n, w->file);
}

static void put_u32(exr_writer *w, uint32_t v)
{
    unsigned char b[4] = { (unsigned char)v, (unsigned char)(v >> 8), (unsigned char)(v >> 16),
                           (unsigned char)(v >> 24) };
    put_bytes(w, b, 4);
}

static void put_u64(exr_writer *w, uint64_t v)
{
    put_u32(w, (uint32_t)v);
    put_u32(w, (uint32_t)(v >> 32));
}

static void put_f32(exr_writer *w, float f)
{
    uint32_t bits;
    memcpy(&bits, &f, 4);
    put_u32(w, bits);
}

static void put_u8(exr_writer *w, unsigned v)
{
    unsigned char b = (unsigned char)v;
    put_bytes(w, &b, 1);
}

/* An attribute's name, type and size; its value follows. */
static void put_attribute(exr_writer *w, const char *name, const char *type, uint32_t size)
{
    put_bytes(w, name, strlen(name) + 1);
    put_bytes(w, type, strlen(type) + 1);
    put_u32(w, size);
}

static void put_box(exr_writer *w, uint32_t width, uint32_t height)
{
    put_u32(w, 0);
    put_u32(w, 0);
    put_u32(w, width - 1);
    put_u32(w, height - 1);
}

int cli_exr_write_gray(FILE *file, const char *name, const float *pixels, uint32_t width, uint32_t height,
                       char *error, size_t error_size)
{
    /* "Y\0", the type, pLinear, three reserved bytes, x and y sampling; the list's end. */
    enum { channel_list = 2 + 16 + 1 };
    exr_writer w;
    uint64_t header, offset, block;
    uint32_t y, x;
    error[0] = '\0';
    if (width == 0 || height == 0 || width > INT32_MAX || height > INT32_MAX ||
        (uint64_t)width * 4 > UINT32_MAX - 8) {
        snprintf(error, error_size, "%s: an image too large for OpenEXR scanlines", name);
        return -1;
    }
    w.file = file;
    put_u32(&w, 20000630u); /* the magic number: 76 2f 31 01 */
    put_u32(&w, 2);         /* version 2; single-part scanline, short names: no flag bits */
    put_attribute(&w, "channels", "chlist", channel_list);
    put_bytes(&w, "Y", 2);
    put_u32(&w, 2);         /* FLOAT */
    put_u8(&w, 0);          /* pLinear */
    put_u8(&w, 0);
    put_u8(&w, 0);
    put_u8(&w, 0);
    put_u32(&w, 1);         /* x sampling */
    put_u32(&w, 1);         /* y sampling */
    put_u8(&w, 0);          /* end of the list */
    put_attribute(&w, "compression", "compression", 1);
    put_u8(&w, 0);          /* NO_COMPRESSION: one scanline a block */
    put_attribute(&w, "dataWindow", "box2i", 16);
    put_box(&w, width, height);
    put_attribute(&w, "displayWindow", "box2i", 16);
    put_box(&w, width, height);
    put_attribute(&w, "lineOrder", "lineOrder", 1);
    put_u8(&w, 0);          /* INCREASING_Y */
    put_attribute(&w, "pixelAspectRatio", "float", 4);
    put_f32(&w, 1.0f);
    put_attribute(&w, "screenWindowCenter", "v2f", 8);
    put_f32(&w, 0.0f);
    put_f32(&w, 0.0f);
    put_attribute(&w, "screenWindowWidth", "float", 4);
    put_f32(&w, 1.0f);
    put_u8(&w, 0);          /* end of the header */
    /* The offsets count from the file's start; ftell would fail on a pipe,
     * and the header's size is fixed, so it is counted. */
    {
        static const char *const names[] = { "channels", "chlist", "compression", "compression", "dataWindow",
                                              "box2i", "displayWindow", "box2i", "lineOrder", "lineOrder",
                                              "pixelAspectRatio", "float", "screenWindowCenter", "v2f",
                                              "screenWindowWidth", "float" };
        static const uint32_t sizes[] = { channel_list, 1, 16, 16, 1, 4, 8, 4 };
        size_t i;
        header = 8 + 1;
        for (i = 0; i < sizeof names / sizeof names[0]; i++)
            header += strlen(names[i]) + 1;
        for (i = 0; i < sizeof sizes / sizeof sizes[0]; i++)
            header += 4 + sizes[i];
    }
    block = 8 + (uint64_t)width * 4;
    offset = header + 8 * (uint64_t)height;
    for (y = 0; y < height; y++)
        put_u64(&w, offset + block * y);
    for (y = 0; y < height; y++) {
        const float *row = pixels + (size_t)y * width;
        put_u32(&w, y);
        put_u32(&w, width * 4);
        for (x = 0; x < width; x++)
            put_f32(&w, row[x]);
    }
    if (ferror(file)) {
        snprintf(error, error_size, "%s: write error", name);
        return -1;
    }
    return 0;
}
