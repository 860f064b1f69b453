/*
 * The timing core of tbn-bench. A module's bench file builds its inputs,
 * touches every buffer once (first-touch page faults are slow on some hosts
 * and must not be timed), then times each candidate through bench_run with a
 * bench_row describing it. Candidates are thin adapters of one signature:
 * void fn(void *arg), one repetition of the work.
 */
#ifndef TBN_BENCH_H
#define TBN_BENCH_H

#define _POSIX_C_SOURCE 200809L

#include <config.h>

#include <stddef.h>
#include <stdint.h>

typedef struct bench_ctx bench_ctx;

typedef void (*bench_fn)(void *arg);

typedef struct bench_row {
    const char *group;     /* what is computed, e.g. "vertex_tangents/lengyel" */
    const char *size;      /* input label, e.g. "2M tri ordered" */
    const char *candidate; /* "memcpy", "libtbn", "scalar", or a peer's name */
    double items;          /* items one repetition processes */
    const char *unit;      /* what an item is: "tri", "px", "normal", "vertex" */
    double bytes;          /* bytes one repetition reads and writes, for GB/s */
} bench_row;

/* Warms up, calibrates the repetition count to the context's target time,
 * takes several samples and prints one row: items/s, ns/item (median, min),
 * GB/s, the ratio to the last memcpy row of the same group and size, and the
 * ratio to the libtbn row of the same group and size. Returns the median
 * nanoseconds per repetition. A "memcpy" or "libtbn" candidate becomes the
 * reference for the rows after it. */
double bench_run(bench_ctx *ctx, const bench_row *row, bench_fn fn, void *arg);

/* bench_run with a note printed at the end of the row (the CSV's last field),
 * e.g. how much of a peer's output agrees with libtbn's. The note holds no
 * comma. */
double bench_run_note(bench_ctx *ctx, const bench_row *row, bench_fn fn, void *arg, const char *note);

/* Times memcpy of bytes bytes as the group's bandwidth reference
 * (candidate "memcpy"); items and unit as for the group's other rows. */
double bench_memcpy(bench_ctx *ctx, const char *group, const char *size, double items,
                    const char *unit, size_t bytes);

/* Whether rows of group are wanted (--only NAME matches a prefix of group). */
int bench_selected(const bench_ctx *ctx, const char *group);

/* Sizes: --quick gives tiny inputs, --size N overrides the full size. */
int bench_quick(const bench_ctx *ctx);
size_t bench_size_override(const bench_ctx *ctx);

/* Records a correctness check of a candidate's output; a failed check is
 * printed and makes tbn-bench exit non-zero. */
void bench_check(bench_ctx *ctx, int ok, const char *what);

/* Keeps a result alive so the optimiser cannot drop the work. */
void bench_sink(const void *data, size_t bytes);

/* Allocates and touches (writes) every page, so timed loops never fault. */
void *bench_alloc(size_t bytes);
void bench_free(void *p);

/* A deterministic generator for inputs. */
uint64_t bench_rand(uint64_t *state);
double bench_rand_unit(uint64_t *state);

/* Each module's benches. */
typedef struct bench_module {
    const char *name;
    void (*run)(bench_ctx *ctx);
} bench_module;

void bench_basis(bench_ctx *ctx);
void bench_frame(bench_ctx *ctx);
void bench_vertex(bench_ctx *ctx);
void bench_mikk(bench_ctx *ctx);
void bench_height(bench_ctx *ctx);
void bench_encode(bench_ctx *ctx);
void bench_texel(bench_ctx *ctx);
void bench_bvh(bench_ctx *ctx);
void bench_mip(bench_ctx *ctx);
void bench_bake(bench_ctx *ctx);

#endif
