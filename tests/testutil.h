/* Shared by the Check test programs. */
#ifndef TBN_TESTUTIL_H
#define TBN_TESTUTIL_H

#include <check.h>
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tbn.h"

/* Asserts |a - b| <= tol (a tolerance of 0 asks for equality), naming the
 * expressions on failure. Check's own _tol macros compare with a strict <. */
#define ASSERT_NEAR(a, b, tol) do { \
        double a_ = (double)(a), b_ = (double)(b), tol_ = (double)(tol); \
        ck_assert_msg(fabs(a_ - b_) <= tol_, "%s = %.9g, expected %s = %.9g within %g", #a, a_, #b, b_, \
                      tol_); \
    } while (0)

#define ASSERT_VEC3_NEAR(v, x, y, z, tol) do { \
        ASSERT_NEAR((v)[0], (x), (tol)); \
        ASSERT_NEAR((v)[1], (y), (tol)); \
        ASSERT_NEAR((v)[2], (z), (tol)); \
    } while (0)

#define ASSERT_STATUS(call, expected) do { \
        tbn_status status_ = (call); \
        ck_assert_msg(status_ == (expected), "%s gave %d (%s), expected %d", #call, \
                      (int)status_, tbn_status_string(status_), (int)(expected)); \
    } while (0)

/* A guarded buffer: size bytes filled with a sentinel, with a sentinel zone on
 * each side, to prove that a call wrote nothing (or nothing outside). */
enum { GUARD_BYTES = 64, GUARD_FILL = 0xA5 };

static inline unsigned char *guard_alloc(size_t size)
{
    unsigned char *block = (unsigned char *)malloc(size + 2 * GUARD_BYTES);
    ck_assert_ptr_nonnull(block);
    memset(block, GUARD_FILL, size + 2 * GUARD_BYTES);
    return block + GUARD_BYTES;
}

/* True when the whole region, guards included, still holds the sentinel. */
static inline int guard_untouched(const unsigned char *data, size_t size)
{
    const unsigned char *block = data - GUARD_BYTES;
    size_t i;
    for (i = 0; i < size + 2 * GUARD_BYTES; i++)
        if (block[i] != GUARD_FILL)
            return 0;
    return 1;
}

/* True when only the guard zones hold the sentinel (the body may be written). */
static inline int guard_intact(const unsigned char *data, size_t size)
{
    const unsigned char *block = data - GUARD_BYTES;
    size_t i;
    for (i = 0; i < GUARD_BYTES; i++)
        if (block[i] != GUARD_FILL || data[size + i] != GUARD_FILL)
            return 0;
    return 1;
}

static inline void guard_free(unsigned char *data)
{
    free(data - GUARD_BYTES);
}

/* A small deterministic generator (xorshift64*) so tests draw the same values on
 * every machine. */
static inline uint64_t test_rand_next(uint64_t *state)
{
    uint64_t x = *state;
    x ^= x >> 12; x ^= x << 25; x ^= x >> 27;
    *state = x;
    return x * 0x2545F4914F6CDD1DULL;
}

/* Uniform in [0, 1). */
static inline double test_rand_unit(uint64_t *state)
{
    return (double)(test_rand_next(state) >> 11) * (1.0 / 9007199254740992.0);
}

/* A float of random sign whose exponent is drawn from [emin, emax] (below
 * -126, a subnormal), or now and then 0, -0, 1 or a value with a short
 * mantissa. */
static inline float test_hostile_float(uint64_t *rng, int emin, int emax)
{
    uint64_t r = test_rand_next(rng);
    uint32_t sign = (uint32_t)(r & 1u) << 31, mantissa = (uint32_t)(r >> 8) & 0x7fffffu, u;
    int e = emin + (int)((r >> 40) % (uint64_t)(emax - emin + 1));
    float f;
    switch ((r >> 32) % 16) {
    case 0: return 0.0f;
    case 1: return -0.0f;
    case 2: return 1.0f;
    case 3: u = sign | (mantissa & 0xffffu); break;
    default:
        u = e < -126 ? sign | (mantissa >> (-126 - e < 23 ? -126 - e : 23))
                     : sign | (uint32_t)(e + 127) << 23 | mantissa;
        break;
    }
    memcpy(&f, &u, sizeof f);
    return f;
}

/* Whether the tests run under an emulator whose floating point is not the
 * machine's: TBN_TEST_EMULATED_FP set in the environment, as CI's valgrind
 * pass sets it (valgrind 3.19's double fused multiply-adds give +0 where the
 * result is -0, which the AVX2 kernels' exact multiply-adds can meet). The tests that hash exact output bits against
 * those of native builds then run for their memory checks alone. */
static inline bool test_fp_emulated(void)
{
    return getenv("TBN_TEST_EMULATED_FP") != NULL;
}

/* h (TEST_HASH_START to begin) extended by FNV-1a over `words` 32-bit words
 * at p, each taken low byte first, so that the same values hash the same on
 * every machine. */
#define TEST_HASH_START 1469598103934665603u
static inline uint64_t test_hash_words(uint64_t h, const void *p, size_t words)
{
    const unsigned char *b = (const unsigned char *)p;
    size_t i;
    for (i = 0; i < words; i++) {
        uint32_t w;
        int k;
        memcpy(&w, b + 4 * i, 4);
        for (k = 0; k < 4; k++) {
            h ^= (w >> (8 * k)) & 0xffu;
            h *= 1099511628211u; /* FNV-1a */
        }
    }
    return h;
}

/* Runs one suite and returns the process exit status. */
static inline int test_run_suite(Suite *suite)
{
    SRunner *runner = srunner_create(suite);
    int failed;
    srunner_run_all(runner, CK_NORMAL);
    failed = srunner_ntests_failed(runner);
    srunner_free(runner);
    return failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}

#endif
