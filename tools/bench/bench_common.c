/* tools/bench/bench_common.c -- timing helpers shared by the benchmarks. */
#include "bench.h"

#include <stdio.h>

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
