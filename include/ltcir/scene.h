/* ltcir/scene.h -- a mesh ready for rays: a bounding volume hierarchy (SAH), watertight ray-triangle tests,
 * the per-pixel surface samples of a camera view (the G-buffer the renderer shades) and the visibility of
 * each light triangle from each of those samples (self-shadowing).
 *
 * Frames and conventions: docs/conventions.md (world Z up; cameras as in ltcir/camera.h). Everything lives
 * in caller arenas with sizes known before the work starts; results are bitwise the same for any worker
 * count (the BVH is built on one thread, the per-pixel work is a fixed partition through the port).

 */
#ifndef LTCIR_SCENE_H
#define LTCIR_SCENE_H

#include <stddef.h>
#include <stdint.h>

#include "arena.h"
#include "camera.h"
#include "light.h"
#include "mesh.h"
#include "port.h"
#include "status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- BVH ------------------------------------------------------------------------------------------------ */

/* A node: its box and either two children (count == 0: children at `first` and `first + 1`) or a leaf of
 * `count` triangles (bvh.triangle_order[first .. first + count)). Node 0 is the root. */
typedef struct ltc_bvh_node {
    float box_min[3], box_max[3];
    uint32_t first, count;
} ltc_bvh_node;

typedef struct ltc_bvh {
    uint32_t triangle_count, node_count;
    ltc_bvh_node *nodes;        /* node_count used of 2 * triangle_count - 1 allocated */
    uint32_t *triangle_order;   /* the leaves' triangles: indices into the mesh's triangles */
    const float *positions;     /* borrowed from the mesh: 3 floats per vertex */
    const uint32_t *indices;    /* borrowed: 3 vertex indices per triangle */
} ltc_bvh;

/* Arena bytes ltc_bvh_build takes (exact, from an arena at offset 0; the build's scratch is included and
 * released before it returns). SIZE_MAX on overflow. */
size_t ltc_bvh_bytes(uint32_t triangle_count);
/* Build over triangle_count triangles (indices into positions). Binned SAH, leaves of at most 4 triangles,
 * deterministic. Degenerate (zero-area) triangles are kept and never hit. LTC_ERR_NOT_FINITE for a non-finite
 * position, LTC_ERR_INVALID_ARG for an index out of range (vertex_count bounds it), LTC_ERR_NOMEM. */
ltc_status ltc_bvh_build(ltc_bvh *bvh, const float *positions, uint32_t vertex_count, const uint32_t *indices,
                         uint32_t triangle_count, ltc_arena *arena, ltc_error *err);

/* A ray hit: distance t along the (unit) direction, the triangle, barycentrics (b1, b2) of its vertices 1 and 2
 * (vertex 0 has 1 - b1 - b2). */
typedef struct ltc_ray_hit {
    float t;
    uint32_t triangle;
    float b1, b2;
} ltc_ray_hit;

/* The closest hit with t in (t_min, t_max): 1 and *hit, or 0. Watertight (Woop, Benthin, Wald 2013): a ray
 * through a shared edge or vertex of a closed mesh hits at least one of its triangles. Both faces count. */
int ltc_bvh_intersect(const ltc_bvh *bvh, const float origin[3], const float dir[3], float t_min, float t_max,
                      ltc_ray_hit *hit);
/* 1 when any triangle is hit with t in (t_min, t_max) (stops at the first). */
int ltc_bvh_occluded(const ltc_bvh *bvh, const float origin[3], const float dir[3], float t_min, float t_max);

/* ---- scene: a mesh, its BVH, per-triangle data --------------------------------------------------------- */

typedef struct ltc_scene {
    const ltc_mesh *mesh;       /* borrowed */
    ltc_bvh bvh;
    uint32_t *triangle_primitive; /* the primitive of each triangle (for its material) */
    float scale;                /* the bounding box's diagonal (ray offsets are relative to it) */
} ltc_scene;

/* Exact arena bytes of ltc_scene_build for this mesh. */
size_t ltc_scene_bytes(const ltc_mesh *mesh);
/* LTC_ERR_INVALID_ARG for an invalid mesh (ltc_mesh_validate) or one with no triangles. */
ltc_status ltc_scene_build(ltc_scene *scene, const ltc_mesh *mesh, ltc_arena *arena, ltc_error *err);

/* ---- G-buffer: the surface sample of each pixel of a camera view --------------------------------------- */

/* For each pixel: coverage = the fraction of supersample x supersample stratified rays (a regular grid inside
 * the pixel) that hit the mesh; for each pixel with coverage > 0 one surface point, from the ray through the
 * pixel centre when it hits, else from the hitting subsample nearest the centre. Points are in pixel order.
 * Per point (structure of arrays, point_count entries):
 *   position, geometric normal (unit, facing the camera), shading normal (interpolated vertex normals, or the
 *   geometric one; the material's normal map applied when it has one; flipped with the geometric normal),
 *   view (unit, from the point to the camera), uv (texture set 0; 0 without uvs), the material sample (glTF
 *   factors x textures: base colour linear, roughness, metallic, all clamped to [0, 1]), the triangle. */
typedef struct ltc_gbuffer {
    uint32_t width, height, supersample;
    float *coverage;          /* width * height */
    uint32_t point_count;
    uint32_t *pixel;          /* point -> pixel index (row * width + column) */
    float *position[3], *geometric_normal[3], *normal[3], *view[3], *uv[2];
    float *base_color[3], *roughness, *metallic;
    uint32_t *triangle;
} ltc_gbuffer;

/* Exact arena bytes of ltc_gbuffer_render for a width x height view with `workers` workers (room for every
 * pixel to hold a point). */
size_t ltc_gbuffer_bytes(uint32_t width, uint32_t height, unsigned workers);
/* supersample in 1..16. LTC_ERR_INVALID_ARG for a bad camera (ltc_camera_validate), LTC_ERR_NOMEM. */
ltc_status ltc_gbuffer_render(ltc_gbuffer *gb, const ltc_scene *scene, const ltc_camera *camera,
                              unsigned supersample, const ltc_port *port, ltc_arena *arena, ltc_error *err);

/* ---- visibility of light triangles from surface points ------------------------------------------------- */

/* fraction[p * triangle_count + t] in 0..255: 255 x the fraction of `rays` stratified directions over light
 * triangle t (uniform in its solid angle) that leave point p unoccluded. Triangles entirely below the point's
 * geometric horizon are 0 (they contribute nothing). Rays start at the point offset along its geometric
 * normal by 1e-4 x scene scale. */
typedef struct ltc_visibility {
    uint32_t point_count, triangle_count, rays;
    uint8_t *fraction;
} ltc_visibility;

/* Exact arena bytes of ltc_visibility_compute. */
size_t ltc_visibility_bytes(uint32_t point_count, uint32_t triangle_count, unsigned workers);
/* rays in 1..64 per (point, triangle). LTC_ERR_NOMEM, LTC_ERR_INVALID_ARG. */
ltc_status ltc_visibility_compute(ltc_visibility *vis, const ltc_scene *scene, const ltc_gbuffer *gb,
                                  const ltc_light_mesh *light, unsigned rays, const ltc_port *port,
                                  ltc_arena *arena, ltc_error *err);

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_SCENE_H */
