/* core/mapper_internal.h -- internal: the LTC mapper's private pieces, the table's (lut_internal.h) and the
 * MLP's (mlp_internal.h). Not installed. */
#ifndef LTC_CORE_MAPPER_INTERNAL_H
#define LTC_CORE_MAPPER_INTERNAL_H

#include "lut_internal.h"
#include "mlp_internal.h"

/* Principled BSDF v1's table on the LUT's grid (core/data/ltc_principled_data.c): the Burley diffuse lobe's
 * packed M^-1, its albedo, the specular Fresnel terms. */
extern const float ltc__principled_data[LTC_LUT_SIZE * LTC_LUT_SIZE * LTC_LUT_CHANNELS];


#endif
