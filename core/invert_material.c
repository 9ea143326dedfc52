/* core/invert_material.c -- the material steps: the point model on the tables, the regularisers, the
 * objective and its gradient, damped Gauss-Newton or Adam on the texels, and the run. */
#include <math.h>
#include <string.h>

#include "internal.h"
#include "invert_internal.h"
#include "ltcir/brdf.h"
#include "ltcir/invert.h"

/* ---- material steps ----------------------------------------------------------------------------------- */

/* the quadratic through the knots f(-1), f(0), f(1) at t, and its derivative in t */
static void quadratic(float fm, float f0, float fp, float t, float *f, float *df)
{
    float a = 0.5f * (fp - fm), b = 0.5f * (fp - 2.0f * f0 + fm);
    *f = f0 + (a + b * t) * t;
    *df = a + 2.0f * b * t;
}

/* The model at point p for material (base, r, m): the surface radiance, and its derivatives with respect to
 * base_c (d_base[c], for channel c alone), r and m (per channel). */
typedef struct point_model {
    float surf[3], d_base[3], d_r[3], d_m[3];
} point_model;

static void model_point(const ltc_invert *inv, size_t p, const float base[3], float r, float m, point_model *o)
{
    const float *ks = inv->knot_spec + 9u * p, *kf = inv->knot_fresnel + 6u * p;
    const float *dif = inv->diffuse + 3u * (size_t)inv->diffuse_knots * p;
    float delta = inv->knot_delta[p], t = (r - inv->knot_r[p]) / delta, rgb[3], d_rgb[5][3];
    ltc_brdf_terms tm, dtm;
    ltc_surface mat;
    int c;
    quadratic(kf[0], kf[2], kf[4], t, &tm.fresnel_a, &dtm.fresnel_a);
    quadratic(kf[1], kf[3], kf[5], t, &tm.fresnel_b, &dtm.fresnel_b);
    dtm.fresnel_a /= delta;
    dtm.fresnel_b /= delta;
    for (c = 0; c < 3; c++) {
        quadratic(ks[c], ks[3 + c], ks[6 + c], t, &tm.specular[c], &dtm.specular[c]);
        dtm.specular[c] /= delta;
        if (inv->diffuse_knots == 1u) {
            tm.diffuse[c] = dif[c];
            dtm.diffuse[c] = 0.0f; /* the clipped cosine does not depend on the roughness */
        } else {
            quadratic(dif[c], dif[3 + c], dif[6 + c], t, &tm.diffuse[c], &dtm.diffuse[c]);
            dtm.diffuse[c] /= delta;
        }
        mat.base_color[c] = base[c];
    }
    mat.roughness = r;
    mat.metallic = m;
    ltc_brdf_rgb_gradient(&tm, &dtm, &mat, rgb, d_rgb);
    for (c = 0; c < 3; c++) {
        o->surf[c] = rgb[c];
        o->d_base[c] = d_rgb[c][c];
        o->d_r[c] = d_rgb[3][c];
        o->d_m[c] = d_rgb[4][c];
    }
}

static void material_task(void *arg, size_t task, unsigned worker)
{
    ltc__invert_pass_job *j = (ltc__invert_pass_job *)arg;
    ltc_invert *inv = j->inv;
    size_t b, e, p;
    (void)worker;
    ltc_partition_range(j->count, POINT_GRAIN, task, &b, &e);
    for (p = b; p < e; p++) {
        float base[3], r, m, cov = inv->coverage[p], w = inv->weight[p], loss = 0.0f, sq = 0.0f;
        float *g = inv->point_grad + LTC_INVERT_CHANNELS * p, *h = inv->point_hess + LTC_INVERT_CHANNELS * p;
        point_model pm;
        int c;
        ltc__invert_point_material(inv, p, base, &r, &m);
        model_point(inv, p, base, r, m, &pm);
        g[3] = g[4] = h[3] = h[4] = 0.0f;
        for (c = 0; c < 3; c++) {
            float pred = cov * pm.surf[c] + (1.0f - cov) * inv->background[c][p], res = pred - inv->target[c][p];
            float k = 2.0f * w * res * cov, kk = 2.0f * w * cov * cov;
            loss += w * res * res;
            g[c] = k * pm.d_base[c];
            g[3] += k * pm.d_r[c];
            g[4] += k * pm.d_m[c];
            h[c] = kk * pm.d_base[c] * pm.d_base[c]; /* Gauss-Newton: J^T W J, diagonal */
            h[3] += kk * pm.d_r[c] * pm.d_r[c];
            h[4] += kk * pm.d_m[c] * pm.d_m[c];
            if (cov >= 1.0f) {
                float d = ltc__invert_clampf(pred, 0.0f, 1.0f) - ltc__invert_clampf(inv->target[c][p], 0.0f, 1.0f);
                sq += d * d;
            }
        }
        inv->point_loss[2u * p] = loss;
        inv->point_loss[2u * p + 1u] = sq;
    }
    j->status[task] = LTC_OK;
}

/* One smoothness pair's value, with its gradient and a stable diagonal (the row sums of the pair's |Hessian|)
 * added to channel k. The penalty is Huber's: d^2 up to |d| = delta, 2 delta |d| - delta^2 beyond (continuous
 * with its derivative), so a material edge costs in proportion to its height, not its square, and the
 * smoothing can be strong inside a region without blurring its borders; there the diagonal is the penalty's
 * secant curvature 2 delta / |d| (iteratively reweighted least squares). delta 0: squares everywhere. */
static double smooth_pair(ltc_invert *inv, int k, size_t i0, size_t i1, double ls, double delta)
{
    const double d = (double)inv->texels[k][i0] - (double)inv->texels[k][i1], ad = fabs(d);
    double g, h, v;
    if (delta > 0.0 && ad > delta) {
        g = 2.0 * ls * delta * (d > 0.0 ? 1.0 : -1.0);
        h = 4.0 * ls * delta / ad;
        v = ls * (2.0 * delta * ad - delta * delta);
    } else {
        g = 2.0 * ls * d;
        h = 4.0 * ls;
        v = ls * d * d;
    }
    inv->grad[k][i0] += (float)g;
    inv->grad[k][i1] -= (float)g;
    inv->hess[k][i0] += (float)h;
    inv->hess[k][i1] += (float)h;
    return v;
}

/* the regularisers of the texels: their value, and their gradient added to inv->grad */
static double regularise(ltc_invert *inv)
{
    const size_t X = inv->plan.texel_count;
    const double delta = (double)inv->cfg.texture_smoothness_delta;
    double value = 0.0;
    size_t i;
    int k;
    if (inv->plan.domain == LTC_INVERT_DOMAIN_TEXTURE) {
        const uint32_t R = inv->cfg.tex_res;
        const double ls = (double)inv->cfg.texture_smoothness / (double)(2u * (size_t)R * (R - 1u));
        uint32_t y, x;
        for (k = 0; k < LTC_INVERT_CHANNELS; k++)
            for (y = 0; y < R; y++)
                for (x = 0; x < R; x++) {
                    size_t i0 = (size_t)y * R + x;
                    if (x + 1 < R)
                        value += smooth_pair(inv, k, i0, i0 + 1u, ls, delta);
                    if (y + 1 < R)
                        value += smooth_pair(inv, k, i0, i0 + R, ls, delta);
                }
    } else if (inv->pair_count) {
        const double ls = (double)inv->cfg.texture_smoothness / (double)inv->pair_count;
        for (k = 0; k < LTC_INVERT_CHANNELS; k++)
            for (i = 0; i < inv->pair_count; i++)
                value += smooth_pair(inv, k, inv->pairs[2u * i], inv->pairs[2u * i + 1u], ls, delta);
    }
    for (i = 0; i < X; i++) {
        double dr = (double)inv->texels[3][i] - 0.5;
        value += (double)inv->cfg.roughness_prior * dr * dr / (double)X + (double)inv->cfg.metallic_prior * (double)inv->texels[4][i] / (double)X;
        inv->grad[3][i] += (float)(2.0 * (double)inv->cfg.roughness_prior * dr / (double)X);
        inv->hess[3][i] += (float)(2.0 * (double)inv->cfg.roughness_prior / (double)X);
        inv->grad[4][i] += (float)((double)inv->cfg.metallic_prior / (double)X);
    }
    return value;
}

/* the objective at the current texels and its gradient with respect to them in inv->grad; the PSNR of the
 * coverage-1 points */
static ltc_status evaluate(ltc_invert *inv, double *loss, double *data_loss, double *psnr, ltc_error *err)
{
    const size_t P = inv->plan.point_count, X = inv->plan.texel_count;
    const double invP = 1.0 / (double)P;
    ltc__invert_pass_job job;
    double data = 0.0, sq = 0.0, reg;
    ltc_status st;
    size_t p;
    int k, q;
    if (!inv->tables_valid && (st = ltc__invert_tables(inv, err)) != LTC_OK)
        return st;
    ltc_arena_reset(&inv->scratch);
    if ((st = ltc__invert_pass_setup(inv, &job, err)) == LTC_OK)
        st = ltc__invert_pass_run(inv, &job, P, material_task, err);
    ltc_arena_reset(&inv->scratch);
    if (st != LTC_OK)
        return st;
    for (k = 0; k < LTC_INVERT_CHANNELS; k++) {
        memset(inv->grad[k], 0, X * sizeof(float));
        memset(inv->hess[k], 0, X * sizeof(float));
    }
    /* scatter in point order (the Hessian's diagonal lumped: each point's J^T W J spread by its footprint
     * weights, which bounds the coupled diagonal from above) */
    for (p = 0; p < P; p++) {
        const float *g = inv->point_grad + LTC_INVERT_CHANNELS * p, *h = inv->point_hess + LTC_INVERT_CHANNELS * p;
        data += (double)inv->point_loss[2u * p];
        sq += (double)inv->point_loss[2u * p + 1u];
        for (q = 0; q < 4; q++) {
            uint32_t t = inv->texel[4u * p + (size_t)q];
            float w = inv->texel_weight[4u * p + (size_t)q] * (float)invP;
            for (k = 0; k < LTC_INVERT_CHANNELS; k++) {
                inv->grad[k][t] += w * g[k];
                inv->hess[k][t] += w * h[k];
            }
        }
    }
    data *= invP;
    reg = regularise(inv);
    *loss = data + inv->background_loss + reg;
    *data_loss = data;
    *psnr = inv->plan.full_points && sq > 0.0 ? 10.0 * log10(3.0 * (double)inv->plan.full_points / sq) : 99.0;
    return LTC_OK;
}

ltc_status ltc_invert_evaluate(ltc_invert *inv, double *loss, ltc_error *err)
{
    double d, p, l;
    ltc_status st;
    if (!inv || !inv->light)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert evaluate: not initialised");
    if (inv->light_steps == 0)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert evaluate: no light step yet (run a step first)");
    st = evaluate(inv, &l, &d, &p, err);
    if (st == LTC_OK && loss)
        *loss = l;
    return st;
}

static ltc_status material_step(ltc_invert *inv, ltc_error *err)
{
    const size_t X = inv->plan.texel_count;
    double loss, data, psnr, b1t, b2t;
    float delta = ltc__invert_trust_delta(inv), lr;
    ltc_status st;
    size_t i;
    int k;
    /* the step size decays exponentially to a tenth over the run: Adam at a constant step keeps jittering at
     * about that step's size */
    lr = (float)((double)inv->cfg.learning_rate * pow(0.1, (double)inv->step / (double)ltc_invert_total_steps(&inv->cfg)));
    if ((st = evaluate(inv, &loss, &data, &psnr, err)) != LTC_OK)
        return st;
    b1t = 1.0 - pow(ADAM_BETA1, (double)(inv->step + 1u));
    b2t = 1.0 - pow(ADAM_BETA2, (double)(inv->step + 1u));
    for (k = 0; k < LTC_INVERT_CHANNELS; k++) {
        double hmean = 0.0;
        size_t nseen = 0;
        if (inv->cfg.optimizer == LTC_INVERT_GAUSS_NEWTON) {
            for (i = 0; i < X; i++)
                if (inv->texel_seen[i] > 0.0f) {
                    hmean += (double)inv->hess[k][i];
                    nseen++;
                }
            hmean = nseen ? hmean / (double)nseen : 1.0;
            if (!(hmean > 0.0))
                hmean = 1e-30;
        }
        for (i = 0; i < X; i++) {
            float g = inv->grad[k][i], *a = &inv->texels[k][i], lo = 0.0f, hi = 1.0f;
            double step;
            if (inv->cfg.optimizer == LTC_INVERT_GAUSS_NEWTON) {
                /* a damped Gauss-Newton step on the lumped diagonal (Levenberg-Marquardt with the damping
                 * relative to the channel's mean curvature), at most LTC_INVERT_MAX_STEP */
                step = -(double)g / ((double)inv->hess[k][i] + (double)inv->cfg.damping * hmean);
                if (step > LTC_INVERT_MAX_STEP)
                    step = LTC_INVERT_MAX_STEP;
                if (step < -LTC_INVERT_MAX_STEP)
                    step = -LTC_INVERT_MAX_STEP;
            } else {
                double mh, vh;
                inv->adam_m[k][i] = (float)(ADAM_BETA1 * (double)inv->adam_m[k][i] + (1.0 - ADAM_BETA1) * (double)g);
                inv->adam_v[k][i] = (float)(ADAM_BETA2 * (double)inv->adam_v[k][i] + (1.0 - ADAM_BETA2) * (double)g * (double)g);
                mh = (double)inv->adam_m[k][i] / b1t;
                vh = (double)inv->adam_v[k][i] / b2t;
                step = -(double)lr * mh / (sqrt(vh) + ADAM_EPS);
            }
            *a = (float)((double)*a + step);
            if (k == 3) {
                lo = inv->rough0[i] - delta;
                hi = inv->rough0[i] + delta;
                if (lo < LTC_INVERT_ROUGHNESS_MIN)
                    lo = LTC_INVERT_ROUGHNESS_MIN;
                if (hi > 1.0f)
                    hi = 1.0f;
            }
            *a = ltc__invert_clampf(*a, lo, hi);
        }
    }
    inv->step++;
    inv->last.step = inv->step;
    inv->last.outer = inv->light_steps;
    inv->last.data_loss = data;
    inv->last.loss = loss;
    inv->last.psnr = psnr;
    return LTC_OK;
}

/* ---- the run ------------------------------------------------------------------------------------------ */

int ltc_invert_done(const ltc_invert *inv)
{
    return inv && inv->step >= ltc_invert_total_steps(&inv->cfg) && inv->light_steps > inv->cfg.outer_iterations;
}

ltc_status ltc_invert_run(ltc_invert *inv, uint32_t until, ltc_invert_progress_fn progress, void *user,
                          ltc_error *err)
{
    const uint32_t total = ltc_invert_total_steps(inv ? &inv->cfg : NULL), M = inv ? inv->cfg.material_steps : 1u;
    ltc_status st;
    if (!inv || !inv->light)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert run: not initialised");
    if (until > total)
        until = total;
    while (inv->step < until) {
        uint32_t o = inv->step / M;
        if (inv->light_steps == o) { /* an outer iteration starts: its light step, the trust region's centre */
            if ((st = ltc__invert_light_step(inv, err)) != LTC_OK)
                return st;
            memcpy(inv->rough0, inv->texels[3], (size_t)inv->plan.texel_count * sizeof(float));
        }
        if (!inv->tables_valid && (st = ltc__invert_tables(inv, err)) != LTC_OK)
            return st;
        if ((st = material_step(inv, err)) != LTC_OK)
            return st;
        if (inv->plan.exposure_unknowns && (st = ltc__invert_exposure_points(inv, err)) != LTC_OK)
            return st; /* the views' unknown exposures follow the material (invert_exposure.c) */
        if (progress && progress(user, &inv->last))
            return LTC_OK;
    }
    if (inv->step >= total && inv->light_steps == inv->cfg.outer_iterations)
        return ltc__invert_light_step(inv, err);
    return LTC_OK;
}
