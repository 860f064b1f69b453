/*
 * tbn demo: the comparison of the classic lecture figure, computed with the
 * library. A procedural height field (bricks, rivets, noise) becomes a normal
 * map, then four unit spheres are shaded with one point light:
 *   1. plain geometry;
 *   2. bump mapping: the analytic sphere's normal perturbed by the height
 *      field's gradient (tbn_height_bump, tbn_bump_perturb; Blinn 1978);
 *   3. normal mapping: a UV-sphere mesh's vertex tangents (tbn_vertex_tangents)
 *      interpolated, made a frame (tbn_frame) that takes the normal map's texel
 *      out of tangent space (tbn_from_tangent);
 *   4. displacement: a finer UV sphere moved along its normals by the height
 *      field (tbn_displace_mesh) and rasterised, so the silhouette changes.
 */
#define _POSIX_C_SOURCE 200809L

#include "cli.h"
#include "commands.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include <tbn.h>

#include "font.h"
#include "png_io.h"
#include "threads.h"

#define MAP_SIZE 512u
#define PANEL 320
#define LABEL_BAND 30
#define PANELS 4
#define PI 3.14159265358979323846

static const float light_position[3] = { -2.6f, 2.4f, 4.0f };
static const float albedo[3] = { 0.80f, 0.52f, 0.38f };

/* ---- The height field ---- */

static double smoothstep(double e0, double e1, double x)
{
    double t = (x - e0) / (e1 - e0);
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return t * t * (3 - 2 * t);
}

static double lattice(int x, int y, int period)
{
    uint32_t h = (uint32_t)(((x % period) + period) % period) * 374761393u +
                 (uint32_t)(((y % period) + period) % period) * 668265263u;
    h = (h ^ (h >> 13)) * 1274126177u;
    return (double)((h ^ (h >> 16)) & 0xFFFFu) / 65535.0;
}

/* Tileable value noise with the given lattice period over the map. */
static double value_noise(double x, double y, int period)
{
    int ix = (int)floor(x), iy = (int)floor(y);
    double fx = x - ix, fy = y - iy, sx = fx * fx * (3 - 2 * fx), sy = fy * fy * (3 - 2 * fy);
    double a = lattice(ix, iy, period), b = lattice(ix + 1, iy, period);
    double c = lattice(ix, iy + 1, period), d = lattice(ix + 1, iy + 1, period);
    return (a + (b - a) * sx) + ((c + (d - c) * sx) - (a + (b - a) * sx)) * sy;
}

/* Bricks 64 x 32 texels with a half-brick offset every other row, bevelled
 * edges, a rivet at each brick's centre, and two octaves of noise. Tiles with
 * period MAP_SIZE in both directions. */
static float brick_height(uint32_t x, uint32_t y)
{
    const double brick_w = 64, brick_h = 32, mortar = 2.5, bevel = 6.0;
    double fy = y + 0.5, row = floor(fy / brick_h);
    double fx = x + 0.5 + (fmod(row, 2.0) == 1.0 ? brick_w / 2 : 0);
    double lx = fmod(fx, brick_w), ly = fy - row * brick_h;
    double edge = fmin(fmin(lx, brick_w - lx), fmin(ly, brick_h - ly));
    double face = smoothstep(mortar, mortar + bevel, edge);
    double dx = lx - brick_w / 2, dy = ly - brick_h / 2, r = sqrt(dx * dx + dy * dy), rivet = 0;
    double noise = 0.6 * value_noise(x / 16.0, y / 16.0, (int)MAP_SIZE / 16) +
                   0.4 * value_noise(x / 4.0, y / 4.0, (int)MAP_SIZE / 4);
    if (r < 6.5)
        rivet = 0.16 * sqrt(1 - (r / 6.5) * (r / 6.5));
    return (float)(0.62 * face + rivet + 0.07 * noise * face + 0.03 * noise);
}

/* ---- A UV sphere mesh: rings from the north pole (v = 0, row 0 of the map)
 * down to the south pole, with a seam column duplicated at u = 0 and 1. ---- */

typedef struct sphere_mesh {
    float *positions, *normals, *texcoords;
    uint32_t *indices;
    size_t vertex_count, index_count;
    unsigned segments_u, segments_v;
} sphere_mesh;

/* The sphere's point at (u, v): phi = 2 pi (u - 1/2) around y, theta = pi v
 * from +y. u = 1/2 faces the camera on +z, and u grows to the right. */
static void sphere_point(double u, double v, float out[3])
{
    double phi = 2 * PI * (u - 0.5), theta = PI * v;
    out[0] = (float)(sin(theta) * sin(phi));
    out[1] = (float)cos(theta);
    out[2] = (float)(sin(theta) * cos(phi));
}

/* The four arrays of m->vertex_count vertices and m->index_count indices;
 * -1 when one cannot be had (sphere_free frees what was). */
static int sphere_alloc(sphere_mesh *m)
{
    m->positions = (float *)malloc(m->vertex_count * 3 * sizeof(float));
    m->normals = (float *)malloc(m->vertex_count * 3 * sizeof(float));
    m->texcoords = (float *)malloc(m->vertex_count * 2 * sizeof(float));
    m->indices = (uint32_t *)malloc(m->index_count * sizeof(uint32_t));
    return m->positions && m->normals && m->texcoords && m->indices ? 0 : -1;
}

static int sphere_build(sphere_mesh *m, unsigned segments_u, unsigned segments_v)
{
    unsigned i, j;
    size_t k = 0;
    m->segments_u = segments_u;
    m->segments_v = segments_v;
    m->vertex_count = (size_t)(segments_u + 1) * (segments_v + 1);
    m->index_count = (size_t)segments_u * segments_v * 6;
    if (sphere_alloc(m) != 0)
        return -1;
    for (j = 0; j <= segments_v; j++)
        for (i = 0; i <= segments_u; i++) {
            size_t vtx = (size_t)j * (segments_u + 1) + i;
            double u = (double)i / segments_u, v = (double)j / segments_v;
            sphere_point(u, v, m->positions + 3 * vtx);
            memcpy(m->normals + 3 * vtx, m->positions + 3 * vtx, 3 * sizeof(float));
            m->texcoords[2 * vtx] = (float)u;
            m->texcoords[2 * vtx + 1] = (float)v;
        }
    for (j = 0; j < segments_v; j++)
        for (i = 0; i < segments_u; i++) {
            uint32_t a = j * (segments_u + 1) + i, b = a + 1, c = a + segments_u + 1, d = c + 1;
            /* Counter-clockwise seen from outside. */
            m->indices[k++] = a; m->indices[k++] = c; m->indices[k++] = b;
            m->indices[k++] = b; m->indices[k++] = c; m->indices[k++] = d;
        }
    return 0;
}

static void sphere_free(sphere_mesh *m)
{
    free(m->positions);
    free(m->normals);
    free(m->texcoords);
    free(m->indices);
}

static tbn_mesh sphere_as_tbn(const sphere_mesh *m, const float *positions)
{
    tbn_mesh mesh;
    memset(&mesh, 0, sizeof mesh);
    mesh.positions = positions;
    mesh.normals = m->normals;
    mesh.texcoords = m->texcoords;
    mesh.vertex_count = m->vertex_count;
    mesh.indices = m->indices;
    mesh.index_count = m->index_count;
    return mesh;
}

/* ---- Shading ---- */

static void normalize3(float v[3])
{
    float len = sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (len > 0) {
        v[0] /= len;
        v[1] /= len;
        v[2] /= len;
    }
}

static float dot3(const float a[3], const float b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static unsigned char to_srgb8(float linear)
{
    double c = linear <= 0 ? 0.0 : linear >= 1 ? 1.0 : (double)linear;
    c = c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1 / 2.4) - 0.055;
    return (unsigned char)(c * 255 + 0.5);
}

/* Blinn-Phong with a point light and the viewer along +z. */
static void shade(const float p[3], const float n[3], unsigned char out[3])
{
    const float view[3] = { 0, 0, 1 };
    float l[3] = { light_position[0] - p[0], light_position[1] - p[1], light_position[2] - p[2] }, h[3];
    float diffuse, specular;
    int c;
    normalize3(l);
    h[0] = l[0] + view[0];
    h[1] = l[1] + view[1];
    h[2] = l[2] + view[2];
    normalize3(h);
    diffuse = fmaxf(0, dot3(n, l));
    specular = diffuse > 0 ? 0.35f * powf(fmaxf(0, dot3(n, h)), 48) : 0;
    for (c = 0; c < 3; c++)
        out[c] = to_srgb8(albedo[c] * (0.06f + 0.94f * diffuse) + specular);
}

typedef struct canvas {
    unsigned char *rgb;
    uint32_t width, height;
} canvas;

static void put_pixel(canvas *cv, int panel, int x, int y, const unsigned char color[3])
{
    size_t px = (size_t)panel * PANEL + (size_t)x, py = (size_t)LABEL_BAND + (size_t)y;
    memcpy(cv->rgb + 3 * (py * cv->width + px), color, 3);
}

/* The view: orthographic along -z, the unit sphere filling 80% of a panel. */
static double panel_to_world(double pixel)
{
    return (pixel - PANEL / 2.0) / (PANEL / 2.0) * 1.25;
}

/* Where the ray through panel pixel (x, y) meets the unit sphere, with its
 * texture coordinate; returns 0 for a miss. */
static int hit_sphere(int x, int y, float p[3], double *u, double *v)
{
    double wx = panel_to_world(x + 0.5), wy = -panel_to_world(y + 0.5), r2 = wx * wx + wy * wy;
    double theta, phi;
    if (r2 >= 1)
        return 0;
    p[0] = (float)wx;
    p[1] = (float)wy;
    p[2] = (float)sqrt(1 - r2);
    theta = acos(p[1] < -1 ? -1.0 : p[1] > 1 ? 1.0 : (double)p[1]);
    phi = atan2((double)p[0], (double)p[2]);
    *u = phi / (2 * PI) + 0.5;
    *v = theta / PI;
    return 1;
}

/* The sphere's unit dP/du and dP/dv at a point (B points down the map). */
static void sphere_tangents(double u, double v, float t[3], float b[3])
{
    double phi = 2 * PI * (u - 0.5), theta = PI * v;
    t[0] = (float)cos(phi);
    t[1] = 0;
    t[2] = (float)-sin(phi);
    b[0] = (float)(cos(theta) * sin(phi));
    b[1] = (float)-sin(theta);
    b[2] = (float)(cos(theta) * cos(phi));
}

static void render_plain(canvas *cv, int panel)
{
    int x, y;
    for (y = 0; y < PANEL; y++)
        for (x = 0; x < PANEL; x++) {
            float p[3];
            double u, v;
            unsigned char color[3];
            if (!hit_sphere(x, y, p, &u, &v))
                continue;
            shade(p, p, color);
            put_pixel(cv, panel, x, y, color);
        }
}

static int render_bump(canvas *cv, int panel, const tbn_image *height, const tbn_height_options *options)
{
    int x, y;
    for (y = 0; y < PANEL; y++)
        for (x = 0; x < PANEL; x++) {
            float p[3], t[3], b[3], n[3], bu, bv;
            double u, v;
            unsigned char color[3];
            if (!hit_sphere(x, y, p, &u, &v))
                continue;
            sphere_tangents(u, v, t, b);
            if (tbn_height_bump(height, options, (float)u, (float)v, &bu, &bv) != TBN_OK)
                return -1;
            tbn_bump_perturb(p, t, b, bu, bv, n);
            shade(p, n, color);
            put_pixel(cv, panel, x, y, color);
        }
    return 0;
}

/* Normal mapping through the coarse mesh's vertex tangents: the tangent at a
 * point is interpolated bilinearly over the mesh cell that holds (u, v). */
static int render_normal_mapped(canvas *cv, int panel, const sphere_mesh *mesh, const float *tangents,
                                const tbn_image channels[3])
{
    int x, y;
    for (y = 0; y < PANEL; y++)
        for (x = 0; x < PANEL; x++) {
            float p[3], frame[9], tangent[4] = { 0, 0, 0, 0 }, ts[3], n[3];
            double u, v, fu, fv, weights[4];
            unsigned i, j, corner, c;
            unsigned char color[3];
            if (!hit_sphere(x, y, p, &u, &v))
                continue;
            fu = u * mesh->segments_u;
            fv = v * mesh->segments_v;
            i = (unsigned)fmin(floor(fu), mesh->segments_u - 1);
            j = (unsigned)fmin(floor(fv), mesh->segments_v - 1);
            fu -= i;
            fv -= j;
            weights[0] = (1 - fu) * (1 - fv);
            weights[1] = fu * (1 - fv);
            weights[2] = (1 - fu) * fv;
            weights[3] = fu * fv;
            for (corner = 0; corner < 4; corner++) {
                size_t vtx = (size_t)(j + corner / 2) * (mesh->segments_u + 1) + i + corner % 2;
                for (c = 0; c < 3; c++)
                    tangent[c] += (float)weights[corner] * tangents[4 * vtx + c];
                tangent[3] = tangents[4 * vtx + 3];
            }
            tbn_frame(p, tangent, frame);
            /* The map is GREEN_UP: its +Y points up the image, against B. */
            for (c = 0; c < 3; c++)
                ts[c] = tbn_sample_bilinear(&channels[c], (float)u, (float)v, TBN_WRAP_REPEAT, TBN_WRAP_CLAMP);
            ts[1] = -ts[1];
            tbn_from_tangent(frame, ts, n);
            normalize3(n);
            shade(p, n, color);
            put_pixel(cv, panel, x, y, color);
        }
    return 0;
}

/* Rasterises the displaced mesh with a depth buffer and per-pixel normals
 * interpolated from area-weighted vertex normals of the displaced surface. */
static int render_displaced(canvas *cv, int panel, const sphere_mesh *mesh, const float *displaced)
{
    float *normals = (float *)calloc(mesh->vertex_count * 3, sizeof(float));
    float *depth = (float *)malloc((size_t)PANEL * PANEL * sizeof(float));
    size_t t, k;
    if (!normals || !depth) {
        free(normals);
        free(depth);
        return -1;
    }
    for (k = 0; k < (size_t)PANEL * PANEL; k++)
        depth[k] = -FLT_MAX;
    for (t = 0; t < mesh->index_count; t += 3) {
        const float *a = displaced + 3 * mesh->indices[t], *b = displaced + 3 * mesh->indices[t + 1];
        const float *c = displaced + 3 * mesh->indices[t + 2];
        float e1[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] }, e2[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
        float fn[3] = { e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0] };
        unsigned corner;
        for (corner = 0; corner < 3; corner++)
            for (k = 0; k < 3; k++)
                normals[3 * mesh->indices[t + corner] + k] += fn[k];
    }
    /* The seam column and the pole rows are separate vertices of one point:
     * give them the sum of their copies' normals. */
    {
        unsigned j, i, su = mesh->segments_u;
        for (j = 0; j <= mesh->segments_v; j++) {
            float *first = normals + 3 * ((size_t)j * (su + 1)), *last = first + 3 * su;
            for (k = 0; k < 3; k++)
                first[k] = last[k] = first[k] + last[k];
        }
        for (j = 0; j <= mesh->segments_v; j += mesh->segments_v) {
            float sum[3] = { 0, 0, 0 };
            for (i = 0; i <= su; i++)
                for (k = 0; k < 3; k++)
                    sum[k] += normals[3 * ((size_t)j * (su + 1) + i) + k];
            for (i = 0; i <= su; i++)
                memcpy(normals + 3 * ((size_t)j * (su + 1) + i), sum, sizeof sum);
        }
    }
    for (k = 0; k < mesh->vertex_count; k++)
        normalize3(normals + 3 * k);
    for (t = 0; t < mesh->index_count; t += 3) {
        const uint32_t *tri = mesh->indices + t;
        double sx[3], sy[3], area, minx, maxx, miny, maxy;
        int x, y, corner;
        for (corner = 0; corner < 3; corner++) {
            const float *p = displaced + 3 * tri[corner];
            sx[corner] = (double)p[0] / 1.25 * (PANEL / 2.0) + PANEL / 2.0;
            sy[corner] = -(double)p[1] / 1.25 * (PANEL / 2.0) + PANEL / 2.0;
        }
        area = (sx[1] - sx[0]) * (sy[2] - sy[0]) - (sx[2] - sx[0]) * (sy[1] - sy[0]);
        if (area >= 0) /* back-facing or edge-on: screen y runs down, so front faces have negative area */
            continue;
        minx = fmax(0, floor(fmin(sx[0], fmin(sx[1], sx[2]))));
        maxx = fmin(PANEL - 1, ceil(fmax(sx[0], fmax(sx[1], sx[2]))));
        miny = fmax(0, floor(fmin(sy[0], fmin(sy[1], sy[2]))));
        maxy = fmin(PANEL - 1, ceil(fmax(sy[0], fmax(sy[1], sy[2]))));
        for (y = (int)miny; y <= (int)maxy; y++)
            for (x = (int)minx; x <= (int)maxx; x++) {
                double px = x + 0.5, py = y + 0.5, w[3], z = 0;
                float p[3] = { 0, 0, 0 }, n[3] = { 0, 0, 0 };
                unsigned char color[3];
                w[0] = ((sx[1] - px) * (sy[2] - py) - (sx[2] - px) * (sy[1] - py)) / area;
                w[1] = ((sx[2] - px) * (sy[0] - py) - (sx[0] - px) * (sy[2] - py)) / area;
                w[2] = 1 - w[0] - w[1];
                if (w[0] < 0 || w[1] < 0 || w[2] < 0)
                    continue;
                for (corner = 0; corner < 3; corner++) {
                    const float *vp = displaced + 3 * tri[corner], *vn = normals + 3 * tri[corner];
                    z += w[corner] * (double)vp[2];
                    for (k = 0; k < 3; k++) {
                        p[k] += (float)w[corner] * vp[k];
                        n[k] += (float)w[corner] * vn[k];
                    }
                }
                if (z <= (double)depth[(size_t)y * PANEL + (size_t)x])
                    continue;
                depth[(size_t)y * PANEL + (size_t)x] = (float)z;
                normalize3(n);
                shade(p, n, color);
                put_pixel(cv, panel, x, y, color);
            }
    }
    free(normals);
    free(depth);
    return 0;
}

static int write_png(const char *dir, const char *name, const cli_pixels *pixels)
{
    char path[4096], error[512];
    cli_output out;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    if (cli_output_open(&out, path) != 0)
        return -1;
    if (cli_png_write_pixels(out.file, path, pixels, NULL, NULL, error, sizeof error) != 0) {
        cli_output_abort(&out);
        cli_fail("%s", error);
        return -1;
    }
    if (cli_output_commit(&out) != 0)
        return -1;
    if (!cli_is_quiet())
        printf("wrote %s (%ux%u)\n", path, pixels->layout.width, pixels->layout.height);
    return 0;
}

static void label_panels(canvas *cv)
{
    static const char *const labels[PANELS] = { "PLAIN GEOMETRY", "BUMP MAPPING", "NORMAL MAPPING",
                                                "DISPLACEMENT" };
    static const unsigned char ink[3] = { 235, 235, 235 };
    int p;
    for (p = 0; p < PANELS; p++) {
        int w = cli_font_text_width(labels[p], 2);
        cli_font_draw(cv->rgb, cv->width, cv->height, p * PANEL + (PANEL - w) / 2, 8, 2, labels[p], ink);
    }
}

static int demo_run(const char *dir)
{
    const size_t texels = (size_t)MAP_SIZE * MAP_SIZE;
    float *heights = (float *)malloc(texels * sizeof(float));
    unsigned char *gray = (unsigned char *)malloc(texels);
    unsigned char *normal_rgb = (unsigned char *)malloc(texels * 3);
    float *normal_float = (float *)malloc(texels * 3 * sizeof(float));
    float *planes = (float *)malloc(texels * 3 * sizeof(float));
    sphere_mesh coarse, fine;
    float *tangents = NULL, *displaced = NULL;
    void *scratch = NULL;
    tbn_image height, normal, channels[3];
    tbn_height_options options;
    tbn_mesh mesh;
    canvas cv;
    cli_pixels out;
    size_t i, scratch_size;
    uint32_t x, y;
    int status = 1, c;

    memset(&coarse, 0, sizeof coarse);
    memset(&fine, 0, sizeof fine);

    cv.width = PANEL * PANELS;
    cv.height = PANEL + LABEL_BAND;
    cv.rgb = (unsigned char *)malloc((size_t)cv.width * cv.height * 3);
    if (!heights || !gray || !normal_rgb || !normal_float || !planes || !cv.rgb ||
        sphere_build(&coarse, 48, 24) != 0 || sphere_build(&fine, 1024, 512) != 0)
        goto out_of_memory;

    for (y = 0; y < MAP_SIZE; y++)
        for (x = 0; x < MAP_SIZE; x++)
            heights[(size_t)y * MAP_SIZE + x] = brick_height(x, y);
    for (i = 0; i < texels; i++)
        gray[i] = (unsigned char)(fminf(fmaxf(heights[i], 0), 1) * 255 + 0.5f);
    height.pixels = heights;
    height.width = height.height = MAP_SIZE;
    height.row_stride = 0;
    height.format = TBN_FORMAT_R32F;

    /* The normal map, in the default OpenGL/glTF convention (green up). */
    tbn_height_options_default(&options);
    options.filter = TBN_FILTER_SOBEL;
    options.strength = 6.0f;
    options.wrap_v = TBN_WRAP_CLAMP;
    normal.pixels = normal_rgb;
    normal.width = normal.height = MAP_SIZE;
    normal.row_stride = 0;
    normal.format = TBN_FORMAT_RGB8;
    if (tbn_height_to_normal(&height, &options, &normal) != TBN_OK ||
        tbn_decode_normals(TBN_ENC_UNORM8, normal_rgb, texels, normal_float, 0) != TBN_OK) {
        fprintf(stderr, "tbn: demo: the normal map failed\n");
        goto done;
    }
    for (c = 0; c < 3; c++) {
        for (i = 0; i < texels; i++)
            planes[(size_t)c * texels + i] = normal_float[3 * i + (size_t)c];
        channels[c].pixels = planes + (size_t)c * texels;
        channels[c].width = channels[c].height = MAP_SIZE;
        channels[c].row_stride = 0;
        channels[c].format = TBN_FORMAT_R32F;
    }

    /* Vertex tangents of the coarse sphere for normal mapping. */
    tangents = (float *)malloc(coarse.vertex_count * 4 * sizeof(float));
    scratch_size = tbn_vertex_tangents_scratch_size(coarse.vertex_count);
    scratch = malloc(scratch_size ? scratch_size : 1);
    if (!tangents || !scratch)
        goto out_of_memory;
    mesh = sphere_as_tbn(&coarse, coarse.positions);
    if (tbn_vertex_tangents(&mesh, TBN_WEIGHT_AREA, tangents, scratch, scratch_size) != TBN_OK) {
        fprintf(stderr, "tbn: demo: vertex tangents failed\n");
        goto done;
    }

    /* The displaced fine sphere: heights push outward from radius 1. */
    displaced = (float *)malloc(fine.vertex_count * 3 * sizeof(float));
    if (!displaced)
        goto out_of_memory;
    mesh = sphere_as_tbn(&fine, fine.positions);
    if (tbn_displace_mesh(&mesh, &height, 0.08f, 0.0f, TBN_WRAP_REPEAT, TBN_WRAP_CLAMP, displaced) != TBN_OK) {
        fprintf(stderr, "tbn: demo: displacement failed\n");
        goto done;
    }

    for (i = 0; i < (size_t)cv.width * cv.height; i++) {
        size_t row = i / cv.width;
        unsigned char shade_value = (unsigned char)(38 - 16 * row / cv.height);
        cv.rgb[3 * i] = cv.rgb[3 * i + 1] = cv.rgb[3 * i + 2] = shade_value;
    }
    render_plain(&cv, 0);
    if (render_bump(&cv, 1, &height, &options) != 0 ||
        render_normal_mapped(&cv, 2, &coarse, tangents, channels) != 0 ||
        render_displaced(&cv, 3, &fine, displaced) != 0) {
        fprintf(stderr, "tbn: demo: rendering failed\n");
        goto done;
    }
    label_panels(&cv);

    out.layout.width = out.layout.height = MAP_SIZE;
    out.layout.channels = 1;
    out.layout.bit_depth = 8;
    out.data = gray;
    if (write_png(dir, "height.png", &out) != 0)
        goto done;
    out.layout.channels = 3;
    out.data = normal_rgb;
    if (write_png(dir, "normal.png", &out) != 0)
        goto done;
    out.layout.width = cv.width;
    out.layout.height = cv.height;
    out.data = cv.rgb;
    if (write_png(dir, "spheres.png", &out) != 0)
        goto done;
    status = 0;
    goto done;

out_of_memory:
    fprintf(stderr, "tbn: demo: out of memory\n");
done:
    free(heights);
    free(gray);
    free(normal_rgb);
    free(normal_float);
    free(planes);
    free(cv.rgb);
    free(tangents);
    free(displaced);
    free(scratch);
    sphere_free(&coarse);
    sphere_free(&fine);
    return status;
}

/* ---- The bake: a detailed sphere baked into a simple one's normal map ----
 * The detailed mesh is a unit sphere pushed in and out by three octaves of
 * 3D value noise (over a million triangles, no UVs, one vertex per point so
 * that its area-weighted normals need no seam care); the simple one a UV
 * sphere of under a thousand triangles. tbn_bake_rows casts a ray per texel
 * of the simple mesh's map into the detailed mesh's BVH; the figure shows
 * both meshes, the simple one shaded through the map with MikkTSpace's pixel
 * frame, and the angle between that shading normal and the detailed mesh's
 * normal where a ray from the centre through the pixel meets it. */

/* A sphere of S segments and R rings (the poles among them) has 2 S (R - 2)
 * triangles: 1,046,528 and 960. */
#define BAKE_SEGMENTS_HIGH 1024u
#define BAKE_RINGS_HIGH 513u
#define BAKE_SEGMENTS_LOW 32u
#define BAKE_RINGS_LOW 17u
#define BAKE_MAP_W 1024u
#define BAKE_MAP_H 512u
#define BAKE_AMPLITUDE 0.05

/* The bake's meshes are arrays of the sphere's shape (their segment counts
 * unused). */
typedef sphere_mesh bake_mesh;

static void bake_mesh_free(bake_mesh *m)
{
    sphere_free(m);
}

static tbn_mesh bake_mesh_view(const bake_mesh *m)
{
    return sphere_as_tbn(m, m->positions);
}

/* A lattice value from a full avalanche of the three coordinates, so that
 * no pattern of the integers shows through the noise. */
static double lattice3(int x, int y, int z)
{
    uint32_t h = (uint32_t)x * 0x8da6b343u ^ (uint32_t)y * 0xd8163841u ^ (uint32_t)z * 0xcb1ab31fu;
    h ^= h >> 16;
    h *= 0x7feb352du;
    h ^= h >> 15;
    h *= 0x846ca68bu;
    h ^= h >> 16;
    return (double)(h & 0xFFFFu) / 65535.0;
}

static double value_noise3(double x, double y, double z)
{
    int ix = (int)floor(x), iy = (int)floor(y), iz = (int)floor(z), k;
    double f[3] = { x - ix, y - iy, z - iz }, s[3], sum = 0;
    for (k = 0; k < 3; k++)
        s[k] = f[k] * f[k] * (3 - 2 * f[k]);
    for (k = 0; k < 8; k++) {
        double w = (k & 1 ? s[0] : 1 - s[0]) * (k & 2 ? s[1] : 1 - s[1]) * (k & 4 ? s[2] : 1 - s[2]);
        sum += w * lattice3(ix + (k & 1), iy + (k >> 1 & 1), iz + (k >> 2 & 1));
    }
    return sum;
}

/* The detailed radius along a unit direction: four octaves of noise, each
 * turned by one more step of a fixed rotation, so that the lattice's axes
 * do not line up into visible creases. */
static double bumpy_radius(const double d[3])
{
    /* A rotation by 1.1 radians about (1, 2, 3) / sqrt(14). */
    static const double turn[3][3] = { { 0.4926, -0.6365, 0.5935 },
                                       { 0.7926, 0.6097, -0.0040 },
                                       { -0.3593, 0.4724, 0.8049 } };
    static const double frequency[4] = { 2.5, 5.5, 11.5, 23.0 }, weight[4] = { 1.0, 0.55, 0.28, 0.14 };
    double p[3] = { d[0], d[1], d[2] }, sum = 0;
    int octave, k;
    for (octave = 0; octave < 4; octave++) {
        double q[3];
        for (k = 0; k < 3; k++)
            q[k] = turn[k][0] * p[0] + turn[k][1] * p[1] + turn[k][2] * p[2];
        memcpy(p, q, sizeof p);
        sum += weight[octave] * (value_noise3(frequency[octave] * p[0] + 17.0 * octave,
                                              frequency[octave] * p[1] + 5.0, frequency[octave] * p[2] + 9.0) -
                                 0.5);
    }
    return 1 + BAKE_AMPLITUDE * 2 * sum;
}

/* The sphere's direction at ring j of rings (0 and rings - 1 the poles) and
 * around-angle u in [0, 1], as sphere_point: u = 1/2 faces +z. */
static void ring_direction(unsigned j, unsigned rings, double u, double d[3])
{
    double phi = 2 * PI * (u - 0.5), theta = PI * j / (rings - 1);
    d[0] = sin(theta) * sin(phi);
    d[1] = cos(theta);
    d[2] = sin(theta) * cos(phi);
}

/* The detailed mesh: rings 1 .. rings - 2 of segments vertices each, and a
 * vertex at each pole; 2 segments (rings - 2) triangles. Normals are the
 * normalised sums of the triangles' area vectors. */
static int bake_build_high(bake_mesh *m, unsigned segments, unsigned rings)
{
    const unsigned inner = rings - 2;
    size_t k = 0, v, t;
    unsigned i, j;
    memset(m, 0, sizeof *m);
    m->vertex_count = (size_t)segments * inner + 2;
    m->index_count = (size_t)6 * segments * (inner - 1) + 6 * segments;
    m->positions = (float *)malloc(m->vertex_count * 3 * sizeof(float));
    m->normals = (float *)calloc(m->vertex_count * 3, sizeof(float));
    m->indices = (uint32_t *)malloc(m->index_count * sizeof(uint32_t));
    if (!m->positions || !m->normals || !m->indices)
        return -1;
    for (v = 0; v < m->vertex_count; v++) {
        double d[3], r;
        if (v + 2 >= m->vertex_count)
            ring_direction(v + 2 == m->vertex_count ? 0 : rings - 1, rings, 0, d);
        else
            ring_direction((unsigned)(v / segments) + 1, rings, (double)(v % segments) / segments, d);
        r = bumpy_radius(d);
        for (i = 0; i < 3; i++)
            m->positions[3 * v + i] = (float)(r * d[i]);
    }
    for (j = 0; j + 1 < inner; j++)
        for (i = 0; i < segments; i++) {
            uint32_t a = j * segments + i, b = j * segments + (i + 1) % segments, c = a + segments, e = b + segments;
            m->indices[k++] = a; m->indices[k++] = c; m->indices[k++] = b;
            m->indices[k++] = b; m->indices[k++] = c; m->indices[k++] = e;
        }
    for (i = 0; i < segments; i++) {
        uint32_t north = (uint32_t)m->vertex_count - 2, south = north + 1;
        uint32_t last = (inner - 1) * segments;
        m->indices[k++] = north; m->indices[k++] = i; m->indices[k++] = (i + 1) % segments;
        m->indices[k++] = last + i; m->indices[k++] = south; m->indices[k++] = last + (i + 1) % segments;
    }
    for (t = 0; t < m->index_count; t += 3) {
        const float *p0 = m->positions + 3 * m->indices[t], *p1 = m->positions + 3 * m->indices[t + 1];
        const float *p2 = m->positions + 3 * m->indices[t + 2];
        float e1[3] = { p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2] };
        float e2[3] = { p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2] };
        float n[3] = { e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0] };
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++)
                m->normals[3 * m->indices[t + i] + j] += n[j];
    }
    for (v = 0; v < m->vertex_count; v++)
        normalize3(m->normals + 3 * v);
    return 0;
}

/* The simple mesh: a UV sphere with the seam column duplicated (u = 0 and
 * 1) and each pole split into one vertex a segment, at the segment's middle
 * u, so that no triangle is degenerate; normals are the radial ones. */
static int bake_build_low(bake_mesh *m, unsigned segments, unsigned rings)
{
    const unsigned inner = rings - 2, row = segments + 1;
    const size_t ring_vertices = (size_t)row * inner;
    size_t k = 0, v;
    unsigned i, j;
    memset(m, 0, sizeof *m);
    m->vertex_count = ring_vertices + 2 * (size_t)segments;
    m->index_count = (size_t)6 * segments * (inner - 1) + 6 * segments;
    if (sphere_alloc(m) != 0)
        return -1;
    for (v = 0; v < m->vertex_count; v++) {
        double d[3], u;
        unsigned ring;
        if (v < ring_vertices) {
            ring = (unsigned)(v / row) + 1;
            u = (double)(v % row) / segments;
        } else {
            size_t p = v - ring_vertices;
            ring = p < segments ? 0 : rings - 1;
            u = ((double)(p % segments) + 0.5) / segments;
        }
        ring_direction(ring, rings, u, d);
        for (i = 0; i < 3; i++)
            m->positions[3 * v + i] = m->normals[3 * v + i] = (float)d[i];
        m->texcoords[2 * v] = (float)u;
        m->texcoords[2 * v + 1] = (float)ring / (float)(rings - 1);
    }
    for (j = 0; j + 1 < inner; j++)
        for (i = 0; i < segments; i++) {
            uint32_t a = j * row + i, b = a + 1, c = a + row, e = c + 1;
            m->indices[k++] = a; m->indices[k++] = c; m->indices[k++] = b;
            m->indices[k++] = b; m->indices[k++] = c; m->indices[k++] = e;
        }
    for (i = 0; i < segments; i++) {
        uint32_t north = (uint32_t)ring_vertices + i, south = north + segments, last = (inner - 1) * row;
        m->indices[k++] = north; m->indices[k++] = i; m->indices[k++] = i + 1;
        m->indices[k++] = last + i; m->indices[k++] = south; m->indices[k++] = last + i + 1;
    }
    return 0;
}

typedef struct bake_demo {
    tbn_surface low;
    tbn_mesh high;
    const tbn_texel *texels;
    const void *high_bvh;
    tbn_bake_options options;
    tbn_image map;
    tbn_status status;
} bake_demo;

static int bake_demo_rows(void *context, uint32_t row_begin, uint32_t row_end)
{
    bake_demo *b = (bake_demo *)context;
    tbn_status s = tbn_bake_rows(&b->low, b->texels, &b->high, b->high_bvh, &b->options, &b->map, NULL, NULL,
                                 row_begin, row_end, NULL);
    if (s != TBN_OK) {
        b->status = s;
        return 1;
    }
    return 0;
}

/* The orthographic view ray through panel pixel (x, y), toward -z. */
static int view_ray(const void *bvh, int x, int y, tbn_hit *hit)
{
    const float origin[3] = { (float)panel_to_world(x + 0.5), (float)-panel_to_world(y + 0.5), 4.0f };
    const float down[3] = { 0, 0, -1 };
    return tbn_bvh_raycast(bvh, origin, down, 0.0f, INFINITY, hit);
}

/* The barycentric blend of a per-vertex attribute of n floats. */
static void blend_vertices(const float *attr, unsigned n, const uint32_t *tri, const tbn_hit *hit, float *out)
{
    float w0 = 1 - hit->b1 - hit->b2;
    unsigned c;
    for (c = 0; c < n; c++)
        out[c] = w0 * attr[n * tri[0] + c] + hit->b1 * attr[n * tri[1] + c] + hit->b2 * attr[n * tri[2] + c];
}

static void cross3(const float a[3], const float b[3], float out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* An angle as a heat colour: black at 0, red, yellow, white from
 * BAKE_ERROR_WHITE degrees on. */
#define BAKE_ERROR_WHITE 2
static void heat(double degrees, unsigned char out[3])
{
    double t = fmin(fmax(degrees / BAKE_ERROR_WHITE, 0), 1) * 3;
    out[0] = (unsigned char)(255 * fmin(t, 1) + 0.5);
    out[1] = (unsigned char)(255 * fmin(fmax(t - 1, 0), 1) + 0.5);
    out[2] = (unsigned char)(255 * fmin(fmax(t - 2, 0), 1) + 0.5);
}

static double seconds_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int demo_bake(const char *dir, unsigned jobs)
{
    static const char *const labels[PANELS] = { "", "", "SIMPLE + BAKED MAP", "" };
    static const unsigned char ink[3] = { 235, 235, 235 };
    const size_t texels = (size_t)BAKE_MAP_W * BAKE_MAP_H;
    double start = seconds_now(), bake_seconds = 0, error_sum = 0, error_max = 0;
    size_t error_count = 0, high_size, low_size, mikk_size, dilate_size, i;
    bake_mesh high, low;
    bake_demo b;
    void *high_bvh = NULL, *low_bvh = NULL, *scratch = NULL;
    float *corner_tangents = NULL, *planes = NULL, *decoded = NULL;
    unsigned char *map_rgb = NULL;
    tbn_texel *texel_map = NULL;
    tbn_image channels[3];
    canvas cv;
    cli_pixels out;
    char text[64];
    int status = 1, x, y, c, p;

    memset(&b, 0, sizeof b);
    memset(&high, 0, sizeof high);
    memset(&low, 0, sizeof low);
    cv.width = PANEL * PANELS;
    cv.height = PANEL + LABEL_BAND;
    cv.rgb = (unsigned char *)malloc((size_t)cv.width * cv.height * 3);
    if (bake_build_high(&high, BAKE_SEGMENTS_HIGH, BAKE_RINGS_HIGH) != 0 ||
        bake_build_low(&low, BAKE_SEGMENTS_LOW, BAKE_RINGS_LOW) != 0 || !cv.rgb)
        goto out_of_memory;
    b.high = bake_mesh_view(&high);
    b.low.mesh = bake_mesh_view(&low);
    high_size = tbn_bvh_size(&b.high);
    low_size = tbn_bvh_size(&b.low.mesh);
    mikk_size = tbn_mikk_scratch_size(&b.low.mesh);
    dilate_size = tbn_texel_dilate_scratch_size(BAKE_MAP_W, BAKE_MAP_H);
    high_bvh = malloc(high_size);
    low_bvh = malloc(low_size);
    scratch = malloc(mikk_size > dilate_size ? mikk_size : dilate_size);
    corner_tangents = (float *)malloc(low.index_count * 4 * sizeof(float));
    texel_map = (tbn_texel *)malloc(texels * sizeof(tbn_texel));
    map_rgb = (unsigned char *)malloc(texels * 3);
    decoded = (float *)malloc(texels * 3 * sizeof(float));
    planes = (float *)malloc(texels * 3 * sizeof(float));
    if (!high_bvh || !low_bvh || !scratch || !corner_tangents || !texel_map || !map_rgb || !decoded || !planes)
        goto out_of_memory;

    /* The bake, as tbn bake does it: MikkTSpace tangents, the texel map
     * padded (the pole fans leave gaps between their UV triangles, which
     * bilinear filtering reads into), the detailed mesh's BVH, rows over
     * threads. Texels that no triangle reaches keep the flat normal. */
    bake_seconds = seconds_now();
    for (i = 0; i < texels; i++) {
        map_rgb[3 * i] = map_rgb[3 * i + 1] = 128;
        map_rgb[3 * i + 2] = 255;
    }
    if (tbn_mikk_tangents(&b.low.mesh, corner_tangents, scratch, mikk_size) != TBN_OK ||
        tbn_texel_map(&b.low.mesh, BAKE_MAP_W, BAKE_MAP_H, 0, BAKE_MAP_H, texel_map) != TBN_OK ||
        tbn_texel_dilate(&b.low.mesh, texel_map, BAKE_MAP_W, BAKE_MAP_H, 4, scratch, dilate_size) != TBN_OK ||
        tbn_bvh_build(&b.high, high_bvh, high_size) != TBN_OK ||
        tbn_bvh_build(&b.low.mesh, low_bvh, low_size) != TBN_OK) {
        fprintf(stderr, "tbn: demo: the bake's set-up failed\n");
        goto done;
    }
    b.low.tangents = corner_tangents;
    b.low.tangents_per_corner = 1;
    b.low.pixel_frame = TBN_PIXEL_MIKK;
    b.texels = texel_map;
    b.high_bvh = high_bvh;
    tbn_bake_options_default(&b.options);
    b.options.max_front = b.options.max_rear = (float)(3 * BAKE_AMPLITUDE);
    b.map.pixels = map_rgb;
    b.map.width = BAKE_MAP_W;
    b.map.height = BAKE_MAP_H;
    b.map.format = TBN_FORMAT_RGB8;
    b.status = TBN_OK;
    if (cli_run_rows(BAKE_MAP_H, jobs, bake_demo_rows, &b, NULL) != 0 || b.status != TBN_OK) {
        fprintf(stderr, "tbn: demo: the bake failed: %s\n", tbn_status_string(b.status));
        goto done;
    }
    bake_seconds = seconds_now() - bake_seconds;

    /* The map as three float planes for bilinear sampling. */
    if (tbn_decode_normals(TBN_ENC_UNORM8, map_rgb, texels, decoded, 0) != TBN_OK)
        goto done;
    for (c = 0; c < 3; c++) {
        for (i = 0; i < texels; i++)
            planes[(size_t)c * texels + i] = decoded[3 * i + (size_t)c];
        channels[c].pixels = planes + (size_t)c * texels;
        channels[c].width = BAKE_MAP_W;
        channels[c].height = BAKE_MAP_H;
        channels[c].row_stride = 0;
        channels[c].format = TBN_FORMAT_R32F;
    }

    for (i = 0; i < (size_t)cv.width * cv.height; i++) {
        size_t r = i / cv.width;
        unsigned char v = (unsigned char)(38 - 16 * r / cv.height);
        cv.rgb[3 * i] = cv.rgb[3 * i + 1] = cv.rgb[3 * i + 2] = v;
    }
    for (y = 0; y < PANEL; y++)
        for (x = 0; x < PANEL; x++) {
            tbn_hit hit, deep;
            float pos[3], n[3], uv[2], t[4], ts[3], bt[3], shaded[3], hn[3], w;
            unsigned char color[3];
            const uint32_t *tri;
            double angle;
            if (view_ray(high_bvh, x, y, &hit)) {
                tri = high.indices + 3 * (size_t)hit.triangle;
                blend_vertices(high.positions, 3, tri, &hit, pos);
                blend_vertices(high.normals, 3, tri, &hit, n);
                normalize3(n);
                shade(pos, n, color);
                put_pixel(&cv, 0, x, y, color);
            }
            if (!view_ray(low_bvh, x, y, &hit))
                continue;
            tri = low.indices + 3 * (size_t)hit.triangle;
            blend_vertices(low.positions, 3, tri, &hit, pos);
            blend_vertices(low.normals, 3, tri, &hit, n);
            blend_vertices(low.texcoords, 2, tri, &hit, uv);
            memcpy(shaded, n, sizeof shaded);
            normalize3(shaded);
            shade(pos, shaded, color);
            put_pixel(&cv, 1, x, y, color);
            /* MikkTSpace's pixel shader: N, T and w interpolated as they
             * are, B = w (N x T), n = normalize(x T + y B + z N); the map is
             * green up, so its stored y is -y. */
            for (c = 0; c < 4; c++)
                t[c] = (1 - hit.b1 - hit.b2) * corner_tangents[4 * (3 * (size_t)hit.triangle) + (size_t)c] +
                       hit.b1 * corner_tangents[4 * (3 * (size_t)hit.triangle + 1) + (size_t)c] +
                       hit.b2 * corner_tangents[4 * (3 * (size_t)hit.triangle + 2) + (size_t)c];
            w = t[3];
            cross3(n, t, bt);
            for (c = 0; c < 3; c++)
                ts[c] = tbn_sample_bilinear(&channels[c], uv[0], uv[1], TBN_WRAP_REPEAT, TBN_WRAP_CLAMP);
            ts[1] = -ts[1];
            for (c = 0; c < 3; c++)
                shaded[c] = ts[0] * t[c] + ts[1] * w * bt[c] + ts[2] * n[c];
            normalize3(shaded);
            shade(pos, shaded, color);
            put_pixel(&cv, 2, x, y, color);
            /* The detailed mesh's normal where the ray from the centre
             * through this point meets it. */
            if (!tbn_bvh_raycast(high_bvh, (const float[3]){ 0, 0, 0 }, pos, 0.0f, INFINITY, &deep))
                continue;
            blend_vertices(high.normals, 3, high.indices + 3 * (size_t)deep.triangle, &deep, hn);
            normalize3(hn);
            angle = acos(fmax(-1.0, fmin(1.0, (double)dot3(hn, shaded)))) * 180 / PI;
            error_sum += angle;
            error_max = fmax(error_max, angle);
            error_count++;
            heat(angle, color);
            put_pixel(&cv, 3, x, y, color);
        }
    for (p = 0; p < PANELS; p++) {
        int tw;
        if (p == 0)
            snprintf(text, sizeof text, "DETAILED %zu TRIS", high.index_count / 3);
        else if (p == 1)
            snprintf(text, sizeof text, "SIMPLE %zu TRIS", low.index_count / 3);
        else if (p == 3)
            snprintf(text, sizeof text, "ERROR 0-%d DEG MEAN %.2f", BAKE_ERROR_WHITE,
                     error_count ? error_sum / (double)error_count : 0.0);
        else
            snprintf(text, sizeof text, "%s", labels[p]);
        tw = cli_font_text_width(text, 2);
        cli_font_draw(cv.rgb, cv.width, cv.height, p * PANEL + (PANEL - tw) / 2, 8, 2, text, ink);
    }
    out.layout.width = cv.width;
    out.layout.height = cv.height;
    out.layout.channels = 3;
    out.layout.bit_depth = 8;
    out.data = cv.rgb;
    if (write_png(dir, "bake.png", &out) != 0)
        goto done;
    if (!cli_is_quiet())
        printf("bake: %zu triangles into %zu, a %ux%u map in %.2f s (%u threads); mean error %.2f degrees, "
               "max %.1f, over %zu pixels; %.2f s in all\n",
               high.index_count / 3, low.index_count / 3, BAKE_MAP_W, BAKE_MAP_H, bake_seconds, jobs,
               error_count ? error_sum / (double)error_count : 0.0, error_max, error_count, seconds_now() - start);
    status = 0;
    goto done;

out_of_memory:
    fprintf(stderr, "tbn: demo: out of memory\n");
done:
    bake_mesh_free(&high);
    bake_mesh_free(&low);
    free(high_bvh);
    free(low_bvh);
    free(scratch);
    free(corner_tangents);
    free(texel_map);
    free(map_rgb);
    free(decoded);
    free(planes);
    free(cv.rgb);
    return status;
}

static const char usage[] =
    "usage: tbn demo [-o DIR] [-j N] [-q]\n"
    "Writes height.png (a procedural height field), normal.png (its normal map), spheres.png\n"
    "(four spheres: plain, bump-mapped, normal-mapped, displaced) and bake.png (a detailed sphere\n"
    "baked into a simple one's normal map, and the error) into DIR.\n"
    "  -o, --output-dir DIR  the folder, made if missing (default: the current folder)\n"
    "  -j, --jobs N     threads for the bake (default: the online cores)\n"
    "  -q, --quiet      do not list the files written\n"
    "  -h, --help       this text\n";

static const cli_option options[] = { CLI_OPTION_HELP, CLI_OPTION_QUIET, CLI_OPTION_OUTPUT_DIR,
                                      { "jobs", 'j', 1, CLI_OPT_JOBS }, CLI_OPTIONS_END };

static int on_option(void *context, int id, const char *value)
{
    (void)context;
    (void)value;
    return cli_usage_error("demo", "internal error: option %d", id);
}

int cli_cmd_demo(int argc, char **argv)
{
    cli_common common;
    struct stat st;
    const char *dir;
    int r, operands;
    r = cli_parse("demo", usage, options, argc, argv, on_option, NULL, &common, &operands);
    if (r != 0)
        return r == CLI_PARSE_HELP ? CLI_EXIT_OK : r;
    if (operands > 0)
        return cli_usage_error("demo", "takes no operands, but got '%s' (the folder is -o DIR)", argv[0]);
    dir = common.output_dir ? common.output_dir : ".";
    if (mkdir(dir, 0777) != 0 && (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)))
        return cli_fail("demo: %s is not a folder and cannot be made one", dir);
    return demo_run(dir) == 0 && demo_bake(dir, common.jobs) == 0 ? CLI_EXIT_OK : CLI_EXIT_FAILURE;
}
