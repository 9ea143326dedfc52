/* tools/common/tool_pixel.h -- the pixel filter of a command: what the camera integrated over a pixel, read from
 * the dataset's frames or given. */
#ifndef LTC_TOOL_PIXEL_H
#define LTC_TOOL_PIXEL_H

#include "ltcir/camera.h"
#include "ltcir/image.h"

/* --pixel-filter MODE: "point" (one ray through each pixel centre: supersample 1), "box" (box_ss x box_ss
 * stratified rays over the pixel) or "auto": point when the frames of `ds` that are loaded (frame data not
 * NULL; ds may be NULL) are point-sampled by ltc_alpha_census_sampling, box otherwise. Sets *supersample and
 * prints one line, "pixel_filter point|box (...why...)". 0, or 2 after a usage message for an unknown mode. */
int tool_pixel_filter(const char *prog, const char *mode, unsigned box_ss, const ltc_dataset *ds, unsigned *supersample);
/* The same from a census of `frames` frames' alpha (ltc_alpha_census_add of frames read one at a time); census may
 * be NULL (no frames read). */
int tool_pixel_filter_census(const char *prog, const char *mode, unsigned box_ss, const ltc_alpha_census *census,
                             uint32_t frames, unsigned *supersample);

#endif
