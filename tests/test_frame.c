/* Frames, light vectors, bump and displacement: expected values derived by
 * hand in the comments, closed forms on planes and spheres, and properties
 * (inverses, orthonormality, convergence order). */
#include <config.h>

#include <float.h>

#include "testutil.h"
#include "fixtures.h"
#include "frame_internal.h"
#include "light_internal.h"

/* Asserts that a frame's rows are unit and pairwise orthogonal within tol,
 * right-handed for w = +1 (T x B = N) and left-handed for w = -1. */
static void assert_orthonormal(const float f[9], double w, double tol)
{
    float c[3];
    ASSERT_NEAR(len3(f), 1, tol);
    ASSERT_NEAR(len3(f + 3), 1, tol);
    ASSERT_NEAR(len3(f + 6), 1, tol);
    ASSERT_NEAR(dot3(f, f + 3), 0, tol);
    ASSERT_NEAR(dot3(f, f + 6), 0, tol);
    ASSERT_NEAR(dot3(f + 3, f + 6), 0, tol);
    c[0] = f[1] * f[5] - f[2] * f[4];
    c[1] = f[2] * f[3] - f[0] * f[5];
    c[2] = f[0] * f[4] - f[1] * f[3];
    ASSERT_NEAR(dot3(c, f + 6), w, tol);
}

/* ---- tbn_frame ---- */

START_TEST(frame_identity)
{
    const float n[3] = { 0, 0, 1 }, t[4] = { 1, 0, 0, 1 };
    float f[9];
    tbn_frame(n, t, f);
    /* B = N x T = z x x = y. */
    ASSERT_VEC3_NEAR(f, 1, 0, 0, 0);
    ASSERT_VEC3_NEAR(f + 3, 0, 1, 0, 0);
    ASSERT_VEC3_NEAR(f + 6, 0, 0, 1, 0);
}
END_TEST

START_TEST(frame_mirrored)
{
    const float n[3] = { 0, 0, 1 }, t[4] = { 1, 0, 0, -1 };
    float f[9];
    tbn_frame(n, t, f);
    ASSERT_VEC3_NEAR(f, 1, 0, 0, 0);
    ASSERT_VEC3_NEAR(f + 3, 0, -1, 0, 0);
    ASSERT_VEC3_NEAR(f + 6, 0, 0, 1, 0);
}
END_TEST

START_TEST(frame_quarter_turn)
{
    /* N = -y, T = x: B = (-y) x x = -(y x x) = z. */
    const float n[3] = { 0, -1, 0 }, t[4] = { 1, 0, 0, 1 };
    float f[9];
    tbn_frame(n, t, f);
    ASSERT_VEC3_NEAR(f, 1, 0, 0, 0);
    ASSERT_VEC3_NEAR(f + 3, 0, 0, 1, 0);
    ASSERT_VEC3_NEAR(f + 6, 0, -1, 0, 0);
}
END_TEST

/* Rotation matrix of the unit quaternion (w, x, y, z), columns R x, R y, R z. */
static void quat_matrix(double qw, double qx, double qy, double qz, double r[3][3])
{
    double s = 1.0 / sqrt(qw * qw + qx * qx + qy * qy + qz * qz);
    qw *= s; qx *= s; qy *= s; qz *= s;
    r[0][0] = 1 - 2 * (qy * qy + qz * qz); r[0][1] = 2 * (qx * qy - qz * qw); r[0][2] = 2 * (qx * qz + qy * qw);
    r[1][0] = 2 * (qx * qy + qz * qw); r[1][1] = 1 - 2 * (qx * qx + qz * qz); r[1][2] = 2 * (qy * qz - qx * qw);
    r[2][0] = 2 * (qx * qz - qy * qw); r[2][1] = 2 * (qy * qz + qx * qw); r[2][2] = 1 - 2 * (qx * qx + qy * qy);
}

START_TEST(frame_rotated)
{
    /* A rotation R keeps cross products: (R z) x (R x) = R (z x x) = R y, so
     * the frame of N = R z, T = R x has rows R x, R y, R z. */
    double r[3][3];
    float n[3], t[4], f[9];
    quat_matrix(0.8, 0.3, -0.5, 0.2, r);
    set3(n, r[0][2], r[1][2], r[2][2]);
    set3(t, r[0][0], r[1][0], r[2][0]);
    t[3] = 1;
    tbn_frame(n, t, f);
    ASSERT_VEC3_NEAR(f, r[0][0], r[1][0], r[2][0], 1e-6);
    ASSERT_VEC3_NEAR(f + 3, r[0][1], r[1][1], r[2][1], 1e-6);
    ASSERT_VEC3_NEAR(f + 6, r[0][2], r[1][2], r[2][2], 1e-6);
}
END_TEST

START_TEST(frame_orthonormalises)
{
    /* N = (0, 0, 2) normalises to z; T = (3, 4, 5) loses its z: (0.6, 0.8, 0);
     * B = z x (0.6, 0.8, 0) = (-0.8, 0.6, 0). */
    const float n[3] = { 0, 0, 2 }, t[4] = { 3, 4, 5, 1 };
    float f[9];
    tbn_frame(n, t, f);
    ASSERT_VEC3_NEAR(f, 0.6, 0.8, 0, 1e-7);
    ASSERT_VEC3_NEAR(f + 3, -0.8, 0.6, 0, 1e-7);
    ASSERT_VEC3_NEAR(f + 6, 0, 0, 1, 0);
}
END_TEST

START_TEST(frame_random_nearly_orthogonal)
{
    /* Random frames with noise on every component: the result is orthonormal,
     * N is along the input normal and T lies in the plane of (normal, tangent)
     * on the tangent's side. */
    uint64_t rng = 7;
    int iter;
    for (iter = 0; iter < 1000; iter++) {
        double r[3][3], e = 0.05;
        float n[3], t[4], f[9], tn;
        quat_matrix(test_rand_unit(&rng) - 0.5, test_rand_unit(&rng) - 0.5, test_rand_unit(&rng) - 0.5,
                    test_rand_unit(&rng) - 0.5, r);
        set3(n, r[0][2] + e * (test_rand_unit(&rng) - 0.5), r[1][2] + e * (test_rand_unit(&rng) - 0.5),
             r[2][2] + e * (test_rand_unit(&rng) - 0.5));
        set3(t, 2 * r[0][0] + e * (test_rand_unit(&rng) - 0.5), 2 * r[1][0] + e * (test_rand_unit(&rng) - 0.5),
             2 * r[2][0] + e * (test_rand_unit(&rng) - 0.5));
        t[3] = (iter & 1) ? -1.0f : 1.0f;
        tbn_frame(n, t, f);
        assert_orthonormal(f, (double)t[3], 1e-6);
        ASSERT_NEAR(dot3(f + 6, n), len3(n), 1e-6);
        /* T = (t - N (N.t)) / |...|: its component along t is positive, and the
         * triple product (n, t, T) is zero. */
        tn = (float)dot3(f, t);
        ck_assert(tn > 0);
        {
            float c[3];
            c[0] = n[1] * t[2] - n[2] * t[1];
            c[1] = n[2] * t[0] - n[0] * t[2];
            c[2] = n[0] * t[1] - n[1] * t[0];
            ASSERT_NEAR(dot3(c, f) / len3(c), 0, 1e-6);
        }
    }
}
END_TEST

START_TEST(frame_may_overlap_inputs)
{
    float buf[9] = { 0, 0, 2, 3, 4, 5, -1, 0, 0 };
    tbn_frame(buf, buf + 3, buf);
    ASSERT_VEC3_NEAR(buf, 0.6, 0.8, 0, 1e-7);
    ASSERT_VEC3_NEAR(buf + 3, 0.8, -0.6, 0, 1e-7);
    ASSERT_VEC3_NEAR(buf + 6, 0, 0, 1, 0);
}
END_TEST

/* ---- tbn_to_tangent, tbn_from_tangent ---- */

START_TEST(to_and_from_tangent_by_hand)
{
    /* Rows T = (0.6, 0.8, 0), B = (-0.8, 0.6, 0), N = z. */
    const float f[9] = { 0.6f, 0.8f, 0, -0.8f, 0.6f, 0, 0, 0, 1 };
    const float x[3] = { 1, 0, 0 }, v[3] = { 1, 2, 3 };
    float out[3];
    tbn_to_tangent(f, x, out);            /* (T.x, B.x, N.x) */
    ASSERT_VEC3_NEAR(out, 0.6, -0.8, 0, 1e-7);
    tbn_from_tangent(f, x, out);          /* T */
    ASSERT_VEC3_NEAR(out, 0.6, 0.8, 0, 1e-7);
    tbn_to_tangent(f, v, out);            /* (0.6 + 1.6, -0.8 + 1.2, 3) */
    ASSERT_VEC3_NEAR(out, 2.2, 0.4, 3, 1e-6);
    tbn_from_tangent(f, v, out);          /* T + 2 B + 3 N = (0.6 - 1.6, 0.8 + 1.2, 3) */
    ASSERT_VEC3_NEAR(out, -1.0, 2.0, 3, 1e-6);
}
END_TEST

START_TEST(to_and_from_tangent_are_inverses)
{
    uint64_t rng = 99;
    int iter;
    for (iter = 0; iter < 1000; iter++) {
        float n[3], t[4], f[9], v[3], a[3], b[3];
        int k;
        for (k = 0; k < 3; k++) {
            n[k] = (float)(test_rand_unit(&rng) - 0.5);
            t[k] = (float)(test_rand_unit(&rng) - 0.5);
            v[k] = (float)(10 * (test_rand_unit(&rng) - 0.5));
        }
        t[3] = (iter & 1) ? 1.0f : -1.0f;
        tbn_frame(n, t, f);
        tbn_to_tangent(f, v, a);
        tbn_from_tangent(f, a, b);
        ASSERT_VEC3_NEAR(b, v[0], v[1], v[2], 1e-5);
        tbn_from_tangent(f, v, a);
        tbn_to_tangent(f, a, b);
        ASSERT_VEC3_NEAR(b, v[0], v[1], v[2], 1e-5);
        /* In place. */
        memcpy(a, v, sizeof a);
        tbn_to_tangent(f, a, a);
        tbn_from_tangent(f, a, a);
        ASSERT_VEC3_NEAR(a, v[0], v[1], v[2], 1e-5);
    }
}
END_TEST

/* ---- tbn_light_to_tangent ---- */

START_TEST(light_on_a_plane)
{
    /* Plane z = 0, N = z, T = x. */
    const float pos[3 * 3] = { 1, 0, 0, 0, 0, 0, 3, 4, 1 };
    const float nrm[3 * 3] = { 0, 0, 1, 0, 0, 1, 0, 0, 1 };
    const float tan[4 * 3] = { 1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, -1 };
    tbn_mesh mesh = { pos, 0, nrm, 0, NULL, 0, 3, NULL, 0 };
    const float point[4] = { 0, 0, 1, 1 }, dir[4] = { 1, 1, 1, 0 }, scaled[4] = { 0, 0, 2, 2 };
    float out[9];
    double s2 = sqrt(0.5), s3 = 1 / sqrt(3.0);
    /* Light at (0, 0, 1): from (1, 0, 0) L = (-1, 0, 1)/sqrt 2; from the origin
     * L = z; from (3, 4, 1) L = (-3, -4, 0)/5, with y negated by w = -1. */
    ASSERT_STATUS(tbn_light_to_tangent(&mesh, tan, point, out), TBN_OK);
    ASSERT_VEC3_NEAR(out, -s2, 0, s2, 1e-6);
    ASSERT_VEC3_NEAR(out + 3, 0, 0, 1, 1e-6);
    ASSERT_VEC3_NEAR(out + 6, -0.6, 0.8, 0, 1e-6);
    /* The same light as (0, 0, 2) / 2. */
    ASSERT_STATUS(tbn_light_to_tangent(&mesh, tan, scaled, out), TBN_OK);
    ASSERT_VEC3_NEAR(out, -s2, 0, s2, 1e-6);
    /* Direction (1, 1, 1): the same everywhere, y flipped where w = -1. */
    ASSERT_STATUS(tbn_light_to_tangent(&mesh, tan, dir, out), TBN_OK);
    ASSERT_VEC3_NEAR(out, s3, s3, s3, 1e-6);
    ASSERT_VEC3_NEAR(out + 3, s3, s3, s3, 1e-6);
    ASSERT_VEC3_NEAR(out + 6, s3, -s3, s3, 1e-6);
}
END_TEST

START_TEST(light_on_a_sphere)
{
    static float pos[3 * SPHERE_N], nrm[3 * SPHERE_N], tan[4 * SPHERE_N], out[3 * SPHERE_N];
    static double th[SPHERE_N];
    tbn_mesh mesh = { pos, 0, nrm, 0, NULL, 0, SPHERE_N, NULL, 0 };
    const float up[4] = { 0, 0, 5, 0 }, centre[4] = { 0, 0, 0, 1 }, above[4] = { 0, 0, 4, 2 };
    int k;
    sphere(2.0, pos, nrm, tan, NULL, th);
    /* Directional +z: (T.z, B.z, N.z) = (0, sin th, cos th). */
    ASSERT_STATUS(tbn_light_to_tangent(&mesh, tan, up, out), TBN_OK);
    for (k = 0; k < SPHERE_N; k++)
        ASSERT_VEC3_NEAR(out + 3 * k, 0, sin(th[k]), cos(th[k]), 2e-6);
    /* The eye at the centre, as a view vector: straight down the normal. */
    ASSERT_STATUS(tbn_light_to_tangent(&mesh, tan, centre, out), TBN_OK);
    for (k = 0; k < SPHERE_N; k++)
        ASSERT_VEC3_NEAR(out + 3 * k, 0, 0, -1, 2e-6);
    /* Point (0, 0, 2): L = 2 z - P, T.L = 0, B.L = 2 sin th, N^.L = 2 cos th - 2. */
    ASSERT_STATUS(tbn_light_to_tangent(&mesh, tan, above, out), TBN_OK);
    for (k = 0; k < SPHERE_N; k++) {
        double y = 2 * sin(th[k]), z = 2 * cos(th[k]) - 2, l = sqrt(y * y + z * z);
        ASSERT_VEC3_NEAR(out + 3 * k, 0, y / l, z / l, 2e-6);
    }
}
END_TEST

START_TEST(light_matches_frame_composition)
{
    /* Random, non-unit, slightly skewed frames: the result is normalize of
     * tbn_to_tangent with tbn_frame's frame, and unit length. */
    enum { N = 4000 };
    static float pos[3 * N], nrm[3 * N], tan[4 * N], out[3 * N], ref[3 * N];
    tbn_mesh mesh = { pos, 0, nrm, 0, NULL, 0, N, NULL, 0 };
    const float lights[2][4] = { { 0.3f, -2, 5, 1 }, { -1, 0.5f, 0.25f, 0 } };
    uint64_t rng = 5;
    int i, k, which;
    for (i = 0; i < N; i++) {
        for (k = 0; k < 3; k++) {
            pos[3 * i + k] = (float)(4 * test_rand_unit(&rng) - 2);
            nrm[3 * i + k] = (float)(test_rand_unit(&rng) - 0.5);
            tan[4 * i + k] = (float)(test_rand_unit(&rng) - 0.5);
        }
        tan[4 * i + 3] = (i % 3) ? 1.0f : -1.0f;
    }
    for (which = 0; which < 2; which++) {
        ASSERT_STATUS(tbn_light_to_tangent(&mesh, tan, lights[which], out), TBN_OK);
        for (i = 0; i < N; i++) {
            float f[9], l[3];
            double len;
            tbn_frame(nrm + 3 * i, tan + 4 * i, f);
            for (k = 0; k < 3; k++)
                l[k] = lights[which][3] != 0 ? lights[which][k] - pos[3 * i + k] : lights[which][k];
            tbn_to_tangent(f, l, ref + 3 * i);
            len = len3(ref + 3 * i);
            ASSERT_NEAR(len3(out + 3 * i), 1, 1e-6);
            for (k = 0; k < 3; k++)
                ASSERT_NEAR(out[3 * i + k], (double)ref[3 * i + k] / len, 4e-6);
        }
    }
}
END_TEST

/* Each kernel level this build and CPU have against the reference. */
static void check_light_kernels(const tbni_mesh *m, const float *tan, const tbni_light *light, const float *ref,
                                size_t n)
{
    float *out = (float *)malloc(3 * n * sizeof(float));
    int level;
    size_t i;
    ck_assert_ptr_nonnull(out);
    for (level = TBNI_LEVEL_SSE2; level <= TBNI_LEVEL_BEST; level++) {
        if ((int)tbni_level_have((tbni_level)level) != level)
            continue;
        memset(out, 0, 3 * n * sizeof(float));
        tbni_light_to_tangent_at((tbni_level)level, m, tan, light, out, 0, n);
        for (i = 0; i < 3 * n; i++)
            ASSERT_NEAR(out[i], ref[i], 4e-6);
    }
    free(out);
}

START_TEST(light_fast_path_matches_reference)
{
    /* Includes near-degenerate vertices so both branches of the fast path run:
     * tangents nearly along the normal, tiny and huge normals, zero ones. */
    enum { N = 3001 };
    static float pos[3 * N], nrm[3 * N], tan[4 * N], fast[3 * N], ref[3 * N];
    tbn_mesh mesh = { pos, 0, nrm, 0, NULL, 0, N, NULL, 0 };
    tbni_mesh m;
    tbni_light lights[2] = { { { 1.5f, -0.5f, 2 }, true }, { { 0.6f, 0, 0.8f }, false } };
    uint64_t rng = 11;
    int i, k, which;
    for (i = 0; i < N; i++) {
        double scale = (i % 7 == 0) ? 1e-20 : (i % 11 == 0) ? 1e18 : 1;
        for (k = 0; k < 3; k++) {
            pos[3 * i + k] = (float)(2 * test_rand_unit(&rng) - 1);
            nrm[3 * i + k] = (float)(scale * (test_rand_unit(&rng) - 0.5));
            tan[4 * i + k] = (float)(test_rand_unit(&rng) - 0.5);
        }
        if (i % 5 == 0)
            for (k = 0; k < 3; k++)
                tan[4 * i + k] = (float)((double)nrm[3 * i + k] / scale + 1e-3 * (test_rand_unit(&rng) - 0.5));
        if (i % 13 == 0)
            set3(nrm + 3 * i, 0, 0, 0);
        /* Squares that overflow or underflow float: |t| = 1e20 or 1e-25,
         * |n| = 1e25, a position 1e20 away. */
        if (i % 17 == 0)
            for (k = 0; k < 3; k++)
                tan[4 * i + k] *= (i % 34 == 0) ? 1e20f : 1e-25f;
        if (i % 19 == 0)
            for (k = 0; k < 3; k++)
                nrm[3 * i + k] *= 1e25f;
        if (i % 23 == 0)
            pos[3 * i] = 1e20f;
        tan[4 * i + 3] = (i & 1) ? 1.0f : -1.0f;
    }
    ASSERT_STATUS(tbni_mesh_check_vertices(&mesh, TBNI_NEED_POSITIONS | TBNI_NEED_NORMALS, &m), TBN_OK);
    for (which = 0; which < 2; which++) {
        tbni_light_to_tangent_at(TBNI_LEVEL_BEST, &m, tan, &lights[which], fast, 0, N);
        tbni_light_to_tangent_reference(&m, tan, &lights[which], ref, 0, N);
        for (i = 0; i < 3 * N; i++)
            ASSERT_NEAR(fast[i], ref[i], 4e-6);
        for (i = 0; i < N; i++)
            ASSERT_NEAR(len3(ref + 3 * i), 1, 1e-6);
        tbni_light_to_tangent_at(TBNI_LEVEL_SCALAR, &m, tan, &lights[which], fast, 0, N);
        for (i = 0; i < 3 * N; i++)
            ASSERT_NEAR(fast[i], ref[i], 4e-6);
        check_light_kernels(&m, tan, &lights[which], ref, N);
        /* A sub-range writes only its own vertices. */
        memset(fast, 0, sizeof fast);
        tbni_light_to_tangent_at(TBNI_LEVEL_BEST, &m, tan, &lights[which], fast, 5, 17);
        for (i = 0; i < 3 * N; i++)
            if (i < 15 || i >= 51)
                ck_assert(fast[i] == 0.0f);
            else
                ASSERT_NEAR(fast[i], ref[i], 4e-6);
    }
}
END_TEST

START_TEST(light_strided_and_indices_ignored)
{
    /* Interleaved vertices, and indices that would be invalid if they were read. */
    struct vertex { float p[3]; float n[3]; float pad; } v[4] = {
        { { 1, 0, 0 }, { 0, 0, 1 }, 0 }, { { 0, 0, 0 }, { 0, 0, 1 }, 0 },
        { { 0, 1, 0 }, { 0, 0, 3 }, 0 }, { { 2, 2, 0 }, { 0, 0, 1 }, 0 } };
    const float tan[16] = { 1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1 };
    const uint32_t bogus[2] = { 77, 99 };
    tbn_mesh mesh = { v[0].p, sizeof v[0], v[0].n, sizeof v[0], NULL, 0, 4, bogus, 2 };
    const float light[4] = { 0, 0, 1, 1 };
    float out[12];
    double s2 = sqrt(0.5);
    ASSERT_STATUS(tbn_light_to_tangent(&mesh, tan, light, out), TBN_OK);
    ASSERT_VEC3_NEAR(out, -s2, 0, s2, 1e-6);
    ASSERT_VEC3_NEAR(out + 3, 0, 0, 1, 1e-6);
    ASSERT_VEC3_NEAR(out + 6, 0, -s2, s2, 1e-6);
    ASSERT_VEC3_NEAR(out + 9, -2 / 3.0, -2 / 3.0, 1 / 3.0, 1e-6);
}
END_TEST

/* ---- Bump ---- */

START_TEST(bump_perturb_by_hand)
{
    const float n[3] = { 0, 0, 1 }, t[3] = { 1, 0, 0 }, b[3] = { 0, 1, 0 }, n2[3] = { 0, 0, 2 };
    float out[3];
    double s2 = sqrt(0.5);
    tbn_bump_perturb(n, t, b, 1, 0, out);      /* (1, 0, 1)/sqrt 2 */
    ASSERT_VEC3_NEAR(out, s2, 0, s2, 1e-7);
    tbn_bump_perturb(n, t, b, -0.5f, 1, out);   /* (-0.5, 1, 1)/1.5 */
    ASSERT_VEC3_NEAR(out, -1 / 3.0, 2 / 3.0, 2 / 3.0, 1e-7);
    tbn_bump_perturb(n2, t, b, 0, 0, out);      /* N itself, normalised */
    ASSERT_VEC3_NEAR(out, 0, 0, 1, 0);
}
END_TEST

START_TEST(blinn_on_a_plane)
{
    /* P = (u, v, 0): N = x x y = z, N x Pv = z x y = -x, N x Pu = z x x = y, so
     * N' = (-fu, -fv, 1): exactly the normal of the height field (u, v, F). */
    const float pu[3] = { 1, 0, 0 }, pv[3] = { 0, 1, 0 };
    float out[3];
    double l = sqrt(0.25 + 0.09 + 1);
    tbn_bump_blinn(pu, pv, 0.5f, -0.3f, out);
    ASSERT_VEC3_NEAR(out, -0.5 / l, 0.3 / l, 1 / l, 1e-7);
}
END_TEST

START_TEST(blinn_matches_bump_perturb_on_a_plane)
{
    /* On a plane with unit, orthogonal Pu and Pv, Blinn's N + D is N - fu Pu' - fv Pv'
     * where Pu', Pv' are Pu, Pv: tbn_bump_perturb with bu = -fu, bv = -fv. */
    const float pu[3] = { 0.6f, 0.8f, 0 }, pv[3] = { 0, 0, 1 };
    const float n[3] = { 0.8f, -0.6f, 0 };  /* pu x pv */
    float a[3], b[3];
    tbn_bump_blinn(pu, pv, 0.7f, 0.2f, a);
    tbn_bump_perturb(n, pu, pv, -0.7f, -0.2f, b);
    ASSERT_VEC3_NEAR(a, b[0], b[1], b[2], 1e-6);
}
END_TEST

/* Surfaces for the Blinn test, in double: position and analytic derivatives. */
typedef struct surface {
    void (*p)(double u, double v, double out[3]);
} surface;

static void sphere_point(double u, double v, double out[3])
{
    /* Radius 1.5, u = longitude, v = colatitude. */
    out[0] = 1.5 * cos(u) * sin(v);
    out[1] = 1.5 * sin(u) * sin(v);
    out[2] = 1.5 * cos(v);
}

static void paraboloid_point(double u, double v, double out[3])
{
    /* A saddle (hyperbolic paraboloid) patch, curvatures about 0.8 and -0.4 at the origin. */
    out[0] = u;
    out[1] = v;
    out[2] = 0.4 * u * u - 0.2 * v * v + 0.1 * u * v;
}

static double bump_f(double u, double v)
{
    return sin(3 * u + 0.2) * cos(2 * v);
}

static void cross_d(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

static void unit_d(double v[3])
{
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    v[0] /= l;
    v[1] /= l;
    v[2] /= l;
}

/* Central differences, step h: the derivatives of any smooth map. */
static void partials(void (*p)(double, double, double[3]), double u, double v, double h, double pu[3],
                     double pv[3])
{
    double a[3], b[3];
    int k;
    p(u + h, v, a);
    p(u - h, v, b);
    for (k = 0; k < 3; k++)
        pu[k] = (a[k] - b[k]) / (2 * h);
    p(u, v + h, a);
    p(u, v - h, b);
    for (k = 0; k < 3; k++)
        pv[k] = (a[k] - b[k]) / (2 * h);
}

static void (*displaced_base)(double, double, double[3]);
static double displaced_amp;

/* P + A F N^: the surface Blinn's formula approximates. */
static void displaced_point(double u, double v, double out[3])
{
    double pu[3], pv[3], n[3];
    int k;
    displaced_base(u, v, out);
    partials(displaced_base, u, v, 1e-5, pu, pv);
    cross_d(pu, pv, n);
    unit_d(n);
    for (k = 0; k < 3; k++)
        out[k] += displaced_amp * bump_f(u, v) * n[k];
}

static double angle_between(const double a[3], const float b[3])
{
    double c[3], bd[3] = { (double)b[0], (double)b[1], (double)b[2] }, d;
    cross_d(a, bd, c);
    d = a[0] * bd[0] + a[1] * bd[1] + a[2] * bd[2];
    return atan2(sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]), d);
}

/* Largest angle between Blinn's normal and the finite-difference normal of the
 * displaced surface over a grid, and the largest angle between the
 * unperturbed normal and the displaced one. */
static void blinn_errors(void (*base)(double, double, double[3]), double amp, double u0, double u1, double v0,
                         double v1, double *blinn_err, double *flat_err)
{
    int i, j;
    *blinn_err = 0;
    *flat_err = 0;
    displaced_base = base;
    displaced_amp = amp;
    for (i = 0; i < 9; i++) {
        for (j = 0; j < 9; j++) {
            double u = u0 + (u1 - u0) * i / 8, v = v0 + (v1 - v0) * j / 8;
            double pu[3], pv[3], qu[3], qv[3], exact[3], h = 1e-3, fu, fv;
            float pu_f[3], pv_f[3], out[3], plain[3];
            partials(base, u, v, 1e-5, pu, pv);
            /* The displaced surface's normal, from its own differences (h is
             * larger: P' already holds a difference quotient). */
            partials(displaced_point, u, v, h, qu, qv);
            cross_d(qu, qv, exact);
            unit_d(exact);
            fu = amp * (bump_f(u + 1e-6, v) - bump_f(u - 1e-6, v)) / 2e-6;
            fv = amp * (bump_f(u, v + 1e-6) - bump_f(u, v - 1e-6)) / 2e-6;
            set3(pu_f, pu[0], pu[1], pu[2]);
            set3(pv_f, pv[0], pv[1], pv[2]);
            tbn_bump_blinn(pu_f, pv_f, (float)fu, (float)fv, out);
            tbn_bump_blinn(pu_f, pv_f, 0, 0, plain);
            if (angle_between(exact, out) > *blinn_err)
                *blinn_err = angle_between(exact, out);
            if (angle_between(exact, plain) > *flat_err)
                *flat_err = angle_between(exact, plain);
        }
    }
}

START_TEST(blinn_against_displaced_surface)
{
    /* Blinn drops F times the derivatives of N^, which move the normal's
     * direction by O(F^2) (their first-order part is parallel to N). So, halving
     * the amplitude A, the error falls about 4 times (order 2), while ignoring the
     * bump altogether is off by O(A) (order 1). */
    static const double amps[] = { 0.08, 0.04, 0.02, 0.01 };
    int s, a;
    for (s = 0; s < 2; s++) {
        double prev_blinn = 0, prev_flat = 0;
        for (a = 0; a < 4; a++) {
            double eb, ef;
            if (s == 0)
                blinn_errors(sphere_point, amps[a], 0.1, 2.0, 0.5, 2.5, &eb, &ef);
            else
                blinn_errors(paraboloid_point, amps[a], -0.6, 0.6, -0.6, 0.6, &eb, &ef);
            /* Blinn's formula is a real improvement over the unbumped normal... */
            ck_assert_msg(eb < 0.5 * amps[a] * ef / amps[0], "surface %d amp %g: blinn %g flat %g", s, amps[a],
                          eb, ef);
            if (a > 0) {
                double order_blinn = log2(prev_blinn / eb), order_flat = log2(prev_flat / ef);
                ck_assert_msg(order_blinn > 1.7 && order_blinn < 2.3, "surface %d: order %g", s, order_blinn);
                ck_assert_msg(order_flat > 0.8 && order_flat < 1.2, "surface %d: flat order %g", s, order_flat);
            }
            prev_blinn = eb;
            prev_flat = ef;
        }
    }
}
END_TEST

START_TEST(light_interleaved_matches_reference)
{
    /* Interleaved vertices (the gather path of the kernel) against the double
     * reference, with a count that leaves a tail. */
    enum { N = 203 };
    struct vertex { float n[3]; float uv[2]; float p[3]; };
    static struct vertex v[N];
    static float tan[4 * N], out[3 * N], ref[3 * N];
    tbn_mesh mesh = { v[0].p, sizeof v[0], v[0].n, sizeof v[0], NULL, 0, N, NULL, 0 };
    tbni_mesh m;
    const float light[4] = { 0.5f, 1, -2, 1 };
    tbni_light resolved = { { 0.5f, 1, -2 }, true };
    uint64_t rng = 21;
    int i, k;
    for (i = 0; i < N; i++) {
        for (k = 0; k < 3; k++) {
            v[i].p[k] = (float)(test_rand_unit(&rng) - 0.5);
            v[i].n[k] = (float)(test_rand_unit(&rng) - 0.5);
            tan[4 * i + k] = (float)(test_rand_unit(&rng) - 0.5);
        }
        tan[4 * i + 3] = (i % 3) ? 1.0f : -1.0f;
    }
    ASSERT_STATUS(tbn_light_to_tangent(&mesh, tan, light, out), TBN_OK);
    ASSERT_STATUS(tbni_mesh_check_vertices(&mesh, TBNI_NEED_POSITIONS | TBNI_NEED_NORMALS, &m), TBN_OK);
    tbni_light_to_tangent_reference(&m, tan, &resolved, ref, 0, N);
    for (i = 0; i < 3 * N; i++)
        ASSERT_NEAR(out[i], ref[i], 4e-6);
    check_light_kernels(&m, tan, &resolved, ref, N);
}
END_TEST

/* ---- Limits ---- */

START_TEST(frame_degenerate_fallbacks)
{
    const float z[3] = { 0, 0, 0 }, up[3] = { 0, 0, 1 }, down[3] = { 0, 0, -1 }, nan3[3] = { NAN, 0, 1 };
    const float inf3[3] = { INFINITY, 0, 0 }, x4[4] = { 1, 0, 0, 1 }, z4[4] = { 0, 0, 0, 1 };
    const float along[4] = { 0, 0, 3, 1 }, nan4[4] = { 1, NAN, 0, 1 }, nanw[4] = { 1, 0, 0, NAN };
    const float negzero_w[4] = { 1, 0, 0, -0.0f };
    float f[9];
    /* Zero, NaN and Inf normals: N = z. */
    tbn_frame(z, x4, f);
    ASSERT_VEC3_NEAR(f + 6, 0, 0, 1, 0);
    ASSERT_VEC3_NEAR(f, 1, 0, 0, 0);
    tbn_frame(nan3, x4, f);
    ASSERT_VEC3_NEAR(f + 6, 0, 0, 1, 0);
    tbn_frame(inf3, x4, f);
    ASSERT_VEC3_NEAR(f + 6, 0, 0, 1, 0);
    /* Zero, NaN and parallel tangents with N = z: Duff's tangent of z is x. */
    tbn_frame(up, z4, f);
    ASSERT_VEC3_NEAR(f, 1, 0, 0, 0);
    ASSERT_VEC3_NEAR(f + 3, 0, 1, 0, 0);
    tbn_frame(up, nan4, f);
    ASSERT_VEC3_NEAR(f, 1, 0, 0, 0);
    tbn_frame(up, along, f);
    ASSERT_VEC3_NEAR(f, 1, 0, 0, 0);
    /* N = -z: sign = -1, a = -1/(-2) = 1/2, b = 0: T = (1, 0, 0) and
     * B = -z x x = -y. */
    tbn_frame(down, along, f);
    ASSERT_VEC3_NEAR(f, 1, 0, 0, 0);
    ASSERT_VEC3_NEAR(f + 3, 0, -1, 0, 0);
    /* NaN and -0 handedness are +1. */
    tbn_frame(up, nanw, f);
    ASSERT_VEC3_NEAR(f + 3, 0, 1, 0, 0);
    tbn_frame(up, negzero_w, f);
    ASSERT_VEC3_NEAR(f + 3, 0, 1, 0, 0);
}
END_TEST

START_TEST(frame_extremes_stay_orthonormal)
{
    /* Huge, tiny (subnormal) and mixed finite inputs, and random directions with
     * the tangent pushed toward the normal: always finite and orthonormal. */
    static const float mags[] = { 1e-44f, 1e-30f, 1e-3f, 1, 1e20f, 3e38f };
    uint64_t rng = 1234;
    int iter;
    for (iter = 0; iter < 2000; iter++) {
        float n[3], t[4], f[9];
        int k;
        float mn = mags[test_rand_next(&rng) % 6], mt = mags[test_rand_next(&rng) % 6];
        double mix = (iter % 4 == 0) ? 1e-9 : 1;
        for (k = 0; k < 3; k++) {
            n[k] = (float)((double)mn * (test_rand_unit(&rng) - 0.5));
            t[k] = (float)((double)mt * ((double)n[k] / (double)mn + mix * (test_rand_unit(&rng) - 0.5)));
        }
        t[3] = 1;
        tbn_frame(n, t, f);
        for (k = 0; k < 9; k++)
            ck_assert(isfinite(f[k]));
        assert_orthonormal(f, 1, 1e-6);
    }
}
END_TEST

START_TEST(transform_non_finite)
{
    const float f[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
    const float nanv[3] = { NAN, 0, 0 }, zero[3] = { 0, 0, 0 }, inf[3] = { 0, INFINITY, 0 };
    float out[3];
    tbn_to_tangent(f, nanv, out);   /* NaN reaches every row through 0 * NaN */
    ck_assert(isnan(out[0]) && isnan(out[1]) && isnan(out[2]));
    tbn_from_tangent(f, zero, out);
    ASSERT_VEC3_NEAR(out, 0, 0, 0, 0);
    tbn_from_tangent(f, inf, out);  /* 0 * Inf is NaN in the other rows */
    ck_assert(isnan(out[0]) && out[1] == INFINITY && isnan(out[2]));
}
END_TEST

START_TEST(bump_non_finite_and_zero)
{
    const float n[3] = { 0, 0, 2 }, t[3] = { 1, 0, 0 }, b[3] = { 0, 1, 0 }, zero[3] = { 0, 0, 0 };
    const float nan3[3] = { NAN, 0, 0 }, big[3] = { 3e38f, 0, 0 }, pu[3] = { 1, 0, 0 }, pv[3] = { 0, 1, 0 };
    const float t2[3] = { 0, 0, 1 };
    float out[3];
    tbn_bump_perturb(n, t, b, NAN, 0, out);     /* not finite: N^ */
    ASSERT_VEC3_NEAR(out, 0, 0, 1, 0);
    tbn_bump_perturb(n, t, b, INFINITY, 0, out);
    ASSERT_VEC3_NEAR(out, 0, 0, 1, 0);
    tbn_bump_perturb(n, t2, b, -2, 0, out);     /* N - 2 z = 0: N^ */
    ASSERT_VEC3_NEAR(out, 0, 0, 1, 0);
    tbn_bump_perturb(zero, t, b, 0, 0, out);    /* nothing at all: +Z */
    ASSERT_VEC3_NEAR(out, 0, 0, 1, 0);
    tbn_bump_perturb(nan3, t, b, 0, 0, out);
    ASSERT_VEC3_NEAR(out, 0, 0, 1, 0);
    tbn_bump_perturb(n, big, b, 3e38f, 0, out); /* 9e76 x in double: x */
    ASSERT_VEC3_NEAR(out, 1, 0, 0, 1e-7);
    tbn_bump_blinn(pu, pu, 1, 1, out);          /* pu x pv = 0: +Z */
    ASSERT_VEC3_NEAR(out, 0, 0, 1, 0);
    tbn_bump_blinn(nan3, pv, 1, 1, out);
    ASSERT_VEC3_NEAR(out, 0, 0, 1, 0);
    tbn_bump_blinn(pu, pv, NAN, 0, out);        /* N^ */
    ASSERT_VEC3_NEAR(out, 0, 0, 1, 0);
    tbn_bump_blinn(big, big, 1, 1, out);        /* 3e38 x twice: parallel, +Z */
    ASSERT_VEC3_NEAR(out, 0, 0, 1, 0);
    {
        const float bu[3] = { 3e38f, 0, 0 }, bv[3] = { 0, 3e38f, 0 };
        /* N = 9e76 z, N x pv / |N| = -3e38 x, D = -9e76 x: overflows float, not double. */
        tbn_bump_blinn(bu, bv, 3e38f, 0, out);
        ASSERT_VEC3_NEAR(out, -1 / sqrt(2.0), 0, 1 / sqrt(2.0), 1e-7);
    }
}
END_TEST

START_TEST(light_validation)
{
    const float pos[6] = { 0, 0, 0, 1, 0, 0 }, nrm[6] = { 0, 0, 1, 0, 0, 1 };
    const float tan[8] = { 1, 0, 0, 1, 1, 0, 0, 1 };
    const float point[4] = { 0, 0, 1, 1 }, dir[4] = { 0, 0, 1, 0 };
    const float zero_dir[4] = { 0, 0, 0, 0 }, nan_light[4] = { 0, NAN, 1, 1 }, inf_w[4] = { 0, 0, 1, INFINITY };
    const float far[4] = { 1e30f, 0, 0, 1e-30f };
    tbn_mesh mesh = { pos, 0, nrm, 0, NULL, 0, 2, NULL, 0 }, bad;
    unsigned char *out = guard_alloc(6 * sizeof(float));
    float *o = (float *)out;
    ASSERT_STATUS(tbn_light_to_tangent(NULL, tan, point, o), TBN_E_NULL);
    ASSERT_STATUS(tbn_light_to_tangent(&mesh, NULL, point, o), TBN_E_NULL);
    ASSERT_STATUS(tbn_light_to_tangent(&mesh, tan, NULL, o), TBN_E_NULL);
    ASSERT_STATUS(tbn_light_to_tangent(&mesh, tan, point, NULL), TBN_E_NULL);
    bad = mesh; bad.normals = NULL;
    ASSERT_STATUS(tbn_light_to_tangent(&bad, tan, point, o), TBN_E_NULL);
    bad = mesh; bad.positions = NULL;
    ASSERT_STATUS(tbn_light_to_tangent(&bad, tan, point, o), TBN_E_NULL);
    bad = mesh; bad.normals_stride = 8;
    ASSERT_STATUS(tbn_light_to_tangent(&bad, tan, dir, o), TBN_E_RANGE);
    bad = mesh; bad.positions_stride = 4;
    ASSERT_STATUS(tbn_light_to_tangent(&bad, tan, point, o), TBN_E_RANGE);
    bad = mesh; bad.vertex_count = SIZE_MAX / 8;
    ASSERT_STATUS(tbn_light_to_tangent(&bad, tan, dir, o), TBN_E_RANGE);
    ASSERT_STATUS(tbn_light_to_tangent(&mesh, tan, nan_light, o), TBN_E_RANGE);
    ASSERT_STATUS(tbn_light_to_tangent(&mesh, tan, inf_w, o), TBN_E_RANGE);
    ASSERT_STATUS(tbn_light_to_tangent(&mesh, tan, far, o), TBN_E_RANGE);
    ASSERT_STATUS(tbn_light_to_tangent(&mesh, tan, zero_dir, o), TBN_E_DEGENERATE);
    ck_assert(guard_untouched(out, 6 * sizeof(float)));
    /* Directional lights do not read positions; an empty mesh writes nothing. */
    bad = mesh; bad.positions = NULL;
    ASSERT_STATUS(tbn_light_to_tangent(&bad, tan, dir, o), TBN_OK);
    ASSERT_VEC3_NEAR(o, 0, 0, 1, 1e-7);
    guard_free(out);
    out = guard_alloc(6 * sizeof(float));
    bad = mesh; bad.vertex_count = 0;
    ASSERT_STATUS(tbn_light_to_tangent(&bad, tan, point, (float *)out), TBN_OK);
    ck_assert(guard_untouched(out, 6 * sizeof(float)));
    guard_free(out);
}
END_TEST

START_TEST(light_degenerate_vertices)
{
    /* At the light, a NaN or Inf position, a zero or NaN normal: finite unit
     * output (the frame fallbacks, or +Z). */
    const float pos[5 * 3] = { 0, 0, 1, NAN, 0, 0, INFINITY, 0, 0, 1, 0, 0, 1, 0, 0 };
    const float nrm[5 * 3] = { 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 0, NAN, 0, 0 };
    const float tan[5 * 4] = { 1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1 };
    tbn_mesh mesh = { pos, 0, nrm, 0, NULL, 0, 5, NULL, 0 };
    const float light[4] = { 0, 0, 1, 1 };
    float out[15];
    double s2 = sqrt(0.5);
    ASSERT_STATUS(tbn_light_to_tangent(&mesh, tan, light, out), TBN_OK);
    ASSERT_VEC3_NEAR(out, 0, 0, 1, 0);
    ASSERT_VEC3_NEAR(out + 3, 0, 0, 1, 0);
    ASSERT_VEC3_NEAR(out + 6, 0, 0, 1, 0);
    /* Zero and NaN normals fall back to N = z: L = (-1, 0, 1)/sqrt 2. */
    ASSERT_VEC3_NEAR(out + 9, -s2, 0, s2, 1e-6);
    ASSERT_VEC3_NEAR(out + 12, -s2, 0, s2, 1e-6);
}
END_TEST

/* Each light path alone (the reference, the float path, each kernel level,
 * the dispatched one) with its arrays at byte offsets 1, 2 and 3 gives the
 * bits it gives on aligned arrays; under UBSan this proves that no path
 * dereferences a misaligned pointer. */
typedef void (*light_path)(const tbni_mesh *, const float *, const tbni_light *, float *, size_t, size_t);

static void light_float(const tbni_mesh *m, const float *t, const tbni_light *l, float *out, size_t b, size_t e)
{
    tbni_light_to_tangent_at(TBNI_LEVEL_SCALAR, m, t, l, out, b, e);
}

static void light_sse2(const tbni_mesh *m, const float *t, const tbni_light *l, float *out, size_t b, size_t e)
{
    tbni_light_to_tangent_at(TBNI_LEVEL_SSE2, m, t, l, out, b, e);
}

static void light_avx2(const tbni_mesh *m, const float *t, const tbni_light *l, float *out, size_t b, size_t e)
{
    tbni_light_to_tangent_at(TBNI_LEVEL_AVX2, m, t, l, out, b, e);
}

static void light_best(const tbni_mesh *m, const float *t, const tbni_light *l, float *out, size_t b, size_t e)
{
    tbni_light_to_tangent_at(TBNI_LEVEL_BEST, m, t, l, out, b, e);
}

static const light_path light_paths[] = {
    tbni_light_to_tangent_reference, light_float, light_sse2, light_avx2, light_best
};

START_TEST(paths_take_unaligned_arrays)
{
    static shifted_vertices aligned, shifted;
    static unsigned char out_block[2][3 * UNALIGNED_N * sizeof(float) + 4];
    const tbni_light lights[2] = { { { 1.5f, -0.5f, 2 }, true }, { { 0.6f, 0, 0.8f }, false } };
    float *want = (float *)(void *)out_block[0];
    size_t p;
    int off, which;
    shifted_build(&aligned, 0, 5);
    for (off = 1; off <= 3; off++) {
        float *out = (float *)(void *)(out_block[1] + off);
        shifted_build(&shifted, off, 5);
        for (which = 0; which < 2; which++)
            for (p = 0; p < sizeof light_paths / sizeof light_paths[0]; p++) {
                light_paths[p](&aligned.m, aligned.tan, &lights[which], want, 0, UNALIGNED_N);
                light_paths[p](&shifted.m, shifted.tan, &lights[which], out, 0, UNALIGNED_N);
                ck_assert_msg(memcmp(out, want, 3 * UNALIGNED_N * sizeof(float)) == 0,
                              "light path %u, light %d, offset %d", (unsigned)p, which, off);
            }
    }
}
END_TEST

static Suite *frame_suite(void)
{
    Suite *s = suite_create("frame");
    TCase *core = tcase_create("core");
    TCase *limits = tcase_create("limits");
    tcase_set_timeout(core, 30);
    tcase_add_test(core, frame_identity);
    tcase_add_test(core, frame_mirrored);
    tcase_add_test(core, frame_quarter_turn);
    tcase_add_test(core, frame_rotated);
    tcase_add_test(core, frame_orthonormalises);
    tcase_add_test(core, frame_random_nearly_orthogonal);
    tcase_add_test(core, frame_may_overlap_inputs);
    tcase_add_test(core, to_and_from_tangent_by_hand);
    tcase_add_test(core, to_and_from_tangent_are_inverses);
    tcase_add_test(core, light_on_a_plane);
    tcase_add_test(core, light_on_a_sphere);
    tcase_add_test(core, light_matches_frame_composition);
    tcase_add_test(core, light_fast_path_matches_reference);
    tcase_add_test(core, paths_take_unaligned_arrays);
    tcase_add_test(core, light_strided_and_indices_ignored);
    tcase_add_test(core, bump_perturb_by_hand);
    tcase_add_test(core, blinn_on_a_plane);
    tcase_add_test(core, blinn_matches_bump_perturb_on_a_plane);
    tcase_add_test(core, blinn_against_displaced_surface);
    tcase_add_test(core, light_interleaved_matches_reference);
    tcase_add_test(limits, frame_degenerate_fallbacks);
    tcase_add_test(limits, frame_extremes_stay_orthonormal);
    tcase_add_test(limits, transform_non_finite);
    tcase_add_test(limits, bump_non_finite_and_zero);
    tcase_add_test(limits, light_validation);
    tcase_add_test(limits, light_degenerate_vertices);
    suite_add_tcase(s, core);
    suite_add_tcase(s, limits);
    return s;
}

int main(void)
{
    return test_run_suite(frame_suite());
}
