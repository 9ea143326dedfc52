/* core/invert_material.c -- the material steps: the point model on the tables, the regularisers, the
 * objective and its gradient, damped Gauss-Newton or Adam on the texels, and the run. */
#include <math.h>
#include <string.h>

#include "internal.h"
#include "invert_internal.h"
#include "ltcir/brdf.h"
#include "ltcir/invert.h"

/* ---- material steps ----------------------------------------------------------------------------------- */

/* point p belongs to a view left out while the smoothness is chosen (cfg.validation_every) */
static int held_out(const ltc_invert *inv, size_t p)
{
    const unsigned k = inv->cfg.validation_every;
    return k && inv->point_view[p] % k == k - 1u;
}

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
        if (inv->holdout && held_out(inv, p)) { /* not fitted: only its error is kept, for the choice */
            for (c = 0; c < LTC_INVERT_CHANNELS; c++)
                g[c] = h[c] = 0.0f;
            loss = 0.0f;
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

/* The same penalty on the joint difference of the five channels, |d| = sqrt(sum_k d_k^2): where any channel
 * steps (a border) the pair costs linearly in |d| and every channel's smoothing relaxes there together, so the
 * regions of base colour, roughness and metallic share their borders; inside a region (|d| <= delta) it is the
 * sum of the channels' squares, as smooth_pair gives it. */
static double smooth_pair_joint(ltc_invert *inv, size_t i0, size_t i1, double ls, double delta)
{
    double d[LTC_INVERT_CHANNELS], d2 = 0.0, ad, scale, h, v;
    int k;
    for (k = 0; k < LTC_INVERT_CHANNELS; k++) {
        d[k] = (double)inv->texels[k][i0] - (double)inv->texels[k][i1];
        d2 += d[k] * d[k];
    }
    ad = sqrt(d2);
    if (delta > 0.0 && ad > delta) {
        scale = delta / ad;
        v = ls * (2.0 * delta * ad - delta * delta);
    } else {
        scale = 1.0;
        v = ls * d2;
    }
    h = 4.0 * ls * scale;
    for (k = 0; k < LTC_INVERT_CHANNELS; k++) {
        double g = 2.0 * ls * scale * d[k];
        inv->grad[k][i0] += (float)g;
        inv->grad[k][i1] -= (float)g;
        inv->hess[k][i0] += (float)h;
        inv->hess[k][i1] += (float)h;
    }
    return v;
}

/* a pair of neighbours, on each channel or jointly */
static double smooth_texels(ltc_invert *inv, size_t i0, size_t i1, double ls, double delta)
{
    double v = 0.0;
    int k;
    if (inv->cfg.smoothness_joint)
        return smooth_pair_joint(inv, i0, i1, ls, delta);
    for (k = 0; k < LTC_INVERT_CHANNELS; k++)
        v += smooth_pair(inv, k, i0, i1, ls, delta);
    return v;
}

/* the regularisers of the texels: their value, and their gradient added to inv->grad */
static double regularise(ltc_invert *inv)
{
    const size_t X = inv->plan.texel_count;
    const double delta = (double)inv->cfg.texture_smoothness_delta, mb = (double)inv->cfg.metallic_binary;
    double value = 0.0;
    size_t i;
    if (inv->plan.domain == LTC_INVERT_DOMAIN_TEXTURE) {
        const uint32_t R = inv->cfg.tex_res;
        const double ls = (double)inv->smoothness / (double)(2u * (size_t)R * (R - 1u));
        uint32_t y, x;
        for (y = 0; y < R; y++)
            for (x = 0; x < R; x++) {
                size_t i0 = (size_t)y * R + x;
                if (x + 1 < R)
                    value += smooth_texels(inv, i0, i0 + 1u, ls, delta);
                if (y + 1 < R)
                    value += smooth_texels(inv, i0, i0 + R, ls, delta);
            }
    } else if (inv->pair_count) {
        const double ls = (double)inv->smoothness / (double)inv->pair_count;
        for (i = 0; i < inv->pair_count; i++)
            value += smooth_texels(inv, inv->pairs[2u * i], inv->pairs[2u * i + 1u], ls, delta);
    }
    for (i = 0; i < X; i++) {
        double dr = (double)inv->texels[3][i] - 0.5, m = (double)inv->texels[4][i];
        value += (double)inv->cfg.roughness_prior * dr * dr / (double)X + (double)inv->cfg.metallic_prior * m / (double)X;
        inv->grad[3][i] += (float)(2.0 * (double)inv->cfg.roughness_prior * dr / (double)X);
        inv->hess[3][i] += (float)(2.0 * (double)inv->cfg.roughness_prior / (double)X);
        inv->grad[4][i] += (float)((double)inv->cfg.metallic_prior / (double)X);
        if (mb > 0.0) {
            /* metals and dielectrics: m (1 - m) is 0 at both and pulls a value toward the nearer one. Its
             * curvature is negative: only its gradient enters the step (the data's curvature and the damping
             * keep the step stable) */
            value += mb * m * (1.0 - m) / (double)X;
            inv->grad[4][i] += (float)(mb * (1.0 - 2.0 * m) / (double)X);
        }
    }
    return value;
}

/* the objective at the current texels and its gradient with respect to them in inv->grad; the PSNR of the
 * coverage-1 points */
static ltc_status evaluate(ltc_invert *inv, double *loss, double *data_loss, double *psnr, ltc_error *err)
{
    const size_t P = inv->plan.point_count, X = inv->plan.texel_count;
    ltc__invert_pass_job job;
    double data = 0.0, sq = 0.0, reg, invP;
    size_t fitted = P;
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
    /* the data term is the mean over the fitted points (all but the left-out views' while choosing) */
    inv->holdout_sq = 0.0;
    if (inv->holdout)
        for (p = 0; p < P; p++)
            fitted -= (size_t)held_out(inv, p);
    invP = 1.0 / (double)(fitted ? fitted : 1u);
    /* scatter in point order (the Hessian's diagonal lumped: each point's J^T W J spread by its footprint
     * weights, which bounds the coupled diagonal from above) */
    for (p = 0; p < P; p++) {
        const float *g = inv->point_grad + LTC_INVERT_CHANNELS * p, *h = inv->point_hess + LTC_INVERT_CHANNELS * p;
        if (inv->holdout && held_out(inv, p)) {
            inv->holdout_sq += (double)inv->point_loss[2u * p + 1u];
            continue;
        }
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

/* ---- confidence ------------------------------------------------------------------------------------------ */

/* per texel: the upper triangle of the 5 x 5 block of J^T W J (15), the weighted squared residual and the
 * footprint weight */
#define CONF_ENTRIES 17u

size_t ltc__invert_confidence_scratch_bytes(const ltc_invert_plan *plan)
{
    return (size_t)plan->texel_count * CONF_ENTRIES * sizeof(double);
}

/* the index of (j, k), j <= k, in the upper triangle of a 5 x 5 matrix stored row by row */
static int upper(int j, int k)
{
    return j * LTC_INVERT_CHANNELS - j * (j - 1) / 2 + (k - j);
}

/* the diagonal of the inverse of the symmetric 5 x 5 matrix A (its upper triangle), by Cholesky; a channel whose
 * pivot falls below 1e-9 of the largest diagonal (A does not constrain it beyond the channels before it) gets an
 * infinite variance and is left out of the others' */
static void inverse_diagonal(const double *a, double var[LTC_INVERT_CHANNELS])
{
    double L[LTC_INVERT_CHANNELS][LTC_INVERT_CHANNELS], dmax = 0.0;
    int i, j, k, ok[LTC_INVERT_CHANNELS];
    for (i = 0; i < LTC_INVERT_CHANNELS; i++)
        if (a[upper(i, i)] > dmax)
            dmax = a[upper(i, i)];
    memset(L, 0, sizeof L);
    for (j = 0; j < LTC_INVERT_CHANNELS; j++) {
        double d = a[upper(j, j)];
        for (k = 0; k < j; k++)
            d -= L[j][k] * L[j][k];
        ok[j] = dmax > 0.0 && d > 1e-9 * dmax;
        L[j][j] = ok[j] ? sqrt(d) : 1.0;
        for (i = j + 1; i < LTC_INVERT_CHANNELS; i++) {
            double v = a[upper(j, i)];
            for (k = 0; k < j; k++)
                v -= L[i][k] * L[j][k];
            L[i][j] = ok[j] ? v / L[j][j] : 0.0;
        }
    }
    /* column e of A^-1: solve L y = e, L^T x = y; var[e] = x[e] */
    for (i = 0; i < LTC_INVERT_CHANNELS; i++) {
        double y[LTC_INVERT_CHANNELS], x[LTC_INVERT_CHANNELS];
        for (j = 0; j < LTC_INVERT_CHANNELS; j++) {
            double v = j == i ? 1.0 : 0.0;
            for (k = 0; k < j; k++)
                v -= L[j][k] * y[k];
            y[j] = v / L[j][j];
        }
        for (j = LTC_INVERT_CHANNELS - 1; j >= 0; j--) {
            double v = y[j];
            for (k = j + 1; k < LTC_INVERT_CHANNELS; k++)
                v -= L[k][j] * x[k];
            x[j] = v / L[j][j];
        }
        var[i] = ok[i] ? x[i] : HUGE_VAL;
    }
}

ltc_status ltc_invert_confidence(ltc_invert *inv, float *const out[LTC_INVERT_CHANNELS], ltc_error *err)
{
    static const float tol[LTC_INVERT_CHANNELS] = {LTC_INVERT_TOL_BASE_COLOR, LTC_INVERT_TOL_BASE_COLOR,
                                                   LTC_INVERT_TOL_BASE_COLOR, LTC_INVERT_TOL_ROUGHNESS,
                                                   LTC_INVERT_TOL_METALLIC};
    size_t P, X, p, i;
    double loss, data, psnr, *acc;
    ltc_status st;
    int k, j;
    if (!inv || !inv->light || !out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert confidence: NULL argument");
    for (k = 0; k < LTC_INVERT_CHANNELS; k++)
        if (!out[k])
            return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert confidence: channel %d's output is NULL", k);
    if (inv->light_steps == 0)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert confidence: no light step yet (run a step first)");
    if ((st = evaluate(inv, &loss, &data, &psnr, err)) != LTC_OK)
        return st;
    P = inv->plan.point_count;
    X = inv->plan.texel_count;
    ltc_arena_reset(&inv->scratch);
    if ((st = ltc_arena_alloc_array(&inv->scratch, X * CONF_ENTRIES, sizeof(double), 0, (void **)&acc)) != LTC_OK)
        return ltc_error_set(err, st, "invert confidence: scratch (internal sizing error)");
    memset(acc, 0, X * CONF_ENTRIES * sizeof(double));
    /* every point's J^T W J and weighted squared residual, spread over its texels by its footprint weights (in
     * point order) */
    for (p = 0; p < P; p++) {
        float base[3], r, m, cov = inv->coverage[p];
        double w = (double)inv->weight[p], J[3][LTC_INVERT_CHANNELS], res2 = 0.0;
        point_model pm;
        int c, q;
        ltc__invert_point_material(inv, p, base, &r, &m);
        model_point(inv, p, base, r, m, &pm);
        memset(J, 0, sizeof J);
        for (c = 0; c < 3; c++) {
            double pred = (double)cov * (double)pm.surf[c] + (1.0 - (double)cov) * (double)inv->background[c][p];
            double res = pred - (double)inv->target[c][p];
            res2 += w * res * res;
            J[c][c] = (double)cov * (double)pm.d_base[c];
            J[c][3] = (double)cov * (double)pm.d_r[c];
            J[c][4] = (double)cov * (double)pm.d_m[c];
        }
        for (q = 0; q < 4; q++) {
            double f = (double)inv->texel_weight[4u * p + (size_t)q], *a;
            if (!(f > 0.0))
                continue;
            a = acc + (size_t)inv->texel[4u * p + (size_t)q] * CONF_ENTRIES;
            for (j = 0; j < LTC_INVERT_CHANNELS; j++)
                for (k = j; k < LTC_INVERT_CHANNELS; k++) {
                    double s = 0.0;
                    for (c = 0; c < 3; c++)
                        s += J[c][j] * J[c][k];
                    a[upper(j, k)] += f * w * s;
                }
            a[15] += f * res2 / 3.0;
            a[16] += f;
        }
    }
    for (i = 0; i < X; i++) {
        const double *a = acc + i * CONF_ENTRIES;
        double var[LTC_INVERT_CHANNELS], s2 = a[16] > 0.0 ? a[15] / a[16] : 0.0;
        if (!(inv->texel_seen[i] > 0.0f) || !(a[16] > 0.0)) {
            for (k = 0; k < LTC_INVERT_CHANNELS; k++)
                out[k][i] = 0.0f;
            continue;
        }
        inverse_diagonal(a, var);
        for (k = 0; k < LTC_INVERT_CHANNELS; k++) {
            double sigma = sqrt(s2 * var[k]);
            out[k][i] = sigma > 0.0 ? (float)erf((double)tol[k] / (sqrt(2.0) * sigma)) : 1.0f;
        }
    }
    ltc_arena_reset(&inv->scratch);
    return LTC_OK;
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
            if (inv->cfg.fill_unseen && !(inv->texel_seen[i] > 0.0f))
                continue; /* no data: filled from the seen texels (fill_unseen) */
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

/* ---- texels no view sees ----------------------------------------------------------------------------- */

/* Neighbour pair j of the material's domain (fill_pair_count of them): texture domain, texel (x, y) with (x + 1,
 * y), u wrapping as the texture is sampled (LTC_INVERT_WRAP_S), then with (x, y + 1); vertex domain, the
 * smoothness pairs. */
static size_t fill_pair_count(const ltc_invert *inv)
{
    const size_t R = inv->cfg.tex_res;
    return inv->plan.domain == LTC_INVERT_DOMAIN_TEXTURE ? 2u * R * R - R : (size_t)inv->pair_count;
}

static void fill_pair(const ltc_invert *inv, size_t j, size_t *a, size_t *b)
{
    const size_t R = inv->cfg.tex_res;
    if (inv->plan.domain != LTC_INVERT_DOMAIN_TEXTURE) {
        *a = inv->pairs[2u * j];
        *b = inv->pairs[2u * j + 1u];
    } else if (j < R * R) {
        *a = j;
        *b = j - j % R + (j % R + 1u) % R;
    } else {
        *a = j - R * R;
        *b = *a + R;
    }
}

size_t ltc__invert_fill_scratch_bytes(const ltc_invert_plan *plan)
{
    size_t off = 0, X = plan->texel_count;
    off = ltc_arena_next(off, X * (LTC_INVERT_CHANNELS + 1u) * sizeof(float), 0);
    return ltc_arena_next(off, X, 0);
}

/* A pass of the fill: every texel flagged `to` (a texel reached in this pass: from the texels flagged `from`
 * among its neighbours; when to == from, every filled texel from all its neighbours) gets their mean. Returns
 * how many texels changed. */
#define FILL_UNKNOWN 0u
#define FILL_SEEN 1u
#define FILL_FILLED 2u
static size_t fill_pass(ltc_invert *inv, uint8_t *flag, float *acc, float *cnt, int smooth)
{
    const size_t X = inv->plan.texel_count, n = fill_pair_count(inv);
    size_t i, j, changed = 0;
    int k;
    memset(acc, 0, X * LTC_INVERT_CHANNELS * sizeof(float));
    memset(cnt, 0, X * sizeof(float));
    for (j = 0; j < n; j++) {
        size_t a, b, e;
        fill_pair(inv, j, &a, &b);
        for (e = 0; e < 2; e++) {
            size_t from = e ? b : a, to = e ? a : b;
            int take = smooth ? flag[to] == FILL_FILLED && flag[from] != FILL_UNKNOWN
                              : flag[to] == FILL_UNKNOWN && flag[from] != FILL_UNKNOWN;
            if (!take)
                continue;
            for (k = 0; k < LTC_INVERT_CHANNELS; k++)
                acc[(size_t)k * X + to] += inv->texels[k][from];
            cnt[to] += 1.0f;
        }
    }
    for (i = 0; i < X; i++) {
        if (!(cnt[i] > 0.0f))
            continue;
        for (k = 0; k < LTC_INVERT_CHANNELS; k++)
            inv->texels[k][i] = acc[(size_t)k * X + i] / cnt[i];
        if (flag[i] == FILL_UNKNOWN)
            flag[i] = FILL_FILLED;
        changed++;
    }
    return changed;
}

/* The texels no point's footprint reaches take the values of their nearest seen texels: layer by layer outward
 * from the seen ones, each texel the mean of its neighbours filled before it, then FILL_SMOOTH Jacobi sweeps of
 * the filled texels toward their neighbours' mean (the layers' steps smoothed out). The seen texels are not
 * touched; texels with no path to a seen one keep their values. Deterministic: fixed pair order. */
#define FILL_SMOOTH 8
static void fill_unseen(ltc_invert *inv)
{
    const size_t X = inv->plan.texel_count;
    uint8_t *flag;
    float *acc, *cnt;
    size_t i, unknown = 0;
    int sweep;
    if (!inv->cfg.fill_unseen || inv->texels_seen == 0)
        return;
    ltc_arena_reset(&inv->scratch);
    if (ltc_arena_alloc_array(&inv->scratch, X * LTC_INVERT_CHANNELS, sizeof(float), 0, (void **)&acc) != LTC_OK ||
        ltc_arena_alloc_array(&inv->scratch, X, sizeof(float), 0, (void **)&cnt) != LTC_OK ||
        ltc_arena_alloc(&inv->scratch, X, 0, (void **)&flag) != LTC_OK)
        return; /* sized by ltc__invert_fill_scratch_bytes: not reached */
    for (i = 0; i < X; i++) {
        flag[i] = inv->texel_seen[i] > 0.0f ? FILL_SEEN : FILL_UNKNOWN;
        unknown += flag[i] == FILL_UNKNOWN;
    }
    while (unknown && fill_pass(inv, flag, acc, cnt, 0) > 0)
        for (unknown = 0, i = 0; i < X; i++)
            unknown += flag[i] == FILL_UNKNOWN;
    for (sweep = 0; sweep < FILL_SMOOTH; sweep++)
        fill_pass(inv, flag, acc, cnt, 1);
    ltc_arena_reset(&inv->scratch);
}

/* ---- choosing the smoothness by held-out views ------------------------------------------------------------ */

/* The material steps of this outer iteration once per candidate weight, the left-out views not fitted, from the
 * same texels; the candidate whose texels predict the left-out views best is kept (ties: the earlier), and the
 * texels, the step counter and the figures are restored. */
static ltc_status choose_smoothness(ltc_invert *inv, ltc_error *err)
{
    const size_t X = inv->plan.texel_count, P = inv->plan.point_count;
    const uint32_t n = inv->cfg.validation_candidates, M = inv->cfg.material_steps;
    const ltc_invert_progress last = inv->last;
    const uint32_t step = inv->step;
    ltc_invert_choice *ch = &inv->choice;
    uint32_t i, m, views = 0, v;
    size_t p, full = 0;
    ltc_status st = LTC_OK;
    int k;
    for (v = 0; v < inv->plan.view_count; v++)
        views += v % inv->cfg.validation_every == inv->cfg.validation_every - 1u;
    for (p = 0; p < P; p++)
        full += held_out(inv, p) && inv->coverage[p] >= 1.0f;
    memset(ch, 0, sizeof *ch);
    ch->candidates = n;
    ch->validation_views = views;
    ch->validation_points = (uint32_t)full;
    if (full == 0 || full == inv->plan.full_points) { /* nothing to predict, or nothing left to fit */
        ch->made = 1;
        ch->candidates = 0;
        return LTC_OK;
    }
    for (k = 0; k < LTC_INVERT_CHANNELS; k++)
        memcpy(inv->saved[k], inv->texels[k], X * sizeof(float));
    inv->holdout = 1;
    for (i = 0; i < n && st == LTC_OK; i++) {
        double e = (double)i - 0.5 * (double)(n - 1u), loss;
        ch->weight[i] = (float)((double)inv->cfg.texture_smoothness * pow((double)inv->cfg.validation_ratio, e));
        inv->smoothness = ch->weight[i];
        for (k = 0; k < LTC_INVERT_CHANNELS; k++)
            memcpy(inv->texels[k], inv->saved[k], X * sizeof(float));
        for (m = 0; m < M && st == LTC_OK; m++)
            st = material_step(inv, err);
        if (st == LTC_OK)
            st = ltc_invert_evaluate(inv, &loss, err);
        ch->psnr[i] = inv->holdout_sq > 0.0 ? 10.0 * log10(3.0 * (double)full / inv->holdout_sq) : 99.0;
        if (ch->psnr[i] > ch->psnr[ch->chosen])
            ch->chosen = i;
        inv->step = step;
    }
    inv->holdout = 0;
    for (k = 0; k < LTC_INVERT_CHANNELS; k++)
        memcpy(inv->texels[k], inv->saved[k], X * sizeof(float));
    inv->last = last;
    if (st != LTC_OK)
        return st;
    inv->smoothness = ch->weight[ch->chosen];
    ch->made = 1;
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
            fill_unseen(inv);
            if ((st = ltc__invert_light_step(inv, err)) != LTC_OK)
                return st;
            memcpy(inv->rough0, inv->texels[3], (size_t)inv->plan.texel_count * sizeof(float));
            if (inv->cfg.validation_every && inv->cfg.optimizer == LTC_INVERT_GAUSS_NEWTON && !inv->choice.made &&
                o == inv->cfg.validation_outer && (st = choose_smoothness(inv, err)) != LTC_OK)
                return st;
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
    if (inv->step >= total && inv->light_steps == inv->cfg.outer_iterations) {
        fill_unseen(inv);
        return ltc__invert_light_step(inv, err);
    }
    return LTC_OK;
}
