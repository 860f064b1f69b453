/*
 * Internals of the BVH module (lib/bvh.c), shared with its tests and bench:
 * the layout of a built BVH in the caller's memory, and the test seam.
 *
 * Layout (tbn_bvh_size gives the total):
 *   - a header of TBNI_BVH_HEADER bytes at the start of the caller's buffer,
 *     read and written with memcpy (the buffer may have any alignment);
 *   - up to 63 bytes of padding, so that the data start on a 64-byte
 *     boundary (the header records how many);
 *   - node_count nodes of 32 bytes, the root first; the two children of an
 *     inner node are adjacent (first_child, first_child + 1), so that both
 *     boxes lie in one cache line;
 *   - triangle_count triangle records of 40 bytes, in leaf order: the three
 *     corners as stored in the mesh (floats, bit for bit) and the triangle's
 *     index in the mesh.
 * Triangles with a NaN or Inf coordinate are not stored (no ray hits them),
 * so triangle_count may be less than the mesh's.
 */
#ifndef TBN_BVH_INTERNAL_H
#define TBN_BVH_INTERNAL_H

#include "internal.h"

#define TBNI_BVH_MAGIC 0x48564254u /* "TBVH" */
#define TBNI_BVH_HEADER 64u
/* Leaves hold at most this many triangles. */
#define TBNI_BVH_MAX_LEAF 8u
/* Below this depth nodes are split by the surface area heuristic; deeper
 * ones (and those SAH cannot split) at the middle of their triangle range,
 * which bounds the depth by TBNI_BVH_SAH_DEPTH + 32 and the build time by
 * O(n log n). */
#define TBNI_BVH_SAH_DEPTH 64u
#define TBNI_BVH_MAX_DEPTH (TBNI_BVH_SAH_DEPTH + 34u)
#define TBNI_BVH_BINS 32u
/* The largest mesh: triangle and node indices fit in 32 bits. */
#define TBNI_BVH_MAX_TRIANGLES 0x7FFFFFFFu

typedef struct tbni_bvh_header {
    uint32_t magic;
    uint32_t data_offset;     /* bytes from the buffer's start to the first node */
    uint32_t node_count;
    uint32_t triangle_count;  /* records stored (finite triangles) */
    uint32_t mesh_triangles;  /* triangles of the mesh built from */
    uint32_t depth;           /* levels below the root */
    uint64_t size;            /* tbn_bvh_size of the mesh */
    float lo[3], hi[3];       /* the stored triangles' bounding box; lo > hi when there are none */
} tbni_bvh_header;

_Static_assert(sizeof(tbni_bvh_header) <= TBNI_BVH_HEADER, "tbni_bvh_header fits its space");

/* count = 0: an inner node whose children are nodes first and first + 1;
 * count > 0: a leaf over records [first, first + count). */
typedef struct tbni_bvh_node {
    float lo[3], hi[3];
    uint32_t first, count;
} tbni_bvh_node;

/* The box is read as six consecutive floats. */
_Static_assert(sizeof(tbni_bvh_node) == 32 && offsetof(tbni_bvh_node, hi) == 12, "tbni_bvh_node layout");

typedef struct tbni_bvh_triangle {
    float v[3][3];
    uint32_t id;
} tbni_bvh_triangle;

/* A checked view of a built BVH; false when bvh holds none. */
typedef struct tbni_bvh_view {
    tbni_bvh_header header;
    const tbni_bvh_node *nodes;
    const tbni_bvh_triangle *triangles;
} tbni_bvh_view;

bool tbni_bvh_view_of(const void *bvh, tbni_bvh_view *view);

/* The test seam: tbn_bvh_raycast with the node and triangle kernels of the
 * highest level at most `level` (the scalar reference is the only one yet:
 * every level runs it). */
int tbni_bvh_raycast_at(tbni_level level, const void *bvh, const float origin[3], const float direction[3],
                        float t_min, float t_max, tbn_hit *hit);

/* The watertight ray-triangle test of the module (Woop, Benthin and Wald,
 * JCGT 2013), in double precision on the float corners: 1 with the float t
 * and the barycentrics of corners 1 and 2 when the ray crosses the triangle
 * (either face; edges and corners included), else 0. The ray's permutation
 * and shear come from tbni_bvh_ray_setup. */
typedef struct tbni_bvh_ray {
    double o[3], d[3];
    double inv[3];            /* 1 / d per axis; 0 where d is 0 */
    int kx, ky, kz;           /* the axis of the largest |d| is kz */
    double sx, sy, sz;        /* the shear */
    unsigned zero_axes;       /* bit k: d[k] == 0 */
} tbni_bvh_ray;

void tbni_bvh_ray_setup(const float origin[3], const float direction[3], tbni_bvh_ray *ray);
int tbni_bvh_triangle_test(const tbni_bvh_ray *ray, const float v[3][3], float *t, float *b1, float *b2);

#endif /* TBN_BVH_INTERNAL_H */
