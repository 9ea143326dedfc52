/* tests/ltc_test.h -- a minimal test harness: each test executable holds named cases; CTest runs one case
 * per test (`test_arena alignment`), or all of them with no argument. */
#ifndef LTC_TEST_H
#define LTC_TEST_H

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct ltc_test_case {
    const char *name;
    void (*fn)(void);
} ltc_test_case;

extern int ltc_test_failures;
int ltc_test_failures = 0;

#define CHECK(cond)                                                                       \
    do {                                                                                  \
        if (!(cond)) {                                                                    \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond);      \
            ltc_test_failures++;                                                          \
        }                                                                                 \
    } while (0)

#define CHECK_MSG(cond, ...)                                                              \
    do {                                                                                  \
        if (!(cond)) {                                                                    \
            fprintf(stderr, "%s:%d: CHECK failed: %s: ", __FILE__, __LINE__, #cond);      \
            fprintf(stderr, __VA_ARGS__);                                                 \
            fputc('\n', stderr);                                                          \
            ltc_test_failures++;                                                          \
        }                                                                                 \
    } while (0)

#define CHECK_EQ_INT(a, b)                                                                \
    do {                                                                                  \
        long long ltc_a_ = (long long)(a), ltc_b_ = (long long)(b);                       \
        if (ltc_a_ != ltc_b_) {                                                           \
            fprintf(stderr, "%s:%d: CHECK failed: %s == %s (%lld vs %lld)\n", __FILE__,   \
                    __LINE__, #a, #b, ltc_a_, ltc_b_);                                    \
            ltc_test_failures++;                                                          \
        }                                                                                 \
    } while (0)

#define CHECK_STR(a, b)                                                                   \
    do {                                                                                  \
        const char *ltc_a_ = (a), *ltc_b_ = (b);                                          \
        if (strcmp(ltc_a_, ltc_b_) != 0) {                                                \
            fprintf(stderr, "%s:%d: CHECK failed: %s == \"%s\" (got \"%s\")\n", __FILE__, \
                    __LINE__, #a, ltc_b_, ltc_a_);                                        \
            ltc_test_failures++;                                                          \
        }                                                                                 \
    } while (0)

/* |a - b| <= tol_abs + tol_rel * |b| */
#define CHECK_NEAR(a, b, tol_abs, tol_rel)                                                \
    do {                                                                                  \
        double ltc_a_ = (double)(a), ltc_b_ = (double)(b);                                \
        if (!(fabs(ltc_a_ - ltc_b_) <= (tol_abs) + (tol_rel) * fabs(ltc_b_))) {           \
            fprintf(stderr, "%s:%d: CHECK failed: %s ~ %s (%.17g vs %.17g)\n", __FILE__,  \
                    __LINE__, #a, #b, ltc_a_, ltc_b_);                                    \
            ltc_test_failures++;                                                          \
        }                                                                                 \
    } while (0)

static inline int ltc_test_main(int argc, char **argv, const ltc_test_case *cases, size_t n)
{
    size_t i;
    int ran = 0;
    for (i = 0; i < n; i++) {
        if (argc > 1 && strcmp(argv[1], cases[i].name) != 0)
            continue;
        {
            int before = ltc_test_failures;
            cases[i].fn();
            printf("%s %s\n", ltc_test_failures == before ? "PASS" : "FAIL", cases[i].name);
        }
        ran++;
    }
    if (!ran) {
        fprintf(stderr, "no test case named '%s'\n", argc > 1 ? argv[1] : "");
        return 2;
    }
    return ltc_test_failures ? 1 : 0;
}

#define LTC_TEST_MAIN(...)                                                                \
    int main(int argc, char **argv)                                                       \
    {                                                                                     \
        static const ltc_test_case cases[] = {__VA_ARGS__};                               \
        return ltc_test_main(argc, argv, cases, sizeof cases / sizeof cases[0]);          \
    }

#ifdef LTC_TEST_DATA_DIR
/* The folder of the test inputs: LTC_TEST_DATA in the environment when set (plugins.missing_input points it at
 * a folder that does not exist), else LTC_TEST_DATA_DIR (CMake's LTC_TEST_DATA, tests/data by default). */
static inline const char *ltc_test_data_dir(void)
{
    const char *e = getenv("LTC_TEST_DATA");
    return e && *e ? e : LTC_TEST_DATA_DIR;
}

/* ltc_test_data_dir()/rel. An input that cannot be opened fails the running case with "missing test input:
 * PATH"; the path is returned all the same, the loaders then fail on it with a status (never use their output
 * after a failed load). Four results stay valid at a time. */
static inline const char *ltc_test_data_path(const char *rel)
{
    static char buf[4][1024];
    static int k;
    char *b = buf[k++ & 3];
    FILE *f;
    snprintf(b, 1024, "%s/%s", ltc_test_data_dir(), rel);
    f = fopen(b, "rb");
    if (f) {
        fclose(f);
    } else {
        fprintf(stderr, "missing test input: %s\n", b);
        ltc_test_failures++;
    }
    return b;
}
#endif

/* buf rounded up to a 64-byte boundary (LTC_ARENA_BASE_ALIGN), so arena sizes measured on it are the exact
 * ones; give buf 63 bytes of slack */
static inline unsigned char *ltc_test_align64(unsigned char *buf)
{
    uintptr_t p = (uintptr_t)buf;
    return (unsigned char *)((p + 63u) & ~(uintptr_t)63u);
}

/* Deterministic PRNG for property tests (splitmix64 -> uniform double in [0, 1)). */
typedef struct ltc_test_rng {
    unsigned long long s;
} ltc_test_rng;

static inline unsigned long long ltc_test_next(ltc_test_rng *r)
{
    unsigned long long z = (r->s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static inline double ltc_test_uniform(ltc_test_rng *r)
{
    return (double)(ltc_test_next(r) >> 11) * (1.0 / 9007199254740992.0);
}

#endif
