/*
 * The even 2 x 2 mip kernel from RGBA8 to RGBA8, written once over the SIMD
 * vocabulary; lib/mip_sse2.c and lib/mip_avx2.c instantiate it after two
 * layout helpers: mip_pair_add (lane j of the result is lanes 2j + 2j+1 of
 * the concatenation a, b, in an order of the ISA's choosing) and
 * mip_pair_order (that order undone). It repeats the reference of lib/mip.c
 * operation for operation: the code sums S are exact integers, then in
 * float m = S q - 1, l2 = (x x + y y) + z z, n = m (1 / sqrt(l2)) (or +Z
 * where l2 is 0), quantised as tbni_unorm_from_signed does.
 */

/* Vectors per block: the kernel first takes each vector's mean and
 * 1 / sqrt(l2), then quantises the block. Split so, the loop that waits on
 * the square root and the division holds no other work, and out-of-order
 * execution overlaps many of them instead of stalling on one. */
#define MIP_BLOCK 8

KFN_EXPORT size_t KNAME(tbni_mip_rgba8_kernel)(const unsigned char *row0, const unsigned char *row1, size_t count,
                                               unsigned char *out)
{
    const vi m02 = I_SET1(0x00ff00ff), m0 = I_SET1(0xff), m16 = I_SET1(0xffff);
    /* +Z's codes (128, 128, 255) with alpha, for blocks whose mean is 0. */
    const vi plus_z = I_SET1((int)0xffff8080u);
    const vf q = F_SET1(TBNI_MIP_Q8F), one = F_SET1(1.0f);
    size_t j = 0;
    while (count - j >= W) {
        vf m[MIP_BLOCK][3], inv[MIP_BLOCK];
        size_t n = (count - j) / W, b;
        if (n > MIP_BLOCK)
            n = MIP_BLOCK;
        for (b = 0; b < n; b++) {
            const unsigned char *p0 = row0 + 8 * (j + b * W), *p1 = row1 + 8 * (j + b * W);
            V_PREFETCH_ROW(p0);
            V_PREFETCH_ROW(p0 + 4 * W);
            V_PREFETCH_ROW(p1);
            V_PREFETCH_ROW(p1 + 4 * W);
            vi a0 = I_LOADU(p0), b0 = I_LOADU(p0 + 4 * W), a1 = I_LOADU(p1), b1 = I_LOADU(p1 + 4 * W);
            /* x and z side by side in 16-bit halves (sums of four codes fit), y alone. */
            vi xz = mip_pair_add(I_ADD(I_AND(a0, m02), I_AND(a1, m02)), I_ADD(I_AND(b0, m02), I_AND(b1, m02)));
            vi y = mip_pair_add(I_ADD(I_AND(I_SRLI(a0, 8), m0), I_AND(I_SRLI(a1, 8), m0)),
                                I_ADD(I_AND(I_SRLI(b0, 8), m0), I_AND(I_SRLI(b1, 8), m0)));
            vf mx = F_SUB(F_MUL(I_CVT(I_AND(xz, m16)), q), one), my = F_SUB(F_MUL(I_CVT(y), q), one);
            vf mz = F_SUB(F_MUL(I_CVT(I_SRLI(xz, 16)), q), one);
            vf l2 = F_ADD(F_ADD(F_MUL(mx, mx), F_MUL(my, my)), F_MUL(mz, mz));
            m[b][0] = mx;
            m[b][1] = my;
            m[b][2] = mz;
            inv[b] = F_DIV(one, F_SQRT(l2));
        }
        for (b = 0; b < n; b++) {
            /* Where l2 is 0, inv is infinite and the lanes are replaced by +Z. */
            vi cx = v_unorm_of_unit(F_MUL(m[b][0], inv[b]), 255.0f);
            vi cy = v_unorm_of_unit(F_MUL(m[b][1], inv[b]), 255.0f);
            vi cz = v_unorm_of_unit(F_MUL(m[b][2], inv[b]), 255.0f);
            vi texels = I_OR(I_OR(cx, I_SLLI(cy, 8)), I_OR(I_SLLI(cz, 16), I_SET1((int)0xff000000u)));
            texels = I_SELECT(CAST_FI(F_CMPLE(inv[b], F_SET1(FLT_MAX))), texels, plus_z);
            I_STOREU(out + 4 * (j + b * W), mip_pair_order(texels));
        }
        j += n * W;
    }
    return j;
}
