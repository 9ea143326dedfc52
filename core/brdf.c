/* core/brdf.c -- the surface model (include/ltcir/brdf.h): how the light integrals combine with a material, the
 * exact derivatives, and the BRDF in double for the references. */
#include "ltcir/brdf.h"

#include <math.h>

#include "internal.h"
#include "ltcir/ggx.h"

static float f0_of(const ltc_surface *mat, int ch)
{
    return LTC_BRDF_DIELECTRIC_F0 * (1.0f - mat->metallic) + mat->base_color[ch] * mat->metallic;
}

void ltc_brdf_weights(const ltc_surface *mat, float fresnel_a, float fresnel_b, float kd[3], float ks[3])
{
    int ch;
    for (ch = 0; ch < 3; ch++) {
        float f0 = f0_of(mat, ch);
        if (kd)
            kd[ch] = (1.0f - mat->metallic) * mat->base_color[ch];
        if (ks)
            ks[ch] = f0 * fresnel_a + (1.0f - f0) * fresnel_b;
    }
}

void ltc_brdf_rgb(const ltc_brdf_terms *t, const ltc_surface *mat, float rgb[3])
{
    float kd[3], ks[3];
    int ch;
    ltc_brdf_weights(mat, t->fresnel_a, t->fresnel_b, kd, ks);
    for (ch = 0; ch < 3; ch++)
        rgb[ch] = kd[ch] * t->diffuse[ch] + ks[ch] * t->specular[ch];
}

void ltc_brdf_rgb_gradient(const ltc_brdf_terms *t, const ltc_brdf_terms *dt, const ltc_surface *mat, float rgb[3],
                           float d_rgb[5][3])
{
    float m, kd[3], ks[3];
    int ch, j;
    if (!t || !dt || !mat || !rgb || !d_rgb)
        return;
    m = mat->metallic;
    ltc_brdf_rgb(t, mat, rgb);
    ltc_brdf_weights(mat, t->fresnel_a, t->fresnel_b, kd, ks);
    for (ch = 0; ch < 3; ch++) {
        float b = mat->base_color[ch], f0 = f0_of(mat, ch), fab = t->fresnel_a - t->fresnel_b;
        for (j = 0; j < 3; j++)
            d_rgb[j][ch] = 0.0f;
        /* d/d base_ch: (1 - m) D + m (fa - fb) S (F0_ch = 0.04 (1 - m) + base_ch m) */
        d_rgb[ch][ch] = (1.0f - m) * t->diffuse[ch] + m * fab * t->specular[ch];
        /* d/d roughness: the terms move */
        d_rgb[3][ch] = kd[ch] * dt->diffuse[ch] + (f0 * dt->fresnel_a + (1.0f - f0) * dt->fresnel_b) * t->specular[ch] +
                       ks[ch] * dt->specular[ch];
        /* d/d metallic: dF0/dm = base - 0.04 */
        d_rgb[4][ch] = -b * t->diffuse[ch] + (b - LTC_BRDF_DIELECTRIC_F0) * fab * t->specular[ch];
    }
}

#ifdef LTC_CORE_DOUBLE
void ltc_brdf_weights_d(const ltc_surface *mat, double kd[3], double f0[3])
{
    double m = (double)mat->metallic;
    int ch;
    for (ch = 0; ch < 3; ch++) {
        double b = (double)mat->base_color[ch];
        kd[ch] = (1.0 - m) * b;
        f0[ch] = 0.04 * (1.0 - m) + b * m; /* LTC_BRDF_DIELECTRIC_F0, as a double literal */
    }
}

void ltc_brdf_eval_d(double alpha, const double kd[3], const double f0[3], const double v[3], const double l[3],
                     double scale, double diffuse[3], double specular[3])
{
    double fs, h[3], hl, vh, q, fres5, cosl = l[2];
    int ch;
    if (!(cosl > 0.0) || !(v[2] > 0.0)) {
        for (ch = 0; ch < 3; ch++)
            diffuse[ch] = specular[ch] = 0.0;
        return;
    }
    fs = ltc_ggx_lobe_d(alpha, v, l);
    h[0] = v[0] + l[0], h[1] = v[1] + l[1], h[2] = v[2] + l[2];
    hl = sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
    vh = hl > 0.0 ? (v[0] * h[0] + v[1] * h[1] + v[2] * h[2]) / hl : 0.0;
    q = 1.0 - vh;
    q = q < 0.0 ? 0.0 : q > 1.0 ? 1.0 : q;
    fres5 = q * q * q * q * q;
    for (ch = 0; ch < 3; ch++) {
        diffuse[ch] = scale * (kd[ch] / LTC__PI_D) * cosl;
        specular[ch] = scale * ((f0[ch] + (1.0 - f0[ch]) * fres5) * fs);
    }
}
#endif
