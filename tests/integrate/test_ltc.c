/* tests/integrate/test_ltc.c -- the LTC lobe type: normalisation, the mapper's sign convention, the LUT's
 * packed layout, sampling density, bad input. */
#include "ltcir/ltc.h"
#include "ltc_test.h"

#define PI_D 3.14159265358979323846
#ifdef LTC_TEST_SMALL
#define GRID 1 /* bare metal under emulation: coarser grids, fewer samples */
#else
#define GRID 4
#endif

/* Midpoint quadrature of amplitude*D over the whole sphere on an (cos theta, phi) grid: equal-area cells. */
static double sphere_integral(const ltc_lobe *l, int nt, int np)
{
    double s = 0.0;
    int i, j;
    for (i = 0; i < nt; i++) {
        double z = -1.0 + 2.0 * (i + 0.5) / nt, r = sqrt(1.0 - z * z);
        for (j = 0; j < np; j++) {
            double p = 2.0 * PI_D * (j + 0.5) / np;
            s += ltc_lobe_eval(l, (float)(r * cos(p)), (float)(r * sin(p)), (float)z);
        }
    }
    return s * 4.0 * PI_D / ((double)nt * np);
}

static void t_normalised(void)
{
    ltc_lobe l;
    ltc_error e = {0};
    /* moderately wide lobes, where a 1200x2400 grid resolves D to better than 1e-3 */
    static const float states[][5] = {
        {0.0f, 1.0f, 1.0f, 1.0f, 0.0f}, {0.5f, 0.7f, 0.6f, 0.5f, 0.1f}, {1.0f, 1.3f, 0.8f, 0.7f, -0.2f},
        {-0.3f, 2.0f, 0.5f, 0.9f, 0.3f}};
    size_t k;
    ltc_lobe_identity(&l);
    CHECK_NEAR(sphere_integral(&l, 150 * GRID, 300 * GRID), 1.0, 1e-4, 0.0);
    for (k = 0; k < sizeof states / sizeof states[0]; k++) {
        const float *s = states[k];
        CHECK(ltc_lobe_from_params(&l, s[0], s[1], s[2], s[3], s[4], &e) == LTC_OK);
        CHECK_NEAR(sphere_integral(&l, 300 * GRID, 600 * GRID), s[1], 0.0, 2e-3);
    }
}

static void t_params_lean(void)
{
    /* typical specular states: theta_t ~ theta, narrow lobes. The maximum of D over a fine grid must be in
     * the -x half, and close to the axis M z = (-sin t, 0, cos t). */
    static const float states[][4] = {{0.6f, 0.2f, 0.25f, 0.0f}, {0.9f, 0.3f, 0.35f, 0.05f},
                                      {0.3f, 0.1f, 0.1f, -0.02f}, {1.2f, 0.4f, 0.5f, 0.1f}};
    size_t k;
    for (k = 0; k < sizeof states / sizeof states[0]; k++) {
        ltc_lobe l;
        double best = -1.0, bx = 0, bz = 0;
        int i, j;
        CHECK(ltc_lobe_from_params(&l, states[k][0], 1.0f, states[k][1], states[k][2], states[k][3], NULL) ==
              LTC_OK);
        for (i = 0; i < 100 * GRID; i++) {
            double th = 0.5 * PI_D * (i + 0.5) / (100 * GRID);
            for (j = 0; j < 200 * GRID; j++) {
                double p = 2.0 * PI_D * j / (200 * GRID);
                double x = sin(th) * cos(p), y = sin(th) * sin(p), z = cos(th);
                double d = ltc_lobe_d(&l, (float)x, (float)y, (float)z);
                if (d > best)
                    best = d, bx = x, bz = z;
            }
        }
        CHECK_MSG(bx < 0.0, "state %u: max at x=%g", (unsigned)k, bx);
        CHECK_MSG(fabs(atan2(-bx, bz) - states[k][0]) < 0.35, "state %u: max at polar %g vs theta_t %g",
                  (unsigned)k, atan2(-bx, bz), (double)states[k][0]);
        /* the axis itself */
        CHECK_NEAR(l.m[2], -sin(states[k][0]), 1e-6, 0.0);
        CHECK_NEAR(l.m[8], cos(states[k][0]), 1e-6, 0.0);
    }
}

static void t_lut_layout(void)
{
    const float packed[4] = {0.8f, 0.15f, -0.3f, 1.1f}; /* a, b, c, d */
    ltc_lobe l;
    float p[9];
    int r, c, k;
    CHECK(ltc_lobe_from_lut(&l, packed, 0.9f, NULL) == LTC_OK);
    /* M^-1 = [[a,0,c],[0,1,0],[b,0,d]] row-major */
    CHECK(l.minv[0] == 0.8f && l.minv[2] == -0.3f && l.minv[6] == 0.15f && l.minv[8] == 1.1f);
    CHECK(l.minv[4] == 1.0f && l.minv[1] == 0.0f && l.minv[3] == 0.0f && l.minv[5] == 0.0f && l.minv[7] == 0.0f);
    CHECK_NEAR(l.det_minv, fabs(0.8 * 1.1 - (-0.3) * 0.15), 1e-6, 0.0);
    CHECK(l.amplitude == 0.9f);
    for (r = 0; r < 3; r++)
        for (c = 0; c < 3; c++) {
            p[3 * r + c] = 0.0f;
            for (k = 0; k < 3; k++)
                p[3 * r + c] += l.m[3 * r + k] * l.minv[3 * k + c];
            CHECK_NEAR(p[3 * r + c], r == c ? 1.0 : 0.0, 1e-6, 0.0);
        }
}

static void t_sample_pdf(void)
{
    /* The density returned by sampling must be the density of the samples: histogram the samples over a
     * coarse equal-area grid and compare with the quadrature of D over each cell (a chi-square-like test). */
    enum { NT = 16, NP = 32, NS = 100000 * GRID };
    static double hist[NT][NP];
    ltc_lobe l;
    ltc_test_rng rng = {7};
    int i, j, s, bad = 0;
    CHECK(ltc_lobe_from_params(&l, 0.7f, 1.0f, 0.5f, 0.6f, 0.15f, NULL) == LTC_OK);
    memset(hist, 0, sizeof hist);
    for (s = 0; s < NS; s++) {
        float w[3], pdf = ltc_lobe_sample(&l, (float)ltc_test_uniform(&rng), (float)ltc_test_uniform(&rng), w);
        double ph = atan2(w[1], w[0]);
        CHECK_NEAR(w[0] * w[0] + w[1] * w[1] + w[2] * w[2], 1.0, 1e-5, 0.0);
        if (s < 2000)
            CHECK_NEAR(pdf, ltc_lobe_d(&l, w[0], w[1], w[2]), 0.0, 1e-5);
        i = (int)((w[2] + 1.0) * 0.5 * NT);
        j = (int)((ph < 0 ? ph + 2 * PI_D : ph) / (2 * PI_D) * NP);
        hist[i < NT ? i : NT - 1][j < NP ? j : NP - 1] += 1.0;
    }
    for (i = 0; i < NT; i++)
        for (j = 0; j < NP; j++) {
            /* expected mass of the cell: 8x8 sub-quadrature */
            double m = 0.0, expect, sd;
            int a, b;
            for (a = 0; a < 8; a++)
                for (b = 0; b < 8; b++) {
                    double z = -1.0 + 2.0 * (i + (a + 0.5) / 8) / NT, r = sqrt(1 - z * z);
                    double p = 2.0 * PI_D * (j + (b + 0.5) / 8) / NP;
                    m += ltc_lobe_d(&l, (float)(r * cos(p)), (float)(r * sin(p)), (float)z);
                }
            m *= 4.0 * PI_D / (NT * NP * 64.0);
            expect = m * NS;
            sd = sqrt(expect + 1.0);
            if (fabs(hist[i][j] - expect) > 5.0 * sd + 0.02 * expect)
                bad++;
        }
    CHECK_MSG(bad == 0, "%d cells off", bad);
}

static void t_bad_input(void)
{
    ltc_lobe l, keep;
    ltc_error e = {0};
    float sing[9] = {1, 0, 0, 0, 0, 0, 0, 0, 1}, nanm[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    ltc_lobe_identity(&l);
    keep = l;
    CHECK(ltc_lobe_from_matrix(&l, sing, 1.0f, &e) == LTC_ERR_DEGENERATE);
    CHECK(e.status == LTC_ERR_DEGENERATE && strlen(e.message) > 0);
    nanm[4] = (float)NAN;
    CHECK(ltc_lobe_from_matrix(&l, nanm, 1.0f, &e) == LTC_ERR_NOT_FINITE);
    CHECK(ltc_lobe_from_params(&l, 0.5f, 1.0f, 0.0f, 1.0f, 0.0f, &e) == LTC_ERR_DEGENERATE);
    CHECK(ltc_lobe_from_params(&l, (float)INFINITY, 1.0f, 1.0f, 1.0f, 0.0f, &e) == LTC_ERR_NOT_FINITE);
    CHECK(ltc_lobe_from_params(&l, 0.5f, (float)NAN, 1.0f, 1.0f, 0.0f, &e) == LTC_ERR_NOT_FINITE);
    CHECK(ltc_lobe_from_matrix(NULL, sing, 1.0f, &e) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_lobe_from_lut(&l, NULL, 1.0f, &e) == LTC_ERR_INVALID_ARG);
    CHECK(memcmp(&l, &keep, sizeof l) == 0);
    CHECK(ltc_lobe_d(&l, 0.0f, 0.0f, 0.0f) == 0.0f);
    CHECK(ltc_lobe_d(&l, (float)NAN, 0.0f, 1.0f) == 0.0f);
    CHECK(ltc_lobe_d(&l, 0.0f, 0.0f, (float)INFINITY) == 0.0f);
    CHECK(ltc_lobe_d(&l, 0.0f, 0.0f, -1.0f) == 0.0f);
    CHECK_NEAR(ltc_lobe_d(&l, 0.0f, 0.0f, 5.0f), 1.0 / PI_D, 0.0, 1e-6);
}

LTC_TEST_MAIN({"ltc_normalised", t_normalised}, {"ltc_params_lean", t_params_lean},
              {"ltc_lut_layout", t_lut_layout}, {"ltc_sample_pdf", t_sample_pdf}, {"ltc_bad_input", t_bad_input})
