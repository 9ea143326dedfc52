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

/* the checks both comparisons make of their arguments */
static ltc_status compare_check(const ltc_image *pred, const ltc_image *ref, const void *scratch, const void *out,
                                ltc_error *err)
{
    ltc_status st;
    if (!pred || !ref || !scratch || !out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "image compare: NULL argument");
    if ((st = ltc_image_validate(pred, err)) != LTC_OK || (st = ltc_image_validate(ref, err)) != LTC_OK)
        return st;
    if (pred->width != ref->width || pred->height != ref->height || pred->channels < 3 || ref->channels < 3)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "image compare: %ux%u (%u channels) against %ux%u (%u channels)",
                             (unsigned)pred->width, (unsigned)pred->height, (unsigned)pred->channels, (unsigned)ref->width,
                             (unsigned)ref->height, (unsigned)ref->channels);
    return LTC_OK;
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
    if ((st = compare_check(pred, ref, scratch, out, err)) != LTC_OK)
        return st;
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

/* ---- Stanford-ORB's metrics ----------------------------------------------------------------------------- */

#define ORB_ERODE 2     /* the 5 x 5 square's half width */
#define ORB_MAPS 13     /* the eroded mask, the two LDR images (3 + 3), SSIM's blur temporary and its blurred x, y, xx,
                           yy, xy; the mask before erosion shares the first of those */
#define ORB_HDR_MAX 4.0 /* psnr_h's clamp */

size_t ltc_image_compare_orb_bytes(uint32_t width, uint32_t height)
{
    size_t n = (size_t)width * height, off = 0;
    int k;
    if (height && n / height != width)
        return SIZE_MAX;
    for (k = 0; k < ORB_MAPS; k++) {
        if (n > SIZE_MAX / sizeof(float))
            return SIZE_MAX;
        off = ltc_arena_next(off, n * sizeof(float), 0);
    }
    return off;
}

/* a 3-tap blur of a 3 x 3 separable Gaussian (sigma 1.5), reflecting the border (index -1 is 1: no edge repeat) */
static void blur3(const float *src, float *tmp, float *dst, int w, int h, const float g[3])
{
    int x, y, k;
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            float s = 0.0f;
            for (k = -1; k <= 1; k++) {
                int xx = x + k < 0 ? -(x + k) : x + k >= w ? 2 * (w - 1) - (x + k) : x + k;
                xx = xx < 0 ? 0 : xx >= w ? w - 1 : xx; /* a 1-pixel-wide image */
                s += g[k + 1] * src[(size_t)y * (size_t)w + (size_t)xx];
            }
            tmp[(size_t)y * (size_t)w + (size_t)x] = s;
        }
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            float s = 0.0f;
            for (k = -1; k <= 1; k++) {
                int yy = y + k < 0 ? -(y + k) : y + k >= h ? 2 * (h - 1) - (y + k) : y + k;
                yy = yy < 0 ? 0 : yy >= h ? h - 1 : yy;
                s += g[k + 1] * tmp[(size_t)yy * (size_t)w + (size_t)x];
            }
            dst[(size_t)y * (size_t)w + (size_t)x] = s;
        }
}

/* the mean over every pixel and channel of 1 - 2 clamp((1 - ssim) / 2, 0, 1) of two 3-channel images in x[], y[] */
static double orb_ssim(float *const *x, float *const *y, float **m, int w, int h)
{
    const double c1 = 0.01 * 0.01, c2 = 0.03 * 0.03;
    const size_t n = (size_t)w * (size_t)h;
    double g1[3], sum = 0.0, loss = 0.0;
    float g[3];
    size_t p;
    int k, ch;
    for (k = -1; k <= 1; k++)
        g1[k + 1] = exp(-0.5 * (double)(k * k) / (1.5 * 1.5));
    for (k = 0; k < 3; k++)
        sum += g1[k];
    for (k = 0; k < 3; k++)
        g[k] = (float)(g1[k] / sum);
    for (ch = 0; ch < 3; ch++) {
        blur3(x[ch], m[0], m[1], w, h, g);
        blur3(y[ch], m[0], m[2], w, h, g);
        for (p = 0; p < n; p++)
            m[3][p] = x[ch][p] * x[ch][p], m[4][p] = y[ch][p] * y[ch][p], m[5][p] = x[ch][p] * y[ch][p];
        blur3(m[3], m[0], m[3], w, h, g);
        blur3(m[4], m[0], m[4], w, h, g);
        blur3(m[5], m[0], m[5], w, h, g);
        for (p = 0; p < n; p++) {
            double mx = (double)m[1][p], my = (double)m[2][p];
            double vx = (double)m[3][p] - mx * mx, vy = (double)m[4][p] - my * my, cxy = (double)m[5][p] - mx * my;
            double s = ((2.0 * mx * my + c1) * (2.0 * cxy + c2)) / ((mx * mx + my * my + c1) * (vx + vy + c2) + 1e-12);
            double l = 0.5 * (1.0 - s);
            loss += l < 0.0 ? 0.0 : l > 1.0 ? 1.0 : l;
        }
    }
    return 1.0 - 2.0 * loss / (3.0 * (double)n);
}

/* PSNR over every pixel and channel, never below a grey 0.5 inside the mask's */
static double orb_psnr(double se, double se_grey, size_t n)
{
    double a = psnr_of(se / (3.0 * (double)n)), b = psnr_of(se_grey / (3.0 * (double)n));
    return a > b ? a : b;
}

ltc_status ltc_image_compare_orb(const ltc_image *pred, const ltc_image *ref, const ltc_image *mask, ltc_arena *scratch,
                                 ltc_image_metrics_orb *out, ltc_error *err)
{
    const int w = pred ? (int)pred->width : 0, h = pred ? (int)pred->height : 0;
    size_t n, p, bad = 0, dummy = 0;
    double pr_ref[3] = {0, 0, 0}, pp[3] = {0, 0, 0}, rsum[3] = {0, 0, 0}, sum_lin = 0.0, sum_srgb = 0.0;
    int ones[3];
    float *map[ORB_MAPS], *mk, *x[3], *y[3];
    ltc_arena_mark mark;
    ltc_status st;
    int k, ch, pass;
    if ((st = compare_check(pred, ref, scratch, out, err)) != LTC_OK)
        return st;
    if (mask && (!mask->data || mask->width != ref->width || mask->height != ref->height || mask->channels < 1))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "image compare: the mask is %ux%u, the images %ux%u",
                             (unsigned)mask->width, (unsigned)mask->height, (unsigned)ref->width, (unsigned)ref->height);
    memset(out, 0, sizeof *out);
    n = (size_t)w * (size_t)h;
    mark = ltc_arena_save(scratch);
    for (k = 0; k < ORB_MAPS; k++)
        if ((st = ltc_arena_alloc_array(scratch, n, sizeof(float), 0, (void **)&map[k])) != LTC_OK) {
            ltc_arena_rewind(scratch, mark);
            return ltc_error_set(err, st, "image compare: %ux%u needs %zu scratch bytes", (unsigned)w, (unsigned)h,
                                 ltc_image_compare_orb_bytes(pred->width, pred->height));
        }
    /* the mask, eroded: map[7] holds the mask before erosion */
    mk = map[0];
    for (p = 0; p < n; p++)
        map[7][p] = mask ? (mask->data[p * mask->channels] > 0.5f ? 1.0f : 0.0f)
                         : ref->channels < 4 || ref->data[p * ref->channels + 3] > 0.5f ? 1.0f : 0.0f;
    for (p = 0; p < n; p++) {
        int px = (int)(p % (size_t)w), py = (int)(p / (size_t)w), dx, dy, in = map[7][p] > 0.0f;
        for (dy = -ORB_ERODE; in && dy <= ORB_ERODE; dy++)
            for (dx = -ORB_ERODE; in && dx <= ORB_ERODE; dx++) {
                int qx = px + dx, qy = py + dy;
                if (qx >= 0 && qy >= 0 && qx < w && qy < h && !(map[7][(size_t)qy * (size_t)w + (size_t)qx] > 0.0f))
                    in = 0;
            }
        mk[p] = in ? 1.0f : 0.0f;
        out->pixels += (size_t)in;
    }
    if (out->pixels == 0) {
        ltc_arena_rewind(scratch, mark);
        out->hdr_scale = out->psnr_h = out->psnr_l = out->ssim = (double)NAN;
        out->psnr_h_aligned = out->psnr_l_aligned = out->ssim_aligned = (double)NAN;
        out->scale[0] = out->scale[1] = out->scale[2] = (double)NAN;
        return LTC_OK;
    }
    /* the masked images' sums: k, and the least-squares scales over the mask */
    for (p = 0; p < n; p++)
        for (ch = 0; ch < 3; ch++) {
            double r = (double)finite_or_zero(ref->data[p * ref->channels + (size_t)ch], &dummy) * (double)mk[p];
            double q = (double)finite_or_zero(pred->data[p * pred->channels + (size_t)ch], &bad) * (double)mk[p];
            r = r < 0.0 ? 0.0 : r;
            sum_lin += r < 1.0 ? r : 1.0;
            sum_srgb += (double)ltc_linear_to_srgb((float)(r < 1.0 ? r : 1.0));
            if (mk[p] > 0.0f) {
                pr_ref[ch] += q * r;
                pp[ch] += q * q;
                rsum[ch] += r;
            }
        }
    out->nonfinite = bad;
    out->hdr_scale = sum_lin > 1e-8 * 3.0 * (double)n ? sum_srgb / sum_lin : 1.0;
    for (ch = 0; ch < 3; ch++) { /* a prediction black in a channel: the benchmark aligns ones there */
        ones[ch] = !(pp[ch] > 1e-6);
        out->scale[ch] = ones[ch] ? rsum[ch] / (double)out->pixels : pr_ref[ch] / pp[ch];
    }
    for (k = 0; k < 3; k++) {
        x[k] = map[1 + k];
        y[k] = map[4 + k];
    }
    for (pass = 0; pass < 2; pass++) { /* the images as they are, then aligned */
        double se_h = 0.0, grey_h = 0.0, se_l = 0.0, grey_l = 0.0;
        for (ch = 0; ch < 3; ch++) {
            double s = pass ? out->scale[ch] : 1.0;
            for (p = 0; p < n; p++) {
                double r = (double)finite_or_zero(ref->data[p * ref->channels + (size_t)ch], &dummy) * (double)mk[p];
                double q = (double)finite_or_zero(pred->data[p * pred->channels + (size_t)ch], &dummy) * (double)mk[p];
                double qh, rh, ql, rl;
                r = r < 0.0 ? 0.0 : r;
                if (pass && ones[ch])
                    q = (double)mk[p];
                q *= s;
                qh = q * out->hdr_scale;
                rh = r * out->hdr_scale;
                qh = qh < 0.0 ? 0.0 : qh > ORB_HDR_MAX ? ORB_HDR_MAX : qh;
                rh = rh < 0.0 ? 0.0 : rh > ORB_HDR_MAX ? ORB_HDR_MAX : rh;
                se_h += (qh - rh) * (qh - rh);
                grey_h += (0.5 * (double)mk[p] - rh) * (0.5 * (double)mk[p] - rh);
                ql = (double)ltc_linear_to_srgb(clamp01((float)q));
                rl = (double)ltc_linear_to_srgb(clamp01((float)r));
                se_l += (ql - rl) * (ql - rl);
                grey_l += (0.5 * (double)mk[p] - rl) * (0.5 * (double)mk[p] - rl);
                x[ch][p] = (float)ql * mk[p];
                y[ch][p] = (float)rl * mk[p];
            }
        }
        if (pass == 0) {
            out->psnr_h = orb_psnr(se_h, grey_h, n);
            out->psnr_l = orb_psnr(se_l, grey_l, n);
            out->ssim = orb_ssim(x, y, map + 7, w, h);
        } else {
            out->psnr_h_aligned = orb_psnr(se_h, grey_h, n);
            out->psnr_l_aligned = orb_psnr(se_l, grey_l, n);
            out->ssim_aligned = orb_ssim(x, y, map + 7, w, h);
        }
    }
    ltc_arena_rewind(scratch, mark);
    return LTC_OK;
}
