/*
 * The SIMD kernels of tbn_vertex_tangents, written once over the kernel
 * vocabulary and included by vertex_sse2.c and vertex_avx2.c, which add
 * add_sums(sum, t, b): the 8 floats at sum plus (t.xyz, 0, b.xyz, 0) rounded
 * to float. Both kernels repeat the scalar reference's operations in its
 * order, so they give its bits.
 *
 * The triangle pass solves one triangle at a time, with x, y and z in the
 * lanes of a v3d (tbni_basis_solve's double arithmetic), and adds it to its
 * corners' sums in triangle order, as the reference does. The vertex pass
 * finishes W vertices a vector.
 */

/* One triangle, tbni_basis_solve's operations (x, y, z in v3d lanes). */
KFN_LOOP void k_lengyel_triangle(const unsigned char *positions, size_t ps, const unsigned char *texcoords,
                                 size_t ts, float *acc, bool exact_loads, size_t a, size_t b, size_t c)
{
    const __m128d abs_mask = _mm_castsi128_pd(_mm_set1_epi64x(0x7fffffffffffffffLL));
    __m128d ua, ub, uc, d1, d2, prod, det, bound;
    double s1, t1, s2, t2, inv;
    v3d pa, pb, pc, q1, q2, tv, bv, vinv;

    ua = _mm_cvtps_pd(_mm_castsi128_ps(_mm_loadl_epi64((const __m128i *)(const void *)(texcoords + a * ts))));
    ub = _mm_cvtps_pd(_mm_castsi128_ps(_mm_loadl_epi64((const __m128i *)(const void *)(texcoords + b * ts))));
    uc = _mm_cvtps_pd(_mm_castsi128_ps(_mm_loadl_epi64((const __m128i *)(const void *)(texcoords + c * ts))));
    /* (s1, t1) and (s2, t2); det = s1 t2 - s2 t1. */
    d1 = _mm_sub_pd(ub, ua);
    d2 = _mm_sub_pd(uc, ua);
    prod = _mm_mul_pd(d1, _mm_shuffle_pd(d2, d2, 1)); /* (s1 t2, t1 s2) */
    det = _mm_sub_sd(prod, _mm_unpackhi_pd(prod, prod));
    prod = _mm_and_pd(prod, abs_mask);
    bound = _mm_mul_sd(_mm_set_sd((double)FLT_EPSILON), _mm_add_sd(prod, _mm_unpackhi_pd(prod, prod)));
    /* The scalar solve's isfinite(det) is implied here: a NaN fails the
     * comparison, and an infinite det needs an infinite product, which makes
     * the bound infinite too. */
    if (!_mm_comigt_sd(_mm_and_pd(det, abs_mask), bound))
        return;
    inv = 1.0 / _mm_cvtsd_f64(det);
    if (!exact_loads) {
        pa = v3d_load_f(positions + a * ps);
        pb = v3d_load_f(positions + b * ps);
        pc = v3d_load_f(positions + c * ps);
    } else {
        pa = v3d_load_f_exact(positions + a * ps);
        pb = v3d_load_f_exact(positions + b * ps);
        pc = v3d_load_f_exact(positions + c * ps);
    }
    s1 = _mm_cvtsd_f64(d1);
    t1 = _mm_cvtsd_f64(_mm_unpackhi_pd(d1, d1));
    s2 = _mm_cvtsd_f64(d2);
    t2 = _mm_cvtsd_f64(_mm_unpackhi_pd(d2, d2));
    vinv = v3d_set1(inv);
    q1 = v3d_sub(pb, pa);
    q2 = v3d_sub(pc, pa);
    tv = v3d_mul(v3d_sub(v3d_mul(v3d_set1(t2), q1), v3d_mul(v3d_set1(t1), q2)), vinv);
    bv = v3d_mul(v3d_sub(v3d_mul(v3d_set1(s1), q2), v3d_mul(v3d_set1(s2), q1)), vinv);
    /* |T| and |B| within float range in x, y, z. T has a non-finite
     * component only where B has one too (both come from the same non-finite
     * q1 or q2 component), as v3d_both_within needs. */
    if (!v3d_both_within(tv, bv, (double)FLT_MAX))
        return;
    add_sums(acc + TBNI_VERTEX_ACC_FLOATS * a, tv, bv);
    add_sums(acc + TBNI_VERTEX_ACC_FLOATS * b, tv, bv);
    add_sums(acc + TBNI_VERTEX_ACC_FLOATS * c, tv, bv);
}

/* The sums are zeroed just ahead of the highest vertex used so far, a chunk
 * at a time, instead of in a pass of their own: on a cache-ordered mesh each
 * chunk is still in cache when its vertices are first added to, which saves
 * writing the whole scratch out to memory and reading it back. Every vertex
 * below the mark was zeroed once, before any triangle could use it. */
enum { ZERO_AHEAD_VERTICES = 512 };

KFN size_t k_zero_ahead(float *acc, size_t zeroed, size_t needed, size_t vertex_count)
{
    size_t mark = needed + ZERO_AHEAD_VERTICES;
    if (mark > vertex_count)
        mark = vertex_count;
    memset(acc + TBNI_VERTEX_ACC_FLOATS * zeroed, 0, (mark - zeroed) * TBNI_VERTEX_ACC_FLOATS * sizeof(float));
    return mark;
}

/* The largest and smallest of count indices (count a multiple of W). */
KFN_LOOP void k_index_range(const uint32_t *indices, size_t count, size_t *low, size_t *high)
{
    vi hi = I_LOADU(indices), lo = hi;
    uint32_t h[W], l[W];
    size_t i;
    int j;
    for (i = W; i < count; i += W) {
        vi x = I_LOADU(indices + i);
        hi = I_MAXU(hi, x);
        lo = I_MINU(lo, x);
    }
    I_STOREU(h, hi);
    I_STOREU(l, lo);
    for (j = 1; j < W; j++) {
        h[0] = h[j] > h[0] ? h[j] : h[0];
        l[0] = l[j] < l[0] ? l[j] : l[0];
    }
    *high = h[0];
    *low = l[0];
}

/* Asks for the vertex data of a triangle PREFETCH_TRIANGLES ahead: on a mesh
 * without locality each corner misses the cache three times (position, UV,
 * sums), and the out-of-order window alone cannot overlap enough of them. */
enum { PREFETCH_TRIANGLES = 8, SCATTERED_SPAN = 16384 };

KFN_LOOP void k_prefetch_triangle(const unsigned char *positions, size_t ps, const unsigned char *texcoords,
                                  size_t ts, const float *acc, const uint32_t *corners)
{
    int k;
    for (k = 0; k < 3; k++) {
        size_t v = tbni_index(corners, (size_t)k);
        V_PREFETCH(positions + v * ps);
        V_PREFETCH(texcoords + v * ts);
        V_PREFETCH(acc + TBNI_VERTEX_ACC_FLOATS * v);
    }
}

/* Triangles are taken in blocks whose index range is found first, with a
 * few vector minima and maxima: the largest index moves the zeroing mark and
 * tells whether the block uses the last vertex, whose 16-byte position load
 * could run past the caller's array (then the block takes exact loads); a
 * block spanning many vertices prefetches ahead. Instantiated with constant
 * strides for packed arrays, so that the address arithmetic folds into the
 * loads. */
enum { BLOCK_TRIANGLES = 64 };

KFN_LOOP void k_lengyel_loop(const tbni_mesh *mesh, float *acc, size_t ps, size_t ts)
{
    const unsigned char *positions = mesh->positions, *texcoords = mesh->texcoords;
    const uint32_t *indices = mesh->indices;
    size_t tri = 0, count = mesh->triangle_count, vertex_count = mesh->vertex_count, zeroed = 0;
    size_t last = vertex_count - 1;
    while (tri < count) {
        size_t end = count - tri >= BLOCK_TRIANGLES ? tri + BLOCK_TRIANGLES : count, high = 0, low = 0, k;
        if (!indices)
            high = 3 * end - 1;
        else if (end - tri == BLOCK_TRIANGLES)
            k_index_range(indices + 3 * tri, 3 * BLOCK_TRIANGLES, &low, &high);
        else
            for (k = 3 * tri; k < 3 * end; k++) {
                size_t x = tbni_index(indices, k);
                high = x > high ? x : high;
            }
        if (high >= zeroed)
            zeroed = k_zero_ahead(acc, zeroed, high, vertex_count);
        if (indices && high != last && high - low > SCATTERED_SPAN && end + PREFETCH_TRIANGLES <= count) {
            for (; tri < end; tri++) {
                k_prefetch_triangle(positions, ps, texcoords, ts, acc, indices + 3 * (tri + PREFETCH_TRIANGLES));
                k_lengyel_triangle(positions, ps, texcoords, ts, acc, false, tbni_index(indices, 3 * tri),
                                   tbni_index(indices, 3 * tri + 1), tbni_index(indices, 3 * tri + 2));
            }
        } else if (indices && high != last) {
            for (; tri < end; tri++)
                k_lengyel_triangle(positions, ps, texcoords, ts, acc, false, tbni_index(indices, 3 * tri),
                                   tbni_index(indices, 3 * tri + 1), tbni_index(indices, 3 * tri + 2));
        } else if (indices) {
            for (; tri < end; tri++)
                k_lengyel_triangle(positions, ps, texcoords, ts, acc, true, tbni_index(indices, 3 * tri),
                                   tbni_index(indices, 3 * tri + 1), tbni_index(indices, 3 * tri + 2));
        } else if (high != last) {
            for (; tri < end; tri++)
                k_lengyel_triangle(positions, ps, texcoords, ts, acc, false, 3 * tri, 3 * tri + 1, 3 * tri + 2);
        } else {
            for (; tri < end; tri++)
                k_lengyel_triangle(positions, ps, texcoords, ts, acc, true, 3 * tri, 3 * tri + 1, 3 * tri + 2);
        }
    }
    /* Vertices no triangle uses are read by the vertex pass too. */
    memset(acc + TBNI_VERTEX_ACC_FLOATS * zeroed, 0, (vertex_count - zeroed) * TBNI_VERTEX_ACC_FLOATS * sizeof(float));
}

KFN_EXPORT void KNAME(tbni_vertex_accumulate_lengyel)(const tbni_mesh *mesh, float *acc)
{
    if (mesh->positions_stride == 12 && mesh->texcoords_stride == 8)
        k_lengyel_loop(mesh, acc, 12, 8);
    else
        k_lengyel_loop(mesh, acc, mesh->positions_stride, mesh->texcoords_stride);
}

KFN vf k_dot(vf ax, vf ay, vf az, vf bx, vf by, vf bz)
{
    return F_ADD(F_ADD(F_MUL(ax, bx), F_MUL(ay, by)), F_MUL(az, bz));
}

KFN vf k_select(vf mask, vf a, vf b)
{
    return F_OR(F_AND(mask, a), F_ANDNOT(mask, b));
}

/* max_abs_bits, rescale_factor and scale3 on W vectors. The bits are at most
 * 0x7fffffff, so signed integer order is their order. */
KFN vi k_rescale(vf *x, vf *y, vf *z)
{
    const vi abs_mask = I_SET1(TBNI_VERTEX_ABS_MASK);
    vi m = I_MAX(I_MAX(I_AND(CAST_FI(*x), abs_mask), I_AND(CAST_FI(*y), abs_mask)), I_AND(CAST_FI(*z), abs_mask));
    vi e = I_MIN(I_AND(m, I_SET1(TBNI_VERTEX_EXP_MASK)), I_SET1(TBNI_VERTEX_EXP_CLAMP));
    vf s = CAST_IF(I_SUB(I_SET1(TBNI_VERTEX_EXP_INVERT), e));
    *x = F_MUL(*x, s);
    *y = F_MUL(*y, s);
    *z = F_MUL(*z, s);
    return m;
}

KFN_EXPORT size_t KNAME(tbni_vertex_finish)(const tbni_mesh *mesh, const float *acc, size_t begin, size_t end,
                                            float *tangents)
{
    const size_t ns = mesh->normals_stride;
    const vi finite_limit = I_SET1(TBNI_VERTEX_EXP_MASK - 1);
    const vf one = F_SET1(1.0f), zero = F_ZERO(), sign_mask = F_SET1(-0.0f);
    size_t v = begin;
    for (; v + W <= end; v += W) {
        vf sums[8], nx, ny, nz, tx, ty, tz, bx, by, bz;
        vi nbits, tbits, bbits;
        vf n_bad, inv, d, px, py, pz, pp, tt, t_ok, b_ok, cx, cy, cz, test, w;
        vf s, a, fb, fx, fy, fz, ox, oy, oz;
        v_load3_strided(mesh->normals + v * ns, ns, &nx, &ny, &nz);
        v_load8_fields(acc + TBNI_VERTEX_ACC_FLOATS * v, sums);
        tx = sums[0];
        ty = sums[1];
        tz = sums[2];
        bx = sums[4];
        by = sums[5];
        bz = sums[6];

        nbits = k_rescale(&nx, &ny, &nz);
        /* Zero (bits 0) or NaN/Inf (bits > finite_limit): (0, 0, 1). */
        n_bad = CAST_IF(I_OR(I_CMPEQ(nbits, I_ZERO()), I_CMPGT(nbits, finite_limit)));
        nx = F_ANDNOT(n_bad, nx);
        ny = F_ANDNOT(n_bad, ny);
        nz = k_select(n_bad, one, nz);
        inv = F_DIV(one, F_SQRT(k_dot(nx, ny, nz, nx, ny, nz)));
        nx = F_MUL(nx, inv);
        ny = F_MUL(ny, inv);
        nz = F_MUL(nz, inv);

        tbits = k_rescale(&tx, &ty, &tz);
        bbits = k_rescale(&bx, &by, &bz);
        d = k_dot(nx, ny, nz, tx, ty, tz);
        px = F_SUB(tx, F_MUL(nx, d));
        py = F_SUB(ty, F_MUL(ny, d));
        pz = F_SUB(tz, F_MUL(nz, d));
        pp = k_dot(px, py, pz, px, py, pz);
        tt = k_dot(tx, ty, tz, tx, ty, tz);
        t_ok = F_ANDNOT(CAST_IF(I_CMPGT(tbits, finite_limit)), F_CMPGT(pp, F_MUL(F_SET1(0x1p-40f), tt)));
        b_ok = CAST_IF(I_CMPGT(I_SET1(TBNI_VERTEX_EXP_MASK), bbits));

        inv = F_DIV(one, F_SQRT(pp));
        cx = F_SUB(F_MUL(ny, tz), F_MUL(nz, ty));
        cy = F_SUB(F_MUL(nz, tx), F_MUL(nx, tz));
        cz = F_SUB(F_MUL(nx, ty), F_MUL(ny, tx));
        test = k_dot(cx, cy, cz, bx, by, bz);
        w = F_OR(one, F_AND(sign_mask, F_AND(F_AND(t_ok, b_ok), F_CMPLT(test, zero))));

        /* tbni_duff_tangent_f, lane by lane. */
        s = F_OR(one, F_AND(nz, sign_mask));
        a = F_DIV(F_SET1(-1.0f), F_ADD(s, nz));
        fb = F_MUL(F_MUL(nx, ny), a);
        fx = F_ADD(one, F_MUL(F_MUL(s, F_MUL(nx, nx)), a));
        fy = F_MUL(s, fb);
        fz = F_MUL(F_XOR(s, sign_mask), nx);

        ox = k_select(t_ok, F_MUL(px, inv), fx);
        oy = k_select(t_ok, F_MUL(py, inv), fy);
        oz = k_select(t_ok, F_MUL(pz, inv), fz);
        v_store4(tangents + 4 * v, ox, oy, oz, w);
    }
    return v;
}
