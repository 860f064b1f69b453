/* tbn blend: a detail normal map laid over a base map of the same size
 * (tbn_blend_normal_maps): reoriented normal mapping, UDN, whiteout or a
 * plain sum. The output has the base's layout, alpha opaque. */
#define _POSIX_C_SOURCE 200809L

#include <stdlib.h>
#include <string.h>

#include <tbn.h>

#include "cli.h"
#include "commands.h"
#include "png_io.h"

static const char usage[] =
    "usage: tbn blend [OPTIONS] BASE.png DETAIL.png OUT.png\n"
    "A detail normal map over a base map of the same size, both in one green convention (- is standard input\n"
    "or output, for one of them). RGB or RGBA, 8 or 16 bits; OUT has BASE's layout, alpha opaque.\n"
    "  --mode MODE      rnm (reoriented normal mapping, the default), udn, whiteout or linear\n"
    "  --max-pixels N   refuse larger inputs (default 268435456)\n"
    "  -q, --quiet      no progress, only errors\n"
    "  -h, --help       this text\n";

enum { OPT_MODE = 1 };

static const cli_option options[] = {
    { "mode", 0, 1, OPT_MODE }, CLI_OPTION_HELP, CLI_OPTION_QUIET, { "max-pixels", 0, 1, CLI_OPT_MAX_PIXELS },
    CLI_OPTIONS_END
};

static const char *const mode_names[] = { "rnm", "udn", "whiteout", "linear", NULL };

typedef struct blend_settings {
    tbn_blend mode;
    cli_common common;
} blend_settings;

static int on_option(void *context, int id, const char *value)
{
    blend_settings *s = (blend_settings *)context;
    int m = cli_lookup(value, mode_names);
    (void)id;
    if (m < 0)
        return cli_usage_error("blend", "unknown mode '%s' (rnm, udn, whiteout, linear)", value);
    s->mode = (tbn_blend)m;
    return 0;
}

static tbn_image as_image(const cli_pixels *p)
{
    tbn_image image;
    image.pixels = p->data;
    image.width = p->layout.width;
    image.height = p->layout.height;
    image.row_stride = 0;
    if (p->layout.bit_depth == 16)
        image.format = p->layout.channels == 4 ? TBN_FORMAT_RGBA16 : TBN_FORMAT_RGB16;
    else
        image.format = p->layout.channels == 4 ? TBN_FORMAT_RGBA8 : TBN_FORMAT_RGB8;
    return image;
}

int cli_cmd_blend(int argc, char **argv)
{
    blend_settings settings;
    cli_pixels base, detail, out;
    cli_output output;
    char error[512];
    int r, operands;
    tbn_image b, d, o;

    memset(&settings, 0, sizeof settings);
    settings.mode = TBN_BLEND_RNM;
    r = cli_parse("blend", usage, options, argc, argv, on_option, &settings, &settings.common, &operands);
    if (r != 0)
        return r == CLI_PARSE_HELP ? CLI_EXIT_OK : r;
    if (operands != 3)
        return cli_usage_error("blend", "expected BASE.png DETAIL.png OUT.png");
    if (cli_is_stdio(argv[0]) && cli_is_stdio(argv[1]))
        return cli_usage_error("blend", "only one input can be standard input");
    memset(&base, 0, sizeof base);
    memset(&detail, 0, sizeof detail);
    memset(&out, 0, sizeof out);
    if ((r = cli_output_open(&output, argv[2])) != 0)
        return r;
    if (cli_png_read_pixels(argv[0], settings.common.max_pixels, &base, error, sizeof error) != 0 ||
        cli_png_read_pixels(argv[1], settings.common.max_pixels, &detail, error, sizeof error) != 0) {
        r = cli_fail("%s", error);
        goto done;
    }
    if (base.layout.channels < 3 || detail.layout.channels < 3) {
        r = cli_fail("blend: %s: a normal map must be RGB or RGBA", base.layout.channels < 3 ? argv[0] : argv[1]);
        goto done;
    }
    if (base.layout.width != detail.layout.width || base.layout.height != detail.layout.height) {
        r = cli_fail("blend: %s is %ux%u but %s is %ux%u", argv[0], base.layout.width, base.layout.height, argv[1],
                     detail.layout.width, detail.layout.height);
        goto done;
    }
    out.layout = base.layout;
    out.data = (unsigned char *)malloc(cli_png_row_bytes(&out.layout) * out.layout.height);
    if (!out.data) {
        r = cli_fail("out of memory");
        goto done;
    }
    b = as_image(&base);
    d = as_image(&detail);
    o = as_image(&out);
    if (tbn_blend_normal_maps(settings.mode, &b, &d, &o) != TBN_OK) {
        r = cli_fail("blend: could not blend %s and %s", argv[0], argv[1]);
        goto done;
    }
    cli_pixels_free(&base);
    cli_pixels_free(&detail);
    if (cli_png_write_pixels(output.file, argv[2], &out, NULL, NULL, error, sizeof error) != 0) {
        r = cli_fail("%s", error);
        goto done;
    }
    r = cli_output_commit(&output);
done:
    if (r != 0)
        cli_output_abort(&output);
    cli_pixels_free(&base);
    cli_pixels_free(&detail);
    cli_pixels_free(&out);
    return r;
}
