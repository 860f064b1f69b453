/* The subcommands of tbn, one file each; main.c holds the table. Each takes
 * the arguments after its name and returns the exit status. */
#ifndef TBN_TOOL_COMMANDS_H
#define TBN_TOOL_COMMANDS_H

int cli_cmd_normalmap(int argc, char **argv);
int cli_cmd_convert(int argc, char **argv);
int cli_cmd_space(int argc, char **argv);
int cli_cmd_bake(int argc, char **argv);
int cli_cmd_demo(int argc, char **argv);
int cli_cmd_mips(int argc, char **argv);
int cli_cmd_blend(int argc, char **argv);

#endif
