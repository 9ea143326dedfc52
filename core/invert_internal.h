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
    uint8_t *visibility;         /* point_count rows of vis_row bytes (light_triangles codes of plan.visibility_bits
                                    each, ltc__invert_point_vis), or NULL */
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
    /* what the data says about each light vertex (the priors and the light's confidence) */
    float *light_seen;           /* per vertex: the background pixels' weights on it (pixels' worth; constant) */
    float *light_object;         /* per vertex: the object rows' curvature on it at the last light step, relative to
                                    one background pixel's at the mean radiance */
    /* material */
    float *texels[LTC_INVERT_CHANNELS];   /* tex_res^2 each, row 0 at the image's top (glTF uv (0, 0)) */
    float *adam_m[LTC_INVERT_CHANNELS], *adam_v[LTC_INVERT_CHANNELS];
    float *grad[LTC_INVERT_CHANNELS];
    float *hess[LTC_INVERT_CHANNELS];     /* the lumped Gauss-Newton diagonal of the objective */
    float *rough0;               /* per texel roughness at this outer iteration's light step (the trust
                                    region's centre) */
    /* the smoothness chosen by held-out views (cfg.validation_every) */
    float smoothness;            /* the texture smoothness in use */
    ltc_invert_choice choice;
    int holdout;                 /* 1 while the candidates run: the left-out views' points are not in the fit */
    double holdout_sq;           /* their squared error ([0, 1] clamped, coverage-1 points) at the last evaluation */
    float *saved[LTC_INVERT_CHANNELS]; /* the texels before the candidates */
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
    /* the visibility's packing (invert_views.c) */
    size_t vis_row;              /* bytes of a point's row */
    uint8_t vis_code[256];       /* fraction -> code (0xff: a fraction the rays cannot give) */
    uint8_t vis_value[256];      /* code -> fraction */
    /* exposures (invert_exposure.c): the data term holds every photograph divided by its view's exposure */
    float *exposure_scale;       /* 3 per view: 1 / the exposure (per channel with white balance) */
    uint8_t *exposure_solved;    /* per view: its exposure is an unknown of the light step */
    float *raw_target[3];        /* with unknowns: the photographs' values of the points, as read */
    float *bg_raw;               /* with unknowns: 3 per background pixel, as read */
    uint32_t *view_first_point;  /* view_count + 1: the points of view v are view_first_point[v] .. [v + 1] - 1 */
    uint32_t *view_first_bg;     /* the same of the background pixels */
};

/* ---- the views as the inversion reads them (invert_views.c) ---- */

#define LTC__INVERT_BG_CELLS_W 256u /* the background sample's direction cells, equirectangular */
#define LTC__INVERT_BG_CELLS (LTC__INVERT_BG_CELLS_W * LTC__INVERT_BG_CELLS_W / 2u)
#define LTC__INVERT_KEYS 65536u     /* sample keys, and the histograms' bins */
#define LTC__INVERT_VIS_CHUNK 4096u /* points per visibility computation in init */

/* an array of views as a source (user = the array) */
void ltc__invert_array_source(const ltc_invert_view *views, uint32_t view_count, ltc_invert_view_source *out);
ltc_status ltc__invert_check_source(const ltc_invert_view_source *src, ltc_error *err);
/* view i of the source, checked (its camera, image, mask; width x height unless w is 0); a failure names it */
ltc_status ltc__invert_read_view(const ltc_invert_view_source *src, uint32_t i, uint32_t w, uint32_t h,
                                 ltc_invert_view_data *out, ltc_error *err);
void ltc__invert_release_view(const ltc_invert_view_source *src, uint32_t i);

/* the reasons a pixel is left out, counted */
typedef struct ltc__invert_leftout {
    uint64_t masked, out_of_range, saturated, black, object_only, mesh_only;
} ltc__invert_leftout;
/* 1 when pixel px of view v enters the data term: finite, within `limit`, not clipped, and where the mask and
 * the coverage agree; else 0 with its reason counted in *lo (may be NULL) */
int ltc__invert_pixel_use(const ltc_invert_view_data *v, size_t px, float coverage, float limit, ltc__invert_leftout *lo);

/* the sample: a candidate's cell (a point's texel of largest footprint weight, or vertex of largest barycentric
 * weight; a background pixel's direction cell) and its key (0..LTC__INVERT_KEYS: kept when below the plan's
 * threshold, the quota x 256; from a hash of the seed, the view and the pixel, times its cell's count, so a cell of
 * n candidates keeps about min(n, quota) of them) */
uint32_t ltc__invert_point_cell(const ltc_invert_plan *plan, const ltc_invert_config *cfg, const ltc_mesh *mesh,
                                const ltc_gbuffer *gb, uint32_t p);
uint32_t ltc__invert_direction_cell(const float d[3]);
uint32_t ltc__invert_sample_key(uint64_t seed, uint32_t view, uint32_t pixel, uint32_t count);

/* the per-view counts of the sample's cells (cells_pt: texel_count, cells_bg: LTC__INVERT_BG_CELLS), from the
 * view's G-buffer and the pixels it uses; `flag` marks the G-buffer's points (ltc__invert_mark_points) */
void ltc__invert_count_cells(const ltc_invert_plan *plan, const ltc_invert_config *cfg, const ltc_mesh *mesh,
                             const ltc_camera *cam, const ltc_invert_view_data *view, const ltc_gbuffer *gb,
                             const uint8_t *flag, uint32_t *cells_pt, uint32_t *cells_bg);

/* the visibility's packing: bits per pair for `rays` rays (lossless), a point's row bytes, the code tables */
uint32_t ltc__invert_visibility_bits(unsigned shadows, unsigned rays);
size_t ltc__invert_visibility_row(uint32_t triangles, uint32_t bits);
void ltc__invert_visibility_codes(unsigned rays, uint8_t code[256], uint8_t value[256]);
/* point p's visibility row as one byte per triangle (decoded into buf, light_triangles bytes, unless stored as
 * bytes), or NULL with shadows off */
const uint8_t *ltc__invert_point_vis(const ltc_invert *inv, size_t p, uint8_t *buf);
/* pack n fractions (one byte per triangle, rows of `triangles`) into the rows of points first.. */
ltc_status ltc__invert_pack_visibility(ltc_invert *inv, size_t first, const uint8_t *fraction, size_t n);

/* ---- exposures (invert_exposure.c) ---- */

/* the views' exposures from the source's view data (pass over the views done by init): exposure_scale and
 * exposure_solved of view v */
void ltc__invert_exposure_view(ltc_invert *inv, uint32_t v, const ltc_invert_view_data *view);
/* after the views are read: given exposures relative to their geometric mean */
void ltc__invert_exposure_normalise(ltc_invert *inv);
/* a first estimate of the unknown exposures from the photographs' consistency (the points' log values as a view's
 * log gain plus a texel's log radiance), in the scratch of ltc__invert_exposure_initial_bytes */
void ltc__invert_exposure_initial(ltc_invert *inv);
size_t ltc__invert_exposure_initial_bytes(const ltc_invert_plan *plan);
/* the data term's targets from the raw values and the current scales, then the loss weights (with unknowns) */
void ltc__invert_exposure_apply(ltc_invert *inv);
/* the loss weights (eps, bg_scale, weight, bg_loss_weight) of the current targets */
void ltc__invert_loss_weights(ltc_invert *inv);
/* the light step with exposure unknowns: alternate the non-negative light solve (ltc__invert_light_solve) and the
 * views' scales on the step's normal equations; H (3 x V x V, mirrored) and g as the light step built them from
 * R rows (rows, coef, row_pt) and every background pixel; `work` has ltc__invert_exposure_work_bytes */
ltc_status ltc__invert_exposure_light_step(ltc_invert *inv, double *H, double *g, double *tmp, size_t R,
                                           const float *rows, const float *coef, const uint32_t *row_pt,
                                           ltc_error *err);
size_t ltc__invert_exposure_work_bytes(const ltc_invert_plan *plan);
/* after a material step: every unknown view's scale for the model's current prediction (the data term's least
 * squares over the view's object points), then the targets and weights */
ltc_status ltc__invert_exposure_points(ltc_invert *inv, ltc_error *err);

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
/* a view whose exposure the light step solves (ltc_invert_config.exposure) */
int ltc__invert_exposure_unknown(const ltc_invert_config *cfg, const ltc_invert_view_data *v);
/* the plan of every candidate (no sample), and with hist (3 x LTC__INVERT_KEYS: points, full points, background
 * pixels by key) the sample's histograms; scratch as ltc_invert_plan_scratch_bytes without the histograms */
ltc_status ltc__invert_plan_scan(ltc_invert_plan *plan, const ltc_scene *scene, const ltc_invert_view_source *src,
                                 const ltc_light *light, const ltc_invert_config *cfg, const ltc_port *port,
                                 ltc_arena *scratch, uint32_t *hist, ltc_error *err);
/* the plan's scratch after `off` bytes (ltc_invert_plan_scratch_bytes' parts), and its histograms' bytes */
size_t ltc__invert_plan_scratch_at(size_t off, uint32_t width, uint32_t height, uint32_t triangles, unsigned workers,
                                   size_t texels, int sample);
size_t ltc__invert_plan_hist_bytes(void);
/* with cfg->max_bytes: when bytes(plan) of every candidate exceeds it, the largest sample threshold whose counts
 * fit (bytes grows with the counts) */
ltc_status ltc__invert_plan_fit(ltc_invert_plan *plan, const ltc_invert_config *cfg, const uint32_t *hist,
                                size_t (*bytes)(const ltc_invert_plan *, const void *), const void *user, ltc_error *err);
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

#define LTC__INVERT_MAX_SLOTS 96 /* ltc__invert_layout has 73 at most today */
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

/* ---- the material steps (invert_material.c) ---- */

/* scratch of the fill of the texels no view sees, and of ltc_invert_confidence */
size_t ltc__invert_fill_scratch_bytes(const ltc_invert_plan *plan);
size_t ltc__invert_confidence_scratch_bytes(const ltc_invert_plan *plan);

/* ---- the light step (invert_light.c) ---- */

ltc_status ltc__invert_light_step(ltc_invert *inv, ltc_error *err);
/* light_seen from the background pixels (ltc_invert_init, once their weights are known) */
void ltc__invert_light_seen(ltc_invert *inv);
/* the non-negative least squares of the light step on its normal equations (H: 3 x V x V mirrored, g: 3 x V),
 * projected coordinate descent from the light's current radiance (tmp: 3 x V doubles) */
void ltc__invert_light_solve(ltc_invert *inv, const double *H, const double *g, double *tmp);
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
    ltc_invert_view_source views;   /* the caller's source, or an array's */
    float *handover_exposure;       /* the first stage's exposure scales for the second (3 per view) */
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
