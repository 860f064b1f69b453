/* The table behind cli_map_format_find. */
#include "map_format.h"

#include <string.h>

static const cli_map_format map_formats[] = {
    { "rgb8", TBN_FORMAT_RGB8, 3, 8, 3 },    { "rgba8", TBN_FORMAT_RGBA8, 4, 8, 4 },
    { "rg8", TBN_FORMAT_RG8, 3, 8, 2 },      { "rg16", TBN_FORMAT_RG16, 3, 16, 2 },
    { "rgb16", TBN_FORMAT_RGB16, 3, 16, 3 }, { "rgba16", TBN_FORMAT_RGBA16, 4, 16, 4 },
};

const cli_map_format *cli_map_format_find(const char *name)
{
    size_t i;
    for (i = 0; i < sizeof map_formats / sizeof map_formats[0]; i++)
        if (strcmp(map_formats[i].name, name) == 0)
            return &map_formats[i];
    return NULL;
}
