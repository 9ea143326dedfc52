/* tests/scene/test_scene_data.c -- the scene module on the Blender datasets (through the plugins): BVH hits
 * against brute force on the real meshes, G-buffer coverage against the frames' alpha (the camera convention),
 * the ground-truth material's tile palette (from its textures, and baked into a per-vertex material written and
 * read back as .glb), a convex sphere fully visible, Suzanne self-shadowing (and the
 * visibility's rays against brute-force occlusion), bitwise determinism across ports on a real view. */
#include <stdlib.h>

#include "ltcir/plugin_all.h"
#include "ltcir/plugin_file.h"
#include "ltcir/plugin_gltf.h"
#include "scene_test.h"

static unsigned char *big_block;
static ltc_arena *big_arena(void)
{
    static ltc_arena a;
    const size_t n = (size_t)768 << 20;
    if (!big_block && !(big_block = (unsigned char *)malloc(n))) {
        fprintf(stderr, "no memory for the test arena\n");
        exit(2);
    }
    ltc_arena_init(&a, big_block, n);
    return &a;
}

static ltc_registry *registry(void)
{
    static ltc_registry reg;
    static int ready;
    if (!ready) {
        ltc_registry_init(&reg);
        if (ltc_plugins_register_all(&reg, NULL) != LTC_OK)
            abort();
        ready = 1;
    }
    return &reg;
}

static int load(const char *rel, ltc_arena *a, ltc_asset *out)
{
    ltc_error err;
    ltc_error_clear(&err);
    if (ltc_load_file(registry(), scene_data_path(rel), NULL, a, out, &err) != LTC_OK) {
        fprintf(stderr, "%s: %s\n", rel, err.message);
        ltc_test_failures++;
        return 0;
    }
    return 1;
}

static const char *const datasets[2] = {"blender/sphere_tiles", "blender/suzanne_tiles"};

static int load_scene(const char *dir, const char *file, ltc_arena *a, ltc_asset *mesh, ltc_scene *sc)
{
    char rel[256];
    ltc_error err;
    snprintf(rel, sizeof rel, "%s/%s", dir, file);
    if (!load(rel, a, mesh))
        return 0;
    ltc_error_clear(&err);
    if (ltc_scene_build(sc, &mesh->mesh, a, &err) != LTC_OK) {
        fprintf(stderr, "%s: %s\n", rel, err.message);
        ltc_test_failures++;
        return 0;
    }
    return 1;
}

static int load_views(const char *dir, ltc_arena *a, ltc_asset *views)
{
    char rel[256];
    snprintf(rel, sizeof rel, "%s/transforms_test.json", dir);
    return load(rel, a, views) && views->kind == LTC_ASSET_DATASET;
}

static void const_radiance(void *user, const float d[3], float rgb[3])
{
    (void)user, (void)d;
    rgb[0] = rgb[1] = rgb[2] = 1.0f;
}

/* ---- BVH on the real meshes ----------------------------------------------------------------------------- */

static void t_bvh_meshes(void)
{
    int s;
    for (s = 0; s < 2; s++) {
        ltc_arena *a = big_arena();
        ltc_asset mesh;
        ltc_scene sc;
        ltc_test_rng r;
        uint32_t i, hits = 0, rays = 1500;
        if (!load_scene(datasets[s], "mesh.glb", a, &mesh, &sc))
            continue;
        CHECK(sc.bvh.depth <= LTC_BVH_MAX_DEPTH && sc.bvh.leaf_triangle_count == sc.bvh.triangle_count);
        r.s = 11u + (unsigned)s;
        for (i = 0; i < rays; i++) {
            float o[3], d[3], target[3], l;
            ltc_ray_hit h1, h2;
            int k, a1, a2;
            random_dir(&r, o);
            for (k = 0; k < 3; k++) {
                o[k] *= 3.0f;
                target[k] = mesh.mesh.bbox_min[k] + (float)ltc_test_uniform(&r) * (mesh.mesh.bbox_max[k] - mesh.mesh.bbox_min[k]);
            }
            if (i % 3u == 2u) { /* from a vertex of the mesh, any direction (self-intersection region) */
                const float *v = mesh.mesh.positions + 3u * (uint32_t)(ltc_test_uniform(&r) * mesh.mesh.vertex_count);
                random_dir(&r, d);
                for (k = 0; k < 3; k++)
                    o[k] = v[k];
            } else {
                for (k = 0; k < 3; k++)
                    d[k] = target[k] - o[k];
                l = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                for (k = 0; k < 3; k++)
                    d[k] /= l;
            }
            a1 = ltc_bvh_intersect(&sc.bvh, o, d, 1e-4f, FLT_MAX, &h1);
            a2 = brute_intersect(&mesh.mesh, o, d, 1e-4f, FLT_MAX, &h2);
            CHECK_MSG(a1 == a2, "%s ray %u: bvh %d brute %d", datasets[s], i, a1, a2);
            if (a1 && a2) {
                hits++;
                CHECK_MSG(h1.t == h2.t, "%s ray %u: t %.9g vs %.9g", datasets[s], i, h1.t, h2.t);
                CHECK(h1.triangle == h2.triangle || h1.t == h2.t);
            }
            CHECK_EQ_INT(ltc_bvh_occluded(&sc.bvh, o, d, 1e-4f, FLT_MAX), a2);
        }
        printf("%s: %u triangles, %u nodes, depth %u; %u of %u rays hit, all as brute force\n", datasets[s],
               sc.bvh.triangle_count, sc.bvh.node_count, sc.bvh.depth, hits, rays);
        CHECK(hits > rays / 2u);
    }
}

/* ---- G-buffer coverage against the frames' alpha -------------------------------------------------------- */

/* The frames' A is Cycles' coverage with a pixel filter 0.01 pixels wide: in effect a point sample at the pixel
 * centre (of the 8 x 128 x 128 alphas of each dataset all but ~120 are 0 or 1). So the centre ray alone
 * (supersample 1) must reproduce A, and supersample 4 (a box filter) differs from it only at the silhouette:
 * there a pixel whose centre is covered (A = 1) may have box coverage below 0.9, which is why the criterion
 * "A >= 0.99 -> coverage >= 0.9" holds for 98.4% (sphere) and 96.1% (Suzanne) of those pixels, not 99%; it
 * holds for every pixel whose 3 x 3 neighbourhood has A >= 0.99. Half a pixel of offset in x (another
 * pixel-centre convention) multiplies the centre ray's mean error by ~200; rows flipped (another y convention)
 * multiply the supersampled one by ~30 on Suzanne. */
static void t_coverage_datasets(void)
{
    int s;
    for (s = 0; s < 2; s++) {
        ltc_arena *a = big_arena();
        ltc_asset mesh, views;
        ltc_scene sc;
        double sum4 = 0.0, sum1 = 0.0, sum_flipped = 0.0, sum_shifted = 0.0;
        size_t pixels = 0, solid = 0, solid_ok = 0, inner = 0, inner_ok = 0, in1 = 0, in1_ok = 0, out1 = 0, out1_ok = 0, f;
        if (!load_scene(datasets[s], "mesh.glb", a, &mesh, &sc) || !load_views(datasets[s], a, &views))
            continue;
        for (f = 0; f < views.dataset.frame_count; f++) {
            const ltc_frame *fr = &views.dataset.frames[f];
            const float *img = fr->image.data;
            ltc_arena_mark mk = ltc_arena_save(a);
            ltc_camera shifted = fr->camera;
            ltc_gbuffer g4, g1, gs;
            ltc_error err;
            uint32_t i, W = fr->image.width, H = fr->image.height;
            ltc_error_clear(&err);
            CHECK_MSG(ltc_gbuffer_render(&g4, &sc, &fr->camera, 4, NULL, a, &err) == LTC_OK, "%s", err.message);
            CHECK(ltc_gbuffer_render(&g1, &sc, &fr->camera, 1, NULL, a, NULL) == LTC_OK);
            shifted.cx += 0.5f;
            CHECK(ltc_gbuffer_render(&gs, &sc, &shifted, 1, NULL, a, NULL) == LTC_OK);
            CHECK(g4.width == W && g4.height == H && fr->image.channels == 4);
            for (i = 0; i < W * H; i++) {
                float A = img[4u * i + 3u], c = g4.coverage[i];
                uint32_t row = i / W, col = i % W;
                int dr, dc, all = 1;
                sum4 += fabsf(c - A);
                sum1 += fabsf(g1.coverage[i] - A);
                sum_flipped += fabsf(g4.coverage[(H - 1u - row) * W + col] - A);
                sum_shifted += fabsf(gs.coverage[i] - A);
                pixels++;
                if (A >= 0.99f) {
                    solid++;
                    solid_ok += c >= 0.9f;
                    in1++;
                    in1_ok += g1.coverage[i] == 1.0f;
                }
                if (A <= 0.01f) {
                    out1++;
                    out1_ok += g1.coverage[i] == 0.0f;
                }
                for (dr = -1; dr <= 1; dr++)
                    for (dc = -1; dc <= 1; dc++) {
                        long rr = (long)row + dr, cc = (long)col + dc;
                        if (rr < 0 || cc < 0 || rr >= (long)H || cc >= (long)W || img[4u * ((uint32_t)rr * W + (uint32_t)cc) + 3u] < 0.99f)
                            all = 0;
                    }
                if (all) {
                    inner++;
                    inner_ok += c >= 0.9f;
                }
            }
            ltc_arena_rewind(a, mk);
        }
        printf("%s, %zu test views: supersample 4: mean |coverage - A| = %.5f (rows flipped: %.5f); "
               "A >= 0.99: %zu pixels, %.3f%% with coverage >= 0.9 (%.3f%% of the %zu inside a 3x3 of A >= 0.99)\n",
               datasets[s], (size_t)views.dataset.frame_count, sum4 / pixels, sum_flipped / pixels,
               solid, 100.0 * solid_ok / solid, 100.0 * inner_ok / inner, inner);
        printf("%s: supersample 1 (centre ray): mean |coverage - A| = %.6f (cx + 0.5: %.5f); A >= 0.99 hit: %.3f%%, A <= 0.01 missed: %.3f%%\n",
               datasets[s], sum1 / pixels, sum_shifted / pixels, 100.0 * in1_ok / in1, 100.0 * out1_ok / out1);
        CHECK(sum4 / pixels < 0.005);              /* measured 0.00345 (sphere), 0.00300 (Suzanne) */
        CHECK(sum1 / pixels < 2e-4);               /* measured 2e-5, 1e-5 */
        CHECK(in1_ok >= 0.9995 * in1 && out1_ok >= 0.9995 * out1 && in1 > 10000);
        CHECK(solid_ok >= 0.95 * solid);           /* measured 98.4%, 96.1%: silhouette pixels, see above */
        CHECK(inner_ok >= 0.999 * inner && inner > 10000);
        CHECK(sum_shifted / pixels > 20.0 * sum1 / pixels);
        if (s == 1) /* Suzanne is not symmetric top to bottom: a flipped convention would show */
            CHECK(sum_flipped / pixels > 5.0 * sum4 / pixels);
    }
}

/* ---- the ground-truth material: the tile palette -------------------------------------------------------- */

/* gt.json: base colour (linear), roughness, metallic of the four tiles */
static const float tile_palette[4][5] = {{0.8f, 0.15f, 0.1f, 0.25f, 0.0f},
                                         {0.1f, 0.55f, 0.2f, 0.6f, 0.0f},
                                         {0.85f, 0.75f, 0.45f, 0.35f, 1.0f},
                                         {0.15f, 0.25f, 0.7f, 0.45f, 0.0f}};

/* Tally the G-buffer's points whose material lies within 0.01 of a palette entry (every channel): *points,
 * *matched, per[entry]; *worst is the largest such distance. */
static void palette_tally(const ltc_gbuffer *gb, size_t *points, size_t *matched, size_t per[4], double *worst)
{
    uint32_t p;
    for (p = 0; p < gb->point_count; p++) {
        float x[5] = {gb->base_color[0][p], gb->base_color[1][p], gb->base_color[2][p], gb->roughness[p], gb->metallic[p]};
        int e, k, best = 0;
        double bd = 1e9;
        for (e = 0; e < 4; e++) {
            double dd = 0.0;
            for (k = 0; k < 5; k++)
                dd = fmax(dd, fabs((double)x[k] - tile_palette[e][k]));
            if (dd < bd)
                bd = dd, best = e;
        }
        (*points)++;
        if (bd < 0.01) { /* inside a tile (bilinear filtering blends the tiles near their borders) */
            (*matched)++;
            per[best]++;
            *worst = fmax(*worst, bd);
        }
    }
}

static void t_palette(void)
{
    int s;
    for (s = 0; s < 2; s++) {
        ltc_arena *a = big_arena();
        ltc_asset mesh, views;
        ltc_scene sc;
        size_t points = 0, matched = 0, per[4] = {0, 0, 0, 0}, f;
        double worst = 0.0;
        if (!load_scene(datasets[s], "gt.glb", a, &mesh, &sc) || !load_views(datasets[s], a, &views))
            continue;
        CHECK(mesh.mesh.texture_count == 2 && mesh.mesh.material_count == 1);
        if (s == 0 && mesh.mesh.texture_count == 2) {
            /* the 16-bit metallic-roughness PNG keeps its stored values: texel (0, 0) is the blue tile's
             * roughness 29491 / 65535 = 0.45 (not its sRGB encoding, 0.70) */
            const ltc_image *mr = &mesh.mesh.textures[mesh.mesh.materials[0].metallic_roughness_texture.image];
            CHECK(mr->data && mr->channels == 4);
            CHECK_NEAR(mr->data[1], 29491.0 / 65535.0, 1e-7, 0);
        }
        for (f = 0; f < views.dataset.frame_count; f++) {
            ltc_arena_mark mk = ltc_arena_save(a);
            ltc_gbuffer gb;
            CHECK(ltc_gbuffer_render(&gb, &sc, &views.dataset.frames[f].camera, 1, NULL, a, NULL) == LTC_OK);
            palette_tally(&gb, &points, &matched, per, &worst);
            ltc_arena_rewind(a, mk);
        }
        printf("%s gt.glb: %zu points, %.2f%% on a palette entry (worst %.4f): %zu %zu %zu %zu\n", datasets[s], points,
               100.0 * matched / points, worst, per[0], per[1], per[2], per[3]);
        CHECK(matched > 0.9 * points);
        CHECK(per[0] > points / 20u && per[1] > points / 20u && per[2] > points / 20u && per[3] > points / 20u);
    }
}

/* The same palette from a per-vertex material: gt.glb's textures sampled at every vertex's uv into COLOR_0 /
 * _ROUGHNESS / _METALLIC of a copy without uvs, textures or material, written as a .glb and loaded back (the
 * path of `ltcir invert`'s result.glb into `ltcir render` / `relight`). The G-buffer's points whose triangle lies
 * inside one tile carry that tile's values; the others blend across a triangle instead of a texel. */
static void t_vertex_palette(void)
{
    int s;
    for (s = 0; s < 2; s++) {
        ltc_arena *a = big_arena();
        ltc_asset mesh, views;
        ltc_scene sc;
        ltc_mesh vm, back;
        ltc_primitive *prims;
        ltc_material white;
        ltc_writer w;
        ltc_error err;
        void *glb = NULL;
        size_t glb_size = 0, points = 0, matched = 0, per[4] = {0, 0, 0, 0}, f;
        double worst = 0.0;
        uint32_t v, p;
        int k;
        if (!load_scene(datasets[s], "gt.glb", a, &mesh, &sc) || !load_views(datasets[s], a, &views))
            continue;
        CHECK(mesh.mesh.uvs && mesh.mesh.material_count == 1 && mesh.mesh.primitive_count >= 1);
        if (!mesh.mesh.uvs || mesh.mesh.material_count != 1)
            continue;
        vm = mesh.mesh;
        ltc_material_default(&white);
        CHECK(ltc_arena_alloc_array(a, vm.primitive_count, sizeof *prims, 0, (void **)&prims) == LTC_OK);
        for (p = 0; p < vm.primitive_count; p++) {
            prims[p] = mesh.mesh.primitives[p];
            prims[p].has_uvs = 0;
            prims[p].material = 0;
        }
        vm.primitives = prims;
        vm.uvs = NULL;
        vm.materials = &white;
        vm.textures = NULL;
        vm.texture_count = 0;
        ltc_error_clear(&err);
        CHECK_MSG(ltc_mesh_add_vertex_material(&vm, a, &err) == LTC_OK, "%s", err.message);
        for (v = 0; v < vm.vertex_count; v++) {
            float base[3];
            ltc_material_sample(&mesh.mesh, &mesh.mesh.materials[0], mesh.mesh.uvs + 2 * v, base,
                                &vm.roughness_metallic[2 * v], &vm.roughness_metallic[2 * v + 1]);
            for (k = 0; k < 3; k++)
                vm.colors[4 * v + (unsigned)k] = base[k];
            vm.colors[4 * v + 3] = 1.0f;
        }
        CHECK(ltc_memory_writer_open(&w, &glb, &glb_size, &err) == LTC_OK);
        CHECK_MSG(ltc_gltf_write_glb(&vm, &w, &err) == LTC_OK, "%s", err.message);
        CHECK_MSG(ltc_gltf_load_memory(glb, glb_size, NULL, NULL, a, &back, NULL, &err) == LTC_OK, "%s", err.message);
        free(glb);
        CHECK(back.uvs == NULL && back.texture_count == 0 && back.colors && back.roughness_metallic);
        CHECK(back.vertex_count == vm.vertex_count && back.colors &&
              memcmp(back.colors, vm.colors, 16u * vm.vertex_count) == 0);
        CHECK_MSG(ltc_scene_build(&sc, &back, a, &err) == LTC_OK, "%s", err.message);
        for (f = 0; f < views.dataset.frame_count; f++) {
            ltc_arena_mark mk = ltc_arena_save(a);
            ltc_gbuffer gb;
            CHECK(ltc_gbuffer_render(&gb, &sc, &views.dataset.frames[f].camera, 1, NULL, a, NULL) == LTC_OK);
            palette_tally(&gb, &points, &matched, per, &worst);
            ltc_arena_rewind(a, mk);
        }
        printf("%s per-vertex material from gt.glb: %zu points, %.2f%% on a palette entry: %zu %zu %zu %zu\n",
               datasets[s], points, 100.0 * matched / points, per[0], per[1], per[2], per[3]);
        CHECK(matched > 0.7 * points); /* measured 77.4 % (sphere: vertices on tile borders), 90.5 % (Suzanne) */
        CHECK(per[0] > points / 20u && per[1] > points / 20u && per[2] > points / 20u && per[3] > points / 20u);
    }
}

/* ---- visibility ----------------------------------------------------------------------------------------- */

static void t_sphere_visible(void)
{
    ltc_arena *a = big_arena();
    ltc_asset mesh, views;
    ltc_scene sc;
    ltc_light_mesh L;
    ltc_gbuffer gb;
    ltc_visibility vis;
    size_t i, open = 0, below = 0;
    if (!load_scene(datasets[0], "mesh.glb", a, &mesh, &sc) || !load_views(datasets[0], a, &views))
        return;
    CHECK(ltc_light_icosphere(&L, 2, LTC_GRADATION_AFFINE, const_radiance, NULL, a, NULL) == LTC_OK);
    CHECK(ltc_gbuffer_render(&gb, &sc, &views.dataset.frames[0].camera, 1, NULL, a, NULL) == LTC_OK);
    CHECK(ltc_visibility_compute(&vis, &sc, &gb, &L, 4, NULL, a, NULL) == LTC_OK);
    for (i = 0; i < (size_t)gb.point_count * 320u; i++) {
        size_t p = i / 320u, t = i % 320u;
        float n[3] = {gb.geometric_normal[0][p], gb.geometric_normal[1][p], gb.geometric_normal[2][p]};
        int k, up = 0;
        for (k = 0; k < 3; k++) {
            float v[3] = {L.vertex[3 * k][t], L.vertex[3 * k + 1][t], L.vertex[3 * k + 2][t]};
            up |= ltc__dot3(v, n) > 0.0f;
        }
        if (up) {
            CHECK_MSG(vis.fraction[i] == 255, "point %zu triangle %zu: %u", p, t, vis.fraction[i]);
            open++;
        } else {
            CHECK(vis.fraction[i] == 0);
            below++;
        }
    }
    printf("sphere: %u points x 320 light triangles: %zu above the horizon, all 255; %zu below, all 0\n", gb.point_count,
           open, below);
}

static void t_suzanne_occluded(void)
{
    ltc_arena *a = big_arena();
    ltc_asset mesh, views;
    ltc_scene sc;
    ltc_light_mesh L;
    ltc_gbuffer gb;
    ltc_visibility vis;
    size_t i, up = 0, occluded = 0, partial = 0, checked = 0;
    uint32_t p;
    const unsigned rays = 8;
    if (!load_scene(datasets[1], "mesh.glb", a, &mesh, &sc) || !load_views(datasets[1], a, &views))
        return;
    CHECK(ltc_light_icosphere(&L, 2, LTC_GRADATION_AFFINE, const_radiance, NULL, a, NULL) == LTC_OK);
    CHECK(ltc_gbuffer_render(&gb, &sc, &views.dataset.frames[0].camera, 1, NULL, a, NULL) == LTC_OK);
    CHECK(ltc_visibility_compute(&vis, &sc, &gb, &L, rays, NULL, a, NULL) == LTC_OK);
    for (i = 0; i < (size_t)gb.point_count * 320u; i++) {
        uint8_t v = vis.fraction[i];
        size_t pp = i / 320u, t = i % 320u;
        float n[3] = {gb.geometric_normal[0][pp], gb.geometric_normal[1][pp], gb.geometric_normal[2][pp]};
        int k, above = 0;
        for (k = 0; k < 3; k++) {
            float w[3] = {L.vertex[3 * k][t], L.vertex[3 * k + 1][t], L.vertex[3 * k + 2][t]};
            above |= ltc__dot3(w, n) > 0.0f;
        }
        if (!above)
            continue;
        up++;
        occluded += v < 255;
        partial += v > 0 && v < 255;
    }
    printf("suzanne: %u points, %zu (point, triangle) pairs above the horizon: %.2f%% partly or fully occluded, "
           "%.2f%% partly\n", gb.point_count, up, 100.0 * occluded / up, 100.0 * partial / up);
    CHECK(occluded > up / 20u && partial > up / 50u);
    /* the same directions traced by brute force over every triangle (no BVH) give the same fractions */
    for (p = gb.point_count / 8u; p < gb.point_count; p += gb.point_count / 4u) {
        float n[3], o[3];
        uint32_t t;
        int k;
        for (k = 0; k < 3; k++) {
            n[k] = gb.geometric_normal[k][p];
            o[k] = gb.position[k][p] + 1e-4f * sc.scale * n[k];
        }
        for (t = 0; t < 320u; t += 4u) {
            float v[3][3];
            unsigned r, nup = 0, open = 0;
            for (k = 0; k < 9; k++)
                v[k / 3][k % 3] = L.vertex[k][t];
            if (!(ltc__dot3(v[0], n) > 0.0f) && !(ltc__dot3(v[1], n) > 0.0f) && !(ltc__dot3(v[2], n) > 0.0f))
                continue;
            for (r = 0; r < rays; r++) {
                float u1, u2, d[3];
                ltc_visibility_stratum(rays, r, &u1, &u2);
                ltc_spherical_triangle_sample(v[0], v[1], v[2], u1, u2, d);
                if (!(ltc__dot3(d, n) > 0.0f))
                    continue;
                nup++;
                open += !brute_occluded(&mesh.mesh, o, d, 0.0f, FLT_MAX);
            }
            if (nup == 0)
                continue;
            checked++;
            CHECK_MSG(vis.fraction[(size_t)p * 320u + t] == (255u * open + nup / 2u) / nup, "point %u triangle %u: %u vs %u",
                      p, t, vis.fraction[(size_t)p * 320u + t], (255u * open + nup / 2u) / nup);
        }
    }
    CHECK(checked > 100);
}

/* the occluder map gives the reference's fractions and closest hits bit for bit on both datasets' first test
 * view (320 light triangles, 4 rays; the hits of Suzanne's vertex positions) */
static void t_methods_datasets(void)
{
    int d;
    for (d = 0; d < 2; d++) {
        ltc_arena *a = big_arena();
        ltc_asset mesh, views;
        ltc_scene sc;
        ltc_light_mesh L;
        ltc_gbuffer gb;
        ltc_visibility vis;
        ltc_visibility_config cfg;
        if (!load_scene(datasets[d], "mesh.glb", a, &mesh, &sc) || !load_views(datasets[d], a, &views))
            return;
        CHECK(ltc_light_icosphere(&L, 2, LTC_GRADATION_AFFINE, const_radiance, NULL, a, NULL) == LTC_OK);
        CHECK(ltc_gbuffer_render(&gb, &sc, &views.dataset.frames[0].camera, 1, NULL, a, NULL) == LTC_OK);
        ltc_visibility_config_init(&cfg);
        methods_agree(&sc, &gb, &L, cfg, a, &vis, datasets[d]);
        if (d == 0)
            CHECK(vis.stats.points_empty * 10u > 9u * vis.point_count); /* the sphere: (nearly) no ray */
        else
            CHECK(vis.stats.traced * 4u < vis.stats.directions); /* Suzanne: most directions without a ray */
        if (d == 1) {
            cfg.hit_attribute = mesh.mesh.positions;
            cfg.hit_channels = 3;
            methods_agree(&sc, &gb, &L, cfg, a, &vis, "suzanne_tiles, closest hits");
        }
    }
}

static void t_determinism_suzanne(void)
{
    ltc_arena *a = big_arena();
    ltc_asset mesh, views;
    ltc_scene sc;
    ltc_light_mesh L;
    ltc_gbuffer gb0;
    ltc_visibility v0;
    const ltc_camera *cam;
    ltc_port ports[5];
    int nports = 0, i, k;
#ifdef LTC_TEST_HAVE_PTHREAD
    static const unsigned workers[3] = {1, 2, 8};
    ltc_pthread_pool *pools[3];
    void *pool_mem[3];
    for (i = 0; i < 3; i++) {
        pool_mem[i] = malloc(ltc_pthread_pool_bytes(workers[i]));
        CHECK(ltc_pthread_pool_start(&pools[i], workers[i], pool_mem[i], ltc_pthread_pool_bytes(workers[i]), NULL) == LTC_OK);
        ltc_pthread_pool_port(pools[i], &ports[nports++]);
    }
#endif
    ltc_port_serial(&ports[nports++]);
    if (!load_scene(datasets[1], "gt.glb", a, &mesh, &sc) || !load_views(datasets[1], a, &views))
        return;
    cam = &views.dataset.frames[3].camera;
    CHECK(ltc_light_icosphere(&L, 1, LTC_GRADATION_AFFINE, const_radiance, NULL, a, NULL) == LTC_OK);
    CHECK(ltc_gbuffer_render(&gb0, &sc, cam, 2, NULL, a, NULL) == LTC_OK);
    CHECK(ltc_visibility_compute(&v0, &sc, &gb0, &L, 4, NULL, a, NULL) == LTC_OK);
    for (i = 0; i < nports; i++) {
        ltc_arena_mark mk = ltc_arena_save(a);
        ltc_gbuffer gb;
        ltc_visibility v;
        size_t n = (size_t)gb0.width * gb0.height, np = gb0.point_count * sizeof(float);
        int same;
        CHECK(ltc_gbuffer_render(&gb, &sc, cam, 2, &ports[i], a, NULL) == LTC_OK);
        same = gb.point_count == gb0.point_count && !memcmp(gb.coverage, gb0.coverage, n * sizeof(float)) &&
               !memcmp(gb.pixel, gb0.pixel, np) && !memcmp(gb.triangle, gb0.triangle, np) &&
               !memcmp(gb.roughness, gb0.roughness, np) && !memcmp(gb.metallic, gb0.metallic, np) &&
               !memcmp(gb.uv[0], gb0.uv[0], np) && !memcmp(gb.uv[1], gb0.uv[1], np);
        for (k = 0; k < 3; k++)
            same = same && !memcmp(gb.position[k], gb0.position[k], np) && !memcmp(gb.normal[k], gb0.normal[k], np) &&
                   !memcmp(gb.geometric_normal[k], gb0.geometric_normal[k], np) && !memcmp(gb.view[k], gb0.view[k], np) &&
                   !memcmp(gb.base_color[k], gb0.base_color[k], np);
        CHECK_MSG(same, "port %d: the G-buffer differs", i);
        CHECK(ltc_visibility_compute(&v, &sc, &gb, &L, 4, &ports[i], a, NULL) == LTC_OK);
        CHECK_MSG(!memcmp(v.fraction, v0.fraction, (size_t)v.point_count * v.triangle_count), "port %d: visibility differs", i);
        ltc_arena_rewind(a, mk);
    }
#ifdef LTC_TEST_HAVE_PTHREAD
    for (i = 0; i < 3; i++) {
        ltc_pthread_pool_stop(pools[i]);
        free(pool_mem[i]);
    }
#endif
}

LTC_TEST_MAIN({"bvh_meshes", t_bvh_meshes}, {"coverage_datasets", t_coverage_datasets}, {"palette", t_palette},
              {"vertex_palette", t_vertex_palette},
              {"sphere_visible", t_sphere_visible}, {"suzanne_occluded", t_suzanne_occluded},
              {"methods_datasets", t_methods_datasets},
              {"determinism_suzanne", t_determinism_suzanne})
