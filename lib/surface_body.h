/*
 * The kernels of the conversions through the MikkTSpace pixel frame, both
 * ways, written once over the kernel vocabulary and included by
 * surface_sse2.c, surface_avx2.c and surface_avx512.c. A double vector holds
 * W / 2 texels and a loop step two of them, W texels, so that the narrowed
 * results fill a float vector for the quantiser. Each lane repeats
 * lib/surface.c's operations in their order: an 8-bit texel decoded as
 * tbni_read_texel does (other formats arrive decoded), the corners
 * interpolated (tbni_interpolate at w = (1 - b1 - b2, b1, b2)), the frame
 * rows rounded to float (B = w (N x T) from the rounded N, T and w), the
 * invertibility test, then to tangent space Cramer's rule with the
 * determinant's sign, or to object space x T + y B + z N, then
 * tbni_normalize_fast_d, the narrowing to float and tbni_write_texel's
 * RGBA8 quantiser. Lanes where the reference would leave that path (a
 * non-finite or singular frame, a length out of the fast range) are marked
 * for it to redo.
 */

#define DL (W / 2)
_Static_assert(TBNI_SPACE_LANES_MAX % W == 0, "padded blocks are whole loop steps");

KFN vd k_dot(vd ax, vd ay, vd az, vd bx, vd by, vd bz)
{
    return D_ADD(D_ADD(D_MUL(ax, bx), D_MUL(ay, by)), D_MUL(az, bz));
}

/* k_dot of vectors whose components are float values, whose products are
 * exact: the sums take the products in multiply-adds, with the same bits. */
KFN vd k_dot_floats(vd ax, vd ay, vd az, vd bx, vd by, vd bz)
{
    return D_MULADD(az, bz, D_MULADD(ay, by, D_MUL(ax, bx)));
}

/* The x, y and z of a x b, for components that are float values (the
 * frame's rows): each product is exact, so the difference of two is taken
 * in one multiply-subtract with the same bits. */
KFN void k_cross(vd ax, vd ay, vd az, vd bx, vd by, vd bz, vd *x, vd *y, vd *z)
{
    *x = D_MULSUB(ay, bz, D_MUL(az, by));
    *y = D_MULSUB(az, bx, D_MUL(ax, bz));
    *z = D_MULSUB(ax, by, D_MUL(ay, bx));
}

KFN vd k_abs(vd v)
{
    return D_ANDNOT(D_SET1(-0.0), v);
}

/* w0 a + w1 b + w2 c, left to right as tbni_interpolate sums. w1 and w2
 * are floats (b1, b2) and so are the corner values, so the last two
 * products are exact and go into multiply-adds; w0 = 1 - b1 - b2 is not a
 * float, and its product is rounded first as the reference's is. */
KFN vd k_lerp(vd w0, vd w1, vd w2, vd a, vd b, vd c)
{
    return D_MULADD(w2, c, D_MULADD(w1, b, D_MUL(w0, a)));
}

/* One interpolated row component of lanes i .. i + DL - 1, rounded to
 * float as the shader holds it: corner values j0, j1, j2 at weights w0, w1,
 * w2. A vector's lanes span slots first .. last: the corner values start
 * as the first slot's and each later slot's replace them in the lanes at or
 * past it, which, slots never decreasing, leaves every lane its own. */
KFN_LOOP vd k_row(const tbni_space_lanes *in, int first, int last, vd slot, int j0, int j1, int j2, vd w0, vd w1,
                  vd w2)
{
    vd a = D_SET1(in->corner[first][j0]), b = D_SET1(in->corner[first][j1]), c = D_SET1(in->corner[first][j2]);
    int s;
    for (s = first + 1; s <= last; s++) {
        vd at = D_CMPLE(D_SET1((double)s), slot);
        a = D_SELECT(at, D_SET1(in->corner[s][j0]), a);
        b = D_SELECT(at, D_SET1(in->corner[s][j1]), b);
        c = D_SELECT(at, D_SET1(in->corner[s][j2]), c);
    }
    return D_ROUND_F(k_lerp(w0, w1, w2, a, b, c));
}

/* A block runs in four stages, each a loop over the whole block: the frame
 * rows; their cofactors with the invertibility test (to tangent space) or
 * the bitangent rows with it (to object space); the solve or x T + y B +
 * z N; and the normalisation. A stage's vectors do not depend on one another, so the
 * processor overlaps their long chains (roundings to float, products of
 * products, the roots and divisions), which one chain per vector from the
 * corners to the texel would leave waiting. The stages hand on through
 * these arrays, a lane each. */

/* The rows as the shader holds them: N, and T with w, interpolated and
 * rounded to float. */
typedef struct k_rows {
    double n[3][TBNI_SPACE_BLOCK], t[4][TBNI_SPACE_BLOCK];
} k_rows;

/* solve_direction's cofactor rows B x N, N x T and T x B (three
 * components each) and the determinant's sign. */
typedef struct k_cofactors {
    double c[9][TBNI_SPACE_BLOCK], sign[TBNI_SPACE_BLOCK];
} k_cofactors;

/* The bitangent rows B = w (N x T), rounded to float. */
typedef struct k_bitangents {
    double b[3][TBNI_SPACE_BLOCK];
} k_bitangents;

/* The directions before normalisation, their squared lengths (1
 * where the lane is redone, so that the root stays finite) and the lanes
 * kept to the fast path. */
typedef struct k_dirs {
    double x[TBNI_SPACE_BLOCK], y[TBNI_SPACE_BLOCK], z[TBNI_SPACE_BLOCK], l2[TBNI_SPACE_BLOCK];
    unsigned good;
} k_dirs;

/* The rows of lanes i .. i + DL - 1. */
KFN_LOOP void k_frame_rows(const tbni_space_lanes *in, size_t i, k_rows *rows)
{
    int first = (int)in->slot[i], last = (int)in->slot[i + DL - 1];
    vd w1 = D_LOAD_F(in->b1 + i), w2 = D_LOAD_F(in->b2 + i), slot = D_LOAD_F(in->slot + i);
    vd w0 = D_SUB(D_SUB(D_SET1(1.0), w1), w2);
    D_STOREU(rows->n[0] + i, k_row(in, first, last, slot, 0, 3, 6, w0, w1, w2));
    D_STOREU(rows->n[1] + i, k_row(in, first, last, slot, 1, 4, 7, w0, w1, w2));
    D_STOREU(rows->n[2] + i, k_row(in, first, last, slot, 2, 5, 8, w0, w1, w2));
    D_STOREU(rows->t[0] + i, k_row(in, first, last, slot, 9, 13, 17, w0, w1, w2));
    D_STOREU(rows->t[1] + i, k_row(in, first, last, slot, 10, 14, 18, w0, w1, w2));
    D_STOREU(rows->t[2] + i, k_row(in, first, last, slot, 11, 15, 19, w0, w1, w2));
    D_STOREU(rows->t[3] + i, k_row(in, first, last, slot, 12, 16, 20, w0, w1, w2));
}

#define ROW(a) D_LOADU(rows->a + i)

/* The frame of lanes i .. i + DL - 1: the bitangent row b, N x T (the
 * bitangent before w and rounding, and the solve's second cofactor row),
 * B x N (its first) and the determinant T . (B x N), with
 * frame_invertible's verdict in dirs->good. */
KFN_LOOP void k_frame(const k_rows *rows, size_t i, vd b[3], vd nt[3], vd bn[3], vd *det, k_dirs *dirs)
{
    vd nx = ROW(n[0]), ny = ROW(n[1]), nz = ROW(n[2]), tx = ROW(t[0]), ty = ROW(t[1]), tz = ROW(t[2]);
    vd wr = ROW(t[3]);
    vd scale, good;
    k_cross(nx, ny, nz, tx, ty, tz, &nt[0], &nt[1], &nt[2]);
    b[0] = D_ROUND_F(D_MUL(wr, nt[0]));
    b[1] = D_ROUND_F(D_MUL(wr, nt[1]));
    b[2] = D_ROUND_F(D_MUL(wr, nt[2]));
    /* frame_invertible. surface_eval's test that every row is finite
     * needs no lanes of its own: a non-finite row makes the product of
     * the squared lengths infinite or NaN, which fails the comparison
     * below, so such a lane is redone either way. */
    k_cross(b[0], b[1], b[2], nx, ny, nz, &bn[0], &bn[1], &bn[2]);
    *det = k_dot(tx, ty, tz, bn[0], bn[1], bn[2]);
    scale = D_MUL(D_MUL(k_dot_floats(tx, ty, tz, tx, ty, tz), k_dot_floats(b[0], b[1], b[2], b[0], b[1], b[2])),
                  k_dot_floats(nx, ny, nz, nx, ny, nz));
    good = D_AND(D_CMPLT(D_MUL(D_SET1(0x1p-40), scale), D_MUL(*det, *det)), D_CMPLE(k_abs(*det), D_SET1(DBL_MAX)));
    dirs->good |= (unsigned)D_MOVEMASK(good) << i;
}

/* The cofactors of lanes i .. i + DL - 1 and frame_invertible's verdict,
 * into dirs->good. */
KFN_LOOP void k_frame_cofactors(const k_rows *rows, size_t i, k_cofactors *cof, k_dirs *dirs)
{
    vd b[3], nt[3], bn[3], det, c3x, c3y, c3z;
    int k;
    k_frame(rows, i, b, nt, bn, &det, dirs);
    k_cross(ROW(t[0]), ROW(t[1]), ROW(t[2]), b[0], b[1], b[2], &c3x, &c3y, &c3z);
    /* det < 0 ? -1 : 1, as 1 with the compare's sign bit. */
    D_STOREU(cof->sign + i, D_OR(D_SET1(1.0), D_AND(D_CMPLT(det, D_ZERO()), D_SET1(-0.0))));
    for (k = 0; k < 3; k++) {
        D_STOREU(cof->c[k] + i, bn[k]);
        D_STOREU(cof->c[3 + k] + i, nt[k]);
    }
    D_STOREU(cof->c[6] + i, c3x);
    D_STOREU(cof->c[7] + i, c3y);
    D_STOREU(cof->c[8] + i, c3z);
}

/* The bitangent rows of lanes i .. i + DL - 1 and frame_invertible's
 * verdict, into dirs->good. */
KFN_LOOP void k_frame_bitangents(const k_rows *rows, size_t i, k_bitangents *out, k_dirs *dirs)
{
    vd b[3], nt[3], bn[3], det;
    k_frame(rows, i, b, nt, bn, &det, dirs);
    D_STOREU(out->b[0] + i, b[0]);
    D_STOREU(out->b[1] + i, b[1]);
    D_STOREU(out->b[2] + i, b[2]);
}

#undef ROW
#define COF(k) D_LOADU(cof->c[k] + i)

/* Direction (x, y, z) of lanes i .. i + DL - 1 into dirs, with
 * tbni_normalize_fast_d's fast range taken out of dirs->good. */
KFN void k_store_dir(vd x, vd y, vd z, size_t i, k_dirs *dirs)
{
    vd l2 = k_dot(x, y, z, x, y, z);
    vd good = D_AND(D_CMPLT(D_SET1(1e-280), l2), D_CMPLT(l2, D_SET1(1e280)));
    D_STOREU(dirs->x + i, x);
    D_STOREU(dirs->y + i, y);
    D_STOREU(dirs->z + i, z);
    D_STOREU(dirs->l2 + i, D_SELECT(good, l2, D_SET1(1.0)));
    dirs->good &= ~((~(unsigned)D_MOVEMASK(good) & ((1u << DL) - 1u)) << i);
}

/* solve_direction for lanes i .. i + DL - 1 of object-space vector v, into
 * dirs. */
KFN_LOOP void k_solve(const k_cofactors *cof, size_t i, vd vx, vd vy, vd vz, k_dirs *dirs)
{
    vd sign = D_LOADU(cof->sign + i);
    k_store_dir(D_MUL(sign, k_dot(vx, vy, vz, COF(0), COF(1), COF(2))),
                D_MUL(sign, k_dot(vx, vy, vz, COF(3), COF(4), COF(5))),
                D_MUL(sign, k_dot(vx, vy, vz, COF(6), COF(7), COF(8))), i, dirs);
}

#undef COF
#define ROW(a) D_LOADU(rows->a + i)
#define BIT(k) D_LOADU(bt->b[k] + i)

/* x T + y B + z N for lanes i .. i + DL - 1 of tangent-space vector v,
 * summed left to right as the reference's object_direction does, into
 * dirs. */
KFN_LOOP void k_combine(const k_rows *rows, const k_bitangents *bt, size_t i, vd vx, vd vy, vd vz, k_dirs *dirs)
{
    k_store_dir(D_ADD(D_ADD(D_MUL(ROW(t[0]), vx), D_MUL(BIT(0), vy)), D_MUL(ROW(n[0]), vz)),
                D_ADD(D_ADD(D_MUL(ROW(t[1]), vx), D_MUL(BIT(1), vy)), D_MUL(ROW(n[1]), vz)),
                D_ADD(D_ADD(D_MUL(ROW(t[2]), vx), D_MUL(BIT(2), vy)), D_MUL(ROW(n[2]), vz)), i, dirs);
}

#undef BIT
#undef ROW

/* The 8-bit RGB texels of lanes i .. i + W - 1 decoded as
 * tbni_signed_from_unorm does, c (2 / 255) - 1 in float. */
KFN void k_decode8(const tbni_space_lanes *in, size_t i, vf *x, vf *y, vf *z)
{
    vi t = I_LOADU(in->texel + i), byte = I_SET1(255);
    vf scale = F_SET1(2.0f / 255.0f), one = F_SET1(1.0f);
    *x = F_SUB(F_MUL(I_CVT(I_AND(t, byte)), scale), one);
    *y = F_SUB(F_MUL(I_CVT(I_AND(I_SRLI(t, 8), byte)), scale), one);
    *z = F_SUB(F_MUL(I_CVT(I_AND(I_SRLI(t, 16), byte)), scale), one);
}

/* Lanes i .. i + DL - 1 of dirs normalised as tbni_normalize_fast_d does. */
KFN_LOOP void k_normalize(const k_dirs *dirs, size_t i, vd *x, vd *y, vd *z)
{
    vd inv = D_DIV(D_SET1(1.0), D_SQRT(D_LOADU(dirs->l2 + i)));
    *x = D_MUL(D_LOADU(dirs->x + i), inv);
    *y = D_MUL(D_LOADU(dirs->y + i), inv);
    *z = D_MUL(D_LOADU(dirs->z + i), inv);
}

/* Lanes i .. i + W - 1 of dirs normalised, narrowed as the reference's
 * (float) casts round, y times green (+-1, an exact product), into out, and
 * quantised to RGBA8. */
KFN_LOOP void k_finish(const k_dirs *dirs, size_t i, float green, tbni_space_out *out)
{
    vd xl, yl, zl, xh, yh, zh;
    vf x, y, z;
    vi px;
    k_normalize(dirs, i, &xl, &yl, &zl);
    k_normalize(dirs, i + DL, &xh, &yh, &zh);
    x = v_d_to_f(xl, xh);
    y = F_MUL(v_d_to_f(yl, yh), F_SET1(green));
    z = v_d_to_f(zl, zh);
    F_STOREU(out->f[0] + i, x);
    F_STOREU(out->f[1] + i, y);
    F_STOREU(out->f[2] + i, z);
    /* The components of a vector normalised in double and rounded to
     * float lie in [-1, 1], the range v_unorm_of_unit is exact over. */
    px = I_OR(I_OR(v_unorm_of_unit(x, 255.0f), I_SLLI(v_unorm_of_unit(y, 255.0f), 8)),
              I_OR(I_SLLI(v_unorm_of_unit(z, 255.0f), 16), I_SET1(-16777216))); /* alpha 255 */
    I_STOREU(out->rgba8 + i, px);
}

/* The lanes of a block the kernel leaves to the reference: those dirs.good
 * leaves out, and those past its whole loop steps. count is at most 32 =
 * TBNI_SPACE_BLOCK bits. */
KFN uint32_t k_redo(const k_dirs *dirs, size_t count)
{
    return ~(uint32_t)dirs->good & (uint32_t)(((uint64_t)1 << count) - 1u);
}

/* The W texels of lanes i .. i + W - 1 as doubles, lo and hi halves, with
 * y times green if times_green. */
KFN_LOOP void k_texels(const tbni_space_lanes *in, size_t i, bool times_green, vd lo[3], vd hi[3])
{
    int k;
    if (in->packed) {
        vf v[3];
        k_decode8(in, i, &v[0], &v[1], &v[2]);
        if (times_green)
            v[1] = F_MUL(v[1], F_SET1(in->green));
        for (k = 0; k < 3; k++) {
            lo[k] = F_TO_D_LO(v[k]);
            hi[k] = F_TO_D_HI(v[k]);
        }
        return;
    }
    for (k = 0; k < 3; k++) {
        lo[k] = D_LOADU(in->v[k] + i);
        hi[k] = D_LOADU(in->v[k] + i + DL);
    }
    if (times_green) {
        lo[1] = D_MUL(lo[1], D_SET1((double)in->green));
        hi[1] = D_MUL(hi[1], D_SET1((double)in->green));
    }
}

/* Both kernels: to tangent space through the cofactors, to object space
 * through the bitangent rows. The green factor multiplies the narrowed
 * result's y on the way to tangent space, and the texel's y on the way
 * back, before the sum, as object_direction takes it: a product by +-1,
 * exact in float and in double alike. */
KFN_LOOP uint32_t k_convert(const tbni_space_lanes *in, size_t count, tbni_space_out *out, bool to_tangent)
{
    k_dirs dirs;
    k_rows rows;
    k_cofactors cof;
    k_bitangents bt;
    /* Whole loop steps: lanes past them stay out of dirs.good, so that the
     * caller redoes them. */
    size_t steps = count - count % W, i;
    dirs.good = 0;
    for (i = 0; i < steps; i += DL)
        k_frame_rows(in, i, &rows);
    for (i = 0; i < steps; i += DL) {
        if (to_tangent)
            k_frame_cofactors(&rows, i, &cof, &dirs);
        else
            k_frame_bitangents(&rows, i, &bt, &dirs);
    }
    for (i = 0; i < steps; i += W) {
        vd lo[3], hi[3];
        k_texels(in, i, !to_tangent, lo, hi);
        if (to_tangent) {
            k_solve(&cof, i, lo[0], lo[1], lo[2], &dirs);
            k_solve(&cof, i + DL, hi[0], hi[1], hi[2], &dirs);
        } else {
            k_combine(&rows, &bt, i, lo[0], lo[1], lo[2], &dirs);
            k_combine(&rows, &bt, i + DL, hi[0], hi[1], hi[2], &dirs);
        }
    }
    for (i = 0; i < steps; i += W)
        k_finish(&dirs, i, to_tangent ? in->green : 1.0f, out);
    return k_redo(&dirs, count);
}

KFN_EXPORT uint32_t KNAME(tbni_space_mikk_kernel)(const tbni_space_lanes *in, size_t count, tbni_space_out *out)
{
    return k_convert(in, count, out, true);
}

KFN_EXPORT uint32_t KNAME(tbni_space_mikk_object_kernel)(const tbni_space_lanes *in, size_t count,
                                                         tbni_space_out *out)
{
    return k_convert(in, count, out, false);
}

#undef DL
