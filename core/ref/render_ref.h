/* core/ref/render_ref.h -- internal: an independent Monte Carlo reference of the forward model, in double
 * precision. Not installed; compiled only with LTC_CORE_DOUBLE (core/ref/). docs/render.md ("Monte Carlo
 * reference") has the estimator, its measured variance and speed.
 *
 * The outgoing radiance at a surface point
 *     Lo_c = int_S2 L_c(w) f_c(v, w) max(0, n.w) V(w) dw
 *     f_c  = (1 - metallic) base_c / pi  +  F_c(v.h) D(h) G2(v, w) / (4 (n.v) (n.w))     (glTF, ltcir/ggx.h)
 *     F_c  = F0_c + (1 - F0_c) (1 - v.h)^5,   F0_c = 0.04 (1 - metallic) + base_c metallic
 * is estimated with multiple importance sampling of three strategies, one direction of each per round:
 *     light    the radiance source's own sampling (below)
 *     ggx      visible-normal sampling of the GGX lobe (Heitz 2018; ltc_ggx_sample_d), pdf per solid angle of w
 *     cosine   max(0, n.w)/pi, for the diffuse lobe (left out when (1 - metallic) base = 0)
 * and the balance or power (beta = 2) heuristic over the strategies in use. A round's value is the sum of its
 * strategies' weighted contributions and the estimate the mean over the rounds. Its standard error: with
 * independent rounds, the spread of the round values over sqrt(rounds); with stratified rounds, which are
 * not independent, the rounds are cut into `batches` independent replications (each stratified on its own)
 * and the error is the spread of the batch means over sqrt(batches) (batches - 1 degrees of freedom).
 *
 * Radiance sources (ltc__ref_source, two implementations):
 *   light mesh  a gradation soup (ltcir/light.h) with its locator: a triangle is picked with probability
 *               proportional to its solid angle x (its mean luminance + floor x the light's mean luminance),
 *               then a direction uniformly in its spherical triangle (Arvo 1995): pdf = p_tri / Omega_tri.
 *               The triangles must not overlap (an icosphere's tile the sphere); a direction in none of them
 *               has zero radiance and zero density.
 *   equirect    an equirectangular image (ltcir/texture.h's mapping): a pixel is picked from a 2-D CDF over
 *               pixels proportional to (luminance + floor x mean luminance) x its solid angle, then a
 *               direction uniformly in its solid angle: pdf = P_pixel / Omega_pixel. The radiance is the
 *               pixel's value (NEAREST: the map as piecewise constant, what the CDF samples exactly) or
 *               ltc_equirect_lookup's bilinear value (BILINEAR: the map as the renderer and Blender's
 *               Linear interpolation read it).
 * Luminance is Rec. 709 (0.2126, 0.7152, 0.0722). floor > 0 keeps dark regions sampleable by the light
 * strategy too; the estimator is unbiased for any floor >= 0 while the ggx strategy (and cosine, if any) is
 * in use, since those cover every direction above the horizon.
 *
 * Visibility V(w) comes from a caller callback (NULL: unshadowed, V = 1 and the geometric normal unused,
 * the integral ltc_shade_point approximates). With a callback, a direction below the geometric surface
 * (ng.w <= 0) is occluded by the surface itself, and the callback is asked about the others with origin =
 * position + ray_offset ng. It must be thread-safe when points run through a multi-worker port.
 *
 * Random numbers are counter-based (splitmix64 of (seed, point id, round, dimension)), so every point's
 * result depends only on its inputs, the options and its id: the same bits for any worker count or order.
 * Stratification (on by default): per strategy and batch, the rounds' 2-D samples form a correlated
 * multi-jittered pattern (Kensler 2013) under a random toroidal shift, so that every sample is uniform on
 * [0,1)^2.
 *
 * Conventions: directions are unit (normalised here), world frame; v points from the surface to the eye. A
 * point seen from below its shading normal (n.v <= 0) is black, as in ltc_shade_point.
 */
#ifndef LTC_CORE_REF_RENDER_REF_H
#define LTC_CORE_REF_RENDER_REF_H

#include <stddef.h>
#include <stdint.h>

#include "ltcir/arena.h"
#include "ltcir/image.h"
#include "ltcir/light.h"
#include "ltcir/port.h"
#include "ltcir/render.h"
#include "ltcir/scene.h"
#include "ltcir/shade.h"
#include "ltcir/status.h"

/* ---- counter-based random numbers ------------------------------------------------------------------ */

/* splitmix64's finaliser (a bijection of 64-bit words). */
uint64_t ltc__ref_mix64(uint64_t x);
/* A uniform double in [0, 1) (53 bits) keyed by (seed, point, index, dim): the same for the same key. */
double ltc__ref_rng_u01(uint64_t seed, uint64_t point, uint64_t index, uint32_t dim);

/* ---- spherical triangles (double) ------------------------------------------------------------------ */

/* Solid angle of the spherical triangle abc (directions, any lengths; Van Oosterom-Strackee), >= 0. */
double ltc__ref_sph_tri_solid_angle(const double a[3], const double b[3], const double c[3]);
/* int_T w dw over the spherical triangle abc (either winding). */
void ltc__ref_sph_tri_moment(const double a[3], const double b[3], const double c[3], double m[3]);
/* Arvo's (1995) area-preserving map of (u1, u2) in [0,1]^2 to a direction in the spherical triangle abc
 * (unit vertices): uniform in solid angle. Returns 0 (w unset) for a degenerate triangle, else 1. */
int ltc__ref_sph_tri_sample(const double a[3], const double b[3], const double c[3], double u1, double u2,
                            double w[3]);

/* ---- radiance sources ------------------------------------------------------------------------------- */

/* A radiance source: the environment's radiance and a way to sample directions from it. */
typedef struct ltc__ref_source {
    const void *self;
    /* L(w) into rgb (w unit) and returns the density per steradian with which `sample` produces w. */
    double (*lookup)(const void *self, const double w[3], double rgb[3]);
    /* A unit direction from (u1, u2) in [0,1)^2 into w and its radiance into rgb; returns its density (0: no
     * direction, w and rgb unset). */
    double (*sample)(const void *self, double u1, double u2, double w[3], double rgb[3]);
} ltc__ref_source;

/* L(w) alone and the density alone. */
void ltc__ref_source_radiance(const ltc__ref_source *src, const double w[3], double rgb[3]);
double ltc__ref_source_pdf(const ltc__ref_source *src, const double w[3]);

/* The light mesh: borrows the locator and its soup (both must outlive it; the radiance may change only if
 * the source is initialised again). */
typedef struct ltc__ref_mesh_source {
    const ltc_light_locator *locator;
    const ltc_light_mesh *mesh;
    double *cdf;         /* triangle_count + 1 cumulative selection probabilities, cdf[triangle_count] = 1 */
    double *solid_angle; /* triangle_count */
} ltc__ref_mesh_source;

/* Arena bytes of ltc__ref_mesh_source_init for n triangles (exact, as for ltc_light_mesh_bytes; SIZE_MAX on
 * overflow). */
size_t ltc__ref_mesh_source_bytes(size_t n);
/* Build the selection CDF. floor_rel >= 0 (relative to the light's mean luminance; 0.1 a sensible value); a
 * black light (or all weights zero) is sampled by solid angle. LTC_ERR_INVALID_ARG (NULL, empty mesh, bad
 * floor_rel), LTC_ERR_NOT_FINITE (a non-finite radiance coefficient), LTC_ERR_NOMEM (nothing left allocated). */
ltc_status ltc__ref_mesh_source_init(ltc__ref_mesh_source *ms, const ltc_light_locator *loc, double floor_rel,
                                     ltc_arena *arena, ltc_error *err);
/* The source interface of ms (which must outlive it). */
ltc__ref_source ltc__ref_mesh_source_view(const ltc__ref_mesh_source *ms);
/* Selection probability of triangle t. */
double ltc__ref_mesh_source_prob(const ltc__ref_mesh_source *ms, size_t t);

/* The equirectangular map. */
typedef enum ltc__ref_equirect_filter {
    LTC__REF_EQUIRECT_NEAREST = 0, /* each pixel constant over its solid angle */
    LTC__REF_EQUIRECT_BILINEAR = 1 /* ltc_equirect_lookup */
} ltc__ref_equirect_filter;

typedef struct ltc__ref_equirect_source {
    const ltc_image *image; /* borrowed */
    uint32_t width, height;
    ltc__ref_equirect_filter filter;
    double *row_cdf;         /* height + 1: cumulative row probabilities, row_cdf[height] = 1 */
    double *col_cdf;         /* height x (width + 1): row i's cumulative column probabilities at i (width + 1) */
    double *pixel_solid_angle; /* height: the solid angle of one pixel of each row */
} ltc__ref_equirect_source;

/* Arena bytes of ltc__ref_equirect_source_init for a width x height map (exact; SIZE_MAX on overflow). */
size_t ltc__ref_equirect_source_bytes(uint32_t width, uint32_t height);
/* Build the 2-D CDF. The image must pass ltc_equirect_check. LTC_ERR_INVALID_ARG (NULL, a bad image, bad
 * filter or floor), LTC_ERR_NOT_FINITE (a NaN/Inf pixel), LTC_ERR_NOMEM (nothing left allocated). */
ltc_status ltc__ref_equirect_source_init(ltc__ref_equirect_source *es, const ltc_image *img,
                                         ltc__ref_equirect_filter filter, double floor_rel, ltc_arena *arena,
                                         ltc_error *err);
ltc__ref_source ltc__ref_equirect_source_view(const ltc__ref_equirect_source *es);
/* The pixel (row, column) containing unit direction w, in texture.h's mapping. */
void ltc__ref_equirect_pixel(uint32_t width, uint32_t height, const double w[3], uint32_t *row, uint32_t *col);
/* The probability that `sample` picks pixel (row, col). */
double ltc__ref_equirect_source_prob(const ltc__ref_equirect_source *es, uint32_t row, uint32_t col);

/* ---- the estimator ---------------------------------------------------------------------------------- */

/* V(w): nonzero when the ray from origin along unit dir is blocked. */
typedef int (*ltc__ref_occluded_fn)(void *user, const double origin[3], const double dir[3]);
/* The surface the ray from origin along unit dir meets first (ltc_scene_surface, seen from origin): 1 and *out,
 * or 0 when it meets none. */
typedef int (*ltc__ref_hit_fn)(void *user, const double origin[3], const double dir[3], ltc_surface_point *out);

/* Strategy bits, in the order their samples are drawn within a round. */
enum { LTC__REF_STRATEGY_LIGHT = 1u, LTC__REF_STRATEGY_GGX = 2u, LTC__REF_STRATEGY_COSINE = 4u,
       LTC__REF_STRATEGY_ALL = 7u };
#define LTC__REF_STRATEGIES 3

typedef enum ltc__ref_mis { LTC__REF_MIS_BALANCE = 0, LTC__REF_MIS_POWER = 1 } ltc__ref_mis;

typedef struct ltc__ref_mc_options {
    uint64_t seed;
    uint32_t rounds;           /* >= 2: one direction of each strategy in use per round */
    unsigned strategies;       /* LTC__REF_STRATEGY_* bits; a subset must still cover the integrand */
    ltc__ref_mis heuristic;
    int stratify;              /* 1: multi-jittered 2-D samples over each batch's rounds; 0: independent */
    uint32_t batches;          /* stratified: >= 2 independent replications, dividing rounds */
    ltc__ref_occluded_fn occluded; /* NULL: unshadowed */
    void *occluded_user;
    double ray_offset;         /* >= 0: shadow rays start at position + ray_offset ng */
    unsigned brdf;             /* ltc_brdf_model: the BRDF integrated (ltc_brdf_eval_d) */
    /* Interreflection (with `occluded`): a direction the object blocks carries the radiance the blocking surface
     * sends back toward the point, estimated by this same estimator at the hit with `bounce_rounds` rounds and
     * bounces - 1 (a path of bounces + 1 segments to the light; 0: direct light only). */
    unsigned bounces;
    ltc__ref_hit_fn hit;       /* the closest surface (needed with bounces > 0) */
    void *hit_user;
    uint32_t bounce_rounds;    /* >= 2 (default 2) */
    int bounce_diffuse_only;   /* measurement: the blocking surface's diffuse part alone (default 0) */
} ltc__ref_mc_options;

/* seed 1, 1024 rounds, every strategy, power heuristic, stratified in 16 batches, unshadowed, offset 0, glTF's
 * BRDF, no bounce (2 rounds at a bounce when asked). */
void ltc__ref_mc_options_default(ltc__ref_mc_options *opt);

/* Estimates and standard errors per channel: the total and its two parts (the diffuse part is
 * (1 - metallic) base_c times the clipped-cosine integral of L, ltc_brdf_terms' diffuse times the weight). */
typedef struct ltc__ref_mc_result {
    double rgb[3], rgb_se[3];
    double diffuse[3], diffuse_se[3];
    double specular[3], specular_se[3];
    uint64_t samples; /* directions drawn: rounds x strategies in use (0 for a point seen from below) */
} ltc__ref_mc_result;

/* The MIS weight of strategy i for a direction that strategy j produces with density pdf[j], count[j]
 * directions of strategy j being drawn per round (0: not in use): (c_i p_i)^beta / sum_j (c_j p_j)^beta,
 * beta = 1 (balance) or 2 (power); 0 when c_i p_i = 0. Over the strategies the weights sum to 1. */
double ltc__ref_mis_weight(ltc__ref_mis heuristic, unsigned n, const double count[], const double pdf[],
                           unsigned i);

/* The outgoing radiance of one point. point_id keys its random numbers (the pixel index). ng may be NULL
 * (the shading normal) and is used only with a callback. LTC_ERR_INVALID_ARG (NULL, bad options, material
 * outside [0, 1], no strategy left), LTC_ERR_NOT_FINITE, LTC_ERR_DEGENERATE (a zero normal or view). */
ltc_status ltc__ref_shade_mc(const ltc__ref_source *src, const ltc__ref_mc_options *opt, uint64_t point_id,
                             const double position[3], const double n[3], const double ng[3], const double v[3],
                             const ltc_surface *mat, ltc__ref_mc_result *out, ltc_error *err);

/* ---- many points through a port --------------------------------------------------------------------- */

/* Points in structure-of-arrays form: float inputs as a G-buffer holds them (converted to double, then
 * normalised), double outputs. */
typedef struct ltc__ref_mc_points {
    size_t count;
    const float *position[3];
    const float *normal[3];     /* shading normals */
    const float *geo_normal[3]; /* geometric normals; all three NULL: the shading normals */
    const float *view[3];       /* towards the eye */
    const float *base_color[3];
    const float *roughness;
    const float *metallic;
    const uint64_t *id;         /* point i's random key; NULL: first_id + i */
    uint64_t first_id;
    double *rgb[3];             /* outputs: estimates */
    double *rgb_se[3];          /* standard errors (all NULL: not written) */
    double *diffuse[3];         /* the diffuse part (all NULL: not written) */
    double *specular[3];        /* the specular part (all NULL: not written) */
} ltc__ref_mc_points;

/* Points per task: the fixed partition. */
#define LTC__REF_MC_GRAIN 4u

/* Arena bytes of ltc__ref_shade_mc_points for `count` points (a status per task; exact). */
size_t ltc__ref_shade_mc_points_bytes(size_t count);
/* Shade every point through `port` (NULL: in order on this thread); bitwise the same for any worker count.
 * Allocates ltc__ref_shade_mc_points_bytes from `arena` and releases it. On failing points, returns the
 * status of the first in index order with its index in the message (its outputs are 0; the others are
 * still shaded). */
ltc_status ltc__ref_shade_mc_points(const ltc__ref_source *src, const ltc__ref_mc_options *opt,
                                    const ltc__ref_mc_points *pts, const ltc_port *port, ltc_arena *arena,
                                    ltc_error *err);

/* ---- a frame of the reference ------------------------------------------------------------------------ */

/* As ltc_render_frame, with each surface point estimated by ltc__ref_shade_mc_points under `src` (the light
 * mesh, or the source map for the unfitted environment) instead of the LTC closed form: the same G-buffer,
 * shadow rays through the scene's BVH when `shadows` (origin offset 1e-4 x scene scale along the geometric
 * normal, as ltc_visibility_compute), the same compositing over `background` (or the light through
 * `locator`). Points are estimated in chunks of LTC_RENDER_CHUNK; mc.rounds per point. */
typedef struct ltc__ref_frame_options {
    ltc__ref_mc_options mc;       /* occluded / occluded_user / ray_offset / hit / hit_user are set by the frame
                                     (mc.bounces > 0 needs shadows) */
    unsigned supersample;         /* 1..16 */
    unsigned shadows;             /* 0 or 1 */
    const ltc_image *background;  /* or NULL: the light */
    ltc_equirect_filter background_filter; /* how the map is read (0: nearest, as ltc_render_config's default) */
} ltc__ref_frame_options;

/* Exact arena bytes of ltc__ref_render_frame for a width x height view and `workers` workers. */
size_t ltc__ref_render_frame_bytes(uint32_t width, uint32_t height, unsigned workers);
ltc_status ltc__ref_render_frame(const ltc_scene *scene, const ltc_camera *camera, const ltc__ref_source *src,
                                 const ltc_light_locator *locator, const ltc__ref_frame_options *opt,
                                 const ltc_port *port, ltc_arena *arena, ltc_image *out, ltc_error *err);

#endif
