/* tools/bench/bench_grazing.h -- ltcir-bench integrate --grazing (bench_grazing.c): LTC shading against the
 * Monte Carlo reference of the same BRDF per incidence angle and roughness, the candidate causes separated. */
#ifndef LTC_BENCH_GRAZING_H
#define LTC_BENCH_GRAZING_H

/* exr_path: the environment of the studio light (NULL: the sphere_tiles training map of tests/data); rounds:
 * the reference's rounds per point. Returns the exit status. */
int bench_grazing_study(const char *exr_path, unsigned rounds);

#endif
