/* ltcir demo -- the built-in job: a tiled glTF sphere rendered under a gradation environment light, all of it
 * through the library's renderer.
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
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../common/tool.h"
#include "../common/tool_args.h"
#include "commands.h"
#include "ltcir/ltcir.h"
#include "ltcir/render.h"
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
        fprintf(stderr, PROG ": %s\n", msg);
    else
        fprintf(stderr, PROG ": %s: %s\n", path, msg);
}

/* --env: an equirectangular map of linear HDR radiance, an EXR, 2:1 (the check the renderer uses too). */
static int load_env(const ltc_registry *reg, const char *path, tool_arena *ta, ltc_image *map)
{
    ltc_asset env;
    ltc_error err;
    ltc_error_clear(&err);
    if (tool_arena_init(ta, (size_t)256 << 20))
        return 1;
    if (ltc_load_file(reg, path, NULL, &ta->arena, &env, &err) != LTC_OK ||
        (env.kind != LTC_ASSET_IMAGE && ltc_error_set(&err, LTC_ERR_FORMAT, "not an image (%s)", env.format)) ||
        (strcmp(env.format, "exr") != 0 &&
         ltc_error_set(&err, LTC_ERR_FORMAT, "a %s image, not an EXR: an environment map holds linear HDR "
                       "radiance", env.format)) ||
        ltc_equirect_check(&env.image, &err) != LTC_OK) {
        file_error(path, &err, "not an image");
        return 1;
    }
    *map = env.image;
    return 0;
}
#endif

int cmd_demo(int argc, char **argv)
{
    unsigned long threads = 0, size = 256, subdiv = 3;
    const char *out_dir = ".", *env_path = NULL;
    int quiet = 0, i, rc = 1;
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
        TOOL_STRING("--out", "DIR", &out_dir, "write demo.exr and demo.png to this folder, created if missing"),
        TOOL_FLAG("--quiet", &quiet, "no progress bar"),
    };
    tool_cmd c = TOOL_CMD(PROG,
                          "Renders a unit sphere with four materials in its UV tiles (a 16 128-triangle mesh with "
                          "glTF textures) under an icosphere gradation light sampled from a procedural studio sky (or "
                          "from --env, which then shows behind it), with the library's renderer through the "
                          "threading port; writes demo.exr (RGBA float, A = coverage) and demo.png (sRGB preview) "
                          "to --out and prints timing and the arena's peak, which must equal the prediction. Prints "
                          "`demo ok` at the end.",
                          opts);
    i = tool_args_parse(&c, argc, argv);
    if (i != TOOL_ARGS_RUN)
        return i;
#ifdef LTC_CLI_HAVE_PLUGINS
    if (tool_out_dir(PROG, out_dir)) /* before any work */
        return 1;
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
        return 1;
    }
#endif
    if (env_path) {
#ifdef LTC_CLI_HAVE_PLUGINS
        if (load_env(&reg, env_path, &env_arena, &map))
            goto out;
        radiance = envmap;
        radiance_user = &map;
#else
        fprintf(stderr, PROG ": --env needs the plugins (this build has LTC_BUILD_PLUGINS=OFF)\n");
        return 2;
#endif
    }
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
        sizes[1] = env_path ? 0 : ltc_light_locator_bytes(&light); /* the map is the background with --env */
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
    if (tool_write_frame(PROG, &reg, out_dir, "demo", &img))
        goto out;
    printf("wrote %s/demo.exr\nwrote %s/demo.png\n", out_dir, out_dir);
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
    return rc;
}
