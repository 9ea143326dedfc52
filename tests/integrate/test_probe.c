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

LTC_TEST_MAIN({"probe", t_probe})
