/* tests/core/test_metrics.c -- PSNR, SSIM (against a direct double-precision evaluation of the windowed
 * sums), the scale-aligned PSNR, masks and bad input (core/metrics.c). */
#include <stdint.h>

#include "ltcir/metrics.h"
#include "ltc_test.h"

#define W 23
#define H 17
static float a_px[W * H * 4], b_px[W * H * 4];
static unsigned char mem_raw[(1 << 20) + 64];

static ltc_arena scratch(void)
{
    ltc_arena a;
    ltc_arena_init(&a, ltc_test_align64(mem_raw), (size_t)1 << 20);
    return a;
}

static ltc_image img(float *px, uint32_t c)
{
    ltc_image i;
    i.width = W, i.height = H, i.channels = c, i.encoding = LTC_IMAGE_LINEAR, i.data = px;
    return i;
}

static double srgb(double v)
{
    v = v < 0 ? 0 : v > 1 ? 1 : v;
    return v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1 / 2.4) - 0.055;
}

/* SSIM by direct windowed sums in double, replicated borders, every pixel */
static double ssim_direct(const float *x, const float *y)
{
    double g[11], sum = 0, total = 0;
    int k, i, j, c, di, dj;
    for (k = 0; k < 11; k++)
        sum += g[k] = exp(-0.5 * (k - 5) * (k - 5) / 2.25);
    for (k = 0; k < 11; k++)
        g[k] /= sum;
    for (c = 0; c < 3; c++)
        for (i = 0; i < H; i++)
            for (j = 0; j < W; j++) {
                double mx = 0, my = 0, sxx = 0, syy = 0, sxy = 0;
                for (di = -5; di <= 5; di++)
                    for (dj = -5; dj <= 5; dj++) {
                        int ii = i + di < 0 ? 0 : i + di >= H ? H - 1 : i + di;
                        int jj = j + dj < 0 ? 0 : j + dj >= W ? W - 1 : j + dj;
                        double wgt = g[di + 5] * g[dj + 5];
                        double xv = srgb(x[(ii * W + jj) * 4 + c]), yv = srgb(y[(ii * W + jj) * 4 + c]);
                        mx += wgt * xv, my += wgt * yv, sxx += wgt * xv * xv, syy += wgt * yv * yv, sxy += wgt * xv * yv;
                    }
                total += ((2 * mx * my + 1e-4) * (2 * (sxy - mx * my) + 9e-4)) /
                         ((mx * mx + my * my + 1e-4) * (sxx - mx * mx + syy - my * my + 9e-4));
            }
    return total / (3.0 * W * H);
}

static void fill(ltc_test_rng *r)
{
    int p, c;
    for (p = 0; p < W * H; p++) {
        for (c = 0; c < 3; c++) {
            b_px[p * 4 + c] = (float)(0.8 * ltc_test_uniform(r));
            a_px[p * 4 + c] = b_px[p * 4 + c] + (float)(0.1 * (ltc_test_uniform(r) - 0.5));
        }
        a_px[p * 4 + 3] = b_px[p * 4 + 3] = 1.0f;
    }
}

static void t_psnr_ssim(void)
{
    ltc_test_rng r = {5};
    ltc_arena s = scratch();
    ltc_image a = img(a_px, 4), b = img(b_px, 4);
    ltc_image_metrics m;
    ltc_error err;
    int p, c;
    double se = 0;
    fill(&r);
    CHECK(ltc_image_compare(&b, &b, 0.99f, &s, &m, &err) == LTC_OK);
    CHECK(m.pixels == W * H && isinf(m.psnr) && fabs(m.ssim - 1.0) < 1e-6 && isinf(m.psnr_scaled));
    CHECK(ltc_image_compare(&a, &b, 0.0f, &s, &m, &err) == LTC_OK);
    for (p = 0; p < W * H; p++)
        for (c = 0; c < 3; c++) {
            double x = a_px[p * 4 + c] < 0 ? 0 : a_px[p * 4 + c] > 1 ? 1 : a_px[p * 4 + c];
            se += (x - b_px[p * 4 + c]) * (x - b_px[p * 4 + c]);
        }
    CHECK_NEAR(m.psnr, -10 * log10(se / (3.0 * W * H)), 1e-9, 1e-9);
    CHECK_NEAR(m.ssim, ssim_direct(a_px, b_px), 2e-5, 0);
    CHECK(m.ssim < 0.99 && m.ssim > 0.2);
    CHECK(ltc_arena_used(&s) == 0);
    /* a constant offset of 0.1 within [0, 1]: 20 dB */
    for (p = 0; p < W * H * 4; p++)
        a_px[p] = (p % 4 == 3) ? 1.0f : b_px[p] + 0.1f;
    CHECK(ltc_image_compare(&a, &b, 0.99f, &s, &m, &err) == LTC_OK);
    CHECK_NEAR(m.psnr, 20.0, 1e-4, 0);
}

static void t_scaled_and_mask(void)
{
    ltc_test_rng r = {9};
    ltc_arena s = scratch();
    ltc_image a = img(a_px, 4), b = img(b_px, 4);
    ltc_image_metrics m;
    ltc_error err;
    int p, c;
    fill(&r);
    /* a prediction at half the reference's scale (per channel factors 2, 3, 4): raw PSNR low, scaled exact */
    for (p = 0; p < W * H; p++)
        for (c = 0; c < 3; c++)
            a_px[p * 4 + c] = b_px[p * 4 + c] / (float)(2 + c);
    CHECK(ltc_image_compare(&a, &b, 0.99f, &s, &m, &err) == LTC_OK);
    CHECK(m.psnr < 15.0 && m.psnr_scaled > 100.0);
    CHECK_NEAR(m.scale[0], 2.0, 1e-6, 0);
    CHECK_NEAR(m.scale[2], 4.0, 1e-6, 0);
    /* only pixels with reference coverage >= 0.99: the rest may be anything */
    fill(&r);
    for (p = 0; p < W * H; p++) {
        b_px[p * 4 + 3] = (p % 2) ? 1.0f : 0.5f;
        for (c = 0; c < 3; c++)
            a_px[p * 4 + c] = (p % 2) ? b_px[p * 4 + c] : 0.9f;
    }
    CHECK(ltc_image_compare(&a, &b, 0.99f, &s, &m, &err) == LTC_OK);
    CHECK(m.pixels == (W * H) / 2 && isinf(m.psnr));
    CHECK(ltc_image_compare(&a, &b, 0.0f, &s, &m, &err) == LTC_OK);
    CHECK(m.pixels == W * H && m.psnr < 30.0);
    /* no pixel compared */
    CHECK(ltc_image_compare(&a, &b, 2.0f, &s, &m, &err) == LTC_OK);
    CHECK(m.pixels == 0 && isnan(m.psnr));
}

static void t_bad_input(void)
{
    ltc_test_rng r = {1};
    ltc_arena s = scratch();
    ltc_image a = img(a_px, 4), b = img(b_px, 4), two = img(a_px, 2);
    ltc_image_metrics m;
    ltc_error err;
    size_t need = ltc_image_compare_bytes(W, H);
    fill(&r);
    b.width = W - 1;
    CHECK(ltc_image_compare(&a, &b, 0.99f, &s, &m, &err) == LTC_ERR_INVALID_ARG && strstr(err.message, "23x17") != NULL);
    b.width = W;
    CHECK(ltc_image_compare(&two, &b, 0.99f, &s, &m, &err) == LTC_ERR_INVALID_ARG);
    a_px[5] = NAN;
    a_px[9] = INFINITY;
    CHECK(ltc_image_compare(&a, &b, 0.99f, &s, &m, &err) == LTC_OK);
    CHECK(m.nonfinite == 2 && m.psnr == m.psnr && m.ssim == m.ssim);
    /* exact scratch size */
    s.capacity = need - 1;
    CHECK(ltc_image_compare(&a, &b, 0.99f, &s, &m, &err) == LTC_ERR_NOMEM && ltc_arena_used(&s) == 0);
    s.capacity = need;
    CHECK(ltc_image_compare(&a, &b, 0.99f, &s, &m, &err) == LTC_OK);
}

/* ---- Stanford-ORB's metrics, against a direct evaluation in double of the protocol as its scripts state it ---- */

static int reflect(int i, int n) { return i < 0 ? -i : i >= n ? 2 * (n - 1) - i : i; }

typedef struct orb_direct {
    double psnr_h, psnr_l, ssim;
    size_t pixels;
} orb_direct;

/* the protocol on a (prediction) and b (reference), mask = b's A > 0.5 eroded 5 x 5, each channel of a scaled by s */
static orb_direct orb_eval(const float *a, const float *b, const double s[3])
{
    static double m[W * H], x[3][W * H], y[3][W * H];
    double k, sl = 0, ss = 0, se_h = 0, gr_h = 0, se_l = 0, gr_l = 0, g[3], gs = 0, total = 0;
    orb_direct o;
    int i, j, c, di, dj;
    o.pixels = 0;
    for (i = 0; i < H; i++)
        for (j = 0; j < W; j++) {
            int in = 1;
            for (di = -2; di <= 2; di++)
                for (dj = -2; dj <= 2; dj++) {
                    int ii = i + di, jj = j + dj;
                    if (ii >= 0 && jj >= 0 && ii < H && jj < W && !(b[(ii * W + jj) * 4 + 3] > 0.5f))
                        in = 0;
                }
            m[i * W + j] = in;
            o.pixels += (size_t)in;
        }
    for (i = 0; i < W * H; i++)
        for (c = 0; c < 3; c++) {
            double r = b[i * 4 + c] * m[i];
            r = r < 0 ? 0 : r;
            sl += r < 1 ? r : 1;
            ss += srgb(r < 1 ? r : 1);
        }
    k = ss / sl;
    for (i = 0; i < W * H; i++)
        for (c = 0; c < 3; c++) {
            double r = b[i * 4 + c] * m[i], q = a[i * 4 + c] * m[i] * s[c], qh, rh;
            r = r < 0 ? 0 : r;
            qh = q * k, rh = r * k;
            qh = qh < 0 ? 0 : qh > 4 ? 4 : qh;
            rh = rh < 0 ? 0 : rh > 4 ? 4 : rh;
            se_h += (qh - rh) * (qh - rh);
            gr_h += (0.5 * m[i] - rh) * (0.5 * m[i] - rh);
            x[c][i] = srgb(q) * m[i];
            y[c][i] = srgb(r) * m[i];
            se_l += (x[c][i] - y[c][i]) * (x[c][i] - y[c][i]);
            gr_l += (0.5 * m[i] - y[c][i]) * (0.5 * m[i] - y[c][i]);
        }
    o.psnr_h = -10 * log10((se_h < gr_h ? se_h : gr_h) / (3.0 * W * H));
    o.psnr_l = -10 * log10((se_l < gr_l ? se_l : gr_l) / (3.0 * W * H));
    for (i = 0; i < 3; i++)
        gs += g[i] = exp(-0.5 * (i - 1) * (i - 1) / 2.25);
    for (c = 0; c < 3; c++)
        for (i = 0; i < H; i++)
            for (j = 0; j < W; j++) {
                double mx = 0, my = 0, sxx = 0, syy = 0, sxy = 0, v, l;
                for (di = -1; di <= 1; di++)
                    for (dj = -1; dj <= 1; dj++) {
                        int q = reflect(i + di, H) * W + reflect(j + dj, W);
                        double wgt = g[di + 1] * g[dj + 1] / (gs * gs);
                        mx += wgt * x[c][q], my += wgt * y[c][q];
                        sxx += wgt * x[c][q] * x[c][q], syy += wgt * y[c][q] * y[c][q], sxy += wgt * x[c][q] * y[c][q];
                    }
                v = ((2 * mx * my + 1e-4) * (2 * (sxy - mx * my) + 9e-4)) /
                    ((mx * mx + my * my + 1e-4) * (sxx - mx * mx + syy - my * my + 9e-4));
                l = 0.5 * (1 - v);
                total += l < 0 ? 0 : l > 1 ? 1 : l;
            }
    o.ssim = 1 - 2 * total / (3.0 * W * H);
    return o;
}

static void t_orb(void)
{
    static unsigned char raw[(1 << 20) + 64];
    ltc_test_rng r = {13};
    ltc_arena s;
    ltc_image a = img(a_px, 4), b = img(b_px, 4);
    ltc_image_metrics_orb m;
    ltc_error err;
    orb_direct d;
    double one[3] = {1, 1, 1};
    size_t need = ltc_image_compare_orb_bytes(W, H);
    int p, c;
    ltc_arena_init(&s, ltc_test_align64(raw), (size_t)1 << 20);
    fill(&r);
    /* an object that covers an ellipse; the reference brighter than 1 in places (HDR); the prediction at other
     * scales per channel, with noise */
    for (p = 0; p < W * H; p++) {
        double u = (p % W - W / 2.0) / (W * 0.4), v = (p / W - H / 2.0) / (H * 0.4);
        b_px[p * 4 + 3] = u * u + v * v < 1.0 ? 1.0f : 0.0f;
        for (c = 0; c < 3; c++) {
            b_px[p * 4 + c] *= 2.5f;
            a_px[p * 4 + c] = b_px[p * 4 + c] * (float)(0.6 + 0.2 * c) + (float)(0.05 * (ltc_test_uniform(&r) - 0.5));
        }
    }
    CHECK_MSG(ltc_image_compare_orb(&a, &b, NULL, &s, &m, &err) == LTC_OK, "%s", err.message);
    CHECK(ltc_arena_used(&s) == 0);
    d = orb_eval(a_px, b_px, one);
    CHECK_MSG(m.pixels == d.pixels && m.pixels > 50 && m.pixels < W * H / 2, "%zu pixels, %zu direct", m.pixels, d.pixels);
    CHECK_NEAR(m.psnr_h, d.psnr_h, 1e-4, 0);
    CHECK_NEAR(m.psnr_l, d.psnr_l, 1e-4, 0);
    CHECK_NEAR(m.ssim, d.ssim, 2e-5, 0);
    d = orb_eval(a_px, b_px, m.scale);
    CHECK_NEAR(m.psnr_h_aligned, d.psnr_h, 1e-4, 0);
    CHECK_NEAR(m.psnr_l_aligned, d.psnr_l, 1e-4, 0);
    CHECK_NEAR(m.ssim_aligned, d.ssim, 2e-5, 0);
    CHECK_MSG(m.psnr_h_aligned > m.psnr_h + 3.0 && m.psnr_l_aligned > m.psnr_l, "aligned %.2f / %.2f, raw %.2f / %.2f",
              m.psnr_h_aligned, m.psnr_l_aligned, m.psnr_h, m.psnr_l);
    CHECK_NEAR(m.scale[0], 1.0 / 0.6, 0.05, 0);
    CHECK_NEAR(m.scale[2], 1.0, 0.05, 0);
    /* a separate mask: the whole frame */
    {
        static float full[W * H];
        ltc_image mk = img(full, 1);
        for (p = 0; p < W * H; p++)
            full[p] = 1.0f;
        CHECK(ltc_image_compare_orb(&a, &b, &mk, &s, &m, &err) == LTC_OK && m.pixels == W * H);
        mk.width = W - 1;
        CHECK(ltc_image_compare_orb(&a, &b, &mk, &s, &m, &err) == LTC_ERR_INVALID_ARG && strstr(err.message, "mask"));
    }
    /* identical images: the grey floor does not bind, SSIM 1; the exact scratch */
    CHECK(ltc_image_compare_orb(&b, &b, NULL, &s, &m, &err) == LTC_OK && isinf(m.psnr_h));
    CHECK_MSG(fabs(m.ssim - 1.0) < 1e-4, "SSIM %.9f", m.ssim); /* kornia's 1e-12 in the denominator: 1 - 1e-5 where both are black */
    s.capacity = need - 1;
    CHECK(ltc_image_compare_orb(&a, &b, NULL, &s, &m, &err) == LTC_ERR_NOMEM && ltc_arena_used(&s) == 0);
    s.capacity = need;
    CHECK(ltc_image_compare_orb(&a, &b, NULL, &s, &m, &err) == LTC_OK);
    /* nothing in the eroded mask */
    for (p = 0; p < W * H; p++)
        b_px[p * 4 + 3] = (p % 3) ? 1.0f : 0.0f;
    CHECK(ltc_image_compare_orb(&a, &b, NULL, &s, &m, &err) == LTC_OK && m.pixels == 0 && isnan(m.psnr_h));
}

LTC_TEST_MAIN({"psnr_ssim", t_psnr_ssim}, {"scaled_and_mask", t_scaled_and_mask}, {"bad_input", t_bad_input},
              {"orb", t_orb})
