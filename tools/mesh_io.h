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
    float *tangents; /* 4 floats a vertex (xyz, w) when asked for and the file has them; else NULL */
    uint32_t *indices;
    size_t vertex_count, index_count;
} cli_mesh;

/* Returns 0, or -1 with a one-line reason in error. */
int cli_mesh_read(const char *path, cli_mesh *out, char *error, size_t error_size);

/* What cli_mesh_read_with takes from the file. */
enum {
    CLI_MESH_TEXCOORDS = 1, /* only meshes with texture coordinates, which are read */
    CLI_MESH_TANGENTS = 2   /* the file's tangents too, when every mesh read has them */
};

/* cli_mesh_read (which is CLI_MESH_TEXCOORDS) with the parts in what; without
 * CLI_MESH_TEXCOORDS every triangle mesh is read and texcoords is NULL.
 * The file's tangents are kept with w = +1 where its bitangent points along
 * w (N x T) in libtbn's convention, B toward increasing v (down the image):
 * Assimp's bitangents point up the image (the +Y of a green-up map, for glTF
 * and FBX alike), so w is the negated sign of (N x T) . B_file. */
int cli_mesh_read_with(const char *path, unsigned what, cli_mesh *out, char *error, size_t error_size);
void cli_mesh_free(cli_mesh *mesh);
tbn_mesh cli_mesh_view(const cli_mesh *mesh);

#endif
