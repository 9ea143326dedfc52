/* tests/ltc_test_lights.h -- radiance callbacks (ltc_radiance_fn) the shading and reference tests share. */
#ifndef LTC_TEST_LIGHTS_H
#define LTC_TEST_LIGHTS_H

/* the constant RGB that user points at (3 floats) */
static inline void const_radiance(void *user, const float d[3], float rgb[3])
{
    const float *c = (const float *)user;
    (void)d;
    rgb[0] = c[0], rgb[1] = c[1], rgb[2] = c[2];
}

/* a sky gradient with a warm sun-like bump, smooth enough for a subdivided icosphere */
static inline void studio_radiance(void *user, const float d[3], float rgb[3])
{
    static const float s[3] = {0.48f, -0.36f, 0.8f};
    float up = d[2] > 0.0f ? d[2] : 0.0f, c = d[0] * s[0] + d[1] * s[1] + d[2] * s[2];
    float bump = c > 0.0f ? 4.0f * c * c * c * c * c * c * c * c : 0.0f;
    (void)user;
    rgb[0] = 0.15f + 0.6f * up + bump;
    rgb[1] = 0.18f + 0.7f * up + 0.9f * bump;
    rgb[2] = 0.25f + 0.9f * up + 0.6f * bump;
}

#endif
