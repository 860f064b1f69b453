/* tbn: normal maps from the shell, and a demo of the library. main is the
 * table of subcommands; each lives in its own file (commands.h). */
#define _POSIX_C_SOURCE 200809L

#include <stdio.h>
#include <string.h>

#include <tbn.h>

#include "cli.h"
#include "commands.h"

#if !defined(TBN_TOOL_SPACE)
/* Without Assimp there is no mesh reader: the commands say so. */
int cli_cmd_space(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    return cli_fail("space: this tbn was built without Assimp, so it cannot read meshes");
}

int cli_cmd_bake(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    return cli_fail("bake: this tbn was built without Assimp, so it cannot read meshes");
}
#endif

static const struct {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} commands[] = {
    { "normalmap", cli_cmd_normalmap, "a tangent-space normal map from a height map" },
    { "convert", cli_cmd_convert, "a normal map between layouts and green conventions" },
    { "mips", cli_cmd_mips, "the mip chain of a normal map, vectors averaged, lengths optional" },
    { "blend", cli_cmd_blend, "a detail normal map over a base map (rnm, udn, whiteout, linear)" },
    { "space", cli_cmd_space, "a normal map between object and tangent space through a mesh" },
    { "bake", cli_cmd_bake, "normal and displacement maps of a simple mesh from a detailed one" },
    { "demo", cli_cmd_demo, "the demo pictures: a height field, its normal map, four spheres, a bake" },
};

static void print_usage(FILE *to)
{
    size_t i;
    fputs("usage: tbn COMMAND [OPTIONS] ARGUMENTS   (tbn COMMAND --help for each)\n"
          "       tbn --version | --help\n\ncommands:\n", to);
    for (i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(to, "  %-10s %s\n", commands[i].name, commands[i].summary);
}

int main(int argc, char **argv)
{
    size_t i;
    if (argc < 2) {
        print_usage(stderr);
        return CLI_EXIT_USAGE;
    }
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0) {
        print_usage(stdout);
        return CLI_EXIT_OK;
    }
    if (strcmp(argv[1], "--version") == 0) {
        printf("tbn %s\n", tbn_version_string());
        return CLI_EXIT_OK;
    }
    cli_install_signal_cleanup();
    for (i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (strcmp(argv[1], commands[i].name) == 0)
            return commands[i].run(argc - 2, argv + 2);
    fprintf(stderr, "tbn: unknown command '%s' (see 'tbn --help')\n", argv[1]);
    return CLI_EXIT_USAGE;
}
