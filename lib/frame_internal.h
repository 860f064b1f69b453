/*
 * Internals of the frame module (lib/frame.c), shared with the modules that
 * build frames the way tbn_frame does (light vectors, surfaces).
 */
#ifndef TBN_FRAME_INTERNAL_H
#define TBN_FRAME_INTERNAL_H

#include "internal.h"

/* tbn_frame in double precision: rows T, B, N, orthonormal and finite for any
 * input (the fallbacks are tbn_frame's). normal (3 floats) and tangent (4) are
 * the caller's and may have any alignment. */
void tbni_frame_build(const float *normal, const float *tangent, double frame[9]);

#endif /* TBN_FRAME_INTERNAL_H */
