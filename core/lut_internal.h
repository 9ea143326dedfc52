/* core/lut_internal.h -- internal: the LTC mapper's table (core/lut.c, core/data/ltc_lut_data.c). Not
 * installed. */
#ifndef LTC_CORE_LUT_INTERNAL_H
#define LTC_CORE_LUT_INTERNAL_H

#include "ltcir/mapper.h"

/* The committed table (core/data/ltc_lut_data.c). */
extern const float ltc__lut_data[LTC_LUT_SIZE * LTC_LUT_SIZE * LTC_LUT_CHANNELS];

/* Bilinear LUT lookup (theta, roughness clamped). */
void ltc__lut_eval(const float *lut, float theta, float roughness, ltc_lobe_params *out, ltc_lobe_params *d);
/* Lobe parameters from the LUT's packed inverse {a, b, c, d} (and their derivatives from the packed
 * derivatives when dp/dlobe are not NULL). */
void ltc__lut_packed_to_params(const float p[4], const float dp[4], float *theta_t, float *m11, float *m22,
                               float *m31, float dparams[4]);

#endif
