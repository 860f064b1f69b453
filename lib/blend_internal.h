/*
 * What the blend kernels and the tests share with lib/blend.c: the 8-bit
 * blend in float, the kernels of RGBA8 base, detail and output, and the test
 * seam.
 */
#ifndef TBN_BLEND_INTERNAL_H
#define TBN_BLEND_INTERNAL_H

#include "internal.h"

/* count texels of RGBA8 base and detail blended by mode into RGBA8 out.
 * Whole vectors from the start; returns how many texels it wrote, the same
 * bytes the reference writes. */
#define TBNI_BLEND_KERNELS(isa) \
    size_t tbni_blend_rgba8_kernel_##isa(tbn_blend mode, const unsigned char *base, const unsigned char *detail, \
                                         size_t count, unsigned char *out);
#if defined(TBNI_SSE2)
TBNI_BLEND_KERNELS(sse2)
#endif
#if defined(TBNI_AVX2)
TBNI_BLEND_KERNELS(avx2)
#endif
#if defined(TBNI_AVX512)
TBNI_BLEND_KERNELS(avx512)
#endif
#undef TBNI_BLEND_KERNELS

/* tbn_blend_normal_maps with the kernels of the highest level at most
 * `level` (TBNI_LEVEL_SCALAR: the reference alone). */
tbn_status tbni_blend_normal_maps_at(tbni_level level, tbn_blend mode, const tbn_image *base,
                                     const tbn_image *detail, tbn_image *out);

#endif /* TBN_BLEND_INTERNAL_H */
