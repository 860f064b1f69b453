/*
 * The SIMD kernel of tbn_texel_map's rows, written once over the kernel
 * vocabulary and included by texel_sse2.c and texel_avx2.c, which add
 * v_d_iota() (0, 1, ... in the double lanes) and v_texel_store(p, tri, b1, b2,
 * lanes): of the W / 2 texels at p, those whose bit is set in lanes (all of
 * them for TEXEL_ALL) and which are still empty get tri and b1, b2 rounded to
 * float.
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

#undef TEXEL_BLOCK
#undef TEXEL_ALL
