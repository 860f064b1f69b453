/* Threads over the library's rows forms: one image split into bands of rows,
 * each band computed by whichever thread is free. The library itself stays
 * free of threads; the rows forms promise that bands computed separately give
 * the bytes of one whole call, so the output does not depend on -j. */
#ifndef TBN_TOOL_THREADS_H
#define TBN_TOOL_THREADS_H

#include <stdint.h>

#include "cli.h"

/* Computes rows [row_begin, row_end) into the command's output; returns 0,
 * or nonzero to stop the run (the first nonzero result is returned). */
typedef int (*cli_rows_work)(void *context, uint32_t row_begin, uint32_t row_end);

/* Runs work over rows [0, rows) on jobs threads (the calling thread among
 * them), adding each finished band's rows to progress (may be NULL).
 * Returns 0 or the first nonzero result of work. Threads that cannot be
 * started leave their bands to the others. */
int cli_run_rows(uint32_t rows, unsigned jobs, cli_rows_work work, void *context, cli_progress *progress);

#endif
