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

/* The image metrics of the Stanford-ORB benchmark (Kuang et al. 2023), as its evaluation scripts compute them (read
 * from its repository; this is ltcir's own code of the same arithmetic):
 *   the mask      the reference's coverage (A > 0.5; `mask` instead when given: its first channel > 0.5; every
 *                 pixel without either), eroded by a 5 x 5 square (a pixel stays when its whole 5 x 5 neighbourhood
 *                 inside the image is in the mask); both images are multiplied by it, the reference's negative
 *                 values set to 0;
 *   psnr_h        PSNR on HDR values: both images times k = sum sRGB(clamp(ref, 0, 1)) / sum clamp(ref, 0, 1) (the
 *                 reference's brightness as a viewer sees it), clamped to [0, 4], the squared error averaged over every
 *                 pixel of the image and the three channels (not only the mask's), and never below the PSNR a grey
 *                 0.5 inside the mask would score;
 *   psnr_l        the same on LDR values: clamped to [0, 1], then sRGB-encoded (no k);
 *   ssim          SSIM of those LDR images (3 x 3 Gaussian window of sigma 1.5, reflected borders, K1 0.01, K2 0.03),
 *                 averaged over every pixel and channel as 1 - 2 mean(clamp((1 - ssim) / 2, 0, 1));
 *   *_aligned     the same after scaling each channel of the prediction by s_c = sum ref pred / sum pred^2 over the
 *                 mask: the per-image exposure alignment the benchmark applies (its scale_invariant, the figures it
 *                 reports), printed beside the raw ones, never in their place.
 * NaN or infinite prediction values count as 0 (nonfinite). */
typedef struct ltc_image_metrics_orb {
    size_t pixels;          /* in the eroded mask */
    size_t nonfinite;       /* NaN / Inf prediction samples (compared as 0) */
    double hdr_scale;       /* k */
    double psnr_h, psnr_l, ssim;
    double psnr_h_aligned, psnr_l_aligned, ssim_aligned;
    double scale[3];        /* s_c */
} ltc_image_metrics_orb;

/* Scratch bytes ltc_image_compare_orb takes (and releases) for a width x height pair (exact, offset 0). */
size_t ltc_image_compare_orb_bytes(uint32_t width, uint32_t height);
/* As ltc_image_compare; `mask` may be NULL (else 1 or more channels, the images' size: LTC_ERR_INVALID_ARG). An empty
 * eroded mask: pixels = 0 and every metric NaN. */
ltc_status ltc_image_compare_orb(const ltc_image *pred, const ltc_image *ref, const ltc_image *mask, ltc_arena *scratch,
                                 ltc_image_metrics_orb *out, ltc_error *err);

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_METRICS_H */
