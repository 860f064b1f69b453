/* tbn space: normal maps between object and tangent space through a mesh. */
#ifndef TBN_TOOL_CMD_SPACE_H
#define TBN_TOOL_CMD_SPACE_H

/* argv holds the arguments after "space"; returns the exit status. */
int cmd_space(int argc, char **argv);

#endif
