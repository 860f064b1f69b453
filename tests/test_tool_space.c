/* tbn space: a quad mesh written as OBJ, object- and tangent-space maps as
 * PNG, and the command's output against what the mesh implies by hand. */
#define _POSIX_C_SOURCE 200809L
#include <config.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "png_io.h"
#include "testutil.h"

static char work_dir[256];

static void make_work_dir(void)
{
    snprintf(work_dir, sizeof work_dir, "/tmp/tbn-space-XXXXXX");
    ck_assert_ptr_nonnull(mkdtemp(work_dir));
}

static void remove_work_dir(void)
{
    char command[512];
    snprintf(command, sizeof command, "rm -rf '%s'", work_dir);
    ck_assert_int_eq(system(command), 0);
}

static const char *path_in(const char *name)
{
    static char paths[4][512];
    static int next;
    char *p = paths[next++ % 4];
    snprintf(p, 512, "%s/%s", work_dir, name);
    return p;
}

static int run_tool(const char *args)
{
    char command[2048];
    int status;
    snprintf(command, sizeof command, "cd '%s' && '%s' %s 2>err >out", work_dir, TBN_TOOL, args);
    status = system(command);
    ck_assert(WIFEXITED(status));
    return WEXITSTATUS(status);
}

static void assert_one_line_error(const char *must_contain)
{
    char err[1024], *newline;
    FILE *f = fopen(path_in("err"), "r");
    size_t len;
    ck_assert_ptr_nonnull(f);
    len = fread(err, 1, sizeof err - 1, f);
    err[len] = '\0';
    fclose(f);
    ck_assert_msg(strncmp(err, "tbn: ", 5) == 0, "stderr was '%s'", err);
    newline = strchr(err, '\n');
    ck_assert_ptr_nonnull(newline);
    ck_assert_msg(newline[1] == '\0', "more than one line: '%s'", err);
    ck_assert_msg(strstr(err, must_contain) != NULL, "'%s' does not mention '%s'", err, must_contain);
}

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
    png_pixels p;
    char error[256];
    size_t i;
    for (i = 0; i < W * H; i++) {
        px[3 * i] = (unsigned char)r;
        px[3 * i + 1] = (unsigned char)g;
        px[3 * i + 2] = (unsigned char)b;
    }
    p.data = px;
    p.width = W;
    p.height = H;
    p.channels = 3;
    p.bit_depth = 8;
    ck_assert_msg(png_write_file(path_in(name), &p, error, sizeof error) == 0, "%s", error);
}

static void read_rgb(const char *name, png_pixels *p)
{
    char error[256];
    ck_assert_msg(png_read_file(path_in(name), p, error, sizeof error) == 0, "%s", error);
    ck_assert_uint_eq(p->width, W);
    ck_assert_uint_eq(p->height, H);
    ck_assert_uint_eq(p->channels, 3);
}

START_TEST(object_to_tangent_and_back)
{
    png_pixels t, back, down;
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
    png_pixels_free(&t);
    png_pixels_free(&back);
    png_pixels_free(&down);
    remove_work_dir();
}
END_TEST

START_TEST(space_errors_are_one_line)
{
    make_work_dir();
    write_quad();
    write_rgb("obj.png", 128, 128, 255);
    ck_assert_int_ne(run_tool("space --to tangent obj.png o.png"), 0);
    assert_one_line_error("--mesh");
    ck_assert_int_ne(run_tool("space --mesh quad.obj obj.png o.png"), 0);
    assert_one_line_error("--to");
    ck_assert_int_ne(run_tool("space --mesh quad.obj --to sideways obj.png o.png"), 0);
    assert_one_line_error("sideways");
    ck_assert_int_ne(run_tool("space --mesh quad.obj --to tangent --pixel-frame unity obj.png o.png"), 0);
    assert_one_line_error("unity");
    ck_assert_int_ne(run_tool("space --mesh quad.obj --to tangent --green left obj.png o.png"), 0);
    assert_one_line_error("left");
    ck_assert_int_ne(run_tool("space --mesh quad.obj --to tangent --padding -3 obj.png o.png"), 0);
    assert_one_line_error("-3");
    ck_assert_int_ne(run_tool("space --mesh quad.obj --to tangent --padding"), 0);
    assert_one_line_error("--padding");
    ck_assert_int_ne(run_tool("space --mesh missing.obj --to tangent obj.png o.png"), 0);
    assert_one_line_error("missing.obj");
    ck_assert_int_ne(run_tool("space --mesh quad.obj --to tangent missing.png o.png"), 0);
    assert_one_line_error("missing.png");
    ck_assert_int_ne(run_tool("space --mesh quad.obj --to tangent obj.png"), 0);
    assert_one_line_error("OUT.png");
    ck_assert_int_ne(run_tool("space --mesh quad.obj --to tangent --frobnicate obj.png o.png"), 0);
    assert_one_line_error("frobnicate");
    ck_assert_int_ne(access(path_in("o.png"), F_OK), 0);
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
    tcase_add_test(limits, space_errors_are_one_line);
    suite_add_tcase(s, core);
    suite_add_tcase(s, limits);
    return s;
}

int main(void)
{
    return test_run_suite(space_suite());
}
