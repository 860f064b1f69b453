/* Frames, light vectors, bump and displacement: expected values derived by
 * hand in the comments, closed forms on planes and spheres, and properties
 * (inverses, orthonormality, convergence order). */
#include <config.h>

#include <float.h>

#include "testutil.h"
#include "frame_internal.h"

#define PI 3.14159265358979323846

static double dot3(const float a[3], const float b[3])
{
    return (double)a[0] * (double)b[0] + (double)a[1] * (double)b[1] + (double)a[2] * (double)b[2];
}

static double len3(const float a[3])
{
    return sqrt(dot3(a, a));
}

static void set3(float v[3], double x, double y, double z)
{
    v[0] = (float)x;
    v[1] = (float)y;
    v[2] = (float)z;
}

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

/* A UV sphere of radius r: P = r (sin th cos ph, sin th sin ph, cos th), N = P
 * (not unit unless r = 1), T = d/d ph direction (-sin ph, cos ph, 0). Then
 * B = N x T = r^ x ph^ = -th^ = (-cos th cos ph, -cos th sin ph, sin th). */
enum { SPHERE_TH = 12, SPHERE_PH = 16, SPHERE_N = SPHERE_TH * SPHERE_PH };

static void sphere(double r, float *pos, float *nrm, float *tan, float *uv, double *th_out)
{
    int i, j;
    for (i = 0; i < SPHERE_TH; i++) {
        for (j = 0; j < SPHERE_PH; j++) {
            int k = i * SPHERE_PH + j;
            double th = PI * (i + 0.5) / SPHERE_TH, ph = 2 * PI * j / SPHERE_PH;
            set3(pos + 3 * k, r * sin(th) * cos(ph), r * sin(th) * sin(ph), r * cos(th));
            if (nrm)
                set3(nrm + 3 * k, r * sin(th) * cos(ph), r * sin(th) * sin(ph), r * cos(th));
            if (tan) {
                set3(tan + 4 * k, -sin(ph), cos(ph), 0);
                tan[4 * k + 3] = 1;
            }
            if (uv) {
                uv[2 * k] = (float)(ph / (2 * PI));
                uv[2 * k + 1] = (float)(th / PI);
            }
            if (th_out)
                th_out[k] = th;
        }
    }
}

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

/* Each SIMD kernel alone against the reference, on the vertices it takes. */
static void check_light_kernels(const tbni_mesh *m, const float *tan, const tbni_light *light, const float *ref,
                                size_t n)
{
    float *out = (float *)malloc(3 * n * sizeof(float));
    size_t done, i;
    (void)done;
    (void)i;
    (void)m;
    (void)tan;
    (void)light;
    (void)ref;
    ck_assert_ptr_nonnull(out);
#if defined(TBNI_SSE2)
    done = tbni_light_to_tangent_sse2(m, tan, light, out, 0, n);
    ck_assert_uint_eq(done, n - n % 4);
    for (i = 0; i < 3 * done; i++)
        ASSERT_NEAR(out[i], ref[i], 4e-6);
#endif
#if defined(TBNI_AVX2)
    done = tbni_light_to_tangent_avx2(m, tan, light, out, 0, n);
    if (tbni_have_avx2())
        ck_assert_uint_eq(done, n - n % 8);
    for (i = 0; i < 3 * done; i++)
        ASSERT_NEAR(out[i], ref[i], 4e-6);
#endif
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
        tbni_light_to_tangent_fast(&m, tan, &lights[which], fast, 0, N);
        tbni_light_to_tangent_scalar(&m, tan, &lights[which], ref, 0, N);
        for (i = 0; i < 3 * N; i++)
            ASSERT_NEAR(fast[i], ref[i], 4e-6);
        for (i = 0; i < N; i++)
            ASSERT_NEAR(len3(ref + 3 * i), 1, 1e-6);
        tbni_light_to_tangent_float(&m, tan, &lights[which], fast, 0, N);
        for (i = 0; i < 3 * N; i++)
            ASSERT_NEAR(fast[i], ref[i], 4e-6);
        check_light_kernels(&m, tan, &lights[which], ref, N);
        /* A sub-range writes only its own vertices. */
        memset(fast, 0, sizeof fast);
        tbni_light_to_tangent_fast(&m, tan, &lights[which], fast, 5, 17);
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

/* ---- Displacement and sampling ---- */

START_TEST(displace_by_hand)
{
    const float p[3] = { 1, 2, 3 }, n[3] = { 0, 0, 2 }, n2[3] = { 3, 0, 4 };
    float out[3];
    tbn_displace(p, n, 0.75f, 2, 0.5f, out);   /* 2 (0.75 - 0.5) = 0.5 along z */
    ASSERT_VEC3_NEAR(out, 1, 2, 3.5, 0);
    tbn_displace(p, n2, 0, 5, 0.5f, out);      /* -2.5 along (0.6, 0, 0.8) */
    ASSERT_VEC3_NEAR(out, -0.5, 2, 1, 1e-6);
    tbn_displace(p, n, 0.5f, 100, 0.5f, out);  /* at the midlevel: stays */
    ASSERT_VEC3_NEAR(out, 1, 2, 3, 0);
}
END_TEST

/* A 4 x 2 R32F map with distinct texels:
 *   row 0: 0 1 2 3
 *   row 1: 4 5 6 7 */
static float grid[8] = { 0, 1, 2, 3, 4, 5, 6, 7 };
static tbn_image grid_image(void)
{
    tbn_image im = { grid, 4, 2, 0, TBN_FORMAT_R32F };
    return im;
}

START_TEST(bilinear_centres_and_midpoints)
{
    tbn_image im = grid_image();
    int i, j;
    for (j = 0; j < 2; j++)
        for (i = 0; i < 4; i++)
            ASSERT_NEAR(tbn_sample_bilinear(&im, (i + 0.5f) / 4, (j + 0.5f) / 2, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP),
                        4 * j + i, 0);
    /* Between centres 1 and 2 on row 0 (u = 0.5): 1.5; between rows at u of
     * texel 1: (1 + 5)/2; the middle of the map: (1 + 2 + 5 + 6)/4 = 3.5. */
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0.5f, 0.25f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 1.5, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0.375f, 0.5f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 3, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0.5f, 0.5f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 3.5, 1e-6);
    /* A quarter of the way from centre 0 to centre 1 (x = 0.25 texel): 0.25. */
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0.1875f, 0.25f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 0.25, 1e-6);
}
END_TEST

START_TEST(bilinear_wraps)
{
    tbn_image im = grid_image();
    /* u = 0 is half a texel left of centre 0: taps -1 and 0, weight 1/2 each.
     *   clamp: -1 -> 0, (0 + 0)/2 = 0; repeat: -1 -> 3, (3 + 0)/2 = 1.5;
     *   mirror: -1 -> 0, 0. */
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0, 0.25f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 0, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0, 0.25f, TBN_WRAP_REPEAT, TBN_WRAP_CLAMP), 1.5, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0, 0.25f, TBN_WRAP_MIRROR, TBN_WRAP_CLAMP), 0, 1e-6);
    /* u = 1.125: x = 4.0, taps 4 and 5 with weight 0 for 5.
     *   clamp: 3; repeat: 4 -> 0; mirror: 4 -> 3. */
    ASSERT_NEAR(tbn_sample_bilinear(&im, 1.125f, 0.25f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 3, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 1.125f, 0.25f, TBN_WRAP_REPEAT, TBN_WRAP_CLAMP), 0, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 1.125f, 0.25f, TBN_WRAP_MIRROR, TBN_WRAP_CLAMP), 3, 1e-6);
    /* u = 1.375: x = 5, tap 5: clamp 3, repeat 5 -> 1, mirror 5 -> 2. */
    ASSERT_NEAR(tbn_sample_bilinear(&im, 1.375f, 0.25f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 3, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 1.375f, 0.25f, TBN_WRAP_REPEAT, TBN_WRAP_CLAMP), 1, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 1.375f, 0.25f, TBN_WRAP_MIRROR, TBN_WRAP_CLAMP), 2, 1e-6);
    /* u = -0.125: x = -1, tap -1 -> clamp 0, repeat 3, mirror 0; u = -0.375:
     * x = -2, tap -2 -> clamp 0, repeat 2, mirror 1. */
    ASSERT_NEAR(tbn_sample_bilinear(&im, -0.125f, 0.25f, TBN_WRAP_REPEAT, TBN_WRAP_CLAMP), 3, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, -0.375f, 0.25f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 0, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, -0.375f, 0.25f, TBN_WRAP_REPEAT, TBN_WRAP_CLAMP), 2, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, -0.375f, 0.25f, TBN_WRAP_MIRROR, TBN_WRAP_CLAMP), 1, 1e-6);
    /* v = 0 at u of texel 2: rows -1 and 0, half each. clamp: 2; repeat: row
     * -1 -> 1, (6 + 2)/2 = 4; mirror: 2. v = 1: rows 1 and 2: clamp 6, repeat
     * (6 + 2)/2 = 4, mirror 6. */
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0.625f, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 2, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0.625f, 0, TBN_WRAP_CLAMP, TBN_WRAP_REPEAT), 4, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0.625f, 0, TBN_WRAP_CLAMP, TBN_WRAP_MIRROR), 2, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0.625f, 1, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 6, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0.625f, 1, TBN_WRAP_CLAMP, TBN_WRAP_REPEAT), 4, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0.625f, 1, TBN_WRAP_CLAMP, TBN_WRAP_MIRROR), 6, 1e-6);
    /* The corner (0, 0) under repeat on both axes: texels (3, 1), (0, 1), (3, 0),
     * (0, 0) a quarter each: (7 + 4 + 3 + 0)/4 = 3.5. */
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0, 0, TBN_WRAP_REPEAT, TBN_WRAP_REPEAT), 3.5, 1e-6);
}
END_TEST

START_TEST(bilinear_integer_formats)
{
    /* 2 x 1 maps holding 0.2 and 0.6 of full scale: 51/255, 153/255 and
     * 13107/65535, 39321/65535. Midpoint 0.4. A row stride with padding. */
    unsigned char r8[2 * 5] = { 51, 153, 9, 9, 9, 153, 51, 9, 9, 9 };
    uint16_t r16[2] = { 13107, 39321 };
    tbn_image a = { r8, 2, 2, 5, TBN_FORMAT_R8 };
    tbn_image b = { r16, 2, 1, 0, TBN_FORMAT_R16 };
    ASSERT_NEAR(tbn_sample_bilinear(&a, 0.25f, 0.25f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 0.2, 1e-7);
    ASSERT_NEAR(tbn_sample_bilinear(&a, 0.75f, 0.25f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 0.6, 1e-7);
    ASSERT_NEAR(tbn_sample_bilinear(&a, 0.5f, 0.25f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 0.4, 1e-7);
    ASSERT_NEAR(tbn_sample_bilinear(&a, 0.25f, 0.75f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 0.6, 1e-7);
    ASSERT_NEAR(tbn_sample_bilinear(&a, 0.5f, 0.5f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 0.4, 1e-7);
    ASSERT_NEAR(tbn_sample_bilinear(&b, 0.25f, 0.5f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 0.2, 1e-7);
    ASSERT_NEAR(tbn_sample_bilinear(&b, 0.75f, 0.5f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 0.6, 1e-7);
    ASSERT_NEAR(tbn_sample_bilinear(&b, 0.5f, 0.9f, TBN_WRAP_CLAMP, TBN_WRAP_REPEAT), 0.4, 1e-7);
    ASSERT_NEAR(tbn_sample_bilinear(&b, 0, 0.5f, TBN_WRAP_REPEAT, TBN_WRAP_CLAMP), 0.4, 1e-7);
}
END_TEST

START_TEST(displaced_sphere_is_a_sphere)
{
    /* Radius 2, normals 2 P^ (not unit), constant maps: the result is a sphere
     * of radius 2 + scale (h - midlevel). */
    static float pos[3 * SPHERE_N], nrm[3 * SPHERE_N], uv[2 * SPHERE_N], out[3 * SPHERE_N];
    unsigned char r8[9];
    uint16_t r16[6];
    float r32[4] = { -0.25f, -0.25f, -0.25f, -0.25f };
    tbn_image maps[3] = { { r8, 3, 3, 0, TBN_FORMAT_R8 }, { r16, 3, 2, 0, TBN_FORMAT_R16 },
                          { r32, 2, 2, 0, TBN_FORMAT_R32F } };
    const double expect_h[3] = { 1.0, 0.2, -0.25 };
    const float scales[2] = { 0.5f, -1.5f }, mids[2] = { 0.5f, 0 };
    tbn_mesh mesh = { pos, 0, nrm, 0, uv, 0, SPHERE_N, NULL, 0 };
    int m, s, k;
    memset(r8, 255, sizeof r8);
    for (k = 0; k < 6; k++)
        r16[k] = 13107;
    sphere(2.0, pos, nrm, NULL, uv, NULL);
    for (m = 0; m < 3; m++) {
        for (s = 0; s < 2; s++) {
            double r = 2 + (double)scales[s] * (expect_h[m] - (double)mids[s]);
            ASSERT_STATUS(tbn_displace_mesh(&mesh, &maps[m], scales[s], mids[s], TBN_WRAP_REPEAT, TBN_WRAP_CLAMP,
                                            out), TBN_OK);
            for (k = 0; k < SPHERE_N; k++) {
                ASSERT_NEAR(len3(out + 3 * k), r, 2e-6);
                /* Still on the ray through the vertex. */
                ASSERT_NEAR(dot3(out + 3 * k, pos + 3 * k), r * 2, 1e-5);
            }
        }
    }
}
END_TEST

START_TEST(displace_mesh_samples_at_uv)
{
    /* Each vertex moves by its own bilinear sample: compare with the single-point
     * functions, in place too. */
    enum { N = 200 };
    static float pos[3 * N], nrm[3 * N], uv[2 * N], out[3 * N];
    tbn_image im = grid_image();
    tbn_mesh mesh = { pos, 0, nrm, 0, uv, 0, N, NULL, 0 };
    uint64_t rng = 3;
    int i, k;
    for (i = 0; i < N; i++) {
        for (k = 0; k < 3; k++) {
            pos[3 * i + k] = (float)(test_rand_unit(&rng) - 0.5);
            nrm[3 * i + k] = (float)(test_rand_unit(&rng) - 0.5);
        }
        uv[2 * i] = (float)(3 * test_rand_unit(&rng) - 1);
        uv[2 * i + 1] = (float)(3 * test_rand_unit(&rng) - 1);
    }
    ASSERT_STATUS(tbn_displace_mesh(&mesh, &im, 0.1f, 2, TBN_WRAP_MIRROR, TBN_WRAP_REPEAT, out), TBN_OK);
    for (i = 0; i < N; i++) {
        float h = tbn_sample_bilinear(&im, uv[2 * i], uv[2 * i + 1], TBN_WRAP_MIRROR, TBN_WRAP_REPEAT), e[3];
        tbn_displace(pos + 3 * i, nrm + 3 * i, h, 0.1f, 2, e);
        ASSERT_VEC3_NEAR(out + 3 * i, e[0], e[1], e[2], 1e-6);
    }
    ASSERT_STATUS(tbn_displace_mesh(&mesh, &im, 0.1f, 2, TBN_WRAP_MIRROR, TBN_WRAP_REPEAT, pos), TBN_OK);
    for (i = 0; i < 3 * N; i++)
        ck_assert(pos[i] == out[i]);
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
    tbni_light_to_tangent_scalar(&m, tan, &resolved, ref, 0, N);
    for (i = 0; i < 3 * N; i++)
        ASSERT_NEAR(out[i], ref[i], 4e-6);
    check_light_kernels(&m, tan, &resolved, ref, N);
}
END_TEST

/* The float spacing at |x|. */
static double ulp(double x)
{
    int e;
    frexp(fabs(x) > 1e-30 ? x : 1e-30, &e);
    return ldexp(1.0, e - 24);
}

static const tbn_format map_formats[3] = { TBN_FORMAT_R8, TBN_FORMAT_R16, TBN_FORMAT_R32F };
static const uint32_t map_widths[3] = { 4, 37, 256 };

START_TEST(displace_kernel_matches_scalar)
{
    /* Every format, wrap pair and a few map widths (4: the R8 window at its
     * narrowest), UVs in [-1, 2] so that many lanes wrap, packed and
     * interleaved vertices, non-unit and some zero normals. The dispatched
     * path (the AVX2 kernel where the CPU has it) against the scalar
     * reference, within the bound of frame_internal.h. */
    enum { N = 517 };
    struct vertex { float p[3]; float n[3]; float uv[2]; };
    static struct vertex iv[N];
    static float pos[3 * N], nrm[3 * N], uv[2 * N], fast[3 * N], ref[3 * N];
    static unsigned char pixels[256 * 9 * 4 + 64];
    uint64_t rng = (uint64_t)_i + 1;
    tbn_format format = map_formats[_i % 3];
    uint32_t width = map_widths[(_i / 3) % 3], height = 9;
    tbn_wrap wu = (tbn_wrap)((_i / 9) % 3), wv = (tbn_wrap)((_i / 27) % 3);
    size_t bpp = format == TBN_FORMAT_R8 ? 1 : format == TBN_FORMAT_R16 ? 2 : 4, row = width * bpp + 3, j;
    tbn_image im = { pixels, width, height, row, format };
    tbni_height_map map;
    tbni_mesh m;
    double max_tap = 1.0, scale = 0.75;
    int i, k, layout;
    for (j = 0; j < height; j++) {
        size_t x;
        for (x = 0; x < width; x++) {
            unsigned char *t = pixels + j * row + x * bpp;
            if (format == TBN_FORMAT_R8) {
                *t = (unsigned char)(test_rand_next(&rng) >> 56);
            } else if (format == TBN_FORMAT_R16) {
                uint16_t c = (uint16_t)(test_rand_next(&rng) >> 48);
                memcpy(t, &c, 2);
            } else {
                float f = (float)(8 * test_rand_unit(&rng) - 4);
                memcpy(t, &f, 4);
            }
        }
    }
    if (format == TBN_FORMAT_R32F)
        max_tap = 4;
    for (i = 0; i < N; i++) {
        for (k = 0; k < 3; k++) {
            pos[3 * i + k] = (float)(10 * test_rand_unit(&rng) - 5);
            nrm[3 * i + k] = (float)(3 * test_rand_unit(&rng) - 1.5);
        }
        if (i % 29 == 0)
            set3(nrm + 3 * i, 0, 0, 0);
        uv[2 * i] = (float)(3 * test_rand_unit(&rng) - 1);
        uv[2 * i + 1] = (float)(3 * test_rand_unit(&rng) - 1);
        memcpy(iv[i].p, pos + 3 * i, sizeof iv[i].p);
        memcpy(iv[i].n, nrm + 3 * i, sizeof iv[i].n);
        memcpy(iv[i].uv, uv + 2 * i, sizeof iv[i].uv);
    }
    ASSERT_STATUS(tbni_height_map_check(&im, wu, wv, &map), TBN_OK);
    for (layout = 0; layout < 2; layout++) {
        tbn_mesh packed = { pos, 0, nrm, 0, uv, 0, N, NULL, 0 };
        tbn_mesh inter = { iv[0].p, sizeof iv[0], iv[0].n, sizeof iv[0], iv[0].uv, sizeof iv[0], N, NULL, 0 };
        ASSERT_STATUS(tbni_mesh_check_vertices(layout ? &inter : &packed,
                                               TBNI_NEED_POSITIONS | TBNI_NEED_NORMALS | TBNI_NEED_TEXCOORDS, &m),
                      TBN_OK);
        tbni_displace_mesh_fast(&m, &map, (float)scale, 0.5f, fast, 0, N);
        tbni_displace_mesh_scalar(&m, &map, (float)scale, 0.5f, ref, 0, N);
        if (layout == 0) {
            /* In place, with fallback lanes among the kernel's: the same result. */
            static float again[3 * N];
            memcpy(again, pos, sizeof again);
            packed.positions = again;
            ASSERT_STATUS(tbni_mesh_check_vertices(&packed, TBNI_NEED_POSITIONS | TBNI_NEED_NORMALS |
                                                   TBNI_NEED_TEXCOORDS, &m), TBN_OK);
            tbni_displace_mesh_fast(&m, &map, (float)scale, 0.5f, again, 0, N);
            for (i = 0; i < 3 * N; i++)
                ck_assert(again[i] == fast[i]);
        }
        for (i = 0; i < N; i++) {
            double offset = scale * (max_tap + 0.5);
            for (k = 0; k < 3; k++)
                ASSERT_NEAR(fast[3 * i + k], ref[3 * i + k],
                            4 * ulp(max_tap) * scale + 2 * ulp(fabs((double)pos[3 * i + k]) + offset));
        }
    }
}
END_TEST

START_TEST(displace_thin_maps_stay_in_bounds)
{
    /* Maps one texel wide or high, in buffers of exactly their size (so a
     * read past them shows under valgrind or ASan): enough vertices for the
     * kernel, compared with the scalar reference. */
    enum { N = 40 };
    static const uint32_t sizes[4][2] = { { 1, 1 }, { 5, 1 }, { 1, 6 }, { 3, 2 } };
    static float pos[3 * N], nrm[3 * N], uv[2 * N], fast[3 * N], ref[3 * N];
    tbn_mesh mesh = { pos, 0, nrm, 0, uv, 0, N, NULL, 0 };
    uint64_t rng = 77;
    int i, f, z, k;
    for (i = 0; i < N; i++) {
        set3(pos + 3 * i, i, 0, 0);
        set3(nrm + 3 * i, 0, 0, 1);
        uv[2 * i] = (float)test_rand_unit(&rng);
        uv[2 * i + 1] = (float)test_rand_unit(&rng);
    }
    for (f = 0; f < 3; f++) {
        for (z = 0; z < 4; z++) {
            size_t bpp = f == 0 ? 1 : f == 1 ? 2 : 4, bytes = sizes[z][0] * sizes[z][1] * bpp;
            unsigned char *px = (unsigned char *)malloc(bytes);
            tbn_image im = { px, sizes[z][0], sizes[z][1], 0, map_formats[f] };
            tbni_height_map map;
            tbni_mesh m;
            for (k = 0; k < (int)bytes; k++)
                px[k] = (unsigned char)(f == 2 ? (k % 4 == 3 ? 0x3f : 0) : 17 * k + 1);  /* R32F: 0.5 .. 0.75 */
            ASSERT_STATUS(tbni_height_map_check(&im, TBN_WRAP_REPEAT, TBN_WRAP_MIRROR, &map), TBN_OK);
            ASSERT_STATUS(tbni_mesh_check_vertices(&mesh, TBNI_NEED_POSITIONS | TBNI_NEED_NORMALS |
                                                   TBNI_NEED_TEXCOORDS, &m), TBN_OK);
            ASSERT_STATUS(tbn_displace_mesh(&mesh, &im, 1, 0, TBN_WRAP_REPEAT, TBN_WRAP_MIRROR, fast), TBN_OK);
            tbni_displace_mesh_scalar(&m, &map, 1, 0, ref, 0, N);
            for (k = 0; k < 3 * N; k++)
                ASSERT_NEAR(fast[k], ref[k], 1e-6);
            free(px);
        }
    }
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

START_TEST(displace_non_finite_and_zero)
{
    const float p[3] = { 1, 2, 3 }, n[3] = { 0, 0, 1 }, zero[3] = { 0, 0, 0 }, nan3[3] = { 0, NAN, 1 };
    const float pnan[3] = { NAN, 2, 3 };
    float out[3];
    tbn_displace(p, zero, 1, 1, 0, out);
    ASSERT_VEC3_NEAR(out, 1, 2, 3, 0);
    tbn_displace(p, nan3, 1, 1, 0, out);
    ASSERT_VEC3_NEAR(out, 1, 2, 3, 0);
    tbn_displace(p, n, NAN, 1, 0, out);
    ASSERT_VEC3_NEAR(out, 1, 2, 3, 0);
    tbn_displace(p, n, 1, INFINITY, 0, out);
    ASSERT_VEC3_NEAR(out, 1, 2, 3, 0);
    tbn_displace(p, n, 1, 1, -INFINITY, out);
    ASSERT_VEC3_NEAR(out, 1, 2, 3, 0);
    tbn_displace(p, n, 3e38f, 3e38f, 0, out);   /* finite in double, Inf in float */
    ck_assert(out[0] == 1 && out[1] == 2 && out[2] == INFINITY);
    tbn_displace(pnan, n, 1, 1, 0, out);
    ck_assert(isnan(out[0]) && out[1] == 2 && out[2] == 4);
}
END_TEST

START_TEST(bilinear_invalid_and_non_finite)
{
    tbn_image im = grid_image();
    tbn_image bad;
    /* 3 x 1 map for the +-Inf cases: 2^40 mod 3 = 1 and -2^40 mod 3 = 2; under
     * mirror (period 6) 2^40 mod 6 = 4 -> 6 - 1 - 4 = 1 and -2^40 -> 2 -> 2. */
    float three[3] = { 10, 20, 30 };
    tbn_image t3 = { three, 3, 1, 0, TBN_FORMAT_R32F };
    unsigned char rg[8] = { 1, 2, 3, 4, 5, 6, 7, 8 };
    ck_assert(tbn_sample_bilinear(NULL, 0.5f, 0.5f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP) == 0.0f);
    bad = im; bad.pixels = NULL;
    ck_assert(tbn_sample_bilinear(&bad, 0.5f, 0.5f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP) == 0.0f);
    bad = im; bad.width = 0;
    ck_assert(tbn_sample_bilinear(&bad, 0.5f, 0.5f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP) == 0.0f);
    bad = im; bad.row_stride = 8;  /* less than a row of 16 bytes */
    ck_assert(tbn_sample_bilinear(&bad, 0.5f, 0.5f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP) == 0.0f);
    bad.pixels = rg; bad.width = 2; bad.height = 2; bad.row_stride = 0; bad.format = TBN_FORMAT_RG8;
    ck_assert(tbn_sample_bilinear(&bad, 0.5f, 0.5f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP) == 0.0f);
    bad.format = (tbn_format)99;
    ck_assert(tbn_sample_bilinear(&bad, 0.5f, 0.5f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP) == 0.0f);
    ck_assert(tbn_sample_bilinear(&im, 0.5f, 0.5f, (tbn_wrap)3, TBN_WRAP_CLAMP) == 0.0f);
    ck_assert(tbn_sample_bilinear(&im, 0.5f, 0.5f, TBN_WRAP_CLAMP, (tbn_wrap)-1) == 0.0f);
    /* NaN coordinates are 0: (0, 0) under clamp is texel 0, under repeat 3.5. */
    ASSERT_NEAR(tbn_sample_bilinear(&im, NAN, 0.25f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 0, 0);
    ASSERT_NEAR(tbn_sample_bilinear(&im, NAN, NAN, TBN_WRAP_REPEAT, TBN_WRAP_REPEAT), 3.5, 1e-6);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 0.375f, NAN, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 1, 0);
    /* +-Inf and huge values: edges under clamp. */
    ASSERT_NEAR(tbn_sample_bilinear(&im, INFINITY, 0.25f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 3, 0);
    ASSERT_NEAR(tbn_sample_bilinear(&im, -INFINITY, 0.25f, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 0, 0);
    ASSERT_NEAR(tbn_sample_bilinear(&im, 1e30f, INFINITY, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 7, 0);
    ASSERT_NEAR(tbn_sample_bilinear(&im, -FLT_MAX, -INFINITY, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP), 0, 0);
    ASSERT_NEAR(tbn_sample_bilinear(&t3, INFINITY, 0.5f, TBN_WRAP_REPEAT, TBN_WRAP_CLAMP), 20, 0);
    ASSERT_NEAR(tbn_sample_bilinear(&t3, -INFINITY, 0.5f, TBN_WRAP_REPEAT, TBN_WRAP_CLAMP), 30, 0);
    ASSERT_NEAR(tbn_sample_bilinear(&t3, INFINITY, 0.5f, TBN_WRAP_MIRROR, TBN_WRAP_CLAMP), 20, 0);
    ASSERT_NEAR(tbn_sample_bilinear(&t3, -INFINITY, 0.5f, TBN_WRAP_MIRROR, TBN_WRAP_CLAMP), 30, 0);
    ck_assert(isfinite(tbn_sample_bilinear(&t3, 1e30f, -1e30f, TBN_WRAP_MIRROR, TBN_WRAP_REPEAT)));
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

START_TEST(displace_mesh_validation)
{
    const float pos[6] = { 0, 0, 0, 1, 0, 0 }, nrm[6] = { 0, 0, 1, 0, 0, 1 }, uv[4] = { 0, 0, 1, 1 };
    const uint32_t bogus[1] = { 1000 };
    tbn_mesh mesh = { pos, 0, nrm, 0, uv, 0, 2, NULL, 0 }, bad;
    tbn_image im = grid_image(), badim;
    unsigned char rg[8] = { 0 };
    unsigned char *out = guard_alloc(6 * sizeof(float));
    float *o = (float *)out;
    ASSERT_STATUS(tbn_displace_mesh(NULL, &im, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, o), TBN_E_NULL);
    ASSERT_STATUS(tbn_displace_mesh(&mesh, NULL, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, o), TBN_E_NULL);
    ASSERT_STATUS(tbn_displace_mesh(&mesh, &im, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, NULL), TBN_E_NULL);
    bad = mesh; bad.positions = NULL;
    ASSERT_STATUS(tbn_displace_mesh(&bad, &im, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, o), TBN_E_NULL);
    bad = mesh; bad.normals = NULL;
    ASSERT_STATUS(tbn_displace_mesh(&bad, &im, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, o), TBN_E_NULL);
    bad = mesh; bad.texcoords = NULL;
    ASSERT_STATUS(tbn_displace_mesh(&bad, &im, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, o), TBN_E_NULL);
    bad = mesh; bad.texcoords_stride = 4;
    ASSERT_STATUS(tbn_displace_mesh(&bad, &im, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, o), TBN_E_RANGE);
    badim = im; badim.pixels = NULL;
    ASSERT_STATUS(tbn_displace_mesh(&mesh, &badim, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, o), TBN_E_NULL);
    badim = im; badim.height = 0;
    ASSERT_STATUS(tbn_displace_mesh(&mesh, &badim, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, o), TBN_E_RANGE);
    badim.pixels = rg; badim.width = 2; badim.height = 2; badim.format = TBN_FORMAT_RG8;
    ASSERT_STATUS(tbn_displace_mesh(&mesh, &badim, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, o), TBN_E_FORMAT);
    badim.format = (tbn_format)42;
    ASSERT_STATUS(tbn_displace_mesh(&mesh, &badim, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, o), TBN_E_FORMAT);
    ASSERT_STATUS(tbn_displace_mesh(&mesh, &im, 1, 0, (tbn_wrap)3, TBN_WRAP_CLAMP, o), TBN_E_RANGE);
    ASSERT_STATUS(tbn_displace_mesh(&mesh, &im, 1, 0, TBN_WRAP_CLAMP, (tbn_wrap)7, o), TBN_E_RANGE);
    ASSERT_STATUS(tbn_displace_mesh(&mesh, &im, NAN, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, o), TBN_E_RANGE);
    ASSERT_STATUS(tbn_displace_mesh(&mesh, &im, 1, INFINITY, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, o), TBN_E_RANGE);
    ck_assert(guard_untouched(out, 6 * sizeof(float)));
    /* Indices are ignored, even invalid ones, and any vertex count works. */
    bad = mesh; bad.indices = bogus; bad.index_count = 1;
    ASSERT_STATUS(tbn_displace_mesh(&bad, &im, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, o), TBN_OK);
    ASSERT_VEC3_NEAR(o, 0, 0, 0, 0);       /* texel 0 holds 0 */
    ASSERT_VEC3_NEAR(o + 3, 1, 0, 7, 0);   /* (1, 1) clamps to texel 7 */
    ck_assert(guard_intact(out, 6 * sizeof(float)));
    guard_free(out);
}
END_TEST

START_TEST(displace_mesh_nan_vertices)
{
    /* A NaN texel, a zero normal and a NaN UV: the first two stay, the NaN UV
     * reads (0, 0). */
    float map[2] = { NAN, 1 };
    tbn_image im = { map, 2, 1, 0, TBN_FORMAT_R32F };
    const float pos[9] = { 1, 1, 1, 2, 2, 2, 3, 3, 3 }, nrm[9] = { 0, 0, 1, 0, 0, 0, 0, 0, 1 };
    const float uv[6] = { 0.25f, 0.5f, 0.75f, 0.5f, NAN, 0.5f };
    tbn_mesh mesh = { pos, 0, nrm, 0, uv, 0, 3, NULL, 0 };
    float out[9];
    ASSERT_STATUS(tbn_displace_mesh(&mesh, &im, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, out), TBN_OK);
    ASSERT_VEC3_NEAR(out, 1, 1, 1, 0);
    ASSERT_VEC3_NEAR(out + 3, 2, 2, 2, 0);
    /* u = 0 under clamp: texel 0 (NaN): stays too. With a finite texel 0 it moves. */
    ASSERT_VEC3_NEAR(out + 6, 3, 3, 3, 0);
    map[0] = 0.5f;
    ASSERT_STATUS(tbn_displace_mesh(&mesh, &im, 1, 0, TBN_WRAP_CLAMP, TBN_WRAP_CLAMP, out), TBN_OK);
    ASSERT_VEC3_NEAR(out, 1, 1, 1.5, 0);
    ASSERT_VEC3_NEAR(out + 6, 3, 3, 3.5, 0);
}
END_TEST

/* Each light and displacement path alone (scalar reference, float path, SSE2
 * and AVX2 kernels, the dispatched one) with its arrays at byte offsets 1, 2
 * and 3 gives the bits it gives on aligned arrays; under UBSan this proves
 * that no path dereferences a misaligned pointer, including the kernels this
 * CPU would not dispatch to. */
typedef void (*light_path)(const tbni_mesh *, const float *, const tbni_light *, float *, size_t, size_t);

#if defined(TBNI_SSE2)
static void light_sse2_then_float(const tbni_mesh *m, const float *t, const tbni_light *l, float *out, size_t b,
                                  size_t e)
{
    tbni_light_to_tangent_float(m, t, l, out, tbni_light_to_tangent_sse2(m, t, l, out, b, e), e);
}
#endif
#if defined(TBNI_AVX2)
static void light_avx2_then_float(const tbni_mesh *m, const float *t, const tbni_light *l, float *out, size_t b,
                                  size_t e)
{
    tbni_light_to_tangent_float(m, t, l, out, tbni_light_to_tangent_avx2(m, t, l, out, b, e), e);
}
#endif

static const light_path light_paths[] = {
    tbni_light_to_tangent_scalar, tbni_light_to_tangent_float, tbni_light_to_tangent_fast,
#if defined(TBNI_SSE2)
    light_sse2_then_float,
#endif
#if defined(TBNI_AVX2)
    light_avx2_then_float,
#endif
};

enum { UNALIGNED_N = 203 };

/* The vertex arrays at byte offset off (0: aligned), and the mesh on them. */
typedef struct shifted_vertices {
    unsigned char block[4][4 * UNALIGNED_N * sizeof(float) + 4];
    float *pos, *nrm, *tan, *uv;
    tbni_mesh m;
} shifted_vertices;

static void shifted_build(shifted_vertices *s, int off, uint64_t seed)
{
    tbn_mesh mesh;
    int i, k;
    s->pos = (float *)(void *)(s->block[0] + off);
    s->nrm = (float *)(void *)(s->block[1] + off);
    s->tan = (float *)(void *)(s->block[2] + off);
    s->uv = (float *)(void *)(s->block[3] + off);
    for (i = 0; i < UNALIGNED_N; i++) {
        float p[3], n[3], t[4], uv[2];
        for (k = 0; k < 3; k++) {
            p[k] = (float)(2 * test_rand_unit(&seed) - 1);
            n[k] = (float)(test_rand_unit(&seed) - 0.5);
            t[k] = (float)(test_rand_unit(&seed) - 0.5);
        }
        t[3] = (i & 1) ? 1.0f : -1.0f;
        uv[0] = (float)(3 * test_rand_unit(&seed) - 1);
        uv[1] = (float)(3 * test_rand_unit(&seed) - 1);
        memcpy((unsigned char *)s->pos + 12 * i, p, sizeof p);
        memcpy((unsigned char *)s->nrm + 12 * i, n, sizeof n);
        memcpy((unsigned char *)s->tan + 16 * i, t, sizeof t);
        memcpy((unsigned char *)s->uv + 8 * i, uv, sizeof uv);
    }
    memset(&mesh, 0, sizeof mesh);
    mesh.positions = s->pos;
    mesh.normals = s->nrm;
    mesh.texcoords = s->uv;
    mesh.vertex_count = UNALIGNED_N;
    ASSERT_STATUS(tbni_mesh_check_vertices(&mesh, TBNI_NEED_POSITIONS | TBNI_NEED_NORMALS | TBNI_NEED_TEXCOORDS,
                                           &s->m),
                  TBN_OK);
}

START_TEST(paths_take_unaligned_arrays)
{
    static shifted_vertices aligned, shifted;
    static unsigned char out_block[2][3 * UNALIGNED_N * sizeof(float) + 4], pixels[2][16 * 16 * 4 + 4];
    const tbni_light lights[2] = { { { 1.5f, -0.5f, 2 }, true }, { { 0.6f, 0, 0.8f }, false } };
    float *want = (float *)(void *)out_block[0];
    uint64_t rng = 5;
    size_t p, i;
    int off, which, f, fast;
    shifted_build(&aligned, 0, 5);
    for (i = 0; i < sizeof pixels[0]; i++)
        pixels[0][i] = (unsigned char)(test_rand_next(&rng) >> 56);
    for (off = 1; off <= 3; off++) {
        float *out = (float *)(void *)(out_block[1] + off);
        shifted_build(&shifted, off, 5);
        memcpy(pixels[1] + off, pixels[0], sizeof pixels[0] - 4);
        for (which = 0; which < 2; which++)
            for (p = 0; p < sizeof light_paths / sizeof light_paths[0]; p++) {
                light_paths[p](&aligned.m, aligned.tan, &lights[which], want, 0, UNALIGNED_N);
                light_paths[p](&shifted.m, shifted.tan, &lights[which], out, 0, UNALIGNED_N);
                ck_assert_msg(memcmp(out, want, 3 * UNALIGNED_N * sizeof(float)) == 0,
                              "light path %u, light %d, offset %d", (unsigned)p, which, off);
            }
        for (f = 0; f < 3; f++)
            for (fast = 0; fast < 2; fast++) {
                static const tbn_format formats[3] = { TBN_FORMAT_R8, TBN_FORMAT_R16, TBN_FORMAT_R32F };
                tbn_image a = { pixels[0], 16, 16, 0, formats[f] }, s = { pixels[1] + off, 16, 16, 0, formats[f] };
                tbni_height_map am, sm;
                a.width = s.width = f == 2 ? 12 : 16;
                ASSERT_STATUS(tbni_height_map_check(&a, TBN_WRAP_REPEAT, TBN_WRAP_MIRROR, &am), TBN_OK);
                ASSERT_STATUS(tbni_height_map_check(&s, TBN_WRAP_REPEAT, TBN_WRAP_MIRROR, &sm), TBN_OK);
                if (fast) {
                    tbni_displace_mesh_fast(&aligned.m, &am, 0.3f, 0.5f, want, 0, UNALIGNED_N);
                    tbni_displace_mesh_fast(&shifted.m, &sm, 0.3f, 0.5f, out, 0, UNALIGNED_N);
                } else {
                    tbni_displace_mesh_scalar(&aligned.m, &am, 0.3f, 0.5f, want, 0, UNALIGNED_N);
                    tbni_displace_mesh_scalar(&shifted.m, &sm, 0.3f, 0.5f, out, 0, UNALIGNED_N);
                }
                ck_assert_msg(memcmp(out, want, 3 * UNALIGNED_N * sizeof(float)) == 0,
                              "displace path %d, format %d, offset %d", fast, f, off);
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
    tcase_add_test(core, displace_by_hand);
    tcase_add_test(core, bilinear_centres_and_midpoints);
    tcase_add_test(core, bilinear_wraps);
    tcase_add_test(core, bilinear_integer_formats);
    tcase_add_test(core, displaced_sphere_is_a_sphere);
    tcase_add_test(core, displace_mesh_samples_at_uv);
    tcase_add_test(core, light_interleaved_matches_reference);
    tcase_add_test(limits, displace_thin_maps_stay_in_bounds);
    tcase_add_loop_test(core, displace_kernel_matches_scalar, 0, 81);
    tcase_add_test(limits, frame_degenerate_fallbacks);
    tcase_add_test(limits, frame_extremes_stay_orthonormal);
    tcase_add_test(limits, transform_non_finite);
    tcase_add_test(limits, bump_non_finite_and_zero);
    tcase_add_test(limits, displace_non_finite_and_zero);
    tcase_add_test(limits, bilinear_invalid_and_non_finite);
    tcase_add_test(limits, light_validation);
    tcase_add_test(limits, light_degenerate_vertices);
    tcase_add_test(limits, displace_mesh_validation);
    tcase_add_test(limits, displace_mesh_nan_vertices);
    suite_add_tcase(s, core);
    suite_add_tcase(s, limits);
    return s;
}

int main(void)
{
    return test_run_suite(frame_suite());
}
