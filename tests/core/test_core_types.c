/* tests/core/test_core_types.c -- the types the renderer takes as input, without the plugins, so the
 * constrained builds (Cortex-M, s390x, minimal) test them too: meshes (allocation, validation, bounds, the glTF
 * frame, the procedural UV sphere and tiled material), cameras (intrinsics, look-at, rays, projection,
 * validation) and the plugin registry (adding, finding, probing, loading through a fake plugin). */
#include <stdint.h>

#include "ltcir/camera.h"
#include "ltcir/mesh.h"
#include "ltcir/plugin.h"
#include "ltcir/texture.h"
#include "ltc_test.h"

static unsigned char mem_raw[(1 << 16) + 64];

static ltc_arena arena(void)
{
    ltc_arena a;
    ltc_arena_init(&a, ltc_test_align64(mem_raw), (size_t)1 << 16);
    return a;
}

static void t_mesh(void)
{
    ltc_arena a = arena();
    ltc_mesh m;
    ltc_error err;
    static const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 2, -1};
    static const uint32_t idx[3] = {0, 1, 2};
    float w[3], g[3];
    static const float gl[3] = {1.0f, 2.0f, 3.0f};
    CHECK(ltc_mesh_alloc(&m, &a, 3, 3, 1, 1, 0, 1, 1, &err) == LTC_OK);
    CHECK(ltc_arena_used(&a) == ltc_mesh_bytes(3, 3, 1, 1, 0, 1, 1));
    CHECK(m.normals && m.uvs && m.materials[0].roughness == 1.0f && m.materials[0].base_color_texture.image == -1);
    memcpy(m.positions, pos, sizeof pos);
    memcpy(m.indices, idx, sizeof idx);
    m.primitives[0].vertex_count = 3, m.primitives[0].index_count = 3;
    ltc_mesh_update_bounds(&m);
    CHECK(m.bbox_min[2] == -1.0f && m.bbox_max[1] == 2.0f);
    CHECK_MSG(ltc_mesh_validate(&m, &err) == LTC_OK, "%s", err.message);
    m.indices[1] = 3; /* out of range */
    CHECK(ltc_mesh_validate(&m, &err) != LTC_OK);
    m.indices[1] = 1;
    m.positions[4] = NAN;
    CHECK(ltc_mesh_validate(&m, &err) == LTC_ERR_NOT_FINITE);
    m.positions[4] = 0.0f;
    m.primitives[0].material = 5; /* no such material */
    CHECK(ltc_mesh_validate(&m, &err) != LTC_OK);
    /* glTF's Y up to the world's Z up and back */
    ltc_gltf_to_world(gl, w);
    CHECK(w[0] == 1.0f && w[1] == -3.0f && w[2] == 2.0f);
    ltc_world_to_gltf(w, g);
    CHECK(g[0] == gl[0] && g[1] == gl[1] && g[2] == gl[2]);
    CHECK(ltc_mesh_bytes(0xffffffffu, 0xffffffffu, 1, 1, 0, 1, 1) == SIZE_MAX || sizeof(size_t) > 4);
}

/* ltc_mesh_add_vertex_material: exact bytes (alone and after ltc_mesh_alloc), the 1s and flags it sets,
 * NULL / twice / a short arena refused with the arena and mesh unchanged; ltc_mesh_alloc leaves no vertex
 * material; ltc_mesh_validate checks the values and the flags */
static void t_vertex_material(void)
{
    static unsigned char other_raw[1024 + 64];
    ltc_arena a = arena();
    ltc_mesh m, before;
    ltc_error err;
    static const float pos[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
    static const uint32_t idx[6] = {0, 1, 2, 1, 3, 2};
    size_t used, need, k;
    uint32_t v;
    void *p;
    CHECK(ltc_mesh_vertex_material_bytes(0) == 0);
    CHECK(ltc_mesh_vertex_material_bytes(1) == 64 + 8);
    CHECK(ltc_mesh_vertex_material_bytes(5) == 128 + 40);
    CHECK(ltc_mesh_vertex_material_bytes(0xffffffffu) == SIZE_MAX || sizeof(size_t) > 4);
    /* two primitives: all four vertices, and an empty one */
    CHECK(ltc_mesh_alloc(&m, &a, 4, 6, 2, 1, 0, 1, 0, &err) == LTC_OK);
    CHECK(m.colors == NULL && m.roughness_metallic == NULL);
    CHECK(!m.primitives[0].has_colors && !m.primitives[0].has_roughness_metallic && !m.primitives[1].has_colors &&
          !m.primitives[1].has_roughness_metallic);
    memcpy(m.positions, pos, sizeof pos);
    memcpy(m.indices, idx, sizeof idx);
    m.primitives[0].vertex_count = 4, m.primitives[0].index_count = 6;
    m.primitives[1].first_vertex = 4, m.primitives[1].first_index = 6;
    CHECK_MSG(ltc_mesh_validate(&m, &err) == LTC_OK, "%s", err.message);
    /* a flag without its array */
    m.primitives[1].has_colors = 1;
    CHECK(ltc_mesh_validate(&m, &err) == LTC_ERR_FORMAT);
    CHECK_MSG(strstr(err.message, "primitive 1") && strstr(err.message, "has_colors"), "%s", err.message);
    m.primitives[1].has_colors = 0;
    m.primitives[0].has_roughness_metallic = 1;
    CHECK(ltc_mesh_validate(&m, &err) == LTC_ERR_FORMAT);
    CHECK_MSG(strstr(err.message, "primitive 0") && strstr(err.message, "roughness_metallic"), "%s", err.message);
    m.primitives[0].has_roughness_metallic = 0;
    /* after ltc_mesh_alloc the arrays start at the next 64-byte boundary: an arena at the same offset with one
     * byte less than that refuses, leaving arena and mesh as they were; with exactly that it fits */
    CHECK(ltc_arena_used(&a) == ltc_mesh_bytes(4, 6, 2, 1, 0, 1, 0));
    used = ltc_arena_used(&a);
    need = ltc_arena_next(used, 0, 0) + ltc_mesh_vertex_material_bytes(4);
    before = m;
    {
        ltc_arena small;
        ltc_arena_init(&small, ltc_test_align64(other_raw), need - 1);
        CHECK(ltc_arena_alloc(&small, used, 1, &p) == LTC_OK && ltc_arena_used(&small) == used);
        CHECK(ltc_mesh_add_vertex_material(&m, &small, &err) == LTC_ERR_NOMEM);
        CHECK(ltc_arena_used(&small) == used && memcmp(&m, &before, sizeof m) == 0);
        CHECK_MSG(strstr(err.message, "4 vertices") != NULL, "%s", err.message);
        CHECK(!m.primitives[0].has_colors && !m.primitives[1].has_roughness_metallic);
    }
    CHECK(ltc_mesh_add_vertex_material(NULL, &a, &err) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_mesh_add_vertex_material(&m, NULL, &err) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_arena_used(&a) == used);
    CHECK_MSG(ltc_mesh_add_vertex_material(&m, &a, &err) == LTC_OK, "%s", err.message);
    CHECK(ltc_arena_used(&a) == need);
    CHECK(m.colors && m.roughness_metallic);
    for (k = 0; m.colors && k < 16; k++)
        CHECK(m.colors[k] == 1.0f);
    for (k = 0; m.roughness_metallic && k < 8; k++)
        CHECK(m.roughness_metallic[k] == 1.0f);
    CHECK(m.primitives[0].has_colors && m.primitives[0].has_roughness_metallic && m.primitives[1].has_colors &&
          m.primitives[1].has_roughness_metallic);
    CHECK_MSG(ltc_mesh_validate(&m, &err) == LTC_OK, "%s", err.message);
    if (!m.colors || !m.roughness_metallic)
        return;
    /* a second time, or a mesh with either array: refused, nothing taken */
    CHECK(ltc_mesh_add_vertex_material(&m, &a, &err) == LTC_ERR_INVALID_ARG);
    CHECK_MSG(strstr(err.message, "already") != NULL, "%s", err.message);
    before = m;
    before.colors = NULL;
    CHECK(ltc_mesh_add_vertex_material(&before, &a, &err) == LTC_ERR_INVALID_ARG);
    before = m;
    before.roughness_metallic = NULL;
    CHECK(ltc_mesh_add_vertex_material(&before, &a, &err) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_arena_used(&a) == need);
    /* from offset 0: exactly the bytes, and no primitives is fine */
    {
        ltc_arena b;
        ltc_mesh bare;
        ltc_arena_init(&b, ltc_test_align64(other_raw), 1024);
        memset(&bare, 0, sizeof bare);
        bare.vertex_count = 5;
        CHECK(ltc_mesh_add_vertex_material(&bare, &b, &err) == LTC_OK);
        CHECK(ltc_arena_used(&b) == ltc_mesh_vertex_material_bytes(5));
        CHECK(bare.colors && bare.colors[19] == 1.0f && bare.roughness_metallic && bare.roughness_metallic[9] == 1.0f);
    }
    for (k = 0; k < 16; k++)
        m.colors[k] = 0.25f * (float)(k % 4u);
    for (v = 0; v < 4; v++)
        m.roughness_metallic[2 * v] = 0.5f, m.roughness_metallic[2 * v + 1] = 0.0f;
    CHECK(ltc_mesh_validate(&m, &err) == LTC_OK);
    /* non-finite values are named */
    m.colors[4 * 2 + 1] = NAN;
    CHECK(ltc_mesh_validate(&m, &err) == LTC_ERR_NOT_FINITE);
    CHECK_MSG(strstr(err.message, "vertex 2 colour") != NULL, "%s", err.message);
    m.colors[4 * 2 + 1] = 1.0f;
    m.roughness_metallic[2 * 3 + 1] = INFINITY;
    CHECK(ltc_mesh_validate(&m, &err) == LTC_ERR_NOT_FINITE);
    CHECK_MSG(strstr(err.message, "vertex 3 metallic") != NULL, "%s", err.message);
    m.roughness_metallic[2 * 3 + 1] = 0.0f;
    m.roughness_metallic[0] = -INFINITY;
    CHECK(ltc_mesh_validate(&m, &err) == LTC_ERR_NOT_FINITE);
    CHECK_MSG(strstr(err.message, "vertex 0 roughness") != NULL, "%s", err.message);
}

static void t_camera(void)
{
    ltc_camera cam;
    ltc_error err;
    float o[3], d[3], x, y, depth, p[3];
    memset(&cam, 0, sizeof cam);
    CHECK(ltc_camera_intrinsics(&cam, 100, 80, 1.0f, 0, 0, 0, 0, &err) == LTC_OK);
    CHECK_NEAR(cam.fx, 50.0 / tan(0.5), 1e-4, 1e-6);
    CHECK(cam.fy == cam.fx && cam.cx == 50.0f && cam.cy == 40.0f);
    CHECK(ltc_camera_intrinsics(&cam, 0, 80, 1.0f, 0, 0, 0, 0, &err) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_camera_intrinsics(&cam, 100, 80, 4.0f, 0, 0, 0, 0, &err) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_camera_intrinsics(&cam, 100, 80, 1.0f, 0, 0, 0, 0, &err) == LTC_OK);
    /* camera at (0, 0, 5) looking down -z (the identity rotation) */
    cam.c2w[0] = cam.c2w[5] = cam.c2w[10] = cam.c2w[15] = 1.0f;
    cam.c2w[11] = 5.0f;
    CHECK_MSG(ltc_camera_validate(&cam, &err) == LTC_OK, "%s", err.message);
    ltc_camera_ray(&cam, 50.0f, 40.0f, o, d); /* the principal point */
    CHECK(o[2] == 5.0f && fabs(d[0]) < 1e-7 && fabs(d[1]) < 1e-7 && d[2] == -1.0f);
    ltc_camera_ray(&cam, 75.5f, 10.5f, o, d); /* right and up of the centre: +x, +y */
    CHECK(d[0] > 0.0f && d[1] > 0.0f && fabs(d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - 1.0) < 1e-6);
    /* projecting a point on that ray gives the pixel back */
    p[0] = o[0] + 3.0f * d[0], p[1] = o[1] + 3.0f * d[1], p[2] = o[2] + 3.0f * d[2];
    CHECK(ltc_camera_project(&cam, p, &x, &y, &depth) == 1);
    CHECK_NEAR(x, 75.5, 1e-3, 0);
    CHECK_NEAR(y, 10.5, 1e-3, 0);
    p[2] = 6.0f; /* behind the camera */
    CHECK(ltc_camera_project(&cam, p, &x, &y, &depth) == 0);
    cam.c2w[0] = 2.0f; /* not a rotation */
    CHECK(ltc_camera_validate(&cam, &err) != LTC_OK);
    cam.c2w[0] = 1.0f;
    cam.c2w[14] = 0.5f; /* last row not 0 0 0 1 */
    CHECK(ltc_camera_validate(&cam, &err) != LTC_OK);
}

/* ltc_mesh_uv_sphere: exact bytes, the layout its header promises (poles, seam, normals, uvs), no degenerate
 * triangle, counter-clockwise from outside, a closed surface (its signed volume that of an inscribed
 * polyhedron), bad counts and a short arena refused */
static void t_uv_sphere(void)
{
    ltc_arena a = arena();
    ltc_mesh m;
    ltc_error err;
    const uint32_t R = 8, S = 16, row = S + 1;
    const float r = 2.0f;
    uint32_t i, j, t;
    double vol = 0.0, pi = 3.14159265358979323846;
    size_t bytes = ltc_mesh_uv_sphere_bytes(R, S, 2);
    CHECK(bytes == ltc_mesh_bytes(row * (R + 1), 6u * S * (R - 1), 1, 1, 2, 1, 1));
    CHECK_MSG(ltc_mesh_uv_sphere(&m, R, S, r, 2, &a, &err) == LTC_OK, "%s", err.message);
    CHECK_EQ_INT(ltc_arena_used(&a), bytes);
    CHECK_MSG(ltc_mesh_validate(&m, &err) == LTC_OK, "%s", err.message);
    CHECK_EQ_INT(m.vertex_count, (R + 1) * row);
    CHECK_EQ_INT(m.index_count / 3u, 2u * S * (R - 1));
    CHECK(m.primitive_count == 1 && m.primitives[0].material == 0 && m.primitives[0].has_normals &&
          m.primitives[0].has_uvs && m.material_count == 1 && m.texture_count == 2);
    CHECK(m.materials[0].roughness == 1.0f && m.textures[0].data == NULL);
    for (j = 0; j <= S; j++) { /* the poles exactly */
        const float *n = m.positions + 3u * j, *s_ = m.positions + 3u * (R * row + j);
        CHECK(n[0] == 0.0f && n[1] == 0.0f && n[2] == r && s_[0] == 0.0f && s_[1] == 0.0f && s_[2] == -r);
    }
    for (i = 0; i <= R; i++) {
        uint32_t v0 = i * row, vs = v0 + S;
        CHECK(memcmp(m.positions + 3u * v0, m.positions + 3u * vs, 3 * sizeof(float)) == 0); /* the seam */
        CHECK(memcmp(m.normals + 3u * v0, m.normals + 3u * vs, 3 * sizeof(float)) == 0);
        for (j = 0; j <= S; j++) {
            uint32_t v = i * row + j;
            const float *p = m.positions + 3u * v, *n = m.normals + 3u * v;
            double len = sqrt((double)p[0] * p[0] + (double)p[1] * p[1] + (double)p[2] * p[2]);
            CHECK_NEAR(len, r, 1e-6, 0);
            CHECK_NEAR(n[0] * r, p[0], 1e-6, 0);
            CHECK_NEAR(n[2] * r, p[2], 1e-6, 0);
            CHECK(m.uvs[2u * v] == (float)j / (float)S && m.uvs[2u * v + 1u] == (float)i / (float)R);
        }
    }
    CHECK_NEAR(m.positions[3u * (2u * row + 4u) + 1u], r * sin(pi * 2 / R) * sin(2 * pi * 4 / S), 1e-6, 0);
    for (t = 0; t < m.index_count / 3u; t++) {
        const float *v0 = m.positions + 3u * m.indices[3u * t], *v1 = m.positions + 3u * m.indices[3u * t + 1u],
                    *v2 = m.positions + 3u * m.indices[3u * t + 2u];
        double e1[3], e2[3], c[3], cen[3];
        int k;
        for (k = 0; k < 3; k++)
            e1[k] = (double)v1[k] - v0[k], e2[k] = (double)v2[k] - v0[k], cen[k] = ((double)v0[k] + v1[k] + v2[k]) / 3.0;
        c[0] = e1[1] * e2[2] - e1[2] * e2[1], c[1] = e1[2] * e2[0] - e1[0] * e2[2], c[2] = e1[0] * e2[1] - e1[1] * e2[0];
        CHECK_MSG(c[0] * cen[0] + c[1] * cen[1] + c[2] * cen[2] > 1e-4, "triangle %u degenerate or wound inwards",
                  (unsigned)t);
        vol += (v0[0] * ((double)v1[1] * v2[2] - (double)v1[2] * v2[1]) + v0[1] * ((double)v1[2] * v2[0] - (double)v1[0] * v2[2]) +
                v0[2] * ((double)v1[0] * v2[1] - (double)v1[1] * v2[0])) / 6.0;
    }
    CHECK_MSG(vol > 0.85 * 4.0 / 3.0 * pi * r * r * r && vol < 4.0 / 3.0 * pi * r * r * r, "volume %g", vol);
    /* refused */
    CHECK(ltc_mesh_uv_sphere_bytes(1, S, 0) == SIZE_MAX && ltc_mesh_uv_sphere_bytes(R, 2, 0) == SIZE_MAX);
    CHECK(ltc_mesh_uv_sphere_bytes(LTC_UV_SPHERE_MAX_RINGS + 1u, S, 0) == SIZE_MAX);
    CHECK(ltc_mesh_uv_sphere(&m, 1, S, r, 0, &a, &err) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_mesh_uv_sphere(&m, R, S, 0.0f, 0, &a, &err) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_mesh_uv_sphere(&m, R, S, NAN, 0, &a, &err) == LTC_ERR_INVALID_ARG);
    {
        static unsigned char small[4096 + 64];
        ltc_arena b;
        ltc_arena_init(&b, ltc_test_align64(small), ltc_mesh_uv_sphere_bytes(4, 8, 0) - 1u);
        CHECK(ltc_mesh_uv_sphere(&m, 4, 8, 1.0f, 0, &b, &err) == LTC_ERR_NOMEM && ltc_arena_used(&b) == 0);
        ltc_arena_init(&b, ltc_test_align64(small), ltc_mesh_uv_sphere_bytes(4, 8, 0));
        CHECK(ltc_mesh_uv_sphere(&m, 4, 8, 1.0f, 0, &b, &err) == LTC_OK);
    }
}

/* ltc_material_set_tiles: exact bytes, each tile's values exactly at its texels and inside it through the
 * texture lookup the G-buffer uses, the references and wrap modes, the checks */
static void t_tiles(void)
{
    static const ltc_material_tile tiles[6] = {{{0.8f, 0.1f, 0.1f}, 0.25f, 0.0f}, {{0.1f, 0.6f, 0.1f}, 0.6f, 0.0f},
                                               {{1.0f, 0.8f, 0.3f}, 0.35f, 1.0f}, {{0.1f, 0.1f, 0.7f}, 0.45f, 0.0f},
                                               {{0.5f, 0.5f, 0.5f}, 0.9f, 0.5f}, {{0.0f, 0.0f, 0.0f}, 0.1f, 0.2f}};
    ltc_arena a = arena(), ta;
    ltc_mesh m;
    ltc_error err;
    ltc_material *mt;
    ltc_material_tile bad = tiles[0];
    size_t before;
    uint32_t c, rr;
    CHECK(ltc_mesh_uv_sphere(&m, 4, 8, 1.0f, 2, &a, &err) == LTC_OK);
    strcpy(m.materials[0].name, "tiles");
    m.materials[0].base_color[0] = 0.5f;
    /* 3 x 2 tiles on 12 x 12 texels: 4 x 6 texels each, in an arena of exactly the predicted size */
    CHECK(ltc_arena_split(&a, ltc_material_tiles_bytes(12), &ta) == LTC_OK);
    CHECK_MSG(ltc_material_set_tiles(&m, 0, 0, tiles, 3, 2, 12, &ta, &err) == LTC_OK, "%s", err.message);
    CHECK_EQ_INT(ltc_arena_high_water(&ta), ltc_material_tiles_bytes(12));
    CHECK_MSG(ltc_mesh_validate(&m, &err) == LTC_OK, "%s", err.message);
    mt = &m.materials[0];
    CHECK(strcmp(mt->name, "tiles") == 0 && mt->base_color[0] == 1.0f && mt->roughness == 1.0f && mt->metallic == 1.0f);
    CHECK(mt->base_color_texture.image == 0 && mt->metallic_roughness_texture.image == 1 &&
          mt->normal_texture.image == -1);
    CHECK(mt->base_color_texture.wrap_s == LTC_WRAP_REPEAT && mt->base_color_texture.wrap_t == LTC_WRAP_CLAMP_TO_EDGE);
    CHECK(m.textures[0].width == 12 && m.textures[0].channels == 3 && m.textures[0].encoding == LTC_IMAGE_LINEAR);
    for (rr = 0; rr < 2; rr++)
        for (c = 0; c < 3; c++) {
            const ltc_material_tile *t = &tiles[rr * 3 + c];
            float bc[4], q[4], u0 = (float)c / 3.0f, v0 = (float)rr / 2.0f;
            /* the tile's corners just inside (half a texel plus a little from its borders) and its centre */
            float us[3] = {u0 + 0.55f / 12.0f, u0 + 1.0f / 6.0f, u0 + 1.0f / 3.0f - 0.55f / 12.0f};
            float vs[3] = {v0 + 0.55f / 12.0f, v0 + 0.25f, v0 + 0.5f - 0.55f / 12.0f};
            int x, y;
            CHECK(m.textures[0].data[3u * ((rr * 6u + 5u) * 12u + c * 4u)] == t->base_color[0]);
            for (y = 0; y < 3; y++)
                for (x = 0; x < 3; x++) {
                    ltc_texture_sample(&m.textures[0], (ltc_wrap_mode)mt->base_color_texture.wrap_s,
                                       (ltc_wrap_mode)mt->base_color_texture.wrap_t, us[x], vs[y], bc);
                    ltc_texture_sample(&m.textures[1], (ltc_wrap_mode)mt->metallic_roughness_texture.wrap_s,
                                       (ltc_wrap_mode)mt->metallic_roughness_texture.wrap_t, us[x], vs[y], q);
                    CHECK_MSG(bc[0] == t->base_color[0] && bc[1] == t->base_color[1] && bc[2] == t->base_color[2] &&
                                  q[1] == t->roughness && q[2] == t->metallic,
                              "tile (%u, %u) at uv (%g, %g)", (unsigned)rr, (unsigned)c, (double)us[x], (double)vs[y]);
                }
        }
    before = ltc_arena_used(&a);
    CHECK(ltc_material_set_tiles(&m, 0, 0, tiles, 3, 2, 10, &a, &err) == LTC_ERR_INVALID_ARG); /* 10 % 3 */
    CHECK(ltc_material_set_tiles(&m, 1, 0, tiles, 3, 2, 12, &a, &err) == LTC_ERR_INVALID_ARG); /* no material 1 */
    CHECK(ltc_material_set_tiles(&m, 0, 1, tiles, 3, 2, 12, &a, &err) == LTC_ERR_INVALID_ARG); /* one slot left */
    CHECK(ltc_material_set_tiles(&m, 0, 0, tiles, 0, 2, 12, &a, &err) == LTC_ERR_INVALID_ARG);
    bad.roughness = NAN;
    CHECK(ltc_material_set_tiles(&m, 0, 0, &bad, 1, 1, 12, &a, &err) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_arena_used(&a) == before);
    {
        ltc_arena b;
        static unsigned char small[4096 + 64];
        ltc_arena_init(&b, ltc_test_align64(small), ltc_material_tiles_bytes(12) - 1u);
        CHECK(ltc_material_set_tiles(&m, 0, 0, tiles, 3, 2, 12, &b, &err) == LTC_ERR_NOMEM && ltc_arena_used(&b) == 0);
    }
}

/* ltc_camera_look_at: a valid rigid camera at the eye whose centre ray meets the target, world +Z up in the
 * image (+Y looking straight down), and the refusals */
static void t_look_at(void)
{
    static const float eye[3] = {3.0f, -2.0f, 1.5f}, target[3] = {0.1f, 0.2f, -0.3f}, down[3] = {0.0f, 0.0f, 5.0f},
                       origin[3] = {0.0f, 0.0f, 0.0f};
    const float bad[3] = {NAN, 0.0f, 0.0f};
    ltc_camera cam;
    ltc_error err;
    float x, y, depth, o[3], d[3], above[3];
    double len;
    memset(&cam, 0, sizeof cam);
    CHECK_MSG(ltc_camera_look_at(&cam, 64, 48, 0.6981317f, eye, target, &err) == LTC_OK, "%s", err.message);
    CHECK_MSG(ltc_camera_validate(&cam, &err) == LTC_OK, "%s", err.message);
    CHECK(cam.width == 64 && cam.height == 48 && cam.cx == 32.0f && cam.cy == 24.0f);
    CHECK_NEAR(cam.fx, 32.0 / tan(0.5 * 0.6981317), 1e-3, 1e-6);
    CHECK(cam.c2w[3] == eye[0] && cam.c2w[7] == eye[1] && cam.c2w[11] == eye[2] && cam.c2w[15] == 1.0f);
    CHECK(ltc_camera_project(&cam, target, &x, &y, &depth) == 1);
    len = sqrt(2.9 * 2.9 + 2.2 * 2.2 + 1.8 * 1.8);
    CHECK_NEAR(x, 32.0, 1e-3, 0);
    CHECK_NEAR(y, 24.0, 1e-3, 0);
    CHECK_NEAR(depth, len, 1e-4, 1e-5);
    ltc_camera_ray(&cam, 32.0f, 24.0f, o, d);
    CHECK_NEAR(d[0], -2.9 / len, 1e-6, 0);
    CHECK_NEAR(d[2], -1.8 / len, 1e-6, 0);
    CHECK(cam.c2w[8] == 0.0f && cam.c2w[9] > 0.0f); /* right is horizontal, up has +Z */
    above[0] = target[0], above[1] = target[1], above[2] = target[2] + 0.5f; /* above the target: higher in the image */
    CHECK(ltc_camera_project(&cam, above, &x, &y, &depth) == 1 && y < 24.0f);
    CHECK_MSG(ltc_camera_look_at(&cam, 16, 16, 1.0f, down, origin, &err) == LTC_OK, "%s", err.message);
    CHECK_MSG(ltc_camera_validate(&cam, &err) == LTC_OK, "%s", err.message);
    CHECK(cam.c2w[5] == 1.0f && cam.c2w[10] == 1.0f); /* up' = +Y, back = +Z */
    CHECK(ltc_camera_look_at(&cam, 16, 16, 1.0f, eye, eye, &err) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_camera_look_at(&cam, 16, 16, 1.0f, bad, origin, &err) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_camera_look_at(&cam, 16, 16, 4.0f, eye, origin, &err) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_camera_look_at(&cam, 0, 16, 1.0f, eye, origin, &err) == LTC_ERR_INVALID_ARG);
}

/* a fake plugin: "fake" files start with FAKE and load as a 1x1 image of their second byte's value */
static int fake_probe(void *user, const void *head, size_t n, const char *hint)
{
    (void)user, (void)hint;
    return n >= 4 && memcmp(head, "FAKE", 4) == 0 ? 100 : 0;
}

static ltc_status fake_load(void *user, const void *data, size_t size, const ltc_load_options *opt, ltc_arena *arena,
                            ltc_asset *out, ltc_error *err)
{
    ltc_status st;
    (void)user, (void)opt;
    if (size < 5)
        return ltc_error_set(err, LTC_ERR_FORMAT, "fake: truncated (%zu bytes)", size);
    memset(out, 0, sizeof *out);
    out->kind = LTC_ASSET_IMAGE;
    memcpy(out->format, "fake", 5);
    if ((st = ltc_image_alloc(&out->image, arena, 1, 1, 1, err)) != LTC_OK)
        return st;
    out->image.data[0] = (float)((const unsigned char *)data)[4];
    return LTC_OK;
}

static void t_registry(void)
{
    static ltc_plugin fake, other, dup;
    ltc_registry reg;
    ltc_arena a = arena();
    ltc_asset asset;
    ltc_error err;
    unsigned k;
    memset(&fake, 0, sizeof fake);
    fake.version = LTC_PLUGIN_ABI_VERSION;
    fake.name = "fake";
    fake.kinds = LTC_ASSET_IMAGE;
    fake.probe = fake_probe;
    fake.load_memory = fake_load;
    other = fake;
    other.name = "other";
    dup = fake;
    ltc_registry_init(&reg);
    CHECK(reg.count == 0 && ltc_registry_find(&reg, "fake") == NULL);
    CHECK_MSG(ltc_registry_add(&reg, &fake, &err) == LTC_OK, "%s", err.message);
    CHECK(ltc_registry_add(&reg, &dup, &err) == LTC_ERR_INVALID_ARG); /* the name is taken */
    dup.version = LTC_PLUGIN_ABI_VERSION + 1;
    dup.name = "newer";
    CHECK(ltc_registry_add(&reg, &dup, &err) == LTC_ERR_VERSION);
    CHECK(ltc_registry_add(&reg, &other, &err) == LTC_OK);
    CHECK(ltc_registry_find(&reg, "other") == &other);
    /* ties go to the one registered first */
    CHECK(ltc_registry_probe(&reg, "FAKE!", 5, NULL, 0) == &fake);
    CHECK(ltc_registry_probe(&reg, "JUNK!", 5, NULL, 0) == NULL);
    CHECK(ltc_registry_probe(&reg, "FAKE!", 5, NULL, LTC_ASSET_MESH) == NULL);
    CHECK(ltc_registry_load_memory(&reg, "FAKE*", 5, "x.fake", NULL, &a, &asset, &err) == LTC_OK);
    CHECK(asset.kind == LTC_ASSET_IMAGE && asset.image.data[0] == (float)'*');
    CHECK(ltc_registry_load_memory(&reg, "NOPE!", 5, "x.nope", NULL, &a, &asset, &err) == LTC_ERR_UNSUPPORTED);
    CHECK(strstr(err.message, "x.nope") != NULL);
    CHECK(ltc_registry_load_memory(&reg, "FAKE", 4, "x.fake", NULL, &a, &asset, &err) == LTC_ERR_FORMAT);
    /* the registry is full at LTC_REGISTRY_MAX */
    {
        static ltc_plugin many[LTC_REGISTRY_MAX];
        static char names[LTC_REGISTRY_MAX][8];
        ltc_status last = LTC_OK;
        for (k = 0; k < LTC_REGISTRY_MAX; k++) {
            many[k] = fake;
            names[k][0] = 'p', names[k][1] = (char)('a' + k), names[k][2] = '\0';
            many[k].name = names[k];
            last = ltc_registry_add(&reg, &many[k], &err);
            if (last != LTC_OK)
                break;
        }
        CHECK(last == LTC_ERR_LIMIT && reg.count == LTC_REGISTRY_MAX);
    }
}

LTC_TEST_MAIN({"mesh", t_mesh}, {"vertex_material", t_vertex_material}, {"uv_sphere", t_uv_sphere}, {"tiles", t_tiles}, {"camera", t_camera},
              {"look_at", t_look_at}, {"registry", t_registry})
