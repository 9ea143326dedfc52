/* ltcir/invert.h -- inverse rendering: recover a mesh's spatially varying glTF metallic-roughness material
 * (textures in its UV space, or one value per vertex for a mesh without uvs) and the environment light
 * (per-vertex RGB radiance of an indexed light, ltcir/light.h) from calibrated HDR photographs of it, under the forward model of ltcir/render.h (LTC
 * shading, optional self-shadowing, A = coverage compositing).
 *
 * The data. Every view's G-buffer (ltcir/scene.h) splits its pixels into object points (coverage > 0: the
 * pixel is coverage x surface + (1 - coverage) x background) and background pixels (coverage 0: the pixel is
 * the light itself along the ray through its centre). A pixel whose RGB is not finite, or whose brightest channel
 * is more than 2^20 times the photographs' median (a value no camera records: a corrupt pixel), is masked (left
 * out and counted in the plan). Photographs with no positive pixel are refused (they hold no light). The geometry is fixed, so everything that depends on it alone is computed once: the
 * points' normals, views and uvs, their texels' bilinear footprints, the visibility of every light triangle
 * from every point (shadows on), and for every background pixel its light triangle and the three weights that
 * give its radiance from the triangle's vertex radiances.
 *
 * The objective (docs/invert.md has the derivation and the measurements behind each default):
 *     mean over object points of  w_p |pred_p - y_p|^2
 *   + background_weight x mean over background pixels of  w_p |L(d_p) - y_p|^2
 *   + light_smoothness x sum over light edges (L_i - L_j)^2 / (s^2 x edges)
 *   + texture_smoothness x mean over texel neighbours of huber(a_i - a_j) for every material channel
 *     (per vertex: over the mesh's edges and its vertices at the same position), huber(d) = d^2 for |d| <=
 *     texture_smoothness_delta, 2 delta |d| - delta^2 beyond (a piecewise-constant material keeps its edges)
 *   + metallic_prior x mean metallic + roughness_prior x mean (roughness - 0.5)^2,
 * a weighted L2 loss on HDR radiance: w_p = 1 / (mean_c y_p + eps)^2 with eps = loss_epsilon x the mean target
 * of the object points (of the background pixels for theirs), so the loss does not depend on the units and a
 * pixel far brighter than the mean (a highlight, the sun) weighs less than plain L2 would give it; with the
 * default of 2 the loss is close to L2 for the pixels near the mean (docs/invert.md has why); s is the mean
 * background target. The background term pins the light's absolute scale: the
 * recovered material needs no rescaling to relight.
 *
 * The solver alternates two steps that exploit the model's structure:
 *   light step   for a fixed material every pixel is linear in the vertex radiances (ltc_light_gradation_basis):
 *                non-negative least squares per channel (the normal equations formed explicitly, solved by
 *                projected coordinate descent from the current radiance), over every background pixel,
 *                `light_rows` coverage-1 object points drawn at random (seeded) and the smoothness term. The
 *                first light step sees the background alone (unless ltc_invert_set_material gave a material).
 *   material     steps on the texels (base colour, roughness, metallic): damped Gauss-Newton on the lumped
 *                diagonal of J^T W J (or Adam), projected to their ranges. For a fixed
 *                light the surface radiance of a point is (1 - m) b D + (F0 fresnel_a(r) + (1 - F0)
 *                fresnel_b(r)) S(r) with D (diffuse) independent of the material and S, fresnel_a, fresnel_b
 *                functions of the roughness alone: after each light step they are tabulated per point at three
 *                roughness knots around its current roughness (r0 - delta, r0, r0 + delta: closed-form LTC
 *                integrals of the mapper's lobes) and the steps use the quadratic through them, with each
 *                texel's roughness kept within its trust region [r0 - delta, r0 + delta]; delta halves from
 *                `trust_radius` every outer iteration. Gradients: exact for base colour and metallic, the
 *                derivative of the quadratic model for roughness (it converges to the LTC integral's as delta
 *                shrinks; tests/invert checks the objective's gradient against central differences and the
 *                roughness model against ltc_shade_point_droughness, the exact derivative).
 * An outer iteration is a light step, the tables, then `material_steps` material steps; a final light step ends
 * the run. Every pass over the points runs through the port on a fixed partition and every sum is reduced in
 * point order: results are bitwise the same for any worker count, and for a given seed.
 *
 * Built only with LTC_CORE_DOUBLE (the default): the solver accumulates its sums and normal equations in
 * double, which float-only targets would emulate in software.
 *
 * Memory: ltc_invert_plan counts what the views see (one G-buffer per view, in a scratch arena of
 * ltc_invert_plan_bytes); ltc_invert_bytes of that plan is the exact arena of ltc_invert_init and every later
 * call. Checkpoints: the state (light radiance, texels, Adam moments, the trust regions' centres, the counters) is ltc_invert_state_bytes
 * long; ltc_invert_state_save / _load write and read it, and a run resumed from a saved state continues to the
 * same result, bit for bit, as the uninterrupted run.
 */
#ifndef LTCIR_INVERT_H
#define LTCIR_INVERT_H

#include <stddef.h>
#include <stdint.h>

#include "arena.h"
#include "camera.h"
#include "image.h"
#include "light.h"
#include "mapper.h"
#include "mesh.h"
#include "port.h"
#include "scene.h"
#include "simd.h"
#include "status.h"
#include "texture.h"

#ifdef __cplusplus
extern "C" {
#endif

/* material channels of the texels, in this order */
#define LTC_INVERT_CHANNELS 5 /* base colour r, g, b, roughness, metallic */
#define LTC_INVERT_KNOTS 3    /* roughness knots per point */
#define LTC_INVERT_ROUGHNESS_MIN 0.02f
/* The recovered textures' sampler: u wraps (a UV sphere's seam), v clamps (its poles do not blend the top row
 * with the bottom one). Render them with these wrap modes (result.glb's sampler) to see what was fitted. */
#define LTC_INVERT_WRAP_S LTC_WRAP_REPEAT
#define LTC_INVERT_WRAP_T LTC_WRAP_CLAMP_TO_EDGE

/* A texel the views "see": its bilinear footprint weights over every object point sum to at least this (the
 * weight of one point); texels that only catch the fringe of a footprint are set by the regularisers. */
#define LTC_INVERT_SEEN_WEIGHT 1.0f

/* A mesh whose uv triangles cover less than this fraction of the unit square (64 texels of a 128 x 128
 * texture) has degenerate uvs (a scan with every uv at one point, say): the texture domain is refused for it and
 * LTC_INVERT_DOMAIN_AUTO takes its vertices instead. */
#define LTC_INVERT_MIN_UV_AREA (1.0f / 256.0f)

/* The tolerances of the material's comparison with a known one (ltc_invert_compare_material) and of its
 * confidence (ltc_invert_confidence): base colour (every channel), roughness, metallic. */
#define LTC_INVERT_TOL_BASE_COLOR 0.03f
#define LTC_INVERT_TOL_ROUGHNESS 0.08f
#define LTC_INVERT_TOL_METALLIC 0.1f

/* the largest change of a texel value in one Gauss-Newton step */
#define LTC_INVERT_MAX_STEP 0.1

/* Where the material lives. In the vertex domain a "texel" below is a vertex of the mesh: its values are
 * interpolated barycentrically over each triangle (the G-buffer's ltc_mesh.colors / roughness_metallic, glTF
 * COLOR_0 and ltcir's _ROUGHNESS / _METALLIC), and its footprint on a point is the point's three barycentric
 * weights. */
typedef enum ltc_invert_domain {
    LTC_INVERT_DOMAIN_AUTO = 0,    /* textures when the mesh has uvs, else per vertex (the default) */
    LTC_INVERT_DOMAIN_TEXTURE = 1, /* tex_res x tex_res texels in the mesh's uv space (the mesh needs uvs) */
    LTC_INVERT_DOMAIN_VERTEX = 2   /* one value per mesh vertex (tex_res is not used) */
} ltc_invert_domain;

/* How the material steps move the texels. */
typedef enum ltc_invert_optimizer {
    LTC_INVERT_GAUSS_NEWTON = 0, /* damped Gauss-Newton on the lumped diagonal of J^T W J (the default) */
    LTC_INVERT_ADAM = 1          /* Adam, its step decaying exponentially to a tenth over the run */
} ltc_invert_optimizer;

typedef struct ltc_invert_config {
    uint32_t tex_res;          /* texture width = height, 4..4096 (default 128) */
    unsigned domain;           /* ltc_invert_domain (default LTC_INVERT_DOMAIN_AUTO) */
    unsigned supersample;      /* coverage rays per pixel axis, 1..16 (default 4) */
    unsigned shadows;          /* 1: visibility of each light triangle from each point (default 1) */
    unsigned shadow_rays;      /* 1..64 (default 2) */
    unsigned outer_iterations; /* light step + tables + material steps, 1..1000 (default 4) */
    unsigned material_steps;   /* material steps per outer iteration, 1..100000 (default 100) */
    uint32_t light_rows;       /* object points in each light step (default 8192; all when fewer) */
    unsigned optimizer;        /* ltc_invert_optimizer (default LTC_INVERT_GAUSS_NEWTON) */
    float damping;             /* Gauss-Newton: the damping, relative to the mean curvature (default 0.1) */
    float learning_rate;       /* Adam: the step size on the [0, 1] material values (default 0.02) */
    float trust_radius;        /* the first outer iteration's roughness trust radius (default 0.25) */
    float loss_epsilon;        /* eps of the relative loss, relative to the mean object target (default 2) */
    float background_weight;   /* (default 1) */
    float light_smoothness;    /* (default 1e-4) */
    float texture_smoothness;  /* (default 1) */
    float texture_smoothness_delta; /* its Huber threshold: a difference beyond it costs linearly, so edges stay
                                       sharp; 0: squared differences everywhere (default 0.02) */
    float roughness_prior;     /* (default 1e-4) */
    float metallic_prior;      /* (default 1e-3) */
    uint64_t seed;             /* draws the light step's object points and the sample below (default 1) */
    unsigned brdf;             /* the surface model (ltcir/brdf.h; default LTC_BRDF_GLTF): the mapper given to
                                  ltc_invert_init must give its lobes (ltc_mapper_set_brdf) */
    /* Priors where the photographs are silent (docs/invert.md, "Priors"); 0 switches each off. */
    float light_chroma_smoothness; /* the smoothness of the light's chroma (a vertex's RGB minus its mean) over the
                                      light's edges, on top of light_smoothness's: the colours the backgrounds saw
                                      continue smoothly into the directions they did not (default 0: measured to
                                      cost base colour, docs/invert.md) */
    float light_neutral;           /* pull of the chroma of the light vertices no background pixel saw toward grey,
                                      so that the object's colours do not leak into the environment (default 0:
                                      measured to cost base colour, docs/invert.md) */
    float light_unseen_smoothness; /* the smoothness of the light's radiance over the edges that reach a vertex no
                                      background pixel saw, on top of light_smoothness's: what the backgrounds saw is
                                      continued smoothly, and single vertices lit only through the object do not
                                      take extreme values (default 0: measured to cost base colour, docs/invert.md) */
    float metallic_binary;         /* weight of the mean of m (1 - m) over the texels: metals and dielectrics as the
                                      two common cases (default 0: no measured gain, docs/invert.md) */
    unsigned smoothness_joint;     /* 1: the smoothness's Huber penalty on the joint difference of the five channels
                                      (base colour, roughness and metallic change together at the same borders);
                                      0: on each channel alone (default 1) */
    unsigned fill_unseen;          /* 1: texels (vertices) no point's footprint reaches take the values of their
                                      nearest seen neighbours, smoothed, rather than keep the start (default 1) */
    /* The regularisation chosen from the training views alone (docs/invert.md, "Choosing the smoothness"): at outer
     * iteration validation_outer, after its light step, the material steps of that iteration run once for each
     * of validation_candidates smoothness weights, texture_smoothness x validation_ratio^(i - (n - 1) / 2), with
     * every validation_every-th view (views k - 1, 2k - 1, ...) left out, from the same start; the weight whose
     * material predicts the left-out views best (PSNR of their coverage-1 points) is kept, and the iteration's
     * steps run with it on every view. */
    unsigned validation_every;      /* 0: no choice (texture_smoothness as given); else 2..64 (default 0: the
                                       choice measured to cost base colour, docs/invert.md) */
    unsigned validation_candidates; /* 1..LTC_INVERT_MAX_CANDIDATES (default 5) */
    float validation_ratio;         /* > 1 (default 3) */
    unsigned validation_outer;      /* the outer iteration that chooses, 0-based; none when the run has fewer
                                       (default 1: once the light has seen the object) */
    /* Memory the caller sets (docs/capture.md, "Memory the caller sets"): */
    uint64_t max_bytes;        /* a bound of the arena: ltc_invert_bytes (of a job: ltc_invert_job_bytes) <= max_bytes.
                                  0: none, every point and pixel is kept (default). When everything fits it is all kept
                                  (the result is the unbounded one); otherwise the plan keeps the largest sample that
                                  fits, stratified: every (texel or vertex, view) cell keeps up to the same number of
                                  its object points (a quota), every (direction cell, view) up to the same number of
                                  its background pixels (256 x 128 equirectangular direction cells), so that a seen
                                  texel keeps observations from each view that sees it */
    uint32_t cell_points;      /* a sample's quota of points per cell at most (0: as the bound allows; default 0),
                                  0..256: fewer points, a faster run */
    uint32_t cell_background;  /* ... of background pixels (default 0), 0..256 */
    /* LDR photographs (docs/capture.md, "LDR photographs"): */
    unsigned exposure;         /* ltc_invert_exposure (default LTC_INVERT_EXPOSURE_GIVEN) */
    unsigned white_balance;    /* 1: a solved view's exposure is three gains (exposure and white balance); 0: one
                                  (default 0) */
} ltc_invert_config;

#define LTC_INVERT_MAX_CANDIDATES 9u

/* The choice of the smoothness (zeros before it is made, or without validation_every). */
typedef struct ltc_invert_choice {
    uint32_t made;                  /* 1 once chosen */
    uint32_t candidates, chosen;    /* how many were tried, the index of the one kept */
    uint32_t validation_views, validation_points; /* left out while choosing (their coverage-1 points) */
    float weight[LTC_INVERT_MAX_CANDIDATES];      /* the candidates' texture_smoothness */
    double psnr[LTC_INVERT_MAX_CANDIDATES];       /* and their left-out views' PSNR */
} ltc_invert_choice;

/* A memory bound's sample is chosen for the arena of this many workers (or the port's, when more), so that it is the
 * same for any worker count up to it, and the bound holds for each. */
#define LTC_INVERT_SAMPLE_WORKERS 16u

/* Which views' exposures are unknowns of the light step. A view's exposure e multiplies its photograph: pixel =
 * e x radiance. Given exposures (ltc_invert_view_data.exposure, e.g. EXIF's relative exposure) are divided out
 * (relative to their geometric mean); a view without one (0) counts 1. */
typedef enum ltc_invert_exposure {
    LTC_INVERT_EXPOSURE_GIVEN = 0,   /* none: every view as given, 1 where unknown (the HDR path; the default) */
    LTC_INVERT_EXPOSURE_UNKNOWN = 1, /* the views whose exposure is 0 (unknown) are solved, the others fixed */
    LTC_INVERT_EXPOSURE_ALL = 2      /* every view's is solved (given values are the start) */
} ltc_invert_exposure;

void ltc_invert_config_init(ltc_invert_config *cfg);
/* LTC_ERR_INVALID_ARG naming the first field out of range. */
ltc_status ltc_invert_config_validate(const ltc_invert_config *cfg, ltc_error *err);

/* One photograph: its camera and its RGBA float image (RGB radiance; the alpha is not used: coverage comes from
 * the mesh). The image must be the camera's size. */
typedef struct ltc_invert_view {
    const ltc_camera *camera;
    const ltc_image *image;
} ltc_invert_view;

/* What the views see. */
typedef struct ltc_invert_plan {
    uint32_t view_count, width, height;
    uint32_t point_count;        /* object points (coverage > 0, finite RGB) */
    uint32_t full_points;        /* of those, coverage 1 */
    uint32_t background_count;   /* background pixels (coverage 0, finite RGB) */
    uint32_t masked_pixels;      /* pixels left out: a NaN / Inf in their RGB, or out of range (below) */
    uint32_t masked_out_of_range; /* of those, finite pixels brighter than out_of_range (not light a camera
                                     records: a sensor's 20 stops above the photographs' median) */
    float median;                /* the median of the finite pixels' mean RGB over every view (a log histogram
                                    in quarter stops, so to about 9 %) */
    float out_of_range;          /* 2^20 x median: a pixel whose brightest channel exceeds it is masked */
    float uv_area;               /* the mesh's uv triangles' total area (0 without uvs; the unit square is 1) */
    uint32_t domain_fallback;    /* 1 when LTC_INVERT_DOMAIN_AUTO chose vertices for a mesh whose uvs are
                                    degenerate (uv_area below LTC_INVERT_MIN_UV_AREA) */
    uint32_t empty_views;        /* views that see no object point */
    uint32_t light_vertices, light_triangles;
    uint32_t domain;             /* LTC_INVERT_DOMAIN_TEXTURE or LTC_INVERT_DOMAIN_VERTEX (AUTO resolved) */
    uint32_t texel_count;        /* material values per channel: tex_res^2 texels or the mesh's vertices */
    uint32_t pair_capacity;      /* vertex domain: room for the smoothness pairs (3 per mesh triangle + one per
                                    vertex); 0 for textures */
    size_t locator_bytes;        /* of the light's locator (it depends on the geometry) */
    size_t visibility_bytes;     /* the visibility table (0 with shadows off): visibility_bits per pair */
    /* the pixels left out for what the views say of them (each also counted in masked_pixels): */
    uint32_t clipped_saturated;  /* an LDR pixel flagged LTC_CLIP_SATURATED (its value is only a lower bound) */
    uint32_t clipped_black;      /* ... flagged LTC_CLIP_BLACK (nothing is known of its colour) */
    uint32_t mask_object_only;   /* the view's mask says object (>= 0.5) where the mesh does not cover the pixel
                                    (coverage < 0.5: a stand, a turntable, a misregistration) */
    uint32_t mask_mesh_only;     /* the mesh covers the pixel (coverage >= 0.5) where the mask says not */
    uint32_t masked_views;       /* views that came with a mask */
    uint32_t exposure_unknowns;  /* views whose exposure the light step solves (ltc_invert_config.exposure) */
    uint32_t visibility_bits;    /* bits per (point, light triangle): 1, 2, 4 or 8, the fewest that hold every
                                    fraction shadow_rays rays give (lossless); 0 with shadows off */
    /* the sample (ltc_invert_config.max_bytes): */
    uint32_t sampled;            /* 1 when the whole data did not fit and a sample is kept */
    uint32_t sample_threshold;   /* the points' quota per cell x 256 (0..65536; ltc_invert_config.max_bytes): a point
                                    is kept when its key, (its cell's points) x (a hash of it in [0, 1)) x 256, is
                                    below it; 65536 when not sampled */
    uint32_t background_threshold; /* the same of the background pixels */
    uint32_t candidate_full;     /* coverage-1 points before the sample */
    uint64_t candidate_points;   /* object points before the sample (point_count when not sampled) */
    uint64_t candidate_background; /* background pixels before the sample */
    uint64_t unbounded_bytes;    /* the arena with every candidate kept, for LTC_INVERT_SAMPLE_WORKERS workers
                                    (max_bytes set; else 0) */
} ltc_invert_plan;

/* Scratch arena bytes of ltc_invert_plan_compute for views of width x height and a light of `triangles`
 * triangles (exact). */
size_t ltc_invert_plan_bytes(uint32_t width, uint32_t height, uint32_t triangles, unsigned workers);
/* Count the points and pixels: one G-buffer per view. All views must have the same size. The light gives the
 * topology (its radiance is not read). LTC_ERR_INVALID_ARG for a bad configuration or view (its index named: a
 * NULL or mismatched image, an invalid camera), the texture domain for a mesh without uvs, an invalid light (ltc_light_validate
 * without the radiance), no object point in any view; LTC_ERR_NOMEM. The scratch arena is rewound. */
ltc_status ltc_invert_plan_compute(ltc_invert_plan *plan, const ltc_scene *scene, const ltc_invert_view *views,
                                   uint32_t view_count, const ltc_light *light, const ltc_invert_config *cfg,
                                   const ltc_port *port, ltc_arena *scratch, ltc_error *err);

/* Exact arena bytes of ltc_invert_init and everything after it for this plan (SIZE_MAX on overflow). */
size_t ltc_invert_bytes(const ltc_invert_plan *plan, const ltc_invert_config *cfg, unsigned workers);

/* Per-step figures, for progress and reports. */
typedef struct ltc_invert_progress {
    uint32_t step, total_steps;  /* material steps done, and planned */
    uint32_t outer;              /* outer iterations done */
    double loss;                 /* the objective at the last step (data + regularisers) */
    double data_loss;            /* the object term alone */
    double psnr;                 /* of the model's prediction on coverage-1 object points, [0, 1] clamped */
} ltc_invert_progress;

/* The solver: its state and precomputed data, opaque, in the arena of ltc_invert_init (the accessors below read
 * it). */
typedef struct ltc_invert ltc_invert;

/* Build everything the geometry determines (G-buffers again, visibility, footprints, background weights) and
 * the initial state: base colour 0.5, roughness 0.5, metallic 0, the light's radiance zero. The solver itself
 * is the first allocation of `arena` (*out points at it); the arena must hold ltc_invert_bytes(plan); the views,
 * scene, mapper, port and light are borrowed for the object's life. The plan must come from
 * ltc_invert_plan_compute of the same inputs (checked: LTC_ERR_INVALID_ARG). */
ltc_status ltc_invert_init(ltc_invert **out, const ltc_invert_plan *plan, const ltc_scene *scene,
                           const ltc_invert_view *views, uint32_t view_count, ltc_light *light,
                           const ltc_mapper *mapper, ltc_simd_backend backend, const ltc_invert_config *cfg,
                           const ltc_port *port, ltc_arena *arena, ltc_error *err);

/* ---- views read one at a time, with their masks, clip flags and exposures ------------------------------
 *
 * A capture whose photographs do not fit in memory together gives its views through a source: the plan and
 * every ltc_invert_init read them one at a time, in order (the plan twice: first the photographs' median, then
 * what the views see), and keep only the points and pixels they use, so the photographs are never all in
 * memory. An array of ltc_invert_view is such a source whose views have no mask, no clip flags and no exposure.
 * The source is borrowed for the solver's (the job's) life. */
typedef struct ltc_invert_view_data {
    const ltc_camera *camera;  /* every view the same size */
    const ltc_image *image;    /* RGB(A) float, linear radiance x the view's exposure, the camera's size */
    const ltc_image *mask;     /* NULL, or 1 channel of the camera's size: >= 0.5 where the photograph shows the
                                  object (or what stands with it), below elsewhere. A pixel where it and the
                                  mesh's coverage disagree (one of them >= 0.5, the other not) is left out and
                                  counted (plan.mask_object_only, mask_mesh_only) */
    const uint8_t *clip;       /* NULL, or LTC_CLIP_* flags per pixel (ltc_frame.clip): a flagged pixel is left out
                                  and counted (plan.clipped_saturated, clipped_black) */
    float exposure;            /* > 0: the view's relative exposure (ltc_frame.exposure: EXIF); 0: unknown */
} ltc_invert_view_data;

#define LTC_INVERT_VIEW_SOURCE_VERSION 1u
typedef struct ltc_invert_view_source {
    uint32_t version;          /* LTC_INVERT_VIEW_SOURCE_VERSION */
    uint32_t view_count;
    void *user;
    /* View `index` into *out (zeroed before the call); what it points to stays valid until the next call of read
     * or release. A failure's status and message are passed on, prefixed with the view's index. */
    ltc_status (*read)(void *user, uint32_t index, ltc_invert_view_data *out, ltc_error *err);
    /* The solver is done with view `index` (may be NULL): its memory may be reused. */
    void (*release)(void *user, uint32_t index);
} ltc_invert_view_source;

/* ltc_invert_plan_compute, ltc_invert_init, ltc_invert_job_plan_compute and ltc_invert_job_init of a source;
 * the functions of arrays above are these on an array's source. */
ltc_status ltc_invert_plan_compute_source(ltc_invert_plan *plan, const ltc_scene *scene,
                                          const ltc_invert_view_source *views, const ltc_light *light,
                                          const ltc_invert_config *cfg, const ltc_port *port, ltc_arena *scratch,
                                          ltc_error *err);
ltc_status ltc_invert_init_source(ltc_invert **out, const ltc_invert_plan *plan, const ltc_scene *scene,
                                  const ltc_invert_view_source *views, ltc_light *light, const ltc_mapper *mapper,
                                  ltc_simd_backend backend, const ltc_invert_config *cfg, const ltc_port *port,
                                  ltc_arena *arena, ltc_error *err);
/* Scratch bytes of ltc_invert_plan_compute(_source) for views of width x height of this scene and a light of
 * `triangles` triangles (exact): ltc_invert_plan_bytes, and with cfg->max_bytes set the sample's counters (one
 * per texel or vertex, one per direction cell, three histograms of 65536 keys). SIZE_MAX for a bad argument. */
size_t ltc_invert_plan_scratch_bytes(const ltc_scene *scene, uint32_t width, uint32_t height, uint32_t triangles,
                                     const ltc_invert_config *cfg, unsigned workers);

/* The exposure of view `view` as the solver holds it (solved or given): gain[c] multiplies radiance into the
 * photograph's channel c (all three alike without white balance), relative to the views' geometric mean when
 * every exposure is solved or given (1 for an HDR view). LTC_ERR_INVALID_ARG for a view out of range. */
ltc_status ltc_invert_get_exposure(const ltc_invert *inv, uint32_t view, float gain[3], ltc_error *err);

/* What a solver was made with and where it is (inv must be an initialised solver). */
const ltc_invert_config *ltc_invert_get_config(const ltc_invert *inv);
const ltc_invert_plan *ltc_invert_get_plan(const ltc_invert *inv);
/* material steps done */
uint32_t ltc_invert_get_step(const ltc_invert *inv);
/* the figures of the last material step (zero before the first) */
const ltc_invert_progress *ltc_invert_get_progress(const ltc_invert *inv);
/* texels (or vertices) the views see (LTC_INVERT_SEEN_WEIGHT) */
uint32_t ltc_invert_get_texels_seen(const ltc_invert *inv);
/* per texel (vertex): the sum of its footprint weights over every object point (plan.texel_count values; a texel
 * with at least LTC_INVERT_SEEN_WEIGHT is "seen") */
const float *ltc_invert_get_texel_weights(const ltc_invert *inv);
/* the light whose radiance the solver recovers (the caller's, or the job's) */
const ltc_light *ltc_invert_get_light(const ltc_invert *inv);
/* the texture smoothness in use (texture_smoothness until a choice is made) and the choice */
float ltc_invert_get_smoothness(const ltc_invert *inv);
void ltc_invert_get_choice(const ltc_invert *inv, ltc_invert_choice *out);

/* Steps of the whole run: outer_iterations x material_steps. */
uint32_t ltc_invert_total_steps(const ltc_invert_config *cfg);
/* Run until `until` material steps are done (or the run's end; ltc_invert_total_steps), calling `progress`
 * (may be NULL) after every material step; a non-zero return from it stops the run after that step (the state
 * is then consistent and can be saved). When the last step is done the final light step runs. Returns
 * LTC_OK, or the first failing step's status. */
typedef int (*ltc_invert_progress_fn)(void *user, const ltc_invert_progress *p);
ltc_status ltc_invert_run(ltc_invert *inv, uint32_t until, ltc_invert_progress_fn progress, void *user,
                          ltc_error *err);
/* The objective at the current state (loss may be NULL) and, in inv->grad, its gradient with respect to every
 * texel's five channels: what a material step descends (for tests and for callers' own solvers; texels
 * outside their range are evaluated as they are). Needs a light step done (LTC_ERR_INVALID_ARG before). */
ltc_status ltc_invert_evaluate(ltc_invert *inv, double *loss, ltc_error *err);
/* 1 when every step and the final light step are done. */
int ltc_invert_done(const ltc_invert *inv);

/* The recovered material as images of tex_res x tex_res (allocated by the caller with ltc_image_alloc):
 * base colour RGB (linear, encoding LTC_IMAGE_LINEAR) and metallic-roughness as glTF stores it (R = 1, G =
 * roughness, B = metallic). Either may be NULL. The texture domain only (LTC_ERR_INVALID_ARG for the vertex
 * domain: ltc_invert_vertex_material). */
ltc_status ltc_invert_textures(const ltc_invert *inv, ltc_image *base_color, ltc_image *metallic_roughness,
                               ltc_error *err);

/* A first estimate of the light as an equirectangular RGBA map (caller-allocated, 2:1): each texel that a
 * background pixel's centre ray falls in gets the mean of those pixels, every other texel the fallback's
 * value (an equirectangular image of the same size, e.g. a light recovered at a coarse level and rendered with
 * ltc_light_to_equirect; NULL: 0). A = 1. *observed (may be NULL): the texels the background saw. For the
 * edge-aware refinement of a light topology (ltc_light_fit_adaptive) before a second inversion. */
ltc_status ltc_invert_observed_map(const ltc_invert *inv, const ltc_image *fallback, ltc_image *map,
                                   uint32_t *observed, ltc_error *err);

/* The vertex domain's material, written into a mesh with the inverted mesh's vertex count and per-vertex
 * material arrays (ltc_mesh_add_vertex_material; e.g. a copy of the inverted mesh): colors = (base colour, 1),
 * roughness_metallic = (roughness, metallic), and every primitive's has_colors / has_roughness_metallic set.
 * Rendered with material factors of 1 and no textures it is what was fitted. LTC_ERR_INVALID_ARG for the texture
 * domain or a mesh that does not match. */
ltc_status ltc_invert_vertex_material(const ltc_invert *inv, ltc_mesh *mesh, ltc_error *err);
/* Start the vertex domain from a given material: a mesh of the same vertex count with per-vertex material
 * arrays (values in [0, 1]); otherwise as ltc_invert_set_material below. */
ltc_status ltc_invert_set_vertex_material(ltc_invert *inv, const ltc_mesh *mesh, ltc_error *err);

/* Start from a given material instead of the defaults (tex_res x tex_res images laid out as
 * ltc_invert_textures writes them: base colour linear RGB, metallic-roughness G and B; values in [0, 1]);
 * the first light step then uses the object points too. Only before the first step, and in the texture domain
 * (LTC_ERR_INVALID_ARG). */
ltc_status ltc_invert_set_material(ltc_invert *inv, const ltc_image *base_color, const ltc_image *metallic_roughness,
                                   ltc_error *err);

/* The recovered material against a known one (a ground-truth mesh with the same uvs: its first primitive's
 * material, glTF factors x textures, base colour linear), over the texels the views see (LTC_INVERT_SEEN_WEIGHT),
 * sampled at the texel centres (vertex domain: a ground truth with the same vertices, sampled at each vertex's
 * uv when it has uvs, times its per-vertex material when it has that; else LTC_ERR_INVALID_ARG): how many are within 0.03 (base colour, every channel), 0.08 (roughness) and 0.1 (metallic), and the
 * mean absolute errors (base colour: of the largest channel error). */
typedef struct ltc_invert_material_error {
    uint32_t texels;
    uint32_t base_color_within, roughness_within, metallic_within;
    double base_color_mean, roughness_mean, metallic_mean;
} ltc_invert_material_error;
ltc_status ltc_invert_compare_material(const ltc_invert *inv, const ltc_mesh *truth, ltc_invert_material_error *out,
                                       ltc_error *err);

/* The recovered light against a known environment, in the directions the training backgrounds saw and in those
 * they did not: both maps equirectangular of the same size (`recovered`: e.g. ltc_light_to_equirect of the
 * solver's light; `truth`: the environment the photographs were taken under), RGB. A map texel is "seen" when the
 * ray through a background pixel's centre falls in it. Per part, weighted by the texels' solid angles: the mean
 * distance of the chromaticities rgb / (r + g + b) (Euclidean; black counts as grey, (1, 1, 1) / 3), and the
 * ratio of the mean radiances (recovered / true, of the channels' mean). `scratch` holds width x height bytes
 * (rewound). */
typedef struct ltc_invert_light_error {
    uint32_t seen_texels, unseen_texels;
    double seen_fraction;           /* of the sphere's solid angle */
    double chroma_seen, chroma_unseen;
    double radiance_ratio_seen, radiance_ratio_unseen;
} ltc_invert_light_error;
ltc_status ltc_invert_compare_light(const ltc_invert *inv, const ltc_image *recovered, const ltc_image *truth,
                                    ltc_arena *scratch, ltc_invert_light_error *out, ltc_error *err);

/* How well the photographs determine each texel's (vertex's) value, per channel: the probability that the value
 * is within its tolerance (LTC_INVERT_TOL_*) of what the photographs alone say, in [0, 1]. From the Gauss-Newton
 * curvature the solver forms, per texel the full 5 x 5 block of J^T W J over the points its footprint reaches
 * (so a trade between channels, such as base colour against metallic, lowers both), scaled by the weighted
 * residual of those points (where the model does not fit, the value is less certain): with A that block and
 * s^2 the points' mean weighted squared residual per channel, sigma_k^2 = s^2 [A^-1]_kk and the confidence is
 * erf(tol_k / (sqrt(2) sigma_k)). The regularisers are not in it: a texel the smoothness sets and the data
 * does not has a low confidence. Texels no point reaches: 0. out[k] holds plan.texel_count values (texture
 * domain: row 0 at the image's top, as ltc_invert_textures). Needs a light step done; rewrites inv->grad and
 * inv->hess (as ltc_invert_evaluate does). */
ltc_status ltc_invert_confidence(ltc_invert *inv, float *const out[LTC_INVERT_CHANNELS], ltc_error *err);
/* The confidence against a known material: the seen texels ordered by base-colour confidence (the lowest of the
 * three channels'), the `low_fraction` with the lowest of them and the rest, and the mean base-colour error (the
 * largest channel's, as ltc_invert_compare_material) of each part. scratch: 8 bytes per texel (rewound). */
typedef struct ltc_invert_confidence_error {
    uint32_t texels, low_texels;
    double low_mean, rest_mean; /* mean base-colour errors */
    double low_confidence;      /* the largest confidence in the low part */
} ltc_invert_confidence_error;
ltc_status ltc_invert_compare_confidence(const ltc_invert *inv, const ltc_mesh *truth,
                                         const float *const confidence[LTC_INVERT_CHANNELS], float low_fraction,
                                         ltc_arena *scratch, ltc_invert_confidence_error *out, ltc_error *err);

/* What determines each light vertex's radiance. */
typedef enum ltc_invert_light_class {
    LTC_INVERT_LIGHT_OBSERVED = 0,     /* background pixels saw it (at least one pixel's weight) */
    LTC_INVERT_LIGHT_OBJECT = 1,       /* only through the object: its points constrain it at least as much as one
                                          background pixel at the mean radiance would */
    LTC_INVERT_LIGHT_UNCONSTRAINED = 2 /* neither: the priors set it */
} ltc_invert_light_class;
/* Per light vertex (light vertex_count entries; any output may be NULL): its class, the background pixels' weight
 * on it (pixels' worth) and the object's curvature on it at the last light step (in one background pixel's at
 * the mean radiance). Needs a light step done. */
ltc_status ltc_invert_light_confidence(const ltc_invert *inv, uint8_t *cls, float *background, float *object,
                                       ltc_error *err);

/* Checkpoints: the state in a portable little-endian byte layout with a header (magic, version, the plan's
 * counts and the configuration, so a state is refused by a different problem) and a checksum. */
size_t ltc_invert_state_bytes(const ltc_invert *inv);
ltc_status ltc_invert_state_save(const ltc_invert *inv, void *out, size_t size, ltc_error *err);
/* LTC_ERR_FORMAT for a corrupt or truncated state or one of another problem (the message says which). */
ltc_status ltc_invert_state_load(ltc_invert *inv, const void *data, size_t size, ltc_error *err);

/* ---- the recovered object --------------------------------------------------------------------------- */

/* How ltc_invert_recovered_mesh writes the material. */
enum {
    LTC_INVERT_RESULT_SRGB = 1u << 0,          /* textures: the base colour sRGB-encoded, as glTF stores it (else
                                                  linear, what the renderer samples directly) */
    LTC_INVERT_RESULT_VIEWER_FACTORS = 1u << 1 /* per vertex: the material's roughness and metallic factors are
                                                  the mean values and _ROUGHNESS / _METALLIC relative to them, so
                                                  viewers that ignore those attributes (Blender's importer) show a
                                                  plausible material rather than glTF's default rough metal */
};
/* Exact arena bytes of ltc_invert_recovered_mesh for the inverted mesh `in` (SIZE_MAX for NULL). */
size_t ltc_invert_recovered_mesh_bytes(const ltc_invert *inv, const ltc_mesh *in);
/* The recovered object: `in` (the inverted mesh, whose geometry is shared, not copied) with one material, named
 * "recovered", on every primitive. Texture domain: the textures of ltc_invert_textures as images 0 (base
 * colour) and 1 (metallic-roughness), sampled with LTC_INVERT_WRAP_S / _T; vertex domain: glTF's default
 * material over per-vertex arrays of ltc_invert_vertex_material (factors of 1 unless
 * LTC_INVERT_RESULT_VIEWER_FACTORS; any material the input carried is replaced). From `arena`; rendered as it is
 * it shows what was fitted. LTC_ERR_INVALID_ARG (NULL, another mesh), LTC_ERR_NOMEM (the arena is rewound). */
ltc_status ltc_invert_recovered_mesh(const ltc_invert *inv, const ltc_mesh *in, unsigned flags, ltc_arena *arena,
                                     ltc_mesh *out, ltc_error *err);
/* Start from a recovered object of the same mesh and domain (ltc_invert_recovered_mesh without
 * LTC_INVERT_RESULT_SRGB or _VIEWER_FACTORS): ltc_invert_set_material or ltc_invert_set_vertex_material of its
 * material. Only before the first step. */
ltc_status ltc_invert_start_from(ltc_invert *inv, const ltc_mesh *recovered, ltc_error *err);

/* ---- the whole job: one stage, or two on a refined light ---------------------------------------------------
 *
 * A job inverts on a uniform icosphere light of `light_level`; with a `light_budget`, that first stage runs
 * `first_outer_iterations` outer iterations, then its light and the background pixels give a map
 * (ltc_invert_observed_map, map_width x map_width / 2, the first light where no background pixel looked), the
 * light's topology is refined edge-aware under the budget on that map (ltc_light_fit_adaptive with its
 * defaults), and a second stage inverts on the refined light from the first stage's material
 * (docs/invert.md, "Two stages"). The job owns its lights, its solvers and the hand-over; the caller gives one
 * arena of ltc_invert_job_bytes.
 *
 * Memory: the job's persistent part (the job, its lights, the material handed over, the two maps) and one
 * region that each stage's solver takes in turn (the first stage's solver and the export of its light, the
 * refinement's scratch, the second stage's solver). The second stage's solver is sized for the refined light's
 * capacity (ltc_light_refine_capacity of the budget: its triangles, vertices, locator and visibility), an upper
 * bound of what any refinement needs, so ltc_invert_job_bytes is exact for one stage and a bound for two; the
 * solver of each stage uses exactly ltc_invert_bytes of its plan (ltc_invert_job_stage_plan). */

typedef struct ltc_invert_job_config {
    ltc_invert_config solver;        /* every stage's solver (the first stage's outer iterations aside) */
    unsigned light_level;            /* the (first) stage's icosphere level, 0..LTC_ICOSPHERE_MAX_SUBDIV (default 3) */
    uint32_t light_budget;           /* 0: one stage; else the refined light's triangles, 20..2^22 (default 1280) */
    unsigned first_outer_iterations; /* the first of two stages: its outer iterations, at most solver's (default 2) */
    uint32_t map_width;              /* of the observed map the refinement fits, 2:1, even, 16..8192 (default 512) */
} ltc_invert_job_config;

void ltc_invert_job_config_init(ltc_invert_job_config *cfg);
/* LTC_ERR_INVALID_ARG naming the first field out of range (ltc_invert_config_validate for `solver`). */
ltc_status ltc_invert_job_config_validate(const ltc_invert_job_config *cfg, ltc_error *err);

/* What a job will do. */
typedef struct ltc_invert_job_plan {
    uint32_t stages;                 /* 1 or 2 */
    ltc_invert_plan stage[2];        /* the first exact; the second with the refined light's capacity */
    ltc_invert_config stage_config[2];
    uint32_t total_steps;            /* material steps of all stages */
} ltc_invert_job_plan;

/* Scratch bytes of ltc_invert_job_plan_compute (exact). */
size_t ltc_invert_job_plan_bytes(uint32_t width, uint32_t height, const ltc_invert_job_config *cfg, unsigned workers);
/* The plan of each stage (ltc_invert_plan_compute on the first stage's light; the second stage's the same
 * points with the refined light's capacity). Errors as ltc_invert_plan_compute and
 * ltc_invert_job_config_validate. The scratch arena is rewound. */
ltc_status ltc_invert_job_plan_compute(ltc_invert_job_plan *plan, const ltc_scene *scene, const ltc_invert_view *views,
                                       uint32_t view_count, const ltc_invert_job_config *cfg, const ltc_port *port,
                                       ltc_arena *scratch, ltc_error *err);
/* The same of a source (ltc_invert_view_source), and its scratch bytes (ltc_invert_plan_scratch_bytes: exact;
 * with solver.max_bytes set the sample's counters, so the scene is needed). With solver.max_bytes the plan's
 * sample is chosen so that ltc_invert_job_bytes fits it. */
ltc_status ltc_invert_job_plan_compute_source(ltc_invert_job_plan *plan, const ltc_scene *scene,
                                              const ltc_invert_view_source *views, const ltc_invert_job_config *cfg,
                                              const ltc_port *port, ltc_arena *scratch, ltc_error *err);
size_t ltc_invert_job_plan_scratch_bytes(const ltc_scene *scene, uint32_t width, uint32_t height,
                                         const ltc_invert_job_config *cfg, unsigned workers);
/* Arena bytes of ltc_invert_job_init and everything after it (exact for one stage, an upper bound for two;
 * SIZE_MAX on overflow). */
size_t ltc_invert_job_bytes(const ltc_invert_job_plan *plan, const ltc_invert_job_config *cfg, unsigned workers);

typedef struct ltc_invert_job ltc_invert_job;

/* Set the job up and its first stage's solver (ltc_invert_init), from `arena` (ltc_invert_job_bytes of the plan
 * of the same inputs). The scene, views, mapper and port are borrowed for the job's life. */
ltc_status ltc_invert_job_init(ltc_invert_job **out, const ltc_invert_job_plan *plan, const ltc_scene *scene,
                               const ltc_invert_view *views, uint32_t view_count, const ltc_mapper *mapper,
                               ltc_simd_backend backend, const ltc_invert_job_config *cfg, const ltc_port *port,
                               ltc_arena *arena, ltc_error *err);

ltc_status ltc_invert_job_init_source(ltc_invert_job **out, const ltc_invert_job_plan *plan, const ltc_scene *scene,
                                      const ltc_invert_view_source *views, const ltc_mapper *mapper,
                                      ltc_simd_backend backend, const ltc_invert_job_config *cfg, const ltc_port *port,
                                      ltc_arena *arena, ltc_error *err);

/* One step's figures with where the job is. */
typedef struct ltc_invert_job_progress {
    uint32_t stage;                  /* 1 or 2 */
    uint32_t step, total_steps;      /* material steps of the job done, and planned */
    ltc_invert_progress solver;      /* the stage's own figures (its step counts within the stage) */
} ltc_invert_job_progress;
typedef int (*ltc_invert_job_progress_fn)(void *user, const ltc_invert_job_progress *p);

/* Run until `until` job steps are done (or the end), passing from the first stage to the second when the first
 * is done; progress (may be NULL) after every material step, a nonzero return stopping the run after that step
 * (the state is consistent and can be saved). LTC_OK, or the first failing step's status. */
ltc_status ltc_invert_job_run(ltc_invert_job *job, uint32_t until, ltc_invert_job_progress_fn progress, void *user,
                              ltc_error *err);
int ltc_invert_job_done(const ltc_invert_job *job);
/* job steps done */
uint32_t ltc_invert_job_step(const ltc_invert_job *job);
/* The current stage (1 or 2) and its solver (its results: ltc_invert_textures, ltc_invert_vertex_material,
 * ltc_invert_compare_material, ltc_invert_recovered_mesh, ...) and light (the recovered radiance). */
uint32_t ltc_invert_job_stage(const ltc_invert_job *job);
ltc_invert *ltc_invert_job_solver(const ltc_invert_job *job);
const ltc_light *ltc_invert_job_light(const ltc_invert_job *job);
/* The plan the current stage's solver was made with (for the second stage: of the refined light, exact). */
const ltc_invert_plan *ltc_invert_job_stage_plan(const ltc_invert_job *job);

/* The arena the job needs: ltc_invert_job_bytes until the second stage's light is known, exact after (what a run
 * from the start through both stages peaks at); and the arena's peak so far. */
size_t ltc_invert_job_exact_bytes(const ltc_invert_job *job);
size_t ltc_invert_job_peak_bytes(const ltc_invert_job *job);

/* What the passage to the second stage did (zeros before it). */
typedef struct ltc_invert_job_refinement {
    uint32_t observed_texels, map_texels; /* of the observed map: texels a background pixel saw, and all */
    uint32_t start_level, bisections;     /* of ltc_light_fit_adaptive */
    float fit_rms_relative;               /* the refined light's fit to the map */
} ltc_invert_job_refinement;
void ltc_invert_job_get_refinement(const ltc_invert_job *job, ltc_invert_job_refinement *out);

/* Checkpoints of the whole job: the stage, in the second stage the refined light's topology, and the current
 * solver's state (ltc_invert_state_save), little-endian with a checksum. A job resumed from a saved state (on a
 * job freshly initialised from the same inputs) continues to the same result, bit for bit. */
size_t ltc_invert_job_state_bytes(const ltc_invert_job *job);
ltc_status ltc_invert_job_state_save(const ltc_invert_job *job, void *out, size_t size, ltc_error *err);
/* LTC_ERR_FORMAT for a corrupt, truncated or foreign state (the message says which); LTC_ERR_INVALID_ARG for a
 * job that has run already. After a failed load the job must be initialised again. */
ltc_status ltc_invert_job_state_load(ltc_invert_job *job, const void *data, size_t size, ltc_error *err);

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_INVERT_H */
