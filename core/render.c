/* core/render.c -- one frame: G-buffer, visibility, LTC shading, compositing (include/ltcir/render.h). */
#include <string.h>

#include "ltcir/render.h"
#include "ltcir/shade.h"
#include "ltcir/texture.h"
#include "vec.h"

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

static uint32_t chunk_of(const ltc_render_config *cfg)
{
    return cfg->bounces ? LTC_RENDER_BOUNCE_CHUNK : LTC_RENDER_CHUNK;
}

/* the visibility configuration of a chunk: the frame's rays, and with a bounce the vertices' radiance */
static void vis_config(const ltc_render_config *cfg, ltc_visibility_config *vc)
{
    ltc_visibility_config_init(vc);
    vc->rays = cfg->shadow_rays;
    if (cfg->bounces) {
        vc->hit_attribute = cfg->vertex_radiance;
        vc->hit_channels = 3;
    }
}

static frame_sizes sizes_of(uint32_t width, uint32_t height, size_t triangles, unsigned workers,
                            const ltc_render_config *cfg)
{
    frame_sizes s;
    ltc_visibility_config vc;
    const uint32_t chunk = chunk_of(cfg);
    s.gbuffer = ltc_gbuffer_bytes(width, height, workers);
    vis_config(cfg, &vc);
    if (cfg->bounces && !vc.hit_attribute) {
        static const float sizes_only = 0.0f; /* the sizes need the channels alone, not the values */
        vc.hit_attribute = &sizes_only;
    }
    s.visibility = cfg->shadows ? ltc_visibility_config_bytes(chunk, (uint32_t)triangles, workers, &vc) : 0;
    s.batch = ltc_shade_batch_bytes(chunk, triangles, workers);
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
        off = ltc_arena_next(off, chunk_of(cfg) * sizeof(float), 0);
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
    uint32_t first, chunk;
    size_t p;
    int k;
    ltc_visibility_config vc;
    if (!scene || !camera || !mapper || !light || !cfg || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "render: NULL argument");
    chunk = chunk_of(cfg);
    vis_config(cfg, &vc);
    if ((st = ltc_camera_validate(camera, err)) != LTC_OK || (st = check_output(camera, out, "render", err)))
        return st;
    if (cfg->supersample < 1 || cfg->supersample > 16 || cfg->shadows > 1 ||
        (cfg->shadows && (cfg->shadow_rays < 1 || cfg->shadow_rays > 64)))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                             "render: supersample %u (1..16), shadows %u (0/1), shadow rays %u (1..64)",
                             cfg->supersample, cfg->shadows, cfg->shadow_rays);
    if (cfg->bounces > 1 || (cfg->bounces && (!cfg->shadows || !cfg->vertex_radiance)))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                             "render: bounces %u (0 or 1; a bounce needs shadows and the vertices' radiance)",
                             cfg->bounces);
    if (cfg->background && (st = ltc_equirect_check(cfg->background, err)) != LTC_OK)
        return st;
    if (!cfg->background && !locator)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "render: no background map and no light locator");
    sz = sizes_of(camera->width, camera->height, light->triangle_count, workers, cfg);
    mark = ltc_arena_save(arena);
    st = ltc_arena_split(arena, sz.gbuffer, &gb_arena);
    for (k = 0; st == LTC_OK && k < 3; k++)
        st = ltc_arena_alloc_array(arena, chunk, sizeof(float), 0, (void **)&rgb[k]);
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
    for (first = 0; first < gb.point_count; first += chunk) {
        uint32_t count = gb.point_count - first < chunk ? gb.point_count - first : chunk;
        ltc_gbuffer part = gbuffer_slice(&gb, first, count);
        ltc_visibility vis;
        ltc_shade_points pts;
        if (cfg->shadows) {
            ltc_arena_reset(&vis_arena);
            st = ltc_visibility_compute_config(&vis, scene, &part, light, &vc, port, &vis_arena, err);
            if (st != LTC_OK)
                break;
        }
        ltc_render_bind_points(&pts, &gb, first, count, rgb, cfg->shadows ? vis.fraction : NULL);
        if (cfg->bounces)
            pts.occluder = vis.hit_mean;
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

/* ---- the vertices' radiance, for a bounce ----------------------------------------------------------------- */

#define VERTEX_GRAIN 64u

typedef struct vertex_job {
    const ltc_mapper *mapper;
    const ltc_light_mesh *light;
    ltc_simd_backend backend;
    const ltc_gbuffer *gb;      /* the chunk's vertices as points */
    const uint8_t *visibility;  /* or NULL */
    const uint32_t *used;       /* per point of the chunk: 0 for a vertex no triangle uses */
    ltc_arena *scratch;         /* per worker */
    ltc_status *status;         /* per task */
    float *out;                 /* 3 per vertex of the chunk */
} vertex_job;

static void vertex_task(void *arg, size_t task, unsigned worker)
{
    vertex_job *j = (vertex_job *)arg;
    size_t b, e, i;
    ltc_status st = LTC_OK;
    ltc_partition_range(j->gb->point_count, VERTEX_GRAIN, task, &b, &e);
    for (i = b; i < e && st == LTC_OK; i++) {
        float n[3], v[3], rgb[3];
        ltc_surface m;
        ltc_brdf_terms t;
        int k;
        for (k = 0; k < 3; k++)
            j->out[3u * i + (size_t)k] = 0.0f;
        if (!j->used[i])
            continue;
        for (k = 0; k < 3; k++) {
            n[k] = j->gb->normal[k][i];
            v[k] = j->gb->view[k][i];
            m.base_color[k] = j->gb->base_color[k][i];
        }
        m.roughness = j->gb->roughness[i];
        m.metallic = j->gb->metallic[i];
        st = ltc_shade_point_visible(j->mapper, j->light, j->backend, n, v, &m,
                                     j->visibility ? j->visibility + i * j->light->triangle_count : NULL,
                                     &j->scratch[worker], rgb, &t, NULL);
        for (k = 0; st == LTC_OK && k < 3; k++)
            j->out[3u * i + (size_t)k] = (1.0f - m.metallic) * m.base_color[k] * t.diffuse[k];
    }
    j->status[task] = st;
}

/* the scratch, in its order: the vertex -> corner map, the chunk's point arrays, its visibility, the workers'
 * shading scratch and the task statuses */
#define VERTEX_ARRAYS 17 /* position, geometric normal, normal, view, base colour: 15; roughness, metallic */
static size_t vertex_layout(uint32_t V, size_t T, unsigned workers, const ltc_render_config *cfg, size_t *vis_bytes)
{
    size_t off = 0, chunk = LTC_RENDER_CHUNK, w;
    ltc_visibility_config vc;
    int k;
    ltc_visibility_config_init(&vc);
    vc.rays = cfg->shadow_rays;
    off = ltc_arena_next(off, (size_t)V * sizeof(uint32_t), 0); /* corners */
    off = ltc_arena_next(off, chunk * sizeof(uint32_t), 0);     /* used */
    for (k = 0; k < VERTEX_ARRAYS; k++)
        off = ltc_arena_next(off, chunk * sizeof(float), 0);
    *vis_bytes = cfg->shadows ? ltc_visibility_config_bytes((uint32_t)chunk, (uint32_t)T, workers, &vc) : 0;
    if (cfg->shadows)
        off = ltc_arena_next(off, *vis_bytes, LTC_ARENA_BASE_ALIGN);
    off = ltc_arena_next(off, (size_t)workers * sizeof(ltc_arena), 0);
    for (w = 0; w < workers; w++)
        off = ltc_arena_next(off, ltc_shade_scratch_bytes(T), LTC_ARENA_BASE_ALIGN);
    return ltc_arena_next(off, ltc_partition_count(chunk, VERTEX_GRAIN) * sizeof(ltc_status), 0);
}

size_t ltc_render_vertex_radiance_bytes(uint32_t vertex_count, size_t triangles, unsigned workers,
                                        const ltc_render_config *cfg)
{
    size_t vb;
    if (!cfg || triangles > UINT32_MAX || vertex_count == 0)
        return SIZE_MAX;
    return vertex_layout(vertex_count, triangles, workers ? workers : 1u, cfg, &vb);
}

/* vertex vi as a point: a corner of its first triangle, seen along its normal (the diffuse lobe at normal
 * incidence) */
static void vertex_point(const ltc_scene *scene, uint32_t vi, uint32_t corner, ltc_gbuffer *gb, uint32_t i)
{
    const ltc_mesh *mesh = scene->mesh;
    const uint32_t tri = corner / 3u, *ix = mesh->indices + 3u * (size_t)tri;
    const float *p0 = mesh->positions + 3u * (size_t)ix[0], *p1 = mesh->positions + 3u * (size_t)ix[1];
    const float *p2 = mesh->positions + 3u * (size_t)ix[2];
    float e1[3], e2[3], nrm[3], eye[3], b1 = corner % 3u == 1u ? 1.0f : 0.0f, b2 = corner % 3u == 2u ? 1.0f : 0.0f;
    ltc_surface_point sp;
    int k;
    for (k = 0; k < 3; k++)
        e1[k] = p1[k] - p0[k], e2[k] = p2[k] - p0[k];
    ltc__cross3(e1, e2, nrm);
    if (mesh->normals)
        for (k = 0; k < 3; k++)
            nrm[k] = mesh->normals[3u * (size_t)vi + (unsigned)k];
    if (!ltc__normalize3(nrm, nrm))
        nrm[0] = 0.0f, nrm[1] = 0.0f, nrm[2] = 1.0f;
    for (k = 0; k < 3; k++)
        eye[k] = mesh->positions[3u * (size_t)vi + (unsigned)k] + scene->scale * nrm[k];
    ltc_scene_surface(scene, tri, b1, b2, eye, &sp);
    for (k = 0; k < 3; k++) {
        gb->position[k][i] = sp.position[k];
        gb->geometric_normal[k][i] = sp.geometric_normal[k];
        gb->normal[k][i] = sp.normal[k];
        gb->view[k][i] = sp.normal[k];
        gb->base_color[k][i] = sp.material.base_color[k];
    }
    gb->roughness[i] = sp.material.roughness;
    gb->metallic[i] = sp.material.metallic;
}

ltc_status ltc_render_vertex_radiance(const ltc_scene *scene, const ltc_mapper *mapper, ltc_simd_backend backend,
                                      const ltc_light_mesh *light, const ltc_render_config *cfg, const ltc_port *port,
                                      ltc_arena *arena, float *radiance, ltc_error *err)
{
    const unsigned workers = ltc_port_workers(port);
    const size_t chunk = LTC_RENDER_CHUNK;
    const ltc_mesh *mesh;
    ltc_arena_mark mark;
    ltc_arena vis_arena;
    ltc_gbuffer gb;
    vertex_job job;
    uint32_t *corner, *used, V, t, first;
    float *arr[VERTEX_ARRAYS];
    size_t vis_bytes, need, w;
    ltc_visibility_config vc;
    ltc_status st;
    int k;
    if (!scene || !scene->mesh || !mapper || !light || !cfg || !arena || !radiance)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "render vertex radiance: NULL argument");
    ltc_visibility_config_init(&vc);
    vc.rays = cfg->shadow_rays;
    if (cfg->shadows > 1 || (cfg->shadows && (cfg->shadow_rays < 1 || cfg->shadow_rays > 64)))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "render vertex radiance: shadows %u, shadow rays %u",
                             cfg->shadows, cfg->shadow_rays);
    mesh = scene->mesh;
    V = mesh->vertex_count;
    need = ltc_render_vertex_radiance_bytes(V, light->triangle_count, workers, cfg);
    if (need == SIZE_MAX)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "render vertex radiance: a mesh of %u vertices", (unsigned)V);
    vertex_layout(V, light->triangle_count, workers, cfg, &vis_bytes);
    mark = ltc_arena_save(arena);
    st = ltc_arena_alloc_array(arena, V, sizeof(uint32_t), 0, (void **)&corner);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, chunk, sizeof(uint32_t), 0, (void **)&used);
    for (k = 0; st == LTC_OK && k < VERTEX_ARRAYS; k++)
        st = ltc_arena_alloc_array(arena, chunk, sizeof(float), 0, (void **)&arr[k]);
    if (st == LTC_OK && cfg->shadows)
        st = ltc_arena_split(arena, vis_bytes, &vis_arena);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, workers, sizeof(ltc_arena), 0, (void **)&job.scratch);
    for (w = 0; st == LTC_OK && w < workers; w++)
        st = ltc_arena_split(arena, ltc_shade_scratch_bytes(light->triangle_count), &job.scratch[w]);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, ltc_partition_count(chunk, VERTEX_GRAIN), sizeof(ltc_status), 0,
                                   (void **)&job.status);
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return ltc_error_set(err, st, "render vertex radiance: %zu arena bytes needed", need);
    }
    /* each vertex's first corner (triangle x 3 + corner), in triangle order */
    for (first = 0; first < V; first++)
        corner[first] = UINT32_MAX;
    for (t = 0; t < mesh->index_count / 3u; t++)
        for (k = 0; k < 3; k++) {
            uint32_t vi = mesh->indices[3u * t + (uint32_t)k];
            if (corner[vi] == UINT32_MAX)
                corner[vi] = 3u * t + (uint32_t)k;
        }
    memset(&gb, 0, sizeof gb);
    for (k = 0; k < 3; k++) {
        gb.position[k] = arr[k];
        gb.geometric_normal[k] = arr[3 + k];
        gb.normal[k] = arr[6 + k];
        gb.view[k] = arr[9 + k];
        gb.base_color[k] = arr[12 + k];
    }
    gb.roughness = arr[15];
    gb.metallic = arr[16];
    job.mapper = mapper, job.light = light, job.backend = backend, job.gb = &gb, job.used = used;
    for (first = 0; st == LTC_OK && first < V; first += (uint32_t)chunk) {
        uint32_t count = V - first < chunk ? V - first : (uint32_t)chunk, i;
        size_t task, tasks = ltc_partition_count(count, VERTEX_GRAIN);
        ltc_visibility vis;
        for (i = 0; i < count; i++) {
            used[i] = corner[first + i] != UINT32_MAX;
            if (used[i]) {
                vertex_point(scene, first + i, corner[first + i], &gb, i);
                continue;
            }
            for (k = 0; k < 3; k++) { /* a point the visibility and the shading pass over harmlessly */
                gb.position[k][i] = mesh->positions[3u * (size_t)(first + i) + (unsigned)k];
                gb.geometric_normal[k][i] = gb.normal[k][i] = gb.view[k][i] = k == 2 ? 1.0f : 0.0f;
                gb.base_color[k][i] = 0.0f;
            }
            gb.roughness[i] = gb.metallic[i] = 0.0f;
        }
        gb.point_count = count;
        job.visibility = NULL;
        if (cfg->shadows) {
            ltc_arena_reset(&vis_arena);
            if ((st = ltc_visibility_compute_config(&vis, scene, &gb, light, &vc, port, &vis_arena, err)) != LTC_OK)
                break;
            job.visibility = vis.fraction;
        }
        job.out = radiance + 3u * (size_t)first;
        for (w = 0; w < workers; w++)
            ltc_arena_reset(&job.scratch[w]);
        if ((st = ltc_port_run(port, tasks, vertex_task, &job)) != LTC_OK) {
            ltc_error_set(err, st, "render vertex radiance: the port failed");
            break;
        }
        for (task = 0; task < tasks; task++)
            if ((st = job.status[task]) != LTC_OK) {
                ltc_error_set(err, st, "render vertex radiance: shading the vertices from %zu: %s",
                              (size_t)first + task * VERTEX_GRAIN, ltc_status_str(st));
                break;
            }
    }
    ltc_arena_rewind(arena, mark);
    return st;
}
