/* tbn space: a quad mesh written as OBJ, object- and tangent-space maps as
 * PNG, and the command's output against what the mesh implies by hand. */
#define _POSIX_C_SOURCE 200809L
#include <config.h>

#include "tool_run.h"

/* The plane z = 0, x and y in [0, 1], over the left half of the image:
 * OBJ's v runs up, so v = 1 - y puts y = 0 on row 0. T is +x (u grows with
 * x), B is +y (v, down the image, grows with y), N is +z. */
static void write_quad(void)
{
    FILE *f = fopen(path_in("quad.obj"), "w");
    ck_assert_ptr_nonnull(f);
    fputs("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
          "vt 0 1\nvt 0.5 1\nvt 0 0\nvt 0.5 0\nvn 0 0 1\n"
          "f 1/1/1 2/2/1 4/4/1\nf 1/1/1 4/4/1 3/3/1\n", f);
    fclose(f);
}

enum { W = 32, H = 16 };

static void write_rgb(const char *name, unsigned r, unsigned g, unsigned b)
{
    unsigned char px[W * H * 3];
    size_t i;
    for (i = 0; i < W * H; i++) {
        px[3 * i] = (unsigned char)r;
        px[3 * i + 1] = (unsigned char)g;
        px[3 * i + 2] = (unsigned char)b;
    }
    write_png_or_die(name, px, W, H, 3, 8);
}

static void read_rgb(const char *name, cli_pixels *p)
{
    read_png_or_die(name, p);
    ck_assert_uint_eq(p->layout.width, W);
    ck_assert_uint_eq(p->layout.height, H);
    ck_assert_uint_eq(p->layout.channels, 3);
}

START_TEST(object_to_tangent_and_back)
{
    cli_pixels t, back, down;
    uint32_t x, y;
    make_work_dir();
    write_quad();
    /* n = (0.6, 0, 0.8) as 0.5 n + 0.5: 204, 128, 230. */
    write_rgb("obj.png", 204, 128, 230);
    ck_assert_int_eq(run_tool("space --mesh quad.obj --to tangent obj.png tan.png"), 0);
    ck_assert_int_eq(run_tool("space --mesh quad.obj --to tangent --green down --padding 0 "
                              "--pixel-frame orthonormal obj.png down.png"), 0);
    ck_assert_int_eq(run_tool("space --mesh quad.obj --to object tan.png back.png"), 0);
    read_rgb("tan.png", &t);
    read_rgb("back.png", &back);
    read_rgb("down.png", &down);
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            const unsigned char *a = t.data + 3 * (y * W + x), *b = back.data + 3 * (y * W + x);
            const unsigned char *d = down.data + 3 * (y * W + x);
            if (x < 16 + 4) {
                /* The quad (x < 16) and its 4 texels of padding: the frame
                 * is the identity, so the vector is n; green up stores -y,
                 * and 128 reads as +1/255, so 127. */
                ck_assert_uint_eq(a[0], 204);
                ck_assert_uint_eq(a[1], 127);
                ck_assert_uint_eq(a[2], 230);
                ck_assert_uint_eq(b[0], 204);
                ck_assert_uint_eq(b[1], 128);
                ck_assert_uint_eq(b[2], 230);
            } else {
                /* Beyond the padding the input passes through. */
                ck_assert(a[0] == 204 && a[1] == 128 && a[2] == 230);
            }
            /* Green down stores y itself (+1/255: 128) in the orthonormal
             * identity frame, and without padding the rest passes through:
             * the input everywhere. */
            ck_assert(d[0] == 204 && d[1] == 128 && d[2] == 230);
        }
    cli_pixels_free(&t);
    cli_pixels_free(&back);
    cli_pixels_free(&down);
    remove_work_dir();
}
END_TEST

START_TEST(space_errors_are_one_line)
{
    /* Usage errors exit 2, failures of the work 1. */
    static const struct { const char *args, *mentions; int status; } cases[] = {
        { "space --to tangent obj.png o.png", "--mesh", 2 },
        { "space --mesh quad.obj obj.png o.png", "--to", 2 },
        { "space --mesh quad.obj --to sideways obj.png o.png", "sideways", 2 },
        { "space --mesh quad.obj --to tangent --pixel-frame unity obj.png o.png", "unity", 2 },
        { "space --mesh quad.obj --to tangent --green left obj.png o.png", "left", 2 },
        { "space --mesh quad.obj --to tangent --padding -3 obj.png o.png", "-3", 2 },
        { "space --mesh quad.obj --to tangent --padding", "--padding", 2 },
        { "space --mesh quad.obj --to tangent obj.png", "OUT.png", 2 },
        { "space --mesh quad.obj --to tangent --frobnicate obj.png o.png", "frobnicate", 2 },
        { "space --mesh missing.obj --to tangent obj.png o.png", "missing.obj", 1 },
        { "space --mesh quad.obj --to tangent missing.png o.png", "missing.png", 1 },
        { "space --mesh quad.obj --to tangent obj.png o.tga", ".png", 1 },
    };
    size_t i;
    make_work_dir();
    write_quad();
    write_rgb("obj.png", 128, 128, 255);
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        ck_assert_msg(run_tool(cases[i].args) == cases[i].status, "%s: expected exit %d", cases[i].args,
                      cases[i].status);
        assert_one_line_error(cases[i].mentions);
    }
    ck_assert_int_ne(access(path_in("o.png"), F_OK), 0);
    ck_assert_int_ne(access(path_in("o.tga"), F_OK), 0);
    remove_work_dir();
}
END_TEST

/* Every thread count gives the same bytes, and a batch gives what single
 * runs give. */
START_TEST(space_threads_and_batch)
{
    static const char *const runs[] = { "-j 1 obj.png j1.png", "-j 2 obj.png j2.png", "-j5 obj.png j5.png",
                                        "-o batch obj.png obj2.png" };
    static const char *const outputs[] = { "j2.png", "j5.png", "batch/obj.png" };
    unsigned char px[W * H * 3];
    cli_pixels reference, other;
    char command[256];
    size_t i;
    make_work_dir();
    write_quad();
    for (i = 0; i < W * H; i++) { /* a different object-space normal in each texel */
        px[3 * i] = (unsigned char)(100 + i % 97);
        px[3 * i + 1] = (unsigned char)(90 + (i * 7) % 61);
        px[3 * i + 2] = (unsigned char)(200 + i % 50);
    }
    write_png_or_die("obj.png", px, W, H, 3, 8);
    write_rgb("obj2.png", 204, 128, 230);
    ck_assert_int_eq(mkdir(path_in("batch"), 0777), 0);
    for (i = 0; i < sizeof runs / sizeof runs[0]; i++) {
        snprintf(command, sizeof command, "space --mesh quad.obj --to tangent %s", runs[i]);
        ck_assert_msg(run_tool(command) == 0, "%s", command);
    }
    read_rgb("j1.png", &reference);
    /* The covered texels were converted: normalised, green negated. */
    ck_assert_int_ne(memcmp(reference.data, px, sizeof px), 0);
    for (i = 0; i < sizeof outputs / sizeof outputs[0]; i++) {
        read_rgb(outputs[i], &other);
        ck_assert_msg(memcmp(reference.data, other.data, sizeof px) == 0, "%s differs from j1.png", outputs[i]);
        cli_pixels_free(&other);
    }
    cli_pixels_free(&reference);
    ck_assert(file_exists(path_in("batch/obj2.png")));
    remove_work_dir();
}
END_TEST

static Suite *space_suite(void)
{
    Suite *s = suite_create("tool_space");
    TCase *core = tcase_create("core");
    TCase *limits = tcase_create("limits");
    tcase_set_timeout(core, 60);
    tcase_set_timeout(limits, 60);
    tcase_add_test(core, object_to_tangent_and_back);
    tcase_add_test(core, space_threads_and_batch);
    tcase_add_test(limits, space_errors_are_one_line);
    suite_add_tcase(s, core);
    suite_add_tcase(s, limits);
    return s;
}

int main(void)
{
    return test_run_suite(space_suite());
}
