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

const char *ltc_brdf_model_name(unsigned model)
{
    return model == LTC_BRDF_GLTF ? "gltf" : model == LTC_BRDF_PRINCIPLED ? "principled" : NULL;
}

int ltc_brdf_model_parse(const char *name)
{
    unsigned m;
    for (m = 0; name && m < LTC_BRDF_MODEL_COUNT; m++) {
        const char *a = ltc_brdf_model_name(m), *b = name;
        while (*a && *a == *b)
            a++, b++;
        if (!*a && !*b)
            return (int)m;
    }
    return -1;
}

#ifdef LTC_CORE_DOUBLE
void ltc_brdf_material_d_init(ltc_brdf_material_d *m, unsigned model, const ltc_surface *mat)
{
    double mt = (double)mat->metallic;
    int ch;
    m->model = model;
    m->roughness = (double)mat->roughness;
    m->alpha = ltc_ggx_alpha_d(m->roughness);
    for (ch = 0; ch < 3; ch++) {
        double b = (double)mat->base_color[ch];
        m->kd[ch] = (1.0 - mt) * b;
        m->f0[ch] = 0.04 * (1.0 - mt) + b * mt; /* LTC_BRDF_DIELECTRIC_F0, as a double literal */
    }
}

/* the dielectric Fresnel reflectance of index eta at cosine c (unpolarised; 1 under total internal reflection) */
static double fresnel_dielectric_d(double c, double eta)
{
    double g = eta * eta - 1.0 + c * c, a, b;
    if (!(g > 0.0))
        return 1.0;
    g = sqrt(g);
    a = (g - c) / (g + c);
    b = (c * (g + c) - 1.0) / (c * (g - c) + 1.0);
    return 0.5 * a * a * (1.0 + b * b);
}

static double pow5(double x)
{
    x = x < 0.0 ? 0.0 : x > 1.0 ? 1.0 : x;
    return x * x * x * x * x;
}

void ltc_brdf_eval_d(const ltc_brdf_material_d *m, const double v[3], const double l[3], double scale,
                     double diffuse[3], double specular[3])
{
    double h[3], hl, vh, cosl = l[2], cosv = v[2];
    int ch;
    if (!(cosl > 0.0) || !(cosv > 0.0)) {
        for (ch = 0; ch < 3; ch++)
            diffuse[ch] = specular[ch] = 0.0;
        return;
    }
    h[0] = v[0] + l[0], h[1] = v[1] + l[1], h[2] = v[2] + l[2];
    hl = sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
    vh = hl > 0.0 ? (v[0] * h[0] + v[1] * h[1] + v[2] * h[2]) / hl : 0.0;
    if (m->model == LTC_BRDF_PRINCIPLED) {
        double fl = pow5(1.0 - cosl), fv = pow5(1.0 - cosv), rr = m->roughness * (1.0 + v[0] * l[0] + v[1] * l[1] + v[2] * l[2]);
        double burley = (1.0 - 0.5 * fv) * (1.0 - 0.5 * fl) + rr * (fl + fv + fl * fv * (rr - 1.0));
        double d = hl > 0.0 ? ltc_ggx_ndf_d(m->alpha, h[2] / hl) : 0.0;
        double g = 1.0 / ((1.0 + ltc_ggx_lambda_d(m->alpha, cosv)) * (1.0 + ltc_ggx_lambda_d(m->alpha, cosl)));
        double fs = d * g / (4.0 * cosv), fh = (fresnel_dielectric_d(vh, 1.5) - 0.04) / 0.96;
        for (ch = 0; ch < 3; ch++) {
            diffuse[ch] = scale * (m->kd[ch] / LTC__PI_D) * cosl * burley;
            specular[ch] = scale * ((m->f0[ch] + (1.0 - m->f0[ch]) * fh) * fs);
        }
        return;
    }
    {
        double fs = ltc_ggx_lobe_d(m->alpha, v, l), fres5 = pow5(1.0 - vh);
        for (ch = 0; ch < 3; ch++) {
            diffuse[ch] = scale * (m->kd[ch] / LTC__PI_D) * cosl;
            specular[ch] = scale * ((m->f0[ch] + (1.0 - m->f0[ch]) * fres5) * fs);
        }
    }
}
#endif
