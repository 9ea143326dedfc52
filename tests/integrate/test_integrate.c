/* tests/integrate/test_integrate.c -- accuracy of the integration kernels against double-precision
 * quadrature (core/ref/integrate_ref.c), identities, SIMD agreement, bad input. */
#include "ltcir/integrate.h"
#include "ref/integrate_ref.h"
#include "simd/kernels.h"
#include "ltc_test.h"

#define PI_D 3.14159265358979323846

/* Bare-metal targets emulate double precision in software: fewer random cases there. */
#ifdef LTC_TEST_SMALL
#define NREP(n) ((n) / 8 + 1)
#else
#define NREP(n) (n)
#endif

/* The scalar back end of simd_math.h, for the accuracy of its functions. */
#define LTC_SIMD_IMPL_SCALAR 1
#include "simd/simd.h"
#include "simd/simd_math.h"

static double urand(ltc_test_rng *r, double lo, double hi)
{
    return lo + (hi - lo) * ltc_test_uniform(r);
}

static void rand_dir(ltc_test_rng *r, double d[3])
{
    double z = urand(r, -1, 1), p = urand(r, 0, 2 * PI_D), s = sqrt(1 - z * z);
    d[0] = s * cos(p), d[1] = s * sin(p), d[2] = z;
}

static void norm_d(double a[3])
{
    double l = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    a[0] /= l, a[1] /= l, a[2] /= l;
}

static double det_d(double v[3][3])
{
    return v[0][0] * (v[1][1] * v[2][2] - v[1][2] * v[2][1]) - v[0][1] * (v[1][0] * v[2][2] - v[1][2] * v[2][0]) +
           v[0][2] * (v[1][0] * v[2][1] - v[1][1] * v[2][0]);
}

enum { C_ANY, C_ABOVE, C_BELOW, C_STRADDLE, C_TINY, C_LARGE, C_DEGEN, C_POLE, C_COUNT };
static const char *const class_names[C_COUNT] = {"any", "above", "below", "straddle", "tiny", "large",
                                                  "near-degenerate", "pole"};

/* A random triangle of a class, counter-clockwise seen from outside, as float vertices (and their exact
 * double values, which the references use). */
static void rand_tri(ltc_test_rng *r, int cls, float fv[3][3], double dv[3][3])
{
    double c[3], size;
    int k, j, tries;
    for (tries = 0; tries < 1000; tries++) {
        rand_dir(r, c);
        size = cls == C_TINY ? 1.2e-3 : cls == C_LARGE ? urand(r, 0.9, 1.4) : pow(10.0, urand(r, -2.5, 0.0));
        if (cls == C_ABOVE)
            c[2] = fabs(c[2]) + 0.1;
        if (cls == C_BELOW)
            c[2] = -fabs(c[2]) - 0.1;
        if (cls == C_STRADDLE)
            c[2] = urand(r, -0.3, 0.3) * size;
        norm_d(c);
        for (k = 0; k < 3; k++) {
            double a = 2 * PI_D * k / 3 + urand(r, -0.5, 0.5), t1[3], t2[3], ref[3] = {1, 0, 0};
            if (fabs(c[0]) > 0.9)
                ref[0] = 0, ref[1] = 1;
            /* tangent frame at c */
            t1[0] = c[1] * ref[2] - c[2] * ref[1], t1[1] = c[2] * ref[0] - c[0] * ref[2],
            t1[2] = c[0] * ref[1] - c[1] * ref[0];
            norm_d(t1);
            t2[0] = c[1] * t1[2] - c[2] * t1[1], t2[1] = c[2] * t1[0] - c[0] * t1[2],
            t2[2] = c[0] * t1[1] - c[1] * t1[0];
            for (j = 0; j < 3; j++)
                dv[k][j] = c[j] + size * (cos(a) * t1[j] + sin(a) * t2[j]);
        }
        if (cls == C_DEGEN) /* the third vertex almost on the arc between the first two */
            for (j = 0; j < 3; j++)
                dv[2][j] = 0.5 * (dv[0][j] + dv[1][j]) + 1e-4 * size * (dv[2][j] - c[j]);
        if (cls == C_POLE) {
            int k0 = (int)(ltc_test_next(r) % 3);
            dv[k0][0] = 0, dv[k0][1] = 0, dv[k0][2] = (ltc_test_next(r) & 1) ? 1.0 : -1.0;
        }
        for (k = 0; k < 3; k++) {
            norm_d(dv[k]);
            for (j = 0; j < 3; j++)
                fv[k][j] = (float)dv[k][j];
            for (j = 0; j < 3; j++) /* the references integrate exactly the float triangle */
                dv[k][j] = (double)fv[k][j];
        }
        if (det_d(dv) < 0.0) {
            for (j = 0; j < 3; j++) {
                double t = dv[1][j];
                float tf = fv[1][j];
                dv[1][j] = dv[2][j], dv[2][j] = t;
                fv[1][j] = fv[2][j], fv[2][j] = tf;
            }
        }
        if (det_d(dv) > 0.0)
            return;
    }
}

/* |got - want| <= max(abs, rel |want|), counting and reporting the worst case */
typedef struct err_stat {
    double worst_rel, worst_abs;
    int fails, n;
} err_stat;

static void acc(err_stat *s, double got, double want, double tol_abs, double tol_rel, const char *what, int cls)
{
    double d = fabs(got - want);
    s->n++;
    if (fabs(want) > 1e-4 && d / fabs(want) > s->worst_rel) /* relative error where it means something */
        s->worst_rel = d / fabs(want);
    if (d > s->worst_abs)
        s->worst_abs = d;
    if (!(d <= tol_abs || d <= tol_rel * fabs(want))) { /* within tol_rel relative or tol_abs absolute */
        if (s->fails < 5)
            fprintf(stderr, "  %s (%s): got %.9g want %.12g\n", what, class_names[cls], got, want);
        s->fails++;
    }
}

/* ---- simd_math ---- */
static void t_simd_math(void)
{
    ltc_test_rng r = {11};
    double worst = 0.0, worst_acos = 0.0;
    int i;
    for (i = 0; i < NREP(2000000); i++) {
        float y, x, a;
        double e;
        if (i < NREP(1000000)) {
            y = (float)urand(&r, -2, 2), x = (float)urand(&r, -2, 2);
        } else { /* wide dynamic range and near the reduction boundaries */
            y = (float)(pow(10.0, urand(&r, -8, 8)) * ((i & 1) ? 1 : -1));
            x = (float)(y * (i & 2 ? 1.0 : -1.0) * (0.41421356 + urand(&r, -1e-3, 1e-3)) * pow(10.0, urand(&r, -3, 3) * (i % 5 == 0)));
        }
        a = ltc_v_atan2(y, x);
        e = fabs((double)a - atan2((double)y, (double)x)) / fabs(atan2((double)y, (double)x));
        if (e > worst)
            worst = e;
    }
    for (i = 0; i <= NREP(200000); i++) {
        float x = (float)(-1.0 + 2.0 * i / (double)NREP(200000));
        double e = fabs((double)ltc_v_acos(x) - acos((double)x));
        if (e > worst_acos)
            worst_acos = e;
    }
    printf("atan2 max relative error %.3g (%.2f ulp of 2^-24), acos max abs error %.3g\n", worst, worst / 5.96e-8,
           worst_acos);
    CHECK(worst < 2.4e-7);
    CHECK(worst_acos < 3e-7);
    CHECK(ltc_v_atan2(0.0f, 0.0f) == 0.0f);
    CHECK_NEAR(ltc_v_atan2(0.0f, -1.0f), PI_D, 1e-6, 0);
    CHECK_NEAR(ltc_v_atan2(-1.0f, 0.0f), -PI_D / 2, 1e-6, 0);
}

/* ---- primitives ---- */
static double f_one(const double u[3], void *ctx)
{
    (void)u, (void)ctx;
    return 1.0;
}

static void t_primitives(void)
{
    ltc_test_rng r = {3};
    err_stat so = {0, 0, 0, 0}, el = {0, 0, 0, 0};
    int i, cls;
    for (cls = 0; cls < C_COUNT; cls++)
        for (i = 0; i < NREP(300); i++) {
            float fv[3][3], n[3];
            double dv[3][3], omega, dd, cr[3], l;
            rand_tri(&r, cls, fv, dv);
            omega = ltc__ref_quad_tri(dv[0], dv[1], dv[2], f_one, NULL, 1e-13);
            acc(&so, ltc_sph_solid_angle(fv[0], fv[1], fv[2]), omega, 1e-7, 1e-5, "solid angle", cls);
            CHECK(ltc_sph_solid_angle_signed(fv[0], fv[2], fv[1]) <= 1e-7f);
            dd = dv[0][0] * dv[1][0] + dv[0][1] * dv[1][1] + dv[0][2] * dv[1][2];
            cr[0] = dv[0][1] * dv[1][2] - dv[0][2] * dv[1][1];
            cr[1] = dv[0][2] * dv[1][0] - dv[0][0] * dv[1][2];
            cr[2] = dv[0][0] * dv[1][1] - dv[0][1] * dv[1][0];
            l = atan2(sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]), dd);
            acc(&el, ltc_sph_edge_length(fv[0], fv[1]), l, 1e-7, 1e-6, "edge length", cls);
            if (ltc_sph_edge_normal(fv[0], fv[1], n)) {
                CHECK_NEAR(n[0] * n[0] + n[1] * n[1] + n[2] * n[2], 1.0, 1e-6, 0);
                CHECK_NEAR(n[0] * fv[0][0] + n[1] * fv[0][1] + n[2] * fv[0][2], 0.0, 1e-6, 0);
            }
        }
    printf("solid angle: worst rel %.3g; edge length: worst rel %.3g (%d cases)\n", so.worst_rel, el.worst_rel, so.n);
    CHECK(so.fails == 0 && el.fails == 0);
}

/* the 8 sign cases of a triangle, a quad's cases, and where the clipped vertices are */
static void t_clip(void)
{
    int mask;
    for (mask = 0; mask < 8; mask++) {
        float v[3][3], out[4][3];
        int k, n, up = 0, j;
        for (k = 0; k < 3; k++) {
            double a = 2 * PI_D * k / 3;
            v[k][0] = (float)cos(a), v[k][1] = (float)sin(a), v[k][2] = (mask >> k) & 1 ? 0.5f : -0.5f;
            up += (mask >> k) & 1;
        }
        n = ltc_sph_clip_triangle((const float(*)[3])v, out);
        CHECK_EQ_INT(n, up == 0 ? 0 : up == 3 ? 3 : up == 1 ? 3 : 4);
        for (j = 0; j < n; j++) {
            CHECK(out[j][2] >= 0.0f);
            CHECK_NEAR(out[j][0] * out[j][0] + out[j][1] * out[j][1] + out[j][2] * out[j][2], 1.0, 1e-6, 0);
        }
    }
    {
        /* planar convex quads (a tangent-plane square with one corner moved along an edge): one and three
         * corners below the horizon */
        float q[4][3] = {{0.518f, 0.5f, 0.593f}, {0.518f, -0.5f, 0.593f}, {0.682f, -0.5f, -0.393f}, {0.6082f, 0.5f, 0.0507f}};
        float q2[4][3] = {{0.518f, 0.5f, -0.593f}, {0.518f, -0.5f, -0.593f}, {0.682f, -0.5f, 0.393f}, {0.6082f, 0.5f, -0.0507f}};
        float out[5][3], t[3][3];
        int orient = 0;
        double e_ref;
        double dq[3][3];
        int k, j;
        CHECK_EQ_INT(ltc_sph_clip_quad((const float(*)[3])q, out), 5);
        CHECK_EQ_INT(ltc_sph_clip_quad((const float(*)[3])q2, out), 3);
        /* the quad's clipped cosine is the sum over its two triangles */
        e_ref = 0.0;
        for (k = 0; k < 2; k++) {
            int idx[3] = {0, k + 1, k + 2};
            for (j = 0; j < 3; j++) {
                int c;
                for (c = 0; c < 3; c++)
                    t[j][c] = q[idx[j]][c], dq[j][c] = q[idx[j]][c];
            }
            e_ref += ltc__ref_clipped_cosine((const double(*)[3])dq);
            if (k == 0)
                orient = ltc__ref_orientation((const double(*)[3])dq);
        }
        CHECK(e_ref > 0.01);
        CHECK_NEAR(ltc_clipped_cosine_quad((const float(*)[3])q, 0), orient > 0 ? e_ref : 0.0, 1e-7, 1e-5);
        CHECK_NEAR(ltc_clipped_cosine_quad((const float(*)[3])q, LTC_INT_TWO_SIDED), e_ref, 1e-7, 1e-5);
        (void)t;
    }
}

/* ---- clipped cosine, tau11, LTC constant against quadrature ---- */
static void t_clipped_cosine(void)
{
    ltc_test_rng r = {5};
    ltc_lobe id;
    int cls, i;
    ltc_lobe_identity(&id);
    for (cls = 0; cls < C_COUNT; cls++) {
        err_stat s1 = {0, 0, 0, 0}, s2 = {0, 0, 0, 0};
        for (i = 0; i < NREP(400); i++) {
            float fv[3][3], fw[3][3];
            double dv[3][3], ref;
            int k, j;
            rand_tri(&r, cls, fv, dv);
            ref = ltc__ref_clipped_cosine((const double(*)[3])dv);
            acc(&s1, ltc_clipped_cosine_tri((const float(*)[3])fv, 0), ref, 1e-7, 1e-5, "E per-item", cls);
            acc(&s2, ltc_integrate_const(&id, (const float(*)[3])fv, 0), ref, 1e-7, 1e-5, "E kernel", cls);
            /* reversed: one-sided 0, two-sided the same; scaled vertices: the same */
            for (k = 0; k < 3; k++)
                for (j = 0; j < 3; j++)
                    fw[k][j] = fv[2 - k][j] * (k == 1 ? 3.5f : 1.0f);
            CHECK(ltc_clipped_cosine_tri((const float(*)[3])fw, 0) == 0.0f || ref < 1e-7);
            CHECK(ltc_integrate_const(&id, (const float(*)[3])fw, 0) == 0.0f || ref < 1e-7);
            acc(&s2, ltc_integrate_const(&id, (const float(*)[3])fw, LTC_INT_TWO_SIDED), ref, 1e-7, 1e-5,
                "E kernel two-sided", cls);
        }
        printf("clipped cosine %-15s per-item worst rel %.3g abs %.3g | kernel worst rel %.3g abs %.3g\n",
               class_names[cls], s1.worst_rel, s1.worst_abs, s2.worst_rel, s2.worst_abs);
        CHECK(s1.fails == 0 && s2.fails == 0);
    }
}

static void t_tau11(void)
{
    ltc_test_rng r = {6};
    int cls, i;
    for (cls = 0; cls < C_COUNT; cls++) {
        err_stat s = {0, 0, 0, 0};
        for (i = 0; i < NREP(300); i++) {
            float fv[3][3], fw[3], fu[3];
            double dv[3][3], w[3], u[3], ref;
            int k;
            rand_tri(&r, cls, fv, dv);
            rand_dir(&r, w);
            rand_dir(&r, u);
            for (k = 0; k < 3; k++)
                fw[k] = (float)w[k], fu[k] = (float)u[k], w[k] = fw[k], u[k] = fu[k];
            ref = ltc__ref_tau11((const double(*)[3])dv, w, u);
            acc(&s, ltc_tau11((const float(*)[3])fv, 3, fw, fu), ref, 1e-7, 1e-5, "tau11", cls);
            /* symmetric in (w, u); tau1 against (w.u) = w.z u.z ... */
            CHECK_NEAR(ltc_tau11((const float(*)[3])fv, 3, fu, fw), ref, 1e-7, 1e-5);
        }
        printf("tau11 %-15s worst rel %.3g abs %.3g\n", class_names[cls], s.worst_rel, s.worst_abs);
        CHECK(s.fails == 0);
    }
}

/* random lobes spanning the mapper's range: roughness 0.05..1 (alpha = r^2), incidence 0..85 deg */
static void rand_lobe(ltc_test_rng *r, ltc_lobe *l)
{
    double rough = urand(r, 0.05, 1.0), a = rough * rough, th = urand(r, 0.0, 1.48);
    float m11 = (float)(a * urand(r, 0.8, 1.2)), m22 = (float)(a * urand(r, 0.8, 1.2));
    float m31 = (float)(urand(r, -0.3, 0.3) * a);
    (void)ltc_lobe_from_params(l, (float)(th * urand(r, 0.8, 1.05)), (float)urand(r, 0.2, 1.0), m11, m22, m31, NULL);
}

static void t_ltc_const(void)
{
    ltc_test_rng r = {8};
    int cls, i;
    for (cls = 0; cls < C_COUNT; cls++) {
        err_stat s = {0, 0, 0, 0};
        for (i = 0; i < NREP(250); i++) {
            float fv[3][3];
            double dv[3][3], ref;
            ltc_lobe l;
            ltc__ref_lobe rl;
            rand_tri(&r, cls, fv, dv);
            rand_lobe(&r, &l);
            ltc__ref_lobe_of(&rl, &l);
            ref = ltc__ref_ltc(&rl, (const double(*)[3])dv, 1.0, NULL, NULL);
            acc(&s, ltc_integrate_const(&l, (const float(*)[3])fv, 0), ref, 1e-7, 1e-5, "ltc const", cls);
        }
        printf("ltc const %-15s worst rel %.3g abs %.3g\n", class_names[cls], s.worst_rel, s.worst_abs);
        CHECK(s.fails == 0);
    }
    /* the reference's change of variables against quadrature in the original space (moderate lobes) */
    for (i = 0; i < NREP(20); i++) {
        float fv[3][3];
        double dv[3][3], g[3] = {0.3, -0.2, 0.5};
        ltc_lobe l;
        ltc__ref_lobe rl;
        rand_tri(&r, C_LARGE, fv, dv);
        (void)ltc_lobe_from_params(&l, (float)urand(&r, 0, 1.2), 1.0f, (float)urand(&r, 0.3, 1), (float)urand(&r, 0.3, 1),
                                   (float)urand(&r, -0.2, 0.2), NULL);
        ltc__ref_lobe_of(&rl, &l);
        CHECK_NEAR(ltc__ref_ltc_direct(&rl, (const double(*)[3])dv, 0.7, g),
                   ltc__ref_ltc(&rl, (const double(*)[3])dv, 0.7, g, NULL), 1e-9, 1e-7);
    }
}

/* the lobe restricted to a half-space (ltc__ref_ltc_horizon, the grazing study's horizon test): the two
 * halves of any plane through the origin add up to the whole; a triangle inside the half-space keeps all of
 * its integral and one outside gets none */
static void t_ltc_horizon(void)
{
    ltc_test_rng r = {41};
    int i, inside = 0, outside = 0;
    for (i = 0; i < NREP(120); i++) {
        float fv[3][3];
        double dv[3][3], h[3], mh[3], g[3] = {0.3, -0.2, 0.5}, full, up, down, dmin = 1.0, dmax = -1.0;
        ltc_lobe l;
        ltc__ref_lobe rl;
        int k;
        rand_tri(&r, i % 3 ? C_ANY : C_LARGE, fv, dv);
        rand_lobe(&r, &l);
        ltc__ref_lobe_of(&rl, &l);
        for (k = 0; k < 3; k++)
            h[k] = urand(&r, -1.0, 1.0), mh[k] = -h[k];
        for (k = 0; k < 3; k++) {
            double d = (h[0] * dv[k][0] + h[1] * dv[k][1] + h[2] * dv[k][2]) /
                       sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
            dmin = d < dmin ? d : dmin, dmax = d > dmax ? d : dmax;
        }
        full = ltc__ref_ltc(&rl, (const double(*)[3])dv, 0.7, g, NULL);
        up = ltc__ref_ltc_horizon(&rl, (const double(*)[3])dv, h, 0.7, g, NULL);
        down = ltc__ref_ltc_horizon(&rl, (const double(*)[3])dv, mh, 0.7, g, NULL);
        CHECK_NEAR(up + down, full, 1e-9, 1e-7);
        if (dmin > 1e-3) { /* geodesic edges between points of an open hemisphere stay in it */
            CHECK_NEAR(up, full, 1e-12, 1e-9);
            inside++;
        }
        if (dmax < -1e-3) {
            CHECK(up == 0.0);
            outside++;
        }
    }
    printf("ltc horizon: %d triangles inside, %d outside the half-space\n", inside, outside);
    CHECK(inside > 0 && outside > 0);
}

/* ---- gradation ---- */
static void t_gradation_fit(void)
{
    ltc_test_rng r = {9};
    int i, model;
    for (i = 0; i < 500; i++) {
        float fv[3][3], rad[3];
        double dv[3][3];
        rand_tri(&r, i % 2 ? C_LARGE : C_ANY, fv, dv);
        rad[0] = (float)urand(&r, 0, 5), rad[1] = (float)urand(&r, 0, 5), rad[2] = (float)urand(&r, 0, 5);
        for (model = 0; model < 2; model++) {
            ltc_gradation L;
            int k;
            CHECK(ltc_gradation_fit((const float(*)[3])fv, rad, (ltc_gradation_model)model, &L, NULL) == LTC_OK);
            for (k = 0; k < 3; k++) /* float rounding of c + g.u: a few ulps of |c| + |g| */
                CHECK_NEAR(ltc_gradation_radiance(&L, fv[k]), rad[k],
                           1e-6 * (fabs(L.constant) + fabs(L.slope[0]) + fabs(L.slope[1]) + fabs(L.slope[2])), 1e-6);
            if (model == LTC_GRADATION_AFFINE) { /* g in the vertices' plane */
                float e1[3], e2[3], n[3];
                for (k = 0; k < 3; k++)
                    e1[k] = fv[1][k] - fv[0][k], e2[k] = fv[2][k] - fv[0][k];
                n[0] = e1[1] * e2[2] - e1[2] * e2[1], n[1] = e1[2] * e2[0] - e1[0] * e2[2],
                n[2] = e1[0] * e2[1] - e1[1] * e2[0];
                /* |n.g| / (|n| |g|): the test's float plane differs from the fit's by ~1e-7/size */
                CHECK(fabs(n[0] * L.slope[0] + n[1] * L.slope[1] + n[2] * L.slope[2]) <=
                      1e-4 * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) *
                          sqrt(L.slope[0] * L.slope[0] + L.slope[1] * L.slope[1] + L.slope[2] * L.slope[2]));
            }
        }
    }
}

static void t_gradation_diffuse(void)
{
    ltc_test_rng r = {10};
    ltc__ref_lobe id;
    int cls, i, model;
    ltc__ref_lobe_params(&id, 0.0, 1.0, 1.0, 1.0, 0.0);
    for (cls = 0; cls < C_COUNT; cls++) {
        err_stat s = {0, 0, 0, 0};
        if (cls == C_DEGEN || cls == C_TINY)
            continue; /* the fit is ill-conditioned there by nature; covered by the constant tests */
        for (i = 0; i < NREP(150); i++) {
            float fv[3][3], rad[3];
            double dv[3][3];
            rand_tri(&r, cls, fv, dv);
            rad[0] = (float)urand(&r, 0.1, 3), rad[1] = (float)urand(&r, 0.1, 3), rad[2] = (float)urand(&r, 0.1, 3);
            for (model = 0; model < 2; model++) {
                ltc_gradation L;
                double g[3], ref, scale;
                if (ltc_gradation_fit((const float(*)[3])fv, rad, (ltc_gradation_model)model, &L, NULL) != LTC_OK)
                    continue;
                g[0] = L.slope[0], g[1] = L.slope[1], g[2] = L.slope[2];
                ref = ltc__ref_ltc(&id, (const double(*)[3])dv, (double)L.constant, g, NULL);
                /* the linear model's c = 0 + g.u can cancel: compare on the scale of |c| + |g| */
                scale = fabs(L.constant) + sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
                acc(&s, ltc_gradation_diffuse((const float(*)[3])fv, &L, 0), ref,
                    1e-7 * scale, 1e-5, model ? "diffuse affine" : "diffuse linear", cls);
            }
        }
        printf("gradation diffuse %-15s worst rel %.3g abs %.3g\n", class_names[cls], s.worst_rel, s.worst_abs);
        CHECK(s.fails == 0);
    }
}

/* ---- gradation under an LTC lobe: the approximation ---- */
static int cmp_dbl(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static void t_ltc_gradation(void)
{
    ltc_test_rng r = {16};
    static double errs[300];
    int i, n = 0;
    /* (a) orthogonal M (a rotated clamped cosine): the approximation is exact */
    for (i = 0; i < NREP(100); i++) {
        float fv[3][3], rad[3];
        double dv[3][3], g[3], ref, scale;
        ltc_lobe l;
        ltc__ref_lobe rl;
        ltc_gradation L;
        rand_tri(&r, i % 2 ? C_LARGE : C_STRADDLE, fv, dv);
        rad[0] = (float)urand(&r, 0, 1), rad[1] = (float)urand(&r, 0, 1), rad[2] = (float)urand(&r, 0, 1);
        CHECK(ltc_lobe_from_params(&l, (float)urand(&r, -1.2, 1.2), 0.8f, 1.0f, 1.0f, 0.0f, NULL) == LTC_OK);
        ltc__ref_lobe_of(&rl, &l);
        if (ltc_gradation_fit((const float(*)[3])fv, rad, LTC_GRADATION_AFFINE, &L, NULL) != LTC_OK)
            continue;
        g[0] = L.slope[0], g[1] = L.slope[1], g[2] = L.slope[2];
        ref = ltc__ref_ltc(&rl, (const double(*)[3])dv, (double)L.constant, g, NULL);
        scale = fabs(L.constant) + sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
        CHECK_NEAR(ltc_integrate_gradation(&l, (const float(*)[3])fv, &L, 0), ref, 2e-7 * scale, 1e-5);
    }
    /* (b) narrow and medium lobes, triangles where the lobe is: bounded error, and the float kernel is the
     * double closed form of the documented formula */
    for (i = 0; i < NREP(300); i++) {
        float fv[3][3], rad[3], c[3];
        double dv[3][3], g[3], ref, e, phi[3], closed, got;
        ltc_lobe l;
        ltc__ref_lobe rl;
        ltc_gradation L;
        int k, j;
        double rough = urand(&r, 0.1, 0.8), a = rough * rough, rho = urand(&r, 0.03, 0.4);
        CHECK(ltc_lobe_from_params(&l, (float)urand(&r, 0, 1.3), 1.0f, (float)a, (float)(a * urand(&r, 0.8, 1.2)),
                                   0.0f, NULL) == LTC_OK);
        ltc__ref_lobe_of(&rl, &l);
        ltc_lobe_sample(&l, (float)urand(&r, 0, 1), (float)urand(&r, 0, 1), c);
        for (k = 0; k < 3; k++) {
            double p[3], ang = 2 * PI_D * k / 3 + urand(&r, -0.3, 0.3), t1[3], t2[3], ln;
            t1[0] = 0, t1[1] = -(double)c[2], t1[2] = (double)c[1];
            if (fabs((double)c[0]) > 0.9)
                t1[0] = (double)c[2], t1[1] = 0, t1[2] = -(double)c[0];
            norm_d(t1);
            t2[0] = (double)c[1] * t1[2] - (double)c[2] * t1[1], t2[1] = (double)c[2] * t1[0] - (double)c[0] * t1[2],
            t2[2] = (double)c[0] * t1[1] - (double)c[1] * t1[0];
            for (j = 0; j < 3; j++)
                p[j] = (double)c[j] + tan(rho) * (cos(ang) * t1[j] + sin(ang) * t2[j]);
            ln = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
            for (j = 0; j < 3; j++)
                fv[k][j] = (float)(p[j] / ln), dv[k][j] = (double)fv[k][j];
            rad[k] = (float)urand(&r, 0, 1);
        }
        if (det_d(dv) < 0)
            continue;
        if (ltc_gradation_fit((const float(*)[3])fv, rad, LTC_GRADATION_AFFINE, &L, NULL) != LTC_OK)
            continue;
        g[0] = L.slope[0], g[1] = L.slope[1], g[2] = L.slope[2];
        ref = ltc__ref_ltc(&rl, (const double(*)[3])dv, (double)L.constant, g, NULL);
        if (!(ref > 1e-6))
            continue;
        ltc__ref_moments_closed(&rl, (const double(*)[3])dv, LTC__MP_JAC, &e, phi);
        closed = (double)L.constant * e + g[0] * phi[0] + g[1] * phi[1] + g[2] * phi[2];
        got = ltc_integrate_gradation(&l, (const float(*)[3])fv, &L, 0);
        CHECK_NEAR(got, closed, 1e-6, 2e-4);
        errs[n++] = fabs(got - ref) / ref;
    }
    qsort(errs, (size_t)n, sizeof(double), cmp_dbl);
    printf("LTC gradation approximation on %d triangles inside lobes (roughness 0.1-0.8): median %.3g%%, p95 %.3g%%, "
           "max %.3g%%\n", n, 100 * errs[n / 2], 100 * errs[(n * 95) / 100], 100 * errs[n - 1]);
    CHECK(n > NREP(300) * 2 / 3);
    CHECK(errs[n / 2] < 0.01 && errs[(n * 95) / 100] < 0.05 && errs[n - 1] < 0.15);
}

/* world-space lobes: the shading frame of docs/conventions.md and ltc_lobe_to_world */
static void t_world_frame(void)
{
    ltc_test_rng r = {17};
    int i;
    for (i = 0; i < 200; i++) {
        double nd[3], vd[3], th;
        float n[3], v[3], F[9], sv[3], fv[3][3], wv[3][3];
        double dv[3][3];
        ltc_lobe ls, lw;
        ltc_moments ms, mw;
        int k, j;
        rand_dir(&r, nd);
        rand_dir(&r, vd);
        if (i == 0)
            vd[0] = nd[0], vd[1] = nd[1], vd[2] = nd[2]; /* normal incidence */
        for (k = 0; k < 3; k++)
            n[k] = (float)nd[k], v[k] = (float)vd[k];
        CHECK(ltc_shading_frame(n, v, F, NULL) == LTC_OK);
        for (k = 0; k < 3; k++) {
            for (j = 0; j < 3; j++)
                CHECK_NEAR(F[3 * k] * F[3 * j] + F[3 * k + 1] * F[3 * j + 1] + F[3 * k + 2] * F[3 * j + 2],
                           k == j ? 1.0 : 0.0, 1e-6, 0);
            sv[k] = F[3 * k] * v[0] + F[3 * k + 1] * v[1] + F[3 * k + 2] * v[2];
        }
        CHECK(sv[0] >= -1e-6f && fabsf(sv[1]) < 1e-5f); /* v = (sin theta, 0, cos theta) */
        th = acos(sv[2] > 1 ? 1 : sv[2] < -1 ? -1 : (double)sv[2]);
        rand_lobe(&r, &ls);
        ltc_lobe_to_world(&ls, F, &lw);
        rand_tri(&r, C_ANY, wv, dv); /* world-space triangle */
        for (k = 0; k < 3; k++)
            for (j = 0; j < 3; j++)
                fv[k][j] = F[3 * j] * wv[k][0] + F[3 * j + 1] * wv[k][1] + F[3 * j + 2] * wv[k][2];
        ltc_integrate_moments(&ls, (const float(*)[3])fv, 0, &ms);
        ltc_integrate_moments(&lw, (const float(*)[3])wv, 0, &mw);
        CHECK_NEAR(mw.e, ms.e, 1e-6, 1e-4);
        for (k = 0; k < 3; k++) /* phi is a world vector: F phi_world = phi_shading */
            CHECK_NEAR(F[3 * k] * mw.phi[0] + F[3 * k + 1] * mw.phi[1] + F[3 * k + 2] * mw.phi[2], ms.phi[k], 1e-6,
                       1e-4);
        CHECK_NEAR(ltc_lobe_eval(&lw, wv[0][0], wv[0][1], wv[0][2]), ltc_lobe_eval(&ls, fv[0][0], fv[0][1], fv[0][2]),
                   1e-6, 1e-4);
        (void)th;
    }
    {
        float z[3] = {0, 0, 0}, one[3] = {0, 0, 1}, F[9];
        CHECK(ltc_shading_frame(z, one, F, NULL) == LTC_ERR_DEGENERATE);
        CHECK(ltc_shading_frame(one, z, F, NULL) == LTC_ERR_DEGENERATE);
    }
}

/* ---- identities ---- */

/* icosahedron subdivided `level` times, vertices on the unit sphere, faces CCW from outside */
static int sphere_mesh(int level, float (*tri)[3][3], int cap)
{
    static const int f[20][3] = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
                                 {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
    double t = (1 + sqrt(5.0)) / 2, v[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                                {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    int n = 0, i, k, j, lv;
    for (i = 0; i < 20; i++)
        for (k = 0; k < 3; k++) {
            double p[3] = {v[f[i][k]][0], v[f[i][k]][1], v[f[i][k]][2]};
            norm_d(p);
            for (j = 0; j < 3; j++)
                tri[i][k][j] = (float)p[j];
        }
    n = 20;
    for (lv = 0; lv < level; lv++) {
        int m = n;
        if (n * 4 > cap)
            return n;
        for (i = 0; i < m; i++) {
            float a[3], b[3], c[3], ab[3], bc[3], ca[3];
            for (j = 0; j < 3; j++) {
                a[j] = tri[i][0][j], b[j] = tri[i][1][j], c[j] = tri[i][2][j];
            }
            for (j = 0; j < 3; j++) {
                ab[j] = a[j] + b[j], bc[j] = b[j] + c[j], ca[j] = c[j] + a[j];
            }
            {
                float *q[3] = {ab, bc, ca};
                for (k = 0; k < 3; k++) {
                    float l = sqrtf(q[k][0] * q[k][0] + q[k][1] * q[k][1] + q[k][2] * q[k][2]);
                    q[k][0] /= l, q[k][1] /= l, q[k][2] /= l;
                }
            }
#define SETT(T, P, Q, R)                                                                                   \
    for (j = 0; j < 3; j++) {                                                                              \
        tri[T][0][j] = P[j], tri[T][1][j] = Q[j], tri[T][2][j] = R[j];                                     \
    }
            SETT(i, a, ab, ca);
            SETT(n, ab, b, bc);
            SETT(n + 1, ca, bc, c);
            SETT(n + 2, ab, bc, ca);
#undef SETT
            n += 3;
        }
    }
    return n;
}

static void t_sphere_identities(void)
{
    static float tri[20 * 256][3][3];
    int n = sphere_mesh(3, tri, 20 * 256), i, k;
    double e = 0, e2 = 0, t11 = 0, lt = 0, lg = 0, lp = 0;
    const float w[3] = {0.3f, -0.5f, 0.8f}, u[3] = {0.6f, 0.2f, -0.4f};
    ltc_lobe l;
    ltc_lobe_identity(&l);
    CHECK(ltc_lobe_from_params(&l, 0.8f, 0.7f, 0.25f, 0.3f, 0.05f, NULL) == LTC_OK);
    for (i = 0; i < n; i++) {
        ltc_moments m;
        ltc_gradation L;
        float rad[3] = {2.0f, 2.0f, 2.0f};
        e += ltc_clipped_cosine_tri((const float(*)[3])tri[i], 0);
        e2 += ltc_clipped_cosine_tri((const float(*)[3])tri[i], LTC_INT_TWO_SIDED);
        t11 += ltc_tau11((const float(*)[3])tri[i], 3, w, u);
        lt += ltc_integrate_const(&l, (const float(*)[3])tri[i], 0);
        ltc_integrate_moments(&l, (const float(*)[3])tri[i], 0, &m);
        for (k = 0; k < 3; k++)
            lp += m.phi[k] * (k == 2);
        CHECK(ltc_gradation_fit((const float(*)[3])tri[i], rad, LTC_GRADATION_AFFINE, &L, NULL) == LTC_OK);
        lg += ltc_gradation_apply(&L, &m);
    }
    printf("sphere of %d triangles: E %.9f (two-sided %.9f), tau11 %.9f vs %.9f, ltc %.9f (amp 0.7), affine "
           "constant-2 gradation %.9f\n",
           n, e, e2, t11, 4 * PI_D / 3 * (w[0] * u[0] + w[1] * u[1] + w[2] * u[2]), lt, lg);
    CHECK_NEAR(e, 1.0, 1e-6, 0);
    CHECK_NEAR(e2, 1.0, 1e-6, 0);
    CHECK_NEAR(t11, 4 * PI_D / 3 * ((double)w[0] * u[0] + (double)w[1] * u[1] + (double)w[2] * u[2]), 1e-6, 0);
    CHECK_NEAR(lt, 0.7, 1e-6, 0);
    CHECK_NEAR(lg, 1.4, 4e-6, 0);
    (void)lp;
}

static void t_subdivision(void)
{
    ltc_test_rng r = {12};
    int i, cls;
    for (cls = 0; cls < C_COUNT; cls++)
        for (i = 0; i < 100; i++) {
            float fv[3][3], kids[4][3][3], mid[3][3], w[3] = {0.2f, 0.9f, -0.3f}, u[3] = {0.5f, -0.1f, 0.7f};
            double dv[3][3], se = 0, st = 0, sl = 0, sd = 0, big;
            ltc_lobe l;
            ltc_gradation L = {0.7f, {0.3f, -0.4f, 0.2f}};
            int k, j;
            if (cls == C_TINY || cls == C_DEGEN)
                continue;
            rand_tri(&r, cls, fv, dv);
            rand_lobe(&r, &l);
            for (k = 0; k < 3; k++) {
                float s = 0;
                for (j = 0; j < 3; j++)
                    mid[k][j] = fv[k][j] + fv[(k + 1) % 3][j];
                for (j = 0; j < 3; j++)
                    s += mid[k][j] * mid[k][j];
                for (j = 0; j < 3; j++)
                    mid[k][j] /= sqrtf(s);
            }
            for (j = 0; j < 3; j++) {
                kids[0][0][j] = fv[0][j], kids[0][1][j] = mid[0][j], kids[0][2][j] = mid[2][j];
                kids[1][0][j] = mid[0][j], kids[1][1][j] = fv[1][j], kids[1][2][j] = mid[1][j];
                kids[2][0][j] = mid[2][j], kids[2][1][j] = mid[1][j], kids[2][2][j] = fv[2][j];
                kids[3][0][j] = mid[0][j], kids[3][1][j] = mid[1][j], kids[3][2][j] = mid[2][j];
            }
            for (k = 0; k < 4; k++) {
                se += ltc_clipped_cosine_tri((const float(*)[3])kids[k], 0);
                st += ltc_tau11((const float(*)[3])kids[k], 3, w, u);
                sl += ltc_integrate_const(&l, (const float(*)[3])kids[k], 0);
                sd += ltc_gradation_diffuse((const float(*)[3])kids[k], &L, 0);
            }
            big = ltc_clipped_cosine_tri((const float(*)[3])fv, 0);
            CHECK_NEAR(se, big, 2e-7, 1e-5);
            CHECK_NEAR(st, ltc_tau11((const float(*)[3])fv, 3, w, u), 2e-7, 1e-5);
            CHECK_NEAR(sl, ltc_integrate_const(&l, (const float(*)[3])fv, 0), 2e-7, 1e-5);
            CHECK_NEAR(sd, ltc_gradation_diffuse((const float(*)[3])fv, &L, 0), 4e-7, 1e-5);
        }
}

static void t_gradation_constant(void)
{
    ltc_test_rng r = {13};
    int i;
    for (i = 0; i < 300; i++) {
        float fv[3][3], rad[3] = {1.7f, 1.7f, 1.7f};
        double dv[3][3];
        ltc_lobe l;
        ltc_gradation La, Ll;
        ltc_moments m;
        rand_tri(&r, i % 3 ? C_ANY : C_STRADDLE, fv, dv);
        rand_lobe(&r, &l);
        CHECK(ltc_gradation_fit((const float(*)[3])fv, rad, LTC_GRADATION_AFFINE, &La, NULL) == LTC_OK);
        ltc_integrate_moments(&l, (const float(*)[3])fv, 0, &m);
        CHECK_NEAR(ltc_gradation_apply(&La, &m), 1.7 * ltc_integrate_const(&l, (const float(*)[3])fv, 0), 1e-7, 1e-5);
        CHECK_NEAR(ltc_gradation_diffuse((const float(*)[3])fv, &La, 0), 1.7 * ltc_clipped_cosine_tri((const float(*)[3])fv, 0),
                   1e-7, 1e-5);
        /* the linear model of a constant is above it inside the triangle: more light, never less */
        if (ltc_gradation_fit((const float(*)[3])fv, rad, LTC_GRADATION_LINEAR, &Ll, NULL) == LTC_OK)
            CHECK(ltc_gradation_diffuse((const float(*)[3])fv, &Ll, 0) >=
                  (1.7f - 1e-5f) * ltc_clipped_cosine_tri((const float(*)[3])fv, 0) - 1e-7f);
    }
}

/* ---- SIMD back ends against scalar ---- */
#ifdef LTC_TEST_SMALL
#define NS 20011 /* bare metal: a few MiB of RAM */
#elif defined(LTC_TEST_SANITIZED)
#define NS 100003
#else
#define NS 1000003
#endif
static float *sv[9], *se_[8], *sm[9], *sminv[9], *samp;

/* The kernels use no FMA and the same operation order on every back end: results must be bit-identical
 * (stronger than the required "4 ulp-scale"; a fused variant would need ltc__ref_sum_scale as its scale). */

static void t_simd_agree(void)
{
    ltc_test_rng r = {14};
    ltc_lobe l;
    size_t i;
    int k, b, cls;
    int nomem = 0;
    for (k = 0; k < 9; k++) {
        nomem |= !(sv[k] = (float *)malloc(NS * sizeof(float)));
        nomem |= !(sm[k] = (float *)malloc(NS * sizeof(float)));
        nomem |= !(sminv[k] = (float *)malloc(NS * sizeof(float)));
    }
    for (k = 0; k < 8; k++)
        nomem |= !(se_[k] = (float *)malloc(NS * sizeof(float)));
    nomem |= !(samp = (float *)malloc(NS * sizeof(float)));
    CHECK(!nomem);
    if (nomem)
        return;
    CHECK(ltc_lobe_from_params(&l, 0.7f, 0.9f, 0.2f, 0.25f, 0.03f, NULL) == LTC_OK);
    for (i = 0; i < NS; i++) {
        float fv[3][3];
        double dv[3][3];
        ltc_lobe li;
        cls = (int)(i % C_COUNT);
        rand_tri(&r, cls, fv, dv);
        if (i % 7 == 3) { /* clockwise ones too */
            for (k = 0; k < 3; k++) {
                float t = fv[1][k];
                double td = dv[1][k];
                fv[1][k] = fv[2][k], fv[2][k] = t;
                dv[1][k] = dv[2][k], dv[2][k] = td;
            }
        }
        for (k = 0; k < 9; k++)
            sv[k][i] = fv[k / 3][k % 3];
        if (i % 13 == 11) { /* vertices of any length (the kernels rescale very long and short ones): mixed in
                               among unscaled lanes, and triangle 11 is the lobes kernel's */
            static const float scale[6] = {1e-30f, 1e-11f, 1e10f, 1e30f, 3e-7f, 2e12f};
            for (k = 0; k < 9; k++)
                sv[k][i] *= scale[(i / 13 + (size_t)(k / 3)) % 6];
        }
        rand_lobe(&r, &li);
        for (k = 0; k < 9; k++)
            sm[k][i] = li.m[k], sminv[k][i] = li.minv[k];
        samp[i] = li.amplitude;
    }
    sv[0][5] = (float)NAN, sv[4][6] = (float)INFINITY, sv[0][7] = sv[1][7] = sv[2][7] = 0.0f;
    sminv[3][9] = (float)NAN;
    for (b = 1; b < LTC_SIMD_BACKEND_COUNT; b++) {
        int two, kern;
        size_t bad = 0;
        if (!ltc_simd_supported((ltc_simd_backend)b))
            continue;
        for (two = 0; two < 2; two++)
            for (kern = 0; kern < 2; kern++) {
                if (kern == 0) {
                    const float *const *vv = (const float *const *)sv;
                    ltc__int_tris_on(LTC_SIMD_SCALAR, l.minv, l.m, l.amplitude, two, NS, vv, se_[0], se_[1], se_[2],
                                     se_[3]);
                    CHECK(ltc__int_tris_on((ltc_simd_backend)b, l.minv, l.m, l.amplitude, two, NS, vv, se_[4], se_[5],
                                           se_[6], se_[7]));
                    CHECK(se_[4][5] == 0.0f && se_[4][6] == 0.0f && se_[4][7] == 0.0f);
                } else {
                    const float tv[9] = {sv[0][11], sv[1][11], sv[2][11], sv[3][11], sv[4][11],
                                         sv[5][11], sv[6][11], sv[7][11], sv[8][11]};
                    const float *const *mi = (const float *const *)sminv, *const *mm = (const float *const *)sm;
                    ltc__int_lobes_on(LTC_SIMD_SCALAR, mi, mm, samp, two, NS, tv, se_[0], se_[1], se_[2], se_[3]);
                    CHECK(ltc__int_lobes_on((ltc_simd_backend)b, mi, mm, samp, two, NS, tv, se_[4], se_[5], se_[6],
                                            se_[7]));
                    CHECK(se_[4][9] == 0.0f);
                }
                for (i = 0; i < NS; i++)
                    for (k = 0; k < 4; k++) {
                        if (memcmp(&se_[k + 4][i], &se_[k][i], sizeof(float)) != 0) { /* bit-identical */
                            if (bad++ < 4)
                                fprintf(stderr, "  %s %s #%u out %d: %.9g vs scalar %.9g\n",
                                        ltc_simd_name((ltc_simd_backend)b), kern ? "lobes" : "tris", (unsigned)i, k,
                                        (double)se_[k + 4][i], (double)se_[k][i]);
                        }
                    }
            }
        printf("%s vs scalar, %d cases x 2 kernels x 2 sidedness x (e, phi): %u results not bit-identical\n",
               ltc_simd_name((ltc_simd_backend)b), NS, (unsigned)bad);
        CHECK(bad == 0);
    }
    for (k = 0; k < 9; k++) {
        free(sv[k]);
        free(sm[k]);
        free(sminv[k]);
    }
    for (k = 0; k < 8; k++)
        free(se_[k]);
    free(samp);
}

/* Structured patterns of triangles above and below the lobe's horizon (the AVX-512 kernel packs the lanes
 * with work together, chunk by chunk): every back end gives the scalar bits for each pattern, for lengths
 * across chunk boundaries, with non-finite and zero-length items mixed in. */
static void t_simd_patterns(void)
{
    enum { NP = 2 * 256 + 53 };
    static float v[9][NP], out[8][NP];
    const float *vv[9];
    static const float up_tri[9] = {0.1f, 0.0f, 1.0f, -0.1f, 0.12f, 1.0f, -0.1f, -0.12f, 1.0f};
    ltc_lobe l;
    ltc_test_rng r = {99};
    int pat, k, b, two, mom;
    size_t i, n;
    CHECK(ltc_lobe_from_params(&l, 0.6f, 0.9f, 0.09f, 0.1f, 0.01f, NULL) == LTC_OK);
    for (k = 0; k < 9; k++)
        vv[k] = v[k];
    for (pat = 0; pat < 8; pat++) {
        unsigned bad = 0;
        for (i = 0; i < NP; i++) {
            int above;
            switch (pat) {
            case 0: above = 0; break;                               /* all below */
            case 1: above = 1; break;                               /* all above */
            case 2: above = (int)(i & 1); break;                    /* alternating */
            case 3: above = i % 16 == 5; break;                     /* one per group of 16 */
            case 4: above = i % 16 != 9; break;                     /* all but one per group */
            case 5: above = (i / 5) & 1; break;                     /* runs of 5 */
            case 6: above = (i / 37) & 1; break;                    /* runs of 37 */
            default: above = ltc_test_uniform(&r) < 0.5; break;     /* random */
            }
            for (k = 0; k < 9; k++) { /* jittered, so that no two items are equal */
                float f = up_tri[k] * (1.0f + 0.01f * (float)ltc_test_uniform(&r));
                v[k][i] = (k % 3 == 2 && !above) ? -f : f;
            }
        }
        v[0][17] = (float)NAN, v[4][40] = (float)INFINITY; /* bad items inside active and idle runs */
        v[0][300] = v[1][300] = v[2][300] = 0.0f;
        for (two = 0; two < 2; two++)
            for (mom = 0; mom < 2; mom++)
                for (n = NP - 53; n <= NP; n += 53) { /* 512 (two whole chunks) and 565 */
                    ltc__int_tris_on(LTC_SIMD_SCALAR, l.minv, l.m, l.amplitude, two, n, vv, out[0],
                                     mom ? out[1] : NULL, mom ? out[2] : NULL, mom ? out[3] : NULL);
                    for (b = 1; b < LTC_SIMD_BACKEND_COUNT; b++) {
                        if (!ltc_simd_supported((ltc_simd_backend)b))
                            continue;
                        CHECK(ltc__int_tris_on((ltc_simd_backend)b, l.minv, l.m, l.amplitude, two, n, vv, out[4],
                                               mom ? out[5] : NULL, mom ? out[6] : NULL, mom ? out[7] : NULL));
                        for (i = 0; i < n; i++)
                            for (k = 0; k < (mom ? 4 : 1); k++)
                                if (memcmp(&out[k][i], &out[k + 4][i], sizeof(float)) != 0 && bad++ < 4)
                                    fprintf(stderr, "  pattern %d %s n %u #%u out %d: %.9g vs scalar %.9g\n", pat,
                                            ltc_simd_name((ltc_simd_backend)b), (unsigned)n, (unsigned)i, k,
                                            (double)out[k + 4][i], (double)out[k][i]);
                    }
                }
        CHECK_MSG(bad == 0, "pattern %d: %u results not bit-identical", pat, bad);
        CHECK(out[0][17] == 0.0f && out[0][40] == 0.0f && out[0][300] == 0.0f);
    }
}

static void t_bad_input(void)
{
    const float good[3][3] = {{0.1f, 0.2f, 1.0f}, {0.5f, 0.1f, 0.8f}, {0.0f, 0.6f, 0.7f}};
    float v[3][3], out[4][3];
    ltc_lobe l;
    ltc_moments m;
    ltc_gradation L;
    ltc_error e = {0};
    float x[9] = {0}, rad[3] = {1, 2, 3};
    ltc_tri_soa soa;
    int k, j, which;
    ltc_lobe_identity(&l);
    for (which = 0; which < 4; which++) {
        memcpy(v, good, sizeof v);
        v[1][which % 3] = which == 0 ? (float)NAN : which == 1 ? (float)INFINITY : which == 2 ? -(float)INFINITY : 0.0f;
        if (which == 3)
            v[1][0] = v[1][1] = v[1][2] = 0.0f;
        CHECK(ltc_clipped_cosine_tri((const float(*)[3])v, 0) == 0.0f);
        CHECK(ltc_integrate_const(&l, (const float(*)[3])v, 0) == 0.0f);
        ltc_integrate_moments(&l, (const float(*)[3])v, LTC_INT_TWO_SIDED, &m);
        CHECK(m.e == 0.0f && m.phi[0] == 0.0f && m.phi[1] == 0.0f && m.phi[2] == 0.0f);
        CHECK(ltc_sph_clip_triangle((const float(*)[3])v, out) == 0);
        CHECK(ltc_tau11((const float(*)[3])v, 3, good[0], good[1]) == 0.0f);
        CHECK(ltc_sph_solid_angle(v[0], v[1], v[2]) == 0.0f);
        CHECK(ltc_gradation_fit((const float(*)[3])v, rad, LTC_GRADATION_AFFINE, &L, &e) != LTC_OK);
    }
    /* degenerate but finite: all three vertices equal */
    for (k = 0; k < 3; k++)
        for (j = 0; j < 3; j++)
            v[k][j] = good[0][j];
    CHECK(ltc_clipped_cosine_tri((const float(*)[3])v, 0) == 0.0f);
    CHECK(ltc_integrate_gradation(&l, (const float(*)[3])v, &L, 0) == 0.0f);
    CHECK(ltc_gradation_fit((const float(*)[3])v, rad, LTC_GRADATION_LINEAR, &L, &e) == LTC_ERR_DEGENERATE);
    CHECK(ltc_gradation_fit((const float(*)[3])good, rad, (ltc_gradation_model)7, &L, &e) == LTC_ERR_INVALID_ARG);
    rad[1] = (float)NAN;
    CHECK(ltc_gradation_fit((const float(*)[3])good, rad, LTC_GRADATION_LINEAR, &L, &e) == LTC_ERR_NOT_FINITE);
    /* batch argument checks */
    for (k = 0; k < 9; k++)
        soa.v[k] = x + k;
    CHECK(ltc_integrate_batch(LTC_SIMD_SCALAR, &l, &soa, 1, 0, x, NULL, NULL, NULL, &e) == LTC_OK);
    CHECK(x[0] == 0.0f);
    CHECK(ltc_integrate_batch(LTC_SIMD_SCALAR, &l, &soa, 1, 0, x, x, NULL, NULL, &e) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_integrate_batch(LTC_SIMD_SCALAR, NULL, &soa, 1, 0, x, NULL, NULL, NULL, &e) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_integrate_batch(LTC_SIMD_SCALAR, &l, &soa, 1, 0, NULL, NULL, NULL, NULL, &e) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_integrate_batch(LTC_SIMD_BACKEND_COUNT, &l, &soa, 1, 0, x, NULL, NULL, NULL, &e) == LTC_ERR_UNSUPPORTED);
    CHECK(ltc_integrate_batch(LTC_SIMD_SCALAR, &l, &soa, 0, 0, x, NULL, NULL, NULL, &e) == LTC_OK);
    soa.v[4] = NULL;
    CHECK(ltc_integrate_batch(LTC_SIMD_SCALAR, &l, &soa, 1, 0, x, NULL, NULL, NULL, &e) == LTC_ERR_INVALID_ARG);
    CHECK(strlen(e.message) > 0);
}

/* the batch API against the per-item functions, with tails of every length */
static void t_batch_api(void)
{
    ltc_test_rng r = {15};
    enum { N = 37 };
    static float v[9][N], e[N], px[N], py[N], pz[N], le[N], lm[9][N], lmi[9][N], la[N];
    ltc_lobe l, lobes[N];
    ltc_tri_soa soa;
    ltc_lobe_soa ls;
    size_t i, n;
    int k, b;
    float tri0[3][3];
    rand_lobe(&r, &l);
    for (i = 0; i < N; i++) {
        float fv[3][3];
        double dv[3][3];
        rand_tri(&r, (int)(i % C_COUNT), fv, dv);
        for (k = 0; k < 9; k++)
            v[k][i] = fv[k / 3][k % 3];
        rand_lobe(&r, &lobes[i]);
        for (k = 0; k < 9; k++)
            lm[k][i] = lobes[i].m[k], lmi[k][i] = lobes[i].minv[k];
        la[i] = lobes[i].amplitude;
    }
    for (k = 0; k < 9; k++) {
        soa.v[k] = v[k];
        ls.m[k] = lm[k];
        ls.minv[k] = lmi[k];
        tri0[k / 3][k % 3] = v[k][0];
    }
    ls.amplitude = la;
    for (b = 0; b < LTC_SIMD_BACKEND_COUNT; b++) {
        if (!ltc_simd_supported((ltc_simd_backend)b))
            continue;
        for (n = 0; n <= N; n += 1 + (n > 20) * 4) {
            for (i = 0; i < N; i++) /* the items beyond n must stay untouched (masked tails) */
                e[i] = px[i] = py[i] = pz[i] = le[i] = -5.0f;
            CHECK(ltc_integrate_batch((ltc_simd_backend)b, &l, &soa, n, 0, e, px, py, pz, NULL) == LTC_OK);
            CHECK(ltc_integrate_lobes_batch((ltc_simd_backend)b, &ls, n, (const float(*)[3])tri0, 0, le, NULL, NULL,
                                            NULL, NULL) == LTC_OK);
            for (i = 0; i < n; i++) {
                float t[3][3];
                ltc_moments m;
                for (k = 0; k < 9; k++)
                    t[k / 3][k % 3] = v[k][i];
                ltc_integrate_moments(&l, (const float(*)[3])t, 0, &m);
                CHECK(e[i] == m.e);
                CHECK(px[i] == m.phi[0] && py[i] == m.phi[1] && pz[i] == m.phi[2]);
                CHECK(le[i] == ltc_integrate_const(&lobes[i], (const float(*)[3])tri0, 0));
            }
            for (i = n; i < N; i++)
                CHECK_MSG(e[i] == -5.0f && px[i] == -5.0f && py[i] == -5.0f && pz[i] == -5.0f && le[i] == -5.0f,
                          "%s n %u: item %u written", ltc_simd_name((ltc_simd_backend)b), (unsigned)n, (unsigned)i);
        }
    }
}

LTC_TEST_MAIN({"simd_math", t_simd_math}, {"primitives", t_primitives}, {"clip", t_clip},
              {"clipped_cosine", t_clipped_cosine}, {"tau11", t_tau11}, {"ltc_const", t_ltc_const}, {"ltc_horizon", t_ltc_horizon}, {"ltc_gradation", t_ltc_gradation}, {"world_frame", t_world_frame},
              {"gradation_fit", t_gradation_fit}, {"gradation_diffuse", t_gradation_diffuse}, {"gradation_constant", t_gradation_constant},
              {"sphere_identities", t_sphere_identities}, {"subdivision", t_subdivision},
              {"simd_agree", t_simd_agree}, {"simd_patterns", t_simd_patterns}, {"bad_input", t_bad_input}, {"batch_api", t_batch_api})
