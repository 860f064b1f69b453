/* PNG reading and writing through libpng's classic interface, a row at a
 * time. The simplified png_image interface is not used: it applies gamma
 * conversions between 8- and 16-bit data, and heights and normals are not
 * colours. */
#define _POSIX_C_SOURCE 200809L

#include "png_io.h"

#include <errno.h>
#include <png.h>
#include <setjmp.h>
#include <stdlib.h>
#include <string.h>

typedef struct png_error_context {
    char *message;
    size_t size;
} png_error_context;

static void on_png_error(png_structp png, png_const_charp message)
{
    png_error_context *ctx = (png_error_context *)png_get_error_ptr(png);
    if (ctx && ctx->message)
        snprintf(ctx->message, ctx->size, "%s", message);
    png_longjmp(png, 1);
}

static void on_png_warning(png_structp png, png_const_charp message)
{
    (void)png;
    (void)message;
}

size_t cli_png_row_bytes(const cli_png_layout *layout)
{
    return (size_t)layout->width * layout->channels * (layout->bit_depth / 8);
}

/* Prefixes the message libpng left in error (or fallback) with name. */
static void name_error(char *error, size_t error_size, const char *name, const char *fallback)
{
    char reason[256];
    snprintf(reason, sizeof reason, "%s", error[0] ? error : fallback);
    snprintf(error, error_size, "%s: %s", name, reason);
}

int cli_png_read(const char *path, uint64_t max_pixels, const cli_png_sink *sink, void *context, char *error,
                 size_t error_size)
{
    const int from_stdin = strcmp(path, "-") == 0;
    png_error_context ctx = { error, error_size };
    unsigned char signature[8];
    png_structp png = NULL;
    png_infop info = NULL;
    unsigned char *volatile data = NULL;
    png_bytep *volatile rows = NULL;
    FILE *file;
    png_uint_32 width, height, y;
    int bit_depth, color_type, interlace;
    cli_png_layout layout;
    size_t row_bytes;

    error[0] = '\0';
    file = from_stdin ? stdin : fopen(path, "rb");
    if (!file) {
        snprintf(error, error_size, "%s: %s", path, strerror(errno));
        return -1;
    }
    if (fread(signature, 1, sizeof signature, file) != sizeof signature ||
        png_sig_cmp(signature, 0, sizeof signature) != 0) {
        snprintf(error, error_size, "%s: not a PNG file", path);
        if (!from_stdin)
            fclose(file);
        return -1;
    }
    png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &ctx, on_png_error, on_png_warning);
    info = png ? png_create_info_struct(png) : NULL;
    if (!png || !info) {
        snprintf(error, error_size, "%s: out of memory", path);
        png_destroy_read_struct(&png, &info, NULL);
        if (!from_stdin)
            fclose(file);
        return -1;
    }
    if (setjmp(png_jmpbuf(png))) {
        name_error(error, error_size, path, "corrupt PNG");
        png_destroy_read_struct(&png, &info, NULL);
        free(rows);
        free(data);
        if (!from_stdin)
            fclose(file);
        return -1;
    }
    png_init_io(png, file);
    png_set_sig_bytes(png, sizeof signature);
    png_read_info(png, info);
    png_get_IHDR(png, info, &width, &height, &bit_depth, &color_type, &interlace, NULL, NULL);
    /* Heights and normals are numbers, not colours: palette images and
     * samples of fewer than 8 bits carry too little of them to be read as such. */
    if (color_type == PNG_COLOR_TYPE_PALETTE) {
        snprintf(error, error_size, "palette images are not supported (use 8- or 16-bit gray or RGB)");
        png_longjmp(png, 1);
    }
    if (bit_depth != 8 && bit_depth != 16) {
        snprintf(error, error_size, "unsupported bit depth %d (use 8 or 16 bits a channel)", bit_depth);
        png_longjmp(png, 1);
    }
    if ((uint64_t)width * height > max_pixels) {
        snprintf(error, error_size, "%lu x %lu is %llu pixels, over the limit of %llu (--max-pixels)",
                 (unsigned long)width, (unsigned long)height, (unsigned long long)width * height,
                 (unsigned long long)max_pixels);
        png_longjmp(png, 1);
    }
    if (png_get_valid(png, info, PNG_INFO_tRNS))
        png_set_tRNS_to_alpha(png);
    if (bit_depth == 16)
        png_set_swap(png);
    if (interlace != PNG_INTERLACE_NONE)
        png_set_interlace_handling(png);
    png_read_update_info(png, info);

    layout.width = width;
    layout.height = height;
    layout.channels = png_get_channels(png, info);
    layout.bit_depth = png_get_bit_depth(png, info);
    row_bytes = png_get_rowbytes(png, info);
    if (row_bytes != cli_png_row_bytes(&layout) || (interlace != PNG_INTERLACE_NONE && row_bytes > SIZE_MAX / height)) {
        snprintf(error, error_size, "image too large");
        png_longjmp(png, 1);
    }
    if (sink->begin(context, &layout, error, error_size) != 0)
        png_longjmp(png, 1);
    if (interlace == PNG_INTERLACE_NONE) {
        data = (unsigned char *)malloc(row_bytes);
        if (!data) {
            snprintf(error, error_size, "out of memory");
            png_longjmp(png, 1);
        }
        for (y = 0; y < height; y++) {
            png_read_row(png, data, NULL);
            sink->row(context, y, data);
        }
    } else {
        /* Adam7 fills every row over seven passes: the whole image first. */
        data = (unsigned char *)malloc(row_bytes * height);
        rows = (png_bytep *)malloc(sizeof(png_bytep) * height);
        if (!data || !rows) {
            snprintf(error, error_size, "out of memory");
            png_longjmp(png, 1);
        }
        for (y = 0; y < height; y++)
            rows[y] = data + (size_t)y * row_bytes;
        png_read_image(png, rows);
        for (y = 0; y < height; y++)
            sink->row(context, y, rows[y]);
    }
    png_read_end(png, NULL);
    png_destroy_read_struct(&png, &info, NULL);
    free(rows);
    free(data);
    if (!from_stdin)
        fclose(file);
    return 0;
}

static int pixels_begin(void *context, const cli_png_layout *layout, char *error, size_t error_size)
{
    cli_pixels *p = (cli_pixels *)context;
    size_t row_bytes = cli_png_row_bytes(layout);
    p->layout = *layout;
    p->data = row_bytes <= SIZE_MAX / layout->height ? (unsigned char *)malloc(row_bytes * layout->height) : NULL;
    if (!p->data) {
        snprintf(error, error_size, "out of memory");
        return -1;
    }
    return 0;
}

static void pixels_row(void *context, uint32_t y, const unsigned char *row)
{
    cli_pixels *p = (cli_pixels *)context;
    size_t row_bytes = cli_png_row_bytes(&p->layout);
    memcpy(p->data + (size_t)y * row_bytes, row, row_bytes);
}

int cli_png_read_pixels(const char *path, uint64_t max_pixels, cli_pixels *pixels, char *error,
                        size_t error_size)
{
    static const cli_png_sink sink = { pixels_begin, pixels_row };
    pixels->data = NULL;
    if (cli_png_read(path, max_pixels, &sink, pixels, error, error_size) != 0) {
        cli_pixels_free(pixels);
        return -1;
    }
    return 0;
}

int cli_png_write(FILE *file, const char *name, const cli_png_layout *layout, cli_png_source source,
                  void *context, void (*progress_rows)(void *context, uint32_t rows), char *error,
                  size_t error_size)
{
    return cli_png_write_text(file, name, layout, NULL, 0, source, context, progress_rows, error, error_size);
}

int cli_png_write_text(FILE *file, const char *name, const cli_png_layout *layout, const cli_png_text *texts,
                       size_t text_count, cli_png_source source, void *context,
                       void (*progress_rows)(void *context, uint32_t rows), char *error, size_t error_size)
{
    png_textp volatile chunks = NULL;
    static const int color_types[5] = { 0, PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_COLOR_TYPE_RGB,
                                        PNG_COLOR_TYPE_RGB_ALPHA };
    png_error_context ctx = { error, error_size };
    png_structp png = NULL;
    png_infop info = NULL;
    unsigned char *volatile buffer = NULL;
    uint32_t y;

    error[0] = '\0';
    if (layout->channels < 1 || layout->channels > 4 || (layout->bit_depth != 8 && layout->bit_depth != 16)) {
        snprintf(error, error_size, "%s: unsupported pixel layout", name);
        return -1;
    }
    buffer = (unsigned char *)malloc(cli_png_row_bytes(layout));
    if (text_count > 0)
        chunks = (png_textp)calloc(text_count, sizeof(png_text));
    if (text_count > 0 && !chunks) {
        snprintf(error, error_size, "%s: out of memory", name);
        free(buffer);
        return -1;
    }
    png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &ctx, on_png_error, on_png_warning);
    info = png ? png_create_info_struct(png) : NULL;
    if (!buffer || !png || !info) {
        snprintf(error, error_size, "%s: out of memory", name);
        png_destroy_write_struct(&png, &info);
        free(buffer);
        free(chunks);
        return -1;
    }
    if (setjmp(png_jmpbuf(png))) {
        name_error(error, error_size, name, "could not write the PNG");
        png_destroy_write_struct(&png, &info);
        free(buffer);
        free(chunks);
        return -1;
    }
    png_init_io(png, file);
    png_set_IHDR(png, info, layout->width, layout->height, (int)layout->bit_depth, color_types[layout->channels],
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    /* The Sub filter alone instead of libpng's adaptive choice: normal and
     * height maps come out the same size, and an 8192^2 map writes about
     * twice as fast. */
    png_set_compression_level(png, 6);
    png_set_filter(png, 0, PNG_FILTER_SUB);
    if (text_count > 0) {
        size_t i;
        for (i = 0; i < text_count; i++) {
            chunks[i].compression = PNG_TEXT_COMPRESSION_NONE;
            /* libpng copies the strings and never writes through them. */
            chunks[i].key = (png_charp)(uintptr_t)texts[i].keyword;
            chunks[i].text = (png_charp)(uintptr_t)texts[i].text;
            chunks[i].text_length = strlen(texts[i].text);
        }
        png_set_text(png, info, chunks, (int)text_count);
    }
    png_write_info(png, info);
    if (layout->bit_depth == 16)
        png_set_swap(png);
    for (y = 0; y < layout->height; y++) {
        png_write_row(png, source(context, y, buffer));
        if (progress_rows)
            progress_rows(context, y + 1);
    }
    png_write_end(png, NULL);
    png_destroy_write_struct(&png, &info);
    free(buffer);
    free(chunks);
    if (ferror(file)) {
        snprintf(error, error_size, "%s: write error", name);
        return -1;
    }
    return 0;
}

/* A whole image as a row source, with the caller's progress callback. */
typedef struct pixels_job {
    const cli_pixels *pixels;
    void (*progress_rows)(void *context, uint32_t rows);
    void *progress_context;
} pixels_job;

static const unsigned char *pixels_source(void *context, uint32_t y, unsigned char *buffer)
{
    const cli_pixels *pixels = ((const pixels_job *)context)->pixels;
    (void)buffer;
    return pixels->data + cli_png_row_bytes(&pixels->layout) * y;
}

static void pixels_progress(void *context, uint32_t rows)
{
    const pixels_job *job = (const pixels_job *)context;
    if (job->progress_rows)
        job->progress_rows(job->progress_context, rows);
}

int cli_png_write_pixels(FILE *file, const char *name, const cli_pixels *pixels,
                         void (*progress_rows)(void *context, uint32_t rows), void *progress_context, char *error,
                         size_t error_size)
{
    pixels_job job;
    job.pixels = pixels;
    job.progress_rows = progress_rows;
    job.progress_context = progress_context;
    return cli_png_write(file, name, &pixels->layout, pixels_source, &job, pixels_progress, error, error_size);
}

void cli_pixels_free(cli_pixels *pixels)
{
    free(pixels->data);
    pixels->data = NULL;
}
