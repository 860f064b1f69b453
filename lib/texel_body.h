/*
 * The SIMD kernel of tbn_texel_map's rows, written once over the kernel
 * vocabulary and included by texel_sse2.c and texel_avx2.c, which add
 * v_d_iota() (0, 1, ... in the double lanes) and v_texel_store(p, tri, b1, b2,
 * lanes): the W / 2 texels at p, each whose bit is set in lanes and which is
 * still empty, given tri and b1, b2 rounded to float.
 *
 * A block is W / 2 texels, one double lane each, and repeats tbni_texel_put's
 * operations in its order, so it gives the reference's bits. A block may
 * start left of the row's span (the last one is moved back to end at the
 * row's end): the texels it holds outside the span are masked, and those of
 * the span it holds again are no longer empty. Every block stays within the
 * row, which is the caller's whole.
 */

KFN_EXPORT void KNAME(tbni_texel_rows)(tbni_texel_tri *t)
{
    const tbni_bary_map *m = t->m;
    const int64_t block = W / 2, width = (int64_t)t->width;
    const vd b1_c = D_SET1(m->b1_c), b2_c = D_SET1(m->b2_c), zero = D_ZERO(), one = D_SET1(1.0);
    const vd iota = v_d_iota();
    int64_t row;
    for (row = t->r0; row <= t->r1; row++) {
        tbn_texel *out = t->texels + (size_t)row * t->width;
        double b1_row = m->b1_0 + m->b1_r * (double)row, b2_row = m->b2_0 + m->b2_r * (double)row;
        const vd b1_r = D_SET1(b1_row), b2_r = D_SET1(b2_row);
        int64_t lo, hi, col;
        tbni_texel_span(t, &lo, &hi);
        if (width < block) {
            for (col = lo; col <= hi; col++)
                tbni_texel_put(out, col, b1_row, b2_row, m, t->tri);
            continue;
        }
        for (col = lo; col <= hi;) {
            int64_t start = col + block <= width ? col : width - block;
            int64_t first = lo - start, end = hi - start + 1;
            unsigned lanes;
            vd c = D_ADD(D_SET1((double)start), iota), b1, b2, sum, big;
            first = first < 0 ? 0 : first;
            end = end > block ? block : end;
            lanes = ((1u << end) - 1u) & ~((1u << first) - 1u);
            b1 = D_MAX(D_ADD(b1_r, D_MUL(b1_c, c)), zero);
            b2 = D_MAX(D_ADD(b2_r, D_MUL(b2_c, c)), zero);
            sum = D_ADD(b1, b2);
            big = D_CMPLT(one, sum);
            if ((unsigned)D_MOVEMASK(big) & lanes) {
                b1 = D_OR(D_AND(big, D_DIV(b1, sum)), D_ANDNOT(big, b1));
                b2 = D_OR(D_AND(big, D_DIV(b2, sum)), D_ANDNOT(big, b2));
            }
            v_texel_store(out + start, t->tri, b1, b2, lanes);
            col = start + block;
        }
    }
}
