/* core/metrics.c -- PSNR, SSIM and scale-aligned PSNR of an image against a reference (include/ltcir/metrics.h).
 * Sums are in double: this file is built with core's double-precision paths (LTC_CORE_DOUBLE). */
#include <math.h>
#include <string.h>

#include "ltcir/metrics.h"

#define SSIM_RADIUS 5
#define SSIM_MAPS 8 /* x, y, a blur temporary, and the blurred x, y, xx, yy, xy */

static float finite_or_zero(float v, size_t *bad)
{
    if (v - v == 0.0f)
        return v;
    ++*bad;
    return 0.0f;
}

static float clamp01(float v) { return v < 0.0f ? 0.0f : v > 1.0f ? 1.0f : v; }

size_t ltc_image_compare_bytes(uint32_t width, uint32_t height)
{
    size_t n = (size_t)width * height, off = 0;
    int k;
    if (height && n / height != width)
        return SIZE_MAX;
    for (k = 0; k < SSIM_MAPS; k++) {
        size_t c = ltc_arena_cost(off, n * sizeof(float), 0);
        if (n > SIZE_MAX / sizeof(float) || c > SIZE_MAX - off)
            return SIZE_MAX;
        off += c;
    }
    return off;
}

static double psnr_of(double mse) { return mse > 0.0 ? -10.0 * log10(mse) : (double)INFINITY; }

/* separable Gaussian blur of src into dst (tmp: scratch), replicating the border */
static void blur(const float *src, float *tmp, float *dst, int w, int h, const float g[2 * SSIM_RADIUS + 1])
{
    int x, y, k;
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            float s = 0.0f;
            for (k = -SSIM_RADIUS; k <= SSIM_RADIUS; k++) {
                int xx = x + k < 0 ? 0 : x + k >= w ? w - 1 : x + k;
                s += g[k + SSIM_RADIUS] * src[(size_t)y * (size_t)w + (size_t)xx];
            }
            tmp[(size_t)y * (size_t)w + (size_t)x] = s;
        }
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            float s = 0.0f;
            for (k = -SSIM_RADIUS; k <= SSIM_RADIUS; k++) {
                int yy = y + k < 0 ? 0 : y + k >= h ? h - 1 : y + k;
                s += g[k + SSIM_RADIUS] * tmp[(size_t)yy * (size_t)w + (size_t)x];
            }
            dst[(size_t)y * (size_t)w + (size_t)x] = s;
        }
}

static int compared(const ltc_image *ref, float coverage_min, size_t p)
{
    return coverage_min <= 0.0f || ref->channels < 4 || ref->data[p * ref->channels + 3] >= coverage_min;
}

ltc_status ltc_image_compare(const ltc_image *pred, const ltc_image *ref, float coverage_min, ltc_arena *scratch,
                             ltc_image_metrics *out, ltc_error *err)
{
    size_t n, p, bad = 0, ref_seen = 0; /* (the reference's are counted in ref_nonfinite above) */
    double se = 0.0, se_srgb = 0.0, xy[3] = {0, 0, 0}, xx[3] = {0, 0, 0}, se_scaled = 0.0, ssim_sum = 0.0;
    float *map[SSIM_MAPS], g[2 * SSIM_RADIUS + 1];
    ltc_arena_mark mark;
    ltc_status st;
    int k, ch;
    if (!pred || !ref || !scratch || !out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "image compare: NULL argument");
    if ((st = ltc_image_validate(pred, err)) != LTC_OK || (st = ltc_image_validate(ref, err)) != LTC_OK)
        return st;
    if (pred->width != ref->width || pred->height != ref->height || pred->channels < 3 || ref->channels < 3)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "image compare: %ux%u (%u channels) against %ux%u (%u channels)",
                             (unsigned)pred->width, (unsigned)pred->height, (unsigned)pred->channels, (unsigned)ref->width,
                             (unsigned)ref->height, (unsigned)ref->channels);
    memset(out, 0, sizeof *out);
    n = (size_t)pred->width * pred->height;
    for (p = 0; p < n; p++) {
        unsigned c;
        out->pixels += (size_t)compared(ref, coverage_min, p);
        for (c = 0; c < ref->channels && c < 4u; c++) {
            float v = ref->data[p * ref->channels + c];
            out->ref_nonfinite += (size_t)(v - v != 0.0f);
        }
    }
    if (out->pixels == 0) {
        out->mse = out->psnr = out->psnr_srgb = out->ssim = out->psnr_scaled = (double)NAN;
        out->scale[0] = out->scale[1] = out->scale[2] = (double)NAN;
        return LTC_OK;
    }
    mark = ltc_arena_save(scratch);
    for (k = 0; k < SSIM_MAPS; k++)
        if ((st = ltc_arena_alloc_array(scratch, n, sizeof(float), 0, (void **)&map[k])) != LTC_OK) {
            ltc_arena_rewind(scratch, mark);
            return ltc_error_set(err, st, "image compare: %ux%u needs %zu scratch bytes", (unsigned)pred->width,
                                 (unsigned)pred->height,
                                 ltc_image_compare_bytes(pred->width, pred->height));
        }
    {
        double sum = 0.0;
        for (k = -SSIM_RADIUS; k <= SSIM_RADIUS; k++)
            sum += exp(-0.5 * (double)(k * k) / (1.5 * 1.5));
        for (k = -SSIM_RADIUS; k <= SSIM_RADIUS; k++)
            g[k + SSIM_RADIUS] = (float)(exp(-0.5 * (double)(k * k) / (1.5 * 1.5)) / sum);
    }
    /* PSNR and the scale factors */
    for (p = 0; p < n; p++) {
        if (!compared(ref, coverage_min, p))
            continue;
        for (ch = 0; ch < 3; ch++) {
            float x = finite_or_zero(pred->data[p * pred->channels + (size_t)ch], &bad);
            float y = finite_or_zero(ref->data[p * ref->channels + (size_t)ch], &ref_seen);
            double d = (double)clamp01(x) - (double)clamp01(y);
            double ds = (double)ltc_linear_to_srgb(clamp01(x)) - (double)ltc_linear_to_srgb(clamp01(y));
            se += d * d;
            se_srgb += ds * ds;
            xy[ch] += (double)x * (double)y;
            xx[ch] += (double)x * (double)x;
        }
    }
    for (ch = 0; ch < 3; ch++)
        out->scale[ch] = xx[ch] > 0.0 ? xy[ch] / xx[ch] : 1.0;
    for (p = 0; p < n; p++) {
        size_t dummy = 0;
        if (!compared(ref, coverage_min, p))
            continue;
        for (ch = 0; ch < 3; ch++) {
            float x = finite_or_zero(pred->data[p * pred->channels + (size_t)ch], &dummy);
            float y = finite_or_zero(ref->data[p * ref->channels + (size_t)ch], &dummy);
            double xs = (double)x * out->scale[ch], d;
            xs = xs < 0.0 ? 0.0 : xs > 1.0 ? 1.0 : xs;
            d = xs - (double)clamp01(y);
            se_scaled += d * d;
        }
    }
    /* SSIM per channel on sRGB-encoded values */
    for (ch = 0; ch < 3; ch++) {
        const double c1 = 0.01 * 0.01, c2 = 0.03 * 0.03;
        int w = (int)pred->width, h = (int)pred->height;
        size_t dummy = 0;
        for (p = 0; p < n; p++) {
            float x = ltc_linear_to_srgb(clamp01(finite_or_zero(pred->data[p * pred->channels + (size_t)ch], &dummy)));
            float y = ltc_linear_to_srgb(clamp01(finite_or_zero(ref->data[p * ref->channels + (size_t)ch], &dummy)));
            map[0][p] = x;
            map[1][p] = y;
        }
        blur(map[0], map[2], map[3], w, h, g);
        blur(map[1], map[2], map[4], w, h, g);
        for (p = 0; p < n; p++)
            map[5][p] = map[0][p] * map[0][p], map[6][p] = map[1][p] * map[1][p], map[7][p] = map[0][p] * map[1][p];
        /* blurred xx, yy, xy overwrite x, y and the products in turn */
        blur(map[5], map[2], map[0], w, h, g);
        blur(map[6], map[2], map[1], w, h, g);
        blur(map[7], map[2], map[5], w, h, g);
        for (p = 0; p < n; p++) {
            double mx = (double)map[3][p], my = (double)map[4][p];
            double vx = (double)map[0][p] - mx * mx, vy = (double)map[1][p] - my * my, cxy = (double)map[5][p] - mx * my;
            if (!compared(ref, coverage_min, p))
                continue;
            ssim_sum += ((2.0 * mx * my + c1) * (2.0 * cxy + c2)) / ((mx * mx + my * my + c1) * (vx + vy + c2));
        }
    }
    ltc_arena_rewind(scratch, mark);
    out->nonfinite = bad;
    out->mse = se / (3.0 * (double)out->pixels);
    out->psnr = psnr_of(out->mse);
    out->psnr_srgb = psnr_of(se_srgb / (3.0 * (double)out->pixels));
    out->psnr_scaled = psnr_of(se_scaled / (3.0 * (double)out->pixels));
    out->ssim = ssim_sum / (3.0 * (double)out->pixels);
    return LTC_OK;
}
