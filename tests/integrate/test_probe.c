/* tests/integrate/test_probe.c -- `ltcir integrate` end to end: runs the tool (path in LTC_TEST_LTCIR), checks
 * that every output the README lists is there as one `name value` line with 9 significant digits, that each
 * value round-trips to the library's float result, and that it agrees with the tool's --reference values
 * (double quadrature): max(1e-7, 1e-5 relative), the gradation-specular approximation within 5 %. */
#define _POSIX_C_SOURCE 200809L /* popen */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ltcir/integrate.h"
#include "ltc_test.h"

#define MAXV 32
static char names[MAXV][256];
static double vals[MAXV];
static int nv;

static int run(const char *args)
{
    char cmd[1024], line[256];
    FILE *p;
    nv = 0;
    snprintf(cmd, sizeof cmd, "\"%s\" integrate %s", LTC_TEST_LTCIR, args);
    p = popen(cmd, "r");
    if (!p)
        return -1;
    while (fgets(line, sizeof line, p) && nv < MAXV) {
        char *sp = strchr(line, ' '), *end;
        const char *q;
        int digits = 0, leading = 1;
        CHECK_MSG(sp != NULL, "not a name value line: %s", line);
        if (!sp)
            continue;
        *sp = '\0';
        snprintf(names[nv], sizeof names[nv], "%s", line);
        vals[nv] = strtod(sp + 1, &end);
        CHECK_MSG(*end == '\n' || *end == '\0', "trailing text after %s", names[nv]);
        for (q = sp + 1; *q && *q != 'e' && *q != '\n'; q++) { /* significant digits of the mantissa */
            if (*q < '0' || *q > '9')
                continue;
            if (*q == '0' && leading)
                continue;
            leading = 0;
            digits++;
        }
        CHECK_MSG(digits <= 9, "%s printed with %d significant digits", names[nv], digits);
        nv++;
    }
    return pclose(p);
}

static int find(const char *name, double *v)
{
    int i;
    for (i = 0; i < nv; i++)
        if (!strcmp(names[i], name)) {
            *v = vals[i];
            return 1;
        }
    return 0;
}

static void t_probe(void)
{
    static const char *const need[] = {"solid_angle", "clipped_cosine", "tau11", "gradation_linear",
                                       "gradation_affine", "ltc", "ltc_gradation_linear", "ltc_gradation_affine"};
    static const struct {
        const char *name;
        double rel;
    } cmp[] = {{"clipped_cosine", 1e-5}, {"tau11", 1e-5}, {"ltc", 1e-5}, {"gradation_linear", 1e-5},
               {"gradation_affine", 1e-5}, {"ltc_gradation_linear", 0.05}, {"ltc_gradation_affine", 0.05}};
    const float tri[3][3] = {{0.6f, 0.1f, 0.5f}, {-0.2f, 0.7f, 0.4f}, {-0.3f, -0.5f, 0.6f}};
    ltc_lobe l;
    double v, r;
    size_t i;
    CHECK_EQ_INT(run("--tri 0.6,0.1,0.5,-0.2,0.7,0.4,-0.3,-0.5,0.6 --ltc 0.16,0.18,0.02,0.5 --radiance 1,0.4,2.5 "
                     "--w 0,0,1 --v 0.3,-0.4,0.5 --reference"),
                 0);
    for (i = 0; i < sizeof need / sizeof need[0]; i++)
        CHECK_MSG(find(need[i], &v), "missing %s", need[i]);
    for (i = 0; i < sizeof cmp / sizeof cmp[0]; i++) {
        char refname[80];
        snprintf(refname, sizeof refname, "%s_ref", cmp[i].name);
        if (find(cmp[i].name, &v) && find(refname, &r))
            CHECK_MSG(fabs(v - r) <= 1e-7 || fabs(v - r) <= cmp[i].rel * fabs(r), "%s %.9g vs reference %.9g",
                      cmp[i].name, v, r);
        else
            CHECK_MSG(0, "missing %s or %s", cmp[i].name, refname);
    }
    /* 9 digits round-trip the library's float exactly */
    CHECK(ltc_lobe_from_params(&l, 0.5f, 1.0f, 0.16f, 0.18f, 0.02f, NULL) == LTC_OK);
    CHECK(find("ltc", &v) && (float)v == ltc_integrate_const(&l, tri, LTC_INT_TWO_SIDED));
    CHECK(find("clipped_cosine", &v) && (float)v == ltc_clipped_cosine_tri(tri, LTC_INT_TWO_SIDED));
    CHECK(find("solid_angle", &v) && (float)v == ltc_sph_solid_angle(tri[0], tri[1], tri[2]));
    /* without --ltc the lobe is the plain cosine; without --radiance no gradation lines; a usage error is 2 */
    CHECK_EQ_INT(run("--tri 0.6,0.1,0.5,-0.2,0.7,0.4,-0.3,-0.5,0.6"), 0);
    CHECK(find("ltc", &v) && find("clipped_cosine", &r) && fabs(v - r) <= 1e-7); /* kernel vs libm path */
    CHECK(!find("gradation_affine", &v) && !find("tau11", &v));
    CHECK(run("--tri 1,2,3") != 0);
    CHECK(run("--tri 0.6,0.1,0.5,-0.2,0.7,0.4,-0.3,-0.5,0.6 --w 0,0,1") != 0);
}

/* The kernels take directions of any finite non-zero length: the same triangle scaled by 1e-30 .. 1e30 gives the
 * same `ltc` from the probe, the per-item function and every back end's batches (ltc_integrate_batch and
 * ltc_integrate_lobes_batch, bit for bit), and within 1e-6 of the unscaled value (the decimal scales round the
 * vertices: the rest is the kernels' float rounding). Scaled by powers of two the directions are exact, and
 * every result is the unscaled one bit for bit. (The kernels used to give 0 outside squared lengths
 * [1e-20, 1e20] of M^-1 v, the libm primitives outside [1e-30, 3e38].) */
static void t_scale(void)
{
    static const float base[3][3] = {{0.6f, 0.1f, 0.5f}, {-0.2f, 0.7f, 0.4f}, {-0.3f, -0.5f, 0.6f}};
    static const double decimal[] = {1.0, 1e-30, 1e-11, 1e10, 1e30};
    static const int pow2[] = {-120, -100, -37, 33, 100, 120};
    ltc_lobe l;
    ltc_moments m0;
    float e0, cc0;
    size_t i;
    int k, b;
    CHECK(ltc_lobe_from_params(&l, 0.5f, 1.0f, 0.16f, 0.18f, 0.02f, NULL) == LTC_OK);
    e0 = ltc_integrate_const(&l, base, LTC_INT_TWO_SIDED);
    cc0 = ltc_clipped_cosine_tri(base, LTC_INT_TWO_SIDED);
    ltc_integrate_moments(&l, base, LTC_INT_TWO_SIDED, &m0);
    CHECK(e0 > 0.3f && cc0 > 0.3f);
    for (i = 0; i < sizeof decimal / sizeof decimal[0] + sizeof pow2 / sizeof pow2[0]; i++) {
        const int exact = i >= sizeof decimal / sizeof decimal[0];
        const double sc = exact ? ldexp(1.0, pow2[i - sizeof decimal / sizeof decimal[0]]) : decimal[i];
        float t[3][3], soa[9], one_e, one_cc, be[1], bx[1], by[1], bz[1];
        const float *ptr[9];
        const float *lminv[9], *lm[9];
        ltc_lobe_soa lobes;
        ltc_tri_soa tris;
        ltc_moments mo;
        char args[512];
        double v = 0.0;
        for (k = 0; k < 9; k++) {
            t[k / 3][k % 3] = (float)(base[k / 3][k % 3] * sc);
            soa[k] = t[k / 3][k % 3];
            ptr[k] = &soa[k];
            lminv[k] = &l.minv[k];
            lm[k] = &l.m[k];
            tris.v[k] = ptr[k];
            lobes.minv[k] = lminv[k];
            lobes.m[k] = lm[k];
        }
        lobes.amplitude = &l.amplitude;
        one_e = ltc_integrate_const(&l, (const float(*)[3])t, LTC_INT_TWO_SIDED);
        one_cc = ltc_clipped_cosine_tri((const float(*)[3])t, LTC_INT_TWO_SIDED);
        ltc_integrate_moments(&l, (const float(*)[3])t, LTC_INT_TWO_SIDED, &mo);
        CHECK_MSG(fabs((double)one_e - (double)e0) <= 1e-6 * fabs((double)e0), "scale %g: ltc %.9g vs %.9g", sc,
                  (double)one_e, (double)e0);
        CHECK_MSG(fabs((double)one_cc - (double)cc0) <= 1e-6 * fabs((double)cc0), "scale %g: clipped_cosine %.9g "
                  "vs %.9g", sc, (double)one_cc, (double)cc0);
        for (k = 0; k < 3; k++)
            CHECK_MSG(fabs((double)mo.phi[k] - (double)m0.phi[k]) <= 1e-5 * fabs((double)m0.e), "scale %g: phi[%d] "
                      "%.9g vs %.9g", sc, k, (double)mo.phi[k], (double)m0.phi[k]);
        if (exact) /* exact directions: the same bits */
            CHECK_MSG(one_e == e0 && one_cc == cc0 && memcmp(&mo, &m0, sizeof mo) == 0, "scale 2^%d differs",
                      pow2[i - sizeof decimal / sizeof decimal[0]]);
        for (b = 0; b < LTC_SIMD_BACKEND_COUNT; b++) {
            if (!ltc_simd_supported((ltc_simd_backend)b))
                continue;
            CHECK(ltc_integrate_batch((ltc_simd_backend)b, &l, &tris, 1, LTC_INT_TWO_SIDED, be, bx, by, bz, NULL) ==
                  LTC_OK);
            CHECK_MSG(be[0] == mo.e && bx[0] == mo.phi[0] && by[0] == mo.phi[1] && bz[0] == mo.phi[2],
                      "scale %g %s: batch %.9g vs per-item %.9g", sc, ltc_simd_name((ltc_simd_backend)b),
                      (double)be[0], (double)mo.e);
            CHECK(ltc_integrate_lobes_batch((ltc_simd_backend)b, &lobes, 1, (const float(*)[3])t, LTC_INT_TWO_SIDED,
                                            be, bx, by, bz, NULL) == LTC_OK);
            CHECK_MSG(be[0] == mo.e && bx[0] == mo.phi[0], "scale %g %s: lobes batch %.9g vs per-item %.9g", sc,
                      ltc_simd_name((ltc_simd_backend)b), (double)be[0], (double)mo.e);
        }
        /* the probe prints the float with 9 digits: it parses back to the per-item result */
        snprintf(args, sizeof args, "--tri %.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g --ltc 0.16,0.18,0.02,0.5",
                 (double)t[0][0], (double)t[0][1], (double)t[0][2], (double)t[1][0], (double)t[1][1],
                 (double)t[1][2], (double)t[2][0], (double)t[2][1], (double)t[2][2]);
        CHECK_EQ_INT(run(args), 0);
        CHECK_MSG(find("ltc", &v) && (float)v == one_e, "scale %g: probe ltc %.9g vs %.9g", sc, v, (double)one_e);
        CHECK_MSG(find("clipped_cosine", &v) && (float)v == one_cc, "scale %g: probe clipped_cosine %.9g", sc, v);
    }
}

LTC_TEST_MAIN({"probe", t_probe}, {"scale", t_scale})
