/* tools/bench/bench.h -- `ltcir-bench <name>`: each benchmark prints, in one run, throughput, ns and cycles
 * per item for the scalar reference and every supported SIMD back end, and the ratios to scalar. Never a
 * pass/fail on time. Each bench_* function is a tool_subcommand's run (tool_args.h): argv[0] is its name. */
#ifndef LTC_BENCH_H
#define LTC_BENCH_H

#include <stddef.h>

/* Cycle counter (rdtsc on x86, cntvct-scaled on AArch64 where readable, else 0) and its name. */
unsigned long long bench_cycles(void);
const char *bench_cycles_unit(void);

/* Run fn(arg) until at least min_seconds have passed (and at least once); returns seconds per call and,
 * through *cycles, cycles per call (0 if unknown). */
double bench_time(void (*fn)(void *), void *arg, double min_seconds, double *cycles);

/* One result row: label, items per call, seconds and cycles per call, and the scalar row to compare. */
void bench_row(const char *label, double items, double seconds, double cycles, double scalar_seconds);

/* This thread's CPU time in seconds; seconds of it per call of fn(arg), the best of `reps` windows of at
 * least `window` seconds (on a shared machine the wall clock also counts the time other processes hold the
 * core). */
double bench_thread_seconds(void);
double bench_cpu_time(void (*fn)(void *), void *arg, int reps, double window);

/* --rounds R: `nvar` variants of one workload (back ends), set(arg, v) selects variant v, interleaved over
 * `rounds` rounds (alternating order; thread CPU time, best of 3 x 20 ms per variant and round). Prints per
 * variant the median [min, max] ns per item and, for v > 0, the ratios to variant 0 and to variant v - 1
 * taken within each round (median [min, max]). */
#define BENCH_MAX_ROUNDS 64
/* median, min and max of x[0..n), n <= BENCH_MAX_ROUNDS (sorts a copy) */
void bench_stats(const double *x, int n, double *med, double *lo, double *hi);
#define BENCH_MAX_VARIANTS 8
void bench_rounds(const char *workload, int nvar, const char *const *names, void (*set)(void *arg, int variant),
                  void (*fn)(void *), void *arg, double items, int rounds);

int bench_simd(int argc, char **argv);
/* integration kernels */
int bench_integrate(int argc, char **argv);
/* mapper */
int bench_mapper(int argc, char **argv);
/* scene */
int bench_bvh(int argc, char **argv);
/* renderer */
int bench_render(int argc, char **argv);

#endif
