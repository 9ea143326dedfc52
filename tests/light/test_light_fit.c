/* tests/light/test_light_fit.c -- fitting gradation lights to equirectangular maps (core/light_fit.c): a map
 * rendered from a light is fitted back to float precision, the fit is non-negative, its error falls with the
 * level and the budget, refinement keeps the mesh conforming and puts triangles where the map is sharp,
 * results are bitwise the same for any worker count, arena sizes are exact, bad input is refused.
 *
 * Synthetic maps are 128 x 64 so the cases fit a Cortex-M board's 3 MiB of RAM (about 2.3 MiB of static data);
 * the real map (blender sphere_tiles, 256 x 128) is read when the EXR plugin is built and the file exists. */
#include <stdint.h>

#include "ltcir/light_fit.h"
#include "ltcir/port_serial.h"
#include "ltcir/texture.h"
#ifdef LTC_TEST_HAVE_PTHREAD
#  include "ltcir/port_pthread.h"
#endif
#ifdef LTC_TEST_HAVE_EXR
#  include "ltcir/plugin_exr.h"
#endif
#ifdef LTC_CORE_DOUBLE
#  include "ltcir/ggx.h"
#  include "ref/env_ref.h"
#endif
#include "ltc_test.h"

#ifdef LTC_TEST_HAVE_EXR /* the only reader of the test data */

#endif

#define MW 128u
#define MH 64u
#define MEM_SIZE ((size_t)3 << 19) /* 1.5 MiB */
static unsigned char mem_raw[MEM_SIZE + 64];
static float map_px[MW * MH * 3], out_px[MW * MH * 3];

static unsigned char *mem_at(size_t off)
{
    uintptr_t p = (uintptr_t)mem_raw;
    return (unsigned char *)((p + 63u) & ~(uintptr_t)63u) + off;
}

static ltc_image image_of(float *px, uint32_t w, uint32_t h)
{
    ltc_image im;
    im.width = w, im.height = h, im.channels = 3, im.encoding = LTC_IMAGE_LINEAR, im.data = px;
    return im;
}

/* ---- synthetic maps ---------------------------------------------------------------------------------- */

/* a studio soft box: azimuth 0.3..0.9 rad, elevation 0.35..0.75 rad (texture.h's frame) */
static int in_box(const float d[3])
{
    float az = atan2f(d[1], d[0]), el = asinf(d[2] > 1.0f ? 1.0f : d[2] < -1.0f ? -1.0f : d[2]);
    return az > 0.3f && az < 0.9f && el > 0.35f && el < 0.75f;
}

static void smooth_sky(const float d[3], float rgb[3])
{
    float up = d[2] > 0.0f ? d[2] : 0.0f;
    rgb[0] = 0.2f + 0.6f * up + 0.3f * d[0] * d[0];
    rgb[1] = 0.25f + 0.5f * up + 0.2f * d[1] * d[1];
    rgb[2] = 0.3f + 0.9f * up;
}

/* the sky plus a sharp box of radiance 8 (point-sampled at the pixel centres) */
static void make_box_map(float *px, uint32_t w, uint32_t h)
{
    uint32_t i, j;
    for (i = 0; i < h; i++)
        for (j = 0; j < w; j++) {
            float d[3], *p = px + ((size_t)i * w + j) * 3;
            ltc_equirect_direction(((float)j + 0.5f) / (float)w, 1.0f - ((float)i + 0.5f) / (float)h, d);
            smooth_sky(d, p);
            if (in_box(d))
                p[0] += 8.0f, p[1] += 7.0f, p[2] += 6.0f;
        }
}

static void sky_cb(void *user, const float d[3], float rgb[3])
{
    (void)user;
    smooth_sky(d, rgb);
}

/* ---- helpers ----------------------------------------------------------------------------------------- */

static int alloc_icosphere(ltc_light *l, unsigned level, ltc_gradation_model model, ltc_arena *a)
{
    ltc_error err;
    if (ltc_light_alloc(l, (uint32_t)ltc_icosphere_vertices(level), (uint32_t)ltc_icosphere_triangles(level), model, a,
                        &err) != LTC_OK ||
        ltc_light_set_icosphere(l, level, &err) != LTC_OK) {
        fprintf(stderr, "%s\n", err.message);
        return 0;
    }
    return 1;
}

static int alloc_budget(ltc_light *l, uint32_t budget, ltc_gradation_model model, ltc_arena *a)
{
    uint32_t vc, tc;
    ltc_light_refine_capacity(budget, &vc, &tc);
    return ltc_light_alloc(l, vc, tc, model, a, NULL) == LTC_OK;
}

/* the fitted light rendered at the map's size (4 x 4 samples a pixel) against the map: relative RMS */
static float map_error(const ltc_light *l, const ltc_image *map, ltc_arena *a)
{
    ltc_arena_mark mark = ltc_arena_save(a);
    ltc_image out;
    ltc_equirect_error e;
    ltc_error err;
    e.rms_relative = -1.0f;
    if (ltc_image_alloc(&out, a, map->width, map->height, 3, &err) != LTC_OK ||
        ltc_light_to_equirect(l, 4, NULL, a, &out, &err) != LTC_OK)
        fprintf(stderr, "%s\n", err.message);
    else
        CHECK(ltc_equirect_compare(&out, map, &e, &err) == LTC_OK);
    ltc_arena_rewind(a, mark);
    return e.rms_relative;
}

/* Every directed edge once and its reverse once, every vertex used, Euler's V - E + F = 2. */
static int conforming(const ltc_light *l, ltc_arena *a)
{
    uint32_t V = l->vertex_count, T = l->triangle_count, *start, *tri, i, t, q, edges = 0;
    ltc_arena_mark mark = ltc_arena_save(a);
    int ok = 1, k;
    if (ltc_arena_calloc(a, (size_t)V + 1u, sizeof(uint32_t), 0, (void **)&start) != LTC_OK ||
        ltc_arena_alloc_array(a, (size_t)T * 3u, sizeof(uint32_t), 0, (void **)&tri) != LTC_OK)
        return 0;
    for (q = 0; q < 3u * T; q++)
        start[l->triangles[q] + 1u]++;
    for (i = 0; i < V; i++) {
        if (start[i + 1] == 0) {
            fprintf(stderr, "vertex %u is used by no triangle\n", (unsigned)i);
            ok = 0;
        }
        start[i + 1] += start[i];
    }
    for (q = 0; q < 3u * T; q++)
        tri[start[l->triangles[q]]++] = q / 3u;
    for (i = V; i > 0; i--)
        start[i] = start[i - 1];
    start[0] = 0;
    for (t = 0; t < T && ok; t++)
        for (k = 0; k < 3; k++) {
            uint32_t va = l->triangles[3 * t + (uint32_t)k], vb = l->triangles[3 * t + (uint32_t)(k + 1) % 3];
            int same = 0, rev = 0, j;
            for (q = start[va]; q < start[va + 1]; q++) {
                const uint32_t *u = &l->triangles[3 * tri[q]];
                for (j = 0; j < 3; j++) {
                    same += u[j] == va && u[(j + 1) % 3] == vb;
                    rev += u[j] == vb && u[(j + 1) % 3] == va;
                }
            }
            if (same != 1 || rev != 1) {
                fprintf(stderr, "edge %u -> %u of triangle %u: %d copies, %d reverses\n", (unsigned)va,
                        (unsigned)vb, (unsigned)t, same, rev);
                ok = 0;
            }
            edges += va < vb;
        }
    if (ok && (long)V - (long)edges + (long)T != 2) {
        fprintf(stderr, "Euler: V %u - E %u + F %u != 2\n", (unsigned)V, (unsigned)edges, (unsigned)T);
        ok = 0;
    }
    ltc_arena_rewind(a, mark);
    return ok;
}

static uint32_t triangles_in_box(const ltc_light *l)
{
    uint32_t t, n = 0;
    for (t = 0; t < l->triangle_count; t++) {
        float c[3] = {0.0f, 0.0f, 0.0f};
        int k, j;
        for (k = 0; k < 3; k++)
            for (j = 0; j < 3; j++)
                c[j] += l->direction[3 * l->triangles[3 * t + (uint32_t)k] + (uint32_t)j];
        {
            float len = sqrtf(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
            c[0] /= len, c[1] /= len, c[2] /= len;
        }
        n += (uint32_t)in_box(c);
    }
    return n;
}

/* A real map (tests/data/blender/sphere_tiles/NAME.exr, 256 x 128: env_train the studio, env_relight the sunset) in
 * a heap arena of 24 MiB; 0 when the EXR plugin is not built, or (failing the case, naming the file) when the file
 * is missing. */
static int load_named_map(const char *name, ltc_image *env, ltc_arena *a, unsigned char **block)
{
#ifdef LTC_TEST_HAVE_EXR
    char path[1024];
    size_t n = (size_t)8 << 20, got;
    unsigned char *buf;
    ltc_error err;
    FILE *f;
    snprintf(path, sizeof path, "%s/blender/sphere_tiles/%s.exr", ltc_test_data_dir(), name);
    if (!(f = fopen(path, "rb"))) {
        CHECK_MSG(0, "missing test input: %s", path);
        return 0;
    }
    buf = (unsigned char *)malloc(n);
    *block = (unsigned char *)malloc((size_t)24 << 20);
    got = buf ? fread(buf, 1, n, f) : 0;
    fclose(f);
    if (!buf || !*block || got == 0 || got == n) {
        CHECK(!"cannot read the real map");
        free(buf);
        return 0;
    }
    ltc_arena_init(a, *block, (size_t)24 << 20);
    if (ltc_exr_load_memory(buf, got, NULL, a, env, &err) != LTC_OK) {
        CHECK_MSG(0, "%s", err.message);
        free(buf);
        return 0;
    }
    free(buf);
    return 1;
#else
    (void)name, (void)env, (void)a, (void)block;
    printf("real map skipped: built without the EXR plugin\n");
    return 0;
#endif
}

/* the studio map (sphere_tiles env_train.exr) */
static int load_real_map(ltc_image *env, ltc_arena *a, unsigned char **block)
{
    return load_named_map("env_train", env, a, block);
}

/* ---- cases ------------------------------------------------------------------------------------------- */

/* A map rendered from a gradation light (one sample per pixel) is fitted back (one sample per pixel) to float
 * precision, for both models. */
static void t_recover(void)
{
    int model;
    for (model = 0; model < 2; model++) {
        ltc_arena a;
        ltc_light truth, fit;
        ltc_image map = image_of(map_px, MW, MH);
        ltc_light_fit_options o;
        ltc_light_fit_stats st;
        ltc_error err;
        float top = 0.0f, worst = 0.0f;
        uint32_t i;
        ltc_arena_init(&a, mem_at(0), MEM_SIZE);
        CHECK(alloc_icosphere(&truth, 2, (ltc_gradation_model)model, &a));
        CHECK(ltc_light_sample(&truth, sky_cb, NULL, &err) == LTC_OK);
        CHECK_MSG(ltc_light_to_equirect(&truth, 1, NULL, &a, &map, &err) == LTC_OK, "%s", err.message);
        CHECK(alloc_icosphere(&fit, 2, (ltc_gradation_model)model, &a));
        ltc_light_fit_options_init(&o);
        o.subsamples = 1;
        CHECK_MSG(ltc_light_fit(&fit, &map, &o, NULL, &a, NULL, &st, &err) == LTC_OK, "%s", err.message);
        for (i = 0; i < 3u * truth.vertex_count; i++) {
            float d = fabsf(fit.radiance[i] - truth.radiance[i]);
            top = truth.radiance[i] > top ? truth.radiance[i] : top;
            worst = d > worst ? d : worst;
        }
        printf("model %d: %u sweeps, converged %d, largest vertex error %.3g of %.3g, rms %.3g\n", model, st.sweeps,
               st.converged, (double)worst, (double)top, (double)st.rms_relative);
        CHECK(st.converged);
        CHECK_MSG(worst <= 4e-6f * top, "model %d: vertex error %g", model, (double)worst);
        CHECK(st.rms_relative < 1e-5f);
        CHECK_EQ_INT(st.samples_covered, st.samples);
        CHECK_EQ_INT(st.empty_triangles, 0);
        CHECK(ltc_light_validate(&fit, &err) == LTC_OK);
    }
}

/* A sharp box on a black background: least squares rings below zero beside it; the fit stays >= 0 exactly and
 * the constraint is active. */
static void t_nonnegative(void)
{
    ltc_arena a;
    ltc_light l;
    ltc_image map = image_of(map_px, MW, MH);
    ltc_light_fit_stats st;
    ltc_error err;
    uint32_t i, p, zeros = 0;
    for (p = 0; p < MW * MH; p++) {
        float d[3];
        ltc_equirect_direction(((float)(p % MW) + 0.5f) / (float)MW, 1.0f - ((float)(p / MW) + 0.5f) / (float)MH, d);
        map_px[3 * p] = map_px[3 * p + 1] = map_px[3 * p + 2] = in_box(d) ? 10.0f : 0.0f;
    }
    ltc_arena_init(&a, mem_at(0), MEM_SIZE);
    CHECK(alloc_icosphere(&l, 3, LTC_GRADATION_AFFINE, &a));
    CHECK_MSG(ltc_light_fit(&l, &map, NULL, NULL, &a, NULL, &st, &err) == LTC_OK, "%s", err.message);
    for (i = 0; i < 3u * l.vertex_count; i++) {
        CHECK(l.radiance[i] >= 0.0f);
        zeros += l.radiance[i] == 0.0f;
    }
    printf("%u of %u values held at 0, %u sweeps\n", (unsigned)zeros, (unsigned)(3u * l.vertex_count), st.sweeps);
    CHECK(zeros > 0 && zeros == st.zero_values);
    CHECK(zeros < 3u * l.vertex_count); /* the box is lit */
    CHECK(st.converged);
    CHECK(ltc_light_validate(&l, &err) == LTC_OK);
}

static void levels_fall(const ltc_image *map, ltc_arena *a, const char *what)
{
    float prev = 1e30f;
    unsigned level;
    for (level = 1; level <= 4; level++) {
        ltc_arena_mark mark = ltc_arena_save(a);
        ltc_light l;
        ltc_light_fit_stats st;
        ltc_error err;
        float e;
        CHECK(alloc_icosphere(&l, level, LTC_GRADATION_AFFINE, a));
        CHECK_MSG(ltc_light_fit(&l, map, NULL, NULL, a, NULL, &st, &err) == LTC_OK, "%s", err.message);
        e = map_error(&l, map, a);
        printf("%s level %u: map error %.4f, objective rms %.4f, %u sweeps\n", what, level, (double)e,
               (double)st.rms_relative, st.sweeps);
        CHECK_MSG(e < prev, "%s: level %u error %g not below %g", what, level, (double)e, (double)prev);
        CHECK(st.converged);
        prev = e;
        ltc_arena_rewind(a, mark);
    }
}

static void t_error_falls_level(void)
{
    ltc_arena a;
    ltc_image map = image_of(map_px, MW, MH);
    make_box_map(map_px, MW, MH);
    ltc_arena_init(&a, mem_at(0), MEM_SIZE);
    levels_fall(&map, &a, "box");
    {
        ltc_image env;
        ltc_arena b;
        unsigned char *block = NULL;
        if (load_real_map(&env, &b, &block))
            levels_fall(&env, &b, "sphere_tiles env_train");
        free(block);
    }
}

static void budgets_fall(const ltc_image *map, ltc_arena *a, const uint32_t *budgets, size_t n, const char *what)
{
    float prev = 1e30f;
    size_t i;
    for (i = 0; i < n; i++) {
        ltc_arena_mark mark = ltc_arena_save(a);
        ltc_light l;
        ltc_light_refine_stats rs;
        ltc_error err;
        float e;
        CHECK(alloc_budget(&l, budgets[i], LTC_GRADATION_AFFINE, a));
        CHECK_MSG(ltc_light_fit_adaptive(&l, map, budgets[i], NULL, NULL, a, NULL, &rs, &err) == LTC_OK, "%s",
                  err.message);
        e = map_error(&l, map, a);
        printf("%s budget %u: %u triangles from level %u in %u rounds, map error %.4f\n", what, (unsigned)budgets[i],
               (unsigned)l.triangle_count, rs.start_level, rs.rounds, (double)e);
        CHECK_MSG(e < prev, "%s: budget %u error %g not below %g", what, (unsigned)budgets[i], (double)e, (double)prev);
        CHECK(l.triangle_count <= budgets[i]);
        prev = e;
        ltc_arena_rewind(a, mark);
    }
}

/* Error falls with the budget (up to where the 128 x 64 map has nothing finer to show), and adaptive 1280 beats
 * uniform level 3 (1280 triangles) on a sharp map, synthetic and real. */
static void t_error_falls_budget(void)
{
    static const uint32_t small[] = {160, 320, 640}, real[] = {320, 1280, 5120};
    ltc_arena a;
    ltc_image map = image_of(map_px, MW, MH), env;
    unsigned char *block = NULL;
    int k;
    make_box_map(map_px, MW, MH);
    ltc_arena_init(&a, mem_at(0), MEM_SIZE);
    budgets_fall(&map, &a, small, 3, "box");
    for (k = 0; k < 2; k++) {
        const ltc_image *m = &map;
        ltc_arena *ar = &a, b;
        ltc_light l;
        float uniform, adaptive;
        ltc_arena_mark mark;
        if (k == 1) {
            if (!load_real_map(&env, &b, &block))
                break;
            budgets_fall(&env, &b, real, 3, "sphere_tiles env_train");
            m = &env, ar = &b;
        }
        mark = ltc_arena_save(ar);
        CHECK(alloc_icosphere(&l, 3, LTC_GRADATION_AFFINE, ar));
        CHECK(ltc_light_fit(&l, m, NULL, NULL, ar, NULL, NULL, NULL) == LTC_OK);
        uniform = map_error(&l, m, ar);
        ltc_arena_rewind(ar, mark);
        CHECK(alloc_budget(&l, 1280, LTC_GRADATION_AFFINE, ar));
        CHECK(ltc_light_fit_adaptive(&l, m, 1280, NULL, NULL, ar, NULL, NULL, NULL) == LTC_OK);
        adaptive = map_error(&l, m, ar);
        ltc_arena_rewind(ar, mark);
        printf("%s: uniform level 3 map error %.4f, adaptive 1280 %.4f\n", k ? "sphere_tiles env_train" : "box",
               (double)uniform, (double)adaptive);
        CHECK(adaptive < 0.8f * uniform);
    }
    free(block);
}

/* The solid angles of a light's triangles add up to 4 pi when the closed mesh covers the sphere once (a fold-over
 * covers some of it twice and another part not at all, or with a negative triangle) */
static float total_solid_angle(const ltc_light *l)
{
    float sum = 0.0f;
    uint32_t t;
    for (t = 0; t < l->triangle_count; t++) {
        const uint32_t *v = &l->triangles[3 * t];
        sum += ltc_sph_solid_angle_signed(&l->direction[3 * v[0]], &l->direction[3 * v[1]], &l->direction[3 * v[2]]);
    }
    return sum;
}

/* The properties every refined light has: within the budget and its capacities, F / 2 + 2 vertices, every triangle
 * counted (start level, bisections and the edge stage's vertices), valid (unit directions, counter-clockwise, no
 * degenerate triangle, radiance >= 0), closed and conforming, covering the sphere once, every sample owned once. */
static void refined_properties(const ltc_light *l, const ltc_light_refine_stats *rs, uint32_t budget, ltc_arena *a,
                               const char *what)
{
    uint32_t vc, tc, t;
    ltc_error err;
    float omega = total_solid_angle(l);
    ltc_light_refine_capacity(budget, &vc, &tc);
    CHECK_MSG(l->triangle_count <= budget && l->triangle_count <= tc && l->vertex_count <= vc, "%s", what);
    CHECK_EQ_INT(l->vertex_count, l->triangle_count / 2u + 2u);
    CHECK_EQ_INT(2u * (rs->bisections + rs->edge_vertices) + ltc_icosphere_triangles(rs->start_level), l->triangle_count);
    CHECK_MSG(ltc_light_validate(l, &err) == LTC_OK, "%s: %s", what, err.message);
    CHECK_MSG(conforming(l, a), "%s", what);
    CHECK_MSG(fabsf(omega - 4.0f * 3.14159265f) < 2e-3f, "%s: the triangles cover %.6f sr", what, (double)omega);
    CHECK_EQ_INT(rs->fit.samples_covered, rs->fit.samples);
    for (t = 0; t < 3u * l->vertex_count; t++)
        CHECK(l->radiance[t] >= 0.0f);
}

/* Refinement keeps the mesh closed and conforming, stays within the budget and concentrates on the box: with the
 * map's edges (the default) and by bisection alone. */
static void t_refine_conforming(void)
{
    static const uint32_t budgets[] = {80, 1000, 1281, 3000};
    ltc_arena a;
    ltc_image map = image_of(map_px, MW, MH);
    uint32_t uniform_in_box;
    size_t i;
    int edges;
    make_box_map(map_px, MW, MH);
    ltc_arena_init(&a, mem_at(0), MEM_SIZE);
    {
        ltc_light u;
        ltc_arena_mark mark = ltc_arena_save(&a);
        CHECK(alloc_icosphere(&u, 3, LTC_GRADATION_AFFINE, &a));
        uniform_in_box = triangles_in_box(&u);
        ltc_arena_rewind(&a, mark);
    }
    for (edges = 1; edges >= 0; edges--)
        for (i = 0; i < sizeof budgets / sizeof budgets[0]; i++) {
            ltc_arena_mark mark = ltc_arena_save(&a);
            ltc_light l;
            ltc_light_refine_options ro;
            ltc_light_refine_stats rs;
            ltc_error err;
            char what[64];
            CHECK(alloc_budget(&l, budgets[i], LTC_GRADATION_LINEAR, &a));
            ltc_light_refine_options_init(&ro);
            ro.edges = edges;
            CHECK_MSG(ltc_light_fit_adaptive(&l, &map, budgets[i], &ro, NULL, &a, NULL, &rs, &err) == LTC_OK, "%s",
                      err.message);
            printf("%s, budget %u: %u triangles, %u vertices, %u bisections, %u edge vertices (%u runs), %u in the box "
                   "(uniform level 3: %u)\n",
                   edges ? "edges" : "bisection", (unsigned)budgets[i], (unsigned)l.triangle_count,
                   (unsigned)l.vertex_count, (unsigned)rs.bisections, (unsigned)rs.edge_vertices,
                   (unsigned)rs.edge_runs, (unsigned)triangles_in_box(&l), (unsigned)uniform_in_box);
            snprintf(what, sizeof what, "%s budget %u", edges ? "edges" : "bisection", (unsigned)budgets[i]);
            refined_properties(&l, &rs, budgets[i], &a, what);
            CHECK(budgets[i] < 160 || l.triangle_count + 2u > budgets[i]); /* the box keeps refinement going */
            if (!edges)
                CHECK_EQ_INT(rs.edge_vertices + rs.edge_snapped + rs.edge_runs, 0);
            if (budgets[i] == 1281)
                CHECK(triangles_in_box(&l) > 2u * uniform_in_box);
            ltc_arena_rewind(&a, mark);
        }
}

/* ---- the map's edges ---------------------------------------------------------------------------------- */

/* direction of azimuth / elevation in degrees (texture.h's frame) */
static void dir_deg(float az, float el, float d[3])
{
    float a = az * 3.14159265f / 180.0f, e = el * 3.14159265f / 180.0f;
    d[0] = cosf(e) * cosf(a), d[1] = cosf(e) * sinf(a), d[2] = sinf(e);
}

/* inside the spherical polygon v[0..n-1] (great-circle edges, either winding) */
static int in_polygon(const float (*v)[3], int n, const float d[3])
{
    int k, pos = 0, neg = 0;
    for (k = 0; k < n; k++) {
        const float *a = v[k], *b = v[(k + 1) % n];
        float c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
        float s = c[0] * d[0] + c[1] * d[1] + c[2] * d[2];
        pos += s > 0.0f, neg += s < 0.0f;
    }
    return pos == n || neg == n;
}

/* Which light a direction sees on the polygon map: 1 a tilted quadrilateral window, 2 a small triangle, 0 the sky */
static int polygon_light(const float d[3])
{
    float quad[4][3], tri[3][3];
    dir_deg(20.0f, 10.0f, quad[0]), dir_deg(62.0f, 4.0f, quad[1]), dir_deg(66.0f, 38.0f, quad[2]);
    dir_deg(14.0f, 46.0f, quad[3]);
    dir_deg(-120.0f, 22.0f, tri[0]), dir_deg(-100.0f, 27.0f, tri[1]), dir_deg(-113.0f, 41.0f, tri[2]);
    if (in_polygon((const float(*)[3])quad, 4, d))
        return 1;
    return in_polygon((const float(*)[3])tri, 3, d) ? 2 : 0;
}

/* The polygon map: the smooth sky plus the two polygonal lights, point-sampled at the pixel centres (hard edges:
 * pixel staircases, as in the Blender maps) */
static void make_polygon_map(float *px, unsigned char *which, uint32_t w, uint32_t h)
{
    uint32_t i, j;
    for (i = 0; i < h; i++)
        for (j = 0; j < w; j++) {
            float d[3], *p = px + ((size_t)i * w + j) * 3;
            int k;
            ltc_equirect_direction(((float)j + 0.5f) / (float)w, 1.0f - ((float)i + 0.5f) / (float)h, d);
            smooth_sky(d, p);
            k = polygon_light(d);
            which[(size_t)i * w + j] = (unsigned char)k;
            if (k == 1)
                p[0] += 12.0f, p[1] += 10.0f, p[2] += 8.0f;
            else if (k == 2)
                p[0] += 30.0f, p[1] += 28.0f, p[2] += 25.0f;
        }
}

/* The staircase corners of the lights' pixels that a mesh vertex is within 0.25 pixel of, and how many there are:
 * corner (x, y) is one where the 2 x 2 pixels around it are not split into two straight halves. */
static void corners_found(const ltc_light *l, const unsigned char *which, uint32_t w, uint32_t h, uint32_t *found,
                          uint32_t *total)
{
    uint32_t x, y, i;
    *found = *total = 0;
    for (y = 1; y < h; y++)
        for (x = 0; x < w; x++) {
            uint32_t xl = x ? x - 1u : w - 1u;
            int a = which[(size_t)(y - 1u) * w + xl], b = which[(size_t)(y - 1u) * w + x];
            int c = which[(size_t)y * w + xl], d = which[(size_t)y * w + x];
            int straight = (a == b && c == d) || (a == c && b == d);
            float best = 1e9f;
            if (straight)
                continue;
            (*total)++;
            for (i = 0; i < l->vertex_count; i++) {
                float u, v, dx, dy;
                ltc_equirect_uv(&l->direction[3 * i], &u, &v);
                dx = u * (float)w - (float)x, dy = (1.0f - v) * (float)h - (float)y;
                dx -= (float)w * floorf(dx / (float)w + 0.5f);
                best = dx * dx + dy * dy < best ? dx * dx + dy * dy : best;
            }
            *found += best <= 0.0625f;
        }
}

/* A map with two known polygonal lights: the edge stage finds their edges -- a mesh vertex at every staircase
 * corner of their pixels, every run's two sides made constrained edges -- and the map error is far below the
 * bisection's with the same triangles (and below bisection's with four times as many). */
static void t_edges_polygon(void)
{
    static unsigned char which[MW * MH];
    static const uint32_t budgets[] = {640, 2560};
    ltc_arena a;
    ltc_image map = image_of(map_px, MW, MH);
    float err_edges = 0.0f, err_bisect[2] = {0.0f, 0.0f};
    int b, edges;
    make_polygon_map(map_px, which, MW, MH);
    ltc_arena_init(&a, mem_at(0), MEM_SIZE);
    for (b = 0; b < 2; b++)
        for (edges = 1; edges >= 0; edges--) {
            ltc_arena_mark mark = ltc_arena_save(&a);
            ltc_light l;
            ltc_light_refine_options ro;
            ltc_light_refine_stats rs;
            ltc_error err;
            uint32_t found, total;
            float e;
            if (b == 1 && edges)
                continue; /* bisection alone at 4x the triangles */
            CHECK(alloc_budget(&l, budgets[b], LTC_GRADATION_AFFINE, &a));
            ltc_light_refine_options_init(&ro);
            ro.edges = edges;
            CHECK_MSG(ltc_light_fit_adaptive(&l, &map, budgets[b], &ro, NULL, &a, NULL, &rs, &err) == LTC_OK, "%s",
                      err.message);
            e = map_error(&l, &map, &a);
            corners_found(&l, which, MW, MH, &found, &total);
            printf("%s %u: map error %.4f, %u runs, %u + %u snapped edge vertices, %u constrained edges (%u failed), "
                   "%u of %u staircase corners at a vertex, %u candidates\n",
                   edges ? "edges" : "bisection", (unsigned)budgets[b], (double)e, (unsigned)rs.edge_runs,
                   (unsigned)rs.edge_vertices, (unsigned)rs.edge_snapped, (unsigned)rs.edge_segments,
                   (unsigned)rs.edge_segments_failed, (unsigned)found, (unsigned)total, rs.candidates);
            refined_properties(&l, &rs, budgets[b], &a, edges ? "polygon, edges" : "polygon, bisection");
            if (edges) {
                err_edges = e;
                CHECK(total > 20u && found == total);
                CHECK(rs.edge_runs > 0 && rs.edge_segments == 2u * rs.edge_runs && rs.edge_segments_failed == 0);
                CHECK(rs.edge_points_failed == 0 && rs.edge_tolerance == 0.0f);
            } else {
                err_bisect[b] = e;
                CHECK(rs.edge_runs == 0 && found < total / 2u);
            }
            ltc_arena_rewind(&a, mark);
        }
    CHECK_MSG(err_edges < 0.1f * err_bisect[0], "edges %g, bisection %g at 640 triangles", (double)err_edges,
              (double)err_bisect[0]);
    CHECK_MSG(err_edges < 0.25f * err_bisect[1], "edges at 640 %g, bisection at 2560 %g", (double)err_edges,
              (double)err_bisect[1]);
}

/* The mesh stays a valid closed, conforming, once-covering light on maps made to stress the edge stage: isolated
 * bright pixels (four-way corners everywhere), a checkerboard (more edges than any allowance), a one-pixel-wide
 * ring (strips side by side), a map whose edges touch the poles' rows and the seam, and the box at small budgets;
 * the arena's peak is the prediction for each. */
static void t_edges_properties(void)
{
    static const uint32_t budgets[] = {80, 640, 2048};
    ltc_image map = image_of(map_px, MW, MH);
    int kind;
    for (kind = 0; kind < 5; kind++) {
        uint32_t i, j, bi;
        uint64_t seed = 42u + (uint64_t)kind;
        for (i = 0; i < MH; i++)
            for (j = 0; j < MW; j++) {
                float d[3], *p = map_px + ((size_t)i * MW + j) * 3, v = 0.1f;
                ltc_equirect_direction(((float)j + 0.5f) / (float)MW, 1.0f - ((float)i + 0.5f) / (float)MH, d);
                seed = seed * 6364136223846793005ull + 1442695040888963407ull;
                if (kind == 0)
                    v = (seed >> 58) == 0 ? 40.0f : 0.1f; /* about 1 pixel in 64 */
                else if (kind == 1)
                    v = ((i / 2u) + (j / 3u)) % 2u ? 3.0f : 0.1f;
                else if (kind == 2) {
                    float c[3], cs;
                    dir_deg(-60.0f, 20.0f, c);
                    cs = c[0] * d[0] + c[1] * d[1] + c[2] * d[2];
                    v = cs > cosf(0.45f) && cs < cosf(0.40f) ? 20.0f : 0.1f;
                } else if (kind == 3)
                    v = i < 3u || i >= MH - 3u || j < 2u || j >= MW - 2u || (j > 60u && j < 64u) ? 15.0f : 0.2f;
                else {
                    smooth_sky(d, p);
                    v = in_box(d) ? p[0] + 8.0f : p[0];
                }
                p[0] = v, p[1] = 0.8f * v, p[2] = 0.6f * v;
            }
        for (bi = 0; bi < sizeof budgets / sizeof budgets[0]; bi++) {
            ltc_light l;
            ltc_light_refine_stats rs;
            ltc_arena la, sa;
            ltc_error err;
            char what[64];
            size_t need = ltc_light_refine_bytes(MW, MH, 0, budgets[bi]);
            ltc_arena_init(&la, mem_at(0), MEM_SIZE / 2);
            CHECK(alloc_budget(&l, budgets[bi], LTC_GRADATION_AFFINE, &la));
            CHECK(need < MEM_SIZE / 2);
            ltc_arena_init(&sa, mem_at(MEM_SIZE / 2), need);
            CHECK_MSG(ltc_light_fit_adaptive(&l, &map, budgets[bi], NULL, NULL, &sa, NULL, &rs, &err) == LTC_OK, "%s",
                      err.message);
            CHECK_EQ_INT(ltc_arena_high_water(&sa), need);
            printf("map %d budget %u: %u triangles, %u runs (threshold %g, tolerance %g), %u + %u snapped edge "
                   "vertices, %u failed points, %u constrained edges, %u failed, %u candidates, objective rms %.4f\n",
                   kind, (unsigned)budgets[bi], (unsigned)l.triangle_count, (unsigned)rs.edge_runs,
                   (double)rs.edge_threshold, (double)rs.edge_tolerance, (unsigned)rs.edge_vertices,
                   (unsigned)rs.edge_snapped, (unsigned)rs.edge_points_failed, (unsigned)rs.edge_segments,
                   (unsigned)rs.edge_segments_failed, rs.candidates, (double)rs.fit.rms_relative);
            snprintf(what, sizeof what, "map %d budget %u", kind, (unsigned)budgets[bi]);
            ltc_arena_init(&sa, mem_at(MEM_SIZE / 2), MEM_SIZE / 2);
            refined_properties(&l, &rs, budgets[bi], &sa, what);
        }
    }
}

/* The regression guard of the target (map error at 1280 triangles <= 5 % on the studio and the sunset
 * maps; 12-17 % by bisection alone): the numbers docs/light.md measures, at a margin of about 1.5x. */
static void t_edges_real_maps(void)
{
    static const char *names[2] = {"env_train", "env_relight"};
    /* guards (map relative RMS) at 320, 1280, 5120 triangles; measured 12.8 / 0.36 / 0.08 % and 1.2 / 0.17 / 0.08 % */
    static const float guard[2][3] = {{0.18f, 0.006f, 0.0015f}, {0.02f, 0.003f, 0.0015f}};
    static const uint32_t budgets[3] = {320, 1280, 5120};
    int m, b;
    for (m = 0; m < 2; m++) {
        ltc_image env;
        ltc_arena ar;
        unsigned char *block = NULL;
        if (!load_named_map(names[m], &env, &ar, &block))
            break;
        for (b = 0; b < 3; b++) {
            ltc_arena_mark mark = ltc_arena_save(&ar);
            ltc_light l;
            ltc_light_refine_stats rs;
            ltc_error err;
            float e;
            CHECK(alloc_budget(&l, budgets[b], LTC_GRADATION_AFFINE, &ar));
            CHECK_MSG(ltc_light_fit_adaptive(&l, &env, budgets[b], NULL, NULL, &ar, NULL, &rs, &err) == LTC_OK, "%s",
                      err.message);
            e = map_error(&l, &env, &ar);
            printf("%s budget %u: map error %.5f (guard %.4f), %u runs, %u edge vertices\n", names[m],
                   (unsigned)budgets[b], (double)e, (double)guard[m][b], (unsigned)rs.edge_runs,
                   (unsigned)rs.edge_vertices);
            CHECK_MSG(e >= 0.0f && e < guard[m][b], "%s budget %u: map error %g above the guard %g", names[m],
                      (unsigned)budgets[b], (double)e, (double)guard[m][b]);
            refined_properties(&l, &rs, budgets[b], &ar, names[m]);
            ltc_arena_rewind(&ar, mark);
        }
        free(block);
    }
}

/* The same bits for any port and worker count: a fit, a refinement, an export. */
typedef struct run_result {
    float radiance[3 * 1500];
    uint32_t triangles[3 * 2560];
    uint32_t nt;
    float fit[3 * 642];
} run_result;
static run_result results[2]; /* the first run, and the run compared with it */
static float export_px[2][MW * MH * 3];

static void run_all(const ltc_port *port, run_result *r, float *px)
{
    ltc_arena a;
    ltc_light l;
    ltc_image map = image_of(map_px, MW, MH), out = image_of(px, MW, MH);
    ltc_error err;
    ltc_arena_init(&a, mem_at(0), MEM_SIZE);
    CHECK(alloc_icosphere(&l, 3, LTC_GRADATION_AFFINE, &a));
    CHECK_MSG(ltc_light_fit(&l, &map, NULL, port, &a, NULL, NULL, &err) == LTC_OK, "%s", err.message);
    memcpy(r->fit, l.radiance, sizeof r->fit);
    ltc_arena_init(&a, mem_at(0), MEM_SIZE);
    CHECK(alloc_budget(&l, 2560, LTC_GRADATION_AFFINE, &a));
    CHECK_MSG(ltc_light_fit_adaptive(&l, &map, 2560, NULL, port, &a, NULL, NULL, &err) == LTC_OK, "%s", err.message);
    memset(r->radiance, 0, sizeof r->radiance);
    memcpy(r->radiance, l.radiance, (size_t)l.vertex_count * 3u * sizeof(float));
    memcpy(r->triangles, l.triangles, (size_t)l.triangle_count * 3u * sizeof(uint32_t));
    r->nt = l.triangle_count;
    CHECK_MSG(ltc_light_to_equirect(&l, 0, port, &a, &out, &err) == LTC_OK, "%s", err.message);
}

static void t_workers(void)
{
    ltc_port serial;
    make_box_map(map_px, MW, MH);
    run_all(NULL, &results[0], export_px[0]);
    ltc_port_serial(&serial);
    run_all(&serial, &results[1], export_px[1]);
    CHECK(memcmp(&results[0], &results[1], sizeof results[0]) == 0);
    CHECK(memcmp(export_px[0], export_px[1], sizeof export_px[0]) == 0);
#ifdef LTC_TEST_HAVE_PTHREAD
    {
        static const unsigned workers[] = {1, 2, 8};
        static unsigned char pool_mem[1 << 16];
        int w;
        for (w = 0; w < 3; w++) {
            ltc_pthread_pool *pool;
            ltc_port port;
            ltc_error err;
            CHECK(ltc_pthread_pool_start(&pool, workers[w], pool_mem, sizeof pool_mem, &err) == LTC_OK);
            ltc_pthread_pool_port(pool, &port);
            run_all(&port, &results[1], export_px[1]);
            CHECK_MSG(memcmp(&results[0], &results[1], sizeof results[0]) == 0, "%u workers differ", workers[w]);
            CHECK(memcmp(export_px[0], export_px[1], sizeof export_px[0]) == 0);
            ltc_pthread_pool_stop(pool);
        }
    }
#endif
}

/* Exact arena sizes: from a 64-aligned offset-0 arena of the size the *_bytes function gives, one byte less
 * fails cleanly (nothing left allocated, the light and the image untouched). */
static void t_sizes(void)
{
    static unsigned char light_mem[(1 << 18) + 64];
    uintptr_t lp = ((uintptr_t)light_mem + 63u) & ~(uintptr_t)63u;
    ltc_image map = image_of(map_px, MW, MH), out = image_of(out_px, MW, MH);
    ltc_arena la, a;
    ltc_light l;
    ltc_error err;
    unsigned s;
    make_box_map(map_px, MW, MH);
    for (s = 1; s <= 4; s += 3) {
        size_t need;
        float before;
        ltc_light_fit_options o;
        ltc_light_fit_options_init(&o);
        o.subsamples = s;
        /* the fit */
        ltc_arena_init(&la, (void *)lp, 1 << 18);
        CHECK(alloc_icosphere(&l, 2, LTC_GRADATION_AFFINE, &la));
        need = ltc_light_fit_bytes(MW, MH, s, l.vertex_count, l.triangle_count);
        ltc_arena_init(&a, mem_at(0), need);
        CHECK(ltc_light_fit(&l, &map, &o, NULL, &a, NULL, NULL, &err) == LTC_OK);
        CHECK_EQ_INT(ltc_arena_high_water(&a), need);
        CHECK_EQ_INT(ltc_arena_used(&a), 0);
        before = l.radiance[7];
        ltc_arena_init(&a, mem_at(0), need - 1);
        CHECK(ltc_light_fit(&l, &map, &o, NULL, &a, NULL, NULL, &err) == LTC_ERR_NOMEM);
        CHECK(ltc_arena_used(&a) == 0 && l.radiance[7] == before);
        CHECK(strstr(err.message, "arena bytes") != NULL);
        /* the refinement, with the map's edges (the default) and by bisection alone: the same exact size */
        {
            ltc_light_refine_options ro;
            int edges;
            for (edges = 1; edges >= 0; edges--) {
                ltc_light_refine_stats rs;
                ltc_light_refine_options_init(&ro);
                ro.fit.subsamples = s;
                ro.edges = edges;
                ltc_arena_init(&la, (void *)lp, 1 << 18);
                CHECK(alloc_budget(&l, 1000, LTC_GRADATION_AFFINE, &la));
                need = ltc_light_refine_bytes(MW, MH, s, 1000);
                ltc_arena_init(&a, mem_at(0), need);
                CHECK_MSG(ltc_light_fit_adaptive(&l, &map, 1000, &ro, NULL, &a, NULL, &rs, &err) == LTC_OK, "%s",
                          err.message);
                CHECK_EQ_INT(ltc_arena_high_water(&a), need);
                CHECK_EQ_INT(ltc_arena_used(&a), 0);
                CHECK(edges ? rs.edge_runs > 0 : rs.edge_runs == 0);
                l.triangle_count = 0;
                ltc_arena_init(&a, mem_at(0), need - 1);
                CHECK(ltc_light_fit_adaptive(&l, &map, 1000, &ro, NULL, &a, NULL, NULL, &err) == LTC_ERR_NOMEM);
                CHECK(ltc_arena_used(&a) == 0 && l.triangle_count == 0);
            }
        }
        /* the export, indexed and soup */
        ltc_arena_init(&la, (void *)lp, 1 << 18);
        CHECK(alloc_icosphere(&l, 3, LTC_GRADATION_AFFINE, &la));
        need = ltc_light_to_equirect_bytes(l.triangle_count, MW, MH, s);
        ltc_arena_init(&a, mem_at(0), need);
        CHECK(ltc_light_to_equirect(&l, s, NULL, &a, &out, &err) == LTC_OK);
        CHECK_EQ_INT(ltc_arena_high_water(&a), need);
        out_px[5] = 42.0f;
        ltc_arena_init(&a, mem_at(0), need - 1);
        CHECK(ltc_light_to_equirect(&l, s, NULL, &a, &out, &err) == LTC_ERR_NOMEM);
        CHECK(ltc_arena_used(&a) == 0 && out_px[5] == 42.0f);
        {
            ltc_light_mesh mesh;
            ltc_arena_init(&a, mem_at(0), MEM_SIZE);
            CHECK(ltc_light_mesh_alloc(&mesh, l.triangle_count, l.model, &a, NULL) == LTC_OK);
            CHECK(ltc_light_to_mesh(&l, &mesh, l.triangle_count, NULL) == LTC_OK);
            {
                ltc_arena b;
                need = ltc_light_mesh_to_equirect_bytes(mesh.triangle_count, MW, MH, s);
                ltc_arena_init(&b, mem_at(1u << 20), need);
                CHECK(ltc_light_mesh_to_equirect(&mesh, s, NULL, &b, &out, &err) == LTC_OK);
                CHECK_EQ_INT(ltc_arena_high_water(&b), need);
                ltc_arena_init(&b, mem_at(1u << 20), need - 1);
                CHECK(ltc_light_mesh_to_equirect(&mesh, s, NULL, &b, &out, &err) == LTC_ERR_NOMEM);
                CHECK(ltc_arena_used(&b) == 0);
            }
        }
    }
    CHECK(ltc_light_fit_bytes(MW, MH, 17, 10, 10) == SIZE_MAX);
    CHECK(ltc_light_fit_bytes(0, MH, 1, 10, 10) == SIZE_MAX);
    CHECK(ltc_light_refine_bytes(1u << 30, 1u << 29, 4, 100) == SIZE_MAX);
    {
        uint32_t vc, tc;
        ltc_light_refine_capacity(1281, &vc, &tc);
        CHECK(vc == 642 && tc == 1280);
    }
}

static void t_bad_input(void)
{
    ltc_arena a, zero;
    ltc_light l;
    ltc_image map = image_of(map_px, MW, MH), narrow = image_of(map_px, MW / 2u + 2u, MH);
    ltc_light_fit_options o;
    ltc_light_refine_options ro;
    ltc_error err;
    float keep;
    make_box_map(map_px, MW, MH);
    ltc_arena_init(&a, mem_at(0), MEM_SIZE);
    CHECK(alloc_icosphere(&l, 2, LTC_GRADATION_AFFINE, &a));
    ltc_error_clear(&err);
    /* not 2:1 */
    CHECK(ltc_light_fit(&l, &narrow, NULL, NULL, &a, NULL, NULL, &err) == LTC_ERR_INVALID_ARG);
    CHECK_MSG(strstr(err.message, "not 2:1") != NULL, "%s", err.message);
    /* a NaN pixel is refused, named by row and column; the light is untouched */
    keep = l.radiance[0];
    map_px[(5u * MW + 7u) * 3u + 1u] = (float)NAN;
    CHECK(ltc_light_fit(&l, &map, NULL, NULL, &a, NULL, NULL, &err) == LTC_ERR_NOT_FINITE);
    CHECK_MSG(strstr(err.message, "row 5, column 7") != NULL && strstr(err.message, "channel G") != NULL, "%s",
              err.message);
    CHECK(ltc_arena_used(&a) == ltc_light_bytes(l.vertex_capacity, l.triangle_capacity) && l.radiance[0] == keep);
    map_px[(5u * MW + 7u) * 3u + 1u] = (float)INFINITY;
    CHECK(ltc_light_fit_adaptive(&l, &map, 320, NULL, NULL, &a, NULL, NULL, &err) == LTC_ERR_NOT_FINITE);
    CHECK(ltc_equirect_compare(&map, &map, &(ltc_equirect_error){0}, &err) == LTC_ERR_NOT_FINITE);
    make_box_map(map_px, MW, MH);
    /* zero arena */
    ltc_arena_init(&zero, NULL, 0);
    CHECK(ltc_light_fit(&l, &map, NULL, NULL, &zero, NULL, NULL, &err) == LTC_ERR_NOMEM);
    CHECK(ltc_light_to_equirect(&l, 1, NULL, &zero, &map, &err) == LTC_ERR_NOMEM);
    /* options out of range */
    ltc_light_fit_options_init(&o);
    o.subsamples = 17;
    CHECK(ltc_light_fit(&l, &map, &o, NULL, &a, NULL, NULL, &err) == LTC_ERR_INVALID_ARG);
    ltc_light_fit_options_init(&o);
    o.tolerance = 0.0f;
    CHECK(ltc_light_fit(&l, &map, &o, NULL, &a, NULL, NULL, &err) == LTC_ERR_INVALID_ARG);
    o.tolerance = 1e-6f, o.smoothness = -1.0f;
    CHECK(ltc_light_fit(&l, &map, &o, NULL, &a, NULL, NULL, &err) == LTC_ERR_INVALID_ARG);
    /* NULLs, an index out of range, a degenerate triangle */
    CHECK(ltc_light_fit(NULL, &map, NULL, NULL, &a, NULL, NULL, &err) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_light_fit(&l, NULL, NULL, NULL, &a, NULL, NULL, &err) == LTC_ERR_INVALID_ARG);
    l.triangles[4] = l.vertex_count;
    CHECK(ltc_light_fit(&l, &map, NULL, NULL, &a, NULL, NULL, &err) == LTC_ERR_INVALID_ARG);
    l.triangles[4] = l.triangles[3];
    CHECK(ltc_light_fit(&l, &map, NULL, NULL, &a, NULL, NULL, &err) == LTC_ERR_DEGENERATE);
    CHECK_MSG(strstr(err.message, "triangle 1") != NULL, "%s", err.message);
    /* budget below the start level, too small a light, bad refinement options */
    ltc_arena_init(&a, mem_at(0), MEM_SIZE);
    CHECK(alloc_budget(&l, 1280, LTC_GRADATION_AFFINE, &a));
    ltc_light_refine_options_init(&ro);
    ro.start_level = 3;
    CHECK(ltc_light_fit_adaptive(&l, &map, 1000, &ro, NULL, &a, NULL, NULL, &err) == LTC_ERR_INVALID_ARG);
    CHECK_MSG(strstr(err.message, "below start level 3") != NULL, "%s", err.message);
    CHECK(ltc_light_fit_adaptive(&l, &map, 10, NULL, NULL, &a, NULL, NULL, &err) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_light_fit_adaptive(&l, &map, 1282, NULL, NULL, &a, NULL, NULL, &err) == LTC_ERR_LIMIT);
    ro.start_level = 9;
    CHECK(ltc_light_fit_adaptive(&l, &map, 1280, &ro, NULL, &a, NULL, NULL, &err) == LTC_ERR_INVALID_ARG);
    ltc_light_refine_options_init(&ro);
    ro.growth = 1.0f;
    CHECK(ltc_light_fit_adaptive(&l, &map, 1280, &ro, NULL, &a, NULL, NULL, &err) == LTC_ERR_INVALID_ARG);
    /* the edge stage's options: a threshold that is not a finite value > 0, a share outside 0..1 */
    {
        static const float bad_tau[3] = {0.0f, -1.0f, (float)INFINITY}, bad_share[3] = {-0.1f, 1.5f, (float)NAN};
        int k;
        for (k = 0; k < 3; k++) {
            ltc_light_refine_options_init(&ro);
            ro.edge_threshold = bad_tau[k];
            CHECK(ltc_light_fit_adaptive(&l, &map, 1280, &ro, NULL, &a, NULL, NULL, &err) == LTC_ERR_INVALID_ARG);
            CHECK_MSG(strstr(err.message, "edge_threshold") != NULL, "%s", err.message);
            ltc_light_refine_options_init(&ro);
            ro.edge_share = bad_share[k];
            CHECK(ltc_light_fit_adaptive(&l, &map, 1280, &ro, NULL, &a, NULL, NULL, &err) == LTC_ERR_INVALID_ARG);
            CHECK_MSG(strstr(err.message, "edge_share") != NULL, "%s", err.message);
        }
        ltc_light_refine_options_init(&ro);
        ro.edge_threshold = (float)NAN;
        CHECK(ltc_light_fit_adaptive(&l, &map, 1280, &ro, NULL, &a, NULL, NULL, &err) == LTC_ERR_INVALID_ARG);
        for (k = 0; k < 3; k++) { /* a gain outside (0, 1] */
            static const float bad_gain[3] = {0.0f, 1.01f, (float)NAN};
            ltc_light_refine_options_init(&ro);
            ro.edge_gain = bad_gain[k];
            CHECK(ltc_light_fit_adaptive(&l, &map, 1280, &ro, NULL, &a, NULL, NULL, &err) == LTC_ERR_INVALID_ARG);
            CHECK_MSG(strstr(err.message, "edge_gain") != NULL, "%s", err.message);
        }
    }
    ltc_light_refine_options_init(&ro);
    CHECK(ltc_light_fit_adaptive(&l, &map, 1280, NULL, NULL, &zero, NULL, NULL, &err) == LTC_ERR_NOMEM);
    /* export into a bad image */
    CHECK(ltc_light_to_equirect(&l, 1, NULL, &a, &narrow, &err) == LTC_ERR_INVALID_ARG);
}

#ifdef LTC_CORE_DOUBLE
/* The double references `ltcir light-fit` measures against: a constant map gives diffuse = L and specular =
 * the GGX albedo times L; inside a box, a narrow lobe sees the box's radiance. */
static void t_env_reference(void)
{
    static const float L[3] = {1.0f, 2.0f, 0.5f};
    static const double rough[3] = {0.1, 0.3, 0.6};
    ltc_image map = image_of(map_px, MW, MH);
    ltc__ref_env env;
    ltc_arena a;
    ltc_error err;
    uint32_t p;
    int r, c, vi;
    for (p = 0; p < MW * MH; p++)
        map_px[3 * p] = L[0], map_px[3 * p + 1] = L[1], map_px[3 * p + 2] = L[2];
    ltc_arena_init(&a, mem_at(0), ltc__ref_env_bytes(MW, MH));
    CHECK_MSG(ltc__ref_env_init(&env, &map, &a, &err) == LTC_OK, "%s", err.message);
    CHECK_EQ_INT(ltc_arena_high_water(&a), ltc__ref_env_bytes(MW, MH));
    for (vi = 0; vi < 2; vi++) {
        double n[3] = {0.3, -0.5, 0.81}, v[3], len = sqrt(0.09 + 0.25 + 0.81 * 0.81), d[3], s[3];
        for (c = 0; c < 3; c++)
            n[c] = (double)(float)(n[c] / len); /* as a float normal arrives: not unit in double */
        v[0] = n[0], v[1] = n[1], v[2] = n[2];
        if (vi) /* 45 degrees off the normal */
            v[0] = n[0] + 0.5 * n[2], v[2] = n[2] - 0.5 * n[0];
        ltc__ref_env_diffuse(&env, n, d);
        for (c = 0; c < 3; c++)
            CHECK_NEAR(d[c], L[c], 0.0, 1e-4);
        for (r = 0; r < 3; r++) {
            double fa, cv;
            len = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            cv = (v[0] * n[0] + v[1] * n[1] + v[2] * n[2]) / len;
            ltc_ggx_albedo_d(ltc_ggx_alpha_d(rough[r]), cv, 64, &fa, NULL);
            ltc__ref_env_specular(&env, n, v, rough[r], 1024, 99u, s);
            for (c = 0; c < 3; c++)
                CHECK_MSG(fabs(s[c] - fa * L[c]) <= 5e-3 * fa * L[c], "roughness %.1f view %d: %g vs %g", rough[r], vi,
                          s[c], fa * L[c]);
        }
    }
    /* the box: a normal at its centre, normal incidence, roughness 0.1 sees the box */
    make_box_map(map_px, MW, MH);
    ltc_arena_init(&a, mem_at(0), MEM_SIZE);
    CHECK(ltc__ref_env_init(&env, &map, &a, &err) == LTC_OK);
    {
        double n[3] = {cos(0.55) * cos(0.6), cos(0.55) * sin(0.6), sin(0.55)}, s[3], fa, sky[3];
        float nf[3], rgb[3];
        nf[0] = (float)n[0], nf[1] = (float)n[1], nf[2] = (float)n[2];
        n[0] = nf[0], n[1] = nf[1], n[2] = nf[2]; /* a float normal, as ltcir light-fit has */
        smooth_sky(nf, rgb); /* the box's pixels: the sky there (nearly constant over the lobe) plus the box */
        sky[0] = rgb[0] + 8.0, sky[1] = rgb[1] + 7.0, sky[2] = rgb[2] + 6.0;
        ltc_ggx_albedo_d(ltc_ggx_alpha_d(0.1), 1.0, 64, &fa, NULL);
        ltc__ref_env_specular(&env, n, n, 0.1, 1024, 5u, s);
        for (c = 0; c < 3; c++)
            CHECK_MSG(fabs(s[c] - fa * sky[c]) <= 0.03 * fa * sky[c], "box: %g vs %g", s[c], fa * sky[c]);
    }
}
#  define ENV_REF_CASE , {"env_reference", t_env_reference}
#else
#  define ENV_REF_CASE
#endif

/* ltc_light_from_map: exact size (fits, one byte less fails and leaves nothing), the same light as the steps
 * by hand, for a uniform level and for a budget */
static void t_from_map(void)
{
    ltc_image map = image_of(map_px, MW, MH);
    ltc_arena a;
    ltc_light by_hand, one_call;
    ltc_light_refine_stats rs;
    ltc_error err;
    int pass;
    make_box_map(map_px, MW, MH);
    for (pass = 0; pass < 2; pass++) {
        unsigned level = 2;
        uint32_t budget = pass ? 400u : 0u;
        size_t need = ltc_light_from_map_bytes(MW, MH, level, budget);
        CHECK(need != SIZE_MAX && need < MEM_SIZE / 2);
        ltc_arena_init(&a, mem_at(MEM_SIZE / 2), need - 1);
        CHECK(ltc_light_from_map(&one_call, &map, level, budget, LTC_GRADATION_AFFINE, NULL, &a, &rs, &err) ==
              LTC_ERR_NOMEM);
        CHECK(ltc_arena_used(&a) == 0);
        ltc_arena_init(&a, mem_at(MEM_SIZE / 2), need);
        CHECK_MSG(ltc_light_from_map(&one_call, &map, level, budget, LTC_GRADATION_AFFINE, NULL, &a, &rs, &err) ==
                      LTC_OK, "%s", err.message);
        CHECK(ltc_arena_high_water(&a) == need && ltc_arena_used(&a) == ltc_light_bytes(one_call.vertex_capacity,
                                                                                       one_call.triangle_capacity));
        ltc_arena_init(&a, mem_at(0), MEM_SIZE / 2);
        if (budget) {
            CHECK(alloc_budget(&by_hand, budget, LTC_GRADATION_AFFINE, &a));
            CHECK(ltc_light_fit_adaptive(&by_hand, &map, budget, NULL, NULL, &a, NULL, NULL, &err) == LTC_OK);
        } else {
            CHECK(alloc_icosphere(&by_hand, level, LTC_GRADATION_AFFINE, &a));
            CHECK(ltc_light_fit(&by_hand, &map, NULL, NULL, &a, NULL, NULL, &err) == LTC_OK);
        }
        CHECK(by_hand.vertex_count == one_call.vertex_count && by_hand.triangle_count == one_call.triangle_count);
        CHECK(memcmp(by_hand.radiance, one_call.radiance, 3 * sizeof(float) * by_hand.vertex_count) == 0);
        CHECK(memcmp(by_hand.triangles, one_call.triangles, 3 * sizeof(uint32_t) * by_hand.triangle_count) == 0);
        CHECK(rs.fit.sweeps > 0);
    }
    CHECK(ltc_light_from_map(&one_call, &map, 7, 0, LTC_GRADATION_AFFINE, NULL, &a, NULL, &err) == LTC_ERR_INVALID_ARG);
}

LTC_TEST_MAIN({"from_map", t_from_map}, {"recover", t_recover}, {"nonnegative", t_nonnegative}, {"error_falls_level", t_error_falls_level},
              {"error_falls_budget", t_error_falls_budget}, {"refine_conforming", t_refine_conforming},
              {"edges_polygon", t_edges_polygon}, {"edges_properties", t_edges_properties},
              {"edges_real_maps", t_edges_real_maps}, {"workers", t_workers}, {"sizes", t_sizes},
              {"bad_input", t_bad_input} ENV_REF_CASE)
