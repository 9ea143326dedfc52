/* tests/ref/test_render_ref.c -- the Monte Carlo reference renderer (core/ref/render_ref.c): MIS weights,
 * spherical triangles, both radiance sources, the constant-light identities, agreement with the closed form
 * (diffuse exact, specular within the LTC family's accuracy), the equirectangular map against exact pixel
 * sums, the standard error's scaling and calibration, occlusion, determinism across worker counts, a frame
 * of a mesh with a per-vertex material. */
#include <stdint.h>
#include <time.h>

#include "ltcir/ggx.h"
#include "ltcir/port_serial.h"
#include "ltcir/shade.h"
#include "ltcir/texture.h"
#ifdef LTC_TEST_HAVE_PTHREAD
#  include "ltcir/port_pthread.h"
#endif
#include "ref/integrate_ref.h"
#include "ref/render_ref.h"
#include "ltc_test.h"
#include "ltc_test_lights.h"

#define PI_D 3.14159265358979323846
#define MEM_SIZE ((size_t)8 << 20)
static unsigned char mem_raw[MEM_SIZE + 64];
/* a 64-byte-aligned view of mem_raw, so that measured arena sizes are the exact ones */
static unsigned char *mem_at(size_t offset)
{
    uintptr_t p = (uintptr_t)mem_raw;
    return (unsigned char *)((p + 63u) & ~(uintptr_t)63u) + offset;
}

/* an icosphere light, its locator and the mesh source in arena a */
typedef struct mesh_env {
    ltc_arena a;
    ltc_light_mesh mesh;
    ltc_light_locator loc;
    ltc__ref_mesh_source ms;
    ltc__ref_source src;
} mesh_env;

static void mesh_env_init(mesh_env *e, unsigned subdiv, ltc_radiance_fn fn, void *user)
{
    ltc_error err;
    ltc_error_clear(&err);
    ltc_arena_init(&e->a, mem_at(0), MEM_SIZE);
    CHECK_MSG(ltc_light_icosphere(&e->mesh, subdiv, LTC_GRADATION_AFFINE, fn, user, &e->a, &err) == LTC_OK, "%s",
              err.message);
    CHECK_MSG(ltc_light_locator_build(&e->loc, &e->mesh, &e->a, &err) == LTC_OK, "%s", err.message);
    CHECK_MSG(ltc__ref_mesh_source_init(&e->ms, &e->loc, 0.1, &e->a, &err) == LTC_OK, "%s", err.message);
    e->src = ltc__ref_mesh_source_view(&e->ms);
}

static void unit(double a[3])
{
    double l = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    a[0] /= l, a[1] /= l, a[2] /= l;
}

static double dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* v at angle theta from n, in the plane of n and `toward` */
static void view_at(const double n[3], const double toward[3], double theta, double v[3])
{
    double t[3], c = dot(n, toward);
    int k;
    for (k = 0; k < 3; k++)
        t[k] = toward[k] - c * n[k];
    unit(t);
    for (k = 0; k < 3; k++)
        v[k] = cos(theta) * n[k] + sin(theta) * t[k];
}

static const double origin0[3] = {0.0, 0.0, 0.0};

/* ---- MIS weights ------------------------------------------------------------------------------------ */

static void t_mis_weights(void)
{
    static const double c1[3] = {1, 1, 1}, p123[3] = {1, 2, 3};
    ltc_test_rng r = {7};
    int h, it;
    unsigned i;
    CHECK_NEAR(ltc__ref_mis_weight(LTC__REF_MIS_BALANCE, 3, c1, p123, 0), 1.0 / 6.0, 1e-16, 0);
    CHECK_NEAR(ltc__ref_mis_weight(LTC__REF_MIS_BALANCE, 3, c1, p123, 2), 3.0 / 6.0, 1e-16, 0);
    CHECK_NEAR(ltc__ref_mis_weight(LTC__REF_MIS_POWER, 3, c1, p123, 0), 1.0 / 14.0, 1e-16, 0);
    CHECK_NEAR(ltc__ref_mis_weight(LTC__REF_MIS_POWER, 3, c1, p123, 1), 4.0 / 14.0, 1e-16, 0);
    for (h = 0; h < 2; h++) {
        for (it = 0; it < 2000; it++) {
            double count[3], pdf[3], s = 0.0, any = 0.0;
            for (i = 0; i < 3; i++) {
                double u = ltc_test_uniform(&r);
                count[i] = u < 0.2 ? 0.0 : (double)(1 + (int)(4 * ltc_test_uniform(&r)));
                /* densities over many decades, some zero */
                pdf[i] = u > 0.9 ? 0.0 : exp(40.0 * ltc_test_uniform(&r) - 20.0);
                any += count[i] * pdf[i];
            }
            for (i = 0; i < 3; i++) {
                double w = ltc__ref_mis_weight((ltc__ref_mis)h, 3, count, pdf, i);
                CHECK(w >= 0.0 && w <= 1.0);
                if (count[i] == 0.0 || pdf[i] == 0.0)
                    CHECK(w == 0.0);
                s += w;
            }
            if (any > 0.0)
                CHECK_NEAR(s, 1.0, 4e-16, 0);
            else
                CHECK(s == 0.0);
        }
    }
}

/* ---- spherical triangles ---------------------------------------------------------------------------- */

static double comp_fn(const double u[3], void *ctx)
{
    double l = sqrt(dot(u, u));
    return u[*(const int *)ctx] / l;
}

/* inside the cone of a, b, c (either winding), to rounding */
static int in_tri(const double a[3], const double b[3], const double c[3], const double w[3], double tol)
{
    double ab[3], bc[3], ca[3], s;
    ab[0] = a[1] * b[2] - a[2] * b[1], ab[1] = a[2] * b[0] - a[0] * b[2], ab[2] = a[0] * b[1] - a[1] * b[0];
    bc[0] = b[1] * c[2] - b[2] * c[1], bc[1] = b[2] * c[0] - b[0] * c[2], bc[2] = b[0] * c[1] - b[1] * c[0];
    ca[0] = c[1] * a[2] - c[2] * a[1], ca[1] = c[2] * a[0] - c[0] * a[2], ca[2] = c[0] * a[1] - c[1] * a[0];
    s = dot(ab, c) > 0.0 ? 1.0 : -1.0;
    return s * dot(ab, w) >= -tol && s * dot(bc, w) >= -tol && s * dot(ca, w) >= -tol;
}

static void t_sph_triangle(void)
{
    static const double X[3] = {1, 0, 0}, Y[3] = {0, 1, 0}, Z[3] = {0, 0, 1};
    double m[3], tri[3][3] = {{0.3, -0.2, 0.93}, {0.9, 0.1, 0.4}, {0.1, 0.8, 0.6}}, mid[3][3], sub[4][3][3];
    double om, om_sub[4], chi2 = 0.0;
    long counts[4] = {0, 0, 0, 0};
    ltc_test_rng r = {3};
    int k, c, outside = 0;
    const long N = 200000;
    /* the octant: pi/2, moment pi/4 (1, 1, 1), either winding */
    CHECK_NEAR(ltc__ref_sph_tri_solid_angle(X, Y, Z), PI_D / 2, 1e-15, 0);
    CHECK_NEAR(ltc__ref_sph_tri_solid_angle(X, Z, Y), PI_D / 2, 1e-15, 0);
    ltc__ref_sph_tri_moment(X, Z, Y, m);
    for (k = 0; k < 3; k++)
        CHECK_NEAR(m[k], PI_D / 4, 1e-15, 0);
    /* a general triangle: solid angle and moment against adaptive quadrature */
    for (k = 0; k < 3; k++)
        unit(tri[k]);
    om = ltc__ref_sph_tri_solid_angle(tri[0], tri[1], tri[2]);
    {
        static const int comps[3] = {0, 1, 2};
        double one = 0.0;
        ltc__ref_sph_tri_moment(tri[0], tri[1], tri[2], m);
        for (k = 0; k < 3; k++) {
            double q = ltc__ref_quad_tri(tri[0], tri[1], tri[2], comp_fn, (void *)&comps[k], 1e-13);
            CHECK_NEAR(m[k], q, 1e-13, 1e-12);
            one += q * q;
        }
        (void)one;
    }
    /* Arvo's map: every sample inside, uniform over the four midpoint sub-triangles (chi^2, 3 dof) */
    for (k = 0; k < 3; k++) {
        for (c = 0; c < 3; c++)
            mid[k][c] = tri[k][c] + tri[(k + 1) % 3][c];
        unit(mid[k]);
    }
    for (c = 0; c < 3; c++) {
        sub[0][0][c] = tri[0][c], sub[0][1][c] = mid[0][c], sub[0][2][c] = mid[2][c];
        sub[1][0][c] = mid[0][c], sub[1][1][c] = tri[1][c], sub[1][2][c] = mid[1][c];
        sub[2][0][c] = mid[2][c], sub[2][1][c] = mid[1][c], sub[2][2][c] = tri[2][c];
        sub[3][0][c] = mid[0][c], sub[3][1][c] = mid[1][c], sub[3][2][c] = mid[2][c];
    }
    for (k = 0; k < 4; k++)
        om_sub[k] = ltc__ref_sph_tri_solid_angle(sub[k][0], sub[k][1], sub[k][2]);
    CHECK_NEAR(om_sub[0] + om_sub[1] + om_sub[2] + om_sub[3], om, 1e-15, 1e-13);
    for (k = 0; k < N; k++) {
        double w[3];
        int s;
        CHECK(ltc__ref_sph_tri_sample(tri[0], tri[1], tri[2], ltc_test_uniform(&r), ltc_test_uniform(&r), w) == 1);
        CHECK_NEAR(dot(w, w), 1.0, 1e-15, 0);
        outside += !in_tri(tri[0], tri[1], tri[2], w, 1e-13);
        for (s = 0; s < 4; s++)
            if (in_tri(sub[s][0], sub[s][1], sub[s][2], w, 0.0)) {
                counts[s]++;
                break;
            }
    }
    CHECK_EQ_INT(outside, 0);
    for (k = 0; k < 4; k++) {
        double e = (double)N * om_sub[k] / om;
        chi2 += ((double)counts[k] - e) * ((double)counts[k] - e) / e;
    }
    printf("Arvo sampling: sub-triangle counts %ld %ld %ld %ld, chi2 %.2f (3 dof)\n", counts[0], counts[1], counts[2],
           counts[3], chi2);
    CHECK_MSG(chi2 < 20.0, "chi2 %.2f", chi2); /* p ~ 2e-4 */
    /* the corners of [0,1]^2 map to the vertices */
    {
        double w[3];
        ltc__ref_sph_tri_sample(tri[0], tri[1], tri[2], 0.0, 0.0, w);
        CHECK_NEAR(dot(w, tri[1]), 1.0, 1e-14, 0);
        ltc__ref_sph_tri_sample(tri[0], tri[1], tri[2], 1.0, 1.0, w);
        CHECK_NEAR(dot(w, tri[2]), 1.0, 1e-12, 0);
        ltc__ref_sph_tri_sample(tri[0], tri[1], tri[2], 0.0, 1.0, w);
        CHECK_NEAR(dot(w, tri[0]), 1.0, 1e-12, 0);
        CHECK(ltc__ref_sph_tri_sample(X, X, Y, 0.5, 0.5, w) == 0);
    }
}

/* ---- the light-mesh source -------------------------------------------------------------------------- */

static void t_mesh_source(void)
{
    mesh_env e;
    ltc_error err;
    ltc_test_rng r = {11};
    double total_om = 0.0, total_p = 0.0, mc = 0.0;
    size_t i, n, mismatch = 0;
    const long N = 100000;
    long k;
    mesh_env_init(&e, 2, studio_radiance, NULL);
    n = e.mesh.triangle_count;
    for (i = 0; i < n; i++) {
        total_om += e.ms.solid_angle[i];
        total_p += ltc__ref_mesh_source_prob(&e.ms, i);
        CHECK(ltc__ref_mesh_source_prob(&e.ms, i) > 0.0);
    }
    CHECK_NEAR(total_om, 4.0 * PI_D, 0.0, 1e-13);
    CHECK_NEAR(total_p, 1.0, 0.0, 1e-14);
    /* the weight of a triangle: Omega (mean luminance + 0.1 x the light's mean luminance); the ratio of two
     * triangles' probabilities is independent of the normalisation */
    {
        double w[2], yl = 0.0;
        size_t t[2] = {0, 217};
        int q;
        for (i = 0; i < n; i++) { /* the light's mean luminance by per-triangle quadrature */
            double v[3][3], mom[3], cy, gy[3];
            int kk, c;
            for (kk = 0; kk < 3; kk++)
                for (c = 0; c < 3; c++)
                    v[kk][c] = (double)e.mesh.vertex[3 * kk + c][i];
            ltc__ref_sph_tri_moment(v[0], v[1], v[2], mom);
            cy = 0.2126 * e.mesh.constant[0][i] + 0.7152 * e.mesh.constant[1][i] + 0.0722 * e.mesh.constant[2][i];
            for (c = 0; c < 3; c++)
                gy[c] = 0.2126 * e.mesh.slope[0][c][i] + 0.7152 * e.mesh.slope[1][c][i] + 0.0722 * e.mesh.slope[2][c][i];
            yl += cy * e.ms.solid_angle[i] + dot(gy, mom);
        }
        yl /= 4.0 * PI_D;
        for (q = 0; q < 2; q++) {
            double v[3][3], mom[3], cy, gy[3];
            int kk, c;
            i = t[q];
            for (kk = 0; kk < 3; kk++)
                for (c = 0; c < 3; c++)
                    v[kk][c] = (double)e.mesh.vertex[3 * kk + c][i];
            ltc__ref_sph_tri_moment(v[0], v[1], v[2], mom);
            cy = 0.2126 * e.mesh.constant[0][i] + 0.7152 * e.mesh.constant[1][i] + 0.0722 * e.mesh.constant[2][i];
            for (c = 0; c < 3; c++)
                gy[c] = 0.2126 * e.mesh.slope[0][c][i] + 0.7152 * e.mesh.slope[1][c][i] + 0.0722 * e.mesh.slope[2][c][i];
            w[q] = e.ms.solid_angle[i] * (cy + dot(gy, mom) / e.ms.solid_angle[i] + 0.1 * yl);
        }
        CHECK_NEAR(ltc__ref_mesh_source_prob(&e.ms, t[0]) / ltc__ref_mesh_source_prob(&e.ms, t[1]), w[0] / w[1], 0.0,
                   1e-12);
    }
    /* sample and lookup agree: the same density and radiance at the sampled direction */
    for (k = 0; k < N; k++) {
        double w[3], L[3], L2[3], p, p2;
        p = e.src.sample(e.src.self, ltc_test_uniform(&r), ltc_test_uniform(&r), w, L);
        CHECK(p > 0.0);
        p2 = e.src.lookup(e.src.self, w, L2);
        if (fabs(p2 - p) > 1e-12 * p || fabs(L2[0] - L[0]) > 1e-6) /* the locator's edge ties: rare */
            mismatch++;
    }
    printf("mesh source: %zu of %ld samples located in a neighbouring triangle\n", mismatch, N);
    CHECK(mismatch < 20);
    /* the density integrates to 1 over the sphere (uniform directions, 4 pi E[pdf]) */
    for (k = 0; k < N; k++) {
        double z = 2.0 * ltc_test_uniform(&r) - 1.0, ph = 2.0 * PI_D * ltc_test_uniform(&r), s = sqrt(1.0 - z * z);
        double w[3];
        w[0] = s * cos(ph), w[1] = s * sin(ph), w[2] = z;
        mc += ltc__ref_source_pdf(&e.src, w);
    }
    mc *= 4.0 * PI_D / (double)N;
    printf("mesh source: 4 pi E[pdf] = %.5f\n", mc);
    CHECK_NEAR(mc, 1.0, 0.0, 0.01);
    /* exact arena size; NOMEM leaves nothing */
    {
        ltc_arena b;
        ltc__ref_mesh_source ms;
        size_t need = ltc__ref_mesh_source_bytes(n);
        ltc_arena_init(&b, mem_at(MEM_SIZE - (1u << 20)), need);
        CHECK(ltc__ref_mesh_source_init(&ms, &e.loc, 0.1, &b, &err) == LTC_OK);
        CHECK_EQ_INT(ltc_arena_high_water(&b), need);
        ltc_arena_init(&b, mem_at(MEM_SIZE - (1u << 20)), need - 1);
        CHECK(ltc__ref_mesh_source_init(&ms, &e.loc, 0.1, &b, &err) == LTC_ERR_NOMEM && ltc_arena_used(&b) == 0);
        CHECK(ltc__ref_mesh_source_init(&ms, &e.loc, -1.0, &b, &err) == LTC_ERR_INVALID_ARG);
        CHECK(ltc__ref_mesh_source_bytes(SIZE_MAX / 4) == SIZE_MAX);
    }
}

/* ---- a constant light: the diffuse integral is 1, the specular one the directional albedo ----------- */

static void t_constant_light(void)
{
    static const float one[3] = {1.0f, 1.0f, 1.0f};
    static const double th_deg[] = {0.0, 30.0, 60.0, 80.0};
    static const float rough[] = {0.1f, 0.5f, 1.0f};
    double n[3] = {0.2, -0.5, 0.84}, toward[3] = {1.0, 0.3, 0.0}, worst_z = 0.0, worst_se = 0.0;
    mesh_env e;
    ltc__ref_mc_options o;
    size_t ti, ri;
    int metal;
    unit(n);
    mesh_env_init(&e, 1, const_radiance, (void *)one);
    ltc__ref_mc_options_default(&o);
    o.rounds = 4096;
    for (ti = 0; ti < sizeof th_deg / sizeof th_deg[0]; ti++) {
        for (ri = 0; ri < sizeof rough / sizeof rough[0]; ri++) {
            for (metal = 0; metal < 2; metal++) {
                ltc_surface m = {{1.0f, 1.0f, 1.0f}, 0.5f, 0.0f};
                ltc__ref_mc_result res;
                ltc_error err;
                double v[3], th = th_deg[ti] * PI_D / 180.0, fa, fb, spec, z;
                int ch;
                m.roughness = rough[ri];
                m.metallic = (float)metal;
                view_at(n, toward, th, v);
                CHECK_MSG(ltc__ref_shade_mc(&e.src, &o, 17, origin0, n, NULL, v, &m, &res, &err) == LTC_OK, "%s",
                          err.message);
                ltc_ggx_albedo_d(ltc_ggx_alpha_d((double)m.roughness), cos(th), 512, &fa, &fb);
                spec = metal ? fa : 0.04 * fa + 0.96 * fb;
                for (ch = 0; ch < 3; ch++) {
                    if (!metal) {
                        z = fabs(res.diffuse[ch] - 1.0) / res.diffuse_se[ch];
                        worst_z = z > worst_z ? z : worst_z;
                        worst_se = res.diffuse_se[ch] > worst_se ? res.diffuse_se[ch] : worst_se;
                        CHECK_MSG(z < 3.0, "diffuse %.6f +- %.2g", res.diffuse[ch], res.diffuse_se[ch]);
                        CHECK(res.diffuse_se[ch] < 2e-3);
                    } else {
                        CHECK(res.diffuse[ch] == 0.0);
                    }
                    /* the albedo quadrature's own error is below 1e-4 at 512 x 512 samples */
                    CHECK_MSG(fabs(res.specular[ch] - spec) < 3.0 * res.specular_se[ch] + 1e-4,
                              "theta %.0f roughness %.1f metallic %d: specular %.6f +- %.2g, albedo %.6f", th_deg[ti],
                              (double)m.roughness, metal, res.specular[ch], res.specular_se[ch], spec);
                    CHECK(res.specular_se[ch] < 2e-3 * spec + 1e-4);
                    CHECK_NEAR(res.rgb[ch], res.diffuse[ch] + res.specular[ch], 1e-15, 1e-14);
                }
                if (ch == 3 && ri == 1)
                    printf("theta %2.0f roughness %.1f metallic %d: diffuse %.5f +- %.1e, specular %.5f +- %.1e "
                           "(albedo %.5f)\n",
                           th_deg[ti], (double)m.roughness, metal, res.diffuse[0], res.diffuse_se[0], res.specular[0],
                           res.specular_se[0], spec);
            }
        }
    }
    printf("diffuse: worst |error| / se %.2f, worst se %.2g\n", worst_z, worst_se);
}

/* ---- the closed form under an unshadowed gradation light -------------------------------------------- */

static void t_vs_ltc(void)
{
    static const struct {
        double theta_deg;
        ltc_surface m;
        double tol; /* relative, on the specular part: 1.3 x the measured difference (at least + 0.002) */
    } cases[] = {
        {0.0, {{0.8f, 0.2f, 0.1f}, 0.3f, 0.0f}, 0.017},  {30.0, {{0.8f, 0.2f, 0.1f}, 0.45f, 0.0f}, 0.023},
        {45.0, {{0.9f, 0.7f, 0.3f}, 0.6f, 1.0f}, 0.060}, {20.0, {{0.9f, 0.7f, 0.3f}, 0.35f, 1.0f}, 0.0035},
        {40.0, {{0.5f, 0.5f, 0.5f}, 0.5f, 0.0f}, 0.063}, {10.0, {{0.2f, 0.4f, 0.9f}, 0.6f, 1.0f}, 0.016},
    };
    mesh_env e;
    ltc_mapper mp;
    ltc_error err;
    ltc__ref_mc_options o;
    size_t c;
    double n[3] = {0.1, 0.2, 0.97}, toward[3] = {0.6, -0.8, 0.0};
    ltc_error_clear(&err);
    unit(n);
    mesh_env_init(&e, 2, studio_radiance, NULL);
    CHECK_MSG(ltc_mapper_init_mlp(&mp, NULL, &err) == LTC_OK, "%s", err.message);
    ltc__ref_mc_options_default(&o);
    o.rounds = 16384;
    for (c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        const ltc_surface *m = &cases[c].m;
        double v[3], th = cases[c].theta_deg * PI_D / 180.0, s_mc = 0.0, s_ltc = 0.0, s_se = 0.0, rel, dz = 0.0,
               t_mc = 0.0, t_ltc = 0.0;
        float nf[3], vf[3], rgb[3];
        ltc_brdf_terms t;
        ltc__ref_mc_result res;
        int ch, k;
        view_at(n, toward, th, v);
        for (k = 0; k < 3; k++)
            nf[k] = (float)n[k], vf[k] = (float)v[k];
        CHECK_MSG(ltc_shade_point(&mp, &e.mesh, LTC_SIMD_SCALAR, nf, vf, m, &e.a, rgb, &t, &err) == LTC_OK, "%s",
                  err.message);
        CHECK_MSG(ltc__ref_shade_mc(&e.src, &o, c, origin0, n, NULL, v, m, &res, &err) == LTC_OK, "%s", err.message);
        for (ch = 0; ch < 3; ch++) {
            double f0 = 0.04 * (1.0 - (double)m->metallic) + (double)m->base_color[ch] * (double)m->metallic;
            double kd = (1.0 - (double)m->metallic) * (double)m->base_color[ch];
            if (kd > 0.0) { /* the diffuse integral is exact in closed form */
                double d = res.diffuse[ch] / kd, se = res.diffuse_se[ch] / kd;
                CHECK_MSG(fabs(d - (double)t.diffuse[ch]) < 3.0 * se + 1e-3 * (double)t.diffuse[ch],
                          "case %zu: diffuse %.6f +- %.2g, closed form %.6f", c, d, se, (double)t.diffuse[ch]);
                CHECK(se < 1e-3 * (double)t.diffuse[ch]);
                dz = fabs(d - (double)t.diffuse[ch]) / se > dz ? fabs(d - (double)t.diffuse[ch]) / se : dz;
            }
            s_mc += res.specular[ch];
            s_se += res.specular_se[ch];
            s_ltc += (f0 * (double)t.fresnel_a + (1.0 - f0) * (double)t.fresnel_b) * (double)t.specular[ch];
            t_mc += res.rgb[ch];
            t_ltc += (double)rgb[ch];
        }
        rel = fabs(s_ltc - s_mc) / s_mc;
        printf("theta %4.1f roughness %.2f metallic %.0f: specular ltc %.5f mc %.5f (se %.1e) relative %.4f; total "
               "relative %.4f; diffuse |d| / se %.2f\n",
               cases[c].theta_deg, (double)m->roughness, (double)m->metallic, s_ltc, s_mc, s_se, rel,
               fabs(t_ltc - t_mc) / t_mc, dz);
        CHECK(s_se < 2e-3 * s_mc);
        CHECK_MSG(rel < cases[c].tol + 3.0 * s_se / s_mc, "case %zu: relative %.4f > %.3f", c, rel, cases[c].tol);
    }
}

/* ---- the equirectangular source --------------------------------------------------------------------- */

#define MAP_W 32u
#define MAP_H 16u
static float map_px[MAP_W * MAP_H * 3];

/* a map with a smooth sky, a bright spot and a black band */
static void make_map(ltc_image *img)
{
    uint32_t i, j;
    ltc_test_rng r = {5};
    for (i = 0; i < MAP_H; i++)
        for (j = 0; j < MAP_W; j++) {
            float *p = map_px + (i * MAP_W + j) * 3;
            double el = 0.5 - (i + 0.5) / MAP_H, base = 0.2 + 0.8 * (el > 0.0 ? el : 0.0);
            double spot = (i == 4 && j == 9) ? 40.0 : (i == 5 && j == 9) ? 10.0 : 0.0;
            int ch;
            for (ch = 0; ch < 3; ch++)
                p[ch] = (float)(base * (0.7 + 0.6 * ltc_test_uniform(&r)) + spot * (1.0 - 0.2 * ch));
            if (j == 20) /* a black column */
                p[0] = p[1] = p[2] = 0.0f;
        }
    img->width = MAP_W, img->height = MAP_H, img->channels = 3, img->encoding = LTC_IMAGE_LINEAR;
    img->data = map_px;
}

static void pixel_bounds(uint32_t i, uint32_t j, double *z0, double *z1, double *p0, double *p1)
{
    *z1 = sin((0.5 - (double)i / MAP_H) * PI_D);
    *z0 = sin((0.5 - (double)(i + 1u) / MAP_H) * PI_D);
    /* u = j/W .. (j+1)/W, phi = (0.5 - u) 2 pi, decreasing in u */
    *p1 = (0.5 - (double)j / MAP_W) * 2.0 * PI_D;
    *p0 = (0.5 - (double)(j + 1u) / MAP_W) * 2.0 * PI_D;
}

static void t_equirect_source(void)
{
    ltc_image img;
    ltc_arena a;
    ltc__ref_equirect_source es;
    ltc__ref_source src;
    ltc_error err;
    ltc_test_rng r = {13};
    static long counts[MAP_W * MAP_H];
    double sum = 0.0, chi2 = 0.0;
    uint32_t i, j;
    long k, dof = 0, bad = 0;
    const long N = 400000;
    make_map(&img);
    ltc_arena_init(&a, mem_at(0), MEM_SIZE);
    CHECK_MSG(ltc__ref_equirect_source_init(&es, &img, LTC__REF_EQUIRECT_NEAREST, 0.05, &a, &err) == LTC_OK, "%s",
              err.message);
    src = ltc__ref_equirect_source_view(&es);
    /* sum over pixels of pdf x solid angle = 1, the pdf looked up at each pixel's centre */
    for (i = 0; i < MAP_H; i++)
        for (j = 0; j < MAP_W; j++) {
            double w[3], el = (0.5 - (i + 0.5) / MAP_H) * PI_D, ph = (0.5 - (j + 0.5) / MAP_W) * 2.0 * PI_D, L[3], z0, z1,
                         p0, p1;
            uint32_t ri, ci;
            w[0] = cos(el) * cos(ph), w[1] = cos(el) * sin(ph), w[2] = sin(el);
            ltc__ref_equirect_pixel(MAP_W, MAP_H, w, &ri, &ci);
            CHECK(ri == i && ci == j);
            pixel_bounds(i, j, &z0, &z1, &p0, &p1);
            sum += src.lookup(src.self, w, L) * (p1 - p0) * (z1 - z0);
            CHECK(L[0] == (double)map_px[(i * MAP_W + j) * 3]);
        }
    printf("equirect: sum of pdf x solid angle - 1 = %.2e\n", sum - 1.0);
    CHECK_NEAR(sum, 1.0, 0.0, 1e-13);
    /* sampled directions fall in pixels in proportion to their probability (chi^2, iid uniforms) */
    memset(counts, 0, sizeof counts);
    for (k = 0; k < N; k++) {
        double w[3], L[3], p, p2, L2[3];
        uint32_t ri, ci;
        p = src.sample(src.self, ltc_test_uniform(&r), ltc_test_uniform(&r), w, L);
        ltc__ref_equirect_pixel(MAP_W, MAP_H, w, &ri, &ci);
        counts[ri * MAP_W + ci]++;
        p2 = src.lookup(src.self, w, L2);
        bad += !(p > 0.0) || fabs(p2 - p) > 1e-12 * p || L2[1] != L[1];
    }
    CHECK_EQ_INT(bad, 0);
    for (i = 0; i < MAP_H; i++)
        for (j = 0; j < MAP_W; j++) {
            double e = (double)N * ltc__ref_equirect_source_prob(&es, i, j);
            CHECK(e > 0.0); /* the floor reaches the black column */
            chi2 += ((double)counts[i * MAP_W + j] - e) * ((double)counts[i * MAP_W + j] - e) / e;
            dof++;
        }
    dof -= 1;
    printf("equirect: chi2 %.1f for %ld dof\n", chi2, dof);
    CHECK_MSG(chi2 < (double)dof + 6.0 * sqrt(2.0 * (double)dof), "chi2 %.1f", chi2);
    /* floor 0: the black column is never sampled */
    CHECK(ltc__ref_equirect_source_init(&es, &img, LTC__REF_EQUIRECT_NEAREST, 0.0, &a, &err) == LTC_OK);
    CHECK(ltc__ref_equirect_source_prob(&es, 3, 20) == 0.0 && ltc__ref_equirect_source_prob(&es, 3, 19) > 0.0);
    /* bilinear: the radiance is ltc_equirect_lookup's */
    CHECK(ltc__ref_equirect_source_init(&es, &img, LTC__REF_EQUIRECT_BILINEAR, 0.05, &a, &err) == LTC_OK);
    src = ltc__ref_equirect_source_view(&es);
    for (k = 0; k < 100; k++) {
        double w[3], L[3];
        float wf[3], Lf[3];
        src.sample(src.self, ltc_test_uniform(&r), ltc_test_uniform(&r), w, L);
        wf[0] = (float)w[0], wf[1] = (float)w[1], wf[2] = (float)w[2];
        ltc_equirect_lookup(&img, wf, Lf);
        CHECK(L[0] == (double)Lf[0] && L[2] == (double)Lf[2]);
    }
    /* exact bytes, NOMEM leaves nothing, bad input */
    {
        size_t need = ltc__ref_equirect_source_bytes(MAP_W, MAP_H);
        ltc_arena_init(&a, mem_at(0), need);
        CHECK(ltc__ref_equirect_source_init(&es, &img, LTC__REF_EQUIRECT_NEAREST, 0.05, &a, &err) == LTC_OK);
        CHECK_EQ_INT(ltc_arena_high_water(&a), need);
        ltc_arena_init(&a, mem_at(0), need - 1);
        CHECK(ltc__ref_equirect_source_init(&es, &img, LTC__REF_EQUIRECT_NEAREST, 0.05, &a, &err) == LTC_ERR_NOMEM);
        CHECK(ltc_arena_used(&a) == 0);
        ltc_arena_init(&a, mem_at(0), MEM_SIZE);
        img.width = 30;
        CHECK(ltc__ref_equirect_source_init(&es, &img, LTC__REF_EQUIRECT_NEAREST, 0.05, &a, &err) == LTC_ERR_INVALID_ARG);
        img.width = MAP_W;
        map_px[7] = (float)NAN;
        CHECK(ltc__ref_equirect_source_init(&es, &img, LTC__REF_EQUIRECT_NEAREST, 0.05, &a, &err) == LTC_ERR_NOT_FINITE);
        CHECK(ltc_arena_used(&a) == 0);
        CHECK(ltc__ref_equirect_source_bytes(UINT32_MAX, UINT32_MAX) == SIZE_MAX || sizeof(size_t) > 4);
    }
}

/* int over pixel (i, j) of max(0, n.w)/pi dw: exact for n = +z (the horizon is a row boundary), else a
 * 32 x 32 midpoint rule in (z, phi) (exact for pixels wholly above or below the horizon up to 1e-7) */
static double pixel_cosine(const double n[3], uint32_t i, uint32_t j)
{
    double z0, z1, p0, p1, s = 0.0;
    int a, b;
    pixel_bounds(i, j, &z0, &z1, &p0, &p1);
    if (n[0] == 0.0 && n[1] == 0.0 && n[2] == 1.0)
        return z0 >= 0.0 ? (p1 - p0) * 0.5 * (z1 * z1 - z0 * z0) / PI_D : 0.0;
    for (a = 0; a < 32; a++)
        for (b = 0; b < 32; b++) {
            double z = z0 + (a + 0.5) / 32.0 * (z1 - z0), ph = p0 + (b + 0.5) / 32.0 * (p1 - p0), rr = sqrt(1.0 - z * z);
            double c = n[0] * rr * cos(ph) + n[1] * rr * sin(ph) + n[2] * z;
            s += c > 0.0 ? c : 0.0;
        }
    return s / 1024.0 * (z1 - z0) * (p1 - p0) / PI_D;
}

static void t_equirect_diffuse(void)
{
    static const double normals[2][3] = {{0.0, 0.0, 1.0}, {0.5, -0.3, 0.8}};
    ltc_image img;
    ltc_arena a;
    ltc__ref_equirect_source es;
    ltc__ref_source src;
    ltc_error err;
    ltc__ref_mc_options o;
    int q, f;
    make_map(&img);
    ltc__ref_mc_options_default(&o);
    o.rounds = 16384;
    for (f = 0; f < 2; f++) {
        ltc_arena_init(&a, mem_at(0), MEM_SIZE);
        CHECK(ltc__ref_equirect_source_init(&es, &img, (ltc__ref_equirect_filter)f, 0.1, &a, &err) == LTC_OK);
        src = ltc__ref_equirect_source_view(&es);
        for (q = 0; q < 2; q++) {
            double n[3], v[3], ref[3] = {0, 0, 0}, toward[3] = {0.3, 1.0, 0.2};
            ltc_surface m = {{1.0f, 1.0f, 1.0f}, 0.5f, 0.0f};
            ltc__ref_mc_result res;
            uint32_t i, j;
            int ch;
            memcpy(n, normals[q], sizeof n);
            unit(n);
            view_at(n, toward, 0.5, v);
            if (f == 0) { /* the exact pixel sum of the piecewise-constant map */
                for (i = 0; i < MAP_H; i++)
                    for (j = 0; j < MAP_W; j++) {
                        double c = pixel_cosine(n, i, j);
                        for (ch = 0; ch < 3; ch++)
                            ref[ch] += (double)map_px[(i * MAP_W + j) * 3 + ch] * c;
                    }
            } else { /* the bilinear map: a 64 x 64 midpoint rule per pixel of the lookup */
                for (i = 0; i < MAP_H; i++)
                    for (j = 0; j < MAP_W; j++) {
                        double z0, z1, p0, p1;
                        int aa, bb;
                        pixel_bounds(i, j, &z0, &z1, &p0, &p1);
                        for (aa = 0; aa < 64; aa++)
                            for (bb = 0; bb < 64; bb++) {
                                double z = z0 + (aa + 0.5) / 64.0 * (z1 - z0), ph = p0 + (bb + 0.5) / 64.0 * (p1 - p0),
                                       rr = sqrt(1.0 - z * z), w[3], c;
                                float wf[3], L[3];
                                w[0] = rr * cos(ph), w[1] = rr * sin(ph), w[2] = z;
                                c = dot(n, w);
                                if (c <= 0.0)
                                    continue;
                                wf[0] = (float)w[0], wf[1] = (float)w[1], wf[2] = (float)w[2];
                                ltc_equirect_lookup(&img, wf, L);
                                for (ch = 0; ch < 3; ch++)
                                    ref[ch] += (double)L[ch] * c / PI_D * (z1 - z0) * (p1 - p0) / 4096.0;
                            }
                    }
            }
            CHECK_MSG(ltc__ref_shade_mc(&src, &o, 5, origin0, n, NULL, v, &m, &res, &err) == LTC_OK, "%s", err.message);
            for (ch = 0; ch < 3; ch++) {
                double z = fabs(res.diffuse[ch] - ref[ch]) / res.diffuse_se[ch];
                if (ch == 0)
                    printf("%s map, normal %d: diffuse mc %.6f +- %.1e, pixel sum %.6f (%.2f se)\n",
                           f ? "bilinear" : "nearest", q, res.diffuse[ch], res.diffuse_se[ch], ref[ch], z);
                CHECK_MSG(z < 3.0 + (f ? 1e-4 * ref[ch] / res.diffuse_se[ch] : 0.0), "filter %d normal %d ch %d", f, q,
                          ch);
                /* the bilinear radiance departs from the pixel values the CDF samples: more variance */
                CHECK(res.diffuse_se[ch] < (f ? 6e-3 : 2e-3) * ref[ch]);
            }
        }
    }
}

/* ---- the standard error: 1/sqrt(N), and calibrated ------------------------------------------------ */

static void t_stderr_scaling(void)
{
    static const uint32_t Ns[] = {256, 1024, 4096, 16384};
    mesh_env e;
    ltc_mapper mp;
    ltc__ref_mc_options o;
    ltc_error err;
    ltc_surface m = {{0.8f, 0.6f, 0.4f}, 0.4f, 0.0f};
    double n[3] = {0.0, 0.0, 1.0}, v[3] = {0.5, 0.0, 0.866}, se_prev[2] = {0, 0}, se_first[2] = {0, 0}, dref;
    float nf[3] = {0, 0, 1}, vf[3] = {0.5f, 0.0f, 0.866f}, rgb[3];
    ltc_brdf_terms t;
    size_t k;
    int strat;
    unit(v);
    mesh_env_init(&e, 2, studio_radiance, NULL);
    CHECK(ltc_mapper_init_mlp(&mp, NULL, &err) == LTC_OK);
    CHECK(ltc_shade_point(&mp, &e.mesh, LTC_SIMD_SCALAR, nf, vf, &m, &e.a, rgb, &t, &err) == LTC_OK);
    dref = 0.8 * (double)t.diffuse[0];
    ltc__ref_mc_options_default(&o);
    printf("     N  stratified: total +- se (|diffuse - exact| / se)    independent: total +- se   samples/s\n");
    for (k = 0; k < sizeof Ns / sizeof Ns[0]; k++) {
        ltc__ref_mc_result res[2];
        double rate = 0.0;
        for (strat = 1; strat >= 0; strat--) {
            clock_t c0 = clock(), c1;
            o.rounds = Ns[k];
            o.stratify = strat;
            CHECK(ltc__ref_shade_mc(&e.src, &o, 3, origin0, n, NULL, v, &m, &res[strat], &err) == LTC_OK);
            c1 = clock();
            if (strat == 0 && c1 > c0)
                rate = (double)res[0].samples / ((double)(c1 - c0) / CLOCKS_PER_SEC);
            if (k > 0 && !strat) { /* independent rounds: the error falls as 1/sqrt(N) */
                double ratio = se_prev[strat] / res[strat].rgb_se[0];
                CHECK_MSG(ratio > 1.75 && ratio < 2.3, "N %u: se ratio %.3f", (unsigned)Ns[k], ratio);
            }
            if (k == 0)
                se_first[strat] = res[strat].rgb_se[0];
            se_prev[strat] = res[strat].rgb_se[0];
        }
        printf("%6u  %.6f +- %.2e (%.2f)   %.6f +- %.2e   %.3g\n", (unsigned)Ns[k], res[1].rgb[0], res[1].rgb_se[0],
               fabs(res[1].diffuse[0] - dref) / res[1].diffuse_se[0], res[0].rgb[0], res[0].rgb_se[0], rate);
    }
    /* stratified: at least as fast as 1/sqrt(N) over the 64-fold range (the batch estimate of the error has
     * 15 degrees of freedom, so single steps are noisy) */
    printf("se(256) / se(16384): independent %.2f, stratified %.2f (1/sqrt(N): 8)\n", se_first[0] / se_prev[0],
           se_first[1] / se_prev[1]);
    CHECK(se_first[0] / se_prev[0] > 6.4 && se_first[0] / se_prev[0] < 10.0);
    CHECK(se_first[1] / se_prev[1] > 8.0);
    /* calibration: over independent seeds, (estimate - exact) / se has unit variance (Student's t: 127/125 with
     * independent rounds, 15/13 with 16 stratified batches) */
    for (strat = 0; strat < 2; strat++) {
        double z2 = 0.0;
        uint64_t s;
        const int seeds = 300;
        o.rounds = 128;
        o.stratify = strat;
        for (s = 0; s < (uint64_t)seeds; s++) {
            ltc__ref_mc_result res;
            double z;
            o.seed = 1000u + s;
            CHECK(ltc__ref_shade_mc(&e.src, &o, 3, origin0, n, NULL, v, &m, &res, &err) == LTC_OK);
            z = (res.diffuse[0] - dref) / res.diffuse_se[0];
            z2 += z * z;
        }
        z2 /= seeds;
        printf("%s rounds: mean ((diffuse - exact) / se)^2 over %d seeds = %.3f\n", strat ? "stratified" : "independent",
               seeds, z2);
        CHECK_MSG(z2 > 0.7 && z2 < (strat ? 1.6 : 1.35), "%s z2 %.3f", strat ? "stratified" : "independent", z2);
    }
}

/* ---- occlusion -------------------------------------------------------------------------------------- */

typedef struct occ_ctx {
    int mode; /* 0 nothing, 1 z > 0, 2 x > 0 */
    long calls;
    double last_origin[3];
} occ_ctx;

static int occluder(void *user, const double origin[3], const double dir[3])
{
    occ_ctx *c = (occ_ctx *)user;
    c->calls++;
    memcpy(c->last_origin, origin, sizeof c->last_origin);
    return c->mode == 1 ? dir[2] > 0.0 : c->mode == 2 ? dir[0] > 0.0 : 0;
}

static void t_occlusion(void)
{
    static const float one[3] = {1.0f, 1.0f, 1.0f};
    mesh_env e;
    ltc__ref_mc_options o;
    ltc__ref_mc_result r0, r1;
    ltc_error err;
    occ_ctx ctx;
    ltc_surface m = {{1.0f, 1.0f, 1.0f}, 0.5f, 0.0f};
    double n[3] = {0, 0, 1}, v[3] = {0.3, 0.2, 0.9}, pos[3] = {1.0, 2.0, 3.0}, ng[3] = {1.0, 0.0, 0.0};
    int ch;
    unit(v);
    mesh_env_init(&e, 1, const_radiance, (void *)one);
    ltc__ref_mc_options_default(&o);
    o.rounds = 4096;
    o.occluded = occluder;
    o.occluded_user = &ctx;
    o.ray_offset = 1e-3;
    /* the whole upper half space blocked: black, exactly */
    memset(&ctx, 0, sizeof ctx);
    ctx.mode = 1;
    CHECK(ltc__ref_shade_mc(&e.src, &o, 1, pos, n, n, v, &m, &r1, &err) == LTC_OK);
    for (ch = 0; ch < 3; ch++)
        CHECK(r1.rgb[ch] == 0.0 && r1.rgb_se[ch] == 0.0 && r1.diffuse[ch] == 0.0 && r1.specular[ch] == 0.0);
    CHECK(ctx.calls > 0);
    CHECK(ctx.last_origin[0] == 1.0 && ctx.last_origin[1] == 2.0 && ctx.last_origin[2] == 3.0 + 1e-3);
    /* nothing blocked (geometric normal = shading normal): the unshadowed bits */
    ctx.mode = 0;
    CHECK(ltc__ref_shade_mc(&e.src, &o, 1, pos, n, n, v, &m, &r1, &err) == LTC_OK);
    o.occluded = NULL;
    CHECK(ltc__ref_shade_mc(&e.src, &o, 1, pos, n, n, v, &m, &r0, &err) == LTC_OK);
    CHECK(memcmp(&r0, &r1, sizeof r0) == 0);
    o.occluded = occluder;
    /* half of the hemisphere blocked (x > 0): the diffuse integral of a constant light is 1/2 by symmetry */
    ctx.mode = 2;
    CHECK(ltc__ref_shade_mc(&e.src, &o, 1, pos, n, n, v, &m, &r1, &err) == LTC_OK);
    printf("x > 0 blocked: diffuse %.5f +- %.1e\n", r1.diffuse[0], r1.diffuse_se[0]);
    CHECK(fabs(r1.diffuse[0] - 0.5) < 3.0 * r1.diffuse_se[0] && r1.diffuse_se[0] < 2e-3);
    /* the surface itself: a geometric normal along +x blocks x < 0 even when the callback blocks nothing */
    ctx.mode = 0;
    CHECK(ltc__ref_shade_mc(&e.src, &o, 1, pos, n, ng, v, &m, &r1, &err) == LTC_OK);
    printf("geometric normal +x: diffuse %.5f +- %.1e\n", r1.diffuse[0], r1.diffuse_se[0]);
    CHECK(fabs(r1.diffuse[0] - 0.5) < 3.0 * r1.diffuse_se[0] && r1.diffuse_se[0] < 2e-3);
    CHECK(ctx.last_origin[0] == 1.0 + 1e-3);
}

/* ---- determinism ------------------------------------------------------------------------------------ */

#define NP 40
static float pp[3][NP], pn[3][NP], pv[3][NP], pb[3][NP], pr[NP], pm[NP];
static double out_rgb[4][3][NP], out_se[4][3][NP];

static void points_view(ltc__ref_mc_points *p, int slot)
{
    int k;
    memset(p, 0, sizeof *p);
    p->count = NP;
    for (k = 0; k < 3; k++) {
        p->position[k] = pp[k];
        p->normal[k] = pn[k];
        p->view[k] = pv[k];
        p->base_color[k] = pb[k];
        p->rgb[k] = out_rgb[slot][k];
        p->rgb_se[k] = out_se[slot][k];
    }
    p->roughness = pr;
    p->metallic = pm;
    p->first_id = 100;
}

static void t_determinism(void)
{
    mesh_env e;
    ltc__ref_mc_options o;
    ltc__ref_mc_result r0, r1;
    ltc__ref_mc_points p;
    ltc_port serial;
    ltc_error err;
    ltc_arena pa;
    ltc_test_rng r = {21};
    double n[3] = {0.1, 0.2, 0.9}, v[3] = {0.5, -0.2, 0.7};
    ltc_surface m = {{0.7f, 0.5f, 0.3f}, 0.35f, 0.5f};
    size_t i, need;
    int k, slot, nonzero = 0;
    mesh_env_init(&e, 2, studio_radiance, NULL);
    ltc__ref_mc_options_default(&o);
    o.rounds = 256;
    CHECK(ltc__ref_shade_mc(&e.src, &o, 9, origin0, n, NULL, v, &m, &r0, &err) == LTC_OK);
    CHECK(ltc__ref_shade_mc(&e.src, &o, 9, origin0, n, NULL, v, &m, &r1, &err) == LTC_OK);
    CHECK(memcmp(&r0, &r1, sizeof r0) == 0);
    CHECK(r0.samples == 3u * 256u);
    o.seed = 2;
    CHECK(ltc__ref_shade_mc(&e.src, &o, 9, origin0, n, NULL, v, &m, &r1, &err) == LTC_OK);
    CHECK(r0.rgb[0] != r1.rgb[0]);
    o.seed = 1;
    CHECK(ltc__ref_shade_mc(&e.src, &o, 10, origin0, n, NULL, v, &m, &r1, &err) == LTC_OK);
    CHECK(r0.rgb[0] != r1.rgb[0]);
    /* many points: the same bits as one at a time, whatever the worker count */
    for (i = 0; i < NP; i++) {
        for (k = 0; k < 3; k++) {
            pp[k][i] = (float)ltc_test_uniform(&r);
            pn[k][i] = (float)(2 * ltc_test_uniform(&r) - 1);
            pv[k][i] = (float)(2 * ltc_test_uniform(&r) - 1);
            pb[k][i] = (float)ltc_test_uniform(&r);
        }
        pr[i] = (float)ltc_test_uniform(&r);
        pm[i] = ltc_test_uniform(&r) < 0.5 ? 0.0f : 1.0f;
    }
    ltc_port_serial(&serial);
    need = ltc__ref_shade_mc_points_bytes(NP);
    ltc_arena_init(&pa, mem_at(MEM_SIZE - (1u << 20)), need);
    points_view(&p, 0);
    CHECK_MSG(ltc__ref_shade_mc_points(&e.src, &o, &p, &serial, &pa, &err) == LTC_OK, "%s", err.message);
    CHECK_EQ_INT(ltc_arena_high_water(&pa), need);
    CHECK(ltc_arena_used(&pa) == 0);
    for (i = 0; i < NP; i++) {
        double pos[3], nn[3], vv[3];
        ltc_surface mi;
        for (k = 0; k < 3; k++) {
            pos[k] = (double)pp[k][i], nn[k] = (double)pn[k][i], vv[k] = (double)pv[k][i];
            mi.base_color[k] = pb[k][i];
        }
        mi.roughness = pr[i], mi.metallic = pm[i];
        CHECK(ltc__ref_shade_mc(&e.src, &o, 100 + i, pos, nn, NULL, vv, &mi, &r1, &err) == LTC_OK);
        for (k = 0; k < 3; k++)
            CHECK(memcmp(&r1.rgb[k], &out_rgb[0][k][i], sizeof(double)) == 0 &&
                  memcmp(&r1.rgb_se[k], &out_se[0][k][i], sizeof(double)) == 0);
        nonzero += r1.rgb[0] > 0.0;
    }
    CHECK(nonzero > NP / 5);
#ifdef LTC_TEST_HAVE_PTHREAD
    for (slot = 1; slot < 4; slot++) {
        static const unsigned workers[] = {0, 1, 2, 8};
        static unsigned char pool_mem[1 << 16];
        ltc_pthread_pool *pool;
        ltc_port port;
        CHECK(ltc_pthread_pool_start(&pool, workers[slot], pool_mem, sizeof pool_mem, &err) == LTC_OK);
        ltc_pthread_pool_port(pool, &port);
        points_view(&p, slot);
        ltc_arena_init(&pa, mem_at(MEM_SIZE - (1u << 20)), need);
        CHECK_MSG(ltc__ref_shade_mc_points(&e.src, &o, &p, &port, &pa, &err) == LTC_OK, "%s", err.message);
        CHECK(memcmp(out_rgb[slot], out_rgb[0], sizeof out_rgb[0]) == 0);
        CHECK(memcmp(out_se[slot], out_se[0], sizeof out_se[0]) == 0);
        ltc_pthread_pool_stop(pool);
    }
#else
    (void)slot;
#endif
    /* too small an arena; a bad point named, the others still shaded */
    ltc_arena_init(&pa, mem_at(MEM_SIZE - (1u << 20)), need - 1);
    points_view(&p, 1);
    CHECK(ltc__ref_shade_mc_points(&e.src, &o, &p, &serial, &pa, &err) == LTC_ERR_NOMEM);
    ltc_arena_init(&pa, mem_at(MEM_SIZE - (1u << 20)), need);
    pr[23] = 2.0f;
    CHECK(ltc__ref_shade_mc_points(&e.src, &o, &p, &serial, &pa, &err) == LTC_ERR_INVALID_ARG);
    CHECK_MSG(strstr(err.message, "point 23") != NULL, "%s", err.message);
    CHECK(out_rgb[1][0][23] == 0.0);
    CHECK(memcmp(&out_rgb[1][0][NP - 1], &out_rgb[0][0][NP - 1], sizeof(double)) == 0);
    pr[23] = 0.5f;
}

/* ---- bad input -------------------------------------------------------------------------------------- */

/* ---- frames -------------------------------------------------------------------------------------------- */

/* The reference frame shades the G-buffer's material, so it sees the per-vertex material: a sphere of factors
 * 1 whose every vertex holds colour (0.8, 0.5, 0.3) and roughness / metallic (0.4, 0.3) gives the frame of a
 * sphere with those factors (same seeds; to the float rounding of the interpolation), unlike the white one. */
static void t_vertex_material_frame(void)
{
    enum { W = 24 };
    mesh_env e;
    ltc__ref_frame_options fo;
    ltc_mesh plain, vm;
    ltc_scene sc;
    ltc_camera cam;
    ltc_image want, white, got;
    ltc_error err;
    ltc_arena scratch;
    const float eye[3] = {0.5f, -3.6f, 1.2f}, at[3] = {0.0f, 0.0f, 0.0f};
    double worst = 0.0, white_diff = 0.0, sum = 0.0;
    uint32_t v, covered = 0;
    size_t p;
    int pass;
    ltc_error_clear(&err);
    mesh_env_init(&e, 1, studio_radiance, NULL);
    CHECK(ltc_camera_look_at(&cam, W, W, 0.7f, eye, at, &err) == LTC_OK);
    CHECK(ltc_image_alloc(&want, &e.a, W, W, 4, &err) == LTC_OK && ltc_image_alloc(&white, &e.a, W, W, 4, &err) == LTC_OK &&
          ltc_image_alloc(&got, &e.a, W, W, 4, &err) == LTC_OK);
    CHECK_MSG(ltc_mesh_uv_sphere(&plain, 12, 24, 1.0f, 0, &e.a, &err) == LTC_OK, "%s", err.message);
    CHECK_MSG(ltc_mesh_uv_sphere(&vm, 12, 24, 1.0f, 0, &e.a, &err) == LTC_OK, "%s", err.message);
    CHECK_MSG(ltc_mesh_add_vertex_material(&vm, &e.a, &err) == LTC_OK, "%s", err.message);
    for (v = 0; v < vm.vertex_count; v++) {
        vm.colors[4 * v] = 0.8f, vm.colors[4 * v + 1] = 0.5f, vm.colors[4 * v + 2] = 0.3f, vm.colors[4 * v + 3] = 1.0f;
        vm.roughness_metallic[2 * v] = 0.4f, vm.roughness_metallic[2 * v + 1] = 0.3f;
    }
    memset(&fo, 0, sizeof fo);
    ltc__ref_mc_options_default(&fo.mc);
    fo.mc.rounds = 64;
    fo.supersample = 1;
    CHECK(ltc_arena_split(&e.a, ltc__ref_render_frame_bytes(W, W, 1), &scratch) == LTC_OK);
    for (pass = 0; pass < 3; pass++) { /* the factors; white; the vertex material */
        ltc_image *out = pass == 0 ? &want : pass == 1 ? &white : &got;
        ltc_arena_mark mk = ltc_arena_save(&e.a);
        if (pass == 0) {
            plain.materials[0].base_color[0] = 0.8f, plain.materials[0].base_color[1] = 0.5f;
            plain.materials[0].base_color[2] = 0.3f;
            plain.materials[0].roughness = 0.4f, plain.materials[0].metallic = 0.3f;
        } else if (pass == 1) {
            ltc_material_default(&plain.materials[0]);
        }
        CHECK_MSG(ltc_scene_build(&sc, pass == 2 ? &vm : &plain, &e.a, &err) == LTC_OK, "%s", err.message);
        ltc_arena_reset(&scratch);
        CHECK_MSG(ltc__ref_render_frame(&sc, &cam, &e.src, &e.loc, &fo, NULL, &scratch, out, &err) == LTC_OK, "%s",
                  err.message);
        ltc_arena_rewind(&e.a, mk);
    }
    for (p = 0; p < (size_t)W * W; p++) {
        int k;
        if (want.data[4 * p + 3] <= 0.0f)
            continue;
        covered++;
        for (k = 0; k < 3; k++) {
            double d = fabs(got.data[4 * p + (unsigned)k] - want.data[4 * p + (unsigned)k]) /
                       (fabs(want.data[4 * p + (unsigned)k]) + 1e-3);
            worst = d > worst ? d : worst;
            white_diff += fabs(white.data[4 * p + (unsigned)k] - want.data[4 * p + (unsigned)k]);
            sum += want.data[4 * p + (unsigned)k];
        }
    }
    printf("vertex material vs factors: worst relative difference %.3g over %u pixels; white differs by %.3g of %.3g\n",
           worst, covered, white_diff, sum);
    CHECK(covered > (uint32_t)(W * W / 8));
    CHECK_MSG(worst < 1e-4, "worst %.3g", worst);
    CHECK(white_diff > 0.2 * sum);
}

static void t_bad_input(void)
{
    static const float one[3] = {1.0f, 1.0f, 1.0f};
    mesh_env e;
    ltc__ref_mc_options o;
    ltc__ref_mc_result res;
    ltc_error err;
    ltc_surface m = {{0.5f, 0.5f, 0.5f}, 0.4f, 0.0f};
    double n[3] = {0, 0, 1}, v[3] = {0, 0.5, 1}, z[3] = {0, 0, 0}, bad[3] = {0, NAN, 1};
    mesh_env_init(&e, 1, const_radiance, (void *)one);
    ltc__ref_mc_options_default(&o);
    o.rounds = 64;
    CHECK(ltc__ref_shade_mc(&e.src, &o, 0, origin0, bad, NULL, v, &m, &res, &err) == LTC_ERR_NOT_FINITE);
    CHECK(strstr(err.message, "normal") != NULL);
    CHECK(ltc__ref_shade_mc(&e.src, &o, 0, origin0, n, NULL, z, &m, &res, &err) == LTC_ERR_DEGENERATE);
    CHECK(strstr(err.message, "view") != NULL);
    CHECK(ltc__ref_shade_mc(NULL, &o, 0, origin0, n, NULL, v, &m, &res, &err) == LTC_ERR_INVALID_ARG);
    m.metallic = 1.5f;
    CHECK(ltc__ref_shade_mc(&e.src, &o, 0, origin0, n, NULL, v, &m, &res, &err) == LTC_ERR_INVALID_ARG);
    m.metallic = 0.0f;
    o.rounds = 1;
    CHECK(ltc__ref_shade_mc(&e.src, &o, 0, origin0, n, NULL, v, &m, &res, &err) == LTC_ERR_INVALID_ARG);
    o.rounds = 64;
    o.strategies = 0;
    CHECK(ltc__ref_shade_mc(&e.src, &o, 0, origin0, n, NULL, v, &m, &res, &err) == LTC_ERR_INVALID_ARG);
    o.strategies = LTC__REF_STRATEGY_COSINE; /* cosine alone on a black diffuse */
    m.metallic = 1.0f;
    CHECK(ltc__ref_shade_mc(&e.src, &o, 0, origin0, n, NULL, v, &m, &res, &err) == LTC_ERR_INVALID_ARG);
    m.metallic = 0.0f;
    o.strategies = LTC__REF_STRATEGY_ALL;
    o.ray_offset = -1.0;
    CHECK(ltc__ref_shade_mc(&e.src, &o, 0, origin0, n, NULL, v, &m, &res, &err) == LTC_ERR_INVALID_ARG);
    o.ray_offset = 0.0;
    /* from below: black, no error */
    v[2] = -1.0;
    CHECK(ltc__ref_shade_mc(&e.src, &o, 0, origin0, n, NULL, v, &m, &res, &err) == LTC_OK);
    CHECK(res.rgb[0] == 0.0 && res.rgb_se[0] == 0.0 && res.samples == 0);
    /* a single strategy still estimates the same integral (GGX alone, metallic: no diffuse) */
    {
        double fa;
        v[2] = 1.0;
        unit(v);
        m.metallic = 1.0f;
        m.base_color[0] = m.base_color[1] = m.base_color[2] = 1.0f;
        o.rounds = 4096;
        o.strategies = LTC__REF_STRATEGY_LIGHT;
        CHECK(ltc__ref_shade_mc(&e.src, &o, 0, origin0, n, NULL, v, &m, &res, &err) == LTC_OK);
        ltc_ggx_albedo_d(ltc_ggx_alpha_d(0.4), v[2], 512, &fa, NULL);
        CHECK_MSG(fabs(res.specular[0] - fa) < 3.0 * res.specular_se[0] + 1e-4, "light only %.5f +- %.1e vs %.5f",
                  res.specular[0], res.specular_se[0], fa);
        o.strategies = LTC__REF_STRATEGY_GGX;
        CHECK(ltc__ref_shade_mc(&e.src, &o, 0, origin0, n, NULL, v, &m, &res, &err) == LTC_OK);
        CHECK_MSG(fabs(res.specular[0] - fa) < 3.0 * res.specular_se[0] + 1e-4, "ggx only %.5f +- %.1e vs %.5f",
                  res.specular[0], res.specular_se[0], fa);
    }
}

/* An L-shaped corner: a floor (z = 0, x and y in [-1, 1]) and a wall (x = -1, z in [0, 2]), N x N quads each,
 * counter-clockwise seen from the side their normals point to, a rough diffuse material. */
static void make_corner(ltc_mesh *m, ltc_arena *a, uint32_t N)
{
    const uint32_t per = (N + 1) * (N + 1);
    ltc_error err;
    uint32_t s, i, j, t = 0;
    CHECK_MSG(ltc_mesh_alloc(m, a, 2 * per, 12 * N * N, 1, 1, 0, 1, 0, &err) == LTC_OK, "%s", err.message);
    for (s = 0; s < 2; s++)
        for (i = 0; i <= N; i++)
            for (j = 0; j <= N; j++) {
                float u = -1.0f + 2.0f * (float)i / (float)N, w = 2.0f * (float)j / (float)N, *p, *n;
                uint32_t v = s * per + i * (N + 1) + j;
                p = m->positions + 3 * v, n = m->normals + 3 * v;
                if (s == 0)
                    p[0] = w - 1.0f, p[1] = u, p[2] = 0.0f, n[0] = 0.0f, n[1] = 0.0f, n[2] = 1.0f;
                else
                    p[0] = -1.0f, p[1] = u, p[2] = w, n[0] = 1.0f, n[1] = 0.0f, n[2] = 0.0f;
            }
    for (s = 0; s < 2; s++)
        for (i = 0; i < N; i++)
            for (j = 0; j < N; j++) {
                uint32_t a0 = s * per + i * (N + 1) + j, a1 = a0 + 1, b0 = a0 + N + 1, b1 = b0 + 1;
                uint32_t wall[6] = {a0, b0, b1, a0, b1, a1}, floor_q[6] = {a0, b1, b0, a0, a1, b1};
                memcpy(m->indices + 6 * t++, s ? wall : floor_q, sizeof wall);
            }
    m->primitives[0].first_vertex = 0;
    m->primitives[0].vertex_count = m->vertex_count;
    m->primitives[0].first_index = 0;
    m->primitives[0].index_count = m->index_count;
    m->primitives[0].material = 0;
    m->primitives[0].has_normals = 1;
    m->materials[0].base_color[0] = 0.8f, m->materials[0].base_color[1] = 0.7f, m->materials[0].base_color[2] = 0.6f;
    m->materials[0].roughness = 0.9f, m->materials[0].metallic = 0.0f;
    ltc_mesh_update_bounds(m);
    CHECK_MSG(ltc_mesh_validate(m, &err) == LTC_OK, "%s", err.message);
}

/* One bounce, the LTC renderer against the Monte Carlo reference of the same bounce model (the blocking surface's
 * diffuse radiance, bounce_diffuse_only) under the same light, on a corner where the floor lights the wall and
 * the wall the floor: the light the bounce adds agrees, on the covered pixels, within 6 %; a convex sphere's frame
 * is the same with the bounce as without, bit for bit; the vertices' radiance fits its size exactly. */
static void t_bounce(void)
{
    enum { W = 32 };
    mesh_env e;
    ltc__ref_frame_options fo;
    ltc_render_config rc;
    ltc_mesh corner;
    ltc_scene sc;
    ltc_camera cam;
    ltc_mapper mp;
    ltc_image ltc0, ltc1, mc0, mc1;
    ltc_error err;
    ltc_arena scratch;
    ltc_arena_mark top;
    const float eye[3] = {2.6f, 1.4f, 2.0f}, at[3] = {-0.6f, 0.0f, 0.4f};
    double add_ltc = 0.0, add_mc = 0.0, sum_mc = 0.0;
    float *vr;
    size_t p, need;
    ltc_error_clear(&err);
    mesh_env_init(&e, 2, studio_radiance, NULL);
    CHECK(ltc_mapper_init_mlp(&mp, NULL, &err) == LTC_OK);
    make_corner(&corner, &e.a, 16);
    CHECK_MSG(ltc_scene_build(&sc, &corner, &e.a, &err) == LTC_OK, "%s", err.message);
    CHECK(ltc_camera_look_at(&cam, W, W, 0.9f, eye, at, &err) == LTC_OK);
    CHECK(ltc_image_alloc(&ltc0, &e.a, W, W, 4, &err) == LTC_OK && ltc_image_alloc(&ltc1, &e.a, W, W, 4, &err) == LTC_OK &&
          ltc_image_alloc(&mc0, &e.a, W, W, 4, &err) == LTC_OK && ltc_image_alloc(&mc1, &e.a, W, W, 4, &err) == LTC_OK);
    CHECK(ltc_arena_alloc_array(&e.a, 3u * corner.vertex_count, sizeof(float), 0, (void **)&vr) == LTC_OK);
    top = ltc_arena_save(&e.a);
    ltc_render_config_init(&rc);
    rc.supersample = 1;
    need = ltc_render_vertex_radiance_bytes(corner.vertex_count, e.mesh.triangle_count, 1, &rc);
    CHECK(ltc_arena_split(&e.a, need, &scratch) == LTC_OK);
    CHECK_MSG(ltc_render_vertex_radiance(&sc, &mp, LTC_SIMD_SCALAR, &e.mesh, &rc, NULL, &scratch, vr, &err) == LTC_OK, "%s",
              err.message);
    CHECK_MSG(ltc_arena_high_water(&scratch) == need, "high water %zu of %zu", ltc_arena_high_water(&scratch), need);
    {
        ltc_arena small;
        /* one byte less fails cleanly (the buffer is the arena's unused tail) */
        CHECK(ltc_arena_init(&small, mem_at(0) + MEM_SIZE - need - 64, need - 1) == LTC_OK);
        CHECK(ltc_render_vertex_radiance(&sc, &mp, LTC_SIMD_SCALAR, &e.mesh, &rc, NULL, &small, vr, &err) == LTC_ERR_NOMEM);
        CHECK_MSG(ltc_render_vertex_radiance(&sc, &mp, LTC_SIMD_SCALAR, &e.mesh, &rc, NULL, &scratch, vr, &err) == LTC_OK,
                  "%s", err.message);
    }
    for (p = 0; p < 2; p++) {
        size_t fb;
        rc.bounces = (unsigned)p;
        rc.vertex_radiance = p ? vr : NULL;
        fb = ltc_render_frame_bytes(W, W, e.mesh.triangle_count, 1, &rc);
        CHECK(ltc_arena_rewind(&e.a, top) == LTC_OK);
        CHECK(ltc_arena_split(&e.a, fb, &scratch) == LTC_OK);
        CHECK_MSG(ltc_render_frame(&sc, &cam, &mp, LTC_SIMD_SCALAR, &e.mesh, &e.loc, &rc, NULL, &scratch, p ? &ltc1 : &ltc0,
                                   NULL, &err) == LTC_OK,
                  "%s", err.message);
        CHECK(ltc_arena_high_water(&scratch) == fb);
    }
    { /* frames whose chunks are full (the floor fills a 128 x 128 frame): the sizes are exact there too */
        ltc_camera close;
        ltc_image big;
        const float above[3] = {0.0f, 0.1f, 1.0f}, below[3] = {0.0f, 0.0f, 0.0f};
        size_t q, covered = 0;
        CHECK(ltc_camera_look_at(&close, 128, 128, 0.9f, above, below, &err) == LTC_OK);
        for (p = 0; p < 2; p++) {
            size_t fb;
            rc.bounces = (unsigned)p;
            rc.vertex_radiance = p ? vr : NULL;
            CHECK(ltc_arena_rewind(&e.a, top) == LTC_OK);
            CHECK(ltc_image_alloc(&big, &e.a, 128, 128, 4, &err) == LTC_OK);
            fb = ltc_render_frame_bytes(128, 128, e.mesh.triangle_count, 1, &rc);
            CHECK(ltc_arena_split(&e.a, fb, &scratch) == LTC_OK);
            CHECK_MSG(ltc_render_frame(&sc, &close, &mp, LTC_SIMD_SCALAR, &e.mesh, &e.loc, &rc, NULL, &scratch, &big, NULL,
                                       &err) == LTC_OK,
                      "%s", err.message);
            CHECK(ltc_arena_high_water(&scratch) == fb);
            for (q = 0, covered = 0; q < (size_t)128 * 128; q++)
                covered += big.data[4 * q + 3] == 1.0f;
            CHECK_MSG(covered == (size_t)128 * 128, "%zu of %u pixels covered", covered, 128u * 128u);
        }
    }
    memset(&fo, 0, sizeof fo);
    ltc__ref_mc_options_default(&fo.mc);
    fo.mc.rounds = 256;
    fo.mc.bounce_diffuse_only = 1;
    fo.supersample = 1;
    fo.shadows = 1;
    CHECK(ltc_arena_rewind(&e.a, top) == LTC_OK);
    CHECK(ltc_arena_split(&e.a, ltc__ref_render_frame_bytes(W, W, 1), &scratch) == LTC_OK);
    for (p = 0; p < 2; p++) {
        fo.mc.bounces = (unsigned)p;
        ltc_arena_reset(&scratch);
        CHECK_MSG(ltc__ref_render_frame(&sc, &cam, &e.src, &e.loc, &fo, NULL, &scratch, p ? &mc1 : &mc0, &err) == LTC_OK,
                  "%s", err.message);
    }
    for (p = 0; p < (size_t)W * W; p++) {
        int k;
        if (mc0.data[4 * p + 3] < 1.0f)
            continue;
        for (k = 0; k < 3; k++) {
            add_ltc += ltc1.data[4 * p + (unsigned)k] - ltc0.data[4 * p + (unsigned)k];
            add_mc += mc1.data[4 * p + (unsigned)k] - mc0.data[4 * p + (unsigned)k];
            sum_mc += mc1.data[4 * p + (unsigned)k];
        }
    }
    printf("bounce on a corner: adds %.4g (LTC) and %.4g (Monte Carlo) to %.4g\n", add_ltc, add_mc, sum_mc);
    CHECK(add_mc > 0.05 * sum_mc);
    CHECK_MSG(fabs(add_ltc - add_mc) < 0.06 * add_mc, "the bounce adds %.4g, the reference %.4g", add_ltc, add_mc);
    { /* a convex sphere: nothing blocks, so the bounce adds nothing, bit for bit */
        ltc_mesh sph;
        ltc_scene ss;
        float *svr;
        CHECK(ltc_arena_rewind(&e.a, top) == LTC_OK);
        CHECK(ltc_mesh_uv_sphere(&sph, 12, 24, 1.0f, 0, &e.a, &err) == LTC_OK);
        CHECK(ltc_scene_build(&ss, &sph, &e.a, &err) == LTC_OK);
        CHECK(ltc_arena_alloc_array(&e.a, 3u * sph.vertex_count, sizeof(float), 0, (void **)&svr) == LTC_OK);
        rc.bounces = 0;
        top = ltc_arena_save(&e.a);
        CHECK(ltc_arena_split(&e.a, ltc_render_vertex_radiance_bytes(sph.vertex_count, e.mesh.triangle_count, 1, &rc),
                              &scratch) == LTC_OK);
        CHECK(ltc_render_vertex_radiance(&ss, &mp, LTC_SIMD_SCALAR, &e.mesh, &rc, NULL, &scratch, svr, &err) == LTC_OK);
        for (p = 0; p < 2; p++) {
            rc.bounces = (unsigned)p;
            rc.vertex_radiance = p ? svr : NULL;
            CHECK(ltc_arena_rewind(&e.a, top) == LTC_OK);
            CHECK(ltc_arena_split(&e.a, ltc_render_frame_bytes(W, W, e.mesh.triangle_count, 1, &rc), &scratch) == LTC_OK);
            CHECK(ltc_render_frame(&ss, &cam, &mp, LTC_SIMD_SCALAR, &e.mesh, &e.loc, &rc, NULL, &scratch, p ? &ltc1 : &ltc0,
                                   NULL, &err) == LTC_OK);
        }
        CHECK(memcmp(ltc0.data, ltc1.data, (size_t)W * W * 4 * sizeof(float)) == 0);
    }
    /* a bounce without shadows or without the vertices' radiance is refused */
    rc.bounces = 1;
    rc.vertex_radiance = NULL;
    CHECK(ltc_render_frame(&sc, &cam, &mp, LTC_SIMD_SCALAR, &e.mesh, &e.loc, &rc, NULL, &scratch, &ltc1, NULL, &err) ==
          LTC_ERR_INVALID_ARG);
    rc.vertex_radiance = vr;
    rc.shadows = 0;
    CHECK(ltc_render_frame(&sc, &cam, &mp, LTC_SIMD_SCALAR, &e.mesh, &e.loc, &rc, NULL, &scratch, &ltc1, NULL, &err) ==
          LTC_ERR_INVALID_ARG);
    fo.shadows = 0;
    fo.mc.bounces = 1;
    CHECK(ltc__ref_render_frame(&sc, &cam, &e.src, &e.loc, &fo, NULL, &scratch, &mc1, &err) == LTC_ERR_INVALID_ARG);
}

LTC_TEST_MAIN({"mis_weights", t_mis_weights}, {"bounce", t_bounce}, {"sph_triangle", t_sph_triangle}, {"mesh_source", t_mesh_source},
              {"constant_light", t_constant_light}, {"vs_ltc", t_vs_ltc}, {"equirect_source", t_equirect_source},
              {"equirect_diffuse", t_equirect_diffuse}, {"stderr_scaling", t_stderr_scaling},
              {"occlusion", t_occlusion}, {"determinism", t_determinism}, {"vertex_material_frame", t_vertex_material_frame},
              {"bad_input", t_bad_input})
