/* ltcir/plugin_ldr.h -- what the LDR decoders (JPEG: ltcir/plugin_jpeg.h; PNG: ltcir/plugin_png.h) report
 * besides the pixels: the per-pixel clip flags of docs/conventions.md, "LDR photographs", and the EXIF
 * exposure fields. Types only; ltc_frame (ltcir/camera.h) carries the same fields. */
#ifndef LTCIR_PLUGIN_LDR_H
#define LTCIR_PLUGIN_LDR_H

#include <stdint.h>
#include "ltcir/camera.h"

#ifdef __cplusplus
extern "C" {
#endif

/* How 8- or 16-bit codes become floats: LTC_LDR_LINEARIZE sRGB-decodes the colour channels (alpha stays
 * linear, v / max); LTC_LDR_CODE_VALUES keeps v / max and marks the image LTC_IMAGE_SRGB (material
 * textures). The same values as ltc_png_mode. */
typedef enum ltc_ldr_mode { LTC_LDR_LINEARIZE = 0, LTC_LDR_CODE_VALUES = 1 } ltc_ldr_mode;

/* Filled by a decoder given one (NULL: nothing is computed). `clip` is width x height bytes of LTC_CLIP_*
 * bits in the caller's arena, allocated before the pixels' scratch so that it stays; a pixel is saturated
 * when any colour channel is at or above the top code less `margin`, black when every colour channel is at or
 * below `margin` (alpha is not looked at). `margin` is 0 for PNG (lossless) and LTC_JPEG_CLIP_MARGIN for
 * JPEG. `exif` comes from a JPEG's APP1 segment (zero, present = 0, for PNG). */
typedef struct ltc_ldr_info {
    uint8_t *clip;
    uint32_t saturated_count, black_count;
    uint32_t bits;            /* 8 or 16: the codes the file stores */
    uint32_t margin;          /* in codes of `bits` */
    ltc_exif exif;
} ltc_ldr_info;

#ifdef __cplusplus
}
#endif
#endif
