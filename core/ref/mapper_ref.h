/* core/ref/mapper_ref.h -- internal: the double-precision side of the LTC mapper: the LTC lobe in
 * double with its parameter gradient, the lobe metric (docs/conventions.md), the Nelder-Mead per-state fit, and the
 * MLP trainer. Used by tests, ltcir fit-lut / fit-mapper / mapper-report and the benchmarks; compiled only
 * with LTC_CORE_DOUBLE. Not installed. */
#ifndef LTC_CORE_REF_MAPPER_REF_H
#define LTC_CORE_REF_MAPPER_REF_H

#include <stddef.h>
#include <stdint.h>

#include "ltcir/arena.h"
#include "ltcir/port.h"
#include "ltcir/status.h"

/* The mapper's lobe parameters (docs/conventions.md, include/ltcir/ltc.h): M = R(theta_t) S,
 * R(t) = [[cos t,0,-sin t],[0,1,0],[sin t,0,cos t]], S = [[m11,0,0],[0,m22,0],[m31,0,1]], lobe = amp * D. */
typedef struct ltc__lobe_d {
    double theta_t, amp, m11, m22, m31;
} ltc__lobe_d;

/* M and M^-1 row-major; returns |det M^-1| = 1 / |m11 m22|. */
double ltc__lobe_matrix_d(const ltc__lobe_d *p, double m[9], double minv[9]);
/* ltc_ggx_lobe_d and ltc_ggx_pdf_d of one direction in one pass, bit for bit the values of the two calls
 * (the same operations in the same order); lv = ltc_ggx_lambda_d(alpha, v[2]). */
void ltc__ggx_lobe_pdf_d(double alpha, const double v[3], double lv, const double l[3], double *f, double *pdf);
/* D(w) for unit w (no amplitude). */
double ltc__lobe_D_d(const double minv[9], double det_minv, const double w[3]);
/* D(w) and its gradient with respect to (theta_t, m11, m22, m31) in g[4] (m11, m22 > 0). */
double ltc__lobe_D_grad_d(const ltc__lobe_d *p, const double w[3], double g[4]);

/* The lobe metric at one state (theta, roughness): n GGX-VNDF samples (stored, they do not depend on
 * the LTC) and n cosine samples (mapped through each candidate's M), stratified on an nx x ny grid
 * (nx*ny = n, nx the largest divisor of n not above sqrt(n)) with a jitter from `seed`; weights are
 * 1 / (0.5 pdf_ggx + 0.5 D_ltc). */
typedef struct ltc__metric {
    double theta, roughness, alpha, v[3], lv; /* lv = ltc_ggx_lambda_d(alpha, v[2]) */
    unsigned n;
    int objective;        /* what the fits minimise: LTC__OBJ_L2 (init's default) or LTC__OBJ_L1 */
    double albedo;        /* int of the target (ltc_ggx_albedo_d, 64^2 samples): the amplitude of the L1 objective */
    int target;           /* the lobe fitted: LTC__TARGET_F (f, init's default) or LTC__TARGET_FB (f (1 - v.h)^5) */
    double *gl, *gf, *gp; /* GGX samples: direction (3n), f, pdf */
    double *c0;           /* cosine samples (3n) */
} ltc__metric;

size_t ltc__metric_bytes(unsigned n);
ltc_status ltc__metric_init(ltc__metric *m, ltc_arena *arena, double theta, double roughness, unsigned n,
                            uint64_t seed);
/* e = sqrt(sum (a D - f)^2 / q / sum f^2 / q). With fit_amp, a is the L2-optimal amplitude for this sample
 * set (written to *amp_out when not NULL); otherwise a = p->amp. */
double ltc__metric_eval(const ltc__metric *m, const ltc__lobe_d *p, int fit_amp, double *amp_out);

enum { LTC__OBJ_L2 = 0, LTC__OBJ_L1 = 1 };
enum { LTC__TARGET_F = 0, LTC__TARGET_FB = 1 };
/* Switch the target lobe (recomputes the stored f of the GGX samples and the albedo); the error measures and
 * ltc__fit_state then compare against it. */
void ltc__metric_set_target(ltc__metric *m, int target);
/* The L1 objective: int |albedo D - f| / int f on the sample set (the lobe D normalised to 1 carrying the
 * state's albedo, as shading uses it). ltc__fit_state minimises it when m->objective = LTC__OBJ_L1. */
double ltc__metric_l1(const ltc__metric *m, const ltc__lobe_d *p);

/* Gauss-Newton curvature of e^2 at p, directions and mixture weights frozen at p: G = sum w J J^T / sum w f^2
 * with J = d(amp D - f)/d(theta_t, amp, m11, m22, m31), upper triangle row by row (15 values, index
 * i*5 - i*(i-1)/2 + j - i for i <= j); so e(p + d)^2 ~ e(p)^2 + 2 g.d + d^T G d. Returns e(p). */
double ltc__metric_gn(const ltc__metric *m, const ltc__lobe_d *p, double G[15]);

/* Nelder-Mead over (theta_t, ln m11, ln m22, m31) from *p, amplitude in closed form; up to max_evals
 * evaluations in two restarts. Writes the best lobe to *p and returns its error. */
double ltc__fit_state(const ltc__metric *m, ltc__lobe_d *p, unsigned max_evals);

/* Fit states (theta[k], roughness) for ascending theta[0..count), each started from the previous fit (the
 * first from theta_t = theta, m11 = m22 = alpha, m31 = 0, and from *init when not NULL, keeping the
 * better), with n samples per half. err[k] gets the fit's error on its own sample set. scratch needs
 * ltc__metric_bytes(n). Deterministic. */
ltc_status ltc__fit_row(double roughness, const double *theta, unsigned count, unsigned n, uint64_t seed,
                        unsigned max_evals, const ltc__lobe_d *init, ltc__lobe_d *out, double *err,
                        ltc_arena *scratch);

/* splitmix64 step (deterministic jitter) */
uint64_t ltc__splitmix(uint64_t *s);
double ltc__uniform(uint64_t *s);


/* ---- the MLP trainer (core/ref/train_ref.c) ---- */
#define LTC_MAPPER_THETA_MAX_D 1.5620696805349117 /* 89.5 degrees, LTC_MAPPER_THETA_MAX */
typedef struct ltc__train_cfg {
    uint64_t seed;          /* weight initialisation and sample jitter */
    unsigned hidden;        /* width of the four hidden layers, in [1, LTC_MLP_MAX_WIDTH] */
    unsigned rows, cols;    /* training states: rows roughness values x cols incidence angles */
    unsigned fit_samples;   /* samples per half of the per-state Nelder-Mead fits (the distillation targets) */
    unsigned fit_evals;     /* Nelder-Mead evaluations per state */
    unsigned lobe_samples;  /* samples per half and state of the lobe loss */
    double lr;              /* Adam step size of the distillation (the tool decays it; the lobe loss has its own) */
    double fresnel_weight;  /* weight of the squared Fresnel-term error in the lobe loss */
    unsigned batches;       /* distillation (phase 0): mini-batches per pass over the states (1 = full batch) */
    unsigned lobe_batches;  /* the same for the lobe loss (phase 1) */
    int jitter;             /* lobe loss: 1 = a fresh state in each grid cell and fresh VNDF samples every epoch;
                             * 0 = the grid states and one fixed VNDF sample set */
    double lw_offset;       /* > 0: state weights 1 / (per-state limit + lw_offset), normalised to mean 1; 0: all 1 */
} ltc__train_cfg;

void ltc__train_cfg_default(ltc__train_cfg *cfg);

typedef struct ltc__trainer ltc__trainer;

/* Arena bytes for a trainer using `workers` workers. */
size_t ltc__train_bytes(const ltc__train_cfg *cfg, unsigned workers);
ltc_status ltc__train_init(ltc__trainer **out, const ltc__train_cfg *cfg, unsigned workers, ltc_arena *arena);
/* Per-state fits of rows [row_begin, row_end) and their Gauss-Newton curvatures, one port task per row (call
 * in chunks for progress). */
ltc_status ltc__train_fit_rows(ltc__trainer *t, const ltc_port *port, unsigned row_begin, unsigned row_end);
/* After all rows: state weights, the fixed lobe-loss samples (cfg.jitter = 0) and the Fresnel targets. */
ltc_status ltc__train_prepare(ltc__trainer *t, const ltc_port *port);
/* One Adam step. phase 0, distillation: mini-batch `epoch % batches` of the grid states (those congruent to
 * it), loss = mean over states of sqrt(e*^2 + d^T G d) (e* the state's fit error, G its Gauss-Newton
 * curvature, d the network's (theta_t, amplitude, m11, m22, m31) minus the fit) + fresnel_weight * squared
 * Fresnel error; phase 1, mini-batch `epoch % lobe_batches` (default: all states): the lobe loss (mean over
 * states of the relative L2 lobe error e + fresnel_weight * squared Fresnel error; with cfg.jitter, states and
 * VNDF samples drawn afresh each epoch). Returns the loss before the step (of the step's mini-batch). */
double ltc__train_step(ltc__trainer *t, const ltc_port *port, int phase, double lr);
/* Loss without a step, over all states. */
double ltc__train_loss(ltc__trainer *t, const ltc_port *port, int phase);
/* Mean per-state fit error (the training grid's own limit) */
double ltc__train_fit_error(const ltc__trainer *t);
/* The network: widths (6) and parameters in file order (layer by layer, W row-major then b). */
size_t ltc__train_param_count(const ltc__trainer *t);
void ltc__train_widths(const ltc__trainer *t, unsigned width[6]);
const double *ltc__train_params(const ltc__trainer *t);
double *ltc__train_params_mut(ltc__trainer *t);

/* Double forward of a network in file layout (for tests): the 7 mapper outputs; with d_params non-NULL,
 * also the backward pass: d_params += J^T g for the output gradient g[7]. */
void ltc__mlp_forward_d(const unsigned width[6], const double *params, double theta, double roughness,
                        double out[7], const double *g, double *d_params);

#endif
