/* core/shade_internal.h -- what core/shade.c shares with the other core modules that sum light triangles. */
#ifndef LTC_SHADE_INTERNAL_H
#define LTC_SHADE_INTERNAL_H

#include <stdint.h>

#include "ltcir/light.h"

/* out[ch] = sum over the mesh's triangles, in order, of (constant e + slope . phi) for channel ch, each
 * triangle weighted by vis[i] / 255 (skipped at 0) when vis is not NULL; e, px, py, pz per triangle. The
 * shading's sum: ltc_shade_point's result is built from it. */
void ltc__shade_accumulate(const ltc_light_mesh *mesh, const uint8_t *vis, const float *e, const float *px,
                           const float *py, const float *pz, float out[3]);

#endif
