/* tests/invert/test_invert.c -- inverse rendering on a procedural scene whose photographs the LTC renderer made:
 * the material and light come back, the gradient is the objective's (finite differences), memory is exact,
 * results are bitwise the same for any worker count and after a resume, bad input is refused or counted. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "ltcir/invert.h"
#include "invert_internal.h" /* the solver's internals, for the checks below */
#include "ltcir/port_serial.h"
#include "ltcir/render.h"
#include "ltcir/shade.h"
#ifdef LTC_TEST_HAVE_PTHREAD
#  include "ltcir/port_pthread.h"
#endif
#include "ltc_test.h"

#define SIZE 40u   /* views SIZE x SIZE */
#define VIEWS 12u
#define TEX 8u     /* texture resolution: 2 x 2 tiles of 4 x 4 texels */
#define LEVEL 1u   /* light: 80 triangles */
#define MEM ((size_t)64 << 20)

/* a 64-aligned block; *raw receives what to free */
static unsigned char *arena_mem(size_t bytes, void **raw)
{
    unsigned char *p = (unsigned char *)malloc(bytes + 64);
    if (!p)
        exit(2);
    *raw = p;
    return ltc_test_align64(p);
}

static void sky(void *user, const float d[3], float rgb[3])
{
    float up = d[2] > 0.0f ? d[2] : 0.0f, s = 0.6f * d[0] + 0.8f * d[2];
    (void)user;
    rgb[0] = 0.2f + up + (s > 0.8f ? 3.0f : 0.0f);
    rgb[1] = 0.25f + 0.8f * up + (s > 0.8f ? 2.5f : 0.0f);
    rgb[2] = 0.3f + 0.5f * up;
}

/* the tiles: base colour, roughness, metallic of tile (u >= 0.5) + 2 (v >= 0.5) */
static const float tile_base[4][3] = {{0.8f, 0.15f, 0.1f}, {0.1f, 0.55f, 0.2f}, {0.85f, 0.75f, 0.45f}, {0.15f, 0.25f, 0.7f}};
static const float tile_rough[4] = {0.3f, 0.6f, 0.35f, 0.5f};
static const float tile_metal[4] = {0.0f, 0.0f, 1.0f, 0.0f};

static int tile_of(uint32_t texel)
{
    uint32_t x = texel % TEX, y = texel / TEX;
    return (x >= TEX / 2) + 2 * (y >= TEX / 2);
}

typedef struct fixture {
    ltc_mesh mesh;
    ltc_scene scene;
    ltc_mapper mapper;
    ltc_light truth;
    ltc_camera cams[VIEWS];
    ltc_image images[VIEWS];
    ltc_invert_view views[VIEWS];
    ltc_arena arena;
    void *raw;
} fixture;

/* the library's UV sphere of radius 1 with the tiled material as two TEX x TEX textures (linear data) */
static void make_sphere(fixture *fx, uint32_t rings, uint32_t segments)
{
    ltc_mesh *m = &fx->mesh;
    ltc_material *mat;
    ltc_error err;
    uint32_t i;
    int k;
    CHECK_MSG(ltc_mesh_uv_sphere(m, rings, segments, 1.0f, 2, &fx->arena, &err) == LTC_OK, "%s", err.message);
    mat = &m->materials[0];
    mat->base_color_texture.image = 0;
    mat->metallic_roughness_texture.image = 1;
    mat->base_color_texture.wrap_s = mat->metallic_roughness_texture.wrap_s = LTC_INVERT_WRAP_S;
    mat->base_color_texture.wrap_t = mat->metallic_roughness_texture.wrap_t = LTC_INVERT_WRAP_T;
    CHECK(ltc_image_alloc(&m->textures[0], &fx->arena, TEX, TEX, 3, &err) == LTC_OK);
    CHECK(ltc_image_alloc(&m->textures[1], &fx->arena, TEX, TEX, 3, &err) == LTC_OK);
    for (i = 0; i < TEX * TEX; i++) {
        int t = tile_of(i);
        for (k = 0; k < 3; k++)
            m->textures[0].data[3 * i + (uint32_t)k] = tile_base[t][k];
        m->textures[1].data[3 * i] = 1.0f;
        m->textures[1].data[3 * i + 1] = tile_rough[t];
        m->textures[1].data[3 * i + 2] = tile_metal[t];
    }
    CHECK_MSG(ltc_mesh_validate(m, &err) == LTC_OK, "%s", err.message);
}

/* camera v of VIEWS, 4 units away, looking at the origin, 40 degrees */
static void make_camera(ltc_camera *cam, unsigned v)
{
    double az = 6.283185307179586 * v / VIEWS * 2.0, el = 1.2 * ((double)v / (VIEWS - 1) - 0.5);
    float f[3], up[3] = {0, 0, 1}, x[3], y[3], l;
    int k;
    ltc_error err;
    f[0] = (float)(cos(el) * cos(az)), f[1] = (float)(cos(el) * sin(az)), f[2] = (float)sin(el);
    x[0] = up[1] * f[2] - up[2] * f[1], x[1] = up[2] * f[0] - up[0] * f[2], x[2] = up[0] * f[1] - up[1] * f[0];
    l = sqrtf(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    for (k = 0; k < 3; k++)
        x[k] /= l;
    y[0] = f[1] * x[2] - f[2] * x[1], y[1] = f[2] * x[0] - f[0] * x[2], y[2] = f[0] * x[1] - f[1] * x[0];
    CHECK(ltc_camera_intrinsics(cam, SIZE, SIZE, 0.6981317f, 0.0f, 0.0f, 0.0f, 0.0f, &err) == LTC_OK);
    memset(cam->c2w, 0, sizeof cam->c2w);
    for (k = 0; k < 3; k++) {
        cam->c2w[4 * k + 0] = x[k];
        cam->c2w[4 * k + 1] = y[k];
        cam->c2w[4 * k + 2] = f[k];
        cam->c2w[4 * k + 3] = 4.0f * f[k];
    }
    cam->c2w[15] = 1.0f;
    CHECK_MSG(ltc_camera_validate(cam, &err) == LTC_OK, "%s", err.message);
}

/* the scene, the true light and the photographs (the LTC renderer's frames, shadows off) */
static void make_fixture(fixture *fx)
{
    ltc_light_mesh soup;
    ltc_light_locator loc;
    ltc_render_config rc;
    ltc_error err;
    ltc_arena fa;
    unsigned v;
    ltc_error_clear(&err);
    CHECK(ltc_arena_init(&fx->arena, arena_mem(MEM, &fx->raw), MEM) == LTC_OK);
    make_sphere(fx, 24, 48);
    CHECK_MSG(ltc_scene_build(&fx->scene, &fx->mesh, &fx->arena, &err) == LTC_OK, "%s", err.message);
    CHECK(ltc_mapper_init_mlp(&fx->mapper, NULL, &err) == LTC_OK);
    CHECK(ltc_light_alloc(&fx->truth, (uint32_t)ltc_icosphere_vertices(LEVEL), (uint32_t)ltc_icosphere_triangles(LEVEL),
                          LTC_GRADATION_DEFAULT, &fx->arena, &err) == LTC_OK);
    CHECK(ltc_light_set_icosphere(&fx->truth, LEVEL, &err) == LTC_OK);
    CHECK(ltc_light_sample(&fx->truth, sky, NULL, &err) == LTC_OK);
    CHECK(ltc_light_mesh_alloc(&soup, fx->truth.triangle_count, fx->truth.model, &fx->arena, &err) == LTC_OK);
    CHECK(ltc_light_to_mesh(&fx->truth, &soup, soup.triangle_count, &err) == LTC_OK);
    CHECK(ltc_light_locator_build(&loc, &soup, &fx->arena, &err) == LTC_OK);
    ltc_render_config_init(&rc);
    rc.shadows = 0;
    CHECK(ltc_arena_split(&fx->arena, ltc_render_frame_bytes(SIZE, SIZE, soup.triangle_count, 1, &rc), &fa) == LTC_OK);
    for (v = 0; v < VIEWS; v++) {
        make_camera(&fx->cams[v], v);
        CHECK(ltc_image_alloc(&fx->images[v], &fx->arena, SIZE, SIZE, 4, &err) == LTC_OK);
        ltc_arena_reset(&fa);
        CHECK_MSG(ltc_render_frame(&fx->scene, &fx->cams[v], &fx->mapper, ltc_simd_best(), &soup, &loc, &rc, NULL, &fa,
                                   &fx->images[v], NULL, &err) == LTC_OK,
                  "%s", err.message);
        fx->views[v].camera = &fx->cams[v];
        fx->views[v].image = &fx->images[v];
    }
}

static void test_config(ltc_invert_config *cfg)
{
    ltc_invert_config_init(cfg);
    cfg->tex_res = TEX;
    cfg->shadows = 0;
    cfg->outer_iterations = 4;
    cfg->material_steps = 100;
    cfg->learning_rate = 0.03f;
    cfg->texture_smoothness = 0.0f;
    cfg->light_smoothness = 1e-5f;
    /* these photographs are the LTC model's own, so there is no model error for a relative loss to overfit
     * (the default of 2 guards against that on real photographs) and its weight on dark pixels recovers the
     * material best */
    cfg->loss_epsilon = 0.1f;
}

/* an inversion of the fixture with its own light and arena */
typedef struct solve {
    ltc_light light;
    ltc_invert_plan plan;
    ltc_invert *inv;
    ltc_arena arena;
    size_t bytes;
    void *raw;
} solve;

static void solve_free(solve *s)
{
    free(s->raw);
    s->raw = NULL;
}

/* the plan and solver of the fixture's views, or of a source (src not NULL) */
static void solve_init_src(solve *s, fixture *fx, const ltc_invert_config *cfg, const ltc_port *port,
                           const ltc_invert_view_source *src)
{
    ltc_arena scratch;
    ltc_error err;
    size_t pb;
    ltc_error_clear(&err);
    CHECK(ltc_arena_init(&s->arena, arena_mem(MEM, &s->raw), MEM) == LTC_OK);
    CHECK(ltc_light_alloc(&s->light, (uint32_t)ltc_icosphere_vertices(LEVEL), (uint32_t)ltc_icosphere_triangles(LEVEL),
                          LTC_GRADATION_DEFAULT, &s->arena, &err) == LTC_OK);
    CHECK(ltc_light_set_icosphere(&s->light, LEVEL, &err) == LTC_OK);
    pb = ltc_invert_plan_scratch_bytes(&fx->scene, SIZE, SIZE, s->light.triangle_count, cfg, ltc_port_workers(port));
    CHECK(cfg->max_bytes || pb == ltc_invert_plan_bytes(SIZE, SIZE, s->light.triangle_count, ltc_port_workers(port)));
    CHECK(ltc_arena_split(&s->arena, pb, &scratch) == LTC_OK);
    if (src)
        CHECK_MSG(ltc_invert_plan_compute_source(&s->plan, &fx->scene, src, &s->light, cfg, port, &scratch, &err) == LTC_OK,
                  "%s", err.message);
    else
        CHECK_MSG(ltc_invert_plan_compute(&s->plan, &fx->scene, fx->views, VIEWS, &s->light, cfg, port, &scratch, &err) ==
                      LTC_OK,
                  "%s", err.message);
    CHECK_MSG(ltc_arena_high_water(&scratch) == pb, "plan scratch peak %zu, predicted %zu", ltc_arena_high_water(&scratch), pb);
    s->bytes = ltc_invert_bytes(&s->plan, cfg, ltc_port_workers(port));
    {
        size_t before = ltc_arena_used(&s->arena);
        if (src)
            CHECK_MSG(ltc_invert_init_source(&s->inv, &s->plan, &fx->scene, src, &s->light, &fx->mapper, ltc_simd_best(),
                                             cfg, port, &s->arena, &err) == LTC_OK,
                      "%s", err.message);
        else
            CHECK_MSG(ltc_invert_init(&s->inv, &s->plan, &fx->scene, fx->views, VIEWS, &s->light, &fx->mapper,
                                      ltc_simd_best(), cfg, port, &s->arena, &err) == LTC_OK,
                      "%s", err.message);
        s->bytes += before; /* the arena's offset before init */
    }
}

static void solve_init(solve *s, fixture *fx, const ltc_invert_config *cfg, const ltc_port *port)
{
    solve_init_src(s, fx, cfg, port, NULL);
}

static fixture fx;
static int fx_made;
static void free_fixture(void) { free(fx.raw); }
static fixture *get_fixture(void)
{
    if (!fx_made) {
        make_fixture(&fx);
        fx_made = 1;
        atexit(free_fixture);
    }
    return &fx;
}

/* the photographs' frames give a complete plan; the run reaches a close fit and the material comes back */
static void test_recovers(void)
{
    fixture *f = get_fixture();
    ltc_invert_config cfg;
    ltc_image base, mr;
    ltc_error err;
    solve s;
    uint32_t i, good_base = 0, good_rough = 0, good_metal = 0, seen = 0, close_base = 0;
    double first_loss = 0.0;
    test_config(&cfg);
    solve_init(&s, f, &cfg, NULL);
    CHECK(s.plan.point_count > 1000 && s.plan.background_count > 4000 && s.plan.masked_pixels == 0 && s.plan.empty_views == 0);
    CHECK(ltc_invert_run(s.inv, 1, NULL, NULL, &err) == LTC_OK);
    first_loss = s.inv->last.loss;
    CHECK_MSG(ltc_invert_run(s.inv, UINT32_MAX, NULL, NULL, &err) == LTC_OK, "%s", err.message);
    CHECK(ltc_invert_done(s.inv));
    CHECK_MSG(s.inv->last.loss < 0.05 * first_loss, "loss %g after the first step %g", s.inv->last.loss, first_loss);
    CHECK_MSG(s.inv->last.psnr > 38.0, "training PSNR %.2f dB", s.inv->last.psnr);
    CHECK_MSG(ltc_arena_high_water(&s.arena) == s.bytes, "arena peak %zu, predicted %zu", ltc_arena_high_water(&s.arena), s.bytes);
    /* (the solve's arena is not full, as a comment here claimed behind a check that could not fail: it is MEM bytes,
     * more than the inversion takes. What holds is that reading the textures out takes none of it: they go into
     * the caller's images, here the fixture's, and the solve's peak stays its prediction.) */
    CHECK(ltc_image_alloc(&base, &f->arena, TEX, TEX, 3, &err) == LTC_OK);
    CHECK(ltc_image_alloc(&mr, &f->arena, TEX, TEX, 3, &err) == LTC_OK);
    CHECK(ltc_invert_textures(s.inv, &base, &mr, &err) == LTC_OK);
    CHECK_MSG(ltc_arena_high_water(&s.arena) == s.bytes, "ltc_invert_textures took the solve's arena: peak %zu, predicted %zu",
              ltc_arena_high_water(&s.arena), s.bytes);
    for (i = 0; i < TEX * TEX; i++) {
        int t = tile_of(i), k, ok = 1;
        if (!(s.inv->texel_seen[i] > 0.5f))
            continue;
        seen++;
        for (k = 0; k < 3; k++)
            ok &= fabsf(base.data[3 * i + k] - tile_base[t][k]) < 0.1f;
        good_base += ok;
        ok = 1;
        for (k = 0; k < 3; k++)
            ok &= fabsf(base.data[3 * i + k] - tile_base[t][k]) < 0.05f;
        close_base += ok;
        if (getenv("LTC_TEST_VERBOSE"))
            fprintf(stderr, "texel %2u tile %d seen %.2f: base %.3f %.3f %.3f (%.3f %.3f %.3f) r %.3f (%.3f) m %.3f (%.3f)\n", i, t,
                    (double)s.inv->texel_seen[i], (double)base.data[3 * i], (double)base.data[3 * i + 1],
                    (double)base.data[3 * i + 2], (double)tile_base[t][0], (double)tile_base[t][1], (double)tile_base[t][2],
                    (double)mr.data[3 * i + 1], (double)tile_rough[t], (double)mr.data[3 * i + 2], (double)tile_metal[t]);
        good_rough += fabsf(mr.data[3 * i + 1] - tile_rough[t]) < 0.08f;
        good_metal += fabsf(mr.data[3 * i + 2] - tile_metal[t]) < 0.1f;
    }
    CHECK_MSG(seen >= TEX * TEX / 2, "%u texels seen", seen);
    if (getenv("LTC_TEST_VERBOSE"))
        for (i = 0; i < s.light.vertex_count; i++)
            fprintf(stderr, "vertex %2u: %.3f %.3f %.3f (%.3f %.3f %.3f)\n", i, (double)s.light.radiance[3 * i],
                    (double)s.light.radiance[3 * i + 1], (double)s.light.radiance[3 * i + 2], (double)f->truth.radiance[3 * i],
                    (double)f->truth.radiance[3 * i + 1], (double)f->truth.radiance[3 * i + 2]);
    /* some light directions light the object but no background pixel sees them: there light and albedo trade
     * (the base colour of the red tile comes back 8 % dark under a light 8 % bright there), so the base
     * colour's tolerance here is wider than on a dataset whose backgrounds see the whole sphere */
    solve_free(&s);
    CHECK_MSG(good_base >= 0.95 * seen && close_base >= 0.6 * seen && good_rough >= 0.9 * seen && good_metal >= 0.85 * seen,
              "of %u texels: base %u (within 0.1) %u (within 0.05), roughness %u, metallic %u within tolerance", seen,
              good_base, close_base, good_rough, good_metal);
}

/* the gradient of ltc_invert_evaluate is the objective's: central differences on texels of every channel */
/* central differences of step h on every 7th seen texel of every channel after 20 steps */
static void check_gradient(const ltc_invert_config *cfg, float h, const char *what)
{
    fixture *f = get_fixture();
    ltc_error err;
    solve s;
    int k, checked = 0;
    solve_init(&s, f, cfg, NULL);
    CHECK(ltc_invert_evaluate(s.inv, NULL, &err) == LTC_ERR_INVALID_ARG); /* before the first light step */
    CHECK(ltc_invert_run(s.inv, 20, NULL, NULL, &err) == LTC_OK);
    for (k = 0; k < LTC_INVERT_CHANNELS; k++) {
        uint32_t i;
        for (i = 0; i < TEX * TEX; i += 7) {
            float x0 = s.inv->texels[k][i], g;
            double lp, lm, fd, loss;
            if (!(s.inv->texel_seen[i] > 0.5f) || x0 < h || x0 > 1.0f - h)
                continue;
            CHECK(ltc_invert_evaluate(s.inv, &loss, &err) == LTC_OK);
            g = s.inv->grad[k][i];
            s.inv->texels[k][i] = x0 + h;
            CHECK(ltc_invert_evaluate(s.inv, &lp, &err) == LTC_OK);
            s.inv->texels[k][i] = x0 - h;
            CHECK(ltc_invert_evaluate(s.inv, &lm, &err) == LTC_OK);
            s.inv->texels[k][i] = x0;
            fd = (lp - lm) / (2.0 * (double)h);
            CHECK_MSG(fabs(fd - (double)g) <= 2e-3 * fabs(fd) + 1e-4 * loss,
                      "%s: channel %d texel %u: gradient %.6g, central difference %.6g (loss %.6g)", what, k, i, (double)g,
                      fd, loss);
            checked++;
        }
    }
    solve_free(&s);
    CHECK_MSG(checked >= 10, "%s: %d texels checked", what, checked);
}

static void test_gradient(void)
{
    ltc_invert_config cfg;
    test_config(&cfg);
    cfg.texture_smoothness = 1e-2f; /* the regularisers' gradients too */
    cfg.texture_smoothness_delta = 0.0f;
    cfg.roughness_prior = 1e-2f;
    cfg.metallic_prior = 1e-2f;
    cfg.metallic_binary = 1e-2f;
    check_gradient(&cfg, 1e-2f, "squared smoothness");
    cfg.smoothness_joint = 0;
    check_gradient(&cfg, 1e-2f, "squared smoothness, each channel alone");
    cfg.smoothness_joint = 1;
    /* Huber's: strong enough to matter, with a threshold that the tiles' borders (differences of 0.1 to 0.9)
     * pass and the tiles' insides do not; a smaller step, as the penalty's curvature jumps at the threshold */
    cfg.texture_smoothness = 1.0f;
    cfg.texture_smoothness_delta = 0.02f;
    check_gradient(&cfg, 1e-3f, "Huber smoothness");
}

/* the quadratic roughness model's derivative at its middle knot against the exact derivative of the LTC
 * specular integral (ltc_shade_point_droughness: forward mode through the mapper and the integrals) */
static void test_roughness_model(void)
{
    fixture *f = get_fixture();
    ltc_invert_config cfg;
    ltc_error err;
    ltc_light_mesh soup;
    solve s;
    size_t p;
    int checked = 0;
    test_config(&cfg);
    cfg.trust_radius = 0.02f;
    solve_init(&s, f, &cfg, NULL);
    CHECK(ltc_invert_run(s.inv, 1, NULL, NULL, &err) == LTC_OK);
    CHECK(ltc_light_mesh_alloc(&soup, s.light.triangle_count, s.light.model, &f->arena, &err) == LTC_OK);
    CHECK(ltc_light_to_mesh(&s.light, &soup, soup.triangle_count, &err) == LTC_OK);
    for (p = 0; p < s.plan.point_count; p += 97) {
        float n[3], v[3], r = s.inv->knot_r[p], d = s.inv->knot_delta[p];
        ltc_surface m;
        ltc_brdf_terms t0, dt;
        const float *ks = s.inv->knot_spec + 9 * p, *kf = s.inv->knot_fresnel + 6 * p;
        int k;
        for (k = 0; k < 3; k++) {
            n[k] = s.inv->normal[k][p];
            v[k] = s.inv->view[k][p];
            m.base_color[k] = 0.5f;
        }
        m.metallic = 0.0f;
        m.roughness = r;
        CHECK_MSG(ltc_shade_point_droughness(&f->mapper, &soup, n, v, &m, NULL, &t0, &dt, &err) == LTC_OK, "%s", err.message);
        if (!(t0.specular[0] > 0.02f))
            continue;
        for (k = 0; k < 3; k++) {
            float model = 0.5f * (ks[6 + k] - ks[k]) / d;
            CHECK_MSG(fabsf(ks[3 + k] - t0.specular[k]) <= 1e-4f * t0.specular[k] + 1e-6f,
                      "point %zu: table %.7g, shading %.7g", p, (double)ks[3 + k], (double)t0.specular[k]);
            /* the quadratic's derivative is a central difference of step delta: exact to O(delta^2) */
            CHECK_MSG(fabsf(model - dt.specular[k]) <= 0.02f * fabsf(dt.specular[k]) + 5e-3f * t0.specular[k],
                      "point %zu channel %d: model derivative %.6g, exact %.6g (specular %.6g at r %.4f)", p, k,
                      (double)model, (double)dt.specular[k], (double)t0.specular[k], (double)r);
        }
        CHECK_MSG(fabsf(0.5f * (kf[4] - kf[0]) / d - dt.fresnel_a) <= 0.02f * fabsf(dt.fresnel_a) + 1e-3f,
                  "point %zu: fresnel_a derivative %.6g, exact %.6g", p, (double)(0.5f * (kf[4] - kf[0]) / d),
                  (double)dt.fresnel_a);
        checked++;
    }
    solve_free(&s);
    CHECK_MSG(checked >= 5, "%d points checked", checked);
}

static void same_state(const solve *a, const solve *b, const char *what)
{
    size_t X = (size_t)TEX * TEX;
    int k;
    CHECK_MSG(a->inv->step == b->inv->step && a->inv->light_steps == b->inv->light_steps, "%s: counters differ", what);
    CHECK_MSG(memcmp(a->light.radiance, b->light.radiance, 3u * a->light.vertex_count * sizeof(float)) == 0,
              "%s: the light differs", what);
    for (k = 0; k < LTC_INVERT_CHANNELS; k++)
        CHECK_MSG(memcmp(a->inv->texels[k], b->inv->texels[k], X * sizeof(float)) == 0, "%s: texels of channel %d differ",
                  what, k);
    CHECK_MSG(a->inv->last.loss == b->inv->last.loss, "%s: loss %.17g vs %.17g", what, a->inv->last.loss, b->inv->last.loss);
}

/* 1 and 2 workers (and the serial port): the same bits */
static void test_workers(void)
{
    fixture *f = get_fixture();
    ltc_invert_config cfg;
    ltc_error err;
    solve a, b;
    test_config(&cfg);
    cfg.outer_iterations = 2;
    cfg.material_steps = 10;
    solve_init(&a, f, &cfg, NULL);
    CHECK(ltc_invert_run(a.inv, UINT32_MAX, NULL, NULL, &err) == LTC_OK);
#ifdef LTC_TEST_HAVE_PTHREAD
    {
        ltc_pthread_pool *pool = NULL;
        void *pm = malloc(ltc_pthread_pool_bytes(3));
        ltc_port port;
        if (!pm || ltc_pthread_pool_start(&pool, 3, pm, ltc_pthread_pool_bytes(3), &err) != LTC_OK) {
            CHECK_MSG(0, "no pthread pool of 3 workers");
            free(pm);
            solve_free(&a);
            return;
        }
        ltc_pthread_pool_port(pool, &port);
        solve_init(&b, f, &cfg, &port);
        CHECK(ltc_invert_run(b.inv, UINT32_MAX, NULL, NULL, &err) == LTC_OK);
        ltc_pthread_pool_stop(pool);
        free(pm);
        same_state(&a, &b, "3 workers");
        solve_free(&b);
    }
#else
    {
        ltc_port port;
        ltc_port_serial(&port);
        solve_init(&b, f, &cfg, &port);
        CHECK(ltc_invert_run(b.inv, UINT32_MAX, NULL, NULL, &err) == LTC_OK);
        same_state(&a, &b, "serial port");
        solve_free(&b);
    }
#endif
    solve_free(&a);
}

static int stop_after(void *user, const ltc_invert_progress *p)
{
    return p->step >= *(const uint32_t *)user;
}

/* stop in the middle of an outer iteration, save, load into a fresh problem, go on: the same bits as one run */
static void test_resume(void)
{
    fixture *f = get_fixture();
    ltc_invert_config cfg;
    ltc_error err;
    solve a, b, c;
    unsigned char *state;
    size_t n;
    uint32_t stop = 13;
    test_config(&cfg);
    cfg.outer_iterations = 2;
    cfg.material_steps = 10;
    solve_init(&a, f, &cfg, NULL);
    CHECK(ltc_invert_run(a.inv, UINT32_MAX, NULL, NULL, &err) == LTC_OK);
    solve_init(&b, f, &cfg, NULL);
    CHECK(ltc_invert_run(b.inv, UINT32_MAX, stop_after, &stop, &err) == LTC_OK);
    CHECK(b.inv->step == stop && !ltc_invert_done(b.inv));
    n = ltc_invert_state_bytes(b.inv);
    state = (unsigned char *)malloc(n);
    CHECK(state != NULL);
    CHECK(ltc_invert_state_save(b.inv, state, n - 1, &err) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_invert_state_save(b.inv, state, n, &err) == LTC_OK);
    solve_init(&c, f, &cfg, NULL);
    /* corrupt, truncated and foreign states are refused */
    state[n / 2] ^= 1u;
    CHECK(ltc_invert_state_load(c.inv, state, n, &err) == LTC_ERR_FORMAT && strstr(err.message, "checksum"));
    state[n / 2] ^= 1u;
    CHECK(ltc_invert_state_load(c.inv, state, n - 8, &err) == LTC_ERR_FORMAT);
    state[0] = 'X';
    CHECK(ltc_invert_state_load(c.inv, state, n, &err) == LTC_ERR_FORMAT && strstr(err.message, "magic"));
    state[0] = 'L';
    c.inv->cfg.seed++;
    CHECK(ltc_invert_state_load(c.inv, state, n, &err) == LTC_ERR_FORMAT);
    c.inv->cfg.seed--;
    { /* one pixel of one photograph differs (the counts alike): the pixels' digest refuses the state */
        const float keep = c.inv->target[1][c.inv->plan.point_count / 2], keep_bg = c.inv->bg_target[2];
        c.inv->target[1][c.inv->plan.point_count / 2] = keep * 1.0001f + 1e-6f;
        CHECK(ltc_invert_state_load(c.inv, state, n, &err) == LTC_ERR_FORMAT && strstr(err.message, "other photographs"));
        c.inv->target[1][c.inv->plan.point_count / 2] = keep;
        c.inv->bg_target[2] = keep_bg + 1e-3f;
        CHECK(ltc_invert_state_load(c.inv, state, n, &err) == LTC_ERR_FORMAT && strstr(err.message, "other photographs"));
        c.inv->bg_target[2] = keep_bg;
    }
    CHECK_MSG(ltc_invert_state_load(c.inv, state, n, &err) == LTC_OK, "%s", err.message);
    CHECK(ltc_invert_run(c.inv, UINT32_MAX, NULL, NULL, &err) == LTC_OK);
    same_state(&a, &c, "resumed");
    free(state);
    solve_free(&a);
    solve_free(&b);
    solve_free(&c);
}

static float clamp01f(float x) { return x < 0.0f ? 0.0f : x > 1.0f ? 1.0f : x; }

/* the PSNR of frame `a` against the photograph `b` on the pixels the object covers fully ([0, 1] clamped) */
static double object_psnr(const ltc_image *a, const ltc_image *b)
{
    double sq = 0.0;
    size_t i, n = 0;
    int k;
    for (i = 0; i < (size_t)a->width * a->height; i++) {
        if (!(b->data[4 * i + 3] >= 1.0f))
            continue;
        for (k = 0; k < 3; k++) {
            double d = (double)clamp01f(a->data[4 * i + (size_t)k]) - (double)clamp01f(b->data[4 * i + (size_t)k]);
            sq += d * d;
        }
        n++;
    }
    return sq > 0.0 ? 10.0 * log10(3.0 * (double)n / sq) : 99.0;
}

/* the vertex domain: one material value per vertex, smoothness pairs along the edges and across the seam and
 * the poles; the recovered material, as the mesh's per-vertex attributes, renders what was optimised */
static void test_vertex_domain(void)
{
    fixture *f = get_fixture();
    const uint32_t rings = 24, segments = 48;
    ltc_invert_config cfg;
    ltc_invert_material_error me;
    ltc_mesh fitted;
    ltc_scene fs;
    ltc_light_mesh soup;
    ltc_light_locator loc;
    ltc_render_config rc;
    ltc_image frame, tex;
    ltc_arena fa;
    ltc_error err;
    solve s, t;
    double psnr_sum = 0.0;
    unsigned char *state;
    size_t i;
    unsigned v;
    test_config(&cfg);
    cfg.domain = LTC_INVERT_DOMAIN_VERTEX;
    /* the default smoothness (unsmoothed vertices over- and undershoot at the tiles' borders) */
    cfg.texture_smoothness = 1.0f;
    cfg.texture_smoothness_delta = 0.02f;
    solve_init(&s, f, &cfg, NULL);
    CHECK(s.plan.domain == LTC_INVERT_DOMAIN_VERTEX && s.plan.texel_count == f->mesh.vertex_count);
    CHECK(s.plan.pair_capacity == f->mesh.index_count + f->mesh.vertex_count);
    /* 3 edges per triangle, a pole's segments + 1 vertices in a chain of segments pairs, the seam's rings - 1 */
    CHECK_MSG(s.inv->pair_count == 6u * segments * (rings - 1u) + 2u * segments + (rings - 1u), "%u pairs", s.inv->pair_count);
    CHECK_MSG(ltc_invert_run(s.inv, UINT32_MAX, NULL, NULL, &err) == LTC_OK, "%s", err.message);
    CHECK(ltc_invert_done(s.inv));
    CHECK_MSG(ltc_arena_high_water(&s.arena) == s.bytes, "arena peak %zu, predicted %zu", ltc_arena_high_water(&s.arena), s.bytes);
    CHECK_MSG(s.inv->last.psnr > 30.0, "training PSNR %.2f dB", s.inv->last.psnr);
    CHECK(ltc_invert_compare_material(s.inv, &f->mesh, &me, &err) == LTC_OK);
    if (getenv("LTC_TEST_VERBOSE"))
        fprintf(stderr, "vertex domain: PSNR %.2f dB; %u vertices seen: base %u, roughness %u, metallic %u within\n",
                s.inv->last.psnr, me.texels, me.base_color_within, me.roughness_within, me.metallic_within);
    /* the tiles' borders run between vertex columns and rows, where a linear interpolation cannot follow them */
    CHECK_MSG(me.texels > f->mesh.vertex_count / 2 && me.base_color_within >= 0.35 * me.texels &&
                  me.roughness_within >= 0.8 * me.texels && me.metallic_within >= 0.7 * me.texels,
              "of %u vertices: base %u, roughness %u, metallic %u within", me.texels, me.base_color_within,
              me.roughness_within, me.metallic_within);
    CHECK(ltc_image_alloc(&tex, &f->arena, TEX, TEX, 3, &err) == LTC_OK);
    CHECK(ltc_invert_textures(s.inv, &tex, NULL, &err) == LTC_ERR_INVALID_ARG);
    /* the recovered material on a copy of the mesh, rendered by the LTC renderer under the recovered light */
    CHECK(ltc_mesh_uv_sphere(&fitted, rings, segments, 1.0f, 0, &f->arena, &err) == LTC_OK);
    CHECK(ltc_invert_vertex_material(s.inv, &fitted, &err) == LTC_ERR_INVALID_ARG); /* no per-vertex arrays yet */
    CHECK_MSG(ltc_mesh_add_vertex_material(&fitted, &f->arena, &err) == LTC_OK, "%s", err.message);
    CHECK_MSG(ltc_invert_vertex_material(s.inv, &fitted, &err) == LTC_OK, "%s", err.message);
    for (i = 0; i < f->mesh.vertex_count; i++)
        CHECK(fitted.colors[4 * i + 1] == s.inv->texels[1][i] && fitted.roughness_metallic[2 * i + 1] == s.inv->texels[4][i]);
    CHECK_MSG(ltc_mesh_validate(&fitted, &err) == LTC_OK, "%s", err.message);
    CHECK(ltc_scene_build(&fs, &fitted, &f->arena, &err) == LTC_OK);
    CHECK(ltc_light_mesh_alloc(&soup, s.light.triangle_count, s.light.model, &f->arena, &err) == LTC_OK);
    CHECK(ltc_light_to_mesh(&s.light, &soup, soup.triangle_count, &err) == LTC_OK);
    CHECK(ltc_light_locator_build(&loc, &soup, &f->arena, &err) == LTC_OK);
    ltc_render_config_init(&rc);
    rc.shadows = 0;
    CHECK(ltc_image_alloc(&frame, &f->arena, SIZE, SIZE, 4, &err) == LTC_OK);
    CHECK(ltc_arena_split(&f->arena, ltc_render_frame_bytes(SIZE, SIZE, soup.triangle_count, 1, &rc), &fa) == LTC_OK);
    for (v = 0; v < VIEWS; v++) {
        ltc_arena_reset(&fa);
        CHECK_MSG(ltc_render_frame(&fs, &f->cams[v], &f->mapper, ltc_simd_best(), &soup, &loc, &rc, NULL, &fa, &frame,
                                   NULL, &err) == LTC_OK,
                  "%s", err.message);
        psnr_sum += object_psnr(&frame, &f->images[v]);
    }
    /* the frames' PSNR is of every fully covered pixel, the solver's of its points at the last material step
     * (the final light step then lowers the loss further): a footprint that did not match the G-buffer's
     * interpolation would render well below the model */
    CHECK_MSG(psnr_sum / VIEWS > s.inv->last.psnr - 0.5, "rendered %.2f dB, the solver's model %.2f dB",
              psnr_sum / VIEWS, s.inv->last.psnr);
    /* a second inversion starts from it; a state of the texture domain is not one of the vertex domain */
    solve_init(&t, f, &cfg, NULL);
    CHECK_MSG(ltc_invert_set_vertex_material(t.inv, &fitted, &err) == LTC_OK, "%s", err.message);
    CHECK(t.inv->material_given && t.inv->texels[0][7] == s.inv->texels[0][7] && t.inv->texels[4][9] == s.inv->texels[4][9]);
    CHECK(ltc_invert_set_material(t.inv, &tex, &tex, &err) == LTC_ERR_INVALID_ARG);
    solve_free(&t);
    test_config(&cfg);
    solve_init(&t, f, &cfg, NULL);
    CHECK(ltc_invert_set_vertex_material(t.inv, &fitted, &err) == LTC_ERR_INVALID_ARG);
    state = (unsigned char *)malloc(ltc_invert_state_bytes(t.inv));
    CHECK(state && ltc_invert_state_save(t.inv, state, ltc_invert_state_bytes(t.inv), &err) == LTC_OK);
    CHECK(ltc_invert_state_load(s.inv, state, ltc_invert_state_bytes(t.inv), &err) == LTC_ERR_FORMAT);
    free(state);
    solve_free(&t);
    solve_free(&s);
}

/* mismatched sizes, no uvs, NaN pixels, cameras that see nothing, bad configuration */
/* the confidence (ltc_invert_confidence) means something: in [0, 1], 0 where no point reaches, higher where more
 * footprint weight sees a texel; after the run the least confident 20 % of the seen texels hold the larger base-colour
 * errors; the light vertices' classes agree with the backgrounds' weights; none of it takes the arena beyond its
 * prediction */
static void test_confidence(void)
{
    fixture *f = get_fixture();
    ltc_invert_config cfg;
    ltc_invert_confidence_error ce;
    ltc_error err;
    solve s;
    float *conf[LTC_INVERT_CHANNELS];
    float *bgw, *obj;
    uint8_t *cls;
    const float *seen;
    uint32_t i, k, n = TEX * TEX, counted[3] = {0, 0, 0}, rest_n = 0, few_n = 0;
    double few = 0.0, rest = 0.0, wmed;
    ltc_arena scratch;
    void *sraw;
    test_config(&cfg);
    cfg.outer_iterations = 2;
    cfg.material_steps = 40;
    solve_init(&s, f, &cfg, NULL);
    for (k = 0; k < LTC_INVERT_CHANNELS; k++)
        conf[k] = (float *)malloc(n * sizeof(float));
    cls = (uint8_t *)malloc(s.light.vertex_count);
    bgw = (float *)malloc(s.light.vertex_count * sizeof(float));
    obj = (float *)malloc(s.light.vertex_count * sizeof(float));
    CHECK(conf[0] && conf[1] && conf[2] && conf[3] && conf[4] && cls && bgw && obj);
    CHECK_MSG(ltc_invert_confidence(s.inv, conf, &err) == LTC_ERR_INVALID_ARG, "confidence before a light step");
    CHECK(ltc_invert_confidence(NULL, conf, &err) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_invert_light_confidence(s.inv, cls, bgw, obj, &err) == LTC_ERR_INVALID_ARG);
    CHECK_MSG(ltc_invert_run(s.inv, UINT32_MAX, NULL, NULL, &err) == LTC_OK, "%s", err.message);
    CHECK_MSG(ltc_invert_confidence(s.inv, conf, &err) == LTC_OK, "%s", err.message);
    CHECK_MSG(ltc_arena_high_water(&s.arena) == s.bytes, "confidence: arena peak %zu, predicted %zu",
              ltc_arena_high_water(&s.arena), s.bytes);
    seen = ltc_invert_get_texel_weights(s.inv);
    CHECK(seen != NULL);
    /* the median footprint weight of the seen texels splits them into the less and the more seen */
    {
        double lo = 1e30, hi = 0.0;
        for (i = 0; i < n; i++)
            if (seen[i] >= LTC_INVERT_SEEN_WEIGHT) {
                lo = seen[i] < lo ? seen[i] : lo;
                hi = seen[i] > hi ? seen[i] : hi;
            }
        wmed = sqrt(lo * hi);
    }
    for (i = 0; i < n; i++) {
        for (k = 0; k < LTC_INVERT_CHANNELS; k++) {
            CHECK_MSG(conf[k][i] >= 0.0f && conf[k][i] <= 1.0f, "texel %u channel %u confidence %g", i, k, (double)conf[k][i]);
            if (seen[i] <= 0.0f)
                CHECK_MSG(conf[k][i] == 0.0f, "texel %u: no point reaches it, confidence %g", i, (double)conf[k][i]);
        }
        if (seen[i] >= LTC_INVERT_SEEN_WEIGHT) {
            if (seen[i] < wmed)
                few += conf[3][i], few_n++;
            else
                rest += conf[3][i], rest_n++;
        }
    }
    CHECK_MSG(few_n > 0 && rest_n > 0 && few / few_n < rest / rest_n,
              "roughness confidence %.3f on %u less seen texels, %.3f on %u more seen", few / (few_n ? few_n : 1), few_n,
              rest / (rest_n ? rest_n : 1), rest_n);
    /* against the true material */
    CHECK(ltc_arena_init(&scratch, arena_mem(8u * n + 64u, &sraw), 8u * n + 64u) == LTC_OK);
    CHECK_MSG(ltc_invert_compare_confidence(s.inv, &f->mesh, (const float *const *)conf, 0.2f, &scratch, &ce, &err) == LTC_OK,
              "%s", err.message);
    CHECK_MSG(ce.texels == s.inv->texels_seen && ce.low_texels > 0 && ce.low_texels < ce.texels, "%u texels, %u low",
              ce.texels, ce.low_texels);
    CHECK_MSG(ce.low_mean >= ce.rest_mean, "mean base-colour error %.4f on the least confident, %.4f on the rest",
              ce.low_mean, ce.rest_mean);
    CHECK(ltc_invert_compare_confidence(s.inv, &f->mesh, (const float *const *)conf, 1.5f, &scratch, &ce, &err) ==
          LTC_ERR_INVALID_ARG);
    free(sraw);
    /* the light's classes */
    CHECK_MSG(ltc_invert_light_confidence(s.inv, cls, bgw, obj, &err) == LTC_OK, "%s", err.message);
    for (i = 0; i < s.light.vertex_count; i++) {
        CHECK_MSG(cls[i] <= LTC_INVERT_LIGHT_UNCONSTRAINED, "vertex %u class %u", i, cls[i]);
        CHECK_MSG(bgw[i] >= 0.0f && obj[i] >= 0.0f, "vertex %u: background %g, object %g", i, (double)bgw[i], (double)obj[i]);
        CHECK_MSG((cls[i] == LTC_INVERT_LIGHT_OBSERVED) == (bgw[i] >= 1.0f), "vertex %u class %u, background weight %g", i,
                  cls[i], (double)bgw[i]);
        if (cls[i] != LTC_INVERT_LIGHT_OBSERVED)
            CHECK_MSG((cls[i] == LTC_INVERT_LIGHT_OBJECT) == (obj[i] >= 1.0f), "vertex %u class %u, object curvature %g", i,
                      cls[i], (double)obj[i]);
        counted[cls[i]]++;
    }
    /* the fixture's cameras look from around the equator: the backgrounds see some of the sphere, not all */
    CHECK_MSG(counted[0] > 0 && counted[0] < s.light.vertex_count, "%u of %u light vertices observed", counted[0],
              s.light.vertex_count);
    CHECK(ltc_invert_light_confidence(s.inv, NULL, NULL, NULL, &err) == LTC_OK);
    for (k = 0; k < LTC_INVERT_CHANNELS; k++)
        free(conf[k]);
    free(cls);
    free(bgw);
    free(obj);
    solve_free(&s);
}

/* the priors where the data is silent, each against its absence: a strong neutral pull leaves the unseen light
 * vertices grey; a strong metallic_binary sends every seen texel's metallic to 0 or 1; the fill gives the texels
 * no point reaches values from the range of the seen ones' (not the start); out-of-range settings are refused */
static void test_priors(void)
{
    fixture *f = get_fixture();
    ltc_invert_config cfg, bad;
    ltc_error err;
    solve s;
    uint32_t i, v, unseen = 0, filled = 0, extreme = 0, seen_n = 0;
    uint8_t cls[64];
    double worst = 0.0;
    float lo[LTC_INVERT_CHANNELS], hi[LTC_INVERT_CHANNELS];
    int k;
    test_config(&cfg);
    cfg.outer_iterations = 2;
    cfg.material_steps = 40;
    cfg.light_neutral = 1e3f;
    cfg.metallic_binary = 1.0f;
    solve_init(&s, f, &cfg, NULL);
    CHECK_MSG(ltc_invert_run(s.inv, UINT32_MAX, NULL, NULL, &err) == LTC_OK, "%s", err.message);
    CHECK(s.light.vertex_count <= 64u);
    CHECK(ltc_invert_light_confidence(s.inv, cls, NULL, NULL, &err) == LTC_OK);
    for (v = 0; v < s.light.vertex_count; v++) {
        const float *r = &s.light.radiance[3 * v];
        double m = (r[0] + r[1] + r[2]) / 3.0;
        if (cls[v] == LTC_INVERT_LIGHT_OBSERVED)
            continue;
        unseen++;
        for (k = 0; k < 3; k++)
            worst = fmax(worst, fabs(r[k] - m) / (m + 1e-3));
    }
    CHECK_MSG(unseen > 0 && worst < 0.05, "the unseen light vertices' chroma: %.3f of their mean at most (%u vertices)", worst,
              unseen);
    for (k = 0; k < LTC_INVERT_CHANNELS; k++)
        lo[k] = 1.0f, hi[k] = 0.0f;
    for (i = 0; i < TEX * TEX; i++)
        if (s.inv->texel_seen[i] > 0.0f)
            for (k = 0; k < LTC_INVERT_CHANNELS; k++) {
                lo[k] = fminf(lo[k], s.inv->texels[k][i]);
                hi[k] = fmaxf(hi[k], s.inv->texels[k][i]);
            }
    for (i = 0; i < TEX * TEX; i++) {
        float m = s.inv->texels[4][i];
        if (s.inv->texel_seen[i] >= LTC_INVERT_SEEN_WEIGHT) {
            seen_n++;
            extreme += m < 0.1f || m > 0.9f;
        }
        if (s.inv->texel_seen[i] > 0.0f)
            continue;
        for (k = 0; k < LTC_INVERT_CHANNELS; k++)
            CHECK_MSG(s.inv->texels[k][i] >= lo[k] - 1e-6f && s.inv->texels[k][i] <= hi[k] + 1e-6f,
                      "unseen texel %u channel %d: %g outside the seen range [%g, %g]", i, k, (double)s.inv->texels[k][i],
                      (double)lo[k], (double)hi[k]);
        filled++;
    }
    CHECK_MSG(extreme >= seen_n * 0.95, "metallic at 0 or 1 on %u of %u seen texels", extreme, seen_n);
    (void)filled;
    solve_free(&s);
    /* refused */
    bad = cfg, bad.light_neutral = -1.0f;
    CHECK(ltc_invert_config_validate(&bad, &err) == LTC_ERR_INVALID_ARG && strstr(err.message, "light_neutral"));
    bad = cfg, bad.light_chroma_smoothness = 2e6f;
    CHECK(ltc_invert_config_validate(&bad, &err) == LTC_ERR_INVALID_ARG && strstr(err.message, "light_chroma_smoothness"));
    bad = cfg, bad.light_unseen_smoothness = NAN;
    CHECK(ltc_invert_config_validate(&bad, &err) == LTC_ERR_INVALID_ARG && strstr(err.message, "light_unseen_smoothness"));
    bad = cfg, bad.metallic_binary = -1e-3f;
    CHECK(ltc_invert_config_validate(&bad, &err) == LTC_ERR_INVALID_ARG && strstr(err.message, "metallic_binary"));
    bad = cfg, bad.smoothness_joint = 2;
    CHECK(ltc_invert_config_validate(&bad, &err) == LTC_ERR_INVALID_ARG && strstr(err.message, "smoothness_joint"));
    bad = cfg, bad.fill_unseen = 7;
    CHECK(ltc_invert_config_validate(&bad, &err) == LTC_ERR_INVALID_ARG && strstr(err.message, "fill_unseen"));
    bad = cfg, bad.validation_every = 1;
    CHECK(ltc_invert_config_validate(&bad, &err) == LTC_ERR_INVALID_ARG && strstr(err.message, "validation_every"));
    bad = cfg, bad.validation_candidates = LTC_INVERT_MAX_CANDIDATES + 1;
    CHECK(ltc_invert_config_validate(&bad, &err) == LTC_ERR_INVALID_ARG && strstr(err.message, "validation_candidates"));
    bad = cfg, bad.validation_ratio = 1.0f;
    CHECK(ltc_invert_config_validate(&bad, &err) == LTC_ERR_INVALID_ARG && strstr(err.message, "validation_ratio"));
}

/* the smoothness chosen by held-out training views: made at its outer iteration, the candidates a geometric series
 * around texture_smoothness, the one kept the best of their held-out PSNRs, and the weight in use the kept one's */
static void test_choice(void)
{
    fixture *f = get_fixture();
    ltc_invert_config cfg;
    ltc_invert_choice ch;
    ltc_error err;
    solve s;
    uint32_t i;
    test_config(&cfg);
    cfg.outer_iterations = 2;
    cfg.material_steps = 20;
    cfg.texture_smoothness = 0.1f;
    cfg.validation_every = 3;
    cfg.validation_candidates = 3;
    cfg.validation_ratio = 10.0f;
    cfg.validation_outer = 1;
    solve_init(&s, f, &cfg, NULL);
    ltc_invert_get_choice(s.inv, &ch);
    CHECK(ch.made == 0 && ltc_invert_get_smoothness(s.inv) == 0.1f);
    CHECK_MSG(ltc_invert_run(s.inv, UINT32_MAX, NULL, NULL, &err) == LTC_OK, "%s", err.message);
    CHECK_MSG(ltc_arena_high_water(&s.arena) == s.bytes, "arena peak %zu, predicted %zu", ltc_arena_high_water(&s.arena), s.bytes);
    ltc_invert_get_choice(s.inv, &ch);
    CHECK_MSG(ch.made == 1 && ch.candidates == 3 && ch.chosen < 3, "made %u, %u candidates, chose %u", ch.made, ch.candidates,
              ch.chosen);
    CHECK_MSG(ch.validation_views == VIEWS / 3 && ch.validation_points > 0, "%u views, %u points left out", ch.validation_views,
              ch.validation_points);
    for (i = 0; i < 3; i++) {
        CHECK_MSG(fabs(ch.weight[i] / (0.1 * pow(10.0, (double)i - 1.0)) - 1.0) < 1e-5, "candidate %u: %g", i,
                  (double)ch.weight[i]);
        CHECK_MSG(isfinite(ch.psnr[i]) && ch.psnr[i] <= ch.psnr[ch.chosen], "candidate %u: %.3f dB, the kept %.3f dB", i,
                  ch.psnr[i], ch.psnr[ch.chosen]);
    }
    CHECK(ltc_invert_get_smoothness(s.inv) == ch.weight[ch.chosen]);
    solve_free(&s);
}

static void test_bad_input(void)
{
    fixture *f = get_fixture();
    ltc_invert_config cfg;
    ltc_invert_view views[VIEWS];
    ltc_invert_plan plan;
    ltc_image small, nan_img;
    ltc_camera away;
    ltc_arena scratch;
    ltc_light light;
    ltc_error err;
    ltc_mesh no_uv;
    ltc_scene sc;
    unsigned v;
    test_config(&cfg);
    memcpy(views, f->views, sizeof views);
    CHECK(ltc_light_alloc(&light, (uint32_t)ltc_icosphere_vertices(LEVEL), (uint32_t)ltc_icosphere_triangles(LEVEL),
                          LTC_GRADATION_DEFAULT, &f->arena, &err) == LTC_OK);
    CHECK(ltc_light_set_icosphere(&light, LEVEL, &err) == LTC_OK);
    CHECK(ltc_arena_split(&f->arena, ltc_invert_plan_bytes(SIZE, SIZE, light.triangle_count, 1), &scratch) == LTC_OK);
    /* an image of another size than its camera */
    CHECK(ltc_image_alloc(&small, &f->arena, SIZE / 2, SIZE, 4, &err) == LTC_OK);
    views[3].image = &small;
    CHECK(ltc_invert_plan_compute(&plan, &f->scene, views, VIEWS, &light, &cfg, NULL, &scratch, &err) == LTC_ERR_INVALID_ARG);
    CHECK_MSG(strstr(err.message, "view 3") != NULL, "%s", err.message);
    /* an invalid camera: named, with the camera check's own reason after the prefix (not overwritten by it) */
    {
        ltc_camera bad = f->cams[2];
        char reason[256];
        bad.c2w[3] = NAN;
        CHECK(ltc_camera_validate(&bad, &err) != LTC_OK);
        snprintf(reason, sizeof reason, "%s", err.message);
        views[3].image = f->views[3].image;
        views[2].camera = &bad;
        CHECK(ltc_invert_plan_compute(&plan, &f->scene, views, VIEWS, &light, &cfg, NULL, &scratch, &err) != LTC_OK);
        CHECK_MSG(strstr(err.message, "camera of view 2: ") && strstr(err.message, reason), "'%s' (reason '%s')",
                  err.message, reason);
        views[2].camera = f->views[2].camera;
    }
    /* NaN pixels are masked and counted */
    CHECK(ltc_image_alloc(&nan_img, &f->arena, SIZE, SIZE, 4, &err) == LTC_OK);
    memcpy(nan_img.data, f->images[1].data, (size_t)SIZE * SIZE * 4 * sizeof(float));
    nan_img.data[4 * (SIZE * SIZE / 2 + SIZE / 2)] = NAN; /* the centre: the object */
    nan_img.data[4 * 1 + 1] = INFINITY;                  /* a corner: the background */
    views[3].image = f->views[3].image;
    views[1].image = &nan_img;
    CHECK_MSG(ltc_invert_plan_compute(&plan, &f->scene, views, VIEWS, &light, &cfg, NULL, &scratch, &err) == LTC_OK, "%s",
              err.message);
    CHECK_MSG(plan.masked_pixels == 2, "%u masked", plan.masked_pixels);
    /* cameras that do not see the mesh */
    away = f->cams[0];
    away.c2w[3] *= 100.0f, away.c2w[7] *= 100.0f, away.c2w[11] *= 100.0f; /* far away, looking away? no: flip it */
    away.c2w[2] = -f->cams[0].c2w[2], away.c2w[6] = -f->cams[0].c2w[6], away.c2w[10] = -f->cams[0].c2w[10];
    away.c2w[0] = -f->cams[0].c2w[0], away.c2w[4] = -f->cams[0].c2w[4], away.c2w[8] = -f->cams[0].c2w[8];
    CHECK(ltc_camera_validate(&away, &err) == LTC_OK);
    for (v = 0; v < VIEWS; v++) {
        views[v].camera = &away;
        views[v].image = f->views[v].image;
    }
    CHECK(ltc_invert_plan_compute(&plan, &f->scene, views, VIEWS, &light, &cfg, NULL, &scratch, &err) == LTC_ERR_INVALID_ARG);
    CHECK_MSG(strstr(err.message, "no view sees the mesh") != NULL, "%s", err.message);
    /* a mesh without uvs: refused in the texture domain, per vertex in the automatic one */
    no_uv = f->mesh;
    no_uv.uvs = NULL;
    no_uv.primitives = NULL;
    no_uv.primitive_count = 0;
    CHECK(ltc_scene_build(&sc, &no_uv, &f->arena, &err) == LTC_OK);
    cfg.domain = LTC_INVERT_DOMAIN_TEXTURE;
    CHECK(ltc_invert_plan_compute(&plan, &sc, f->views, VIEWS, &light, &cfg, NULL, &scratch, &err) == LTC_ERR_INVALID_ARG);
    CHECK_MSG(strstr(err.message, "texture coordinates") != NULL, "%s", err.message);
    cfg.domain = LTC_INVERT_DOMAIN_AUTO;
    CHECK_MSG(ltc_invert_plan_compute(&plan, &sc, f->views, VIEWS, &light, &cfg, NULL, &scratch, &err) == LTC_OK, "%s",
              err.message);
    CHECK(plan.domain == LTC_INVERT_DOMAIN_VERTEX && plan.texel_count == no_uv.vertex_count);
    CHECK(ltc_invert_plan_compute(&plan, &f->scene, f->views, VIEWS, &light, &cfg, NULL, &scratch, &err) == LTC_OK);
    CHECK(plan.domain == LTC_INVERT_DOMAIN_TEXTURE && plan.texel_count == TEX * TEX && plan.pair_capacity == 0);
    cfg.domain = 3;
    CHECK(ltc_invert_plan_compute(&plan, &f->scene, f->views, VIEWS, &light, &cfg, NULL, &scratch, &err) == LTC_ERR_INVALID_ARG);
    CHECK_MSG(strstr(err.message, "domain") != NULL, "%s", err.message);
    test_config(&cfg);
    /* a plan of the texture domain does not initialise the vertex domain */
    {
        ltc_invert *inv;
        CHECK(ltc_invert_plan_compute(&plan, &f->scene, f->views, VIEWS, &light, &cfg, NULL, &scratch, &err) == LTC_OK);
        cfg.domain = LTC_INVERT_DOMAIN_VERTEX;
        CHECK(ltc_invert_init(&inv, &plan, &f->scene, f->views, VIEWS, &light, &f->mapper, ltc_simd_best(), &cfg, NULL,
                              &scratch, &err) == LTC_ERR_INVALID_ARG);
        CHECK_MSG(strstr(err.message, "domain") != NULL, "%s", err.message);
        test_config(&cfg);
    }
    /* configuration */
    cfg.tex_res = 2;
    CHECK(ltc_invert_plan_compute(&plan, &f->scene, f->views, VIEWS, &light, &cfg, NULL, &scratch, &err) == LTC_ERR_INVALID_ARG);
    CHECK_MSG(strstr(err.message, "tex_res") != NULL, "%s", err.message);
    test_config(&cfg);
    cfg.learning_rate = NAN;
    CHECK(ltc_invert_config_validate(&cfg, &err) == LTC_ERR_INVALID_ARG);
    /* no views */
    test_config(&cfg);
    CHECK(ltc_invert_plan_compute(&plan, &f->scene, f->views, 0, &light, &cfg, NULL, &scratch, &err) == LTC_ERR_INVALID_ARG);
    /* a too small arena */
    {
        ltc_invert *inv;
        ltc_arena tiny;
        static unsigned char buf[4096];
        CHECK(ltc_invert_plan_compute(&plan, &f->scene, f->views, VIEWS, &light, &cfg, NULL, &scratch, &err) == LTC_OK);
        CHECK(ltc_arena_init(&tiny, buf, sizeof buf) == LTC_OK);
        CHECK(ltc_invert_init(&inv, &plan, &f->scene, f->views, VIEWS, &light, &f->mapper, ltc_simd_best(), &cfg, NULL,
                              &tiny, &err) == LTC_ERR_NOMEM);
        CHECK(ltc_arena_used(&tiny) == 0);
    }
}

/* a job of two stages on the fixture: level 0, then 60 refined triangles */
typedef struct job_run {
    ltc_invert_job_config cfg;
    ltc_invert_job_plan plan;
    ltc_invert_job *job;
    ltc_arena arena;
    size_t bytes;
    void *raw;
} job_run;

static void job_start(job_run *j, fixture *f)
{
    ltc_arena scratch;
    ltc_error err;
    void *sraw;
    size_t pb;
    ltc_error_clear(&err);
    ltc_invert_job_config_init(&j->cfg);
    test_config(&j->cfg.solver);
    j->cfg.solver.outer_iterations = 3;
    j->cfg.solver.material_steps = 6;
    j->cfg.light_level = 0;
    j->cfg.light_budget = 60;
    j->cfg.map_width = 64;
    pb = ltc_invert_job_plan_bytes(SIZE, SIZE, &j->cfg, 1);
    CHECK(ltc_arena_init(&scratch, arena_mem(pb, &sraw), pb) == LTC_OK);
    CHECK_MSG(ltc_invert_job_plan_compute(&j->plan, &f->scene, f->views, VIEWS, &j->cfg, NULL, &scratch, &err) == LTC_OK,
              "%s", err.message);
    CHECK_MSG(ltc_arena_high_water(&scratch) == pb, "plan scratch peak %zu, predicted %zu", ltc_arena_high_water(&scratch), pb);
    free(sraw);
    CHECK(j->plan.stages == 2u && j->plan.stage_config[0].outer_iterations == 2u &&
          j->plan.total_steps == 2u * 6u + 3u * 6u);
    j->bytes = ltc_invert_job_bytes(&j->plan, &j->cfg, 1);
    CHECK(ltc_arena_init(&j->arena, arena_mem(j->bytes, &j->raw), j->bytes) == LTC_OK);
    CHECK_MSG(ltc_invert_job_init(&j->job, &j->plan, &f->scene, f->views, VIEWS, &f->mapper, ltc_simd_best(), &j->cfg,
                                  NULL, &j->arena, &err) == LTC_OK,
              "%s", err.message);
}

static int job_stop_at(void *user, const ltc_invert_job_progress *p)
{
    return p->step >= *(const uint32_t *)user;
}

/* The two-stage job: it passes to a refined light of the budget, its arena is a bound that the uninterrupted run
 * peaks at exactly once the light is known, the recovered object has its exact size, and a job stopped in either
 * stage, saved and loaded into a fresh job goes on to the same bits. */
static void test_job(void)
{
    fixture *f = get_fixture();
    job_run a, b, c;
    ltc_error err;
    ltc_invert *ia;
    uint32_t stops[2] = {5, 21}, i;
    int k;
    job_start(&a, f);
    CHECK(ltc_invert_job_stage(a.job) == 1u);
    CHECK_MSG(ltc_invert_job_run(a.job, UINT32_MAX, NULL, NULL, &err) == LTC_OK, "%s", err.message);
    CHECK(ltc_invert_job_done(a.job) && ltc_invert_job_stage(a.job) == 2u && ltc_invert_job_step(a.job) == a.plan.total_steps);
    CHECK_MSG(ltc_invert_job_light(a.job)->triangle_count == 60u, "%u refined triangles",
              ltc_invert_job_light(a.job)->triangle_count);
    CHECK(ltc_invert_job_exact_bytes(a.job) <= a.bytes);
    CHECK_MSG(ltc_invert_job_peak_bytes(a.job) == ltc_invert_job_exact_bytes(a.job) &&
                  ltc_arena_high_water(&a.arena) == a.bytes,
              "peak %zu, exact %zu, bound %zu, arena %zu", ltc_invert_job_peak_bytes(a.job),
              ltc_invert_job_exact_bytes(a.job), a.bytes, ltc_arena_high_water(&a.arena));
    {
        ltc_invert_job_refinement r;
        ltc_invert_job_get_refinement(a.job, &r);
        CHECK(r.map_texels == 64u * 32u && r.observed_texels > 0u && r.observed_texels < r.map_texels && r.bisections > 0u);
    }
    ia = ltc_invert_job_solver(a.job);
    CHECK(ltc_invert_get_plan(ia)->light_triangles == 60u && ltc_invert_get_light(ia) == ltc_invert_job_light(a.job));
    { /* the recovered object: exact bytes, what was fitted */
        size_t rb = ltc_invert_recovered_mesh_bytes(ia, &f->mesh);
        void *rraw;
        ltc_arena ra;
        ltc_mesh rec;
        CHECK(ltc_arena_init(&ra, arena_mem(rb, &rraw), rb - 1) == LTC_OK);
        CHECK(ltc_invert_recovered_mesh(ia, &f->mesh, 0u, &ra, &rec, &err) == LTC_ERR_NOMEM && ltc_arena_used(&ra) == 0);
        CHECK(ltc_arena_init(&ra, rraw ? ltc_test_align64((unsigned char *)rraw) : NULL, rb) == LTC_OK);
        CHECK_MSG(ltc_invert_recovered_mesh(ia, &f->mesh, LTC_INVERT_RESULT_SRGB, &ra, &rec, &err) == LTC_OK, "%s",
                  err.message);
        CHECK(ltc_arena_high_water(&ra) == rb && rec.texture_count == 2u && rec.textures[0].encoding == LTC_IMAGE_SRGB &&
              rec.vertex_count == f->mesh.vertex_count && !strcmp(rec.materials[0].name, "recovered"));
        CHECK(fabsf(ltc_srgb_to_linear(rec.textures[0].data[3 * 9 + 1]) - ia->texels[1][9]) < 2e-6f);
        free(rraw);
    }
    for (i = 0; i < 2; i++) {
        unsigned char *state;
        size_t n;
        job_start(&b, f);
        CHECK(ltc_invert_job_run(b.job, UINT32_MAX, job_stop_at, &stops[i], &err) == LTC_OK);
        CHECK(ltc_invert_job_step(b.job) == stops[i] && ltc_invert_job_stage(b.job) == i + 1u);
        n = ltc_invert_job_state_bytes(b.job);
        state = (unsigned char *)malloc(n);
        CHECK(state && ltc_invert_job_state_save(b.job, state, n, &err) == LTC_OK);
        CHECK(ltc_invert_job_state_load(b.job, state, n, &err) == LTC_ERR_INVALID_ARG); /* it has run */
        job_start(&c, f);
        state[n - 20] ^= 4u;
        CHECK(ltc_invert_job_state_load(c.job, state, n, &err) == LTC_ERR_FORMAT && strstr(err.message, "checksum"));
        state[n - 20] ^= 4u;
        CHECK(ltc_invert_job_state_load(c.job, state, n - 1, &err) == LTC_ERR_FORMAT);
        CHECK_MSG(ltc_invert_job_state_load(c.job, state, n, &err) == LTC_OK, "%s", err.message);
        CHECK(ltc_invert_job_stage(c.job) == i + 1u && ltc_invert_job_step(c.job) == stops[i]);
        CHECK_MSG(ltc_invert_job_run(c.job, UINT32_MAX, NULL, NULL, &err) == LTC_OK, "%s", err.message);
        CHECK(ltc_invert_job_done(c.job));
        {
            const ltc_invert *ic = ltc_invert_job_solver(c.job);
            const ltc_light *la = ltc_invert_job_light(a.job), *lc = ltc_invert_job_light(c.job);
            CHECK_MSG(la->vertex_count == lc->vertex_count &&
                          memcmp(la->direction, lc->direction, 3u * la->vertex_count * sizeof(float)) == 0 &&
                          memcmp(la->radiance, lc->radiance, 3u * la->vertex_count * sizeof(float)) == 0,
                      "stopped at %u: the light differs", stops[i]);
            for (k = 0; k < LTC_INVERT_CHANNELS; k++)
                CHECK_MSG(memcmp(ia->texels[k], ic->texels[k], (size_t)TEX * TEX * sizeof(float)) == 0,
                          "stopped at %u: channel %d differs", stops[i], k);
        }
        free(state);
        free(b.raw);
        free(c.raw);
    }
    free(a.raw);
}

/* A corrupt pixel (1e20, far above anything a camera records) is masked and counted and the solve goes on as
 * without it; photographs with no light are refused; a mesh whose uvs are degenerate is refused textures and
 * gets the vertex domain with LTC_INVERT_DOMAIN_AUTO. */
static void test_robust_input(void)
{
    fixture *f = get_fixture();
    ltc_invert_config cfg;
    ltc_invert_view views[VIEWS];
    ltc_invert_plan plan;
    ltc_image hot, dark[VIEWS];
    ltc_arena scratch;
    ltc_light light;
    ltc_error err;
    unsigned v;
    test_config(&cfg);
    memcpy(views, f->views, sizeof views);
    CHECK(ltc_light_alloc(&light, (uint32_t)ltc_icosphere_vertices(LEVEL), (uint32_t)ltc_icosphere_triangles(LEVEL),
                          LTC_GRADATION_DEFAULT, &f->arena, &err) == LTC_OK);
    CHECK(ltc_light_set_icosphere(&light, LEVEL, &err) == LTC_OK);
    CHECK(ltc_arena_split(&f->arena, ltc_invert_plan_bytes(SIZE, SIZE, light.triangle_count, 1), &scratch) == LTC_OK);
    CHECK_MSG(ltc_invert_plan_compute(&plan, &f->scene, views, VIEWS, &light, &cfg, NULL, &scratch, &err) == LTC_OK, "%s",
              err.message);
    CHECK(plan.masked_pixels == 0 && plan.median > 0.0f && plan.out_of_range == plan.median * 1048576.0f);
    CHECK(plan.domain == LTC_INVERT_DOMAIN_TEXTURE && !plan.domain_fallback && plan.uv_area > 0.9f && plan.uv_area < 1.01f);
    { /* one pixel of 1e20 on the object and one in the background: both masked, the solve unharmed */
        solve a, b;
        uint32_t full = plan.full_points;
        CHECK(ltc_image_alloc(&hot, &f->arena, SIZE, SIZE, 4, &err) == LTC_OK);
        memcpy(hot.data, f->images[5].data, (size_t)SIZE * SIZE * 4 * sizeof(float));
        hot.data[4 * (SIZE * SIZE / 2 + SIZE / 2)] = 1e20f;
        hot.data[4 * 2 + 2] = 1e20f;
        views[5].image = &hot;
        CHECK(ltc_invert_plan_compute(&plan, &f->scene, views, VIEWS, &light, &cfg, NULL, &scratch, &err) == LTC_OK);
        CHECK_MSG(plan.masked_pixels == 2 && plan.masked_out_of_range == 2 && plan.full_points == full - 1u,
                  "%u masked, %u out of range", plan.masked_pixels, plan.masked_out_of_range);
        cfg.outer_iterations = 2;
        cfg.material_steps = 10;
        solve_init(&a, f, &cfg, NULL);
        CHECK(ltc_invert_run(a.inv, UINT32_MAX, NULL, NULL, &err) == LTC_OK);
        f->views[5].image = &hot; /* solve_init reads the fixture's views */
        solve_init(&b, f, &cfg, NULL);
        f->views[5].image = &f->images[5];
        CHECK(b.plan.masked_out_of_range == 2);
        CHECK(ltc_invert_run(b.inv, UINT32_MAX, NULL, NULL, &err) == LTC_OK);
        CHECK_MSG(b.inv->last.loss == b.inv->last.loss && b.inv->last.psnr > a.inv->last.psnr - 0.5,
                  "with the corrupt pixel: loss %g, PSNR %.2f dB; without: %.2f dB", b.inv->last.loss, b.inv->last.psnr,
                  a.inv->last.psnr);
        solve_free(&a);
        solve_free(&b);
        views[5].image = f->views[5].image;
        test_config(&cfg);
    }
    /* no light: every pixel negative, or black */
    for (v = 0; v < VIEWS; v++) {
        size_t i;
        CHECK(ltc_image_alloc(&dark[v], &f->arena, SIZE, SIZE, 4, &err) == LTC_OK);
        for (i = 0; i < (size_t)SIZE * SIZE * 4; i++)
            dark[v].data[i] = i % 4 == 3 ? 1.0f : -0.25f;
        views[v].image = &dark[v];
    }
    CHECK(ltc_invert_plan_compute(&plan, &f->scene, views, VIEWS, &light, &cfg, NULL, &scratch, &err) == LTC_ERR_INVALID_ARG);
    CHECK_MSG(strstr(err.message, "no light") != NULL, "%s", err.message);
    for (v = 0; v < VIEWS; v++)
        ltc_image_fill(&dark[v], 0.0f);
    CHECK(ltc_invert_plan_compute(&plan, &f->scene, views, VIEWS, &light, &cfg, NULL, &scratch, &err) == LTC_ERR_INVALID_ARG);
    memcpy(views, f->views, sizeof views);
    { /* degenerate uvs: every vertex at one uv */
        ltc_mesh flat = f->mesh;
        ltc_scene sc;
        size_t i;
        CHECK(ltc_arena_alloc_array(&f->arena, 2u * flat.vertex_count, sizeof(float), 0, (void **)&flat.uvs) == LTC_OK);
        for (i = 0; i < 2u * flat.vertex_count; i++)
            flat.uvs[i] = i % 2 ? 1.0f : 0.0f;
        CHECK(ltc_scene_build(&sc, &flat, &f->arena, &err) == LTC_OK);
        cfg.domain = LTC_INVERT_DOMAIN_TEXTURE;
        CHECK(ltc_invert_plan_compute(&plan, &sc, views, VIEWS, &light, &cfg, NULL, &scratch, &err) == LTC_ERR_INVALID_ARG);
        CHECK_MSG(strstr(err.message, "degenerate") != NULL, "%s", err.message);
        cfg.domain = LTC_INVERT_DOMAIN_AUTO;
        CHECK_MSG(ltc_invert_plan_compute(&plan, &sc, views, VIEWS, &light, &cfg, NULL, &scratch, &err) == LTC_OK, "%s",
                  err.message);
        CHECK(plan.domain == LTC_INVERT_DOMAIN_VERTEX && plan.domain_fallback == 1u && plan.uv_area == 0.0f);
    }
}

/* ---- the views' source, memory the caller sets, the packed visibility, masks, clip flags, exposures ---- */

/* A source over the fixture's photographs that hands each view out as a private copy (as a loader decodes a
 * frame), scaled by a gain per view and channel, with optional masks, clip flags and exposures; it counts its reads
 * and any read while another view is still out, and can fail at one view. */
typedef struct test_source {
    const fixture *f;
    const ltc_image *masks[VIEWS];
    const uint8_t *clip[VIEWS];
    float exposure[VIEWS];    /* what the solver is told */
    float gain[VIEWS][3];     /* what multiplies the photograph (0: nothing, the photograph's bits) */
    ltc_image copy;
    void *raw;
    int out;                  /* the view out, -1: none */
    unsigned reads, overlaps;
    uint32_t fail_at;         /* VIEWS: never */
    ltc_invert_view_source src;
} test_source;

static ltc_status ts_read(void *user, uint32_t i, ltc_invert_view_data *v, ltc_error *err)
{
    test_source *t = (test_source *)user;
    const ltc_image *img = t->f->views[i].image;
    size_t k, n = (size_t)SIZE * SIZE * 4u;
    if (t->out >= 0)
        t->overlaps++;
    if (i == t->fail_at)
        return ltc_error_set(err, LTC_ERR_IO, "frame_%u.exr: cannot read", (unsigned)i);
    for (k = 0; k < n; k++) {
        float g = k % 4u < 3u ? t->gain[i][k % 4u] : 0.0f;
        t->copy.data[k] = g > 0.0f ? img->data[k] * g : img->data[k];
    }
    t->out = (int)i;
    t->reads++;
    v->camera = t->f->views[i].camera;
    v->image = &t->copy;
    v->mask = t->masks[i];
    v->clip = t->clip[i];
    v->exposure = t->exposure[i];
    return LTC_OK;
}

static void ts_release(void *user, uint32_t i)
{
    test_source *t = (test_source *)user;
    if (t->out == (int)i)
        t->out = -1;
}

static void ts_init(test_source *t, const fixture *f)
{
    memset(t, 0, sizeof *t);
    t->f = f;
    t->out = -1;
    t->fail_at = VIEWS;
    t->copy.width = t->copy.height = SIZE;
    t->copy.channels = 4;
    t->copy.data = (float *)malloc((size_t)SIZE * SIZE * 4u * sizeof(float));
    CHECK(t->copy.data != NULL);
    t->src.version = LTC_INVERT_VIEW_SOURCE_VERSION;
    t->src.view_count = VIEWS;
    t->src.user = t;
    t->src.read = ts_read;
    t->src.release = ts_release;
}

static void ts_free(test_source *t) { free(t->copy.data); }

/* Views read one at a time: the same bits as the array of views, two reads per view for the plan and one for the
 * init, never two views out at once; a view that cannot be read is named. */
static void test_source_views(void)
{
    fixture *f = get_fixture();
    ltc_invert_config cfg;
    ltc_invert_plan plan;
    ltc_arena scratch;
    ltc_error err;
    test_source ts;
    solve a, b;
    void *raw;
    size_t pb;
    test_config(&cfg);
    cfg.outer_iterations = 2;
    cfg.material_steps = 10;
    ts_init(&ts, f);
    solve_init(&a, f, &cfg, NULL);
    CHECK(ltc_invert_run(a.inv, UINT32_MAX, NULL, NULL, &err) == LTC_OK);
    solve_init_src(&b, f, &cfg, NULL, &ts.src);
    CHECK_MSG(ts.reads == 3u * VIEWS && ts.overlaps == 0u && ts.out == -1, "%u reads, %u overlapping", ts.reads,
              ts.overlaps);
    CHECK(ltc_invert_run(b.inv, UINT32_MAX, NULL, NULL, &err) == LTC_OK);
    same_state(&a, &b, "views read one at a time");
    CHECK(ltc_arena_high_water(&b.arena) == b.bytes);
    /* a view that does not read: its index and the source's message */
    ts.fail_at = 4;
    pb = ltc_invert_plan_bytes(SIZE, SIZE, a.light.triangle_count, 1);
    CHECK(ltc_arena_init(&scratch, arena_mem(pb, &raw), pb) == LTC_OK);
    CHECK(ltc_invert_plan_compute_source(&plan, &f->scene, &ts.src, &a.light, &cfg, NULL, &scratch, &err) == LTC_ERR_IO);
    CHECK_MSG(strstr(err.message, "view 4") && strstr(err.message, "frame_4.exr"), "%s", err.message);
    ts.fail_at = VIEWS;
    ts.src.version = 99;
    CHECK(ltc_invert_plan_compute_source(&plan, &f->scene, &ts.src, &a.light, &cfg, NULL, &scratch, &err) ==
          LTC_ERR_INVALID_ARG);
    CHECK_MSG(strstr(err.message, "version") != NULL, "%s", err.message);
    free(raw);
    ts_free(&ts);
    solve_free(&a);
    solve_free(&b);
}

/* a pthread port of 3 workers (or the serial port), for the determinism checks */
typedef struct test_port {
    ltc_port port;
    void *mem, *pool;
} test_port;

static void port_start(test_port *p)
{
    memset(p, 0, sizeof *p);
#ifdef LTC_TEST_HAVE_PTHREAD
    {
        ltc_pthread_pool *pool = NULL;
        ltc_error err;
        p->mem = malloc(ltc_pthread_pool_bytes(3));
        CHECK(p->mem && ltc_pthread_pool_start(&pool, 3, p->mem, ltc_pthread_pool_bytes(3), &err) == LTC_OK);
        ltc_pthread_pool_port(pool, &p->port);
        p->pool = pool;
    }
#else
    ltc_port_serial(&p->port);
#endif
}

static void port_stop(test_port *p)
{
#ifdef LTC_TEST_HAVE_PTHREAD
    if (p->pool)
        ltc_pthread_pool_stop((ltc_pthread_pool *)p->pool);
#endif
    free(p->mem);
}

/* Memory the caller sets: a bound the whole data fits changes nothing (the same bits); one that binds keeps a
 * sample whose arena fits it exactly as predicted, the same for any worker count, that still sees every texel the
 * whole data sees and fits the photographs; the job fits its bound too; a bound below the fixed part is refused. */
static void test_budget(void)
{
    fixture *f = get_fixture();
    ltc_invert_config cfg;
    ltc_error err;
    solve a, b, c, d;
    test_port tp;
    size_t full;
    uint32_t v;
    test_config(&cfg);
    cfg.outer_iterations = 2;
    cfg.material_steps = 20;
    solve_init(&a, f, &cfg, NULL);
    full = ltc_invert_bytes(&a.plan, &cfg, LTC_INVERT_SAMPLE_WORKERS); /* what the sample is chosen for */
    CHECK(ltc_invert_run(a.inv, UINT32_MAX, NULL, NULL, &err) == LTC_OK);
    cfg.max_bytes = full;
    solve_init(&b, f, &cfg, NULL);
    CHECK_MSG(!b.plan.sampled && b.plan.point_count == a.plan.point_count && b.plan.unbounded_bytes == full,
              "sampled %u, %u points of %u", b.plan.sampled, b.plan.point_count, a.plan.point_count);
    CHECK(ltc_invert_run(b.inv, UINT32_MAX, NULL, NULL, &err) == LTC_OK);
    same_state(&a, &b, "a bound everything fits");
    /* a bound that binds */
    cfg.max_bytes = full * 7u / 10u;
    solve_init(&c, f, &cfg, NULL);
    CHECK_MSG(c.plan.sampled && c.plan.point_count < a.plan.point_count && c.plan.candidate_points == a.plan.point_count &&
                  c.plan.candidate_background == a.plan.background_count && c.plan.unbounded_bytes == full,
              "sampled %u: %u of %u points", c.plan.sampled, c.plan.point_count, a.plan.point_count);
    CHECK_MSG(ltc_invert_bytes(&c.plan, &cfg, 1) <= cfg.max_bytes, "%zu bytes for a bound of %zu",
              ltc_invert_bytes(&c.plan, &cfg, 1), (size_t)cfg.max_bytes);
    CHECK_MSG(ltc_arena_high_water(&c.arena) == c.bytes, "arena peak %zu, predicted %zu", ltc_arena_high_water(&c.arena),
              c.bytes);
    for (v = 0; v < VIEWS; v++) /* every view keeps points and background pixels */
        CHECK_MSG(c.inv->view_first_point[v + 1] > c.inv->view_first_point[v] &&
                      c.inv->view_first_bg[v + 1] > c.inv->view_first_bg[v],
                  "view %u keeps no point or no background pixel", v);
    CHECK_MSG(c.inv->texels_seen >= a.inv->texels_seen - a.inv->texels_seen / 16u, "%u texels seen of %u",
              c.inv->texels_seen, a.inv->texels_seen);
    CHECK(ltc_invert_run(c.inv, UINT32_MAX, NULL, NULL, &err) == LTC_OK);
    if (getenv("LTC_TEST_VERBOSE"))
        fprintf(stderr, "points %u of %u (full %u of %u), background %u of %u, threshold %u, texels seen %u of %u\n",
                c.plan.point_count, a.plan.point_count, c.plan.full_points, a.plan.full_points, c.plan.background_count,
                a.plan.background_count, c.plan.sample_threshold, c.inv->texels_seen, a.inv->texels_seen);
    CHECK_MSG(c.inv->last.psnr > a.inv->last.psnr - 3.0, "sampled: %.2f dB, all: %.2f dB", c.inv->last.psnr,
              a.inv->last.psnr);
    CHECK(ltc_arena_high_water(&c.arena) == c.bytes);
    port_start(&tp);
    solve_init(&d, f, &cfg, &tp.port);
    CHECK(d.plan.point_count == c.plan.point_count && d.plan.sample_threshold == c.plan.sample_threshold);
    CHECK(ltc_invert_run(d.inv, UINT32_MAX, NULL, NULL, &err) == LTC_OK);
    same_state(&c, &d, "the sample on 3 workers");
    port_stop(&tp);
    solve_free(&d);
    /* a bound below what any sample takes; bounds from a tenth to all of it, each met by its plan (the sample's
     * counters included) */
    {
        ltc_invert_plan plan;
        ltc_arena scratch;
        size_t pb;
        void *raw;
        uint32_t k;
        cfg.max_bytes = full;
        pb = ltc_invert_plan_scratch_bytes(&f->scene, SIZE, SIZE, a.light.triangle_count, &cfg, 1);
        CHECK(ltc_arena_init(&scratch, arena_mem(pb, &raw), pb) == LTC_OK);
        for (k = 1; k <= 10; k++) {
            ltc_status st;
            cfg.max_bytes = full * k / 10u;
            ltc_arena_reset(&scratch);
            st = ltc_invert_plan_compute(&plan, &f->scene, f->views, VIEWS, &a.light, &cfg, NULL, &scratch, &err);
            CHECK_MSG(st == LTC_OK || st == LTC_ERR_NOMEM, "%s", err.message);
            if (st == LTC_OK)
                CHECK_MSG(ltc_invert_bytes(&plan, &cfg, LTC_INVERT_SAMPLE_WORKERS) <= cfg.max_bytes &&
                              ltc_invert_bytes(&plan, &cfg, 1) <= cfg.max_bytes,
                          "a bound of %zu: %zu bytes (sampled %u)", (size_t)cfg.max_bytes,
                          ltc_invert_bytes(&plan, &cfg, LTC_INVERT_SAMPLE_WORKERS), plan.sampled);
        }
        free(raw);
        cfg.max_bytes = 4096;
        pb = ltc_invert_plan_scratch_bytes(&f->scene, SIZE, SIZE, a.light.triangle_count, &cfg, 1);
        CHECK(pb != SIZE_MAX && pb > ltc_invert_plan_bytes(SIZE, SIZE, a.light.triangle_count, 1));
        CHECK(ltc_arena_init(&scratch, arena_mem(pb, &raw), pb) == LTC_OK);
        CHECK(ltc_invert_plan_compute(&plan, &f->scene, f->views, VIEWS, &a.light, &cfg, NULL, &scratch, &err) ==
              LTC_ERR_NOMEM);
        CHECK_MSG(strstr(err.message, "fixed part") != NULL, "%s", err.message);
        CHECK(ltc_arena_init(&scratch, ltc_test_align64((unsigned char *)raw), pb - 1) == LTC_OK);
        cfg.max_bytes = full / 2u;
        CHECK(ltc_invert_plan_compute(&plan, &f->scene, f->views, VIEWS, &a.light, &cfg, NULL, &scratch, &err) ==
              LTC_ERR_NOMEM);
        free(raw);
    }
    /* a job within its bound */
    {
        ltc_invert_job_config jc;
        ltc_invert_job_plan jp;
        ltc_invert_job *job;
        ltc_arena scratch, arena;
        size_t pb, jb, unbounded;
        void *sraw, *jraw;
        ltc_invert_job_config_init(&jc);
        test_config(&jc.solver);
        jc.solver.outer_iterations = 2;
        jc.solver.material_steps = 5;
        jc.light_level = 0;
        jc.light_budget = 60;
        jc.map_width = 64;
        pb = ltc_invert_job_plan_bytes(SIZE, SIZE, &jc, 1);
        CHECK(ltc_arena_init(&scratch, arena_mem(pb, &sraw), pb) == LTC_OK);
        CHECK(ltc_invert_job_plan_compute(&jp, &f->scene, f->views, VIEWS, &jc, NULL, &scratch, &err) == LTC_OK);
        unbounded = ltc_invert_job_bytes(&jp, &jc, LTC_INVERT_SAMPLE_WORKERS);
        free(sraw);
        jc.solver.max_bytes = unbounded * 3u / 4u;
        pb = ltc_invert_job_plan_scratch_bytes(&f->scene, SIZE, SIZE, &jc, 1);
        CHECK(ltc_arena_init(&scratch, arena_mem(pb, &sraw), pb) == LTC_OK);
        CHECK_MSG(ltc_invert_job_plan_compute(&jp, &f->scene, f->views, VIEWS, &jc, NULL, &scratch, &err) == LTC_OK, "%s",
                  err.message);
        CHECK_MSG(ltc_arena_high_water(&scratch) == pb, "job plan scratch peak %zu, predicted %zu",
                  ltc_arena_high_water(&scratch), pb);
        free(sraw);
        jb = ltc_invert_job_bytes(&jp, &jc, 1);
        CHECK_MSG(jp.stage[0].sampled && jb <= jc.solver.max_bytes &&
                      ltc_invert_job_bytes(&jp, &jc, LTC_INVERT_SAMPLE_WORKERS) <= jc.solver.max_bytes &&
                      jp.stage[0].unbounded_bytes == unbounded,
                  "job: sampled %u, %zu bytes for a bound of %zu (unbounded %zu)", jp.stage[0].sampled, jb,
                  (size_t)jc.solver.max_bytes, unbounded);
        CHECK(jp.stage[1].point_count == jp.stage[0].point_count && jp.stage[1].sampled);
        CHECK(ltc_arena_init(&arena, arena_mem(jb, &jraw), jb) == LTC_OK);
        CHECK_MSG(ltc_invert_job_init(&job, &jp, &f->scene, f->views, VIEWS, &f->mapper, ltc_simd_best(), &jc, NULL,
                                      &arena, &err) == LTC_OK,
                  "%s", err.message);
        CHECK_MSG(ltc_invert_job_run(job, UINT32_MAX, NULL, NULL, &err) == LTC_OK, "%s", err.message);
        CHECK(ltc_invert_job_done(job) && ltc_invert_job_peak_bytes(job) == ltc_invert_job_exact_bytes(job) &&
              ltc_invert_job_exact_bytes(job) <= jb);
        free(jraw);
    }
    solve_free(&a);
    solve_free(&b);
    solve_free(&c);
}

/* two spheres, the smaller beside the larger: its shadow gives the visibility partial fractions */
static void two_spheres(ltc_mesh *m, ltc_scene *sc, ltc_arena *arena)
{
    ltc_mesh s;
    ltc_error err;
    uint32_t i, V, I;
    int k;
    CHECK(ltc_mesh_uv_sphere(&s, 16, 32, 1.0f, 0, arena, &err) == LTC_OK);
    V = s.vertex_count;
    I = s.index_count;
    CHECK(ltc_mesh_alloc(m, arena, 2u * V, 2u * I, 1, 1, 0, 1, 1, &err) == LTC_OK);
    for (i = 0; i < V; i++)
        for (k = 0; k < 3; k++) {
            m->positions[3u * i + (uint32_t)k] = s.positions[3u * i + (uint32_t)k];
            m->positions[3u * (V + i) + (uint32_t)k] = 0.5f * s.positions[3u * i + (uint32_t)k] + (k == 0 ? 1.6f : 0.0f);
            m->normals[3u * i + (uint32_t)k] = m->normals[3u * (V + i) + (uint32_t)k] = s.normals[3u * i + (uint32_t)k];
        }
    for (i = 0; i < 2u * V; i++) {
        m->uvs[2u * i] = s.uvs[2u * (i % V)];
        m->uvs[2u * i + 1u] = s.uvs[2u * (i % V) + 1u];
    }
    for (i = 0; i < I; i++) {
        m->indices[i] = s.indices[i];
        m->indices[I + i] = s.indices[i] + V;
    }
    m->primitives[0].first_vertex = 0;
    m->primitives[0].vertex_count = 2u * V;
    m->primitives[0].first_index = 0;
    m->primitives[0].index_count = 2u * I;
    m->primitives[0].material = 0;
    m->primitives[0].has_normals = m->primitives[0].has_uvs = 1;
    ltc_mesh_update_bounds(m);
    CHECK_MSG(ltc_mesh_validate(m, &err) == LTC_OK, "%s", err.message);
    CHECK(ltc_scene_build(sc, m, arena, &err) == LTC_OK);
}

/* The visibility table in the fewest bits that hold what the rays give (1 ray: 1 bit, 2: 2, 4: 4, 7: 8), computed
 * in chunks: every point's row decodes to the fractions ltc_visibility_compute gives for the whole view. */
static void test_packing(void)
{
    static const unsigned rays[4] = {1, 2, 4, 7}, bits[4] = {1, 2, 4, 8};
    fixture *f = get_fixture();
    ltc_mesh m;
    ltc_scene sc;
    ltc_arena arena;
    ltc_light light;
    ltc_image gray;
    ltc_invert_view views[2];
    ltc_error err;
    void *raw;
    size_t i;
    int r;
    CHECK(ltc_arena_init(&arena, arena_mem(MEM, &raw), MEM) == LTC_OK);
    two_spheres(&m, &sc, &arena);
    CHECK(ltc_light_alloc(&light, (uint32_t)ltc_icosphere_vertices(LEVEL), (uint32_t)ltc_icosphere_triangles(LEVEL),
                          LTC_GRADATION_DEFAULT, &arena, &err) == LTC_OK);
    CHECK(ltc_light_set_icosphere(&light, LEVEL, &err) == LTC_OK);
    CHECK(ltc_image_alloc(&gray, &arena, SIZE, SIZE, 4, &err) == LTC_OK);
    for (i = 0; i < (size_t)SIZE * SIZE * 4u; i++)
        gray.data[i] = 0.4f;
    views[0].camera = &f->cams[0];
    views[1].camera = &f->cams[6];
    views[0].image = views[1].image = &gray;
    for (r = 0; r < 4; r++) {
        ltc_invert_config cfg;
        ltc_invert_plan plan;
        ltc_invert *inv;
        ltc_arena scratch, sa;
        ltc_arena_mark mk = ltc_arena_save(&arena);
        size_t P = 0, partial = 0, checked = 0;
        uint8_t *buf;
        unsigned v;
        test_config(&cfg);
        cfg.shadows = 1;
        cfg.shadow_rays = rays[r];
        cfg.supersample = 1;
        CHECK(ltc_arena_split(&arena, ltc_invert_plan_bytes(SIZE, SIZE, light.triangle_count, 1), &scratch) == LTC_OK);
        CHECK_MSG(ltc_invert_plan_compute(&plan, &sc, views, 2, &light, &cfg, NULL, &scratch, &err) == LTC_OK, "%s",
                  err.message);
        CHECK_MSG(plan.visibility_bits == bits[r] &&
                      plan.visibility_bytes == (size_t)plan.point_count * ((light.triangle_count * bits[r] + 7u) / 8u),
                  "%u rays: %u bits, %zu bytes for %u points", rays[r], plan.visibility_bits, plan.visibility_bytes,
                  plan.point_count);
        CHECK(ltc_invert_init(&inv, &plan, &sc, views, 2, &light, &f->mapper, ltc_simd_best(), &cfg, NULL, &arena, &err) ==
              LTC_OK);
        CHECK(ltc_arena_alloc(&arena, light.triangle_count, 0, (void **)&buf) == LTC_OK);
        for (v = 0; v < 2; v++) {
            ltc_gbuffer gb;
            ltc_visibility vis;
            uint32_t p;
            CHECK(ltc_arena_split(&arena, ltc_gbuffer_bytes(SIZE, SIZE, 1) + ltc_visibility_bytes(SIZE * SIZE,
                                                                                                 light.triangle_count, 1) + 4096,
                                  &sa) == LTC_OK);
            CHECK(ltc_gbuffer_render(&gb, &sc, views[v].camera, 1, NULL, &sa, &err) == LTC_OK);
            CHECK_MSG(ltc_visibility_compute(&vis, &sc, &gb, &inv->soup, rays[r], NULL, &sa, &err) == LTC_OK, "%s",
                      err.message);
            for (p = 0; p < gb.point_count; p++) {
                const uint8_t *row, *want = vis.fraction + (size_t)p * light.triangle_count;
                if (!(gb.coverage[gb.pixel[p]] > 0.0f))
                    continue;
                row = ltc__invert_point_vis(inv, P++, buf);
                CHECK_MSG(memcmp(row, want, light.triangle_count) == 0, "%u rays: view %u point %u differs", rays[r], v, p);
                for (i = 0; i < light.triangle_count; i++)
                    partial += want[i] != 0 && want[i] != 255;
                checked++;
            }
        }
        CHECK(P == plan.point_count && checked > 500u);
        CHECK_MSG(rays[r] == 1u || partial > 100u, "%u rays: %zu partial fractions", rays[r], partial);
        ltc_arena_rewind(&arena, mk);
    }
    free(raw);
}

/* Masks and clip flags: a pixel where the mask and the mesh's coverage disagree (a mask shifted by two pixels)
 * and a clipped one are left out and counted by reason; views with masks that agree lose nothing; a mask of
 * another size is refused naming its view. */
static void test_masks_clip(void)
{
    fixture *f = get_fixture();
    ltc_invert_config cfg;
    ltc_invert_plan plan;
    ltc_image masks[VIEWS];
    uint8_t clip[SIZE * SIZE];
    ltc_arena scratch;
    ltc_error err;
    test_source ts;
    solve s;
    uint64_t obj_only = 0, mesh_only = 0;
    uint32_t v, i;
    void *raw;
    size_t pb;
    test_config(&cfg);
    cfg.outer_iterations = 2;
    cfg.material_steps = 20;
    ts_init(&ts, f);
    for (v = 0; v < VIEWS; v++) {
        masks[v].width = masks[v].height = SIZE;
        masks[v].channels = 1;
        masks[v].data = (float *)malloc((size_t)SIZE * SIZE * sizeof(float));
        CHECK(masks[v].data != NULL);
        for (i = 0; i < SIZE * SIZE; i++) { /* the coverage, thresholded; view 2's two pixels to the right */
            uint32_t x = i % SIZE, src = v == 2u ? (x >= 2u ? i - 2u : i) : i;
            float a = f->images[v].data[4u * src + 3u];
            masks[v].data[i] = a >= 0.5f ? 1.0f : 0.0f;
            if (v == 2u && x < 2u)
                masks[v].data[i] = 0.0f;
        }
        ts.masks[v] = &masks[v];
    }
    for (i = 0; i < SIZE * SIZE; i++) {
        int m = masks[2].data[i] >= 0.5f, c = f->images[2].data[4u * i + 3u] >= 0.5f;
        obj_only += m && !c;
        mesh_only += !m && c;
    }
    memset(clip, 0, sizeof clip);
    for (i = 0; i < 10; i++)
        clip[37u * i + 5u] = LTC_CLIP_SATURATED;
    for (i = 0; i < 5; i++)
        clip[SIZE * SIZE - 1u - 41u * i] = LTC_CLIP_BLACK;
    ts.clip[7] = clip;
    solve_init_src(&s, f, &cfg, NULL, &ts.src);
    CHECK_MSG(s.plan.mask_object_only == obj_only && s.plan.mask_mesh_only == mesh_only && obj_only > 0 && mesh_only > 0,
              "mask disagreements: %u / %u counted, %u / %u expected", s.plan.mask_object_only, s.plan.mask_mesh_only,
              (unsigned)obj_only, (unsigned)mesh_only);
    CHECK_MSG(s.plan.clipped_saturated == 10u && s.plan.clipped_black == 5u, "clipped %u saturated, %u black",
              s.plan.clipped_saturated, s.plan.clipped_black);
    CHECK(s.plan.masked_views == VIEWS);
    CHECK_MSG(s.plan.masked_pixels == obj_only + mesh_only + 15u, "%u left out", s.plan.masked_pixels);
    CHECK(ltc_invert_run(s.inv, UINT32_MAX, NULL, NULL, &err) == LTC_OK);
    CHECK_MSG(s.inv->last.psnr > 35.0, "with masks: %.2f dB", s.inv->last.psnr);
    solve_free(&s);
    /* a mask of another size */
    masks[5].width = SIZE / 2;
    pb = ltc_invert_plan_bytes(SIZE, SIZE, 80, 1);
    CHECK(ltc_arena_init(&scratch, arena_mem(pb, &raw), pb) == LTC_OK);
    {
        ltc_light light;
        CHECK(ltc_light_alloc(&light, (uint32_t)ltc_icosphere_vertices(LEVEL), (uint32_t)ltc_icosphere_triangles(LEVEL),
                              LTC_GRADATION_DEFAULT, &f->arena, &err) == LTC_OK);
        CHECK(ltc_light_set_icosphere(&light, LEVEL, &err) == LTC_OK);
        CHECK(ltc_invert_plan_compute_source(&plan, &f->scene, &ts.src, &light, &cfg, NULL, &scratch, &err) ==
              LTC_ERR_INVALID_ARG);
        CHECK_MSG(strstr(err.message, "view 5") && strstr(err.message, "mask"), "%s", err.message);
    }
    free(raw);
    for (v = 0; v < VIEWS; v++)
        free(masks[v].data);
    ts_free(&ts);
}

/* the gain of view v in the exposure test: 2^u, u in [-1, 1] */
static float test_gain(uint32_t v, int c) { return exp2f((float)((v * 7u + (unsigned)c * 3u) % 13u) / 6.0f - 1.0f); }

/* the recovered gains against the true ones, both relative to their geometric means over `views` (mask); the worst
 * relative error */
static double gain_error(const ltc_invert *inv, const test_source *ts, uint32_t views, int wb)
{
    double lt[3] = {0, 0, 0}, lr[3] = {0, 0, 0}, worst = 0.0;
    float g[3];
    uint32_t v, n = 0;
    int c;
    ltc_error err;
    for (v = 0; v < VIEWS; v++)
        if (views & (1u << v)) {
            CHECK(ltc_invert_get_exposure(inv, v, g, &err) == LTC_OK);
            for (c = 0; c < 3; c++) {
                lt[c] += log((double)ts->gain[v][wb ? c : 0]);
                lr[c] += log((double)g[c]);
            }
            n++;
        }
    for (v = 0; v < VIEWS; v++)
        if (views & (1u << v)) {
            ltc_invert_get_exposure(inv, v, g, &err);
            for (c = 0; c < 3; c++) {
                double t = (double)ts->gain[v][wb ? c : 0] / exp(lt[c] / n), r = (double)g[c] / exp(lr[c] / n);
                if (fabs(r / t - 1.0) > worst)
                    worst = fabs(r / t - 1.0);
            }
        }
    return worst;
}

/* Exposures: photographs each scaled by an unknown gain of up to one stop come back after 4 x 100 steps, the gains
 * within 1 % (relative to their geometric mean: the light takes the rest; measured 0.9 %), per channel with white
 * balance within 5 % (3.7 %: a channel's gain trades with the light's colour in the directions its background
 * shows); a run stopped and resumed reaches the same bits, gains included; given exposures are divided out and
 * anchor the unknown ones. */
static void test_exposure(void)
{
    fixture *f = get_fixture();
    ltc_invert_config cfg;
    ltc_error err;
    test_source ts;
    solve s, w, r1, r2, g;
    uint32_t v, stop = 25;
    unsigned char *state;
    size_t n;
    double e;
    int c;
    float gg[3];
    test_config(&cfg);
    ts_init(&ts, f);
    for (v = 0; v < VIEWS; v++)
        for (c = 0; c < 3; c++)
            ts.gain[v][c] = test_gain(v, 0);
    cfg.exposure = LTC_INVERT_EXPOSURE_UNKNOWN;
    solve_init_src(&s, f, &cfg, NULL, &ts.src);
    CHECK(s.plan.exposure_unknowns == VIEWS && ltc_arena_high_water(&s.arena) == s.bytes);
    if (getenv("LTC_TEST_VERBOSE"))
    {
        uint32_t vv;
        fprintf(stderr, "first estimate: within %.3f %%:", 100.0 * gain_error(s.inv, &ts, (1u << VIEWS) - 1u, 0));
        for (vv = 0; vv < VIEWS; vv++)
            fprintf(stderr, " %.3f", 1.0 / s.inv->exposure_scale[3 * vv] / ts.gain[vv][0]);
        fprintf(stderr, "\n");
    }
    CHECK(ltc_invert_run(s.inv, UINT32_MAX, NULL, NULL, &err) == LTC_OK);
    e = gain_error(s.inv, &ts, (1u << VIEWS) - 1u, 0);
    CHECK_MSG(e < 0.01, "exposures within %.3f %%", 100.0 * e);
    CHECK_MSG(s.inv->last.psnr > 45.0, "with unknown exposures %.2f dB (as photographed: 50.7 dB)", s.inv->last.psnr);
    CHECK(ltc_arena_high_water(&s.arena) == s.bytes);
    CHECK(ltc_invert_get_exposure(s.inv, VIEWS, gg, &err) == LTC_ERR_INVALID_ARG);
    for (v = 0; v < VIEWS; v++) { /* one gain a view without white balance: the same in every channel */
        CHECK(ltc_invert_get_exposure(s.inv, v, gg, &err) == LTC_OK);
        CHECK_MSG(gg[0] == gg[1] && gg[1] == gg[2], "view %u: gains %g %g %g", (unsigned)v, (double)gg[0],
                  (double)gg[1], (double)gg[2]);
    }
    /* white balance: three gains a view */
    for (v = 0; v < VIEWS; v++)
        for (c = 0; c < 3; c++)
            ts.gain[v][c] = test_gain(v, c);
    cfg.white_balance = 1;
    solve_init_src(&w, f, &cfg, NULL, &ts.src);
    CHECK(ltc_invert_run(w.inv, UINT32_MAX, NULL, NULL, &err) == LTC_OK);
    e = gain_error(w.inv, &ts, (1u << VIEWS) - 1u, 1);
    CHECK_MSG(e < 0.05, "white balance within %.3f %%", 100.0 * e);
    /* stopped in an outer iteration and resumed: the same bits, the gains with them (a shorter run) */
    cfg.outer_iterations = 2;
    cfg.material_steps = 20;
    solve_free(&w);
    solve_init_src(&w, f, &cfg, NULL, &ts.src);
    CHECK(ltc_invert_run(w.inv, UINT32_MAX, NULL, NULL, &err) == LTC_OK);
    solve_init_src(&r1, f, &cfg, NULL, &ts.src);
    CHECK(ltc_invert_run(r1.inv, UINT32_MAX, stop_after, &stop, &err) == LTC_OK && r1.inv->step == stop);
    n = ltc_invert_state_bytes(r1.inv);
    state = (unsigned char *)malloc(n);
    CHECK(state && ltc_invert_state_save(r1.inv, state, n, &err) == LTC_OK);
    solve_init_src(&r2, f, &cfg, NULL, &ts.src);
    CHECK_MSG(ltc_invert_state_load(r2.inv, state, n, &err) == LTC_OK, "%s", err.message);
    CHECK(ltc_invert_run(r2.inv, UINT32_MAX, NULL, NULL, &err) == LTC_OK);
    same_state(&w, &r2, "resumed with exposures");
    CHECK(memcmp(w.inv->exposure_scale, r2.inv->exposure_scale, 3u * VIEWS * sizeof(float)) == 0);
    free(state);
    solve_free(&w);
    /* the first half's exposures given (relative ones: the solver divides them out), the rest unknown */
    test_config(&cfg);
    cfg.exposure = LTC_INVERT_EXPOSURE_UNKNOWN;
    for (v = 0; v < VIEWS; v++) {
        for (c = 0; c < 3; c++)
            ts.gain[v][c] = test_gain(v, 0);
        ts.exposure[v] = v < VIEWS / 2u ? 3.0f * test_gain(v, 0) : 0.0f;
    }
    solve_init_src(&g, f, &cfg, NULL, &ts.src);
    CHECK(g.plan.exposure_unknowns == VIEWS - VIEWS / 2u);
    CHECK(ltc_invert_run(g.inv, UINT32_MAX, NULL, NULL, &err) == LTC_OK);
    e = gain_error(g.inv, &ts, (1u << VIEWS) - 1u, 0);
    CHECK_MSG(e < 0.01, "half given, half solved: within %.3f %%", 100.0 * e);
    for (v = 0; v < VIEWS / 2u; v++) { /* the given ones are as given, relative to their geometric mean */
        CHECK(ltc_invert_get_exposure(g.inv, v, gg, &err) == LTC_OK);
        CHECK(g.inv->exposure_solved[v] == 0 && gg[0] == gg[1] && gg[1] == gg[2]);
    }
    CHECK_MSG(fabs(gain_error(g.inv, &ts, (1u << (VIEWS / 2u)) - 1u, 0)) < 1e-6, "the given exposures moved");
    solve_free(&s);
    solve_free(&r1);
    solve_free(&r2);
    solve_free(&g);
    ts_free(&ts);
}

LTC_TEST_MAIN({"recovers", test_recovers}, {"robust_input", test_robust_input}, {"job", test_job}, {"gradient", test_gradient}, {"roughness_model", test_roughness_model},
              {"workers", test_workers}, {"resume", test_resume}, {"vertex_domain", test_vertex_domain},
              {"bad_input", test_bad_input}, {"confidence", test_confidence},
              {"priors", test_priors}, {"choice", test_choice},
              {"source_views", test_source_views}, {"budget", test_budget}, {"packing", test_packing},
              {"masks_clip", test_masks_clip}, {"exposure", test_exposure})
