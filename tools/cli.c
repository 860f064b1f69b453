/* Exit codes, messages, option parsing, safe output and progress for every
 * subcommand of tbn. */
#define _XOPEN_SOURCE 700 /* realpath */

#include "cli.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

/* ---- Messages ---- */

static int quiet_mode;

void cli_set_quiet(int quiet)
{
    quiet_mode = quiet;
}

int cli_is_quiet(void)
{
    return quiet_mode;
}

int cli_fail(const char *fmt, ...)
{
    va_list args;
    fputs("tbn: ", stderr);
    va_start(args, fmt);
    vfprintf(stderr, fmt, args);
    va_end(args);
    fputc('\n', stderr);
    return CLI_EXIT_FAILURE;
}

int cli_usage_error(const char *command, const char *fmt, ...)
{
    va_list args;
    fprintf(stderr, "tbn: %s: ", command);
    va_start(args, fmt);
    vfprintf(stderr, fmt, args);
    va_end(args);
    fprintf(stderr, " (see 'tbn %s --help')\n", command);
    return CLI_EXIT_USAGE;
}

/* ---- Options ---- */

int cli_parse_u64(const char *text, uint64_t min, uint64_t max, uint64_t *out)
{
    uint64_t v = 0;
    const char *p = text;
    if (*p == '\0')
        return -1;
    for (; *p; p++) {
        unsigned digit;
        if (*p < '0' || *p > '9')
            return -1;
        digit = (unsigned)(*p - '0');
        if (v > (UINT64_MAX - digit) / 10)
            return -1;
        v = v * 10 + digit;
    }
    if (v < min || v > max)
        return -1;
    *out = v;
    return 0;
}

int cli_parse_float(const char *text, float *out)
{
    char *end;
    double v;
    errno = 0;
    v = strtod(text, &end);
    if (*text == '\0' || *end != '\0' || errno || !isfinite(v) || fabs(v) > 1e30)
        return -1;
    *out = (float)v;
    return 0;
}

int cli_lookup(const char *word, const char *const *names)
{
    int i;
    for (i = 0; names[i]; i++)
        if (strcmp(word, names[i]) == 0)
            return i;
    return -1;
}

unsigned cli_online_cores(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1u : n > 1024 ? 1024u : (unsigned)n;
}

static int common_option(const char *command, const char *usage, int id, const char *spelled, const char *value,
                         cli_common *common)
{
    uint64_t n;
    switch (id) {
    case CLI_OPT_HELP:
        fputs(usage, stdout);
        return CLI_PARSE_HELP;
    case CLI_OPT_QUIET:
        cli_set_quiet(1);
        return 0;
    case CLI_OPT_JOBS:
        if (cli_parse_u64(value, 1, 1024, &n) != 0)
            return cli_usage_error(command, "%s takes a number of threads from 1 to 1024, not '%s'", spelled,
                                   value);
        common->jobs = (unsigned)n;
        return 0;
    case CLI_OPT_MAX_PIXELS:
        if (cli_parse_u64(value, 1, UINT64_MAX, &n) != 0)
            return cli_usage_error(command, "%s takes a positive whole number, not '%s'", spelled, value);
        common->max_pixels = n;
        return 0;
    case CLI_OPT_OUTPUT_DIR:
        common->output_dir = value;
        return 0;
    default:
        return cli_usage_error(command, "internal error: option id %d", id);
    }
}

int cli_parse(const char *command, const char *usage, const cli_option *options, int argc, char **argv,
              cli_option_handler handler, void *context, cli_common *common, int *operand_count)
{
    int a, operands = 0, only_operands = 0;
    common->jobs = cli_online_cores();
    common->max_pixels = CLI_DEFAULT_MAX_PIXELS;
    common->output_dir = NULL;
    for (a = 0; a < argc; a++) {
        char *arg = argv[a];
        if (only_operands || arg[0] != '-' || arg[1] == '\0') {
            argv[operands++] = arg;
            continue;
        }
        if (strcmp(arg, "--") == 0) {
            only_operands = 1;
            continue;
        }
        if (arg[1] == '-') {
            /* --name, --name=value, --name value */
            const char *name = arg + 2, *equals = strchr(name, '=');
            size_t name_len = equals ? (size_t)(equals - name) : strlen(name);
            const cli_option *o;
            const char *value = NULL;
            int r;
            for (o = options; o->long_name; o++)
                if (strlen(o->long_name) == name_len && strncmp(o->long_name, name, name_len) == 0)
                    break;
            if (!o->long_name)
                return cli_usage_error(command, "unknown option '%.*s'", (int)(name_len + 2), arg);
            if (o->takes_value) {
                if (equals)
                    value = equals + 1;
                else if (a + 1 < argc)
                    value = argv[++a];
                else
                    return cli_usage_error(command, "--%s needs a value", o->long_name);
            } else if (equals) {
                return cli_usage_error(command, "--%s takes no value", o->long_name);
            }
            {
                char spelled[64];
                snprintf(spelled, sizeof spelled, "--%s", o->long_name);
                r = o->id < 0 ? common_option(command, usage, o->id, spelled, value, common)
                              : handler(context, o->id, value);
            }
            if (r != 0)
                return r;
            continue;
        }
        /* -x, -xvalue, -x value, bundled flags -qh */
        {
            const char *p;
            for (p = arg + 1; *p; p++) {
                const cli_option *o;
                const char *value = NULL;
                char spelled[3] = { '-', *p, '\0' };
                int r;
                for (o = options; o->long_name; o++)
                    if (o->short_name == *p)
                        break;
                if (!o->long_name)
                    return cli_usage_error(command, "unknown option '-%c'", *p);
                if (o->takes_value) {
                    if (p[1])
                        value = p + 1;
                    else if (a + 1 < argc)
                        value = argv[++a];
                    else
                        return cli_usage_error(command, "-%c needs a value", *p);
                }
                r = o->id < 0 ? common_option(command, usage, o->id, spelled, value, common)
                              : handler(context, o->id, value);
                if (r != 0)
                    return r;
                if (o->takes_value)
                    break;
            }
        }
    }
    *operand_count = operands;
    return 0;
}

/* ---- Temporary files removed on signals ----
 * One output is pending at a time. The handler only reads these two
 * variables, and they are changed with the signals blocked, so it never sees
 * a half-written path. */
static char pending_temp[PATH_MAX + 32];
static volatile sig_atomic_t pending_armed;
static const int cleanup_signals[] = { SIGINT, SIGTERM, SIGHUP };

static void on_fatal_signal(int sig)
{
    if (pending_armed)
        (void)unlink(pending_temp);
    /* Die of the same signal, so that the parent sees why. */
    signal(sig, SIG_DFL);
    raise(sig);
}

void cli_install_signal_cleanup(void)
{
    size_t i;
    for (i = 0; i < sizeof cleanup_signals / sizeof cleanup_signals[0]; i++) {
        struct sigaction old, action;
        memset(&action, 0, sizeof action);
        action.sa_handler = on_fatal_signal;
        sigemptyset(&action.sa_mask);
        if (sigaction(cleanup_signals[i], NULL, &old) == 0 && old.sa_handler == SIG_IGN)
            continue; /* e.g. nohup: the caller asked for the signal to be ignored */
        sigaction(cleanup_signals[i], &action, NULL);
    }
}

static void block_cleanup_signals(sigset_t *old)
{
    sigset_t set;
    size_t i;
    sigemptyset(&set);
    for (i = 0; i < sizeof cleanup_signals / sizeof cleanup_signals[0]; i++)
        sigaddset(&set, cleanup_signals[i]);
    pthread_sigmask(SIG_BLOCK, &set, old);
}

static void restore_signals(const sigset_t *old)
{
    pthread_sigmask(SIG_SETMASK, old, NULL);
}

/* ---- Outputs ---- */

int cli_is_stdio(const char *path)
{
    return strcmp(path, "-") == 0;
}

static const struct {
    const char *extension, *name;
    cli_file_format format;
} file_formats[] = { { ".png", "PNG", CLI_FILE_PNG }, { ".exr", "OpenEXR", CLI_FILE_EXR } };

cli_file_format cli_output_format(const char *path)
{
    const char *slash = strrchr(path, '/'), *base = slash ? slash + 1 : path;
    const char *dot = strrchr(base, '.');
    size_t i;
    if (cli_is_stdio(path))
        return CLI_FILE_PNG;
    if (!dot || dot == base)
        return (cli_file_format)0;
    for (i = 0; i < sizeof file_formats / sizeof file_formats[0]; i++)
        if (strcasecmp(dot, file_formats[i].extension) == 0)
            return file_formats[i].format;
    return (cli_file_format)0;
}

/* "PNG (.png)" or "PNG (.png) and OpenEXR (.exr)": the formats of mask. */
static void format_names(unsigned formats, char *text, size_t size)
{
    size_t i, n = 0, count = 0, len = 0;
    for (i = 0; i < sizeof file_formats / sizeof file_formats[0]; i++)
        count += (formats & (unsigned)file_formats[i].format) != 0;
    text[0] = '\0';
    for (i = 0; i < sizeof file_formats / sizeof file_formats[0]; i++) {
        if (!(formats & (unsigned)file_formats[i].format))
            continue;
        n++;
        len += (size_t)snprintf(text + len, len < size ? size - len : 0, "%s%s (%s)",
                                n == 1 ? "" : n == count ? " and " : ", ", file_formats[i].name,
                                file_formats[i].extension);
        if (len >= size)
            return;
    }
}

int cli_output_check_as(const char *path, unsigned formats)
{
    struct stat st;
    const char *slash, *base, *dot;
    char names[128];
    cli_file_format format;
    formats |= CLI_FILE_PNG;
    if (cli_is_stdio(path)) {
        if (isatty(STDOUT_FILENO))
            return cli_fail("-: standard output is a terminal; redirect it to a file or a pipe for PNG bytes");
        return 0;
    }
    if (stat(path, &st) == 0) {
        if (S_ISDIR(st.st_mode))
            return cli_fail("%s: is a folder, not an output file", path);
        if (!S_ISREG(st.st_mode))
            return cli_fail("%s: exists and is not a regular file; refusing to replace it", path);
    } else if (lstat(path, &st) == 0) {
        return cli_fail("%s: is a symbolic link to nothing; refusing to replace it", path);
    }
    format = cli_output_format(path);
    if (format && (formats & (unsigned)format))
        return 0;
    format_names(formats, names, sizeof names);
    slash = strrchr(path, '/');
    base = slash ? slash + 1 : path;
    dot = strrchr(base, '.');
    if (dot && dot != base)
        return cli_fail("%s: cannot write '%s' files; the supported output %s %s", path, dot,
                        formats == CLI_FILE_PNG ? "format is" : "formats are", names);
    if (formats == CLI_FILE_PNG)
        return cli_fail("%s: the output needs the extension .png (the supported format), or - for standard output",
                        path);
    return cli_fail("%s: the output needs the extension of a supported format, %s, or - for standard output (PNG)",
                    path, names);
}

int cli_output_check(const char *path)
{
    return cli_output_check_as(path, CLI_FILE_PNG);
}

int cli_output_open(cli_output *out, const char *path)
{
    return cli_output_open_as(out, path, CLI_FILE_PNG);
}

int cli_output_open_as(cli_output *out, const char *path, unsigned formats)
{
    sigset_t old;
    char *resolved = NULL;
    struct stat st;
    size_t len;
    int fd, r;
    memset(out, 0, sizeof *out);
    out->name = path;
    if ((r = cli_output_check_as(path, formats)) != 0)
        return r;
    if (cli_is_stdio(path)) {
        out->file = stdout;
        return 0;
    }
    /* Writing through a symbolic link replaces the file it names, not the
     * link: the temporary file goes beside the real target. */
    if (lstat(path, &st) == 0 && S_ISLNK(st.st_mode)) {
        resolved = realpath(path, NULL);
        if (!resolved)
            return cli_fail("%s: %s", path, strerror(errno));
    } else {
        resolved = strdup(path);
        if (!resolved)
            return cli_fail("%s: out of memory", path);
    }
    len = strlen(resolved);
    if (len + 12 > sizeof pending_temp) {
        free(resolved);
        return cli_fail("%s: the path is too long", path);
    }
    out->target = resolved;
    out->temp = (char *)malloc(len + 12);
    if (!out->temp) {
        free(resolved);
        out->target = NULL;
        return cli_fail("%s: out of memory", path);
    }
    snprintf(out->temp, len + 12, "%s.tmpXXXXXX", resolved);
    block_cleanup_signals(&old);
    fd = mkstemp(out->temp);
    if (fd >= 0) {
        memcpy(pending_temp, out->temp, len + 12);
        pending_armed = 1;
    }
    restore_signals(&old);
    if (fd >= 0) {
        /* mkstemp creates 0600; give the file the mode a plain fopen would. */
        mode_t mask = umask(022);
        umask(mask);
        (void)fchmod(fd, 0666 & ~mask);
        out->file = fdopen(fd, "wb");
    }
    if (!out->file) {
        int e = errno;
        if (fd >= 0)
            close(fd);
        cli_output_abort(out);
        return cli_fail("%s: %s", path, strerror(e));
    }
    return 0;
}

static void output_free(cli_output *out)
{
    free(out->target);
    free(out->temp);
    out->target = out->temp = NULL;
    out->file = NULL;
}

void cli_output_abort(cli_output *out)
{
    sigset_t old;
    if (!out->temp) {
        out->file = NULL;
        return;
    }
    if (out->file)
        fclose(out->file);
    block_cleanup_signals(&old);
    unlink(out->temp);
    pending_armed = 0;
    restore_signals(&old);
    output_free(out);
}

int cli_output_commit(cli_output *out)
{
    sigset_t old;
    int e;
    if (!out->temp) {
        if (fflush(out->file) != 0)
            return cli_fail("%s: %s", out->name, strerror(errno));
        out->file = NULL;
        return 0;
    }
    if (fflush(out->file) != 0 || fsync(fileno(out->file)) != 0) {
        e = errno;
        cli_output_abort(out);
        return cli_fail("%s: %s", out->name, strerror(e));
    }
    e = fclose(out->file) != 0 ? errno : 0;
    out->file = NULL;
    if (e) {
        cli_output_abort(out);
        return cli_fail("%s: %s", out->name, strerror(e));
    }
    block_cleanup_signals(&old);
    if (rename(out->temp, out->target) != 0) {
        e = errno;
        unlink(out->temp);
    }
    pending_armed = 0;
    restore_signals(&old);
    output_free(out);
    return e ? cli_fail("%s: %s", out->name, strerror(e)) : 0;
}

int cli_check_output_dir(const char *dir)
{
    struct stat st;
    if (stat(dir, &st) != 0)
        return cli_fail("%s: %s", dir, strerror(errno));
    if (!S_ISDIR(st.st_mode))
        return cli_fail("%s: is not a folder", dir);
    return 0;
}

char *cli_batch_output_path(const char *dir, const char *input)
{
    const char *slash = strrchr(input, '/'), *base = slash ? slash + 1 : input;
    const char *dot = strrchr(base, '.');
    size_t base_len = dot && dot != base ? (size_t)(dot - base) : strlen(base);
    size_t size = strlen(dir) + 1 + base_len + 5;
    char *path = (char *)malloc(size);
    if (path)
        snprintf(path, size, "%s/%.*s.png", dir, (int)base_len, base);
    return path;
}

/* ---- Progress ---- */

static pthread_mutex_t progress_lock = PTHREAD_MUTEX_INITIALIZER;

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void cli_progress_begin(cli_progress *progress, const char *label, uint64_t total)
{
    const char *delay = getenv("TBN_PROGRESS_DELAY");
    memset(progress, 0, sizeof *progress);
    progress->label = label;
    progress->total = total ? total : 1;
    progress->start = now_seconds();
    progress->delay = 1.0;
    if (delay && *delay) {
        char *end;
        double d = strtod(delay, &end);
        if (*end == '\0' && d >= 0 && d < 1e9)
            progress->delay = d;
    }
    progress->enabled = !cli_is_quiet() && isatty(STDERR_FILENO);
}

void cli_progress_add(cli_progress *progress, uint64_t done)
{
    double t;
    if (!progress || !progress->enabled)
        return;
    pthread_mutex_lock(&progress_lock);
    progress->done += done;
    t = now_seconds();
    /* At most ten updates a second, once the job has run for the delay. */
    if (t - progress->start >= progress->delay && t - progress->last_print >= 0.1) {
        unsigned percent = (unsigned)(100 * (progress->done > progress->total ? progress->total : progress->done) /
                                      progress->total);
        fprintf(stderr, "\rtbn: %s: %3u%%", progress->label, percent);
        fflush(stderr);
        progress->last_print = t;
        progress->shown = 1;
    }
    pthread_mutex_unlock(&progress_lock);
}

int cli_output_finish(cli_output *out, int r, cli_progress *progress)
{
    if (r == 0)
        r = cli_output_commit(out);
    else
        cli_output_abort(out);
    cli_progress_end(progress);
    return r;
}

void cli_progress_row(void *progress, uint32_t rows)
{
    (void)rows;
    cli_progress_add((cli_progress *)progress, 1);
}

void cli_progress_end(cli_progress *progress)
{
    if (!progress->enabled || !progress->shown)
        return;
    fprintf(stderr, "\rtbn: %s: 100%%\n", progress->label);
    fflush(stderr);
    progress->shown = 0;
}

/* ---- Inputs to outputs ---- */

int cli_run_inputs(const char *command, const cli_common *common, char **operands, int operand_count,
                   cli_input_work work, void *context)
{
    char **outputs;
    int i, j, failed = 0, r;
    if (!common->output_dir) {
        if (operand_count != 2)
            return cli_usage_error(command, "needs IN.png and OUT.png, or inputs and -o DIR");
        return work(context, operands[0], operands[1]);
    }
    if (operand_count < 1)
        return cli_usage_error(command, "needs at least one input with -o DIR");
    for (i = 0; i < operand_count; i++)
        if (cli_is_stdio(operands[i]))
            return cli_usage_error(command, "standard input (-) has no name to write under -o DIR; "
                                   "use IN OUT instead");
    if ((r = cli_check_output_dir(common->output_dir)) != 0)
        return r;
    outputs = (char **)calloc((size_t)operand_count, sizeof *outputs);
    if (!outputs)
        return cli_fail("out of memory");
    for (i = 0; i < operand_count && !failed; i++) {
        outputs[i] = cli_batch_output_path(common->output_dir, operands[i]);
        if (!outputs[i])
            failed = cli_fail("out of memory");
        for (j = 0; j < i && !failed; j++)
            if (strcmp(outputs[i], outputs[j]) == 0)
                failed = cli_fail("%s and %s would both be written to %s", operands[j], operands[i], outputs[i]);
    }
    if (!failed)
        for (i = 0; i < operand_count; i++)
            if (work(context, operands[i], outputs[i]) != 0)
                failed = CLI_EXIT_FAILURE;
    for (i = 0; i < operand_count; i++)
        free(outputs[i]);
    free(outputs);
    return failed ? CLI_EXIT_FAILURE : 0;
}
