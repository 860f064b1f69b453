/*
 * Internals of the normal encodings (lib/encode*.c), shared with the tests so
 * that they can hold every SIMD kernel against the scalar reference.
 *
 * Every kernel takes arguments that tbn_encode_normals / tbn_decode_normals
 * have already validated: a known encoding, non-NULL pointers, and a resolved
 * float stride (never 0). Encoded data is always packed.
 */
#ifndef TBN_ENCODE_INTERNAL_H
#define TBN_ENCODE_INTERNAL_H

#include "internal.h"

/* Fields of an encoding, shared by the scalar reference and the kernels. */
typedef enum tbni_enc_family {
    TBNI_FAMILY_UNORM, TBNI_FAMILY_SNORM, TBNI_FAMILY_RG, TBNI_FAMILY_OCT
} tbni_enc_family;

static inline tbni_enc_family tbni_enc_family_of(tbn_encoding encoding)
{
    switch (encoding) {
    case TBN_ENC_UNORM8: case TBN_ENC_UNORM16: return TBNI_FAMILY_UNORM;
    case TBN_ENC_SNORM8: case TBN_ENC_SNORM16: return TBNI_FAMILY_SNORM;
    case TBN_ENC_RG8: case TBN_ENC_RG16: return TBNI_FAMILY_RG;
    default: return TBNI_FAMILY_OCT;
    }
}

static inline bool tbni_enc_precise(tbn_encoding encoding)
{
    return encoding == TBN_ENC_OCT16_PRECISE || encoding == TBN_ENC_OCT24_PRECISE ||
           encoding == TBN_ENC_OCT32_PRECISE;
}

/* The largest code of a field: 255 / 65535 for unorm, 2^(b-1) - 1 for snorm. */
static inline int32_t tbni_enc_max(tbn_encoding encoding)
{
    switch (encoding) {
    case TBN_ENC_UNORM8: case TBN_ENC_RG8: return 255;
    case TBN_ENC_UNORM16: case TBN_ENC_RG16: return 65535;
    case TBN_ENC_SNORM8: case TBN_ENC_OCT16: case TBN_ENC_OCT16_PRECISE: return 127;
    case TBN_ENC_OCT24: case TBN_ENC_OCT24_PRECISE: return 2047;
    default: return 32767;
    }
}

/* X(e) for every encoding: the kernels and the scalar reference compile one
 * loop per encoding, with its constants folded in. */
#define TBNI_EACH_ENCODING(X) X(TBN_ENC_UNORM8) X(TBN_ENC_UNORM16) X(TBN_ENC_SNORM8) X(TBN_ENC_SNORM16) \
    X(TBN_ENC_RG8) X(TBN_ENC_RG16) X(TBN_ENC_OCT16) X(TBN_ENC_OCT24) X(TBN_ENC_OCT32) \
    X(TBN_ENC_OCT16_PRECISE) X(TBN_ENC_OCT24_PRECISE) X(TBN_ENC_OCT32_PRECISE)

/* The scalar reference: always built, and what the kernels must match bit for bit. */
void tbni_encode_scalar(tbn_encoding encoding, const void *normals, size_t count, size_t stride,
                        unsigned char *out);
void tbni_decode_scalar(tbn_encoding encoding, const unsigned char *in, size_t count, void *normals,
                        size_t stride);

/* The test seam: tbn_encode_normals / tbn_decode_normals after validation,
 * with kernels of at most `level` (TBNI_LEVEL_SCALAR: the reference alone). */
void tbni_encode_at(tbni_level level, tbn_encoding encoding, const void *normals, size_t count, size_t stride,
                    unsigned char *out);
void tbni_decode_at(tbni_level level, tbn_encoding encoding, const unsigned char *in, size_t count,
                    void *normals, size_t stride);

/* The kernels (lib/encode_body.h, one per ISA): each encodes or decodes the
 * leading normals it can and returns how many; the caller runs the reference
 * on what follows (a block with a vector the kernel leaves to it, or a tail
 * shorter than a vector) and calls again. Decoded arrays of at least
 * TBNI_ENCODE_STREAM_MIN packed normals whose destination is aligned to
 * TBNI_ENCODE_STREAM_ALIGN bytes are written with non-temporal stores. */
#define TBNI_ENCODE_STREAM_MIN ((size_t)1 << 21)
#define TBNI_ENCODE_STREAM_ALIGN 64
#define TBNI_ENCODE_KERNELS(isa) \
    size_t tbni_encode_##isa(tbn_encoding encoding, const void *normals, size_t count, size_t stride, \
                             unsigned char *out); \
    size_t tbni_decode_##isa(tbn_encoding encoding, const unsigned char *in, size_t count, void *normals, \
                             size_t stride);
#if defined(TBNI_SSE2)
TBNI_ENCODE_KERNELS(sse2)
#endif
#if defined(TBNI_AVX2)
TBNI_ENCODE_KERNELS(avx2)
#endif
#undef TBNI_ENCODE_KERNELS

#endif
