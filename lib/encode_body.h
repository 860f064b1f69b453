/*
 * The SIMD kernels of the normal encodings, written once over the kernel
 * vocabulary (lib/simd_sse2.h and its siblings) and included by
 * encode_sse2.c and encode_avx2.c, which add the code-word layout for 2, 3
 * and 4 bytes (load_words, store_words) and RG16's z (rg16_z). Integer steps
 * may use different instructions on the two ISAs (they are exact); float
 * steps are the same IEEE operations in the same order.
 *
 * Each step repeats the scalar reference in encode.c operation for operation
 * (same products, same sums in the same order, the same correctly rounded
 * divisions and square roots), so each lane's result is bit-identical to it.
 * A block holding a vector the fast path does not take (zero, NaN, Inf, or a
 * squared length outside the normal float range) stops the kernel: encode.c
 * hands it, and the tails, to the scalar reference.
 */

/* Packed codes to little-endian words: bytes 0-3 in w0, bytes 4-5 (the
 * 6-byte encodings) in w1. The 6-byte codes go through memory on every ISA;
 * the others take the ISA's load_words and store_words. */
KFN void k_load_words(size_t size, const unsigned char *in, vi *w0, vi *w1)
{
    uint32_t t0[W], t1[W];
    int j;
    if (size != 6) {
        *w0 = load_words(size, in);
        *w1 = I_ZERO();
        return;
    }
    for (j = 0; j < W; j++) {
        memcpy(&t0[j], in + 6 * j, 4);
        t1[j] = (uint32_t)in[6 * j + 4] | (uint32_t)in[6 * j + 5] << 8;
    }
    *w0 = I_LOADU(t0);
    *w1 = I_LOADU(t1);
}

KFN void k_store_words(size_t size, unsigned char *out, vi w0, vi w1)
{
    uint32_t t0[W], t1[W];
    int j;
    if (size != 6) {
        store_words(size, out, w0);
        return;
    }
    I_STOREU(t0, w0);
    I_STOREU(t1, w1);
    for (j = 0; j < W; j++) {
        memcpy(out + 6 * j, &t0[j], 4);
        memcpy(out + 6 * j + 4, &t1[j], 2);
    }
}

#define ALL_LANES ((1 << W) - 1)

KFN vf k_select(vf mask, vf a, vf b)
{
    return F_OR(F_AND(mask, a), F_ANDNOT(mask, b));
}

KFN vi k_selecti(vi mask, vi a, vi b)
{
    return I_OR(I_AND(mask, a), I_ANDNOT(mask, b));
}

KFN vf k_abs(vf v)
{
    return F_ANDNOT(F_SET1(-0.0f), v);
}

/* -1 where v < 0, else +1 (sign_not_zero). */
KFN vf k_sign_not_zero(vf v)
{
    return F_OR(F_AND(F_CMPLT(v, F_SET1(0.0f)), F_SET1(-0.0f)), F_SET1(1.0f));
}

KFN vf k_clamp_unit(vf v)
{
    return F_MIN(F_MAX(v, F_SET1(-1.0f)), F_SET1(1.0f));
}

/* round_away: a comparison mask is -1, so subtracting it adds one. */
KFN vi k_round_away(vf v)
{
    vi i = F_CVTT(v);
    vf f = F_SUB(v, I_CVT(i));
    i = I_SUB(i, CAST_FI(F_CMPGE(f, F_SET1(0.5f))));
    return I_ADD(i, CAST_FI(F_CMPLE(f, F_SET1(-0.5f))));
}

KFN int k_unit(vf x, vf y, vf z, vf *nx, vf *ny, vf *nz)
{
    vf len2 = F_ADD(F_ADD(F_MUL(x, x), F_MUL(y, y)), F_MUL(z, z));
    vf ok = F_AND(F_CMPGE(len2, F_SET1(FLT_MIN)), F_CMPLE(len2, F_SET1(FLT_MAX)));
    vf inv = F_DIV(F_SET1(1.0f), F_SQRT(len2));
    *nx = F_MUL(x, inv);
    *ny = F_MUL(y, inv);
    *nz = F_MUL(z, inv);
    return F_MOVEMASK(ok) == ALL_LANES;
}

KFN int k_oct_project(vf x, vf y, vf z, vf p[3], vf e[2])
{
    vf s = F_ADD(F_ADD(k_abs(x), k_abs(y)), k_abs(z));
    vf ok = F_AND(F_CMPGE(s, F_SET1(FLT_MIN)), F_CMPLE(s, F_SET1(FLT_MAX)));
    vf lower = F_CMPLT(z, F_SET1(0.0f));
    vf fx, fy;
    p[0] = F_DIV(x, s);
    p[1] = F_DIV(y, s);
    p[2] = F_DIV(z, s);
    fx = F_MUL(F_SUB(F_SET1(1.0f), k_abs(p[1])), k_sign_not_zero(p[0]));
    fy = F_MUL(F_SUB(F_SET1(1.0f), k_abs(p[0])), k_sign_not_zero(p[1]));
    e[0] = k_select(lower, fx, p[0]);
    e[1] = k_select(lower, fy, p[1]);
    return F_MOVEMASK(ok) == ALL_LANES;
}

/* oct_unfold in exact integers: with s = |a| + |b| and t = max(s - m, 0),
 * the folded field sign(a) (m - |b|) is a - sign(a) t, and t = 0 in the
 * upper half, so no select is needed. (I_SIGN may give 0 for a = 0; t is 0
 * there anyway, since |b| <= m.) */
KFN void k_oct_unfold(vi a, vi b, int32_t m, vf d[3])
{
    vi mv = I_SET1(m);
    vi s = I_ADD(I_ABS(a), I_ABS(b));
    vi t = I_MAX(I_SUB(s, mv), I_SET1(0));
    d[0] = I_CVT(I_SUB(a, I_SIGN(t, a)));
    d[1] = I_CVT(I_SUB(b, I_SIGN(t, b)));
    d[2] = I_CVT(I_SUB(mv, s));
}

/* oct_precise, on N independent blocks at once, step by step: one block's
 * chain of dependent operations (divide, square root, compare, ...) is longer
 * than the out-of-order window hides, so two blocks interleaved run nearly
 * twice as fast as one after the other. The distances are compared by
 * cross-multiplication, as in the reference. */
#define K_PRECISE_MAX_BLOCKS 2

KFN_LOOP void k_oct_precise(int n, vf p[][3], vf e[][2], int32_t m, vi code[][2])
{
    vf mf = F_SET1((float)m), u[K_PRECISE_MAX_BLOCKS][3], best_num[K_PRECISE_MAX_BLOCKS],
       best_len2[K_PRECISE_MAX_BLOCKS];
    vi lo[K_PRECISE_MAX_BLOCKS][2], hi[K_PRECISE_MAX_BLOCKS][2];
    int j, k;
    for (j = 0; j < n; j++) {
        vf inv_p = F_DIV(F_SET1(1.0f), F_SQRT(F_ADD(F_ADD(F_MUL(p[j][0], p[j][0]), F_MUL(p[j][1], p[j][1])),
                                                     F_MUL(p[j][2], p[j][2]))));
        u[j][0] = F_MUL(p[j][0], inv_p);
        u[j][1] = F_MUL(p[j][1], inv_p);
        u[j][2] = F_MUL(p[j][2], inv_p);
    }
    for (j = 0; j < n; j++) {
        for (k = 0; k < 2; k++) {
            vf v = F_MUL(k_clamp_unit(e[j][k]), mf);
            vi i = F_CVTT(v);
            lo[j][k] = I_ADD(i, CAST_FI(F_CMPGT(I_CVT(i), v)));
            hi[j][k] = I_SUB(lo[j][k], CAST_FI(F_CMPGT(v, I_CVT(lo[j][k]))));
        }
        code[j][0] = lo[j][0];
        code[j][1] = lo[j][1];
        best_num[j] = F_SET1(0.0f);
        best_len2[j] = F_SET1(1.0f);
    }
    for (k = 0; k < 4; k++) {
        for (j = 0; j < n; j++) {
            vi a = (k & 1) ? hi[j][0] : lo[j][0], b = (k & 2) ? hi[j][1] : lo[j][1];
            vf d[3], len2, len, dx, dy, dz, num, better;
            k_oct_unfold(a, b, m, d);
            len2 = F_ADD(F_ADD(F_MUL(d[0], d[0]), F_MUL(d[1], d[1])), F_MUL(d[2], d[2]));
            len = F_SQRT(len2);
            dx = F_SUB(F_MUL(u[j][0], len), d[0]);
            dy = F_SUB(F_MUL(u[j][1], len), d[1]);
            dz = F_SUB(F_MUL(u[j][2], len), d[2]);
            num = F_ADD(F_ADD(F_MUL(dx, dx), F_MUL(dy, dy)), F_MUL(dz, dz));
            if (k == 0) {
                best_num[j] = num;
                best_len2[j] = len2;
                continue; /* code already holds (lo, lo) */
            }
            better = F_CMPLT(F_MUL(num, best_len2[j]), F_MUL(best_num[j], len2));
            best_num[j] = k_select(better, num, best_num[j]);
            best_len2[j] = k_select(better, len2, best_len2[j]);
            code[j][0] = k_selecti(CAST_FI(better), a, code[j][0]);
            code[j][1] = k_selecti(CAST_FI(better), b, code[j][1]);
        }
    }
}

KFN vi k_oct_pack(int32_t m, const vi c[2])
{
    if (m == 127)
        return I_OR(I_AND(c[0], I_SET1(0xFF)), I_SLLI(I_AND(c[1], I_SET1(0xFF)), 8));
    if (m == 2047)
        return I_OR(I_AND(c[0], I_SET1(0xFFF)), I_SLLI(I_AND(c[1], I_SET1(0xFFF)), 12));
    return I_OR(I_AND(c[0], I_SET1(0xFFFF)), I_SLLI(c[1], 16));
}

/* One block of W normals to the little-endian words of their codes: bytes
 * 0-3 in w0, bytes 4-5 (16-bit three-component encodings) in w1. Returns 0
 * when some lane needs the scalar path. */
KFN_LOOP int k_encode_block(tbn_encoding encoding, vf x, vf y, vf z, vi *w0, vi *w1)
{
    const tbni_enc_family family = tbni_enc_family_of(encoding);
    const int32_t m = tbni_enc_max(encoding);
    const float mf = (float)m;
    if (family == TBNI_FAMILY_OCT) {
        vf p[1][3], e[1][2];
        vi c[1][2];
        if (!k_oct_project(x, y, z, p[0], e[0]))
            return 0;
        if (tbni_enc_precise(encoding)) {
            k_oct_precise(1, p, e, m, c);
        } else {
            c[0][0] = k_round_away(F_MUL(k_clamp_unit(e[0][0]), F_SET1(mf)));
            c[0][1] = k_round_away(F_MUL(k_clamp_unit(e[0][1]), F_SET1(mf)));
        }
        *w0 = k_oct_pack(m, c[0]);
        *w1 = I_SET1(0);
        return 1;
    } else {
        vf n[3];
        vi c[3];
        int k;
        if (!k_unit(x, y, z, &n[0], &n[1], &n[2]))
            return 0;
        for (k = 0; k < 3; k++) {
            if (family == TBNI_FAMILY_SNORM)
                c[k] = I_AND(k_round_away(F_MUL(n[k], F_SET1(mf))), I_SET1(m == 127 ? 0xFF : 0xFFFF));
            else
                c[k] = v_unorm_of_unit(n[k], mf); /* k_unit's |n| stays below 1 + 2^-20 */
        }
        if (m == 127 || m == 255) {
            *w0 = I_OR(I_OR(c[0], I_SLLI(c[1], 8)), family == TBNI_FAMILY_RG ? I_SET1(0) : I_SLLI(c[2], 16));
            *w1 = I_SET1(0);
        } else {
            *w0 = I_OR(c[0], I_SLLI(c[1], 16));
            *w1 = c[2];
        }
        return 1;
    }
}

KFN vf k_normalise(vf d[3], int may_be_zero)
{
    vf len2 = F_ADD(F_ADD(F_MUL(d[0], d[0]), F_MUL(d[1], d[1])), F_MUL(d[2], d[2]));
    vf inv = F_DIV(F_SET1(1.0f), F_SQRT(len2));
    d[0] = F_MUL(d[0], inv);
    d[1] = F_MUL(d[1], inv);
    d[2] = F_MUL(d[2], inv);
    if (may_be_zero) {
        vf zero = F_CMPEQ(len2, F_SET1(0.0f));
        d[0] = k_select(zero, F_SET1(0.0f), d[0]);
        d[1] = k_select(zero, F_SET1(0.0f), d[1]);
        d[2] = k_select(zero, F_SET1(1.0f), d[2]);
    }
    return len2;
}

/* Sign-extends the width-bit field at bit shift of each lane. */
#define K_FIELD_SIGNED(w, shift, width) I_SRAI(I_SLLI((w), 32 - (shift) - (width)), 32 - (width))

KFN_LOOP void k_decode_block(tbn_encoding encoding, vi w0, vi w1, vf d[3])
{
    const tbni_enc_family family = tbni_enc_family_of(encoding);
    const int32_t m = tbni_enc_max(encoding);
    vi c[3];
    int k;
    if (family == TBNI_FAMILY_OCT) {
        if (m == 127) {
            c[0] = K_FIELD_SIGNED(w0, 0, 8);
            c[1] = K_FIELD_SIGNED(w0, 8, 8);
        } else if (m == 2047) {
            c[0] = K_FIELD_SIGNED(w0, 0, 12);
            c[1] = K_FIELD_SIGNED(w0, 12, 12);
        } else {
            c[0] = K_FIELD_SIGNED(w0, 0, 16);
            c[1] = I_SRAI(w0, 16);
        }
        for (k = 0; k < 2; k++)
            c[k] = I_MAX(c[k], I_SET1(-m));
        k_oct_unfold(c[0], c[1], m, d);
        (void)k_normalise(d, 0);
        return;
    }
    if (family == TBNI_FAMILY_SNORM) {
        if (m == 127) {
            c[0] = K_FIELD_SIGNED(w0, 0, 8);
            c[1] = K_FIELD_SIGNED(w0, 8, 8);
            c[2] = K_FIELD_SIGNED(w0, 16, 8);
        } else {
            c[0] = K_FIELD_SIGNED(w0, 0, 16);
            c[1] = I_SRAI(w0, 16);
            c[2] = K_FIELD_SIGNED(w1, 0, 16);
        }
        for (k = 0; k < 3; k++)
            d[k] = I_CVT(I_MAX(c[k], I_SET1(-m)));
        (void)k_normalise(d, 1);
        return;
    }
    if (m == 255) {
        c[0] = I_AND(w0, I_SET1(0xFF));
        c[1] = I_AND(I_SRLI(w0, 8), I_SET1(0xFF));
        c[2] = I_AND(I_SRLI(w0, 16), I_SET1(0xFF));
    } else {
        c[0] = I_AND(w0, I_SET1(0xFFFF));
        c[1] = I_SRLI(w0, 16);
        c[2] = I_AND(w1, I_SET1(0xFFFF));
    }
    for (k = 0; k < 3; k++)
        c[k] = I_SUB(I_ADD(c[k], c[k]), I_SET1(m));
    d[0] = I_CVT(c[0]);
    d[1] = I_CVT(c[1]);
    if (family == TBNI_FAMILY_RG) {
        if (m == 255) {
            vf z2 = F_SUB(F_SUB(F_SET1(65025.0f), F_MUL(d[0], d[0])), F_MUL(d[1], d[1]));
            d[2] = F_SQRT(F_MAX(z2, F_SET1(0.0f)));
        } else {
            d[2] = rg16_z(c[0], c[1]);
        }
    } else {
        d[2] = I_CVT(c[2]);
    }
    (void)k_normalise(d, 0);
}

/* The precise encodings, two blocks at a time (see k_oct_precise). Returns
 * the number of normals done: all pairs, or up to a pair with a vector that
 * needs the reference. */
KFN_LOOP size_t k_encode_precise_pairs(tbn_encoding encoding, const void *normals, size_t count, size_t stride,
                                       unsigned char *out)
{
    const size_t size = tbn_encoding_size(encoding);
    const int32_t m = tbni_enc_max(encoding);
    size_t i;
    for (i = 0; i + 2 * W <= count; i += 2 * W) {
        const unsigned char *src = (const unsigned char *)normals + i * stride;
        vf x, y, z, p[2][3], e[2][2];
        vi c[2][2];
        int ok;
        v_load3_strided(src, stride, &x, &y, &z);
        ok = k_oct_project(x, y, z, p[0], e[0]);
        v_load3_strided(src + W * stride, stride, &x, &y, &z);
        ok &= k_oct_project(x, y, z, p[1], e[1]);
        if (!ok)
            break;
        k_oct_precise(2, p, e, m, c);
        k_store_words(size, out + i * size, k_oct_pack(m, c[0]), I_SET1(0));
        k_store_words(size, out + (i + W) * size, k_oct_pack(m, c[1]), I_SET1(0));
    }
    return i;
}

KFN_LOOP size_t k_encode_loop(tbn_encoding encoding, const void *normals, size_t count, size_t stride,
                              unsigned char *out)
{
    const size_t size = tbn_encoding_size(encoding);
    size_t i = 0;
    if (tbni_enc_precise(encoding)) {
        i = k_encode_precise_pairs(encoding, normals, count, stride, out);
        if (i + 2 * W <= count)
            return i;
    }
    for (; i + W <= count; i += W) {
        const unsigned char *src = (const unsigned char *)normals + i * stride;
        vf x, y, z;
        vi w0, w1;
        v_load3_strided(src, stride, &x, &y, &z);
        if (!k_encode_block(encoding, x, y, z, &w0, &w1))
            break;
        k_store_words(size, out + i * size, w0, w1);
    }
    return i;
}

/* Large packed outputs are written with non-temporal stores: they are far
 * larger than the caches, and streaming them out saves the read-for-ownership
 * of every destination line (12 of the 14 to 16 bytes a normal moves). Below
 * the threshold the output is left in the cache for its user. */
KFN_LOOP size_t k_decode_loop(tbn_encoding encoding, const unsigned char *in, size_t count, void *normals,
                              size_t stride)
{
    const size_t size = tbn_encoding_size(encoding);
    const int streaming = stride == 12 && count >= TBNI_ENCODE_STREAM_MIN &&
                          (uintptr_t)normals % TBNI_ENCODE_STREAM_ALIGN == 0;
    size_t i;
    for (i = 0; i + W <= count; i += W) {
        unsigned char *dst = (unsigned char *)normals + i * stride;
        vi w0, w1;
        vf d[3];
        k_load_words(size, in + i * size, &w0, &w1);
        k_decode_block(encoding, w0, w1, d);
        if (stride == 12) {
            v_store3(dst, d[0], d[1], d[2], streaming);
        } else {
            float t[3][W];
            int j;
            F_STOREU(t[0], d[0]);
            F_STOREU(t[1], d[1]);
            F_STOREU(t[2], d[2]);
            for (j = 0; j < W; j++) {
                float v[3] = { t[0][j], t[1][j], t[2][j] };
                memcpy(dst + (size_t)j * stride, v, sizeof v);
            }
        }
    }
    if (streaming)
        tbni_store_fence(); /* the streamed stores before anything the caller does next */
    return i;
}

KFN_EXPORT size_t KNAME(tbni_encode)(tbn_encoding encoding, const void *normals, size_t count, size_t stride,
                                     unsigned char *out)
{
    /* One loop per encoding, so each is compiled with its constants folded in. */
    switch (encoding) {
#define K_CASE(e) case e: return k_encode_loop(e, normals, count, stride, out);
    TBNI_EACH_ENCODING(K_CASE)
#undef K_CASE
    default:
        return 0;
    }
}

KFN_EXPORT size_t KNAME(tbni_decode)(tbn_encoding encoding, const unsigned char *in, size_t count, void *normals,
                                     size_t stride)
{
    switch (encoding) {
#define K_CASE(e) case e: return k_decode_loop(e, in, count, normals, stride);
    TBNI_EACH_ENCODING(K_CASE)
#undef K_CASE
    default:
        return 0;
    }
}
