/* tests/shade/test_shade_gradient.c -- derivatives of the shading with respect to the material: the tangent
 * lobe of the mapper's parameters, the tangent (forward-mode) LTC moments against central differences of a
 * double-precision evaluation of the same closed forms, the roughness derivative of a shaded point against
 * central differences of ltc_shade_point, and the rgb Jacobian against differences of the shade formula.
 *
 * Tolerances are a few times the worst error measured on these inputs (GCC 12, x86-64), and each is far
 * below the change a wrong derivative makes: the measured worst errors and what a deliberate 1 % error in a
 * derivative gives are in the comments at the checks. */
#include <stdint.h>

#include "ltcir/shade.h"
#ifdef LTC_CORE_DOUBLE
#  include "ref/integrate_ref.h"
#endif
#include "ltc_test.h"
#include "ltc_test_lights.h"

#define PI_D 3.14159265358979323846

/* Bare-metal targets emulate double precision in software: fewer random cases there. */
#ifdef LTC_TEST_SMALL
#  define NREP(n) ((n) / 8 + 1)
#else
#  define NREP(n) (n)
#endif

static double urand(ltc_test_rng *r, double lo, double hi)
{
    return lo + (hi - lo) * ltc_test_uniform(r);
}

/* ---- the tangent lobe of the mapper's parameters ------------------------------------------------------ */

#ifdef LTC_CORE_DOUBLE
static double dot_d(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void norm_d(double a[3])
{
    double l = sqrt(dot_d(a, a));
    a[0] /= l, a[1] /= l, a[2] /= l;
}

static void mv_d(const double m[9], const double a[3], double r[3])
{
    r[0] = m[0] * a[0] + m[1] * a[1] + m[2] * a[2];
    r[1] = m[3] * a[0] + m[4] * a[1] + m[5] * a[2];
    r[2] = m[6] * a[0] + m[7] * a[1] + m[8] * a[2];
}

static float maxabs9(const float a[9])
{
    float s = 0.0f;
    int k;
    for (k = 0; k < 9; k++)
        s = fabsf(a[k]) > s ? fabsf(a[k]) : s;
    return s;
}

static void t_lobe_tangent(void)
{
    ltc_test_rng r = {11};
    double worst = 0.0;
    int i;
    for (i = 0; i < NREP(400); i++) {
        float p[5], dp[5];
        ltc_lobe l, dl, plain;
        ltc__ref_lobe lp, lm;
        double h = 1e-5, det_p, det_m, fd;
        int k;
        p[0] = (float)urand(&r, 0.0, 1.4), p[1] = (float)urand(&r, 0.2, 1.2);
        p[2] = (float)urand(&r, 0.005, 1.0), p[3] = (float)(p[2] * urand(&r, 0.5, 2.0));
        p[4] = (float)urand(&r, -0.5, 0.5);
        for (k = 0; k < 5; k++)
            dp[k] = (float)urand(&r, -1.0, 1.0) * (k >= 2 && k <= 3 ? p[k] : 1.0f);
        CHECK(ltc_lobe_from_params_tangent(&l, &dl, p[0], p[1], p[2], p[3], p[4], dp[0], dp[1], dp[2], dp[3], dp[4],
                                           NULL) == LTC_OK);
        CHECK(ltc_lobe_from_params(&plain, p[0], p[1], p[2], p[3], p[4], NULL) == LTC_OK);
        CHECK(memcmp(&l, &plain, sizeof l) == 0); /* the lobe itself is ltc_lobe_from_params's */
        h *= (double)p[2]; /* a step that moves m11 by 1e-5 of itself at most */
        ltc__ref_lobe_params(&lp, p[0] + h * dp[0], p[1] + h * dp[1], p[2] + h * dp[2], p[3] + h * dp[3], p[4] + h * dp[4]);
        ltc__ref_lobe_params(&lm, p[0] - h * dp[0], p[1] - h * dp[1], p[2] - h * dp[2], p[3] - h * dp[3], p[4] - h * dp[4]);
        for (k = 0; k < 9; k++) {
            double e;
            fd = (lp.m[k] - lm.m[k]) / (2 * h);
            e = fabs((double)dl.m[k] - fd) / (1.0 + fabs(fd));
            worst = e > worst ? e : worst;
            CHECK_NEAR(dl.m[k], fd, 1e-5, 1e-5);
            fd = (lp.minv[k] - lm.minv[k]) / (2 * h);
            e = fabs((double)dl.minv[k] - fd) / ((double)maxabs9(dl.minv) + (double)maxabs9(l.minv));
            worst = e > worst ? e : worst;
            /* relative to the largest entry: M^-1's entries reach 1/m11^2 ~ 4e4 */
            CHECK_NEAR(dl.minv[k], fd, 1e-5 * ((double)maxabs9(dl.minv) + (double)maxabs9(l.minv)), 0.0);
        }
        det_p = 1.0 / fabs((double)(p[2] + h * dp[2]) * (double)(p[3] + h * dp[3]));
        det_m = 1.0 / fabs((double)(p[2] - h * dp[2]) * (double)(p[3] - h * dp[3]));
        fd = (det_p - det_m) / (2 * h);
        CHECK_NEAR(dl.det_minv, fd, 0.0, 1e-5);
        CHECK(dl.amplitude == dp[1]);
    }
    /* measured: worst 8.6e-8 (relative to the entries' scale); one entry of d M^-1 1 % off: 6e-3 */
    printf("lobe tangent: worst error %.3g\n", worst);
    {
        ltc_lobe l, dl;
        ltc_error err;
        ltc_lobe_identity(&l);
        dl = l;
        CHECK(ltc_lobe_from_params_tangent(&l, NULL, 0.1f, 1, 1, 1, 0, 0, 0, 0, 0, 0, &err) == LTC_ERR_INVALID_ARG);
        CHECK(ltc_lobe_from_params_tangent(&l, &dl, 0.1f, 1, 0, 1, 0, 0, 0, 0, 0, 0, &err) == LTC_ERR_DEGENERATE);
        CHECK(ltc_lobe_from_params_tangent(&l, &dl, 0.1f, 1, 1, 1, 0, 0, 0, (float)NAN, 0, 0, &err) ==
              LTC_ERR_NOT_FINITE);
        CHECK(strstr(err.message, "derivative") != NULL);
        CHECK(l.m[0] == 1.0f && dl.m[0] == 1.0f); /* untouched on failure */
    }
}

/* ---- tangent moments against central differences of the double closed forms --------------------------- */

enum { T_ABOVE, T_ACROSS, T_BELOW, T_CLASSES };
static const char *const tri_class[T_CLASSES] = {"above", "across", "below"};

/* A random counter-clockwise triangle built in the lobe's cosine space (class: every vertex above its
 * horizon, some above, none), mapped to the lobe's frame by M; every vertex at least 0.02 from the horizon
 * there (so that no finite-difference step moves one across it). Returns the class actually made. */
static int lobe_space_tri(ltc_test_rng *r, const ltc_lobe *l, int cls, float v[3][3])
{
    double c[3], t1[3], t2[3], size = pow(10.0, urand(r, -1.7, 0.0)), ref[3] = {1.0, 0.0, 0.0}, md[9];
    int k, j, up = 0;
    for (k = 0; k < 9; k++)
        md[k] = (double)l->m[k];
    c[0] = urand(r, -1, 1), c[1] = urand(r, -1, 1);
    c[2] = cls == T_ABOVE ? urand(r, 0.3, 1.0) : cls == T_BELOW ? urand(r, -1.0, -0.3) : urand(r, -0.5, 0.5) * size;
    norm_d(c);
    t1[0] = c[1] * ref[2] - c[2] * ref[1], t1[1] = c[2] * ref[0] - c[0] * ref[2], t1[2] = c[0] * ref[1] - c[1] * ref[0];
    if (dot_d(t1, t1) < 1e-6)
        t1[0] = 0.0, t1[1] = 0.0, t1[2] = 1.0;
    norm_d(t1);
    t2[0] = c[1] * t1[2] - c[2] * t1[1], t2[1] = c[2] * t1[0] - c[0] * t1[2], t2[2] = c[0] * t1[1] - c[1] * t1[0];
    for (k = 0; k < 3; k++) {
        double a = 2 * PI_D * k / 3 + urand(r, -0.6, 0.6), q[3], w[3], qz, q2;
        for (j = 0; j < 3; j++)
            q[j] = c[j] + size * (cos(a) * t1[j] + sin(a) * t2[j]);
        mv_d(md, q, w);
        norm_d(w);
        for (j = 0; j < 3; j++)
            v[k][j] = (float)w[j];
        /* the horizon test on the float vertex, as the kernels see it (through the stored M^-1) */
        for (j = 0, qz = 0.0, q2 = 0.0; j < 3; j++) {
            double qj = (double)l->minv[3 * j] * (double)v[k][0] + (double)l->minv[3 * j + 1] * (double)v[k][1] +
                        (double)l->minv[3 * j + 2] * (double)v[k][2];
            q2 += qj * qj, qz = qj;
        }
        if (fabs(qz) < 0.02 * sqrt(q2))
            return -1;
        up += qz >= 0.0;
    }
    return up == 3 ? T_ABOVE : up == 0 ? T_BELOW : T_ACROSS;
}

/* the double closed forms at lobe + t dlobe (minv, m and amplitude moved independently) */
static void ref_moments_at(const ltc_lobe *l, const ltc_lobe *dl, double t, const double dv[3][3], double m[4])
{
    ltc__ref_lobe rl;
    int k;
    for (k = 0; k < 9; k++) {
        rl.minv[k] = (double)l->minv[k] + t * (double)dl->minv[k];
        rl.m[k] = (double)l->m[k] + t * (double)dl->m[k];
    }
    rl.amplitude = (double)l->amplitude + t * (double)dl->amplitude;
    ltc__ref_moments_closed(&rl, dv, LTC__MP_JAC, &m[0], &m[1]);
}

/* the rate at which the lobe-space vertices turn along dlobe: max_k |d normalize(M^-1 v_k)| */
static double vertex_rate(const ltc_lobe *l, const ltc_lobe *dl, const double dv[3][3])
{
    double mi[9], dmi[9], rate = 0.0;
    int k, j;
    for (j = 0; j < 9; j++)
        mi[j] = (double)l->minv[j], dmi[j] = (double)dl->minv[j];
    for (k = 0; k < 3; k++) {
        double q[3], dq[3], u[3], du[3], lq, ud;
        mv_d(mi, dv[k], q);
        mv_d(dmi, dv[k], dq);
        lq = sqrt(dot_d(q, q));
        for (j = 0; j < 3; j++)
            u[j] = q[j] / lq;
        ud = dot_d(u, dq);
        for (j = 0; j < 3; j++)
            du[j] = (dq[j] - u[j] * ud) / lq;
        rate = sqrt(dot_d(du, du)) > rate ? sqrt(dot_d(du, du)) : rate;
    }
    return rate;
}

/* 1 + |J|_F^2 of the size correction of Phi (include/ltcir/integrate.h), |J|_F^2 = (|M|_F^2 - |M^T w|^2) |M^-1 w|^2
 * for the direction w of Phi: |Phi| = |E| - (|E| - |mu|/pi) |J|_F^2 / 2 multiplies the rounding errors of E
 * and mu (a few ulps of the terms' scale) by up to that. It is large for slivers along the horizon of a sharp
 * lobe (|mu|/pi ~ |E|, |M mu| ~ m11 |mu|), where float phi and its derivative are that much less accurate than
 * e (in ltc_integrate_moments as here). */
static double phi_amplification(const ltc_lobe *l, const double phi[3])
{
    double w[3] = {phi[0], phi[1], phi[2]}, mf2 = 0.0, mtw[3], miw[3], md[9], mi[9];
    int k;
    if (!(dot_d(w, w) > 0.0))
        return 1.0;
    norm_d(w);
    for (k = 0; k < 9; k++)
        md[k] = (double)l->m[k], mi[k] = (double)l->minv[k], mf2 += md[k] * md[k];
    mtw[0] = md[0] * w[0] + md[3] * w[1] + md[6] * w[2];
    mtw[1] = md[1] * w[0] + md[4] * w[1] + md[7] * w[2];
    mtw[2] = md[2] * w[0] + md[5] * w[1] + md[8] * w[2];
    mv_d(mi, w, miw);
    return 1.0 + (mf2 - dot_d(mtw, mtw)) * dot_d(miw, miw);
}

typedef struct tangent_stats {
    int cases[T_CLASSES], skipped, significant;
    double worst_d, worst_out;
} tangent_stats;

/* One (lobe, direction, triangle) case: dout against central differences (step h and h/2, Richardson), out
 * against ltc_integrate_moments. */
static void check_tangent_case(const ltc_lobe *l, const ltc_lobe *dl, const float v[3][3], int cls, tangent_stats *st)
{
    ltc_moments out, dout, plain;
    ltc__ref_lobe rl;
    double dv[3][3], h, scale, dscale, rate, amp, m0[4], mp[4], mm[4], mp2[4], mm2[4], fd[4], fd2[4];
    float got[4], gotd[4];
    int k, j;
    for (k = 0; k < 3; k++)
        for (j = 0; j < 3; j++)
            dv[k][j] = (double)v[k][j];
    ltc_integrate_moments_tangent(l, dl, v, 0u, &out, &dout);
    ltc_integrate_moments(l, v, 0u, &plain);
    ltc__ref_lobe_of(&rl, l);
    scale = ltc__ref_sum_scale(&rl, (const double(*)[3])dv);
    rate = vertex_rate(l, dl, (const double(*)[3])dv);
    /* the derivative's natural size: the terms' scale times the rates of the vertices and the amplitude, and
     * of M (phi's direction) */
    dscale = scale * (rate + fabs((double)dl->amplitude / (double)l->amplitude) + (double)maxabs9(dl->m) / (double)maxabs9(l->m));
    got[0] = out.e, gotd[0] = dout.e;
    for (k = 0; k < 3; k++)
        got[1 + k] = out.phi[k], gotd[1 + k] = dout.phi[k];
    if (cls == T_BELOW) { /* nothing above the horizon: zeros, exactly */
        CHECK(out.e == 0.0f && dout.e == 0.0f && dout.phi[0] == 0.0f && dout.phi[1] == 0.0f && dout.phi[2] == 0.0f);
        CHECK(plain.e == 0.0f && out.phi[0] == 0.0f && out.phi[1] == 0.0f && out.phi[2] == 0.0f);
        st->cases[cls]++;
        return;
    }
    ref_moments_at(l, dl, 0.0, (const double(*)[3])dv, m0);
    amp = phi_amplification(l, &m0[1]);
    /* out: the forward moments to float rounding, e in units of the terms' scale, phi in those units times
     * the amplification (measured: worst 2.1e-7) */
    for (k = 0; k < 4; k++) {
        double e = fabs((double)got[k] - (double)(k ? plain.phi[k - 1] : plain.e)) / (scale * (k ? amp : 1.0));
        st->worst_out = e > st->worst_out ? e : st->worst_out;
        CHECK_MSG(e < 4e-6, "%s triangle: component %d: %.9g, ltc_integrate_moments %.9g (%.3g of the scale %.3g)",
                  tri_class[cls], k, (double)got[k], (double)(k ? plain.phi[k - 1] : plain.e), e, scale);
    }
    /* a step that turns the vertices by 1e-5 rad (the amplitude and M by 1e-5 of themselves) */
    h = 1e-5 / (rate + fabs((double)dl->amplitude / (double)l->amplitude) + (double)maxabs9(dl->m) / (double)maxabs9(l->m));
    ref_moments_at(l, dl, h, (const double(*)[3])dv, mp);
    ref_moments_at(l, dl, -h, (const double(*)[3])dv, mm);
    ref_moments_at(l, dl, 0.5 * h, (const double(*)[3])dv, mp2);
    ref_moments_at(l, dl, -0.5 * h, (const double(*)[3])dv, mm2);
    for (k = 0; k < 4; k++) {
        fd[k] = (mp[k] - mm[k]) / (2 * h);
        fd2[k] = (mp2[k] - mm2[k]) / h;
    }
    /* a kink inside the step (the clamp of |Phi| switching): the two differences disagree; skip */
    for (k = 0; k < 4; k++)
        if (fabs(fd[k] - fd2[k]) > 1e-6 * dscale) {
            st->skipped++;
            return;
        }
    for (k = 0; k < 4; k++) {
        double ref = (4 * fd2[k] - fd[k]) / 3, e = fabs((double)gotd[k] - ref) / (dscale * (k ? amp : 1.0));
        st->worst_d = e > st->worst_d ? e : st->worst_d;
        if (fabs(ref) > 1e-3 * dscale)
            st->significant++;
        /* measured: worst 2.2e-6 of dscale (phi: of dscale times the amplification). A 1 % error in d e gives
         * 7e-3; leaving out one term (the tangent of the horizon arc's solid angle, of |M|_F^2, of the
         * crossings) or a 1 % error in the slope of theta/sin theta fails as well */
        CHECK_MSG(e < 2e-5, "%s triangle: component %d: tangent %.9g, central differences %.9g (%.3g of scale %.3g)",
                  tri_class[cls], k, (double)gotd[k], ref, e, dscale);
    }
    st->cases[cls]++;
}

static void t_moments_tangent(void)
{
    static const float rough[] = {0.1f, 0.3f, 0.5f, 0.7f, 0.9f}, theta_deg[] = {0.0f, 20.0f, 45.0f, 65.0f, 80.0f};
    ltc_test_rng r = {2024};
    ltc_mapper mp;
    tangent_stats st;
    ltc_error err;
    size_t ri, ti;
    int k, rep, dir;
    memset(&st, 0, sizeof st);
    CHECK_MSG(ltc_mapper_init_mlp(&mp, NULL, &err) == LTC_OK, "%s", err.message);
    for (ri = 0; ri < sizeof rough / sizeof rough[0]; ri++)
        for (ti = 0; ti < sizeof theta_deg / sizeof theta_deg[0]; ti++) {
            ltc_lobe_params ml, dml;
            float th = theta_deg[ti] * (float)(PI_D / 180.0);
            CHECK(ltc_mapper_eval(&mp, th, rough[ri], &ml, &dml, &err) == LTC_OK);
            /* three directions: the mapper's d/d roughness, a random one in the parameters, and an arbitrary
             * one in (M^-1, M, amplitude) that need not keep M M^-1 = I */
            for (dir = 0; dir < 3; dir++) {
                ltc_lobe l, dl;
                float d[5];
                if (dir == 0) {
                    d[0] = dml.theta_t, d[1] = dml.amplitude, d[2] = dml.m11, d[3] = dml.m22, d[4] = dml.m31;
                } else {
                    d[0] = (float)urand(&r, -1, 1), d[1] = (float)urand(&r, -1, 1);
                    d[2] = (float)urand(&r, -1, 1) * ml.m11, d[3] = (float)urand(&r, -1, 1) * ml.m22;
                    d[4] = (float)urand(&r, -1, 1);
                }
                CHECK(ltc_lobe_from_params_tangent(&l, &dl, ml.theta_t, ml.amplitude, ml.m11, ml.m22, ml.m31, d[0],
                                                   d[1], d[2], d[3], d[4], &err) == LTC_OK);
                if (dir == 2) {
                    float smi = maxabs9(l.minv), sm = maxabs9(l.m);
                    for (k = 0; k < 9; k++) {
                        dl.minv[k] = (float)urand(&r, -1, 1) * smi;
                        dl.m[k] = (float)urand(&r, -1, 1) * sm;
                    }
                }
                for (rep = 0; rep < NREP(24); rep++) {
                    float v[3][3];
                    int want = rep % T_CLASSES, cls = lobe_space_tri(&r, &l, want, v);
                    if (cls < 0)
                        continue;
                    check_tangent_case(&l, &dl, (const float(*)[3])v, cls, &st);
                }
            }
        }
    printf("moments tangent: %d above, %d across, %d below the horizon, %d skipped (a kink within the step);\n"
           "  worst |tangent - central differences| %.3g of the derivative's scale (%d significant components);\n"
           "  worst |out - ltc_integrate_moments| %.3g of the terms' scale\n",
           st.cases[T_ABOVE], st.cases[T_ACROSS], st.cases[T_BELOW], st.skipped, st.worst_d, st.significant,
           st.worst_out);
    /* the test is not vacuous: every class is hit often, few cases are skipped, most derivatives are large */
    CHECK(st.cases[T_ABOVE] > NREP(400) && st.cases[T_ACROSS] > NREP(250) && st.cases[T_BELOW] > NREP(400));
    CHECK(st.skipped < (st.cases[T_ABOVE] + st.cases[T_ACROSS]) / 50);
    CHECK(st.significant > 3 * (st.cases[T_ABOVE] + st.cases[T_ACROSS]));
}
#endif

/* ---- world frame, one-sided rule, bad input ------------------------------------------------------------ */

static void t_moments_tangent_rules(void)
{
    ltc_lobe l, dl, lw, dlw;
    ltc_moments out, dout, out2, dout2, plain;
    float frame[9], v[3][3] = {{0.1f, -0.3f, 0.9f}, {0.4f, 0.2f, 0.85f}, {-0.2f, 0.35f, 0.9f}}, vw[3][3], cw[3][3];
    static const float n[3] = {0.2f, -0.1f, 0.97f}, view[3] = {0.6f, 0.3f, 0.7f};
    int k, j;
    CHECK(ltc_lobe_from_params_tangent(&l, &dl, 0.7f, 0.9f, 0.2f, 0.25f, 0.05f, 0.3f, -0.2f, 0.1f, 0.05f, 0.2f, NULL) ==
          LTC_OK);
    ltc_integrate_moments_tangent(&l, &dl, (const float(*)[3])v, 0u, &out, &dout);
    CHECK(out.e > 0.0f && dout.e != 0.0f && dout.phi[0] != 0.0f);
    /* world frame: lobe and tangent through ltc_lobe_to_world, triangle through frame^T: the same moments
     * (phi rotated) -- the tangent transforms like the lobe */
    CHECK(ltc_shading_frame(n, view, frame, NULL) == LTC_OK);
    ltc_lobe_to_world(&l, frame, &lw);
    ltc_lobe_to_world(&dl, frame, &dlw);
    for (k = 0; k < 3; k++)
        for (j = 0; j < 3; j++)
            vw[k][j] = frame[j] * v[k][0] + frame[3 + j] * v[k][1] + frame[6 + j] * v[k][2];
    ltc_integrate_moments_tangent(&lw, &dlw, (const float(*)[3])vw, 0u, &out2, &dout2);
    CHECK_NEAR(out2.e, out.e, 1e-6, 1e-5);
    CHECK_NEAR(dout2.e, dout.e, 1e-6, 1e-5);
    for (j = 0; j < 3; j++) {
        float rot = frame[j] * dout.phi[0] + frame[3 + j] * dout.phi[1] + frame[6 + j] * dout.phi[2];
        CHECK_NEAR(dout2.phi[j], rot, 1e-6, 1e-4);
    }
    /* one-sided: the clockwise triangle gives zeros; two-sided its mirror moments */
    for (k = 0; k < 3; k++)
        for (j = 0; j < 3; j++)
            cw[k][j] = v[2 - k][j];
    ltc_integrate_moments_tangent(&l, &dl, (const float(*)[3])cw, 0u, &out2, &dout2);
    CHECK(out2.e == 0.0f && dout2.e == 0.0f && dout2.phi[0] == 0.0f && dout2.phi[1] == 0.0f && dout2.phi[2] == 0.0f);
    ltc_integrate_moments_tangent(&l, &dl, (const float(*)[3])cw, LTC_INT_TWO_SIDED, &out2, &dout2);
    ltc_integrate_moments(&l, (const float(*)[3])cw, LTC_INT_TWO_SIDED, &plain);
    CHECK_NEAR(out2.e, plain.e, 0.0, 1e-5);
    CHECK_NEAR(dout2.e, dout.e, 1e-7, 1e-5);
    for (j = 0; j < 3; j++)
        CHECK_NEAR(dout2.phi[j], dout.phi[j], 1e-7, 1e-4);
    /* a vertex crossing the lobe's horizon (theta_t moving): the clipped polygon changes, the derivative stays
     * continuous (measured: de and dphi change by 1 % between 1e-3 on either side, as they do between 1e-3
     * and 3e-3 on one side) */
    {
        float vc[3][3] = {{1.0f, 0.0f, 0.3f}, {0.3f, 0.5f, 1.0f}, {0.2f, -0.5f, 1.0f}}, tc = -2.0f, t;
        ltc_lobe lc, dlc;
        ltc_moments ob, db, oa, da;
        for (t = -1.5f; t < 1.5f; t += 1e-5f) { /* where vertex 0 leaves the upper side (z0 = 0) */
            CHECK(ltc_lobe_from_params(&lc, t, 1.0f, 0.3f, 0.4f, 0.1f, NULL) == LTC_OK);
            if (lc.minv[6] + 0.3f * lc.minv[8] < 0.0f) {
                tc = t;
                break;
            }
        }
        CHECK(tc > -1.5f);
        CHECK(ltc_lobe_from_params_tangent(&lc, &dlc, tc - 1e-3f, 1.0f, 0.3f, 0.4f, 0.1f, 1.0f, 0, 0, 0, 0, NULL) == LTC_OK);
        ltc_integrate_moments_tangent(&lc, &dlc, (const float(*)[3])vc, 0u, &ob, &db);
        CHECK(ltc_lobe_from_params_tangent(&lc, &dlc, tc + 1e-3f, 1.0f, 0.3f, 0.4f, 0.1f, 1.0f, 0, 0, 0, 0, NULL) == LTC_OK);
        ltc_integrate_moments_tangent(&lc, &dlc, (const float(*)[3])vc, 0u, &oa, &da);
        CHECK(ob.e > 0.1f && db.e < -0.5f);
        CHECK_NEAR(da.e, db.e, 0.0, 0.02);
        for (k = 0; k < 3; k++)
            CHECK_NEAR(da.phi[k], db.phi[k], 1e-3, 0.02);
    }
    /* a zero-rate tangent: zero derivatives, the moments still there */
    memset(&dlw, 0, sizeof dlw);
    ltc_integrate_moments_tangent(&l, &dlw, (const float(*)[3])v, 0u, &out2, &dout2);
    CHECK(out2.e == out.e && dout2.e == 0.0f && dout2.phi[0] == 0.0f && dout2.phi[1] == 0.0f && dout2.phi[2] == 0.0f);
    /* bad input: zeros, never NaN */
    {
        ltc_lobe bad = dl;
        float vz[3][3];
        memcpy(vz, v, sizeof vz);
        bad.minv[4] = (float)NAN;
        out2.e = dout2.e = 7.0f;
        ltc_integrate_moments_tangent(&l, &bad, (const float(*)[3])v, 0u, &out2, &dout2);
        CHECK(out2.e == 0.0f && dout2.e == 0.0f && dout2.phi[2] == 0.0f);
        bad = dl, bad.amplitude = (float)INFINITY;
        ltc_integrate_moments_tangent(&l, &bad, (const float(*)[3])v, 0u, &out2, &dout2);
        CHECK(out2.e == 0.0f && dout2.e == 0.0f);
        bad = l, bad.m[0] = (float)NAN;
        ltc_integrate_moments_tangent(&bad, &dl, (const float(*)[3])v, 0u, &out2, &dout2);
        CHECK(out2.e == 0.0f && dout2.phi[0] == 0.0f);
        vz[1][0] = vz[1][1] = vz[1][2] = 0.0f; /* a zero vertex */
        ltc_integrate_moments_tangent(&l, &dl, (const float(*)[3])vz, 0u, &out2, &dout2);
        CHECK(out2.e == 0.0f && dout2.e == 0.0f);
        vz[1][0] = (float)NAN;
        ltc_integrate_moments_tangent(&l, &dl, (const float(*)[3])vz, 0u, &out2, &dout2);
        CHECK(out2.e == 0.0f && dout2.e == 0.0f);
        ltc_integrate_moments_tangent(NULL, &dl, (const float(*)[3])v, 0u, &out2, &dout2);
        CHECK(out2.e == 0.0f && dout2.e == 0.0f);
        ltc_integrate_moments_tangent(&l, &dl, (const float(*)[3])v, 0u, &out2, NULL); /* no crash, zeros */
        CHECK(out2.e == 0.0f);
        /* huge and tiny (but finite) vertices: the same moments as unit ones (power-of-two prescaling) */
        for (k = 0; k < 3; k++)
            for (j = 0; j < 3; j++)
                vz[k][j] = v[k][j] * 1e-30f;
        ltc_integrate_moments_tangent(&l, &dl, (const float(*)[3])vz, 0u, &out2, &dout2);
        CHECK_NEAR(out2.e, out.e, 0.0, 1e-5);
        CHECK_NEAR(dout2.e, dout.e, 0.0, 1e-5);
        for (k = 0; k < 3; k++)
            for (j = 0; j < 3; j++)
                vz[k][j] = v[k][j] * 1e30f;
        ltc_integrate_moments_tangent(&l, &dl, (const float(*)[3])vz, 0u, &out2, &dout2);
        CHECK_NEAR(dout2.phi[1], dout.phi[1], 1e-9, 1e-5);
    }
}

/* ---- the shaded point's roughness derivative against central differences of ltc_shade_point ------------ */

static unsigned char mem_raw[(1 << 20) + 64];

static void shade_setup(ltc_arena *a, ltc_mapper *mp, ltc_light_mesh *mesh, unsigned subdiv)
{
    ltc_error err;
    ltc_arena_init(a, ltc_test_align64(mem_raw), 1u << 20);
    CHECK_MSG(ltc_mapper_init_mlp(mp, NULL, &err) == LTC_OK, "%s", err.message);
    CHECK_MSG(ltc_light_icosphere(mesh, subdiv, LTC_GRADATION_AFFINE, studio_radiance, NULL, a, &err) == LTC_OK, "%s",
              err.message);
}

/* the terms (specular, fresnel a, b) and rgb of ltc_shade_point_visible at roughness r, in double */
static void shade_at(const ltc_mapper *mp, const ltc_light_mesh *mesh, const float n[3], const float v[3],
                     ltc_surface m, double r, const uint8_t *vis, ltc_arena *a, double out[8])
{
    ltc_brdf_terms t;
    float rgb[3];
    int ch;
    m.roughness = (float)r;
    CHECK(ltc_shade_point_visible(mp, mesh, LTC_SIMD_SCALAR, n, v, &m, vis, a, rgb, &t, NULL) == LTC_OK);
    for (ch = 0; ch < 3; ch++)
        out[ch] = (double)t.specular[ch], out[5 + ch] = (double)rgb[ch];
    out[3] = (double)t.fresnel_a, out[4] = (double)t.fresnel_b;
}

/* the same eight quantities' roughness derivatives from ltc_shade_point_droughness and ltc_brdf_rgb_gradient */
static void droughness_at(const ltc_mapper *mp, const ltc_light_mesh *mesh, const float n[3], const float v[3],
                          ltc_surface m, double r, const uint8_t *vis, double out[8])
{
    ltc_brdf_terms t, dt;
    float rgb[3], d_rgb[5][3];
    int ch;
    m.roughness = (float)r;
    CHECK(ltc_shade_point_droughness(mp, mesh, n, v, &m, vis, &t, &dt, NULL) == LTC_OK);
    ltc_brdf_rgb_gradient(&t, &dt, &m, rgb, d_rgb);
    for (ch = 0; ch < 3; ch++)
        out[ch] = (double)dt.specular[ch], out[5 + ch] = (double)d_rgb[3][ch];
    out[3] = (double)dt.fresnel_a, out[4] = (double)dt.fresnel_b;
}

/* A float roughness r + k h, as a double (the steps are taken in float, then measured exactly). */

#define NSIMP 32 /* Simpson intervals of the integrated-derivative check (16 leave 3e-3 of the variation) */
static double rough_step(float r, double kh)
{
    return (double)(float)((double)r + kh);
}

static void t_shade_droughness(void)
{
    static const float rough[] = {0.15f, 0.3f, 0.5f, 0.8f};
    static const float points[][2][3] = {
        {{0.0f, 0.0f, 1.0f}, {0.0f, 0.0f, 1.0f}},      {{0.0f, 0.0f, 1.0f}, {0.5f, 0.0f, 0.8f}},
        {{0.0f, 0.3f, 0.95f}, {0.5f, -0.2f, 0.8f}},    {{0.3f, -0.5f, 0.8f}, {-0.2f, -0.6f, 0.7f}},
        {{-0.6f, 0.2f, 0.77f}, {0.2f, 0.9f, 0.35f}},   {{0.1f, 0.1f, 0.99f}, {1.0f, 0.0f, 0.12f}},
    };
    static uint8_t vis[320];
    ltc_arena a;
    ltc_mapper mp;
    ltc_light_mesh mesh;
    double worst_cd[3] = {0.0, 0.0, 0.0}, worst_int[3] = {0.0, 0.0, 0.0}, worst_terms = 0.0;
    size_t pi, ri, i;
    int use_vis, ch, k, nchecked = 0;
    shade_setup(&a, &mp, &mesh, 2);
    for (i = 0; i < mesh.triangle_count; i++) /* partly hidden triangles, some fully */
        vis[i] = (uint8_t)(i % 5 == 0 ? 0 : 40 + (i * 37) % 216);
    for (use_vis = 0; use_vis < 2; use_vis++)
        for (pi = 0; pi < sizeof points / sizeof points[0]; pi++)
            for (ri = 0; ri < sizeof rough / sizeof rough[0]; ri++) {
                const float *n = points[pi][0], *v = points[pi][1];
                const uint8_t *vrow = use_vis ? vis : NULL;
                ltc_surface m = {{0.8f, 0.5f, 0.2f}, 0.0f, 0.3f};
                ltc_brdf_terms t, dt, tp;
                float rgb_plain[3];
                double got[8], size[8], p1[8], m1[8], p2[8], m2[8], h, H, x0, x1, dsum[8], dabs[8], f0[8], f1[8];
                ltc_error err;
                int j;
                m.roughness = rough[ri];
                CHECK_MSG(ltc_shade_point_droughness(&mp, &mesh, n, v, &m, vrow, &t, &dt, &err) == LTC_OK, "%s",
                          err.message);
                CHECK(ltc_shade_point_visible(&mp, &mesh, ltc_simd_best(), n, v, &m, vrow, &a, rgb_plain, &tp, NULL) ==
                      LTC_OK);
                /* the terms: diffuse bit for bit, specular to float rounding (measured: worst 4.5e-6 relative;
                 * the batch kernels' polynomial and the per-triangle cancellation, summed over 320 triangles) */
                CHECK(memcmp(t.diffuse, tp.diffuse, sizeof t.diffuse) == 0);
                CHECK(t.fresnel_a == tp.fresnel_a && t.fresnel_b == tp.fresnel_b);
                CHECK(dt.diffuse[0] == 0.0f && dt.diffuse[1] == 0.0f && dt.diffuse[2] == 0.0f);
                for (ch = 0; ch < 3; ch++) {
                    double e = fabs((double)t.specular[ch] - (double)tp.specular[ch]) / fabs((double)tp.specular[ch]);
                    worst_terms = e > worst_terms ? e : worst_terms;
                    CHECK_NEAR(t.specular[ch], tp.specular[ch], 0.0, 1e-5);
                }
                droughness_at(&mp, &mesh, n, v, m, (double)m.roughness, vrow, got);
                /* (1) central differences with Richardson extrapolation, steps h and h/2. Each float shading has
                 * a relative error of a few 1e-6 (above), which the differences divide by the step: h = 0.02
                 * (0.1 r for small r, where the lobe changes faster) keeps that near 5e-4 */
                h = 0.1 * (double)m.roughness < 0.02 ? 0.1 * (double)m.roughness : 0.02;
                shade_at(&mp, &mesh, n, v, m, rough_step(m.roughness, h), vrow, &a, p1);
                shade_at(&mp, &mesh, n, v, m, rough_step(m.roughness, -h), vrow, &a, m1);
                shade_at(&mp, &mesh, n, v, m, rough_step(m.roughness, h / 2), vrow, &a, p2);
                shade_at(&mp, &mesh, n, v, m, rough_step(m.roughness, -h / 2), vrow, &a, m2);
                for (k = 0; k < 8; k++) {
                    double d1 = (p1[k] - m1[k]) / (rough_step(m.roughness, h) - rough_step(m.roughness, -h));
                    double d2 = (p2[k] - m2[k]) / (rough_step(m.roughness, h / 2) - rough_step(m.roughness, -h / 2));
                    double fd = (4 * d2 - d1) / 3, e;
                    int g = k < 3 ? 0 : k < 5 ? 1 : 2; /* specular, Fresnel, rgb */
                    size[k] = g == 1 ? 1.0 : fabs(k < 3 ? (double)t.specular[k] : (double)rgb_plain[k - 5]);
                    e = fabs(got[k] - fd) / (size[k] + fabs(fd));
                    worst_cd[g] = e > worst_cd[g] ? e : worst_cd[g];
                    /* measured: worst 3.0e-4 (specular), 1.4e-4 (Fresnel), 3.6e-4 (rgb); d specular 1 % off
                     * gives 7.4e-3, d fresnel_a 1 % off 5.7e-3 */
                    CHECK_MSG(e < 2.5e-3, "point %zu roughness %.2f vis %d: quantity %d: derivative %.7g, differences %.7g",
                              pi, (double)m.roughness, use_vis, k, got[k], fd);
                }
                /* (2) the derivative integrated over [r - H, r + H] (Simpson, NSIMP intervals) against the change of
                 * the shaded values there: the shading's rounding enters once, not divided by a small step */
                H = (double)m.roughness / 3 < 0.04 ? (double)m.roughness / 3 : 0.04;
                x0 = rough_step(m.roughness, -H), x1 = rough_step(m.roughness, H);
                for (k = 0; k < 8; k++)
                    dsum[k] = dabs[k] = 0.0;
                for (j = 0; j <= NSIMP; j++) {
                    double d[8], w = j == 0 || j == NSIMP ? 1.0 : j % 2 ? 4.0 : 2.0;
                    droughness_at(&mp, &mesh, n, v, m, x0 + (x1 - x0) * j / NSIMP, vrow, d);
                    for (k = 0; k < 8; k++) {
                        dsum[k] += w * d[k] * (x1 - x0) / (3 * NSIMP);
                        dabs[k] += w * fabs(d[k]) * (x1 - x0) / (3 * NSIMP);
                    }
                }
                shade_at(&mp, &mesh, n, v, m, x0, vrow, &a, f0);
                shade_at(&mp, &mesh, n, v, m, x1, vrow, &a, f1);
                for (k = 0; k < 8; k++) {
                    int g = k < 3 ? 0 : k < 5 ? 1 : 2;
                    /* relative to the integral of |derivative| (the variation; a wrong derivative's error scales
                     * with it) plus the shading's rounding */
                    double diff = f1[k] - f0[k], e = fabs(dsum[k] - diff) / (dabs[k] + 2e-5 * size[k]);
                    worst_int[g] = e > worst_int[g] ? e : worst_int[g];
                    /* measured: worst 1.3e-3 (specular), 3.1e-4 (Fresnel), 1.4e-3 (rgb), where a small variation
                     * (1e-3 of the value) meets the shading's rounding; d specular 1 % off gives 0.1, d fresnel_a
                     * 1 % off 1e-2 (Fresnel) and 0.09 (rgb), one entry of d M^-1 1 % off 5e-3 */
                    CHECK_MSG(e < 3e-3, "point %zu roughness %.2f vis %d: quantity %d: integrated derivative %.7g, "
                              "change %.7g", pi, (double)m.roughness, use_vis, k, dsum[k], diff);
                }
                (void)dt;
                nchecked++;
            }
    printf("shade droughness: %d points; terms' specular vs ltc_shade_point_visible: worst %.3g relative\n"
           "  central differences: worst %.3g (specular), %.3g (Fresnel), %.3g (rgb) of the quantity's size\n"
           "  integrated derivative vs change over r +- min(0.04, r/3): worst %.3g, %.3g, %.3g of the variation\n",
           nchecked, worst_terms, worst_cd[0], worst_cd[1], worst_cd[2], worst_int[0], worst_int[1], worst_int[2]);
    /* from below the surface: zeros */
    {
        static const float n[3] = {0.0f, 0.0f, 1.0f}, v[3] = {0.3f, 0.0f, -0.5f};
        ltc_surface m = {{0.8f, 0.5f, 0.2f}, 0.4f, 0.3f};
        ltc_brdf_terms t, dt;
        memset(&dt, 0x7f, sizeof dt);
        CHECK(ltc_shade_point_droughness(&mp, &mesh, n, v, &m, NULL, &t, &dt, NULL) == LTC_OK);
        CHECK(t.specular[0] == 0.0f && dt.specular[0] == 0.0f && dt.fresnel_a == 0.0f && t.diffuse[2] == 0.0f);
    }
}

/* ---- the rgb Jacobian against central differences of the shade formula -------------------------------- */

/* rgb of shade.h's formula in double, the terms moved linearly in roughness from r0: t + (r - r0) dt */
static void rgb_formula(const ltc_brdf_terms *t, const ltc_brdf_terms *dt, double r0, const double p[5],
                        double rgb[3])
{
    double dr = p[3] - r0, m = p[4], fa = (double)t->fresnel_a + dr * (double)dt->fresnel_a;
    double fb = (double)t->fresnel_b + dr * (double)dt->fresnel_b;
    int c;
    for (c = 0; c < 3; c++) {
        double b = p[c], f0 = 0.04 * (1 - m) + b * m;
        double dif = (double)t->diffuse[c] + dr * (double)dt->diffuse[c];
        double spec = (double)t->specular[c] + dr * (double)dt->specular[c];
        rgb[c] = (1 - m) * b * dif + (f0 * fa + (1 - f0) * fb) * spec;
    }
}

static void t_rgb_gradient(void)
{
    ltc_test_rng r = {7};
    double worst = 0.0;
    int i, j, c;
    for (i = 0; i < NREP(2000); i++) {
        ltc_brdf_terms t, dt;
        ltc_surface m;
        float rgb[3], d_rgb[5][3];
        double p[5], rgbd[3];
        for (c = 0; c < 3; c++) {
            t.diffuse[c] = (float)urand(&r, 0, 2), t.specular[c] = (float)urand(&r, 0, 2);
            dt.diffuse[c] = i % 2 ? 0.0f : (float)urand(&r, -1, 1); /* the helper takes any dt */
            dt.specular[c] = (float)urand(&r, -3, 3);
            m.base_color[c] = (float)urand(&r, 0, 1);
        }
        t.fresnel_a = (float)urand(&r, 0.2, 1), t.fresnel_b = t.fresnel_a * (float)urand(&r, 0, 0.5);
        dt.fresnel_a = (float)urand(&r, -1, 1), dt.fresnel_b = (float)urand(&r, -1, 1);
        m.roughness = (float)urand(&r, 0, 1), m.metallic = i % 3 == 0 ? (float)(i % 2) : (float)urand(&r, 0, 1);
        ltc_brdf_rgb_gradient(&t, &dt, &m, rgb, d_rgb);
        for (c = 0; c < 3; c++)
            p[c] = (double)m.base_color[c];
        p[3] = (double)m.roughness, p[4] = (double)m.metallic;
        rgb_formula(&t, &dt, p[3], p, rgbd);
        for (c = 0; c < 3; c++)
            CHECK_NEAR(rgb[c], rgbd[c], 1e-6, 1e-6);
        for (j = 0; j < 5; j++) {
            double pp[5], pm[5], rp[3], rm[3], h = 1e-3;
            memcpy(pp, p, sizeof p);
            memcpy(pm, p, sizeof p);
            pp[j] += h, pm[j] -= h;
            rgb_formula(&t, &dt, p[3], pp, rp);
            rgb_formula(&t, &dt, p[3], pm, rm);
            for (c = 0; c < 3; c++) {
                /* the formula is quadratic in each parameter: central differences are exact up to rounding
                 * (measured: worst 3.5e-7 relative to the channel's size; dF0/dm = base - 0.0404 instead of
                 * - 0.04 gives 6.8e-3) */
                double fd = (rp[c] - rm[c]) / (2 * h), size = fabs(rgbd[c]) + fabs(fd) + 1e-3;
                double e = fabs((double)d_rgb[j][c] - fd) / size;
                worst = e > worst ? e : worst;
                CHECK_MSG(e < 1e-5, "case %d: d rgb[%d] / d p%d: %.9g, differences %.9g", i, c, j, (double)d_rgb[j][c],
                          fd);
            }
        }
    }
    printf("rgb gradient: worst error %.3g of the channel's size\n", worst);
    /* rgb is ltc_shade_point's, bit for bit, from its own terms */
    {
        ltc_arena a;
        ltc_mapper mp;
        ltc_light_mesh mesh;
        static const float n[3] = {0.0f, 0.3f, 0.95f}, v[3] = {0.5f, -0.2f, 0.8f};
        ltc_surface m = {{0.7f, 0.5f, 0.3f}, 0.35f, 0.4f};
        ltc_brdf_terms t, dt;
        float rgb[3], mine[3], d_rgb[5][3];
        shade_setup(&a, &mp, &mesh, 1);
        CHECK(ltc_shade_point(&mp, &mesh, ltc_simd_best(), n, v, &m, &a, rgb, &t, NULL) == LTC_OK);
        memset(&dt, 0, sizeof dt);
        ltc_brdf_rgb_gradient(&t, &dt, &m, mine, d_rgb);
        CHECK(memcmp(rgb, mine, sizeof rgb) == 0);
        CHECK(d_rgb[0][1] == 0.0f && d_rgb[2][0] == 0.0f); /* base_j moves channel j only */
        ltc_brdf_rgb_gradient(NULL, &dt, &m, mine, d_rgb); /* NULL: nothing written, no crash */
    }
}

/* ---- bad input: the statuses and messages of ltc_shade_point ------------------------------------------- */

static void t_droughness_bad_input(void)
{
    ltc_arena a;
    ltc_mapper mp, none;
    ltc_light_mesh mesh;
    ltc_error err;
    float n[3] = {0, 0, 1}, v[3] = {0, 0.5f, 1}, z[3] = {0, 0, 0}, bad[3] = {0, (float)NAN, 1};
    ltc_surface m = {{0.5f, 0.5f, 0.5f}, 0.4f, 0.0f};
    ltc_brdf_terms t, dt;
    shade_setup(&a, &mp, &mesh, 1);
    CHECK(ltc_shade_point_droughness(&mp, &mesh, bad, v, &m, NULL, &t, &dt, &err) == LTC_ERR_NOT_FINITE);
    CHECK_MSG(strstr(err.message, "shade point droughness: normal") != NULL, "%s", err.message);
    CHECK(ltc_shade_point_droughness(&mp, &mesh, n, z, &m, NULL, &t, &dt, &err) == LTC_ERR_DEGENERATE);
    CHECK(strstr(err.message, "view") != NULL);
    m.roughness = 1.5f;
    CHECK(ltc_shade_point_droughness(&mp, &mesh, n, v, &m, NULL, &t, &dt, &err) == LTC_ERR_INVALID_ARG);
    CHECK(strstr(err.message, "material outside") != NULL);
    m.roughness = (float)NAN;
    CHECK(ltc_shade_point_droughness(&mp, &mesh, n, v, &m, NULL, &t, &dt, &err) == LTC_ERR_NOT_FINITE);
    m.roughness = 0.4f;
    CHECK(ltc_shade_point_droughness(NULL, &mesh, n, v, &m, NULL, &t, &dt, &err) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_shade_point_droughness(&mp, &mesh, n, v, &m, NULL, &t, NULL, &err) == LTC_ERR_INVALID_ARG);
    CHECK(strstr(err.message, "NULL") != NULL);
    CHECK(ltc_shade_point_droughness(&mp, &mesh, n, v, &m, NULL, NULL, &dt, &err) == LTC_OK); /* terms optional */
    memset(&none, 0, sizeof none);
    CHECK(ltc_shade_point_droughness(&none, &mesh, n, v, &m, NULL, &t, &dt, &err) == LTC_ERR_STATE);
    /* the ends of the roughness range are accepted (the mapper's derivatives of the unclamped formulas) */
    m.roughness = 0.0f;
    CHECK(ltc_shade_point_droughness(&mp, &mesh, n, v, &m, NULL, &t, &dt, &err) == LTC_OK);
    m.roughness = 1.0f;
    CHECK(ltc_shade_point_droughness(&mp, &mesh, n, v, &m, NULL, &t, &dt, &err) == LTC_OK);
    CHECK(dt.specular[0] - dt.specular[0] == 0.0f);
}

#ifdef LTC_CORE_DOUBLE
#  define REF_CASES {"lobe_tangent", t_lobe_tangent}, {"moments_tangent", t_moments_tangent},
#else
#  define REF_CASES
#endif

LTC_TEST_MAIN(REF_CASES{"moments_tangent_rules", t_moments_tangent_rules}, {"shade_droughness", t_shade_droughness},
              {"rgb_gradient", t_rgb_gradient}, {"droughness_bad_input", t_droughness_bad_input})
