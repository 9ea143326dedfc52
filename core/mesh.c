/* core/mesh.c -- triangle meshes with glTF materials in arena memory; validation; glTF <-> world frame. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "ltcir/mesh.h"
#include "ltcir/texture.h"
#include "internal.h"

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

size_t ltc_mesh_vertex_material_bytes(uint32_t vertices)
{
    size_t at = 0;
    at = add_cost(at, vertices, 4u * sizeof(float));
    at = add_cost(at, vertices, 2u * sizeof(float));
    return at;
}

ltc_status ltc_mesh_add_vertex_material(ltc_mesh *mesh, ltc_arena *arena, ltc_error *err)
{
    ltc_arena_mark mark;
    float *colors = NULL, *rm = NULL;
    size_t v, n;
    uint32_t p;
    if (!mesh || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "vertex material: NULL mesh or arena");
    if (mesh->colors || mesh->roughness_metallic)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "vertex material: the mesh already has %s",
                             mesh->colors ? "vertex colours" : "vertex roughness / metallic");
    if (mesh->primitive_count && !mesh->primitives)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "vertex material: NULL primitives with a non-zero count");
    n = mesh->vertex_count;
    mark = ltc_arena_save(arena);
    if (ltc_arena_alloc_array(arena, n, 4u * sizeof(float), 0, (void **)&colors) != LTC_OK ||
        ltc_arena_alloc_array(arena, n, 2u * sizeof(float), 0, (void **)&rm) != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return ltc_error_set(err, LTC_ERR_NOMEM, "vertex material: %lu vertices need %zu arena bytes",
                             (unsigned long)mesh->vertex_count, ltc_mesh_vertex_material_bytes(mesh->vertex_count));
    }
    for (v = 0; v < 4u * n; v++)
        colors[v] = 1.0f;
    for (v = 0; v < 2u * n; v++)
        rm[v] = 1.0f;
    mesh->colors = colors;
    mesh->roughness_metallic = rm;
    for (p = 0; p < mesh->primitive_count; p++)
        mesh->primitives[p].has_colors = mesh->primitives[p].has_roughness_metallic = 1u;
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
    size_t k;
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
    if (mesh->colors)
        for (k = 0; k < 4u * (size_t)mesh->vertex_count; k++) {
            float x = mesh->colors[k];
            if (x != x || x - x != 0.0f)
                return ltc_error_set(err, LTC_ERR_NOT_FINITE, "mesh: vertex %lu colour is not finite",
                                     (unsigned long)(k / 4u));
        }
    if (mesh->roughness_metallic)
        for (k = 0; k < 2u * (size_t)mesh->vertex_count; k++) {
            float x = mesh->roughness_metallic[k];
            if (x != x || x - x != 0.0f)
                return ltc_error_set(err, LTC_ERR_NOT_FINITE, "mesh: vertex %lu %s is not finite",
                                     (unsigned long)(k / 2u), k % 2u ? "metallic" : "roughness");
        }
    for (p = 0; p < mesh->primitive_count; p++) {
        const ltc_primitive *pr = &mesh->primitives[p];
        if ((pr->has_colors && !mesh->colors) || (pr->has_roughness_metallic && !mesh->roughness_metallic))
            return ltc_error_set(err, LTC_ERR_FORMAT, "mesh: primitive %lu has_%s set without the mesh's array",
                                 (unsigned long)p, pr->has_colors && !mesh->colors ? "colors" : "roughness_metallic");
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

/* ---- procedural meshes and materials -------------------------------------------------------------------- */

static int uv_sphere_counts(uint32_t rings, uint32_t segments, uint32_t *vertices, uint32_t *indices)
{
    if (rings < 2u || rings > LTC_UV_SPHERE_MAX_RINGS || segments < 3u || segments > LTC_UV_SPHERE_MAX_SEGMENTS)
        return 0;
    *vertices = (rings + 1u) * (segments + 1u);
    *indices = 6u * segments * (rings - 1u); /* 2 segments (rings - 1) triangles */
    return 1;
}

size_t ltc_mesh_uv_sphere_bytes(uint32_t rings, uint32_t segments, uint32_t textures)
{
    uint32_t nv, ni;
    if (!uv_sphere_counts(rings, segments, &nv, &ni))
        return SIZE_MAX;
    return ltc_mesh_bytes(nv, ni, 1, 1, textures, 1, 1);
}

ltc_status ltc_mesh_uv_sphere(ltc_mesh *mesh, uint32_t rings, uint32_t segments, float radius, uint32_t textures,
                              ltc_arena *arena, ltc_error *err)
{
    uint32_t nv, ni, i, j, k = 0, row = segments + 1u;
    ltc_arena_mark mark;
    ltc_status st;
    if (!mesh || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "uv sphere: NULL mesh or arena");
    if (!uv_sphere_counts(rings, segments, &nv, &ni))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "uv sphere: %lu rings (2..%u) x %lu segments (3..%u)",
                             (unsigned long)rings, LTC_UV_SPHERE_MAX_RINGS, (unsigned long)segments,
                             LTC_UV_SPHERE_MAX_SEGMENTS);
    if (!(radius > 0.0f) || radius - radius != 0.0f)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "uv sphere: radius %g is not finite and positive", (double)radius);
    mark = ltc_arena_save(arena);
    if ((st = ltc_mesh_alloc(mesh, arena, nv, ni, 1, 1, textures, 1, 1, err)) != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return st;
    }
    for (i = 0; i <= rings; i++) {
        float th = LTC__PI_F * (float)i / (float)rings, st_ = sinf(th), ct = cosf(th);
        if (i == 0 || i == rings) /* the poles exactly */
            st_ = 0.0f, ct = i == 0 ? 1.0f : -1.0f;
        for (j = 0; j <= segments; j++) {
            uint32_t v = i * row + j;
            float *n = mesh->normals + 3u * (size_t)v, *p = mesh->positions + 3u * (size_t)v;
            int c;
            if (j == segments) { /* the seam: column 0 again, bit for bit */
                memcpy(n, n - 3u * (size_t)segments, 3 * sizeof(float));
            } else {
                float ph = 2.0f * LTC__PI_F * (float)j / (float)segments;
                n[0] = st_ * cosf(ph), n[1] = st_ * sinf(ph), n[2] = ct;
            }
            for (c = 0; c < 3; c++)
                p[c] = radius * n[c];
            mesh->uvs[2u * (size_t)v] = (float)j / (float)segments;
            mesh->uvs[2u * (size_t)v + 1u] = (float)i / (float)rings;
        }
    }
    for (i = 0; i < rings; i++)
        for (j = 0; j < segments; j++) {
            uint32_t a0 = i * row + j, a1 = a0 + 1u, b0 = a0 + row, b1 = b0 + 1u;
            if (i > 0) { /* a0 b0 a1: not at the +Z pole, where a0 and a1 are the same point */
                mesh->indices[k++] = a0, mesh->indices[k++] = b0, mesh->indices[k++] = a1;
            }
            if (i + 1u < rings) { /* a1 b0 b1 (a0 b0 b1 at the pole): not at the -Z pole */
                mesh->indices[k++] = i > 0 ? a1 : a0, mesh->indices[k++] = b0, mesh->indices[k++] = b1;
            }
        }
    mesh->primitives[0].vertex_count = nv;
    mesh->primitives[0].index_count = ni;
    mesh->primitives[0].material = 0;
    mesh->primitives[0].has_normals = mesh->primitives[0].has_uvs = 1;
    ltc_mesh_update_bounds(mesh);
    return LTC_OK;
}

size_t ltc_material_tiles_bytes(uint32_t size)
{
    size_t one = ltc_image_bytes(size, size, 3);
    return one == SIZE_MAX ? SIZE_MAX : ltc_arena_next(one, one, 0);
}

ltc_status ltc_material_set_tiles(ltc_mesh *mesh, uint32_t material, uint32_t first_texture,
                                  const ltc_material_tile *tiles, uint32_t cols, uint32_t rows, uint32_t size,
                                  ltc_arena *arena, ltc_error *err)
{
    ltc_image base, mr;
    ltc_material *m;
    char name[LTC_MESH_NAME_MAX];
    ltc_arena_mark mark;
    ltc_status st;
    uint32_t x, y, k;
    if (!mesh || !tiles || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "tiles: NULL mesh, tiles or arena");
    if (material >= mesh->material_count || first_texture >= mesh->texture_count ||
        mesh->texture_count - first_texture < 2u)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                             "tiles: material %lu of %lu, texture slots %lu and %lu of %lu", (unsigned long)material,
                             (unsigned long)mesh->material_count, (unsigned long)first_texture,
                             (unsigned long)first_texture + 1ul, (unsigned long)mesh->texture_count);
    if (cols == 0 || rows == 0 || size == 0 || size % cols || size % rows || size > 65535u)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "tiles: %lux%lu tiles on %lux%lu texels (a multiple of both, "
                             "at most 65535)",
                             (unsigned long)cols, (unsigned long)rows, (unsigned long)size, (unsigned long)size);
    for (k = 0; k < cols * rows; k++) {
        const ltc_material_tile *t = &tiles[k];
        float s = t->base_color[0] + t->base_color[1] + t->base_color[2] + t->roughness + t->metallic;
        if (s - s != 0.0f)
            return ltc_error_set(err, LTC_ERR_INVALID_ARG, "tiles: tile %lu has a non-finite value", (unsigned long)k);
    }
    mark = ltc_arena_save(arena);
    if ((st = ltc_image_alloc(&base, arena, size, size, 3, err)) != LTC_OK ||
        (st = ltc_image_alloc(&mr, arena, size, size, 3, err)) != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return st;
    }
    for (y = 0; y < size; y++)
        for (x = 0; x < size; x++) {
            const ltc_material_tile *t = &tiles[(y / (size / rows)) * cols + x / (size / cols)];
            float *b = base.data + 3u * ((size_t)y * size + x), *q = mr.data + 3u * ((size_t)y * size + x);
            b[0] = t->base_color[0], b[1] = t->base_color[1], b[2] = t->base_color[2];
            q[0] = 0.0f, q[1] = t->roughness, q[2] = t->metallic;
        }
    base.encoding = mr.encoding = LTC_IMAGE_LINEAR;
    mesh->textures[first_texture] = base;
    mesh->textures[first_texture + 1u] = mr;
    m = &mesh->materials[material];
    memcpy(name, m->name, sizeof name);
    ltc_material_default(m); /* factors 1: the textures are the values */
    memcpy(m->name, name, sizeof name);
    m->base_color_texture.image = (int32_t)first_texture;
    m->metallic_roughness_texture.image = (int32_t)(first_texture + 1u);
    m->base_color_texture.wrap_t = m->metallic_roughness_texture.wrap_t = LTC_WRAP_CLAMP_TO_EDGE;
    return LTC_OK;
}
