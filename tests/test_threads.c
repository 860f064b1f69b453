/* Eight threads call every public function at once on shared read-only
 * inputs, each with its own outputs and scratch; every result must equal the
 * single-threaded one byte for byte. Run under ThreadSanitizer in CI. */
#define _POSIX_C_SOURCE 200809L
#include <config.h>

#include <pthread.h>

#include "every_call.h"
#include "testutil.h"

enum { THREADS = 8, ROUNDS = 6 };

static every_input shared_input;
static every_output reference;

typedef struct worker {
    every_output out;
    unsigned char *scratch;
    size_t scratch_size;
    int mismatches;
} worker;

static void *work(void *arg)
{
    worker *w = (worker *)arg;
    int r;
    for (r = 0; r < ROUNDS; r++) {
        every_call(&shared_input, &w->out, w->scratch, w->scratch_size);
        if (memcmp(&w->out, &reference, sizeof reference) != 0)
            w->mismatches++;
    }
    return NULL;
}

START_TEST(threads_agree_with_one_thread)
{
    static worker workers[THREADS];
    pthread_t threads[THREADS];
    size_t scratch_size;
    unsigned char *scratch;
    int i, s;

    every_input_build(&shared_input);
    scratch_size = every_scratch_size(&shared_input);
    ck_assert_uint_gt(scratch_size, 0);
    scratch = (unsigned char *)malloc(scratch_size);
    ck_assert_ptr_nonnull(scratch);
    every_call(&shared_input, &reference, scratch, scratch_size);
    free(scratch);
    for (s = 0; s < 64; s++)
        ck_assert_msg(reference.status[s] == TBN_OK, "call %d gave %s", s,
                      tbn_status_string((tbn_status)reference.status[s]));
    /* Rays from inside the closed sphere all hit, the same in both BVHs. */
    for (s = 0; s < EC_RAYS; s++) {
        ck_assert_int_eq(reference.hit[0][s], 1);
        ck_assert_int_eq(reference.hit[1][s], 1);
        ck_assert(memcmp(&reference.hits[0][s], &reference.hits[1][s], sizeof(tbn_hit)) == 0);
    }

    for (i = 0; i < THREADS; i++) {
        workers[i].scratch_size = scratch_size;
        workers[i].scratch = (unsigned char *)malloc(scratch_size);
        workers[i].mismatches = 0;
        ck_assert_ptr_nonnull(workers[i].scratch);
        ck_assert_int_eq(pthread_create(&threads[i], NULL, work, &workers[i]), 0);
    }
    for (i = 0; i < THREADS; i++) {
        ck_assert_int_eq(pthread_join(threads[i], NULL), 0);
        ck_assert_msg(workers[i].mismatches == 0, "thread %d differed in %d of %d rounds", i,
                      workers[i].mismatches, ROUNDS);
        free(workers[i].scratch);
    }
}
END_TEST

static Suite *threads_suite(void)
{
    Suite *s = suite_create("threads");
    TCase *core = tcase_create("core");
    tcase_set_timeout(core, 300);
    tcase_add_test(core, threads_agree_with_one_thread);
    suite_add_tcase(s, core);
    return s;
}

int main(void)
{
    return test_run_suite(threads_suite());
}
