/* tests/shade/test_shade.c -- shading under gradation light meshes: the constant-environment identities,
 * agreement with a double-precision Monte Carlo reference of the glTF BRDF under the same light mesh,
 * bitwise determinism of batches across worker counts, exact memory sizes, bad input. */
#include <stdint.h>

#include "ltcir/ggx.h"
#include "ltcir/port_serial.h"
#include "ltcir/shade.h"
#ifdef LTC_CORE_DOUBLE
#  include "ref/render_ref.h"
#endif
#ifdef LTC_TEST_HAVE_PTHREAD
#  include "ltcir/port_pthread.h"
#endif
#include "ltc_test.h"
#include "ltc_test_lights.h"

static unsigned char mem_raw[(2 << 20) + 64];
#define MEM_SIZE ((size_t)2 << 20) /* fits a Cortex-M board's 3 MiB of RAM */
/* a 64-byte-aligned view of mem_raw, so that measured arena sizes are the exact ones */
static unsigned char *mem_at(size_t offset)
{
    uintptr_t p = (uintptr_t)mem_raw;
    return (unsigned char *)((p + 63u) & ~(uintptr_t)63u) + offset;
}
#define mem mem_at(0)

static void setup(ltc_arena *a, ltc_mapper *mp, ltc_light_mesh *mesh, unsigned subdiv, ltc_gradation_model model,
                  ltc_radiance_fn fn, void *user)
{
    ltc_error err;
    ltc_error_clear(&err);
    ltc_arena_init(a, mem, MEM_SIZE);
    CHECK_MSG(ltc_mapper_init_mlp(mp, NULL, &err) == LTC_OK, "%s", err.message);
    CHECK_MSG(ltc_light_icosphere(mesh, subdiv, model, fn, user, a, &err) == LTC_OK, "%s", err.message);
}

static void t_constant_env(void)
{
    static const float L[3] = {1.0f, 2.0f, 0.5f};
    static const float views[][3] = {{0.0f, 0.0f, 1.0f}, {0.5f, 0.0f, 0.8f}, {-0.3f, 0.9f, 0.2f}, {1.0f, 0.0f, 0.02f}};
    static const float rough[] = {0.05f, 0.3f, 0.7f, 1.0f};
    int model, vi, ri, ch;
    for (model = 0; model < 2; model++) {
        ltc_arena a;
        ltc_mapper mp;
        ltc_light_mesh mesh;
        setup(&a, &mp, &mesh, 1, (ltc_gradation_model)model, const_radiance, (void *)L);
        CHECK_EQ_INT(mesh.triangle_count, 80);
        for (vi = 0; vi < 4; vi++) {
            for (ri = 0; ri < 4; ri++) {
                static const float n[3] = {0.0f, 0.0f, 1.0f};
                ltc_surface m = {{1.0f, 1.0f, 1.0f}, 0.0f, 0.0f};
                ltc_brdf_terms t;
                float rgb[3];
                ltc_error err;
                m.roughness = rough[ri];
                CHECK_MSG(ltc_shade_point(&mp, &mesh, LTC_SIMD_SCALAR, n, views[vi], &m, &a, rgb, &t, &err) == LTC_OK,
                          "%s", err.message);
                for (ch = 0; ch < 3; ch++) {
                    /* a constant sphere: the cosine integrates to 1 and every LTC lobe to 1, whatever the
                     * model (the linear model overshoots a constant inside triangles by up to 6% at subdiv 1,
                     * so it is checked only for the specular lobe's total, which is model-independent only
                     * in the affine model) */
                    if (model == LTC_GRADATION_AFFINE) {
                        CHECK_NEAR(t.diffuse[ch], L[ch], 0.0, 2e-5);
                        CHECK_NEAR(t.specular[ch], L[ch], 0.0, 2e-4);
                    } else {
                        CHECK(t.diffuse[ch] > L[ch] && t.diffuse[ch] < 1.07f * L[ch]);
                    }
                }
            }
        }
    }
}

/* ---- Monte Carlo reference in double (core/ref/render_ref.h; needs core's double paths, LTC_CORE_DOUBLE) */
#ifdef LTC_CORE_DOUBLE

static void t_vs_monte_carlo(void)
{
    static const struct {
        double theta_deg;
        ltc_surface m;
        double tol; /* relative, on the sum of channels: 1.5x the error measured with the shipped mapper */
    } cases[] = {
        {0.0, {{0.8f, 0.2f, 0.1f}, 0.5f, 0.0f}, 0.005},  {45.0, {{0.8f, 0.2f, 0.1f}, 0.5f, 0.0f}, 0.015},
        {30.0, {{0.9f, 0.7f, 0.3f}, 0.35f, 1.0f}, 0.005}, {60.0, {{0.9f, 0.7f, 0.3f}, 0.6f, 1.0f}, 0.08},
        {20.0, {{0.5f, 0.5f, 0.5f}, 0.2f, 1.0f}, 0.01},  {75.0, {{0.2f, 0.4f, 0.9f}, 0.45f, 0.0f}, 0.06},
    };
    ltc_arena a;
    ltc_mapper mp;
    ltc_light_mesh mesh;
    ltc_light_locator loc;
    ltc__ref_mesh_source ms;
    ltc__ref_source src;
    ltc__ref_mc_options o;
    ltc_error err;
    size_t c;
    setup(&a, &mp, &mesh, 2, LTC_GRADATION_AFFINE, studio_radiance, NULL);
    CHECK_MSG(ltc_light_locator_build(&loc, &mesh, &a, &err) == LTC_OK, "%s", err.message);
    CHECK_MSG(ltc__ref_mesh_source_init(&ms, &loc, 0.1, &a, &err) == LTC_OK, "%s", err.message);
    src = ltc__ref_mesh_source_view(&ms);
    ltc__ref_mc_options_default(&o);
    o.rounds = 65536; /* standard errors of the sums 1-3e-4 (within 3e-4 of 2^20 rounds) */
    for (c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        double th = cases[c].theta_deg * 3.14159265358979323846 / 180.0, s_ref = 0, s_ltc = 0, rel;
        static const double nd[3] = {0.0, 0.0, 1.0}, pos[3] = {0.0, 0.0, 0.0};
        double vd[3];
        float n[3] = {0.0f, 0.0f, 1.0f}, v[3], rgb[3];
        ltc_brdf_terms t;
        ltc__ref_mc_result ref;
        int ch;
        v[0] = (float)sin(th), v[1] = 0.0f, v[2] = (float)cos(th);
        vd[0] = (double)v[0], vd[1] = (double)v[1], vd[2] = (double)v[2];
        CHECK_MSG(ltc_shade_point(&mp, &mesh, LTC_SIMD_SCALAR, n, v, &cases[c].m, &a, rgb, &t, &err) == LTC_OK, "%s",
                  err.message);
        CHECK_MSG(ltc__ref_shade_mc(&src, &o, c, pos, nd, NULL, vd, &cases[c].m, &ref, &err) == LTC_OK, "%s",
                  err.message);
        for (ch = 0; ch < 3; ch++) {
            double kd = (1.0 - (double)cases[c].m.metallic) * (double)cases[c].m.base_color[ch];
            s_ref += ref.rgb[ch], s_ltc += rgb[ch];
            /* the diffuse integral is exact: only the reference's sampling error remains */
            if (kd > 0.0)
                CHECK_NEAR(t.diffuse[ch], ref.diffuse[ch] / kd, 0.0, 1e-3);
        }
        rel = fabs(s_ltc - s_ref) / s_ref;
        printf("theta %4.1f roughness %.2f metallic %.0f: ltc %.5f reference %.5f relative error %.4f\n",
               cases[c].theta_deg, (double)cases[c].m.roughness, (double)cases[c].m.metallic, s_ltc, s_ref, rel);
        CHECK_MSG(rel < cases[c].tol, "case %zu: relative error %.4f > %.3f", c, rel, cases[c].tol);
    }
}

/* Principled BSDF v1: its lobes from the mapper (ltc_mapper_set_brdf) against the double Monte Carlo of its own
 * BRDF under the same light: the diffuse term within the LTC fit of the Burley lobe, the total within the
 * specular lobe's limits */
static void t_vs_monte_carlo_principled(void)
{
    static const struct {
        double theta_deg;
        ltc_surface m;
        double tol_diffuse, tol; /* relative: 1.5x the errors measured with the committed table */
    } cases[] = {
        {0.0, {{0.8f, 0.2f, 0.1f}, 0.5f, 0.0f}, 0.002, 0.005},   {45.0, {{0.8f, 0.2f, 0.1f}, 0.5f, 0.0f}, 0.001, 0.012},
        {30.0, {{0.9f, 0.7f, 0.3f}, 0.35f, 1.0f}, 1.0, 0.006},    {60.0, {{0.9f, 0.7f, 0.3f}, 0.6f, 1.0f}, 1.0, 0.073},
        {75.0, {{0.2f, 0.4f, 0.9f}, 0.45f, 0.0f}, 0.001, 0.06}, {85.0, {{0.1f, 0.55f, 0.2f}, 0.6f, 0.0f}, 0.001, 0.098},
    };
    ltc_arena a;
    ltc_mapper mp;
    ltc_light_mesh mesh;
    ltc_light_locator loc;
    ltc__ref_mesh_source ms;
    ltc__ref_source src;
    ltc__ref_mc_options o;
    ltc_error err;
    size_t c;
    setup(&a, &mp, &mesh, 2, LTC_GRADATION_AFFINE, studio_radiance, NULL);
    CHECK(ltc_mapper_set_brdf(&mp, LTC_BRDF_PRINCIPLED, &err) == LTC_OK && !ltc_mapper_diffuse_is_cosine(&mp));
    CHECK(ltc_mapper_set_brdf(&mp, 7u, &err) == LTC_ERR_INVALID_ARG);
    CHECK_MSG(ltc_light_locator_build(&loc, &mesh, &a, &err) == LTC_OK, "%s", err.message);
    CHECK_MSG(ltc__ref_mesh_source_init(&ms, &loc, 0.1, &a, &err) == LTC_OK, "%s", err.message);
    src = ltc__ref_mesh_source_view(&ms);
    ltc__ref_mc_options_default(&o);
    o.rounds = 65536;
    o.brdf = LTC_BRDF_PRINCIPLED;
    for (c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        double th = cases[c].theta_deg * 3.14159265358979323846 / 180.0, s_ref = 0, s_ltc = 0, d_ref = 0, d_ltc = 0;
        static const double nd[3] = {0.0, 0.0, 1.0}, pos[3] = {0.0, 0.0, 0.0};
        double vd[3], rel, reld;
        float n[3] = {0.0f, 0.0f, 1.0f}, v[3], rgb[3];
        ltc_brdf_terms t;
        ltc__ref_mc_result ref;
        int ch;
        v[0] = (float)sin(th), v[1] = 0.0f, v[2] = (float)cos(th);
        vd[0] = (double)v[0], vd[1] = (double)v[1], vd[2] = (double)v[2];
        CHECK_MSG(ltc_shade_point(&mp, &mesh, LTC_SIMD_SCALAR, n, v, &cases[c].m, &a, rgb, &t, &err) == LTC_OK, "%s",
                  err.message);
        CHECK_MSG(ltc__ref_shade_mc(&src, &o, c, pos, nd, NULL, vd, &cases[c].m, &ref, &err) == LTC_OK, "%s",
                  err.message);
        for (ch = 0; ch < 3; ch++) {
            double kd = (1.0 - (double)cases[c].m.metallic) * (double)cases[c].m.base_color[ch];
            s_ref += ref.rgb[ch], s_ltc += rgb[ch];
            d_ref += ref.diffuse[ch], d_ltc += kd * t.diffuse[ch];
        }
        rel = fabs(s_ltc - s_ref) / s_ref;
        reld = d_ref > 0.0 ? fabs(d_ltc - d_ref) / d_ref : 0.0;
        printf("principled theta %4.1f roughness %.2f metallic %.0f: ltc %.5f reference %.5f relative error %.4f "
               "(diffuse %.4f)\n",
               cases[c].theta_deg, (double)cases[c].m.roughness, (double)cases[c].m.metallic, s_ltc, s_ref, rel, reld);
        CHECK_MSG(rel < cases[c].tol, "case %zu: relative error %.4f > %.3f", c, rel, cases[c].tol);
        CHECK_MSG(reld < cases[c].tol_diffuse, "case %zu: diffuse relative error %.4f > %.3f", c, reld,
                  cases[c].tol_diffuse);
    }
}

#  define MC_CASE , {"vs_monte_carlo", t_vs_monte_carlo}, {"vs_monte_carlo_principled", t_vs_monte_carlo_principled}
#else
#  define MC_CASE
#endif

/* ---- batches ------------------------------------------------------------------------------------- */

#define NP 300
static float pn[3][NP], pv[3][NP], pb[3][NP], pr[NP], pm[NP], out[4][3][NP];

static void make_points(void)
{
    ltc_test_rng r = {99};
    size_t i;
    int k;
    for (i = 0; i < NP; i++) {
        for (k = 0; k < 3; k++) {
            pn[k][i] = (float)(2 * ltc_test_uniform(&r) - 1);
            pv[k][i] = (float)(2 * ltc_test_uniform(&r) - 1);
            pb[k][i] = (float)ltc_test_uniform(&r);
        }
        pr[i] = (float)ltc_test_uniform(&r);
        pm[i] = ltc_test_uniform(&r) < 0.5 ? 0.0f : 1.0f;
    }
}

static void points_view(ltc_shade_points *p, int slot)
{
    int k;
    p->count = NP;
    for (k = 0; k < 3; k++) {
        p->normal[k] = pn[k];
        p->view[k] = pv[k];
        p->base_color[k] = pb[k];
        p->rgb[k] = out[slot][k];
    }
    p->roughness = pr;
    p->metallic = pm;
    p->visibility = NULL;
    p->occluder = NULL;
}

static void t_batch(void)
{
    ltc_arena a;
    ltc_mapper mp;
    ltc_light_mesh mesh;
    ltc_shade_points p;
    ltc_port serial;
    ltc_error err;
    size_t i;
    int slot, k, nonzero = 0;
    make_points();
    setup(&a, &mp, &mesh, 2, LTC_GRADATION_LINEAR, studio_radiance, NULL);
    ltc_port_serial(&serial);
    points_view(&p, 0);
    CHECK_MSG(ltc_shade_batch(&mp, &mesh, ltc_simd_best(), &p, &serial, &a, &err) == LTC_OK, "%s", err.message);
    /* per point, the same bits */
    for (i = 0; i < NP; i++) {
        float n[3], v[3], rgb[3];
        ltc_surface m;
        for (k = 0; k < 3; k++)
            n[k] = pn[k][i], v[k] = pv[k][i], m.base_color[k] = pb[k][i];
        m.roughness = pr[i], m.metallic = pm[i];
        CHECK(ltc_shade_point(&mp, &mesh, ltc_simd_best(), n, v, &m, &a, rgb, NULL, NULL) == LTC_OK);
        for (k = 0; k < 3; k++)
            CHECK(memcmp(&rgb[k], &out[0][k][i], sizeof(float)) == 0);
        nonzero += rgb[0] > 0.0f;
    }
    CHECK(nonzero > NP / 4); /* about half the random views are above their random normals */
#ifdef LTC_TEST_HAVE_PTHREAD
    for (slot = 1; slot < 4; slot++) {
        static const unsigned workers[] = {0, 1, 2, 8};
        static unsigned char pool_mem[1 << 16];
        ltc_pthread_pool *pool;
        ltc_port port;
        CHECK(ltc_pthread_pool_start(&pool, workers[slot], pool_mem, sizeof pool_mem, &err) == LTC_OK);
        ltc_pthread_pool_port(pool, &port);
        points_view(&p, slot);
        CHECK_MSG(ltc_shade_batch(&mp, &mesh, ltc_simd_best(), &p, &port, &a, &err) == LTC_OK, "%s", err.message);
        CHECK(memcmp(out[slot], out[0], sizeof out[0]) == 0);
        ltc_pthread_pool_stop(pool);
    }
#else
    (void)slot;
#endif
    /* a bad point: its index in the message, the others still shaded */
    pr[137] = 2.0f;
    points_view(&p, 1);
    CHECK(ltc_shade_batch(&mp, &mesh, ltc_simd_best(), &p, &serial, &a, &err) == LTC_ERR_INVALID_ARG);
    CHECK_MSG(strstr(err.message, "point 137") != NULL, "%s", err.message);
    CHECK(memcmp(&out[1][0][300 - 1], &out[0][0][300 - 1], sizeof(float)) == 0);
    pr[137] = 0.5f;
}

/* ---- exact sizes and bad input ------------------------------------------------------------------- */

static void t_sizes(void)
{
    static const float L[3] = {1, 1, 1};
    unsigned s;
    for (s = 0; s <= 3; s++) {
        ltc_arena a;
        ltc_light_mesh mesh;
        ltc_mapper mp;
        size_t need = ltc_light_mesh_bytes(ltc_icosphere_triangles(s)), scratch;
        float rgb[3], n[3] = {0, 0, 1}, v[3] = {0.3f, 0.1f, 1.0f};
        ltc_surface m = {{0.5f, 0.5f, 0.5f}, 0.4f, 0.0f};
        ltc_mapper_init_mlp(&mp, NULL, NULL);
        ltc_arena_init(&a, mem, need);
        CHECK(ltc_light_icosphere(&mesh, s, LTC_GRADATION_AFFINE, const_radiance, (void *)L, &a, NULL) == LTC_OK);
        CHECK_EQ_INT(ltc_arena_high_water(&a), need);
        ltc_arena_init(&a, mem, need - 1);
        CHECK(ltc_light_icosphere(&mesh, s, LTC_GRADATION_AFFINE, const_radiance, (void *)L, &a, NULL) == LTC_ERR_NOMEM);
        CHECK(ltc_arena_used(&a) == 0 && mesh.triangle_count == 0);
        /* scratch: exact, and left as it was */
        ltc_arena_init(&a, mem, need);
        ltc_light_icosphere(&mesh, s, LTC_GRADATION_AFFINE, const_radiance, (void *)L, &a, NULL);
        {
            ltc_arena sc;
            scratch = ltc_shade_scratch_bytes(mesh.triangle_count);
            ltc_arena_init(&sc, mem_at(1u << 20), scratch);
            CHECK(ltc_shade_point(&mp, &mesh, LTC_SIMD_SCALAR, n, v, &m, &sc, rgb, NULL, NULL) == LTC_OK);
            CHECK_EQ_INT(ltc_arena_high_water(&sc), scratch);
            CHECK(ltc_arena_used(&sc) == 0);
            ltc_arena_init(&sc, mem_at(1u << 20), scratch - 1);
            CHECK(ltc_shade_point(&mp, &mesh, LTC_SIMD_SCALAR, n, v, &m, &sc, rgb, NULL, NULL) == LTC_ERR_NOMEM);
            CHECK(ltc_arena_used(&sc) == 0);
        }
    }
    CHECK(ltc_icosphere_triangles(1) == 80 && ltc_icosphere_triangles(2) == 320 && ltc_icosphere_triangles(3) == 1280);
    CHECK(ltc_icosphere_triangles(7) == 0);
    CHECK(ltc_light_mesh_bytes(SIZE_MAX / 2) == SIZE_MAX);
}

static void nan_radiance(void *user, const float d[3], float rgb[3])
{
    (void)user;
    rgb[0] = d[2] > 0.9f ? (float)NAN : 1.0f;
    rgb[1] = rgb[2] = 1.0f;
}

static void t_bad_input(void)
{
    static const float L[3] = {1, 1, 1};
    ltc_arena a;
    ltc_mapper mp;
    ltc_light_mesh mesh;
    ltc_error err;
    float rgb[3] = {7, 7, 7}, n[3] = {0, 0, 1}, v[3] = {0, 0.5f, 1}, z[3] = {0, 0, 0}, bad[3] = {0, (float)NAN, 1};
    ltc_surface m = {{0.5f, 0.5f, 0.5f}, 0.4f, 0.0f};
    ltc_brdf_terms t;
    setup(&a, &mp, &mesh, 1, LTC_GRADATION_AFFINE, const_radiance, (void *)L);
    ltc_error_clear(&err);
    CHECK(ltc_shade_point(&mp, &mesh, LTC_SIMD_SCALAR, bad, v, &m, &a, rgb, NULL, &err) == LTC_ERR_NOT_FINITE);
    CHECK(strstr(err.message, "normal") != NULL);
    CHECK(ltc_shade_point(&mp, &mesh, LTC_SIMD_SCALAR, n, z, &m, &a, rgb, NULL, &err) == LTC_ERR_DEGENERATE);
    CHECK(strstr(err.message, "view") != NULL);
    m.metallic = 1.5f;
    CHECK(ltc_shade_point(&mp, &mesh, LTC_SIMD_SCALAR, n, v, &m, &a, rgb, NULL, &err) == LTC_ERR_INVALID_ARG);
    m.metallic = 0.0f;
    CHECK(ltc_shade_point(NULL, &mesh, LTC_SIMD_SCALAR, n, v, &m, &a, rgb, NULL, &err) == LTC_ERR_INVALID_ARG);
    /* from below the surface: black, no error */
    v[2] = -1.0f;
    CHECK(ltc_shade_point(&mp, &mesh, LTC_SIMD_SCALAR, n, v, &m, &a, rgb, &t, &err) == LTC_OK);
    CHECK(rgb[0] == 0.0f && rgb[1] == 0.0f && rgb[2] == 0.0f && t.specular[0] == 0.0f);
    /* V along N: a frame is still found */
    CHECK(ltc_shade_point(&mp, &mesh, LTC_SIMD_SCALAR, n, n, &m, &a, rgb, &t, &err) == LTC_OK);
    CHECK_NEAR(t.diffuse[0], 1.0, 0.0, 2e-5);
    /* a light whose radiance is NaN somewhere */
    ltc_arena_init(&a, mem, MEM_SIZE);
    CHECK(ltc_light_icosphere(&mesh, 1, LTC_GRADATION_AFFINE, nan_radiance, NULL, &a, &err) == LTC_ERR_NOT_FINITE);
    CHECK(strstr(err.message, "not finite") != NULL && ltc_arena_used(&a) == 0);
    CHECK(ltc_light_icosphere(&mesh, 9, LTC_GRADATION_AFFINE, nan_radiance, NULL, &a, &err) == LTC_ERR_INVALID_ARG);
}

/* visibility weights: all visible is the unshadowed result bit for bit, none visible is black, and hiding a
 * set of triangles equals zeroing their radiance (the integrals are linear in each triangle's light) */
static void t_visibility(void)
{
    static uint8_t vis[320];
    static const float n[3] = {0.0f, 0.3f, 0.95f}, v[3] = {0.5f, -0.2f, 0.8f};
    ltc_arena a;
    ltc_mapper mp;
    ltc_light_mesh mesh;
    ltc_surface m = {{0.7f, 0.5f, 0.3f}, 0.35f, 0.4f};
    float plain[3], seen[3], hidden[3], zeroed[3];
    ltc_error err;
    size_t i;
    int ch;
    setup(&a, &mp, &mesh, 2, LTC_GRADATION_AFFINE, studio_radiance, NULL);
    CHECK(ltc_shade_point(&mp, &mesh, LTC_SIMD_SCALAR, n, v, &m, &a, plain, NULL, &err) == LTC_OK);
    memset(vis, 255, sizeof vis);
    CHECK(ltc_shade_point_visible(&mp, &mesh, LTC_SIMD_SCALAR, n, v, &m, vis, &a, seen, NULL, &err) == LTC_OK);
    CHECK(memcmp(plain, seen, sizeof plain) == 0);
    memset(vis, 0, sizeof vis);
    CHECK(ltc_shade_point_visible(&mp, &mesh, LTC_SIMD_SCALAR, n, v, &m, vis, &a, hidden, NULL, &err) == LTC_OK);
    CHECK(hidden[0] == 0.0f && hidden[1] == 0.0f && hidden[2] == 0.0f);
    for (i = 0; i < mesh.triangle_count; i++)
        vis[i] = (i % 3 == 0) ? 0 : 255;
    CHECK(ltc_shade_point_visible(&mp, &mesh, LTC_SIMD_SCALAR, n, v, &m, vis, &a, hidden, NULL, &err) == LTC_OK);
    for (i = 0; i < mesh.triangle_count; i += 3)
        for (ch = 0; ch < 3; ch++)
            mesh.constant[ch][i] = mesh.slope[ch][0][i] = mesh.slope[ch][1][i] = mesh.slope[ch][2][i] = 0.0f;
    CHECK(ltc_shade_point(&mp, &mesh, LTC_SIMD_SCALAR, n, v, &m, &a, zeroed, NULL, &err) == LTC_OK);
    for (ch = 0; ch < 3; ch++) {
        CHECK_NEAR(hidden[ch], zeroed[ch], 1e-6, 1e-6);
        CHECK(hidden[ch] < 0.9f * plain[ch]);
    }
}

LTC_TEST_MAIN({"constant_env", t_constant_env}, {"visibility", t_visibility}, {"batch", t_batch}, {"sizes", t_sizes},
              {"bad_input", t_bad_input} MC_CASE)
