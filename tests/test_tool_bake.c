/* tbn bake: low and high meshes written as OBJ, the command run on them,
 * and its maps against what the geometry gives by hand: a flat high mesh
 * bakes to the flat colour, a tilted one to its slope's colour and its
 * heights; rays that stop short miss, and the averaged cage finds what a
 * split-normal cube's rays miss. */
#define _POSIX_C_SOURCE 200809L
#include <config.h>

#include <math.h>
#include <png.h>

#include "tool_run.h"

enum { S = 16 };

/* The low mesh: the plane z = 0, x and y in [0, 1], over the UV square, or
 * with half its left over the left half (OBJ's v runs up, so v = 1 - y puts
 * y = 0 on row 0). T is +x, B is +y, N is +z. */
static void write_low_quad(const char *name, double u_max)
{
    FILE *f = fopen(path_in(name), "w");
    ck_assert_ptr_nonnull(f);
    fprintf(f, "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 1\nvt %g 1\nvt 0 0\nvt %g 0\nvn 0 0 1\n"
               "f 1/1/1 2/2/1 4/4/1\nf 1/1/1 4/4/1 3/3/1\n", u_max, u_max);
    fclose(f);
}

/* The high mesh: an n x n grid over [-0.25, 1.25]^2 of the plane
 * z = a x + b y + c, one normal, no texture coordinates. */
static void write_high_plane(const char *name, double a, double b, double c)
{
    FILE *f = fopen(path_in(name), "w");
    const int n = 12;
    double len = sqrt(a * a + b * b + 1);
    int i, j;
    ck_assert_ptr_nonnull(f);
    for (j = 0; j <= n; j++)
        for (i = 0; i <= n; i++) {
            double x = -0.25 + 1.5 * i / n, y = -0.25 + 1.5 * j / n;
            fprintf(f, "v %.17g %.17g %.17g\n", x, y, a * x + b * y + c);
        }
    fprintf(f, "vn %.17g %.17g %.17g\n", -a / len, -b / len, 1 / len);
    for (j = 0; j < n; j++)
        for (i = 0; i < n; i++) {
            int v0 = j * (n + 1) + i + 1, v1 = v0 + 1, v2 = v0 + n + 1, v3 = v2 + 1;
            fprintf(f, "f %d//1 %d//1 %d//1\nf %d//1 %d//1 %d//1\n", v0, v1, v3, v0, v3, v2);
        }
    fclose(f);
}

/* The code a unorm channel stores for c in [-1, 1]: halves up. */
static unsigned unorm8(double c)
{
    return (unsigned)floor((0.5 * c + 0.5) * 255 + 0.5);
}

static void read_map(const char *name, cli_pixels *p, unsigned channels, unsigned depth)
{
    read_png_or_die(name, p);
    ck_assert_uint_eq(p->layout.width, S);
    ck_assert_uint_eq(p->layout.height, S);
    ck_assert_uint_eq(p->layout.channels, channels);
    ck_assert_uint_eq(p->layout.bit_depth, depth);
}

/* The text of a PNG's tEXt chunk keyword, through libpng itself. */
static int text_chunk(const char *name, const char *keyword, char *out, size_t size)
{
    FILE *f = fopen(path_in(name), "rb");
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png_create_info_struct(png);
    png_textp texts;
    int count, i, found = 0;
    ck_assert_ptr_nonnull(f);
    if (setjmp(png_jmpbuf(png)))
        ck_abort_msg("%s: not a PNG", name);
    png_init_io(png, f);
    png_read_info(png, info);
    count = png_get_text(png, info, &texts, NULL);
    for (i = 0; i < count; i++)
        if (strcmp(texts[i].key, keyword) == 0) {
            snprintf(out, size, "%s", texts[i].text);
            found = 1;
        }
    png_destroy_read_struct(&png, &info, NULL);
    fclose(f);
    return found;
}

START_TEST(flat_high_bakes_flat)
{
    cli_pixels n, o, a;
    uint32_t x, y;
    make_work_dir();
    write_low_quad("low.obj", 1);
    write_low_quad("half.obj", 0.5);
    write_high_plane("high.obj", 0, 0, 0);
    ck_assert_int_eq(run_tool("bake --high high.obj --low low.obj --size 16 -o n.png --object-space o.png"), 0);
    /* The left half and 3 texels of padding; alpha is the coverage. */
    ck_assert_int_eq(run_tool("bake --high high.obj --low half.obj --size=16 --format rgba8 --padding 3 "
                              "-j 2 -o a.png"), 0);
    read_map("n.png", &n, 3, 8);
    read_map("o.png", &o, 3, 8);
    read_map("a.png", &a, 4, 8);
    for (y = 0; y < S; y++)
        for (x = 0; x < S; x++) {
            const unsigned char *pn = n.data + 3 * (y * S + x), *po = o.data + 3 * (y * S + x);
            const unsigned char *pa = a.data + 4 * (y * S + x);
            ck_assert(pn[0] == 128 && pn[1] == 128 && pn[2] == 255);
            ck_assert(po[0] == 128 && po[1] == 128 && po[2] == 255);
            /* Beyond the padding the flat colour too, but transparent. */
            ck_assert(pa[0] == 128 && pa[1] == 128 && pa[2] == 255);
            ck_assert_uint_eq(pa[3], x < 8 + 3 ? 255 : 0);
        }
    cli_pixels_free(&n);
    cli_pixels_free(&o);
    cli_pixels_free(&a);
    /* 16 bits: flat is 32768 32768 65535, in tangent and object space; the
     * two-channel layouts are RGB with blue 0. */
    ck_assert_int_eq(run_tool("bake --high high.obj --low low.obj --size 16 --format rgb16 -o n16.png "
                              "--object-space o16.png"), 0);
    ck_assert_int_eq(run_tool("bake --high high.obj --low low.obj --size 16 --format rg8 -o rg.png"), 0);
    read_map("n16.png", &n, 3, 16);
    read_map("o16.png", &o, 3, 16);
    read_map("rg.png", &a, 3, 8);
    for (x = 0; x < S * S; x++) {
        ck_assert(cli_png_sample(n.data, 3 * x, 16) == 32768 && cli_png_sample(n.data, 3 * x + 1, 16) == 32768 &&
                  cli_png_sample(n.data, 3 * x + 2, 16) == 65535);
        ck_assert(cli_png_sample(o.data, 3 * x, 16) == 32768 && cli_png_sample(o.data, 3 * x + 1, 16) == 32768 &&
                  cli_png_sample(o.data, 3 * x + 2, 16) == 65535);
        ck_assert(a.data[3 * x] == 128 && a.data[3 * x + 1] == 128 && a.data[3 * x + 2] == 0);
    }
    cli_pixels_free(&n);
    cli_pixels_free(&o);
    cli_pixels_free(&a);
    remove_work_dir();
}
END_TEST

/* The plane z = 0.2 y + 0.05 over the low quad: n = (0, -0.2, 1) / |.|,
 * which in the identity frame is n itself; green up stores -y. Its height
 * over texel row r is 0.05 + 0.2 (r + 0.5) / 16. */
static double tilted_height(uint32_t row)
{
    return 0.05 + 0.2 * (row + 0.5) / S;
}

/* The floats of a one-channel scanline OpenEXR, read by its specification:
 * magic, version, attributes up to an empty name, one offset a row, and
 * blocks of y, size and samples. Checks the attributes the command writes. */
static void read_exr(const char *name, float *values, uint32_t width, uint32_t height)
{
    unsigned char buf[1 << 16];
    FILE *f = fopen(path_in(name), "rb");
    size_t len, p = 8, y;
    int has_channels = 0, has_window = 0, has_compression = 0;
    ck_assert_ptr_nonnull(f);
    len = fread(buf, 1, sizeof buf, f);
    fclose(f);
    ck_assert(len > 8 && buf[0] == 0x76 && buf[1] == 0x2f && buf[2] == 0x31 && buf[3] == 0x01);
    ck_assert(buf[4] == 2 && buf[5] == 0 && buf[6] == 0 && buf[7] == 0); /* single-part scanline */
    while (buf[p] != 0) {
        const char *attr = (const char *)buf + p, *type;
        uint32_t size;
        p += strlen(attr) + 1;
        type = (const char *)buf + p;
        p += strlen(type) + 1;
        size = (uint32_t)buf[p] | (uint32_t)buf[p + 1] << 8 | (uint32_t)buf[p + 2] << 16 | (uint32_t)buf[p + 3] << 24;
        p += 4;
        if (strcmp(attr, "channels") == 0) {
            int32_t type_code;
            /* One channel Y of pixel type 2 (FLOAT), sampling 1 1. */
            ck_assert_str_eq(type, "chlist");
            ck_assert_uint_eq(size, 19);
            ck_assert_str_eq((const char *)buf + p, "Y");
            memcpy(&type_code, buf + p + 2, 4);
            ck_assert_int_eq(type_code, 2);
            has_channels = 1;
        } else if (strcmp(attr, "dataWindow") == 0) {
            int32_t box[4];
            memcpy(box, buf + p, 16);
            ck_assert(box[0] == 0 && box[1] == 0 && box[2] == (int32_t)width - 1 && box[3] == (int32_t)height - 1);
            has_window = 1;
        } else if (strcmp(attr, "compression") == 0) {
            ck_assert_uint_eq(buf[p], 0);
            has_compression = 1;
        }
        p += size;
        ck_assert(p < len);
    }
    ck_assert(has_channels && has_window && has_compression);
    p++;
    for (y = 0; y < height; y++) {
        uint64_t offset;
        int32_t row, bytes;
        memcpy(&offset, buf + p + 8 * y, 8);
        ck_assert(offset + 8 + 4 * width <= len);
        memcpy(&row, buf + offset, 4);
        memcpy(&bytes, buf + offset + 4, 4);
        ck_assert_int_eq(row, (int32_t)y);
        ck_assert_int_eq(bytes, (int32_t)(4 * width));
        memcpy(values + y * width, buf + offset + 8, 4 * width);
    }
}

START_TEST(tilted_plane_colour_and_height)
{
    const double len = sqrt(1.04);
    cli_pixels up, down, d;
    char range[128];
    double lo, hi;
    float exr[S * S];
    uint32_t x, y;
    make_work_dir();
    write_low_quad("low.obj", 1);
    write_high_plane("tilt.obj", 0, 0.2, 0.05);
    ck_assert_int_eq(run_tool("bake --high tilt.obj --low low.obj --size 16 --front 0.5 --rear 0.5 -o up.png "
                              "--displacement d.png"), 0);
    ck_assert_int_eq(run_tool("bake --high tilt.obj --low low.obj --size 16 --front 0.5 --rear 0.5 --green down "
                              "--pixel-frame orthonormal -o down.png --displacement d.exr -q"), 0);
    read_map("up.png", &up, 3, 8);
    read_map("down.png", &down, 3, 8);
    read_map("d.png", &d, 1, 16);
    ck_assert(text_chunk("d.png", "displacement-range", range, sizeof range));
    ck_assert_int_eq(sscanf(range, "%lf %lf", &lo, &hi), 2);
    ck_assert_double_eq_tol(lo, tilted_height(0), 1e-6);
    ck_assert_double_eq_tol(hi, tilted_height(S - 1), 1e-6);
    read_exr("d.exr", exr, S, S);
    for (y = 0; y < S; y++)
        for (x = 0; x < S; x++) {
            const unsigned char *pu = up.data + 3 * (y * S + x), *pd = down.data + 3 * (y * S + x);
            unsigned code = cli_png_sample(d.data, y * S + x, 16);
            ck_assert_uint_eq(pu[0], unorm8(0));
            ck_assert_uint_eq(pu[1], unorm8(0.2 / len));
            ck_assert_uint_eq(pu[2], unorm8(1 / len));
            ck_assert_uint_eq(pd[0], unorm8(0));
            ck_assert_uint_eq(pd[1], unorm8(-0.2 / len));
            ck_assert_uint_eq(pd[2], unorm8(1 / len));
            ck_assert_double_eq_tol(lo + (hi - lo) * code / 65535.0, tilted_height(y), (hi - lo) / 65535.0);
            ck_assert_double_eq_tol(exr[y * S + x], tilted_height(y), 1e-6);
        }
    /* -q: nothing on standard output; the report names the range. */
    {
        char out[512];
        read_text("out", out, sizeof out);
        ck_assert_str_eq(out, "");
        ck_assert_int_eq(run_tool("bake --high tilt.obj --low low.obj --size 16 --front 0.5 --rear 0.5 "
                                  "--displacement d.png"), 0);
        read_text("out", out, sizeof out);
        ck_assert_msg(strstr(out, "0 of 256 texels missed") != NULL, "%s", out);
        ck_assert_msg(strstr(out, range) != NULL || strstr(out, "displacement from") != NULL, "%s", out);
    }
    /* --supersample 4: 16 rays a texel, all on the one tilted face, so the
     * same colours; the heights, linear in the row, average to the centre's. */
    {
        cli_pixels ss;
        float exr_ss[S * S];
        ck_assert_int_eq(run_tool("bake --high tilt.obj --low low.obj --size 16 --front 0.5 --rear 0.5 "
                                  "--supersample 4 -o ss.png --displacement ss.exr -q"), 0);
        read_map("ss.png", &ss, 3, 8);
        read_exr("ss.exr", exr_ss, S, S);
        ck_assert(memcmp(ss.data, up.data, 3 * S * S) == 0);
        for (y = 0; y < S; y++)
            for (x = 0; x < S; x++)
                ck_assert_double_eq_tol(exr_ss[y * S + x], tilted_height(y), 1e-6);
        cli_pixels_free(&ss);
    }
    /* An independent reader when the machine has one (OpenEXR's own tools). */
    if (system("command -v exrheader >/dev/null 2>&1") == 0) {
        char command[1024];
        snprintf(command, sizeof command,
                 "cd '%s' && exrheader d.exr > exr.txt && grep -q 'Y, 32-bit floating-point' exr.txt && "
                 "grep -q '(0 0) - (15 15)' exr.txt && grep -q 'compression.*none' exr.txt", work_dir);
        ck_assert_msg(system(command) == 0, "exrheader does not read d.exr as written");
    }
    cli_pixels_free(&up);
    cli_pixels_free(&down);
    cli_pixels_free(&d);
    remove_work_dir();
}
END_TEST

START_TEST(short_rays_miss)
{
    cli_pixels m;
    char out[512];
    uint32_t i;
    make_work_dir();
    write_low_quad("low.obj", 1);
    write_high_plane("deep.obj", 0, 0, -0.3);
    ck_assert_int_eq(run_tool("bake --high deep.obj --low low.obj --size 16 --front 0.1 --rear 0.1 -o n.png "
                              "--misses m.png"), 0);
    read_text("out", out, sizeof out);
    ck_assert_msg(strstr(out, "256 of 256 texels missed") != NULL, "%s", out);
    read_map("m.png", &m, 3, 8);
    for (i = 0; i < S * S; i++) /* every ray missed: full magenta */
        ck_assert(m.data[3 * i] == 255 && m.data[3 * i + 1] == 0 && m.data[3 * i + 2] == 255);
    cli_pixels_free(&m);
    ck_assert_int_eq(run_tool("bake --high deep.obj --low low.obj --size 16 --front 0.1 --rear 0.4 -o n.png "
                              "--misses m.png"), 0);
    read_text("out", out, sizeof out);
    ck_assert_msg(strstr(out, "0 of 256 texels missed") != NULL, "%s", out);
    read_map("m.png", &m, 3, 8);
    for (i = 0; i < S * S; i++) /* all island, no miss */
        ck_assert(m.data[3 * i] == 128 && m.data[3 * i + 1] == 128 && m.data[3 * i + 2] == 128);
    cli_pixels_free(&m);
    remove_work_dir();
}
END_TEST

/* The cube [-1, 1]^3 with a normal a face (24 vertices), its faces in a
 * 3 x 2 atlas of UV cells with a gap between them. */
static void write_low_cube(const char *name)
{
    FILE *f = fopen(path_in(name), "w");
    int face, k;
    ck_assert_ptr_nonnull(f);
    for (face = 0; face < 6; face++) {
        int axis = face / 2;
        double sign = face % 2 ? -1 : 1;
        double cu = (face % 3) / 3.0, cv = (face / 3) / 2.0;
        for (k = 0; k < 4; k++) {
            double a = k & 1 ? 1 : -1, b = k & 2 ? 1 : -1, p[3];
            p[axis] = sign;
            p[(axis + 1) % 3] = a * sign;
            p[(axis + 2) % 3] = b;
            fprintf(f, "v %g %g %g\nvt %.17g %.17g\n", p[0], p[1], p[2], cu + (0.5 + 0.4 * a) / 3.0,
                    cv + (0.5 + 0.4 * b) / 2.0);
        }
        fprintf(f, "vn %g %g %g\n", axis == 0 ? sign : 0.0, axis == 1 ? sign : 0.0, axis == 2 ? sign : 0.0);
        fprintf(f, "f %d/%d/%d %d/%d/%d %d/%d/%d\nf %d/%d/%d %d/%d/%d %d/%d/%d\n", 4 * face + 1, 4 * face + 1,
                face + 1, 4 * face + 2, 4 * face + 2, face + 1, 4 * face + 4, 4 * face + 4, face + 1, 4 * face + 1,
                4 * face + 1, face + 1, 4 * face + 4, 4 * face + 4, face + 1, 4 * face + 3, 4 * face + 3, face + 1);
    }
    fclose(f);
}

/* The same cube with edges and corners rounded (radius 0.3, faces still at
 * +-1) and a few bumps: the columns above the low cube's edges hold no
 * surface, so rays along the faces' normals there miss. */
static void write_high_rounded_cube(const char *name)
{
    FILE *f = fopen(path_in(name), "w");
    const int n = 24;
    int face, i, j;
    ck_assert_ptr_nonnull(f);
    for (face = 0; face < 6; face++) {
        int axis = face / 2;
        double sign = face % 2 ? -1 : 1;
        for (j = 0; j <= n; j++)
            for (i = 0; i <= n; i++) {
                double p[3], q[3], d[3], dl, bump;
                int c;
                p[axis] = sign;
                p[(axis + 1) % 3] = (-1 + 2.0 * i / n) * sign;
                p[(axis + 2) % 3] = -1 + 2.0 * j / n;
                for (c = 0; c < 3; c++) {
                    q[c] = p[c] < -0.7 ? -0.7 : p[c] > 0.7 ? 0.7 : p[c];
                    d[c] = p[c] - q[c];
                }
                dl = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                bump = 0.3 + 0.02 * sin(5 * p[0]) * sin(4 * p[1]) * sin(3 * p[2] + 1);
                fprintf(f, "v %.17g %.17g %.17g\nvn %.17g %.17g %.17g\n", q[0] + bump * d[0] / dl,
                        q[1] + bump * d[1] / dl, q[2] + bump * d[2] / dl, d[0] / dl, d[1] / dl, d[2] / dl);
            }
        for (j = 0; j < n; j++)
            for (i = 0; i < n; i++) {
                int v0 = face * (n + 1) * (n + 1) + j * (n + 1) + i + 1, v1 = v0 + 1, v2 = v0 + n + 1, v3 = v2 + 1;
                fprintf(f, "f %d//%d %d//%d %d//%d\nf %d//%d %d//%d %d//%d\n", v0, v0, v1, v1, v3, v3, v0, v0, v3,
                        v3, v2, v2);
            }
    }
    fclose(f);
}

START_TEST(average_rays_close_the_gaps)
{
    cli_pixels j1, j2;
    char out[512];
    size_t missed = 0, baked = 0;
    make_work_dir();
    write_low_cube("cube.obj");
    write_high_rounded_cube("round.obj");
    ck_assert_int_eq(run_tool("bake --high round.obj --low cube.obj --size 16 --front 0.3 --rear 0.3 -o n.png"), 0);
    read_text("out", out, sizeof out);
    ck_assert_msg(sscanf(out, "tbn: bake: %zu of %zu texels missed", &missed, &baked) == 2, "%s", out);
    ck_assert_msg(missed > 0, "%s", out);
    ck_assert_int_eq(run_tool("bake --high round.obj --low cube.obj --size 16 --front 0.3 --rear 0.3 "
                              "--average-rays -j1 -o j1.png"), 0);
    read_text("out", out, sizeof out);
    ck_assert_msg(strstr(out, " 0 of ") != NULL, "%s", out);
    /* Threads split the rows; the bytes do not change. */
    ck_assert_int_eq(run_tool("bake --high round.obj --low cube.obj --size 16 --front 0.3 --rear 0.3 "
                              "--average-rays -j2 -o j2.png --tangents-from-file"), 0);
    read_map("j1.png", &j1, 3, 8);
    read_map("j2.png", &j2, 3, 8);
    ck_assert_int_eq(memcmp(j1.data, j2.data, S * S * 3), 0);
    cli_pixels_free(&j1);
    cli_pixels_free(&j2);
    remove_work_dir();
}
END_TEST

/* The quad of write_low_quad as glTF (v = 1 - y: glTF's v runs down the
 * image), with a TANGENT attribute that MikkTSpace would not give: T =
 * (1, 1, 0) / sqrt 2, w = +1, so the file's bitangent w (N x T) is
 * (-1, 1, 0) / sqrt 2. */
static void write_gltf_quad(void)
{
    const float r = (float)(1 / sqrt(2.0));
    const float data[] = { 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0,                  /* positions */
                           0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1,                  /* normals */
                           r, r, 0, 1, r, r, 0, 1, r, r, 0, 1, r, r, 0, 1,      /* tangents */
                           0, 1, 1, 1, 0, 0, 1, 0 };                            /* texture coordinates */
    const uint16_t indices[] = { 0, 1, 3, 0, 3, 2 };
    FILE *f = fopen(path_in("quad.bin"), "wb");
    ck_assert_ptr_nonnull(f);
    ck_assert_uint_eq(fwrite(data, sizeof data, 1, f), 1);
    ck_assert_uint_eq(fwrite(indices, sizeof indices, 1, f), 1);
    fclose(f);
    f = fopen(path_in("quad.gltf"), "w");
    ck_assert_ptr_nonnull(f);
    fputs("{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
          "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":1,\"TANGENT\":2,"
          "\"TEXCOORD_0\":3},\"indices\":4}]}],"
          "\"buffers\":[{\"byteLength\":204,\"uri\":\"quad.bin\"}],"
          "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":48},"
          "{\"buffer\":0,\"byteOffset\":48,\"byteLength\":48},{\"buffer\":0,\"byteOffset\":96,\"byteLength\":64},"
          "{\"buffer\":0,\"byteOffset\":160,\"byteLength\":32},{\"buffer\":0,\"byteOffset\":192,\"byteLength\":12}],"
          "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\","
          "\"min\":[0,0,0],\"max\":[1,1,0]},"
          "{\"bufferView\":1,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\"},"
          "{\"bufferView\":2,\"componentType\":5126,\"count\":4,\"type\":\"VEC4\"},"
          "{\"bufferView\":3,\"componentType\":5126,\"count\":4,\"type\":\"VEC2\"},"
          "{\"bufferView\":4,\"componentType\":5123,\"count\":6,\"type\":\"SCALAR\"}]}\n", f);
    fclose(f);
}

/* The tilted plane of tilted_plane_colour_and_height under the glTF quad.
 * MikkTSpace: T = +x and, v running up the quad, B = -y (w = -1), so the
 * map's green is -(n . B) = -0.2 / |n|. The file's tangents: T = (1, 1, 0)
 * / sqrt 2 and B = w (N x T) with w = -1, the file's bitangent pointing up
 * the image: B = (1, -1, 0) / sqrt 2; n . T = -0.2 / sqrt 2 / |n| and the
 * green -(n . B) the same. */
START_TEST(tangents_from_the_file)
{
    const double len = sqrt(1.04), d = 0.2 / sqrt(2.0) / len;
    cli_pixels mikk, file;
    char out[512];
    make_work_dir();
    write_gltf_quad();
    write_high_plane("tilt.obj", 0, 0.2, 0.05);
    ck_assert_int_eq(run_tool("bake --high tilt.obj --low quad.gltf --size 16 --front 0.5 --rear 0.5 -o mikk.png"),
                     0);
    ck_assert_int_eq(run_tool("bake --high tilt.obj --low quad.gltf --size 16 --front 0.5 --rear 0.5 "
                              "--tangents-from-file -o file.png"), 0);
    read_text("out", out, sizeof out);
    ck_assert_msg(strstr(out, "no tangents") == NULL, "%s", out);
    read_map("mikk.png", &mikk, 3, 8);
    read_map("file.png", &file, 3, 8);
    ck_assert_uint_eq(mikk.data[0], unorm8(0));
    ck_assert_uint_eq(mikk.data[1], unorm8(-0.2 / len));
    ck_assert_uint_eq(mikk.data[2], unorm8(1 / len));
    ck_assert_uint_eq(file.data[0], unorm8(-d));
    ck_assert_uint_eq(file.data[1], unorm8(-d));
    ck_assert_uint_eq(file.data[2], unorm8(1 / len));
    cli_pixels_free(&mikk);
    cli_pixels_free(&file);
    /* An OBJ has no tangents: MikkTSpace's, with a note. */
    write_low_quad("low.obj", 1);
    ck_assert_int_eq(run_tool("bake --high tilt.obj --low low.obj --size 16 --tangents-from-file -o n.png"), 0);
    read_text("out", out, sizeof out);
    ck_assert_msg(strstr(out, "no tangents") != NULL, "%s", out);
    remove_work_dir();
}
END_TEST

START_TEST(bake_errors_are_one_line)
{
    /* Usage errors exit 2, failures of the work 1. */
    static const struct { const char *args, *mentions; int status; } cases[] = {
        { "bake --low low.obj --size 16 -o n.png", "--high", 2 },
        { "bake --high high.obj --size 16 -o n.png", "--low", 2 },
        { "bake --high high.obj --low low.obj -o n.png", "--size", 2 },
        { "bake --high high.obj --low low.obj --size 16", "output", 2 },
        { "bake --high high.obj --low low.obj --size 0 -o n.png", "--size", 2 },
        { "bake --high high.obj --low low.obj --size big -o n.png", "big", 2 },
        { "bake --high high.obj --low low.obj --size 16 --front -1 -o n.png", "--front", 2 },
        { "bake --high high.obj --low low.obj --size 16 --rear nan -o n.png", "--rear", 2 },
        { "bake --high high.obj --low low.obj --size 16 --green left -o n.png", "left", 2 },
        { "bake --high high.obj --low low.obj --size 16 --pixel-frame unity -o n.png", "unity", 2 },
        { "bake --high high.obj --low low.obj --size 16 --supersample 17 -o n.png", "--supersample", 2 },
        { "bake --high high.obj --low low.obj --size 16 --format rgb32 -o n.png", "rgb32", 2 },
        { "bake --high high.obj --low low.obj --size 16 --padding", "--padding", 2 },
        { "bake --high high.obj --low low.obj --size 16 -o n.png extra.png", "extra.png", 2 },
        { "bake --high high.obj --low low.obj --size 16 -o - --misses - > o", "standard output", 2 },
        { "bake --high high.obj --low low.obj --size 16 -o n.png --misses n.png", "n.png", 2 },
        { "bake --high high.obj --low low.obj --size 16 --frobnicate -o n.png", "frobnicate", 2 },
        { "bake --high missing.obj --low low.obj --size 16 -o n.png", "missing.obj", 1 },
        { "bake --high high.obj --low high.obj --size 16 -o n.png", "texture coordinates", 1 },
        { "bake --high high.obj --low low.obj --size 16 -o n.tga", ".png", 1 },
        { "bake --high high.obj --low low.obj --size 16 --displacement d.tif", ".exr", 1 },
        { "bake --high high.obj --low low.obj --size 16 --object-space o.exr", ".png", 1 },
        { "bake --high high.obj --low low.obj --size 64 --max-pixels 4000 -o n.png", "--max-pixels", 1 },
    };
    size_t i;
    make_work_dir();
    write_low_quad("low.obj", 1);
    write_high_plane("high.obj", 0, 0, 0);
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        ck_assert_msg(run_tool(cases[i].args) == cases[i].status, "%s: expected exit %d", cases[i].args,
                      cases[i].status);
        assert_one_line_error(cases[i].mentions);
    }
    ck_assert_int_ne(access(path_in("n.png"), F_OK), 0);
    ck_assert_int_ne(access(path_in("n.tga"), F_OK), 0);
    ck_assert_int_eq(run_tool("bake --help"), 0);
    /* Standard output carries the PNG; the report goes to standard error. */
    {
        cli_pixels p;
        char err[512];
        ck_assert_int_eq(run_tool("bake --high high.obj --low low.obj --size 16 -o -"), 0);
        read_map("out", &p, 3, 8);
        ck_assert(p.data[0] == 128 && p.data[1] == 128 && p.data[2] == 255);
        cli_pixels_free(&p);
        read_text("err", err, sizeof err);
        ck_assert_msg(strstr(err, "0 of 256 texels missed") != NULL, "%s", err);
    }
    remove_work_dir();
}
END_TEST

static Suite *bake_suite(void)
{
    Suite *s = suite_create("tool_bake");
    TCase *core = tcase_create("core");
    TCase *limits = tcase_create("limits");
    tcase_set_timeout(core, 60);
    tcase_set_timeout(limits, 60);
    tcase_add_test(core, flat_high_bakes_flat);
    tcase_add_test(core, tilted_plane_colour_and_height);
    tcase_add_test(core, short_rays_miss);
    tcase_add_test(core, average_rays_close_the_gaps);
    tcase_add_test(core, tangents_from_the_file);
    tcase_add_test(limits, bake_errors_are_one_line);
    suite_add_tcase(s, core);
    suite_add_tcase(s, limits);
    return s;
}

int main(void)
{
    return test_run_suite(bake_suite());
}
