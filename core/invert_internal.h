/* core/invert_internal.h -- internal: what the inversion's source files (core/invert_*.c) share. Not
 * installed. */
#ifndef LTC_CORE_INVERT_INTERNAL_H
#define LTC_CORE_INVERT_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "ltcir/invert.h"

#define POINT_GRAIN 64u   /* points per task of the passes over points */
#define ADAM_BETA1 0.9
#define ADAM_BETA2 0.999
#define ADAM_EPS 1e-8
#define LIGHT_SWEEPS 300u /* coordinate-descent sweeps of a light step */

static inline int ltc__invert_finite_rgb(const float *p)
{
    return p[0] - p[0] == 0.0f && p[1] - p[1] == 0.0f && p[2] - p[2] == 0.0f;
}

static inline float ltc__invert_clampf(float x, float lo, float hi) { return x < lo ? lo : x > hi ? hi : x; }

/* ---- checks and the plan (invert_plan.c) ---- */

/* err's message prefixed with "invert: <what> <index>: " (index ~0u: none) */
ltc_status ltc__invert_prefix_error(ltc_error *err, ltc_status st, const char *what, unsigned index, const char *fallback);
ltc_status ltc__invert_check_views(const ltc_invert_view *views, uint32_t n, ltc_error *err);
/* the light's geometry alone: as ltc_light_validate with the radiance ignored */
ltc_status ltc__invert_check_light(const ltc_light *light, ltc_error *err);
/* which pixels of a G-buffer hold an object point (coverage > 0): flag[pixel] nonzero */
void ltc__invert_mark_points(const ltc_gbuffer *gb, uint8_t *flag);
/* the material's domain, its values per channel and the vertex domain's room for smoothness pairs */
ltc_status ltc__invert_resolve_domain(const ltc_invert_config *cfg, const ltc_mesh *mesh, ltc_invert_plan *plan,
                                      ltc_error *err);

/* ---- memory layout (invert_plan.c) ---- */

/* the persistent arrays in allocation order; `inv` NULL: sizes only */
typedef struct ltc__invert_slot {
    void **ptr;
    size_t count, size;
} ltc__invert_slot;

#define LTC__INVERT_MAX_SLOTS 64
int ltc__invert_layout(ltc_invert *inv, const ltc_invert_plan *plan, const ltc_invert_config *cfg, ltc__invert_slot *s);
/* one worker's scratch in a pass: the four integral arrays of one lobe against every light triangle */
size_t ltc__invert_worker_scratch_bytes(uint32_t triangles);
/* the object rows of a light step */
uint32_t ltc__invert_light_rows(const ltc_invert_plan *plan, const ltc_invert_config *cfg);
/* scratch of the phases (each resets the scratch arena) */
size_t ltc__invert_scratch_bytes(const ltc_invert_plan *plan, const ltc_invert_config *cfg, unsigned workers);

/* ---- passes over the points (invert_points.c) ---- */

typedef struct ltc__invert_pass_job {
    ltc_invert *inv;
    ltc_arena *scratch;       /* one per worker */
    ltc_status *status;       /* one per task */
    size_t count;             /* items */
    /* light step rows */
    const uint32_t *row_point;
    float *rows;              /* 2 x V per row: diffuse then specular */
    float *row_coef;          /* 7 per row: weight, alpha[3], beta[3] */
} ltc__invert_pass_job;

/* carve the pass's worker scratches and task statuses from inv->scratch */
ltc_status ltc__invert_pass_setup(ltc_invert *inv, ltc__invert_pass_job *job, ltc_error *err);
ltc_status ltc__invert_pass_run(ltc_invert *inv, ltc__invert_pass_job *job, size_t count, ltc_task_fn fn, ltc_error *err);
/* the roughness trust region's half-width at the current outer iteration */
float ltc__invert_trust_delta(const ltc_invert *inv);
/* the material of point p (its footprint over the texels) */
void ltc__invert_point_material(const ltc_invert *inv, size_t p, float base[3], float *r, float *m);
/* the light step's rows of the drawn points (a task of a pass) */
void ltc__invert_row_task(void *arg, size_t task, unsigned worker);
/* the tables of the current light and trust region */
ltc_status ltc__invert_tables(ltc_invert *inv, ltc_error *err);

/* ---- the light step (invert_light.c) ---- */

ltc_status ltc__invert_light_step(ltc_invert *inv, ltc_error *err);
/* rebuild the soup's coefficients from the light's radiance and the background of the partial points */
ltc_status ltc__invert_light_changed(ltc_invert *inv, ltc_error *err);

#endif
