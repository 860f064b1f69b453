/*
 * The SIMD kernel of tbn_displace_mesh, written once over the kernel
 * vocabulary and included by displace_sse2.c and displace_avx2.c. Lanes are
 * vertices. The taps are gathered: two floats a row for R32F, one 32-bit word
 * holding both texels of a row for R16, and for R8 the word of the four bytes
 * at min(x0, width - 4), shifted, so that no read leaves the row. The blend
 * is in float (taps and weights rounded to float), with the F_MULADD family.
 */

/* One axis of W coordinates: x = c size - 0.5 in double (exact, as in the
 * reference), its floor as int32 and its fraction as float. Returns the lanes
 * whose taps need no wrapping as a bit mask; the others get index and weight
 * 0, so that every gather stays inside the image, and go to the reference.
 * Inside lanes have x >= 0, where truncation is floor. */
KFN int k_axis(vf c, uint32_t size, vi *i0, vf *frac)
{
    const vd s = D_SET1((double)size), half = D_SET1(0.5);
    const vd zero = D_ZERO(), last = D_SET1((double)size - 1.0);
    vd lo = D_SUB(D_MUL(F_TO_D_LO(c), s), half);
    vd hi = D_SUB(D_MUL(F_TO_D_HI(c), s), half);
    vd in_lo = D_AND(D_CMPGE(lo, zero), D_CMPLT(lo, last));
    vd in_hi = D_AND(D_CMPGE(hi, zero), D_CMPLT(hi, last));
    lo = D_AND(lo, in_lo);
    hi = D_AND(hi, in_hi);
    *i0 = v_d_cvtt_i(lo, hi);
    *frac = v_d_to_f(D_SUB(lo, I_TO_D_LO(*i0)), D_SUB(hi, I_TO_D_HI(*i0)));
    return D_MOVEMASK(in_lo) | (D_MOVEMASK(in_hi) << (W / 2));
}

KFN vf k_dot(vf ax, vf ay, vf az, vf bx, vf by, vf bz)
{
    return F_MULADD(ax, bx, F_MULADD(ay, by, F_MUL(az, bz)));
}

KFN_EXPORT size_t KNAME(tbni_displace_kernel)(const tbni_mesh *m, const tbni_height_map *map, float scale,
                                              float midlevel, float *out, size_t begin, size_t end, size_t *redo,
                                              size_t *redo_count)
{
    const vi row = I_SET1((int)map->row_stride);
    const vi r8_last = I_SET1((int)map->width - 4);
    const vf vscale = F_SET1(scale), vmid = F_SET1(midlevel);
    const vf nn_min = F_SET1(1e-30f), nn_max = F_SET1(1e30f), d_max = F_SET1(1e20f);
    const unsigned char *pixels = map->pixels;
    const tbn_format format = map->format;
    size_t i = begin, n_redo = *redo_count;
    for (; i + W <= end && n_redo + W <= TBNI_REDO_CAPACITY; i += W) {
        vf px, py, pz, nx, ny, nz, u, v, fx, fy, t00, t10, t01, t11, top, bottom, h, d, nn, k, ok;
        vi x0, y0, off0, off1;
        int inside, good;
        v_load2_strided(m->texcoords + i * m->texcoords_stride, m->texcoords_stride, &u, &v);
        inside = k_axis(u, map->width, &x0, &fx) & k_axis(v, map->height, &y0, &fy);
        off0 = I_MULLO(y0, row);
        if (format == TBN_FORMAT_R32F) {
            off0 = I_ADD(off0, I_SLLI(x0, 2));
            off1 = I_ADD(off0, row);
            t00 = v_gather_f32(pixels, off0);
            t10 = v_gather_f32(pixels + 4, off0);
            t01 = v_gather_f32(pixels, off1);
            t11 = v_gather_f32(pixels + 4, off1);
        } else if (format == TBN_FORMAT_R16) {
            const vf unit = F_SET1(1.0f / 65535.0f);
            const vi low = I_SET1(0xffff);
            vi g0, g1;
            off0 = I_ADD(off0, I_SLLI(x0, 1));
            off1 = I_ADD(off0, row);
            g0 = v_gather_i32(pixels, off0);
            g1 = v_gather_i32(pixels, off1);
            t00 = F_MUL(I_CVT(I_AND(g0, low)), unit);
            t10 = F_MUL(I_CVT(I_SRLI(g0, 16)), unit);
            t01 = F_MUL(I_CVT(I_AND(g1, low)), unit);
            t11 = F_MUL(I_CVT(I_SRLI(g1, 16)), unit);
        } else {
            const vf unit = F_SET1(1.0f / 255.0f);
            const vi low = I_SET1(0xff);
            vi start = I_MIN(x0, r8_last);
            vi shift = I_SLLI(I_SUB(x0, start), 3), g0, g1;
            off0 = I_ADD(off0, start);
            off1 = I_ADD(off0, row);
            g0 = I_SRLV(v_gather_i32(pixels, off0), shift);
            g1 = I_SRLV(v_gather_i32(pixels, off1), shift);
            t00 = F_MUL(I_CVT(I_AND(g0, low)), unit);
            t10 = F_MUL(I_CVT(I_AND(I_SRLI(g0, 8), low)), unit);
            t01 = F_MUL(I_CVT(I_AND(g1, low)), unit);
            t11 = F_MUL(I_CVT(I_AND(I_SRLI(g1, 8), low)), unit);
        }
        top = F_MULADD(fx, F_SUB(t10, t00), t00);
        bottom = F_MULADD(fx, F_SUB(t11, t01), t01);
        h = F_MULADD(fy, F_SUB(bottom, top), top);
        d = F_MUL(vscale, F_SUB(h, vmid));
        v_load3_strided(m->normals + i * m->normals_stride, m->normals_stride, &nx, &ny, &nz);
        nn = k_dot(nx, ny, nz, nx, ny, nz);
        ok = F_AND(F_CMPGE(nn, nn_min), F_CMPLE(nn, nn_max));
        ok = F_AND(ok, F_CMPLE(F_ANDNOT(F_SET1(-0.0f), d), d_max));
        good = F_MOVEMASK(ok) & inside;
        k = F_DIV(d, F_SQRT(nn));
        /* Positions are read in full before the store: out may be them. */
        v_load3_strided(m->positions + i * m->positions_stride, m->positions_stride, &px, &py, &pz);
        px = F_ADD(px, F_MUL(k, nx));
        py = F_ADD(py, F_MUL(k, ny));
        pz = F_ADD(pz, F_MUL(k, nz));
        /* The lanes left to the reference keep their positions (out may be them). */
        v_store3_or_redo(out, i, px, py, pz, good, redo, &n_redo);
    }
    *redo_count = n_redo;
    return i;
}
