/* Meshes for the tbn command, read through Assimp's C interface. */
#ifndef TBN_TOOL_MESH_IO_H
#define TBN_TOOL_MESH_IO_H

#include <stddef.h>
#include <stdint.h>

#include <tbn.h>

/* Every triangle of every mesh of a file that has texture coordinates, in
 * one indexed mesh: positions and normals in the file's root space (node
 * transforms applied), UV channel 0 with v running down the image (libtbn's
 * convention), normals generated where the file has none. */
typedef struct cli_mesh {
    float *positions, *normals, *texcoords;
    uint32_t *indices;
    size_t vertex_count, index_count;
} cli_mesh;

/* Returns 0, or -1 with a one-line reason in error. */
int cli_mesh_read(const char *path, cli_mesh *out, char *error, size_t error_size);
void cli_mesh_free(cli_mesh *mesh);
tbn_mesh cli_mesh_view(const cli_mesh *mesh);

#endif
