/* ltcir demo -- the built-in job: a tiled glTF sphere shaded under a gradation environment light.
 *
 * A unit sphere with four materials in its UV tiles (red rough 0.25, green 0.6, gold metallic 0.35, blue
 * 0.45, as in tests/data/blender/sphere_tiles), seen from the front by an orthographic camera, is shaded
 * in closed form (ltcir/shade.h) under a 1280-triangle icosphere light fitted to a procedural studio sky
 * (or to an equirectangular EXR given with --env), through the threading port. Pixels outside the sphere
 * show the light mesh's own radiance. With the plugins it writes demo.exr (RGBA float, A = coverage) and
 * demo.png (an opaque sRGB preview, clamped to [0, 1]) to --out; it always prints timing and the arena's peak against the prediction
 * (they must be equal). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../common/tool.h"
#include "../common/tool_args.h"
#include "commands.h"
#include "ltcir/ltcir.h"
#include "ltcir/shade.h"
#ifdef LTC_CLI_HAVE_PLUGINS
#  include "ltcir/plugin_all.h"
#  include "ltcir/plugin_file.h"
#endif

#define DEMO_PI 3.14159265358979323846f

/* ---- lighting ------------------------------------------------------------------------------------- */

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

/* ---- the scene ------------------------------------------------------------------------------------ */

/* The sphere_tiles palette by UV tile: u = longitude / 2pi, v = latitude; tiles 2 x 2. */
static void tile_material(const float p[3], float base[3], float *rough, float *metal)
{
    static const float pal[4][5] = {{0.8f, 0.05f, 0.05f, 0.25f, 0.0f},
                                    {0.05f, 0.6f, 0.1f, 0.6f, 0.0f},
                                    {1.0f, 0.766f, 0.336f, 0.35f, 1.0f},
                                    {0.05f, 0.1f, 0.7f, 0.45f, 0.0f}};
    float u = 0.5f + atan2f(p[1], p[0]) / (2.0f * DEMO_PI);
    int t = (u < 0.5f ? 0 : 1) + (p[2] < 0.0f ? 2 : 0);
    base[0] = pal[t][0], base[1] = pal[t][1], base[2] = pal[t][2];
    *rough = pal[t][3];
    *metal = pal[t][4];
}

#ifdef LTC_CLI_HAVE_PLUGINS
/* "ltcir demo: PATH: problem" with PATH once: the file layer's messages name the file already */
static void file_error(const char *path, const ltc_error *err, const char *fallback)
{
    const char *msg = err->message[0] ? err->message : fallback;
    if (strncmp(msg, path, strlen(path)) == 0)
        fprintf(stderr, "ltcir demo: %s\n", msg);
    else
        fprintf(stderr, "ltcir demo: %s: %s\n", path, msg);
}
#endif

#define DEMO_CHUNK (64u * LTC_SHADE_GRAIN) /* points per ltc_shade_batch call (for the progress bar) */

/* Pixel p of a size x size image: 1 if it is on the unit sphere (screen coordinates written to sx, sy). */
static int pixel_on_sphere(size_t p, size_t size, float *sx_out, float *sy_out)
{
    size_t row = p / size, col = p % size;
    float sx = (2.0f * ((float)col + 0.5f) / (float)size - 1.0f) * 1.15f;
    float sy = (1.0f - 2.0f * ((float)row + 0.5f) / (float)size) * 1.15f;
    if (sx_out)
        *sx_out = sx, *sy_out = sy;
    return sx * sx + sy * sy < 1.0f;
}

int cmd_demo(int argc, char **argv)
{
    unsigned long threads = 0, size = 256, subdiv = 3;
    const char *out_dir = ".", *env_path = NULL;
    int quiet = 0, i, rc = 1, k;
    tool_arena ta;
    tool_port tp;
    ltc_error err;
    ltc_mapper mapper;
    ltc_light_mesh mesh;
    ltc_shade_points pts;
    float *arr[LTC_SHADE_POINT_ARRAYS], *coverage = NULL;
    float fwd[3] = {0.6f, 0.7f, -0.35f}, right[3], up[3];
    size_t n_pix, n_sphere = 0, need, p, *pixel_of = NULL;
    double t0, t_shade;
    ltc_radiance_fn radiance = studio;
    void *radiance_user = NULL;
#ifdef LTC_CLI_HAVE_PLUGINS
    ltc_registry reg;
    ltc_asset env, img;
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
    tool_cmd c = TOOL_CMD("ltcir demo",
                          "Shades a unit sphere with four materials in its UV tiles under an icosphere gradation "
                          "light fitted to a procedural studio sky (or to --env), through the threading port; writes "
                          "demo.exr (RGBA float, A = coverage) and demo.png (sRGB preview) to --out and prints timing "
                          "and the arena's peak, which must equal the prediction. Prints `demo ok` at the end.",
                          opts);
    i = tool_args_parse(&c, argc, argv);
    if (i != TOOL_ARGS_RUN)
        return i;
#ifdef LTC_CLI_HAVE_PLUGINS
    if (tool_out_dir(c.prog, out_dir)) /* before any work */
        return 1;
#endif
    ltc_error_clear(&err);
#ifdef LTC_CLI_HAVE_PLUGINS
    ltc_registry_init(&reg); /* one registry for the --env image and the outputs */
    if (ltc_plugins_register_all(&reg, &err) != LTC_OK) {
        fprintf(stderr, "ltcir demo: plugins: %s\n", err.message);
        return 1;
    }
#endif
    if (env_path) {
#ifdef LTC_CLI_HAVE_PLUGINS
        /* an equirectangular map of linear HDR radiance: an EXR, 2:1 (the check the renderer uses too) */
        if (tool_arena_init(&env_arena, (size_t)256 << 20))
            return 1;
        if (ltc_load_file(&reg, env_path, NULL, &env_arena.arena, &env, &err) != LTC_OK ||
            (env.kind != LTC_ASSET_IMAGE && ltc_error_set(&err, LTC_ERR_FORMAT, "not an image (%s)", env.format)) ||
            (strcmp(env.format, "exr") != 0 &&
             ltc_error_set(&err, LTC_ERR_FORMAT, "a %s image, not an EXR: an environment map holds linear HDR "
                           "radiance", env.format)) ||
            ltc_equirect_check(&env.image, &err) != LTC_OK) {
            file_error(env_path, &err, "not an image");
            tool_arena_free(&env_arena);
            return 1;
        }
        radiance = envmap;
        radiance_user = &env.image;
#else
        fprintf(stderr, "ltcir demo: --env needs the plugins (this build has LTC_BUILD_PLUGINS=OFF)\n");
        return 2;
#endif
    }
    if (ltc_mapper_init_mlp(&mapper, NULL, &err) != LTC_OK) {
        fprintf(stderr, "ltcir demo: mapper: %s\n", err.message);
        goto cleanup_env;
    }
    if (tool_port_start(&tp, tool_threads(c.prog, threads)))
        goto cleanup_env;
    /* the memory, sized up front: light mesh, pixel arrays, the batch's scratch and results */
    n_pix = (size_t)size * size;
    for (p = 0; p < n_pix; p++) /* the pixels on the sphere (the same test as below) */
        n_sphere += pixel_on_sphere(p, (size_t)size, NULL, NULL);
    {
        size_t off = ltc_light_mesh_bytes(ltc_icosphere_triangles((unsigned)subdiv));
        for (k = 0; k < LTC_SHADE_POINT_ARRAYS + 1; k++)
            off += ltc_arena_cost(off, n_pix * sizeof(float), 0);
        off += ltc_arena_cost(off, n_pix * sizeof(size_t), 0);
#ifdef LTC_CLI_HAVE_PLUGINS
        off += ltc_arena_cost(off, n_pix * 4 * sizeof(float), 0); /* the RGBA image (ltc_image_alloc) */
#endif
        need = off + ltc_shade_batch_bytes(n_sphere < DEMO_CHUNK ? n_sphere : DEMO_CHUNK,
                                           ltc_icosphere_triangles((unsigned)subdiv), ltc_port_workers(&tp.port));
    }
    if (tool_arena_init(&ta, need + LTC_ARENA_BASE_ALIGN)) {
        tool_port_stop(&tp);
        goto cleanup_env;
    }
    t0 = tool_seconds();
    if (ltc_light_icosphere(&mesh, (unsigned)subdiv, LTC_GRADATION_AFFINE, radiance, radiance_user, &ta.arena, &err) !=
        LTC_OK) {
        fprintf(stderr, "ltcir demo: light: %s\n", err.message);
        goto done;
    }
    for (k = 0; k < LTC_SHADE_POINT_ARRAYS; k++)
        if (ltc_arena_alloc_array(&ta.arena, n_pix, sizeof(float), 0, (void **)&arr[k]) != LTC_OK)
            goto nomem;
    if (ltc_arena_alloc_array(&ta.arena, n_pix, sizeof(float), 0, (void **)&coverage) != LTC_OK ||
        ltc_arena_alloc_array(&ta.arena, n_pix, sizeof(size_t), 0, (void **)&pixel_of) != LTC_OK)
        goto nomem;
#ifdef LTC_CLI_HAVE_PLUGINS
    memset(&img, 0, sizeof img);
    if (ltc_image_alloc(&img.image, &ta.arena, (uint32_t)size, (uint32_t)size, 4, &err) != LTC_OK) {
        fprintf(stderr, "ltcir demo: image: %s\n", err.message);
        goto done;
    }
    img.kind = LTC_ASSET_IMAGE;
#endif
    /* an orthographic camera looking along fwd (world Z up); the background is seen through a perspective
     * of the same orientation (about 53 degrees wide) */
    {
        float l;
        l = sqrtf(fwd[0] * fwd[0] + fwd[1] * fwd[1] + fwd[2] * fwd[2]);
        for (k = 0; k < 3; k++)
            fwd[k] /= l;
        right[0] = fwd[1], right[1] = -fwd[0], right[2] = 0.0f; /* fwd x z */
        l = sqrtf(right[0] * right[0] + right[1] * right[1]);
        right[0] /= l, right[1] /= l;
        up[0] = right[1] * fwd[2] - right[2] * fwd[1];
        up[1] = right[2] * fwd[0] - right[0] * fwd[2];
        up[2] = right[0] * fwd[1] - right[1] * fwd[0];
        size_t q = 0;
        for (p = 0; p < n_pix; p++) {
            float sx, sy;
            int on = pixel_on_sphere(p, (size_t)size, &sx, &sy);
            coverage[p] = on ? 1.0f : 0.0f;
            if (on) { /* on the sphere: n = the point; v = -fwd */
                float dz = sqrtf(1.0f - sx * sx - sy * sy), n[3], base[3], rough, metal;
                for (k = 0; k < 3; k++)
                    n[k] = sx * right[k] + sy * up[k] - dz * fwd[k];
                tile_material(n, base, &rough, &metal);
                for (k = 0; k < 3; k++) {
                    arr[k][q] = n[k];
                    arr[3 + k][q] = -fwd[k];
                    arr[6 + k][q] = base[k];
                }
                arr[9][q] = rough;
                arr[10][q] = metal;
                pixel_of[q++] = p;
            }
        }
    }
    ltc_shade_points_bind(&pts, n_sphere, arr);
    {
        tool_progress prog;
        size_t chunk = DEMO_CHUNK, done = 0;
        ltc_simd_backend be = ltc_simd_best();
        tool_progress_begin(&prog, "shading", n_sphere, quiet);
        t_shade = tool_seconds();
        while (done < n_sphere) { /* chunks only for the progress bar: each point's result is independent */
            ltc_shade_points part = pts;
            size_t m = n_sphere - done < chunk ? n_sphere - done : chunk;
            part.count = m;
            for (k = 0; k < 3; k++) {
                part.normal[k] = pts.normal[k] + done;
                part.view[k] = pts.view[k] + done;
                part.base_color[k] = pts.base_color[k] + done;
                part.rgb[k] = pts.rgb[k] + done;
            }
            part.roughness = pts.roughness + done;
            part.metallic = pts.metallic + done;
            if (ltc_shade_batch(&mapper, &mesh, be, &part, &tp.port, &ta.arena, &err) != LTC_OK) {
                fprintf(stderr, "ltcir demo: shading: %s\n", err.message);
                goto done;
            }
            done += m;
            tool_progress_update(&prog, done);
        }
        tool_progress_end(&prog);
        t_shade = tool_seconds() - t_shade;
    }
    printf("ltcir %s demo: %lux%lu pixels, %zu on the sphere, %zu gradation light triangles, %u workers, SIMD %s\n",
           ltc_version(), size, size, n_sphere, mesh.triangle_count, ltc_port_workers(&tp.port), ltc_simd_name(ltc_simd_best()));
    printf("shading_seconds %.4g\n", t_shade);
    printf("points_per_second %.4g\n", (double)n_sphere / t_shade);
    /* two integrals per point and triangle: the diffuse and the specular lobe */
    printf("point_triangle_integrals_per_second %.4g\n", (double)n_sphere * (double)mesh.triangle_count * 2.0 / t_shade);
    printf("total_seconds %.4g\n", tool_seconds() - t0);
    printf("arena_peak_bytes %zu\n", ltc_arena_high_water(&ta.arena));
    printf("arena_predicted_bytes %zu\n", need);
    if (ltc_arena_high_water(&ta.arena) != need) {
        fprintf(stderr, "ltcir demo: arena prediction is off (internal error)\n");
        goto done;
    }
#ifdef LTC_CLI_HAVE_PLUGINS
    {   /* the image: RGBA float EXR plus an sRGB PNG preview, written atomically */
        ltc_write_options wo;
        char path[4096];
        size_t q;
        memset(&wo, 0, sizeof wo);
        for (p = 0; p < n_pix; p++) { /* background: the light mesh's radiance along the camera ray */
            float d[3], l, rgb[3];
            size_t row = p / size, col = p % size;
            float sx = 2.0f * ((float)col + 0.5f) / (float)size - 1.0f, sy = 1.0f - 2.0f * ((float)row + 0.5f) / (float)size;
            for (k = 0; k < 3; k++)
                d[k] = fwd[k] + 0.5f * (sx * right[k] + sy * up[k]);
            l = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            d[0] /= l, d[1] /= l, d[2] /= l;
            ltc_light_mesh_radiance(&mesh, d, rgb);
            for (k = 0; k < 3; k++)
                img.image.data[4 * p + (size_t)k] = rgb[k];
            img.image.data[4 * p + 3] = coverage[p];
        }
        for (q = 0; q < n_sphere; q++)
            for (k = 0; k < 3; k++)
                img.image.data[4 * pixel_of[q] + (size_t)k] = pts.rgb[k][q];
        wo.version = LTC_PLUGIN_ABI_VERSION;
        wo.pixel_type = LTC_PIXEL_FLOAT;
        snprintf(path, sizeof path, "%s/demo.exr", out_dir);
        if (ltc_write_file(&reg, "exr", &img, &wo, path, &err) != LTC_OK) {
            file_error(path, &err, "cannot write");
            goto done;
        }
        printf("wrote %s\n", path);
        for (p = 0; p < 4 * n_pix; p++) /* the preview: linear -> sRGB, opaque (the background shows) */
            img.image.data[p] = p % 4 == 3 ? 1.0f
                                           : ltc_linear_to_srgb(img.image.data[p] < 1.0f ? img.image.data[p] : 1.0f);
        img.image.encoding = LTC_IMAGE_SRGB;
        snprintf(path, sizeof path, "%s/demo.png", out_dir);
        if (ltc_write_file(&reg, "png", &img, &wo, path, &err) != LTC_OK) {
            file_error(path, &err, "cannot write");
            goto done;
        }
        printf("wrote %s\n", path);
    }
#else
    printf("images not written to %s: built without the plugins\n", out_dir);
#endif
    printf("demo ok\n");
    rc = 0;
    goto done;
nomem:
    fprintf(stderr, "ltcir demo: arena sizing is wrong (internal error)\n");
done:
    tool_port_stop(&tp);
    tool_arena_free(&ta);
cleanup_env:
#ifdef LTC_CLI_HAVE_PLUGINS
    if (env_arena.block)
        tool_arena_free(&env_arena);
#endif
    return rc;
}
