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

ltc_status ltc_image_check_equirect(const ltc_image *img, ltc_error *err)
{
    size_t i, n;
    ltc_status s = ltc_image_validate(img, err);
    if (s != LTC_OK)
        return s;
    if (img->height > UINT32_MAX / 2 || img->width != 2 * img->height)
        return ltc_error_set(err, LTC_ERR_FORMAT, "environment map: %lux%lu pixels, not 2:1 (an equirectangular map "
                             "is twice as wide as high)", (unsigned long)img->width, (unsigned long)img->height);
    if (img->encoding != LTC_IMAGE_LINEAR)
        return ltc_error_set(err, LTC_ERR_FORMAT, "environment map: sRGB-encoded values (it must hold linear "
                             "radiance)");
    n = image_samples(img->width, img->height, img->channels);
    for (i = 0; i < n; i++)
        if (!(img->data[i] - img->data[i] == 0.0f)) {
            size_t px = i / img->channels;
            return ltc_error_set(err, LTC_ERR_FORMAT, "environment map: pixel (%lu, %lu) channel %lu is not finite",
                                 (unsigned long)(px % img->width), (unsigned long)(px / img->width),
                                 (unsigned long)(i % img->channels));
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
