/* examples/shade_gltf.c FILE.glb [WORKERS] -- load a glTF with the plugins, light it with a sky on an icosphere
 * light mesh and shade every vertex (its normal, a view from one fixed direction, its primitive's material
 * factors) with ltc_shade_batch through the pthread port; prints the mean RGB and the arena's peak. Vertices
 * without a normal or facing away from the view are left out (and counted). Built against the installed package
 * (examples/CMakeLists.txt). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include <ltcir/ltcir.h>
#include <ltcir/plugin_all.h>
#include <ltcir/plugin_file.h>
#include <ltcir/port_pthread.h>

static void sky(void *user, const float d[3], float rgb[3]) /* radiance in direction d (world) */
{
    (void)user;
    rgb[0] = rgb[1] = 0.3f + 0.7f * (d[1] > 0 ? d[1] : 0);
    rgb[2] = 1.0f;
}

static int fail(const char *what, const ltc_error *err)
{
    fprintf(stderr, "shade_gltf: %s: %s: %s\n", what, ltc_status_str(err->status), err->message);
    return 1;
}

int main(int argc, char **argv)
{
    const size_t bytes = (size_t)256 << 20;
    const float view[3] = {0.36f, 0.48f, 0.8f}; /* unit: from the surface towards the eye */
    ltc_registry reg;
    ltc_error err = {LTC_OK, ""};
    ltc_arena arena;
    ltc_asset asset;
    ltc_mapper mapper;
    ltc_light_mesh light;
    ltc_pthread_pool *pool = NULL;
    ltc_port port;
    ltc_shade_points pts;
    float *arrays[LTC_SHADE_POINT_ARRAYS];
    const ltc_mesh *mesh;
    void *mem, *pool_mem;
    unsigned workers = argc > 2 ? (unsigned)atoi(argv[2]) : ltc_pthread_cpu_count(), p, i, k;
    size_t n = 0, skipped = 0;
    double sum[3] = {0, 0, 0};
    ltc_status st;
    if (argc < 2)
        return fprintf(stderr, "usage: shade_gltf FILE.glb [WORKERS]\n"), 2;
    if (workers < 1 || workers > LTC_PTHREAD_MAX_WORKERS)
        workers = 4;
    mem = malloc(bytes);
    pool_mem = malloc(ltc_pthread_pool_bytes(workers));
    if (!mem || !pool_mem)
        return fprintf(stderr, "shade_gltf: out of memory\n"), 1;
    ltc_arena_init(&arena, mem, bytes);
    ltc_registry_init(&reg);
    if (ltc_plugins_register_all(&reg, &err) != LTC_OK)
        return fail("plugins", &err);
    if (ltc_load_file(&reg, argv[1], NULL, &arena, &asset, &err) != LTC_OK)
        return fail(argv[1], &err);
    if (asset.kind != LTC_ASSET_MESH)
        return fprintf(stderr, "shade_gltf: %s is not a mesh\n", argv[1]), 1;
    mesh = &asset.mesh;
    if (ltc_mapper_init_mlp(&mapper, NULL, &err) != LTC_OK ||
        ltc_light_icosphere(&light, 2, LTC_GRADATION_AFFINE, sky, NULL, &arena, &err) != LTC_OK)
        return fail("setup", &err);
    for (k = 0; k < LTC_SHADE_POINT_ARRAYS; k++)
        if (ltc_arena_alloc_array(&arena, mesh->vertex_count ? mesh->vertex_count : 1, sizeof(float), 0,
                                  (void **)&arrays[k]) != LTC_OK)
            return fprintf(stderr, "shade_gltf: arena too small for %u points\n", mesh->vertex_count), 1;
    /* the points: every vertex of every primitive with normals that faces the view */
    for (p = 0; p < mesh->primitive_count; p++) {
        const ltc_primitive *prim = &mesh->primitives[p];
        ltc_material m;
        if (prim->material >= 0 && (uint32_t)prim->material < mesh->material_count)
            m = mesh->materials[prim->material];
        else
            ltc_material_default(&m);
        for (i = prim->first_vertex; i < prim->first_vertex + prim->vertex_count; i++) {
            const float *nv = mesh->normals ? mesh->normals + 3 * (size_t)i : NULL;
            if (!prim->has_normals || !nv || nv[0] * view[0] + nv[1] * view[1] + nv[2] * view[2] <= 0.0f) {
                skipped++;
                continue;
            }
            for (k = 0; k < 3; k++) {
                arrays[k][n] = nv[k];
                arrays[3 + k][n] = view[k];
                arrays[6 + k][n] = m.base_color[k];
            }
            arrays[9][n] = m.roughness;
            arrays[10][n] = m.metallic;
            n++;
        }
    }
    ltc_shade_points_bind(&pts, n, arrays);
    if (ltc_pthread_pool_start(&pool, workers, pool_mem, ltc_pthread_pool_bytes(workers), &err) != LTC_OK)
        return fail("pthread pool", &err);
    ltc_pthread_pool_port(pool, &port);
    st = ltc_shade_batch(&mapper, &light, ltc_simd_best(), &pts, &port, &arena, &err);
    ltc_pthread_pool_stop(pool);
    if (st != LTC_OK)
        return fail("shade", &err);
    for (i = 0; i < n; i++)
        for (k = 0; k < 3; k++)
            sum[k] += pts.rgb[k][i];
    if (n == 0)
        return fprintf(stderr, "shade_gltf: no vertex to shade (%zu left out)\n", skipped), 1;
    printf("shade_gltf: %s: %zu vertices shaded (%zu left out) by %u workers, %u light triangles: mean rgb "
           "%.4f %.4f %.4f, peak arena %zu bytes\n",
           argv[1], n, skipped, workers, (unsigned)light.triangle_count, sum[0] / (double)n, sum[1] / (double)n,
           sum[2] / (double)n, ltc_arena_high_water(&arena));
    free(pool_mem);
    free(mem);
    return isfinite(sum[0]) && isfinite(sum[1]) && isfinite(sum[2]) ? 0 : 1;
}
