/* The shared unit of the tbn command: exit codes, messages, option parsing
 * and help, safe output (temporary file, rename, cleanup on signals, "-"),
 * and progress reports. Every subcommand goes through it, so that they all
 * follow the same conventions. */
#ifndef TBN_TOOL_CLI_H
#define TBN_TOOL_CLI_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

/* The exit statuses tbn(1) documents. */
enum { CLI_EXIT_OK = 0, CLI_EXIT_FAILURE = 1, CLI_EXIT_USAGE = 2 };

/* Prints "tbn: MESSAGE" as one line on stderr; returns CLI_EXIT_FAILURE. */
int cli_fail(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* Prints "tbn: COMMAND: MESSAGE (see 'tbn COMMAND --help')" as one line on
 * stderr; returns CLI_EXIT_USAGE. */
int cli_usage_error(const char *command, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* -q: when set, nothing but errors is written to stderr or stdout. */
void cli_set_quiet(int quiet);
int cli_is_quiet(void);

/* ---- Options ----
 * GNU style: "--name value", "--name=value", "-x value", "-xvalue", flags
 * bundled ("-qh"), options anywhere among the operands, "--" ends the
 * options and "-" is an operand (standard input or output). Long names must
 * be given in full. */
typedef struct cli_option {
    const char *long_name; /* without the leading "--" */
    char short_name;       /* 0: long form only */
    int takes_value;
    int id;                /* positive: the command's own; negative: a common option below */
} cli_option;

/* The options several commands share, parsed into cli_common. */
enum {
    CLI_OPT_HELP = -1,
    CLI_OPT_JOBS = -2,
    CLI_OPT_QUIET = -3,
    CLI_OPT_MAX_PIXELS = -4,
    CLI_OPT_OUTPUT_DIR = -5
};
#define CLI_OPTION_HELP { "help", 'h', 0, CLI_OPT_HELP }
#define CLI_OPTION_QUIET { "quiet", 'q', 0, CLI_OPT_QUIET }
#define CLI_OPTION_OUTPUT_DIR { "output-dir", 'o', 1, CLI_OPT_OUTPUT_DIR }
/* The options of every command that reads and writes images. */
#define CLI_IMAGE_OPTIONS CLI_OPTION_HELP, CLI_OPTION_QUIET, CLI_OPTION_OUTPUT_DIR, \
    { "jobs", 'j', 1, CLI_OPT_JOBS }, { "max-pixels", 0, 1, CLI_OPT_MAX_PIXELS }
#define CLI_OPTIONS_END { NULL, 0, 0, 0 }

/* The default --max-pixels: 2^28, a 16384 x 16384 image. */
#define CLI_DEFAULT_MAX_PIXELS ((uint64_t)1 << 28)

typedef struct cli_common {
    unsigned jobs;          /* -j: threads; default: the online cores */
    uint64_t max_pixels;    /* --max-pixels */
    const char *output_dir; /* -o: NULL when not given */
} cli_common;

/* Called for each of the command's own options (positive id); value is NULL
 * for an option without one. Returns 0, or the result of cli_usage_error. */
typedef int (*cli_option_handler)(void *context, int id, const char *value);

/* The result of cli_parse besides the exit statuses: help was printed. */
enum { CLI_PARSE_HELP = -1 };

/* Parses argv (the arguments after the command's name) against options.
 * Operands are moved, in order, to the front of argv and counted in
 * *operand_count. Returns 0; CLI_PARSE_HELP when -h printed usage to stdout
 * (the command then exits 0); or CLI_EXIT_USAGE after a one-line message. */
int cli_parse(const char *command, const char *usage, const cli_option *options, int argc, char **argv,
              cli_option_handler handler, void *context, cli_common *common, int *operand_count);

/* Value parsers for option handlers: 0 on success, -1 when text is not a
 * whole number in [min, max] (decimal) or a finite float of at most 1e30 in
 * magnitude. */
int cli_parse_u64(const char *text, uint64_t min, uint64_t max, uint64_t *out);
int cli_parse_float(const char *text, float *out);
/* The index of word in names (NULL-terminated), or -1. */
int cli_lookup(const char *word, const char *const *names);

/* ---- Inputs and outputs ---- */

/* True for the operand "-": standard input or output. */
int cli_is_stdio(const char *path);

/* An output being written: a temporary file beside the target, renamed over
 * it by cli_output_commit; or standard output for "-". */
typedef struct cli_output {
    FILE *file;
    const char *name; /* as given, for messages */
    char *target;     /* the file renamed over (symbolic links resolved); NULL for standard output */
    char *temp;       /* the temporary file; NULL for standard output */
} cli_output;

/* Checks that path can be an output: "-" (standard output, unless it is a
 * terminal), or a name ending in ".png" that does not exist or is a regular
 * file. Returns 0, or CLI_EXIT_FAILURE after a one-line message. Cheap: for
 * checking every output of a command before any work. */
int cli_output_check(const char *path);

/* The file formats an output may have, chosen by its extension. */
typedef enum cli_file_format { CLI_FILE_PNG = 1, CLI_FILE_EXR = 2 } cli_file_format;

/* cli_output_check for an output that may also be one of the formats in
 * the mask formats (CLI_FILE_PNG | CLI_FILE_EXR ...); PNG is always one,
 * and "-" is PNG. */
int cli_output_check_as(const char *path, unsigned formats);
/* The format of path by its extension (CLI_FILE_PNG for "-"), or 0. */
cli_file_format cli_output_format(const char *path);

/* cli_output_check, then creates the temporary file (removed again if the
 * process is stopped by SIGINT, SIGTERM or SIGHUP before the commit).
 * Returns 0 or CLI_EXIT_FAILURE after a message. */
int cli_output_open(cli_output *out, const char *path);
/* cli_output_open for cli_output_check_as's formats. */
int cli_output_open_as(cli_output *out, const char *path, unsigned formats);
/* Flushes, syncs and renames the temporary file over the target. Returns 0,
 * or CLI_EXIT_FAILURE after a message (the temporary file is then removed). */
int cli_output_commit(cli_output *out);
/* Removes the temporary file; the target is left as it was. */
void cli_output_abort(cli_output *out);

/* Installs the handlers that remove a pending temporary file on SIGINT,
 * SIGTERM and SIGHUP (signals the caller's parent ignores stay ignored). */
void cli_install_signal_cleanup(void);

/* The output path of input in folder dir for batch runs: dir/NAME.png where
 * NAME is input's base name without its extension. Returns a malloc'ed
 * string, or NULL when out of memory. */
char *cli_batch_output_path(const char *dir, const char *input);

/* Checks that dir is an existing folder. Returns 0 or CLI_EXIT_FAILURE after a
 * message. */
int cli_check_output_dir(const char *dir);

/* One input to one output, for cli_run_inputs: returns an exit status. */
typedef int (*cli_input_work)(void *context, const char *input, const char *output);

/* The operands of a command that maps one input to one output: IN OUT, or
 * with -o DIR any number of inputs, each written to cli_batch_output_path.
 * Runs work for each pair in order, also after a failure; returns 0, the
 * usage error for wrong operands, or CLI_EXIT_FAILURE when any pair failed. */
int cli_run_inputs(const char *command, const cli_common *common, char **operands, int operand_count,
                   cli_input_work work, void *context);

/* ---- Progress ----
 * A line on stderr, rewritten in place, for jobs that run over a second
 * (TBN_PROGRESS_DELAY seconds): only when stderr is a terminal and -q is not
 * given. add may be called from any thread. */
typedef struct cli_progress {
    const char *label;
    uint64_t total, done;
    double start, delay, last_print;
    int enabled, shown;
} cli_progress;

void cli_progress_begin(cli_progress *progress, const char *label, uint64_t total);
/* Adds done units of work; thread-safe. */
void cli_progress_add(cli_progress *progress, uint64_t done);
/* Ends the line if one was shown. */
void cli_progress_end(cli_progress *progress);
/* A command's last step on its output: commits it when r is 0 (returning
 * cli_output_commit's result), else removes the temporary file and returns
 * r; ends progress's line either way. */
int cli_output_finish(cli_output *out, int r, cli_progress *progress);
/* A PNG writer's progress callback (context: a cli_progress) that counts
 * one unit a row. */
void cli_progress_row(void *progress, uint32_t rows);

/* The number of online cores, at least 1. */
unsigned cli_online_cores(void);

#endif
