/* tests/scene/test_scene.c -- the scene module on procedural meshes (no files): BVH closest hits and
 * occlusion against brute force, watertightness on closed meshes, the G-buffer's geometry, materials and
 * normal maps, the spherical-triangle sampler, visibility against brute-force rays, convex meshes fully
 * visible, bitwise determinism across ports, exact arena sizes, bad input. */
#include "scene_test.h"

/* ---- BVH ------------------------------------------------------------------------------------------------ */

/* structure: leaves of <= 4 triangles holding every non-degenerate triangle once, boxes nested */
static void check_structure(const ltc_bvh *b, const ltc_mesh *m, ltc_arena *a)
{
    uint32_t i, *seen, total = 0;
    ltc_arena_mark mk = ltc_arena_save(a);
    CHECK(ltc_arena_calloc(a, b->triangle_count, sizeof(uint32_t), 0, (void **)&seen) == LTC_OK);
    CHECK(b->node_count >= 1 && b->node_count <= 2u * b->triangle_count - 1u);
    CHECK(b->depth <= LTC_BVH_MAX_DEPTH);
    for (i = 0; i < b->node_count; i++) {
        const ltc_bvh_node *n = &b->nodes[i];
        int k;
        if (n->count == 0) {
            CHECK(n->first + 1u < b->node_count && n->first > i);
            for (k = 0; k < 3; k++) {
                CHECK(b->nodes[n->first].box_min[k] >= n->box_min[k] && b->nodes[n->first + 1u].box_max[k] <= n->box_max[k]);
                CHECK(b->nodes[n->first + 1u].box_min[k] >= n->box_min[k] && b->nodes[n->first].box_max[k] <= n->box_max[k]);
            }
        } else {
            uint32_t j;
            CHECK(n->count <= 4u && n->first + n->count <= b->leaf_triangle_count);
            for (j = n->first; j < n->first + n->count; j++) {
                uint32_t t = b->triangle_order[j];
                int c;
                seen[t]++;
                total++;
                for (c = 0; c < 3; c++)
                    for (k = 0; k < 3; k++) {
                        float x = tri_vertex(m, t, c)[k];
                        CHECK(x >= n->box_min[k] && x <= n->box_max[k]);
                    }
            }
        }
    }
    CHECK_EQ_INT(total, b->leaf_triangle_count);
    for (i = b->leaf_triangle_count; i < b->triangle_count; i++)
        seen[b->triangle_order[i]] += 2u;
    for (i = 0; i < b->triangle_count; i++)
        CHECK_MSG(seen[i] == 1u || seen[i] == 2u, "triangle %u seen %u", (unsigned)i, (unsigned)seen[i]);
    ltc_arena_rewind(a, mk);
}

/* a random ray: origin in [-2, 2]^3, direction random, every 8th axis-aligned, every 8th aimed at a vertex */
static void random_ray(ltc_test_rng *r, const ltc_mesh *m, uint32_t i, float o[3], float d[3])
{
    int k;
    for (k = 0; k < 3; k++)
        o[k] = (float)(4.0 * ltc_test_uniform(r) - 2.0);
    if (i % 8u == 3u) {
        d[0] = d[1] = d[2] = 0.0f;
        d[i / 8u % 3u] = i / 24u % 2u ? -1.0f : 1.0f;
    } else if (i % 8u == 5u) {
        const float *v = m->positions + 3u * (uint32_t)(ltc_test_uniform(r) * m->vertex_count);
        float l;
        for (k = 0; k < 3; k++)
            d[k] = v[k] - o[k];
        l = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        for (k = 0; k < 3; k++)
            d[k] /= l;
    } else {
        random_dir(r, d);
    }
}

static void t_bvh_brute(void)
{
    static const uint32_t sizes[] = {1, 2, 3, 5, 17, 200, 3000};
    size_t s;
    for (s = 0; s < sizeof sizes / sizeof sizes[0]; s++) {
        ltc_arena a;
        ltc_mesh m;
        ltc_bvh b, b2;
        ltc_test_rng r;
        ltc_error err;
        uint32_t i, hits = 0, rays = sizes[s] > 1000 ? 1500u : 3000u;
        ltc_arena_init(&a, scene_mem(0), SCENE_MEM_SIZE);
        CHECK(soup_make(&m, &a, sizes[s], 1234u + s));
        ltc_error_clear(&err);
        CHECK_MSG(ltc_bvh_build(&b, m.positions, m.vertex_count, m.indices, sizes[s], &a, &err) == LTC_OK, "%s", err.message);
        check_structure(&b, &m, &a);
        /* deterministic: a second build is bitwise the same */
        CHECK(ltc_bvh_build(&b2, m.positions, m.vertex_count, m.indices, sizes[s], &a, NULL) == LTC_OK);
        CHECK(b2.node_count == b.node_count && !memcmp(b.nodes, b2.nodes, b.node_count * sizeof *b.nodes) &&
              !memcmp(b.triangle_order, b2.triangle_order, b.triangle_count * sizeof(uint32_t)));
        r.s = 99u + s;
        for (i = 0; i < rays; i++) {
            float o[3], d[3], t_min = 0.0f, t_max = FLT_MAX;
            ltc_ray_hit h1, h2;
            int a1, a2;
            memset(&h1, 0, sizeof h1);
            memset(&h2, 0, sizeof h2);
            random_ray(&r, &m, i, o, d);
            if (i % 5u == 1u) { /* a window */
                t_min = (float)ltc_test_uniform(&r);
                t_max = t_min + (float)(3.0 * ltc_test_uniform(&r));
            }
            a1 = ltc_bvh_intersect(&b, o, d, t_min, t_max, &h1);
            a2 = brute_intersect(&m, o, d, t_min, t_max, &h2);
            CHECK_MSG(a1 == a2, "size %u ray %u: bvh %d brute %d", (unsigned)sizes[s], (unsigned)i, a1, a2);
            if (a1 && a2) {
                hits++;
                CHECK_MSG(h1.t == h2.t, "size %u ray %u: t %.9g vs %.9g", (unsigned)sizes[s], (unsigned)i, h1.t, h2.t);
                if (h1.triangle != h2.triangle) { /* a tie: the BVH's triangle has the same t */
                    ltc_ray_hit h3;
                    CHECK(ltc_ray_triangle(o, d, tri_vertex(&m, h1.triangle, 0), tri_vertex(&m, h1.triangle, 1),
                                           tri_vertex(&m, h1.triangle, 2), t_min, FLT_MAX, &h3) && h3.t == h1.t);
                } else {
                    CHECK(h1.b1 == h2.b1 && h1.b2 == h2.b2);
                }
                CHECK(h1.t > t_min && h1.t < t_max);
            }
            CHECK_EQ_INT(ltc_bvh_occluded(&b, o, d, t_min, t_max), brute_occluded(&m, o, d, t_min, t_max));
        }
        if (sizes[s] >= 200u)
            CHECK_MSG(hits > rays / 10u, "size %u: only %u of %u rays hit", (unsigned)sizes[s], (unsigned)hits, (unsigned)rays);
    }
}

/* the BVH's triangle test against a double-precision Moller-Trumbore on hits well inside triangles */
static void t_ray_triangle(void)
{
    ltc_test_rng r;
    int i, checked = 0, front = 0, back = 0;
    r.s = 7u;
    for (i = 0; i < 20000; i++) {
        float v[3][3], o[3], d[3];
        double e1[3], e2[3], pv[3], tv[3], qv[3], det, u, w, t;
        ltc_ray_hit h;
        int k, hit;
        for (k = 0; k < 9; k++)
            v[k / 3][k % 3] = (float)(2.0 * ltc_test_uniform(&r) - 1.0);
        for (k = 0; k < 3; k++)
            o[k] = (float)(6.0 * ltc_test_uniform(&r) - 3.0);
        { /* towards a random point of the triangle's neighbourhood */
            double b1 = 1.4 * ltc_test_uniform(&r) - 0.2, b2 = (1.2 - b1) * ltc_test_uniform(&r) - 0.1, l = 0.0;
            for (k = 0; k < 3; k++) {
                d[k] = (float)((1.0 - b1 - b2) * v[0][k] + b1 * v[1][k] + b2 * v[2][k] - o[k]);
                l += (double)d[k] * d[k];
            }
            for (k = 0; k < 3; k++)
                d[k] = (float)(d[k] / sqrt(l));
        }
        for (k = 0; k < 3; k++)
            e1[k] = (double)v[1][k] - v[0][k], e2[k] = (double)v[2][k] - v[0][k], tv[k] = (double)o[k] - v[0][k];
        pv[0] = d[1] * e2[2] - d[2] * e2[1], pv[1] = d[2] * e2[0] - d[0] * e2[2], pv[2] = d[0] * e2[1] - d[1] * e2[0];
        det = e1[0] * pv[0] + e1[1] * pv[1] + e1[2] * pv[2];
        u = (tv[0] * pv[0] + tv[1] * pv[1] + tv[2] * pv[2]) / det;
        qv[0] = tv[1] * e1[2] - tv[2] * e1[1], qv[1] = tv[2] * e1[0] - tv[0] * e1[2], qv[2] = tv[0] * e1[1] - tv[1] * e1[0];
        w = (d[0] * qv[0] + d[1] * qv[1] + d[2] * qv[2]) / det;
        t = (e2[0] * qv[0] + e2[1] * qv[1] + e2[2] * qv[2]) / det;
        hit = ltc_ray_triangle(o, d, v[0], v[1], v[2], 0.0f, FLT_MAX, &h);
        if (u > 1e-3 && w > 1e-3 && u + w < 1.0 - 1e-3 && t > 1e-3 && fabs(det) > 1e-3) {
            /* float rounding of coordinates up to ~4 in edge functions of size ~|det| */
            double tol = 1e-6 + 2e-6 / fabs(det);
            checked++;
            CHECK_MSG(hit, "ray %d missed (u %g v %g t %g)", i, u, w, t);
            if (hit) {
                CHECK_NEAR(h.t, t, tol, tol);
                CHECK_NEAR(h.b1, u, tol, 0);
                CHECK_NEAR(h.b2, w, tol, 0);
            }
            front += det > 0, back += det < 0;
        } else if (u < -1e-3 || w < -1e-3 || u + w > 1.0 + 1e-3 || t < -1e-3) {
            CHECK_MSG(!hit, "ray %d hit outside (u %g v %g t %g)", i, u, w, t);
        }
    }
    CHECK(checked > 1000 && front > 100 && back > 100); /* both faces were hit */
}

/* Rays through the vertices and edges of closed meshes never miss: from inside an icosphere outwards, from
 * outside through its vertices / edge midpoints towards the centre, and axis-aligned rays through the grid
 * vertices and edges of a subdivided cube (edge functions exactly 0). */
static void t_watertight(void)
{
    ltc_arena a;
    ltc_mesh m;
    ltc_bvh b;
    uint32_t t, misses = 0, rays = 0;
    int k, c;
    ltc_arena_init(&a, scene_mem(0), SCENE_MEM_SIZE);
    CHECK(icosphere_make(&m, &a, 3, 1.3f));
    CHECK(ltc_bvh_build(&b, m.positions, m.vertex_count, m.indices, m.index_count / 3u, &a, NULL) == LTC_OK);
    for (t = 0; t < m.index_count / 3u; t++)
        for (c = 0; c < 6; c++) {
            const float *p = tri_vertex(&m, t, c % 3), *q = tri_vertex(&m, t, (c + 1) % 3);
            float target[3], d[3], o[3], l, centre[3] = {0.01f, -0.02f, 0.015f};
            ltc_ray_hit h;
            for (k = 0; k < 3; k++)
                target[k] = c < 3 ? p[k] : 0.5f * (p[k] + q[k]);
            /* from (near) the centre outwards */
            for (k = 0; k < 3; k++)
                d[k] = target[k] - centre[k];
            l = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            for (k = 0; k < 3; k++)
                d[k] /= l;
            rays++;
            misses += !ltc_bvh_intersect(&b, centre, d, 0.0f, FLT_MAX, &h);
            /* from outside, through the point, into the sphere */
            for (k = 0; k < 3; k++)
                o[k] = target[k] + 2.0f * d[k], d[k] = -d[k];
            rays++;
            misses += !ltc_bvh_intersect(&b, o, d, 0.0f, FLT_MAX, &h);
            misses += !ltc_bvh_occluded(&b, o, d, 0.0f, FLT_MAX);
        }
    CHECK_MSG(misses == 0, "icosphere: %u of %u rays through vertices / edges missed", (unsigned)misses, (unsigned)rays);
    /* a cube [-2, 2]^3 of 4 x 4 quads per face, integer grid coordinates */
    {
        uint32_t g = 4, f, i, j, nv = 0, nt = 0;
        ltc_mesh cube;
        ltc_arena_init(&a, scene_mem(0), SCENE_MEM_SIZE);
        CHECK(mesh_make(&cube, &a, 6u * (g + 1u) * (g + 1u), 6u * 2u * g * g, 0));
        for (f = 0; f < 6; f++) { /* face f: axis f / 2 at -2 or +2; vertices duplicated per face, shared inside */
            int ax = (int)(f / 2u), ux = (ax + 1) % 3, vx = (ax + 2) % 3;
            float side = f % 2u ? 2.0f : -2.0f;
            uint32_t base = nv;
            for (i = 0; i <= g; i++)
                for (j = 0; j <= g; j++, nv++) {
                    cube.positions[3u * nv + (unsigned)ax] = side;
                    cube.positions[3u * nv + (unsigned)ux] = -2.0f + (float)j;
                    cube.positions[3u * nv + (unsigned)vx] = -2.0f + (float)i;
                }
            for (i = 0; i < g; i++)
                for (j = 0; j < g; j++) {
                    uint32_t q = base + i * (g + 1u) + j, idx[6];
                    if ((i + j) % 2u)
                        idx[0] = q, idx[1] = q + 1u, idx[2] = q + g + 2u, idx[3] = q, idx[4] = q + g + 2u, idx[5] = q + g + 1u;
                    else
                        idx[0] = q, idx[1] = q + 1u, idx[2] = q + g + 1u, idx[3] = q + 1u, idx[4] = q + g + 2u, idx[5] = q + g + 1u;
                    for (k = 0; k < 6; k++)
                        cube.indices[3u * nt + (unsigned)k] = idx[k];
                    nt += 2u;
                }
        }
        CHECK(ltc_bvh_build(&b, cube.positions, cube.vertex_count, cube.indices, nt, &a, NULL) == LTC_OK);
        misses = rays = 0;
        for (f = 0; f < 6; f++) {
            int ax = (int)(f / 2u), ux = (ax + 1) % 3, vx = (ax + 2) % 3;
            for (i = 0; i <= 2u * g; i++)
                for (j = 0; j <= 2u * g; j++) {
                    float o[3], d[3] = {0, 0, 0};
                    ltc_ray_hit h;
                    float x = -2.0f + 0.5f * (float)j, y = -2.0f + 0.5f * (float)i;
                    if (fabsf(x) == 2.0f || fabsf(y) == 2.0f)
                        continue; /* the cube's own edges: grazing */
                    o[ax] = f % 2u ? 5.0f : -5.0f;
                    o[ux] = x;
                    o[vx] = y;
                    d[ax] = f % 2u ? -1.0f : 1.0f;
                    rays++;
                    if (!ltc_bvh_intersect(&b, o, d, 0.0f, FLT_MAX, &h)) {
                        misses++;
                    } else {
                        CHECK(h.t == 3.0f);
                    }
                    misses += !ltc_bvh_occluded(&b, o, d, 0.0f, FLT_MAX);
                }
        }
        CHECK_MSG(misses == 0, "cube: %u of %u axis-aligned rays through grid vertices / edges missed", (unsigned)misses,
                  (unsigned)rays);
    }
}

/* ---- G-buffer ------------------------------------------------------------------------------------------- */

/* a square [-1, 1]^2 at z = 0 with uv (x, y) -> ((x + 1) / 2, (1 - y) / 2), seen from above */
static void quad_make(ltc_mesh *m, ltc_arena *a, uint32_t textures)
{
    static const float p[4][3] = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
    static const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    int i, k;
    CHECK(ltc_mesh_alloc(m, a, 4, 6, 1, 1, textures, 1, 1, NULL) == LTC_OK);
    for (i = 0; i < 4; i++) {
        for (k = 0; k < 3; k++)
            m->positions[3 * i + k] = p[i][k];
        m->normals[3 * i + 2] = 1.0f;
        m->uvs[2 * i] = 0.5f * (p[i][0] + 1.0f);
        m->uvs[2 * i + 1] = 0.5f * (1.0f - p[i][1]);
    }
    for (i = 0; i < 6; i++)
        m->indices[i] = idx[i];
    m->primitives[0].vertex_count = 4;
    m->primitives[0].index_count = 6;
    m->primitives[0].material = 0;
    m->primitives[0].has_normals = m->primitives[0].has_uvs = 1;
    ltc_mesh_update_bounds(m);
}

/* the quad's material for the G-buffer tests: factors (0.8, 0.5, 2: clamped), roughness 0.5, metallic 1, times a
 * 2x2 sRGB base colour texture and a 2x2 metallic-roughness one (marked sRGB too, as the glTF loader marks it),
 * CLAMP_TO_EDGE */
static const float quad_texel[4][4] = {{0.5f, 0.2f, 0.9f, 1.0f}, {1.0f, 1.0f, 1.0f, 1.0f}, {0.0f, 0.25f, 0.5f, 1.0f},
                                       {0.04f, 0.6f, 0.7f, 1.0f}};
static void quad_textured_material(ltc_mesh *m, ltc_arena *a)
{
    ltc_material *mat = &m->materials[0];
    uint32_t i;
    mat->base_color[0] = 0.8f, mat->base_color[1] = 0.5f, mat->base_color[2] = 2.0f;
    mat->roughness = 0.5f;
    mat->metallic = 1.0f;
    for (i = 0; i < 2; i++) {
        CHECK(ltc_image_alloc(&m->textures[i], a, 2, 2, 4, NULL) == LTC_OK);
        memcpy(m->textures[i].data, quad_texel, sizeof quad_texel);
        m->textures[i].encoding = LTC_IMAGE_SRGB;
    }
    mat->base_color_texture.image = 0;
    mat->metallic_roughness_texture.image = 1;
    mat->base_color_texture.wrap_s = mat->base_color_texture.wrap_t = LTC_WRAP_CLAMP_TO_EDGE;
    mat->metallic_roughness_texture.wrap_s = mat->metallic_roughness_texture.wrap_t = LTC_WRAP_CLAMP_TO_EDGE;
}

static void t_gbuffer_quad(void)
{
    ltc_arena a;
    ltc_mesh m;
    ltc_scene sc;
    ltc_camera cam;
    ltc_gbuffer gb;
    ltc_error err;
    float eye[3] = {0.0f, 0.0f, 4.0f}, at[3] = {0.0f, 0.0f, 0.0f};
    uint32_t p, i;
    int k;
    ltc_arena_init(&a, scene_mem(0), SCENE_MEM_SIZE);
    quad_make(&m, &a, 2);
    quad_textured_material(&m, &a);
    ltc_error_clear(&err);
    CHECK_MSG(ltc_scene_build(&sc, &m, &a, &err) == LTC_OK, "%s", err.message);
    CHECK_NEAR(sc.scale, sqrt(8.0), 1e-6, 0);
    look_at(&cam, 40, 32, 0.9f, eye, at);
    CHECK_MSG(ltc_gbuffer_render(&gb, &sc, &cam, 3, NULL, &a, &err) == LTC_OK, "%s", err.message);
    CHECK(gb.width == 40 && gb.height == 32 && gb.supersample == 3);
    for (p = 0; p < gb.point_count; p++) {
        uint32_t px = gb.pixel[p], row = px / 40u, col = px % 40u;
        float o[3], d[3], x, y, depth, q[3], u = gb.uv[0][p], v = gb.uv[1][p], tx[4];
        CHECK(p == 0 || gb.pixel[p - 1] < px);
        CHECK(gb.coverage[px] > 0.0f);
        for (k = 0; k < 3; k++)
            q[k] = gb.position[k][p];
        CHECK_NEAR(q[2], 0.0, 1e-6, 0);
        CHECK(fabsf(q[0]) <= 1.0f && fabsf(q[1]) <= 1.0f);
        if (gb.coverage[px] == 1.0f) { /* the centre ray's point */
            CHECK(ltc_camera_project(&cam, q, &x, &y, &depth));
            CHECK_NEAR(x, col + 0.5, 1e-3, 0);
            CHECK_NEAR(y, row + 0.5, 1e-3, 0);
        }
        ltc_camera_ray(&cam, (float)col + 0.5f, (float)row + 0.5f, o, d);
        CHECK(gb.geometric_normal[2][p] == 1.0f && gb.normal[2][p] == 1.0f);
        CHECK_NEAR(gb.view[0][p] * gb.view[0][p] + gb.view[1][p] * gb.view[1][p] + gb.view[2][p] * gb.view[2][p], 1.0, 1e-5, 0);
        CHECK_NEAR(gb.view[0][p], (eye[0] - q[0]) / sqrt((eye[0] - q[0]) * (eye[0] - q[0]) + (eye[1] - q[1]) * (eye[1] - q[1]) + 16.0), 1e-5, 0);
        CHECK_NEAR(u, 0.5 * (q[0] + 1.0), 1e-5, 0);
        CHECK_NEAR(v, 0.5 * (1.0 - q[1]), 1e-5, 0);
        /* material: factors x (sRGB-decoded base colour; metallic-roughness as linear data) */
        ltc_texture_sample(&m.textures[0], LTC_WRAP_CLAMP_TO_EDGE, LTC_WRAP_CLAMP_TO_EDGE, u, v, tx);
        CHECK_NEAR(gb.base_color[0][p], 0.8 * tx[0], 1e-6, 0);
        CHECK_NEAR(gb.base_color[1][p], 0.5 * tx[1], 1e-6, 0);
        CHECK_NEAR(gb.base_color[2][p], tx[2] * 2.0 > 1.0 ? 1.0 : tx[2] * 2.0, 1e-6, 0);
        {
            ltc_image lin = m.textures[1];
            lin.encoding = LTC_IMAGE_LINEAR;
            ltc_texture_sample(&lin, LTC_WRAP_CLAMP_TO_EDGE, LTC_WRAP_CLAMP_TO_EDGE, u, v, tx);
            CHECK_NEAR(gb.roughness[p], 0.5 * tx[1], 1e-6, 0);
            CHECK_NEAR(gb.metallic[p], tx[2], 1e-6, 0);
        }
        CHECK(gb.triangle[p] < 2u);
    }
    /* coverage: 1 well inside the square's image, 0 well outside; the points are the covered pixels */
    {
        uint32_t covered = 0;
        for (i = 0; i < 40u * 32u; i++) {
            float o[3], d[3], tt;
            ltc_camera_ray(&cam, (float)(i % 40u) + 0.5f, (float)(i / 40u) + 0.5f, o, d);
            tt = -o[2] / d[2];
            covered += gb.coverage[i] > 0.0f;
            if (fabsf(o[0] + tt * d[0]) < 0.95f && fabsf(o[1] + tt * d[1]) < 0.95f)
                CHECK(gb.coverage[i] == 1.0f);
            if (fabsf(o[0] + tt * d[0]) > 1.05f || fabsf(o[1] + tt * d[1]) > 1.05f)
                CHECK(gb.coverage[i] == 0.0f);
        }
        CHECK_EQ_INT(covered, gb.point_count);
        CHECK(gb.point_count > 200u);
    }
    /* seen from below: the geometric and shading normals flip to face the camera */
    eye[2] = -4.0f;
    look_at(&cam, 16, 16, 0.9f, eye, at);
    CHECK(ltc_gbuffer_render(&gb, &sc, &cam, 1, NULL, &a, NULL) == LTC_OK);
    CHECK(gb.point_count > 0);
    for (p = 0; p < gb.point_count; p++)
        CHECK(gb.geometric_normal[2][p] == -1.0f && gb.normal[2][p] == -1.0f);
}

/* ---- per-vertex material ---------------------------------------------------------------------------- */

/* vertex values affine in the position: then the barycentric interpolation on either triangle of the quad is
 * the same affine function of the hit point, known by hand (alpha 0.3 must be ignored) */
static void vm_color(double x, double y, double c[4])
{
    c[0] = 0.5 + 0.25 * x, c[1] = 0.5 + 0.25 * y, c[2] = 0.4 + 0.1 * x + 0.2 * y, c[3] = 0.3;
}
static double vm_rough(double x, double y) { return 0.6 + 0.2 * x - 0.1 * y; }
static double vm_metal(double x, double y) { return 0.5 - 0.1 * x + 0.3 * y; }

static void vm_fill(ltc_mesh *m)
{
    uint32_t v;
    int k;
    for (v = 0; v < m->vertex_count; v++) {
        double c[4], x = m->positions[3 * v], y = m->positions[3 * v + 1];
        vm_color(x, y, c);
        for (k = 0; k < 4; k++)
            m->colors[4 * v + (unsigned)k] = (float)c[k];
        m->roughness_metallic[2 * v] = (float)vm_rough(x, y);
        m->roughness_metallic[2 * v + 1] = (float)vm_metal(x, y);
    }
}

static double clamp01d(double x) { return x < 0.0 ? 0.0 : x > 1.0 ? 1.0 : x; }

/* the weights of the quad's triangles by hand: triangle 0 = (v0, v1, v2) = ((-1,-1), (1,-1), (1,1)) has
 * q = v0 + b1 (2, 0) + b2 (2, 2); triangle 1 = (v0, v2, v3) = ((-1,-1), (1,1), (-1,1)) has q = v0 + b1 (2, 2) +
 * b2 (0, 2) */
static void quad_weights(uint32_t tri, double x, double y, double *b1, double *b2)
{
    if (tri == 0)
        *b2 = 0.5 * (y + 1.0), *b1 = 0.5 * (x - y);
    else
        *b1 = 0.5 * (x + 1.0), *b2 = 0.5 * (y - x);
}

/* every point's barycentric weights: those of its triangle by hand, and the position is the interpolation of
 * the triangle's vertices with them */
static void check_barycentric(const ltc_gbuffer *gb, const ltc_mesh *m, int quad)
{
    uint32_t p;
    for (p = 0; p < gb->point_count; p++) {
        uint32_t t = gb->triangle[p];
        float b1 = gb->barycentric[0][p], b2 = gb->barycentric[1][p], b0 = 1.0f - b1 - b2;
        int k;
        CHECK(b1 >= -1e-6f && b2 >= -1e-6f && b0 >= -1e-6f);
        for (k = 0; k < 3; k++) {
            float want = b0 * tri_vertex(m, t, 0)[k] + b1 * tri_vertex(m, t, 1)[k] + b2 * tri_vertex(m, t, 2)[k];
            CHECK_NEAR(gb->position[k][p], want, 1e-6, 0);
        }
        if (quad) {
            double h1, h2;
            quad_weights(t, gb->position[0][p], gb->position[1][p], &h1, &h2);
            CHECK_NEAR(b1, h1, 2e-6, 0);
            CHECK_NEAR(b2, h2, 2e-6, 0);
        }
    }
}

/* COLOR_0 x base colour, roughness and metallic x theirs, interpolated per point: with uvs (factors x textures
 * x vertex values, clamped), without uvs (factors x vertex values), a vertex breaking the affine field (the
 * per-triangle interpolation by hand), two primitives each with one of the attributes (the other's values
 * ignored), no primitive at all (the arrays used) */
static void t_vertex_material(void)
{
    float eye[3] = {0.3f, -0.2f, 4.0f}, at[3] = {0.0f, 0.0f, 0.0f};
    ltc_camera cam;
    int pass;
    look_at(&cam, 40, 32, 0.9f, eye, at);
    for (pass = 0; pass < 3; pass++) { /* 0: with uvs and textures, 1: without uvs, 2: vertex 3 off the field */
        ltc_arena a;
        ltc_mesh m;
        ltc_scene sc;
        ltc_gbuffer gb;
        ltc_error err;
        uint32_t p, seen[2] = {0, 0};
        int k;
        ltc_arena_init(&a, scene_mem(0), SCENE_MEM_SIZE);
        quad_make(&m, &a, 2);
        CHECK_MSG(ltc_mesh_add_vertex_material(&m, &a, &err) == LTC_OK, "%s", err.message);
        vm_fill(&m);
        if (pass == 2) {
            m.colors[12] = 1.0f, m.colors[13] = 0.0f, m.colors[14] = 0.9f;
            m.roughness_metallic[6] = 0.05f, m.roughness_metallic[7] = 1.0f;
        }
        quad_textured_material(&m, &a);
        if (pass > 0) { /* no uvs: the textures are not sampled */
            m.uvs = NULL;
            m.primitives[0].has_uvs = 0;
        }
        ltc_error_clear(&err);
        CHECK_MSG(ltc_scene_build(&sc, &m, &a, &err) == LTC_OK, "%s", err.message);
        CHECK_MSG(ltc_gbuffer_render(&gb, &sc, &cam, 2, NULL, &a, &err) == LTC_OK, "%s", err.message);
        CHECK(gb.point_count > 200u);
        check_barycentric(&gb, &m, 1);
        for (p = 0; p < gb.point_count; p++) {
            double x = gb.position[0][p], y = gb.position[1][p], c[4], r = vm_rough(x, y), mt = vm_metal(x, y);
            double tb[3] = {1.0, 1.0, 1.0}, tr = 1.0, tm = 1.0;
            uint32_t t = gb.triangle[p];
            seen[t < 2u ? t : 0]++;
            vm_color(x, y, c);
            if (pass == 2) { /* by hand: w0 v0 + b1 v1 + b2 v2 of the triangle's vertices */
                static const uint32_t tv[2][3] = {{0, 1, 2}, {0, 2, 3}};
                double b1, b2, w[3];
                quad_weights(t, x, y, &b1, &b2);
                w[0] = 1.0 - b1 - b2, w[1] = b1, w[2] = b2;
                for (k = 0; k < 3; k++) {
                    int j;
                    c[k] = 0.0;
                    for (j = 0; j < 3; j++)
                        c[k] += w[j] * m.colors[4 * tv[t][j] + (unsigned)k];
                }
                r = mt = 0.0;
                for (k = 0; k < 3; k++) {
                    r += w[k] * m.roughness_metallic[2 * tv[t][k]];
                    mt += w[k] * m.roughness_metallic[2 * tv[t][k] + 1];
                }
            }
            if (pass == 0) {
                float tx[4];
                ltc_image lin = m.textures[1];
                ltc_texture_sample(&m.textures[0], LTC_WRAP_CLAMP_TO_EDGE, LTC_WRAP_CLAMP_TO_EDGE, gb.uv[0][p],
                                   gb.uv[1][p], tx);
                tb[0] = tx[0], tb[1] = tx[1], tb[2] = tx[2];
                lin.encoding = LTC_IMAGE_LINEAR;
                ltc_texture_sample(&lin, LTC_WRAP_CLAMP_TO_EDGE, LTC_WRAP_CLAMP_TO_EDGE, gb.uv[0][p], gb.uv[1][p], tx);
                tr = tx[1], tm = tx[2];
            }
            CHECK_NEAR(gb.base_color[0][p], clamp01d(0.8 * tb[0] * c[0]), 1e-5, 0);
            CHECK_NEAR(gb.base_color[1][p], clamp01d(0.5 * tb[1] * c[1]), 1e-5, 0);
            CHECK_NEAR(gb.base_color[2][p], clamp01d(2.0 * tb[2] * c[2]), 1e-5, 0);
            CHECK_NEAR(gb.roughness[p], clamp01d(0.5 * tr * r), 1e-5, 0);
            CHECK_NEAR(gb.metallic[p], clamp01d(tm * mt), 1e-5, 0);
        }
        CHECK(seen[0] > 50u && seen[1] > 50u); /* both triangles */
        /* one point by hand in full: the pixel whose centre ray meets the quad nearest (0.25, 0.5) */
        {
            uint32_t best = 0;
            double bd = 1e9, x, y;
            for (p = 0; p < gb.point_count; p++) {
                double dx = gb.position[0][p] - 0.25, dy = gb.position[1][p] - 0.5;
                if (dx * dx + dy * dy < bd)
                    bd = dx * dx + dy * dy, best = p;
            }
            CHECK(bd < 0.01);
            x = gb.position[0][best], y = gb.position[1][best];
            CHECK(gb.triangle[best] == 1u); /* y > x */
            CHECK_NEAR(gb.barycentric[0][best], 0.5 * (x + 1.0), 2e-6, 0);
            CHECK_NEAR(gb.barycentric[1][best], 0.5 * (y - x), 2e-6, 0);
            if (pass == 1) { /* factors (0.8, 0.5, 2) x (0.5 + x / 4, 0.5 + y / 4, 0.4 + x / 10 + y / 5), 0.5 x (0.6 + x / 5 - y / 10) */
                CHECK_NEAR(gb.base_color[0][best], 0.8 * (0.5 + 0.25 * x), 1e-5, 0);
                CHECK_NEAR(gb.base_color[2][best], clamp01d(2.0 * (0.4 + 0.1 * x + 0.2 * y)), 1e-5, 0);
                CHECK_NEAR(gb.roughness[best], 0.5 * (0.6 + 0.2 * x - 0.1 * y), 1e-5, 0);
            }
        }
    }
    /* two primitives of one triangle each: the first has colours only, the second roughness / metallic only;
     * the values of the attribute a primitive lacks are ignored */
    {
        static const float p6[6][3] = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
        ltc_arena a;
        ltc_mesh m;
        ltc_scene sc;
        ltc_gbuffer gb;
        ltc_error err;
        uint32_t p, v, seen[2] = {0, 0};
        int k, noprim;
        for (noprim = 0; noprim < 2; noprim++) {
            ltc_arena_init(&a, scene_mem(0), SCENE_MEM_SIZE);
            CHECK(ltc_mesh_alloc(&m, &a, 6, 6, 2, 1, 0, 0, 0, NULL) == LTC_OK);
            for (v = 0; v < 6; v++) {
                for (k = 0; k < 3; k++)
                    m.positions[3 * v + (unsigned)k] = p6[v][k];
                m.indices[v] = v;
            }
            for (v = 0; v < 2; v++) {
                m.primitives[v].first_vertex = m.primitives[v].first_index = 3 * v;
                m.primitives[v].vertex_count = m.primitives[v].index_count = 3;
                m.primitives[v].material = 0;
            }
            m.materials[0].base_color[0] = 0.5f, m.materials[0].base_color[1] = 1.0f, m.materials[0].base_color[2] = 0.25f;
            m.materials[0].roughness = 0.75f, m.materials[0].metallic = 0.5f;
            ltc_mesh_update_bounds(&m);
            CHECK(ltc_mesh_add_vertex_material(&m, &a, &err) == LTC_OK);
            vm_fill(&m);
            m.primitives[0].has_roughness_metallic = 0;
            m.primitives[1].has_colors = 0;
            if (noprim) { /* no primitive: glTF's default material (factors 1), every array used */
                m.primitives = NULL;
                m.primitive_count = 0;
            }
            CHECK_MSG(ltc_scene_build(&sc, &m, &a, &err) == LTC_OK, "%s", err.message);
            CHECK_MSG(ltc_gbuffer_render(&gb, &sc, &cam, 1, NULL, &a, &err) == LTC_OK, "%s", err.message);
            check_barycentric(&gb, &m, 1);
            for (p = 0; p < gb.point_count; p++) {
                double x = gb.position[0][p], y = gb.position[1][p], c[4], f[5] = {0.5, 1.0, 0.25, 0.75, 0.5};
                uint32_t t = gb.triangle[p];
                int col = noprim || t == 0, rm = noprim || t == 1;
                seen[t < 2u ? t : 0]++;
                if (noprim)
                    for (k = 0; k < 5; k++)
                        f[k] = 1.0;
                vm_color(x, y, c);
                for (k = 0; k < 3; k++)
                    CHECK_NEAR(gb.base_color[k][p], f[k] * (col ? c[k] : 1.0), 1e-5, 0);
                CHECK_NEAR(gb.roughness[p], f[3] * (rm ? vm_rough(x, y) : 1.0), 1e-5, 0);
                CHECK_NEAR(gb.metallic[p], f[4] * (rm ? vm_metal(x, y) : 1.0), 1e-5, 0);
            }
            CHECK(seen[0] > 50u && seen[1] > 50u);
        }
    }
}

/* normal maps: a constant tangent-space normal tilts the shading normal towards +u (x) or the image's top
 * (y); mirrored uvs flip the tangent with them; normal_scale scales the tilt */
static void t_normal_map(void)
{
    static const struct { float rgb[3]; float scale; int mirror; float expect[3]; } cases[] = {
        {{1.0f, 0.5f, 1.0f}, 1.0f, 0, {0.70710678f, 0.0f, 0.70710678f}},  /* +x: along +u = world +x */
        {{0.5f, 1.0f, 1.0f}, 1.0f, 0, {0.0f, 0.70710678f, 0.70710678f}},  /* +y: the image's top = -v = world +y */
        {{0.5f, 1.0f, 1.0f}, 1.0f, 1, {0.0f, -0.70710678f, 0.70710678f}}, /* v mirrored: the top is world -y */
        {{1.0f, 0.5f, 1.0f}, 1.0f, 2, {-0.70710678f, 0.0f, 0.70710678f}}, /* u mirrored: +u is world -x */
        {{1.0f, 0.5f, 1.0f}, 0.5f, 0, {0.4472136f, 0.0f, 0.89442719f}},   /* half the tilt */
        {{0.5f, 0.5f, 1.0f}, 1.0f, 0, {0.0f, 0.0f, 1.0f}},                /* flat */
    };
    size_t c;
    for (c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        ltc_arena a;
        ltc_mesh m;
        ltc_scene sc;
        ltc_camera cam;
        ltc_gbuffer gb;
        float eye[3] = {0.0f, 0.0f, 4.0f}, at[3] = {0.0f, 0.0f, 0.0f};
        uint32_t p, i;
        int k;
        ltc_arena_init(&a, scene_mem(0), SCENE_MEM_SIZE);
        quad_make(&m, &a, 1);
        for (i = 0; i < 4; i++) {
            if (cases[c].mirror == 1)
                m.uvs[2 * i + 1] = 1.0f - m.uvs[2 * i + 1];
            if (cases[c].mirror == 2)
                m.uvs[2 * i] = 1.0f - m.uvs[2 * i];
        }
        CHECK(ltc_image_alloc(&m.textures[0], &a, 1, 1, 3, NULL) == LTC_OK);
        for (k = 0; k < 3; k++)
            m.textures[0].data[k] = cases[c].rgb[k];
        m.textures[0].encoding = LTC_IMAGE_SRGB; /* ignored: normal maps are data */
        m.materials[0].normal_texture.image = 0;
        m.materials[0].normal_scale = cases[c].scale;
        CHECK(ltc_scene_build(&sc, &m, &a, NULL) == LTC_OK);
        look_at(&cam, 12, 12, 0.6f, eye, at);
        CHECK(ltc_gbuffer_render(&gb, &sc, &cam, 1, NULL, &a, NULL) == LTC_OK);
        CHECK(gb.point_count > 50);
        for (p = 0; p < gb.point_count; p++)
            for (k = 0; k < 3; k++)
                CHECK_MSG(fabsf(gb.normal[k][p] - cases[c].expect[k]) < 1e-5f, "case %zu point %u axis %d: %g vs %g", c, (unsigned)p, k,
                          gb.normal[k][p], cases[c].expect[k]);
    }
}

/* ---- sampling ------------------------------------------------------------------------------------------- */

/* Arvo's map: inside the triangle, uniform (the octant's mean direction is (1/2, 1/2, 1/2)); strata */
static void t_sampling(void)
{
    static const float x[3] = {1, 0, 0}, y[3] = {0, 1, 0}, z[3] = {0, 0, 1};
    double mean[3] = {0, 0, 0};
    int i, j, k, n = 64;
    float u1, u2, prev = -1.0f;
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) {
            float d[3];
            ltc_spherical_triangle_sample(x, y, z, ((float)i + 0.5f) / (float)n, ((float)j + 0.5f) / (float)n, d);
            CHECK(d[0] >= 0.0f && d[1] >= 0.0f && d[2] >= 0.0f);
            CHECK_NEAR(d[0] * d[0] + d[1] * d[1] + d[2] * d[2], 1.0, 1e-5, 0);
            for (k = 0; k < 3; k++)
                mean[k] += d[k] / (n * n);
        }
    for (k = 0; k < 3; k++)
        CHECK_NEAR(mean[k], 0.5, 2e-3, 0);
    /* small triangles of a subdivided icosphere (the 1280-triangle lights): samples inside, by edge planes */
    {
        ltc_arena a;
        ltc_mesh ico;
        uint32_t t, bad = 0;
        ltc_arena_init(&a, scene_mem(0), SCENE_MEM_SIZE);
        CHECK(icosphere_make(&ico, &a, 3, 1.0f));
        for (t = 0; t < ico.index_count / 3u; t += 7u)
            for (i = 0; i < 16; i++) {
                const float *v0 = tri_vertex(&ico, t, 0), *v1 = tri_vertex(&ico, t, 1), *v2 = tri_vertex(&ico, t, 2);
                float d[3], e[3];
                ltc_visibility_stratum(16, (unsigned)i, &u1, &u2);
                ltc_spherical_triangle_sample(v0, v1, v2, u1, u2, d);
                ltc__cross3(v0, v1, e);
                bad += ltc__dot3(e, d) < -1e-6f;
                ltc__cross3(v1, v2, e);
                bad += ltc__dot3(e, d) < -1e-6f;
                ltc__cross3(v2, v0, e);
                bad += ltc__dot3(e, d) < -1e-6f;
            }
        CHECK_MSG(bad == 0, "%u samples outside their triangle", (unsigned)bad);
    }
    /* the strata: u1 in equal steps, u2 a permutation of the centred 1/m grid */
    for (n = 1; n <= 64; n++) {
        unsigned seen[64] = {0}, m = 1;
        while (m < (unsigned)n)
            m <<= 1;
        prev = -1.0f;
        for (i = 0; i < n; i++) {
            ltc_visibility_stratum((unsigned)n, (unsigned)i, &u1, &u2);
            CHECK(u1 > prev && u1 < 1.0f && u2 > 0.0f && u2 < 1.0f);
            prev = u1;
            seen[(unsigned)(u2 * (float)m)]++;
        }
        for (i = 0; i < (int)m; i++)
            CHECK(seen[i] <= 1u);
    }
    ltc_visibility_stratum(1, 0, &u1, &u2);
    CHECK(u1 == 0.5f && u2 == 0.5f);
}

/* ---- visibility ----------------------------------------------------------------------------------------- */

static void const_radiance(void *user, const float d[3], float rgb[3])
{
    (void)user, (void)d;
    rgb[0] = rgb[1] = rgb[2] = 1.0f;
}

/* a uniformly random direction in spherical triangle (a, b, c) by rejection from a cap around it (independent
 * of Arvo's map) */
static void cap_sample(ltc_test_rng *r, const float a[3], const float b[3], const float c[3], float d[3])
{
    float m[3], e[3], cosr, ab[3], bc[3], ca[3];
    int k;
    for (k = 0; k < 3; k++)
        m[k] = a[k] + b[k] + c[k];
    ltc__normalize3(m, m);
    cosr = ltc__dot3(m, a);
    if (ltc__dot3(m, b) < cosr)
        cosr = ltc__dot3(m, b);
    if (ltc__dot3(m, c) < cosr)
        cosr = ltc__dot3(m, c);
    ltc__cross3(a, b, ab);
    ltc__cross3(b, c, bc);
    ltc__cross3(c, a, ca);
    for (;;) {
        /* uniform in the cap around m: z = dot with m uniform in [cosr, 1] */
        double zz = cosr + (1.0 - cosr) * ltc_test_uniform(r), phi = 6.283185307179586 * ltc_test_uniform(r);
        double s = sqrt(1.0 - zz * zz);
        float t1[3], t2[3], ref[3] = {1, 0, 0};
        if (fabsf(m[0]) > 0.9f)
            ref[0] = 0, ref[1] = 1;
        ltc__cross3(m, ref, t1);
        ltc__normalize3(t1, t1);
        ltc__cross3(m, t1, t2);
        for (k = 0; k < 3; k++)
            d[k] = (float)(zz * m[k] + s * cos(phi) * t1[k] + s * sin(phi) * t2[k]);
        (void)e;
        if (ltc__dot3(ab, d) >= 0.0f && ltc__dot3(bc, d) >= 0.0f && ltc__dot3(ca, d) >= 0.0f)
            return;
    }
}

/* a G-buffer of hand-placed points (position and geometric normal only: what visibility reads) */
typedef struct fake_gb {
    ltc_gbuffer gb;
    float pos[3][64], ng[3][64];
} fake_gb;

static void fake_points(fake_gb *f, ltc_test_rng *r, uint32_t n)
{
    uint32_t i;
    int k;
    memset(f, 0, sizeof *f);
    for (k = 0; k < 3; k++)
        f->gb.position[k] = f->pos[k], f->gb.geometric_normal[k] = f->ng[k];
    for (i = 0; i < n; i++) {
        if (i % 4u == 3u) { /* on the box's side x = 0.5, facing +x */
            f->pos[0][i] = 0.5f;
            f->pos[1][i] = (float)(0.8 * ltc_test_uniform(r) - 0.4);
            f->pos[2][i] = (float)(0.35 + 0.7 * ltc_test_uniform(r));
            f->ng[0][i] = 1.0f;
        } else if (i % 4u == 2u) { /* on the floor under the box */
            f->pos[0][i] = (float)(0.8 * ltc_test_uniform(r) - 0.4);
            f->pos[1][i] = (float)(0.8 * ltc_test_uniform(r) - 0.4);
            f->ng[2][i] = 1.0f;
        } else { /* on the floor around it */
            f->pos[0][i] = (float)(3.6 * ltc_test_uniform(r) - 1.8);
            f->pos[1][i] = (float)(3.6 * ltc_test_uniform(r) - 1.8);
            f->ng[2][i] = 1.0f;
        }
    }
    f->gb.point_count = n;
}

/* point p's normal and the origin of its visibility rays (offset by 1e-4 x scale along it) */
static void fake_ray_origin(const fake_gb *f, uint32_t p, float scale, float o[3], float n[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        n[k] = f->ng[k][p];
        o[k] = f->pos[k][p] + 1e-4f * scale * n[k];
    }
}

static void t_visibility_brute(void)
{
    ltc_arena a;
    ltc_mesh m;
    ltc_scene sc;
    ltc_light_mesh L;
    ltc_visibility vis;
    ltc_error err;
    ltc_test_rng r;
    static fake_gb f;
    uint32_t p, t, pairs = 0, partial = 0, zero_below = 0;
    double sum_err = 0.0, max_err = 0.0;
    const uint32_t N = 32, REF = 256;
    ltc_arena_init(&a, scene_mem(0), SCENE_MEM_SIZE);
    CHECK(floor_box_make(&m, &a));
    CHECK(ltc_scene_build(&sc, &m, &a, NULL) == LTC_OK);
    CHECK(ltc_light_icosphere(&L, 1, LTC_GRADATION_AFFINE, const_radiance, NULL, &a, NULL) == LTC_OK);
    r.s = 5u;
    fake_points(&f, &r, N);
    ltc_error_clear(&err);
    CHECK_MSG(ltc_visibility_compute(&vis, &sc, &f.gb, &L, 64, NULL, &a, &err) == LTC_OK, "%s", err.message);
    CHECK(vis.point_count == N && vis.triangle_count == 80 && vis.rays == 64);
    for (p = 0; p < N; p++) {
        float n[3], o[3];
        int k;
        fake_ray_origin(&f, p, sc.scale, o, n);
        for (t = 0; t < 80; t++) {
            float v[3][3];
            uint32_t s, up = 0, open = 0;
            double ref, got = vis.fraction[p * 80u + t] / 255.0;
            for (k = 0; k < 9; k++)
                v[k / 3][k % 3] = L.vertex[k][t];
            if (ltc__dot3(v[0], n) <= 0.0f && ltc__dot3(v[1], n) <= 0.0f && ltc__dot3(v[2], n) <= 0.0f) {
                CHECK(vis.fraction[p * 80u + t] == 0);
                zero_below++;
                continue;
            }
            for (s = 0; s < REF; s++) {
                float d[3];
                cap_sample(&r, v[0], v[1], v[2], d);
                if (ltc__dot3(d, n) <= 0.0f)
                    continue;
                up++;
                open += !brute_occluded(&m, o, d, 0.0f, FLT_MAX);
            }
            if (up < REF / 4u) /* a sliver above the horizon: too few directions to compare */
                continue;
            ref = (double)open / up;
            pairs++;
            partial += ref > 0.05 && ref < 0.95;
            sum_err += fabs(got - ref);
            if (fabs(got - ref) > max_err)
                max_err = fabs(got - ref);
            CHECK_MSG(fabs(got - ref) < 0.2, "point %u triangle %u: %g vs brute force %g", (unsigned)p, (unsigned)t, got, ref);
        }
    }
    printf("visibility vs brute force: %u pairs (%u partly occluded), mean |error| %.4f, max %.4f; %u below the horizon\n",
           (unsigned)pairs, (unsigned)partial, sum_err / pairs, max_err, (unsigned)zero_below);
    CHECK(pairs > 1000 && partial > 50 && zero_below > 1000);
    CHECK(sum_err / pairs < 0.02);
}

/* every triangle above the horizon of a point on a convex mesh is fully visible */
static void t_visibility_convex(void)
{
    ltc_arena a;
    ltc_mesh m;
    ltc_scene sc;
    ltc_light_mesh L;
    ltc_visibility vis;
    ltc_camera cam;
    ltc_gbuffer gb;
    float eye[3] = {2.5f, -3.0f, 1.5f}, at[3] = {0, 0, 0};
    uint32_t i, open = 0, zero = 0;
    ltc_arena_init(&a, scene_mem(0), SCENE_MEM_SIZE);
    CHECK(icosphere_make(&m, &a, 2, 1.0f));
    CHECK(ltc_scene_build(&sc, &m, &a, NULL) == LTC_OK);
    CHECK(ltc_light_icosphere(&L, 2, LTC_GRADATION_AFFINE, const_radiance, NULL, &a, NULL) == LTC_OK);
    look_at(&cam, 24, 24, 0.8f, eye, at);
    CHECK(ltc_gbuffer_render(&gb, &sc, &cam, 2, NULL, &a, NULL) == LTC_OK);
    CHECK(gb.point_count > 100);
    CHECK(ltc_visibility_compute(&vis, &sc, &gb, &L, 4, NULL, &a, NULL) == LTC_OK);
    for (i = 0; i < gb.point_count * 320u; i++) {
        uint32_t p = i / 320u, t = i % 320u;
        int k, below = 1;
        for (k = 0; k < 3; k++) {
            float v[3] = {L.vertex[3 * k][t], L.vertex[3 * k + 1][t], L.vertex[3 * k + 2][t]};
            float n[3] = {gb.geometric_normal[0][p], gb.geometric_normal[1][p], gb.geometric_normal[2][p]};
            below &= !(ltc__dot3(v, n) > 0.0f);
        }
        if (below) {
            CHECK(vis.fraction[i] == 0);
            zero++;
        } else {
            CHECK_MSG(vis.fraction[i] == 255, "point %u triangle %u: %u", (unsigned)p, (unsigned)t, (unsigned)vis.fraction[i]);
            open++;
        }
    }
    CHECK(open > 100u * gb.point_count && zero > 100u * gb.point_count);
}

/* ---- the occluder map against the reference, closest hits ----------------------------------------------- */

/* points scattered in space with random normals (not on the surface: near every triangle, in front of and
 * behind it) */
static void random_points(fake_gb *f, ltc_test_rng *r, uint32_t n, float extent)
{
    uint32_t i;
    int k;
    memset(f, 0, sizeof *f);
    for (k = 0; k < 3; k++)
        f->gb.position[k] = f->pos[k], f->gb.geometric_normal[k] = f->ng[k];
    for (i = 0; i < n; i++) {
        float d[3];
        random_dir(r, d);
        for (k = 0; k < 3; k++) {
            f->pos[k][i] = (float)(extent * (2.0 * ltc_test_uniform(r) - 1.0));
            f->ng[k][i] = d[k];
        }
    }
    f->gb.point_count = n;
}

/* the default method gives the reference's fractions bit for bit: on a floor with a box (hand-placed points
 * and a camera's), inside a closed sphere (everything occluded), outside it (convex: no ray), and points
 * scattered through a triangle soup; 1, 4 and 16 rays, 80 and 320 light triangles */
static void t_visibility_methods(void)
{
    ltc_arena a;
    ltc_mesh m;
    ltc_scene sc;
    ltc_light_mesh L1, L2;
    ltc_visibility vis;
    ltc_visibility_config cfg;
    ltc_camera cam;
    ltc_gbuffer gb;
    ltc_test_rng r;
    static fake_gb f;
    static const unsigned rays[3] = {1, 4, 16};
    float eye[3] = {3.0f, -2.5f, 2.0f}, at[3] = {0, 0, 0.4f}, inside[3] = {0.1f, 0.2f, -0.1f};
    int i;
    ltc_visibility_config_init(&cfg);
    CHECK(cfg.rays == 4 && cfg.method == LTC_VISIBILITY_OCCLUDER_MAP && !cfg.hit_attribute);
    ltc_arena_init(&a, scene_mem(0), SCENE_MEM_SIZE);
    CHECK(ltc_light_icosphere(&L1, 1, LTC_GRADATION_AFFINE, const_radiance, NULL, &a, NULL) == LTC_OK);
    CHECK(ltc_light_icosphere(&L2, 2, LTC_GRADATION_AFFINE, const_radiance, NULL, &a, NULL) == LTC_OK);
    {
        ltc_arena_mark mk = ltc_arena_save(&a);
        CHECK(floor_box_make(&m, &a));
        CHECK(ltc_scene_build(&sc, &m, &a, NULL) == LTC_OK);
        r.s = 17u;
        fake_points(&f, &r, 64);
        for (i = 0; i < 3; i++) {
            ltc_arena_mark vm = ltc_arena_save(&a);
            cfg.rays = rays[i];
            methods_agree(&sc, &f.gb, &L2, cfg, &a, &vis, "floor and box, hand-placed points");
            CHECK(vis.stats.traced < vis.stats.directions / 2u); /* the map answers most directions itself */
            ltc_arena_rewind(&a, vm);
        }
        look_at(&cam, 40, 30, 0.9f, eye, at);
        CHECK(ltc_gbuffer_render(&gb, &sc, &cam, 2, NULL, &a, NULL) == LTC_OK);
        cfg.rays = 4;
        methods_agree(&sc, &gb, &L2, cfg, &a, &vis, "floor and box, a camera's points");
        ltc_arena_rewind(&a, mk);
    }
    {
        ltc_arena_mark mk = ltc_arena_save(&a);
        size_t k, pairs;
        CHECK(icosphere_make(&m, &a, 3, 1.0f));
        CHECK(ltc_scene_build(&sc, &m, &a, NULL) == LTC_OK);
        look_at(&cam, 24, 24, 1.6f, inside, at); /* from inside: every direction blocked */
        CHECK(ltc_gbuffer_render(&gb, &sc, &cam, 1, NULL, &a, NULL) == LTC_OK && gb.point_count > 300);
        methods_agree(&sc, &gb, &L1, cfg, &a, &vis, "inside a sphere");
        pairs = (size_t)vis.point_count * 80u;
        for (k = 0; k < pairs; k++) /* above the horizon: 0; below: 0 */
            CHECK(vis.fraction[k] == 0);
        eye[0] = 2.5f, eye[1] = -3.0f, eye[2] = 1.5f, at[2] = 0.0f;
        look_at(&cam, 24, 24, 0.8f, eye, at);
        CHECK(ltc_gbuffer_render(&gb, &sc, &cam, 1, NULL, &a, NULL) == LTC_OK);
        methods_agree(&sc, &gb, &L2, cfg, &a, &vis, "outside a sphere");
        CHECK(vis.stats.points_empty == vis.point_count && vis.stats.traced == 0);
        ltc_arena_rewind(&a, mk);
    }
    {
        ltc_arena_mark mk = ltc_arena_save(&a);
        CHECK(soup_make(&m, &a, 400, 11u));
        CHECK(ltc_scene_build(&sc, &m, &a, NULL) == LTC_OK);
        r.s = 23u;
        random_points(&f, &r, 64, 1.1f);
        for (i = 0; i < 3; i++) {
            ltc_arena_mark vm = ltc_arena_save(&a);
            cfg.rays = rays[i];
            methods_agree(&sc, &f.gb, &L2, cfg, &a, &vis, "triangle soup, scattered points");
            ltc_arena_rewind(&a, vm);
        }
        ltc_arena_rewind(&a, mk);
    }
}

/* closest hits: per (point, light triangle) the mean of a vertex attribute (the position, a constant) at the
 * closest hit of each occluded ray, against brute force over every triangle; the same bits from both methods */
static void t_visibility_hits(void)
{
    ltc_arena a;
    ltc_mesh m;
    ltc_scene sc;
    ltc_light_mesh L;
    ltc_visibility vis;
    ltc_visibility_config cfg;
    ltc_test_rng r;
    static fake_gb f;
    float *attr;
    uint32_t p, t, v, occluded_pairs = 0;
    const uint32_t N = 48, RAYS = 16, C = 4;
    double worst = 0.0;
    ltc_arena_init(&a, scene_mem(0), SCENE_MEM_SIZE);
    CHECK(floor_box_make(&m, &a));
    CHECK(ltc_scene_build(&sc, &m, &a, NULL) == LTC_OK);
    CHECK(ltc_light_icosphere(&L, 1, LTC_GRADATION_AFFINE, const_radiance, NULL, &a, NULL) == LTC_OK);
    CHECK(ltc_arena_alloc_array(&a, (size_t)m.vertex_count * C, sizeof(float), 0, (void **)&attr) == LTC_OK);
    for (v = 0; v < m.vertex_count; v++) {
        int k;
        for (k = 0; k < 3; k++)
            attr[C * v + (unsigned)k] = m.positions[3u * v + (unsigned)k];
        attr[C * v + 3u] = 1.0f;
    }
    r.s = 29u;
    fake_points(&f, &r, N);
    ltc_visibility_config_init(&cfg);
    cfg.rays = RAYS;
    cfg.hit_attribute = attr;
    cfg.hit_channels = C;
    methods_agree(&sc, &f.gb, &L, cfg, &a, &vis, "closest hits, floor and box");
    CHECK(vis.hit_channels == C && vis.hit_mean);
    for (p = 0; p < N; p++) {
        float n[3], o[3];
        int k;
        fake_ray_origin(&f, p, sc.scale, o, n);
        for (t = 0; t < 80; t++) {
            float tv[3][3];
            const float *hm = vis.hit_mean + ((size_t)p * 80u + t) * C;
            double sum[4] = {0, 0, 0, 0};
            uint32_t s, up = 0, open = 0, c;
            for (k = 0; k < 9; k++)
                tv[k / 3][k % 3] = L.vertex[k][t];
            if (!(ltc__dot3(tv[0], n) > 0.0f) && !(ltc__dot3(tv[1], n) > 0.0f) && !(ltc__dot3(tv[2], n) > 0.0f))
                continue;
            for (s = 0; s < RAYS; s++) {
                float u1, u2, d[3];
                ltc_ray_hit h;
                ltc_visibility_stratum(RAYS, s, &u1, &u2);
                ltc_spherical_triangle_sample(tv[0], tv[1], tv[2], u1, u2, d);
                if (!(ltc__dot3(d, n) > 0.0f))
                    continue;
                up++;
                if (!brute_intersect(&m, o, d, 0.0f, FLT_MAX, &h)) {
                    open++;
                    continue;
                }
                for (c = 0; c < C; c++) {
                    double w0 = 1.0 - (double)h.b1 - (double)h.b2;
                    double x = w0 * attr[C * m.indices[3u * h.triangle] + c] + (double)h.b1 * attr[C * m.indices[3u * h.triangle + 1u] + c] +
                               (double)h.b2 * attr[C * m.indices[3u * h.triangle + 2u] + c];
                    sum[c] += x;
                    if (c < 3) /* the interpolated position is the hit point on the ray */
                        CHECK(fabs(x - ((double)o[c] + (double)h.t * d[c])) < 1e-4);
                }
            }
            if (up == 0) /* the highest-vertex ray: left to the equality with the reference */
                continue;
            CHECK_MSG(vis.fraction[(size_t)p * 80u + t] == (uint8_t)((255u * open + up / 2u) / up),
                      "point %u triangle %u: fraction %u, brute force %u of %u open", (unsigned)p, (unsigned)t,
                      (unsigned)vis.fraction[(size_t)p * 80u + t], (unsigned)open, (unsigned)up);
            if (open == up) {
                for (c = 0; c < C; c++)
                    CHECK(hm[c] == 0.0f);
                continue;
            }
            occluded_pairs++;
            for (c = 0; c < C; c++) {
                double want = sum[c] / (double)(up - open), e = fabs(hm[c] - want);
                worst = e > worst ? e : worst;
                CHECK_MSG(e < 2e-5, "point %u triangle %u channel %u: %g, brute force %g", (unsigned)p, (unsigned)t,
                          (unsigned)c, hm[c], want);
            }
        }
    }
    printf("closest hits vs brute force: %u occluded pairs, worst |error| %.3g\n", (unsigned)occluded_pairs, worst);
    CHECK(occluded_pairs > 200);
}

/* ---- determinism ---------------------------------------------------------------------------------------- */

static int gb_equal(const ltc_gbuffer *x, const ltc_gbuffer *y)
{
    size_t n = (size_t)x->width * x->height, p = x->point_count;
    int k, ok = x->point_count == y->point_count && !memcmp(x->coverage, y->coverage, n * sizeof(float)) &&
                !memcmp(x->pixel, y->pixel, p * 4u) && !memcmp(x->triangle, y->triangle, p * 4u) &&
                !memcmp(x->roughness, y->roughness, p * 4u) && !memcmp(x->metallic, y->metallic, p * 4u);
    for (k = 0; k < 3 && ok; k++)
        ok = !memcmp(x->position[k], y->position[k], p * 4u) && !memcmp(x->geometric_normal[k], y->geometric_normal[k], p * 4u) &&
             !memcmp(x->normal[k], y->normal[k], p * 4u) && !memcmp(x->view[k], y->view[k], p * 4u) &&
             !memcmp(x->base_color[k], y->base_color[k], p * 4u) && (k == 2 || !memcmp(x->uv[k], y->uv[k], p * 4u));
    return ok;
}

static void t_determinism(void)
{
    ltc_arena a;
    ltc_mesh m;
    ltc_scene sc;
    ltc_light_mesh L;
    ltc_camera cam;
    ltc_gbuffer gb0, hgb;
    ltc_visibility v0, h0;
    ltc_visibility_config hcfg;
    float eye[3] = {3.0f, -2.5f, 2.0f}, at[3] = {0, 0, 0.4f};
    ltc_port ports[5];
    int nports = 0, i;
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
    ltc_arena_init(&a, scene_mem(0), SCENE_MEM_SIZE);
    CHECK(floor_box_make(&m, &a));
    CHECK(ltc_scene_build(&sc, &m, &a, NULL) == LTC_OK);
    CHECK(ltc_light_icosphere(&L, 1, LTC_GRADATION_AFFINE, const_radiance, NULL, &a, NULL) == LTC_OK);
    look_at(&cam, 40, 30, 0.9f, eye, at);
    CHECK(ltc_gbuffer_render(&gb0, &sc, &cam, 2, NULL, &a, NULL) == LTC_OK);
    CHECK(ltc_visibility_compute(&v0, &sc, &gb0, &L, 5, NULL, &a, NULL) == LTC_OK);
    CHECK(gb0.point_count > 300);
    ltc_visibility_config_init(&hcfg); /* closest hits of the positions */
    hcfg.hit_attribute = m.positions;
    hcfg.hit_channels = 3;
    hgb = gb0;
    hgb.point_count = 200; /* the first 200 points (memory) */
    CHECK(ltc_visibility_compute_config(&h0, &sc, &hgb, &L, &hcfg, NULL, &a, NULL) == LTC_OK);
    for (i = 0; i < nports; i++) {
        ltc_arena_mark mk = ltc_arena_save(&a);
        ltc_gbuffer gb;
        ltc_visibility v;
        ltc_error err;
        ltc_error_clear(&err);
        CHECK_MSG(ltc_gbuffer_render(&gb, &sc, &cam, 2, &ports[i], &a, &err) == LTC_OK, "%s", err.message);
        CHECK_MSG(gb_equal(&gb0, &gb), "port %d: G-buffers differ", i);
        CHECK_MSG(ltc_visibility_compute(&v, &sc, &gb, &L, 5, &ports[i], &a, &err) == LTC_OK, "%s", err.message);
        CHECK_MSG(!memcmp(v0.fraction, v.fraction, (size_t)v.point_count * v.triangle_count), "port %d: visibility differs", i);
        gb.point_count = hgb.point_count;
        CHECK_MSG(ltc_visibility_compute_config(&v, &sc, &gb, &L, &hcfg, &ports[i], &a, &err) == LTC_OK, "%s", err.message);
        CHECK_MSG(!memcmp(h0.hit_mean, v.hit_mean, (size_t)v.point_count * v.triangle_count * 3u * sizeof(float)) &&
                      !memcmp(h0.fraction, v.fraction, (size_t)v.point_count * v.triangle_count),
                  "port %d: closest hits differ", i);
        ltc_arena_rewind(&a, mk);
    }
#ifdef LTC_TEST_HAVE_PTHREAD
    for (i = 0; i < 3; i++) {
        ltc_pthread_pool_stop(pools[i]);
        free(pool_mem[i]);
    }
#endif
}

/* ---- sizes ---------------------------------------------------------------------------------------------- */

/* a port of 3 workers that runs its tasks in order on the calling thread, as workers 0, 1, 2, 0, ... */
static unsigned three_workers(void *user)
{
    (void)user;
    return 3;
}
static ltc_status three_run(void *user, size_t n, ltc_task_fn fn, void *arg)
{
    size_t i;
    (void)user;
    for (i = 0; i < n; i++)
        fn(arg, i, (unsigned)(i % 3u));
    return LTC_OK;
}

#define SIZE_CHECK(label, need, call)                                                                          \
    do {                                                                                                    \
        ltc_arena a_;                                                                                       \
        ltc_arena_init(&a_, scene_mem(base), (need));                                                       \
        CHECK_MSG((call) == LTC_OK, "%s: does not fit %zu bytes", label, (size_t)(need));                   \
        CHECK_MSG(ltc_arena_high_water(&a_) == (need), "%s: used %zu of %zu", label, ltc_arena_high_water(&a_), \
                  (size_t)(need));                                                                          \
        ltc_arena_init(&a_, scene_mem(base), (need) - 1u);                                                  \
        CHECK_MSG((call) == LTC_ERR_NOMEM, "%s: fits one byte less", label);                               \
        CHECK_MSG(ltc_arena_used(&a_) == 0, "%s: the failed call left %zu bytes", label, ltc_arena_used(&a_)); \
    } while (0)

static void t_sizes(void)
{
    static const uint32_t counts[] = {1, 4, 5, 100, 1000};
    size_t i, base;
    ltc_arena a;
    for (i = 0; i < sizeof counts / sizeof counts[0]; i++) {
        ltc_mesh m;
        ltc_bvh b;
        ltc_scene sc;
        ltc_arena_init(&a, scene_mem(0), SCENE_MEM_SIZE);
        CHECK(soup_make(&m, &a, counts[i], 3u));
        base = (ltc_arena_used(&a) + 63u) & ~(size_t)63u;
        SIZE_CHECK("bvh", ltc_bvh_bytes(counts[i]), ltc_bvh_build(&b, m.positions, m.vertex_count, m.indices, counts[i], &a_, NULL));
        SIZE_CHECK("scene", ltc_scene_bytes(&m), ltc_scene_build(&sc, &m, &a_, NULL));
    }
    /* G-buffer and visibility of the floor and box (workers 1 and 3: a port that claims 3 workers) */
    {
        ltc_mesh m;
        ltc_scene sc;
        ltc_light_mesh L;
        ltc_camera cam;
        ltc_gbuffer gb;
        ltc_visibility vis;
        float eye[3] = {3.0f, -2.5f, 2.0f}, at[3] = {0, 0, 0.4f};
        ltc_arena_init(&a, scene_mem(0), SCENE_MEM_SIZE);
        CHECK(floor_box_make(&m, &a));
        CHECK(ltc_scene_build(&sc, &m, &a, NULL) == LTC_OK);
        CHECK(ltc_light_icosphere(&L, 1, LTC_GRADATION_AFFINE, const_radiance, NULL, &a, NULL) == LTC_OK);
        look_at(&cam, 37, 23, 0.9f, eye, at);
        base = (ltc_arena_used(&a) + 63u) & ~(size_t)63u;
        SIZE_CHECK("gbuffer", ltc_gbuffer_bytes(37, 23, 1), ltc_gbuffer_render(&gb, &sc, &cam, 2, NULL, &a_, NULL));
        SIZE_CHECK("gbuffer ss 16", ltc_gbuffer_bytes(37, 23, 4), ltc_gbuffer_render(&gb, &sc, &cam, 16, NULL, &a_, NULL));
        CHECK(ltc_gbuffer_render(&gb, &sc, &cam, 2, NULL, &a, NULL) == LTC_OK);
        base = (ltc_arena_used(&a) + 63u) & ~(size_t)63u;
        SIZE_CHECK("visibility", ltc_visibility_bytes(gb.point_count, 80, 1),
                   ltc_visibility_compute(&vis, &sc, &gb, &L, 4, NULL, &a_, NULL));
        SIZE_CHECK("visibility 64 rays", ltc_visibility_bytes(gb.point_count, 80, 1),
                   ltc_visibility_compute(&vis, &sc, &gb, &L, 64, NULL, &a_, NULL));
        {
            ltc_port three;
            three.version = LTC_PORT_VERSION;
            three.user = NULL;
            three.worker_count = three_workers;
            three.parallel_for = three_run;
            SIZE_CHECK("visibility 3 workers", ltc_visibility_bytes(gb.point_count, 80, 3),
                       ltc_visibility_compute(&vis, &sc, &gb, &L, 9, &three, &a_, NULL));
            {
                ltc_visibility_config cfg;
                float *attr;
                size_t keep = base;
                CHECK(ltc_arena_alloc_array(&a, 3u * (size_t)m.vertex_count, sizeof(float), 0, (void **)&attr) == LTC_OK);
                memcpy(attr, m.positions, 3u * (size_t)m.vertex_count * sizeof(float));
                base = (ltc_arena_used(&a) + 63u) & ~(size_t)63u;
                ltc_visibility_config_init(&cfg);
                cfg.rays = 7;
                SIZE_CHECK("visibility config 7 rays", ltc_visibility_config_bytes(gb.point_count, 80, 3, &cfg),
                           ltc_visibility_compute_config(&vis, &sc, &gb, &L, &cfg, &three, &a_, NULL));
                cfg.hit_attribute = attr;
                cfg.hit_channels = 3;
                cfg.method = LTC_VISIBILITY_BVH_RAYS;
                SIZE_CHECK("visibility hits, reference", ltc_visibility_config_bytes(gb.point_count, 80, 1, &cfg),
                           ltc_visibility_compute_config(&vis, &sc, &gb, &L, &cfg, NULL, &a_, NULL));
                cfg.method = LTC_VISIBILITY_OCCLUDER_MAP;
                SIZE_CHECK("visibility hits, 3 workers", ltc_visibility_config_bytes(gb.point_count, 80, 3, &cfg),
                           ltc_visibility_compute_config(&vis, &sc, &gb, &L, &cfg, &three, &a_, NULL));
                base = keep;
            }
            SIZE_CHECK("gbuffer 3 workers", ltc_gbuffer_bytes(37, 23, 3), ltc_gbuffer_render(&gb, &sc, &cam, 2, &three, &a_, NULL));
        }
    }
    CHECK(ltc_bvh_bytes(0) == SIZE_MAX && ltc_bvh_bytes(UINT32_MAX) == SIZE_MAX);
    CHECK(ltc_gbuffer_bytes(0, 5, 1) == SIZE_MAX && ltc_gbuffer_bytes(65536, 65536, 1) == SIZE_MAX);
    CHECK(ltc_scene_bytes(NULL) == SIZE_MAX);
    if (sizeof(size_t) == 4)
        CHECK(ltc_visibility_bytes(UINT32_MAX, UINT32_MAX, 1) == SIZE_MAX);
    CHECK(ltc_visibility_bytes(10, 10, 2) > ltc_visibility_bytes(10, 10, 1));
}

/* ---- bad input ------------------------------------------------------------------------------------------ */

static void t_bad_input(void)
{
    ltc_arena a;
    ltc_mesh m;
    ltc_bvh b;
    ltc_scene sc;
    ltc_camera cam;
    ltc_gbuffer gb;
    ltc_visibility vis;
    ltc_light_mesh L;
    ltc_error err;
    ltc_ray_hit h;
    float eye[3] = {0, -4, 1}, at[3] = {0, 0, 0}, nan = (float)NAN, o[3] = {0, 0, 0}, d[3] = {0, 0, 1};
    size_t used;
    ltc_arena_init(&a, scene_mem(0), SCENE_MEM_SIZE);
    CHECK(soup_make(&m, &a, 10, 1u));
    used = ltc_arena_used(&a);
    /* NaN position */
    m.positions[7] = nan;
    ltc_error_clear(&err);
    CHECK(ltc_bvh_build(&b, m.positions, m.vertex_count, m.indices, 10, &a, &err) == LTC_ERR_NOT_FINITE);
    CHECK(strstr(err.message, "not finite") != NULL);
    CHECK(ltc_scene_build(&sc, &m, &a, &err) == LTC_ERR_INVALID_ARG);
    CHECK(strstr(err.message, "not finite") != NULL);
    m.positions[7] = 0.25f;
    /* index out of range */
    m.indices[5] = m.vertex_count;
    CHECK(ltc_bvh_build(&b, m.positions, m.vertex_count, m.indices, 10, &a, &err) == LTC_ERR_INVALID_ARG);
    CHECK(strstr(err.message, "out of range") != NULL);
    CHECK(ltc_scene_build(&sc, &m, &a, &err) == LTC_ERR_INVALID_ARG);
    CHECK(strstr(err.message, "out of range") != NULL);
    m.indices[5] = 5;
    /* zero triangles */
    CHECK(ltc_bvh_build(&b, m.positions, m.vertex_count, m.indices, 0, &a, &err) == LTC_ERR_INVALID_ARG);
    CHECK(strstr(err.message, "no triangles") != NULL);
    {
        ltc_mesh empty = m;
        empty.index_count = 0;
        empty.primitive_count = 0;
        CHECK(ltc_scene_build(&sc, &empty, &a, &err) == LTC_ERR_INVALID_ARG);
        CHECK(strstr(err.message, "no triangles") != NULL);
    }
    CHECK(ltc_bvh_build(NULL, m.positions, m.vertex_count, m.indices, 10, &a, NULL) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_scene_build(&sc, NULL, &a, NULL) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_arena_used(&a) == used);
    /* a mesh of degenerate triangles only: built, never hit */
    {
        ltc_mesh dg;
        uint32_t i;
        CHECK(mesh_make(&dg, &a, 3, 1, 0));
        for (i = 0; i < 9; i++)
            dg.positions[i] = i < 3 ? 0.0f : (float)(i % 3);
        dg.positions[3] = dg.positions[6] = 0.0f; /* (0,0,0), (0,1,2), (0,1,2) */
        dg.indices[0] = 0, dg.indices[1] = 1, dg.indices[2] = 2;
        CHECK(ltc_bvh_build(&b, dg.positions, 3, dg.indices, 1, &a, NULL) == LTC_OK);
        CHECK(b.leaf_triangle_count == 0 && b.node_count == 1);
        CHECK(!ltc_bvh_intersect(&b, o, d, 0.0f, FLT_MAX, &h) && !ltc_bvh_occluded(&b, o, d, 0.0f, FLT_MAX));
    }
    /* NaN / zero rays: no hit, no crash */
    CHECK(ltc_scene_build(&sc, &m, &a, NULL) == LTC_OK);
    o[1] = nan;
    CHECK(!ltc_bvh_intersect(&sc.bvh, o, d, 0.0f, FLT_MAX, &h) && !ltc_bvh_occluded(&sc.bvh, o, d, 0.0f, FLT_MAX));
    o[1] = 0.0f, d[2] = 0.0f;
    CHECK(!ltc_bvh_intersect(&sc.bvh, o, d, 0.0f, FLT_MAX, &h) && !ltc_bvh_occluded(&sc.bvh, o, d, 0.0f, FLT_MAX));
    CHECK(!ltc_bvh_intersect(NULL, o, d, 0.0f, FLT_MAX, &h));
    /* bad camera, supersample */
    look_at(&cam, 16, 16, 0.8f, eye, at);
    used = ltc_arena_used(&a);
    CHECK(ltc_gbuffer_render(&gb, &sc, &cam, 0, NULL, &a, &err) == LTC_ERR_INVALID_ARG);
    CHECK(strstr(err.message, "supersample") != NULL);
    CHECK(ltc_gbuffer_render(&gb, &sc, &cam, 17, NULL, &a, &err) == LTC_ERR_INVALID_ARG);
    {
        ltc_camera bad = cam;
        bad.fx = 0.0f;
        CHECK(ltc_gbuffer_render(&gb, &sc, &bad, 1, NULL, &a, &err) == LTC_ERR_INVALID_ARG);
        CHECK(strstr(err.message, "camera") != NULL);
        bad = cam;
        bad.c2w[5] = nan;
        CHECK(ltc_gbuffer_render(&gb, &sc, &bad, 1, NULL, &a, &err) == LTC_ERR_INVALID_ARG);
        bad = cam;
        bad.c2w[0] = 2.0f; /* not a rotation */
        CHECK(ltc_gbuffer_render(&gb, &sc, &bad, 1, NULL, &a, &err) == LTC_ERR_INVALID_ARG);
        bad = cam;
        bad.width = 0;
        CHECK(ltc_gbuffer_render(&gb, &sc, &bad, 1, NULL, &a, &err) == LTC_ERR_INVALID_ARG);
    }
    {
        ltc_scene unbuilt;
        memset(&unbuilt, 0, sizeof unbuilt);
        CHECK(ltc_gbuffer_render(&gb, &unbuilt, &cam, 1, NULL, &a, &err) == LTC_ERR_INVALID_ARG);
        CHECK(ltc_gbuffer_render(&gb, &sc, NULL, 1, NULL, &a, &err) == LTC_ERR_INVALID_ARG);
    }
    CHECK(ltc_arena_used(&a) == used);
    /* visibility: rays 0 and 65, a NaN light vertex */
    CHECK(ltc_gbuffer_render(&gb, &sc, &cam, 1, NULL, &a, NULL) == LTC_OK);
    CHECK(ltc_light_icosphere(&L, 0, LTC_GRADATION_AFFINE, const_radiance, NULL, &a, NULL) == LTC_OK);
    used = ltc_arena_used(&a);
    CHECK(ltc_visibility_compute(&vis, &sc, &gb, &L, 0, NULL, &a, &err) == LTC_ERR_INVALID_ARG);
    CHECK(strstr(err.message, "rays") != NULL);
    CHECK(ltc_visibility_compute(&vis, &sc, &gb, &L, 65, NULL, &a, &err) == LTC_ERR_INVALID_ARG);
    {
        /* the config: an unknown method, hit channels 0 and 17, a NaN attribute, NULL */
        ltc_visibility_config cfg;
        float attr[2 * 64];
        uint32_t i;
        CHECK(m.vertex_count <= 64);
        for (i = 0; i < 2u * 64u; i++)
            attr[i] = 0.5f;
        ltc_visibility_config_init(&cfg);
        cfg.method = (ltc_visibility_method)7;
        CHECK(ltc_visibility_compute_config(&vis, &sc, &gb, &L, &cfg, NULL, &a, &err) == LTC_ERR_INVALID_ARG);
        CHECK(strstr(err.message, "method") != NULL);
        cfg.method = LTC_VISIBILITY_OCCLUDER_MAP;
        cfg.hit_attribute = attr;
        cfg.hit_channels = 0;
        CHECK(ltc_visibility_compute_config(&vis, &sc, &gb, &L, &cfg, NULL, &a, &err) == LTC_ERR_INVALID_ARG);
        CHECK(strstr(err.message, "hit_channels") != NULL);
        CHECK(ltc_visibility_config_bytes(10, 10, 1, &cfg) == SIZE_MAX);
        cfg.hit_channels = LTC_VISIBILITY_MAX_CHANNELS + 1u;
        CHECK(ltc_visibility_compute_config(&vis, &sc, &gb, &L, &cfg, NULL, &a, &err) == LTC_ERR_INVALID_ARG);
        CHECK(ltc_visibility_config_bytes(10, 10, 1, &cfg) == SIZE_MAX);
        cfg.hit_channels = 2;
        attr[2u * (m.vertex_count - 1u) + 1u] = nan;
        CHECK(ltc_visibility_compute_config(&vis, &sc, &gb, &L, &cfg, NULL, &a, &err) == LTC_ERR_NOT_FINITE);
        CHECK(strstr(err.message, "channel 1") != NULL);
        cfg.rays = 0;
        CHECK(ltc_visibility_config_bytes(10, 10, 1, &cfg) == SIZE_MAX);
        CHECK(ltc_visibility_compute_config(&vis, &sc, &gb, &L, NULL, NULL, &a, &err) == LTC_ERR_INVALID_ARG);
        CHECK(ltc_visibility_config_bytes(10, 10, 1, NULL) == SIZE_MAX);
    }
    L.vertex[4][3] = nan;
    CHECK(ltc_visibility_compute(&vis, &sc, &gb, &L, 4, NULL, &a, &err) == LTC_ERR_NOT_FINITE);
    L.vertex[4][3] = 0.0f, L.vertex[3][3] = 0.0f, L.vertex[5][3] = 0.0f;
    CHECK(ltc_visibility_compute(&vis, &sc, &gb, &L, 4, NULL, &a, &err) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_visibility_compute(&vis, &sc, NULL, &L, 4, NULL, &a, &err) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_arena_used(&a) == used);
    /* no points: an empty result */
    {
        ltc_gbuffer none = gb;
        ltc_light_mesh L2;
        CHECK(ltc_light_icosphere(&L2, 0, LTC_GRADATION_AFFINE, const_radiance, NULL, &a, NULL) == LTC_OK);
        none.point_count = 0;
        CHECK(ltc_visibility_compute(&vis, &sc, &none, &L2, 4, NULL, &a, NULL) == LTC_OK && vis.point_count == 0);
    }
}

LTC_TEST_MAIN({"bvh_brute", t_bvh_brute}, {"ray_triangle", t_ray_triangle}, {"watertight", t_watertight},
              {"gbuffer_quad", t_gbuffer_quad}, {"vertex_material", t_vertex_material}, {"normal_map", t_normal_map}, {"sampling", t_sampling},
              {"visibility_brute", t_visibility_brute}, {"visibility_convex", t_visibility_convex},
              {"visibility_methods", t_visibility_methods}, {"visibility_hits", t_visibility_hits},
              {"determinism", t_determinism}, {"sizes", t_sizes}, {"bad_input", t_bad_input})
