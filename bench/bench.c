/* The timing core: calibration, samples, medians and the table. */
#include "bench.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bench_ctx.h"

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static int compare_doubles(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static volatile unsigned char sink_byte;

void bench_sink(const void *data, size_t bytes)
{
    const unsigned char *p = (const unsigned char *)data;
    unsigned char acc = 0;
    size_t i, step = bytes / 64 + 1;
    for (i = 0; i < bytes; i += step)
        acc ^= p[i];
    sink_byte ^= acc;
}

void *bench_alloc(size_t bytes)
{
    void *p = NULL;
    size_t align = 64, rounded = (bytes + align - 1) / align * align;
    if (rounded == 0)
        rounded = align;
    p = aligned_alloc(align, rounded);
    if (!p) {
        fprintf(stderr, "tbn-bench: out of memory (%zu bytes)\n", bytes);
        exit(2);
    }
    memset(p, 0, rounded);
    return p;
}

void bench_free(void *p)
{
    free(p);
}

uint64_t bench_rand(uint64_t *state)
{
    uint64_t x = *state;
    x ^= x >> 12; x ^= x << 25; x ^= x >> 27;
    *state = x;
    return x * 0x2545F4914F6CDD1DULL;
}

double bench_rand_unit(uint64_t *state)
{
    return (double)(bench_rand(state) >> 11) * (1.0 / 9007199254740992.0);
}

int bench_selected(const bench_ctx *ctx, const char *group)
{
    return !ctx->only || strncmp(group, ctx->only, strlen(ctx->only)) == 0;
}

int bench_quick(const bench_ctx *ctx)
{
    return ctx->quick;
}

size_t bench_size_override(const bench_ctx *ctx)
{
    return ctx->size;
}

void bench_check(bench_ctx *ctx, int ok, const char *what)
{
    if (!ok) {
        fprintf(stderr, "tbn-bench: CHECK FAILED: %s\n", what);
        ctx->failures++;
    }
}

static int same_input(const char *group_a, const char *size_a, const char *group_b, const char *size_b)
{
    return strcmp(group_a, group_b) == 0 && strcmp(size_a, size_b) == 0;
}

static void print_ratio(char *out, size_t n, double reference_ns, double ns)
{
    if (reference_ns > 0)
        snprintf(out, n, "%.2f", ns / reference_ns);
    else
        snprintf(out, n, "-");
}

double bench_run(bench_ctx *ctx, const bench_row *row, bench_fn fn, void *arg)
{
    return bench_run_note(ctx, row, fn, arg, NULL);
}

double bench_run_note(bench_ctx *ctx, const bench_row *row, bench_fn fn, void *arg, const char *note)
{
    enum { MAX_SAMPLES = 15 };
    double samples[MAX_SAMPLES], start, elapsed, median, best, per_item, rate, gbps;
    double target = ctx->quick ? 2e6 : 4e7; /* ns per sample */
    int nsamples = ctx->quick ? 3 : 9, s;
    long reps = 1, r;
    char vs_memcpy[32], vs_libtbn[32];

    fn(arg); /* warm-up: caches, branch predictors, lazy page mappings */
    for (;;) {
        start = now_ns();
        for (r = 0; r < reps; r++)
            fn(arg);
        elapsed = now_ns() - start;
        if (elapsed >= target / 4 || reps >= (1L << 30))
            break;
        reps *= elapsed > 0 && target / 4 / elapsed < 16 ? 2 : 16;
    }
    if (elapsed > 0)
        reps = (long)((double)reps * target / elapsed);
    if (reps < 1)
        reps = 1;
    for (s = 0; s < nsamples; s++) {
        start = now_ns();
        for (r = 0; r < reps; r++)
            fn(arg);
        samples[s] = (now_ns() - start) / (double)reps;
    }
    qsort(samples, (size_t)nsamples, sizeof samples[0], compare_doubles);
    median = samples[nsamples / 2];
    best = samples[0];

    if (strcmp(row->candidate, "memcpy") == 0) {
        snprintf(ctx->memcpy_group, sizeof ctx->memcpy_group, "%s", row->group);
        snprintf(ctx->memcpy_size, sizeof ctx->memcpy_size, "%s", row->size);
        ctx->memcpy_ns = median;
    }
    if (strcmp(row->candidate, "libtbn") == 0) {
        snprintf(ctx->libtbn_group, sizeof ctx->libtbn_group, "%s", row->group);
        snprintf(ctx->libtbn_size, sizeof ctx->libtbn_size, "%s", row->size);
        ctx->libtbn_ns = median;
    }
    print_ratio(vs_memcpy, sizeof vs_memcpy,
                same_input(ctx->memcpy_group, ctx->memcpy_size, row->group, row->size) ? ctx->memcpy_ns : 0,
                median);
    print_ratio(vs_libtbn, sizeof vs_libtbn,
                same_input(ctx->libtbn_group, ctx->libtbn_size, row->group, row->size) ? ctx->libtbn_ns : 0,
                median);
    per_item = median / row->items;
    rate = row->items / median * 1e9;
    gbps = row->bytes / median;
    if (ctx->csv)
        printf("%s,%s,%s,%.6g,%s,%.4f,%.4f,%.3f,%s,%s,%s\n", row->group, row->size, row->candidate, rate,
               row->unit, per_item, best / row->items, gbps, vs_memcpy, vs_libtbn, note ? note : "");
    else
        printf("%-38s %-16s %-14s %9.2f M%-6s/s %9.3f %9.3f %7.2f %7s %7s%s%s\n", row->group, row->size,
               row->candidate, rate / 1e6, row->unit, per_item, best / row->items, gbps, vs_memcpy,
               vs_libtbn, note ? "  " : "", note ? note : "");
    fflush(stdout);
    return median;
}

typedef struct memcpy_arg {
    void *dst;
    const void *src;
    size_t bytes;
} memcpy_arg;

static void run_memcpy(void *arg)
{
    memcpy_arg *m = (memcpy_arg *)arg;
    memcpy(m->dst, m->src, m->bytes);
    bench_sink(m->dst, 1);
}

double bench_memcpy(bench_ctx *ctx, const char *group, const char *size, double items,
                    const char *unit, size_t bytes)
{
    /* A copy reads and writes: half the bytes each way, the same traffic as a
     * kernel that reads its input and writes its output once. */
    size_t half = bytes / 2 ? bytes / 2 : 1;
    void *src = bench_alloc(half);
    memcpy_arg m;
    bench_row row;
    double ns;
    m.src = src;
    m.dst = bench_alloc(half);
    m.bytes = half;
    row.group = group;
    row.size = size;
    row.candidate = "memcpy";
    row.items = items;
    row.unit = unit;
    row.bytes = (double)bytes;
    ns = bench_run(ctx, &row, run_memcpy, &m);
    bench_free(src);
    bench_free(m.dst);
    return ns;
}
