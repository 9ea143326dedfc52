/* ltcir-bench bvh -- the scene module's costs: BVH build time, closest-hit (primary) and any-hit (occlusion)
 * rays per second on one core, and the visibility of a 128 x 128 view per light (320 / 1280 triangles, 4 rays)
 * by both methods -- every ray through the BVH (the reference, the old path) and the occluder map (the default)
 * -- on 1 worker, the map also on 2, their fractions compared. With Embree 3 found by CMake, the same rays and
 * the same visibility workload (every ray, rtcOccluded1) through Embree on one thread. Meshes: a procedural
 * bumpy sphere, and with the plugins the Blender datasets' sphere and Suzanne seen from their first test view
 * (--data DIR: the shared data folder; --mesh NAME: only one of them).
 *
 * Single-core figures are this thread's CPU time (the best of 5 runs, or of --reps for the visibility), so other
 * processes on a shared machine do not count; the 2-worker visibility is wall clock. */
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
#ifdef LTC_BENCH_HAVE_EMBREE
#include "bench_embree.h"
#endif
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

/* one visibility of the frame: wall and this thread's CPU seconds, and the result (its arena stays used) */
static int vis_once(const ltc_scene *sc, const ltc_gbuffer *gb, const ltc_light_mesh *L, ltc_visibility_method method,
                    const ltc_port *port, ltc_arena *arena, ltc_visibility *vis, double *wall, double *cpu)
{
    ltc_visibility_config cfg;
    ltc_error err;
    double t0 = tool_seconds(), c0 = thread_seconds();
    ltc_visibility_config_init(&cfg);
    cfg.method = method;
    ltc_error_clear(&err);
    if (ltc_visibility_compute_config(vis, sc, gb, L, &cfg, port, arena, &err) != LTC_OK) {
        fprintf(stderr, "bvh: visibility: %s\n", err.message);
        return 1;
    }
    *wall = tool_seconds() - t0;
    *cpu = thread_seconds() - c0;
    return 0;
}

/* the visibility of the frame under L by both methods, 4 rays: the reference (every ray through the BVH) and
 * the occluder map, on 1 worker (thread CPU, best of reps) and the map on 2 (wall); the results compared */
static int vis_methods(const bvh_arg *ba, const ltc_light_mesh *L, ltc_arena *arena, int reps, double rays)
{
    const ltc_scene *sc = ba->scene;
    const ltc_gbuffer *gb = ba->gb;
    static const char *const names[2] = {"BVH rays (reference)", "occluder map"};
    double best_cpu[2] = {1e30, 1e30}, best_wall2 = 1e30;
    ltc_visibility v[2];
    ltc_arena_mark mk = ltc_arena_save(arena);
    tool_port p1, p2;
    size_t i, pairs, diff = 0;
    int r, m, have2;
    if (tool_port_start(&p1, 1) != 0)
        return 1;
    have2 = tool_port_start(&p2, 2) == 0;
    for (r = 0; r < reps; r++)
        for (m = 0; m < 2; m++) {
            ltc_arena_mark vm = ltc_arena_save(arena);
            double w, c;
            if (vis_once(sc, gb, L, m ? LTC_VISIBILITY_OCCLUDER_MAP : LTC_VISIBILITY_BVH_RAYS, &p1.port, arena, &v[m], &w, &c) != 0)
                goto fail;
            best_cpu[m] = c < best_cpu[m] ? c : best_cpu[m];
            ltc_arena_rewind(arena, vm);
            if (m == 1 && have2) {
                if (vis_once(sc, gb, L, LTC_VISIBILITY_OCCLUDER_MAP, &p2.port, arena, &v[1], &w, &c) != 0)
                    goto fail;
                best_wall2 = w < best_wall2 ? w : best_wall2;
                ltc_arena_rewind(arena, vm);
            }
        }
    /* both results side by side, to compare */
    if (vis_once(sc, gb, L, LTC_VISIBILITY_BVH_RAYS, &p1.port, arena, &v[0], &best_wall2, &best_wall2) != 0 ||
        vis_once(sc, gb, L, LTC_VISIBILITY_OCCLUDER_MAP, &p1.port, arena, &v[1], &best_wall2, &best_wall2) != 0)
        goto fail;
    pairs = (size_t)v[0].point_count * v[0].triangle_count;
    for (i = 0; i < pairs; i++)
        diff += v[0].fraction[i] != v[1].fraction[i];
    for (m = 0; m < 2; m++)
        printf("visibility %zu tris, 4 rays, %-21s %9.1f ms cpu  %7.2f Mrays/s cpu  (%.3g rays; %.3g traced)\n", L->triangle_count,
               names[m], 1e3 * best_cpu[m], 1e-6 * rays / best_cpu[m], rays, (double)v[m].stats.traced);
    printf("  occluder map: %.2fx the reference (1 core); %zu of %zu fractions differ; %llu of %u points empty, %llu "
           "traced whole; %.1f list entries a point; 2 workers %.1f ms wall\n",
           best_cpu[0] / best_cpu[1], diff, pairs, (unsigned long long)v[1].stats.points_empty, v[1].point_count,
           (unsigned long long)v[1].stats.points_fallback,
           (double)v[1].stats.map_entries / (double)(v[1].point_count ? v[1].point_count : 1u), 1e3 * best_wall2);
#ifdef LTC_BENCH_HAVE_EMBREE
    if (ba->dirs)
        bench_embree_mesh(ba->mesh, sc, ba->cam, gb, ba->dirs, OCC_DIRS, L, 4, v[1].fraction, best_cpu[1], best_cpu[0]);
#endif
    ltc_arena_rewind(arena, mk);
    tool_port_stop(&p1);
    if (have2)
        tool_port_stop(&p2);
    return 0;
fail:
    ltc_arena_rewind(arena, mk);
    tool_port_stop(&p1);
    if (have2)
        tool_port_stop(&p2);
    return 1;
}

static void bench_mesh(const char *name, const ltc_mesh *mesh, const ltc_camera *cam, ltc_arena *arena, int reps)
{
    ltc_scene sc;
    ltc_gbuffer gb;
    bvh_arg a;
    ltc_error err;
    double s;
    unsigned subdiv;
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
    }
    for (subdiv = 2; subdiv <= 3; subdiv++) {
        ltc_light_mesh L;
        ltc_arena_mark lm = ltc_arena_save(arena);
        double rays;
        if (ltc_light_icosphere(&L, subdiv, LTC_GRADATION_AFFINE, const_radiance, NULL, arena, &err) != LTC_OK) {
            fprintf(stderr, "bvh: light: %s\n", err.message);
            break;
        }
        rays = visibility_rays(&gb, &L, 4);
        if (vis_methods(&a, &L, arena, reps, rays) != 0)
            break;
        ltc_arena_rewind(arena, lm);
    }
    free(a.dirs);
    ltc_arena_rewind(arena, mk);
}

/* what bench_mesh takes from its arena: the scene and the G-buffer, then a BVH build or a light with two
 * visibility results side by side (vis_methods; the level-3 light, on 2 workers: the larger) */
static size_t mesh_bytes(const ltc_mesh *mesh, const ltc_camera *cam)
{
    size_t parts[2], vis[3], build = ltc_bvh_bytes(mesh->index_count / 3u), v;
    parts[0] = ltc_scene_bytes(mesh);
    parts[1] = ltc_gbuffer_bytes(cam->width, cam->height, 1);
    vis[0] = ltc_light_mesh_bytes(ltc_icosphere_triangles(3));
    vis[1] = vis[2] = ltc_visibility_bytes(cam->width * cam->height, (uint32_t)ltc_icosphere_triangles(3), 2);
    v = tool_parts_bytes(vis, 3);
    return tool_parts_bytes(parts, 2) + (build > v ? build : v) + LTC_ARENA_BASE_ALIGN;
}

int bench_bvh(int argc, char **argv)
{
    const char *data = NULL, *only = NULL;
    unsigned long reps_opt = 3;
    int reps, rc;
    tool_arena ta;
    ltc_mesh bumpy;
    ltc_camera cam;
    tool_opt opts[] = {
        TOOL_STRING("--data", "DIR", &data, "the test data folder holding blender/sphere_tiles and suzanne_tiles"),
        TOOL_UINT("--reps", "N", &reps_opt, 1, 1000, "runs of each visibility measurement (the best is printed)"),
        TOOL_STRING("--mesh", "NAME", &only, "only this mesh: bumpy, sphere_tiles or suzanne_tiles (default: all three)"),
    };
    tool_cmd c = TOOL_CMD("ltcir-bench bvh",
                          "BVH build time, closest-hit and occlusion rays per second (one core, thread CPU time), and the "
                          "visibility of 320 / 1280 light triangles per 128x128 frame by the reference (every ray through "
                          "the BVH) and the occluder map, compared; Embree 3 on the same work when it was found at build "
                          "time. Meshes: a procedural bumpy sphere, and the Blender sphere and Suzanne when the plugins "
                          "are built.",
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
    if (!only || strcmp(only, "bumpy") == 0) {
        if (tool_arena_reserve(&ta, mesh_bytes(&bumpy, &cam))) {
            tool_arena_free(&ta);
            return 1;
        }
        bench_mesh("procedural bumpy sphere", &bumpy, &cam, &ta.arena, reps);
    }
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
            if (only && strcmp(only, sets[s] + 8) != 0)
                continue;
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
