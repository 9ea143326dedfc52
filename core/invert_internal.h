/* core/invert_internal.h -- internal: what the inversion's source files (core/invert_*.c) share. Not
 * installed. */
#ifndef LTC_CORE_INVERT_INTERNAL_H
#define LTC_CORE_INVERT_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "ltcir/invert.h"
#include "ltcir/light.h"
#include "ltcir/scene.h"

#define POINT_GRAIN 64u   /* points per task of the passes over points */
#define ADAM_BETA1 0.9
#define ADAM_BETA2 0.999
#define ADAM_EPS 1e-8
#define LIGHT_SWEEPS 300u /* coordinate-descent sweeps of a light step */

/* The solver's state and its precomputed data (all in the arena of ltc_invert_init; public as an opaque type). */
struct ltc_invert {
    ltc_invert_config cfg;
    ltc_invert_plan plan;
    const ltc_scene *scene;
    const ltc_mapper *mapper;
    ltc_simd_backend backend;
    const ltc_port *port;
    ltc_light *light;            /* the caller's light: its radiance is the unknown, updated in place */
    ltc_light_mesh soup;         /* the light as the kernels see it */
    ltc_light_locator locator;
    float *basis;                /* 12 floats per light triangle: ltc_light_gradation_basis */
    uint32_t edge_count;
    uint32_t *edges;             /* 2 vertex indices per light edge */
    /* object points */
    float *normal[3], *view[3];
    float *coverage, *target[3], *weight, *background[3];
    uint32_t *texel;             /* 4 texel indices per point (vertex domain: the triangle's 3 vertices, the
                                    first again with weight 0) */
    float *texel_weight;         /* 4 bilinear (barycentric) weights per point */
    uint32_t *point_view;        /* the view of each point */
    uint32_t *full_index;        /* the coverage-1 points, ascending */
    uint32_t *pt_bg_vertex;      /* 3 light vertices per point: its background (for coverage < 1) */
    float *pt_bg_weight;         /* their weights */
    uint8_t *visibility;         /* point_count x light_triangles, or NULL */
    /* tables of the current light */
    float *diffuse;              /* 3 per point and diffuse knot: the diffuse integral (albedo included) */
    uint32_t diffuse_knots;      /* 1 (glTF: the clipped cosine does not depend on the roughness) or
                                    LTC_INVERT_KNOTS (a model whose diffuse lobe does) */
    float *knot_r;               /* the middle knot of each point */
    float *knot_delta;           /* its spacing */
    float *knot_spec;            /* 3 knots x 3 channels per point */
    float *knot_fresnel;         /* 3 knots x (fresnel_a, fresnel_b) per point */
    /* background pixels */
    uint32_t *bg_vertex;         /* 3 light vertices per pixel */
    float *bg_weight;            /* their 3 weights */
    float *bg_target;            /* 3 per pixel */
    float *bg_loss_weight;
    float *bg_direction;         /* 3 per pixel: the ray through its centre */
    /* material */
    float *texels[LTC_INVERT_CHANNELS];   /* tex_res^2 each, row 0 at the image's top (glTF uv (0, 0)) */
    float *adam_m[LTC_INVERT_CHANNELS], *adam_v[LTC_INVERT_CHANNELS];
    float *grad[LTC_INVERT_CHANNELS];
    float *hess[LTC_INVERT_CHANNELS];     /* the lumped Gauss-Newton diagonal of the objective */
    float *rough0;               /* per texel roughness at this outer iteration's light step (the trust
                                    region's centre) */
    uint32_t pair_count;         /* vertex domain: the smoothness pairs (vertex a, vertex b) */
    uint32_t *pairs;
    float *texel_seen;           /* per texel sum of footprint weights */
    uint32_t texels_seen;        /* texels seen (LTC_INVERT_SEEN_WEIGHT) */
    float *point_grad;           /* LTC_INVERT_CHANNELS per point (the parallel part of a step) */
    float *point_hess;           /* LTC_INVERT_CHANNELS per point: diagonal of J^T W J */
    float *point_loss;           /* per point */
    /* scratch for the passes and the light step */
    ltc_arena scratch;
    double eps, bg_scale;
    uint32_t step;               /* material steps done */
    uint32_t light_steps;        /* light steps done (outer iterations started, + 1 after the final one) */
    int tables_valid;            /* the tables match the light and rough0 */
    int material_given;          /* ltc_invert_set_material was called: the first light step sees the objects */
    double background_loss;      /* the background term at the last light step */
    ltc_invert_progress last;
};

static inline int ltc__invert_finite_rgb(const float *p)
{
    return p[0] - p[0] == 0.0f && p[1] - p[1] == 0.0f && p[2] - p[2] == 0.0f;
}

static inline float ltc__invert_clampf(float x, float lo, float hi) { return x < lo ? lo : x > hi ? hi : x; }

/* a pixel the data term uses: finite, its brightest channel within the plan's out-of-range limit */
static inline int ltc__invert_pixel_ok(const float *p, float limit)
{
    return ltc__invert_finite_rgb(p) && p[0] <= limit && p[1] <= limit && p[2] <= limit;
}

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
/* the diffuse knots of a configuration's surface model */
static inline uint32_t ltc__invert_diffuse_knots(const ltc_invert_config *cfg)
{
    return cfg->brdf == LTC_BRDF_GLTF ? 1u : LTC_INVERT_KNOTS;
}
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

/* ---- results (invert_result.c) ---- */

/* start inv (before its first step) from texels[channel][texel] of a solver of the same domain and texel count:
 * what ltc_invert_set_material / _set_vertex_material of that solver's results give, bit for bit */
void ltc__invert_copy_material(ltc_invert *inv, float *const texels[LTC_INVERT_CHANNELS]);

/* the plan of the same points and pixels as `from` for another light of `vertices` x `triangles` (the second
 * stage of a job: its exact plan, or with the refinement's capacity its bound) */
void ltc__invert_plan_for_light(const ltc_invert_plan *from, uint32_t vertices, uint32_t triangles,
                                const ltc_invert_config *cfg, ltc_invert_plan *out);

/* ---- the job (invert_job.c; its checkpoints in invert_state.c) ---- */

struct ltc_invert_job {
    ltc_invert_job_config cfg;
    ltc_invert_job_plan plan;
    const ltc_scene *scene;
    const ltc_invert_view *views;
    uint32_t view_count;
    const ltc_mapper *mapper;
    ltc_simd_backend backend;
    const ltc_port *port;
    uint32_t stage;                 /* 1 or 2 */
    ltc_light light[2];             /* the stages' lights; light[1] at the refinement's capacity */
    ltc_invert_plan stage2;         /* the second stage's exact plan, once its light is known */
    ltc_invert *inv;                /* the current stage's solver, in `region` */
    float *handover[LTC_INVERT_CHANNELS]; /* the first stage's material for the second (two stages) */
    ltc_image lmap, omap;           /* the first light as a map, the observed map (two stages) */
    ltc_arena region;               /* what the stages take in turn */
    size_t persistent;              /* the job's bytes before the region (from the arena's position at init) */
    ltc_invert_job_refinement refinement;
};

/* the second stage set up on the current light[1] (the refinement done or restored): its plan, its solver in
 * the reset region; the material is the caller's to give */
ltc_status ltc__invert_job_stage2(ltc_invert_job *job, ltc_error *err);

#endif
