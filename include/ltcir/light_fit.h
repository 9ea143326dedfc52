/* ltcir/light_fit.h -- fitting a gradation light (ltcir/light.h) to an equirectangular environment map, refining
 * its mesh where the map is sharp, and rendering a light back to a map.
 *
 * The fit. The map (ltcir/texture.h's mapping) is taken as piecewise constant: pixel p has radiance m_p over
 * its footprint. Each pixel is cut into s x s sub-cells, equal steps in u and v; a sub-cell's sample is its
 * centre and its weight its exact solid angle (2 pi / (W s)) (sin top - sin bottom), so the weights of a pixel
 * sum to ltc_equirect_pixel_solid_angle. A sample belongs to the one light triangle that contains it (edge sign
 * tests against the unnormalised edge normals v_k x v_k+1, which two triangles sharing an edge compute as exact
 * negatives of each other; a sample exactly on an edge goes to the triangle whose edge normal is
 * lexicographically positive), where the light's radiance is sum_k w_k(u) L_k with
 * w_k(u) = basis[0][k] + basis[1..3][k] . u (ltc_light_gradation_basis). Per channel, the vertex radiances L
 * minimise
 *     sum_samples weight (L_light(u) - m_p)^2  +  eps sum_T Omega_T sum_{edges ab of T} (L_a - L_b)^2 / 3
 * subject to L >= 0: the solid-angle weighted squared error integrated over each pixel's footprint (s x s
 * midpoint rule), plus a tiny smoothness term (eps = `smoothness`, dimensionless: the data term of a
 * triangle is about Omega_T/6 per vertex) that only matters for a vertex none of whose triangles holds a sample
 * (a triangle smaller than the sub-cells); such a vertex gets the mean of its neighbours. The normal equations
 * (a sparse matrix over vertices and their neighbours through shared triangles, in compressed rows) are
 * assembled from per-triangle sums (each triangle sums its own samples: no reduction across tasks, the same
 * bits for any worker count) and solved by projected Gauss-Seidel, x_i <- max(0, x_i - r_i / N_ii) in vertex
 * order, from a lumped first guess (or the light's radiance, `warm_start`), until one sweep changes no value
 * by more than `tolerance` times the magnitude of the terms of its update, (|b_i| + sum_j |N_ij x_j|) / N_ii
 * (at least |x_i|: relative to the value itself where it dominates its row, to what its neighbours feed in
 * where they do, e.g. a dim vertex beside a sun, which is as far as float rounding lets it settle), or
 * `max_sweeps`. The result is exactly non-negative and deterministic. Non-finite map pixels are refused (LTC_ERR_NOT_FINITE naming the pixel); negative ones are
 * fitted as they are (the fit stays >= 0).
 *
 * The refinement (ltc_light_fit_adaptive) has two stages, from an icosphere of `start_level`.
 *
 * 1. The map's edges (`edges`, on by default). The map is piecewise constant, so its edges are runs of pixel
 * boundaries: a boundary is an edge where the squared RGB step across it is at least `edge_threshold` times the
 * map's mean squared radiance (solid-angle weighted); boundaries touching the poles' rows are left out. The edge
 * boundaries form a graph on the pixel corners whose chains (between corners of degree 1, 3 or 4, or closed
 * loops) are cut into straight runs between kept corners: each run within a tolerance of the chain's corners
 * (0: every staircase corner is kept), at most H / 16 pixels (at least 4) long, the midpoint of its great-circle
 * arc within eps / 2 of the straight run's. Every run gets two constrained mesh edges, one on either side of it,
 * eps = 1/(4 max(s, 4)) pixel away (a vertex per sector of each kept corner, on the sector's bisector), so the
 * map's step falls in a strip that no sub-sample reaches and the fit sees a sharp edge exactly where the map has
 * one (the light is continuous across a shared edge, so a step needs two rows of vertices close together). The
 * vertices are inserted into the mesh one by one (an existing vertex of the start mesh within 1.5 pixels is
 * moved onto the point instead; else the triangle holding it is split in three, or the edge it is next to in
 * two), with Lawson's flips toward the spherical Delaunay triangulation, then each constrained edge by flipping
 * away the edges it crosses (Sloan's method); every new triangle must be counter-clockwise with its smallest
 * angle's sine above 1e-4, so the mesh never folds over, and a point or edge that cannot be placed is left out.
 * The edges may take `edge_share` of the vertices the budget leaves after the start level: the threshold is
 * raised 4x at a time (up to 8 times) and the tolerance from 0 to 0.75 and 1.5 pixels until the runs fit,
 * the two in either order (exact runs first, or more of the edges first).
 *
 * 2. Bisection where the fit is worst. Repeatedly: fit, score every triangle by its residual energy sum weight
 * |L_fit - m|^2 (RGB summed), then split the highest-scoring triangle (a max-heap; ties: the lower index), the
 * two halves of every triangle a bisection cuts inheriting half its score each (so a sharp feature can be
 * refined several levels deep in one round), until the triangle count has grown by `growth` (or reached the
 * budget); then refit. A triangle is bisected by Rivara's longest-edge rule: follow the longest-edge propagation
 * path to an edge that is the longest of both its triangles (edges ordered by chord length, ties by vertex
 * indices) and split that edge and both its triangles at the normalised midpoint of the great-circle edge, until
 * the triangle itself has been split. Triangles smaller than `min_pixels` mean pixel solid angles (4 pi / (W H))
 * are not chosen (the map cannot tell more there); refinement stops early when no triangle is left to split. A
 * new vertex starts from the mean of its edge's two radiances (the next fit's warm start).
 *
 * The whole refinement runs for bisection alone and for each distinct choice of the map's edges (at most three
 * runs); the one with the lowest final objective is kept (the earlier on a tie: bisection alone first; the edges
 * only when their objective is below `edge_gain` times bisection's) and, if it was not the last, run again (every
 * run is deterministic). Every step keeps the mesh closed, conforming (no
 * T-junctions; each directed edge has exactly one reverse) and wound counter-clockwise from outside, and adds one
 * vertex and two triangles, so a closed mesh of F triangles has F / 2 + 2 vertices: a budget of K triangles
 * needs exactly ltc_light_refine_capacity(K) (K rounded down to even triangles, K / 2 + 2 vertices).
 *
 * Export. A light rendered to an equirectangular image: each pixel the solid-angle weighted mean of the
 * light's radiance over its s x s sub-cell samples (0 where no triangle contains a sample), alpha 1 in an RGBA
 * image. With s = 1 a map rendered from a light and fitted back at s = 1 recovers the light's vertex radiances
 * to float precision (tests/light/test_light_fit.c).
 *
 * Memory: every function takes its scratch from an arena and releases it before returning; the *_bytes
 * functions give the exact sizes (from an arena at offset 0 aligned to LTC_ARENA_BASE_ALIGN). Threads: the
 * port (NULL: in order on the calling thread); results are bitwise identical for any worker count.
 */
#ifndef LTCIR_LIGHT_FIT_H
#define LTCIR_LIGHT_FIT_H

#include <stddef.h>
#include <stdint.h>

#include "arena.h"
#include "image.h"
#include "light.h"
#include "port.h"
#include "status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The largest s x s sub-sampling per pixel, and the largest sub-sample grid width W s. */
#define LTC_LIGHT_FIT_MAX_SUBSAMPLES 16u
#define LTC_LIGHT_FIT_MAX_GRID (1u << 20)

/* The default sub-sampling of a map `width` pixels wide: 4 up to 512, 2 up to 1024, 1 above. */
unsigned ltc_light_fit_default_subsamples(uint32_t width);

typedef struct ltc_light_fit_options {
    unsigned subsamples;  /* s per pixel axis, 1..LTC_LIGHT_FIT_MAX_SUBSAMPLES; 0: the default for the width */
    float smoothness;     /* eps >= 0 above (default 1e-6) */
    float tolerance;      /* > 0: Gauss-Seidel stops when no value changes by more than tolerance times its
                           * update's magnitude (header comment; default 1e-6) */
    unsigned max_sweeps;  /* >= 1 (default 2000) */
    int warm_start;       /* nonzero: start from the light's radiance (clamped to >= 0) */
} ltc_light_fit_options;

void ltc_light_fit_options_init(ltc_light_fit_options *opt);

typedef struct ltc_light_fit_stats {
    unsigned sweeps;          /* Gauss-Seidel sweeps run */
    int converged;            /* 1 when the last sweep changed no value by more than the tolerance */
    float last_change;        /* the last sweep's largest change relative to its update's magnitude */
    float objective;          /* sum over samples of weight |L_fit - m|^2 (RGB summed) [sr radiance^2] */
    float map_energy;         /* sum over samples of weight |m|^2 */
    float rms_relative;       /* sqrt(objective / map_energy); 0 for a black map */
    size_t samples;           /* W H s^2 */
    size_t samples_covered;   /* samples some triangle contains (all of them for a closed mesh) */
    uint32_t empty_triangles; /* triangles holding no sample */
    uint32_t zero_values;     /* vertex radiance channels the constraint holds at 0 */
} ltc_light_fit_stats;

/* Scratch bytes of ltc_light_fit for a light of these counts on a width x height map with s x s sub-samples
 * (s = 0: the default). Exact; SIZE_MAX on overflow or a size out of range. */
size_t ltc_light_fit_bytes(uint32_t width, uint32_t height, unsigned subsamples, uint32_t vertex_count,
                           uint32_t triangle_count);

/* Fit the radiance of every vertex of `light` (its geometry is kept) to `map` (ltc_equirect_check: 2:1, 3 or
 * 4 channels, linear; the first three channels are fitted). opt NULL: the defaults. triangle_residual (NULL or
 * light->triangle_count floats) gets each triangle's residual energy sum weight |L_fit - m|^2; stats may be
 * NULL. Errors: LTC_ERR_INVALID_ARG (NULL, options out of range, a map that is not 2:1, a light with no
 * triangles or an index out of range), LTC_ERR_NOT_FINITE (a map pixel, named by row and column, or a vertex
 * direction), LTC_ERR_DEGENERATE (a degenerate triangle), LTC_ERR_LIMIT (W s above LTC_LIGHT_FIT_MAX_GRID),
 * LTC_ERR_NOMEM (arena below ltc_light_fit_bytes; the arena and the light are left as they were), LTC_ERR_PORT.
 * On an error the light's radiance is unchanged. */
ltc_status ltc_light_fit(ltc_light *light, const ltc_image *map, const ltc_light_fit_options *opt,
                         const ltc_port *port, ltc_arena *arena, float *triangle_residual,
                         ltc_light_fit_stats *stats, ltc_error *err);

/* ---- refinement under a triangle budget ---------------------------------------------------------------- */

/* start_level: the largest icosphere level with at most budget / 4 triangles (level 0 below 80) */
#define LTC_LIGHT_REFINE_AUTO_LEVEL 0xffffffffu

typedef struct ltc_light_refine_options {
    ltc_light_fit_options fit;
    unsigned start_level; /* 0..LTC_ICOSPHERE_MAX_SUBDIV or LTC_LIGHT_REFINE_AUTO_LEVEL (the default) */
    float growth;         /* > 1: each round grows the triangle count to count * growth (default 1.5) */
    float min_pixels;     /* >= 0: triangles below this many mean pixel solid angles are not chosen (default 0.5) */
    int edges;            /* nonzero (the default): mesh edges on the map's edges first (header comment); 0: bisection
                           * only */
    float edge_threshold; /* > 0: a pixel boundary is a map edge where its squared RGB step is at least this times the
                           * map's mean squared radiance (default 0.02) */
    float edge_share;     /* 0..1: the part of the vertices the budget leaves after the start level that the map's
                           * edges may take (default 0.9) */
    float edge_gain;      /* (0, 1]: the map's edges are kept only when they bring the final objective below this
                           * times bisection's alone (default 0.8) */
} ltc_light_refine_options;

void ltc_light_refine_options_init(ltc_light_refine_options *opt);

/* The capacities a light refined under a budget of `budget` triangles needs (exact: budget rounded down to
 * even triangles and budget / 2 + 2 vertices). */
void ltc_light_refine_capacity(uint32_t budget, uint32_t *vertex_capacity, uint32_t *triangle_capacity);

typedef struct ltc_light_refine_stats {
    unsigned start_level;
    unsigned candidates;         /* refinements run to choose from (bisection alone, and the map's edges chosen two
                                  * ways when they differ) */
    unsigned rounds;             /* fits before the final one */
    uint32_t bisections;         /* edge bisections (each adds 1 vertex and 2 triangles) */
    uint32_t edge_runs;          /* straight runs of the map's edges found (0: none within the allowance) */
    uint32_t edge_vertices;      /* vertices the edge stage added (each adds 2 triangles) */
    uint32_t edge_snapped;       /* vertices of the start mesh it moved onto a map edge instead */
    uint32_t edge_points_failed; /* points it could not place (no usable triangles) */
    uint32_t edge_segments;      /* constrained mesh edges it made (two per run) */
    uint32_t edge_segments_failed; /* constrained edges it could not make */
    float edge_threshold;        /* the threshold the edges were found at (edge_threshold times 4^i) */
    float edge_tolerance;        /* the runs' tolerance in pixels */
    ltc_light_fit_stats fit;     /* of the final fit */
} ltc_light_refine_stats;

/* Scratch bytes of ltc_light_fit_adaptive (exact for any options; the edge stage's graph, W (H + 1) bytes and a few
 * arrays of the vertex capacity, is part of it; SIZE_MAX on overflow or a size out of range). */
size_t ltc_light_refine_bytes(uint32_t width, uint32_t height, unsigned subsamples, uint32_t budget);

/* Replace light's geometry by an icosphere of the start level, put mesh edges on the map's edges, refine it under
 * the budget where the fit's residual is largest and fit the result (see the header comment). light must have been allocated with at
 * least ltc_light_refine_capacity(budget) (its model is kept). triangle_residual: NULL or triangle_capacity
 * floats, the final fit's residual per triangle. Errors as ltc_light_fit, and LTC_ERR_INVALID_ARG for a budget
 * below the start level's triangle count or options out of range, LTC_ERR_LIMIT for a light whose capacity is
 * too small (the light is untouched then). */
ltc_status ltc_light_fit_adaptive(ltc_light *light, const ltc_image *map, uint32_t budget,
                                  const ltc_light_refine_options *opt, const ltc_port *port, ltc_arena *arena,
                                  float *triangle_residual, ltc_light_refine_stats *stats, ltc_error *err);

/* ---- rendering a light to a map, and comparing maps ---------------------------------------------------- */

/* Scratch bytes of ltc_light_mesh_to_equirect / ltc_light_to_equirect for an out image width x height (exact;
 * the second includes the soup ltc_light_to_mesh fills). */
size_t ltc_light_mesh_to_equirect_bytes(size_t triangle_count, uint32_t width, uint32_t height,
                                        unsigned subsamples);
size_t ltc_light_to_equirect_bytes(uint32_t triangle_count, uint32_t width, uint32_t height, unsigned subsamples);

/* Render the soup (or the indexed light) into `out`, an image the caller allocated (2:1, 3 or 4 channels,
 * linear): each pixel the footprint mean over s x s samples (s = 0: the default for out's width), alpha 1.
 * Errors: LTC_ERR_INVALID_ARG, LTC_ERR_LIMIT, LTC_ERR_NOMEM (out untouched), LTC_ERR_PORT. */
ltc_status ltc_light_mesh_to_equirect(const ltc_light_mesh *mesh, unsigned subsamples, const ltc_port *port,
                                      ltc_arena *arena, ltc_image *out, ltc_error *err);
ltc_status ltc_light_to_equirect(const ltc_light *light, unsigned subsamples, const ltc_port *port,
                                 ltc_arena *arena, ltc_image *out, ltc_error *err);

/* How far an equirectangular map is from a reference of the same size (first three channels). */
typedef struct ltc_equirect_error {
    float rms_relative;   /* sqrt(sum_p Omega_p |a_p - r_p|^2 / sum_p Omega_p |r_p|^2) (RGB summed; 0 if r = 0) */
    float max_abs;        /* the largest |a_p - r_p| over pixels and channels */
    float max_relative;   /* max_abs over the reference's largest channel value (0 if that is <= 0) */
    uint32_t max_row, max_col; /* where max_abs is (the first such pixel) */
} ltc_equirect_error;

/* LTC_ERR_INVALID_ARG for maps of different sizes or that fail ltc_equirect_check; LTC_ERR_NOT_FINITE names
 * the first non-finite pixel of either. */
ltc_status ltc_equirect_compare(const ltc_image *a, const ltc_image *reference, ltc_equirect_error *out,
                                ltc_error *err);

/* ---- one call: a light allocated and fitted to a map ---------------------------------------------------- */

/* Arena bytes of ltc_light_from_map (exact, from an arena at offset 0: the light's arrays, which stay, then the
 * fit's scratch, which is released; the peak). SIZE_MAX on overflow or a size out of range. */
size_t ltc_light_from_map_bytes(uint32_t width, uint32_t height, unsigned level, uint32_t budget);
/* Allocate `light` in `arena` and fit it to `map` with the default options: a uniform icosphere of `level`
 * (0..LTC_ICOSPHERE_MAX_SUBDIV) when budget is 0, else the adaptive refinement under `budget` triangles (level
 * ignored). stats may be NULL (for a uniform level only stats->fit is filled). Errors as ltc_light_fit /
 * ltc_light_fit_adaptive; on an error nothing is left allocated. */
ltc_status ltc_light_from_map(ltc_light *light, const ltc_image *map, unsigned level, uint32_t budget,
                              ltc_gradation_model model, const ltc_port *port, ltc_arena *arena,
                              ltc_light_refine_stats *stats, ltc_error *err);

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_LIGHT_FIT_H */
