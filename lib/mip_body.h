/*
 * The even 2 x 2 mip kernel from RGBA8 to RGBA8, written once over the SIMD
 * vocabulary; lib/mip_sse2.c and lib/mip_avx2.c instantiate it after the
 * layout helper mip_pair_add (lane j of the result is lanes 2j + 2j+1 of the
 * concatenation a, b). It repeats the reference of lib/mip.c operation for
 * operation: the code sums S are exact integers, then in double
 * m = S q - 1, l2 = (x x + y y) + z z, n = m (1 / sqrt(l2)) (or +Z where
 * l2 is 0), rounded to float and quantised as tbni_unorm_from_signed does.
 */

KFN vi mip_quantise8(vd lo, vd hi)
{
    vf x = v_d_to_f(lo, hi);
    vf v = F_MUL(F_ADD(F_MUL(F_SET1(0.5f), x), F_SET1(0.5f)), F_SET1(255.0f));
    vi i;
    v = F_MIN(F_MAX(v, F_ZERO()), F_SET1(255.0f));
    i = F_CVTT(v);
    /* The compare's all-ones lanes are -1: subtracting adds one. */
    return I_SUB(i, CAST_FI(F_CMPGE(F_SUB(v, I_CVT(i)), F_SET1(0.5f))));
}

KFN void mip_direction(vd sx, vd sy, vd sz, vd out[3])
{
    vd q = D_SET1(TBNI_MIP_Q8), one = D_SET1(1.0);
    vd x = D_SUB(D_MUL(sx, q), one), y = D_SUB(D_MUL(sy, q), one), z = D_SUB(D_MUL(sz, q), one);
    vd l2 = D_ADD(D_ADD(D_MUL(x, x), D_MUL(y, y)), D_MUL(z, z));
    vd inv = D_DIV(one, D_SQRT(l2));
    vd ok = D_CMPLT(D_ZERO(), l2);
    out[0] = D_AND(ok, D_MUL(x, inv));
    out[1] = D_AND(ok, D_MUL(y, inv));
    out[2] = D_OR(D_AND(ok, D_MUL(z, inv)), D_ANDNOT(ok, one));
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
        vi x = I_AND(xz, m16), z = I_SRLI(xz, 16);
        vd lo[3], hi[3];
        vi cx, cy, cz;
        mip_direction(I_TO_D_LO(x), I_TO_D_LO(y), I_TO_D_LO(z), lo);
        mip_direction(I_TO_D_HI(x), I_TO_D_HI(y), I_TO_D_HI(z), hi);
        cx = mip_quantise8(lo[0], hi[0]);
        cy = mip_quantise8(lo[1], hi[1]);
        cz = mip_quantise8(lo[2], hi[2]);
        I_STOREU(out + 4 * j, I_OR(I_OR(cx, I_SLLI(cy, 8)), I_OR(I_SLLI(cz, 16), I_SET1((int)0xff000000u))));
    }
    return j;
}
