/* Running the tbn command from the Check tests of the tool. The command run
 * is $TBN_TOOL when set (make installcheck sets it to the installed tbn),
 * otherwise the one this build made (TBN_TOOL_BUILT). Each test works in a
 * fresh folder under /tmp. */
#ifndef TBN_TESTS_TOOL_RUN_H
#define TBN_TESTS_TOOL_RUN_H

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "png_io.h"
#include "testutil.h"

static char work_dir[256];

static const char *tool_path(void)
{
    const char *tool = getenv("TBN_TOOL");
    return tool && *tool ? tool : TBN_TOOL_BUILT;
}

static void make_work_dir(void)
{
    snprintf(work_dir, sizeof work_dir, "/tmp/tbn-tool-XXXXXX");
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
    static char paths[8][512];
    static int next;
    char *p = paths[next++ % 8];
    snprintf(p, 512, "%s/%s", work_dir, name);
    return p;
}

/* Runs the tool with args (a shell fragment) in work_dir; returns its exit
 * status and leaves its stdout in work_dir/out and stderr in work_dir/err. */
static int run_tool(const char *args)
{
    char command[4096];
    int status;
    snprintf(command, sizeof command, "cd '%s' && '%s' %s 2>err >out", work_dir, tool_path(), args);
    status = system(command);
    ck_assert_msg(WIFEXITED(status), "'%s' did not exit", command);
    return WEXITSTATUS(status);
}

static void read_text(const char *name, char *buf, size_t n)
{
    FILE *f = fopen(path_in(name), "r");
    size_t len;
    ck_assert_ptr_nonnull(f);
    len = fread(buf, 1, n - 1, f);
    buf[len] = '\0';
    fclose(f);
}

/* A one-line message naming the problem: "tbn: ..." and nothing else. */
static void assert_one_line_error(const char *must_contain)
{
    char err[1024], *newline;
    read_text("err", err, sizeof err);
    ck_assert_msg(strncmp(err, "tbn: ", 5) == 0, "stderr was '%s'", err);
    newline = strchr(err, '\n');
    ck_assert_ptr_nonnull(newline);
    ck_assert_msg(newline[1] == '\0', "more than one line: '%s'", err);
    ck_assert_msg(strstr(err, must_contain) != NULL, "'%s' does not mention '%s'", err, must_contain);
}

static inline int file_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

static inline void write_png_or_die(const char *name, unsigned char *data, uint32_t w, uint32_t h, unsigned channels,
                             unsigned depth)
{
    cli_pixels p;
    char error[256];
    FILE *f = fopen(path_in(name), "wb");
    ck_assert_ptr_nonnull(f);
    p.data = data;
    p.layout.width = w;
    p.layout.height = h;
    p.layout.channels = channels;
    p.layout.bit_depth = depth;
    ck_assert_msg(cli_png_write_pixels(f, name, &p, NULL, NULL, error, sizeof error) == 0, "%s", error);
    ck_assert_int_eq(fclose(f), 0);
}

static void read_png_or_die(const char *name, cli_pixels *p)
{
    char error[256];
    ck_assert_msg(cli_png_read_pixels(path_in(name), UINT64_MAX, p, error, sizeof error) == 0, "%s", error);
}

#endif
