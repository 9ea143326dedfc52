/* ltcir-bench render -- the renderer's cost per frame (ltc_render_frame): a real mesh (the Blender datasets'
 * Suzanne or sphere with their glTF materials, seen from the first test view, 128 x 128, supersample 4) under
 * lights fitted to the dataset's environment map (uniform icospheres of levels 2, 3, 4 and adaptive budgets of
 * 320, 1280, 5120 triangles, ltc_light_from_map), shadows off and on, on 1 worker (the serial port) and 2 (the
 * pthread pool), interleaved over --rounds rounds; the parts of one frame (G-buffer, background, visibility,
 * shading) timed alone through the public API; and the cost per (surface point x light triangle) over frame
 * sizes 64^2, 128^2, 256^2 and 320 / 1280 / 5120 triangles, to show whether it is constant.
 *
 * Times: wall clock per frame (best of the rounds), this thread's CPU time for 1 worker (the serial port runs
 * every task on it, so other processes on a shared machine do not count), the process's CPU time for 2 (its
 * ratio to the wall time is the cores the frame actually had). The 1 -> 2 worker ratio is taken within each
 * round (median [min, max]). The load average is printed before and after. Never a pass/fail on time; every
 * frame's arena peak is checked against ltc_render_frame_bytes (a mismatch fails). Without the plugins: the
 * in-memory UV sphere (ltc_mesh_uv_sphere) under a procedural sky map. */
#define _POSIX_C_SOURCE 200809L /* clock_gettime(CLOCK_PROCESS_CPUTIME_ID) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bench.h"
#include "ltcir/light_fit.h"
#include "ltcir/ltcir.h"
#include "ltcir/render.h"
#include "tool.h"
#include "tool_args.h"
#ifdef LTC_BENCH_HAVE_PLUGINS
#  include "ltcir/plugin_all.h"
#  include "ltcir/plugin_file.h"
#endif

#define RB_LIGHTS 6
#define RB_SIZES 3

static double process_seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* "1.23 1.05 0.98" from /proc/loadavg, or "unknown" */
static void load_average(char *buf, size_t n)
{
    FILE *f = fopen("/proc/loadavg", "r");
    double a = 0, b = 0, c = 0;
    if (f && fscanf(f, "%lf %lf %lf", &a, &b, &c) == 3)
        snprintf(buf, n, "%.2f %.2f %.2f", a, b, c);
    else
        snprintf(buf, n, "unknown");
    if (f)
        fclose(f);
}

static void cpu_model(char *buf, size_t n)
{
    FILE *f = fopen("/proc/cpuinfo", "r");
    char line[512];
    snprintf(buf, n, "unknown CPU");
    while (f && fgets(line, sizeof line, f)) {
        char *colon = strchr(line, ':');
        if (strncmp(line, "model name", 10) == 0 && colon) {
            size_t l;
            snprintf(buf, n, "%s", colon + 2);
            l = strlen(buf);
            if (l && buf[l - 1] == '\n')
                buf[l - 1] = '\0';
            break;
        }
    }
    if (f)
        fclose(f);
}

static double best_of(const double *x, int n)
{
    double b = x[0];
    int i;
    for (i = 1; i < n; i++)
        b = x[i] < b ? x[i] : b;
    return b;
}

/* ---- the workload ------------------------------------------------------------------------------------------ */

typedef struct rb_light {
    char name[32];
    ltc_light light;
    ltc_light_mesh soup;
    ltc_light_locator loc;
} rb_light;

typedef struct rb {
    const ltc_mesh *mesh;
    ltc_scene scene;
    ltc_camera cam;      /* the base view; other sizes keep its pose and field of view */
    ltc_image map;
    ltc_mapper mapper;
    ltc_simd_backend be;
    tool_port ports[2];  /* 1 and 2 workers */
    ltc_arena *arena;    /* everything above lives below its mark; frames come and go above it */
    tool_arena *pool;    /* whose current block `arena` is: each part of the set-up reserves its bytes */
    ltc_image out;       /* room for the largest frame */
    rb_light lights[RB_LIGHTS];
    int n_lights;
    unsigned shadow_rays;
} rb;

/* the base camera at another size (same pose, same horizontal field of view) */
static ltc_camera camera_at(const ltc_camera *base, uint32_t size)
{
    ltc_camera c = *base;
    ltc_camera_intrinsics(&c, size, size, base->camera_angle_x, 0.0f, 0.0f, 0.0f, 0.0f, NULL);
    return c;
}

typedef struct frame_time {
    double wall, cpu; /* cpu: this thread's (1 worker) or the process's (2 workers) */
    uint32_t points;
} frame_time;

/* One frame through `port`; t->cpu is the process's CPU time when `process_cpu`, else this thread's. 0 on success,
 * else 1 after a message (the arena's peak must be ltc_render_frame_bytes). */
static int frame(rb *b, const rb_light *L, const ltc_camera *cam, unsigned shadows, const ltc_port *port,
                 int process_cpu, frame_time *t)
{
    ltc_render_config cfg;
    ltc_render_info info;
    ltc_error err;
    ltc_arena fa;
    ltc_image out = b->out;
    ltc_arena_mark mk = ltc_arena_save(b->arena);
    size_t need;
    double w0, c0;
    ltc_render_config_init(&cfg);
    cfg.shadows = shadows;
    cfg.shadow_rays = b->shadow_rays;
    cfg.background = &b->map;
    out.width = cam->width, out.height = cam->height;
    need = ltc_render_frame_bytes(cam->width, cam->height, L->soup.triangle_count, ltc_port_workers(port), &cfg);
    ltc_error_clear(&err);
    if (ltc_arena_split(b->arena, need, &fa) != LTC_OK) {
        fprintf(stderr, "render: no room for a frame's %zu bytes\n", need);
        return 1;
    }
    w0 = tool_seconds();
    c0 = process_cpu ? process_seconds() : bench_thread_seconds();
    if (ltc_render_frame(&b->scene, cam, &b->mapper, b->be, &L->soup, &L->loc, &cfg, port, &fa, &out, &info, &err) !=
        LTC_OK) {
        fprintf(stderr, "render: %s\n", err.message);
        return 1;
    }
    t->cpu = (process_cpu ? process_seconds() : bench_thread_seconds()) - c0;
    t->wall = tool_seconds() - w0;
    t->points = info.points;
    ltc_arena_rewind(b->arena, mk);
    if (ltc_arena_high_water(&fa) != need) {
        fprintf(stderr, "render: arena peak %zu, ltc_render_frame_bytes %zu\n", ltc_arena_high_water(&fa), need);
        return 1;
    }
    return 0;
}

/* ---- a model of 2 idle cores ---------------------------------------------------------------------------------
 * A port of 2 workers that runs every task on the calling thread, timing each with the thread's CPU clock, and
 * adds up what the pthread pool's shared task counter would take on two idle, equal cores: each task in index
 * order goes to the worker that is free first (the one with less time so far in this parallel_for); a
 * parallel_for lasts as long as its busier worker. The frame's modelled 2-worker time is its thread CPU time
 * less the tasks' plus those makespans: the serial parts (the background, compositing, prefix sums) stay whole
 * and the tasks' granularity shows; wake-up latency and memory bandwidth are not modelled. */

typedef struct model_port {
    ltc_port port;
    double tasks;    /* CPU seconds inside tasks */
    double makespan; /* the modelled seconds of the parallel_fors */
} model_port;

static unsigned model_workers(void *user)
{
    (void)user;
    return 2u;
}

static ltc_status model_parallel_for(void *user, size_t n_tasks, ltc_task_fn fn, void *arg)
{
    model_port *m = (model_port *)user;
    double busy[2] = {0.0, 0.0};
    size_t t;
    for (t = 0; t < n_tasks; t++) {
        unsigned w = busy[1] < busy[0] ? 1u : 0u;
        double c0 = bench_thread_seconds(), c;
        fn(arg, t, w);
        c = bench_thread_seconds() - c0;
        busy[w] += c;
        m->tasks += c;
    }
    m->makespan += busy[0] > busy[1] ? busy[0] : busy[1];
    return LTC_OK;
}

static void model_init(model_port *m)
{
    memset(m, 0, sizeof *m);
    m->port.version = LTC_PORT_VERSION;
    m->port.user = m;
    m->port.worker_count = model_workers;
    m->port.parallel_for = model_parallel_for;
}

/* the modelled 1w / 2w ratio of one frame (0 on failure) */
static double model_ratio(rb *b, const rb_light *L, const ltc_camera *cam, unsigned shadows)
{
    model_port m;
    frame_time t;
    model_init(&m);
    if (frame(b, L, cam, shadows, &m.port, 0, &t))
        return 0.0;
    return t.cpu / (t.cpu - m.tasks + m.makespan);
}

/* ---- the three studies ------------------------------------------------------------------------------------- */

/* Per light and shadow setting: 1 and 2 workers interleaved over the rounds (alternating which goes first). */
static int study_frames(rb *b, const ltc_camera *cam, int rounds)
{
    unsigned shadows;
    int l;
    printf("\n-- frames: %ux%u, supersample 4, %u shadow rays; best wall ms of %d rounds; 1 worker: thread CPU ms "
           "too; 2 workers: cores used = process CPU / wall (median); ratio = wall 1 / wall 2 within a round, "
           "median [min, max]; model = the ratio on 2 idle cores the tasks' CPU times give (one run, see the source); "
           "ns per point-triangle from the 1-worker CPU time\n",
           cam->width, cam->height, b->shadow_rays, rounds);
    printf("%-16s %-7s %8s %11s %11s %11s %6s %20s %8s %14s %12s\n", "light", "shadows", "points", "1w wall ms",
           "1w cpu ms", "2w wall ms", "cores", "ratio 1w/2w", "model", "Mpt-tri/s 2w", "ns/pt-tri 1w");
    for (l = 0; l < b->n_lights; l++)
        for (shadows = 0; shadows <= 1; shadows++) {
            const rb_light *L = &b->lights[l];
            double w1[BENCH_MAX_ROUNDS], c1[BENCH_MAX_ROUNDS], w2[BENCH_MAX_ROUNDS], share[BENCH_MAX_ROUNDS];
            double q[BENCH_MAX_ROUNDS], med, lo, hi, smed, slo, shi, pt, model;
            frame_time t;
            uint32_t points = 0;
            int r, k;
            memset(w1, 0, sizeof w1), memset(c1, 0, sizeof c1), memset(w2, 0, sizeof w2), memset(share, 0, sizeof share);
            if (frame(b, L, cam, shadows, &b->ports[1].port, 1, &t)) /* warm up */
                return 1;
            for (r = 0; r < rounds; r++)
                for (k = 0; k < 2; k++) {
                    int w = (r % 2) ? 1 - k : k;
                    if (frame(b, L, cam, shadows, &b->ports[w].port, w, &t))
                        return 1;
                    points = t.points;
                    if (w == 0)
                        w1[r] = t.wall, c1[r] = t.cpu;
                    else
                        w2[r] = t.wall, share[r] = t.cpu / t.wall;
                }
            if ((model = model_ratio(b, L, cam, shadows)) == 0.0)
                return 1;
            for (r = 0; r < rounds; r++)
                q[r] = w1[r] / w2[r];
            bench_stats(q, rounds, &med, &lo, &hi);
            bench_stats(share, rounds, &smed, &slo, &shi);
            pt = (double)points * (double)L->soup.triangle_count;
            printf("%-16s %-7s %8u %11.1f %11.1f %11.1f %6.2f %7.2fx [%4.2f, %4.2f] %7.2fx %14.2f %12.2f\n",
                   L->name, shadows ? "on" : "off", (unsigned)points, 1e3 * best_of(w1, rounds),
                   1e3 * best_of(c1, rounds), 1e3 * best_of(w2, rounds), smed, med, lo, hi, model,
                   1e-6 * pt / best_of(w2, rounds), 1e9 * best_of(c1, rounds) / pt);
            fflush(stdout);
        }
    return 0;
}

typedef struct part_times {
    double wall[2], cpu1; /* 1 and 2 workers; the 1-worker thread CPU */
} part_times;

/* The parts of one frame alone (best of the rounds): the G-buffer, the background (serial in ltc_render_frame),
 * the visibility and the shading of the first LTC_RENDER_CHUNK points. */
static int study_parts(rb *b, const ltc_camera *cam, const rb_light *L, int rounds)
{
    static const char *const names[5] = {"G-buffer (supersample 4)", "background (serial)", "visibility (4 rays)",
                                         "shading", "whole frame, shadows on"};
    part_times pt[5];
    ltc_image out = b->out;
    double vis_ref_cpu = 1e30, vis_rays = 0.0, vis_traced = 0.0;
    int r, w, k;
    out.width = cam->width, out.height = cam->height;
    for (k = 0; k < 5; k++)
        pt[k].wall[0] = pt[k].wall[1] = pt[k].cpu1 = 1e30;
    for (r = 0; r < rounds; r++)
        for (w = 0; w < 2; w++) {
            const ltc_port *port = &b->ports[w].port;
            ltc_arena_mark mk = ltc_arena_save(b->arena);
            ltc_gbuffer gb, part;
            ltc_visibility vis;
            ltc_shade_points pts;
            ltc_error err;
            float *rgb[3];
            double t[5], c[5];
            frame_time ft;
            ltc_status st = LTC_OK;
            ltc_error_clear(&err);
            for (k = 0; k < 4; k++) {
                double w0 = tool_seconds(), c0 = bench_thread_seconds();
                if (k == 0)
                    st = ltc_gbuffer_render(&gb, &b->scene, cam, 4, port, b->arena, &err);
                else if (k == 1)
                    st = ltc_render_background(cam, &b->map, LTC_EQUIRECT_NEAREST, NULL, &out, &err);
                else if (k == 2) {
                    part = gb;
                    part.point_count = gb.point_count < LTC_RENDER_CHUNK ? gb.point_count : LTC_RENDER_CHUNK;
                    st = ltc_visibility_compute(&vis, &b->scene, &part, &L->soup, b->shadow_rays, port, b->arena, &err);
                } else {
                    int a;
                    for (a = 0; st == LTC_OK && a < 3; a++)
                        st = ltc_arena_alloc_array(b->arena, part.point_count, sizeof(float), 0, (void **)&rgb[a]);
                    ltc_render_bind_points(&pts, &gb, 0, part.point_count, rgb, vis.fraction);
                    if (st == LTC_OK)
                        st = ltc_shade_batch(&b->mapper, &L->soup, b->be, &pts, port, b->arena, &err);
                }
                t[k] = tool_seconds() - w0;
                c[k] = bench_thread_seconds() - c0;
                if (st != LTC_OK) {
                    fprintf(stderr, "render: parts: %s\n", err.message);
                    return 1;
                }
            }
            if (w == 0) { /* the old path: every ray through the BVH (the reference method), same points */
                ltc_visibility_config cfg;
                ltc_visibility ref;
                double c0 = bench_thread_seconds(), cr;
                ltc_visibility_config_init(&cfg);
                cfg.rays = b->shadow_rays;
                cfg.method = LTC_VISIBILITY_BVH_RAYS;
                if (ltc_visibility_compute_config(&ref, &b->scene, &part, &L->soup, &cfg, port, b->arena, &err) != LTC_OK) {
                    fprintf(stderr, "render: parts: %s\n", err.message);
                    return 1;
                }
                cr = bench_thread_seconds() - c0;
                vis_ref_cpu = cr < vis_ref_cpu ? cr : vis_ref_cpu;
                vis_rays = (double)ref.stats.traced;
                vis_traced = (double)vis.stats.traced;
            }
            ltc_arena_rewind(b->arena, mk);
            if (frame(b, L, cam, 1, port, w, &ft))
                return 1;
            t[4] = ft.wall, c[4] = ft.cpu;
            for (k = 0; k < 5; k++) {
                pt[k].wall[w] = t[k] < pt[k].wall[w] ? t[k] : pt[k].wall[w];
                if (w == 0)
                    pt[k].cpu1 = c[k] < pt[k].cpu1 ? c[k] : pt[k].cpu1;
            }
        }
    printf("\n-- parts of a frame, %s, %ux%u, shadows on (each alone through the public API, best of %d rounds; the "
           "frame also composites its points, serially)\n", L->name, cam->width, cam->height, rounds);
    printf("%-26s %11s %11s %11s %8s %10s\n", "part", "1w wall ms", "1w cpu ms", "2w wall ms", "1w/2w", "of frame");
    for (k = 0; k < 5; k++)
        printf("%-26s %11.2f %11.2f %11.2f %7.2fx %9.1f%%\n", names[k], 1e3 * pt[k].wall[0], 1e3 * pt[k].cpu1,
               1e3 * pt[k].wall[1], pt[k].wall[0] / pt[k].wall[1], 100.0 * pt[k].cpu1 / pt[4].cpu1);
    printf("visibility rays per second per core (1 worker, thread CPU; the rays the definition traces, %.4g): occluder "
           "map %.2f M/s (%.1f ms; %.3g of them traced), BVH rays (the old path) %.2f M/s (%.1f ms): %.2fx\n",
           vis_rays, 1e-6 * vis_rays / pt[2].cpu1, 1e3 * pt[2].cpu1, vis_traced, 1e-6 * vis_rays / vis_ref_cpu,
           1e3 * vis_ref_cpu, vis_ref_cpu / pt[2].cpu1);
    return 0;
}

/* ns per (surface point x light triangle) over frame sizes and the uniform lights, shadows off, 1 worker
 * (thread CPU); "net": less the G-buffer and background of that size, the parts that do not grow with the light */
static int study_linearity(rb *b, const uint32_t sizes[RB_SIZES], int rounds)
{
    int s, l, r;
    printf("\n-- cost per (surface point x light triangle), shadows off, 1 worker, thread CPU (best of %d); net: less "
           "the G-buffer and background of that size; fit: the net cost per point against the light's triangles "
           "(least squares over the three lights)\n", rounds);
    printf("%-9s %8s %-16s %10s %12s %14s %14s\n", "size", "points", "light", "tris", "cpu ms", "ns/pt-tri",
           "net ns/pt-tri");
    for (s = 0; s < RB_SIZES; s++) {
        ltc_camera cam = camera_at(&b->cam, sizes[s]);
        ltc_image out = b->out;
        double fixed = 1e30;
        out.width = out.height = sizes[s];
        for (r = 0; r < rounds; r++) { /* the G-buffer and background alone */
            ltc_arena_mark mk = ltc_arena_save(b->arena);
            ltc_gbuffer gb;
            double c0 = bench_thread_seconds(), c;
            if (ltc_gbuffer_render(&gb, &b->scene, &cam, 4, &b->ports[0].port, b->arena, NULL) != LTC_OK ||
                ltc_render_background(&cam, &b->map, LTC_EQUIRECT_NEAREST, NULL, &out, NULL) != LTC_OK) {
                fprintf(stderr, "render: linearity: G-buffer or background failed\n");
                return 1;
            }
            c = bench_thread_seconds() - c0;
            fixed = c < fixed ? c : fixed;
            ltc_arena_rewind(b->arena, mk);
        }
        double sx = 0, sy = 0, sxx = 0, sxy = 0, n = 0, slope, icpt;
        uint32_t points = 0;
        for (l = 0; l < 3 && l < b->n_lights; l++) { /* the uniform levels */
            const rb_light *L = &b->lights[l];
            double best = 1e30, pt, x = (double)L->soup.triangle_count, y;
            frame_time t;
            for (r = 0; r < rounds; r++) {
                if (frame(b, L, &cam, 0, &b->ports[0].port, 0, &t))
                    return 1;
                best = t.cpu < best ? t.cpu : best;
            }
            points = t.points;
            pt = (double)t.points * x;
            printf("%4ux%-4u %8u %-16s %10zu %12.1f %14.2f %14.2f\n", sizes[s], sizes[s], (unsigned)t.points, L->name,
                   L->soup.triangle_count, 1e3 * best, 1e9 * best / pt, 1e9 * (best - fixed) / pt);
            y = (best - fixed) / (double)(t.points ? t.points : 1u); /* net seconds per point */
            sx += x, sy += y, sxx += x * x, sxy += x * y, n += 1.0;
            fflush(stdout);
        }
        /* least squares over the lights: net seconds per point = icpt + slope x triangles */
        slope = n > 1.0 ? (n * sxy - sx * sy) / (n * sxx - sx * sx) : 0.0;
        icpt = (sy - slope * sx) / (n > 0.0 ? n : 1.0);
        printf("%4ux%-4u %8u fit: %.2f us per point + %.2f ns per point-triangle; G-buffer + background %.1f ms\n",
               sizes[s], sizes[s], (unsigned)points, 1e6 * icpt, 1e9 * slope, 1e3 * fixed);
    }
    return 0;
}

/* ---- set-up -------------------------------------------------------------------------------------------------- */

/* a light fitted to the map: uniform `level` (budget 0) or adaptive under `budget`, its soup and locator */
static int light_build(rb *b, rb_light *L, unsigned level, uint32_t budget)
{
    ltc_error err;
    size_t parts[2];
    ltc_error_clear(&err);
    parts[0] = ltc_light_from_map_bytes(b->map.width, b->map.height, level, budget);
    parts[1] = ltc_light_mesh_bytes(budget ? budget : ltc_icosphere_triangles(level));
    if (tool_arena_room(b->pool, tool_parts_bytes(parts, 2), &err) != LTC_OK ||
        ltc_light_from_map(&L->light, &b->map, level, budget, LTC_GRADATION_DEFAULT, &b->ports[1].port, b->arena, NULL,
                           &err) != LTC_OK ||
        ltc_light_mesh_alloc(&L->soup, L->light.triangle_count, L->light.model, b->arena, &err) != LTC_OK ||
        ltc_light_to_mesh(&L->light, &L->soup, L->soup.triangle_count, &err) != LTC_OK ||
        tool_arena_room(b->pool, ltc_light_locator_bytes(L->soup.triangle_count), &err) != LTC_OK ||
        ltc_light_locator_build(&L->loc, &L->soup, b->arena, &err) != LTC_OK) {
        fprintf(stderr, "render: light: %s\n", err.message);
        return 1;
    }
    if (budget)
        snprintf(L->name, sizeof L->name, "adaptive %u", (unsigned)budget);
    else
        snprintf(L->name, sizeof L->name, "level %u (%u)", level, (unsigned)L->light.triangle_count);
    return 0;
}

#ifndef LTC_BENCH_HAVE_PLUGINS
/* without the plugins: a sky with a sun-like spot as the map, the UV sphere with two tiles, a look-at camera */
static int procedural_scene(rb *b, ltc_mesh *mesh, uint32_t size)
{
    static const ltc_material_tile tiles[2] = {{{0.8f, 0.3f, 0.2f}, 0.3f, 0.0f}, {{0.9f, 0.8f, 0.5f}, 0.4f, 1.0f}};
    static const float eye[3] = {-2.4f, -2.8f, 1.6f}, at[3] = {0.0f, 0.0f, 0.0f};
    uint32_t i, j;
    if (ltc_image_alloc(&b->map, b->arena, 256, 128, 3, NULL) != LTC_OK ||
        ltc_mesh_uv_sphere(mesh, 64, 128, 1.0f, 2, b->arena, NULL) != LTC_OK ||
        ltc_material_set_tiles(mesh, 0, 0, tiles, 2, 1, 64, b->arena, NULL) != LTC_OK ||
        ltc_camera_look_at(&b->cam, size, size, 0.6981317f, eye, at, NULL) != LTC_OK)
        return 1;
    for (i = 0; i < 128; i++)
        for (j = 0; j < 256; j++) {
            float d[3], *px = b->map.data + 3u * (i * 256u + j), up, s;
            ltc_equirect_direction(((float)j + 0.5f) / 256.0f, 1.0f - ((float)i + 0.5f) / 128.0f, d);
            up = d[2] > 0.0f ? d[2] : 0.0f;
            s = 0.6f * d[0] - 0.5f * d[1] + 0.62f * d[2];
            px[0] = 0.1f + 0.5f * up + (s > 0.97f ? 20.0f : 0.0f);
            px[1] = 0.12f + 0.6f * up + (s > 0.97f ? 17.0f : 0.0f);
            px[2] = 0.15f + 0.9f * up + (s > 0.97f ? 12.0f : 0.0f);
        }
    return 0;
}
#endif

/* a frame's arena as frame() splits it */
static size_t frame_bytes(const rb *b, uint32_t size, size_t triangles, unsigned workers, unsigned shadows)
{
    ltc_render_config cfg;
    ltc_render_config_init(&cfg);
    cfg.shadows = shadows;
    cfg.shadow_rays = b->shadow_rays;
    cfg.background = &b->map;
    return ltc_render_frame_bytes(size, size, triangles, workers, &cfg);
}

/* what the studies take above the set-up (frames and parts come and go above its mark): the largest of study_frames'
 * frames (every light, shadows off and on, 1 and 2 workers), study_parts' G-buffer, visibility of a chunk, its
 * colours and shading batch followed by a frame, study_linearity's G-buffer or frame at each size */
static size_t study_bytes(const rb *b, uint32_t base, const uint32_t sizes[RB_SIZES])
{
    size_t most = 0, n, parts[6];
    uint32_t pts = base * base < LTC_RENDER_CHUNK ? base * base : LTC_RENDER_CHUNK;
    unsigned w, sh;
    int l, k;
    for (l = 0; l < b->n_lights; l++) {
        size_t tris = b->lights[l].soup.triangle_count;
        for (w = 1; w <= 2; w++)
            for (sh = 0; sh <= 1; sh++)
                most = (n = frame_bytes(b, base, tris, w, sh)) > most ? n : most;
        for (k = 0; k < RB_SIZES; k++) {
            most = (n = frame_bytes(b, sizes[k], tris, 1, 0)) > most ? n : most;
            most = (n = ltc_gbuffer_bytes(sizes[k], sizes[k], 1)) > most ? n : most;
        }
    }
    for (w = 1; b->n_lights > 1 && w <= 2; w++) {
        parts[0] = ltc_gbuffer_bytes(base, base, w);
        parts[1] = ltc_visibility_bytes(pts, b->lights[1].soup.triangle_count, w);
        parts[2] = parts[3] = parts[4] = (size_t)pts * sizeof(float);
        parts[5] = ltc_shade_batch_bytes(pts, b->lights[1].soup.triangle_count, w);
        most = (n = tool_parts_bytes(parts, 6)) > most ? n : most;
        most = (n = frame_bytes(b, base, b->lights[1].soup.triangle_count, w, 1)) > most ? n : most;
    }
    return most + LTC_ARENA_BASE_ALIGN;
}

int bench_render(int argc, char **argv)
{
    const char *data = NULL, *mesh_name = "suzanne_tiles";
    unsigned long rounds_opt = 3, shadow_rays = 4;
    int quick = 0, rc = 1, rounds, w;
    tool_arena ta;
    rb *b;
    ltc_mesh procedural;
#ifdef LTC_BENCH_HAVE_PLUGINS
    ltc_asset mesh_asset; /* b->mesh points into it */
#endif
    char load[64], cpu[128];
    uint32_t base = 128, sizes[RB_SIZES] = {64, 128, 256};
    static const unsigned levels[3] = {2, 3, 4}, quick_levels[3] = {0, 1, 2};
    static const uint32_t budgets[3] = {320, 1280, 5120}, quick_budgets[3] = {160, 160, 160};
    tool_opt opts[] = {
        TOOL_STRING("--data", "DIR", &data, "the test data folder holding blender/<mesh>"),
        TOOL_STRING("--mesh", "NAME", &mesh_name, "the dataset: suzanne_tiles or sphere_tiles (gt.glb, its first "
                    "test view, env_train.exr)"),
        TOOL_OPTION("--rounds", "R", TOOL_OPT_UINT, &rounds_opt, 1.0, (double)BENCH_MAX_ROUNDS, 0u, 0u, 0,
                    "rounds of every measurement: best times, median ratios"),
        TOOL_UINT("--shadow-rays", "N", &shadow_rays, 1, 64, "rays per (point, light triangle) with shadows"),
        TOOL_FLAG("--quick", &quick, "a smoke run: 32x32 frames (16..48 for the cost per point-triangle), lights of 20 / 80 / 320 and adaptive 160 triangles, 1 round"),
    };
    tool_cmd c = TOOL_CMD("ltcir-bench render",
                          "Time per frame of ltc_render_frame for a 128x128 view of a Blender dataset's mesh under "
                          "uniform (levels 2, 3, 4) and adaptive (320, 1280, 5120) lights fitted to its map, shadows "
                          "off and on, 1 vs 2 workers with the ratio; the parts of a frame alone; and ns per (surface "
                          "point x light triangle) over 64^2..256^2 frames and 320..5120 triangles. Prints the CPU "
                          "and the load average; never a pass/fail on time.",
                          opts);
#ifdef LTC_BENCH_DATA_DIR
    data = LTC_BENCH_DATA_DIR;
#endif
    rc = tool_args_parse(&c, argc, argv);
    if (rc != TOOL_ARGS_RUN)
        return rc;
    rc = 1;
    if (strcmp(mesh_name, "suzanne_tiles") && strcmp(mesh_name, "sphere_tiles"))
        return tool_usage_error(&c, "--mesh %s: expected suzanne_tiles or sphere_tiles", mesh_name);
    rounds = quick ? 1 : (int)rounds_opt;
    if (quick)
        base = 32, sizes[0] = 16, sizes[1] = 32, sizes[2] = 48;
    b = (rb *)calloc(1, sizeof *b);
    if (!b || tool_arena_init(&ta, 0)) { /* each part below reserves its bytes */
        free(b);
        return 1;
    }
    b->arena = &ta.arena;
    b->pool = &ta;
    b->be = ltc_simd_best();
    b->shadow_rays = (unsigned)shadow_rays;
    for (w = 0; w < 2; w++)
        if (tool_port_start(&b->ports[w], (unsigned)w + 1u)) {
            fprintf(stderr, "render: no port of %d workers\n", w + 1);
            goto out;
        }
    if (ltc_port_workers(&b->ports[1].port) != 2)
        fprintf(stderr, "render: note: the second port has %u worker (built without the pthread port)\n",
                ltc_port_workers(&b->ports[1].port));
    if (ltc_mapper_init_mlp(&b->mapper, NULL, NULL) != LTC_OK)
        goto out;
#ifdef LTC_BENCH_HAVE_PLUGINS
    {
        ltc_registry reg;
        ltc_asset views, env;
        ltc_load_options opt;
        ltc_error err;
        char path[1200];
        ltc_registry_init(&reg);
        ltc_error_clear(&err);
        memset(&opt, 0, sizeof opt);
        opt.flags = LTC_LOAD_SKIP_FRAMES;
        if (!data || ltc_plugins_register_all(&reg, &err) != LTC_OK) {
            fprintf(stderr, "render: no data folder or plugins: %s\n", err.message);
            goto out;
        }
        snprintf(path, sizeof path, "%s/blender/%s/gt.glb", data, mesh_name);
        if (tool_arena_reserve(&ta, tool_load_bytes(&reg, path, NULL)))
            goto out;
        if (ltc_load_file(&reg, path, NULL, b->arena, &mesh_asset, &err) != LTC_OK) {
            fprintf(stderr, "render: %s: %s\n", path, err.message);
            goto out;
        }
        snprintf(path, sizeof path, "%s/blender/%s/transforms_test.json", data, mesh_name);
        if (tool_arena_reserve(&ta, tool_load_bytes(&reg, path, &opt)))
            goto out;
        if (ltc_load_file(&reg, path, &opt, b->arena, &views, &err) != LTC_OK || views.dataset.frame_count == 0) {
            fprintf(stderr, "render: %s: %s\n", path, err.message[0] ? err.message : "no frames");
            goto out;
        }
        snprintf(path, sizeof path, "%s/blender/%s/env_train.exr", data, mesh_name);
        if (tool_arena_reserve(&ta, tool_load_bytes(&reg, path, NULL)))
            goto out;
        if (ltc_load_file(&reg, path, NULL, b->arena, &env, &err) != LTC_OK || ltc_equirect_check(&env.image, &err)) {
            fprintf(stderr, "render: %s: %s\n", path, err.message);
            goto out;
        }
        b->mesh = &mesh_asset.mesh;
        b->map = env.image;
        b->cam = camera_at(&views.dataset.frames[0].camera, base);
        printf("mesh %s/gt.glb (%u triangles), its first test view, under env_train.exr\n", mesh_name,
               b->mesh->index_count / 3u);
        (void)procedural;
    }
#else
    (void)data;
    if (tool_arena_reserve(&ta, tool_parts_bytes((size_t[]){ltc_image_bytes(256, 128, 3), ltc_mesh_uv_sphere_bytes(64, 128, 2),
                                                           ltc_material_tiles_bytes(64)}, 3)) ||
        procedural_scene(b, &procedural, base)) {
        fprintf(stderr, "render: the procedural scene does not fit\n");
        goto out;
    }
    b->mesh = &procedural;
    printf("mesh: the in-memory UV sphere (%u triangles; built without the plugins), a procedural sky\n",
           procedural.index_count / 3u);
#endif
    if (tool_arena_reserve(&ta, tool_parts_bytes((size_t[]){ltc_scene_bytes(b->mesh),
                                                           ltc_image_bytes(sizes[RB_SIZES - 1], sizes[RB_SIZES - 1], 4)}, 2)) ||
        ltc_scene_build(&b->scene, b->mesh, b->arena, NULL) != LTC_OK ||
        ltc_image_alloc(&b->out, b->arena, sizes[RB_SIZES - 1], sizes[RB_SIZES - 1], 4, NULL) != LTC_OK)
        goto out;
    for (w = 0; w < 3; w++)
        if (light_build(b, &b->lights[b->n_lights++], quick ? quick_levels[w] : levels[w], 0))
            goto out;
    for (w = 0; w < (quick ? 1 : 3); w++)
        if (light_build(b, &b->lights[b->n_lights++], 0, quick ? quick_budgets[w] : budgets[w]))
            goto out;
    if (tool_arena_reserve(&ta, study_bytes(b, base, sizes))) /* the studies' frames and parts, above this mark */
        goto out;
    cpu_model(cpu, sizeof cpu);
    load_average(load, sizeof load);
    printf("%s, %u CPUs online, SIMD %s; load average %s (1, 5, 15 min) before\n", cpu, tool_threads("ltcir-bench render", 0),
           ltc_simd_name(b->be), load);
    if (study_frames(b, &b->cam, rounds) || study_parts(b, &b->cam, &b->lights[1], rounds) ||
        study_linearity(b, sizes, rounds))
        goto out;
    load_average(load, sizeof load);
    printf("\nload average %s after\n", load);
    rc = 0;
out:
    for (w = 0; w < 2; w++)
        tool_port_stop(&b->ports[w]);
    tool_arena_free(&ta);
    free(b);
    return rc;
}
