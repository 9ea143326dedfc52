/* ltcir/light.h -- environment lights as meshes of spherical triangles with gradation (linearly varying) RGB
 * radiance, in two forms:
 *
 *   ltc_light       the indexed form: unit vertex directions shared by the triangles and one RGB radiance per
 *                   vertex. Every triangle's gradation coefficients are a fixed linear function of its three
 *                   vertex radiances (ltc_light_gradation_basis), so anything rendered under the light is
 *                   linear in the vertex radiances: the form an optimiser works on.
 *   ltc_light_mesh  the triangle soup the integration kernels consume: per triangle its three unit vertices
 *                   and, per channel, L(u) = constant + slope . u (ltcir/integrate.h's gradation models).
 *                   ltc_light_to_mesh turns the first into the second.
 *
 * Directions are in the world frame (docs/conventions.md: Z up). Triangles are wound counter-clockwise seen
 * from outside the sphere of directions; the shading kernels integrate them one-sided from the inside (a
 * constant-radiance sphere gives diffuse = specular = that radiance, the test of the winding).
 *
 * Memory: both forms live in an arena; ltc_light_bytes and ltc_light_mesh_bytes give the exact sizes.
 */
#ifndef LTCIR_LIGHT_H
#define LTCIR_LIGHT_H

#include <stddef.h>
#include <stdint.h>

#include "arena.h"
#include "integrate.h"
#include "status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Radiance of the environment in direction d (unit, world frame), written to rgb[3]. */
typedef void (*ltc_radiance_fn)(void *user, const float d[3], float rgb[3]);

/* ---- the triangle soup the kernels consume --------------------------------------------------------- */

/* triangle_count triangles in structure-of-arrays form: vertex[3*k + c][i] is coordinate c of (unit) vertex
 * k of triangle i; channel ch's radiance is L_ch(u) = constant[ch][i] + slope[ch][axis][i] u_axis. */
typedef struct ltc_light_mesh {
    size_t triangle_count;
    ltc_gradation_model model;
    float *vertex[9];
    float *constant[3];
    float *slope[3][3];
} ltc_light_mesh;

/* Arena bytes of a light mesh of n triangles (exact, from an arena at offset 0 aligned to
 * LTC_ARENA_BASE_ALIGN; in general ltc_arena_cost of each of its 21 arrays in order). */
size_t ltc_light_mesh_bytes(size_t n);
/* Allocate the arrays of a light mesh of n triangles (contents undefined). LTC_ERR_NOMEM leaves nothing
 * allocated. */
ltc_status ltc_light_mesh_alloc(ltc_light_mesh *mesh, size_t n, ltc_gradation_model model, ltc_arena *arena,
                                ltc_error *err);

/* Triangles of an icosphere subdivided `subdiv` times: 20 * 4^subdiv (80, 320, 1280 for 1, 2, 3); 0 above
 * LTC_ICOSPHERE_MAX_SUBDIV. Its vertices: 10 * 4^subdiv + 2. */
#define LTC_ICOSPHERE_MAX_SUBDIV 6u
size_t ltc_icosphere_triangles(unsigned subdiv);
size_t ltc_icosphere_vertices(unsigned subdiv);

/* An icosphere light mesh (subdiv 0..6), radiance sampled at the vertices by `radiance` and fitted per
 * triangle with `model`. LTC_ERR_NOMEM if the arena is too small (nothing is left allocated),
 * LTC_ERR_NOT_FINITE if the callback returns a NaN/Inf (the message names the direction). */
ltc_status ltc_light_icosphere(ltc_light_mesh *mesh, unsigned subdiv, ltc_gradation_model model,
                               ltc_radiance_fn radiance, void *user, ltc_arena *arena, ltc_error *err);

/* Radiance of the mesh in direction d (the triangle containing d, by sign tests; 0 outside every triangle).
 * O(n): for references and tests. */
void ltc_light_mesh_radiance(const ltc_light_mesh *mesh, const float d[3], float rgb[3]);

/* ---- finding the triangle of a direction ------------------------------------------------------------ */

/* A bucket index over a soup: the sphere is cut into an equirectangular grid of cells (ltcir/texture.h's
 * mapping) and each cell lists the triangles whose bounding cap reaches it, so finding the triangle that
 * contains a direction tests a handful of triangles instead of all. Built once for a light's geometry; it
 * borrows the soup (which must outlive it, vertices unchanged; the radiance may change). */
typedef struct ltc_light_locator {
    const ltc_light_mesh *mesh;
    uint32_t grid_u, grid_v;   /* cells around the equator and pole to pole */
    uint32_t *cell_start;      /* grid_u * grid_v + 1 offsets into cell_triangles */
    uint32_t *cell_triangles;  /* triangle indices, ascending within a cell */
} ltc_light_locator;

/* Arena bytes of ltc_light_locator_build for a soup of this many triangles (exact: it depends on the count
 * alone, so a light's memory is known before its geometry). SIZE_MAX above 2^31 - 1 triangles. */
size_t ltc_light_locator_bytes(size_t triangle_count);
/* Build the index: the grid has about one cell per triangle, at least 16 x 8, and room for 16 cell entries per
 * triangle and 2 per cell; a mesh whose triangles' bounding caps reach more cells (long, thin triangles) gets a
 * coarser grid, halved until they fit (lookups then test more triangles). LTC_ERR_NOMEM (nothing left
 * allocated), LTC_ERR_LIMIT for more than 2^31 - 1 triangles. */
ltc_status ltc_light_locator_build(ltc_light_locator *loc, const ltc_light_mesh *mesh, ltc_arena *arena,
                                   ltc_error *err);
/* The index of the triangle containing direction d (need not be unit), or -1 when none does (a mesh with a
 * hole, or a zero / non-finite d). A direction on a shared edge belongs to the lowest-numbered triangle of its
 * cell that contains it (edges count as inside). */
long ltc_light_locate(const ltc_light_locator *loc, const float d[3]);
/* The radiance of the located triangle's gradation at d, 0 where none contains it. */
void ltc_light_locator_radiance(const ltc_light_locator *loc, const float d[3], float rgb[3]);

/* ---- the indexed form: shared vertices, radiance per vertex --------------------------------------- */

typedef struct ltc_light {
    uint32_t vertex_count, triangle_count;
    uint32_t vertex_capacity, triangle_capacity; /* what the arrays hold (refinement grows into it) */
    ltc_gradation_model model;
    float *direction;    /* 3 * vertex_capacity: unit direction of vertex i at direction[3 * i] */
    float *radiance;     /* 3 * vertex_capacity: linear RGB radiance of vertex i at radiance[3 * i] */
    uint32_t *triangles; /* 3 * triangle_capacity: vertex indices of triangle t, counter-clockwise from outside */
} ltc_light;

/* Arena bytes of a light with room for the given counts (exact, as for ltc_light_mesh_bytes; SIZE_MAX on
 * overflow). */
size_t ltc_light_bytes(uint32_t vertex_capacity, uint32_t triangle_capacity);
/* Allocate an empty light (counts 0). LTC_ERR_INVALID_ARG for an unknown model, LTC_ERR_NOMEM (nothing left
 * allocated). */
ltc_status ltc_light_alloc(ltc_light *light, uint32_t vertex_capacity, uint32_t triangle_capacity,
                           ltc_gradation_model model, ltc_arena *arena, ltc_error *err);
/* Set the geometry to the icosphere of `subdiv` (the same vertex directions and triangles, in the same order,
 * as ltc_light_icosphere's soup) with shared vertices and zero radiance. LTC_ERR_LIMIT when the capacity is
 * smaller than ltc_icosphere_vertices / ltc_icosphere_triangles. */
ltc_status ltc_light_set_icosphere(ltc_light *light, unsigned subdiv, ltc_error *err);
/* Radiance of every vertex from the callback. LTC_ERR_NOT_FINITE names the first bad direction. */
ltc_status ltc_light_sample(ltc_light *light, ltc_radiance_fn radiance, void *user, ltc_error *err);

/* The linear map from triangle t's three vertex radiances to its gradation coefficients (per channel):
 *     constant = sum_k basis[0][k] L_k,   slope[a] = sum_k basis[1 + a][k] L_k,
 * L_k the radiance of the triangle's vertex k (light->triangles[3 t + k]); it is the model's fit of the unit
 * radiances, so it equals ltc_gradation_fit of the actual radiances up to rounding. LTC_ERR_INVALID_ARG
 * for t out of range, LTC_ERR_DEGENERATE for a degenerate triangle. */
ltc_status ltc_light_gradation_basis(const ltc_light *light, uint32_t t, float basis[4][3], ltc_error *err);

/* Fill the soup `mesh` (allocated for at least light->triangle_count triangles, same model) from the light:
 * triangle t of the soup is triangle t of the light, its coefficients ltc_gradation_fit of the vertex
 * radiances. mesh->triangle_count is set to light->triangle_count. */
ltc_status ltc_light_to_mesh(const ltc_light *light, ltc_light_mesh *mesh, size_t mesh_capacity, ltc_error *err);

/* Check a light: counts within capacities, indices in range, finite unit directions (to 1e-4), finite
 * non-negative radiance, no degenerate triangle. The message names the first offender. */
ltc_status ltc_light_validate(const ltc_light *light, ltc_error *err);

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_LIGHT_H */
