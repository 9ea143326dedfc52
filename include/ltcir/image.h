/* ltcir/image.h -- a float image in caller memory: width x height pixels of 1..4 interleaved channels.
 *
 * Layout: data[(y * width + x) * channels + c], row y = 0 at the top (file order for EXR and PNG), pixel
 * (i, j) centred at (j + 0.5, i + 0.5) (docs/conventions.md). Values are linear unless `encoding` says otherwise:
 * EXR frames are linear radiance; PNG frames of a dataset are sRGB-decoded to linear on load; PNG textures of
 * a glTF material keep their stored 8-bit code values v/255 (encoding LTC_IMAGE_SRGB for base colour,
 * LTC_IMAGE_LINEAR for metallic-roughness), so a write -> read round trip is exact.
 * Loaders that produce RGBA fill missing channels as OpenEXR's RgbaInputFile does: R = G = B = Y for a
 * luminance-only image, A = 1 when there is no alpha, 0 for a missing colour channel (an alpha-only matte:
 * black with its alpha); an image with none of R, G, B, Y or A (a depth-only EXR: nothing of it would be read)
 * is refused rather than read as black.
 */
#ifndef LTCIR_IMAGE_H
#define LTCIR_IMAGE_H

#include <stddef.h>
#include <stdint.h>
#include "arena.h"
#include "status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define LTC_IMAGE_MAX_CHANNELS 4u

typedef enum ltc_image_encoding {
    LTC_IMAGE_LINEAR = 0, /* values are linear (radiance, or linear data such as roughness) */
    LTC_IMAGE_SRGB = 1    /* values are sRGB-encoded code values in [0, 1] (alpha, if any, is linear) */
} ltc_image_encoding;

typedef struct ltc_image {
    uint32_t width;
    uint32_t height;
    uint32_t channels;   /* 1..4 */
    uint32_t encoding;   /* ltc_image_encoding */
    float *data;         /* width * height * channels floats, in arena memory */
} ltc_image;

/* Statistics over every sample of every channel: min and max of the finite ones (0 and 0 when there are
 * none), and the number of NaN / infinite samples. */
typedef struct ltc_image_stats {
    float min;
    float max;
    size_t nan_count;
    size_t inf_count;
} ltc_image_stats;

/* Bytes ltc_image_alloc takes from an arena at offset 0 (SIZE_MAX on overflow). */
size_t ltc_image_bytes(uint32_t width, uint32_t height, uint32_t channels);

/* Allocate the pixels of a width x height x channels image (contents undefined) and fill in *img.
 * LTC_ERR_INVALID_ARG for a zero size or channels outside 1..4, LTC_ERR_LIMIT on size overflow,
 * LTC_ERR_NOMEM if the arena is too small. */
ltc_status ltc_image_alloc(ltc_image *img, ltc_arena *arena, uint32_t width, uint32_t height,
                           uint32_t channels, ltc_error *err);

/* Check that img is self-consistent (non-NULL data, sizes > 0, channels 1..4, no overflow). */
ltc_status ltc_image_validate(const ltc_image *img, ltc_error *err);

ltc_status ltc_image_stats_compute(const ltc_image *img, ltc_image_stats *out, ltc_error *err);

/* An sRGB preview of a linear image: dst (allocated by the caller, the same size, 3 or 4 channels) gets
 * ltc_linear_to_srgb(exposure x src) of the first three channels, clamped to [0, 1] (a 1- or 2-channel
 * source is grey; NaN shows as 0), and alpha 1: opaque, since a rendered frame's RGB already holds its
 * background. dst->encoding becomes LTC_IMAGE_SRGB. dst may be src. LTC_ERR_INVALID_ARG for different sizes,
 * a dst of 1-2 channels or a non-finite or negative exposure. */
ltc_status ltc_image_preview(const ltc_image *src, float exposure, ltc_image *dst, ltc_error *err);
/* Copy src into dst with src's top-left pixel at column x, row y of dst, clipped to dst: channels beyond src's
 * get 1 if they are dst's alpha (its fourth), else 0. Values are copied as they are (no encoding change). */
ltc_status ltc_image_blit(ltc_image *dst, const ltc_image *src, uint32_t x, uint32_t y, ltc_error *err);
/* Fill every sample of every pixel with `value`. */
void ltc_image_fill(ltc_image *img, float value);

/* ---- how a camera sampled its pixels, read from the object's coverage ----------------------------------------
 *
 * A frame's alpha (the object's coverage of each pixel, as the datasets store it) tells how its pixels were
 * sampled. A point-sampled render (Blender Cycles with a pixel filter of 0.01 px: every sample on the pixel
 * centre) has alpha 0 or 1, but for a few pixels; a filtered one (a box over the pixel, Blender's default
 * Blackman-Harris of 1.5 px, a photograph's sensor) has fractional alpha along the whole silhouette. The census
 * counts, over the frames it is given: covered pixels (alpha > 1e-3), fractional ones (1e-3 < alpha < 1 - 1e-3)
 * and silhouette pixels (alpha >= 0.5 with a 4-neighbour below 0.5). Point sampling is the verdict when there
 * are at least 16 silhouette pixels and at most 0.3 fractional pixels per silhouette pixel (measured on the Blender
 * datasets: 0.02-0.05 per silhouette pixel; a 4 x 4 box filter: about 1, at any resolution), filtering when there
 * are more, unknown without alpha or without a silhouette. docs/conventions.md, "Pixels and images". */
typedef enum ltc_pixel_sampling {
    LTC_PIXEL_SAMPLING_UNKNOWN = 0,
    LTC_PIXEL_SAMPLING_POINT = 1,   /* the radiance along the ray through the pixel centre */
    LTC_PIXEL_SAMPLING_FILTERED = 2 /* an average over the pixel's footprint */
} ltc_pixel_sampling;

typedef struct ltc_alpha_census {
    size_t pixels, covered, fractional, silhouette;
} ltc_alpha_census;

/* Add img's counts to *census (start from a zeroed census). An image without a fourth channel adds its pixels
 * to `pixels` alone. */
void ltc_alpha_census_add(ltc_alpha_census *census, const ltc_image *img);
ltc_pixel_sampling ltc_alpha_census_sampling(const ltc_alpha_census *census);

/* The sRGB transfer functions of IEC 61966-2-1 (piecewise: linear below 0.04045 / 0.0031308), in float.
 * Inputs below 0 give 0, above 1 give 1. Agree with the double formulas to 2 ulp. */
float ltc_srgb_to_linear(float v);
float ltc_linear_to_srgb(float v);

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_IMAGE_H */
