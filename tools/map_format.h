/* The normal-map layouts the command writes: the library's format, and how
 * the PNG stores it. */
#ifndef TBN_TOOL_MAP_FORMAT_H
#define TBN_TOOL_MAP_FORMAT_H

#include <tbn.h>

typedef struct cli_map_format {
    const char *name;
    tbn_format format;
    unsigned png_channels, bit_depth;
    unsigned stored_channels; /* the library's: RG maps are written as RGB with blue 0,
                                 since PNG has no two-channel colour type */
} cli_map_format;

/* The format called name (rgb8, rgba8, rg8, rg16, rgb16, rgba16), or NULL. */
const cli_map_format *cli_map_format_find(const char *name);

/* The names, for messages: "rgb8, rgba8, rg8, rg16, rgb16, rgba16". */
#define CLI_MAP_FORMAT_NAMES "rgb8, rgba8, rg8, rg16, rgb16, rgba16"

#endif
