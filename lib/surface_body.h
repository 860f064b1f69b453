/*
 * The kernel of the object-to-tangent conversion through the MikkTSpace
 * pixel frame, written once over the kernel vocabulary and included by
 * surface_sse2.c and surface_avx2.c. A vector holds W / 2 texels, one double
 * lane each, and repeats lib/surface.c's operations in their order: the
 * frame rows rounded to float (B = w (N x T) from the rounded N, T and w),
 * the invertibility test, Cramer's rule with the
 * determinant's sign, and tbni_normalize_fast_d. Lanes where the reference
 * would leave that path (a non-finite or singular frame, a length out of the
 * fast range) are marked for it to redo.
 */

#define DL (W / 2)
_Static_assert(TBNI_SPACE_LANES_MAX % DL == 0, "padded blocks are whole vectors");

KFN vd k_dot(vd ax, vd ay, vd az, vd bx, vd by, vd bz)
{
    return D_ADD(D_ADD(D_MUL(ax, bx), D_MUL(ay, by)), D_MUL(az, bz));
}

/* The x, y and z of a x b. */
KFN void k_cross(vd ax, vd ay, vd az, vd bx, vd by, vd bz, vd *x, vd *y, vd *z)
{
    *x = D_SUB(D_MUL(ay, bz), D_MUL(az, by));
    *y = D_SUB(D_MUL(az, bx), D_MUL(ax, bz));
    *z = D_SUB(D_MUL(ax, by), D_MUL(ay, bx));
}

KFN vd k_abs(vd v)
{
    return D_ANDNOT(D_SET1(-0.0), v);
}

KFN_EXPORT size_t KNAME(tbni_space_mikk_kernel)(const tbni_space_lanes *in, size_t count, double out[3][TBNI_SPACE_BLOCK],
                                                unsigned char redo[TBNI_SPACE_BLOCK])
{
    size_t i;
    for (i = 0; i + DL <= count; i += DL) {
        vd tx = D_ROUND_F(D_LOADU(in->t[0] + i)), ty = D_ROUND_F(D_LOADU(in->t[1] + i));
        vd tz = D_ROUND_F(D_LOADU(in->t[2] + i)), wr = D_ROUND_F(D_LOADU(in->t[3] + i));
        vd nx = D_ROUND_F(D_LOADU(in->n[0] + i)), ny = D_ROUND_F(D_LOADU(in->n[1] + i));
        vd nz = D_ROUND_F(D_LOADU(in->n[2] + i));
        vd vx = D_LOADU(in->v[0] + i), vy = D_LOADU(in->v[1] + i), vz = D_LOADU(in->v[2] + i);
        vd bx, by, bz, bnx, bny, bnz, det, scale, good, sign, c2x, c2y, c2z, c3x, c3y, c3z, x, y, z, l2, inv;
        int bad, k;
        /* N x T: the bitangent before w and rounding, and solve_direction's
         * second cofactor row, from the same rounded rows. */
        k_cross(nx, ny, nz, tx, ty, tz, &c2x, &c2y, &c2z);
        bx = D_ROUND_F(D_MUL(wr, c2x));
        by = D_ROUND_F(D_MUL(wr, c2y));
        bz = D_ROUND_F(D_MUL(wr, c2z));
        /* frame_invertible. surface_eval's test that every row is finite
         * needs no lanes of its own: a non-finite row makes the product of
         * the squared lengths infinite or NaN, which fails the comparison
         * below, so such a lane is redone either way. */
        k_cross(bx, by, bz, nx, ny, nz, &bnx, &bny, &bnz);
        det = k_dot(tx, ty, tz, bnx, bny, bnz);
        scale = D_MUL(D_MUL(k_dot(tx, ty, tz, tx, ty, tz), k_dot(bx, by, bz, bx, by, bz)),
                      k_dot(nx, ny, nz, nx, ny, nz));
        good = D_AND(D_CMPLT(D_MUL(D_SET1(0x1p-40), scale), D_MUL(det, det)), D_CMPLE(k_abs(det), D_SET1(DBL_MAX)));
        /* solve_direction. */
        /* det < 0 ? -1 : 1, as 1 with the compare's sign bit. */
        sign = D_OR(D_SET1(1.0), D_AND(D_CMPLT(det, D_ZERO()), D_SET1(-0.0)));
        k_cross(tx, ty, tz, bx, by, bz, &c3x, &c3y, &c3z);
        x = D_MUL(sign, k_dot(vx, vy, vz, bnx, bny, bnz));
        y = D_MUL(sign, k_dot(vx, vy, vz, c2x, c2y, c2z));
        z = D_MUL(sign, k_dot(vx, vy, vz, c3x, c3y, c3z));
        /* tbni_normalize_fast_d's fast range. */
        l2 = k_dot(x, y, z, x, y, z);
        good = D_AND(good, D_AND(D_CMPLT(D_SET1(1e-280), l2), D_CMPLT(l2, D_SET1(1e280))));
        inv = D_DIV(D_SET1(1.0), D_SQRT(D_OR(D_AND(good, l2), D_ANDNOT(good, D_SET1(1.0)))));
        D_STOREU(out[0] + i, D_MUL(x, inv));
        D_STOREU(out[1] + i, D_MUL(y, inv));
        D_STOREU(out[2] + i, D_MUL(z, inv));
        bad = ~D_MOVEMASK(good);
        for (k = 0; k < DL; k++)
            redo[i + (size_t)k] = (unsigned char)((bad >> k) & 1);
    }
    return i;
}

#undef DL
