/*
 * Mesh fixtures shared by the tests of the vertex-stream modules (frames,
 * light vectors, displacement): small vector helpers, a UV sphere with known
 * normals and tangents, and vertex arrays at a chosen byte offset.
 */
#ifndef TBN_TEST_FIXTURES_H
#define TBN_TEST_FIXTURES_H

#include <math.h>
#include <string.h>

#include "testutil.h"
#include "internal.h"

#define PI 3.14159265358979323846

static inline double dot3(const float a[3], const float b[3])
{
    return (double)a[0] * (double)b[0] + (double)a[1] * (double)b[1] + (double)a[2] * (double)b[2];
}

static inline double len3(const float a[3])
{
    return sqrt(dot3(a, a));
}

static inline void set3(float v[3], double x, double y, double z)
{
    v[0] = (float)x;
    v[1] = (float)y;
    v[2] = (float)z;
}

/* A UV sphere of radius r: P = r (sin th cos ph, sin th sin ph, cos th), N = P
 * (not unit unless r = 1), T = d/d ph direction (-sin ph, cos ph, 0). Then
 * B = N x T = r^ x ph^ = -th^ = (-cos th cos ph, -cos th sin ph, sin th). */
enum { SPHERE_TH = 12, SPHERE_PH = 16, SPHERE_N = SPHERE_TH * SPHERE_PH };

static inline void sphere(double r, float *pos, float *nrm, float *tan, float *uv, double *th_out)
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

enum { UNALIGNED_N = 203 };

/* The vertex arrays at byte offset off (0: aligned), and the mesh on them. */
typedef struct shifted_vertices {
    unsigned char block[4][4 * UNALIGNED_N * sizeof(float) + 4];
    float *pos, *nrm, *tan, *uv;
    tbni_mesh m;
} shifted_vertices;

static inline void shifted_build(shifted_vertices *s, int off, uint64_t seed)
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

#endif /* TBN_TEST_FIXTURES_H */
