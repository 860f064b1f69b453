/*
 * The SIMD kernel of tbn_light_to_tangent, written once over the kernel
 * vocabulary and included by light_sse2.c and light_avx2.c. It follows the
 * float path of lib/light.c with the vocabulary's fast operations (the
 * F_MULADD family, fused where the ISA has FMA, and F_RSQRT_NR), so its
 * results are within the float path's bound of the reference, not its bits.
 */

KFN vf k_dot(vf ax, vf ay, vf az, vf bx, vf by, vf bz)
{
    return F_MULADD(ax, bx, F_MULADD(ay, by, F_MUL(az, bz)));
}

KFN_EXPORT size_t KNAME(tbni_light_kernel)(const tbni_mesh *m, const float *tangents, const tbni_light *light,
                                           float *out, size_t begin, size_t end, size_t *redo, size_t *redo_count)
{
    const vf tiny = F_SET1(TBNI_LIGHT_TINY), huge = F_SET1(TBNI_LIGHT_HUGE);
    const vf perp_min = F_SET1(TBNI_LIGHT_PERP_MIN), zero = F_ZERO(), sign = F_SET1(-0.0f);
    const vf lx0 = F_SET1(light->xyz[0]), ly0 = F_SET1(light->xyz[1]), lz0 = F_SET1(light->xyz[2]);
    const bool point = light->point;
    size_t i = begin, n_redo = *redo_count;
    for (; i + W <= end && n_redo + W <= TBNI_REDO_CAPACITY; i += W) {
        vf nx, ny, nz, tx, ty, tz, tw, lx = lx0, ly = ly0, lz = lz0;
        vf nn, tt, d, pp, inv, bx, by, bz, x, y, z, vv, ok;
        int good;
        v_load3_strided(m->normals + i * m->normals_stride, m->normals_stride, &nx, &ny, &nz);
        v_load4(tangents + 4 * i, &tx, &ty, &tz, &tw);
        if (point) {
            vf px, py, pz;
            v_load3_strided(m->positions + i * m->positions_stride, m->positions_stride, &px, &py, &pz);
            lx = F_SUB(lx, px);
            ly = F_SUB(ly, py);
            lz = F_SUB(lz, pz);
        }
        /* Fewer tests than the float path, as NaN and overflow reach vv: an
         * Inf or NaN input makes vv NaN (Inf times a zero rsqrt, or NaN
         * itself), and the ordered compares below fail on it. What does not
         * reach vv is tested here: tiny squares (rsqrt loses precision on
         * subnormals) and a T - N (N.T) too long to square. Bad lanes
         * compute garbage, never a trap (exceptions are masked), and go to
         * the reference. */
        nn = k_dot(nx, ny, nz, nx, ny, nz);
        tt = k_dot(tx, ty, tz, tx, ty, tz);
        ok = F_CMPGE(nn, tiny);
        inv = F_RSQRT_NR(nn);
        nx = F_MUL(nx, inv);
        ny = F_MUL(ny, inv);
        nz = F_MUL(nz, inv);
        d = k_dot(nx, ny, nz, tx, ty, tz);
        tx = F_NMULADD(nx, d, tx);
        ty = F_NMULADD(ny, d, ty);
        tz = F_NMULADD(nz, d, tz);
        pp = k_dot(tx, ty, tz, tx, ty, tz);
        ok = F_AND(ok, F_CMPGE(pp, F_MAX(tiny, F_MUL(perp_min, tt))));
        ok = F_AND(ok, F_CMPLE(pp, huge));
        inv = F_RSQRT_NR(pp);
        tx = F_MUL(tx, inv);
        ty = F_MUL(ty, inv);
        tz = F_MUL(tz, inv);
        bx = F_MULSUB(ny, tz, F_MUL(nz, ty));
        by = F_MULSUB(nz, tx, F_MUL(nx, tz));
        bz = F_MULSUB(nx, ty, F_MUL(ny, tx));
        x = k_dot(tx, ty, tz, lx, ly, lz);
        y = k_dot(bx, by, bz, lx, ly, lz);
        y = F_XOR(y, F_AND(F_CMPLT(tw, zero), sign));
        z = k_dot(nx, ny, nz, lx, ly, lz);
        vv = k_dot(x, y, z, x, y, z);
        ok = F_AND(ok, F_AND(F_CMPGE(vv, tiny), F_CMPLE(vv, huge)));
        good = F_MOVEMASK(ok);
        inv = F_RSQRT_NR(vv);
        x = F_MUL(x, inv);
        y = F_MUL(y, inv);
        z = F_MUL(z, inv);
        v_store3_or_redo(out, i, x, y, z, good, redo, &n_redo);
    }
    *redo_count = n_redo;
    return i;
}
