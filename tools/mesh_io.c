/* Meshes through Assimp's C interface: one merged, indexed triangle mesh. */
#include "mesh_io.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <assimp/cimport.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

int cli_mesh_read(const char *path, cli_mesh *out, char *error, size_t error_size)
{
    return cli_mesh_read_with(path, CLI_MESH_TEXCOORDS, out, error, error_size);
}

/* A mesh cli_mesh_read_with takes. */
static int mesh_used(const struct aiMesh *mesh, unsigned what)
{
    if ((what & CLI_MESH_TEXCOORDS) && !mesh->mTextureCoords[0])
        return 0;
    return mesh->mNormals && (mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE);
}

int cli_mesh_read_with(const char *path, unsigned what, cli_mesh *out, char *error, size_t error_size)
{
    /* Pre-transforming puts every mesh in the root's space, the "object
     * space" an object-space map is baked in; flipping UVs gives v down. */
    const unsigned flags = aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_GenSmoothNormals |
                           aiProcess_PreTransformVertices | aiProcess_FlipUVs | aiProcess_SortByPType;
    const struct aiScene *scene = aiImportFile(path, flags);
    size_t vertices = 0, indices = 0, v = 0, k = 0;
    unsigned m, i, f;
    int uvs = (what & CLI_MESH_TEXCOORDS) != 0, tangents = (what & CLI_MESH_TANGENTS) != 0;
    memset(out, 0, sizeof *out);
    if (!scene) {
        snprintf(error, error_size, "%s: %s", path, aiGetErrorString());
        return -1;
    }
    for (m = 0; m < scene->mNumMeshes; m++) {
        const struct aiMesh *mesh = scene->mMeshes[m];
        if (!mesh_used(mesh, what))
            continue;
        if (!mesh->mTangents || !mesh->mBitangents)
            tangents = 0;
        vertices += mesh->mNumVertices;
        for (f = 0; f < mesh->mNumFaces; f++)
            indices += mesh->mFaces[f].mNumIndices == 3 ? 3 : 0;
    }
    if (indices == 0 || vertices > UINT32_MAX) {
        aiReleaseImport(scene);
        snprintf(error, error_size, "%s: %s", path,
                 indices == 0 ? (uvs ? "no triangles with texture coordinates" : "no triangles")
                              : "too many vertices");
        return -1;
    }
    out->positions = (float *)malloc(vertices * 3 * sizeof(float));
    out->normals = (float *)malloc(vertices * 3 * sizeof(float));
    out->texcoords = uvs ? (float *)malloc(vertices * 2 * sizeof(float)) : NULL;
    out->tangents = tangents ? (float *)malloc(vertices * 4 * sizeof(float)) : NULL;
    out->indices = (uint32_t *)malloc(indices * sizeof(uint32_t));
    if (!out->positions || !out->normals || (uvs && !out->texcoords) || (tangents && !out->tangents) ||
        !out->indices) {
        aiReleaseImport(scene);
        cli_mesh_free(out);
        snprintf(error, error_size, "out of memory");
        return -1;
    }
    for (m = 0; m < scene->mNumMeshes; m++) {
        const struct aiMesh *mesh = scene->mMeshes[m];
        size_t base = v;
        if (!mesh_used(mesh, what))
            continue;
        for (i = 0; i < mesh->mNumVertices; i++, v++) {
            out->positions[3 * v] = (float)mesh->mVertices[i].x;
            out->positions[3 * v + 1] = (float)mesh->mVertices[i].y;
            out->positions[3 * v + 2] = (float)mesh->mVertices[i].z;
            out->normals[3 * v] = (float)mesh->mNormals[i].x;
            out->normals[3 * v + 1] = (float)mesh->mNormals[i].y;
            out->normals[3 * v + 2] = (float)mesh->mNormals[i].z;
            if (uvs) {
                out->texcoords[2 * v] = (float)mesh->mTextureCoords[0][i].x;
                out->texcoords[2 * v + 1] = (float)mesh->mTextureCoords[0][i].y;
            }
            if (tangents) {
                const struct aiVector3D n = mesh->mNormals[i], t = mesh->mTangents[i], b = mesh->mBitangents[i];
                float side = (n.y * t.z - n.z * t.y) * b.x + (n.z * t.x - n.x * t.z) * b.y +
                             (n.x * t.y - n.y * t.x) * b.z;
                out->tangents[4 * v] = (float)t.x;
                out->tangents[4 * v + 1] = (float)t.y;
                out->tangents[4 * v + 2] = (float)t.z;
                out->tangents[4 * v + 3] = side > 0 ? -1.0f : 1.0f;
            }
        }
        for (f = 0; f < mesh->mNumFaces; f++) {
            const struct aiFace *face = &mesh->mFaces[f];
            if (face->mNumIndices != 3)
                continue;
            for (i = 0; i < 3; i++)
                out->indices[k++] = (uint32_t)(base + face->mIndices[i]);
        }
    }
    out->vertex_count = vertices;
    out->index_count = indices;
    aiReleaseImport(scene);
    return 0;
}

void cli_mesh_free(cli_mesh *mesh)
{
    free(mesh->positions);
    free(mesh->normals);
    free(mesh->texcoords);
    free(mesh->tangents);
    free(mesh->indices);
    memset(mesh, 0, sizeof *mesh);
}

tbn_mesh cli_mesh_view(const cli_mesh *mesh)
{
    tbn_mesh view;
    memset(&view, 0, sizeof view);
    view.positions = mesh->positions;
    view.normals = mesh->normals;
    view.texcoords = mesh->texcoords;
    view.vertex_count = mesh->vertex_count;
    view.indices = mesh->indices;
    view.index_count = mesh->index_count;
    return view;
}
