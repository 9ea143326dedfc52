/* core/image.c -- float images in arena memory, statistics, sRGB transfer functions. */
#include <math.h>
#include <stdint.h>

#include "ltcir/image.h"

static size_t image_samples(uint32_t w, uint32_t h, uint32_t c)
{
    size_t n = (size_t)w;
    if (w == 0 || h == 0 || c == 0)
        return 0;
    if (n > SIZE_MAX / h)
        return SIZE_MAX;
    n *= h;
    if (n > SIZE_MAX / c)
        return SIZE_MAX;
    return n * c;
}

size_t ltc_image_bytes(uint32_t width, uint32_t height, uint32_t channels)
{
    size_t n = image_samples(width, height, channels);
    if (n == SIZE_MAX || n > SIZE_MAX / sizeof(float))
        return SIZE_MAX;
    return ltc_arena_cost(0, n * sizeof(float), 0);
}

ltc_status ltc_image_alloc(ltc_image *img, ltc_arena *arena, uint32_t width, uint32_t height,
                           uint32_t channels, ltc_error *err)
{
    size_t n;
    ltc_status s;
    void *p = NULL;
    if (!img || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "image alloc: NULL image or arena");
    if (width == 0 || height == 0)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "image alloc: zero size %lux%lu", (unsigned long)width, (unsigned long)height);
    if (channels < 1 || channels > LTC_IMAGE_MAX_CHANNELS)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "image alloc: %lu channels (1..4)", (unsigned long)channels);
    n = image_samples(width, height, channels);
    if (n == SIZE_MAX)
        return ltc_error_set(err, LTC_ERR_LIMIT, "image alloc: %lux%lux%lu overflows", (unsigned long)width, (unsigned long)height,
                             (unsigned long)channels);
    s = ltc_arena_alloc_array(arena, n, sizeof(float), 0, &p);
    if (s != LTC_OK)
        return ltc_error_set(err, s, "image alloc: %lux%lux%lu floats (%zu bytes) do not fit the arena",
                             (unsigned long)width, (unsigned long)height, (unsigned long)channels, n * sizeof(float));
    img->width = width;
    img->height = height;
    img->channels = channels;
    img->encoding = LTC_IMAGE_LINEAR;
    img->data = (float *)p;
    return LTC_OK;
}

ltc_status ltc_image_validate(const ltc_image *img, ltc_error *err)
{
    if (!img)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "image: NULL");
    if (!img->data || img->width == 0 || img->height == 0)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "image: empty (%lux%lu)", (unsigned long)img->width,
                             (unsigned long)img->height);
    if (img->channels < 1 || img->channels > LTC_IMAGE_MAX_CHANNELS)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "image: %lu channels (1..4)", (unsigned long)img->channels);
    if (image_samples(img->width, img->height, img->channels) == SIZE_MAX)
        return ltc_error_set(err, LTC_ERR_LIMIT, "image: size overflows");
    if (img->encoding > LTC_IMAGE_SRGB)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "image: unknown encoding %lu", (unsigned long)img->encoding);
    return LTC_OK;
}

ltc_status ltc_image_stats_compute(const ltc_image *img, ltc_image_stats *out, ltc_error *err)
{
    size_t i, n;
    int any = 0;
    ltc_status s = ltc_image_validate(img, err);
    if (s != LTC_OK)
        return s;
    if (!out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "image stats: NULL output");
    out->min = 0.0f;
    out->max = 0.0f;
    out->nan_count = 0;
    out->inf_count = 0;
    n = image_samples(img->width, img->height, img->channels);
    for (i = 0; i < n; i++) {
        float v = img->data[i];
        if (v != v) {
            out->nan_count++;
        } else if (v - v != 0.0f) {
            out->inf_count++;
        } else if (!any) {
            out->min = out->max = v;
            any = 1;
        } else {
            if (v < out->min)
                out->min = v;
            if (v > out->max)
                out->max = v;
        }
    }
    return LTC_OK;
}

float ltc_srgb_to_linear(float v)
{
    if (!(v > 0.0f))
        return 0.0f;
    if (v >= 1.0f)
        return 1.0f;
    if (v <= 0.04045f)
        return v / 12.92f;
    return powf((v + 0.055f) / 1.055f, 2.4f);
}

float ltc_linear_to_srgb(float v)
{
    if (!(v > 0.0f))
        return 0.0f;
    if (v >= 1.0f)
        return 1.0f;
    if (v <= 0.0031308f)
        return v * 12.92f;
    return 1.055f * powf(v, 1.0f / 2.4f) - 0.055f;
}

ltc_status ltc_image_preview(const ltc_image *src, float exposure, ltc_image *dst, ltc_error *err)
{
    size_t n, p;
    ltc_status st;
    if ((st = ltc_image_validate(src, err)) != LTC_OK || (st = ltc_image_validate(dst, err)) != LTC_OK)
        return st;
    if (src->width != dst->width || src->height != dst->height || dst->channels < 3)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "image preview: %lux%lu into %lux%lu with %lu channels",
                             (unsigned long)src->width, (unsigned long)src->height, (unsigned long)dst->width,
                             (unsigned long)dst->height, (unsigned long)dst->channels);
    if (!(exposure >= 0.0f) || exposure - exposure != 0.0f)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "image preview: exposure %g", (double)exposure);
    n = (size_t)src->width * src->height;
    for (p = 0; p < n; p++) {
        float rgb[3];
        uint32_t c;
        for (c = 0; c < 3; c++) {
            float v = src->data[p * src->channels + (src->channels >= 3 ? c : 0u)] * exposure;
            rgb[c] = v == v ? ltc_linear_to_srgb(v) : 0.0f; /* clamps to [0, 1] */
        }
        for (c = 0; c < 3; c++)
            dst->data[p * dst->channels + c] = rgb[c];
        if (dst->channels == 4)
            dst->data[p * 4 + 3] = 1.0f;
    }
    dst->encoding = LTC_IMAGE_SRGB;
    return LTC_OK;
}

ltc_status ltc_image_blit(ltc_image *dst, const ltc_image *src, uint32_t x, uint32_t y, ltc_error *err)
{
    uint32_t r, c, k;
    ltc_status st;
    if ((st = ltc_image_validate(src, err)) != LTC_OK || (st = ltc_image_validate(dst, err)) != LTC_OK)
        return st;
    for (r = 0; r < src->height && y < dst->height && r < dst->height - y; r++)
        for (c = 0; c < src->width && x < dst->width && c < dst->width - x; c++) {
            const float *s = src->data + ((size_t)r * src->width + c) * src->channels;
            float *d = dst->data + ((size_t)(y + r) * dst->width + (x + c)) * dst->channels;
            for (k = 0; k < dst->channels; k++)
                d[k] = k < src->channels ? s[k] : (k == 3 ? 1.0f : 0.0f);
        }
    return LTC_OK;
}

void ltc_image_fill(ltc_image *img, float value)
{
    size_t n, i;
    if (!img || !img->data)
        return;
    n = (size_t)img->width * img->height * img->channels;
    for (i = 0; i < n; i++)
        img->data[i] = value;
}

/* ---- sampling, read from the coverage ---------------------------------------------------------------------- */

#define ALPHA_EPS 1e-3f

void ltc_alpha_census_add(ltc_alpha_census *census, const ltc_image *img)
{
    uint32_t x, y, W, H;
    if (!census || !img || !img->data)
        return;
    W = img->width;
    H = img->height;
    census->pixels += (size_t)W * H;
    if (img->channels < 4u)
        return;
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            const float *p = img->data + ((size_t)y * W + x) * 4u;
            float a = p[3];
            if (!(a > ALPHA_EPS))
                continue;
            census->covered++;
            if (a < 1.0f - ALPHA_EPS)
                census->fractional++;
            if (a >= 0.5f && ((x > 0 && p[-1] < 0.5f) || (x + 1u < W && p[7] < 0.5f) ||
                              (y > 0 && p[3 - 4 * (long)W] < 0.5f) || (y + 1u < H && p[3 + 4 * (size_t)W] < 0.5f)))
                census->silhouette++;
        }
}

ltc_pixel_sampling ltc_alpha_census_sampling(const ltc_alpha_census *census)
{
    if (!census || census->silhouette < 16u)
        return LTC_PIXEL_SAMPLING_UNKNOWN;
    /* fractional <= 0.3 silhouette, in integers (floor(3 s / 10) without overflow; no double on a float-only core) */
    return census->fractional <= census->silhouette / 10u * 3u + census->silhouette % 10u * 3u / 10u
               ? LTC_PIXEL_SAMPLING_POINT
               : LTC_PIXEL_SAMPLING_FILTERED;
}
