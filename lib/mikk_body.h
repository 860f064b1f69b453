/*
 * The SIMD triangle kernel of lib/mikk.c (stage 2), written once over the
 * kernel vocabulary and included by mikk_sse2.c and mikk_avx2.c, which add
 * store_records(f, fields): lane l of the 8 field vectors, transposed, to
 * f + 24 l. Lanes are triangles; every operation is the scalar reference's
 * (triangle_scalar), in the same order and precision, so all paths agree bit
 * for bit.
 */

KFN vf k_dot3(const vf a[3], const vf b[3])
{
    return F_ADD(F_ADD(F_MUL(a[0], b[0]), F_MUL(a[1], b[1])), F_MUL(a[2], b[2]));
}

KFN vf k_select(vf mask, vf a, vf b)
{
    return F_OR(F_AND(mask, a), F_ANDNOT(mask, b));
}

KFN vf k_not_zero(vf v)
{
    return F_CMPGT(F_ANDNOT(F_SET1(-0.0f), v), F_SET1(FLT_MIN));
}

KFN void k_normalize_if_nonzero(vf v[3])
{
    vf nz = F_OR(F_OR(k_not_zero(v[0]), k_not_zero(v[1])), k_not_zero(v[2]));
    vf k = F_DIV(F_SET1(1.0f), F_SQRT(k_dot3(v, v)));
    int j;
    for (j = 0; j < 3; j++)
        v[j] = k_select(nz, F_MUL(k, v[j]), v[j]);
}

KFN void k_project(const vf n[3], const vf v[3], vf out[3])
{
    vf d = k_dot3(n, v);
    int j;
    for (j = 0; j < 3; j++)
        out[j] = F_SUB(v[j], F_MUL(d, n[j]));
}

KFN vd k_asin_ratio(vd z)
{
#define MADD(c0, c1) D_ADD(D_SET1(c0), D_MUL(D_SET1(c1), z))
    vd z2 = D_MUL(z, z), z4 = D_MUL(z2, z2), z8 = D_MUL(z4, z4);
    vd q0 = D_ADD(MADD(ASIN_C0, ASIN_C1), D_MUL(MADD(ASIN_C2, ASIN_C3), z2));
    vd q1 = D_ADD(MADD(ASIN_C4, ASIN_C5), D_MUL(MADD(ASIN_C6, ASIN_C7), z2));
    vd q2 = D_ADD(MADD(ASIN_C8, ASIN_C9), D_MUL(MADD(ASIN_C10, ASIN_C11), z2));
    vd q3 = MADD(ASIN_C12, ASIN_C13);
#undef MADD
    return D_ADD(D_ADD(q0, D_MUL(q1, z4)), D_MUL(D_ADD(q2, D_MUL(q3, z4)), z8));
}

/* acos_double, operation for operation. */
KFN vd k_acos_d(vd x)
{
    vd a = D_ANDNOT(D_SET1(-0.0), x), small = D_CMPLE(a, D_SET1(0.5));
    vd z_big = D_MUL(D_SUB(D_SET1(1.0), a), D_SET1(0.5));
    vd z = D_OR(D_AND(small, D_MUL(x, x)), D_ANDNOT(small, z_big));
    vd ratio = k_asin_ratio(z);
    vd r_small = D_SUB(D_SET1(ACOS_HALF_PI), D_MUL(x, ratio));
    vd r_big = D_MUL(D_MUL(D_SET1(2.0), D_SQRT(z)), ratio);
    vd negative = D_CMPLT(x, D_ZERO());
    r_big = D_OR(D_AND(negative, D_SUB(D_SET1(ACOS_PI), r_big)), D_ANDNOT(negative, r_big));
    return D_OR(D_AND(small, r_small), D_ANDNOT(small, r_big));
}

/* Lanes (of W / 2) where acos_rounding_is_safe(r) fails, as the even bits
 * of a float-lane mask: the test on each double's low 32 bits. */
KFN int k_acos_unsafe(vd r)
{
    vi low = I_SUB(I_AND(CAST_DI(r), I_SET1(0x1FFFFFFF)), I_SET1(0x10000000 - 0x1000));
    return F_MOVEMASK(CAST_IF(I_CMPEQ(I_AND(low, I_SET1(~0x1FFF)), I_ZERO()))) & (0x5555 & ((1 << W) - 1));
}

/* tbni_mikk_acos on every lane: the rounded polynomial, unless a lane is
 * too close to a rounding boundary, where the lanes take the scalar path. */
KFN vf k_acos(vf cosine)
{
    vd lo = k_acos_d(F_TO_D_LO(cosine)), hi = k_acos_d(F_TO_D_HI(cosine));
    double r[W];
    float c[W], out[W];
    int lane;
    if (!(k_acos_unsafe(lo) | k_acos_unsafe(hi)))
        return v_d_to_f(lo, hi);
    D_STOREU(r, lo);
    D_STOREU(r + W / 2, hi);
    F_STOREU(c, cosine);
    for (lane = 0; lane < W; lane++)
        out[lane] = acos_rounding_is_safe(r[lane]) ? (float)r[lane] : tbni_mikk_acos_libm(c[lane]);
    return F_LOADU(out);
}

/* Triangles t .. t + W - 1. Degenerate lanes compute values nobody reads. */
KFN_LOOP void k_triangles(const tbni_mesh *m, mikk_tri *tri, float *cf, size_t t)
{
    float g[3][8][W]; /* per corner: p xyz, uv, n xyz; per lane */
    vf p[3][3], n[3][3], d1[3], d2[3], os[3], ot[3], ds[3], dt[3];
    vf t21x, t21y, t31x, t31y, area, degenerate, preserving, good, abs_area, len_s, len_t, sign, nz_s, nz_t;
    int lane, k, j, any_bits, degenerate_bits, preserving_bits;
    for (lane = 0; lane < W; lane++) {
        const uint32_t *w = tri[t + (size_t)lane].w;
        for (k = 0; k < 3; k++) {
            float a[8];
            tbni_load3(m->positions, m->positions_stride, w[k], a);
            tbni_load2(m->texcoords, m->texcoords_stride, w[k], a + 3);
            tbni_load3(m->normals, m->normals_stride, w[k], a + 5);
            for (j = 0; j < 8; j++)
                g[k][j][lane] = a[j];
        }
    }
    for (k = 0; k < 3; k++)
        for (j = 0; j < 3; j++) {
            p[k][j] = F_LOADU(g[k][j]);
            n[k][j] = F_LOADU(g[k][5 + j]);
        }
    {
        vf e01 = F_AND(F_AND(F_CMPEQ(p[0][0], p[1][0]), F_CMPEQ(p[0][1], p[1][1])), F_CMPEQ(p[0][2], p[1][2]));
        vf e02 = F_AND(F_AND(F_CMPEQ(p[0][0], p[2][0]), F_CMPEQ(p[0][1], p[2][1])), F_CMPEQ(p[0][2], p[2][2]));
        vf e12 = F_AND(F_AND(F_CMPEQ(p[1][0], p[2][0]), F_CMPEQ(p[1][1], p[2][1])), F_CMPEQ(p[1][2], p[2][2]));
        degenerate = F_OR(F_OR(e01, e02), e12);
    }
    {
        vf u0 = F_LOADU(g[0][3]), v0 = F_LOADU(g[0][4]);
        t21x = F_SUB(F_LOADU(g[1][3]), u0);
        t21y = F_SUB(F_LOADU(g[1][4]), v0);
        t31x = F_SUB(F_LOADU(g[2][3]), u0);
        t31y = F_SUB(F_LOADU(g[2][4]), v0);
    }
    for (j = 0; j < 3; j++) {
        d1[j] = F_SUB(p[1][j], p[0][j]);
        d2[j] = F_SUB(p[2][j], p[0][j]);
    }
    area = F_SUB(F_MUL(t21x, t31y), F_MUL(t21y, t31x));
    for (j = 0; j < 3; j++) {
        vf neg_t31x = F_XOR(t31x, F_SET1(-0.0f));
        os[j] = F_SUB(F_MUL(t31y, d1[j]), F_MUL(t21y, d2[j]));
        ot[j] = F_ADD(F_MUL(neg_t31x, d1[j]), F_MUL(t21x, d2[j]));
    }
    preserving = F_CMPGT(area, F_ZERO());
    good = k_not_zero(area);
    abs_area = F_ANDNOT(F_SET1(-0.0f), area);
    len_s = F_SQRT(k_dot3(os, os));
    len_t = F_SQRT(k_dot3(ot, ot));
    sign = k_select(preserving, F_SET1(1.0f), F_SET1(-1.0f));
    nz_s = F_AND(good, k_not_zero(len_s));
    nz_t = F_AND(good, k_not_zero(len_t));
    {
        vf k_s = F_DIV(sign, len_s), k_t = F_DIV(sign, len_t);
        for (j = 0; j < 3; j++) {
            ds[j] = F_AND(nz_s, F_MUL(k_s, os[j]));
            dt[j] = F_AND(nz_t, F_MUL(k_t, ot[j]));
        }
    }
    good = F_AND(good, F_AND(k_not_zero(F_DIV(len_s, abs_area)), k_not_zero(F_DIV(len_t, abs_area))));
    degenerate_bits = F_MOVEMASK(degenerate);
    preserving_bits = F_MOVEMASK(preserving);
    any_bits = ~F_MOVEMASK(good);
    for (lane = 0; lane < W; lane++) {
        unsigned flags = ((any_bits >> lane) & 1 ? TRI_ANY : 0u) | ((preserving_bits >> lane) & 1 ? TRI_PRESERVING : 0u);
        tri[t + (size_t)lane].flags = (degenerate_bits >> lane) & 1 ? TRI_DEGENERATE : flags;
    }
    for (k = 0; k < 3; k++) {
        vf s[3], tt[3], e1[3], e2[3], v1[3], v2[3], cosine;
        const int before = (k + 2) % 3, after = (k + 1) % 3;
        k_project(n[k], ds, s);
        k_normalize_if_nonzero(s);
        k_project(n[k], dt, tt);
        for (j = 0; j < 3; j++) {
            e1[j] = F_SUB(p[before][j], p[k][j]);
            e2[j] = F_SUB(p[after][j], p[k][j]);
        }
        k_project(n[k], e1, v1);
        k_normalize_if_nonzero(v1);
        k_project(n[k], e2, v2);
        k_normalize_if_nonzero(v2);
        cosine = k_dot3(v1, v2);
        cosine = k_select(F_CMPGT(cosine, F_SET1(1.0f)), F_SET1(1.0f), cosine);
        cosine = k_select(F_CMPLT(cosine, F_SET1(-1.0f)), F_SET1(-1.0f), cosine);
        {
            vf fields[8];
            for (j = 0; j < 3; j++) {
                fields[j] = s[j];
                fields[3 + j] = tt[j];
            }
            fields[6] = k_acos(cosine);
            fields[7] = F_ANDNOT(good, F_SET1(1.0f)); /* 1 marks "group with any" */
            /* Lane l's record is corner 3 (t + l) + k: 24 floats apart. */
            store_records(cf + 8 * (3 * t + (size_t)k), fields);
        }
    }
}

KFN_EXPORT size_t KNAME(tbni_mikk_triangles)(const tbni_mesh *m, mikk_tri *tri, float *cf, size_t begin, size_t end)
{
    for (; begin + W <= end; begin += W)
        k_triangles(m, tri, cf, begin);
    return begin;
}
