/*
 * The even 2 x 2 mip kernel from RGBA8 to RGBA8, written once over the SIMD
 * vocabulary; lib/mip_sse2.c and lib/mip_avx2.c instantiate it after the
 * layout helper mip_pair_add (lane j of the result is lanes 2j + 2j+1 of the
 * concatenation a, b). It repeats the reference of lib/mip.c operation for
 * operation: the code sums S are exact integers, then in float
 * m = S q - 1, l2 = (x x + y y) + z z, n = m (1 / sqrt(l2)) (or +Z where
 * l2 is 0), quantised as tbni_unorm_from_signed does.
 */

KFN vi mip_quantise8(vf x)
{
    vf v = F_MUL(F_ADD(F_MUL(F_SET1(0.5f), x), F_SET1(0.5f)), F_SET1(255.0f));
    vi i;
    v = F_MIN(F_MAX(v, F_ZERO()), F_SET1(255.0f));
    i = F_CVTT(v);
    /* The compare's all-ones lanes are -1: subtracting adds one. */
    return I_SUB(i, CAST_FI(F_CMPGE(F_SUB(v, I_CVT(i)), F_SET1(0.5f))));
}

KFN_EXPORT size_t KNAME(tbni_mip_rgba8_kernel)(const unsigned char *row0, const unsigned char *row1, size_t count,
                                               unsigned char *out)
{
    const vi m02 = I_SET1(0x00ff00ff), m0 = I_SET1(0xff), m16 = I_SET1(0xffff);
    size_t j;
    for (j = 0; j + W <= count; j += W) {
        const unsigned char *p0 = row0 + 8 * j, *p1 = row1 + 8 * j;
        vi a0 = I_LOADU(p0), b0 = I_LOADU(p0 + 4 * W), a1 = I_LOADU(p1), b1 = I_LOADU(p1 + 4 * W);
        /* x and z side by side in 16-bit halves (sums of four codes fit), y alone. */
        vi xz = mip_pair_add(I_ADD(I_AND(a0, m02), I_AND(a1, m02)), I_ADD(I_AND(b0, m02), I_AND(b1, m02)));
        vi y = mip_pair_add(I_ADD(I_AND(I_SRLI(a0, 8), m0), I_AND(I_SRLI(a1, 8), m0)),
                            I_ADD(I_AND(I_SRLI(b0, 8), m0), I_AND(I_SRLI(b1, 8), m0)));
        vf q = F_SET1(TBNI_MIP_Q8F), one = F_SET1(1.0f);
        vf mx = F_SUB(F_MUL(I_CVT(I_AND(xz, m16)), q), one), my = F_SUB(F_MUL(I_CVT(y), q), one);
        vf mz = F_SUB(F_MUL(I_CVT(I_SRLI(xz, 16)), q), one);
        vf l2 = F_ADD(F_ADD(F_MUL(mx, mx), F_MUL(my, my)), F_MUL(mz, mz));
        vf inv = F_DIV(one, F_SQRT(l2));
        vf ok = F_CMPLT(F_ZERO(), l2);
        vi cx = mip_quantise8(F_AND(ok, F_MUL(mx, inv)));
        vi cy = mip_quantise8(F_AND(ok, F_MUL(my, inv)));
        vi cz = mip_quantise8(F_OR(F_AND(ok, F_MUL(mz, inv)), F_ANDNOT(ok, one)));
        I_STOREU(out + 4 * j, I_OR(I_OR(cx, I_SLLI(cy, 8)), I_OR(I_SLLI(cz, 16), I_SET1((int)0xff000000u))));
    }
    return j;
}
