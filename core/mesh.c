/* core/mesh.c -- triangle meshes with glTF materials in arena memory; validation; glTF <-> world frame. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "ltcir/mesh.h"
#include "ltcir/texture.h"

void ltc_material_default(ltc_material *m)
{
    ltc_texture_ref none;
    none.image = -1;
    none.wrap_s = none.wrap_t = LTC_WRAP_REPEAT;
    none.texcoord = 0;
    memset(m, 0, sizeof *m);
    m->base_color[0] = m->base_color[1] = m->base_color[2] = m->base_color[3] = 1.0f;
    m->metallic = 1.0f;
    m->roughness = 1.0f;
    m->normal_scale = 1.0f;
    m->alpha_cutoff = 0.5f;
    m->alpha_mode = LTC_ALPHA_OPAQUE;
    m->base_color_texture = none;
    m->metallic_roughness_texture = none;
    m->normal_texture = none;
    m->occlusion_texture = none;
    m->emissive_texture = none;
}

static size_t add_cost(size_t at, size_t count, size_t elem)
{
    if (at == SIZE_MAX || (elem && count > SIZE_MAX / elem))
        return SIZE_MAX;
    return at + ltc_arena_cost(at, count * elem, 0) ;
}

size_t ltc_mesh_bytes(uint32_t vertices, uint32_t indices, uint32_t primitives, uint32_t materials,
                      uint32_t textures, int with_normals, int with_uvs)
{
    size_t at = 0;
    at = add_cost(at, (size_t)vertices * 3u, sizeof(float));
    if (with_normals)
        at = add_cost(at, (size_t)vertices * 3u, sizeof(float));
    if (with_uvs)
        at = add_cost(at, (size_t)vertices * 2u, sizeof(float));
    at = add_cost(at, indices, sizeof(uint32_t));
    at = add_cost(at, primitives, sizeof(ltc_primitive));
    at = add_cost(at, materials, sizeof(ltc_material));
    at = add_cost(at, textures, sizeof(ltc_image));
    return at;
}

ltc_status ltc_mesh_alloc(ltc_mesh *mesh, ltc_arena *arena, uint32_t vertices, uint32_t indices,
                          uint32_t primitives, uint32_t materials, uint32_t textures, int with_normals,
                          int with_uvs, ltc_error *err)
{
    ltc_status s;
    void *p;
    uint32_t i;
    if (!mesh || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "mesh alloc: NULL mesh or arena");
    memset(mesh, 0, sizeof *mesh);
#define LTC__MESH_ALLOC(field, count, type)                                                              \
    do {                                                                                                \
        p = NULL;                                                                                       \
        s = ltc_arena_calloc(arena, (count), sizeof(type), 0, &p);                                      \
        if (s != LTC_OK)                                                                                \
            return ltc_error_set(err, s, "mesh alloc: %s (%zu x %zu bytes) does not fit the arena",     \
                                 #field, (size_t)(count), sizeof(type));                               \
        mesh->field = (type *)p;                                                                        \
    } while (0)
    LTC__MESH_ALLOC(positions, (size_t)vertices * 3u, float);
    if (with_normals)
        LTC__MESH_ALLOC(normals, (size_t)vertices * 3u, float);
    if (with_uvs)
        LTC__MESH_ALLOC(uvs, (size_t)vertices * 2u, float);
    LTC__MESH_ALLOC(indices, indices, uint32_t);
    LTC__MESH_ALLOC(primitives, primitives, ltc_primitive);
    LTC__MESH_ALLOC(materials, materials, ltc_material);
    LTC__MESH_ALLOC(textures, textures, ltc_image);
#undef LTC__MESH_ALLOC
    for (i = 0; i < materials; i++)
        ltc_material_default(&mesh->materials[i]);
    for (i = 0; i < primitives; i++)
        mesh->primitives[i].material = -1;
    mesh->vertex_count = vertices;
    mesh->index_count = indices;
    mesh->primitive_count = primitives;
    mesh->material_count = materials;
    mesh->texture_count = textures;
    return LTC_OK;
}

void ltc_mesh_update_bounds(ltc_mesh *mesh)
{
    uint32_t v;
    int k;
    for (k = 0; k < 3; k++)
        mesh->bbox_min[k] = mesh->bbox_max[k] = 0.0f;
    if (!mesh->positions || mesh->vertex_count == 0)
        return;
    for (k = 0; k < 3; k++)
        mesh->bbox_min[k] = mesh->bbox_max[k] = mesh->positions[k];
    for (v = 1; v < mesh->vertex_count; v++)
        for (k = 0; k < 3; k++) {
            float x = mesh->positions[3u * v + (unsigned)k];
            if (x < mesh->bbox_min[k])
                mesh->bbox_min[k] = x;
            if (x > mesh->bbox_max[k])
                mesh->bbox_max[k] = x;
        }
}

static int tex_ok(const ltc_texture_ref *t, uint32_t n)
{
    return t->image == -1 || (t->image >= 0 && (uint32_t)t->image < n);
}

ltc_status ltc_mesh_validate(const ltc_mesh *mesh, ltc_error *err)
{
    uint32_t i, p;
    uint64_t next_index = 0, next_vertex = 0;
    if (!mesh)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "mesh: NULL");
    if (mesh->index_count % 3u)
        return ltc_error_set(err, LTC_ERR_FORMAT, "mesh: %lu indices is not a multiple of 3",
                             (unsigned long)mesh->index_count);
    if ((mesh->vertex_count && !mesh->positions) || (mesh->index_count && !mesh->indices) ||
        (mesh->primitive_count && !mesh->primitives) || (mesh->material_count && !mesh->materials) ||
        (mesh->texture_count && !mesh->textures))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "mesh: NULL array with a non-zero count");
    for (i = 0; i < mesh->index_count; i++)
        if (mesh->indices[i] >= mesh->vertex_count)
            return ltc_error_set(err, LTC_ERR_FORMAT, "mesh: index %lu = %lu out of range (%lu vertices)",
                                 (unsigned long)i, (unsigned long)mesh->indices[i], (unsigned long)mesh->vertex_count);
    for (i = 0; i < 3u * mesh->vertex_count; i++) {
        float x = mesh->positions[i];
        if (x != x || x - x != 0.0f)
            return ltc_error_set(err, LTC_ERR_NOT_FINITE, "mesh: vertex %lu position is not finite",
                                 (unsigned long)(i / 3u));
    }
    for (p = 0; p < mesh->primitive_count; p++) {
        const ltc_primitive *pr = &mesh->primitives[p];
        if (pr->first_index != next_index || pr->first_vertex != next_vertex || pr->index_count % 3u)
            return ltc_error_set(err, LTC_ERR_FORMAT, "mesh: primitive %lu ranges out of order", (unsigned long)p);
        next_index += pr->index_count;
        next_vertex += pr->vertex_count;
        if (next_index > mesh->index_count || next_vertex > mesh->vertex_count)
            return ltc_error_set(err, LTC_ERR_FORMAT, "mesh: primitive %lu exceeds the arrays", (unsigned long)p);
        for (i = pr->first_index; i < pr->first_index + pr->index_count; i++)
            if (mesh->indices[i] < pr->first_vertex || mesh->indices[i] >= pr->first_vertex + pr->vertex_count)
                return ltc_error_set(err, LTC_ERR_FORMAT, "mesh: primitive %lu index %lu outside its vertices",
                                     (unsigned long)p, (unsigned long)(i - pr->first_index));
        if (pr->material < -1 || (pr->material >= 0 && (uint32_t)pr->material >= mesh->material_count))
            return ltc_error_set(err, LTC_ERR_FORMAT, "mesh: primitive %lu material %d out of range", (unsigned long)p,
                                 (int)pr->material);
    }
    if (mesh->primitive_count && (next_index != mesh->index_count || next_vertex != mesh->vertex_count))
        return ltc_error_set(err, LTC_ERR_FORMAT, "mesh: primitives do not cover the arrays");
    for (i = 0; i < mesh->material_count; i++) {
        const ltc_material *m = &mesh->materials[i];
        uint32_t n = mesh->texture_count;
        if (!tex_ok(&m->base_color_texture, n) || !tex_ok(&m->metallic_roughness_texture, n) ||
            !tex_ok(&m->normal_texture, n) || !tex_ok(&m->occlusion_texture, n) ||
            !tex_ok(&m->emissive_texture, n))
            return ltc_error_set(err, LTC_ERR_FORMAT, "mesh: material %lu texture reference out of range",
                                 (unsigned long)i);
    }
    return LTC_OK;
}

void ltc_gltf_to_world(const float in[3], float out[3])
{
    float x = in[0], y = in[1], z = in[2];
    out[0] = x;
    out[1] = -z;
    out[2] = y;
}

void ltc_world_to_gltf(const float in[3], float out[3])
{
    float x = in[0], y = in[1], z = in[2];
    out[0] = x;
    out[1] = z;
    out[2] = -y;
}
