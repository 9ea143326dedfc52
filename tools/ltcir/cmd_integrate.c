/* tools/ltcir/cmd_integrate.c -- `ltcir integrate`: one case of the integration kernels from the command
 * line, for independent checks. Prints `name value` lines with 9 significant digits. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "commands.h"
#include "ltcir/integrate.h"
#include "tool.h"
#include "tool_args.h"
#ifdef LTC_CORE_DOUBLE
#include "ref/integrate_ref.h"
#endif

static const char integrate_more[] =
    "Directions are in the shading frame (normal +z) and need not be unit length. Integrals are over the "
    "triangle's region (two-sided) unless --one-sided, which gives 0 for a triangle seen from its back "
    "(clockwise from outside the sphere). Prints, one `name value` a line:\n"
    "  solid_angle            Omega (Van Oosterom-Strackee)\n"
    "  clipped_cosine         int max(0, z)/pi du over the triangle\n"
    "  tau11                  int (w.u)(v.u) du over the triangle as given, unclipped (with --w --v)\n"
    "  gradation_linear       int L(u) max(0, z)/pi du, L = g.u through the vertex radiances (--radiance)\n"
    "  gradation_affine       the same with L = c + g.u, g in the vertices' plane\n"
    "  ltc                    int D(w) dw over the triangle, amplitude 1 (--ltc; else the plain cosine)\n"
    "  ltc_gradation_linear   int D(w) L(w) dw with the renderer's gradation-specular approximation\n"
    "  ltc_gradation_affine   the same in the affine model\n"
    "--ltc takes the mapper's parameters: M = R(theta_t) S, S = [[m11,0,0],[0,m22,0],[m31,0,1]] (ltcir/ltc.h). "
    "--reference also prints each value's double-precision quadrature reference as <name>_ref.";

int cmd_integrate(int argc, char **argv)
{
    double tri[9], ltcp[4], rad[3], w[3], v[3];
    int have_ltc, have_rad, have_w, one_sided = 0, reference = 0, i, k;
    float ft[3][3], frad[3], fw[3], fv[3];
    unsigned flags;
    ltc_lobe lobe;
    ltc_error err = {0};
    int rc = 0;
#ifdef LTC_CORE_DOUBLE
    ltc__ref_lobe rl;
    double dv[3][3], sgn = 1.0;
#endif
    tool_opt opts[] = {
        TOOL_OPTION("--tri", "x0,y0,z0,x1,y1,z1,x2,y2,z2", TOOL_OPT_REALS, 1 ? tri : (double *)0, 0.0, 0.0, 9u,
                    TOOL_OPT_REQUIRED, 0, "the triangle's vertices"),
        TOOL_REALS("--ltc", "m11,m22,m31,theta_t", ltcp, 4u, "the LTC lobe (else the plain cosine)"),
        TOOL_REALS("--radiance", "r0,r1,r2", rad, 3u, "the vertex radiances of a gradation light"),
        TOOL_REALS("--w", "x,y,z", w, 3u, "tau11's first direction (with --v)"),
        TOOL_REALS("--v", "x,y,z", v, 3u, "tau11's second direction (with --w)"),
        TOOL_FLAG("--one-sided", &one_sided, "0 for a triangle seen from its back"),
        TOOL_FLAG("--reference", &reference, "also print the double-precision quadrature references"),
    };
    tool_cmd c = TOOL_CMD("ltcir integrate",
                          "One case of the integration kernels, for independent checks: `name value` lines with 9 "
                          "significant digits.",
                          opts);
    c.more = integrate_more;
    i = tool_args_parse(&c, argc, argv);
    if (i != TOOL_ARGS_RUN)
        return i;
    have_ltc = tool_args_given(&c, "--ltc") > 0;
    have_rad = tool_args_given(&c, "--radiance") > 0;
    have_w = tool_args_given(&c, "--w") > 0;
    if (have_w != (tool_args_given(&c, "--v") > 0))
        return tool_usage_error(&c, "--w and --v go together");
#ifndef LTC_CORE_DOUBLE
    if (reference)
        return tool_usage_error(&c, "--reference needs a build with LTC_CORE_DOUBLE");
#endif
    for (k = 0; k < 9; k++)
        ft[k / 3][k % 3] = (float)tri[k];
    flags = one_sided ? 0u : LTC_INT_TWO_SIDED;
    if (have_ltc) {
        if (ltc_lobe_from_params(&lobe, (float)ltcp[3], 1.0f, (float)ltcp[0], (float)ltcp[1], (float)ltcp[2], &err) !=
            LTC_OK) {
            fprintf(stderr, "ltcir integrate: --ltc: %s: %s\n", ltc_status_str(err.status), err.message);
            return 1;
        }
    } else {
        ltc_lobe_identity(&lobe);
    }
#ifdef LTC_CORE_DOUBLE
    if (reference) { /* the triangle and the lobe in double, for the *_ref lines */
        for (k = 0; k < 9; k++)
            dv[k / 3][k % 3] = (double)ft[k / 3][k % 3];
        ltc__ref_lobe_of(&rl, &lobe);
        sgn = one_sided && ltc__ref_orientation((const double(*)[3])dv) <= 0 ? 0.0 : 1.0;
    }
#endif
    {
        float om = ltc_sph_solid_angle(ft[0], ft[1], ft[2]);
        tool_print_value("solid_angle", (double)om);
        if (om == 0.0f)
            fprintf(stderr, "ltcir integrate: note: the triangle is degenerate (zero, non-finite or coplanar "
                            "vertices); its integrals are 0\n");
    }
    tool_print_value("clipped_cosine", (double)ltc_clipped_cosine_tri((const float(*)[3])ft, flags));
    if (have_w) {
        /* the region integral: the signed closed form times the orientation */
        float t, o = ltc_sph_solid_angle_signed(ft[0], ft[1], ft[2]);
        for (k = 0; k < 3; k++)
            fw[k] = (float)w[k], fv[k] = (float)v[k];
        t = ltc_tau11((const float(*)[3])ft, 3, fw, fv);
        if (one_sided)
            tool_print_value("tau11", o > 0.0f ? (double)t : 0.0);
        else
            tool_print_value("tau11", o < 0.0f ? -(double)t : (double)t);
    }
    if (have_rad) {
        ltc_gradation L[2];
        int ok[2], m;
        for (k = 0; k < 3; k++)
            frad[k] = (float)rad[k];
        for (m = 0; m < 2; m++) {
            ok[m] = ltc_gradation_fit((const float(*)[3])ft, frad, (ltc_gradation_model)m, &L[m], &err) == LTC_OK;
            if (!ok[m]) {
                fprintf(stderr, "ltcir integrate: %s model: %s: %s\n", m ? "affine" : "linear",
                        ltc_status_str(err.status), err.message);
                rc = 1;
            }
        }
        if (ok[0])
            tool_print_value("gradation_linear", (double)ltc_gradation_diffuse((const float(*)[3])ft, &L[0], flags));
        if (ok[1])
            tool_print_value("gradation_affine", (double)ltc_gradation_diffuse((const float(*)[3])ft, &L[1], flags));
        tool_print_value("ltc", (double)ltc_integrate_const(&lobe, (const float(*)[3])ft, flags));
        if (ok[0])
            tool_print_value("ltc_gradation_linear",
                             (double)ltc_integrate_gradation(&lobe, (const float(*)[3])ft, &L[0], flags));
        if (ok[1])
            tool_print_value("ltc_gradation_affine",
                             (double)ltc_integrate_gradation(&lobe, (const float(*)[3])ft, &L[1], flags));
#ifdef LTC_CORE_DOUBLE
        if (reference) {
            for (m = 0; m < 2; m++)
                if (ok[m]) {
                    double g[3] = {(double)L[m].slope[0], (double)L[m].slope[1], (double)L[m].slope[2]};
                    ltc__ref_lobe id;
                    ltc__ref_lobe_params(&id, 0.0, 1.0, 1.0, 1.0, 0.0);
                    tool_print_value(m ? "gradation_affine_ref" : "gradation_linear_ref",
                                     sgn * ltc__ref_ltc(&id, (const double(*)[3])dv, (double)L[m].constant, g, NULL));
                    tool_print_value(m ? "ltc_gradation_affine_ref" : "ltc_gradation_linear_ref",
                                     sgn * ltc__ref_ltc(&rl, (const double(*)[3])dv, (double)L[m].constant, g, NULL));
                }
        }
#endif
    } else {
        tool_print_value("ltc", (double)ltc_integrate_const(&lobe, (const float(*)[3])ft, flags));
    }
#ifdef LTC_CORE_DOUBLE
    if (reference) {
        tool_print_value("clipped_cosine_ref", sgn * ltc__ref_clipped_cosine((const double(*)[3])dv));
        if (have_w) {
            double wd[3] = {(double)fw[0], (double)fw[1], (double)fw[2]}, vd[3] = {(double)fv[0], (double)fv[1], (double)fv[2]};
            tool_print_value("tau11_ref", sgn * ltc__ref_tau11((const double(*)[3])dv, wd, vd));
        }
        tool_print_value("ltc_ref", sgn * ltc__ref_ltc(&rl, (const double(*)[3])dv, 1.0, NULL, NULL));
    }
#endif
    return rc;
}
