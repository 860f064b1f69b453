/*
 * Which SIMD kernels a build has, and the attributes they are compiled with.
 * Included by lib/internal.h, so every source knows the TBNI_SSE2 / TBNI_AVX2
 * / TBNI_AVX512 switches; the vector operations themselves are in the
 * vocabulary headers lib/simd_sse2.h, simd_avx2.h and simd_avx512.h, which
 * only a kernel's per-ISA translation unit includes (doc/internals.md).
 *
 * SIMD is on by default, so that a build which compiles lib/ *.c without
 * configure gets the same kernels; TBN_NO_SIMD (what configure's
 * --disable-simd defines) leaves the scalar references alone. SSE2 is the
 * x86-64 baseline and needs no attribute. AVX2 (always with FMA, which every
 * AVX2 CPU has) and AVX-512F are compiled with target attributes and chosen
 * per call by lib/cpu.c, which needs gcc or clang. There are no NEON kernels
 * yet: AArch64 builds run the scalar references.
 */
#ifndef TBN_SIMD_H
#define TBN_SIMD_H

#if !defined(TBN_NO_SIMD) && (defined(__x86_64__) || defined(_M_X64))
#define TBNI_SSE2 1
#if defined(__GNUC__) || defined(__clang__)
#define TBNI_AVX2 1
#define TBNI_AVX512 1
#endif
#endif

#if defined(__GNUC__) || defined(__clang__)
#define TBNI_TARGET_AVX2 __attribute__((target("avx2,fma")))
#define TBNI_TARGET_AVX512 __attribute__((target("avx512f,avx2,fma")))
/* Kernel helpers that take a constant (a filter, an encoding) must be inlined
 * for the constant's switch to fold away; plain inline is only a hint. */
#define TBNI_ALWAYS_INLINE inline __attribute__((always_inline))
/* A hint that the cache line at p is read soon; no fault, no effect on results. */
#define TBNI_PREFETCH(p) __builtin_prefetch(p)
#else
#define TBNI_TARGET_AVX2
#define TBNI_TARGET_AVX512
#define TBNI_ALWAYS_INLINE inline
#define TBNI_PREFETCH(p) ((void)(p))
#endif

/* The kernel levels, in the order dispatch tries them downwards. A module's
 * test seam takes the highest level it may use. TBNI_LEVEL_BEST, what the
 * public functions ask for, is the fastest level this build and this CPU
 * have: AVX-512 only where the CPU runs 512-bit operations at full width. */
typedef enum tbni_level {
    TBNI_LEVEL_SCALAR = 0,
    TBNI_LEVEL_SSE2,
    TBNI_LEVEL_AVX2,
    TBNI_LEVEL_AVX512,
    TBNI_LEVEL_BEST
} tbni_level;

/* The highest level this build and this CPU both have, capped at `at_most`
 * (lib/cpu.c), or for TBNI_LEVEL_BEST the fastest of them. A kernel of level
 * L may run where tbni_level_have(L) == L, which is how the tests find every
 * level to compare. */
tbni_level tbni_level_have(tbni_level at_most);

/* The name of a level, for reports and test messages. */
const char *tbni_level_name(tbni_level level);

/* Kernels that leave single lanes to the scalar reference (inputs outside
 * the range where their arithmetic is exact enough) write the lanes they can,
 * leave the others untouched and list their indices in the caller's array of
 * this many entries, stopping before it could overflow; the caller runs the
 * reference on the list. No kernel calls back into its module. */
#define TBNI_REDO_CAPACITY 64

/* Orders the non-temporal stores a kernel made before the caller goes on
 * (sfence on x86; nothing elsewhere). */
void tbni_store_fence(void);

#endif /* TBN_SIMD_H */
