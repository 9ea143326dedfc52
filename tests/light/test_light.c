/* tests/light/test_light.c -- the indexed light (shared vertices, radiance per vertex): icosphere topology,
 * agreement with the triangle soup, the gradation basis, validation, exact sizes. */
#include <stdint.h>

#include "ltcir/light.h"
#include "ltc_test.h"

static unsigned char mem_raw[(1 << 20) + 64]; /* fits a Cortex-M board's RAM */
#define MEM_SIZE ((size_t)1 << 20)
static unsigned char *mem_aligned(void) { return ltc_test_align64(mem_raw); }

static void sky(void *user, const float d[3], float rgb[3])
{
    float up = d[2] > 0.0f ? d[2] : 0.0f, s = d[0] * 0.6f + d[1] * 0.0f + d[2] * 0.8f;
    (void)user;
    rgb[0] = 0.1f + up + (s > 0.9f ? 5.0f : 0.0f);
    rgb[1] = 0.2f + 0.5f * up + 0.3f * d[0] * d[0];
    rgb[2] = 0.3f + 0.2f * d[1] * d[1];
}

/* every directed edge appears once and its reverse once: a closed, conforming (crack-free) mesh */
static int conforming(const ltc_light *l)
{
    uint32_t t, u, k, j;
    for (t = 0; t < l->triangle_count; t++)
        for (k = 0; k < 3; k++) {
            uint32_t a = l->triangles[3 * t + k], b = l->triangles[3 * t + (k + 1) % 3];
            int same = 0, rev = 0;
            for (u = 0; u < l->triangle_count; u++)
                for (j = 0; j < 3; j++) {
                    uint32_t c = l->triangles[3 * u + j], d = l->triangles[3 * u + (j + 1) % 3];
                    same += c == a && d == b;
                    rev += c == b && d == a;
                }
            if (same != 1 || rev != 1)
                return 0;
        }
    return 1;
}

static void t_icosphere(void)
{
    unsigned s;
    for (s = 0; s <= 4; s++) {
        ltc_arena a;
        ltc_light l;
        ltc_error err;
        uint32_t nv = (uint32_t)ltc_icosphere_vertices(s), nt = (uint32_t)ltc_icosphere_triangles(s);
        ltc_arena_init(&a, mem_aligned(), MEM_SIZE);
        CHECK_MSG(ltc_light_alloc(&l, nv, nt, LTC_GRADATION_AFFINE, &a, &err) == LTC_OK, "%s", err.message);
        CHECK_MSG(ltc_light_set_icosphere(&l, s, &err) == LTC_OK, "%s", err.message);
        CHECK_EQ_INT(l.vertex_count, nv);
        CHECK_EQ_INT(l.triangle_count, nt);
        CHECK_MSG(ltc_light_validate(&l, &err) == LTC_OK, "subdiv %u: %s", s, err.message);
        if (s <= 2)
            CHECK_MSG(conforming(&l), "subdiv %u is not a closed conforming mesh", s);
        /* too small a light */
        if (s > 0) {
            ltc_light small;
            CHECK(ltc_light_alloc(&small, nv - 1, nt, LTC_GRADATION_AFFINE, &a, &err) == LTC_OK);
            CHECK(ltc_light_set_icosphere(&small, s, &err) == LTC_ERR_LIMIT);
        }
    }
    CHECK_EQ_INT(ltc_icosphere_vertices(3), 642);
    CHECK_EQ_INT(ltc_icosphere_vertices(7), 0);
}

/* the soup built from the indexed light equals ltc_light_icosphere's, bit for bit, for both models */
static void t_matches_soup(void)
{
    int model;
    for (model = 0; model < 2; model++) {
        ltc_arena a;
        ltc_light l;
        ltc_light_mesh direct, from;
        ltc_error err;
        size_t i;
        int k;
        const unsigned s = 3;
        ltc_arena_init(&a, mem_aligned(), MEM_SIZE);
        CHECK(ltc_light_icosphere(&direct, s, (ltc_gradation_model)model, sky, NULL, &a, &err) == LTC_OK);
        CHECK(ltc_light_alloc(&l, (uint32_t)ltc_icosphere_vertices(s), (uint32_t)ltc_icosphere_triangles(s),
                              (ltc_gradation_model)model, &a, &err) == LTC_OK);
        CHECK(ltc_light_set_icosphere(&l, s, &err) == LTC_OK);
        CHECK(ltc_light_sample(&l, sky, NULL, &err) == LTC_OK);
        CHECK(ltc_light_mesh_alloc(&from, l.triangle_count, (ltc_gradation_model)model, &a, &err) == LTC_OK);
        CHECK_MSG(ltc_light_to_mesh(&l, &from, from.triangle_count, &err) == LTC_OK, "%s", err.message);
        CHECK_EQ_INT(from.triangle_count, direct.triangle_count);
        for (i = 0; i < direct.triangle_count; i++) {
            int same = 1;
            for (k = 0; k < 9; k++)
                same &= from.vertex[k][i] == direct.vertex[k][i];
            for (k = 0; k < 3; k++)
                same &= from.constant[k][i] == direct.constant[k][i] && from.slope[k][0][i] == direct.slope[k][0][i] &&
                        from.slope[k][1][i] == direct.slope[k][1][i] && from.slope[k][2][i] == direct.slope[k][2][i];
            CHECK_MSG(same, "model %d triangle %zu differs from the soup", model, i);
            if (!same)
                break;
        }
        /* a soup of another model or too small is refused */
        CHECK(ltc_light_to_mesh(&l, &from, from.triangle_count - 1, &err) == LTC_ERR_LIMIT);
        from.model = (ltc_gradation_model)(1 - model);
        CHECK(ltc_light_to_mesh(&l, &from, from.triangle_count, &err) == LTC_ERR_INVALID_ARG);
    }
}

/* the basis applied to the vertex radiances gives the fitted coefficients: rendering is linear in them */
static void t_basis(void)
{
    int model;
    ltc_test_rng rng = {7};
    for (model = 0; model < 2; model++) {
        ltc_arena a;
        ltc_light l;
        ltc_error err;
        uint32_t t;
        ltc_arena_init(&a, mem_aligned(), MEM_SIZE);
        CHECK(ltc_light_alloc(&l, 162, 320, (ltc_gradation_model)model, &a, &err) == LTC_OK);
        CHECK(ltc_light_set_icosphere(&l, 2, &err) == LTC_OK);
        for (t = 0; t < l.triangle_count; t++) {
            float basis[4][3], v[3][3], rad[3];
            ltc_gradation L;
            int k, j;
            for (k = 0; k < 3; k++) {
                for (j = 0; j < 3; j++)
                    v[k][j] = l.direction[3 * l.triangles[3 * t + k] + j];
                rad[k] = (float)(10.0 * ltc_test_uniform(&rng));
            }
            CHECK_MSG(ltc_light_gradation_basis(&l, t, basis, &err) == LTC_OK, "%s", err.message);
            CHECK(ltc_gradation_fit((const float(*)[3])v, rad, (ltc_gradation_model)model, &L, &err) == LTC_OK);
            {
                double c = 0, g[3] = {0, 0, 0}, scale = fabs(L.constant) + fabs(L.slope[0]) + fabs(L.slope[1]) +
                                                         fabs(L.slope[2]);
                for (k = 0; k < 3; k++) {
                    c += (double)basis[0][k] * rad[k];
                    for (j = 0; j < 3; j++)
                        g[j] += (double)basis[1 + j][k] * rad[k];
                }
                CHECK_NEAR(c, L.constant, 1e-5 * scale, 0.0);
                for (j = 0; j < 3; j++)
                    CHECK_NEAR(g[j], L.slope[j], 1e-5 * scale, 0.0);
            }
        }
        CHECK(ltc_light_gradation_basis(&l, l.triangle_count, NULL, &err) == LTC_ERR_INVALID_ARG);
    }
}

static void t_validate(void)
{
    ltc_arena a;
    ltc_light l;
    ltc_error err;
    uint32_t keep;
    ltc_arena_init(&a, mem_aligned(), MEM_SIZE);
    CHECK(ltc_light_alloc(&l, 42, 80, LTC_GRADATION_AFFINE, &a, &err) == LTC_OK);
    CHECK(ltc_light_set_icosphere(&l, 1, &err) == LTC_OK);
    CHECK(ltc_light_sample(&l, sky, NULL, &err) == LTC_OK);
    CHECK(ltc_light_validate(&l, &err) == LTC_OK);
    l.radiance[5] = -1.0f;
    CHECK(ltc_light_validate(&l, &err) == LTC_ERR_INVALID_ARG && strstr(err.message, "vertex 1") != NULL);
    l.radiance[5] = 0.5f;
    l.direction[3] *= 2.0f;
    CHECK(ltc_light_validate(&l, &err) == LTC_ERR_FORMAT && strstr(err.message, "vertex 1") != NULL);
    l.direction[3] *= 0.5f;
    keep = l.triangles[7];
    l.triangles[7] = 42;
    CHECK(ltc_light_validate(&l, &err) == LTC_ERR_FORMAT && strstr(err.message, "triangle 2") != NULL);
    l.triangles[7] = l.triangles[8];
    l.triangles[8] = keep;
    CHECK(ltc_light_validate(&l, &err) == LTC_ERR_DEGENERATE && strstr(err.message, "triangle 2") != NULL);
    CHECK(ltc_light_alloc(&l, 1, 1, (ltc_gradation_model)5, &a, &err) == LTC_ERR_INVALID_ARG);
}

/* ltc_light_bytes and ltc_light_mesh_bytes are exact: the allocation fits, one byte less fails cleanly */
static void t_sizes(void)
{
    static const uint32_t nv[] = {1, 12, 642, 1000}, nt[] = {1, 20, 1280, 3};
    int i;
    for (i = 0; i < 4; i++) {
        size_t need = ltc_light_bytes(nv[i], nt[i]), needm = ltc_light_mesh_bytes(nt[i]);
        ltc_arena a;
        ltc_light l;
        ltc_light_mesh m;
        ltc_error err;
        ltc_arena_init(&a, mem_aligned(), need);
        CHECK(ltc_light_alloc(&l, nv[i], nt[i], LTC_GRADATION_AFFINE, &a, &err) == LTC_OK);
        ltc_arena_init(&a, mem_aligned(), need - 1);
        CHECK(ltc_light_alloc(&l, nv[i], nt[i], LTC_GRADATION_AFFINE, &a, &err) == LTC_ERR_NOMEM);
        CHECK(ltc_arena_used(&a) == 0 && l.direction == NULL);
        ltc_arena_init(&a, mem_aligned(), needm);
        CHECK(ltc_light_mesh_alloc(&m, nt[i], LTC_GRADATION_LINEAR, &a, &err) == LTC_OK);
        ltc_arena_init(&a, mem_aligned(), needm - 1);
        CHECK(ltc_light_mesh_alloc(&m, nt[i], LTC_GRADATION_LINEAR, &a, &err) == LTC_ERR_NOMEM);
        CHECK(ltc_arena_used(&a) == 0);
    }
    {   /* the largest capacities: 120 GiB on a 64-bit host, an overflow (SIZE_MAX) with a 32-bit size_t */
        size_t b = ltc_light_bytes(UINT32_MAX, UINT32_MAX);
        CHECK(sizeof(size_t) > 4 ? b > (size_t)UINT32_MAX && b != SIZE_MAX : b == SIZE_MAX);
    }
}

/* the locator finds, for every direction, a triangle that contains it -- the one brute force finds, or on a
 * shared edge a neighbour that contains it as well -- and its size is exact */
static void t_locator(void)
{
    unsigned s;
    ltc_test_rng rng = {11};
    for (s = 0; s <= 4; s++) {
        ltc_arena a, b;
        ltc_light_mesh m;
        ltc_light_locator loc;
        ltc_error err;
        size_t need;
        int i;
        ltc_arena_init(&a, mem_aligned(), MEM_SIZE / 2);
        CHECK(ltc_light_icosphere(&m, s, LTC_GRADATION_AFFINE, sky, NULL, &a, &err) == LTC_OK);
        need = ltc_light_locator_bytes(m.triangle_count);
        /* exact: the index fits its size from offset 0 and fails cleanly with one byte less */
        ltc_arena_init(&b, mem_aligned() + MEM_SIZE / 2, need - 1);
        CHECK(ltc_light_locator_build(&loc, &m, &b, &err) == LTC_ERR_NOMEM && ltc_arena_used(&b) == 0);
        ltc_arena_init(&b, mem_aligned() + MEM_SIZE / 2, need);
        CHECK_MSG(ltc_light_locator_build(&loc, &m, &b, &err) == LTC_OK, "%s", err.message);
        for (i = 0; i < 20000; i++) {
            double z = 2 * ltc_test_uniform(&rng) - 1, p = 6.283185307179586 * ltc_test_uniform(&rng);
            double r = sqrt(1 - z * z);
            float d[3], got[3], want[3];
            long t;
            d[0] = (float)(r * cos(p)), d[1] = (float)(r * sin(p)), d[2] = (float)z;
            if (i < 6) { /* the poles, the seam (-x) and +-y */
                static const float special[6][3] = {{0, 0, 1}, {0, 0, -1}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0},
                                                    {-0.6f, 0, 0.8f}};
                d[0] = special[i][0], d[1] = special[i][1], d[2] = special[i][2];
            }
            t = ltc_light_locate(&loc, d);
            CHECK_MSG(t >= 0, "subdiv %u: no triangle for (%g, %g, %g)", s, d[0], d[1], d[2]);
            if (t < 0)
                break;
            ltc_light_locator_radiance(&loc, d, got);
            ltc_light_mesh_radiance(&m, d, want);
            /* equal unless d is on an edge, where the two triangles' values agree to rounding anyway */
            CHECK_NEAR(got[0], want[0], 2e-3 * (fabs(want[0]) + 1), 0);
            CHECK_NEAR(got[1], want[1], 2e-3 * (fabs(want[1]) + 1), 0);
            {
                /* it contains d: all three edge planes have d on their inside */
                float v[3][3], n[3];
                int k, j;
                for (k = 0; k < 3; k++)
                    for (j = 0; j < 3; j++)
                        v[k][j] = m.vertex[3 * k + j][t];
                for (k = 0; k < 3; k++) {
                    const float *p0 = v[k], *p1 = v[(k + 1) % 3];
                    n[0] = p0[1] * p1[2] - p0[2] * p1[1], n[1] = p0[2] * p1[0] - p0[0] * p1[2],
                    n[2] = p0[0] * p1[1] - p0[1] * p1[0];
                    CHECK(n[0] * d[0] + n[1] * d[1] + n[2] * d[2] >= -1e-5f);
                }
            }
        }
        {
            float zero[3] = {0, 0, 0};
            CHECK(ltc_light_locate(&loc, zero) == -1);
        }
    }
}

/* A mesh of long, thin triangles (lunes from pole to equator: every cap reaches a pole, so each triangle lists a
 * whole band of cells) overflows the default grid's capacity: the build coarsens the grid, stays within
 * ltc_light_locator_bytes, and every direction still finds a triangle that contains it. */
static void t_locator_thin(void)
{
    enum { N = 512 };
    ltc_arena a, b;
    ltc_light_mesh m;
    ltc_light_locator loc;
    ltc_error err;
    ltc_test_rng rng = {5};
    size_t i, need;
    int k, found_all = 1;
    ltc_arena_init(&a, mem_aligned(), MEM_SIZE / 2);
    CHECK(ltc_light_mesh_alloc(&m, 2u * N, LTC_GRADATION_AFFINE, &a, &err) == LTC_OK);
    for (i = 0; i < N; i++) {
        double p0 = 6.283185307179586 * (double)i / N, p1 = 6.283185307179586 * (double)(i + 1) / N;
        float e0[3], e1[3], np[3] = {0, 0, 1}, sp[3] = {0, 0, -1};
        const float *top[3], *bot[3];
        e0[0] = (float)cos(p0), e0[1] = (float)sin(p0), e0[2] = 0;
        e1[0] = (float)cos(p1), e1[1] = (float)sin(p1), e1[2] = 0;
        top[0] = np, top[1] = e0, top[2] = e1; /* counter-clockwise seen from outside */
        bot[0] = sp, bot[1] = e1, bot[2] = e0;
        for (k = 0; k < 9; k++) {
            m.vertex[k][i] = top[k / 3][k % 3];
            m.vertex[k][N + i] = bot[k / 3][k % 3];
        }
    }
    for (k = 0; k < 3; k++) {
        memset(m.constant[k], 0, 2u * N * sizeof(float));
        memset(m.slope[k][0], 0, 2u * N * sizeof(float));
        memset(m.slope[k][1], 0, 2u * N * sizeof(float));
        memset(m.slope[k][2], 0, 2u * N * sizeof(float));
    }
    need = ltc_light_locator_bytes(m.triangle_count);
    ltc_arena_init(&b, mem_aligned() + MEM_SIZE / 2, need);
    CHECK_MSG(ltc_light_locator_build(&loc, &m, &b, &err) == LTC_OK, "%s", err.message);
    CHECK(ltc_arena_high_water(&b) <= need);
    CHECK_MSG(loc.grid_v < 23u, "the grid was not coarsened (%u rows)", (unsigned)loc.grid_v); /* default: 23 x 46 */
    for (i = 0; i < 5000; i++) {
        double z = 2 * ltc_test_uniform(&rng) - 1, p = 6.283185307179586 * ltc_test_uniform(&rng), r = sqrt(1 - z * z);
        float d[3];
        long t;
        d[0] = (float)(r * cos(p)), d[1] = (float)(r * sin(p)), d[2] = (float)z;
        t = ltc_light_locate(&loc, d);
        if (t < 0) {
            found_all = 0;
            continue;
        }
        for (k = 0; k < 3; k++) {
            float p0[3], p1[3], n[3];
            int j;
            for (j = 0; j < 3; j++)
                p0[j] = m.vertex[3 * k + j][t], p1[j] = m.vertex[3 * ((k + 1) % 3) + j][t];
            n[0] = p0[1] * p1[2] - p0[2] * p1[1], n[1] = p0[2] * p1[0] - p0[0] * p1[2], n[2] = p0[0] * p1[1] - p0[1] * p1[0];
            CHECK(n[0] * d[0] + n[1] * d[1] + n[2] * d[2] >= -1e-5f);
        }
    }
    CHECK_MSG(found_all, "a direction found no triangle");
}

LTC_TEST_MAIN({"icosphere", t_icosphere}, {"locator", t_locator}, {"locator_thin", t_locator_thin}, {"matches_soup", t_matches_soup}, {"basis", t_basis},
              {"validate", t_validate}, {"sizes", t_sizes})
