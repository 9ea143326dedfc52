/* ltcir/lut.h -- the geometry of the LTC mapper's table (the LTC_MAPPER_LUT back end of ltcir/mapper.h):
 * LTC_LUT_SIZE x LTC_LUT_SIZE cells over (roughness, sqrt(1 - cos theta)), LTC_LUT_CHANNELS floats per cell,
 * laid out [roughness index][u index][channel]. The committed table is core/data/ltc_lut_data.c (`ltcir
 * fit-lut`). */
#ifndef LTCIR_LUT_H
#define LTCIR_LUT_H

/* LUT geometry */
#define LTC_LUT_SIZE 64
#define LTC_LUT_CHANNELS 7 /* packed a, b, c, d; amplitude; fresnel_a; fresnel_b */

#endif /* LTCIR_LUT_H */
