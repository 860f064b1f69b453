/* tbn mips: the whole mip chain of a tangent-space normal map, each level
 * the normalised mean of the vectors under it (tbn_normal_mip), and
 * optionally each level's lengths (Toksvig's factor) as gray images. Every
 * output is checked before any work and written to a temporary file; the
 * chain is committed only when every level has been written. */
#define _POSIX_C_SOURCE 200809L

#include <stdlib.h>
#include <string.h>

#include <tbn.h>

#include "cli.h"
#include "commands.h"
#include "png_io.h"

static const char usage[] =
    "usage: tbn mips [OPTIONS] IN.png OUT_PATTERN\n"
    "The mip chain of a normal map: level 0 (the input as read) down to 1 x 1, level N written to OUT_PATTERN\n"
    "with its one %d replaced by N (e.g. out_%d.png). RGB or RGBA, 8 or 16 bits; levels 1 and up have opaque\n"
    "alpha.\n"
    "  --lengths PATTERN  also write levels 1 and up's |mean| before normalisation (Toksvig's factor)\n"
    "                     as gray images of the input's bit depth, named by PATTERN in the same way\n"
    "  --max-pixels N   refuse larger inputs (default 268435456)\n"
    "  -q, --quiet      no progress, only errors\n"
    "  -h, --help       this text\n";

enum { OPT_LENGTHS = 1 };

static const cli_option options[] = {
    { "lengths", 0, 1, OPT_LENGTHS }, CLI_OPTION_HELP, CLI_OPTION_QUIET,
    { "max-pixels", 0, 1, CLI_OPT_MAX_PIXELS }, CLI_OPTIONS_END
};

typedef struct mips_settings {
    const char *lengths;
    cli_common common;
} mips_settings;

/* A pattern holds exactly one "%d" and no other '%'. */
static int pattern_valid(const char *pattern)
{
    const char *p = strchr(pattern, '%');
    return p && p[1] == 'd' && !strchr(p + 2, '%');
}

static int on_option(void *context, int id, const char *value)
{
    mips_settings *s = (mips_settings *)context;
    (void)id;
    if (!pattern_valid(value))
        return cli_usage_error("mips", "--lengths '%s' must hold one %%d and no other %%", value);
    s->lengths = value;
    return 0;
}

/* The pattern with its %d replaced by level; malloc'ed, NULL when out of memory. */
static char *level_path(const char *pattern, unsigned level)
{
    const char *p = strchr(pattern, '%');
    size_t head = (size_t)(p - pattern), size = strlen(pattern) + 16;
    char *path = (char *)malloc(size);
    if (!path)
        return NULL;
    memcpy(path, pattern, head);
    snprintf(path + head, size - head, "%u%s", level, p + 2);
    return path;
}

static tbn_format map_format(const cli_png_layout *layout)
{
    if (layout->bit_depth == 16)
        return layout->channels == 4 ? TBN_FORMAT_RGBA16 : TBN_FORMAT_RGB16;
    return layout->channels == 4 ? TBN_FORMAT_RGBA8 : TBN_FORMAT_RGB8;
}

enum { MAX_LEVELS = 33 };

int cli_cmd_mips(int argc, char **argv)
{
    mips_settings settings;
    cli_output outs[MAX_LEVELS], len_outs[MAX_LEVELS];
    char *paths[MAX_LEVELS], *len_paths[MAX_LEVELS];
    cli_pixels levels[MAX_LEVELS], lengths[MAX_LEVELS];
    char error[512];
    unsigned count = 1, k, opened = 0, len_opened = 0;
    int r, operands;
    const char *in_path, *pattern;

    memset(&settings, 0, sizeof settings);
    r = cli_parse("mips", usage, options, argc, argv, on_option, &settings, &settings.common, &operands);
    if (r != 0)
        return r == CLI_PARSE_HELP ? CLI_EXIT_OK : r;
    if (operands != 2)
        return cli_usage_error("mips", "expected IN.png OUT_PATTERN");
    in_path = argv[0];
    pattern = argv[1];
    if (!pattern_valid(pattern))
        return cli_usage_error("mips", "OUT_PATTERN '%s' must hold one %%d and no other %%", pattern);
    memset(levels, 0, sizeof levels);
    memset(lengths, 0, sizeof lengths);
    memset(paths, 0, sizeof paths);
    memset(len_paths, 0, sizeof len_paths);

    if (cli_png_read_pixels(in_path, settings.common.max_pixels, &levels[0], error, sizeof error) != 0)
        return cli_fail("%s", error);
    if (levels[0].layout.channels < 3) {
        cli_pixels_free(&levels[0]);
        return cli_fail("mips: %s: a normal map must be RGB or RGBA", in_path);
    }
    {
        uint32_t w = levels[0].layout.width, h = levels[0].layout.height;
        while (w > 1 || h > 1) {
            w = w > 1 ? w / 2 : 1;
            h = h > 1 ? h / 2 : 1;
            count++;
        }
    }
    /* Every name first, then every temporary file, then the work. */
    r = 0;
    for (k = 0; k < count && r == 0; k++) {
        paths[k] = level_path(pattern, k);
        if (settings.lengths && k > 0)
            len_paths[k] = level_path(settings.lengths, k);
        if (!paths[k] || (settings.lengths && k > 0 && !len_paths[k]))
            r = cli_fail("out of memory");
        else if ((r = cli_output_check(paths[k])) == 0 && len_paths[k])
            r = cli_output_check(len_paths[k]);
    }
    for (k = 0; k < count && r == 0; k++) {
        if ((r = cli_output_open(&outs[k], paths[k])) != 0)
            break;
        opened++;
        if (len_paths[k]) {
            if ((r = cli_output_open(&len_outs[k], len_paths[k])) != 0)
                break;
            len_opened = k + 1;
        }
    }
    for (k = 1; k < count && r == 0; k++) {
        const cli_png_layout *prev = &levels[k - 1].layout;
        tbn_image in, out, len;
        levels[k].layout = *prev;
        levels[k].layout.width = prev->width > 1 ? prev->width / 2 : 1;
        levels[k].layout.height = prev->height > 1 ? prev->height / 2 : 1;
        levels[k].data = (unsigned char *)malloc(cli_png_row_bytes(&levels[k].layout) * levels[k].layout.height);
        if (len_paths[k]) {
            lengths[k].layout = levels[k].layout;
            lengths[k].layout.channels = 1;
            lengths[k].data =
                (unsigned char *)malloc(cli_png_row_bytes(&lengths[k].layout) * lengths[k].layout.height);
        }
        if (!levels[k].data || (len_paths[k] && !lengths[k].data)) {
            r = cli_fail("out of memory");
            break;
        }
        in.pixels = levels[k - 1].data;
        in.width = prev->width;
        in.height = prev->height;
        in.row_stride = 0;
        in.format = map_format(prev);
        out.pixels = levels[k].data;
        out.width = levels[k].layout.width;
        out.height = levels[k].layout.height;
        out.row_stride = 0;
        out.format = in.format;
        len = out;
        len.pixels = lengths[k].data;
        len.format = prev->bit_depth == 16 ? TBN_FORMAT_R16 : TBN_FORMAT_R8;
        if (tbn_normal_mip(&in, &out, len_paths[k] ? &len : NULL) != TBN_OK)
            r = cli_fail("mips: %s: level %u failed", in_path, k);
    }
    for (k = 0; k < count && r == 0; k++) {
        if (cli_png_write_pixels(outs[k].file, paths[k], &levels[k], NULL, NULL, error, sizeof error) != 0 ||
            (len_paths[k] &&
             cli_png_write_pixels(len_outs[k].file, len_paths[k], &lengths[k], NULL, NULL, error, sizeof error) != 0))
            r = cli_fail("%s", error);
    }
    for (k = 0; k < opened; k++) {
        if (r == 0)
            r = cli_output_commit(&outs[k]);
        else
            cli_output_abort(&outs[k]);
        if (k < len_opened && len_paths[k]) {
            if (r == 0)
                r = cli_output_commit(&len_outs[k]);
            else
                cli_output_abort(&len_outs[k]);
        }
    }
    for (k = 0; k < MAX_LEVELS; k++) {
        cli_pixels_free(&levels[k]);
        cli_pixels_free(&lengths[k]);
        free(paths[k]);
        free(len_paths[k]);
    }
    return r;
}
