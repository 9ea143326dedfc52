/* tests/scene/scene_test.h -- helpers of the scene tests: a 64-aligned memory block, the shared-data path (the
 * one place that names the test data macro), procedural meshes (triangle soups, an icosphere with shared
 * vertices, a floor with a box), a look-at camera, brute-force rays over every triangle. */
#ifndef LTC_SCENE_TEST_H
#define LTC_SCENE_TEST_H

#include <float.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ltc_test.h"
#include "ltcir/ltcir.h"
#include "ltcir/port_serial.h"
#include "vec.h"
#ifdef LTC_TEST_HAVE_PTHREAD
#  include "ltcir/port_pthread.h"
#endif

/* ---- memory: 64-aligned views of one static block (sizes measured in it are the exact ones) ------------- */

#ifndef SCENE_MEM_SIZE
#  define SCENE_MEM_SIZE ((size_t)2 << 20) /* fits a Cortex-M board's 3 MiB of RAM */
#endif
static unsigned char scene_mem_raw[SCENE_MEM_SIZE + 64];
static inline unsigned char *scene_mem(size_t offset)
{
    uintptr_t p = (uintptr_t)scene_mem_raw;
    return (unsigned char *)((p + 63u) & ~(uintptr_t)63u) + offset;
}

/* ---- shared data ---------------------------------------------------------------------------------------- */

/* the test inputs (tests/ltc_test.h) */
#define scene_data_path ltc_test_data_path

/* ---- procedural meshes ---------------------------------------------------------------------------------- */

/* a mesh of one primitive with the given vertex / triangle counts (no normals, no uvs unless asked) */
static inline int mesh_make(ltc_mesh *m, ltc_arena *a, uint32_t vertices, uint32_t triangles, int uvs)
{
    if (ltc_mesh_alloc(m, a, vertices, 3u * triangles, 1, 0, 0, 0, uvs, NULL) != LTC_OK)
        return 0;
    m->primitives[0].first_vertex = 0;
    m->primitives[0].vertex_count = vertices;
    m->primitives[0].first_index = 0;
    m->primitives[0].index_count = 3u * triangles;
    m->primitives[0].material = -1;
    m->primitives[0].has_uvs = (uint32_t)(uvs != 0);
    return 1;
}

/* n random triangles in [-1, 1]^3 of sizes from 0.01 to 0.5; every 37th one degenerate (a repeated vertex) */
static inline int soup_make(ltc_mesh *m, ltc_arena *a, uint32_t n, unsigned long long seed)
{
    ltc_test_rng rng;
    uint32_t t;
    int k, c;
    if (!mesh_make(m, a, 3u * n, n, 0))
        return 0;
    rng.s = seed;
    for (t = 0; t < n; t++) {
        float centre[3], size = (float)(0.01 + 0.49 * ltc_test_uniform(&rng));
        for (k = 0; k < 3; k++)
            centre[k] = (float)(2.0 * ltc_test_uniform(&rng) - 1.0);
        for (c = 0; c < 3; c++)
            for (k = 0; k < 3; k++)
                m->positions[9u * t + 3u * (unsigned)c + (unsigned)k] =
                    centre[k] + size * (float)(2.0 * ltc_test_uniform(&rng) - 1.0);
        if (t % 37u == 36u)
            for (k = 0; k < 3; k++)
                m->positions[9u * t + 6u + (unsigned)k] = m->positions[9u * t + 3u + (unsigned)k];
        for (c = 0; c < 3; c++)
            m->indices[3u * t + (unsigned)c] = 3u * t + (unsigned)c;
    }
    ltc_mesh_update_bounds(m);
    return 1;
}

/* an icosphere of radius r (shared vertices: a closed, conforming mesh, counter-clockwise from outside) */
static inline uint32_t ico_vertices(unsigned subdiv) { return 10u * (1u << (2u * subdiv)) + 2u; }
static inline uint32_t ico_triangles(unsigned subdiv) { return 20u * (1u << (2u * subdiv)); }

static inline uint32_t ico_midpoint(ltc_mesh *m, uint32_t *nv, uint32_t *edge_a, uint32_t *edge_b, uint32_t *edge_m,
                             uint32_t *ne, uint32_t a, uint32_t b)
{
    uint32_t i, lo = a < b ? a : b, hi = a < b ? b : a;
    float p[3], l;
    int k;
    for (i = 0; i < *ne; i++)
        if (edge_a[i] == lo && edge_b[i] == hi)
            return edge_m[i];
    for (k = 0; k < 3; k++)
        p[k] = 0.5f * (m->positions[3u * a + (unsigned)k] + m->positions[3u * b + (unsigned)k]);
    l = sqrtf(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    for (k = 0; k < 3; k++)
        m->positions[3u * *nv + (unsigned)k] = p[k] / l;
    edge_a[*ne] = lo, edge_b[*ne] = hi, edge_m[*ne] = *nv;
    (*ne)++;
    return (*nv)++;
}

/* scratch for the edge table: 3 * (30 * 4^subdiv) uint32 from the arena (rewound) */
static inline int icosphere_make(ltc_mesh *m, ltc_arena *a, unsigned subdiv, float r)
{
    static const float t0 = 1.6180339887f;
    static const float base[12][3] = {{-1, 0, 0}, {1, 0, 0}, {-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0},
                                      {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}, {0, 0, -1}, {0, 0, 1}};
    static const uint32_t faces[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                          {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                          {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                          {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
    uint32_t nv = 12, nt = 20, s, t, *tri, *edge_a, *edge_b, *edge_m, ne;
    ltc_arena_mark mk;
    size_t edges = 30u * (1u << (2u * subdiv));
    int k;
    if (!mesh_make(m, a, ico_vertices(subdiv), ico_triangles(subdiv), 0))
        return 0;
    for (t = 0; t < 12; t++) { /* (-1, t0, 0), (1, t0, 0), ... as in the classic construction */
        float p[3], l;
        for (k = 0; k < 3; k++)
            p[k] = base[t][k];
        if (t < 4)
            p[1] = t < 2 ? t0 : -t0;
        else if (t < 8)
            p[2] = t < 6 ? t0 : -t0;
        else
            p[0] = t < 10 ? t0 : -t0;
        l = sqrtf(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        for (k = 0; k < 3; k++)
            m->positions[3u * t + (unsigned)k] = p[k] / l;
    }
    for (t = 0; t < 20; t++)
        for (k = 0; k < 3; k++)
            m->indices[3u * t + (unsigned)k] = faces[t][k];
    mk = ltc_arena_save(a);
    if (ltc_arena_alloc_array(a, edges, sizeof(uint32_t), 0, (void **)&edge_a) != LTC_OK ||
        ltc_arena_alloc_array(a, edges, sizeof(uint32_t), 0, (void **)&edge_b) != LTC_OK ||
        ltc_arena_alloc_array(a, edges, sizeof(uint32_t), 0, (void **)&edge_m) != LTC_OK ||
        ltc_arena_alloc_array(a, 3u * ico_triangles(subdiv), sizeof(uint32_t), 0, (void **)&tri) != LTC_OK)
        return 0;
    for (s = 0; s < subdiv; s++) {
        uint32_t out = 0;
        ne = 0;
        for (t = 0; t < nt; t++) {
            uint32_t v0 = m->indices[3u * t], v1 = m->indices[3u * t + 1u], v2 = m->indices[3u * t + 2u];
            uint32_t a01 = ico_midpoint(m, &nv, edge_a, edge_b, edge_m, &ne, v0, v1);
            uint32_t a12 = ico_midpoint(m, &nv, edge_a, edge_b, edge_m, &ne, v1, v2);
            uint32_t a20 = ico_midpoint(m, &nv, edge_a, edge_b, edge_m, &ne, v2, v0);
            uint32_t f[4][3];
            int q;
            f[0][0] = v0, f[0][1] = a01, f[0][2] = a20;
            f[1][0] = v1, f[1][1] = a12, f[1][2] = a01;
            f[2][0] = v2, f[2][1] = a20, f[2][2] = a12;
            f[3][0] = a01, f[3][1] = a12, f[3][2] = a20;
            for (q = 0; q < 4; q++)
                for (k = 0; k < 3; k++)
                    tri[out++] = f[q][k];
        }
        nt *= 4u;
        memcpy(m->indices, tri, 3u * nt * sizeof(uint32_t));
    }
    ltc_arena_rewind(a, mk);
    for (t = 0; t < 3u * nv; t++)
        m->positions[t] *= r;
    ltc_mesh_update_bounds(m);
    return 1;
}

/* a floor [-2, 2]^2 at z = 0 (a grid of 8 x 8 quads) and a closed box [-0.5, 0.5]^2 x [0.3, 1.1] above it */
static inline int floor_box_make(ltc_mesh *m, ltc_arena *a)
{
    static const float bx[8][3] = {{-0.5f, -0.5f, 0.3f}, {0.5f, -0.5f, 0.3f}, {0.5f, 0.5f, 0.3f}, {-0.5f, 0.5f, 0.3f},
                                   {-0.5f, -0.5f, 1.1f}, {0.5f, -0.5f, 1.1f}, {0.5f, 0.5f, 1.1f}, {-0.5f, 0.5f, 1.1f}};
    static const uint32_t bf[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                                       {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
    uint32_t i, j, v = 0, t = 0, g = 8;
    if (!mesh_make(m, a, (g + 1u) * (g + 1u) + 8u, 2u * g * g + 12u, 1))
        return 0;
    for (i = 0; i <= g; i++)
        for (j = 0; j <= g; j++, v++) {
            m->positions[3u * v] = -2.0f + 4.0f * (float)j / (float)g;
            m->positions[3u * v + 1u] = -2.0f + 4.0f * (float)i / (float)g;
            m->positions[3u * v + 2u] = 0.0f;
            m->uvs[2u * v] = (float)j / (float)g;
            m->uvs[2u * v + 1u] = 1.0f - (float)i / (float)g;
        }
    for (i = 0; i < g; i++)
        for (j = 0; j < g; j++) {
            uint32_t q = i * (g + 1u) + j, idx[6];
            int k;
            idx[0] = q, idx[1] = q + 1u, idx[2] = q + g + 2u, idx[3] = q, idx[4] = q + g + 2u, idx[5] = q + g + 1u;
            for (k = 0; k < 6; k++)
                m->indices[3u * t + (unsigned)k] = idx[k];
            t += 2u;
        }
    for (i = 0; i < 8; i++, v++) {
        int k;
        for (k = 0; k < 3; k++)
            m->positions[3u * v + (unsigned)k] = bx[i][k];
        m->uvs[2u * v] = m->uvs[2u * v + 1u] = 0.5f;
    }
    for (i = 0; i < 12; i++, t++) {
        int k;
        for (k = 0; k < 3; k++)
            m->indices[3u * t + (unsigned)k] = (g + 1u) * (g + 1u) + bf[i][k];
    }
    ltc_mesh_update_bounds(m);
    return 1;
}

/* ---- cameras -------------------------------------------------------------------------------------------- */

/* a pinhole camera at `eye` looking at `at`, world up +Z (camera -Z forward, +Y up) */
static inline void look_at(ltc_camera *c, uint32_t w, uint32_t h, float fov_x, const float eye[3], const float at[3])
{
    float f[3], r[3], u[3], up[3] = {0.0f, 0.0f, 1.0f}, l;
    int k;
    memset(c, 0, sizeof *c);
    ltc_camera_intrinsics(c, w, h, fov_x, 0.0f, 0.0f, 0.0f, 0.0f, NULL);
    for (k = 0; k < 3; k++)
        f[k] = at[k] - eye[k];
    l = sqrtf(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (k = 0; k < 3; k++)
        f[k] /= l;
    if (fabsf(f[2]) > 0.999f)
        up[0] = 1.0f, up[2] = 0.0f;
    r[0] = f[1] * up[2] - f[2] * up[1], r[1] = f[2] * up[0] - f[0] * up[2], r[2] = f[0] * up[1] - f[1] * up[0];
    l = sqrtf(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    for (k = 0; k < 3; k++)
        r[k] /= l;
    u[0] = r[1] * f[2] - r[2] * f[1], u[1] = r[2] * f[0] - r[0] * f[2], u[2] = r[0] * f[1] - r[1] * f[0];
    for (k = 0; k < 3; k++) {
        c->c2w[4 * k + 0] = r[k];
        c->c2w[4 * k + 1] = u[k];
        c->c2w[4 * k + 2] = -f[k];
        c->c2w[4 * k + 3] = eye[k];
    }
    c->c2w[15] = 1.0f;
}

/* ---- brute force ---------------------------------------------------------------------------------------- */

static inline const float *tri_vertex(const ltc_mesh *m, uint32_t t, int c)
{
    return m->positions + 3u * (size_t)m->indices[3u * t + (unsigned)c];
}

/* the closest hit over every triangle with the BVH's own triangle test (the first triangle on equal t) */
static inline int brute_intersect(const ltc_mesh *m, const float o[3], const float d[3], float t_min, float t_max,
                           ltc_ray_hit *hit)
{
    uint32_t t, n = m->index_count / 3u;
    int found = 0;
    for (t = 0; t < n; t++) {
        ltc_ray_hit h;
        if (ltc_ray_triangle(o, d, tri_vertex(m, t, 0), tri_vertex(m, t, 1), tri_vertex(m, t, 2), t_min, t_max, &h)) {
            t_max = h.t;
            h.triangle = t;
            *hit = h;
            found = 1;
        }
    }
    return found;
}

static inline int brute_occluded(const ltc_mesh *m, const float o[3], const float d[3], float t_min, float t_max)
{
    uint32_t t, n = m->index_count / 3u;
    for (t = 0; t < n; t++)
        if (ltc_ray_triangle(o, d, tri_vertex(m, t, 0), tri_vertex(m, t, 1), tri_vertex(m, t, 2), t_min, t_max, NULL))
            return 1;
    return 0;
}

/* a uniformly random unit vector */
static inline void random_dir(ltc_test_rng *r, float d[3])
{
    double z = 2.0 * ltc_test_uniform(r) - 1.0, phi = 6.283185307179586 * ltc_test_uniform(r), s = sqrt(1.0 - z * z);
    d[0] = (float)(s * cos(phi));
    d[1] = (float)(s * sin(phi));
    d[2] = (float)z;
}

/* ---- the occluder map against the reference ---------------------------------------------------------- */

/* the visibility of gb under L by cfg's method and by the reference; 1 when the fractions (and the hit means)
 * are bitwise equal. *map gets the map's result (its memory stays in the arena) */
static inline int methods_agree(const ltc_scene *sc, const ltc_gbuffer *gb, const ltc_light_mesh *L, ltc_visibility_config cfg,
                         ltc_arena *a, ltc_visibility *map, const char *what)
{
    ltc_visibility ref;
    ltc_error err;
    size_t pairs, i, diff = 0, hdiff = 0;
    ltc_error_clear(&err);
    cfg.method = LTC_VISIBILITY_BVH_RAYS;
    CHECK_MSG(ltc_visibility_compute_config(&ref, sc, gb, L, &cfg, NULL, a, &err) == LTC_OK, "%s: %s", what, err.message);
    cfg.method = LTC_VISIBILITY_OCCLUDER_MAP;
    CHECK_MSG(ltc_visibility_compute_config(map, sc, gb, L, &cfg, NULL, a, &err) == LTC_OK, "%s: %s", what, err.message);
    pairs = (size_t)ref.point_count * ref.triangle_count;
    for (i = 0; i < pairs; i++)
        diff += ref.fraction[i] != map->fraction[i];
    if (cfg.hit_attribute)
        for (i = 0; i < pairs * cfg.hit_channels; i++)
            hdiff += memcmp(&ref.hit_mean[i], &map->hit_mean[i], sizeof(float)) != 0;
    printf("%s: %zu pairs, %zu fractions and %zu hit values differ; %llu of %llu directions traced, %llu of %u points "
           "empty, %llu traced whole\n",
           what, pairs, diff, hdiff, (unsigned long long)map->stats.traced, (unsigned long long)map->stats.directions,
           (unsigned long long)map->stats.points_empty, (unsigned)map->point_count, (unsigned long long)map->stats.points_fallback);
    CHECK_MSG(diff == 0 && hdiff == 0, "%s: the occluder map differs from the reference", what);
    CHECK(ref.stats.traced == ref.stats.directions && ref.stats.points_empty == 0);
    return diff == 0 && hdiff == 0;
}

#endif
