/* tools/bench/bench_embree.h -- Embree 3 on ltcir-bench bvh's workloads (built only when CMake finds Embree). */
#ifndef LTC_BENCH_EMBREE_H
#define LTC_BENCH_EMBREE_H

#include <stdint.h>

#include "ltcir/scene.h"

/* Embree's build, primary rays (the camera's pixel centres), occlusion rays (occ_per_point directions per
 * G-buffer point) and the visibility of gb under L with `rays` rays, one thread, CPU time; core_fraction: the
 * core's fractions of the same workload (compared), core_cpu / core_ref_cpu: its CPU seconds (occluder map / BVH
 * rays), printed as ratios */
void bench_embree_mesh(const ltc_mesh *mesh, const ltc_scene *sc, const ltc_camera *cam, const ltc_gbuffer *gb,
                       const float *occ_dirs, unsigned occ_per_point, const ltc_light_mesh *L, unsigned rays,
                       const uint8_t *core_fraction, double core_cpu, double core_ref_cpu);

#endif
