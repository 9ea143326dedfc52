/* tests/core/test_image.c -- core's float images without the plugins: sizes, validation, statistics, the sRGB
 * transfer functions, previews, blits (core/image.c). */
#include <stdint.h>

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

LTC_TEST_MAIN({"alloc_validate", t_alloc_validate}, {"stats_srgb", t_stats_srgb}, {"preview_blit", t_preview_blit})
