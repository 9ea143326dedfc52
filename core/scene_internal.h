/* core/scene_internal.h -- what core/scene.c needs of core/bvh.c. Not installed. */
#ifndef LTC_CORE_SCENE_INTERNAL_H
#define LTC_CORE_SCENE_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

/* ltc_bvh_bytes for a build that starts at arena offset `at` (the high-water offset it reaches). */
size_t ltc__bvh_bytes_at(size_t at, uint32_t triangle_count);

#endif
