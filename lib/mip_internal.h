/*
 * What the mip kernels and the tests share with lib/mip.c: the kernels of
 * the even 2 x 2 case from RGBA8 to RGBA8, and the test seam.
 */
#ifndef TBN_MIP_INTERNAL_H
#define TBN_MIP_INTERNAL_H

#include "internal.h"

/* The constant q of the mean m = S q - 1 of a 2 x 2 footprint of 8-bit
 * codes (S the exact sum of four codes), in float: 2 / (255 * 4). That case
 * (RGB8 or RGBA8 in, both sizes even) takes the mean's length and direction
 * in float, which the kernels repeat. */
#define TBNI_MIP_Q8F (2.0f / (255.0f * 4.0f))

/* One output row of the even case: out texel j is the 2 x 2 block of input
 * columns 2j, 2j + 1 of row0 and row1 (RGBA8 both), with no lengths. Whole
 * vectors from the start; returns how many output texels it wrote, the same
 * bytes the reference writes. */
#define TBNI_MIP_KERNELS(isa) \
    size_t tbni_mip_rgba8_kernel_##isa(const unsigned char *row0, const unsigned char *row1, size_t count, \
                                       unsigned char *out);
#if defined(TBNI_SSE2)
TBNI_MIP_KERNELS(sse2)
#endif
#if defined(TBNI_AVX2)
TBNI_MIP_KERNELS(avx2)
#endif
#if defined(TBNI_AVX512)
TBNI_MIP_KERNELS(avx512)
#endif
#undef TBNI_MIP_KERNELS

/* tbn_normal_mip with the kernels of the highest level at most `level`
 * (TBNI_LEVEL_SCALAR: the reference alone). */
tbn_status tbni_normal_mip_at(tbni_level level, const tbn_image *in, tbn_image *out, tbn_image *lengths);

#endif /* TBN_MIP_INTERNAL_H */
