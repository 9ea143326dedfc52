/* tests/mapper -- GGX reference, classic LUT and LTC mapper MLP. Independent references: 1D/2D
 * quadrature in double, finite differences, a hand-built byte image of the weights file. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ltc_test.h"
#include "ltcir/ggx.h"
#include "ltcir/ltc.h"
#include "ltcir/mapper.h"
#include "ltcir/port_serial.h"
#include "ltcir/simd.h"
#if defined(LTC_CORE_DOUBLE)
#include "ref/mapper_ref.h"
#endif

#define PI_D 3.14159265358979323846

/* The cases that need core's double paths (the double GGX, core/ref/: LTC_CORE_DOUBLE) are left out of the
 * float-only build; the rest (LUT and MLP evaluation, batch back ends, weights file) run in both. */
#if defined(LTC_CORE_DOUBLE)
/* ∫ D(h) cos θh dω_h = 2π ∫_0^{π/2} D(θ) cosθ sinθ dθ; substitution c = cos²θ spreads the sharp peak:
 * dc = -2 cosθ sinθ dθ, so the integral is π ∫_0^1 D(sqrt(c)) dc; Simpson on a graded grid in c. */
static void ggx_normalisation(void)
{
    const double alphas[] = {1e-3, 0.01, 0.05, 0.2, 0.5, 1.0};
    size_t i;
    for (i = 0; i < sizeof alphas / sizeof alphas[0]; i++) {
        double a = alphas[i], sum = 0.0, sumf = 0.0;
        int k, n = 200000;
        /* c = 1 - s^4 concentrates nodes near c = 1 (the peak): dc = 4 s^3 ds */
        for (k = 0; k <= n; k++) {
            double s = (double)k / n, c = 1.0 - s * s * s * s, wgt = (k == 0 || k == n) ? 1.0 : (k % 2 ? 4.0 : 2.0);
            double jac = 4.0 * s * s * s;
            sum += wgt * ltc_ggx_ndf_d(a, sqrt(c)) * jac;
            sumf += wgt * (double)ltc_ggx_ndf((float)a, (float)sqrt(c)) * jac;
        }
        sum *= PI_D / (3.0 * n);
        sumf *= PI_D / (3.0 * n);
        CHECK_NEAR(sum, 1.0, 1e-6, 0.0);
        /* float: cos theta near 1 has a spacing of 6e-8 while the peak is alpha^2 wide in cos, so the float
         * quadrature itself is only meaningful for alpha >= 0.01 */
        if (a >= 0.01)
            CHECK_NEAR(sumf, 1.0, 2e-4, 0.0);
    }
}

static void rand_dir(ltc_test_rng *r, double d[3])
{
    double z = ltc_test_uniform(r), p = 2.0 * PI_D * ltc_test_uniform(r), s = sqrt(1.0 - z * z);
    d[0] = s * cos(p);
    d[1] = s * sin(p);
    d[2] = z;
}

/* the BRDF f / cos θl is symmetric in (v, l) */
static void ggx_reciprocity(void)
{
    ltc_test_rng r = {7};
    int k;
    for (k = 0; k < 2000; k++) {
        double v[3], l[3], a = 0.01 + ltc_test_uniform(&r), f1, f2;
        float vf[3], lf[3];
        int j;
        rand_dir(&r, v);
        rand_dir(&r, l);
        f1 = ltc_ggx_lobe_d(a, v, l) / l[2];
        f2 = ltc_ggx_lobe_d(a, l, v) / v[2];
        CHECK_NEAR(f1, f2, 1e-12, 1e-10);
        for (j = 0; j < 3; j++) {
            vf[j] = (float)v[j];
            lf[j] = (float)l[j];
        }
        CHECK_NEAR(ltc_ggx_lobe((float)a, vf, lf) / lf[2], ltc_ggx_lobe((float)a, lf, vf) / vf[2], 1e-6, 1e-4);
    }
}

/* albedo <= 1 everywhere; the stratified VNDF estimate against a 2D quadrature of f over the hemisphere
 * (spherical coordinates around the mirror direction, so sharp lobes are resolved) */
static double albedo_quad(double alpha, double theta, double weight_fresnel)
{
    double v[3] = {sin(theta), 0.0, cos(theta)}, sum = 0.0;
    /* frame around the mirror direction R = (-sin, 0, cos): polar angle t from R, graded t = T u^2 */
    double R[3] = {-sin(theta), 0.0, cos(theta)}, X[3] = {cos(theta), 0.0, sin(theta)}, Y[3] = {0.0, 1.0, 0.0};
    int i, j, nt = 800, np = 160;
    for (i = 0; i < nt; i++) {
        double u = (i + 0.5) / nt, t = PI_D * u * u, dt = PI_D * 2.0 * u / nt;
        for (j = 0; j < np; j++) {
            double p = 2.0 * PI_D * (j + 0.5) / np, l[3], f, h[3], hn, vh;
            int q;
            for (q = 0; q < 3; q++)
                l[q] = cos(t) * R[q] + sin(t) * (cos(p) * X[q] + sin(p) * Y[q]);
            f = ltc_ggx_lobe_d(alpha, v, l);
            if (f == 0.0)
                continue;
            for (q = 0; q < 3; q++)
                h[q] = v[q] + l[q];
            hn = sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
            vh = (v[0] * h[0] + v[1] * h[1] + v[2] * h[2]) / hn;
            if (weight_fresnel > 0.0)
                f *= pow(1.0 - vh, 5.0);
            sum += f * sin(t) * dt * (2.0 * PI_D / np);
        }
    }
    return sum;
}

static void ggx_albedo(void)
{
    const double rs[] = {0.1, 0.3, 0.6, 1.0}, ths[] = {0.0, 0.6, 1.2, 1.5};
    size_t i, j;
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) {
            double a = ltc_ggx_alpha_d(rs[i]), A, B, qa, qb;
            float Af, Bf;
            ltc_ggx_albedo_d(a, cos(ths[j]), 64, &A, &B);
            ltc_ggx_albedo((float)a, (float)cos(ths[j]), 64, &Af, &Bf);
            qa = albedo_quad(a, ths[j], 0.0);
            qb = albedo_quad(a, ths[j], 1.0);
            CHECK(A <= 1.0 && A > 0.0 && B >= 0.0 && B <= A);
            CHECK_MSG(fabs(A - qa) <= 1e-3, "r %g theta %g: albedo %.6f vs quadrature %.6f", rs[i], ths[j], A, qa);
            CHECK_NEAR(B, qb, 1e-3, 0.0);
            CHECK_NEAR(Af, A, 1e-4, 0.0);
            CHECK_NEAR(Bf, B, 1e-4, 0.0);
        }
    {   /* albedo <= 1 on a dense grid (float) */
        int r, t;
        for (r = 0; r <= 20; r++)
            for (t = 0; t <= 20; t++) {
                float A;
                ltc_ggx_albedo(ltc_ggx_alpha((float)r / 20.0f), cosf(1.5620697f * (float)t / 20.0f), 16, &A, NULL);
                CHECK(A <= 1.0f + 1e-6f);
            }
    }
}

static void ggx_float_double(void)
{
    ltc_test_rng r = {11};
    int k;
    for (k = 0; k < 5000; k++) {
        double v[3], l[3], a = ltc_ggx_alpha_d(0.05 + 0.95 * ltc_test_uniform(&r)), ld[3], u1, u2;
        float vf[3], lf[3], lo[3];
        int j;
        rand_dir(&r, v);
        rand_dir(&r, l);
        for (j = 0; j < 3; j++) {
            vf[j] = (float)v[j];
            lf[j] = (float)l[j];
        }
        CHECK_NEAR(ltc_ggx_lobe((float)a, vf, lf), ltc_ggx_lobe_d(a, v, l), 1e-5, 2e-4);
        CHECK_NEAR(ltc_ggx_pdf((float)a, vf, lf), ltc_ggx_pdf_d(a, v, l), 1e-5, 2e-4);
        u1 = ltc_test_uniform(&r);
        u2 = ltc_test_uniform(&r);
        ltc_ggx_sample_d(a, v, u1, u2, ld);
        ltc_ggx_sample((float)a, vf, (float)u1, (float)u2, lo);
        for (j = 0; j < 3; j++)
            CHECK_NEAR(lo[j], ld[j], 2e-3, 0.0);
    }
}

/* the VNDF pdf integrates to 1 over the sphere, and E[f/pdf] over samples equals the quadrature albedo */
static void ggx_sampling(void)
{
    const double a = ltc_ggx_alpha_d(0.5), th = 0.9;
    double v[3] = {sin(th), 0.0, cos(th)}, sum = 0.0;
    int i, j, n = 800;
    for (i = 0; i < n; i++)
        for (j = 0; j < 2 * n; j++) {
            double z = -1.0 + 2.0 * (i + 0.5) / n, p = 2.0 * PI_D * (j + 0.5) / (2 * n), s = sqrt(1.0 - z * z);
            double l[3] = {s * cos(p), s * sin(p), z};
            sum += ltc_ggx_pdf_d(a, v, l) * (4.0 * PI_D) / (2.0 * n * n);
        }
    CHECK_NEAR(sum, 1.0, 2e-3, 0.0);
    {   /* sampled directions have the density the pdf states: pdf(sample) == ltc_ggx_pdf(direction) */
        ltc_test_rng r = {5};
        int k;
        for (k = 0; k < 1000; k++) {
            double l[3], p = ltc_ggx_sample_d(a, v, ltc_test_uniform(&r), ltc_test_uniform(&r), l);
            CHECK_NEAR(p, ltc_ggx_pdf_d(a, v, l), 1e-12, 1e-9);
            CHECK_NEAR(l[0] * l[0] + l[1] * l[1] + l[2] * l[2], 1.0, 1e-12, 0.0);
        }
    }
}

/* analytic gradient of D with respect to (theta_t, m11, m22, m31) against central differences */
/* the fused lobe + pdf of the metric and trainer gives bit for bit the two public calls' values */
static void lobe_pdf_fused(void)
{
    ltc_test_rng r = {17};
    int k, nonzero = 0;
    for (k = 0; k < 20000; k++) {
        double a = ltc_ggx_alpha_d(ltc_test_uniform(&r)), th = 1.562 * ltc_test_uniform(&r), v[3], l[3], f, pdf;
        v[0] = sin(th);
        v[1] = 0.0;
        v[2] = cos(th);
        rand_dir(&r, l);
        if (k % 4 == 0) { /* near the specular direction, where both are large */
            ltc_ggx_sample_d(a, v, ltc_test_uniform(&r), ltc_test_uniform(&r), l);
        }
        ltc__ggx_lobe_pdf_d(a, v, ltc_ggx_lambda_d(a, v[2]), l, &f, &pdf);
        CHECK_MSG(f == ltc_ggx_lobe_d(a, v, l) && pdf == ltc_ggx_pdf_d(a, v, l), "case %d", k);
        nonzero += f > 0.0 && pdf > 0.0;
    }
    CHECK(nonzero > 5000);
}

static void lobe_grad(void)
{
    ltc_test_rng r = {3};
    int k, checked = 0;
    for (k = 0; k < 400; k++) {
        ltc__lobe_d p, q;
        double w[3], g[4], M[9], Mi[9], det, D;
        int j;
        p.theta_t = 1.4 * ltc_test_uniform(&r);
        p.m11 = 0.1 + ltc_test_uniform(&r);
        p.m22 = 0.1 + ltc_test_uniform(&r);
        p.m31 = ltc_test_uniform(&r) - 0.5;
        p.amp = 1.0;
        rand_dir(&r, w);
        D = ltc__lobe_D_grad_d(&p, w, g);
        det = ltc__lobe_matrix_d(&p, M, Mi);
        CHECK_NEAR(D, ltc__lobe_D_d(Mi, det, w), 1e-12, 1e-10);
        if (D < 1e-3)
            continue;
        for (j = 0; j < 4; j++) {
            double h = 1e-6, dp, dm, M2[9], Mi2[9];
            double *f = j == 0 ? &q.theta_t : (j == 1 ? &q.m11 : (j == 2 ? &q.m22 : &q.m31));
            q = p;
            *f += h;
            det = ltc__lobe_matrix_d(&q, M2, Mi2);
            dp = ltc__lobe_D_d(Mi2, det, w);
            q = p;
            *f -= h;
            det = ltc__lobe_matrix_d(&q, M2, Mi2);
            dm = ltc__lobe_D_d(Mi2, det, w);
            CHECK_NEAR(g[j], (dp - dm) / (2 * h), 1e-5 * (1.0 + D), 1e-5);
        }
        checked++;
    }
    CHECK(checked > 50);
}

/* hand-written backward of the double network against central differences on every parameter */
static void mlp_backward(void)
{
    unsigned width[6] = {2, 5, 6, 4, 5, 7};
    size_t np = 0, i;
    double *p, *g, out[7], gout[7], o1[7], o2[7];
    ltc_test_rng r = {9};
    int k;
    for (k = 0; k < 5; k++)
        np += (size_t)width[k] * width[k + 1] + width[k + 1];
    p = (double *)calloc(np, sizeof *p);
    g = (double *)calloc(np, sizeof *g);
    for (i = 0; i < np; i++)
        p[i] = ltc_test_uniform(&r) - 0.5;
    for (k = 0; k < 7; k++)
        gout[k] = ltc_test_uniform(&r) - 0.5;
    ltc__mlp_forward_d(width, p, 0.7, 0.35, out, gout, g);
    for (i = 0; i < np; i++) {
        double h = 1e-6, sp = 0.0, sm = 0.0, keep = p[i];
        p[i] = keep + h;
        ltc__mlp_forward_d(width, p, 0.7, 0.35, o1, NULL, NULL);
        p[i] = keep - h;
        ltc__mlp_forward_d(width, p, 0.7, 0.35, o2, NULL, NULL);
        p[i] = keep;
        for (k = 0; k < 7; k++) {
            sp += gout[k] * o1[k];
            sm += gout[k] * o2[k];
        }
        CHECK_NEAR(g[i], (sp - sm) / (2 * h), 1e-7, 1e-5);
    }
    free(p);
    free(g);
}

/* the arena of the cases that need one (each runs alone: one buffer for all, which a Cortex-M4F's 3 MiB of RAM holds) */
static unsigned char case_mem[1 << 20];

/* the grazing study's fitting variants (core/ref/fit_ref.c): the L1 objective is a relative L1 distance (0 for
 * the target itself is unreachable, so > 0, and bounded by 2 for a lobe of the target's albedo); a fit to it
 * started from the L2 fit does not get worse in it; switching the target to the Fresnel moment's lobe
 * f (1 - v.h)^5 sets its albedo to ltc_ggx_albedo_d's B and changes the error, switching back restores it */
static void metric_variants(void)
{
    unsigned char *mem = case_mem;
    ltc_arena a;
    ltc__metric mt;
    ltc__lobe_d p, q;
    double e2, l1_p, l1_q, A, B, ef;
    ltc_arena_init(&a, mem, sizeof case_mem);
    CHECK(ltc__metric_init(&mt, &a, 1.3, 0.5, 1024, 79u) == LTC_OK);
    ltc_ggx_albedo_d(mt.alpha, cos(1.3), 64, &A, &B);
    CHECK(mt.objective == LTC__OBJ_L2 && mt.target == LTC__TARGET_F && mt.albedo == A);
    p.theta_t = 1.0, p.amp = 1.0, p.m11 = p.m22 = 0.25, p.m31 = 0.0;
    e2 = ltc__fit_state(&mt, &p, 400);
    l1_p = ltc__metric_l1(&mt, &p);
    CHECK(l1_p > 0.0 && l1_p < 2.0);
    mt.objective = LTC__OBJ_L1;
    q = p;
    l1_q = ltc__fit_state(&mt, &q, 400);
    printf("theta 1.3 r 0.5: L2 fit e %.4f, L1 %.4f; L1 fit L1 %.4f\n", e2, l1_p, l1_q);
    CHECK(l1_q <= l1_p + 1e-12);
    CHECK_NEAR(l1_q, ltc__metric_l1(&mt, &q), 0.0, 1e-12);
    mt.objective = LTC__OBJ_L2;
    ef = ltc__metric_eval(&mt, &p, 1, NULL);
    ltc__metric_set_target(&mt, LTC__TARGET_FB);
    CHECK(mt.albedo == B && B > 0.0 && B < A);
    CHECK(fabs(ltc__metric_eval(&mt, &p, 1, NULL) - ef) > 1e-3);
    ltc__metric_set_target(&mt, LTC__TARGET_F);
    CHECK(mt.albedo == A);
    CHECK(ltc__metric_eval(&mt, &p, 1, NULL) == ef);
    CHECK(ltc__metric_l1(&mt, &p) == l1_p);
}

#endif /* LTC_CORE_DOUBLE */

static float lobe_field(const ltc_lobe_params *l, int k)
{
    const float f[7] = {l->theta_t, l->amplitude, l->m11, l->m22, l->m31, l->fresnel_a, l->fresnel_b};
    return f[k];
}

#if defined(LTC_CORE_DOUBLE)
/* d/droughness of both back ends against central differences: the MLP's against the same network (the
 * default weights) evaluated in double (a float difference quotient would see E's float quantisation, ~2e-5
 * relative, as noise), the LUT's against its own scalar evaluation inside one cell */
static void mapper_derivatives(void)
{
    ltc_mapper m[2];
    const float ths[] = {0.05f, 0.5f, 1.0f, 1.4f}, rs[] = {0.13f, 0.37f, 0.61f, 0.89f};
    int b, i, j, k;
    ltc_mlp def;
    unsigned width[6];
    double *pd;
    size_t np, q = 0, n;
    ltc_mapper_init_mlp(&m[0], NULL, NULL);
    ltc_mapper_init_lut(&m[1], NULL);
    ltc_mlp_default(&def);
    np = ltc_mlp_param_count(&def);
    pd = (double *)malloc(np * sizeof *pd);
    for (k = 0; k < 6; k++)
        width[k] = def.width[k];
    for (k = 0; k < 5; k++) {
        for (n = 0; n < (size_t)width[k] * width[k + 1]; n++)
            pd[q++] = def.w[k][n];
        for (n = 0; n < width[k + 1]; n++)
            pd[q++] = def.b[k][n];
    }
    CHECK(q == np);
    for (b = 0; b < 2; b++)
        for (i = 0; i < 4; i++)
            for (j = 0; j < 4; j++) {
                /* keep the LUT's stencil inside one cell: r = (i + 0.5)/63 is a cell centre */
                float rr = b == 1 ? (floorf(rs[j] * 63.0f) + 0.5f) / 63.0f : rs[j];
                float h = 0.2f / 63.0f;
                ltc_lobe_params l, dl, lp, lm;
                double op[7], om[7];
                CHECK(ltc_mapper_eval(&m[b], ths[i], rr, &l, &dl, NULL) == LTC_OK);
                ltc_mapper_eval(&m[b], ths[i], rr + h, &lp, NULL, NULL);
                ltc_mapper_eval(&m[b], ths[i], rr - h, &lm, NULL, NULL);
                ltc__mlp_forward_d(width, pd, ths[i], (double)rr + 1e-5, op, NULL, NULL);
                ltc__mlp_forward_d(width, pd, ths[i], (double)rr - 1e-5, om, NULL, NULL);
                for (k = 0; k < 7; k++) {
                    double fd = b == 0 ? (op[k] - om[k]) / 2e-5
                                       : ((double)lobe_field(&lp, k) - lobe_field(&lm, k)) / (2.0 * h);
                    double tol = b == 0 ? 1e-4 + 2e-3 * fabs(fd) : 2e-3 + 2e-2 * fabs(fd);
                    CHECK_MSG(fabs(lobe_field(&dl, k) - fd) <= tol, "%s theta %g r %g output %d: %g vs fd %g",
                              b ? "lut" : "mlp", (double)ths[i], (double)rr, k, (double)lobe_field(&dl, k), fd);
                }
            }
    free(pd);
}

#endif /* LTC_CORE_DOUBLE */

static void lobes_integrate(void)
{
    ltc_mapper m[2];
    const float ths[] = {0.0f, 0.7f, 1.3f}, rs[] = {0.1f, 0.4f, 1.0f};
    int b, i, j;
    ltc_mapper_init_mlp(&m[0], NULL, NULL);
    ltc_mapper_init_lut(&m[1], NULL);
    for (b = 0; b < 2; b++)
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++) {
                ltc_lobe_params l;
                ltc_lobe lobe;
                double sum = 0.0;
                int a, c, na = 1000, nc = 256;
                ltc_mapper_eval(&m[b], ths[i], rs[j], &l, NULL, NULL);
                CHECK(ltc_lobe_from_params(&lobe, l.theta_t, l.amplitude, l.m11, l.m22, l.m31, NULL) == LTC_OK);
                /* D integrates to 1 by construction only if the change of variables is right: integrate in the
                 * cosine space through w = M w0 — independent check: integrate over the sphere in coordinates
                 * around the axis with t = pi u^2 grading */
                {
                    double ax[3] = {lobe.m[2], lobe.m[5], lobe.m[8]}, n = sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
                    double X[3], Y[3];
                    ax[0] /= n; ax[1] /= n; ax[2] /= n;
                    Y[0] = 0.0; Y[1] = 1.0; Y[2] = 0.0;
                    X[0] = Y[1] * ax[2] - Y[2] * ax[1];
                    X[1] = Y[2] * ax[0] - Y[0] * ax[2];
                    X[2] = Y[0] * ax[1] - Y[1] * ax[0];
                    for (a = 0; a < na; a++) {
                        double u = (a + 0.5) / na, t = PI_D * u * u, dt = 2.0 * PI_D * u / na;
                        for (c = 0; c < nc; c++) {
                            double p = 2.0 * PI_D * (c + 0.5) / nc, w[3];
                            int q;
                            for (q = 0; q < 3; q++)
                                w[q] = cos(t) * ax[q] + sin(t) * (cos(p) * X[q] + sin(p) * Y[q]);
                            sum += ltc_lobe_eval(&lobe, (float)w[0], (float)w[1], (float)w[2]) * sin(t) * dt *
                                   (2.0 * PI_D / nc);
                        }
                    }
                }
                CHECK_MSG(fabs(sum - l.amplitude) <= 2e-3 * l.amplitude, "%s theta %g r %g: %g vs amplitude %g",
                          b ? "lut" : "mlp", (double)ths[i], (double)rs[j], sum, (double)l.amplitude);
            }
}

/* batch evaluation on every supported back end against the scalar call */
static void simd_batch(void)
{
    enum { N = 203 };
    float th[N], r[N], o[7][N], d[7][N], o2[7][N], d2[7][N];
    ltc_mapper m[2];
    ltc_test_rng g = {21};
    int have_avx2 = 0;
    int b, be, i, k;
    for (i = 0; i < N; i++) {
        th[i] = (float)(1.6 * ltc_test_uniform(&g));
        r[i] = (float)(1.05 * ltc_test_uniform(&g));
    }
    ltc_mapper_init_mlp(&m[0], NULL, NULL);
    ltc_mapper_init_lut(&m[1], NULL);
    for (b = 0; b < 2; b++)
        for (be = 0; be < LTC_SIMD_BACKEND_COUNT; be++) {
            ltc_lobe_params_soa so, sd;
            if (!ltc_simd_supported((ltc_simd_backend)be))
                continue;
            CHECK(ltc_mapper_set_backend(&m[b], (ltc_simd_backend)be, NULL) == LTC_OK);
            so.theta_t = o[0]; so.amplitude = o[1]; so.m11 = o[2]; so.m22 = o[3]; so.m31 = o[4];
            so.fresnel_a = o[5]; so.fresnel_b = o[6];
            sd.theta_t = d[0]; sd.amplitude = d[1]; sd.m11 = d[2]; sd.m22 = d[3]; sd.m31 = d[4];
            sd.fresnel_a = d[5]; sd.fresnel_b = d[6];
            CHECK(ltc_mapper_eval_batch(&m[b], N, th, r, &so, &sd, NULL) == LTC_OK);
            if (be == LTC_SIMD_SCALAR) /* the first back end of each mapper */
                have_avx2 = 0;
            if (be == LTC_SIMD_AVX2) {
                memcpy(o2, o, sizeof o), memcpy(d2, d, sizeof d);
                have_avx2 = 1;
            }
            if (be == LTC_SIMD_AVX512 && have_avx2) {
                /* AVX-512 runs AVX2's operations (FMA included) on twice the lanes: the same bits */
                unsigned bad = 0;
                for (k = 0; k < 7; k++)
                    for (i = 0; i < N; i++)
                        bad += memcmp(&o[k][i], &o2[k][i], sizeof(float)) != 0 ||
                               memcmp(&d[k][i], &d2[k][i], sizeof(float)) != 0;
                printf("%s batch avx512 vs avx2, %d states x 7 outputs + derivatives: %u not bit-identical\n",
                       b ? "lut" : "mlp", N, bad);
                CHECK(bad == 0);
            }
            printf("%s batch on %s\n", b ? "lut" : "mlp", ltc_simd_name((ltc_simd_backend)be));
            for (i = 0; i < N; i++) {
                ltc_lobe_params l, dl;
                ltc_mapper_eval(&m[b], th[i], r[i], &l, &dl, NULL);
                for (k = 0; k < 7; k++) {
                    if (be == LTC_SIMD_SCALAR) /* the batch kernel's scalar instance gives the scalar call's bits */
                        CHECK_MSG(o[k][i] == lobe_field(&l, k) && d[k][i] == lobe_field(&dl, k),
                                  "%s scalar batch item %d output %d: %.9g vs %.9g, d %.9g vs %.9g", b ? "lut" : "mlp",
                                  i, k, (double)o[k][i], (double)lobe_field(&l, k), (double)d[k][i],
                                  (double)lobe_field(&dl, k));
                    CHECK_MSG(fabsf(o[k][i] - lobe_field(&l, k)) <= 1e-5f + 1e-4f * fabsf(lobe_field(&l, k)),
                              "%s backend %d item %d output %d", b ? "lut" : "mlp", be, i, k);
                    CHECK_MSG(fabsf(d[k][i] - lobe_field(&dl, k)) <= 1e-4f + 1e-3f * fabsf(lobe_field(&dl, k)),
                              "%s backend %d item %d derivative %d", b ? "lut" : "mlp", be, i, k);
                }
            }
        }
    {   /* non-finite input is refused with the index */
        ltc_lobe_params_soa so;
        ltc_error err;
        float bad = th[5];
        so.theta_t = o[0]; so.amplitude = o[1]; so.m11 = o[2]; so.m22 = o[3]; so.m31 = o[4];
        so.fresnel_a = o[5]; so.fresnel_b = o[6];
        th[5] = (float)NAN;
        CHECK(ltc_mapper_eval_batch(&m[0], N, th, r, &so, NULL, &err) == LTC_ERR_NOT_FINITE);
        CHECK(strstr(err.message, "5") != NULL);
        th[5] = bad;
    }
}

/* the MLP's normal-incidence symmetry (include/ltcir/mapper.h): at theta = 0 every back end gives
 * theta_t = 0, m31 = 0 and m11 = m22 exactly, with matching roughness derivatives */
static void mlp_symmetry(void)
{
    enum { N = 21 };
    float th[N], r[N], o[7][N], d[7][N];
    ltc_mapper m;
    int be, i;
    for (i = 0; i < N; i++) {
        th[i] = 0.0f;
        r[i] = (float)i / (N - 1);
    }
    ltc_mapper_init_mlp(&m, NULL, NULL);
    for (i = 0; i < N; i++) {
        ltc_lobe_params l, dl;
        ltc_mapper_eval(&m, 0.0f, r[i], &l, &dl, NULL);
        CHECK_MSG(l.theta_t == 0.0f && l.m31 == 0.0f && l.m11 == l.m22, "scalar, roughness %g", (double)r[i]);
        CHECK_MSG(dl.theta_t == 0.0f && dl.m31 == 0.0f && dl.m11 == dl.m22, "scalar d/dr, roughness %g", (double)r[i]);
    }
    for (be = 0; be < LTC_SIMD_BACKEND_COUNT; be++) {
        ltc_lobe_params_soa so, sd;
        if (!ltc_simd_supported((ltc_simd_backend)be))
            continue;
        CHECK(ltc_mapper_set_backend(&m, (ltc_simd_backend)be, NULL) == LTC_OK);
        so.theta_t = o[0]; so.amplitude = o[1]; so.m11 = o[2]; so.m22 = o[3]; so.m31 = o[4];
        so.fresnel_a = o[5]; so.fresnel_b = o[6];
        sd.theta_t = d[0]; sd.amplitude = d[1]; sd.m11 = d[2]; sd.m22 = d[3]; sd.m31 = d[4];
        sd.fresnel_a = d[5]; sd.fresnel_b = d[6];
        CHECK(ltc_mapper_eval_batch(&m, N, th, r, &so, &sd, NULL) == LTC_OK);
        for (i = 0; i < N; i++) {
            CHECK_MSG(o[0][i] == 0.0f && o[4][i] == 0.0f && o[2][i] == o[3][i], "backend %d item %d", be, i);
            CHECK_MSG(d[0][i] == 0.0f && d[4][i] == 0.0f && d[2][i] == d[3][i], "backend %d item %d d/dr", be, i);
        }
    }
    /* away from normal incidence the lobe is anisotropic: the constraint is not a constant output */
    {
        ltc_lobe_params l;
        ltc_mapper_eval(&m, 1.0f, 0.5f, &l, NULL, NULL);
        CHECK(l.m22 < 0.95f * l.m11 && l.m31 != 0.0f && fabsf(l.theta_t - 1.0f) > 1e-3f);
    }
}

#if defined(LTC_CORE_DOUBLE)
/* entry (i, j) of ltc__metric_gn's upper-triangle storage */
static double gn_entry(const double *G, int i, int j)
{
    int a = i < j ? i : j, b = i < j ? j : i;
    return G[a * 5 - a * (a - 1) / 2 + (b - a)];
}

/* the Gauss-Newton curvature of the lobe metric: its e is the metric's e; the amplitude entry is exact
 * (e^2 is quadratic in the amplitude); G is positive semi-definite; near an optimum with a small residual
 * d^T G d matches the second difference of e^2 along d */
static void metric_gn(void)
{
    unsigned char *mem = case_mem;
    ltc_arena a;
    ltc__metric mt;
    ltc__lobe_d p, q;
    double G[15], e, h;
    ltc_test_rng rng = {31};
    int k, d;
    ltc_arena_init(&a, mem, sizeof case_mem);
    CHECK(ltc__metric_init(&mt, &a, 0.5, 0.3, 1024, 77u) == LTC_OK);
    p.theta_t = 0.5;
    p.amp = 1.0;
    p.m11 = p.m22 = 0.09;
    p.m31 = 0.0;
    ltc__fit_state(&mt, &p, 400);
    e = ltc__metric_eval(&mt, &p, 1, &p.amp);
    printf("fitted lobe error %.4f %%\n", 100.0 * e);
    CHECK_NEAR(ltc__metric_gn(&mt, &p, G), e, 1e-12, 1e-9);
    h = 1e-3 * p.amp;
    {
        double ep, em, e0 = ltc__metric_eval(&mt, &p, 0, NULL);
        q = p;
        q.amp += h;
        ep = ltc__metric_eval(&mt, &q, 0, NULL);
        q.amp -= 2.0 * h;
        em = ltc__metric_eval(&mt, &q, 0, NULL);
        CHECK_NEAR((ep * ep - 2.0 * e0 * e0 + em * em) / (2.0 * h * h), G[5], 1e-9, 1e-6);
    }
    for (k = 0; k < 40; k++) {
        double v[5], Gv = 0.0, fd, ep = 0.0, em = 0.0, len = 0.0;
        int i, j;
        for (i = 0; i < 5; i++) {
            v[i] = ltc_test_uniform(&rng) - 0.5;
            len += v[i] * v[i];
        }
        for (i = 0; i < 5; i++)
            for (j = 0; j < 5; j++)
                Gv += v[i] * v[j] * gn_entry(G, i, j);
        CHECK(Gv >= -1e-12 * len);
        if (k >= 8)
            continue;
        /* steps small against the lobe: 1e-3 of its width in each parameter */
        for (d = -1; d <= 1; d += 2) {
            double s = 1e-3 * d;
            q = p;
            q.theta_t += s * v[0] * p.m11;
            q.amp += s * v[1] * p.amp;
            q.m11 += s * v[2] * p.m11;
            q.m22 += s * v[3] * p.m22;
            q.m31 += s * v[4] * p.m11;
            if (d < 0)
                em = ltc__metric_eval(&mt, &q, 0, NULL);
            else
                ep = ltc__metric_eval(&mt, &q, 0, NULL);
        }
        {
            double w[5], Gw = 0.0, e0 = ltc__metric_eval(&mt, &p, 0, NULL);
            w[0] = v[0] * p.m11;
            w[1] = v[1] * p.amp;
            w[2] = v[2] * p.m11;
            w[3] = v[3] * p.m22;
            w[4] = v[4] * p.m11;
            for (i = 0; i < 5; i++)
                for (j = 0; j < 5; j++)
                    Gw += w[i] * w[j] * gn_entry(G, i, j);
            fd = (ep * ep - 2.0 * e0 * e0 + em * em) / (2.0 * 1e-6);
            printf("direction %d: GN %.6e second difference %.6e\n", k, Gw, fd);
            CHECK_NEAR(fd, Gw, 1e-9, 0.2);
        }
    }
}

#endif /* LTC_CORE_DOUBLE */

static void weights_file(void)
{
    ltc_mlp def, back;
    size_t n, wr, k, i;
    unsigned char *buf, *mem;
    ltc_arena a;
    ltc_error err;
    ltc_mlp_default(&def);
    n = ltc_mlp_file_bytes(&def);
    buf = (unsigned char *)malloc(n);
    mem = (unsigned char *)malloc(ltc_mlp_read_bytes(n) + 64);
    CHECK(ltc_mlp_write(&def, buf, n - 1, &wr, &err) == LTC_ERR_NOMEM);
    CHECK(ltc_mlp_write(&def, buf, n, &wr, &err) == LTC_OK && wr == n);
    ltc_arena_init(&a, mem, ltc_mlp_read_bytes(n) + 64);
    CHECK(ltc_mlp_read(&back, buf, n, &a, &err) == LTC_OK);
    for (k = 0; k < 5; k++) {
        CHECK_EQ_INT(back.width[k + 1], def.width[k + 1]);
        for (i = 0; i < (size_t)def.width[k] * def.width[k + 1]; i++)
            CHECK(back.w[k][i] == def.w[k][i]);
        for (i = 0; i < def.width[k + 1]; i++)
            CHECK(back.b[k][i] == def.b[k][i]);
    }
    ltc_arena_reset(&a);
    CHECK(ltc_mlp_read(&back, buf, n - 1, &a, &err) == LTC_ERR_FORMAT);
    buf[100] ^= 0x10;
    CHECK(ltc_mlp_read(&back, buf, n, &a, &err) == LTC_ERR_CHECKSUM);
    buf[100] ^= 0x10;
    buf[8] = 1; /* version 1 had other output activations: refused */
    CHECK(ltc_mlp_read(&back, buf, n, &a, &err) == LTC_ERR_VERSION);
    buf[8] = (unsigned char)LTC_MLP_FILE_VERSION;
    buf[0] = 'X';
    CHECK(ltc_mlp_read(&back, buf, n, &a, &err) == LTC_ERR_FORMAT);
    buf[0] = 'L';
    buf[20] = 200; /* hidden width 200 > 64 */
    CHECK(ltc_mlp_read(&back, buf, n, &a, &err) == LTC_ERR_FORMAT);
    buf[20] = (unsigned char)def.width[1];
    {   /* a too-small arena */
        ltc_arena small;
        ltc_arena_init(&small, mem, 256);
        CHECK(ltc_mlp_read(&back, buf, n, &small, &err) == LTC_ERR_NOMEM);
    }
    {   /* one width check behind the mapper, the writer and the reader */
        ltc_mlp bad = def;
        ltc_mapper m;
        CHECK(ltc_mlp_widths_valid(def.width));
        bad.width[2] = LTC_MLP_MAX_WIDTH + 1;
        CHECK(!ltc_mlp_widths_valid(bad.width));
        CHECK(ltc_mapper_init_mlp(&m, &bad, &err) == LTC_ERR_INVALID_ARG);
        CHECK(strstr(err.message, "hidden width 2 is 65") != NULL);
        CHECK(ltc_mlp_write(&bad, buf, n, &wr, &err) == LTC_ERR_FORMAT);
        bad.width[2] = 0;
        CHECK(!ltc_mlp_widths_valid(bad.width));
        bad.width[2] = def.width[2];
        bad.width[0] = 3;
        CHECK(!ltc_mlp_widths_valid(bad.width));
        CHECK(ltc_mapper_init_mlp(&m, &bad, &err) == LTC_ERR_INVALID_ARG);
    }
    free(buf);
    free(mem);
}

static void put32(unsigned char *p, unsigned long v)
{
    p[0] = (unsigned char)(v & 0xFF);
    p[1] = (unsigned char)((v >> 8) & 0xFF);
    p[2] = (unsigned char)((v >> 16) & 0xFF);
    p[3] = (unsigned char)((v >> 24) & 0xFF);
}

/* a weights file built byte by byte (little-endian, IEEE bit patterns written as integers): the reader
 * decodes it to the right values whatever the host's byte order; CRC-32 matches zlib's check value */
static void weights_decoding(void)
{
    unsigned width[6] = {2, 1, 1, 1, 1, 7};
    /* bit patterns: 1.0, -2.5, 0.15625, -0.0, smallest subnormal, largest finite, 3.0 ... */
    static const unsigned long bits[] = {0x3F800000ul, 0xC0200000ul, 0x3E200000ul, 0x80000000ul, 0x00000001ul,
                                         0x7F7FFFFFul, 0x40400000ul};
    const double vals[] = {1.0, -2.5, 0.15625, -0.0, 1.4012984643248171e-45, 3.4028234663852886e38, 3.0};
    unsigned char buf[44 + 4 * 64 + 4], mem[4096];
    size_t np = 0, i, off;
    ltc_mlp m;
    ltc_arena a;
    ltc_error err;
    int k;
    CHECK(ltc_crc32("123456789", 9) == 0xCBF43926u);
    for (k = 0; k < 5; k++)
        np += (size_t)width[k] * width[k + 1] + width[k + 1];
    memcpy(buf, "LTCMLPW1", 8);
    put32(buf + 8, LTC_MLP_FILE_VERSION);
    put32(buf + 12, 5);
    for (k = 0; k < 6; k++)
        put32(buf + 16 + 4 * k, width[k]);
    put32(buf + 40, (unsigned long)np);
    for (i = 0; i < np; i++)
        put32(buf + 44 + 4 * i, bits[i % 7]);
    off = 44 + 4 * np;
    put32(buf + off, ltc_crc32(buf, off));
    ltc_arena_init(&a, mem, sizeof mem);
    CHECK(ltc_mlp_read(&m, buf, off + 4, &a, &err) == LTC_OK);
    i = 0;
    for (k = 0; k < 5; k++) {
        size_t j;
        for (j = 0; j < (size_t)width[k] * width[k + 1]; j++, i++)
            CHECK((double)m.w[k][j] == vals[i % 7]);
        for (j = 0; j < width[k + 1]; j++, i++)
            CHECK((double)m.b[k][j] == vals[i % 7]);
    }
    CHECK(signbit(m.w[1][0]) != 0); /* parameter 3 (-0.0) keeps its sign */
    /* written back, the same bytes */
    {
        unsigned char out[sizeof buf];
        size_t wr;
        CHECK(ltc_mlp_write(&m, out, sizeof out, &wr, &err) == LTC_OK);
        CHECK(wr == off + 4 && memcmp(out, buf, wr) == 0);
    }
    /* an infinity in the file is refused */
    put32(buf + 44, 0x7F800000ul);
    put32(buf + off, ltc_crc32(buf, off));
    ltc_arena_reset(&a);
    CHECK(ltc_mlp_read(&m, buf, off + 4, &a, &err) == LTC_ERR_NOT_FINITE);
}

#if defined(LTC_CORE_DOUBLE)
/* a small trainer: regression and lobe loss both go down by stated factors */
static ltc__trainer *small_trainer(ltc__train_cfg *cfg, void **mem, const ltc_port *port)
{
    ltc__trainer *t = NULL;
    ltc_arena a;
    size_t n;
    ltc__train_cfg_default(cfg);
    cfg->hidden = 12;
    cfg->rows = 6;
    cfg->cols = 6;
    cfg->fit_samples = 256;
    cfg->fit_evals = 120;
    cfg->lobe_samples = 64;
    n = ltc__train_bytes(cfg, 3);
    *mem = malloc(n + 64);
    ltc_arena_init(&a, *mem, n + 64);
    CHECK(ltc__train_init(&t, cfg, 3, &a) == LTC_OK);
    CHECK(ltc__train_fit_rows(t, port, 0, cfg->rows) == LTC_OK);
    CHECK(ltc__train_prepare(t, port) == LTC_OK);
    return t;
}

static void training_short(void)
{
    ltc__train_cfg cfg;
    ltc_port port;
    void *mem;
    ltc__trainer *t;
    double l0, l1, e0, e1, lim;
    int e;
    ltc_port_serial(&port);
    /* distillation (phase 0) from the initial network, then the lobe loss of the distilled network against
     * the training grid's own per-state limit */
    t = small_trainer(&cfg, &mem, &port);
    lim = ltc__train_fit_error(t);
    l0 = ltc__train_loss(t, &port, 0);
    for (e = 0; e < 1200; e++) /* 300 passes over the states in the default 4 mini-batches */
        ltc__train_step(t, &port, 0, 1e-2);
    l1 = ltc__train_loss(t, &port, 0);
    e1 = ltc__train_loss(t, &port, 1);
    printf("distillation loss %g -> %g (1200 steps); lobe loss %g, per-state limit %g\n", l0, l1, e1, lim);
    CHECK(l1 < l0 / 20.0);
    CHECK(e1 < 2.0 * lim); /* measured 1.5 x; the initial network is at 47 x */
    free(mem);
    /* the lobe loss (phase 1) alone, from the initial network */
    t = small_trainer(&cfg, &mem, &port);
    e0 = ltc__train_loss(t, &port, 1);
    for (e = 0; e < 150; e++)
        ltc__train_step(t, &port, 1, 2e-3);
    e1 = ltc__train_loss(t, &port, 1);
    printf("lobe loss from scratch %g -> %g (150 steps)\n", e0, e1);
    CHECK(e1 < e0 / 1.5);
    free(mem);
}

/* a port that runs tasks in reverse order and claims 3 workers: the trainer's result must not change */
static unsigned rev_workers(void *u) { (void)u; return 3; }
static ltc_status rev_for(void *u, size_t n, ltc_task_fn fn, void *arg)
{
    size_t i;
    (void)u;
    for (i = n; i-- > 0;)
        fn(arg, i, (unsigned)(i % 3));
    return LTC_OK;
}

static void train_determinism(void)
{
    ltc__train_cfg cfg;
    ltc_port ser, rev;
    void *m1, *m2;
    ltc__trainer *a, *b;
    int e;
    size_t i, np;
    ltc_port_serial(&ser);
    rev.version = LTC_PORT_VERSION;
    rev.user = NULL;
    rev.worker_count = rev_workers;
    rev.parallel_for = rev_for;
    a = small_trainer(&cfg, &m1, &ser);
    b = small_trainer(&cfg, &m2, &rev);
    for (e = 0; e < 20; e++) {
        ltc__train_step(a, &ser, e < 10 ? 0 : 1, 1e-3);
        ltc__train_step(b, &rev, e < 10 ? 0 : 1, 1e-3);
    }
    np = ltc__train_param_count(a);
    for (i = 0; i < np; i++)
        if (ltc__train_params(a)[i] != ltc__train_params(b)[i])
            break;
    CHECK_MSG(i == np, "parameter %zu differs", i);
    free(m1);
    free(m2);
}

/* the shipped weights and table against the numbers docs/mapper.md records for the reduced guard setting
 * (lines "guard <mlp|lut> <roughness> <mean error %>"): each within 10 % */
static void regression_guard(void)
{
    static const double rs[8] = {0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.7, 1.0};
    FILE *f = fopen(LTC_TEST_DOCS, "r");
    char line[512];
    int found = 0;
    ltc_mapper m[2];
    unsigned char *mem = case_mem;
    CHECK_MSG(f != NULL, "cannot open %s", LTC_TEST_DOCS);
    if (!f)
        return;
    ltc_mapper_init_mlp(&m[0], NULL, NULL);
    ltc_mapper_init_lut(&m[1], NULL);
    while (fgets(line, sizeof line, f)) {
        char kind[8];
        double r, rec, e = 0.0;
        int b, ri, k;
        if (sscanf(line, "guard %7s %lf %lf", kind, &r, &rec) != 3)
            continue;
        b = !strcmp(kind, "lut");
        for (ri = 0; ri < 8 && fabs(rs[ri] - r) > 1e-9; ri++)
            ;
        CHECK(ri < 8);
        if (ri == 8)
            continue;
        for (k = 0; k < 32; k++) {
            /* the guard setting: 2048 samples (1024 per half), the report's angles and seeds */
            ltc__metric mt;
            ltc_arena a;
            ltc_lobe_params l;
            ltc__lobe_d p;
            double th = 89.0 * k / 31.0 * PI_D / 180.0;
            ltc_arena_init(&a, mem, sizeof case_mem);
            CHECK(ltc__metric_init(&mt, &a, th, r, 1024, 5000u + 100u * (unsigned)ri + (unsigned)k) == LTC_OK);
            ltc_mapper_eval(&m[b], (float)th, (float)r, &l, NULL, NULL);
            p.theta_t = l.theta_t;
            p.amp = l.amplitude;
            p.m11 = l.m11;
            p.m22 = l.m22;
            p.m31 = l.m31;
            e += 100.0 * ltc__metric_eval(&mt, &p, 0, NULL) / 32.0;
        }
        printf("guard %s %.2f %.3f (recorded %.3f)\n", kind, r, e, rec);
        CHECK_MSG(fabs(e - rec) <= 0.1 * rec, "%s at roughness %g: %.3f %% vs recorded %.3f %%", kind, r, e, rec);
        found++;
    }
    fclose(f);
    CHECK_EQ_INT(found, 16);
}

LTC_TEST_MAIN({"ggx_normalisation", ggx_normalisation}, {"ggx_reciprocity", ggx_reciprocity},
              {"ggx_albedo", ggx_albedo}, {"ggx_float_double", ggx_float_double}, {"ggx_sampling", ggx_sampling},
              {"lobe_pdf_fused", lobe_pdf_fused}, {"lobe_grad", lobe_grad}, {"mlp_backward", mlp_backward}, {"mapper_derivatives", mapper_derivatives},
              {"lobes_integrate", lobes_integrate}, {"simd_batch", simd_batch}, {"mlp_symmetry", mlp_symmetry},
              {"metric_gn", metric_gn}, {"metric_variants", metric_variants}, {"weights_file", weights_file},
              {"weights_decoding", weights_decoding}, {"training_short", training_short},
              {"train_determinism", train_determinism}, {"regression_guard", regression_guard})
#else
LTC_TEST_MAIN({"lobes_integrate", lobes_integrate}, {"simd_batch", simd_batch}, {"mlp_symmetry", mlp_symmetry},
              {"weights_file", weights_file}, {"weights_decoding", weights_decoding})
#endif
