/* core/scene.c -- a mesh ready for rays: its BVH, the primitive of each triangle, its scale
 * (include/ltcir/scene.h). */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "ltcir/scene.h"
#include "scene_internal.h"

size_t ltc_scene_bytes(const ltc_mesh *mesh)
{
    size_t at, n;
    if (!mesh || mesh->index_count == 0 || mesh->index_count % 3u)
        return SIZE_MAX;
    n = mesh->index_count / 3u;
    at = ltc_arena_cost(0, n * sizeof(uint32_t), 0);
    return ltc__bvh_bytes_at(at, (uint32_t)n);
}

ltc_status ltc_scene_build(ltc_scene *scene, const ltc_mesh *mesh, ltc_arena *arena, ltc_error *err)
{
    ltc_arena_mark mark;
    ltc_error e1;
    ltc_status st;
    uint32_t *tp, n, t, p;
    float lo[3], hi[3], ext = 0.0f, d2 = 0.0f;
    int k;
    if (!scene || !mesh || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "scene: NULL argument");
    ltc_error_clear(&e1);
    if (ltc_mesh_validate(mesh, &e1) != LTC_OK)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "scene: invalid mesh: %s", e1.message);
    if (mesh->index_count == 0)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "scene: the mesh has no triangles");
    n = mesh->index_count / 3u;
    mark = ltc_arena_save(arena);
    st = ltc_arena_alloc_array(arena, n, sizeof(uint32_t), 0, (void **)&tp);
    if (st == LTC_OK)
        st = ltc_bvh_build(&scene->bvh, mesh->positions, mesh->vertex_count, mesh->indices, n, arena, &e1);
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        if (st != LTC_ERR_NOMEM)
            return ltc_error_set(err, st, "scene: %s", e1.message);
        return ltc_error_set(err, st, "scene: %lu triangles need %zu arena bytes", (unsigned long)n, ltc_scene_bytes(mesh));
    }
    for (t = 0; t < n; t++)
        tp[t] = LTC_SCENE_NO_PRIMITIVE;
    for (p = 0; p < mesh->primitive_count; p++) {
        const ltc_primitive *pr = &mesh->primitives[p];
        for (t = pr->first_index / 3u; t < (pr->first_index + pr->index_count) / 3u; t++)
            tp[t] = p;
    }
    /* bounding box of the triangles' vertices */
    for (k = 0; k < 3; k++)
        lo[k] = hi[k] = mesh->positions[3u * (size_t)mesh->indices[0] + (unsigned)k];
    for (t = 0; t < 3u * n; t++)
        for (k = 0; k < 3; k++) {
            float x = mesh->positions[3u * (size_t)mesh->indices[t] + (unsigned)k];
            lo[k] = x < lo[k] ? x : lo[k];
            hi[k] = x > hi[k] ? x : hi[k];
        }
    for (k = 0; k < 3; k++)
        ext = hi[k] - lo[k] > ext ? hi[k] - lo[k] : ext;
    for (k = 0; k < 3 && ext > 0.0f; k++) /* relative to the largest extent: no overflow */
        d2 += ((hi[k] - lo[k]) / ext) * ((hi[k] - lo[k]) / ext);
    scene->mesh = mesh;
    scene->triangle_primitive = tp;
    scene->scale = ext * sqrtf(d2);
    return LTC_OK;
}
