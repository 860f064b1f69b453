/*
 * The parts of the kernel vocabulary written over the vocabulary itself, the
 * same for every ISA: lane-by-lane fallbacks and the store of a vector whose
 * failed lanes go to the redo list. Included at the end of lib/simd_sse2.h,
 * simd_avx2.h and simd_avx512.h, after the types, the F_ operations and
 * v_interleave3 exist (a vocabulary with its own v_store3 defines
 * TBNI_V_OWN_STORE3 and needs no v_interleave3).
 */

#if !defined(TBNI_V_OWN_STORE3)
/* W packed triples from one vector per component; streaming: non-temporal
 * stores, p then W * 4-byte aligned. */
KFN void v_store3(unsigned char *p, vf x, vf y, vf z, int streaming)
{
    float *f = (float *)(void *)p;
    vf out[3];
    int k;
    v_interleave3(x, y, z, out);
    for (k = 0; k < 3; k++) {
        if (streaming)
            F_STREAM(f + W * k, out[k]);
        else
            F_STOREU(f + W * k, out[k]);
    }
}
#endif

/* W triples stride bytes apart, one at a time (any stride). */
KFN void v_load3_lanes(const unsigned char *base, size_t stride, vf *x, vf *y, vf *z)
{
    float t[3][W];
    int j;
    for (j = 0; j < W; j++) {
        float v[3];
        memcpy(v, base + (size_t)j * stride, sizeof v);
        t[0][j] = v[0];
        t[1][j] = v[1];
        t[2][j] = v[2];
    }
    *x = F_LOADU(t[0]);
    *y = F_LOADU(t[1]);
    *z = F_LOADU(t[2]);
}

/* W pairs stride bytes apart, one at a time (any stride). */
KFN void v_load2_lanes(const unsigned char *base, size_t stride, vf *u, vf *v)
{
    float t[2][W];
    int j;
    for (j = 0; j < W; j++) {
        float p[2];
        memcpy(p, base + (size_t)j * stride, sizeof p);
        t[0][j] = p[0];
        t[1][j] = p[1];
    }
    *u = F_LOADU(t[0]);
    *v = F_LOADU(t[1]);
}

/* W triples to out (packed, any alignment) where bit j of good is set, item
 * first + j; the others are left untouched and appended to redo. */
KFN void v_store3_or_redo(float *out, size_t first, vf x, vf y, vf z, int good, size_t *redo, size_t *n_redo)
{
    float t[3][W];
    int j;
    if (good == (1 << W) - 1) {
        v_store3((unsigned char *)(out + 3 * first), x, y, z, 0);
        return;
    }
    F_STOREU(t[0], x);
    F_STOREU(t[1], y);
    F_STOREU(t[2], z);
    for (j = 0; j < W; j++) {
        if ((good >> j) & 1) {
            float o[3] = { t[0][j], t[1][j], t[2][j] };
            memcpy(out + 3 * (first + (size_t)j), o, sizeof o);
        } else {
            redo[(*n_redo)++] = first + (size_t)j;
        }
    }
}

/* A prefetch of the input row at p, V_ROW_AHEAD bytes ahead, for kernels
 * that stream whole rows (mip levels, blends). The hardware's prefetching
 * alone leaves a 4096^2 RGBA8 mip level at two fifths of memcpy's rate from
 * DRAM; 2 KiB ahead brings it near memory speed (measured from 512 B to
 * 4 KiB). The address is formed as an integer: it may lie past the row,
 * which a prefetch may touch but a pointer may not point to. */
#define V_ROW_AHEAD 2048
#define V_PREFETCH_ROW(p) V_PREFETCH((uintptr_t)(p) + V_ROW_AHEAD)

/* tbni_unorm_from_signed(x, max) lane by lane, for |x| < 1 + 1 / (2 max)
 * (a component of a vector normalised in float, or of +Z), in five
 * operations. t = (x + 1) max is exactly twice the reference's
 * v = (0.5 x + 0.5) max, since halving commutes with rounding; so v rounded
 * with halves up, floor(v + 1/2), is (floor(t) + 1) / 2 in integers. Over
 * that range t lies in (-2, 2 max + 1): truncation then gives floor(t) or,
 * below 0, -1 or 0, which the halving turns to 0 as the reference's clamp
 * does, and the top stays at max. */
KFN vi v_unorm_of_unit(vf x, float max)
{
    vi t = F_CVTT(F_MUL(F_ADD(x, F_SET1(1.0f)), F_SET1(max)));
    return I_SRLI(I_ADD(t, I_SET1(1)), 1);
}
