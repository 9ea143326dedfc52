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
#include "brdf.h"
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
 * `count` triangles (bvh.triangle_order[first .. first + count)). Node 0 is the root; a mesh whose triangles
 * are all degenerate has a root leaf of no triangles and an empty box (min > max). */
typedef struct ltc_bvh_node {
    float box_min[3], box_max[3];
    uint32_t first, count;
} ltc_bvh_node;

/* No leaf is deeper than LTC_BVH_MAX_DEPTH (the root has depth 0): the build stops asking the SAH at depth 32
 * and halves ranges from there, and 2^31 triangles halve to leaves of 4 in 29 steps. The traversal keeps one
 * entry per level of its path on a fixed stack of LTC_BVH_STACK entries. */
#define LTC_BVH_MAX_DEPTH 61u
#define LTC_BVH_STACK 64u

typedef struct ltc_bvh {
    uint32_t triangle_count, node_count;
    ltc_bvh_node *nodes;        /* node_count used of 2 * triangle_count - 1 allocated */
    uint32_t *triangle_order;   /* the leaves' triangles: indices into the mesh's triangles; the degenerate
                                   ones follow at [leaf_triangle_count, triangle_count), outside every leaf */
    const float *positions;     /* borrowed from the mesh: 3 floats per vertex */
    const uint32_t *indices;    /* borrowed: 3 vertex indices per triangle */
    uint32_t leaf_triangle_count; /* triangles in the leaves (the non-degenerate ones) */
    uint32_t depth;             /* of the deepest leaf, <= LTC_BVH_MAX_DEPTH */
} ltc_bvh;

/* Arena bytes ltc_bvh_build takes (exact, from an arena at offset 0; the build's scratch is included and
 * released before it returns). SIZE_MAX on overflow, for 0 or more than 2^31 triangles. */
size_t ltc_bvh_bytes(uint32_t triangle_count);
/* Build over triangle_count triangles (indices into positions). Binned SAH (16 bins per axis over the
 * centroid bounds), leaves of at most 4 triangles, on the calling thread, deterministic. Degenerate
 * triangles -- those whose float cross product (v1 - v0) x (v2 - v0) is exactly zero -- are kept at the end of
 * triangle_order, outside every leaf, and never hit. LTC_ERR_INVALID_ARG for no triangles or an index out of
 * range (vertex_count bounds it), LTC_ERR_NOT_FINITE for a non-finite position of a triangle's vertex,
 * LTC_ERR_LIMIT above 2^31 triangles, LTC_ERR_NOMEM (the arena is left as it was). The mesh's positions and
 * indices are borrowed and must outlive the BVH unchanged. */
ltc_status ltc_bvh_build(ltc_bvh *bvh, const float *positions, uint32_t vertex_count, const uint32_t *indices,
                         uint32_t triangle_count, ltc_arena *arena, ltc_error *err);

/* A ray hit: distance t along the (unit) direction, the triangle, barycentrics (b1, b2) of its vertices 1 and 2
 * (vertex 0 has 1 - b1 - b2). (For a direction that is not unit, t is the ray parameter.) */
typedef struct ltc_ray_hit {
    float t;
    uint32_t triangle;
    float b1, b2;
} ltc_ray_hit;

/* The closest hit with t in (t_min, t_max): 1 and *hit, or 0 (*hit untouched). Watertight (Woop, Benthin,
 * Wald 2013): a ray through a shared edge or vertex of a closed mesh hits at least one of its triangles (in
 * builds with LTC_CORE_DOUBLE; without, edge functions that are exactly 0 in float are not re-evaluated in
 * double and such rays may rarely be missed). Both faces count. Of hits at the same t, the first the
 * traversal (near child first) meets is kept: deterministic. */
int ltc_bvh_intersect(const ltc_bvh *bvh, const float origin[3], const float dir[3], float t_min, float t_max,
                      ltc_ray_hit *hit);
/* 1 when any triangle is hit with t in (t_min, t_max) (stops at the first). */
int ltc_bvh_occluded(const ltc_bvh *bvh, const float origin[3], const float dir[3], float t_min, float t_max);
/* The BVH's ray-triangle test on one triangle (for references and tests: bitwise what a leaf computes):
 * 1 and t, b1, b2 in *hit (hit->triangle untouched) when the ray meets triangle (v0, v1, v2) with t in
 * (t_min, t_max), else 0. */
int ltc_ray_triangle(const float origin[3], const float dir[3], const float v0[3], const float v1[3],
                     const float v2[3], float t_min, float t_max, ltc_ray_hit *hit);

/* ---- scene: a mesh, its BVH, per-triangle data --------------------------------------------------------- */

/* triangle_primitive of a triangle that belongs to no primitive (a mesh with primitive_count 0): glTF's
 * default material, the mesh's normals / uvs when it has those arrays */
#define LTC_SCENE_NO_PRIMITIVE UINT32_MAX

typedef struct ltc_scene {
    const ltc_mesh *mesh;       /* borrowed */
    ltc_bvh bvh;
    uint32_t *triangle_primitive; /* the primitive of each triangle (for its material) */
    float scale;                /* the diagonal of the triangles' bounding box (ray offsets are relative to it) */
} ltc_scene;

/* Exact arena bytes of ltc_scene_build for this mesh (SIZE_MAX for NULL, no triangles, an index count that is
 * not a multiple of 3). */
size_t ltc_scene_bytes(const ltc_mesh *mesh);
/* LTC_ERR_INVALID_ARG for an invalid mesh (ltc_mesh_validate: its message follows, e.g. a non-finite
 * position or an index out of range) or one with no triangles; LTC_ERR_NOMEM (the arena is left as it was).
 * The mesh is borrowed and must outlive the scene unchanged. */
ltc_status ltc_scene_build(ltc_scene *scene, const ltc_mesh *mesh, ltc_arena *arena, ltc_error *err);

/* ---- G-buffer: the surface sample of each pixel of a camera view --------------------------------------- */

/* For each pixel: coverage = the fraction of supersample x supersample stratified rays (a regular grid inside
 * the pixel: pixel (i, j)'s subsample (a, b) at image point (j + (b + 1/2) / s, i + (a + 1/2) / s)) that hit
 * the mesh; for each pixel with coverage > 0 one surface point, from the ray through the pixel centre when it
 * hits, else from the hitting subsample nearest the centre (the first in row-major order of the nearest). A
 * pixel whose centre ray hits but none of its subsamples (possible for even supersample) has a point and
 * coverage 0. Points are in pixel order. Per point (structure of arrays, point_count entries):
 *   position (the barycentric interpolation of the hit triangle's vertices), geometric normal (unit, facing
 *   the camera), shading normal (interpolated vertex normals, or the geometric one; the material's normal map
 *   applied when it has one; flipped with the geometric normal), view (unit, from the point to the camera),
 *   uv (texture set 0; 0 without uvs), the material sample (glTF factors x textures x the per-vertex
 *   material: base colour linear, roughness, metallic, each product clamped to [0, 1]), the triangle and
 *   barycentric = (b1, b2), the weights of the triangle's vertices 1 and 2 (vertex 0 has 1 - b1 - b2) with
 *   which every attribute of the point was interpolated.
 * Materials: a primitive's material, glTF's default for material -1. Per-vertex material (ltcir/mesh.h):
 * when the hit primitive has_colors (with no primitive: when the mesh has `colors`), the base colour is
 * multiplied by the interpolated rgb of its vertices' colours (alpha ignored); when it has_roughness_metallic
 * (with no primitive: when the mesh has the array), roughness and metallic by the interpolated vertex values
 * -- with or without uvs (a point without uvs samples no texture: the factors alone are multiplied).
 * Textures are sampled bilinearly with their sampler's wrap modes at the point's set-0 uv (whatever texcoord
 * a reference names) through ltc_texture_sample: base colour RGB (sRGB-decoded when its image is
 * LTC_IMAGE_SRGB; a 1- or 2-channel image is grey), metallic-roughness G = roughness and B = metallic, normal
 * map RGB, the last two always as linear data (whatever their image's encoding flag says). A texture whose
 * image holds no pixels (loaded with LTC_LOAD_SKIP_TEXTURES) is ignored. Alpha (alpha_mode, alpha_cutoff) is ignored: every triangle is opaque.
 * Normal maps (glTF: n = normalize((2 rgb - 1) (scale, scale, 1)) in tangent space, +x along +u, +y towards
 * the image's top) use a per-triangle tangent frame: the tangent dp/du of the triangle's uv mapping made
 * orthogonal to the interpolated normal, the bitangent their cross product with the sign of -dp/dv (the
 * per-face variant of MikkTSpace; no smoothing across triangles). A triangle with a degenerate uv mapping
 * keeps the interpolated normal. */
typedef struct ltc_gbuffer {
    uint32_t width, height, supersample;
    float *coverage;          /* width * height */
    uint32_t point_count;
    uint32_t *pixel;          /* point -> pixel index (row * width + column) */
    float *position[3], *geometric_normal[3], *normal[3], *view[3], *uv[2];
    float *base_color[3], *roughness, *metallic;
    uint32_t *triangle;
    float *barycentric[2];    /* (b1, b2) of the hit triangle */
} ltc_gbuffer;

/* The surface a ray meets: what the G-buffer holds for one point. */
typedef struct ltc_surface_point {
    float position[3];
    float geometric_normal[3]; /* unit, facing the viewer */
    float normal[3];           /* the shading normal (interpolated, normal-mapped), flipped with the geometric one */
    float view[3];             /* unit, from the point to the viewer */
    float uv[2];
    ltc_surface material;      /* glTF factors x textures x the per-vertex material, each clamped to [0, 1] */
} ltc_surface_point;
/* The surface at barycentrics (b1, b2) of the scene's triangle `tri` seen from `eye`, exactly as
 * ltc_gbuffer_render computes a point's attributes (it calls this). tri must be a triangle of the scene. */
void ltc_scene_surface(const ltc_scene *scene, uint32_t tri, float b1, float b2, const float eye[3],
                       ltc_surface_point *out);

/* The material sample of the G-buffer at texture coordinates uv (set 0) for one of the mesh's materials: glTF
 * factors x textures, as above (base colour linear, not clamped), without the per-vertex material. For
 * comparisons with known materials. */
void ltc_material_sample(const ltc_mesh *mesh, const ltc_material *mat, const float uv[2], float base[3],
                         float *roughness, float *metallic);

/* Exact arena bytes of ltc_gbuffer_render for a width x height view with `workers` workers (room for every
 * pixel to hold a point; the scratch, released before the render returns, included; no memory per worker, so
 * the size is the same for every worker count). SIZE_MAX for a zero size or more than 2^32 - 1 pixels. */
size_t ltc_gbuffer_bytes(uint32_t width, uint32_t height, unsigned workers);
/* supersample in 1..16 (LTC_ERR_INVALID_ARG outside). LTC_ERR_INVALID_ARG for a bad camera
 * (ltc_camera_validate, its message follows) or a scene that was not built, LTC_ERR_LIMIT above 2^32 - 1
 * pixels, LTC_ERR_NOMEM (the arena is left as it was). The G-buffer is camera->width x camera->height. */
ltc_status ltc_gbuffer_render(ltc_gbuffer *gb, const ltc_scene *scene, const ltc_camera *camera,
                              unsigned supersample, const ltc_port *port, ltc_arena *arena, ltc_error *err);

/* ---- visibility of light triangles from surface points ------------------------------------------------- */

/* fraction[p * triangle_count + t] in 0..255: round(255 x open / up), where of the `rays` stratified
 * directions over light triangle t (uniform in its solid angle: Arvo 1995, ltc_spherical_triangle_sample of
 * the strata ltc_visibility_stratum, the same for every point) `up` lie above point p's geometric horizon and
 * `open` of those leave p unoccluded. So the fraction is that of the triangle's part above the horizon (the
 * part a horizon-clipped integral counts): 255 for every triangle above the horizon of a point on a convex
 * mesh. Triangles entirely below the horizon (no vertex above it) are 0 and cost no ray (they contribute
 * nothing); a triangle that reaches above the horizon with none of its directions above it gets one ray
 * towards its highest vertex (up = 1). Rays start at the point offset along its geometric normal by
 * 1e-4 x scene scale and reach to infinity; "unoccluded" is ltc_bvh_occluded's answer for that ray.
 *
 * How the answers are found (ltc_visibility_config.method; the fractions are bitwise the same either way):
 *   LTC_VISIBILITY_OCCLUDER_MAP (the default): per point, a cube map of directions (6 x 16 x 16 cells, world
 *     frame) lists what reaches above the point's plane -- far BVH nodes by their boxes' projections, near
 *     triangles by their own -- widened beyond the ray-triangle test's rounding. A direction whose cell is
 *     empty is open without a ray; the others are traced against their cell's list only; a point whose map
 *     is empty (nothing of the mesh above its plane: a convex neighbourhood) gets 255 for every triangle
 *     above its horizon without a ray. A point whose map overflows its list pool is traced as below.
 *   LTC_VISIBILITY_BVH_RAYS: every direction above the horizon through the whole BVH (the reference).
 * Optional closest hits (the light's interreflection): with hit_attribute (hit_channels floats per vertex of
 * the scene's mesh), hit_mean[(p * triangle_count + t) * hit_channels + c] is the mean, over the occluded rays
 * of (p, t), of channel c of the attribute interpolated with the barycentrics of each ray's closest hit (the
 * smallest t; of equal t the lowest triangle index, as ltc_bvh_intersect finds it but for that tie rule), 0
 * where no ray of the pair is occluded. The occluded rays are up - open of the definition above. */
#define LTC_VISIBILITY_MAX_CHANNELS 16u

typedef enum ltc_visibility_method {
    LTC_VISIBILITY_OCCLUDER_MAP = 0, /* the default */
    LTC_VISIBILITY_BVH_RAYS = 1      /* the reference */
} ltc_visibility_method;

typedef struct ltc_visibility_config {
    unsigned rays;                 /* 1..64 per (point, triangle); ltc_visibility_config_init: 4 */
    ltc_visibility_method method;  /* ltc_visibility_config_init: LTC_VISIBILITY_OCCLUDER_MAP */
    const float *hit_attribute;    /* optional (NULL): hit_channels floats per vertex of the scene's mesh */
    unsigned hit_channels;         /* 1..LTC_VISIBILITY_MAX_CHANNELS with hit_attribute */
} ltc_visibility_config;

/* What the work took (integers summed over the workers: the same for any worker count). */
typedef struct ltc_visibility_stats {
    uint64_t directions;      /* directions above the horizon decided one by one (points with an empty map
                                 are decided per triangle and not counted) */
    uint64_t traced;          /* of those, traced: through the whole BVH or a cell's list */
    uint64_t points_empty;    /* points whose map was empty */
    uint64_t points_fallback; /* points traced through the whole BVH because their map overflowed */
    uint64_t map_entries;     /* list entries over all maps */
    uint64_t map_nodes;       /* BVH nodes visited building the maps */
} ltc_visibility_stats;

typedef struct ltc_visibility {
    uint32_t point_count, triangle_count, rays;
    uint8_t *fraction;
    unsigned hit_channels;    /* 0 without a hit attribute */
    float *hit_mean;          /* point_count x triangle_count x hit_channels, or NULL */
    ltc_visibility_stats stats;
} ltc_visibility;

/* Defaults: 4 rays, the occluder map, no hit attribute. */
void ltc_visibility_config_init(ltc_visibility_config *cfg);
/* Exact arena bytes of ltc_visibility_compute (the fractions, one byte per pair, then -- released before it
 * returns -- the directions of every light triangle with their cells, 14 bytes each, sized for 64 rays so that
 * the figure holds for any rays: 896 bytes per light triangle, and each worker's occluder map and counters,
 * 137 536 bytes); `workers` is ltc_port_workers of the port it runs on. SIZE_MAX on overflow. */
size_t ltc_visibility_bytes(uint32_t point_count, uint32_t triangle_count, unsigned workers);
/* rays in 1..64 per (point, triangle); the default method. Reads the G-buffer's point_count, position and
 * geometric_normal only. LTC_ERR_INVALID_ARG for rays out of range, NULL arrays, a scene that was not built or
 * a zero light vertex, LTC_ERR_NOT_FINITE for a non-finite light vertex, LTC_ERR_NOMEM (the arena is left as
 * it was). */
ltc_status ltc_visibility_compute(ltc_visibility *vis, const ltc_scene *scene, const ltc_gbuffer *gb,
                                  const ltc_light_mesh *light, unsigned rays, const ltc_port *port,
                                  ltc_arena *arena, ltc_error *err);
/* Exact arena bytes of ltc_visibility_compute_config (as above with the direction table for cfg->rays, and
 * the hit means, 4 x hit_channels bytes per pair, when cfg has a hit attribute); SIZE_MAX for a NULL or invalid
 * cfg or on overflow. */
size_t ltc_visibility_config_bytes(uint32_t point_count, uint32_t triangle_count, unsigned workers,
                                   const ltc_visibility_config *cfg);
/* As ltc_visibility_compute with cfg's rays, method and hit attribute; also LTC_ERR_INVALID_ARG for an unknown
 * method or hit_channels out of range, LTC_ERR_NOT_FINITE for a non-finite attribute value (the vertex and
 * channel named). */
ltc_status ltc_visibility_compute_config(ltc_visibility *vis, const ltc_scene *scene, const ltc_gbuffer *gb,
                                         const ltc_light_mesh *light, const ltc_visibility_config *cfg,
                                         const ltc_port *port, ltc_arena *arena, ltc_error *err);

/* Stratum k (0 <= k < rays) of the visibility directions: u1 = (k + 1/2) / rays, u2 = (radical inverse in
 * base 2 of k, over the smallest power of two m >= rays) + 1 / (2 m) (a centred Hammersley set). */
void ltc_visibility_stratum(unsigned rays, unsigned k, float *u1, float *u2);
/* Arvo's map of (u1, u2) in [0, 1]^2 to a unit direction in the spherical triangle (a, b, c) (unit vertices,
 * either winding), uniform in solid angle for uniform (u1, u2); in float. A degenerate triangle gives the
 * normalised sum of its vertices. */
void ltc_spherical_triangle_sample(const float a[3], const float b[3], const float c[3], float u1, float u2,
                                   float out[3]);

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_SCENE_H */
