/*
 * The vector kernels of the height-to-normal conversion, written once over the
 * kernel vocabulary (lib/simd_sse2.h and its siblings) and included by
 * height_sse2.c, height_avx2.c and height_avx512.c. Each expression mirrors
 * lib/height.c's scalar stage of the same name, operation for operation. The
 * stages that convert a count of texels return how many they did (whole
 * vectors); tbni_height_run gives the rest to the scalar stages.
 */

static KATTR size_t k_load(tbn_format format, const unsigned char *src_row, size_t first, size_t count,
                                 float *out)
{
    size_t i = 0;
    switch (format) {
    case TBN_FORMAT_R8:
        for (; i + W <= count; i += W)
            F_STOREU(out + i, v_load_u8(src_row + first + i));
        break;
    case TBN_FORMAT_R16:
        for (; i + W <= count; i += W)
            F_STOREU(out + i, v_load_u16(src_row + 2 * (first + i)));
        break;
    default: {
        vf lo = F_SET1(-TBNI_HEIGHT_VALUE_LIMIT), hi = F_SET1(TBNI_HEIGHT_VALUE_LIMIT);
        for (; i + W <= count; i += W) {
            vf h;
            memcpy(&h, src_row + 4 * (first + i), sizeof h);
            h = v_finite_or_zero(h);
            F_STOREU(out + i, F_MIN(F_MAX(h, lo), hi));
        }
        break;
    }
    }
    return i;
}

#define AT(row, i, offset) F_LOADU((row) + (i) + (offset))

/* 2 v + a, which the scalar code writes 2.0f * v + a: the product is exact
 * (the heights and their sums are far inside float's range), so one
 * multiply-add rounds the sum where the scalar sum is rounded. */
KFN vf k_twice_plus(vf v, vf a)
{
    return F_MULADD(v, F_SET1(2.0f), a);
}

KFN vf k_clamp_slope(vf s)
{
    return F_MIN(F_MAX(s, F_SET1(-TBNI_HEIGHT_SLOPE_LIMIT)), F_SET1(TBNI_HEIGHT_SLOPE_LIMIT));
}

/* Each filter is a derivative and a smoothing kernel of five taps (m2, m1, c,
 * p1, p2, the outer two used by the 5x5 filter only): applied along a row
 * they give the row's d and s; applied down the window to the rows' d and s
 * they give the x and y sums. The same expressions as height.c's scalar
 * stages, in the same order. Always inlined with a constant filter. */
KFN_LOOP vf k_derivative(tbn_filter filter, vf m2, vf m1, vf c, vf p1, vf p2)
{
    switch (filter) {
    case TBN_FILTER_FORWARD:
        return F_SUB(p1, c);
    case TBN_FILTER_SOBEL5:
        return k_twice_plus(F_SUB(p1, m1), F_SUB(p2, m2));
    default:
        return F_SUB(p1, m1);
    }
}

KFN_LOOP vf k_smoothing(tbn_filter filter, vf m2, vf m1, vf c, vf p1, vf p2)
{
    switch (filter) {
    case TBN_FILTER_SOBEL:
        return k_twice_plus(c, F_ADD(m1, p1));
    case TBN_FILTER_SCHARR:
        return F_ADD(F_MUL(F_SET1(3.0f), F_ADD(m1, p1)), F_MUL(F_SET1(10.0f), c));
    case TBN_FILTER_PREWITT:
        return F_ADD(F_ADD(m1, p1), c);
    case TBN_FILTER_SOBEL5:
        return F_ADD(F_MULADD(F_SET1(4.0f), F_ADD(m1, p1), F_ADD(m2, p2)), F_MUL(F_SET1(6.0f), c));
    default:
        return c;
    }
}

/* One input row's d and s at vector i (p indexable from -radius). */
KFN_LOOP void k_rowprep_at(tbn_filter filter, const float *p, ptrdiff_t i, vf *d,
                                                          vf *s)
{
    int wide = filter == TBN_FILTER_SOBEL5;
    vf m2 = wide ? AT(p, i, -2) : F_ZERO(), p2 = wide ? AT(p, i, 2) : F_ZERO();
    vf m1 = AT(p, i, -1), c = AT(p, i, 0), p1 = AT(p, i, 1);
    *d = k_derivative(filter, m2, m1, c, p1, p2);
    *s = k_smoothing(filter, m2, m1, c, p1, p2);
}

/* The window's x and y sums at vector i: the rows' d smoothed down, their s
 * differenced down. */
KFN_LOOP void k_window_at(tbn_filter filter, const float *const *d,
                                                         const float *const *s, ptrdiff_t i, vf *gx, vf *gy)
{
    int wide = filter == TBN_FILTER_SOBEL5, c = wide ? 2 : 1;
    vf zero = F_ZERO();
    *gx = k_smoothing(filter, wide ? AT(d[0], i, 0) : zero, AT(d[c - 1], i, 0), AT(d[c], i, 0),
                        AT(d[c + 1], i, 0), wide ? AT(d[4], i, 0) : zero);
    *gy = k_derivative(filter, wide ? AT(s[0], i, 0) : zero, AT(s[c - 1], i, 0), AT(s[c], i, 0),
                         AT(s[c + 1], i, 0), wide ? AT(s[4], i, 0) : zero);
}

/* Calls body(F) with F each filter as a constant, so that the inlined
 * per-vector helpers lose their switch. */
#define FOR_FILTER(body) \
    switch (filter) { \
    case TBN_FILTER_CENTRAL: body(TBN_FILTER_CENTRAL); break; \
    case TBN_FILTER_FORWARD: body(TBN_FILTER_FORWARD); break; \
    case TBN_FILTER_SOBEL:   body(TBN_FILTER_SOBEL); break; \
    case TBN_FILTER_SCHARR:  body(TBN_FILTER_SCHARR); break; \
    case TBN_FILTER_PREWITT: body(TBN_FILTER_PREWITT); break; \
    case TBN_FILTER_SOBEL5: \
    default:                 body(TBN_FILTER_SOBEL5); break; \
    }

/* The stage loops run over whole vectors past n: working rows have slack,
 * the d, s, sx, sy arrays room for a whole tile, and nothing past n is encoded. */
#define ROWPREP_LOOP(F) \
    for (i = 0; i < (ptrdiff_t)n; i += W) { \
        vf dv, sv; \
        k_rowprep_at((F), p, i, &dv, &sv); \
        F_STOREU(d + i, dv); \
        F_STOREU(s + i, sv); \
    }

static KATTR void k_rowprep(tbn_filter filter, const float *p, size_t n, float *d, float *s)
{
    ptrdiff_t i;
    FOR_FILTER(ROWPREP_LOOP)
}

#undef ROWPREP_LOOP

/* The slopes from the raw sums: scaled, and clamped where that can act. */
KFN void k_scale_slopes(vf gx, vf gy, vf kx, vf ky, int clamp, vf *sx, vf *sy)
{
    *sx = F_MUL(gx, kx);
    *sy = F_MUL(gy, ky);
    if (clamp) {
        *sx = k_clamp_slope(*sx);
        *sy = k_clamp_slope(*sy);
    }
}

#define SLOPE_LOOP(F) \
    for (i = 0; i < (ptrdiff_t)n; i += W) { \
        vf gx, gy, a, b; \
        k_window_at((F), d, s, i, &gx, &gy); \
        k_scale_slopes(gx, gy, vkx, vky, clamp, &a, &b); \
        F_STOREU(sx + i, a); \
        F_STOREU(sy + i, b); \
    }

static KATTR void k_slopes(tbn_filter filter, const float *const *d, const float *const *s, size_t n,
                                   float kx, float ky, int clamp, float *sx, float *sy)
{
    vf vkx = F_SET1(kx), vky = F_SET1(ky);
    ptrdiff_t i;
    FOR_FILTER(SLOPE_LOOP)
}

#undef SLOPE_LOOP
#undef AT

/* normalize(sx, sy, 1), as normalise_slopes in height.c. */
KFN void k_normalise(const float *sx, const float *sy, vf *x, vf *y, vf *z)
{
    vf a = F_LOADU(sx), b = F_LOADU(sy), one = F_SET1(1.0f);
    vf inv = F_DIV(one, F_SQRT(F_ADD(F_ADD(F_MUL(a, a), F_MUL(b, b)), one)));
    *x = F_MUL(a, inv);
    *y = F_MUL(b, inv);
    *z = inv;
}

/* Half the normal: 0.5 * x, 0.5 * y, 0.5 * z, which the encoders start from.
 * sx * (0.5 inv) is exactly 0.5 * (sx * inv): halving commutes with rounding
 * (and where it underflows, adding 0.5 next absorbs the difference). */
KFN void k_half_normalise_v(vf a, vf b, vf *x, vf *y, vf *z)
{
    vf one = F_SET1(1.0f);
    vf half_inv = F_MUL(F_SET1(0.5f), F_DIV(one, F_SQRT(F_ADD(F_ADD(F_MUL(a, a), F_MUL(b, b)), one))));
    *x = F_MUL(a, half_inv);
    *y = F_MUL(b, half_inv);
    *z = half_inv;
}

KFN void k_half_normalise(const float *sx, const float *sy, vf *x, vf *y, vf *z)
{
    k_half_normalise_v(F_LOADU(sx), F_LOADU(sy), x, y, z);
}

/* tbni_unorm_from_signed for |v| <= 1 (plus rounding), given 0.5 v: the same
 * products, then truncation after adding the float just below a half. */
KFN vi k_quantise(vf half_v, vf max)
{
    vf scaled = F_MUL(F_ADD(half_v, F_SET1(0.5f)), max);
    return F_CVTT(F_ADD(scaled, F_SET1(TBNI_HEIGHT_HALF_BELOW)));
}

/* The 8-bit texels of half normals: RGBA8 (alpha 255) as one 32-bit lane
 * each, or RG8 in the low 16 bits of each lane for v_store_low16. Always
 * inlined with a constant format. */
KFN_LOOP vi k_texels8(tbn_format format, vf x, vf y, vf z)
{
    vf max8 = F_SET1(255.0f);
    vi rg = I_OR(k_quantise(x, max8), I_SLLI(k_quantise(y, max8), 8));
    if (format != TBN_FORMAT_RGBA8)
        return rg;
    return I_OR(rg, I_OR(I_SLLI(k_quantise(z, max8), 16), I_SET1(-16777216))); /* alpha 0xFF000000 */
}

/* Whole-vector stores of the encoders, non-temporal when allowed and aligned. */
#define STORE_OUT(p, v) do { \
        if (nt) \
            I_STREAM((p), (v)); \
        else \
            I_STOREU((p), (v)); \
    } while (0)

static KATTR size_t k_encode(tbn_format format, const float *sx, const float *sy, size_t n, int stream,
                                   unsigned char *out)
{
    size_t i = 0, bytes = tbni_format_bytes(format);
    int nt = stream && ((uintptr_t)out % sizeof(vi)) == 0;
    vf max8 = F_SET1(255.0f), max16 = F_SET1(65535.0f);
    vf x, y, z;
    switch (format) {
    case TBN_FORMAT_RGBA8:
        for (; i + W <= n; i += W) {
            k_half_normalise(sx + i, sy + i, &x, &y, &z);
            STORE_OUT(out + 4 * i, k_texels8(format, x, y, z));
        }
        break;
    case TBN_FORMAT_RG8:
        for (; i + W <= n; i += W) {
            k_half_normalise(sx + i, sy + i, &x, &y, &z);
            v_store_low16(out + 2 * i, k_texels8(format, x, y, z));
        }
        break;
    case TBN_FORMAT_RG16:
        for (; i + W <= n; i += W) {
            k_half_normalise(sx + i, sy + i, &x, &y, &z);
            STORE_OUT(out + 4 * i, I_OR(k_quantise(x, max16), I_SLLI(k_quantise(y, max16), 16)));
        }
        break;
    case TBN_FORMAT_RGBA16: {
        vi alpha = I_SET1(-65536); /* 0xFFFF0000 */
        for (; i + W <= n; i += W) {
            vi rg, ba;
            k_half_normalise(sx + i, sy + i, &x, &y, &z);
            rg = I_OR(k_quantise(x, max16), I_SLLI(k_quantise(y, max16), 16));
            ba = I_OR(k_quantise(z, max16), alpha);
            v_store_interleaved32(out + 8 * i, rg, ba);
        }
        break;
    }
    case TBN_FORMAT_RGB8:
    case TBN_FORMAT_RGB16:
        for (; i + W <= n; i += W) {
            int32_t c[3][W];
            vf max = format == TBN_FORMAT_RGB8 ? max8 : max16;
            size_t k;
            k_half_normalise(sx + i, sy + i, &x, &y, &z);
            I_STOREU(c[0], k_quantise(x, max));
            I_STOREU(c[1], k_quantise(y, max));
            I_STOREU(c[2], k_quantise(z, max));
            for (k = 0; k < W; k++) {
                unsigned char *p = out + bytes * (i + k);
                if (format == TBN_FORMAT_RGB8) {
                    p[0] = (unsigned char)c[0][k];
                    p[1] = (unsigned char)c[1][k];
                    p[2] = (unsigned char)c[2][k];
                } else {
                    uint16_t v[3];
                    v[0] = (uint16_t)c[0][k];
                    v[1] = (uint16_t)c[1][k];
                    v[2] = (uint16_t)c[2][k];
                    memcpy(p, v, sizeof v);
                }
            }
        }
        break;
    case TBN_FORMAT_RGB32F:
        for (; i + W <= n; i += W) {
            k_normalise(sx + i, sy + i, &x, &y, &z);
            v_store3(out + 12 * i, x, y, z, 0);
        }
        break;
    default:
        break;
    }
    return i;
}

#undef STORE_OUT

/* The fused kernel's first step for the vector at column i: the new bottom
 * row's d and s, stored into its slot for the rows below and used from
 * registers here (a wide store does not forward to the load that would read
 * it back), and the slopes from the window. */
KFN_LOOP void k_fused_slopes(tbn_filter filter, const float *p, const float *d0, const float *d1,
                             const float *s0, const float *s1, float *d2, float *s2, size_t i, vf vkx, vf vky,
                             int clamp, vf *a, vf *b)
{
    vf dv, sv, zero = F_ZERO();
    k_rowprep_at(filter, p, (ptrdiff_t)i, &dv, &sv);
    F_STOREU(d2 + i, dv);
    F_STOREU(s2 + i, sv);
    k_scale_slopes(k_smoothing(filter, zero, F_LOADU(d0 + i), F_LOADU(d1 + i), dv, zero),
                   k_derivative(filter, zero, F_LOADU(s0 + i), F_LOADU(s1 + i), sv, zero), vkx, vky, clamp, a, b);
}

/* One vector at column i outside the aligned run, of whose W texels only
 * [lo, hi) are stored: the others belong to lines the run streams to, and
 * an ordinary store into a line being streamed costs a round trip to memory
 * (a 4096^2 map with a 16-byte-aligned output took 0.70 ns a texel that way,
 * 0.47 with these partial stores). */
KFN_LOOP void k_fused_edge(tbn_filter filter, tbn_format format, const float *p, const float *d0,
                           const float *d1, const float *s0, const float *s1, float *d2, float *s2, size_t i,
                           size_t lo, size_t hi, vf vkx, vf vky, int clamp, unsigned char *out)
{
    vf a, b, x, y, z;
    unsigned char texels[4 * W];
    size_t bytes = format == TBN_FORMAT_RGBA8 ? 4 : 2;
    k_fused_slopes(filter, p, d0, d1, s0, s1, d2, s2, i, vkx, vky, clamp, &a, &b);
    k_half_normalise_v(a, b, &x, &y, &z);
    if (format == TBN_FORMAT_RGBA8)
        I_STOREU(texels, k_texels8(format, x, y, z));
    else
        v_store_low16(texels, k_texels8(format, x, y, z));
    memcpy(out + bytes * (i + lo), texels + bytes * lo, bytes * (hi - lo));
}

/* A whole strip row in one pass for the hottest outputs, RGBA8 and RG8, and
 * the three-row filters: k_fused_slopes, the normal and its texels. Exactly
 * the stages' expressions.
 *
 * The run of vectors starts at column `head`, the first whose store is
 * aligned, so that streamed stores can be used and no store splits a cache
 * line: a 4096^2 map with a 16-byte-aligned output (what malloc gives) took
 * 0.57-0.68 ns a texel with unaligned stores, against 0.38 aligned. The
 * columns before and after the run come from one vector at column 0 and
 * one ending at n (k_fused_edge), so for n >= W there is no scalar tail.
 *
 * A vector's chain from its loads through the square root and the division
 * to its texels is some 75 cycles long, and the processor holds the waiting
 * operations of only a few vectors, so the loop is software-pipelined: the
 * iteration that filters one vector also takes the square root for the one
 * before, divides for the one before that and encodes the one before that
 * (19.5 -> 15 cycles a vector of 16 texels, measured on the kernel alone). */
KFN_LOOP void k_fused_loop(tbn_filter filter, tbn_format format, const float *p, float *const *d_slots,
                           float *const *s_slots, size_t n, size_t head, float kx, float ky, int clamp, int nt,
                           unsigned char *out)
{
    vf vkx = F_SET1(kx), vky = F_SET1(ky), zero = F_ZERO(), one = F_SET1(1.0f);
    /* Local copies, which the vector stores cannot be taken to change. */
    const float *d0 = d_slots[0], *d1 = d_slots[1], *s0 = s_slots[0], *s1 = s_slots[1];
    float *d2 = d_slots[2], *s2 = s_slots[2];
    size_t vectors = (n - head) / W, v;
    /* The slopes of the vectors in the later stages, and what each stage
     * hands to the next: the squared length + 1, its root, its reciprocal. */
    vf a1 = zero, b1 = zero, l1 = one, a2 = zero, b2 = zero, root2 = one, a3 = zero, b3 = zero, inv3 = one;
    /* FOR_FILTER instantiates the 5x5 filter too, which k_fused never
     * passes here: its slots are not these. */
    if (filter == TBN_FILTER_SOBEL5)
        return;
    if (head > 0)
        k_fused_edge(filter, format, p, d0, d1, s0, s1, d2, s2, 0, 0, head, vkx, vky, clamp, out);
    for (v = 0; v < vectors + 3; v++) {
        if (v >= 3) {
            size_t i = head + (v - 3) * W;
            vf half_inv = F_MUL(F_SET1(0.5f), inv3);
            vi texels = k_texels8(format, F_MUL(a3, half_inv), F_MUL(b3, half_inv), half_inv);
            if (format != TBN_FORMAT_RGBA8)
                v_store_low16(out + 2 * i, texels);
            else if (nt)
                I_STREAM(out + 4 * i, texels);
            else
                I_STOREU(out + 4 * i, texels);
        }
        a3 = a2;
        b3 = b2;
        inv3 = F_DIV(one, root2);
        a2 = a1;
        b2 = b1;
        root2 = F_SQRT(l1);
        if (v < vectors) {
            k_fused_slopes(filter, p, d0, d1, s0, s1, d2, s2, head + v * W, vkx, vky, clamp, &a1, &b1);
            l1 = F_ADD(F_ADD(F_MUL(a1, a1), F_MUL(b1, b1)), one);
        }
    }
    if (head + vectors * W < n)
        k_fused_edge(filter, format, p, d0, d1, s0, s1, d2, s2, n - W, W - (n - head - vectors * W), W, vkx, vky,
                     clamp, out);
}

static KATTR int k_fused(tbn_filter filter, tbn_format format, const float *p, float *const *d,
                              float *const *s, size_t n, float kx, float ky, int clamp, int stream,
                              unsigned char *out, size_t *done)
{
    size_t bytes = format == TBN_FORMAT_RGBA8 ? 4 : 2, line = W * bytes, misaligned = (uintptr_t)out % line;
    /* The first column whose store is aligned, where texels can be. */
    size_t head = misaligned % bytes == 0 ? (line - misaligned) % line / bytes : 0;
    int nt;
    /* The 5x5 window's nine loads and sums per vector run faster as separate
     * passes (measured), so it keeps them. */
    if ((format != TBN_FORMAT_RGBA8 && format != TBN_FORMAT_RG8) || filter == TBN_FILTER_SOBEL5)
        return 0;
    if (n < W) {
        /* Too narrow for a vector: the stages do it all. */
        k_rowprep(filter, p, n, d[2], s[2]);
        *done = 0;
        return 1;
    }
    if (head + W > n)
        head = 0;
    nt = stream && (uintptr_t)(out + head * bytes) % sizeof(vi) == 0;
#define FUSED_CALL(F) \
    if (format == TBN_FORMAT_RGBA8) \
        k_fused_loop((F), TBN_FORMAT_RGBA8, p, d, s, n, head, kx, ky, clamp, nt, out); \
    else \
        k_fused_loop((F), TBN_FORMAT_RG8, p, d, s, n, head, kx, ky, clamp, nt, out)
    FOR_FILTER(FUSED_CALL)
#undef FUSED_CALL
    *done = n;
    return 1;
}

#undef FOR_FILTER

const tbni_height_kernels KNAME(tbni_height) = { k_load, k_rowprep, k_slopes, k_encode, k_fused };
