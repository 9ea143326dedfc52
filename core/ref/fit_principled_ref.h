/* core/ref/fit_principled_ref.h -- internal: the LTC lobes of Blender's Principled BSDF v1 (ltcir/brdf.h) in
 * double: its Burley diffuse lobe fitted by an LTC per state with the lobe metric of docs/conventions.md (the
 * mapper's metric, for any target lobe), and the Fresnel magnitudes of its specular lobe (separable Smith, the
 * normalised dielectric Fresnel). What `ltcir fit-principled` tabulates into core/data/ltc_principled_data.c
 * and reports. Compiled with LTC_CORE_DOUBLE; not installed. */
#ifndef LTC_CORE_REF_FIT_PRINCIPLED_REF_H
#define LTC_CORE_REF_FIT_PRINCIPLED_REF_H

#include <stddef.h>
#include <stdint.h>

#include "ltcir/arena.h"
#include "ltcir/status.h"
#include "mapper_ref.h"

/* A target lobe f(l) (the BRDF times the cosine, 0 below the surface) with a sampling strategy for it: sample
 * maps (u1, u2) to a direction and returns its density (per solid angle, over the sphere); eval gives f and that
 * density at any direction. */
typedef struct ltc__target {
    const void *self;
    double (*sample)(const void *self, double u1, double u2, double l[3]);
    void (*eval)(const void *self, const double l[3], double *f, double *pdf);
} ltc__target;

/* The targets of one state: v = (sin theta, 0, cos theta), roughness r. */
typedef struct ltc__principled_state {
    double theta, roughness, alpha, v[3];
} ltc__principled_state;
void ltc__principled_state_init(ltc__principled_state *s, double theta, double roughness);
/* Principled's Burley diffuse lobe per unit (1 - m) base colour (cosine sampling). */
ltc__target ltc__principled_diffuse_target(const ltc__principled_state *s);
/* Principled's specular lobe without Fresnel, D G1(v) G1(l) / (4 cos v) (visible-normal sampling). */
ltc__target ltc__principled_specular_target(const ltc__principled_state *s);

/* The lobe metric of docs/conventions.md against a target: n target samples (stored) and n cosine samples
 * mapped through each candidate's M, stratified on an nx x ny grid with a jitter from `seed`, weights
 * 1 / (0.5 pdf_target + 0.5 D). */
typedef struct ltc__target_metric {
    ltc__target target;
    unsigned n;
    double *tl, *tf, *tp; /* target samples: direction (3n), f, pdf */
    double *c0;           /* cosine samples (3n) */
} ltc__target_metric;
size_t ltc__target_metric_bytes(unsigned n);
ltc_status ltc__target_metric_init(ltc__target_metric *m, ltc_arena *arena, ltc__target target, unsigned n,
                                   uint64_t seed);
/* The relative L2 error e of amp D against the target; fit_amp: amp L2-optimal (written to *amp_out), else
 * p->amp. */
double ltc__target_metric_eval(const ltc__target_metric *m, const ltc__lobe_d *p, int fit_amp, double *amp_out);
/* Nelder-Mead over (theta_t, ln m11, ln m22, m31) from *p, the amplitude L2-optimal: the best lobe in *p (its
 * amp the optimal scale), its error returned. */
double ltc__target_fit(const ltc__target_metric *m, ltc__lobe_d *p, unsigned max_evals);

/* The integral of the target over the sphere with n x n stratified (cell-midpoint) samples of its strategy. */
double ltc__target_albedo(const ltc__target *t, unsigned n);
/* Principled's specular energy terms at a state: fresnel_a = integral of D G1 G1 / (4 cos v) (its albedo),
 * fresnel_b = integral of it times F_H(v.h) = (F_d(v.h) - 0.04) / 0.96, so that F0 fresnel_a + (1 - F0)
 * fresnel_b is the lobe's energy with Principled's Fresnel; n x n stratified visible-normal samples. */
void ltc__principled_fresnel(const ltc__principled_state *s, unsigned n, double *fresnel_a, double *fresnel_b);

/* One cell of the table: the diffuse lobe fitted (from *lobe, updated: the previous cell's fit as a warm start),
 * its error, the diffuse albedo and the specular Fresnel terms. scratch: ltc__target_metric_bytes(n). */
ltc_status ltc__principled_cell(double theta, double roughness, unsigned n, uint64_t seed, unsigned max_evals,
                                ltc__lobe_d *lobe, double *err, double *diffuse_albedo, double *fresnel_a,
                                double *fresnel_b, ltc_arena *scratch);

#endif
