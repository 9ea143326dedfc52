/* core/ref/fit_principled_ref.c -- Principled BSDF v1's LTC lobes in double (fit_principled_ref.h). */
#include "fit_principled_ref.h"

#include <math.h>

#include "internal.h"
#include "ltcir/brdf.h"
#include "ltcir/ggx.h"

void ltc__principled_state_init(ltc__principled_state *s, double theta, double roughness)
{
    s->theta = theta;
    s->roughness = roughness;
    s->alpha = ltc_ggx_alpha_d(roughness);
    s->v[0] = sin(theta);
    s->v[1] = 0.0;
    s->v[2] = cos(theta);
}

/* ---- the targets ------------------------------------------------------------------------------------------ */

static double cosine_sample(double u1, double u2, double l[3])
{
    double r = sqrt(u1), phi = 2.0 * LTC__PI_D * u2;
    l[0] = r * cos(phi);
    l[1] = r * sin(phi);
    l[2] = sqrt(1.0 - u1 > 0.0 ? 1.0 - u1 : 0.0);
    return l[2] / LTC__PI_D;
}

static double diffuse_sample(const void *self, double u1, double u2, double l[3])
{
    (void)self;
    return cosine_sample(u1, u2, l);
}

static void diffuse_eval(const void *self, const double l[3], double *f, double *pdf)
{
    const ltc__principled_state *s = (const ltc__principled_state *)self;
    ltc_brdf_material_d m;
    double d[3], sp[3];
    m.model = LTC_BRDF_PRINCIPLED;
    m.roughness = s->roughness;
    m.alpha = s->alpha;
    m.kd[0] = m.kd[1] = m.kd[2] = 1.0;
    m.f0[0] = m.f0[1] = m.f0[2] = 0.0;
    ltc_brdf_eval_d(&m, s->v, l, 1.0, d, sp);
    *f = d[0];
    *pdf = l[2] > 0.0 ? l[2] / LTC__PI_D : 0.0;
}

ltc__target ltc__principled_diffuse_target(const ltc__principled_state *s)
{
    ltc__target t;
    t.self = s;
    t.sample = diffuse_sample;
    t.eval = diffuse_eval;
    return t;
}

/* D G1(v) G1(l) / (4 cos v) for l above the surface */
static double separable_lobe(const ltc__principled_state *s, const double l[3])
{
    double h[3], hl;
    if (!(l[2] > 0.0) || !(s->v[2] > 0.0))
        return 0.0;
    h[0] = s->v[0] + l[0], h[1] = s->v[1] + l[1], h[2] = s->v[2] + l[2];
    hl = sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
    if (!(hl > 0.0))
        return 0.0;
    return ltc_ggx_ndf_d(s->alpha, h[2] / hl) /
           ((1.0 + ltc_ggx_lambda_d(s->alpha, s->v[2])) * (1.0 + ltc_ggx_lambda_d(s->alpha, l[2]))) / (4.0 * s->v[2]);
}

static double specular_sample(const void *self, double u1, double u2, double l[3])
{
    const ltc__principled_state *s = (const ltc__principled_state *)self;
    return ltc_ggx_sample_d(s->alpha, s->v, u1, u2, l);
}

static void specular_eval(const void *self, const double l[3], double *f, double *pdf)
{
    const ltc__principled_state *s = (const ltc__principled_state *)self;
    *f = separable_lobe(s, l);
    *pdf = ltc_ggx_pdf_d(s->alpha, s->v, l);
}

ltc__target ltc__principled_specular_target(const ltc__principled_state *s)
{
    ltc__target t;
    t.self = s;
    t.sample = specular_sample;
    t.eval = specular_eval;
    return t;
}

/* ---- the metric ------------------------------------------------------------------------------------------- */

static void grid_dims(unsigned n, unsigned *nx, unsigned *ny)
{
    unsigned x = (unsigned)sqrt((double)n);
    if (x < 1)
        x = 1;
    while (x > 1 && n % x)
        x--;
    *nx = x;
    *ny = n / x;
}

size_t ltc__target_metric_bytes(unsigned n)
{
    size_t off = 0;
    off = ltc_arena_next(off, (size_t)n * 3 * sizeof(double), 0);
    off = ltc_arena_next(off, (size_t)n * sizeof(double), 0);
    off = ltc_arena_next(off, (size_t)n * sizeof(double), 0);
    return ltc_arena_next(off, (size_t)n * 3 * sizeof(double), 0);
}

ltc_status ltc__target_metric_init(ltc__target_metric *m, ltc_arena *arena, ltc__target target, unsigned n,
                                   uint64_t seed)
{
    unsigned nx, ny, i, j, k;
    uint64_t s = seed * 0x2545F4914F6CDD1Dull + 0x1234567ull;
    ltc_status st;
    if (!m || !arena || n == 0)
        return LTC_ERR_INVALID_ARG;
    m->target = target;
    m->n = n;
    if ((st = ltc_arena_alloc_array(arena, (size_t)n * 3, sizeof(double), 0, (void **)&m->tl)) != LTC_OK ||
        (st = ltc_arena_alloc_array(arena, n, sizeof(double), 0, (void **)&m->tf)) != LTC_OK ||
        (st = ltc_arena_alloc_array(arena, n, sizeof(double), 0, (void **)&m->tp)) != LTC_OK ||
        (st = ltc_arena_alloc_array(arena, (size_t)n * 3, sizeof(double), 0, (void **)&m->c0)) != LTC_OK)
        return st;
    grid_dims(n, &nx, &ny);
    k = 0;
    for (i = 0; i < nx; i++)
        for (j = 0; j < ny; j++, k++) {
            double u1 = (i + ltc__uniform(&s)) / nx, u2 = (j + ltc__uniform(&s)) / ny, pdf, *l = m->tl + 3 * k;
            target.sample(target.self, u1, u2, l);
            target.eval(target.self, l, &m->tf[k], &pdf);
            m->tp[k] = pdf;
            u1 = (i + ltc__uniform(&s)) / nx;
            u2 = (j + ltc__uniform(&s)) / ny;
            cosine_sample(u1, u2, m->c0 + 3 * k);
        }
    return LTC_OK;
}

double ltc__target_metric_eval(const ltc__target_metric *m, const ltc__lobe_d *p, int fit_amp, double *amp_out)
{
    double M[9], Mi[9], det, ff = 0.0, fd = 0.0, dd = 0.0, a, num;
    unsigned k;
    if (!(p->m11 > 0.0) || !(p->m22 > 0.0) || !(p->m11 - p->m11 == 0.0) || !(p->m31 - p->m31 == 0.0) ||
        !(p->theta_t - p->theta_t == 0.0))
        return 1e30;
    det = ltc__lobe_matrix_d(p, M, Mi);
    for (k = 0; k < m->n; k++) {
        const double *l = m->tl + 3 * k;
        double f = m->tf[k], D = ltc__lobe_D_d(Mi, det, l), q = 0.5 * (m->tp[k] + D);
        if (q > 0.0) {
            ff += f * f / q;
            fd += f * D / q;
            dd += D * D / q;
        }
    }
    for (k = 0; k < m->n; k++) {
        const double *c = m->c0 + 3 * k;
        double w[3], len, D, f, q;
        w[0] = M[0] * c[0] + M[1] * c[1] + M[2] * c[2];
        w[1] = M[3] * c[0] + M[4] * c[1] + M[5] * c[2];
        w[2] = M[6] * c[0] + M[7] * c[1] + M[8] * c[2];
        len = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
        if (!(len > 0.0) || !(c[2] > 0.0))
            continue;
        w[0] /= len, w[1] /= len, w[2] /= len;
        D = c[2] / LTC__PI_D * det * len * len * len;
        m->target.eval(m->target.self, w, &f, &q);
        q = 0.5 * (q + D);
        if (q > 0.0) {
            ff += f * f / q;
            fd += f * D / q;
            dd += D * D / q;
        }
    }
    if (!(ff > 0.0))
        return 1e30;
    a = fit_amp ? (dd > 0.0 ? fd / dd : 0.0) : p->amp;
    if (amp_out)
        *amp_out = a;
    num = a * a * dd - 2.0 * a * fd + ff;
    return sqrt(num > 0.0 ? num / ff : 0.0);
}

/* ---- the fit: Nelder-Mead (Lagarias et al. 1998 coefficients) over x = (theta_t, ln m11, ln m22, m31) ------ */

#define NM_D 4

static void x_to_lobe(const double x[NM_D], ltc__lobe_d *p)
{
    p->theta_t = x[0];
    p->m11 = exp(x[1]);
    p->m22 = exp(x[2]);
    p->m31 = x[3];
    p->amp = 1.0;
}

static double nm_f(const ltc__target_metric *m, const double x[NM_D])
{
    ltc__lobe_d p;
    if (fabs(x[1]) > 30.0 || fabs(x[2]) > 30.0)
        return 1e30;
    x_to_lobe(x, &p);
    return ltc__target_metric_eval(m, &p, 1, NULL);
}

static void nm_replace(double s[NM_D + 1][NM_D], double f[NM_D + 1], unsigned i, const double x[NM_D], double fx)
{
    unsigned j;
    for (j = 0; j < NM_D; j++)
        s[i][j] = x[j];
    f[i] = fx;
}

static double nelder_mead(const ltc__target_metric *m, double x0[NM_D], const double step[NM_D], unsigned max_evals,
                          unsigned *evals)
{
    double s[NM_D + 1][NM_D], f[NM_D + 1], c[NM_D], xr[NM_D], xe[NM_D], xc[NM_D], fr, fc;
    unsigned i, j, best, worst, second;
    for (i = 0; i <= NM_D; i++) {
        for (j = 0; j < NM_D; j++)
            s[i][j] = x0[j] + (i == j + 1 ? step[j] : 0.0);
        f[i] = nm_f(m, s[i]);
    }
    *evals += NM_D + 1;
    while (*evals < max_evals) {
        double size = 0.0;
        best = worst = 0;
        for (i = 1; i <= NM_D; i++) {
            best = f[i] < f[best] ? i : best;
            worst = f[i] > f[worst] ? i : worst;
        }
        second = best;
        for (i = 0; i <= NM_D; i++)
            if (i != worst && f[i] > f[second])
                second = i;
        for (i = 0; i <= NM_D; i++)
            for (j = 0; j < NM_D; j++)
                size = fabs(s[i][j] - s[best][j]) > size ? fabs(s[i][j] - s[best][j]) : size;
        if (f[worst] - f[best] <= 1e-7 * f[best] + 1e-12 && size < 1e-7)
            break;
        for (j = 0; j < NM_D; j++) {
            c[j] = 0.0;
            for (i = 0; i <= NM_D; i++)
                c[j] += i != worst ? s[i][j] : 0.0;
            c[j] /= NM_D;
            xr[j] = 2.0 * c[j] - s[worst][j];
            xe[j] = 3.0 * c[j] - 2.0 * s[worst][j];
        }
        fr = nm_f(m, xr);
        (*evals)++;
        if (fr < f[best]) {
            double fe = nm_f(m, xe);
            (*evals)++;
            if (fe < fr)
                nm_replace(s, f, worst, xe, fe);
            else
                nm_replace(s, f, worst, xr, fr);
            continue;
        }
        if (fr < f[second]) {
            nm_replace(s, f, worst, xr, fr);
            continue;
        }
        for (j = 0; j < NM_D; j++) /* outside or inside contraction */
            xc[j] = fr < f[worst] ? c[j] + 0.5 * (xr[j] - c[j]) : c[j] + 0.5 * (s[worst][j] - c[j]);
        fc = nm_f(m, xc);
        (*evals)++;
        if (fc < (fr < f[worst] ? fr : f[worst])) {
            nm_replace(s, f, worst, xc, fc);
            continue;
        }
        for (i = 0; i <= NM_D; i++) { /* shrink toward the best */
            if (i == best)
                continue;
            for (j = 0; j < NM_D; j++)
                s[i][j] = s[best][j] + 0.5 * (s[i][j] - s[best][j]);
            f[i] = nm_f(m, s[i]);
        }
        *evals += NM_D;
    }
    best = 0;
    for (i = 1; i <= NM_D; i++)
        best = f[i] < f[best] ? i : best;
    for (j = 0; j < NM_D; j++)
        x0[j] = s[best][j];
    return f[best];
}

double ltc__target_fit(const ltc__target_metric *m, ltc__lobe_d *p, unsigned max_evals)
{
    double x[NM_D], step[NM_D], a = 1.0;
    unsigned evals = 0, round;
    x[0] = p->theta_t;
    x[1] = log(p->m11 > 1e-12 ? p->m11 : 1e-12);
    x[2] = log(p->m22 > 1e-12 ? p->m22 : 1e-12);
    x[3] = p->m31;
    for (round = 0; round < 3 && evals < max_evals; round++) {
        double shrink = round == 0 ? 1.0 : (round == 1 ? 0.2 : 0.05);
        step[0] = 0.2 * shrink;
        step[1] = 0.15 * shrink;
        step[2] = 0.15 * shrink;
        step[3] = 0.2 * shrink;
        nelder_mead(m, x, step, evals + (max_evals - evals) / (round == 2 ? 1u : 2u), &evals);
    }
    x_to_lobe(x, p);
    {
        double e = ltc__target_metric_eval(m, p, 1, &a);
        p->amp = a;
        return e;
    }
}

/* ---- energies ---------------------------------------------------------------------------------------------- */

double ltc__target_albedo(const ltc__target *t, unsigned n)
{
    double sum = 0.0;
    unsigned i, j;
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) {
            double l[3], f, pdf, ps = t->sample(t->self, (i + 0.5) / n, (j + 0.5) / n, l);
            t->eval(t->self, l, &f, &pdf);
            if (ps > 0.0)
                sum += f / ps;
        }
    return sum / ((double)n * n);
}

/* the dielectric Fresnel reflectance of index eta at cosine c */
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

void ltc__principled_fresnel(const ltc__principled_state *s, unsigned n, double *fresnel_a, double *fresnel_b)
{
    double sa = 0.0, sb = 0.0;
    unsigned i, j;
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) {
            /* the radial coordinate substituted as ltc_ggx_albedo does: u1 = 1 - (1 - s)^2 */
            double sr = (i + 0.5) / n, u1 = 1.0 - (1.0 - sr) * (1.0 - sr), l[3], pdf, f, h[3], hl, vh;
            pdf = ltc_ggx_sample_d(s->alpha, s->v, u1, (j + 0.5) / n, l);
            if (!(pdf > 0.0) || !(l[2] > 0.0))
                continue;
            f = separable_lobe(s, l) / pdf * 2.0 * (1.0 - sr); /* du1/ds = 2 (1 - s) */
            h[0] = s->v[0] + l[0], h[1] = s->v[1] + l[1], h[2] = s->v[2] + l[2];
            hl = sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
            vh = hl > 0.0 ? (s->v[0] * h[0] + s->v[1] * h[1] + s->v[2] * h[2]) / hl : 1.0;
            sa += f;
            sb += f * (fresnel_dielectric_d(vh, 1.5) - 0.04) / 0.96;
        }
    *fresnel_a = sa / ((double)n * n);
    *fresnel_b = sb / ((double)n * n);
}

ltc_status ltc__principled_cell(double theta, double roughness, unsigned n, uint64_t seed, unsigned max_evals,
                                ltc__lobe_d *lobe, double *err, double *diffuse_albedo, double *fresnel_a,
                                double *fresnel_b, ltc_arena *scratch)
{
    ltc__principled_state s;
    ltc__target_metric m;
    ltc__target t;
    ltc_arena_mark mk = ltc_arena_save(scratch);
    ltc_status st;
    ltc__principled_state_init(&s, theta, roughness);
    t = ltc__principled_diffuse_target(&s);
    if ((st = ltc__target_metric_init(&m, scratch, t, n, seed)) != LTC_OK)
        return st;
    *err = ltc__target_fit(&m, lobe, max_evals);
    *diffuse_albedo = ltc__target_albedo(&t, 256);
    ltc__principled_fresnel(&s, 256, fresnel_a, fresnel_b);
    ltc_arena_rewind(scratch, mk);
    return LTC_OK;
}
