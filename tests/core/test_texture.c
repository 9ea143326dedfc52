/* tests/core/test_texture.c -- equirectangular mapping and lookup, glTF texture sampling (core/texture.c). */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "ltcir/texture.h"
#include "ltc_test.h"

#define PI_D 3.14159265358979323846

static float px[64 * 32 * 4];

static ltc_image image_of(uint32_t w, uint32_t h, uint32_t c, ltc_image_encoding enc)
{
    ltc_image img;
    img.width = w, img.height = h, img.channels = c, img.encoding = (uint32_t)enc, img.data = px;
    return img;
}

static void t_equirect_mapping(void)
{
    static const float dirs[][5] = {/* d, expected u, v */
                                    {1, 0, 0, 0.5f, 0.5f},   {0, 1, 0, 0.25f, 0.5f}, {0, -1, 0, 0.75f, 0.5f},
                                    {-1, 0, 0, 0.0f, 0.5f},  {0, 0, 1, 0.5f, 1.0f},  {0, 0, -1, 0.5f, 0.0f}};
    ltc_test_rng rng = {3};
    int i;
    for (i = 0; i < 6; i++) {
        float u, v;
        ltc_equirect_uv(dirs[i], &u, &v);
        if (i == 3)
            u = u > 0.5f ? u - 1.0f : u; /* -x sits on the seam: u = 0 or 1 */
        CHECK_NEAR(u, dirs[i][3], 1e-6, 0);
        CHECK_NEAR(v, dirs[i][4], 1e-6, 0);
    }
    for (i = 0; i < 1000; i++) {
        double z = 2 * ltc_test_uniform(&rng) - 1, p = 2 * PI_D * ltc_test_uniform(&rng), r = sqrt(1 - z * z);
        float d[3] = {(float)(r * cos(p)), (float)(r * sin(p)), (float)z}, back[3], u, v;
        float scaled[3] = {d[0] * 7.0f, d[1] * 7.0f, d[2] * 7.0f};
        ltc_equirect_uv(scaled, &u, &v); /* length does not matter */
        ltc_equirect_direction(u, v, back);
        CHECK_NEAR(back[0], d[0], 2e-5, 0);
        CHECK_NEAR(back[1], d[1], 2e-5, 0);
        CHECK_NEAR(back[2], d[2], 2e-5, 0);
    }
    {
        double sum = 0;
        uint32_t r;
        for (r = 0; r < 128; r++)
            sum += 256.0 * ltc_equirect_pixel_solid_angle(256, 128, r);
        CHECK_NEAR(sum, 4 * PI_D, 1e-4, 0);
        /* the equator rows are the largest */
        CHECK(ltc_equirect_pixel_solid_angle(256, 128, 63) > ltc_equirect_pixel_solid_angle(256, 128, 0) * 20);
        CHECK(ltc_equirect_pixel_solid_angle(256, 128, 128) == 0.0f);
    }
    {
        float zero[3] = {0, 0, 0}, u, v;
        ltc_equirect_uv(zero, &u, &v);
        CHECK(u == 0.5f && v == 0.5f);
    }
}

static void t_equirect_lookup(void)
{
    ltc_image img = image_of(64, 32, 4, LTC_IMAGE_LINEAR);
    ltc_error err;
    uint32_t i, j;
    for (i = 0; i < 32; i++)
        for (j = 0; j < 64; j++) {
            float *p = &px[(i * 64 + j) * 4];
            p[0] = (float)j, p[1] = (float)i, p[2] = (float)(i * 64 + j), p[3] = 1.0f;
        }
    CHECK_MSG(ltc_equirect_check(&img, &err) == LTC_OK, "%s", err.message);
    /* at a pixel centre the lookup is the pixel */
    for (i = 1; i < 31; i += 5)
        for (j = 0; j < 64; j += 7) {
            float d[3], rgb[3];
            ltc_equirect_direction((j + 0.5f) / 64.0f, 1.0f - (i + 0.5f) / 32.0f, d);
            ltc_equirect_lookup(&img, d, rgb);
            CHECK_NEAR(rgb[0], j, 2e-3, 0);
            CHECK_NEAR(rgb[1], i, 2e-3, 0);
        }
    /* halfway between two centres: the mean; across the seam (columns 63 and 0) too */
    {
        float d[3], rgb[3];
        ltc_equirect_direction(11.0f / 64.0f, 1.0f - 10.5f / 32.0f, d);
        ltc_equirect_lookup(&img, d, rgb);
        CHECK_NEAR(rgb[0], 10.5, 2e-3, 0);
        ltc_equirect_direction(0.0f, 1.0f - 10.5f / 32.0f, d);
        ltc_equirect_lookup(&img, d, rgb);
        CHECK_NEAR(rgb[0], 31.5, 2e-3, 0); /* (63 + 0) / 2 */
        /* above the top row's centre: clamped to row 0 */
        ltc_equirect_direction(5.5f / 64.0f, 1.0f, d);
        ltc_equirect_lookup(&img, d, rgb);
        CHECK_NEAR(rgb[1], 0.0, 1e-6, 0);
    }
    /* nearest: the pixel containing the direction, anywhere inside it, wrapping at the seam */
    for (i = 0; i < 32; i += 3)
        for (j = 0; j < 64; j += 5) {
            float d[3], rgb[3];
            ltc_equirect_direction((j + 0.9f) / 64.0f, 1.0f - (i + 0.1f) / 32.0f, d);
            ltc_equirect_lookup_nearest(&img, d, rgb);
            CHECK(rgb[0] == (float)j && rgb[1] == (float)i);
        }
    {
        float d[3], rgb[3];
        ltc_equirect_direction(-0.2f / 64.0f, 0.5f, d); /* just left of u = 0: the last column */
        ltc_equirect_lookup_nearest(&img, d, rgb);
        CHECK(rgb[0] == 63.0f);
        ltc_equirect_direction(0.5f, 1.0f, d); /* the pole: the top row */
        ltc_equirect_lookup_nearest(&img, d, rgb);
        CHECK(rgb[1] == 0.0f);
    }
    img.width = 60;
    CHECK(ltc_equirect_check(&img, &err) == LTC_ERR_INVALID_ARG && strstr(err.message, "60x32") != NULL);
    img = image_of(64, 32, 1, LTC_IMAGE_LINEAR);
    CHECK(ltc_equirect_check(&img, &err) == LTC_ERR_INVALID_ARG);
    img = image_of(64, 32, 3, LTC_IMAGE_SRGB);
    CHECK(ltc_equirect_check(&img, &err) == LTC_ERR_INVALID_ARG);
}

static void t_texture_sample(void)
{
    /* a 4 x 2 texture, 2 channels: value = column, alpha-like second channel = row */
    ltc_image img = image_of(4, 2, 2, LTC_IMAGE_LINEAR);
    float out[4];
    uint32_t i, j;
    for (i = 0; i < 2; i++)
        for (j = 0; j < 4; j++)
            px[(i * 4 + j) * 2] = (float)j, px[(i * 4 + j) * 2 + 1] = (float)i;
    ltc_texture_sample(&img, LTC_WRAP_REPEAT, LTC_WRAP_REPEAT, 1.5f / 4, 0.25f, out);
    CHECK_NEAR(out[0], 1.0, 1e-6, 0);
    CHECK_NEAR(out[1], 0.0, 1e-6, 0);
    ltc_texture_sample(&img, LTC_WRAP_REPEAT, LTC_WRAP_REPEAT, 2.0f / 4, 0.5f, out);
    CHECK_NEAR(out[0], 1.5, 1e-6, 0);
    CHECK_NEAR(out[1], 0.5, 1e-6, 0);
    /* u = 0: REPEAT blends the last and the first column, CLAMP stays on the first, MIRRORED repeats it */
    ltc_texture_sample(&img, LTC_WRAP_REPEAT, LTC_WRAP_CLAMP_TO_EDGE, 0.0f, 0.25f, out);
    CHECK_NEAR(out[0], 1.5, 1e-6, 0);
    ltc_texture_sample(&img, LTC_WRAP_CLAMP_TO_EDGE, LTC_WRAP_CLAMP_TO_EDGE, 0.0f, 0.25f, out);
    CHECK_NEAR(out[0], 0.0, 1e-6, 0);
    ltc_texture_sample(&img, LTC_WRAP_MIRRORED_REPEAT, LTC_WRAP_CLAMP_TO_EDGE, 0.0f, 0.25f, out);
    CHECK_NEAR(out[0], 0.0, 1e-6, 0);
    /* periodicity: u + 3 is u for REPEAT; u in (1, 2) mirrors for MIRRORED_REPEAT */
    ltc_texture_sample(&img, LTC_WRAP_REPEAT, LTC_WRAP_REPEAT, 3.0f + 1.5f / 4, 0.25f, out);
    CHECK_NEAR(out[0], 1.0, 1e-5, 0);
    ltc_texture_sample(&img, LTC_WRAP_MIRRORED_REPEAT, LTC_WRAP_REPEAT, 2.0f - 1.5f / 4, 0.25f, out);
    CHECK_NEAR(out[0], 1.0, 1e-5, 0);
    ltc_texture_sample(&img, LTC_WRAP_CLAMP_TO_EDGE, LTC_WRAP_CLAMP_TO_EDGE, 7.0f, -3.0f, out);
    CHECK_NEAR(out[0], 3.0, 1e-6, 0);
    CHECK_NEAR(out[1], 0.0, 1e-6, 0);
    ltc_texture_sample(&img, LTC_WRAP_REPEAT, LTC_WRAP_REPEAT, NAN, 0.25f, out);
    CHECK(out[0] == out[0]);
    /* sRGB: texels are decoded before filtering; a 2-channel or 4-channel image's last channel is linear */
    img = image_of(2, 1, 4, LTC_IMAGE_SRGB);
    px[0] = px[1] = px[2] = 0.0f, px[3] = 0.0f;
    px[4] = px[5] = px[6] = 1.0f, px[7] = 1.0f;
    ltc_texture_sample(&img, LTC_WRAP_CLAMP_TO_EDGE, LTC_WRAP_CLAMP_TO_EDGE, 0.5f, 0.5f, out);
    CHECK_NEAR(out[0], 0.5, 1e-6, 0);
    CHECK_NEAR(out[3], 0.5, 1e-6, 0);
    ltc_texture_sample(&img, LTC_WRAP_CLAMP_TO_EDGE, LTC_WRAP_CLAMP_TO_EDGE, 0.25f, 0.5f, out);
    CHECK_NEAR(out[0], 0.0, 1e-6, 0);
    px[0] = 0.5f;
    ltc_texture_sample(&img, LTC_WRAP_CLAMP_TO_EDGE, LTC_WRAP_CLAMP_TO_EDGE, 0.25f, 0.5f, out);
    CHECK_NEAR(out[0], ltc_srgb_to_linear(0.5f), 1e-6, 0);
}

/* a map given as radiance: negative samples beyond rounding are refused by name, rounding below zero passes */
static void t_equirect_radiance(void)
{
    ltc_image img = image_of(64, 32, 4, LTC_IMAGE_LINEAR);
    ltc_error err;
    size_t i;
    for (i = 0; i < 64u * 32u * 4u; i++)
        px[i] = i % 4 == 3 ? 1.0f : 2.0f;
    CHECK(ltc_equirect_check_radiance(&img, &err) == LTC_OK);
    px[4 * (5 * 64 + 7) + 1] = -1e-4f; /* a thousandth of 2 is 2e-3 */
    CHECK(ltc_equirect_check_radiance(&img, &err) == LTC_OK);
    px[4 * (5 * 64 + 7) + 1] = -0.5f;
    CHECK(ltc_equirect_check(&img, &err) == LTC_OK); /* the shape and finiteness alone */
    CHECK(ltc_equirect_check_radiance(&img, &err) == LTC_ERR_INVALID_ARG);
    CHECK_MSG(strstr(err.message, "row 5, column 7") && strstr(err.message, "channel G") && strstr(err.message, "negative"),
              "%s", err.message);
    px[4 * (5 * 64 + 7) + 1] = 2.0f;
    px[4 * 9 + 3] = -1.0f; /* alpha is not radiance */
    CHECK(ltc_equirect_check_radiance(&img, &err) == LTC_OK);
    px[4 * 9 + 2] = NAN;
    CHECK(ltc_equirect_check_radiance(&img, &err) == LTC_ERR_NOT_FINITE);
}

LTC_TEST_MAIN({"equirect_mapping", t_equirect_mapping}, {"equirect_radiance", t_equirect_radiance}, {"equirect_lookup", t_equirect_lookup},
              {"texture_sample", t_texture_sample})
