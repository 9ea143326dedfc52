/* core/ref/fit_ref.c -- double-precision LTC lobe, the lobe metric and the Nelder-Mead per-state fit
 * (see mapper_ref.h). */
#include <math.h>

#include "ltcir/ggx.h"
#include "mapper_ref.h"
#include "internal.h"


uint64_t ltc__splitmix(uint64_t *s)
{
    return ltc__splitmix64(s);
}

double ltc__uniform(uint64_t *s)
{
    return (double)(ltc__splitmix(s) >> 11) * (1.0 / 9007199254740992.0);
}

void ltc__ggx_lobe_pdf_d(double alpha, const double v[3], double lv, const double l[3], double *f, double *pdf)
{
    double x = v[0] + l[0], y = v[1] + l[1], z = v[2] + l[2], n2 = x * x + y * y + z * z, inv, h0, h1, h2, D;
    *f = *pdf = 0.0;
    if (!(v[2] > 0.0) || !(n2 > 1e-20))
        return;
    /* the same operations in the same order as core/ggx_impl.h (half vector, ndf, g2, g1) */
    inv = 1.0 / sqrt(n2);
    h0 = x * inv;
    h1 = y * inv;
    h2 = z * inv;
    D = ltc_ggx_ndf_d(alpha, h2);
    if (l[2] > 0.0)
        *f = D * (1.0 / (1.0 + lv + ltc_ggx_lambda_d(alpha, l[2]))) / (4.0 * v[2]);
    if (h2 > 0.0 && v[0] * h0 + v[1] * h1 + v[2] * h2 > 0.0)
        *pdf = (1.0 / (1.0 + lv)) * D / (4.0 * v[2]);
}

double ltc__lobe_matrix_d(const ltc__lobe_d *p, double m[9], double minv[9])
{
    double c = cos(p->theta_t), s = sin(p->theta_t);
    double a = p->m11, b = p->m22, d = p->m31;
    /* M = R S */
    m[0] = c * a - s * d;
    m[1] = 0.0;
    m[2] = -s;
    m[3] = 0.0;
    m[4] = b;
    m[5] = 0.0;
    m[6] = s * a + c * d;
    m[7] = 0.0;
    m[8] = c;
    /* M^-1 = S^-1 R^T, S^-1 = [[1/a,0,0],[0,1/b,0],[-d/a,0,1]], R^T = [[c,0,s],[0,1,0],[-s,0,c]] */
    minv[0] = c / a;
    minv[1] = 0.0;
    minv[2] = s / a;
    minv[3] = 0.0;
    minv[4] = 1.0 / b;
    minv[5] = 0.0;
    minv[6] = -d * c / a - s;
    minv[7] = 0.0;
    minv[8] = -d * s / a + c;
    return 1.0 / fabs(a * b);
}

double ltc__lobe_D_d(const double minv[9], double det_minv, const double w[3])
{
    double x = minv[0] * w[0] + minv[1] * w[1] + minv[2] * w[2];
    double y = minv[3] * w[0] + minv[4] * w[1] + minv[5] * w[2];
    double z = minv[6] * w[0] + minv[7] * w[1] + minv[8] * w[2];
    double q = x * x + y * y + z * z;
    if (!(z > 0.0) || !(q > 0.0))
        return 0.0;
    return det_minv * z / (LTC__PI_D * q * q);
}

double ltc__lobe_D_grad_d(const ltc__lobe_d *p, const double w[3], double g[4])
{
    double c = cos(p->theta_t), s = sin(p->theta_t), a = p->m11, b = p->m22, d = p->m31;
    double rx = c * w[0] + s * w[2], ry = w[1], rz = -s * w[0] + c * w[2]; /* R^T w */
    double ux = rx / a, uy = ry / b, uz = rz - d * ux, q, D, k;
    double dux, duz;
    g[0] = g[1] = g[2] = g[3] = 0.0;
    q = ux * ux + uy * uy + uz * uz;
    if (!(uz > 0.0) || !(q > 0.0))
        return 0.0;
    D = uz / (LTC__PI_D * a * b * q * q);
    /* dD = D [duz/uz - da/a - db/b - 4 (u.du)/q] */
    k = 4.0 / q;
    /* theta: d(R^T w) = (rz, 0, -rx) */
    dux = rz / a;
    duz = -rx - d * dux;
    g[0] = D * (duz / uz - k * (ux * dux + uz * duz));
    /* m11: dux = -ux/a, duz = d ux / a */
    dux = -ux / a;
    duz = d * ux / a;
    g[1] = D * (duz / uz - 1.0 / a - k * (ux * dux + uz * duz));
    /* m22: duy = -uy/b */
    g[2] = D * (-1.0 / b - k * (uy * (-uy / b)));
    /* m31: duz = -ux */
    g[3] = D * (-ux / uz - k * (uz * -ux));
    return D;
}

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

size_t ltc__metric_bytes(unsigned n)
{
    size_t off = 0;
    off += ltc_arena_cost(off, (size_t)n * 3 * sizeof(double), 0);
    off += ltc_arena_cost(off, (size_t)n * sizeof(double), 0);
    off += ltc_arena_cost(off, (size_t)n * sizeof(double), 0);
    off += ltc_arena_cost(off, (size_t)n * 3 * sizeof(double), 0);
    return off;
}

ltc_status ltc__metric_init(ltc__metric *m, ltc_arena *arena, double theta, double roughness, unsigned n,
                            uint64_t seed)
{
    unsigned nx, ny, i, j, k;
    uint64_t s = seed * 0x2545F4914F6CDD1Dull + 0x1234567ull;
    ltc_status st;
    if (!m || !arena || n == 0)
        return LTC_ERR_INVALID_ARG;
    m->theta = theta;
    m->roughness = roughness;
    m->alpha = ltc_ggx_alpha_d(roughness);
    m->v[0] = sin(theta);
    m->v[1] = 0.0;
    m->v[2] = cos(theta);
    m->lv = ltc_ggx_lambda_d(m->alpha, m->v[2]);
    m->n = n;
    m->objective = LTC__OBJ_L2;
    m->target = LTC__TARGET_F;
    ltc_ggx_albedo_d(m->alpha, m->v[2], 64, &m->albedo, NULL);
    if ((st = ltc_arena_alloc_array(arena, (size_t)n * 3, sizeof(double), 0, (void **)&m->gl)) != LTC_OK ||
        (st = ltc_arena_alloc_array(arena, n, sizeof(double), 0, (void **)&m->gf)) != LTC_OK ||
        (st = ltc_arena_alloc_array(arena, n, sizeof(double), 0, (void **)&m->gp)) != LTC_OK ||
        (st = ltc_arena_alloc_array(arena, (size_t)n * 3, sizeof(double), 0, (void **)&m->c0)) != LTC_OK)
        return st;
    grid_dims(n, &nx, &ny);
    k = 0;
    for (i = 0; i < nx; i++)
        for (j = 0; j < ny; j++, k++) {
            double u1 = (i + ltc__uniform(&s)) / nx, u2 = (j + ltc__uniform(&s)) / ny, r, phi;
            double *l = m->gl + 3 * k, *c = m->c0 + 3 * k;
            m->gp[k] = ltc_ggx_sample_d(m->alpha, m->v, u1, u2, l);
            m->gf[k] = ltc_ggx_lobe_d(m->alpha, m->v, l);
            u1 = (i + ltc__uniform(&s)) / nx;
            u2 = (j + ltc__uniform(&s)) / ny;
            r = sqrt(u1);
            phi = 2.0 * LTC__PI_D * u2;
            c[0] = r * cos(phi);
            c[1] = r * sin(phi);
            c[2] = sqrt(1.0 - u1 > 0.0 ? 1.0 - u1 : 0.0);
        }
    return LTC_OK;
}

/* the target's weight of f at l: 1, or Schlick's (1 - v.h)^5 for the Fresnel moment's lobe */
static double target_weight(const ltc__metric *m, const double l[3])
{
    double vh, x;
    if (m->target != LTC__TARGET_FB)
        return 1.0;
    vh = 0.5 * (1.0 + m->v[0] * l[0] + m->v[1] * l[1] + m->v[2] * l[2]);
    vh = vh > 0.0 ? sqrt(vh) : 0.0;
    x = 1.0 - vh;
    return x * x * x * x * x;
}

void ltc__metric_set_target(ltc__metric *m, int target)
{
    unsigned k;
    m->target = target;
    for (k = 0; k < m->n; k++)
        m->gf[k] = ltc_ggx_lobe_d(m->alpha, m->v, m->gl + 3 * k) * target_weight(m, m->gl + 3 * k);
    if (target == LTC__TARGET_FB)
        ltc_ggx_albedo_d(m->alpha, m->v[2], 64, NULL, &m->albedo);
    else
        ltc_ggx_albedo_d(m->alpha, m->v[2], 64, &m->albedo, NULL);
}

/* the cosine sample c (c[2] > 0) mapped through M to the unit direction w; returns |M c|, 0 for a sample
 * that maps to nothing */
static double map_cosine(const double M[9], const double c[3], double w[3])
{
    double len;
    w[0] = M[0] * c[0] + M[1] * c[1] + M[2] * c[2];
    w[1] = M[3] * c[0] + M[4] * c[1] + M[5] * c[2];
    w[2] = M[6] * c[0] + M[7] * c[1] + M[8] * c[2];
    len = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    if (!(len > 0.0) || !(c[2] > 0.0))
        return 0.0;
    w[0] /= len;
    w[1] /= len;
    w[2] /= len;
    return len;
}

/* one sample's share of the sums: the lobe metric's (l1 = 0: s = (f^2, f D, D^2) / q) or the L1 objective's
 * (l1 = 1: s = (f, 0, |a D - f|) / q) */
static void metric_add(double f, double D, double q, int l1, double a, double s[3])
{
    if (!(q > 0.0))
        return;
    if (l1) {
        s[0] += f / q;
        s[2] += fabs(a * D - f) / q;
    } else {
        s[0] += f * f / q;
        s[1] += f * D / q;
        s[2] += D * D / q;
    }
}

/* the sums of metric_add over both sample sets (GGX samples, cosine samples mapped through M); 0 for a lobe
 * outside the parameter domain */
static int metric_sums(const ltc__metric *m, const ltc__lobe_d *p, int l1, double a, double s[3])
{
    double M[9], Mi[9], det;
    unsigned k;
    s[0] = s[1] = s[2] = 0.0;
    if (!(p->m11 > 0.0) || !(p->m22 > 0.0) || !(p->m11 - p->m11 == 0.0) || !(p->m31 - p->m31 == 0.0) ||
        !(p->theta_t - p->theta_t == 0.0))
        return 0;
    det = ltc__lobe_matrix_d(p, M, Mi);
    for (k = 0; k < m->n; k++) {
        const double *l = m->gl + 3 * k;
        double D = ltc__lobe_D_d(Mi, det, l);
        metric_add(m->gf[k], D, 0.5 * (m->gp[k] + D), l1, a, s);
    }
    for (k = 0; k < m->n; k++) {
        const double *c = m->c0 + 3 * k;
        double w[3], len = map_cosine(M, c, w), D, f, q;
        if (!(len > 0.0))
            continue;
        D = c[2] / LTC__PI_D * det * len * len * len;
        ltc__ggx_lobe_pdf_d(m->alpha, m->v, m->lv, w, &f, &q);
        f *= target_weight(m, w);
        metric_add(f, D, 0.5 * (q + D), l1, a, s);
    }
    return 1;
}

double ltc__metric_eval(const ltc__metric *m, const ltc__lobe_d *p, int fit_amp, double *amp_out)
{
    double s[3], ff, fd, dd, a, num;
    if (!metric_sums(m, p, 0, 0.0, s))
        return 1e30;
    ff = s[0], fd = s[1], dd = s[2];
    if (!(ff > 0.0))
        return 1e30;
    a = fit_amp ? (dd > 0.0 ? fd / dd : 0.0) : p->amp;
    if (amp_out)
        *amp_out = a;
    num = a * a * dd - 2.0 * a * fd + ff;
    return sqrt(num > 0.0 ? num / ff : 0.0);
}

double ltc__metric_l1(const ltc__metric *m, const ltc__lobe_d *p)
{
    double s[3];
    if (!metric_sums(m, p, 1, m->albedo, s))
        return 1e30;
    return s[0] > 0.0 ? s[2] / s[0] : 1e30;
}

/* Gauss-Newton curvature of e^2 at p on the metric's sample set (directions and weights frozen at p): with
 * the residuals r_q = amp D_q - f_q, e^2 = sum w r^2 / sum w f^2 and J_q = d r_q / d(theta_t, amp, m11, m22,
 * m31), G = sum w J J^T / sum w f^2 (upper triangle, row by row: 15 values). Returns e at p. */
double ltc__metric_gn(const ltc__metric *m, const ltc__lobe_d *p, double G[15])
{
    double M[9], Mi[9], ff = 0.0, rr = 0.0, acc[15];
    unsigned k, h, i, j;
    for (i = 0; i < 15; i++)
        acc[i] = G[i] = 0.0;
    if (!(p->m11 > 0.0) || !(p->m22 > 0.0))
        return 1e30;
    ltc__lobe_matrix_d(p, M, Mi);
    for (h = 0; h < 2; h++)
        for (k = 0; k < m->n; k++) {
            double w[3], f, pg, g[4], D, q, J[5];
            if (h == 0) {
                w[0] = m->gl[3 * k];
                w[1] = m->gl[3 * k + 1];
                w[2] = m->gl[3 * k + 2];
                f = m->gf[k];
                pg = m->gp[k];
            } else {
                if (!(map_cosine(M, m->c0 + 3 * k, w) > 0.0))
                    continue;
                ltc__ggx_lobe_pdf_d(m->alpha, m->v, m->lv, w, &f, &pg);
                f *= target_weight(m, w);
            }
            D = ltc__lobe_D_grad_d(p, w, g);
            q = 0.5 * (pg + D);
            if (!(q > 0.0))
                continue;
            q = 1.0 / q;
            ff += q * f * f;
            rr += q * (p->amp * D - f) * (p->amp * D - f);
            J[0] = p->amp * g[0];
            J[1] = D;
            J[2] = p->amp * g[1];
            J[3] = p->amp * g[2];
            J[4] = p->amp * g[3];
            for (i = 0; i < 5; i++)
                for (j = i; j < 5; j++)
                    acc[i * 5 - i * (i - 1) / 2 + (j - i)] += q * J[i] * J[j];
        }
    if (!(ff > 0.0))
        return 1e30;
    for (i = 0; i < 15; i++)
        G[i] = acc[i] / ff;
    return sqrt(rr / ff);
}

/* ---- Nelder-Mead (Lagarias et al. 1998 coefficients) over x = (theta_t, ln m11, ln m22, m31) ---- */
#define NM_D 4

static void x_to_lobe(const double x[NM_D], ltc__lobe_d *p)
{
    p->theta_t = x[0];
    p->m11 = exp(x[1]);
    p->m22 = exp(x[2]);
    p->m31 = x[3];
    p->amp = 1.0;
}

static double nm_f(const ltc__metric *m, const double x[NM_D])
{
    ltc__lobe_d p;
    if (fabs(x[1]) > 30.0 || fabs(x[2]) > 30.0)
        return 1e30;
    x_to_lobe(x, &p);
    if (m->objective == LTC__OBJ_L1)
        return ltc__metric_l1(m, &p);
    return ltc__metric_eval(m, &p, 1, NULL);
}

static double nelder_mead(const ltc__metric *m, double x0[NM_D], const double step[NM_D], unsigned max_evals,
                          unsigned *evals)
{
    double s[NM_D + 1][NM_D], f[NM_D + 1], c[NM_D], xr[NM_D], xe[NM_D], xc[NM_D], fr, fe, fc;
    unsigned i, j, best, worst, second;
    for (i = 0; i <= NM_D; i++) {
        for (j = 0; j < NM_D; j++)
            s[i][j] = x0[j] + (i == j + 1 ? step[j] : 0.0);
        f[i] = nm_f(m, s[i]);
    }
    *evals += NM_D + 1;
    while (*evals < max_evals) {
        best = worst = 0;
        for (i = 1; i <= NM_D; i++) {
            if (f[i] < f[best])
                best = i;
            if (f[i] > f[worst])
                worst = i;
        }
        second = best;
        for (i = 0; i <= NM_D; i++)
            if (i != worst && f[i] > f[second])
                second = i;
        {
            double size = 0.0;
            for (i = 0; i <= NM_D; i++)
                for (j = 0; j < NM_D; j++) {
                    double dlt = fabs(s[i][j] - s[best][j]);
                    size = dlt > size ? dlt : size;
                }
            if (f[worst] - f[best] <= 1e-7 * f[best] + 1e-12 && size < 1e-7)
                break;
        }
        for (j = 0; j < NM_D; j++) {
            c[j] = 0.0;
            for (i = 0; i <= NM_D; i++)
                if (i != worst)
                    c[j] += s[i][j];
            c[j] /= NM_D;
            xr[j] = c[j] + (c[j] - s[worst][j]);
        }
        fr = nm_f(m, xr);
        (*evals)++;
        if (fr < f[best]) {
            for (j = 0; j < NM_D; j++)
                xe[j] = c[j] + 2.0 * (c[j] - s[worst][j]);
            fe = nm_f(m, xe);
            (*evals)++;
            if (fe < fr) {
                for (j = 0; j < NM_D; j++)
                    s[worst][j] = xe[j];
                f[worst] = fe;
            } else {
                for (j = 0; j < NM_D; j++)
                    s[worst][j] = xr[j];
                f[worst] = fr;
            }
            continue;
        }
        if (fr < f[second]) {
            for (j = 0; j < NM_D; j++)
                s[worst][j] = xr[j];
            f[worst] = fr;
            continue;
        }
        if (fr < f[worst]) { /* outside contraction */
            for (j = 0; j < NM_D; j++)
                xc[j] = c[j] + 0.5 * (xr[j] - c[j]);
        } else { /* inside contraction */
            for (j = 0; j < NM_D; j++)
                xc[j] = c[j] + 0.5 * (s[worst][j] - c[j]);
        }
        fc = nm_f(m, xc);
        (*evals)++;
        if (fc < (fr < f[worst] ? fr : f[worst])) {
            for (j = 0; j < NM_D; j++)
                s[worst][j] = xc[j];
            f[worst] = fc;
            continue;
        }
        /* shrink toward the best */
        for (i = 0; i <= NM_D; i++) {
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
        if (f[i] < f[best])
            best = i;
    for (j = 0; j < NM_D; j++)
        x0[j] = s[best][j];
    return f[best];
}

double ltc__fit_state(const ltc__metric *m, ltc__lobe_d *p, unsigned max_evals)
{
    double x[NM_D], step[NM_D], e = 1e30, a = 1.0;
    unsigned evals = 0, round;
    double sc = m->alpha > 0.02 ? m->alpha : 0.02;
    x[0] = p->theta_t;
    x[1] = log(p->m11 > 1e-12 ? p->m11 : 1e-12);
    x[2] = log(p->m22 > 1e-12 ? p->m22 : 1e-12);
    x[3] = p->m31;
    for (round = 0; round < 3 && evals < max_evals; round++) {
        double shrink = round == 0 ? 1.0 : (round == 1 ? 0.2 : 0.05);
        step[0] = 0.2 * sc * shrink;
        step[1] = 0.15 * shrink;
        step[2] = 0.15 * shrink;
        step[3] = 0.2 * sc * shrink;
        e = nelder_mead(m, x, step, evals + (max_evals - evals) / (round == 2 ? 1u : 2u), &evals);
    }
    x_to_lobe(x, p);
    e = ltc__metric_eval(m, p, 1, &a);
    p->amp = a; /* the L2-optimal scale of D, whatever the objective */
    return m->objective == LTC__OBJ_L1 ? ltc__metric_l1(m, p) : e;
}

ltc_status ltc__fit_row(double roughness, const double *theta, unsigned count, unsigned n, uint64_t seed,
                        unsigned max_evals, const ltc__lobe_d *init, ltc__lobe_d *out, double *err,
                        ltc_arena *scratch)
{
    unsigned k;
    ltc__lobe_d prev;
    ltc_status st;
    double alpha = ltc_ggx_alpha_d(roughness);
    for (k = 0; k < count; k++) {
        ltc__metric m;
        ltc_arena_mark mk = ltc_arena_save(scratch);
        ltc__lobe_d p;
        double e;
        if ((st = ltc__metric_init(&m, scratch, theta[k], roughness, n, seed + k)) != LTC_OK)
            return st;
        if (k == 0) {
            p.theta_t = theta[0];
            p.m11 = p.m22 = alpha;
            p.m31 = 0.0;
        } else {
            p = prev;
            p.theta_t += theta[k] - theta[k - 1];
        }
        p.amp = 1.0;
        e = ltc__fit_state(&m, &p, max_evals);
        if (init) {
            ltc__lobe_d q = init[k];
            double e2 = ltc__fit_state(&m, &q, max_evals);
            if (e2 < e) {
                e = e2;
                p = q;
            }
        }
        out[k] = p;
        if (err)
            err[k] = e;
        prev = p;
        ltc_arena_rewind(scratch, mk);
    }
    return LTC_OK;
}
