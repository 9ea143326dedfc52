/* core/mapper.c -- the LTC mapper interface over its two back ends (include/ltcir/mapper.h). */
#include <math.h>

#include "ltcir/ltc.h"
#include "ltcir/mapper.h"
#include "mapper_internal.h"
#include "simd/kernels.h"

void ltc_mlp_default(ltc_mlp *mlp)
{
    const float *p = ltc__mlp_default_params;
    unsigned k;
    if (!mlp)
        return;
    for (k = 0; k <= LTC_MLP_LAYERS; k++)
        mlp->width[k] = ltc__mlp_default_width[k];
    for (k = 0; k < LTC_MLP_LAYERS; k++) {
        mlp->w[k] = p;
        p += mlp->width[k] * mlp->width[k + 1];
        mlp->b[k] = p;
        p += mlp->width[k + 1];
    }
}

ltc_status ltc_mapper_init_lut(ltc_mapper *mapper, ltc_error *err)
{
    if (!mapper)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_mapper_init_lut: NULL mapper");
    mapper->kind = LTC_MAPPER_LUT;
    mapper->lut = ltc__lut_data;
    mapper->backend = ltc_simd_best();
    mapper->brdf = LTC_BRDF_GLTF;
    mapper->model_lut = 0;
    return LTC_OK;
}

ltc_status ltc_mapper_init_mlp(ltc_mapper *mapper, const ltc_mlp *weights, ltc_error *err)
{
    unsigned k;
    size_t i, n;
    ltc_mlp def;
    ltc_status st;
    if (!mapper)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_mapper_init_mlp: NULL mapper");
    if (!weights) {
        ltc_mlp_default(&def);
        weights = &def;
    }
    if ((st = ltc__mlp_check_widths(weights->width, LTC_ERR_INVALID_ARG, "ltc_mapper_init_mlp", err)) != LTC_OK)
        return st;
    for (k = 0; k < LTC_MLP_LAYERS; k++) {
        if (!weights->w[k] || !weights->b[k])
            return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_mapper_init_mlp: layer %u has NULL arrays", k);
    }
    for (k = 0; k < LTC_MLP_LAYERS; k++) {
        n = (size_t)weights->width[k] * weights->width[k + 1];
        for (i = 0; i < n; i++)
            if (!(weights->w[k][i] - weights->w[k][i] == 0.0f))
                return ltc_error_set(err, LTC_ERR_NOT_FINITE, "ltc_mapper_init_mlp: layer %u weight %zu", k, i);
        for (i = 0; i < weights->width[k + 1]; i++)
            if (!(weights->b[k][i] - weights->b[k][i] == 0.0f))
                return ltc_error_set(err, LTC_ERR_NOT_FINITE, "ltc_mapper_init_mlp: layer %u bias %zu", k, i);
    }
    mapper->kind = LTC_MAPPER_MLP;
    mapper->mlp = *weights;
    mapper->lut = 0;
    mapper->backend = ltc_simd_best();
    mapper->brdf = LTC_BRDF_GLTF;
    mapper->model_lut = 0;
    return LTC_OK;
}

ltc_status ltc_mapper_set_backend(ltc_mapper *mapper, ltc_simd_backend backend, ltc_error *err)
{
    if (!mapper)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_mapper_set_backend: NULL mapper");
    if (!ltc_simd_built(backend))
        return ltc_error_set(err, LTC_ERR_UNSUPPORTED, "ltc_mapper_set_backend: %s is not built",
                             ltc_simd_name(backend));
    mapper->backend = backend;
    return LTC_OK;
}

static float clampf(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }

ltc_status ltc_mapper_set_brdf(ltc_mapper *mapper, unsigned model, ltc_error *err)
{
    if (!mapper)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_mapper_set_brdf: NULL mapper");
    if (model >= LTC_BRDF_MODEL_COUNT)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_mapper_set_brdf: unknown surface model %u", model);
    mapper->brdf = model;
    mapper->model_lut = model == LTC_BRDF_PRINCIPLED ? ltc__principled_data : 0;
    return LTC_OK;
}

int ltc_mapper_diffuse_is_cosine(const ltc_mapper *mapper)
{
    return !mapper || !mapper->model_lut;
}

/* the model's Fresnel terms (and their derivatives) over the specular lobe's (LTC_BRDF_PRINCIPLED) */
static void model_fresnel(const ltc_mapper *mapper, float theta, float roughness, ltc_lobe_params *out,
                          ltc_lobe_params *d)
{
    ltc_lobe_params m, dm;
    if (!mapper->model_lut)
        return;
    ltc__lut_eval(mapper->model_lut, theta, roughness, &m, d ? &dm : 0);
    out->fresnel_a = m.fresnel_a;
    out->fresnel_b = m.fresnel_b;
    if (d) {
        d->fresnel_a = dm.fresnel_a;
        d->fresnel_b = dm.fresnel_b;
    }
}

ltc_status ltc_mapper_eval_diffuse(const ltc_mapper *mapper, float theta, float roughness, ltc_lobe_params *out,
                                   ltc_lobe_params *d_droughness, ltc_error *err)
{
    if (!mapper || !out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_mapper_eval_diffuse: NULL %s", mapper ? "out" : "mapper");
    if (!(theta - theta == 0.0f) || !(roughness - roughness == 0.0f))
        return ltc_error_set(err, LTC_ERR_NOT_FINITE, "ltc_mapper_eval_diffuse: %s not finite",
                             theta - theta == 0.0f ? "roughness" : "theta");
    if (!mapper->model_lut) {
        out->theta_t = out->m31 = out->fresnel_a = out->fresnel_b = 0.0f;
        out->m11 = out->m22 = out->amplitude = 1.0f;
        if (d_droughness) {
            d_droughness->theta_t = d_droughness->amplitude = d_droughness->m11 = d_droughness->m22 = 0.0f;
            d_droughness->m31 = d_droughness->fresnel_a = d_droughness->fresnel_b = 0.0f;
        }
        return LTC_OK;
    }
    ltc__lut_eval(mapper->model_lut, clampf(theta, 0.0f, LTC_MAPPER_THETA_MAX), clampf(roughness, 0.0f, 1.0f), out,
                  d_droughness);
    out->fresnel_a = out->fresnel_b = 0.0f;
    if (d_droughness)
        d_droughness->fresnel_a = d_droughness->fresnel_b = 0.0f;
    return LTC_OK;
}

static void to_lobe(const float v[7], ltc_lobe_params *l)
{
    l->theta_t = v[0];
    l->amplitude = v[1];
    l->m11 = v[2];
    l->m22 = v[3];
    l->m31 = v[4];
    l->fresnel_a = v[5];
    l->fresnel_b = v[6];
}

/* lobe l as entry i of the SoA arrays */
static void soa_put(const ltc_lobe_params_soa *s, size_t i, const ltc_lobe_params *l)
{
    s->theta_t[i] = l->theta_t;
    s->amplitude[i] = l->amplitude;
    s->m11[i] = l->m11;
    s->m22[i] = l->m22;
    s->m31[i] = l->m31;
    s->fresnel_a[i] = l->fresnel_a;
    s->fresnel_b[i] = l->fresnel_b;
}

ltc_status ltc_mapper_eval(const ltc_mapper *mapper, float theta, float roughness, ltc_lobe_params *out,
                           ltc_lobe_params *d_droughness, ltc_error *err)
{
    if (!mapper || !out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_mapper_eval: NULL %s", mapper ? "out" : "mapper");
    if (!(theta - theta == 0.0f) || !(roughness - roughness == 0.0f))
        return ltc_error_set(err, LTC_ERR_NOT_FINITE, "ltc_mapper_eval: %s not finite",
                             theta - theta == 0.0f ? "roughness" : "theta");
    theta = clampf(theta, 0.0f, LTC_MAPPER_THETA_MAX);
    roughness = clampf(roughness, 0.0f, 1.0f);
    if (mapper->kind == LTC_MAPPER_LUT) {
        ltc__lut_eval(mapper->lut, theta, roughness, out, d_droughness);
    } else if (mapper->kind == LTC_MAPPER_MLP) {
        float v[7], dv[7];
        ltc__mlp_eval(&mapper->mlp, theta, roughness, v, d_droughness ? dv : 0);
        to_lobe(v, out);
        if (d_droughness)
            to_lobe(dv, d_droughness);
    } else {
        return ltc_error_set(err, LTC_ERR_STATE, "ltc_mapper_eval: mapper not initialised");
    }
    model_fresnel(mapper, theta, roughness, out, d_droughness);
    return LTC_OK;
}

ltc_status ltc_mapper_eval_batch(const ltc_mapper *mapper, size_t n, const float *theta, const float *roughness,
                                 const ltc_lobe_params_soa *out, const ltc_lobe_params_soa *d_out, ltc_error *err)
{
    size_t i;
    if (!mapper || !out || (n && (!theta || !roughness)))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_mapper_eval_batch: NULL argument");
    if (!out->theta_t || !out->amplitude || !out->m11 || !out->m22 || !out->m31 || !out->fresnel_a ||
        !out->fresnel_b)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_mapper_eval_batch: an output array is NULL");
    if (d_out && (!d_out->theta_t || !d_out->amplitude || !d_out->m11 || !d_out->m22 || !d_out->m31 ||
                  !d_out->fresnel_a || !d_out->fresnel_b))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_mapper_eval_batch: a derivative array is NULL");
    for (i = 0; i < n; i++)
        if (!(theta[i] - theta[i] == 0.0f) || !(roughness[i] - roughness[i] == 0.0f))
            return ltc_error_set(err, LTC_ERR_NOT_FINITE, "ltc_mapper_eval_batch: state %zu not finite", i);
    if (mapper->kind == LTC_MAPPER_MLP) {
        float *o[7], *d[7];
        o[0] = out->theta_t; o[1] = out->amplitude; o[2] = out->m11; o[3] = out->m22; o[4] = out->m31;
        o[5] = out->fresnel_a; o[6] = out->fresnel_b;
        if (d_out) {
            d[0] = d_out->theta_t; d[1] = d_out->amplitude; d[2] = d_out->m11; d[3] = d_out->m22;
            d[4] = d_out->m31; d[5] = d_out->fresnel_a; d[6] = d_out->fresnel_b;
        }
        if (!ltc__mlp_batch_on(mapper->backend, &mapper->mlp, n, theta, roughness, o, d_out ? d : 0))
            return ltc_error_set(err, LTC_ERR_UNSUPPORTED, "ltc_mapper_eval_batch: back end %s not built",
                                 ltc_simd_name(mapper->backend));
        for (i = 0; mapper->model_lut && i < n; i++) {
            ltc_lobe_params l, dl;
            model_fresnel(mapper, clampf(theta[i], 0.0f, LTC_MAPPER_THETA_MAX), clampf(roughness[i], 0.0f, 1.0f), &l,
                          d_out ? &dl : 0);
            out->fresnel_a[i] = l.fresnel_a;
            out->fresnel_b[i] = l.fresnel_b;
            if (d_out) {
                d_out->fresnel_a[i] = dl.fresnel_a;
                d_out->fresnel_b[i] = dl.fresnel_b;
            }
        }
        return LTC_OK;
    }
    if (mapper->kind != LTC_MAPPER_LUT)
        return ltc_error_set(err, LTC_ERR_STATE, "ltc_mapper_eval_batch: mapper not initialised");
    for (i = 0; i < n; i++) {
        ltc_lobe_params l, dl;
        ltc__lut_eval(mapper->lut, clampf(theta[i], 0.0f, LTC_MAPPER_THETA_MAX), clampf(roughness[i], 0.0f, 1.0f),
                      &l, d_out ? &dl : 0);
        model_fresnel(mapper, clampf(theta[i], 0.0f, LTC_MAPPER_THETA_MAX), clampf(roughness[i], 0.0f, 1.0f), &l,
                      d_out ? &dl : 0);
        soa_put(out, i, &l);
        if (d_out)
            soa_put(d_out, i, &dl);
    }
    return LTC_OK;
}

void ltc_lobe_params_matrix(const ltc_lobe_params *lobe, float m[9])
{
    ltc_lobe_rs_matrix(lobe->theta_t, lobe->m11, lobe->m22, lobe->m31, m);
}
