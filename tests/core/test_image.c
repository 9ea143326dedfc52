/* tests/core/test_image.c -- core's float images without the plugins: sizes, validation, statistics, the sRGB
 * transfer functions, previews, blits (core/image.c). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "ltcir/image.h"
#include "ltc_test.h"

static unsigned char mem_raw[(1 << 16) + 64];

static ltc_arena arena(void)
{
    ltc_arena a;
    ltc_arena_init(&a, ltc_test_align64(mem_raw), (size_t)1 << 16);
    return a;
}

static void t_alloc_validate(void)
{
    ltc_arena a = arena();
    ltc_image img;
    ltc_error err;
    CHECK(ltc_image_alloc(&img, &a, 7, 5, 3, &err) == LTC_OK && img.encoding == LTC_IMAGE_LINEAR);
    CHECK(ltc_arena_used(&a) == ltc_image_bytes(7, 5, 3));
    CHECK(ltc_image_validate(&img, &err) == LTC_OK);
    CHECK(ltc_image_alloc(&img, &a, 0, 5, 3, &err) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_image_alloc(&img, &a, 7, 5, 5, &err) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_image_alloc(&img, &a, 0xffffffffu, 0xffffffffu, 4, &err) != LTC_OK);
    CHECK(ltc_image_bytes(0xffffffffu, 0xffffffffu, 4) == SIZE_MAX || sizeof(size_t) > 4);
    CHECK(ltc_image_alloc(&img, &a, 1000, 1000, 4, &err) == LTC_ERR_NOMEM);
    img.data = NULL;
    CHECK(ltc_image_validate(&img, &err) != LTC_OK);
}

static void t_stats_srgb(void)
{
    static float px[6] = {0.5f, -2.0f, 3.0f, 0.0f, 0.0f, 0.0f};
    ltc_image img = {3, 2, 1, LTC_IMAGE_LINEAR, px};
    ltc_image_stats st;
    ltc_error err;
    px[3] = NAN, px[4] = INFINITY;
    CHECK(ltc_image_stats_compute(&img, &st, &err) == LTC_OK);
    CHECK(st.min == -2.0f && st.max == 3.0f && st.nan_count == 1 && st.inf_count == 1);
    CHECK(ltc_linear_to_srgb(-1.0f) == 0.0f && ltc_linear_to_srgb(2.0f) == 1.0f);
    CHECK_NEAR(ltc_linear_to_srgb(0.5f), 1.055 * pow(0.5, 1 / 2.4) - 0.055, 1e-6, 0);
    CHECK_NEAR(ltc_srgb_to_linear(ltc_linear_to_srgb(0.2f)), 0.2, 1e-6, 0);
    CHECK_NEAR(ltc_srgb_to_linear(0.02f), 0.02 / 12.92, 1e-9, 0);
}

static void t_preview_blit(void)
{
    static float src_px[2 * 2 * 4] = {0.0f, 0.5f, 4.0f, 0.3f, 0.2f, 0.2f, 0.2f, 0.0f,
                                      -1.0f, 0.0f, 0.0f, 1.0f, 1.0f, 1.0f, 1.0f, 1.0f};
    static float dst_px[2 * 2 * 3], big_px[3 * 4 * 4];
    ltc_image src = {2, 2, 4, LTC_IMAGE_LINEAR, src_px}, dst = {2, 2, 3, LTC_IMAGE_LINEAR, dst_px};
    ltc_image big = {3, 4, 4, LTC_IMAGE_LINEAR, big_px};
    ltc_error err;
    src_px[1] = NAN;
    CHECK(ltc_image_preview(&src, 1.0f, &dst, &err) == LTC_OK && dst.encoding == LTC_IMAGE_SRGB);
    CHECK(dst_px[0] == 0.0f && dst_px[1] == 0.0f && dst_px[2] == 1.0f);
    CHECK_NEAR(dst_px[3], ltc_linear_to_srgb(0.2f), 1e-7, 0);
    CHECK(ltc_image_preview(&src, 2.0f, &dst, &err) == LTC_OK);
    CHECK_NEAR(dst_px[3], ltc_linear_to_srgb(0.4f), 1e-7, 0);
    CHECK(ltc_image_preview(&src, -1.0f, &dst, &err) == LTC_ERR_INVALID_ARG);
    dst.width = 1;
    CHECK(ltc_image_preview(&src, 1.0f, &dst, &err) == LTC_ERR_INVALID_ARG);
    /* in place, RGBA: opaque afterwards */
    CHECK(ltc_image_preview(&src, 1.0f, &src, &err) == LTC_OK && src_px[3] == 1.0f && src_px[7] == 1.0f);
    /* a blit clipped at the right and bottom edges; a 3-channel source gives alpha 1 */
    ltc_image_fill(&big, -5.0f);
    dst.width = 2;
    CHECK(ltc_image_blit(&big, &dst, 2, 3, &err) == LTC_OK);
    CHECK(big_px[(3 * 3 + 2) * 4 + 0] == dst_px[0] && big_px[(3 * 3 + 2) * 4 + 3] == 1.0f);
    CHECK(big_px[(3 * 3 + 1) * 4 + 0] == -5.0f && big_px[(2 * 3 + 2) * 4 + 0] == -5.0f);
    CHECK(ltc_image_blit(&big, &dst, 7, 9, &err) == LTC_OK); /* entirely outside: nothing */
}

/* a disc of radius 0.3 W on a W x W RGBA image: alpha point-sampled at the pixel centre (or, with s > 1, the
 * fraction of s x s subsamples inside it: a box filter) */
static void disc(ltc_image *img, float *buf, uint32_t W, unsigned s)
{
    uint32_t x, y;
    unsigned a, b;
    img->width = img->height = W;
    img->channels = 4;
    img->data = buf;
    img->encoding = LTC_IMAGE_LINEAR;
    for (y = 0; y < W; y++)
        for (x = 0; x < W; x++) {
            unsigned in = 0;
            for (a = 0; a < s; a++)
                for (b = 0; b < s; b++) {
                    float u = (float)x + ((float)b + 0.5f) / (float)s - 0.5f * (float)W;
                    float v = (float)y + ((float)a + 0.5f) / (float)s - 0.5f * (float)W;
                    in += u * u + v * v < 0.09f * (float)W * (float)W;
                }
            buf[4u * ((size_t)y * W + x) + 3u] = (float)in / (float)(s * s);
            buf[4u * ((size_t)y * W + x)] = buf[4u * ((size_t)y * W + x) + 1u] = buf[4u * ((size_t)y * W + x) + 2u] = 0.5f;
        }
}

/* the largest disc: 1024^2 (a 16 MiB frame) where there is the memory; a microcontroller (M profile: the
 * Cortex-M4F board has 3 MiB of RAM, and its newlib heap does not refuse what it cannot hold) stops at 128^2 */
#if defined(__ARM_ARCH_PROFILE) && __ARM_ARCH_PROFILE == 'M'
#define LARGEST_DISC 128u
#else
#define LARGEST_DISC 1024u
#endif

/* point-sampled and box-filtered silhouettes are told apart at any resolution; too little to tell is unknown */
static void t_pixel_sampling(void)
{
    static const uint32_t sizes[3] = {32, 128, 1024};
    float *buf = (float *)malloc((size_t)LARGEST_DISC * LARGEST_DISC * 4 * sizeof(float));
    ltc_image img;
    int i, n_sizes = LARGEST_DISC >= 1024u ? 3 : 2;
    CHECK(buf != NULL);
    if (!buf)
        return;
    for (i = 0; i < n_sizes; i++) {
        ltc_alpha_census c;
        memset(&c, 0, sizeof c);
        disc(&img, buf, sizes[i], 1);
        ltc_alpha_census_add(&c, &img);
        CHECK_MSG(ltc_alpha_census_sampling(&c) == LTC_PIXEL_SAMPLING_POINT, "%u: point: %zu fractional, %zu silhouette",
                  (unsigned)sizes[i], c.fractional, c.silhouette);
        CHECK(c.pixels == (size_t)sizes[i] * sizes[i] && c.covered > 0 && c.fractional == 0);
        memset(&c, 0, sizeof c);
        disc(&img, buf, sizes[i], 4);
        ltc_alpha_census_add(&c, &img);
        CHECK_MSG(ltc_alpha_census_sampling(&c) == LTC_PIXEL_SAMPLING_FILTERED, "%u: box: %zu fractional, %zu silhouette",
                  (unsigned)sizes[i], c.fractional, c.silhouette);
    }
    { /* a few fractional pixels on a point-sampled silhouette (Cycles' 0.01 px filter) stay point sampling */
        ltc_alpha_census c;
        memset(&c, 0, sizeof c);
        disc(&img, buf, 128, 1);
        for (i = 0; i < 10; i++)
            buf[4u * (64u * 128u + 26u + (uint32_t)i) + 3u] = 0.5f;
        ltc_alpha_census_add(&c, &img);
        CHECK(c.fractional == 10 && ltc_alpha_census_sampling(&c) == LTC_PIXEL_SAMPLING_POINT);
    }
    { /* no alpha, or no silhouette: unknown */
        ltc_alpha_census c;
        memset(&c, 0, sizeof c);
        disc(&img, buf, 32, 1);
        img.channels = 3;
        ltc_alpha_census_add(&c, &img);
        CHECK(c.pixels == 32u * 32u && c.covered == 0 && ltc_alpha_census_sampling(&c) == LTC_PIXEL_SAMPLING_UNKNOWN);
        img.channels = 4;
        memset(&c, 0, sizeof c);
        disc(&img, buf, 4, 1);
        ltc_alpha_census_add(&c, &img);
        CHECK(ltc_alpha_census_sampling(&c) == LTC_PIXEL_SAMPLING_UNKNOWN);
        CHECK(ltc_alpha_census_sampling(NULL) == LTC_PIXEL_SAMPLING_UNKNOWN);
    }
    free(buf);
}

LTC_TEST_MAIN({"alloc_validate", t_alloc_validate}, {"pixel_sampling", t_pixel_sampling}, {"stats_srgb", t_stats_srgb}, {"preview_blit", t_preview_blit})
