/* Validation shared by every function that reads a tbn_mesh. */
#include "internal.h"

tbn_status tbni_check_array(const void *base, size_t count, size_t stride, size_t element_size)
{
    size_t span;
    if (stride != 0 && stride < element_size)
        return TBN_E_RANGE;
    if (count == 0)
        return TBN_OK;
    stride = tbni_stride(stride, element_size);
    if (!tbni_size_mul(count - 1, stride, &span) || !tbni_size_add(span, element_size, &span))
        return TBN_E_RANGE;
    /* The last element must be addressable from base without wrapping. */
    if (span > UINTPTR_MAX - (uintptr_t)base)
        return TBN_E_RANGE;
    return TBN_OK;
}

static tbn_status check_attribute(const float *data, size_t stride, size_t count, size_t floats,
                                  const unsigned char **out, size_t *out_stride)
{
    tbn_status status;
    if (!data)
        return TBN_E_NULL;
    status = tbni_check_array(data, count, stride, floats * sizeof(float));
    if (status != TBN_OK)
        return status;
    *out = (const unsigned char *)data;
    *out_stride = tbni_stride(stride, floats * sizeof(float));
    return TBN_OK;
}

/* Whether every index is below vertex_count. Blocks gather the compare
 * results with an OR and no branch per index, which compilers turn into
 * vector compares, so that the scan of a large mesh runs near memory speed
 * instead of a compare and a branch at a time. */
static bool indices_below(const uint32_t *indices, size_t count, size_t vertex_count)
{
    enum { SCAN_BLOCK = 4096 };
    uint32_t limit;
    size_t i = 0;
    if (vertex_count > UINT32_MAX)
        return true;
    limit = (uint32_t)vertex_count;
    while (i < count) {
        size_t end = count - i > SCAN_BLOCK ? i + SCAN_BLOCK : count;
        uint32_t outside = 0;
        for (; i < end; i++)
            outside |= (uint32_t)(tbni_index(indices, i) >= limit);
        if (outside)
            return false;
    }
    return true;
}

static tbn_status mesh_check(const tbn_mesh *mesh, unsigned needs, bool scan, tbni_mesh *out)
{
    tbni_mesh m;
    tbn_status status;

    if (!mesh || !out)
        return TBN_E_NULL;
    memset(&m, 0, sizeof m);
    if (needs & TBNI_NEED_POSITIONS) {
        status = check_attribute(mesh->positions, mesh->positions_stride, mesh->vertex_count, 3,
                                 &m.positions, &m.positions_stride);
        if (status != TBN_OK)
            return status;
    }
    if (needs & TBNI_NEED_NORMALS) {
        status = check_attribute(mesh->normals, mesh->normals_stride, mesh->vertex_count, 3,
                                 &m.normals, &m.normals_stride);
        if (status != TBN_OK)
            return status;
    }
    if (needs & TBNI_NEED_TEXCOORDS) {
        status = check_attribute(mesh->texcoords, mesh->texcoords_stride, mesh->vertex_count, 2,
                                 &m.texcoords, &m.texcoords_stride);
        if (status != TBN_OK)
            return status;
    }
    m.vertex_count = mesh->vertex_count;
    m.indices = mesh->indices;
    m.corner_count = mesh->indices ? mesh->index_count : mesh->vertex_count;
    if (m.corner_count % 3 != 0)
        return TBN_E_RANGE;
    m.triangle_count = m.corner_count / 3;
    if (mesh->indices) {
        if (tbni_check_array(mesh->indices, mesh->index_count, 0, sizeof(uint32_t)) != TBN_OK)
            return TBN_E_RANGE;
        if (scan && !indices_below(mesh->indices, mesh->index_count, mesh->vertex_count))
            return TBN_E_RANGE;
    }
    *out = m;
    return TBN_OK;
}

tbn_status tbni_mesh_check(const tbn_mesh *mesh, unsigned needs, tbni_mesh *out)
{
    return mesh_check(mesh, needs, true, out);
}

tbn_status tbni_mesh_check_unscanned(const tbn_mesh *mesh, unsigned needs, tbni_mesh *out)
{
    return mesh_check(mesh, needs, false, out);
}

static const uint32_t no_indices[1] = { 0 };

tbn_status tbni_mesh_check_vertices(const tbn_mesh *mesh, unsigned needs, tbni_mesh *out)
{
    tbn_mesh vertices_only;
    if (!mesh)
        return TBN_E_NULL;
    /* An indexed mesh with no triangles: tbni_mesh_check then validates every
     * attribute over vertex_count and reads no index, whatever the caller's
     * indices and index_count hold, and accepts any vertex count. */
    tbn_status status;
    vertices_only = *mesh;
    vertices_only.indices = no_indices;
    vertices_only.index_count = 0;
    status = tbni_mesh_check(&vertices_only, needs, out);
    if (status == TBN_OK)
        out->indices = NULL; /* nothing may read no_indices */
    return status;
}
