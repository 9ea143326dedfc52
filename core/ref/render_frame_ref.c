/* core/ref/render_frame_ref.c -- a frame of the Monte Carlo reference: the renderer's G-buffer, each point
 * estimated by ltc__ref_shade_mc_points, shadow rays through the BVH, the renderer's compositing
 * (core/ref/render_ref.h). */
#include <string.h>

#include "ref/render_ref.h"

size_t ltc__ref_render_frame_bytes(uint32_t width, uint32_t height, unsigned workers)
{
    size_t off = 0;
    int k;
    if (workers == 0)
        workers = 1;
    off = ltc_arena_next(off, ltc_gbuffer_bytes(width, height, workers), LTC_ARENA_BASE_ALIGN);
    for (k = 0; k < 3; k++)
        off = ltc_arena_next(off, LTC_RENDER_CHUNK * sizeof(double), 0);
    return ltc_arena_next(off, ltc__ref_shade_mc_points_bytes(LTC_RENDER_CHUNK), LTC_ARENA_BASE_ALIGN);
}

/* V(w) from the BVH: the ray from origin along dir, any hit beyond 0 */
static int bvh_occluded(void *user, const double origin[3], const double dir[3])
{
    const ltc_bvh *bvh = (const ltc_bvh *)user;
    float o[3], d[3];
    int k;
    for (k = 0; k < 3; k++)
        o[k] = (float)origin[k], d[k] = (float)dir[k];
    return ltc_bvh_occluded(bvh, o, d, 0.0f, 3.0e38f);
}

/* the closest surface along the ray, from the BVH and the scene's attributes (ltc_scene_surface) */
static int scene_hit(void *user, const double origin[3], const double dir[3], ltc_surface_point *out)
{
    const ltc_scene *scene = (const ltc_scene *)user;
    float o[3], d[3];
    ltc_ray_hit h;
    int k;
    for (k = 0; k < 3; k++)
        o[k] = (float)origin[k], d[k] = (float)dir[k];
    if (!ltc_bvh_intersect(&scene->bvh, o, d, 0.0f, 3.0e38f, &h))
        return 0;
    ltc_scene_surface(scene, h.triangle, h.b1, h.b2, o, out);
    return 1;
}

ltc_status ltc__ref_render_frame(const ltc_scene *scene, const ltc_camera *camera, const ltc__ref_source *src,
                                 const ltc_light_locator *locator, const ltc__ref_frame_options *opt,
                                 const ltc_port *port, ltc_arena *arena, ltc_image *out, ltc_error *err)
{
    unsigned workers = ltc_port_workers(port);
    ltc__ref_mc_options mc;
    ltc_arena_mark mark;
    ltc_arena gb_arena, mc_arena;
    ltc_gbuffer gb;
    double *rgb[3];
    ltc_status st;
    uint32_t first;
    int k;
    if (!scene || !camera || !src || !opt || !arena || !out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "reference frame: NULL argument");
    if (opt->shadows > 1 || (!opt->background && !locator))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "reference frame: shadows %u (0/1), background %s",
                             opt->shadows, opt->background ? "map" : locator ? "light" : "missing");
    /* the background first (it checks the camera, the output and the map) */
    if ((st = ltc_render_background(camera, opt->background, opt->background_filter, locator, out, err)) != LTC_OK)
        return st;
    mc = opt->mc;
    mc.occluded = opt->shadows ? bvh_occluded : NULL;
    mc.occluded_user = opt->shadows ? (void *)&scene->bvh : NULL;
    mc.ray_offset = opt->shadows ? 1e-4 * (double)scene->scale : 0.0;
    mc.hit = scene_hit;
    mc.hit_user = (void *)scene;
    if (mc.bounces && !opt->shadows)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "reference frame: a bounce needs shadows (the rays that meet "
                                                       "the object)");
    mark = ltc_arena_save(arena);
    st = ltc_arena_split(arena, ltc_gbuffer_bytes(camera->width, camera->height, workers), &gb_arena);
    for (k = 0; st == LTC_OK && k < 3; k++)
        st = ltc_arena_alloc_array(arena, LTC_RENDER_CHUNK, sizeof(double), 0, (void **)&rgb[k]);
    if (st == LTC_OK)
        st = ltc_arena_split(arena, ltc__ref_shade_mc_points_bytes(LTC_RENDER_CHUNK), &mc_arena);
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return ltc_error_set(err, st, "reference frame: %ux%u with %u workers needs %zu arena bytes",
                             (unsigned)camera->width, (unsigned)camera->height, workers, ltc__ref_render_frame_bytes(camera->width, camera->height, workers));
    }
    if ((st = ltc_gbuffer_render(&gb, scene, camera, opt->supersample, port, &gb_arena, err)) != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return st;
    }
    for (first = 0; st == LTC_OK && first < gb.point_count; first += LTC_RENDER_CHUNK) {
        uint32_t count = gb.point_count - first < LTC_RENDER_CHUNK ? gb.point_count - first : LTC_RENDER_CHUNK, p;
        ltc__ref_mc_points pts;
        memset(&pts, 0, sizeof pts);
        pts.count = count;
        for (k = 0; k < 3; k++) {
            pts.position[k] = gb.position[k] + first;
            pts.normal[k] = gb.normal[k] + first;
            pts.geo_normal[k] = gb.geometric_normal[k] + first;
            pts.view[k] = gb.view[k] + first;
            pts.base_color[k] = gb.base_color[k] + first;
            pts.rgb[k] = rgb[k];
        }
        pts.roughness = gb.roughness + first;
        pts.metallic = gb.metallic + first;
        /* a point's random key is its index in the G-buffer, so the noise does not depend on the chunking */
        pts.id = NULL;
        pts.first_id = first;
        ltc_arena_reset(&mc_arena);
        if ((st = ltc__ref_shade_mc_points(src, &mc, &pts, port, &mc_arena, err)) != LTC_OK)
            break;
        for (p = 0; p < count; p++) {
            uint32_t pix = gb.pixel[first + p];
            float *px = out->data + (size_t)pix * 4u, cov = gb.coverage[pix];
            for (k = 0; k < 3; k++)
                px[k] = cov * (float)rgb[k][p] + (1.0f - cov) * px[k];
            px[3] = cov;
        }
    }
    ltc_arena_rewind(arena, mark);
    return st;
}
