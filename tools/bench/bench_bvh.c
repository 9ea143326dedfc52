/* ltcir-bench bvh -- the scene module's costs: BVH build time, closest-hit (primary) and any-hit (occlusion)
 * rays per second on one core, and the visibility of a 128 x 128 view per light (320 / 1280 triangles, 4 rays)
 * with 1 and 2 workers. Meshes: a procedural bumpy sphere, and with the plugins the Blender datasets'
 * sphere and Suzanne seen from their first test view (--data DIR: the shared data folder).
 *
 * Single-core figures are this thread's CPU time (the best of 5 runs), so other processes on a shared machine
 * do not count; the visibility's figures are the best of --reps runs: wall clock for 1 and 2 workers, and this
 * thread's CPU time for 1 (the serial port runs every task on it). */
#define _POSIX_C_SOURCE 200809L /* clock_gettime(CLOCK_THREAD_CPUTIME_ID) */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bench.h"
#include "tool_args.h"
#include "ltcir/scene.h"
#include "tool.h"
#ifdef LTC_BENCH_HAVE_PLUGINS
#include "ltcir/plugin_all.h"
#include "ltcir/plugin_file.h"
#endif

static double thread_seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* this thread's CPU seconds per call, the best of 5 runs of >= min_s each */
static double cpu_time(void (*fn)(void *), void *arg, double min_s)
{
    double best = 1e30;
    int r;
    for (r = 0; r < 5; r++) {
        double t0 = thread_seconds(), t;
        unsigned long calls = 0;
        do {
            fn(arg);
            calls++;
            t = thread_seconds() - t0;
        } while (t < min_s);
        if (t / (double)calls < best)
            best = t / (double)calls;
    }
    return best;
}

/* ---- the procedural mesh and camera --------------------------------------------------------------------- */

/* a sphere of n x 2n quads with radius 1 + 0.2 sin(5 theta) cos(4 phi): bumps and hollows */
static int bumpy_sphere(ltc_mesh *m, ltc_arena *a, uint32_t n)
{
    uint32_t i, j, t = 0, w = 2u * n;
    if (ltc_mesh_alloc(m, a, (n + 1u) * (w + 1u), 6u * n * w, 1, 0, 0, 0, 0, NULL) != LTC_OK)
        return 0;
    for (i = 0; i <= n; i++)
        for (j = 0; j <= w; j++) {
            double th = 3.14159265358979 * i / n, ph = 6.28318530717959 * j / w, r = 1.0 + 0.2 * sin(5.0 * th) * cos(4.0 * ph);
            float *p = m->positions + 3u * (i * (w + 1u) + j);
            p[0] = (float)(r * sin(th) * cos(ph));
            p[1] = (float)(r * sin(th) * sin(ph));
            p[2] = (float)(r * cos(th));
        }
    for (i = 0; i < n; i++)
        for (j = 0; j < w; j++) {
            uint32_t q = i * (w + 1u) + j, *x = m->indices + 6u * t++;
            x[0] = q, x[1] = q + w + 1u, x[2] = q + w + 2u, x[3] = q, x[4] = q + w + 2u, x[5] = q + 1u;
        }
    m->primitives[0].vertex_count = m->vertex_count;
    m->primitives[0].index_count = m->index_count;
    ltc_mesh_update_bounds(m);
    return 1;
}

/* 128 x 128, 40 degrees, 4.2 units from the origin, looking at it (the datasets' cameras) */
static void orbit_camera(ltc_camera *c)
{
    float e[3] = {2.8f, -2.6f, 1.7f}, at[3] = {0.0f, 0.0f, 0.0f}, l;
    int k;
    l = sqrtf(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    for (k = 0; k < 3; k++)
        e[k] *= 4.2f / l;
    ltc_camera_look_at(c, 128, 128, 40.0f * 3.14159265f / 180.0f, e, at, NULL);
}

/* ---- the measurements ----------------------------------------------------------------------------------- */

typedef struct bvh_arg {
    const ltc_mesh *mesh;
    const ltc_scene *scene;
    const ltc_camera *cam;
    const ltc_gbuffer *gb;
    ltc_arena *arena;
    float *dirs; /* occlusion: OCC_DIRS unit directions per point */
    unsigned long hits;
} bvh_arg;

#define OCC_DIRS 16u

static void run_build(void *p)
{
    bvh_arg *a = (bvh_arg *)p;
    ltc_arena_mark mk = ltc_arena_save(a->arena);
    ltc_bvh b;
    ltc_bvh_build(&b, a->mesh->positions, a->mesh->vertex_count, a->mesh->indices, a->mesh->index_count / 3u, a->arena, NULL);
    ltc_arena_rewind(a->arena, mk);
}

static void run_primary(void *p)
{
    bvh_arg *a = (bvh_arg *)p;
    uint32_t i, j;
    a->hits = 0;
    for (i = 0; i < a->cam->height; i++)
        for (j = 0; j < a->cam->width; j++) {
            float o[3], d[3];
            ltc_ray_hit h;
            ltc_camera_ray(a->cam, (float)j + 0.5f, (float)i + 0.5f, o, d);
            a->hits += (unsigned long)ltc_bvh_intersect(&a->scene->bvh, o, d, 0.0f, FLT_MAX, &h);
        }
}

static void run_occlusion(void *p)
{
    bvh_arg *a = (bvh_arg *)p;
    float off = 1e-4f * a->scene->scale;
    uint32_t i, k;
    a->hits = 0;
    for (i = 0; i < a->gb->point_count; i++) {
        float o[3];
        int c;
        for (c = 0; c < 3; c++)
            o[c] = a->gb->position[c][i] + off * a->gb->geometric_normal[c][i];
        for (k = 0; k < OCC_DIRS; k++)
            a->hits += (unsigned long)ltc_bvh_occluded(&a->scene->bvh, o, a->dirs + 3u * (OCC_DIRS * i + k), 0.0f, FLT_MAX);
    }
}

/* OCC_DIRS directions per point: a fixed spiral over the hemisphere of its geometric normal */
static void occlusion_dirs(const ltc_gbuffer *gb, float *dirs)
{
    uint32_t i, k;
    for (i = 0; i < gb->point_count; i++) {
        float n[3] = {gb->geometric_normal[0][i], gb->geometric_normal[1][i], gb->geometric_normal[2][i]}, t[3], b[3], l;
        int c;
        if (fabsf(n[0]) > 0.5f)
            t[0] = -n[1], t[1] = n[0], t[2] = 0.0f;
        else
            t[0] = 0.0f, t[1] = -n[2], t[2] = n[1];
        l = sqrtf(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
        for (c = 0; c < 3; c++)
            t[c] /= l;
        b[0] = n[1] * t[2] - n[2] * t[1], b[1] = n[2] * t[0] - n[0] * t[2], b[2] = n[0] * t[1] - n[1] * t[0];
        for (k = 0; k < OCC_DIRS; k++) {
            float z = 1.0f - ((float)k + 0.5f) / (float)OCC_DIRS, r = sqrtf(1.0f - z * z), ph = 2.39996323f * (float)k;
            for (c = 0; c < 3; c++)
                dirs[3u * (OCC_DIRS * i + k) + (unsigned)c] = z * n[c] + r * (cosf(ph) * t[c] + sinf(ph) * b[c]);
        }
    }
}

/* the rays ltc_visibility_compute traces for this G-buffer and light */
static double visibility_rays(const ltc_gbuffer *gb, const ltc_light_mesh *L, unsigned rays)
{
    double total = 0.0;
    size_t t;
    uint32_t p;
    float *d = (float *)malloc(sizeof(float) * 3u * rays * L->triangle_count);
    unsigned r;
    if (!d)
        return 0.0;
    for (t = 0; t < L->triangle_count; t++) {
        float a[3] = {L->vertex[0][t], L->vertex[1][t], L->vertex[2][t]}, b[3] = {L->vertex[3][t], L->vertex[4][t], L->vertex[5][t]},
              c[3] = {L->vertex[6][t], L->vertex[7][t], L->vertex[8][t]};
        for (r = 0; r < rays; r++) {
            float u1, u2;
            ltc_visibility_stratum(rays, r, &u1, &u2);
            ltc_spherical_triangle_sample(a, b, c, u1, u2, d + 3u * (rays * t + r));
        }
    }
    for (p = 0; p < gb->point_count; p++) {
        float n[3] = {gb->geometric_normal[0][p], gb->geometric_normal[1][p], gb->geometric_normal[2][p]};
        for (t = 0; t < L->triangle_count; t++) {
            unsigned up = 0;
            int k, above = 0;
            for (k = 0; k < 3; k++)
                above |= L->vertex[3 * k][t] * n[0] + L->vertex[3 * k + 1][t] * n[1] + L->vertex[3 * k + 2][t] * n[2] > 0.0f;
            if (!above)
                continue;
            for (r = 0; r < rays; r++) {
                const float *x = d + 3u * (rays * t + r);
                up += x[0] * n[0] + x[1] * n[1] + x[2] * n[2] > 0.0f;
            }
            total += up ? up : 1u;
        }
    }
    free(d);
    return total;
}

static void const_radiance(void *user, const float d[3], float rgb[3])
{
    (void)user, (void)d;
    rgb[0] = rgb[1] = rgb[2] = 1.0f;
}

static void bench_mesh(const char *name, const ltc_mesh *mesh, const ltc_camera *cam, ltc_arena *arena, int reps)
{
    ltc_scene sc;
    ltc_gbuffer gb;
    bvh_arg a;
    ltc_error err;
    double s;
    unsigned subdiv, workers;
    size_t n = mesh->index_count / 3u;
    ltc_arena_mark mk = ltc_arena_save(arena);
    ltc_error_clear(&err);
    if (ltc_scene_build(&sc, mesh, arena, &err) != LTC_OK || ltc_gbuffer_render(&gb, &sc, cam, 1, NULL, arena, &err) != LTC_OK) {
        fprintf(stderr, "bvh: %s: %s\n", name, err.message);
        return;
    }
    printf("-- %s: %zu triangles, %u nodes, depth %u, %u of %u pixels covered\n", name, n, sc.bvh.node_count, sc.bvh.depth,
           gb.point_count, cam->width * cam->height);
    memset(&a, 0, sizeof a);
    a.mesh = mesh, a.scene = &sc, a.cam = cam, a.gb = &gb, a.arena = arena;
    s = cpu_time(run_build, &a, 0.2);
    printf("%-34s %10.3f ms  %8.2f Mtriangles/s  (%zu arena bytes)\n", "build (1 core)", 1e3 * s, 1e-6 * (double)n / s,
           ltc_bvh_bytes((uint32_t)n));
    s = cpu_time(run_primary, &a, 0.2);
    printf("%-34s %10.3f ms  %8.2f Mrays/s  (%lu of %u hit)\n", "primary rays, closest hit (1 core)", 1e3 * s,
           1e-6 * cam->width * cam->height / s, a.hits, cam->width * cam->height);
    a.dirs = (float *)malloc(sizeof(float) * 3u * OCC_DIRS * (gb.point_count ? gb.point_count : 1u));
    if (a.dirs) {
        occlusion_dirs(&gb, a.dirs);
        s = cpu_time(run_occlusion, &a, 0.2);
        printf("%-34s %10.3f ms  %8.2f Mrays/s  (%.1f%% occluded)\n", "occlusion rays, any hit (1 core)", 1e3 * s,
               1e-6 * OCC_DIRS * gb.point_count / s, 100.0 * a.hits / ((double)OCC_DIRS * gb.point_count + 1e-9));
        free(a.dirs);
    }
    for (subdiv = 2; subdiv <= 3; subdiv++) {
        ltc_light_mesh L;
        ltc_arena_mark lm = ltc_arena_save(arena);
        double rays;
        if (ltc_light_icosphere(&L, subdiv, LTC_GRADATION_AFFINE, const_radiance, NULL, arena, &err) != LTC_OK) {
            fprintf(stderr, "bvh: light: %s\n", err.message);
            return;
        }
        rays = visibility_rays(&gb, &L, 4);
        for (workers = 1; workers <= 2; workers++) {
            tool_port port;
            double best = 1e30, best_cpu = 1e30;
            int r;
            char label[64];
            if (tool_port_start(&port, workers) != 0)
                continue;
            for (r = 0; r < reps; r++) {
                ltc_arena_mark vm = ltc_arena_save(arena);
                ltc_visibility vis;
                double t0 = tool_seconds(), c0 = thread_seconds(), t, c;
                if (ltc_visibility_compute(&vis, &sc, &gb, &L, 4, &port.port, arena, &err) != LTC_OK) {
                    fprintf(stderr, "bvh: visibility: %s\n", err.message);
                    break;
                }
                t = tool_seconds() - t0;
                c = thread_seconds() - c0;
                best = t < best ? t : best;
                best_cpu = c < best_cpu ? c : best_cpu;
                ltc_arena_rewind(arena, vm);
            }
            tool_port_stop(&port);
            snprintf(label, sizeof label, "visibility %zu tris, 4 rays, %u worker%s", L.triangle_count, workers, workers > 1 ? "s" : "");
            if (workers == 1) /* the serial port: this thread did all the work */
                printf("%-34s %10.1f ms/frame wall %8.1f ms cpu  %6.2f Mrays/s cpu  (%.3g rays)\n", label, 1e3 * best,
                       1e3 * best_cpu, 1e-6 * rays / best_cpu, rays);
            else
                printf("%-34s %10.1f ms/frame wall  %6.2f Mrays/s wall\n", label, 1e3 * best, 1e-6 * rays / best);
        }
        ltc_arena_rewind(arena, lm);
    }
    ltc_arena_rewind(arena, mk);
}

/* what bench_mesh takes from its arena: the scene and the G-buffer, then a BVH build or a light with its
 * visibility (the level-3 light on 2 workers, the larger) */
static size_t mesh_bytes(const ltc_mesh *mesh, const ltc_camera *cam)
{
    size_t parts[2], vis[2], build = ltc_bvh_bytes(mesh->index_count / 3u), v;
    parts[0] = ltc_scene_bytes(mesh);
    parts[1] = ltc_gbuffer_bytes(cam->width, cam->height, 1);
    vis[0] = ltc_light_mesh_bytes(ltc_icosphere_triangles(3));
    vis[1] = ltc_visibility_bytes(cam->width * cam->height, (uint32_t)ltc_icosphere_triangles(3), 2);
    v = tool_parts_bytes(vis, 2);
    return tool_parts_bytes(parts, 2) + (build > v ? build : v) + LTC_ARENA_BASE_ALIGN;
}

int bench_bvh(int argc, char **argv)
{
    const char *data = NULL;
    unsigned long reps_opt = 3;
    int reps, rc;
    tool_arena ta;
    ltc_mesh bumpy;
    ltc_camera cam;
    tool_opt opts[] = {
        TOOL_STRING("--data", "DIR", &data, "the test data folder holding blender/sphere_tiles and suzanne_tiles"),
        TOOL_UINT("--reps", "N", &reps_opt, 1, 1000, "runs of each visibility measurement (the best is printed)"),
    };
    tool_cmd c = TOOL_CMD("ltcir-bench bvh",
                          "BVH build time, closest-hit and occlusion rays per second (one core, thread CPU time), and the "
                          "visibility of 320 / 1280 light triangles per 128x128 frame on 1 and 2 workers: a procedural "
                          "bumpy sphere, and the Blender sphere and Suzanne when the plugins are built.",
                          opts);
#ifdef LTC_BENCH_DATA_DIR
    data = LTC_BENCH_DATA_DIR;
#endif
    rc = tool_args_parse(&c, argc, argv);
    if (rc != TOOL_ARGS_RUN)
        return rc;
    reps = (int)reps_opt;
    if (tool_arena_init(&ta, ltc_mesh_bytes(91u * 181u, 6u * 90u * 180u, 1, 0, 0, 0, 0)) != 0) /* bumpy_sphere(90) */
        return 1;
    if (!bumpy_sphere(&bumpy, &ta.arena, 90)) {
        tool_arena_free(&ta);
        return 1;
    }
    orbit_camera(&cam);
    if (tool_arena_reserve(&ta, mesh_bytes(&bumpy, &cam))) {
        tool_arena_free(&ta);
        return 1;
    }
    bench_mesh("procedural bumpy sphere", &bumpy, &cam, &ta.arena, reps);
#ifdef LTC_BENCH_HAVE_PLUGINS
    if (data) {
        static const char *const sets[2] = {"blender/sphere_tiles", "blender/suzanne_tiles"};
        ltc_registry reg;
        int s;
        ltc_registry_init(&reg);
        if (ltc_plugins_register_all(&reg, NULL) != LTC_OK)
            data = NULL;
        for (s = 0; data && s < 2; s++) {
            char path[1200];
            ltc_asset mesh, views;
            ltc_error err;
            ltc_load_options opt;
            tool_arena_mark mk = tool_arena_save(&ta);
            memset(&opt, 0, sizeof opt);
            opt.flags = LTC_LOAD_SKIP_FRAMES;
            ltc_error_clear(&err);
            snprintf(path, sizeof path, "%s/%s/mesh.glb", data, sets[s]);
            if (tool_arena_reserve(&ta, tool_load_bytes(&reg, path, NULL)))
                break;
            if (ltc_load_file(&reg, path, NULL, &ta.arena, &mesh, &err) != LTC_OK) {
                fprintf(stderr, "bvh: %s: %s (skipped)\n", path, err.message);
                continue;
            }
            snprintf(path, sizeof path, "%s/%s/transforms_test.json", data, sets[s]);
            if (tool_arena_reserve(&ta, tool_load_bytes(&reg, path, &opt)))
                break;
            if (ltc_load_file(&reg, path, &opt, &ta.arena, &views, &err) != LTC_OK || views.dataset.frame_count == 0) {
                fprintf(stderr, "bvh: %s: %s (skipped)\n", path, err.message);
                continue;
            }
            if (tool_arena_reserve(&ta, mesh_bytes(&mesh.mesh, &views.dataset.frames[0].camera)))
                break;
            bench_mesh(sets[s], &mesh.mesh, &views.dataset.frames[0].camera, &ta.arena, reps);
            tool_arena_rewind(&ta, mk);
        }
    }
#else
    (void)data;
#endif
    tool_arena_free(&ta);
    return 0;
}
