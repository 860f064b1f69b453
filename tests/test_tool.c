/* The tbn command, run on small generated PNGs and compared with the library. */
#define _XOPEN_SOURCE 700 /* posix_openpt and ptsname for the progress test */
#define _DEFAULT_SOURCE 1  /* wait4, for the peak memory of one child */
#include <config.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <time.h>

#include "tool_run.h"

/* A smooth, non-periodic height field with structure in both directions. */
static unsigned height_code(uint32_t x, uint32_t y, unsigned max)
{
    double v = 0.5 + 0.3 * sin(0.7 * x + 0.2) * cos(0.45 * y) + 0.15 * sin(0.13 * (double)(x * y));
    return (unsigned)(v * max + 0.5);
}

START_TEST(normalmap_matches_library_8bit)
{
    enum { W = 23, H = 17 };
    unsigned char gray[W * H], expected[W * H * 4];
    tbn_image height = { gray, W, H, 0, TBN_FORMAT_R8 }, normal = { expected, W, H, 0, TBN_FORMAT_RGBA8 };
    tbn_height_options options;
    cli_pixels out;
    uint32_t x, y;
    make_work_dir();
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++)
            gray[y * W + x] = (unsigned char)height_code(x, y, 255);
    write_png_or_die("h.png", gray, W, H, 1, 8);
    ck_assert_int_eq(run_tool("normalmap h.png n.png --filter scharr --strength 2.5 --wrap mirror "
                              "--green down --format rgba8"), 0);
    tbn_height_options_default(&options);
    options.filter = TBN_FILTER_SCHARR;
    options.strength = 2.5f;
    options.wrap_u = options.wrap_v = TBN_WRAP_MIRROR;
    options.green = TBN_GREEN_DOWN;
    ASSERT_STATUS(tbn_height_to_normal(&height, &options, &normal), TBN_OK);
    read_png_or_die("n.png", &out);
    ck_assert_uint_eq(out.layout.width, W);
    ck_assert_uint_eq(out.layout.height, H);
    ck_assert_uint_eq(out.layout.channels, 4);
    ck_assert_uint_eq(out.layout.bit_depth, 8);
    ck_assert_int_eq(memcmp(out.data, expected, sizeof expected), 0);
    cli_pixels_free(&out);
    remove_work_dir();
}
END_TEST

START_TEST(normalmap_matches_library_16bit_and_rg)
{
    enum { W = 19, H = 21 };
    uint16_t gray[W * H], rgb16[W * H * 3], rg8[W * H * 2];
    tbn_image height = { gray, W, H, 0, TBN_FORMAT_R16 };
    tbn_image normal16 = { rgb16, W, H, 0, TBN_FORMAT_RGB16 }, normal_rg = { rg8, W, H, 0, TBN_FORMAT_RG8 };
    cli_pixels out;
    uint32_t x, y;
    size_t i;
    make_work_dir();
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++)
            gray[y * W + x] = (uint16_t)height_code(x, y, 65535);
    write_png_or_die("h16.png", (unsigned char *)gray, W, H, 1, 16);
    ck_assert_int_eq(run_tool("normalmap h16.png n16.png --format rgb16"), 0);
    ck_assert_int_eq(run_tool("normalmap h16.png nrg.png --format rg8 --filter sobel5"), 0);
    ASSERT_STATUS(tbn_height_to_normal(&height, NULL, &normal16), TBN_OK);
    read_png_or_die("n16.png", &out);
    ck_assert_uint_eq(out.layout.bit_depth, 16);
    ck_assert_uint_eq(out.layout.channels, 3);
    ck_assert_int_eq(memcmp(out.data, rgb16, sizeof rgb16), 0);
    cli_pixels_free(&out);
    {
        tbn_height_options options;
        const unsigned char *rg = (const unsigned char *)rg8;
        tbn_height_options_default(&options);
        options.filter = TBN_FILTER_SOBEL5;
        ASSERT_STATUS(tbn_height_to_normal(&height, &options, &normal_rg), TBN_OK);
        read_png_or_die("nrg.png", &out);
        ck_assert_uint_eq(out.layout.channels, 3); /* RG maps are stored as RGB with blue 0 */
        for (i = 0; i < (size_t)W * H; i++) {
            ck_assert_uint_eq(out.data[3 * i], rg[2 * i]);
            ck_assert_uint_eq(out.data[3 * i + 1], rg[2 * i + 1]);
            ck_assert_uint_eq(out.data[3 * i + 2], 0);
        }
        cli_pixels_free(&out);
    }
    remove_work_dir();
}
END_TEST

START_TEST(rgb_input_uses_luminance_or_a_channel)
{
    enum { W = 8, H = 8 };
    unsigned char rgb[W * H * 3], red[W * H], expected[W * H * 3];
    tbn_image height = { red, W, H, 0, TBN_FORMAT_R8 }, normal = { expected, W, H, 0, TBN_FORMAT_RGB8 };
    cli_pixels out;
    size_t i;
    make_work_dir();
    for (i = 0; i < (size_t)W * H; i++) {
        rgb[3 * i] = red[i] = (unsigned char)height_code((uint32_t)(i % W), (uint32_t)(i / W), 255);
        rgb[3 * i + 1] = (unsigned char)(255 - red[i]);
        rgb[3 * i + 2] = 7;
    }
    write_png_or_die("c.png", rgb, W, H, 3, 8);
    ck_assert_int_eq(run_tool("normalmap c.png r.png --channel r"), 0);
    ASSERT_STATUS(tbn_height_to_normal(&height, NULL, &normal), TBN_OK);
    read_png_or_die("r.png", &out);
    ck_assert_int_eq(memcmp(out.data, expected, sizeof expected), 0);
    cli_pixels_free(&out);
    ck_assert_int_eq(run_tool("normalmap c.png l.png"), 0);
    ck_assert(file_exists(path_in("l.png")));
    remove_work_dir();
}
END_TEST

START_TEST(convert_flips_green_and_changes_channels)
{
    enum { N = 64 };
    unsigned char map[N * 3];
    cli_pixels out, back;
    size_t i;
    make_work_dir();
    for (i = 0; i < N; i++) {
        /* Unit normals with z >= 0 spread over the hemisphere. */
        double a = 0.1 * (double)i, r = 0.9 * (double)i / N;
        double nx = r * cos(a), ny = r * sin(a), nz = sqrt(1 - nx * nx - ny * ny);
        map[3 * i] = (unsigned char)floor((0.5 * nx + 0.5) * 255 + 0.5);
        map[3 * i + 1] = (unsigned char)floor((0.5 * ny + 0.5) * 255 + 0.5);
        map[3 * i + 2] = (unsigned char)floor((0.5 * nz + 0.5) * 255 + 0.5);
    }
    write_png_or_die("m.png", map, 8, 8, 3, 8);
    ck_assert_int_eq(run_tool("convert m.png f.png --flip-green"), 0);
    read_png_or_die("f.png", &out);
    for (i = 0; i < N; i++) {
        ck_assert_uint_eq(out.data[3 * i], map[3 * i]);
        ck_assert_uint_eq(out.data[3 * i + 1], 255 - map[3 * i + 1]);
        ck_assert_uint_eq(out.data[3 * i + 2], map[3 * i + 2]);
    }
    cli_pixels_free(&out);
    ck_assert_int_eq(run_tool("convert m.png rg.png --to rg8"), 0);
    read_png_or_die("rg.png", &out);
    for (i = 0; i < N; i++) {
        ck_assert_uint_eq(out.data[3 * i], map[3 * i]);
        ck_assert_uint_eq(out.data[3 * i + 1], map[3 * i + 1]);
        ck_assert_uint_eq(out.data[3 * i + 2], 0);
    }
    cli_pixels_free(&out);
    /* Back to three channels: Z rebuilt from X and Y, within the 8-bit steps. */
    ck_assert_int_eq(run_tool("convert rg.png back.png --to rgb8"), 0);
    read_png_or_die("back.png", &back);
    for (i = 0; i < 3 * N; i++)
        ck_assert_int_le(abs((int)back.data[i] - (int)map[i]), 2);
    cli_pixels_free(&back);
    remove_work_dir();
}
END_TEST

START_TEST(errors_are_one_line_and_leave_no_output)
{
    unsigned char gray[16] = { 0 };
    FILE *f;
    make_work_dir();
    write_png_or_die("h.png", gray, 4, 4, 1, 8);
    f = fopen(path_in("text.png"), "w");
    ck_assert_ptr_nonnull(f);
    fputs("this is not a PNG file\n", f);
    fclose(f);

    {
        /* Usage errors (the command line itself) exit 2, failures of the
         * work 1, as tbn(1) says; each is one line naming the problem. */
        static const struct { const char *args, *mentions; int status; } cases[] = {
            { "normalmap missing.png o.png", "missing.png", 1 },
            { "normalmap text.png o.png", "not a PNG", 1 },
            { "normalmap h.png o.png --filter blur", "blur", 2 },
            { "normalmap h.png o.png --strength 1x", "1x", 2 },
            { "normalmap h.png o.png --strength=", "--strength", 2 },
            { "normalmap h.png o.png --wrap twist", "twist", 2 },
            { "normalmap h.png o.png --green sideways", "sideways", 2 },
            { "normalmap h.png o.png --format bc7", "bc7", 2 },
            { "normalmap h.png o.png --channel q", "q", 2 },
            { "normalmap h.png o.png --channel a", "channel", 1 },
            { "normalmap h.png o.png --jobs 0", "--jobs", 2 },
            { "normalmap h.png o.png -j", "-j", 2 },
            { "normalmap h.png o.png --max-pixels -5", "--max-pixels", 2 },
            { "normalmap h.png o.png --quiet=yes", "--quiet", 2 },
            { "normalmap h.png o.png -x", "-x", 2 },
            { "normalmap h.png o.png extra.png", "OUT.png", 2 },
            { "normalmap h.png", "OUT.png", 2 },
            { "normalmap --strength", "--strength", 2 },
            { "convert h.png o.png", "height map", 1 },
            { "convert h.png o.png --to rgb9", "rgb9", 2 },
            { "convert --frobnicate h.png o.png", "frobnicate", 2 },
            { "normalmap h.png no-such-dir/o.png", "no-such-dir", 1 },
            { "normalmap -o no-such-dir h.png", "no-such-dir", 1 },
            { "normalmap -o . -", "standard input", 2 },
            { "mips h.png o_%d.png", "RGB", 1 },
            { "mips h.png o.png", "OUT_PATTERN", 2 },
            { "mips h.png o_%d_%d.png", "OUT_PATTERN", 2 },
            { "mips h.png o_%d.png --lengths l.png", "--lengths", 2 },
            { "mips h.png", "OUT_PATTERN", 2 },
            { "blend h.png h.png o.png", "RGB", 1 },
            { "blend h.png h.png o.png --mode overlay", "overlay", 2 },
            { "blend h.png o.png", "OUT.png", 2 },
            { "blend - - o.png", "standard input", 2 },
            { "frobnicate", "frobnicate", 2 },
        };
        size_t i;
        for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
            ck_assert_msg(run_tool(cases[i].args) == cases[i].status, "'%s': expected exit %d", cases[i].args,
                          cases[i].status);
            assert_one_line_error(cases[i].mentions);
        }
    }
    ck_assert(!file_exists(path_in("o.png")));
    ck_assert(!file_exists(path_in("o_0.png")));
    ck_assert(!file_exists(path_in("extra.png")));
    ck_assert_int_eq(run_tool(""), 2);
    remove_work_dir();
}
END_TEST

START_TEST(unsupported_bit_depth)
{
    /* A minimal valid PNG: 1 x 1, 4-bit gray (IHDR, one IDAT, IEND, with CRCs). */
    static const unsigned char png4[] = {
        0x89, 0x50, 0x4E, 0x47, 0x0D, 0x0A, 0x1A, 0x0A, 0x00, 0x00, 0x00, 0x0D, 0x49, 0x48, 0x44, 0x52,
        0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x01, 0x04, 0x00, 0x00, 0x00, 0x00, 0xFF, 0x8E, 0x76,
        0x54, 0x00, 0x00, 0x00, 0x0A, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9C, 0x63, 0x60, 0x00, 0x00, 0x00,
        0x02, 0x00, 0x01, 0x48, 0xAF, 0xA4, 0x71, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4E, 0x44, 0xAE,
        0x42, 0x60, 0x82 };
    FILE *f;
    make_work_dir();
    f = fopen(path_in("h4.png"), "wb");
    ck_assert_ptr_nonnull(f);
    ck_assert_uint_eq(fwrite(png4, 1, sizeof png4, f), sizeof png4);
    fclose(f);
    ck_assert_int_ne(run_tool("normalmap h4.png o.png"), 0);
    assert_one_line_error("bit depth 4");
    ck_assert(!file_exists(path_in("o.png")));
    remove_work_dir();
}
END_TEST

START_TEST(demo_makes_its_folder_and_refuses_a_file)
{
    make_work_dir();
    ck_assert_int_eq(run_tool("demo -o new-folder"), 0);
    ck_assert(file_exists(path_in("new-folder/spheres.png")));
    ck_assert_int_eq(run_tool("demo -o new-folder/spheres.png"), 1);
    assert_one_line_error("not a folder");
    /* The folder is an option's value: an operand is a usage error, and
     * -q keeps the list of files written off stdout. */
    ck_assert_int_eq(run_tool("demo new-folder"), 2);
    assert_one_line_error("-o DIR");
    ck_assert_int_eq(run_tool("demo -q --output-dir=quiet-folder"), 0);
    ck_assert(file_exists(path_in("quiet-folder/normal.png")));
    {
        char out[64];
        read_text("out", out, sizeof out);
        ck_assert_str_eq(out, "");
    }
    remove_work_dir();
}
END_TEST

START_TEST(demo_writes_images_of_the_right_size)
{
    static const struct { const char *name; uint32_t w, h; unsigned channels; } expected[] = {
        { "height.png", 512, 512, 1 }, { "normal.png", 512, 512, 3 }, { "spheres.png", 1280, 350, 3 },
        { "bake.png", 1280, 350, 3 } };
    size_t i;
    make_work_dir();
    ck_assert_int_eq(run_tool("demo"), 0);
    for (i = 0; i < sizeof expected / sizeof expected[0]; i++) {
        cli_pixels p;
        read_png_or_die(expected[i].name, &p);
        ck_assert_uint_eq(p.layout.width, expected[i].w);
        ck_assert_uint_eq(p.layout.height, expected[i].h);
        ck_assert_uint_eq(p.layout.channels, expected[i].channels);
        cli_pixels_free(&p);
    }
    /* The baked map shades the simple sphere within a degree of the
     * detailed one on average, and the picture does not depend on -j. */
    {
        char out[1024];
        const char *at;
        double mean = 99;
        cli_pixels a, b;
        read_text("out", out, sizeof out);
        at = strstr(out, "mean error ");
        ck_assert_msg(at && sscanf(at, "mean error %lf", &mean) == 1, "%s", out);
        ck_assert_msg(mean > 0 && mean < 1, "mean error %g", mean);
        ck_assert_int_eq(run_tool("demo -q -j 1 -o one"), 0);
        read_png_or_die("bake.png", &a);
        read_png_or_die("one/bake.png", &b);
        ck_assert_int_eq(memcmp(a.data, b.data, (size_t)1280 * 350 * 3), 0);
        cli_pixels_free(&a);
        cli_pixels_free(&b);
    }
    remove_work_dir();
}
END_TEST

/* A gray height map of w x h from height_code, written as name. */
static void write_height(const char *name, uint32_t w, uint32_t h)
{
    unsigned char *gray = (unsigned char *)malloc((size_t)w * h);
    uint32_t x, y;
    ck_assert_ptr_nonnull(gray);
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++)
            gray[(size_t)y * w + x] = (unsigned char)height_code(x, y, 255);
    write_png_or_die(name, gray, w, h, 1, 8);
    free(gray);
}

/* The bytes of a file in work_dir; *size receives their count. */
static unsigned char *read_bytes(const char *name, size_t *size)
{
    FILE *f = fopen(path_in(name), "rb");
    unsigned char *data;
    long n;
    ck_assert_msg(f != NULL, "%s is missing", name);
    ck_assert_int_eq(fseek(f, 0, SEEK_END), 0);
    n = ftell(f);
    ck_assert_int_ge(n, 0);
    rewind(f);
    data = (unsigned char *)malloc((size_t)n + 1);
    ck_assert_ptr_nonnull(data);
    ck_assert_uint_eq(fread(data, 1, (size_t)n, f), (size_t)n);
    fclose(f);
    *size = (size_t)n;
    return data;
}

static void assert_same_file(const char *a, const char *b)
{
    size_t na, nb;
    unsigned char *da = read_bytes(a, &na), *db = read_bytes(b, &nb);
    ck_assert_msg(na == nb && memcmp(da, db, na) == 0, "%s and %s differ", a, b);
    free(da);
    free(db);
}

/* No "*.tmp*" file left in work_dir (the temporary outputs). */
static int temp_files_in_work_dir(void)
{
    char command[512];
    snprintf(command, sizeof command, "ls -a '%s' | grep -q '\\.tmp'", work_dir);
    return system(command) == 0;
}

START_TEST(every_command_has_help)
{
    static const char *const commands[] = { "normalmap", "convert", "mips", "blend", "space", "bake", "demo" };
    static const char *const spellings[] = { "--help", "-h" };
    size_t c, k;
    make_work_dir();
    for (c = 0; c < sizeof commands / sizeof commands[0]; c++)
        for (k = 0; k < 2; k++) {
            char args[64], out[4096], expected[64], err[64];
            snprintf(args, sizeof args, "%s %s", commands[c], spellings[k]);
            ck_assert_msg(run_tool(args) == 0, "%s", args);
            read_text("out", out, sizeof out);
            read_text("err", err, sizeof err);
            snprintf(expected, sizeof expected, "usage: tbn %s ", commands[c]);
            ck_assert_msg(strncmp(out, expected, strlen(expected)) == 0, "%s printed '%s'", args, out);
            ck_assert_msg(strstr(out, "-h, --help") != NULL, "%s does not list itself", args);
            ck_assert_str_eq(err, "");
        }
    /* Help wins over the other arguments and does no work. */
    ck_assert_int_eq(run_tool("demo --help -o made-by-help"), 0);
    ck_assert(!file_exists(path_in("made-by-help")));
    ck_assert(!file_exists(path_in("--help")));
    ck_assert_int_eq(run_tool("normalmap missing.png o.png -h"), 0);
    ck_assert_int_eq(run_tool("--help"), 0);
    remove_work_dir();
}
END_TEST

START_TEST(long_options_take_both_forms_and_double_dash_ends_them)
{
    make_work_dir();
    write_height("h.png", 31, 29);
    write_height("-h.png", 31, 29);
    ck_assert_int_eq(run_tool("normalmap h.png a.png --filter sobel --strength 3.5 --green down"), 0);
    ck_assert_int_eq(run_tool("normalmap --filter=sobel --strength=3.5 --green=down h.png b.png"), 0);
    assert_same_file("a.png", "b.png");
    /* A value may start with '-', and -j takes its value attached or not. */
    ck_assert_int_eq(run_tool("normalmap --strength -2 -j1 h.png neg1.png"), 0);
    ck_assert_int_eq(run_tool("normalmap --strength=-2 -j 1 h.png neg2.png"), 0);
    assert_same_file("neg1.png", "neg2.png");
    /* After --, "-h.png" is an input, not -h. */
    ck_assert_int_eq(run_tool("normalmap --filter sobel --strength 3.5 --green down -- -h.png c.png"), 0);
    assert_same_file("a.png", "c.png");
    ck_assert_int_eq(run_tool("normalmap -q -- h.png --x.png"), 0);
    ck_assert(file_exists(path_in("--x.png")));
    remove_work_dir();
}
END_TEST

START_TEST(outputs_are_regular_png_files_or_refused)
{
    struct stat st;
    make_work_dir();
    write_height("h.png", 8, 8);
    /* A device, a folder, an unsupported extension: exit 1, nothing written. */
    ck_assert_int_eq(run_tool("normalmap h.png /dev/full"), 1);
    assert_one_line_error("not a regular file");
    ck_assert_int_eq(stat("/dev/full", &st), 0);
    ck_assert(S_ISCHR(st.st_mode));
    ck_assert_int_eq(run_tool("normalmap h.png ."), 1);
    assert_one_line_error("folder");
    ck_assert_int_eq(run_tool("normalmap h.png o.jpg"), 1);
    assert_one_line_error(".png");
    ck_assert(!file_exists(path_in("o.jpg")));
    ck_assert_int_eq(run_tool("convert h.png noextension"), 1);
    assert_one_line_error(".png");
    ck_assert_int_eq(run_tool("normalmap h.png O.PNG"), 0);
    /* An existing regular file is replaced; a symbolic link keeps pointing at
     * the file, which gets the new content. */
    ck_assert_int_eq(run_tool("normalmap h.png O.PNG --strength 2"), 0);
    ck_assert_int_eq(symlink("O.PNG", path_in("link.png")), 0);
    ck_assert_int_eq(run_tool("normalmap h.png link.png --strength 3"), 0);
    ck_assert_int_eq(lstat(path_in("link.png"), &st), 0);
    ck_assert(S_ISLNK(st.st_mode));
    ck_assert_int_eq(run_tool("normalmap h.png direct.png --strength 3"), 0);
    assert_same_file("O.PNG", "direct.png");
    ck_assert(!temp_files_in_work_dir());
    remove_work_dir();
}
END_TEST

START_TEST(standard_input_and_output)
{
    make_work_dir();
    write_height("h.png", 40, 24);
    ck_assert_int_eq(run_tool("normalmap --filter scharr h.png file.png"), 0);
    /* run_tool sends standard output to the file "out". */
    ck_assert_int_eq(run_tool("normalmap --filter scharr - - < h.png"), 0);
    assert_same_file("file.png", "out");
    ck_assert_int_eq(run_tool("convert --flip-green - flipped.png < file.png"), 0);
    ck_assert_int_eq(run_tool("convert --flip-green file.png - | cat"), 0);
    assert_same_file("flipped.png", "out");
    ck_assert_int_eq(run_tool("normalmap - o.png < /dev/null"), 1);
    assert_one_line_error("not a PNG");
    remove_work_dir();
}
END_TEST

/* The CRC-32 of PNG chunks (ISO 3309), bit by bit. */
static uint32_t crc32_of(const unsigned char *data, size_t n)
{
    uint32_t crc = 0xFFFFFFFFu;
    size_t i;
    int k;
    for (i = 0; i < n; i++) {
        crc ^= data[i];
        for (k = 0; k < 8; k++)
            crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
    }
    return crc ^ 0xFFFFFFFFu;
}

static void put_be32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v >> 24);
    p[1] = (unsigned char)(v >> 16);
    p[2] = (unsigned char)(v >> 8);
    p[3] = (unsigned char)v;
}

/* A PNG that claims width x height 8-bit gray and ends after an empty IDAT:
 * enough for a reader to see the size, too little to decode. */
static void write_png_header_only(const char *name, uint32_t width, uint32_t height)
{
    unsigned char file[8 + 25 + 12 + 12] = { 0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A };
    unsigned char *ihdr = file + 8, *idat = ihdr + 25, *iend = idat + 12;
    FILE *f;
    put_be32(ihdr, 13);
    memcpy(ihdr + 4, "IHDR", 4);
    put_be32(ihdr + 8, width);
    put_be32(ihdr + 12, height);
    ihdr[16] = 8; /* bit depth; colour type, compression, filter, interlace 0 */
    put_be32(ihdr + 21, crc32_of(ihdr + 4, 17));
    put_be32(idat, 0);
    memcpy(idat + 4, "IDAT", 4);
    put_be32(idat + 8, crc32_of(idat + 4, 4));
    put_be32(iend, 0);
    memcpy(iend + 4, "IEND", 4);
    put_be32(iend + 8, crc32_of(iend + 4, 4));
    f = fopen(path_in(name), "wb");
    ck_assert_ptr_nonnull(f);
    ck_assert_uint_eq(fwrite(file, 1, sizeof file, f), sizeof file);
    fclose(f);
}

/* Runs the tool like run_tool and returns the peak resident set of the
 * process, in bytes (getrusage of the waited-for child). */
static long peak_rss_of_run(const char *args, int *exit_status)
{
    char command[4096];
    struct rusage usage;
    int status;
    pid_t pid;
    snprintf(command, sizeof command, "exec '%s' %s 2>err >out", tool_path(), args);
    pid = fork();
    ck_assert_int_ge(pid, 0);
    if (pid == 0) {
        if (chdir(work_dir) != 0)
            _exit(127);
        execl("/bin/sh", "sh", "-c", command, (char *)NULL);
        _exit(127);
    }
    ck_assert_int_eq(wait4(pid, &status, 0, &usage), pid);
    ck_assert(WIFEXITED(status));
    *exit_status = WEXITSTATUS(status);
    return usage.ru_maxrss * 1024L; /* Linux reports kilobytes */
}

START_TEST(max_pixels_refuses_before_allocating)
{
    long base, refused;
    int status;
    make_work_dir();
    write_height("h.png", 20, 10);
    ck_assert_int_eq(run_tool("normalmap --max-pixels 200 h.png ok.png"), 0);
    ck_assert_int_eq(run_tool("normalmap --max-pixels 199 h.png no.png"), 1);
    assert_one_line_error("--max-pixels");
    ck_assert_int_eq(run_tool("convert --max-pixels=10 h.png no.png"), 1);
    assert_one_line_error("200 pixels");
    ck_assert(!file_exists(path_in("no.png")));
    /* The default limit is 2^28 pixels: a header of 16385 x 16384 is
     * refused from the header, with the memory of a tiny run (the image
     * would take 268 MB). 16384 x 16384 passes the limit and fails later, on
     * the missing data. */
    write_png_header_only("huge.png", 16385, 16384);
    write_png_header_only("limit.png", 16384, 16384);
    base = peak_rss_of_run("normalmap h.png small.png", &status);
    ck_assert_int_eq(status, 0);
    refused = peak_rss_of_run("normalmap huge.png o.png", &status);
    ck_assert_int_eq(status, 1);
    assert_one_line_error("268451840 pixels");
    ck_assert_int_le(refused, base + 4 * 1024 * 1024);
    ck_assert_int_eq(run_tool("normalmap --max-pixels 1 limit.png o.png"), 1);
    assert_one_line_error("--max-pixels");
    ck_assert_int_eq(run_tool("normalmap limit.png o.png -j 1"), 1);
    ck_assert(!file_exists(path_in("o.png")));
    remove_work_dir();
}
END_TEST

/* AddressSanitizer's shadow memory and quarantine change the resident set
 * of every allocation: the bound below is for plain builds. */
#if defined(__SANITIZE_ADDRESS__)
#define TOOL_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define TOOL_UNDER_ASAN 1
#endif
#endif

START_TEST(peak_memory_is_input_plus_output)
{
    /* 2048^2 R8 in (4 MiB) to RGBA8 out (16 MiB): the command holds both and
     * one band of rows. A second full copy of the output would add 16 MiB. */
    const long in_bytes = 2048L * 2048, out_bytes = 4 * in_bytes;
    long base, peak;
    int status;
#if defined(TOOL_UNDER_ASAN)
    return;
#endif
    make_work_dir();
    write_height("tiny.png", 8, 8);
    write_height("big.png", 2048, 2048);
    base = peak_rss_of_run("normalmap -j 2 --format rgba8 tiny.png tiny-n.png", &status);
    ck_assert_int_eq(status, 0);
    peak = peak_rss_of_run("normalmap -j 2 --format rgba8 big.png big-n.png", &status);
    ck_assert_int_eq(status, 0);
    ck_assert_msg(peak <= base + in_bytes + out_bytes + 4 * 1024 * 1024,
                  "peak %ld bytes, baseline %ld, images %ld", peak, base, in_bytes + out_bytes);
    ck_assert_msg(peak >= base + out_bytes, "peak %ld bytes: the images were not all resident?", peak);
    remove_work_dir();
}
END_TEST

START_TEST(every_thread_count_gives_the_same_bytes)
{
    static const char *const jobs[] = { "1", "2", "3", "8" };
    unsigned char rgba[61 * 37 * 4];
    char args[256], name[32];
    size_t i;
    make_work_dir();
    write_height("h.png", 97, 61);
    for (i = 0; i < sizeof rgba; i++) /* a 16-bit-bound conversion recodes every texel */
        rgba[i] = (unsigned char)(i % 4 == 3 ? 255 - i % 200 : 60 + (i * 37) % 150);
    write_png_or_die("m.png", rgba, 61, 37, 4, 8);
    for (i = 0; i < sizeof jobs / sizeof jobs[0]; i++) {
        snprintf(args, sizeof args, "normalmap --filter sobel5 --format rgba16 -j %s h.png n%s.png", jobs[i], jobs[i]);
        ck_assert_int_eq(run_tool(args), 0);
        snprintf(args, sizeof args, "convert --to rgba16 --flip-green --jobs=%s m.png c%s.png", jobs[i], jobs[i]);
        ck_assert_int_eq(run_tool(args), 0);
    }
    for (i = 1; i < sizeof jobs / sizeof jobs[0]; i++) {
        snprintf(name, sizeof name, "n%s.png", jobs[i]);
        assert_same_file("n1.png", name);
        snprintf(name, sizeof name, "c%s.png", jobs[i]);
        assert_same_file("c1.png", name);
    }
    remove_work_dir();
}
END_TEST

START_TEST(a_batch_writes_each_input_into_the_folder)
{
    make_work_dir();
    write_height("a.png", 12, 9);
    write_height("b.height.png", 9, 12);
    ck_assert_int_eq(mkdir(path_in("maps"), 0777), 0);
    ck_assert_int_eq(run_tool("normalmap --filter sobel a.png single-a.png"), 0);
    ck_assert_int_eq(run_tool("normalmap --filter sobel b.height.png single-b.png"), 0);
    ck_assert_int_eq(run_tool("normalmap --filter sobel -o maps a.png b.height.png"), 0);
    assert_same_file("single-a.png", "maps/a.png");
    assert_same_file("single-b.png", "maps/b.height.png");
    /* A failing input does not stop the others, but fails the run. */
    ck_assert_int_eq(run_tool("convert -o maps missing.png maps/a.png"), 1);
    assert_one_line_error("missing.png");
    ck_assert(file_exists(path_in("maps/a.png")));
    /* Two inputs of one name would overwrite each other: refused up front. */
    ck_assert_int_eq(mkdir(path_in("other"), 0777), 0);
    write_height("other/a.png", 5, 5);
    ck_assert_int_eq(run_tool("normalmap -o maps a.png other/a.png"), 1);
    assert_one_line_error("both");
    remove_work_dir();
}
END_TEST

START_TEST(convert_keeps_alpha)
{
    enum { N = 32 };
    unsigned char rgba[N * 4];
    cli_pixels out;
    size_t i;
    make_work_dir();
    for (i = 0; i < N; i++) {
        rgba[4 * i] = (unsigned char)(100 + i);
        rgba[4 * i + 1] = (unsigned char)(140 - i);
        rgba[4 * i + 2] = 230;
        rgba[4 * i + 3] = (unsigned char)(i * 8); /* alpha: some mask, not opacity */
    }
    write_png_or_die("m.png", rgba, 8, 4, 4, 8);
    ck_assert_int_eq(run_tool("convert --flip-green m.png same.png"), 0);
    read_png_or_die("same.png", &out);
    ck_assert_uint_eq(out.layout.channels, 4);
    for (i = 0; i < N; i++) {
        ck_assert_uint_eq(out.data[4 * i], rgba[4 * i]);
        ck_assert_uint_eq(out.data[4 * i + 1], 255 - rgba[4 * i + 1]);
        ck_assert_uint_eq(out.data[4 * i + 3], rgba[4 * i + 3]);
    }
    cli_pixels_free(&out);
    ck_assert_int_eq(run_tool("convert --to rgba16 m.png wide.png"), 0);
    read_png_or_die("wide.png", &out);
    ck_assert_uint_eq(out.layout.bit_depth, 16);
    for (i = 0; i < N; i++) {
        uint16_t a;
        memcpy(&a, out.data + 8 * i + 6, 2);
        ck_assert_uint_eq(a, rgba[4 * i + 3] * 257u); /* exact: 255 maps to 65535 */
    }
    cli_pixels_free(&out);
    ck_assert_int_eq(run_tool("convert --to rgba8 wide.png narrow.png"), 0);
    read_png_or_die("narrow.png", &out);
    for (i = 0; i < N; i++)
        ck_assert_uint_eq(out.data[4 * i + 3], rgba[4 * i + 3]);
    cli_pixels_free(&out);
    /* A three-channel output has nowhere to keep it. */
    ck_assert_int_eq(run_tool("convert --to rgb8 m.png rgb.png"), 0);
    read_png_or_die("rgb.png", &out);
    ck_assert_uint_eq(out.layout.channels, 3);
    cli_pixels_free(&out);
    remove_work_dir();
}
END_TEST

/* Starts the tool on a job that takes seconds, waits for its temporary file,
 * sends sig, and checks that the process died of it and left nothing. */
static void assert_signal_removes_temp(int sig)
{
    char command[1024];
    struct timespec pause = { 0, 2000000 };
    int status, waited, i;
    pid_t pid;
    snprintf(command, sizeof command,
             "exec '%s' normalmap -q -j 1 --filter sobel5 --format rgba16 big.png out.png 2>err", tool_path());
    pid = fork();
    ck_assert_int_ge(pid, 0);
    if (pid == 0) {
        if (chdir(work_dir) != 0)
            _exit(127);
        signal(sig, SIG_DFL);
        execl("/bin/sh", "sh", "-c", command, (char *)NULL);
        _exit(127);
    }
    for (i = 0; i < 10000 && !temp_files_in_work_dir(); i++)
        nanosleep(&pause, NULL);
    ck_assert_msg(temp_files_in_work_dir(), "no temporary file appeared");
    ck_assert_int_eq(kill(pid, sig), 0);
    waited = waitpid(pid, &status, 0);
    ck_assert_int_eq(waited, pid);
    ck_assert_msg(WIFSIGNALED(status) && WTERMSIG(status) == sig, "status %d after signal %d", status, sig);
    ck_assert(!temp_files_in_work_dir());
    ck_assert(!file_exists(path_in("out.png")));
}

START_TEST(signals_remove_the_temporary_file)
{
    make_work_dir();
    write_height("big.png", 2048, 2048);
    assert_signal_removes_temp(SIGTERM);
    assert_signal_removes_temp(SIGINT);
    assert_signal_removes_temp(SIGHUP);
    remove_work_dir();
}
END_TEST

/* Random tangent-space texels with z > 0, as codes of max. */
static void random_normal_codes(unsigned char *data, size_t texels, unsigned channels, unsigned max, uint64_t seed)
{
    uint64_t rng = seed;
    size_t i;
    unsigned k;
    for (i = 0; i < texels; i++) {
        double x = test_rand_unit(&rng) - 0.5, y = test_rand_unit(&rng) - 0.5, z = sqrt(1 - x * x - y * y);
        double v[4] = { x, y, z, 1 };
        for (k = 0; k < channels; k++) {
            unsigned c = (unsigned)floor((0.5 * v[k] + 0.5) * max + 0.5);
            if (k == 3)
                c = (unsigned)(test_rand_next(&rng) % (max + 1u));
            if (max == 255) {
                data[i * channels + k] = (unsigned char)c;
            } else {
                uint16_t c16 = (uint16_t)c;
                memcpy(data + 2 * (i * channels + k), &c16, 2);
            }
        }
    }
}

START_TEST(mips_writes_the_chain_the_library_makes)
{
    enum { W = 7, H = 5 };
    unsigned char map[W * H * 3], level1[3 * 2 * 3], level2[3], len1[3 * 2], len2[1];
    tbn_image in = { map, W, H, 0, TBN_FORMAT_RGB8 }, out1 = { level1, 3, 2, 0, TBN_FORMAT_RGB8 };
    tbn_image out2 = { level2, 1, 1, 0, TBN_FORMAT_RGB8 };
    tbn_image l1 = { len1, 3, 2, 0, TBN_FORMAT_R8 }, l2 = { len2, 1, 1, 0, TBN_FORMAT_R8 };
    cli_pixels out;
    make_work_dir();
    random_normal_codes(map, W * H, 3, 255, 42);
    write_png_or_die("m.png", map, W, H, 3, 8);
    ck_assert_int_eq(run_tool("mips m.png chain_%d.png --lengths gloss_%d.png"), 0);
    ASSERT_STATUS(tbn_normal_mip(&in, &out1, &l1), TBN_OK);
    ASSERT_STATUS(tbn_normal_mip(&out1, &out2, &l2), TBN_OK);
    read_png_or_die("chain_0.png", &out);
    ck_assert_int_eq(memcmp(out.data, map, sizeof map), 0);
    cli_pixels_free(&out);
    read_png_or_die("chain_1.png", &out);
    ck_assert_uint_eq(out.layout.width, 3);
    ck_assert_uint_eq(out.layout.height, 2);
    ck_assert_int_eq(memcmp(out.data, level1, sizeof level1), 0);
    cli_pixels_free(&out);
    read_png_or_die("chain_2.png", &out);
    ck_assert_int_eq(memcmp(out.data, level2, sizeof level2), 0);
    cli_pixels_free(&out);
    read_png_or_die("gloss_1.png", &out);
    ck_assert_uint_eq(out.layout.channels, 1);
    ck_assert_int_eq(memcmp(out.data, len1, sizeof len1), 0);
    cli_pixels_free(&out);
    read_png_or_die("gloss_2.png", &out);
    ck_assert_int_eq(memcmp(out.data, len2, sizeof len2), 0);
    cli_pixels_free(&out);
    ck_assert(!file_exists(path_in("chain_3.png")));
    ck_assert(!file_exists(path_in("gloss_0.png")));
    ck_assert_int_eq(temp_files_in_work_dir(), 0);
    remove_work_dir();
}
END_TEST

START_TEST(blend_writes_what_the_library_blends)
{
    enum { W = 6, H = 4 };
    static const char *const modes[] = { "rnm", "udn", "whiteout", "linear" };
    uint16_t base[W * H * 4], detail[W * H * 4], expected[W * H * 4];
    tbn_image b = { base, W, H, 0, TBN_FORMAT_RGBA16 }, d = { detail, W, H, 0, TBN_FORMAT_RGBA16 };
    tbn_image o = { expected, W, H, 0, TBN_FORMAT_RGBA16 };
    cli_pixels out;
    int m;
    make_work_dir();
    random_normal_codes((unsigned char *)base, W * H, 4, 65535, 1);
    random_normal_codes((unsigned char *)detail, W * H, 4, 65535, 2);
    write_png_or_die("b.png", (unsigned char *)base, W, H, 4, 16);
    write_png_or_die("d.png", (unsigned char *)detail, W, H, 4, 16);
    for (m = 0; m < 4; m++) {
        char args[128];
        snprintf(args, sizeof args, "blend b.png d.png o.png --mode %s", modes[m]);
        ck_assert_int_eq(run_tool(args), 0);
        ASSERT_STATUS(tbn_blend_normal_maps((tbn_blend)m, &b, &d, &o), TBN_OK);
        read_png_or_die("o.png", &out);
        ck_assert_uint_eq(out.layout.channels, 4);
        ck_assert_uint_eq(out.layout.bit_depth, 16);
        ck_assert_int_eq(memcmp(out.data, expected, sizeof expected), 0);
        cli_pixels_free(&out);
    }
    /* The default is RNM; standard input works for one input. */
    ck_assert_int_eq(run_tool("blend - d.png o2.png < b.png"), 0);
    ASSERT_STATUS(tbn_blend_normal_maps(TBN_BLEND_RNM, &b, &d, &o), TBN_OK);
    read_png_or_die("o2.png", &out);
    ck_assert_int_eq(memcmp(out.data, expected, sizeof expected), 0);
    cli_pixels_free(&out);
    /* Sizes that differ fail, and leave no output. */
    write_png_or_die("small.png", (unsigned char *)base, W - 1, H, 4, 16);
    ck_assert_int_eq(run_tool("blend b.png small.png o3.png"), 1);
    ck_assert(!file_exists(path_in("o3.png")));
    remove_work_dir();
}
END_TEST

/* Runs the tool with stderr on a pseudo-terminal; returns what it wrote there. */
static void run_on_terminal(const char *args, char *text, size_t size)
{
    char command[1024];
    size_t len = 0;
    int master, status;
    pid_t pid;
    master = posix_openpt(O_RDWR | O_NOCTTY);
    ck_assert_int_ge(master, 0);
    ck_assert_int_eq(grantpt(master), 0);
    ck_assert_int_eq(unlockpt(master), 0);
    snprintf(command, sizeof command, "exec '%s' %s >out", tool_path(), args);
    pid = fork();
    ck_assert_int_ge(pid, 0);
    if (pid == 0) {
        int slave = open(ptsname(master), O_RDWR);
        if (slave < 0 || chdir(work_dir) != 0 || dup2(slave, STDERR_FILENO) < 0)
            _exit(127);
        close(master);
        setenv("TBN_PROGRESS_DELAY", "0", 1);
        execl("/bin/sh", "sh", "-c", command, (char *)NULL);
        _exit(127);
    }
    for (;;) { /* until the terminal closes: EIO once the child is gone */
        ssize_t n = read(master, text + len, size - 1 - len);
        if (n <= 0)
            break;
        len += (size_t)n;
        if (len == size - 1)
            break;
    }
    text[len] = '\0';
    ck_assert_int_eq(waitpid(pid, &status, 0), pid);
    ck_assert(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    close(master);
}

START_TEST(progress_on_a_terminal_unless_quiet)
{
    char text[8192];
    make_work_dir();
    write_height("h.png", 256, 256);
    run_on_terminal("normalmap -j 2 h.png n.png", text, sizeof text);
    ck_assert_msg(strstr(text, "tbn: n.png:") != NULL && strstr(text, "100%") != NULL, "terminal got '%s'", text);
    run_on_terminal("normalmap -q -j 2 h.png q.png", text, sizeof text);
    ck_assert_str_eq(text, "");
    run_on_terminal("convert n.png c.png", text, sizeof text);
    ck_assert_msg(strstr(text, "100%") != NULL, "terminal got '%s'", text);
    /* Not a terminal: nothing at all on success. */
    ck_assert_int_eq(run_tool("normalmap h.png n2.png"), 0);
    read_text("err", text, sizeof text);
    ck_assert_str_eq(text, "");
    remove_work_dir();
}
END_TEST

static Suite *tool_suite(void)
{
    Suite *s = suite_create("tool");
    TCase *core = tcase_create("core");
    TCase *limits = tcase_create("limits");
    tcase_set_timeout(core, 120);
    tcase_set_timeout(limits, 120);
    tcase_add_test(core, normalmap_matches_library_8bit);
    tcase_add_test(core, normalmap_matches_library_16bit_and_rg);
    tcase_add_test(core, rgb_input_uses_luminance_or_a_channel);
    tcase_add_test(core, convert_flips_green_and_changes_channels);
    tcase_add_test(core, demo_writes_images_of_the_right_size);
    tcase_add_test(core, demo_makes_its_folder_and_refuses_a_file);
    tcase_add_test(core, every_command_has_help);
    tcase_add_test(core, long_options_take_both_forms_and_double_dash_ends_them);
    tcase_add_test(core, standard_input_and_output);
    tcase_add_test(core, every_thread_count_gives_the_same_bytes);
    tcase_add_test(core, a_batch_writes_each_input_into_the_folder);
    tcase_add_test(core, convert_keeps_alpha);
    tcase_add_test(core, mips_writes_the_chain_the_library_makes);
    tcase_add_test(core, blend_writes_what_the_library_blends);
    tcase_add_test(core, progress_on_a_terminal_unless_quiet);
    tcase_add_test(limits, errors_are_one_line_and_leave_no_output);
    tcase_add_test(limits, outputs_are_regular_png_files_or_refused);
    tcase_add_test(limits, max_pixels_refuses_before_allocating);
    tcase_add_test(limits, peak_memory_is_input_plus_output);
    tcase_add_test(limits, signals_remove_the_temporary_file);
    tcase_add_test(limits, unsupported_bit_depth);
    suite_add_tcase(s, core);
    suite_add_tcase(s, limits);
    return s;
}

int main(void)
{
    return test_run_suite(tool_suite());
}
