/* core/ref/train_ref.c -- the LTC mapper MLP trainer in double precision (see mapper_ref.h):
 * (1) per-state Nelder-Mead fits on a (roughness, theta) grid, each with the Gauss-Newton curvature G of its
 * lobe error; (2) distillation: Adam on mini-batches of states, loss sqrt(e*^2 + d^T G d) with d the network's
 * lobe minus the fit (the lobe error's local model, so every parameter is weighed by what it costs the lobe);
 * (3) the lobe loss itself, full batch: a fresh state in every grid cell each epoch, the importance-sampled
 * relative L2 difference between the network's LTC lobe and the cosine-weighted GGX lobe (samples half
 * fresh stratified GGX VNDF, half cosine samples mapped through the network's current lobe, mixture
 * weights), plus the Fresnel terms estimated from the same VNDF samples. Every loop runs through the port in
 * fixed tasks and reduces in task order: bitwise identical results for any worker count. */
#include <math.h>
#include <string.h>

#include "ltcir/ggx.h"
#include "ltcir/mlp.h"
#include "mapper_ref.h"
#include "internal.h"

#define MAXW LTC_MLP_MAX_WIDTH
#define GRAIN 32u /* states per gradient task: 40 tasks for 1280 states (a small serial reduction) */
 /* states per gradient task */

struct ltc__trainer {
    ltc__train_cfg cfg;
    unsigned workers, width[6], ns, n_tasks, adam_t, epoch;
    int last_phase;
    size_t np;
    double *params, *m1, *m2, *grad, *grad_tasks, *loss_tasks;
    double *theta, *rough, *fa, *fb, *fit_err, *den, *lw, *gn;
    double *dir, *f, *w; /* 2N samples per state */
    ltc__lobe_d *fit;
    ltc_arena *scratch;
};

void ltc__train_cfg_default(ltc__train_cfg *cfg)
{
    cfg->seed = 1;
    cfg->hidden = 56;
    cfg->rows = 40;
    cfg->cols = 32;
    cfg->fit_samples = 1024;
    cfg->fit_evals = 300;
    cfg->lobe_samples = 128;
    cfg->lr = 4e-3;
    cfg->fresnel_weight = 10.0;
    cfg->jitter = 1;
    cfg->batches = 4;
    cfg->lobe_batches = 1;
    cfg->lw_offset = 0.0; /* all states weigh the same (measured: better than 1/(limit + 2 %) or + 5 %) */
}

/* ---- the network in double ---- */
static size_t param_count(const unsigned *width)
{
    size_t n = 0;
    unsigned k;
    for (k = 0; k < 5; k++)
        n += (size_t)width[k] * width[k + 1] + width[k + 1];
    return n;
}

typedef struct cache {
    double h[6][MAXW]; /* h[0] input, h[k] layer k-1 output after activation (h[5] raw outputs) */
    double z[6][MAXW]; /* pre-activations */
    double q[6][MAXW]; /* 1 / sqrt(1 + z^2) */
} cache;

#define NSG 4u /* states per backward pass (their weight gradients summed before one update of d_params) */

/* the forward pass of n <= NSG states at once: their dot products run as independent add chains (one
 * chain per state, each summed in input order) */
static void net_forward(const unsigned *width, const double *p, const double *theta, const double *rough,
                        unsigned n, cache *c)
{
    unsigned k, i, j, s;
    for (s = 0; s < n; s++) {
        c[s].h[0][0] = 2.0 * (0.5 * theta[s] / LTC_MAPPER_THETA_MAX_D +
                              0.5 * log(cos(theta[s])) / log(cos(LTC_MAPPER_THETA_MAX_D))) - 1.0;
        c[s].h[0][1] = 2.0 * rough[s] - 1.0;
    }
    for (k = 0; k < 5; k++) {
        unsigned ni = width[k], no = width[k + 1];
        const double *W = p, *b = p + (size_t)ni * no;
        for (j = 0; j < no; j++) {
            const double *w = W + (size_t)j * ni;
            if (n == NSG) {
                const double *h0 = c[0].h[k], *h1 = c[1].h[k], *h2 = c[2].h[k], *h3 = c[3].h[k];
                double a0 = b[j], a1 = b[j], a2 = b[j], a3 = b[j];
                for (i = 0; i < ni; i++) {
                    a0 += w[i] * h0[i];
                    a1 += w[i] * h1[i];
                    a2 += w[i] * h2[i];
                    a3 += w[i] * h3[i];
                }
                c[0].z[k + 1][j] = a0;
                c[1].z[k + 1][j] = a1;
                c[2].z[k + 1][j] = a2;
                c[3].z[k + 1][j] = a3;
            } else {
                for (s = 0; s < n; s++) {
                    const double *h = c[s].h[k];
                    double acc = b[j];
                    for (i = 0; i < ni; i++)
                        acc += w[i] * h[i];
                    c[s].z[k + 1][j] = acc;
                }
            }
        }
        /* the activation in its own loop (vectorisable square roots and divisions); q = phi'(z)^(1/3) */
        for (s = 0; s < n; s++)
            for (j = 0; j < no; j++) {
                double z = c[s].z[k + 1][j], q = 1.0 / sqrt(1.0 + z * z);
                c[s].q[k + 1][j] = q;
                c[s].h[k + 1][j] = k < 4 ? z * q : z;
            }
        p += (size_t)ni * no + no;
    }
}

/* d_params += sum over the n states of d(raw outputs)^T g_raw[s] (n <= NSG; the weight gradient of the n
 * states is summed before it is added, in state order: one pass over d_params per group) */
static void net_backward(const unsigned *width, const double *p, const cache *c, const double (*g_raw)[7],
                         unsigned n, double *dp)
{
    double dz[NSG][MAXW], dh[NSG][MAXW];
    size_t off[5], o = 0;
    int k;
    unsigned i, j, s;
    for (k = 0; k < 5; k++) {
        off[k] = o;
        o += (size_t)width[k] * width[k + 1] + width[k + 1];
    }
    for (s = 0; s < n; s++)
        for (j = 0; j < width[5]; j++)
            dz[s][j] = g_raw[s][j];
    for (k = 4; k >= 0; k--) {
        unsigned ni = width[k], no = width[k + 1];
        const double *W = p + off[k];
        double *gW = dp + off[k], *gb = gW + (size_t)ni * no;
        for (s = 0; s < n; s++)
            for (i = 0; i < ni; i++)
                dh[s][i] = 0.0;
        for (j = 0; j < no; j++) {
            const double *w = W + (size_t)j * ni;
            double *gw = gW + (size_t)j * ni, sb = 0.0;
            for (s = 0; s < n; s++)
                sb += dz[s][j];
            gb[j] += sb;
            if (n == NSG) {
                const double d0 = dz[0][j], d1 = dz[1][j], d2 = dz[2][j], d3 = dz[3][j];
                const double *h0 = c[0].h[k], *h1 = c[1].h[k], *h2 = c[2].h[k], *h3 = c[3].h[k];
                for (i = 0; i < ni; i++) {
                    gw[i] += ((d0 * h0[i] + d1 * h1[i]) + (d2 * h2[i] + d3 * h3[i]));
                    dh[0][i] += w[i] * d0;
                    dh[1][i] += w[i] * d1;
                    dh[2][i] += w[i] * d2;
                    dh[3][i] += w[i] * d3;
                }
            } else {
                for (s = 0; s < n; s++) {
                    const double d = dz[s][j], *h = c[s].h[k];
                    for (i = 0; i < ni; i++) {
                        gw[i] += d * h[i];
                        dh[s][i] += w[i] * d;
                    }
                }
            }
        }
        if (k > 0)
            for (s = 0; s < n; s++)
                for (i = 0; i < ni; i++) {
                    double r = c[s].q[k][i];
                    dz[s][i] = dh[s][i] * r * r * r;
                }
    }
}

static double act_s(double x) { return 0.5 + 0.5 * x / sqrt(1.0 + x * x); }
static double act_ds(double x)
{
    double r = 1.0 / sqrt(1.0 + x * x);
    return 0.5 * r * r * r;
}
static double act_e(double x, double *d)
{
    double c = x < -200.0 ? -200.0 : (x > 60.0 ? 60.0 : x), t = 1.0 + c / 256.0, e = t;
    int k;
    for (k = 0; k < 8; k++)
        e *= e;
    *d = x == c ? e / t : 0.0;
    return e;
}
static double alpha_of(double r)
{
    double a = r * r;
    return a < 1e-4 ? 1e-4 : a;
}

/* mapped outputs (include/ltcir/mapper.h) and their Jacobian: jd[k] = d out_k / d o_k, plus the two
 * off-diagonal terms j[0] = d out3 / d o2 (m22 = m11 E(sin theta o3)) and j[1] = d out6 / d o5 */
static void map_outputs(const double *o, double theta, double rough, double out[7], double jd[7], double j[2])
{
    double a = alpha_of(rough), sn = sin(theta), ic = 1.0 / (cos(theta) + 0.05), d, d2;
    out[0] = theta + a * sn * o[0];
    jd[0] = a * sn;
    out[1] = 1.25 * act_s(o[1]);
    jd[1] = 1.25 * act_ds(o[1]);
    out[2] = a * act_e(o[2], &d2);
    jd[2] = a * d2;
    {
        double e = act_e(sn * o[3], &d);
        out[3] = out[2] * e;
        jd[3] = out[2] * d * sn;
        j[0] = jd[2] * e;
    }
    out[4] = rough * sn * o[4] * ic;
    jd[4] = rough * sn * ic;
    {
        double e = act_e(o[5], &d);
        out[5] = e / (1.0 + e);
        jd[5] = d / ((1.0 + e) * (1.0 + e));
    }
    {
        double e = act_e(o[6], &d), s6 = e / (1.0 + e);
        out[6] = out[5] * s6;
        jd[6] = out[5] * d / ((1.0 + e) * (1.0 + e));
        j[1] = jd[5] * s6;
    }
}

/* raw-output gradient from the mapped-output gradient gout (the transpose of map_outputs' Jacobian) */
static void raw_grad(const double gout[7], const double jd[7], const double j[2], double graw[7])
{
    int k;
    for (k = 0; k < 7; k++)
        graw[k] = gout[k] * jd[k];
    graw[2] += gout[3] * j[0];
    graw[5] += gout[6] * j[1];
}

void ltc__mlp_forward_d(const unsigned width[6], const double *params, double theta, double roughness,
                        double out[7], const double *g, double *d_params)
{
    cache c;
    double jd[7], jx[2], graw[1][7];
    net_forward(width, params, &theta, &roughness, 1, &c);
    map_outputs(c.h[5], theta, roughness, out, jd, jx);
    if (g && d_params) {
        raw_grad(g, jd, jx, graw[0]);
        net_backward(width, params, &c, (const double(*)[7])graw, 1, d_params);
    }
}

/* ---- sizing and allocation ---- */
typedef struct talloc {
    ltc_arena *arena; /* NULL: only count */
    size_t off;
    ltc_status st;
} talloc;

static void *take(talloc *t, size_t count, size_t size)
{
    void *p = NULL;
    if (!t->arena) {
        t->off += ltc_arena_cost(t->off, count * size, 0);
        return NULL;
    }
    if (t->st == LTC_OK)
        t->st = ltc_arena_alloc_array(t->arena, count, size, 0, &p);
    return p;
}

static unsigned grid_widths(const ltc__train_cfg *cfg, unsigned width[6])
{
    unsigned k, h = cfg->hidden < 1 ? 1 : (cfg->hidden > MAXW ? MAXW : cfg->hidden);
    width[0] = 2;
    for (k = 1; k < 5; k++)
        width[k] = h;
    width[5] = 7;
    return h;
}

static void layout(talloc *ta, ltc__trainer *t, const ltc__train_cfg *cfg, unsigned workers)
{
    unsigned width[6], ns = cfg->rows * cfg->cols, k, ntask;
    size_t np, ns2 = (size_t)ns * 2 * cfg->lobe_samples;
    grid_widths(cfg, width);
    np = param_count(width);
    ntask = (ns + GRAIN - 1) / GRAIN;
    if (t) {
        t->params = (double *)take(ta, np, sizeof(double));
        t->m1 = (double *)take(ta, np, sizeof(double));
        t->m2 = (double *)take(ta, np, sizeof(double));
        t->grad = (double *)take(ta, np, sizeof(double));
        t->grad_tasks = (double *)take(ta, (size_t)ntask * np, sizeof(double));
        t->loss_tasks = (double *)take(ta, ntask, sizeof(double));
        t->theta = (double *)take(ta, ns, sizeof(double));
        t->rough = (double *)take(ta, ns, sizeof(double));
        t->fa = (double *)take(ta, ns, sizeof(double));
        t->fb = (double *)take(ta, ns, sizeof(double));
        t->fit_err = (double *)take(ta, ns, sizeof(double));
        t->den = (double *)take(ta, ns, sizeof(double));
        t->lw = (double *)take(ta, ns, sizeof(double));
        t->fit = (ltc__lobe_d *)take(ta, ns, sizeof(ltc__lobe_d));
        t->gn = (double *)take(ta, (size_t)ns * 15, sizeof(double));
        t->dir = (double *)take(ta, ns2 * 3, sizeof(double));
        t->f = (double *)take(ta, ns2, sizeof(double));
        t->w = (double *)take(ta, ns2, sizeof(double));
        t->scratch = (ltc_arena *)take(ta, workers, sizeof(ltc_arena));
        for (k = 0; k < workers && ta->st == LTC_OK; k++) {
            if (ta->arena)
                ta->st = ltc_arena_split(ta->arena, ltc__metric_bytes(cfg->fit_samples) + 64, &t->scratch[k]);
        }
    } else {
        take(ta, np, sizeof(double));
        take(ta, np, sizeof(double));
        take(ta, np, sizeof(double));
        take(ta, np, sizeof(double));
        take(ta, (size_t)ntask * np, sizeof(double));
        take(ta, ntask, sizeof(double));
        for (k = 0; k < 2; k++)
            take(ta, ns, sizeof(double));
        for (k = 0; k < 5; k++)
            take(ta, ns, sizeof(double));
        take(ta, ns, sizeof(ltc__lobe_d));
        take(ta, (size_t)ns * 15, sizeof(double));
        take(ta, ns2 * 3, sizeof(double));
        take(ta, ns2, sizeof(double));
        take(ta, ns2, sizeof(double));
        take(ta, workers, sizeof(ltc_arena));
        for (k = 0; k < workers; k++)
            ta->off += ltc_arena_cost(ta->off, ltc__metric_bytes(cfg->fit_samples) + 64, 0);
    }
}

size_t ltc__train_bytes(const ltc__train_cfg *cfg, unsigned workers)
{
    talloc ta;
    ta.arena = NULL;
    ta.off = 0;
    ta.st = LTC_OK;
    take(&ta, 1, sizeof(ltc__trainer));
    layout(&ta, NULL, cfg, workers ? workers : 1);
    return ta.off;
}

ltc_status ltc__train_init(ltc__trainer **out, const ltc__train_cfg *cfg, unsigned workers, ltc_arena *arena)
{
    talloc ta;
    ltc__trainer *t;
    unsigned i, j, k;
    uint64_t s;
    double *p;
    if (!out || !cfg || !arena || cfg->rows < 2 || cfg->cols < 2 || cfg->lobe_samples < 1 ||
        cfg->fit_samples < 1)
        return LTC_ERR_INVALID_ARG;
    {
        unsigned w[LTC_MLP_LAYERS + 1] = {LTC_MLP_INPUTS, 0, 0, 0, 0, LTC_MLP_OUTPUTS};
        for (k = 1; k < LTC_MLP_LAYERS; k++)
            w[k] = cfg->hidden;
        if (!ltc_mlp_widths_valid(w))
            return LTC_ERR_INVALID_ARG;
    }
    if (workers < 1)
        workers = 1;
    ta.arena = arena;
    ta.off = 0;
    ta.st = LTC_OK;
    t = (ltc__trainer *)take(&ta, 1, sizeof(ltc__trainer));
    if (ta.st != LTC_OK)
        return ta.st;
    memset(t, 0, sizeof *t);
    layout(&ta, t, cfg, workers);
    if (ta.st != LTC_OK)
        return ta.st;
    t->cfg = *cfg;
    t->workers = workers;
    grid_widths(cfg, t->width);
    t->np = param_count(t->width);
    t->ns = cfg->rows * cfg->cols;
    t->n_tasks = (t->ns + GRAIN - 1) / GRAIN;
    t->adam_t = 0;
    for (i = 0; i < cfg->rows; i++) {
        double u = (double)i / (cfg->rows - 1), r = 0.02 + 0.98 * pow(u, 1.6);
        for (j = 0; j < cfg->cols; j++) {
            t->rough[i * cfg->cols + j] = r;
            t->theta[i * cfg->cols + j] = (double)LTC_MAPPER_THETA_MAX_D * j / (cfg->cols - 1);
        }
    }
    /* Xavier-uniform weights, zero biases, from the seed */
    s = cfg->seed * 0x9E3779B97F4A7C15ull + 7;
    p = t->params;
    for (k = 0; k < 5; k++) {
        unsigned ni = t->width[k], no = t->width[k + 1];
        double a = sqrt(6.0 / (ni + no));
        for (i = 0; i < ni * no; i++)
            *p++ = a * (2.0 * ltc__uniform(&s) - 1.0);
        for (i = 0; i < no; i++)
            *p++ = 0.0;
    }
    for (i = 0; i < t->np; i++)
        t->m1[i] = t->m2[i] = 0.0;
    *out = t;
    return LTC_OK;
}

/* ---- per-state fits ---- */
typedef struct fit_job {
    ltc__trainer *t;
    unsigned row0;
    ltc_status st;
} fit_job;

static void fit_task(void *arg, size_t task, unsigned worker)
{
    fit_job *j = (fit_job *)arg;
    ltc__trainer *t = j->t;
    unsigned row = j->row0 + (unsigned)task, c = t->cfg.cols, k;
    ltc_arena *a = &t->scratch[worker];
    ltc_status st;
    ltc_arena_reset(a);
    st = ltc__fit_row(t->rough[row * c], t->theta + row * c, c, t->cfg.fit_samples,
                      t->cfg.seed * 1000003ull + row * 997ull, t->cfg.fit_evals, NULL, t->fit + row * c,
                      t->fit_err + row * c, a);
    if (st != LTC_OK) {
        j->st = st;
        return;
    }
    /* the Gauss-Newton curvature of each state's error at its fit, on the fit's own sample set */
    for (k = 0; k < c; k++) {
        ltc__metric m;
        unsigned s = row * c + k;
        ltc_arena_reset(a);
        st = ltc__metric_init(&m, a, t->theta[s], t->rough[s], t->cfg.fit_samples,
                              t->cfg.seed * 1000003ull + row * 997ull + k);
        if (st != LTC_OK) {
            j->st = st;
            return;
        }
        ltc__metric_gn(&m, &t->fit[s], t->gn + (size_t)s * 15);
    }
}

ltc_status ltc__train_fit_rows(ltc__trainer *t, const ltc_port *port, unsigned row_begin, unsigned row_end)
{
    fit_job j;
    ltc_status st;
    if (row_end > t->cfg.rows)
        row_end = t->cfg.rows;
    if (row_begin >= row_end)
        return LTC_OK;
    j.t = t;
    j.row0 = row_begin;
    j.st = LTC_OK;
    st = ltc_port_run(port, row_end - row_begin, fit_task, &j);
    return st != LTC_OK ? st : j.st;
}

double ltc__train_fit_error(const ltc__trainer *t)
{
    double s = 0.0;
    unsigned i;
    for (i = 0; i < t->ns; i++)
        s += t->fit_err[i];
    return s / t->ns;
}

/* ---- samples and targets ---- */
static void prep_task(void *arg, size_t task, unsigned worker)
{
    ltc__trainer *t = (ltc__trainer *)arg;
    unsigned row = (unsigned)task, c = t->cfg.cols, j, n = t->cfg.lobe_samples, nx, ny, i, k;
    (void)worker;
    nx = (unsigned)sqrt((double)n);
    while (nx > 1 && n % nx)
        nx--;
    ny = n / nx;
    for (j = 0; j < c; j++) {
        unsigned st = row * c + j;
        double th = t->theta[st], r = t->rough[st], a = ltc_ggx_alpha_d(r), v[3];
        double *dir = t->dir + (size_t)st * 2 * n * 3, *f = t->f + (size_t)st * 2 * n, *w = t->w + (size_t)st * 2 * n;
        uint64_t s = t->cfg.seed * 0xD1B54A32D192ED03ull + st * 0x9E3779B97F4A7C15ull + 3;
        double A, B;
        v[0] = sin(th);
        v[1] = 0.0;
        v[2] = cos(th);
        /* GGX half: directions, f and the VNDF pdf (used with cfg.jitter = 0; with jitter they are redrawn
         * every epoch); LTC half: stratified cosine directions c0, mapped through the network's current M at
         * every epoch (with a per-epoch rotation about z), so the estimator follows the lobe being trained
         * and cannot be gamed by a lobe the samples miss */
        k = 0;
        for (i = 0; i < n; i++, k++) {
            double u1 = (i / ny + ltc__uniform(&s)) / nx, u2 = (i % ny + ltc__uniform(&s)) / ny, *l = dir + 3 * k;
            w[k] = ltc_ggx_sample_d(a, v, u1, u2, l);
            f[k] = ltc_ggx_lobe_d(a, v, l);
        }
        for (i = 0; i < n; i++, k++) {
            double u1 = (i / ny + ltc__uniform(&s)) / nx, u2 = (i % ny + ltc__uniform(&s)) / ny, *l = dir + 3 * k;
            double rr = sqrt(u1), ph = 2.0 * LTC__PI_D * u2;
            l[0] = rr * cos(ph);
            l[1] = rr * sin(ph);
            l[2] = sqrt(1.0 - u1);
            f[k] = 0.0;
            w[k] = 0.0;
        }
        ltc_ggx_albedo_d(a, cos(th), 32, &A, &B);
        t->fa[st] = A;
        t->fb[st] = B;
    }
}

ltc_status ltc__train_prepare(ltc__trainer *t, const ltc_port *port)
{
    double sum = 0.0;
    unsigned i;
    /* with lw_offset > 0 each state's lobe error is weighted by 1 / (its own per-state limit + lw_offset),
     * normalised to mean 1, so that low-roughness states (limit ~0.2 %) count more; the default (0) weighs all
     * states the same */
    for (i = 0; i < t->ns; i++) {
        t->lw[i] = t->cfg.lw_offset > 0.0 ? 1.0 / (t->fit_err[i] + t->cfg.lw_offset) : 1.0;
        sum += t->lw[i];
    }
    for (i = 0; i < t->ns; i++)
        t->lw[i] *= t->ns / sum;
    return ltc_port_run(port, t->cfg.rows, prep_task, t);
}

/* the state of slot st drawn uniformly in its cell of the (roughness parameter, theta) grid, clamped to the
 * grid's range (the rows are r = 0.02 + 0.98 u^1.6 at u = i / (rows - 1), the columns theta uniform) */
static void jitter_state(const ltc__trainer *t, unsigned st, uint64_t *rs, double *theta, double *rough)
{
    unsigned i = st / t->cfg.cols, j = st % t->cfg.cols;
    double u = ((double)i + ltc__uniform(rs) - 0.5) / (t->cfg.rows - 1);
    double th = LTC_MAPPER_THETA_MAX_D * ((double)j + ltc__uniform(rs) - 0.5) / (t->cfg.cols - 1);
    u = u < 0.0 ? 0.0 : (u > 1.0 ? 1.0 : u);
    *rough = 0.02 + 0.98 * pow(u, 1.6);
    *theta = th < 0.0 ? 0.0 : (th > LTC_MAPPER_THETA_MAX_D ? LTC_MAPPER_THETA_MAX_D : th);
}

/* ---- loss and gradient ---- */
/* entry (i, j) of a symmetric 5 x 5 matrix stored as its upper triangle, row by row (ltc__metric_gn) */
static double gn_at(const double *G, unsigned i, unsigned j)
{
    unsigned a = i < j ? i : j, b = i < j ? j : i;
    return G[a * 5 - a * (a - 1) / 2 + (b - a)];
}

typedef struct grad_job {
    ltc__trainer *t;
    int phase;
    unsigned nb, batch; /* the states batch, batch + nb, batch + 2 nb, ... (nb = 1: all) */
} grad_job;

static void grad_task(void *arg, size_t task, unsigned worker)
{
    grad_job *gj = (grad_job *)arg;
    ltc__trainer *t = gj->t;
    double *g = t->grad_tasks + task * t->np, loss = 0.0;
    size_t b, e, m0, st, i;
    unsigned n2 = 2 * t->cfg.lobe_samples;
    (void)worker;
    for (i = 0; i < t->np; i++)
        g[i] = 0.0;
    ltc_partition_range((t->ns - gj->batch + gj->nb - 1) / gj->nb, GRAIN, task, &b, &e);
    for (m0 = b; m0 < e; m0 += NSG) {
        cache cs[NSG];
        double gr[NSG][7];
        double ths[NSG], ros[NSG];
        uint64_t rss[NSG];
        unsigned sq, nq = (unsigned)(e - m0 < NSG ? e - m0 : NSG);
        for (sq = 0; sq < nq; sq++) {
            st = (m0 + sq) * gj->nb + gj->batch;
            ths[sq] = t->theta[st];
            ros[sq] = t->rough[st];
            rss[sq] = 0;
            if (gj->phase == 1 && t->cfg.jitter) {
                /* a fresh state in this slot's cell (and below, fresh stratified VNDF directions) every epoch: the
                 * network sees the continuum of states, and no fixed sample set to fit */
                rss[sq] = (t->cfg.seed + 1) * 0xA24BAED4963EE407ull + t->epoch * 0x9FB21C651E98DF25ull +
                          st * 0xD6E8FEB86659FD93ull;
                jitter_state(t, (unsigned)st, &rss[sq], &ths[sq], &ros[sq]);
            }
        }
        net_forward(t->width, t->params, ths, ros, nq, cs);
        for (sq = 0; sq < nq; sq++) {
            cache *cp = &cs[sq];
            double *graw = gr[sq], out[7], jd[7], jx[2], gout[7];
            st = (m0 + sq) * gj->nb + gj->batch;
            if (gj->phase == 0) {
                /* distillation: the Gauss-Newton model of each state's lobe error around its fitted lobe,
                 * e ~ sqrt(e*^2 + d^T G d) (quadratic near the fit, linear far from it), plus the Fresnel terms */
                const ltc__lobe_d *p = &t->fit[st];
                const double *G = t->gn + st * 15;
                double d[5], Gd[5], q = 0.0, e0 = t->fit_err[st], L, wf = t->cfg.fresnel_weight, lw = t->lw[st];
                double dA, dB;
                unsigned a, a2;
                double sc = (double)gj->nb / t->ns;
                map_outputs(cp->h[5], t->theta[st], t->rough[st], out, jd, jx);
                d[0] = out[0] - p->theta_t;
                d[1] = out[1] - p->amp;
                d[2] = out[2] - p->m11;
                d[3] = out[3] - p->m22;
                d[4] = out[4] - p->m31;
                for (a = 0; a < 5; a++) {
                    Gd[a] = 0.0;
                    for (a2 = 0; a2 < 5; a2++)
                        Gd[a] += gn_at(G, a, a2) * d[a2];
                    q += d[a] * Gd[a];
                }
                L = sqrt(e0 * e0 + (q > 0.0 ? q : 0.0));
                L = L > 1e-12 ? L : 1e-12;
                dA = out[5] - t->fa[st];
                dB = out[6] - t->fb[st];
                loss += sc * (lw * L + wf * (dA * dA + dB * dB));
                for (a = 0; a < 5; a++)
                    gout[a] = sc * lw * Gd[a] / L;
                gout[5] = sc * 2.0 * wf * dA;
                gout[6] = sc * 2.0 * wf * dB;
                raw_grad(gout, jd, jx, graw);
            } else {
                double ct, sn, m11, m22, m31, amp, s2 = 0.0, ga = 0.0, gt = 0.0, g11 = 0.0, g22 = 0.0, g31 = 0.0, err;
                double th = ths[sq], ro = ros[sq], fa = t->fa[st], fb = t->fb[st];
                const double *dir = t->dir + st * n2 * 3, *f = t->f + st * n2, *w = t->w + st * n2;
                unsigned q, nh = n2 / 2, nx = 1, ny;
                uint64_t rs = rss[sq];
                if (t->cfg.jitter) {
                    nx = (unsigned)sqrt((double)nh);
                    while (nx > 1 && nh % nx)
                        nx--;
                    fa = fb = 0.0;
                }
                ny = nh / nx;
                map_outputs(cp->h[5], th, ro, out, jd, jx);
                ct = cos(out[0]);
                sn = sin(out[0]);
                amp = out[1];
                m11 = out[2];
                m22 = out[3];
                m31 = out[4];
                {
                    double va[3], al = ltc_ggx_alpha_d(ro), M[9], det = 1.0 / (m11 * m22), den = 0.0, lv;
                    double phi = 2.0 * LTC__PI_D * fmod(0.6180339887498949 * (t->epoch + 1) + 0.7548776662466927 * st, 1.0);
                    double cr = cos(phi), sr = sin(phi);
                    va[0] = sin(th);
                    va[1] = 0.0;
                    va[2] = cos(th);
                    lv = ltc_ggx_lambda_d(al, va[2]);
                    M[0] = ct * m11 - sn * m31; M[1] = 0.0; M[2] = -sn;
                    M[3] = 0.0; M[4] = m22; M[5] = 0.0;
                    M[6] = sn * m11 + ct * m31; M[7] = 0.0; M[8] = ct;
                    for (q = 0; q < n2; q++) {
                        double wv[3], fq, pg, wq;
                        double rx, ry, rz, ux, uy, uz, qq, D, r;
                        if (q < nh && t->cfg.jitter) {
                            double u1 = (q / ny + ltc__uniform(&rs)) / nx, u2 = (q % ny + ltc__uniform(&rs)) / ny;
                            pg = ltc_ggx_sample_d(al, va, u1, u2, wv);
                            fq = 0.0;
                            if (wv[2] > 0.0 && pg > 0.0) {
                                /* f / pdf = G2 / G1(v); the same samples estimate the two Fresnel terms */
                                double ratio = (1.0 + lv) / (1.0 + lv + ltc_ggx_lambda_d(al, wv[2]));
                                double vh = sqrt(0.5 * (1.0 + va[0] * wv[0] + va[2] * wv[2])), x5 = 1.0 - vh;
                                x5 = x5 > 0.0 ? x5 : 0.0;
                                x5 = x5 * x5 * x5 * x5 * x5;
                                fq = pg * ratio;
                                fa += ratio / nh;
                                fb += ratio * x5 / nh;
                            }
                        } else if (q < nh) {
                            wv[0] = dir[3 * q];
                            wv[1] = dir[3 * q + 1];
                            wv[2] = dir[3 * q + 2];
                            fq = f[q];
                            pg = w[q];
                        } else {
                            const double *c0 = dir + 3 * q;
                            double cx = cr * c0[0] - sr * c0[1], cy = sr * c0[0] + cr * c0[1], cz = c0[2], len;
                            wv[0] = M[0] * cx + M[2] * cz;
                            wv[1] = M[4] * cy;
                            wv[2] = M[6] * cx + M[8] * cz;
                            len = sqrt(wv[0] * wv[0] + wv[1] * wv[1] + wv[2] * wv[2]);
                            wv[0] /= len;
                            wv[1] /= len;
                            wv[2] /= len;
                            ltc__ggx_lobe_pdf_d(al, va, lv, wv, &fq, &pg);
                        }
                        rx = ct * wv[0] + sn * wv[2];
                        ry = wv[1];
                        rz = -sn * wv[0] + ct * wv[2];
                        ux = rx / m11;
                        uy = ry / m22;
                        uz = rz - m31 * ux;
                        qq = ux * ux + uy * uy + uz * uz;
                        D = (uz > 0.0 && qq > 0.0) ? det * uz / (LTC__PI_D * qq * qq) : 0.0;
                        wq = 0.5 * (pg + D);
                        if (!(wq > 0.0))
                            continue;
                        wq = 1.0 / wq;
                        den += wq * fq * fq;
                        r = amp * D - fq;
                        s2 += wq * r * r;
                        if (D > 0.0) {
                            double kq = 4.0 / qq, cw = 2.0 * wq * r, dux, duz, gD;
                            ga += cw * D;
                            gD = cw * amp * D;
                            dux = rz / m11;
                            duz = -rx - m31 * dux;
                            gt += gD * (duz / uz - kq * (ux * dux + uz * duz));
                            dux = -ux / m11;
                            duz = m31 * ux / m11;
                            g11 += gD * (duz / uz - 1.0 / m11 - kq * (ux * dux + uz * duz));
                            g22 += gD * (-1.0 / m22 + kq * uy * uy / m22);
                            g31 += gD * (-ux / uz + kq * uz * ux);
                        }
                    }
                    t->den[st] = den > 0.0 ? den : 1e-300;
                }
                err = sqrt(s2 / t->den[st]);
                {
                    double lw = t->lw[st], wf = t->cfg.fresnel_weight;
                    double nsb = (double)t->ns / gj->nb; /* states in this step */
                    double sc = lw / (nsb * 2.0 * (err > 1e-12 ? err : 1e-12) * t->den[st]);
                    double dA = out[5] - fa, dB = out[6] - fb;
                    loss += (lw * err + wf * (dA * dA + dB * dB)) / nsb;
                    gout[0] = gt * sc;
                    gout[1] = ga * sc;
                    gout[2] = g11 * sc;
                    gout[3] = g22 * sc;
                    gout[4] = g31 * sc;
                    gout[5] = 2.0 * wf * dA / nsb;
                    gout[6] = 2.0 * wf * dB / nsb;
                }
                raw_grad(gout, jd, jx, graw);
            }
        }
        net_backward(t->width, t->params, cs, (const double(*)[7])gr, nq, g);
    }
    t->loss_tasks[task] = loss;
}

static double compute(ltc__trainer *t, const ltc_port *port, int phase, int all)
{
    grad_job gj;
    double loss = 0.0;
    size_t i, k;
    size_t n_tasks;
    gj.t = t;
    gj.phase = phase;
    /* steps use mini-batch epoch % batches (the states congruent to it): fewer, cheaper steps */
    gj.nb = all ? 1 : (phase == 0 ? t->cfg.batches : t->cfg.lobe_batches);
    gj.nb = gj.nb > 1 ? gj.nb : 1;
    gj.batch = t->epoch % gj.nb;
    n_tasks = ((t->ns - gj.batch + gj.nb - 1) / gj.nb + GRAIN - 1) / GRAIN;
    ltc_port_run(port, n_tasks, grad_task, &gj);
    for (i = 0; i < t->np; i++)
        t->grad[i] = 0.0;
    for (k = 0; k < n_tasks; k++) { /* fixed reduction order */
        const double *g = t->grad_tasks + k * t->np;
        for (i = 0; i < t->np; i++)
            t->grad[i] += g[i];
        loss += t->loss_tasks[k];
    }
    return loss;
}

double ltc__train_loss(ltc__trainer *t, const ltc_port *port, int phase)
{
    return compute(t, port, phase, 1);
}

double ltc__train_step(ltc__trainer *t, const ltc_port *port, int phase, double lr)
{
    double loss = compute(t, port, phase, 0), b1 = 0.9, b2 = 0.999, c1, c2;
    size_t i;
    t->epoch++;
    if (phase != t->last_phase) { /* fresh Adam moments for a new objective */
        for (i = 0; i < t->np; i++)
            t->m1[i] = t->m2[i] = 0.0;
        t->adam_t = 0;
        t->last_phase = phase;
    }
    t->adam_t++;
    c1 = 1.0 - pow(b1, (double)t->adam_t);
    c2 = 1.0 - pow(b2, (double)t->adam_t);
    for (i = 0; i < t->np; i++) {
        double g = t->grad[i];
        t->m1[i] = b1 * t->m1[i] + (1.0 - b1) * g;
        t->m2[i] = b2 * t->m2[i] + (1.0 - b2) * g * g;
        t->params[i] -= lr * (t->m1[i] / c1) / (sqrt(t->m2[i] / c2) + 1e-10);
    }
    return loss;
}

size_t ltc__train_param_count(const ltc__trainer *t) { return t->np; }
void ltc__train_widths(const ltc__trainer *t, unsigned width[6])
{
    unsigned k;
    for (k = 0; k < 6; k++)
        width[k] = t->width[k];
}
const double *ltc__train_params(const ltc__trainer *t) { return t->params; }
double *ltc__train_params_mut(ltc__trainer *t) { return t->params; }
