/* ltcir/metrics.h -- comparing a rendered image with a reference (docs/conventions.md, "Metrics").
 *
 * Both images are RGB or RGBA float, the same size; only the first three channels are compared. The pixels
 * compared are those whose reference coverage (the reference's A channel) is at least `coverage_min`
 * (object pixels: 0.99), or every pixel when coverage_min <= 0 or the reference has no A channel.
 *   psnr         10 log10(1 / MSE) over the compared pixels and the three channels, of values clamped to
 *                [0, 1] (linear HDR radiance, no exposure); +inf when the images agree exactly
 *   psnr_srgb    the same on sRGB-encoded values (ltc_linear_to_srgb of the clamped values: what a viewer shows)
 *   ssim         the mean structural similarity (Wang, Bovik, Sheikh, Simoncelli 2004: 11 x 11 Gaussian window,
 *                sigma 1.5, K1 = 0.01, K2 = 0.03, dynamic range 1) of the sRGB-encoded values, per channel,
 *                averaged over the compared pixels and the channels; the window sees every pixel around a
 *                compared one (borders replicate the edge)
 *   psnr_scaled  the PSNR after scaling each channel of the prediction by the least-squares factor
 *                s_c = sum x y / sum x^2 over the compared pixels (unclamped values): the protocol of
 *                inverse-rendering papers that cannot fix the light's absolute scale; printed beside psnr,
 *                never instead of it
 * NaN or infinite prediction values count as 0 and are counted in `nonfinite`; the reference's in
 * `ref_nonfinite`.
 */
#ifndef LTCIR_METRICS_H
#define LTCIR_METRICS_H

#include <stddef.h>

#include "arena.h"
#include "image.h"
#include "status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ltc_image_metrics {
    size_t pixels;    /* pixels compared */
    size_t nonfinite; /* NaN / Inf prediction samples (compared as 0) */
    size_t ref_nonfinite; /* NaN / Inf samples of the reference, anywhere in its first four channels: a
                             reference that holds them is not one (compared as 0; ltcir eval refuses it) */
    double mse;       /* of the clamped linear values */
    double psnr, psnr_srgb, ssim, psnr_scaled;
    double scale[3];  /* the per-channel factors of psnr_scaled */
} ltc_image_metrics;

/* Scratch bytes ltc_image_compare takes (and releases) for a width x height pair (exact, offset 0). */
size_t ltc_image_compare_bytes(uint32_t width, uint32_t height);
/* Compare pred with ref. LTC_ERR_INVALID_ARG for different sizes or fewer than 3 channels (the message gives
 * both sizes), LTC_ERR_NOMEM for a small scratch arena. No compared pixel: pixels = 0 and every metric NaN. */
ltc_status ltc_image_compare(const ltc_image *pred, const ltc_image *ref, float coverage_min, ltc_arena *scratch,
                             ltc_image_metrics *out, ltc_error *err);

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_METRICS_H */
