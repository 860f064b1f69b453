/*
 * Tests of the bake (tbn_bake_rows, tbn_bake_rows_with_misses) and the
 * smoothed cage (tbn_average_normals), against answers found without the
 * code under test: a bumpy sphere whose normals and radius are known in
 * closed form, planes, a crease, a rounded cube, and the shaders' formulas
 * written out here.
 */
#include "fixtures.h"
#include "lat_long.h"

#include <float.h>

/* ---- Meshes built here ---- */

typedef mesh_arrays test_mesh;

static tbn_mesh mesh_of(const test_mesh *m)
{
    return mesh_arrays_view(m);
}

static void mesh_alloc(test_mesh *m, size_t nv, size_t ni)
{
    m->nv = nv;
    m->ni = ni;
    m->pos = (float *)calloc(3 * nv, sizeof(float));
    m->nrm = (float *)calloc(3 * nv, sizeof(float));
    m->uv = (float *)calloc(2 * nv, sizeof(float));
    m->idx = (uint32_t *)calloc(ni, sizeof(uint32_t));
    m->tan = NULL;
    ck_assert(m->pos && m->nrm && m->uv && m->idx);
}

static void mesh_release(test_mesh *m)
{
    free(m->pos);
    free(m->nrm);
    free(m->uv);
    free(m->tan);
    free(m->idx);
}

static void mikk(test_mesh *m)
{
    tbn_mesh mesh = mesh_of(m);
    size_t size = tbn_mikk_scratch_size(&mesh);
    void *scratch = malloc(size);
    m->tan = (float *)malloc(4 * m->ni * sizeof(float));
    ck_assert(scratch && m->tan);
    ASSERT_STATUS(tbn_mikk_tangents(&mesh, m->tan, scratch, size), TBN_OK);
    free(scratch);
}

static tbn_surface surface_of(const test_mesh *m, tbn_pixel_frame pf)
{
    tbn_surface s;
    memset(&s, 0, sizeof s);
    s.mesh = mesh_of(m);
    s.tangents = m->tan;
    s.tangents_per_corner = 1;
    s.pixel_frame = pf;
    return s;
}

static void *bvh_of(const test_mesh *m)
{
    tbn_mesh mesh = mesh_of(m);
    size_t size = tbn_bvh_size(&mesh);
    void *bvh = malloc(size);
    ck_assert(size > 0 && bvh);
    ASSERT_STATUS(tbn_bvh_build(&mesh, bvh, size), TBN_OK);
    return bvh;
}

static tbn_texel *texels_of(const test_mesh *m, uint32_t w, uint32_t h)
{
    tbn_mesh mesh = mesh_of(m);
    tbn_texel *t = (tbn_texel *)malloc((size_t)w * h * sizeof(tbn_texel));
    ck_assert_ptr_nonnull(t);
    ASSERT_STATUS(tbn_texel_map(&mesh, w, h, 0, h, t), TBN_OK);
    return t;
}

static tbn_image image_new(uint32_t w, uint32_t h, tbn_format f, size_t pixel_bytes)
{
    tbn_image im;
    memset(&im, 0, sizeof im);
    im.width = w;
    im.height = h;
    im.format = f;
    im.pixels = calloc((size_t)w * h, pixel_bytes);
    ck_assert_ptr_nonnull(im.pixels);
    return im;
}

/* The radius function of the bumpy sphere, r(u) = 1 + A f(u) for unit u,
 * f = sin(K x) sin(K y) sin(K z), and the gradient of the implicit
 * F(X) = |X| - r(X / |X|): u - A (grad f - u (u . grad f)) / |X|. */
#define BUMP_A 0.03
#define BUMP_K 5.0

static double bump_r(const double u[3])
{
    return 1.0 + BUMP_A * sin(BUMP_K * u[0]) * sin(BUMP_K * u[1]) * sin(BUMP_K * u[2]);
}

static double bump_f(const double x[3])
{
    double l = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]), u[3];
    int k;
    for (k = 0; k < 3; k++)
        u[k] = x[k] / l;
    return l - bump_r(u);
}

static void bump_normal(const double x[3], double n[3])
{
    double l = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]), u[3], g[3], ug, nl;
    double sx, sy, sz, cx, cy, cz;
    int k;
    for (k = 0; k < 3; k++)
        u[k] = x[k] / l;
    sx = sin(BUMP_K * u[0]);
    sy = sin(BUMP_K * u[1]);
    sz = sin(BUMP_K * u[2]);
    cx = cos(BUMP_K * u[0]);
    cy = cos(BUMP_K * u[1]);
    cz = cos(BUMP_K * u[2]);
    g[0] = BUMP_K * cx * sy * sz;
    g[1] = BUMP_K * sx * cy * sz;
    g[2] = BUMP_K * sx * sy * cz;
    ug = u[0] * g[0] + u[1] * g[1] + u[2] * g[2];
    for (k = 0; k < 3; k++)
        n[k] = u[k] - BUMP_A * (g[k] - u[k] * ug) / l;
    nl = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (k = 0; k < 3; k++)
        n[k] /= nl;
}

/* A latitude-longitude sphere of seg x ring quads (the seam's column
 * doubled, one triangle per quad at the poles); bumpy: radius r(u) and the
 * analytic normals, else the unit sphere. UV (j / seg, i / ring). */
static void lat_long_sphere(test_mesh *m, int seg, int ring, int bumpy)
{
    size_t nv = (size_t)(seg + 1) * (size_t)(ring + 1);
    int i, j;
    mesh_alloc(m, nv, (size_t)seg * (size_t)ring * 6);
    for (i = 0; i <= ring; i++)
        for (j = 0; j <= seg; j++) {
            size_t v = (size_t)i * (size_t)(seg + 1) + (size_t)j;
            double u[3], r = 1.0, n[3];
            lat_long_direction(seg, ring, i, j, u);
            memcpy(n, u, sizeof n);
            if (bumpy) {
                double x[3];
                r = bump_r(u);
                x[0] = r * u[0];
                x[1] = r * u[1];
                x[2] = r * u[2];
                bump_normal(x, n);
            }
            set3(m->pos + 3 * v, r * u[0], r * u[1], r * u[2]);
            set3(m->nrm + 3 * v, n[0], n[1], n[2]);
            m->uv[2 * v] = (float)((double)j / seg);
            m->uv[2 * v + 1] = (float)((double)i / ring);
        }
    m->ni = lat_long_indices(seg, ring, m->idx);
}

/* ---- The shaders, written out ---- */

typedef struct corners3 {
    double p[3][3], n[3][3], t[3][3], w[3];
} corners3;

static void corners_of(const test_mesh *m, uint32_t tri, corners3 *c)
{
    int k, j;
    for (k = 0; k < 3; k++) {
        size_t corner = 3 * (size_t)tri + (size_t)k, v = m->idx[corner];
        for (j = 0; j < 3; j++) {
            c->p[k][j] = (double)m->pos[3 * v + (size_t)j];
            c->n[k][j] = (double)m->nrm[3 * v + (size_t)j];
            c->t[k][j] = (double)m->tan[4 * corner + (size_t)j];
        }
        c->w[k] = (double)m->tan[4 * corner + 3];
    }
}

static void cross(const double a[3], const double b[3], double o[3])
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

static double dotd(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void unit(double v[3])
{
    double l = sqrt(dotd(v, v));
    v[0] /= l;
    v[1] /= l;
    v[2] /= l;
}

/* The pixel shader of each pixel frame: the object-space normal that the
 * tangent-space vector v gives at barycentrics (b1, b2). */
static void shade(const corners3 *c, tbn_pixel_frame pf, double b1, double b2, const double v[3], double out[3])
{
    double w[3] = { 1.0 - b1 - b2, b1, b2 }, n[3] = { 0, 0, 0 }, t[3] = { 0, 0, 0 }, b[3] = { 0, 0, 0 }, s = 0;
    int k, j;
    for (k = 0; k < 3; k++) {
        double bk[3];
        cross(c->n[k], c->t[k], bk);
        for (j = 0; j < 3; j++) {
            n[j] += w[k] * c->n[k][j];
            t[j] += w[k] * c->t[k][j];
            b[j] += w[k] * c->w[k] * bk[j];
        }
        s += w[k] * c->w[k];
    }
    if (pf == TBN_PIXEL_MIKK) {
        cross(n, t, b);
        for (j = 0; j < 3; j++)
            b[j] *= s;
    } else if (pf == TBN_PIXEL_ORTHONORMAL) {
        double d;
        unit(n);
        d = dotd(n, t);
        for (j = 0; j < 3; j++)
            t[j] -= n[j] * d;
        unit(t);
        cross(n, t, b);
        if (s < 0)
            for (j = 0; j < 3; j++)
                b[j] = -b[j];
    }
    for (j = 0; j < 3; j++)
        out[j] = v[0] * t[j] + v[1] * b[j] + v[2] * n[j];
    unit(out);
}

static void interp(const corners3 *c, double b1, double b2, double p[3], double n[3])
{
    double w[3] = { 1.0 - b1 - b2, b1, b2 };
    int k, j;
    for (j = 0; j < 3; j++) {
        p[j] = 0;
        n[j] = 0;
        for (k = 0; k < 3; k++) {
            p[j] += w[k] * c->p[k][j];
            n[j] += w[k] * c->n[k][j];
        }
    }
    unit(n);
}

/* A stored tangent-space texel as a vector, y by the green convention. */
static void read_tangent(const tbn_image *im, size_t i, tbn_green green, double v[3])
{
    if (im->format == TBN_FORMAT_RGB32F) {
        const float *p = (const float *)im->pixels + 3 * i;
        v[0] = (double)p[0];
        v[1] = (double)p[1];
        v[2] = (double)p[2];
    } else {
        const unsigned char *p = (const unsigned char *)im->pixels + 4 * i;
        int k;
        for (k = 0; k < 3; k++)
            v[k] = 2.0 * p[k] / 255.0 - 1.0;
    }
    if (green == TBN_GREEN_UP)
        v[1] = -v[1];
}

static double angle_deg(const double a[3], const double b[3])
{
    double d = dotd(a, b) / sqrt(dotd(a, a) * dotd(b, b));
    return acos(d > 1 ? 1 : d < -1 ? -1 : d) * 180.0 / PI;
}

static int compare_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* The first root from outside of F along P + s N over s in [-rear, front]. */
static int analytic_hit(const double p[3], const double n[3], double front, double rear, double *s_out)
{
    double s = front, step = 1e-3, x[3];
    int k, it;
    for (k = 0; k < 3; k++)
        x[k] = p[k] + s * n[k];
    if (bump_f(x) <= 0)
        return 0;
    for (; s > -rear; s -= step) {
        double lo = s - step, hi = s;
        for (k = 0; k < 3; k++)
            x[k] = p[k] + lo * n[k];
        if (bump_f(x) > 0)
            continue;
        for (it = 0; it < 80; it++) {
            double mid = 0.5 * (lo + hi);
            for (k = 0; k < 3; k++)
                x[k] = p[k] + mid * n[k];
            if (bump_f(x) > 0)
                hi = mid;
            else
                lo = mid;
        }
        *s_out = 0.5 * (lo + hi);
        return 1;
    }
    return 0;
}

/* ---- The bumpy sphere ---- */

enum { SPH_W = 256, SPH_H = 128 };

typedef struct sphere_case {
    test_mesh low, high;
    void *bvh;
    tbn_texel *texels;
    tbn_bake_options opt;
} sphere_case;

static void sphere_case_make(sphere_case *sc)
{
    lat_long_sphere(&sc->low, 32, 16, 0);
    mikk(&sc->low);
    lat_long_sphere(&sc->high, 384, 192, 1);
    sc->bvh = bvh_of(&sc->high);
    sc->texels = texels_of(&sc->low, SPH_W, SPH_H);
    tbn_bake_options_default(&sc->opt);
    sc->opt.max_front = 0.1f;
    sc->opt.max_rear = 0.1f;
}

static void sphere_case_free(sphere_case *sc)
{
    mesh_release(&sc->low);
    mesh_release(&sc->high);
    free(sc->bvh);
    free(sc->texels);
}

/* Bakes the sphere into one tangent-space format and measures the angle of
 * each decoded texel (the shader of pf written out above) from the analytic
 * normal at the analytic hit. */
static void sphere_errors(const sphere_case *sc, tbn_pixel_frame pf, tbn_green green, tbn_format f,
                          double *mean, double *p99, double *worst, size_t *count)
{
    tbn_surface low = surface_of(&sc->low, pf);
    tbn_mesh high = mesh_of(&sc->high);
    tbn_bake_options opt = sc->opt;
    tbn_image tan = image_new(SPH_W, SPH_H, f, f == TBN_FORMAT_RGB32F ? 12 : 4);
    double *err = (double *)malloc((size_t)SPH_W * SPH_H * sizeof(double)), sum = 0;
    size_t i, n = 0, misses = 1;
    opt.green = green;
    ck_assert_ptr_nonnull(err);
    ASSERT_STATUS(tbn_bake_rows(&low, sc->texels, &high, sc->bvh, &opt, &tan, NULL, NULL, 0, SPH_H, &misses),
                  TBN_OK);
    ck_assert_uint_eq(misses, 0);
    for (i = 0; i < (size_t)SPH_W * SPH_H; i++) {
        const tbn_texel *t = &sc->texels[i];
        corners3 c;
        double p[3], nn[3], v[3], got[3], s, x[3], want[3];
        int k;
        if (t->triangle == TBN_NO_TRIANGLE)
            continue;
        corners_of(&sc->low, t->triangle, &c);
        interp(&c, (double)t->b1, (double)t->b2, p, nn);
        ck_assert(analytic_hit(p, nn, (double)opt.max_front, (double)opt.max_rear, &s));
        for (k = 0; k < 3; k++)
            x[k] = p[k] + s * nn[k];
        bump_normal(x, want);
        read_tangent(&tan, i, green, v);
        shade(&c, pf, (double)t->b1, (double)t->b2, v, got);
        err[n++] = angle_deg(got, want);
        sum += err[n - 1];
    }
    qsort(err, n, sizeof *err, compare_double);
    *mean = sum / (double)n;
    *p99 = err[(size_t)(0.99 * (double)(n - 1))];
    *worst = err[n - 1];
    *count = n;
    free(err);
    free(tan.pixels);
}

START_TEST(sphere_tangent_map_is_the_analytic_normal)
{
    sphere_case sc;
    double mean, p99, worst;
    size_t n;
    sphere_case_make(&sc);
    sphere_errors(&sc, TBN_PIXEL_MIKK, TBN_GREEN_UP, TBN_FORMAT_RGB32F, &mean, &p99, &worst, &n);
    printf("bake sphere MikkTSpace RGB32F: %zu texels, mean %.4f deg, p99 %.4f, max %.4f\n", n, mean, p99, worst);
    ck_assert(n > 20000);
    ck_assert_msg(mean <= 0.05, "mean %g deg", mean);
    sphere_errors(&sc, TBN_PIXEL_MIKK, TBN_GREEN_UP, TBN_FORMAT_RGBA8, &mean, &p99, &worst, &n);
    printf("bake sphere MikkTSpace RGBA8: mean %.4f deg, p99 %.4f, max %.4f\n", mean, p99, worst);
    ck_assert_msg(mean <= 0.3 && p99 <= 1.0, "mean %g p99 %g deg", mean, p99);
    sphere_case_free(&sc);
}
END_TEST

/* Every pixel frame and both greens decode to the analytic normal through
 * their own shader. */
START_TEST(sphere_every_frame_and_green)
{
    sphere_case sc;
    int pf, g;
    sphere_case_make(&sc);
    for (pf = TBN_PIXEL_MIKK; pf <= TBN_PIXEL_VERTEX_BITANGENT; pf++)
        for (g = TBN_GREEN_UP; g <= TBN_GREEN_DOWN; g++) {
            double mean, p99, worst;
            size_t n;
            sphere_errors(&sc, (tbn_pixel_frame)pf, (tbn_green)g, TBN_FORMAT_RGB32F, &mean, &p99, &worst, &n);
            ck_assert_msg(mean <= 0.05 && p99 <= 0.2, "frame %d green %d: mean %g p99 %g deg", pf, g, mean, p99);
        }
    sphere_case_free(&sc);
}
END_TEST

/* The displacement is the distance along N^ to the analytic surface, and
 * the object-space map its analytic normal. */
START_TEST(sphere_displacement_and_object_map)
{
    sphere_case sc;
    tbn_surface low;
    tbn_mesh high;
    tbn_image disp, obj;
    size_t i, n = 0, misses = 1;
    double sum = 0, worst = 0, asum = 0;
    sphere_case_make(&sc);
    low = surface_of(&sc.low, TBN_PIXEL_MIKK);
    high = mesh_of(&sc.high);
    disp = image_new(SPH_W, SPH_H, TBN_FORMAT_R32F, 4);
    obj = image_new(SPH_W, SPH_H, TBN_FORMAT_RGB32F, 12);
    ASSERT_STATUS(tbn_bake_rows(&low, sc.texels, &high, sc.bvh, &sc.opt, NULL, &obj, &disp, 0, SPH_H, &misses),
                  TBN_OK);
    ck_assert_uint_eq(misses, 0);
    for (i = 0; i < (size_t)SPH_W * SPH_H; i++) {
        const tbn_texel *t = &sc.texels[i];
        corners3 c;
        double p[3], nn[3], s, x[3], want[3], got[3], e;
        int k;
        if (t->triangle == TBN_NO_TRIANGLE)
            continue;
        corners_of(&sc.low, t->triangle, &c);
        interp(&c, (double)t->b1, (double)t->b2, p, nn);
        ck_assert(analytic_hit(p, nn, (double)sc.opt.max_front, (double)sc.opt.max_rear, &s));
        e = fabs((double)((const float *)disp.pixels)[i] - s);
        sum += e;
        worst = e > worst ? e : worst;
        for (k = 0; k < 3; k++) {
            x[k] = p[k] + s * nn[k];
            got[k] = (double)((const float *)obj.pixels)[3 * i + (size_t)k];
        }
        bump_normal(x, want);
        asum += angle_deg(got, want);
        n++;
    }
    printf("bake sphere displacement: mean error %.3g, max %.3g (bumps +-%.2f); object map mean %.4f deg\n",
           sum / (double)n, worst, BUMP_A, asum / (double)n);
    /* The detailed mesh's chords lie inside the analytic surface by at most
     * h^2 / 8 times its curvature (h = pi / 192, curvature <= 1 + A K^2):
     * about 6e-5. */
    ck_assert_msg(worst <= 1.5e-4, "max displacement error %g", worst);
    ck_assert_msg(asum / (double)n <= 0.05, "object map mean %g deg", asum / (double)n);
    /* The object-space bake taken into tangent space by the map conversion
     * is the tangent-space bake, to the float rounding of the object map. */
    {
        tbn_image tan = image_new(SPH_W, SPH_H, TBN_FORMAT_RGB32F, 12);
        tbn_image conv = image_new(SPH_W, SPH_H, TBN_FORMAT_RGB32F, 12);
        double worst_component = 0;
        ASSERT_STATUS(tbn_bake_rows(&low, sc.texels, &high, sc.bvh, &sc.opt, &tan, NULL, NULL, 0, SPH_H, NULL),
                      TBN_OK);
        ASSERT_STATUS(tbn_object_to_tangent_map(&low, sc.texels, &obj, sc.opt.green, &conv, 0, SPH_H), TBN_OK);
        for (i = 0; i < 3 * (size_t)SPH_W * SPH_H; i++) {
            double e = fabs((double)((const float *)tan.pixels)[i] - (double)((const float *)conv.pixels)[i]);
            worst_component = e > worst_component ? e : worst_component;
        }
        ck_assert_msg(worst_component <= 1e-6, "bake and conversion differ by %g", worst_component);
        free(tan.pixels);
        free(conv.pixels);
    }
    free(disp.pixels);
    free(obj.pixels);
    sphere_case_free(&sc);
}
END_TEST

/* A detailed mesh equal to the low one: (0, 0, 1) and displacement 0. */
START_TEST(low_onto_itself_is_flat)
{
    test_mesh m;
    tbn_surface low;
    tbn_mesh high;
    tbn_texel *texels;
    tbn_image tan, disp;
    tbn_bake_options opt;
    void *bvh;
    size_t i, misses = 1, n = 0;
    lat_long_sphere(&m, 32, 16, 0);
    mikk(&m);
    low = surface_of(&m, TBN_PIXEL_MIKK);
    high = mesh_of(&m);
    bvh = bvh_of(&m);
    texels = texels_of(&m, 128, 64);
    tan = image_new(128, 64, TBN_FORMAT_RGB32F, 12);
    disp = image_new(128, 64, TBN_FORMAT_R32F, 4);
    tbn_bake_options_default(&opt);
    ASSERT_STATUS(tbn_bake_rows(&low, texels, &high, bvh, &opt, &tan, NULL, &disp, 0, 64, &misses), TBN_OK);
    ck_assert_uint_eq(misses, 0);
    for (i = 0; i < 128 * 64; i++) {
        const float *v = (const float *)tan.pixels + 3 * i;
        if (texels[i].triangle == TBN_NO_TRIANGLE)
            continue;
        ASSERT_VEC3_NEAR(v, 0, 0, 1, 2e-5);
        ASSERT_NEAR(((const float *)disp.pixels)[i], 0, 1e-6);
        n++;
    }
    ck_assert(n > 5000);
    free(tan.pixels);
    free(disp.pixels);
    free(texels);
    free(bvh);
    mesh_release(&m);
}
END_TEST

/* Two quads side by side in z = 0, the right one's UVs mirrored (u runs
 * against x), baked from a tilted plane: both decode to the plane's normal,
 * and their tangent-space x have opposite signs. */
START_TEST(mirrored_islands)
{
    test_mesh low, high;
    tbn_surface s;
    tbn_mesh hm;
    tbn_texel *texels;
    tbn_image tan;
    tbn_bake_options opt;
    void *bvh;
    const double slope_x = 0.2, slope_y = -0.1;
    double want[3] = { -slope_x, -slope_y, 1.0 };
    size_t i, seen[2] = { 0, 0 };
    int q, k, pf;
    unit(want);
    mesh_alloc(&low, 8, 12);
    /* The left quad maps x in [0, 1] to u in [0, 0.5]; the right one x in
     * [1, 2] to u from 1 down to 0.5 (mirrored). Both wind counter-clockwise
     * in space, so the right one is clockwise in UV. */
    for (q = 0; q < 2; q++)
        for (k = 0; k < 4; k++) {
            size_t v = (size_t)(4 * q + k);
            double x = q + (k & 1), y = k >> 1;
            set3(low.pos + 3 * v, x, y, 0);
            set3(low.nrm + 3 * v, 0, 0, 1);
            low.uv[2 * v] = (float)(q == 0 ? 0.5 * x : 1.0 - 0.5 * (x - 1.0));
            low.uv[2 * v + 1] = (float)y;
        }
    for (q = 0; q < 2; q++) {
        uint32_t b = (uint32_t)(4 * q), quad[6] = { b, b + 1, b + 3, b, b + 3, b + 2 };
        memcpy(low.idx + 6 * q, quad, sizeof quad);
    }
    mikk(&low);
    mesh_alloc(&high, 4, 6);
    for (k = 0; k < 4; k++) {
        double x = -1.0 + 4.0 * (k & 1), y = -1.0 + 3.0 * (k >> 1);
        set3(high.pos + 3 * k, x, y, 0.05 + slope_x * x + slope_y * y);
        set3(high.nrm + 3 * k, want[0], want[1], want[2]);
    }
    {
        uint32_t tri[6] = { 0, 1, 3, 0, 3, 2 };
        memcpy(high.idx, tri, sizeof tri);
    }
    bvh = bvh_of(&high);
    hm = mesh_of(&high);
    texels = texels_of(&low, 64, 32);
    tan = image_new(64, 32, TBN_FORMAT_RGB32F, 12);
    tbn_bake_options_default(&opt);
    opt.max_front = 1.0f;
    opt.max_rear = 1.0f;
    for (pf = TBN_PIXEL_MIKK; pf <= TBN_PIXEL_VERTEX_BITANGENT; pf++) {
        for (opt.smooth = 0; opt.smooth <= 1; opt.smooth++) {
            s = surface_of(&low, (tbn_pixel_frame)pf);
            ASSERT_STATUS(tbn_bake_rows(&s, texels, &hm, bvh, &opt, &tan, NULL, NULL, 0, 32, NULL), TBN_OK);
            for (i = 0; i < 64 * 32; i++) {
                const tbn_texel *t = &texels[i];
                corners3 c;
                double v[3], got[3];
                int island;
                if (t->triangle == TBN_NO_TRIANGLE)
                    continue;
                corners_of(&low, t->triangle, &c);
                island = t->triangle >= 2;
                ck_assert(c.w[0] == (island ? -1.0 : 1.0));
                read_tangent(&tan, i, TBN_GREEN_UP, v);
                shade(&c, (tbn_pixel_frame)pf, (double)t->b1, (double)t->b2, v, got);
                ck_assert_msg(angle_deg(got, want) < 1e-4, "frame %d island %d: %g deg", pf, island,
                              angle_deg(got, want));
                /* The plane leans toward -x: +T on the left island is +x, on
                 * the mirrored one -x. */
                ck_assert(island ? v[0] > 0.1 : v[0] < -0.1);
                seen[island]++;
            }
        }
    }
    ck_assert(seen[0] > 100 && seen[1] > 100);
    free(tan.pixels);
    free(texels);
    free(bvh);
    mesh_release(&low);
    mesh_release(&high);
}
END_TEST

/* Rows baked in any split give the bytes of one call. */
START_TEST(rows_split_any_way)
{
    sphere_case sc;
    tbn_surface low;
    tbn_mesh high;
    tbn_image a[4], b[4];
    uint64_t rng = 77;
    size_t whole = 0, parts = 0, part;
    int k, round;
    const tbn_format formats[4] = { TBN_FORMAT_RGBA8, TBN_FORMAT_RGB16, TBN_FORMAT_R32F, TBN_FORMAT_R8 };
    const size_t bytes[4] = { 4, 6, 4, 1 };
    sphere_case_make(&sc);
    low = surface_of(&sc.low, TBN_PIXEL_MIKK);
    high = mesh_of(&sc.high);
    sc.opt.max_front = 0.02f; /* short rays: some miss, so the miss map varies */
    sc.opt.max_rear = 0.02f;
    sc.opt.supersample = 2;
    for (k = 0; k < 4; k++) {
        a[k] = image_new(SPH_W, SPH_H, formats[k], bytes[k]);
        b[k] = image_new(SPH_W, SPH_H, formats[k], bytes[k]);
    }
    ASSERT_STATUS(tbn_bake_rows_with_misses(&low, sc.texels, &high, sc.bvh, &sc.opt, &a[0], &a[1], &a[2], &a[3], 0,
                                            SPH_H, &whole),
                  TBN_OK);
    ck_assert(whole > 0);
    for (round = 0; round < 3; round++) {
        uint32_t r = 0;
        parts = 0;
        for (k = 0; k < 4; k++)
            memset(b[k].pixels, 0, (size_t)SPH_W * SPH_H * bytes[k]);
        while (r < SPH_H) {
            uint32_t end = r + 1 + (uint32_t)(test_rand_next(&rng) % 17);
            end = end > SPH_H ? SPH_H : end;
            ASSERT_STATUS(tbn_bake_rows_with_misses(&low, sc.texels, &high, sc.bvh, &sc.opt, &b[0], &b[1], &b[2],
                                                    &b[3], r, end, &part),
                          TBN_OK);
            parts += part;
            r = end;
        }
        ck_assert_uint_eq(parts, whole);
        for (k = 0; k < 4; k++)
            ck_assert(memcmp(a[k].pixels, b[k].pixels, (size_t)SPH_W * SPH_H * bytes[k]) == 0);
    }
    /* The miss map says where: texels with misses are nonzero, the others 0. */
    {
        size_t i, marked = 0;
        for (i = 0; i < (size_t)SPH_W * SPH_H; i++)
            marked += ((const unsigned char *)a[3].pixels)[i] != 0;
        ck_assert_uint_eq(marked, whole);
    }
    for (k = 0; k < 4; k++) {
        free(a[k].pixels);
        free(b[k].pixels);
    }
    sphere_case_free(&sc);
}
END_TEST

/* ---- Supersampling ---- */

static void mean_normal(const double a[3], const double b[3], double f, double out[3])
{
    int k;
    for (k = 0; k < 3; k++)
        out[k] = f * a[k] + (1 - f) * b[k];
    unit(out);
}

/* A plane z = 0 baked from a ridge along x = X0 (two faces with normals n1,
 * n2): texels across the crease converge, as n grows, to the normalised
 * area mean f n1 + (1 - f) n2 over the texel. */
START_TEST(supersample_converges_at_a_crease)
{
    enum { W = 16, H = 16 };
    test_mesh low, high;
    tbn_surface s;
    tbn_mesh hm;
    tbn_texel *texels;
    tbn_image obj, tan_a, tan_b;
    tbn_bake_options opt;
    void *bvh;
    const double x0 = 0.3 + 0.37 / W, slope = 0.5;
    double n1[3] = { -slope, 0, 1 }, n2[3] = { slope, 0, 1 }, first = 0, last = 0;
    uint32_t ns[5] = { 1, 2, 4, 8, 16 };
    int k, q;
    unit(n1);
    unit(n2);
    mesh_alloc(&low, 4, 6);
    for (k = 0; k < 4; k++) {
        set3(low.pos + 3 * k, k & 1, k >> 1, 0);
        set3(low.nrm + 3 * k, 0, 0, 1);
        low.uv[2 * k] = (float)(k & 1);
        low.uv[2 * k + 1] = (float)(k >> 1);
    }
    {
        uint32_t tri[6] = { 0, 1, 3, 0, 3, 2 };
        memcpy(low.idx, tri, sizeof tri);
    }
    mikk(&low);
    /* The ridge z = 0.1 - slope |x - x0|: the face left of x0 has normal n1,
     * the right one n2. */
    mesh_alloc(&high, 6, 12);
    for (k = 0; k < 6; k++) {
        double x = k % 3 == 0 ? -1.0 : k % 3 == 1 ? x0 : 2.0, y = k < 3 ? -1.0 : 2.0;
        set3(high.pos + 3 * k, x, y, 0.1 - slope * fabs(x - x0));
    }
    {
        uint32_t tri[12] = { 0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4 };
        memcpy(high.idx, tri, sizeof tri);
    }
    bvh = bvh_of(&high);
    hm = mesh_of(&high);
    texels = texels_of(&low, W, H);
    obj = image_new(W, H, TBN_FORMAT_RGB32F, 12);
    tan_a = image_new(W, H, TBN_FORMAT_RGBA8, 4);
    tan_b = image_new(W, H, TBN_FORMAT_RGBA8, 4);
    s = surface_of(&low, TBN_PIXEL_MIKK);
    tbn_bake_options_default(&opt);
    opt.smooth = 0;
    opt.max_front = 1.0f;
    opt.max_rear = 1.0f;
    for (q = 0; q < 5; q++) {
        double err = 0;
        int c, r;
        opt.supersample = ns[q];
        ASSERT_STATUS(tbn_bake_rows(&s, texels, &hm, bvh, &opt, NULL, &obj, NULL, 0, H, NULL), TBN_OK);
        for (r = 0; r < H; r++)
            for (c = 0; c < W; c++) {
                double lo = (double)c / W, hi = (double)(c + 1) / W, f, want[3], got[3], bound = 0;
                const float *v = (const float *)obj.pixels + 3 * ((size_t)r * W + (size_t)c);
                int side;
                /* The part of the texel left of x0 lies on the n1 face. */
                f = x0 <= lo ? 0 : x0 >= hi ? 1 : (x0 - lo) / (hi - lo);
                mean_normal(n1, n2, f, want);
                for (k = 0; k < 3; k++)
                    got[k] = (double)v[k];
                /* n rays a row find the fraction to within 1 / 2n. */
                for (side = -1; side <= 1; side += 2) {
                    double g = f + side * 0.5 / ns[q], other[3], a;
                    mean_normal(n1, n2, g < 0 ? 0 : g > 1 ? 1 : g, other);
                    a = angle_deg(want, other);
                    bound = a > bound ? a : bound;
                }
                ck_assert_msg(angle_deg(got, want) <= bound + 1e-4, "supersample %u texel %d: %g deg, bound %g",
                              ns[q], c, angle_deg(got, want), bound);
                err += angle_deg(got, want);
            }
        printf("bake crease supersample %u: total error %.4f deg over %d texels\n", ns[q], err, W * H);
        if (q == 0)
            first = err;
        last = err;
    }
    ck_assert_msg(last < first / 4, "supersample 16: %g deg, 1: %g", last, first);
    /* n = 1 casts the centre ray alone: the UVs are not read. */
    opt.supersample = 1;
    ASSERT_STATUS(tbn_bake_rows(&s, texels, &hm, bvh, &opt, &tan_a, NULL, NULL, 0, H, NULL), TBN_OK);
    for (k = 0; k < 8; k++)
        low.uv[k] = NAN;
    s = surface_of(&low, TBN_PIXEL_MIKK);
    s.mesh.texcoords = NULL;
    ASSERT_STATUS(tbn_bake_rows(&s, texels, &hm, bvh, &opt, &tan_b, NULL, NULL, 0, H, NULL), TBN_OK);
    ck_assert(memcmp(tan_a.pixels, tan_b.pixels, (size_t)W * H * 4) == 0);
    opt.supersample = 2;
    ASSERT_STATUS(tbn_bake_rows(&s, texels, &hm, bvh, &opt, &tan_b, NULL, NULL, 0, H, NULL), TBN_E_NULL);
    free(obj.pixels);
    free(tan_a.pixels);
    free(tan_b.pixels);
    free(texels);
    free(bvh);
    mesh_release(&low);
    mesh_release(&high);
}
END_TEST

/* ---- Hard edges and the smoothed cage ---- */

/* The cube [-1, 1]^3 with split normals: 6 faces of 4 vertices and 2
 * triangles, each face its own UV island in a 3 x 2 atlas. */
static void split_cube(test_mesh *m)
{
    int f, k;
    mesh_alloc(m, 24, 36);
    for (f = 0; f < 6; f++) {
        int axis = f / 2;
        double sign = f % 2 ? -1.0 : 1.0;
        int ua = (axis + 1) % 3, va = (axis + 2) % 3;
        for (k = 0; k < 4; k++) {
            size_t v = (size_t)(4 * f + k);
            double p[3], su = (k & 1) ? 1.0 : -1.0, sv = (k >> 1) ? 1.0 : -1.0;
            p[axis] = sign;
            p[ua] = su * sign;
            p[va] = sv;
            set3(m->pos + 3 * v, p[0], p[1], p[2]);
            m->nrm[3 * v + (size_t)axis] = (float)sign;
            m->uv[2 * v] = (float)(((f % 3) + 0.05 + 0.9 * ((k & 1) ? 1 : 0)) / 3.0);
            m->uv[2 * v + 1] = (float)(((f / 3) + 0.05 + 0.9 * ((k >> 1) ? 1 : 0)) / 2.0);
        }
        {
            uint32_t b = (uint32_t)(4 * f), quad[6] = { b, b + 1, b + 3, b, b + 3, b + 2 };
            memcpy(m->idx + 6 * f, quad, sizeof quad);
        }
    }
}

/* The rounded cube: the points within R of [-(1 - R), 1 - R]^3, meshed
 * by projecting an n x n grid on each face of [-1, 1]^3; normals exact. */
static void rounded_cube(test_mesh *m, int n, double radius)
{
    int f, i, j;
    size_t per = (size_t)(n + 1) * (size_t)(n + 1), ni = 0;
    double core = 1.0 - radius;
    mesh_alloc(m, 6 * per, 6 * (size_t)n * (size_t)n * 6);
    for (f = 0; f < 6; f++) {
        int axis = f / 2, ua = (axis + 1) % 3, va = (axis + 2) % 3;
        double sign = f % 2 ? -1.0 : 1.0;
        for (i = 0; i <= n; i++)
            for (j = 0; j <= n; j++) {
                double p[3], q[3], d[3], x[3];
                size_t v = (size_t)f * per + (size_t)i * (size_t)(n + 1) + (size_t)j;
                int k;
                p[axis] = sign;
                p[ua] = (-1.0 + 2.0 * j / n) * sign;
                p[va] = -1.0 + 2.0 * i / n;
                for (k = 0; k < 3; k++) {
                    q[k] = p[k] > core ? core : p[k] < -core ? -core : p[k];
                    d[k] = p[k] - q[k];
                }
                unit(d);
                for (k = 0; k < 3; k++)
                    x[k] = q[k] + radius * d[k];
                set3(m->pos + 3 * v, x[0], x[1], x[2]);
                set3(m->nrm + 3 * v, d[0], d[1], d[2]);
            }
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++) {
                uint32_t a = (uint32_t)((size_t)f * per + (size_t)i * (size_t)(n + 1) + (size_t)j);
                uint32_t b = a + 1, c = a + (uint32_t)(n + 1), d = c + 1;
                uint32_t quad[6] = { a, b, d, a, d, c };
                memcpy(m->idx + ni, quad, sizeof quad);
                ni += 6;
            }
    }
}

START_TEST(average_normals_of_a_cube)
{
    test_mesh m;
    tbn_mesh mesh;
    float *out;
    size_t size, i;
    void *scratch;
    split_cube(&m);
    mesh = mesh_of(&m);
    size = tbn_average_normals_scratch_size(m.nv);
    ck_assert(size > 0 && size <= 44 * m.nv + 14);
    ck_assert(tbn_average_normals_scratch_size(33) <= 44 * 33 + 14); /* 2^k just past 2n */
    scratch = malloc(size + 3);
    out = (float *)malloc(3 * m.nv * sizeof(float));
    /* Scratch may start at any byte. */
    ASSERT_STATUS(tbn_average_normals(&mesh, out, (unsigned char *)scratch + 3, size), TBN_OK);
    for (i = 0; i < m.nv; i++) {
        const float *p = m.pos + 3 * i;
        double r = 1.0 / sqrt(3.0);
        ASSERT_VEC3_NEAR(out + 3 * i, (double)p[0] * r, (double)p[1] * r, (double)p[2] * r, 1e-7);
    }
    /* A NaN normal is left out of its group; a position differing by the
     * sign of a zero is another group; normals that cancel keep their own. */
    {
        float pos[5][3] = { { 0, 0, 0 }, { 0, 0, 0 }, { -0.0f, 0, 0 }, { 1, 1, 1 }, { 1, 1, 1 } };
        float nrm[5][3] = { { 0, 2, 0 }, { NAN, 0, 0 }, { 1, 0, 0 }, { 0, 0, 3 }, { 0, 0, -3 } };
        float o[5][3];
        tbn_mesh small;
        memset(&small, 0, sizeof small);
        small.positions = &pos[0][0];
        small.normals = &nrm[0][0];
        small.vertex_count = 5;
        ASSERT_STATUS(tbn_average_normals(&small, &o[0][0], scratch, tbn_average_normals_scratch_size(5)), TBN_OK);
        ASSERT_VEC3_NEAR(o[0], 0, 1, 0, 0);
        ASSERT_VEC3_NEAR(o[1], 0, 1, 0, 0);
        ASSERT_VEC3_NEAR(o[2], 1, 0, 0, 0);
        ASSERT_VEC3_NEAR(o[3], 0, 0, 1, 0);
        ASSERT_VEC3_NEAR(o[4], 0, 0, -1, 0);
        /* Errors write nothing. */
        memset(o, 0x5A, sizeof o);
        ASSERT_STATUS(tbn_average_normals(&small, &o[0][0], scratch, tbn_average_normals_scratch_size(5) - 1),
                      TBN_E_SCRATCH);
        ASSERT_STATUS(tbn_average_normals(&small, &o[0][0], NULL, 1000), TBN_E_SCRATCH);
        ASSERT_STATUS(tbn_average_normals(NULL, &o[0][0], scratch, size), TBN_E_NULL);
        ASSERT_STATUS(tbn_average_normals(&small, NULL, scratch, size), TBN_E_NULL);
        small.normals_stride = 4;
        ASSERT_STATUS(tbn_average_normals(&small, &o[0][0], scratch, size), TBN_E_RANGE);
        small.normals_stride = 0;
        small.vertex_count = 0;
        ASSERT_STATUS(tbn_average_normals(&small, &o[0][0], scratch, size), TBN_E_RANGE);
        ck_assert(((unsigned char *)o)[0] == 0x5A && ((unsigned char *)o)[sizeof o - 1] == 0x5A);
    }
    ck_assert(tbn_average_normals_scratch_size(0) == 0);
    ck_assert(tbn_average_normals_scratch_size(SIZE_MAX) == 0);
    free(scratch);
    free(out);
    mesh_release(&m);
}
END_TEST

/* A cube with split normals baked from a rounded cube inside it, with a
 * search too short to reach the rounded edges along the face normals but
 * long enough along the cage's diagonals: the face rays miss along the
 * edges, the averaged rays nowhere. */
START_TEST(hard_edges_with_and_without_averaged_rays)
{
    enum { W = 384, H = 256 };
    test_mesh low, high;
    tbn_surface s;
    tbn_mesh hm, lm;
    tbn_texel *texels;
    tbn_image miss;
    tbn_bake_options opt;
    void *bvh, *scratch;
    float *cage;
    size_t misses = 0, i, near_edge = 0, size;
    split_cube(&low);
    mikk(&low);
    rounded_cube(&high, 48, 0.5);
    bvh = bvh_of(&high);
    hm = mesh_of(&high);
    lm = mesh_of(&low);
    texels = texels_of(&low, W, H);
    miss = image_new(W, H, TBN_FORMAT_R8, 1);
    s = surface_of(&low, TBN_PIXEL_MIKK);
    tbn_bake_options_default(&opt);
    opt.max_front = 0.1f;
    opt.max_rear = 0.4f; /* the corners need (sqrt 3 - 1) 0.5 = 0.366 along the diagonal */
    ASSERT_STATUS(tbn_bake_rows_with_misses(&s, texels, &hm, bvh, &opt, NULL, NULL, NULL, &miss, 0, H, &misses),
                  TBN_OK);
    /* A face-normal ray from face point P misses exactly where the rounded
     * cube lies deeper than the search below P: where the two in-face
     * coordinates' excess over the core, squared and summed, exceeds
     * R^2 - (R - rear)^2 = 0.24. Texels clearly on either side (the
     * detailed mesh's chords lie within 3e-4 of the true surface) are
     * checked. */
    for (i = 0; i < (size_t)W * H; i++) {
        const tbn_texel *t = &texels[i];
        corners3 c;
        double p[3], n[3], q = 0;
        int k, axis = 0, missed = ((const unsigned char *)miss.pixels)[i] != 0;
        if (t->triangle == TBN_NO_TRIANGLE)
            continue;
        corners_of(&low, t->triangle, &c);
        interp(&c, (double)t->b1, (double)t->b2, p, n);
        for (k = 0; k < 3; k++)
            axis = fabs(n[k]) > 0.5 ? k : axis;
        for (k = 0; k < 3; k++) {
            double excess = fabs(p[k]) - 0.5;
            if (k != axis && excess > 0)
                q += excess * excess;
        }
        if (q > 0.25 - 0.1 * 0.1 + 0.005)
            ck_assert_msg(missed, "texel %zu: q = %g should miss", i, q);
        if (q < 0.25 - 0.1 * 0.1 - 0.005)
            ck_assert_msg(!missed, "texel %zu: q = %g should hit", i, q);
        near_edge += missed;
    }
    printf("bake hard-edged cube: %zu texels missed along the edges with face-normal rays\n", misses);
    ck_assert(misses > 100 && near_edge == misses);
    size = tbn_average_normals_scratch_size(low.nv);
    scratch = malloc(size);
    cage = (float *)malloc(3 * low.nv * sizeof(float));
    ASSERT_STATUS(tbn_average_normals(&lm, cage, scratch, size), TBN_OK);
    opt.ray_normals = cage;
    ASSERT_STATUS(tbn_bake_rows_with_misses(&s, texels, &hm, bvh, &opt, NULL, NULL, NULL, &miss, 0, H, &misses),
                  TBN_OK);
    ck_assert_uint_eq(misses, 0);
    free(cage);
    free(scratch);
    free(miss.pixels);
    free(texels);
    free(bvh);
    mesh_release(&low);
    mesh_release(&high);
}
END_TEST

/* ---- Validation ---- */

START_TEST(validation_writes_nothing)
{
    enum { W = 32, H = 16 };
    test_mesh low, high, other;
    tbn_surface s;
    tbn_mesh hm;
    tbn_texel *texels;
    tbn_bake_options opt, bad;
    tbn_image tan, obj, disp, im;
    unsigned char *g;
    void *bvh, *other_bvh;
    const size_t bytes = (size_t)W * H * 4;
    size_t misses = 12345;
    lat_long_sphere(&low, 8, 4, 0);
    mikk(&low);
    lat_long_sphere(&high, 16, 8, 1);
    lat_long_sphere(&other, 12, 8, 1);
    bvh = bvh_of(&high);
    other_bvh = bvh_of(&other);
    hm = mesh_of(&high);
    texels = texels_of(&low, W, H);
    s = surface_of(&low, TBN_PIXEL_MIKK);
    tbn_bake_options_default(&opt);
    g = guard_alloc(bytes);
    memset(&tan, 0, sizeof tan);
    tan.pixels = g;
    tan.width = W;
    tan.height = H;
    tan.format = TBN_FORMAT_RGBA8;
    obj = image_new(W, H, TBN_FORMAT_RGB8, 3);
    disp = image_new(W, H, TBN_FORMAT_R32F, 4);
    memset(obj.pixels, 0, (size_t)W * H * 3);
#define FAILS(call, status) do { \
        ASSERT_STATUS(call, status); \
        ck_assert(guard_untouched(g, bytes)); \
        ck_assert_uint_eq(misses, 12345); \
    } while (0)
    FAILS(tbn_bake_rows(NULL, texels, &hm, bvh, &opt, &tan, NULL, NULL, 0, H, &misses), TBN_E_NULL);
    FAILS(tbn_bake_rows(&s, NULL, &hm, bvh, &opt, &tan, NULL, NULL, 0, H, &misses), TBN_E_NULL);
    FAILS(tbn_bake_rows(&s, texels, NULL, bvh, &opt, &tan, NULL, NULL, 0, H, &misses), TBN_E_NULL);
    FAILS(tbn_bake_rows(&s, texels, &hm, NULL, &opt, &tan, NULL, NULL, 0, H, &misses), TBN_E_NULL);
    FAILS(tbn_bake_rows(&s, texels, &hm, bvh, NULL, &tan, NULL, NULL, 0, H, &misses), TBN_E_NULL);
    FAILS(tbn_bake_rows(&s, texels, &hm, bvh, &opt, NULL, NULL, NULL, 0, H, &misses), TBN_E_NULL);
    /* Formats by role. */
    im = disp;
    FAILS(tbn_bake_rows(&s, texels, &hm, bvh, &opt, &tan, &im, NULL, 0, H, &misses), TBN_E_FORMAT);
    FAILS(tbn_bake_rows(&s, texels, &hm, bvh, &opt, &tan, NULL, &obj, 0, H, &misses), TBN_E_FORMAT);
    im = tan;
    im.format = TBN_FORMAT_R8;
    FAILS(tbn_bake_rows(&s, texels, &hm, bvh, &opt, &im, NULL, NULL, 0, H, &misses), TBN_E_FORMAT);
    im = obj;
    im.format = TBN_FORMAT_RG8;
    FAILS(tbn_bake_rows(&s, texels, &hm, bvh, &opt, &tan, &im, NULL, 0, H, &misses), TBN_E_FORMAT);
    FAILS(tbn_bake_rows_with_misses(&s, texels, &hm, bvh, &opt, &tan, NULL, NULL, &obj, 0, H, &misses),
          TBN_E_FORMAT);
    /* Sizes, overlap, rows. */
    im = obj;
    im.width = W - 1;
    FAILS(tbn_bake_rows(&s, texels, &hm, bvh, &opt, &tan, &im, NULL, 0, H, &misses), TBN_E_RANGE);
    im = tan;
    im.format = TBN_FORMAT_RGB8;
    FAILS(tbn_bake_rows(&s, texels, &hm, bvh, &opt, &tan, &im, NULL, 0, H, &misses), TBN_E_RANGE);
    FAILS(tbn_bake_rows(&s, texels, &hm, bvh, &opt, &tan, NULL, NULL, 3, 2, &misses), TBN_E_RANGE);
    FAILS(tbn_bake_rows(&s, texels, &hm, bvh, &opt, &tan, NULL, NULL, 0, H + 1, &misses), TBN_E_RANGE);
    im = tan;
    im.row_stride = 3;
    FAILS(tbn_bake_rows(&s, texels, &hm, bvh, &opt, &im, NULL, NULL, 0, H, &misses), TBN_E_RANGE);
    /* Options. */
    {
        const float bad_distances[3] = { -1.0f, NAN, INFINITY };
        int k;
        for (k = 0; k < 3; k++) {
            bad = opt;
            bad.max_front = bad_distances[k];
            FAILS(tbn_bake_rows(&s, texels, &hm, bvh, &bad, &tan, NULL, NULL, 0, H, &misses), TBN_E_RANGE);
            bad = opt;
            bad.max_rear = bad_distances[k];
            FAILS(tbn_bake_rows(&s, texels, &hm, bvh, &bad, &tan, NULL, NULL, 0, H, &misses), TBN_E_RANGE);
        }
    }
    bad = opt;
    bad.supersample = 0;
    FAILS(tbn_bake_rows(&s, texels, &hm, bvh, &bad, &tan, NULL, NULL, 0, H, &misses), TBN_E_RANGE);
    bad.supersample = TBN_BAKE_MAX_SUPERSAMPLE + 1;
    FAILS(tbn_bake_rows(&s, texels, &hm, bvh, &bad, &tan, NULL, NULL, 0, H, &misses), TBN_E_RANGE);
    bad = opt;
    bad.smooth = 2;
    FAILS(tbn_bake_rows(&s, texels, &hm, bvh, &bad, &tan, NULL, NULL, 0, H, &misses), TBN_E_RANGE);
    bad = opt;
    bad.green = (tbn_green)2;
    FAILS(tbn_bake_rows(&s, texels, &hm, bvh, &bad, &tan, NULL, NULL, 0, H, &misses), TBN_E_RANGE);
    bad = opt;
    bad.ray_normals = low.nrm;
    bad.ray_normals_stride = 8;
    FAILS(tbn_bake_rows(&s, texels, &hm, bvh, &bad, &tan, NULL, NULL, 0, H, &misses), TBN_E_RANGE);
    /* The BVH: not one, or another mesh's. */
    {
        unsigned char junk[256];
        memset(junk, 0, sizeof junk);
        FAILS(tbn_bake_rows(&s, texels, &hm, junk, &opt, &tan, NULL, NULL, 0, H, &misses), TBN_E_RANGE);
        FAILS(tbn_bake_rows(&s, texels, &hm, other_bvh, &opt, &tan, NULL, NULL, 0, H, &misses), TBN_E_RANGE);
    }
    /* The meshes. */
    {
        tbn_mesh h2 = hm;
        tbn_surface s2 = s;
        h2.normals = NULL;
        FAILS(tbn_bake_rows(&s, texels, &h2, bvh, &opt, &tan, NULL, NULL, 0, H, &misses), TBN_E_NULL);
        bad = opt;
        bad.smooth = 0;
        ASSERT_STATUS(tbn_bake_rows(&s, texels, &h2, bvh, &bad, NULL, NULL, &disp, 0, H, NULL), TBN_OK);
        h2 = hm;
        h2.index_count--;
        FAILS(tbn_bake_rows(&s, texels, &h2, bvh, &opt, &tan, NULL, NULL, 0, H, &misses), TBN_E_RANGE);
        s2.tangents = NULL;
        FAILS(tbn_bake_rows(&s2, texels, &hm, bvh, &opt, &tan, NULL, NULL, 0, H, &misses), TBN_E_NULL);
        s2 = s;
        s2.pixel_frame = (tbn_pixel_frame)3;
        FAILS(tbn_bake_rows(&s2, texels, &hm, bvh, &opt, &tan, NULL, NULL, 0, H, &misses), TBN_E_RANGE);
        s2 = s;
        s2.mesh.texcoords = NULL;
        bad = opt;
        bad.supersample = 3;
        FAILS(tbn_bake_rows(&s2, texels, &hm, bvh, &bad, &tan, NULL, NULL, 0, H, &misses), TBN_E_NULL);
    }
    /* Texels: a triangle past the count, a NaN barycentric, a corner index
     * out of range; rows outside the range are not read. */
    {
        size_t at = 0;
        tbn_texel saved;
        uint32_t saved_index;
        while (texels[at].triangle == TBN_NO_TRIANGLE)
            at++;
        saved = texels[at];
        texels[at].triangle = (uint32_t)(low.ni / 3);
        FAILS(tbn_bake_rows(&s, texels, &hm, bvh, &opt, &tan, NULL, NULL, 0, H, &misses), TBN_E_RANGE);
        texels[at] = saved;
        texels[at].b1 = NAN;
        FAILS(tbn_bake_rows(&s, texels, &hm, bvh, &opt, &tan, NULL, NULL, 0, H, &misses), TBN_E_RANGE);
        texels[at] = saved;
        saved_index = low.idx[3 * saved.triangle];
        low.idx[3 * saved.triangle] = (uint32_t)low.nv;
        FAILS(tbn_bake_rows(&s, texels, &hm, bvh, &opt, &tan, NULL, NULL, 0, H, &misses), TBN_E_RANGE);
        low.idx[3 * saved.triangle] = saved_index;
        texels[at].triangle = 1000000;
        ASSERT_STATUS(tbn_bake_rows(&s, texels, &hm, bvh, &opt, &tan, NULL, NULL, (uint32_t)(at / W) + 1, H,
                                    NULL),
                      TBN_OK);
        texels[at] = saved;
    }
    /* A detailed mesh whose indices were changed after the build: hits on
     * the bad triangles count as misses, nothing is read out of bounds. */
    {
        uint32_t *saved = (uint32_t *)malloc(high.ni * sizeof(uint32_t));
        size_t k, n = 0;
        memcpy(saved, high.idx, high.ni * sizeof(uint32_t));
        for (k = 0; k < high.ni; k++)
            high.idx[k] = (uint32_t)(high.nv + k);
        ASSERT_STATUS(tbn_bake_rows(&s, texels, &hm, bvh, &opt, NULL, NULL, &disp, 0, H, &n), TBN_OK);
        for (k = 0; k < (size_t)W * H; k++)
            n -= texels[k].triangle != TBN_NO_TRIANGLE;
        ck_assert_uint_eq(n, 0);
        memcpy(high.idx, saved, high.ni * sizeof(uint32_t));
        free(saved);
    }
    /* NaN positions in the low mesh: those texels miss, nothing else. */
    {
        size_t n = 0;
        float keep = low.pos[0];
        low.pos[0] = NAN;
        ASSERT_STATUS(tbn_bake_rows(&s, texels, &hm, bvh, &opt, &tan, NULL, NULL, 0, H, &n), TBN_OK);
        ck_assert(guard_intact(g, bytes));
        low.pos[0] = keep;
    }
    tbn_bake_options_default(NULL);
    free(obj.pixels);
    free(disp.pixels);
    guard_free(g);
    free(texels);
    free(bvh);
    free(other_bvh);
    mesh_release(&low);
    mesh_release(&high);
    mesh_release(&other);
#undef FAILS
}
END_TEST

START_TEST(options_default)
{
    tbn_bake_options o;
    memset(&o, 0x7F, sizeof o);
    tbn_bake_options_default(&o);
    ck_assert(o.max_front == 0.0f && o.max_rear == 0.0f && o.smooth == 1 && o.green == TBN_GREEN_UP);
    ck_assert(o.ray_normals == NULL && o.ray_normals_stride == 0 && o.supersample == 1);
}
END_TEST

static Suite *bake_suite(void)
{
    Suite *s = suite_create("bake");
    TCase *core = tcase_create("core");
    TCase *limits = tcase_create("limits");
    tcase_set_timeout(core, 120);
    tcase_set_timeout(limits, 60);
    tcase_add_test(core, sphere_tangent_map_is_the_analytic_normal);
    tcase_add_test(core, sphere_every_frame_and_green);
    tcase_add_test(core, sphere_displacement_and_object_map);
    tcase_add_test(core, low_onto_itself_is_flat);
    tcase_add_test(core, mirrored_islands);
    tcase_add_test(core, rows_split_any_way);
    tcase_add_test(core, supersample_converges_at_a_crease);
    tcase_add_test(core, average_normals_of_a_cube);
    tcase_add_test(core, hard_edges_with_and_without_averaged_rays);
    tcase_add_test(limits, validation_writes_nothing);
    tcase_add_test(limits, options_default);
    suite_add_tcase(s, core);
    suite_add_tcase(s, limits);
    return s;
}

int main(void)
{
    SRunner *sr = srunner_create(bake_suite());
    int failed;
    srunner_run_all(sr, CK_NORMAL);
    failed = srunner_ntests_failed(sr);
    srunner_free(sr);
    return failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
