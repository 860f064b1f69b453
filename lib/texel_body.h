/*
 * The SIMD kernel of tbn_texel_map's rows, written once over the kernel
 * vocabulary and included by texel_sse2.c and texel_avx2.c, which add
 * v_d_iota() (0, 1, ... in the double lanes) and v_texel_store(p, tri, b1, b2,
 * lanes): of the W / 2 texels at p, those whose bit is set in lanes (all of
 * them for TEXEL_ALL) and which are still empty get tri and b1, b2 rounded to
 * float.
 *
 * It also holds the check of a map's texels (k_texels_check), which reads
 * W texels, 3 W words, a step.
 *
 * A block is W / 2 texels, one double lane each, and repeats tbni_texel_put's
 * operations in its order, so it gives the reference's bits. The last block
 * of a row's span may reach past the map's edge; it is then moved back to end
 * there, and the texels it holds left of where it was are masked. Every block
 * stays within its row, which belongs wholly to the caller.
 */

#define TEXEL_BLOCK (W / 2)
#define TEXEL_ALL ((1u << TEXEL_BLOCK) - 1u)

/* The block of columns c (as doubles) at p. */
KFN_LOOP void k_texel_block(tbn_texel *p, vd c, vd b1_r, vd b2_r, vd b1_c, vd b2_c, uint32_t tri, unsigned lanes)
{
    const vd zero = D_ZERO(), one = D_SET1(1.0);
    vd b1 = D_MAX(D_ADD(b1_r, D_MUL(b1_c, c)), zero);
    vd b2 = D_MAX(D_ADD(b2_r, D_MUL(b2_c, c)), zero);
    vd sum = D_ADD(b1, b2), big = D_CMPLT(one, sum);
    if ((unsigned)D_MOVEMASK(big) & lanes) {
        b1 = D_OR(D_AND(big, D_DIV(b1, sum)), D_ANDNOT(big, b1));
        b2 = D_OR(D_AND(big, D_DIV(b2, sum)), D_ANDNOT(big, b2));
    }
    v_texel_store(p, tri, b1, b2, lanes);
}

KFN_EXPORT void KNAME(tbni_texel_rows)(tbni_texel_tri *tri)
{
    /* A copy the texel stores cannot alias, so that it stays in registers. */
    tbni_texel_tri t = *tri;
    const int64_t block = TEXEL_BLOCK, width = (int64_t)t.width;
    const vd b1_c = D_SET1(t.m.b1_c), b2_c = D_SET1(t.m.b2_c), iota = v_d_iota(), step = D_SET1((double)block);
    int64_t row;
    for (row = t.r0; row <= t.r1; row++) {
        tbn_texel *out = t.texels + (size_t)row * t.width;
        double b1_row = t.m.b1_0 + t.m.b1_r * (double)row, b2_row = t.m.b2_0 + t.m.b2_r * (double)row;
        const vd b1_r = D_SET1(b1_row), b2_r = D_SET1(b2_row);
        int64_t lo, hi, col;
        vd c;
        tbni_texel_span(&t, &lo, &hi);
        if (width < block) {
            for (col = lo; col <= hi; col++)
                tbni_texel_put(out, col, b1_row, b2_row, &t.m, t.tri);
            continue;
        }
        /* Column doubles stepped by the block: integers, so exact. */
        c = D_ADD(D_SET1((double)lo), iota);
        for (col = lo; col + block - 1 <= hi; col += block, c = D_ADD(c, step))
            k_texel_block(out + col, c, b1_r, b2_r, b1_c, b2_c, t.tri, TEXEL_ALL);
        if (col <= hi) {
            int64_t start = col + block <= width ? col : width - block;
            unsigned lanes = ((2u << (hi - start)) - 1u) & ~((1u << (col - start)) - 1u);
            k_texel_block(out + start, D_ADD(D_SET1((double)start), iota), b1_r, b2_r, b1_c, b2_c, t.tri, lanes);
        }
    }
}

/* The lanes of v that are all ones, as bits. */
KFN uint64_t k_lane_bits(vi v)
{
    return (uint64_t)(uint32_t)F_MOVEMASK(CAST_IF(v));
}

/* tbni_texels_valid_at's test over whole steps of W texels, on the words
 * of the texels (a triangle, then two weights) as they lie in memory: each
 * test gives a bit per word, 3 W bits a step, and the weights' bits are
 * moved onto their texel's triangle word (one and two places down) to meet
 * its coverage. A triangle t is at or past limit exactly when t + 1,
 * wrapping, exceeds limit unsigned (TBN_NO_TRIANGLE wraps to 0); a weight is
 * not finite exactly when its exponent bits are all ones. Returns the
 * texels looked at and sets *bad when one of them fails. */
KFN_EXPORT size_t KNAME(tbni_texels_check)(const tbn_texel *texels, size_t count, uint32_t limit, bool *bad)
{
    const vi one = I_SET1(1), sign = I_SET1(INT32_MIN), above = I_SET1((int32_t)(limit ^ 0x80000000u));
    const vi exponent = I_SET1(0x7f800000), none = I_SET1(-1);
    uint64_t triangle_words = 0, found = 0;
    size_t i;
    int k;
    for (k = 0; k < W; k++)
        triangle_words |= (uint64_t)1 << (3 * k);
    for (i = 0; i + W <= count; i += W) {
        const unsigned char *p = (const unsigned char *)(texels + i);
        uint64_t past = 0, uncovered = 0, nonfinite = 0;
        for (k = 0; k < 3; k++) {
            vi v = I_LOADU(p + (size_t)k * W * sizeof(uint32_t));
            past |= k_lane_bits(I_CMPGT(I_XOR(I_ADD(v, one), sign), above)) << (k * W);
            uncovered |= k_lane_bits(I_CMPEQ(v, none)) << (k * W);
            nonfinite |= k_lane_bits(I_CMPEQ(I_AND(v, exponent), exponent)) << (k * W);
        }
        found |= (past | ((nonfinite >> 1 | nonfinite >> 2) & ~uncovered)) & triangle_words;
    }
    *bad = found != 0;
    return i;
}

#undef TEXEL_BLOCK
#undef TEXEL_ALL
