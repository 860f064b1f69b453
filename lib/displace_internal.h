/*
 * Internals of tbn_displace_mesh (lib/displace.c), shared with its kernels,
 * tests and bench.
 */
#ifndef TBN_DISPLACE_INTERNAL_H
#define TBN_DISPLACE_INTERNAL_H

#include "internal.h"
#include "sample.h"

/* The test seam: vertices [begin, end) of tbn_displace_mesh on a checked mesh
 * and map, with kernels of at most `level` (TBNI_LEVEL_SCALAR: the reference,
 * each vertex exactly tbn_displace of tbn_sample_bilinear's sample). The
 * kernels blend the taps in float: their heights are within 4 float ulps of
 * the largest tap of the reference's, so positions agree within
 * 4 ulp(max tap) |scale| + 2 ulp(|p| + |offset|). */
void tbni_displace_mesh_at(tbni_level level, const tbni_mesh *mesh, const tbni_height_map *map, float scale,
                           float midlevel, float *out, size_t begin, size_t end);

/* The kernels (lib/displace_body.h): whole vectors of vertices from begin;
 * the vertices whose taps wrap or whose inputs leave the float-safe range are
 * not written but appended to redo (TBNI_REDO_CAPACITY entries, *redo_count
 * used). Return where they stopped: the last whole vector, or where redo
 * could overflow. Only for meshes and maps that lib/displace.c's kernel_fits
 * accepts. */
#define TBNI_DISPLACE_KERNELS(isa) \
    size_t tbni_displace_kernel_##isa(const tbni_mesh *m, const tbni_height_map *map, float scale, \
                                      float midlevel, float *out, size_t begin, size_t end, size_t *redo, \
                                      size_t *redo_count);
#if defined(TBNI_SSE2)
TBNI_DISPLACE_KERNELS(sse2)
#endif
#if defined(TBNI_AVX2)
TBNI_DISPLACE_KERNELS(avx2)
#endif
#undef TBNI_DISPLACE_KERNELS

#endif /* TBN_DISPLACE_INTERNAL_H */
