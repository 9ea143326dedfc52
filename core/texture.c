/* core/texture.c -- equirectangular lookups and glTF texture sampling (include/ltcir/texture.h). */
#include <math.h>
#include <stdint.h>

#include "ltcir/texture.h"
#include "internal.h"


void ltc_equirect_uv(const float d[3], float *u, float *v)
{
    float l2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2], z;
    if (!(l2 > 1e-30f) || !(l2 < 3.0e38f)) {
        *u = *v = 0.5f;
        return;
    }
    z = d[2] / sqrtf(l2);
    z = z > 1.0f ? 1.0f : z < -1.0f ? -1.0f : z;
    *u = 0.5f - atan2f(d[1], d[0]) / (2.0f * LTC__PI_F);
    *v = 0.5f + asinf(z) / LTC__PI_F;
}

void ltc_equirect_direction(float u, float v, float d[3])
{
    float phi = (0.5f - u) * 2.0f * LTC__PI_F, el;
    v = v < 0.0f ? 0.0f : v > 1.0f ? 1.0f : v;
    el = (v - 0.5f) * LTC__PI_F;
    d[0] = cosf(el) * cosf(phi);
    d[1] = cosf(el) * sinf(phi);
    d[2] = sinf(el);
}

float ltc_equirect_pixel_solid_angle(uint32_t width, uint32_t height, uint32_t row)
{
    float top, bottom;
    if (width == 0 || height == 0 || row >= height)
        return 0.0f;
    /* elevation of v is (v - 0.5) pi; row i spans v in [1 - (i+1)/H, 1 - i/H] */
    top = (0.5f - (float)row / (float)height) * LTC__PI_F;
    bottom = (0.5f - (float)(row + 1u) / (float)height) * LTC__PI_F;
    return 2.0f * LTC__PI_F / (float)width * (sinf(top) - sinf(bottom));
}

ltc_status ltc_equirect_check_shape(const ltc_image *img, ltc_error *err)
{
    ltc_status st = ltc_image_validate(img, err);
    if (st != LTC_OK)
        return st;
    if (img->channels < 3)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "environment map: %u channel(s), RGB needed",
                             (unsigned)img->channels);
    if (img->encoding != LTC_IMAGE_LINEAR)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                             "environment map: sRGB-encoded values; an equirectangular map holds linear radiance");
    if (img->height > UINT32_MAX / 2u || img->width != 2u * img->height)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "environment map: %ux%u is not 2:1 (equirectangular)",
                             (unsigned)img->width, (unsigned)img->height);
    return LTC_OK;
}

ltc_status ltc_equirect_check(const ltc_image *img, ltc_error *err)
{
    ltc_status st = ltc_equirect_check_shape(img, err);
    if (st != LTC_OK)
        return st;
    {
        size_t i, n = (size_t)img->width * img->height * img->channels;
        for (i = 0; i < n; i++)
            if (!(img->data[i] - img->data[i] == 0.0f)) {
                size_t px = i / img->channels;
                return ltc_error_set(err, LTC_ERR_NOT_FINITE,
                                     "environment map: pixel (row %lu, column %lu) channel %c is not finite",
                                     (unsigned long)(px / img->width), (unsigned long)(px % img->width),
                                     "RGBA"[i % img->channels]);
            }
    }
    return LTC_OK;
}

ltc_status ltc_equirect_check_radiance(const ltc_image *img, ltc_error *err)
{
    ltc_status st = ltc_equirect_check(img, err);
    size_t i, n;
    float top = 0.0f, floor_;
    if (st != LTC_OK)
        return st;
    n = (size_t)img->width * img->height * img->channels;
    for (i = 0; i < n; i++)
        if (i % img->channels < 3u && img->data[i] > top)
            top = img->data[i];
    floor_ = -1e-3f * top; /* rounding below zero, to a thousandth of the brightest value, passes */
    for (i = 0; i < n; i++)
        if (i % img->channels < 3u && img->data[i] < floor_ && img->data[i] < 0.0f) {
            size_t px = i / img->channels;
            return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                                 "environment map: pixel (row %lu, column %lu) channel %c is %g: radiance cannot be "
                                 "negative",
                                 (unsigned long)(px / img->width), (unsigned long)(px % img->width), "RGBA"[i % img->channels],
                                 (double)img->data[i]);
        }
    return LTC_OK;
}

static int floor_int(float x) { return (int)floorf(x); }

void ltc_equirect_lookup(const ltc_image *img, const float d[3], float rgb[3])
{
    float u, v, x, y, fx, fy;
    int x0, y0, x1, y1, W = (int)img->width, H = (int)img->height, ch;
    const float *p00, *p10, *p01, *p11;
    uint32_t c = img->channels;
    ltc_equirect_uv(d, &u, &v);
    x = u * (float)W - 0.5f;
    y = (1.0f - v) * (float)H - 0.5f;
    x0 = floor_int(x);
    y0 = floor_int(y);
    fx = x - (float)x0;
    fy = y - (float)y0;
    x0 %= W;
    if (x0 < 0)
        x0 += W;
    x1 = x0 + 1 == W ? 0 : x0 + 1;
    y1 = y0 + 1;
    y0 = y0 < 0 ? 0 : y0 > H - 1 ? H - 1 : y0;
    y1 = y1 < 0 ? 0 : y1 > H - 1 ? H - 1 : y1;
    p00 = img->data + ((size_t)y0 * (size_t)W + (size_t)x0) * c;
    p10 = img->data + ((size_t)y0 * (size_t)W + (size_t)x1) * c;
    p01 = img->data + ((size_t)y1 * (size_t)W + (size_t)x0) * c;
    p11 = img->data + ((size_t)y1 * (size_t)W + (size_t)x1) * c;
    for (ch = 0; ch < 3; ch++) {
        float top = p00[ch] + (p10[ch] - p00[ch]) * fx, bot = p01[ch] + (p11[ch] - p01[ch]) * fx;
        rgb[ch] = top + (bot - top) * fy;
    }
}

void ltc_equirect_lookup_nearest(const ltc_image *img, const float d[3], float rgb[3])
{
    float u, v;
    int W = (int)img->width, H = (int)img->height, x, y, ch;
    const float *p;
    ltc_equirect_uv(d, &u, &v);
    x = floor_int(u * (float)W);
    y = floor_int((1.0f - v) * (float)H);
    x %= W;
    if (x < 0)
        x += W;
    y = y < 0 ? 0 : y > H - 1 ? H - 1 : y;
    p = img->data + ((size_t)y * (size_t)W + (size_t)x) * img->channels;
    for (ch = 0; ch < 3; ch++)
        rgb[ch] = p[ch];
}

/* texel index of integer coordinate i on an axis of n texels */
static int wrap_index(int i, int n, ltc_wrap_mode mode)
{
    if (mode == LTC_WRAP_CLAMP_TO_EDGE)
        return i < 0 ? 0 : i >= n ? n - 1 : i;
    if (mode == LTC_WRAP_MIRRORED_REPEAT) {
        int p = 2 * n, k = i % p;
        if (k < 0)
            k += p;
        return k < n ? k : p - 1 - k;
    }
    i %= n;
    return i < 0 ? i + n : i;
}

/* texel coordinate of u on an axis of n texels, reduced to one period first so large u keep their precision */
static void axis_coord(float u, int n, ltc_wrap_mode mode, int *i0, float *f)
{
    float x;
    if (!(u - u == 0.0f))
        u = 0.5f / (float)n;
    if (mode == LTC_WRAP_REPEAT || (mode != LTC_WRAP_CLAMP_TO_EDGE && mode != LTC_WRAP_MIRRORED_REPEAT))
        u -= floorf(u);
    else if (mode == LTC_WRAP_MIRRORED_REPEAT)
        u -= 2.0f * floorf(0.5f * u);
    else
        u = u < -1.0f ? -1.0f : u > 2.0f ? 2.0f : u;
    x = u * (float)n - 0.5f;
    *i0 = floor_int(x);
    *f = x - (float)*i0;
}

/* the two texel columns and rows a bilinear sample at (u, v) blends and its fractions */
static void bilinear_coords(uint32_t width, uint32_t height, ltc_wrap_mode wrap_s, ltc_wrap_mode wrap_t, float u,
                            float v, int x[2], int y[2], float *fx, float *fy)
{
    int W = (int)width, H = (int)height, x0, y0;
    axis_coord(u, W, wrap_s, &x0, fx);
    axis_coord(v, H, wrap_t, &y0, fy);
    x[0] = wrap_index(x0, W, wrap_s);
    x[1] = wrap_index(x0 + 1, W, wrap_s);
    y[0] = wrap_index(y0, H, wrap_t);
    y[1] = wrap_index(y0 + 1, H, wrap_t);
}

void ltc_texture_footprint(uint32_t width, uint32_t height, ltc_wrap_mode wrap_s, ltc_wrap_mode wrap_t, float u,
                           float v, uint32_t texel[4], float weight[4])
{
    int x[2], y[2];
    float fx, fy;
    bilinear_coords(width, height, wrap_s, wrap_t, u, v, x, y, &fx, &fy);
    texel[0] = (uint32_t)y[0] * width + (uint32_t)x[0];
    texel[1] = (uint32_t)y[0] * width + (uint32_t)x[1];
    texel[2] = (uint32_t)y[1] * width + (uint32_t)x[0];
    texel[3] = (uint32_t)y[1] * width + (uint32_t)x[1];
    weight[0] = (1.0f - fx) * (1.0f - fy);
    weight[1] = fx * (1.0f - fy);
    weight[2] = (1.0f - fx) * fy;
    weight[3] = fx * fy;
}

void ltc_texture_sample(const ltc_image *img, ltc_wrap_mode wrap_s, ltc_wrap_mode wrap_t, float u, float v,
                        float out[4])
{
    int W = (int)img->width, xa, xb, ya, yb, x[2], y[2];
    uint32_t c = img->channels, ch;
    float fx, fy;
    const float *t[4];
    bilinear_coords(img->width, img->height, wrap_s, wrap_t, u, v, x, y, &fx, &fy);
    xa = x[0], xb = x[1], ya = y[0], yb = y[1];
    t[0] = img->data + ((size_t)ya * (size_t)W + (size_t)xa) * c;
    t[1] = img->data + ((size_t)ya * (size_t)W + (size_t)xb) * c;
    t[2] = img->data + ((size_t)yb * (size_t)W + (size_t)xa) * c;
    t[3] = img->data + ((size_t)yb * (size_t)W + (size_t)xb) * c;
    for (ch = 0; ch < c && ch < 4u; ch++) {
        float s[4], top, bot;
        int k;
        int srgb = img->encoding == LTC_IMAGE_SRGB && !(c == 4u && ch == 3u) && !(c == 2u && ch == 1u);
        for (k = 0; k < 4; k++)
            s[k] = srgb ? ltc_srgb_to_linear(t[k][ch]) : t[k][ch];
        top = s[0] + (s[1] - s[0]) * fx;
        bot = s[2] + (s[3] - s[2]) * fx;
        out[ch] = top + (bot - top) * fy;
    }
}
