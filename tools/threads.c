/* A band queue shared by a few pthreads: each takes the next band under a
 * mutex, so a slow band (a busy core, a page fault) does not hold the others
 * back as a fixed split into jobs parts would. */
#define _POSIX_C_SOURCE 200809L

#include "threads.h"

#include <pthread.h>
#include <stdlib.h>

typedef struct band_queue {
    pthread_mutex_t lock;
    uint32_t next, rows, band;
    int result;
    cli_rows_work work;
    void *context;
    cli_progress *progress;
} band_queue;

static void *run_bands(void *arg)
{
    band_queue *q = (band_queue *)arg;
    for (;;) {
        uint32_t begin, end;
        int r;
        pthread_mutex_lock(&q->lock);
        if (q->result != 0 || q->next >= q->rows) {
            pthread_mutex_unlock(&q->lock);
            return NULL;
        }
        begin = q->next;
        end = q->rows - begin > q->band ? begin + q->band : q->rows;
        q->next = end;
        pthread_mutex_unlock(&q->lock);
        r = q->work(q->context, begin, end);
        if (r != 0) {
            pthread_mutex_lock(&q->lock);
            if (q->result == 0)
                q->result = r;
            pthread_mutex_unlock(&q->lock);
            return NULL;
        }
        cli_progress_add(q->progress, end - begin);
    }
}

int cli_run_rows(uint32_t rows, unsigned jobs, cli_rows_work work, void *context, cli_progress *progress)
{
    band_queue q;
    pthread_t *threads;
    unsigned started = 0, t;
    uint32_t band;
    if (rows == 0)
        return 0;
    if (jobs < 1)
        jobs = 1;
    if (jobs > rows)
        jobs = rows;
    /* About eight bands a thread, for balance, of at most 64 rows, so that
     * progress moves and a band's working set stays in cache. */
    band = rows / (8u * jobs);
    band = band < 1 ? 1 : band > 64 ? 64 : band;
    q.next = 0;
    q.rows = rows;
    q.band = band;
    q.result = 0;
    q.work = work;
    q.context = context;
    q.progress = progress;
    if (pthread_mutex_init(&q.lock, NULL) != 0)
        return -1;
    threads = jobs > 1 ? (pthread_t *)malloc((jobs - 1) * sizeof(pthread_t)) : NULL;
    if (threads)
        for (t = 0; t + 1 < jobs; t++) {
            if (pthread_create(&threads[t], NULL, run_bands, &q) != 0)
                break;
            started++;
        }
    run_bands(&q);
    for (t = 0; t < started; t++)
        pthread_join(threads[t], NULL);
    free(threads);
    pthread_mutex_destroy(&q.lock);
    return q.result;
}
