/* core/render.c -- one frame: G-buffer, visibility, LTC shading, compositing (include/ltcir/render.h). */
#include <string.h>

#include "ltcir/render.h"
#include "ltcir/shade.h"
#include "ltcir/texture.h"

void ltc_render_config_init(ltc_render_config *cfg)
{
    if (!cfg)
        return;
    memset(cfg, 0, sizeof *cfg);
    cfg->supersample = 4;
    cfg->shadows = 1;
    cfg->shadow_rays = 4;
    cfg->background = NULL;
    cfg->background_filter = LTC_EQUIRECT_NEAREST;
}

/* the layout: the G-buffer's arena, three output arrays of a chunk, the chunk's visibility arena (shadows),
 * the shading batch's arena -- each component carved at a fixed size, so the total does not depend on what
 * the camera sees */
typedef struct frame_sizes {
    size_t gbuffer, visibility, batch;
} frame_sizes;

static frame_sizes sizes_of(uint32_t width, uint32_t height, size_t triangles, unsigned workers,
                            const ltc_render_config *cfg)
{
    frame_sizes s;
    s.gbuffer = ltc_gbuffer_bytes(width, height, workers);
    s.visibility = cfg->shadows ? ltc_visibility_bytes(LTC_RENDER_CHUNK, (uint32_t)triangles, workers) : 0;
    s.batch = ltc_shade_batch_bytes(LTC_RENDER_CHUNK, triangles, workers);
    return s;
}

size_t ltc_render_frame_bytes(uint32_t width, uint32_t height, size_t triangles, unsigned workers,
                              const ltc_render_config *cfg)
{
    frame_sizes s;
    size_t off = 0;
    int k;
    if (!cfg || triangles > UINT32_MAX)
        return SIZE_MAX;
    if (workers == 0)
        workers = 1;
    s = sizes_of(width, height, triangles, workers, cfg);
    off = ltc_arena_next(off, s.gbuffer, LTC_ARENA_BASE_ALIGN);
    for (k = 0; k < 3; k++)
        off = ltc_arena_next(off, LTC_RENDER_CHUNK * sizeof(float), 0);
    if (cfg->shadows)
        off = ltc_arena_next(off, s.visibility, LTC_ARENA_BASE_ALIGN);
    return ltc_arena_next(off, s.batch, LTC_ARENA_BASE_ALIGN);
}

static void background_at(const ltc_camera *camera, const ltc_image *map, ltc_equirect_filter filter,
                          const ltc_light_locator *locator, uint32_t row, uint32_t col, float rgb[3])
{
    float o[3], d[3];
    ltc_camera_ray(camera, (float)col + 0.5f, (float)row + 0.5f, o, d);
    if (map && filter == LTC_EQUIRECT_BILINEAR)
        ltc_equirect_lookup(map, d, rgb);
    else if (map)
        ltc_equirect_lookup_nearest(map, d, rgb);
    else
        ltc_light_locator_radiance(locator, d, rgb);
}

static ltc_status check_output(const ltc_camera *camera, const ltc_image *out, const char *what, ltc_error *err)
{
    if (!out || !out->data || out->channels != 4 || out->width != camera->width || out->height != camera->height)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "%s: the output must be an RGBA %ux%u image", what,
                             (unsigned)camera->width, (unsigned)camera->height);
    return LTC_OK;
}

/* pixels per task of the background: a fixed partition of the frame's pixels, so the frame is the same for any
 * worker count (each pixel is computed alone) */
#define BACKGROUND_GRAIN 1024u

typedef struct background_job {
    const ltc_camera *camera;
    const ltc_image *map;
    ltc_equirect_filter filter;
    const ltc_light_locator *locator;
    ltc_image *out;
} background_job;

static void background_task(void *arg, size_t task, unsigned worker)
{
    const background_job *j = (const background_job *)arg;
    uint32_t W = j->camera->width;
    size_t begin, end, p;
    (void)worker;
    ltc_partition_range((size_t)W * j->camera->height, BACKGROUND_GRAIN, task, &begin, &end);
    for (p = begin; p < end; p++) {
        float *px = j->out->data + p * 4u;
        background_at(j->camera, j->map, j->filter, j->locator, (uint32_t)(p / W), (uint32_t)(p % W), px);
        px[3] = 0.0f;
    }
}

/* the background through the port, the inputs checked already (the frame checks the map once) */
static ltc_status background_run(const ltc_camera *camera, const ltc_image *map, ltc_equirect_filter filter,
                                 const ltc_light_locator *locator, const ltc_port *port, ltc_image *out,
                                 ltc_error *err)
{
    background_job j;
    size_t tasks = ltc_partition_count((size_t)camera->width * camera->height, BACKGROUND_GRAIN);
    ltc_status st;
    if (filter != LTC_EQUIRECT_NEAREST && filter != LTC_EQUIRECT_BILINEAR)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "render background: unknown filter %d", (int)filter);
    j.camera = camera, j.map = map, j.filter = filter, j.locator = locator, j.out = out;
    if ((st = ltc_port_run(port, tasks, background_task, &j)) != LTC_OK)
        return ltc_error_set(err, st, "render background: the port failed to run %zu tasks", tasks);
    return LTC_OK;
}

ltc_status ltc_render_background(const ltc_camera *camera, const ltc_image *map, ltc_equirect_filter filter,
                                 const ltc_light_locator *locator, ltc_image *out, ltc_error *err)
{
    ltc_status st;
    if (!camera || (!map && !locator))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "render background: NULL camera, or neither map nor light");
    if ((st = ltc_camera_validate(camera, err)) != LTC_OK || (st = check_output(camera, out, "render background", err)))
        return st;
    if (map && (st = ltc_equirect_check(map, err)) != LTC_OK)
        return st;
    return background_run(camera, map, filter, locator, NULL, out, err);
}

/* a view of points [first, first + count) of a G-buffer */
static ltc_gbuffer gbuffer_slice(const ltc_gbuffer *gb, uint32_t first, uint32_t count)
{
    ltc_gbuffer s = *gb;
    int k;
    s.point_count = count;
    s.pixel = gb->pixel + first;
    for (k = 0; k < 3; k++) {
        s.position[k] = gb->position[k] + first;
        s.geometric_normal[k] = gb->geometric_normal[k] + first;
        s.normal[k] = gb->normal[k] + first;
        s.view[k] = gb->view[k] + first;
        s.base_color[k] = gb->base_color[k] + first;
    }
    s.uv[0] = gb->uv[0] + first;
    s.uv[1] = gb->uv[1] + first;
    s.roughness = gb->roughness + first;
    s.metallic = gb->metallic + first;
    s.barycentric[0] = gb->barycentric[0] + first;
    s.barycentric[1] = gb->barycentric[1] + first;
    s.triangle = gb->triangle + first;
    return s;
}

void ltc_render_bind_points(ltc_shade_points *points, const ltc_gbuffer *gb, uint32_t first, uint32_t count,
                            float *const rgb[3], const uint8_t *visibility)
{
    int k;
    memset(points, 0, sizeof *points);
    points->count = count;
    for (k = 0; k < 3; k++) {
        points->normal[k] = gb->normal[k] + first;
        points->view[k] = gb->view[k] + first;
        points->base_color[k] = gb->base_color[k] + first;
        points->rgb[k] = rgb[k];
    }
    points->roughness = gb->roughness + first;
    points->metallic = gb->metallic + first;
    points->visibility = visibility;
}

ltc_status ltc_render_frame(const ltc_scene *scene, const ltc_camera *camera, const ltc_mapper *mapper,
                            ltc_simd_backend backend, const ltc_light_mesh *light,
                            const ltc_light_locator *locator, const ltc_render_config *cfg, const ltc_port *port,
                            ltc_arena *arena, ltc_image *out, ltc_render_info *info, ltc_error *err)
{
    unsigned workers = ltc_port_workers(port);
    ltc_arena_mark mark;
    ltc_arena gb_arena, vis_arena, batch_arena;
    ltc_gbuffer gb;
    float *rgb[3];
    frame_sizes sz;
    ltc_status st;
    uint32_t first;
    size_t p;
    int k;
    if (!scene || !camera || !mapper || !light || !cfg || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "render: NULL argument");
    if ((st = ltc_camera_validate(camera, err)) != LTC_OK || (st = check_output(camera, out, "render", err)))
        return st;
    if (cfg->supersample < 1 || cfg->supersample > 16 || cfg->shadows > 1 ||
        (cfg->shadows && (cfg->shadow_rays < 1 || cfg->shadow_rays > 64)))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                             "render: supersample %u (1..16), shadows %u (0/1), shadow rays %u (1..64)",
                             cfg->supersample, cfg->shadows, cfg->shadow_rays);
    if (cfg->background && (st = ltc_equirect_check(cfg->background, err)) != LTC_OK)
        return st;
    if (!cfg->background && !locator)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "render: no background map and no light locator");
    sz = sizes_of(camera->width, camera->height, light->triangle_count, workers, cfg);
    mark = ltc_arena_save(arena);
    st = ltc_arena_split(arena, sz.gbuffer, &gb_arena);
    for (k = 0; st == LTC_OK && k < 3; k++)
        st = ltc_arena_alloc_array(arena, LTC_RENDER_CHUNK, sizeof(float), 0, (void **)&rgb[k]);
    if (st == LTC_OK && cfg->shadows)
        st = ltc_arena_split(arena, sz.visibility, &vis_arena);
    if (st == LTC_OK)
        st = ltc_arena_split(arena, sz.batch, &batch_arena);
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return ltc_error_set(err, st, "render: a %ux%u frame with %zu light triangles and %u workers needs %zu arena bytes",
                             (unsigned)camera->width, (unsigned)camera->height, light->triangle_count, workers,
                             ltc_render_frame_bytes(camera->width, camera->height, light->triangle_count, workers, cfg));
    }
    if ((st = ltc_gbuffer_render(&gb, scene, camera, cfg->supersample, port, &gb_arena, err)) != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return st;
    }
    /* the background everywhere, then the surface composited over it */
    if ((st = background_run(camera, cfg->background, cfg->background_filter, locator, port, out, err)) != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return st;
    }
    if (info) {
        info->points = gb.point_count;
        info->full_pixels = 0;
    }
    for (first = 0; first < gb.point_count; first += LTC_RENDER_CHUNK) {
        uint32_t count = gb.point_count - first < LTC_RENDER_CHUNK ? gb.point_count - first : LTC_RENDER_CHUNK;
        ltc_gbuffer part = gbuffer_slice(&gb, first, count);
        ltc_visibility vis;
        ltc_shade_points pts;
        if (cfg->shadows) {
            ltc_arena_reset(&vis_arena);
            st = ltc_visibility_compute(&vis, scene, &part, light, cfg->shadow_rays, port, &vis_arena, err);
            if (st != LTC_OK)
                break;
        }
        ltc_render_bind_points(&pts, &gb, first, count, rgb, cfg->shadows ? vis.fraction : NULL);
        ltc_arena_reset(&batch_arena);
        if ((st = ltc_shade_batch(mapper, light, backend, &pts, port, &batch_arena, err)) != LTC_OK)
            break;
        for (p = 0; p < count; p++) {
            uint32_t pix = part.pixel[p];
            float *px = out->data + (size_t)pix * 4u, cov = gb.coverage[pix];
            for (k = 0; k < 3; k++)
                px[k] = cov * rgb[k][p] + (1.0f - cov) * px[k];
            px[3] = cov;
            if (info && cov >= 1.0f)
                info->full_pixels++;
        }
    }
    ltc_arena_rewind(arena, mark);
    return st;
}
