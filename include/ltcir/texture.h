/* ltcir/texture.h -- looking up images: equirectangular environment maps by direction, and material textures
 * by uv with glTF's samplers.
 *
 * Equirectangular mapping (docs/conventions.md, as Blender's environment texture maps it): a unit direction
 * d (world frame, Z up) has
 *     u = 0.5 - atan2(d.y, d.x) / (2 pi),   v = 0.5 + asin(d.z) / pi,
 * u = 0 the image's left column, v = 1 its top row (row 0 of the file). Pixel (i, j) covers u in
 * [j/W, (j+1)/W] and v in [1 - (i+1)/H, 1 - i/H]; its centre is at u = (j + 0.5)/W, v = 1 - (i + 0.5)/H.
 * Lookups are bilinear between pixel centres, wrapping in u (the seam at u = 0 / 1 is continuous) and
 * clamping in v (rows beyond the first / last are the first / last).
 *
 * Texture coordinates (glTF): u to the right, v down from the top row, texel (i, j) centred at
 * ((j + 0.5)/W, (i + 0.5)/H). Sampling is bilinear (glTF's LINEAR), each axis wrapped by its sampler's mode
 * (REPEAT, MIRRORED_REPEAT, CLAMP_TO_EDGE). Texels of an LTC_IMAGE_SRGB image are decoded to linear before
 * they are filtered (as GPUs filter sRGB textures); the alpha channel is linear.
 */
#ifndef LTCIR_TEXTURE_H
#define LTCIR_TEXTURE_H

#include "image.h"
#include "status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- equirectangular maps ------------------------------------------------------------------------------ */

/* (u, v) of direction d (need not be unit; a zero or non-finite d gives u = v = 0.5). */
void ltc_equirect_uv(const float d[3], float *u, float *v);
/* The unit direction of (u, v) (u wraps; v is clamped to [0, 1]). */
void ltc_equirect_direction(float u, float v, float d[3]);
/* Solid angle of one pixel of row `row` of a width x height map: (2 pi / width) (sin(top) - sin(bottom)),
 * top and bottom the row's elevations. The rows' solid angles sum to 4 pi. 0 for a row out of range. */
float ltc_equirect_pixel_solid_angle(uint32_t width, uint32_t height, uint32_t row);
/* Check that img can serve as an environment map: valid, 3 or 4 channels, linear, width = 2 height, every
 * sample finite. LTC_ERR_INVALID_ARG with the size, channels or encoding found; LTC_ERR_NOT_FINITE naming the
 * first non-finite pixel. An 8-bit PNG decoded to linear still passes: callers that load from files refuse
 * other formats than EXR themselves (ltcir demo --env does). */
ltc_status ltc_equirect_check(const ltc_image *img, ltc_error *err);
/* ltc_equirect_check, and no RGB sample negative beyond a thousandth of the map's brightest: what a map given
 * as radiance (a file, a light probe) must pass, since radiance is not negative (rounding below zero passes).
 * LTC_ERR_INVALID_ARG naming the first negative pixel. (A light exported to a map, ltcir/light_fit.h, may dip
 * below zero where the affine gradation extrapolates; it passes ltc_equirect_check.) */
ltc_status ltc_equirect_check_radiance(const ltc_image *img, ltc_error *err);
/* The same without looking at the samples: for an image about to be written (an output). */
ltc_status ltc_equirect_check_shape(const ltc_image *img, ltc_error *err);
/* Bilinear RGB of the map in direction d (the first three channels). img must pass ltc_equirect_check. */
void ltc_equirect_lookup(const ltc_image *img, const float d[3], float rgb[3]);
/* The RGB of the pixel containing direction d: the map as piecewise constant, which is how Blender's
 * environment texture with "Closest" interpolation shows it and how ltcir/light_fit.h fits it (the Blender
 * datasets' backgrounds agree with it to 61 dB, with the bilinear lookup to 27 dB: docs/render.md). */
void ltc_equirect_lookup_nearest(const ltc_image *img, const float d[3], float rgb[3]);

/* The two ways to read a map, where an API lets the caller choose. */
typedef enum ltc_equirect_filter { LTC_EQUIRECT_NEAREST = 0, LTC_EQUIRECT_BILINEAR = 1 } ltc_equirect_filter;

/* ---- material textures --------------------------------------------------------------------------------- */

/* glTF sampler wrap modes, with glTF's enum values. */
typedef enum ltc_wrap_mode {
    LTC_WRAP_REPEAT = 10497,
    LTC_WRAP_MIRRORED_REPEAT = 33648,
    LTC_WRAP_CLAMP_TO_EDGE = 33071
} ltc_wrap_mode;

/* Bilinear sample of every channel of img at (u, v) into out[0 .. img->channels - 1] (linear values; see the
 * header comment for sRGB), axes wrapped by wrap_s (u) and wrap_t (v); an unknown mode counts as REPEAT. A
 * non-finite u or v samples texel (0, 0). img must be valid (ltc_image_validate). */
void ltc_texture_sample(const ltc_image *img, ltc_wrap_mode wrap_s, ltc_wrap_mode wrap_t, float u, float v,
                        float out[4]);

/* The four texels ltc_texture_sample blends at (u, v) on a width x height texture (indices row * width +
 * column, row 0 the image's top) and their bilinear weights (summing to 1, up to rounding): the sample is
 * sum_k weight[k] texel[k] for linear data (ltc_texture_sample lerps in the same order, so its result
 * equals this sum up to rounding). For optimisers that need the derivative of a sample with respect to
 * the texels. */
void ltc_texture_footprint(uint32_t width, uint32_t height, ltc_wrap_mode wrap_s, ltc_wrap_mode wrap_t, float u,
                           float v, uint32_t texel[4], float weight[4]);

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_TEXTURE_H */
