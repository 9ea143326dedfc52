/* tools/bench/bench_common.c -- timing helpers shared by the benchmarks. */
#define _POSIX_C_SOURCE 200809L /* clock_gettime(CLOCK_THREAD_CPUTIME_ID) */
#include "bench.h"

#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "../common/tool.h"

#if defined(__x86_64__) || defined(__i386__)
#  include <x86intrin.h>
unsigned long long bench_cycles(void) { return __rdtsc(); }
const char *bench_cycles_unit(void) { return "TSC cycles"; }
#else
unsigned long long bench_cycles(void) { return 0; }
const char *bench_cycles_unit(void) { return "cycles (not available)"; }
#endif

double bench_time(void (*fn)(void *), void *arg, double min_seconds, double *cycles)
{
    double t0, t;
    unsigned long long c0, c;
    unsigned long calls = 0, batch = 1;
    fn(arg); /* warm up caches and the branch predictor */
    t0 = tool_seconds();
    c0 = bench_cycles();
    do {
        unsigned long k;
        for (k = 0; k < batch; k++)
            fn(arg);
        calls += batch;
        batch *= 2;
        t = tool_seconds() - t0;
    } while (t < min_seconds);
    c = bench_cycles() - c0;
    if (cycles)
        *cycles = (double)c / (double)calls;
    return t / (double)calls;
}

void bench_row(const char *label, double items, double seconds, double cycles, double scalar_seconds)
{
    printf("%-28s %12.4g items/s %9.3f ns/item %9.2f cyc/item %7.2fx scalar\n", label, items / seconds,
           1e9 * seconds / items, cycles / items, scalar_seconds / seconds);
}

double bench_thread_seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

double bench_cpu_time(void (*fn)(void *), void *arg, int reps, double window)
{
    double best = 1e30;
    int r;
    for (r = 0; r < reps; r++) {
        double t0 = bench_thread_seconds(), t;
        unsigned long calls = 0;
        do {
            fn(arg);
            calls++;
            t = bench_thread_seconds() - t0;
        } while (t < window);
        if (t / (double)calls < best)
            best = t / (double)calls;
    }
    return best;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

void bench_stats(const double *x, int n, double *med, double *lo, double *hi)
{
    double s[BENCH_MAX_ROUNDS];
    int i;
    for (i = 0; i < n; i++)
        s[i] = x[i];
    qsort(s, (size_t)n, sizeof s[0], cmp_double);
    *med = n % 2 ? s[n / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
    *lo = s[0];
    *hi = s[n - 1];
}

void bench_rounds(const char *workload, int nvar, const char *const *names, void (*set)(void *arg, int variant),
                  void (*fn)(void *), void *arg, double items, int rounds)
{
    static double t[BENCH_MAX_VARIANTS][BENCH_MAX_ROUNDS];
    double q[BENCH_MAX_ROUNDS];
    int r, v, j;
    if (rounds > BENCH_MAX_ROUNDS)
        rounds = BENCH_MAX_ROUNDS;
    if (nvar > BENCH_MAX_VARIANTS)
        nvar = BENCH_MAX_VARIANTS;
    if (rounds < 1 || nvar < 1)
        return;
    for (v = 0; v < nvar; v++) { /* warm up every variant once */
        set(arg, v);
        fn(arg);
    }
    for (r = 0; r < rounds; r++)
        for (j = 0; j < nvar; j++) {
            v = r % 2 ? nvar - 1 - j : j; /* alternate the order: drifting load hits every variant alike */
            set(arg, v);
            t[v][r] = bench_cpu_time(fn, arg, 3, 0.02) / items;
        }
    for (v = 0; v < nvar; v++) {
        double med, lo, hi;
        bench_stats(t[v], rounds, &med, &lo, &hi);
        printf("%-18s %-8s %8.3f ns [%7.3f, %7.3f]", workload, names[v], 1e9 * med, 1e9 * lo, 1e9 * hi);
        if (v > 0) {
            for (r = 0; r < rounds; r++)
                q[r] = t[0][r] / t[v][r];
            bench_stats(q, rounds, &med, &lo, &hi);
            printf("  %6.2fx %s [%5.2f, %5.2f]", med, names[0], lo, hi);
            for (r = 0; r < rounds; r++)
                q[r] = t[v - 1][r] / t[v][r];
            bench_stats(q, rounds, &med, &lo, &hi);
            printf("  %5.2fx %s [%4.2f, %4.2f]", med, names[v - 1], lo, hi);
        }
        printf("\n");
    }
}
