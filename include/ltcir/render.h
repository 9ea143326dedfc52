/* ltcir/render.h -- rendering a mesh from a camera under a gradation light: the G-buffer of the view
 * (ltcir/scene.h), optionally the visibility of every light triangle from every surface point (shadows),
 * closed-form LTC shading of the points (ltcir/shade.h) and compositing over the environment.
 *
 * A pixel is  coverage x surface + (1 - coverage) x background  with A = coverage, as in the datasets
 * (docs/conventions.md): coverage from supersample^2 rays per pixel, the surface radiance of the pixel's
 * surface point, the background the environment along the ray through the pixel centre -- the source map
 * when the configuration gives one (read as the configuration's filter says: nearest by default, as Blender
 * shows a map with "Closest" interpolation), else the light itself (its locator).
 *
 * Points are shaded in chunks of LTC_RENDER_CHUNK, so the memory of a frame is known before it starts and
 * does not depend on what the camera sees: ltc_render_frame_bytes is exact. Every step but the compositing of
 * the points (G-buffer, background, visibility, shading) runs through the port over a fixed partition, so
 * results are bitwise the same for any worker count.
 */
#ifndef LTCIR_RENDER_H
#define LTCIR_RENDER_H

#include <stddef.h>
#include <stdint.h>

#include "arena.h"
#include "camera.h"
#include "image.h"
#include "light.h"
#include "mapper.h"
#include "port.h"
#include "scene.h"
#include "shade.h"
#include "simd.h"
#include "status.h"
#include "texture.h"

#ifdef __cplusplus
extern "C" {
#endif

/* surface points shaded per chunk (visibility rows and shading outputs are held for one chunk) */
#define LTC_RENDER_CHUNK 4096u
/* the same with a bounce (the chunk's occluder radiance, 12 bytes per point and light triangle, is held too) */
#define LTC_RENDER_BOUNCE_CHUNK 1024u

typedef struct ltc_render_config {
    unsigned supersample;           /* coverage rays per pixel axis, 1..16 (default 4) */
    unsigned shadows;               /* 1: weight each light triangle by its visibility (default 1) */
    unsigned shadow_rays;           /* rays per (point, light triangle), 1..64 (default 4) */
    const ltc_image *background;    /* equirectangular map shown behind the object, or NULL: the light */
    ltc_equirect_filter background_filter; /* how the map is read (default LTC_EQUIRECT_NEAREST) */
    unsigned bounces;               /* 0 (default) or 1: one bounce of interreflection (needs shadows and
                                       vertex_radiance): where a light triangle is blocked, the blocking surface's
                                       radiance lights the point instead of the light's */
    const float *vertex_radiance;   /* with bounces: 3 floats per vertex of the scene's mesh, what each sends
                                       (ltc_render_vertex_radiance); the blocking surface's radiance is its
                                       barycentric mean at the rays' hits */
} ltc_render_config;

/* The defaults above. */
void ltc_render_config_init(ltc_render_config *cfg);

/* What a frame did. */
typedef struct ltc_render_info {
    uint32_t points;                /* pixels with a surface point */
    uint32_t full_pixels;           /* of those, pixels with coverage 1 */
} ltc_render_info;

/* Exact arena bytes of ltc_render_frame for a width x height view, a light of `triangles` triangles and a port
 * of `workers` workers (the output image not included). SIZE_MAX on overflow. */
size_t ltc_render_frame_bytes(uint32_t width, uint32_t height, size_t triangles, unsigned workers,
                              const ltc_render_config *cfg);

/* Render one frame into `out` (RGBA, the camera's size, allocated by the caller: ltc_image_alloc). The light's
 * locator is needed when cfg->background is NULL (it may be NULL otherwise). Scratch comes from `arena` and
 * is released before returning. LTC_ERR_INVALID_ARG (sizes, configuration, a non-equirectangular background:
 * ltc_equirect_check), LTC_ERR_NOMEM, and the statuses of the steps with their messages. */
ltc_status ltc_render_frame(const ltc_scene *scene, const ltc_camera *camera, const ltc_mapper *mapper,
                            ltc_simd_backend backend, const ltc_light_mesh *light,
                            const ltc_light_locator *locator, const ltc_render_config *cfg, const ltc_port *port,
                            ltc_arena *arena, ltc_image *out, ltc_render_info *info, ltc_error *err);

/* The radiance each vertex of the scene's mesh sends, for a bounce (3 floats per vertex into `radiance`): its
 * diffuse radiance under the light, (1 - m) base x the diffuse integral at the vertex (its normal, its material
 * sampled at its uv as the G-buffer samples a point, seen along its normal), with the vertex's own visibility when
 * cfg->shadows is set. Only the diffuse part is sent: a surface's specular reflection depends on where it is seen
 * from (docs/render.md measures what that leaves out). Vertices that no triangle uses send 0. Exact scratch:
 * ltc_render_vertex_radiance_bytes, released before it returns. */
size_t ltc_render_vertex_radiance_bytes(uint32_t vertex_count, size_t triangles, unsigned workers,
                                        const ltc_render_config *cfg);
ltc_status ltc_render_vertex_radiance(const ltc_scene *scene, const ltc_mapper *mapper, ltc_simd_backend backend,
                                      const ltc_light_mesh *light, const ltc_render_config *cfg, const ltc_port *port,
                                      ltc_arena *arena, float *radiance, ltc_error *err);

/* Points [first, first + count) of a G-buffer as a shading batch (ltcir/shade.h): their shading normals, views
 * and material samples, the outputs rgb[0..2] (count floats each, the caller's) and `visibility` (NULL, or count
 * rows of the light's triangle count: ltc_visibility_compute of the same points). What ltc_render_frame shades
 * chunk by chunk; for callers that time or replace one step of a frame. */
void ltc_render_bind_points(ltc_shade_points *points, const ltc_gbuffer *gb, uint32_t first, uint32_t count,
                            float *const rgb[3], const uint8_t *visibility);

/* The background of a view alone: RGBA with A = 0, the environment along each pixel centre's ray (the map if
 * given, read with `filter`, else the light through its locator). */
ltc_status ltc_render_background(const ltc_camera *camera, const ltc_image *map, ltc_equirect_filter filter,
                                 const ltc_light_locator *locator, ltc_image *out, ltc_error *err);

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_RENDER_H */
