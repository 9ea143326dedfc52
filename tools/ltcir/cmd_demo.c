/* ltcir demo -- the built-in job: the mission end to end on a procedural scene, all of it through the library.
 *
 * The mission (the default): the tiled sphere below under a procedural studio with a hard-edged soft box and a
 * strip light; 24 training photographs (64 x 64, a spiral of cameras 4.2 units away, elevations -40..52 degrees)
 * and 4 novel views, rendered by the double-precision Monte Carlo reference (core/ref: light, GGX and cosine
 * sampling with MIS) under the equirectangular map itself, not by the LTC model; the same 4 views under a
 * sunset map (relighting's ground truth); ltc_invert from the training photographs and the mesh alone (64 x 64
 * textures, a level-3 light, shadows off, 4 x 80 steps); the recovered object rendered (ltc_render_frame) from the novel
 * views under the recovered light and under a 1280-triangle light fitted to the sunset; a table of PSNRs,
 * material errors (ltc_invert_compare_material against the true tiles), times and the inversion's exact arena;
 * the files listed in the README. --quick: 8 training views of 48 x 48 and 3 x 40 steps. --seed: the
 * photographs' Monte Carlo seed and the inversion's draw.
 *
 * --render-only: one forward render of the tiled sphere under a gradation environment light, through the library's
 * renderer.
 *
 * The object: a UV sphere of radius 1 (ltc_mesh_uv_sphere, 64 x 128, 16 128 triangles) whose one material is
 * four tiles in uv (ltc_material_set_tiles: 2 x 2 tiles on 256 x 256 base-colour and metallic-roughness
 * textures): red rough 0.25, green 0.6, gold metallic 0.35, blue 0.45, the roughnesses and metals of
 * tests/data/blender/sphere_tiles. The light: an icosphere of 20 * 4^S triangles (--subdiv S, default 3: 1280)
 * with vertex-sampled affine gradation (ltc_light_icosphere) of a procedural studio sky, or of an
 * equirectangular EXR given with --env. The view: a dataset-style camera (ltc_camera_look_at), 40 degrees at
 * 4.2 units, the size --size square. ltc_render_frame renders it unshadowed (a sphere is convex: with shadows
 * the frame differs only by the 1/255 quantisation of the visibility and costs many times more,
 * docs/render.md) with 4 x 4 coverage rays per pixel, over the light itself (or over the --env map, as the
 * datasets show it), through the threading port.
 *
 * Every part's memory is sized before it is built (mesh, textures and light from their formulas; the scene and
 * the light's locator once the mesh and light exist; the frame: ltc_render_frame_bytes) and each part's arena
 * peak is checked against its size. With the plugins it writes demo.exr (RGBA float, A = coverage) and demo.png
 * (an opaque sRGB preview) to --out; it always prints timing and the arena's peak against the prediction. */
#define _POSIX_C_SOURCE 200809L /* fileno, isatty */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../common/tool.h"
#include "../common/tool_args.h"
#include "../common/tool_outputs.h"
#include "commands.h"
#include "ltcir/ltcir.h"
#include "ltcir/render.h"
#ifdef LTC_CLI_HAVE_RENDER
#  include <unistd.h>
#  include "ltcir/invert.h"
#  include "ltcir/light_fit.h"
#  include "ltcir/metrics.h"
#  include "ref/render_ref.h"
#endif
#ifdef LTC_CLI_HAVE_PLUGINS
#  include "ltcir/plugin_all.h"
#  include "ltcir/plugin_file.h"
#  include "../common/tool_images.h"
#endif

#define PROG "ltcir demo"

/* ---- the scene: object, light, camera ------------------------------------------------------------------- */

#define DEMO_RINGS 64u
#define DEMO_SEGMENTS 128u
#define DEMO_TEXELS 256u /* a tile is 128 x 128 texels: borders blend over half a texel, 0.7 degrees */
#define DEMO_FOV 0.6981317f /* 40 degrees, as the datasets */
#define DEMO_DISTANCE 4.2f

/* The 2 x 2 tiles, row 0 (v < 1/2) the upper hemisphere, column 0 (u < 1/2) longitudes 0..180 degrees. */
static const ltc_material_tile demo_tiles[4] = {
    {{0.05f, 0.6f, 0.1f}, 0.6f, 0.0f},      /* green */
    {{0.8f, 0.05f, 0.05f}, 0.25f, 0.0f},    /* red */
    {{0.05f, 0.1f, 0.7f}, 0.45f, 0.0f},     /* blue */
    {{1.0f, 0.766f, 0.336f}, 0.35f, 1.0f},  /* gold */
};

/* A studio: dim floor, sky gradient, a warm key light and a cool rim light (smooth lobes, world Z up). */
static void studio(void *user, const float d[3], float rgb[3])
{
    static const float key[3] = {-0.55f, -0.55f, 0.63f}, rim[3] = {0.6f, 0.7f, 0.39f};
    float up = d[2] > 0.0f ? d[2] : 0.0f, k = d[0] * key[0] + d[1] * key[1] + d[2] * key[2];
    float r = d[0] * rim[0] + d[1] * rim[1] + d[2] * rim[2];
    (void)user;
    k = k > 0.0f ? powf(k, 24.0f) * 12.0f : 0.0f;
    r = r > 0.0f ? powf(r, 16.0f) * 5.0f : 0.0f;
    rgb[0] = 0.04f + 0.25f * up + 1.00f * k + 0.55f * r;
    rgb[1] = 0.04f + 0.30f * up + 0.85f * k + 0.75f * r;
    rgb[2] = 0.05f + 0.40f * up + 0.65f * k + 1.00f * r;
}

#ifdef LTC_CLI_HAVE_PLUGINS
/* An equirectangular map (docs/conventions.md), bilinear (ltc_equirect_lookup). */
static void envmap(void *user, const float d[3], float rgb[3]) { ltc_equirect_lookup((const ltc_image *)user, d, rgb); }
#endif

/* Each part of the job in its own arena of exactly its predicted size; `name` for the messages. */
typedef struct demo_part {
    const char *name;
    size_t bytes;
    ltc_arena arena;
} demo_part;

/* Carve a part of `bytes` from the job's arena (sized for every part: no failure but an internal error). */
static int part_begin(demo_part *p, const char *name, size_t bytes, ltc_arena *job)
{
    p->name = name;
    p->bytes = bytes;
    if (bytes == SIZE_MAX || ltc_arena_split(job, bytes, &p->arena) != LTC_OK) {
        fprintf(stderr, PROG ": no room for the %s's %zu bytes (internal error)\n", name, bytes);
        return 1;
    }
    return 0;
}

/* The part's peak must be its prediction. */
static int part_check(const demo_part *p)
{
    if (ltc_arena_high_water(&p->arena) != p->bytes) {
        fprintf(stderr, PROG ": the %s's arena peak %zu bytes, predicted %zu (internal error)\n", p->name,
                ltc_arena_high_water(&p->arena), p->bytes);
        return 1;
    }
    return 0;
}

/* The object: the UV sphere with the tiles (mesh and textures in two parts). */
static int object_build(ltc_mesh *mesh, demo_part *mesh_part, demo_part *tex_part, ltc_arena *job)
{
    ltc_error err;
    ltc_error_clear(&err);
    if (part_begin(mesh_part, "mesh", ltc_mesh_uv_sphere_bytes(DEMO_RINGS, DEMO_SEGMENTS, 2), job) ||
        part_begin(tex_part, "textures", ltc_material_tiles_bytes(DEMO_TEXELS), job))
        return 1;
    if (ltc_mesh_uv_sphere(mesh, DEMO_RINGS, DEMO_SEGMENTS, 1.0f, 2, &mesh_part->arena, &err) != LTC_OK ||
        ltc_material_set_tiles(mesh, 0, 0, demo_tiles, 2, 2, DEMO_TEXELS, &tex_part->arena, &err) != LTC_OK) {
        fprintf(stderr, PROG ": the sphere: %s\n", err.message);
        return 1;
    }
    memcpy(mesh->materials[0].name, "tiles", 6);
    return part_check(mesh_part) || part_check(tex_part);
}

/* The camera: looking at the origin from DEMO_DISTANCE along (-0.6, -0.7, 0.35) (from the front left, a little
 * above: the red, green and gold tiles and a strip of blue in view). */
static int demo_camera(ltc_camera *cam, uint32_t size)
{
    static const float dir[3] = {-0.6f, -0.7f, 0.35f}, target[3] = {0.0f, 0.0f, 0.0f};
    float eye[3], l = sqrtf(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    ltc_error err;
    int k;
    for (k = 0; k < 3; k++)
        eye[k] = DEMO_DISTANCE * dir[k] / l;
    ltc_error_clear(&err);
    if (ltc_camera_look_at(cam, size, size, DEMO_FOV, eye, target, &err) != LTC_OK) {
        fprintf(stderr, PROG ": camera: %s\n", err.message);
        return 1;
    }
    return 0;
}

#ifdef LTC_CLI_HAVE_PLUGINS
/* "ltcir demo: PATH: problem" with PATH once: the file layer's messages name the file already */
static void file_error(const char *path, const ltc_error *err, const char *fallback)
{
    const char *msg = err->message[0] ? err->message : fallback;
    if (strncmp(msg, path, strlen(path)) == 0)
        fprintf(stderr, PROG ": %s\n", tool_esc(msg));
    else
        fprintf(stderr, PROG ": %s: %s\n", tool_esc(path), tool_esc(msg));
}

/* --env: an equirectangular map of linear HDR radiance, an EXR, 2:1 (the check the renderer uses too); an input
 * of the command's output set. */
static int load_env(tool_outputs *outs, const ltc_registry *reg, const char *path, tool_arena *ta, ltc_image *map)
{
    ltc_asset env;
    ltc_error err;
    ltc_error_clear(&err);
    if (tool_arena_init(ta, tool_load_bytes(reg, path, NULL)))
        return 1;
    if (tool_outputs_load(outs, reg, path, NULL, &ta->arena, &env, &err) != LTC_OK ||
        (env.kind != LTC_ASSET_IMAGE && ltc_error_set(&err, LTC_ERR_FORMAT, "not an image (%s)", env.format)) ||
        (strcmp(env.format, "exr") != 0 &&
         ltc_error_set(&err, LTC_ERR_FORMAT, "a %s image, not an EXR: an environment map holds linear HDR "
                       "radiance", env.format)) ||
        ltc_equirect_check_radiance(&env.image, &err) != LTC_OK) {
        file_error(path, &err, "not an image");
        return 1;
    }
    *map = env.image;
    return 0;
}
#endif

#ifdef LTC_CLI_HAVE_RENDER
/* ---- the mission end to end: photographs, inversion, novel views, relighting ----------------------------- */

/* The training environment: the studio with a hard-edged soft box (a rectangle in azimuth and elevation) and a
 * strip light, so the light has sharp edges to recover. */
static void studio_boxes(void *user, const float d[3], float rgb[3])
{
    float az = atan2f(d[1], d[0]), el = asinf(d[2] > 1.0f ? 1.0f : d[2] < -1.0f ? -1.0f : d[2]);
    studio(user, d, rgb);
    if (az > 2.0f && az < 2.6f && el > 0.35f && el < 0.75f) { /* the soft box */
        rgb[0] += 6.0f, rgb[1] += 5.6f, rgb[2] += 5.0f;
    }
    if (az > -1.2f && az < 0.2f && el > 0.05f && el < 0.12f) { /* a strip light */
        rgb[0] += 2.0f, rgb[1] += 2.4f, rgb[2] += 3.0f;
    }
}

/* The relighting environment: a sunset, warm horizon, blue zenith, a small sun. */
static void sunset(void *user, const float d[3], float rgb[3])
{
    static const float sun[3] = {0.62f, -0.74f, 0.26f};
    float up = d[2] > 0.0f ? d[2] : 0.0f, s = d[0] * sun[0] + d[1] * sun[1] + d[2] * sun[2];
    float horizon = expf(-8.0f * fabsf(d[2]));
    (void)user;
    rgb[0] = 0.05f + 0.9f * horizon + 0.10f * up;
    rgb[1] = 0.04f + 0.45f * horizon + 0.25f * up;
    rgb[2] = 0.05f + 0.20f * horizon + 0.60f * up;
    if (s > 0.9985f) { /* 3 degrees across */
        rgb[0] += 60.0f, rgb[1] += 45.0f, rgb[2] += 25.0f;
    }
}

/* an equirectangular map of a radiance function, sampled at the pixels' centres */
static int make_map(ltc_radiance_fn fn, uint32_t w, ltc_arena *a, ltc_image *map)
{
    uint32_t r, c;
    ltc_error err;
    if (ltc_image_alloc(map, a, w, w / 2u, 4, &err) != LTC_OK) {
        fprintf(stderr, PROG ": map: %s\n", err.message);
        return 1;
    }
    for (r = 0; r < map->height; r++)
        for (c = 0; c < w; c++) {
            float d[3], *px = map->data + ((size_t)r * w + c) * 4u;
            ltc_equirect_direction(((float)c + 0.5f) / (float)w, 1.0f - ((float)r + 0.5f) / (float)map->height, d);
            fn(NULL, d, px);
            px[3] = 1.0f;
        }
    return 0;
}

/* camera k of n on a spiral around the object, elevations from el0 to el1 (radians), azimuth offset az0 */
static int spiral_camera(ltc_camera *cam, uint32_t size, unsigned k, unsigned n, float el0, float el1, float az0)
{
    static const float target[3] = {0.0f, 0.0f, 0.0f};
    float t = n > 1 ? (float)k / (float)(n - 1) : 0.5f, el = el0 + (el1 - el0) * t, az = az0 + 2.39996323f * (float)k;
    float eye[3];
    ltc_error err;
    eye[0] = DEMO_DISTANCE * cosf(el) * cosf(az);
    eye[1] = DEMO_DISTANCE * cosf(el) * sinf(az);
    eye[2] = DEMO_DISTANCE * sinf(el);
    ltc_error_clear(&err);
    if (ltc_camera_look_at(cam, size, size, DEMO_FOV, eye, target, &err) != LTC_OK) {
        fprintf(stderr, PROG ": camera: %s\n", err.message);
        return 1;
    }
    return 0;
}

#define DEMO_TRAIN_VIEWS 24u
#define DEMO_TEST_VIEWS 4u

typedef struct mission_opts {
    const char *out_dir;
    tool_outputs *outs;       /* out_dir's output set */
    unsigned long threads, seed;
    int quick, quiet;
} mission_opts;

/* render views with LTC under a light (soup + locator) over a map; compare with the photographs: mean PSNR of
 * their object pixels; previews into sheet rows (photo | render | error) from row0 */
static int render_compare(const ltc_scene *scene, const ltc_camera *cams, const ltc_image *photos, unsigned n,
                          const ltc_mapper *mapper, const ltc_light_mesh *soup, const ltc_light_locator *loc,
                          const ltc_image *map, const ltc_port *port, ltc_arena *a, ltc_image *out, tool_sheet *sheet,
                          double *psnr)
{
    ltc_render_config rc;
    ltc_error err;
    ltc_arena fa, ca;
    unsigned k;
    double sum = 0.0;
    ltc_render_config_init(&rc);
    rc.shadows = 0;
    rc.background = map;
    ltc_error_clear(&err);
    if (ltc_arena_split(a, ltc_render_frame_bytes(cams[0].width, cams[0].height, soup->triangle_count,
                                                  ltc_port_workers(port), &rc), &fa) != LTC_OK ||
        ltc_arena_split(a, ltc_image_compare_bytes(cams[0].width, cams[0].height), &ca) != LTC_OK) {
        fprintf(stderr, PROG ": out of memory for the views\n");
        return 1;
    }
    for (k = 0; k < n; k++) {
        ltc_image_metrics m;
        ltc_arena_reset(&fa);
        ltc_arena_reset(&ca);
        if (ltc_render_frame(scene, &cams[k], mapper, ltc_simd_best(), soup, loc, &rc, port, &fa, &out[k], NULL, &err) !=
                LTC_OK ||
            ltc_image_compare(&out[k], &photos[k], 0.99f, &ca, &m, &err) != LTC_OK) {
            fprintf(stderr, PROG ": view %u: %s\n", k, err.message);
            return 1;
        }
        sum += m.psnr;
        tool_sheet_put(sheet, 3u * k, &photos[k]);
        tool_sheet_put(sheet, 3u * k + 1u, &out[k]);
        tool_sheet_put_error(sheet, 3u * k + 2u, &out[k], &photos[k], 0.1f);
    }
    *psnr = sum / (double)n;
    return 0;
}

/* ---- the mission's arena, phase by phase from the *_bytes() functions (a block each: tools/common/tool.h) ---- */

/* the object's two parts (object_build) */
static size_t object_bytes(void)
{
    size_t parts[2];
    parts[0] = ltc_mesh_uv_sphere_bytes(DEMO_RINGS, DEMO_SEGMENTS, 2);
    parts[1] = ltc_material_tiles_bytes(DEMO_TEXELS);
    return tool_parts_bytes(parts, 2);
}

/* the scene, the two maps and their Monte Carlo sources, the reference's frame arena, the photographs */
static size_t photographs_bytes(const ltc_mesh *mesh, uint32_t size, unsigned photos, unsigned workers)
{
    size_t parts[7];
    parts[0] = ltc_scene_bytes(mesh);
    parts[1] = parts[2] = ltc_image_bytes(256, 128, 4);
    parts[3] = parts[4] = ltc__ref_equirect_source_bytes(256, 128);
    parts[5] = ltc__ref_render_frame_bytes(size, size, workers);
    parts[6] = ltc_arena_next(ltc_image_bytes(size, size, 4), 0, 0) * photos;
    return tool_parts_bytes(parts, 7);
}

/* the inversion's light (level 3) and the plan's arena (the inversion's own is known from the plan) */
static size_t plan_bytes(uint32_t size, unsigned workers)
{
    size_t parts[2];
    parts[0] = ltc_light_bytes((uint32_t)ltc_icosphere_vertices(3), (uint32_t)ltc_icosphere_triangles(3));
    parts[1] = ltc_invert_plan_bytes(size, size, (uint32_t)ltc_icosphere_triangles(3), workers);
    return tool_parts_bytes(parts, 2);
}

/* the recovered object (the locators depend on the lights' geometry: reserved once their soups are there): the
 * soup of the recovered light, the relighting light fitted to the sunset and its soup, the recovered light's map
 * and its drawing, the recovered mesh and scene, the renders, render_compare's two arenas twice, result.glb's
 * recovered mesh and the base colour's preview */
static size_t recovered_bytes(const ltc_invert *inv, const ltc_mesh *mesh, const ltc_light *light, uint32_t size,
                              unsigned renders, unsigned workers)
{
    ltc_render_config rc;
    size_t parts[11], tris = light->triangle_count > 1280u ? light->triangle_count : 1280u;
    ltc_render_config_init(&rc);
    rc.shadows = 0;
    parts[0] = ltc_light_mesh_bytes(light->triangle_count);
    parts[1] = ltc_light_from_map_bytes(256, 128, 0, 1280);
    parts[2] = ltc_light_mesh_bytes(1280);
    parts[3] = ltc_image_bytes(256, 128, 4);
    parts[4] = ltc_light_to_equirect_bytes(light->triangle_count, 256, 128, 4);
    parts[5] = ltc_invert_recovered_mesh_bytes(inv, mesh);
    parts[6] = ltc_scene_bytes(mesh); /* the recovered mesh has the input's geometry */
    parts[7] = ltc_arena_next(ltc_image_bytes(size, size, 4), 0, 0) * renders;
    parts[8] = 2u * (ltc_arena_next(ltc_render_frame_bytes(size, size, tris, workers, &rc), 0, 0) +
                     ltc_arena_next(ltc_image_compare_bytes(size, size), 0, 0));
    parts[9] = ltc_invert_recovered_mesh_bytes(inv, mesh);
    parts[10] = ltc_image_bytes(ltc_invert_get_config(inv)->tex_res, ltc_invert_get_config(inv)->tex_res, 3);
    return tool_parts_bytes(parts, 11);
}

static int demo_mission(const mission_opts *o)
{
    const unsigned n_train = o->quick ? 8u : DEMO_TRAIN_VIEWS, n_test = DEMO_TEST_VIEWS;
    const uint32_t size = o->quick ? 48u : 64u, spp = o->quick ? 32u : 64u;
    ltc_registry reg;
    ltc_error err;
    tool_arena ta;
    tool_port tp;
    tool_sheet sheets[4];
    invert_confidence conf;
    invert_confidence_stats cstats;
    invert_light_stats lstats;
    ltc_image cview, classes;
    ltc_mapper mapper;
    ltc_mesh mesh, rec_mesh;
    ltc_scene scene, rec_scene;
    ltc_image map_train, map_relight, base, mr, env_rec;
    ltc_camera cams[DEMO_TRAIN_VIEWS + DEMO_TEST_VIEWS];
    ltc_image photos[DEMO_TRAIN_VIEWS + 2 * DEMO_TEST_VIEWS], renders[2 * DEMO_TEST_VIEWS];
    ltc_invert_view views[DEMO_TRAIN_VIEWS];
    ltc_light light, relight;
    ltc_light_mesh soup, resoup;
    ltc_light_locator loc, reloc;
    ltc_invert_config cfg;
    ltc_invert_plan plan;
    ltc_invert *inv = NULL;
    ltc_invert_material_error me;
    demo_part mesh_part, tex_part;
    ltc__ref_equirect_source es_train, es_relight;
    ltc__ref_frame_options ro;
    ltc_arena scratch;
    double t0 = tool_seconds(), t_photos, t_invert, t_relight, psnr_novel, psnr_relight;
    unsigned k;
    int rc = 1;
    size_t peak;
    memset(&tp, 0, sizeof tp);
    memset(sheets, 0, sizeof sheets);
    memset(&conf, 0, sizeof conf);
    memset(&ta, 0, sizeof ta);
    ltc_error_clear(&err);
    ltc_registry_init(&reg);
    if (ltc_plugins_register_all(&reg, &err) != LTC_OK) {
        fprintf(stderr, PROG ": plugins: %s\n", err.message);
        return 1;
    }
    if (tool_arena_init(&ta, object_bytes()) || tool_port_start(&tp, tool_threads(PROG, o->threads)) ||
        ltc_mapper_init_mlp(&mapper, NULL, &err) != LTC_OK)
        goto out;
    /* the object, the two environments, the cameras */
    if (object_build(&mesh, &mesh_part, &tex_part, &ta.arena) ||
        tool_arena_room(&ta, photographs_bytes(&mesh, size, n_train + 2u * n_test, ltc_port_workers(&tp.port)),
                        &err) != LTC_OK ||
        ltc_scene_build(&scene, &mesh, &ta.arena, &err) != LTC_OK || make_map(studio_boxes, 256, &ta.arena, &map_train) ||
        make_map(sunset, 256, &ta.arena, &map_relight)) {
        fprintf(stderr, PROG ": the scene: %s\n", err.message);
        goto out;
    }
    for (k = 0; k < n_train; k++)
        if (spiral_camera(&cams[k], size, k, n_train, -0.7f, 0.9f, 0.3f))
            goto out;
    for (k = 0; k < n_test; k++)
        if (spiral_camera(&cams[n_train + k], size, k, n_test, -0.1f, 0.8f, 1.5f))
            goto out;
    /* the photographs: the Monte Carlo reference under the maps themselves (not the LTC model) */
    printf("ltcir %s demo: a %u-triangle sphere with 4 material tiles; %u training photographs and %u novel + %u "
           "relit views, %ux%u, Monte Carlo %u rounds per pixel (light, GGX and cosine sampling with MIS) under "
           "the maps themselves\n",
           ltc_version(), mesh.index_count / 3u, n_train, n_test, n_test, size, size, spp);
    ltc__ref_mc_options_default(&ro.mc);
    ro.mc.rounds = spp;
    ro.mc.seed = o->seed;
    ro.supersample = 2;
    ro.shadows = 0;
    ro.background_filter = LTC_EQUIRECT_NEAREST;
    if (ltc__ref_equirect_source_init(&es_train, &map_train, LTC__REF_EQUIRECT_NEAREST, 0.1, &ta.arena, &err) != LTC_OK ||
        ltc__ref_equirect_source_init(&es_relight, &map_relight, LTC__REF_EQUIRECT_NEAREST, 0.1, &ta.arena, &err) != LTC_OK ||
        ltc_arena_split(&ta.arena, ltc__ref_render_frame_bytes(size, size, ltc_port_workers(&tp.port)), &scratch) != LTC_OK) {
        fprintf(stderr, PROG ": the reference: %s\n", err.message);
        goto out;
    }
    for (k = 0; k < n_train + 2u * n_test; k++) {
        int relit = k >= n_train + n_test;
        const ltc_camera *cam = &cams[relit ? k - n_test : k];
        ltc__ref_source src = ltc__ref_equirect_source_view(relit ? &es_relight : &es_train);
        ro.background = relit ? &map_relight : &map_train;
        ltc_arena_reset(&scratch);
        if (ltc_image_alloc(&photos[k], &ta.arena, size, size, 4, &err) != LTC_OK ||
            ltc__ref_render_frame(&scene, cam, &src, NULL, &ro, &tp.port, &scratch, &photos[k], &err) != LTC_OK) {
            fprintf(stderr, PROG ": photograph %u: %s\n", k, err.message);
            goto out;
        }
        if (!o->quiet && isatty(fileno(stderr)))
            fprintf(stderr, "\rphotographs %u/%u", k + 1u, n_train + 2u * n_test);
    }
    if (!o->quiet && isatty(fileno(stderr)))
        fputc('\n', stderr);
    t_photos = tool_seconds() - t0;
    /* the inversion from the training photographs and the mesh alone */
    ltc_invert_config_init(&cfg);
    cfg.tex_res = 64;
    cfg.shadows = 0;
    cfg.outer_iterations = o->quick ? 3u : 4u;
    cfg.material_steps = o->quick ? 40u : 80u;
    cfg.seed = o->seed;
    for (k = 0; k < n_train; k++) {
        views[k].camera = &cams[k];
        views[k].image = &photos[k];
    }
    t0 = tool_seconds();
    {
        ltc_arena ps, ia;
        size_t bytes;
        if (tool_arena_room(&ta, plan_bytes(size, ltc_port_workers(&tp.port)), &err) != LTC_OK ||
            ltc_light_alloc(&light, (uint32_t)ltc_icosphere_vertices(3), (uint32_t)ltc_icosphere_triangles(3),
                            LTC_GRADATION_DEFAULT, &ta.arena, &err) != LTC_OK ||
            ltc_light_set_icosphere(&light, 3, &err) != LTC_OK ||
            ltc_arena_split(&ta.arena, ltc_invert_plan_bytes(size, size, light.triangle_count, ltc_port_workers(&tp.port)),
                            &ps) != LTC_OK ||
            ltc_invert_plan_compute(&plan, &scene, views, n_train, &light, &cfg, &tp.port, &ps, &err) != LTC_OK) {
            fprintf(stderr, PROG ": inversion: %s\n", err.message);
            goto out;
        }
        bytes = ltc_invert_bytes(&plan, &cfg, ltc_port_workers(&tp.port));
        if (tool_arena_room(&ta, bytes, &err) != LTC_OK || ltc_arena_split(&ta.arena, bytes, &ia) != LTC_OK ||
            ltc_invert_init(&inv, &plan, &scene, views, n_train, &light, &mapper, ltc_simd_best(), &cfg, &tp.port, &ia,
                            &err) != LTC_OK ||
            ltc_invert_run(inv, UINT32_MAX, NULL, NULL, &err) != LTC_OK) {
            fprintf(stderr, PROG ": inversion: %s\n", err.message);
            goto out;
        }
        if (ltc_arena_high_water(&ia) != bytes) {
            fprintf(stderr, PROG ": the inversion's arena peak %zu, predicted %zu (internal error)\n",
                    ltc_arena_high_water(&ia), bytes);
            goto out;
        }
        peak = bytes;
    }
    t_invert = tool_seconds() - t0;
    /* the recovered object: novel views under the recovered light, relit views under the new map */
    t0 = tool_seconds();
    if (ltc_invert_compare_material(inv, &mesh, &me, &err) != LTC_OK ||
        tool_arena_room(&ta, recovered_bytes(inv, &mesh, &light, size, 2u * n_test, ltc_port_workers(&tp.port)), &err) !=
            LTC_OK ||
        ltc_light_mesh_alloc(&soup, light.triangle_count, light.model, &ta.arena, &err) != LTC_OK ||
        ltc_light_to_mesh(&light, &soup, soup.triangle_count, &err) != LTC_OK ||
        tool_arena_room(&ta, ltc_light_locator_bytes(soup.triangle_count), &err) != LTC_OK ||
        ltc_light_locator_build(&loc, &soup, &ta.arena, &err) != LTC_OK ||
        ltc_light_from_map(&relight, &map_relight, 0, 1280, LTC_GRADATION_DEFAULT, &tp.port, &ta.arena, NULL, &err) != LTC_OK ||
        ltc_light_mesh_alloc(&resoup, relight.triangle_count, relight.model, &ta.arena, &err) != LTC_OK ||
        ltc_light_to_mesh(&relight, &resoup, resoup.triangle_count, &err) != LTC_OK ||
        tool_arena_room(&ta, ltc_light_locator_bytes(resoup.triangle_count), &err) != LTC_OK ||
        ltc_light_locator_build(&reloc, &resoup, &ta.arena, &err) != LTC_OK ||
        ltc_image_alloc(&env_rec, &ta.arena, 256, 128, 4, &err) != LTC_OK ||
        ltc_light_to_equirect(&light, 4, &tp.port, &ta.arena, &env_rec, &err) != LTC_OK) {
        fprintf(stderr, PROG ": the recovered object: %s\n", err.message);
        goto out;
    }
    if (ltc_invert_recovered_mesh(inv, &mesh, 0u, &ta.arena, &rec_mesh, &err) != LTC_OK) {
        fprintf(stderr, PROG ": the recovered object: %s\n", err.message);
        goto out;
    }
    base = rec_mesh.textures[0]; /* the demo's sphere has uvs: the texture domain */
    mr = rec_mesh.textures[1];
    if (ltc_scene_build(&rec_scene, &rec_mesh, &ta.arena, &err) != LTC_OK) {
        fprintf(stderr, PROG ": the recovered object: %s\n", err.message);
        goto out;
    }
    for (k = 0; k < 2u * n_test; k++)
        if (ltc_image_alloc(&renders[k], &ta.arena, size, size, 4, &err) != LTC_OK)
            goto out;
    if (tool_sheet_init_grid(&sheets[0], 3, 3u * n_test, size, size) ||
        tool_sheet_init_grid(&sheets[1], 3, 3u * n_test, size, size) || tool_sheet_init_grid(&sheets[2], 4, 4, 256, 128) ||
        tool_sheet_init_grid(&sheets[3], n_test, n_test, size, size))
        goto out;
    if (render_compare(&rec_scene, &cams[n_train], &photos[n_train], n_test, &mapper, &soup, &loc, &map_train, &tp.port,
                       &ta.arena, renders, &sheets[0], &psnr_novel) ||
        render_compare(&rec_scene, &cams[n_train], &photos[n_train + n_test], n_test, &mapper, &resoup, &reloc,
                       &map_relight, &tp.port, &ta.arena, renders + n_test, &sheets[1], &psnr_relight))
        goto out;
    /* what the photographs determine: the confidence on the novel views, the light's classes beside the light */
    if (invert_confidence_alloc(inv, &conf) || ltc_image_alloc(&cview, &ta.arena, size, size, 4, &err) != LTC_OK ||
        ltc_image_alloc(&classes, &ta.arena, 256, 128, 4, &err) != LTC_OK || invert_light_class_map(inv, &tp.port, &classes))
        goto out;
    for (k = 0; k < n_test; k++) {
        if (invert_confidence_view(&scene, &cams[n_train + k], inv, &conf, 1u, &tp.port, &cview))
            goto out;
        tool_sheet_put(&sheets[3], k, &cview);
    }
    invert_confidence_summary(inv, &conf, &cstats);
    invert_light_summary(inv, &lstats);
    t_relight = tool_seconds() - t0;
    tool_sheet_put(&sheets[2], 0, &map_train);
    tool_sheet_put(&sheets[2], 1, &env_rec);
    tool_sheet_put(&sheets[2], 2, &classes);
    tool_sheet_put(&sheets[2], 3, &map_relight);
    /* the table */
    printf("\n| | ground truth | recovered |\n| --- | --- | --- |\n");
    printf("| novel views (training light), object PSNR | Monte Carlo photographs | %.2f dB |\n", psnr_novel);
    printf("| relit under the sunset, object PSNR | Monte Carlo photographs | %.2f dB |\n", psnr_relight);
    printf("| base colour within 0.03 (linear) | 4 tiles | %.1f %% of %u texels seen (mean error %.3f) |\n",
           100.0 * me.base_color_within / (me.texels ? me.texels : 1), me.texels, me.base_color_mean);
    printf("| roughness within 0.08 | 0.25 / 0.6 / 0.35 / 0.45 | %.1f %% (mean error %.3f) |\n",
           100.0 * me.roughness_within / (me.texels ? me.texels : 1), me.roughness_mean);
    printf("| metallic within 0.1 | 0 / 0 / 1 / 0 | %.1f %% (mean error %.3f) |\n",
           100.0 * me.metallic_within / (me.texels ? me.texels : 1), me.metallic_mean);
    printf("| training fit | | %.2f dB |\n", ltc_invert_get_progress(inv)->psnr);
    printf("| confidence at least 0.5: base colour / roughness / metallic | | %.1f / %.1f / %.1f %% of the seen texels |\n",
           100.0 * cstats.above_half[0], 100.0 * cstats.above_half[1], 100.0 * cstats.above_half[2]);
    printf("| light vertices observed / through the object / unconstrained | | %u / %u / %u of %u |\n", lstats.count[0],
           lstats.count[1], lstats.count[2], lstats.vertices);
    printf("| time: photographs / inversion / views | | %.1f / %.1f / %.1f s (%u workers) |\n", t_photos, t_invert,
           t_relight, ltc_port_workers(&tp.port));
    printf("| inversion arena (exact) | | %zu bytes |\n\n", peak);
    /* the files, each through the output set */
    {
        char path[4096];
        ltc_asset a;
        ltc_write_options wo;
        memset(&wo, 0, sizeof wo);
        wo.version = LTC_PLUGIN_ABI_VERSION;
        wo.pixel_type = LTC_PIXEL_FLOAT;
        memset(&a, 0, sizeof a);
        a.kind = LTC_ASSET_IMAGE;
        a.image = env_rec;
        ltc_error_clear(&err);
        if (tool_write_frame(o->outs, &reg, "demo", NULL, &renders[n_test]) ||
            tool_outputs_path(o->outs, "result.glb", NULL, path, sizeof path) ||
            invert_write_result_glb(o->out_dir, inv, &mesh, &ta.arena) ||
            tool_outputs_path(o->outs, "env.exr", NULL, path, sizeof path))
            goto out;
        if (ltc_write_file(&reg, "exr", &a, &wo, path, &err) != LTC_OK) {
            fprintf(stderr, PROG ": %s\n", tool_esc(err.message));
            goto out;
        }
        {
            ltc_image prev;
            size_t i;
            a.image = mr;
            if (tool_outputs_path(o->outs, "metallic_roughness.png", NULL, path, sizeof path))
                goto out;
            if (ltc_write_file(&reg, "png", &a, &wo, path, &err) != LTC_OK ||
                ltc_image_alloc(&prev, &ta.arena, base.width, base.height, 3, &err) != LTC_OK) {
                fprintf(stderr, PROG ": %s\n", tool_esc(err.message));
                goto out;
            }
            for (i = 0; i < 3u * (size_t)base.width * base.height; i++)
                prev.data[i] = ltc_linear_to_srgb(base.data[i]);
            prev.encoding = LTC_IMAGE_SRGB;
            a.image = prev;
            if (tool_outputs_path(o->outs, "base_color.png", NULL, path, sizeof path))
                goto out;
            if (ltc_write_file(&reg, "png", &a, &wo, path, &err) != LTC_OK) {
                fprintf(stderr, PROG ": %s\n", tool_esc(err.message));
                goto out;
            }
        }
        if (tool_sheet_write(o->outs, &reg, &sheets[0], "novel_views.png") ||
            tool_sheet_write(o->outs, &reg, &sheets[1], "relit_views.png") ||
            tool_sheet_write(o->outs, &reg, &sheets[2], "environments.png") ||
            tool_sheet_write(o->outs, &reg, &sheets[3], "confidence_views.png"))
            goto out;
        for (k = 0; k < n_test; k++) {
            char name[64];
            snprintf(name, sizeof name, "novel/r_%03u", k);
            if (tool_write_frame(o->outs, &reg, name, NULL, &renders[k]))
                goto out;
            snprintf(name, sizeof name, "relit/r_%03u", k);
            if (tool_write_frame(o->outs, &reg, name, NULL, &renders[n_test + k]))
                goto out;
        }
    }
    printf("wrote demo.exr / demo.png (the first relit view), result.glb, base_color.png, metallic_roughness.png, "
           "env.exr, novel/ and relit/ views, "
           "novel_views.png and relit_views.png (photograph | recovered | error, its scale below), environments.png "
           "(training map | recovered light | its vertices: observed white, through the object amber, unconstrained dark "
           "red | relighting map), confidence_views.png (the novel views' confidence: R base colour, G roughness, B "
           "metallic)\n");
    printf("the files are in %s/\n", o->out_dir);
    printf("demo ok\n");
    rc = 0;
out:
    for (k = 0; k < 4; k++)
        tool_sheet_free(&sheets[k]);
    invert_confidence_free(&conf);
    tool_port_stop(&tp);
    if (ta.block)
        tool_arena_free(&ta);
    return rc;
}
#endif

int cmd_demo(int argc, char **argv)
{
    unsigned long threads = 0, size = 256, subdiv = 3, seed = 1;
    const char *out_dir = "ltcir-demo", *env_path = NULL;
    int quiet = 0, i, rc = 1, render_only = 0, quick = 0, force = 0;
    tool_outputs outs;
    tool_arena inputs, job;
    tool_port tp;
    tool_progress prog;
    ltc_error err;
    ltc_mapper mapper;
    ltc_mesh mesh;
    ltc_scene scene;
    ltc_light_mesh light;
    ltc_light_locator loc;
    ltc_camera cam;
    ltc_render_config cfg;
    ltc_render_info info;
    ltc_image img, map;
    demo_part parts[7]; /* mesh, textures, light, scene, locator, image, frame */
    size_t p, predicted = 0, peak = 0;
    double t0, t_scene, t_light, t_frame;
    ltc_radiance_fn radiance = studio;
    void *radiance_user = NULL;
#ifdef LTC_CLI_HAVE_PLUGINS
    ltc_registry reg;
    tool_arena env_arena;
    memset(&env_arena, 0, sizeof env_arena);
#endif
    tool_opt opts[] = {
        TOOL_UINT("--size", "N", &size, 8, 4096, "image width and height in pixels"),
        TOOL_UINT("--subdiv", "S", &subdiv, 0, 5, "subdivision level of the icosphere light, 20 * 4^S triangles"),
        TOOL_THREADS(&threads),
        TOOL_STRING("--env", "FILE.exr", &env_path, "light from this equirectangular map, not the built-in studio"),
        TOOL_STRING("--out", "DIR", &out_dir, "the folder of the files, created if missing"),
        TOOL_FLAG("--force", &force, "write into an --out folder that holds files ltcir did not write"),
        TOOL_FLAG("--quiet", &quiet, "no progress bar"),
        TOOL_FLAG("--render-only", &render_only, "only the forward render of the sphere (--size, --subdiv, --env)"),
        TOOL_FLAG("--quick", &quick, "the mission with fewer, smaller photographs and steps"),
        TOOL_UINT("--seed", "S", &seed, 0, 4294967295.0, "the photographs' Monte Carlo seed and the inversion's draw"),
    };
    tool_cmd c = TOOL_CMD(PROG,
                          "The mission end to end with no files: Monte Carlo photographs of a sphere with four material "
                          "tiles under a procedural studio, the inversion of its material and light from them, novel "
                          "views and relighting under a sunset; prints a table (PSNRs, material errors, times, memory) "
                          "and writes demo.exr / demo.png, result.glb, the textures, env.exr and contact sheets to "
                          "--out (a folder of ltcir's: see --force). --render-only: one forward render of the sphere (--size, --subdiv, --env) with the "
                          "arena's peak checked against the prediction (the only mode of builds without the plugins "
                          "or double precision). Prints `demo ok` at the end.",
                          opts);
    i = tool_args_parse(&c, argc, argv);
    if (i != TOOL_ARGS_RUN)
        return i;
#ifdef LTC_CLI_HAVE_RENDER
    if (!render_only && (env_path || tool_args_given(&c, "--size") || tool_args_given(&c, "--subdiv")))
        return tool_usage_error(&c, "--env, --size and --subdiv are the forward render's: add --render-only");
    if (render_only && (quick || tool_args_given(&c, "--seed")))
        return tool_usage_error(&c, "--quick and --seed are the mission's, not --render-only's");
#else
    (void)render_only;
    if (quick || tool_args_given(&c, "--seed"))
        return tool_usage_error(&c, "--quick and --seed are the mission's, not --render-only's");
#endif
#if !defined(LTC_CLI_HAVE_PLUGINS)
    if (env_path) {
        fprintf(stderr, PROG ": --env needs the plugins (this build has LTC_BUILD_PLUGINS=OFF)\n");
        return 2;
    }
#endif
    tool_outputs_init(&outs, PROG, force);
#ifdef LTC_CLI_HAVE_PLUGINS
    if (tool_outputs_folder(&outs, out_dir)) { /* before any work */
        tool_outputs_free(&outs);
        return 1;
    }
#endif
#ifdef LTC_CLI_HAVE_RENDER
    if (!render_only) {
        mission_opts mo;
        mo.out_dir = outs.dir;
        mo.outs = &outs;
        mo.threads = threads;
        mo.seed = seed;
        mo.quick = quick;
        mo.quiet = quiet;
        rc = demo_mission(&mo);
        tool_outputs_free(&outs);
        return rc;
    }
#endif
    memset(&map, 0, sizeof map);
    memset(&inputs, 0, sizeof inputs);
    memset(&job, 0, sizeof job);
    memset(&tp, 0, sizeof tp);
    ltc_error_clear(&err);
#ifdef LTC_CLI_HAVE_PLUGINS
    ltc_registry_init(&reg); /* one registry for the --env image and the outputs */
    if (ltc_plugins_register_all(&reg, &err) != LTC_OK) {
        fprintf(stderr, PROG ": plugins: %s\n", err.message);
        tool_outputs_free(&outs);
        return 1;
    }
    if (env_path) {
        if (load_env(&outs, &reg, env_path, &env_arena, &map))
            goto out;
        radiance = envmap;
        radiance_user = &map;
    }
#endif
    if (ltc_mapper_init_mlp(&mapper, NULL, &err) != LTC_OK) {
        fprintf(stderr, PROG ": mapper: %s\n", err.message);
        goto out;
    }
    if (tool_port_start(&tp, tool_threads(PROG, threads)) || demo_camera(&cam, (uint32_t)size))
        goto out;
    ltc_render_config_init(&cfg);
    cfg.shadows = 0; /* convex: see the header comment */
    cfg.background = env_path ? &map : NULL;
    /* the inputs whose sizes are formulas: mesh, textures, light */
    t0 = tool_seconds();
    {
        size_t light_bytes = ltc_light_mesh_bytes(ltc_icosphere_triangles((unsigned)subdiv)), off = 0;
        off = ltc_arena_next(off, ltc_mesh_uv_sphere_bytes(DEMO_RINGS, DEMO_SEGMENTS, 2), LTC_ARENA_BASE_ALIGN);
        off = ltc_arena_next(off, ltc_material_tiles_bytes(DEMO_TEXELS), LTC_ARENA_BASE_ALIGN);
        off = ltc_arena_next(off, light_bytes, LTC_ARENA_BASE_ALIGN);
        if (tool_arena_init(&inputs, off + LTC_ARENA_BASE_ALIGN) || object_build(&mesh, &parts[0], &parts[1], &inputs.arena))
            goto out;
        t_scene = tool_seconds();
        if (part_begin(&parts[2], "light", light_bytes, &inputs.arena))
            goto out;
        if (ltc_light_icosphere(&light, (unsigned)subdiv, LTC_GRADATION_AFFINE, radiance, radiance_user,
                                &parts[2].arena, &err) != LTC_OK) {
            fprintf(stderr, PROG ": light: %s\n", err.message);
            goto out;
        }
        t_light = tool_seconds() - t_scene;
        t_scene -= t0;
    }
    /* then those that depend on them: the scene (the mesh's triangles), the locator (the light's geometry), and
     * the output image and the frame */
    {
        size_t off = 0, sizes[4];
        sizes[0] = ltc_scene_bytes(&mesh);
        sizes[1] = env_path ? 0 : ltc_light_locator_bytes(light.triangle_count); /* the map is the background with --env */
        sizes[2] = ltc_image_bytes((uint32_t)size, (uint32_t)size, 4);
        sizes[3] = ltc_render_frame_bytes((uint32_t)size, (uint32_t)size, light.triangle_count,
                                          ltc_port_workers(&tp.port), &cfg);
        for (i = 0; i < 4; i++)
            off = ltc_arena_next(off, sizes[i], LTC_ARENA_BASE_ALIGN);
        if (tool_arena_init(&job, off + LTC_ARENA_BASE_ALIGN) || part_begin(&parts[3], "scene", sizes[0], &job.arena) ||
            part_begin(&parts[4], "locator", sizes[1], &job.arena) ||
            part_begin(&parts[5], "image", sizes[2], &job.arena) || part_begin(&parts[6], "frame", sizes[3], &job.arena))
            goto out;
    }
    {
        double t1 = tool_seconds();
        if (ltc_scene_build(&scene, &mesh, &parts[3].arena, &err) != LTC_OK) {
            fprintf(stderr, PROG ": scene: %s\n", err.message);
            goto out;
        }
        t_scene += tool_seconds() - t1;
        t1 = tool_seconds();
        if (!env_path && ltc_light_locator_build(&loc, &light, &parts[4].arena, &err) != LTC_OK) {
            fprintf(stderr, PROG ": light locator: %s\n", err.message);
            goto out;
        }
        t_light += tool_seconds() - t1;
    }
    if (ltc_image_alloc(&img, &parts[5].arena, (uint32_t)size, (uint32_t)size, 4, &err) != LTC_OK) {
        fprintf(stderr, PROG ": image: %s\n", err.message);
        goto out;
    }
    tool_progress_begin(&prog, "rendering", 1, quiet);
    t_frame = tool_seconds();
    if (ltc_render_frame(&scene, &cam, &mapper, ltc_simd_best(), &light, env_path ? NULL : &loc, &cfg, &tp.port,
                         &parts[6].arena, &img, &info, &err) != LTC_OK) {
        tool_progress_end(&prog);
        fprintf(stderr, PROG ": render: %s\n", err.message);
        goto out;
    }
    t_frame = tool_seconds() - t_frame;
    tool_progress_update(&prog, 1);
    tool_progress_end(&prog);
    for (p = 0; p < 7; p++) {
        if (part_check(&parts[p]))
            goto out;
        predicted += parts[p].bytes;
        peak += ltc_arena_high_water(&parts[p].arena);
    }
    printf("ltcir %s demo: %lux%lu pixels, %u on the sphere (%u fully covered), %u-triangle UV sphere, %zu gradation "
           "light triangles, %u workers, SIMD %s\n",
           ltc_version(), size, size, (unsigned)info.points, (unsigned)info.full_pixels, mesh.index_count / 3u,
           light.triangle_count, ltc_port_workers(&tp.port), ltc_simd_name(ltc_simd_best()));
    printf("scene_seconds %.4g\n", t_scene);
    printf("light_seconds %.4g\n", t_light);
    printf("frame_seconds %.4g\n", t_frame);
    printf("points_per_second %.4g\n", (double)info.points / t_frame);
    /* two integrals per point and triangle: the diffuse and the specular lobe */
    printf("point_triangle_integrals_per_second %.4g\n",
           (double)info.points * (double)light.triangle_count * 2.0 / t_frame);
    printf("total_seconds %.4g\n", tool_seconds() - t0);
    printf("arena_frame_peak_bytes %zu\n", ltc_arena_high_water(&parts[6].arena));
    printf("arena_frame_predicted_bytes %zu\n", parts[6].bytes); /* ltc_render_frame_bytes (equal: checked) */
    printf("arena_peak_bytes %zu\n", peak);             /* the whole job: every part's peak */
    printf("arena_predicted_bytes %zu\n", predicted);
#ifdef LTC_CLI_HAVE_PLUGINS
    if (tool_write_frame(&outs, &reg, "demo", NULL, &img))
        goto out;
    printf("wrote %s/demo.exr\nwrote %s/demo.png\n", outs.dir, outs.dir);
#else
    printf("images not written to %s: built without the plugins\n", out_dir);
#endif
    printf("demo ok\n");
    rc = 0;
out:
    tool_port_stop(&tp);
    if (job.block)
        tool_arena_free(&job);
    if (inputs.block)
        tool_arena_free(&inputs);
#ifdef LTC_CLI_HAVE_PLUGINS
    if (env_arena.block)
        tool_arena_free(&env_arena);
#endif
    tool_outputs_free(&outs);
    return rc;
}
