/*
 * The RGBA8 blend kernels, written once over the SIMD vocabulary; included
 * by lib/blend_sse2.c and lib/blend_avx2.c. They repeat blend8 of
 * lib/blend.c operation for operation, in float: codes decoded as
 * c (2 / 255) - 1, the mode's vector o (RNM's scaled by t.z, 0 where t.z is
 * 0), l2 = (o.x o.x + o.y o.y) + o.z o.z,
 * n = o (1 / sqrt(l2)) where l2 is positive and finite, else +Z; quantised as
 * tbni_unorm_from_signed does (v_unorm_of_unit).
 */

KFN vf blend_channel(vi texels, int shift)
{
    vi c = I_AND(I_SRLI(texels, shift), I_SET1(0xff));
    return F_SUB(F_MUL(I_CVT(c), F_SET1(2.0f / 255.0f)), F_SET1(1.0f));
}

KFN_LOOP size_t blend_rows(tbn_blend mode, const unsigned char *base, const unsigned char *detail, size_t count,
                           unsigned char *out)
{
    const vf one = F_SET1(1.0f);
    /* +Z's codes (128, 128, 255) with alpha. */
    const vi plus_z = I_SET1((int)0xffff8080u);
    size_t j;
    for (j = 0; j + W <= count; j += W) {
        vi bt, dt;
        V_PREFETCH_ROW(base + 4 * j);
        V_PREFETCH_ROW(detail + 4 * j);
        bt = I_LOADU(base + 4 * j);
        dt = I_LOADU(detail + 4 * j);
        vf bx = blend_channel(bt, 0), by = blend_channel(bt, 8), bz = blend_channel(bt, 16);
        vf dx = blend_channel(dt, 0), dy = blend_channel(dt, 8), dz = blend_channel(dt, 16);
        vf ox, oy, oz, l2, inv, ok;
        vi texels;
        switch (mode) {
        case TBN_BLEND_RNM: {
            vf tz = F_ADD(bz, one), ux = F_XOR(dx, F_SET1(-0.0f)), uy = F_XOR(dy, F_SET1(-0.0f));
            vf s = F_ADD(F_ADD(F_MUL(bx, ux), F_MUL(by, uy)), F_MUL(tz, dz));
            ox = F_SUB(F_MUL(bx, s), F_MUL(ux, tz));
            oy = F_SUB(F_MUL(by, s), F_MUL(uy, tz));
            oz = F_SUB(F_MUL(tz, s), F_MUL(dz, tz));
            /* The reference's o = 0 where t.z is not positive ends in +Z. */
            ok = F_CMPLT(F_ZERO(), tz);
            break;
        }
        case TBN_BLEND_UDN:
            ox = F_ADD(bx, dx);
            oy = F_ADD(by, dy);
            oz = bz;
            ok = CAST_IF(I_SET1(-1));
            break;
        case TBN_BLEND_WHITEOUT:
            ox = F_ADD(bx, dx);
            oy = F_ADD(by, dy);
            oz = F_MUL(bz, dz);
            ok = CAST_IF(I_SET1(-1));
            break;
        default:
            ox = F_ADD(bx, dx);
            oy = F_ADD(by, dy);
            oz = F_ADD(bz, dz);
            ok = CAST_IF(I_SET1(-1));
            break;
        }
        l2 = F_ADD(F_ADD(F_MUL(ox, ox), F_MUL(oy, oy)), F_MUL(oz, oz));
        inv = F_DIV(one, F_SQRT(l2));
        /* Decoded codes keep l2 below 100: the reference's test l2 <= FLT_MAX
         * holds. Lanes with l2 = 0 (inv infinite) are replaced by +Z. */
        ok = F_AND(ok, F_CMPLT(F_ZERO(), l2));
        texels = I_OR(I_OR(v_unorm_of_unit(F_MUL(ox, inv), 255.0f), I_SLLI(v_unorm_of_unit(F_MUL(oy, inv), 255.0f), 8)),
                      I_OR(I_SLLI(v_unorm_of_unit(F_MUL(oz, inv), 255.0f), 16), I_SET1((int)0xff000000u)));
        I_STOREU(out + 4 * j, I_SELECT(CAST_FI(ok), texels, plus_z));
    }
    return j;
}

KFN_EXPORT size_t KNAME(tbni_blend_rgba8_kernel)(tbn_blend mode, const unsigned char *base,
                                                 const unsigned char *detail, size_t count, unsigned char *out)
{
    switch (mode) {
    case TBN_BLEND_RNM: return blend_rows(TBN_BLEND_RNM, base, detail, count, out);
    case TBN_BLEND_UDN: return blend_rows(TBN_BLEND_UDN, base, detail, count, out);
    case TBN_BLEND_WHITEOUT: return blend_rows(TBN_BLEND_WHITEOUT, base, detail, count, out);
    default: return blend_rows(TBN_BLEND_LINEAR, base, detail, count, out);
    }
}
