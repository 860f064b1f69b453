/*
 * Meshes of the bake's tests and bench: a mesh's arrays as one struct, and a
 * latitude-longitude grid over the unit sphere, (seg + 1) x (ring + 1)
 * vertices, row i (0 at the north pole) and column j (the seam's column
 * doubled, so UVs can run from 0 to 1), and its triangles. No test framework
 * needed.
 */
#ifndef TBN_TEST_LAT_LONG_H
#define TBN_TEST_LAT_LONG_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "tbn.h"

/* A mesh's arrays, owned by whoever filled them; tan holds one tangent a
 * corner (tbn_mikk_tangents) or NULL. */
typedef struct mesh_arrays {
    float *pos, *nrm, *uv, *tan;
    uint32_t *idx;
    size_t nv, ni;
} mesh_arrays;

/* The arrays as a tbn_mesh: packed, indexed. */
static inline tbn_mesh mesh_arrays_view(const mesh_arrays *m)
{
    tbn_mesh mesh;
    memset(&mesh, 0, sizeof mesh);
    mesh.positions = m->pos;
    mesh.normals = m->nrm;
    mesh.texcoords = m->uv;
    mesh.vertex_count = m->nv;
    mesh.indices = m->idx;
    mesh.index_count = m->ni;
    return mesh;
}

/* The unit direction of vertex (i, j); the poles exactly on the axis. */
static inline void lat_long_direction(int seg, int ring, int i, int j, double u[3])
{
    const double pi = 3.14159265358979323846;
    double th = pi * i / ring, ph = 2 * pi * (j % seg) / seg;
    u[0] = sin(th) * cos(ph);
    u[1] = sin(th) * sin(ph);
    u[2] = cos(th);
    if (i == 0 || i == ring)
        u[0] = u[1] = 0.0;
}

/* The grid's triangles, two a quad, one in the rings at the poles (where a
 * quad's two pole corners coincide), wound counter-clockwise seen from
 * outside. idx holds seg ring 6 entries; returns the count written. */
static inline size_t lat_long_indices(int seg, int ring, uint32_t *idx)
{
    size_t n = 0;
    int i, j;
    for (i = 0; i < ring; i++)
        for (j = 0; j < seg; j++) {
            uint32_t a = (uint32_t)(i * (seg + 1) + j), b = a + 1, c = a + (uint32_t)(seg + 1), d = c + 1;
            if (i != 0) {
                idx[n++] = a;
                idx[n++] = c;
                idx[n++] = b;
            }
            if (i != ring - 1) {
                idx[n++] = b;
                idx[n++] = c;
                idx[n++] = d;
            }
        }
    return n;
}

#endif
