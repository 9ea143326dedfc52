/* tests/render/test_render.c -- frames of a procedural sphere (ltc_mesh_uv_sphere): exact memory, compositing over
 * the background, bitwise the same for any worker count, shadows on a convex object change nothing but
 * quantisation, the tiled material the demo shows, bad input. */
#include <stdint.h>
#include <stdlib.h>

#include "ltcir/port_serial.h"
#include "ltcir/render.h"
#ifdef LTC_TEST_HAVE_PTHREAD
#  include "ltcir/port_pthread.h"
#endif
#include "ltc_test.h"

#define SIZE 48u
#define MEM ((size_t)16 << 20)
static unsigned char *mem_raw;

static unsigned char *mem_at(size_t offset)
{
    uintptr_t p;
    if (!mem_raw && !(mem_raw = (unsigned char *)malloc(MEM + 64)))
        exit(2);
    p = (uintptr_t)mem_raw;
    return (unsigned char *)((p + 63u) & ~(uintptr_t)63u) + offset;
}

static void sky(void *user, const float d[3], float rgb[3])
{
    float up = d[2] > 0.0f ? d[2] : 0.0f, s = 0.6f * d[0] + 0.8f * d[2];
    (void)user;
    rgb[0] = 0.2f + up + (s > 0.85f ? 4.0f : 0.0f);
    rgb[1] = 0.25f + 0.8f * up + (s > 0.85f ? 3.0f : 0.0f);
    rgb[2] = 0.3f + 0.5f * up;
}

/* a UV sphere of radius 1 at the origin (ltc_mesh_uv_sphere) with one plain material */
static void make_sphere(ltc_mesh *m, ltc_arena *a, uint32_t rings, uint32_t segments)
{
    ltc_error err;
    CHECK_MSG(ltc_mesh_uv_sphere(m, rings, segments, 1.0f, 0, a, &err) == LTC_OK, "%s", err.message);
    m->materials[0].base_color[0] = 0.8f, m->materials[0].base_color[1] = 0.5f, m->materials[0].base_color[2] = 0.3f;
    m->materials[0].roughness = 0.4f, m->materials[0].metallic = 0.3f;
    CHECK_MSG(ltc_mesh_validate(m, &err) == LTC_OK, "%s", err.message);
}

/* a camera 4 units away along (1, -1, 0.6), looking at the origin, 40 degrees */
static void make_camera(ltc_camera *cam)
{
    float f[3] = {1.0f, -1.0f, 0.6f}, eye[3], at[3] = {0, 0, 0}, l;
    int k;
    ltc_error err;
    l = sqrtf(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (k = 0; k < 3; k++)
        eye[k] = 4.0f * f[k] / l;
    CHECK_MSG(ltc_camera_look_at(cam, SIZE, SIZE, 0.6981317f, eye, at, &err) == LTC_OK, "%s", err.message);
    CHECK_MSG(ltc_camera_validate(cam, &err) == LTC_OK, "%s", err.message);
}

typedef struct fixture {
    ltc_arena a;
    ltc_mesh mesh;
    ltc_scene scene;
    ltc_light_mesh light;
    ltc_light_locator loc;
    ltc_mapper mapper;
    ltc_camera cam;
    ltc_image out;
} fixture;

static void setup(fixture *f)
{
    ltc_error err;
    ltc_arena_init(&f->a, mem_at(0), MEM / 2);
    make_sphere(&f->mesh, &f->a, 24, 48);
    CHECK_MSG(ltc_scene_build(&f->scene, &f->mesh, &f->a, &err) == LTC_OK, "%s", err.message);
    CHECK(ltc_light_icosphere(&f->light, 2, LTC_GRADATION_AFFINE, sky, NULL, &f->a, &err) == LTC_OK);
    CHECK(ltc_light_locator_build(&f->loc, &f->light, &f->a, &err) == LTC_OK);
    CHECK(ltc_mapper_init_mlp(&f->mapper, NULL, &err) == LTC_OK);
    make_camera(&f->cam);
    CHECK(ltc_image_alloc(&f->out, &f->a, SIZE, SIZE, 4, &err) == LTC_OK);
}

static ltc_status render(fixture *f, const ltc_render_config *cfg, const ltc_port *port, ltc_arena *scratch,
                         ltc_image *out, ltc_error *err)
{
    return ltc_render_frame(&f->scene, &f->cam, &f->mapper, LTC_SIMD_SCALAR, &f->light, &f->loc, cfg, port, scratch,
                            out, NULL, err);
}

/* the frame runs in exactly ltc_render_frame_bytes and fails cleanly with one byte less */
static void t_exact_size(void)
{
    static fixture f;
    ltc_render_config cfg;
    int shadows;
    setup(&f);
    ltc_render_config_init(&cfg);
    for (shadows = 0; shadows < 2; shadows++) {
        size_t need;
        ltc_arena s;
        ltc_error err;
        cfg.shadows = (unsigned)shadows;
        need = ltc_render_frame_bytes(SIZE, SIZE, f.light.triangle_count, 1, &cfg);
        ltc_arena_init(&s, mem_at(MEM / 2), need);
        CHECK_MSG(render(&f, &cfg, NULL, &s, &f.out, &err) == LTC_OK, "%s", err.message);
        CHECK(ltc_arena_high_water(&s) == need && ltc_arena_used(&s) == 0);
        ltc_arena_init(&s, mem_at(MEM / 2), need - 1);
        CHECK(render(&f, &cfg, NULL, &s, &f.out, &err) == LTC_ERR_NOMEM && ltc_arena_used(&s) == 0);
    }
}

/* background pixels are the light along the ray, A is the coverage, the middle is the sphere */
static void t_composite(void)
{
    static fixture f;
    static float bg_px[SIZE * SIZE * 4];
    ltc_image bg = {SIZE, SIZE, 4, LTC_IMAGE_LINEAR, bg_px};
    ltc_render_config cfg;
    ltc_arena s;
    ltc_error err;
    size_t p, empty = 0, full = 0, partial = 0;
    setup(&f);
    ltc_render_config_init(&cfg);
    ltc_arena_init(&s, mem_at(MEM / 2), MEM / 2);
    CHECK_MSG(render(&f, &cfg, NULL, &s, &f.out, &err) == LTC_OK, "%s", err.message);
    CHECK(ltc_render_background(&f.cam, NULL, LTC_EQUIRECT_NEAREST, &f.loc, &bg, &err) == LTC_OK);
    for (p = 0; p < SIZE * SIZE; p++) {
        const float *px = f.out.data + 4 * p, *b = bg_px + 4 * p;
        CHECK(px[3] >= 0.0f && px[3] <= 1.0f);
        if (px[3] == 0.0f) {
            empty++;
            CHECK(px[0] == b[0] && px[1] == b[1] && px[2] == b[2]);
        } else if (px[3] == 1.0f) {
            full++;
        } else {
            partial++;
        }
    }
    /* the sphere (radius 1 at distance 4, 40 degrees) covers about pi (1/4 / tan 20deg)^2 / 4 ~ 37% of the frame */
    CHECK_MSG(full > SIZE * SIZE / 4 && full < SIZE * SIZE / 2, "full %zu", full);
    CHECK(partial > 20 && empty > SIZE * SIZE / 3);
    {
        const float *mid = f.out.data + 4 * (SIZE / 2 * SIZE + SIZE / 2);
        CHECK(mid[3] == 1.0f && mid[0] > 0.0f && mid[0] < 10.0f);
    }
}

/* bitwise the same frame for the serial port and 1, 2, 8 pthread workers, shadows on */
static void t_workers(void)
{
    static fixture f;
    static float ref_px[SIZE * SIZE * 4];
    ltc_render_config cfg;
    ltc_arena s;
    ltc_error err;
    ltc_port serial;
    setup(&f);
    ltc_render_config_init(&cfg);
    ltc_port_serial(&serial);
    ltc_arena_init(&s, mem_at(MEM / 2), MEM / 2);
    CHECK_MSG(render(&f, &cfg, &serial, &s, &f.out, &err) == LTC_OK, "%s", err.message);
    memcpy(ref_px, f.out.data, sizeof ref_px);
#ifdef LTC_TEST_HAVE_PTHREAD
    {
        static const unsigned counts[] = {1, 2, 8};
        int i;
        for (i = 0; i < 3; i++) {
            ltc_pthread_pool *pool = NULL;
            void *pm = malloc(ltc_pthread_pool_bytes(counts[i]));
            ltc_port port;
            if (!pm || ltc_pthread_pool_start(&pool, counts[i], pm, ltc_pthread_pool_bytes(counts[i]), &err) != LTC_OK) {
                CHECK_MSG(0, "no pthread pool of %u workers", counts[i]);
                free(pm);
                return;
            }
            ltc_pthread_pool_port(pool, &port);
            ltc_arena_init(&s, mem_at(MEM / 2), MEM / 2);
            CHECK_MSG(render(&f, &cfg, &port, &s, &f.out, &err) == LTC_OK, "%s", err.message);
            CHECK_MSG(memcmp(ref_px, f.out.data, sizeof ref_px) == 0, "%u workers differ", counts[i]);
            ltc_pthread_pool_stop(pool);
            free(pm);
        }
    }
#endif
}

/* a convex object does not shadow itself: with shadows the frame is the unshadowed one up to the 1/255
 * quantisation of the visibility of light triangles cut by a point's horizon */
static void t_convex_shadows(void)
{
    static fixture f;
    static float off_px[SIZE * SIZE * 4];
    ltc_render_config cfg;
    ltc_arena s;
    ltc_error err;
    size_t p;
    double worst = 0;
    setup(&f);
    ltc_render_config_init(&cfg);
    ltc_arena_init(&s, mem_at(MEM / 2), MEM / 2);
    cfg.shadows = 0;
    CHECK(render(&f, &cfg, NULL, &s, &f.out, &err) == LTC_OK);
    memcpy(off_px, f.out.data, sizeof off_px);
    cfg.shadows = 1;
    CHECK_MSG(render(&f, &cfg, NULL, &s, &f.out, &err) == LTC_OK, "%s", err.message);
    for (p = 0; p < SIZE * SIZE; p++) {
        int k;
        if (f.out.data[4 * p + 3] < 1.0f)
            continue;
        for (k = 0; k < 3; k++) {
            double d = fabs(f.out.data[4 * p + k] - off_px[4 * p + k]) / (off_px[4 * p + k] + 1e-3);
            worst = d > worst ? d : worst;
        }
    }
    CHECK_MSG(worst < 0.02, "shadows on a convex sphere changed a pixel by %.3g", worst);
}

/* the tiled material of ltc_material_set_tiles on ltc_mesh_uv_sphere (what ltcir demo renders): every G-buffer
 * point more than 1.5 texels from a tile border has exactly its tile's base colour, roughness and metallic, and
 * each of the 2 x 2 tiles is seen */
static void t_tiled_sphere(void)
{
    static const ltc_material_tile tiles[4] = {{{0.05f, 0.6f, 0.1f}, 0.6f, 0.0f}, {{0.8f, 0.05f, 0.05f}, 0.25f, 0.0f},
                                               {{0.05f, 0.1f, 0.7f}, 0.45f, 0.0f}, {{1.0f, 0.766f, 0.336f}, 0.35f, 1.0f}};
    static const float eye[3] = {-3.8f, -0.4f, 0.3f}, at[3] = {0, 0, 0}; /* facing the u = 0.5 border */
    const uint32_t texels = 64;
    const float margin = 1.5f / 64.0f;
    ltc_arena a;
    ltc_mesh m;
    ltc_scene sc;
    ltc_camera cam;
    ltc_gbuffer gb;
    ltc_error err;
    uint32_t p, seen[4] = {0, 0, 0, 0}, checked = 0;
    ltc_arena_init(&a, mem_at(0), MEM);
    CHECK_MSG(ltc_mesh_uv_sphere(&m, 32, 64, 1.0f, 2, &a, &err) == LTC_OK, "%s", err.message);
    CHECK_MSG(ltc_material_set_tiles(&m, 0, 0, tiles, 2, 2, texels, &a, &err) == LTC_OK, "%s", err.message);
    CHECK_MSG(ltc_scene_build(&sc, &m, &a, &err) == LTC_OK, "%s", err.message);
    CHECK(ltc_camera_look_at(&cam, SIZE, SIZE, 0.6981317f, eye, at, &err) == LTC_OK);
    CHECK_MSG(ltc_gbuffer_render(&gb, &sc, &cam, 1, NULL, &a, &err) == LTC_OK, "%s", err.message);
    for (p = 0; p < gb.point_count; p++) {
        float u = gb.uv[0][p], v = gb.uv[1][p];
        uint32_t k = (u < 0.5f ? 0u : 1u) + (v < 0.5f ? 0u : 2u);
        const ltc_material_tile *t = &tiles[k];
        if (u < margin || u > 1.0f - margin || fabsf(u - 0.5f) < margin || fabsf(v - 0.5f) < margin)
            continue;
        seen[k]++;
        checked++;
        CHECK_MSG(gb.base_color[0][p] == t->base_color[0] && gb.base_color[1][p] == t->base_color[1] &&
                      gb.base_color[2][p] == t->base_color[2] && gb.roughness[p] == t->roughness &&
                      gb.metallic[p] == t->metallic,
                  "point %u at uv (%g, %g): tile %u expected", (unsigned)p, (double)u, (double)v, (unsigned)k);
    }
    CHECK_MSG(checked > gb.point_count / 2, "%u of %u points checked", (unsigned)checked, (unsigned)gb.point_count);
    for (p = 0; p < 4; p++)
        CHECK_MSG(seen[p] > gb.point_count / 20, "tile %u: %u points", (unsigned)p, (unsigned)seen[p]);
}

/* the per-vertex material reaches the frame: a sphere whose material factors are 1 and whose every vertex holds
 * colour (0.8, 0.5, 0.3) and roughness / metallic (0.4, 0.3) renders as the fixture's sphere of those factors
 * (to float rounding of the interpolation); without the vertex values it renders white and rough */
static void t_vertex_material(void)
{
    static fixture f;
    static float want_px[SIZE * SIZE * 4];
    ltc_render_config cfg;
    ltc_arena s;
    ltc_error err;
    ltc_mesh vm;
    ltc_scene plain_scene, vm_scene;
    size_t p;
    uint32_t v;
    double worst = 0.0, white_diff = 0.0, sum = 0.0;
    setup(&f);
    ltc_render_config_init(&cfg);
    ltc_arena_init(&s, mem_at(MEM / 2), MEM / 2);
    CHECK_MSG(render(&f, &cfg, NULL, &s, &f.out, &err) == LTC_OK, "%s", err.message);
    memcpy(want_px, f.out.data, sizeof want_px);
    CHECK_MSG(ltc_mesh_uv_sphere(&vm, 24, 48, 1.0f, 0, &f.a, &err) == LTC_OK, "%s", err.message);
    CHECK_MSG(ltc_scene_build(&plain_scene, &vm, &f.a, &err) == LTC_OK, "%s", err.message);
    f.scene = plain_scene; /* factors 1, no vertex material: white */
    CHECK_MSG(render(&f, &cfg, NULL, &s, &f.out, &err) == LTC_OK, "%s", err.message);
    for (p = 0; p < SIZE * SIZE; p++)
        if (f.out.data[4 * p + 3] == 1.0f) {
            white_diff += fabs(f.out.data[4 * p] - want_px[4 * p]) + fabs(f.out.data[4 * p + 2] - want_px[4 * p + 2]);
            sum += want_px[4 * p] + want_px[4 * p + 2];
        }
    CHECK_MSG(white_diff > 0.2 * sum, "white sphere differs by %.3g of %.3g", white_diff, sum);
    CHECK_MSG(ltc_mesh_add_vertex_material(&vm, &f.a, &err) == LTC_OK, "%s", err.message);
    for (v = 0; v < vm.vertex_count; v++) {
        vm.colors[4 * v] = 0.8f, vm.colors[4 * v + 1] = 0.5f, vm.colors[4 * v + 2] = 0.3f, vm.colors[4 * v + 3] = 0.0f;
        vm.roughness_metallic[2 * v] = 0.4f, vm.roughness_metallic[2 * v + 1] = 0.3f;
    }
    CHECK_MSG(ltc_scene_build(&vm_scene, &vm, &f.a, &err) == LTC_OK, "%s", err.message);
    f.scene = vm_scene;
    CHECK_MSG(render(&f, &cfg, NULL, &s, &f.out, &err) == LTC_OK, "%s", err.message);
    for (p = 0; p < SIZE * SIZE * 4; p++) {
        double d = fabs(f.out.data[p] - want_px[p]) / (fabs(want_px[p]) + 1e-3);
        worst = d > worst ? d : worst;
    }
    CHECK_MSG(worst < 1e-4, "vertex material vs factors: a pixel differs by %.3g", worst);
}

static void t_bad_input(void)
{
    static fixture f;
    ltc_render_config cfg;
    ltc_arena s;
    ltc_error err;
    ltc_image small;
    setup(&f);
    ltc_render_config_init(&cfg);
    ltc_arena_init(&s, mem_at(MEM / 2), MEM / 2);
    small = f.out;
    small.width = SIZE - 1;
    CHECK(render(&f, &cfg, NULL, &s, &small, &err) == LTC_ERR_INVALID_ARG && strstr(err.message, "RGBA") != NULL);
    cfg.supersample = 0;
    CHECK(render(&f, &cfg, NULL, &s, &f.out, &err) == LTC_ERR_INVALID_ARG);
    cfg.supersample = 4;
    cfg.shadow_rays = 65;
    CHECK(render(&f, &cfg, NULL, &s, &f.out, &err) == LTC_ERR_INVALID_ARG);
    cfg.shadow_rays = 4;
    CHECK(ltc_render_frame(&f.scene, &f.cam, &f.mapper, LTC_SIMD_SCALAR, &f.light, NULL, &cfg, NULL, &s, &f.out, NULL,
                           &err) == LTC_ERR_INVALID_ARG);
    f.cam.c2w[0] = NAN;
    CHECK(render(&f, &cfg, NULL, &s, &f.out, &err) != LTC_OK);
    CHECK(ltc_arena_used(&s) == 0);
}

LTC_TEST_MAIN({"exact_size", t_exact_size}, {"composite", t_composite}, {"workers", t_workers},
              {"convex_shadows", t_convex_shadows}, {"tiled_sphere", t_tiled_sphere},
              {"vertex_material", t_vertex_material}, {"bad_input", t_bad_input})
