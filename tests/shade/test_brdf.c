/* tests/shade/test_brdf.c -- the surface models of ltcir/brdf.h in double: names, reciprocity and the horizon
 * for both, glTF's value against its formula, Principled's against an independent reading of Cycles 3.x's
 * formulas (Burley diffuse with retro-reflection, GGX with separable Smith, the dielectric Fresnel blended from
 * F0), and its Fresnel's ends. */
#include <math.h>

#include "ltcir/brdf.h"
#include "ltcir/ggx.h"
#include "ltc_test.h"

static void unit(double x, double y, double z, double out[3])
{
    double l = sqrt(x * x + y * y + z * z);
    out[0] = x / l, out[1] = y / l, out[2] = z / l;
}

static void t_model_names(void)
{
    CHECK(ltc_brdf_model_parse("gltf") == LTC_BRDF_GLTF && ltc_brdf_model_parse("principled") == LTC_BRDF_PRINCIPLED);
    CHECK(ltc_brdf_model_parse("Principled") == -1 && ltc_brdf_model_parse("") == -1 && ltc_brdf_model_parse(NULL) == -1);
    CHECK(ltc_brdf_model_parse("gltfx") == -1 && ltc_brdf_model_parse("glt") == -1);
    CHECK(!strcmp(ltc_brdf_model_name(LTC_BRDF_PRINCIPLED), "principled") && ltc_brdf_model_name(7) == NULL);
}

/* f(v, l) = value / cos_l is symmetric in v and l; nothing below either horizon */
static void t_reciprocity(void)
{
    static const ltc_surface mats[3] = {{{0.8f, 0.15f, 0.1f}, 0.25f, 0.0f}, {{0.85f, 0.75f, 0.45f}, 0.35f, 1.0f},
                                        {{0.5f, 0.5f, 0.5f}, 0.9f, 0.3f}};
    unsigned model, m, i;
    for (model = 0; model < LTC_BRDF_MODEL_COUNT; model++)
        for (m = 0; m < 3; m++) {
            ltc_brdf_material_d bm;
            ltc_brdf_material_d_init(&bm, model, &mats[m]);
            for (i = 0; i < 200; i++) {
                double a = 0.37 * i, b = 0.11 * i + 0.3, v[3], l[3], dv[3], sv[3], dl[3], sl[3], below[3];
                int ch;
                unit(sin(a) * 0.9, cos(a) * 0.7, 0.05 + fabs(sin(1.3 * a)), v);
                unit(cos(b), sin(2.0 * b), 0.02 + fabs(cos(0.7 * b)), l);
                ltc_brdf_eval_d(&bm, v, l, 1.0, dv, sv);
                ltc_brdf_eval_d(&bm, l, v, 1.0, dl, sl);
                for (ch = 0; ch < 3; ch++) {
                    CHECK_NEAR(dv[ch] / l[2], dl[ch] / v[2], 1e-12 * (1.0 + dv[ch] / l[2]), 0);
                    CHECK_NEAR(sv[ch] / l[2], sl[ch] / v[2], 1e-10 * (1.0 + sv[ch] / l[2]), 0);
                }
                below[0] = l[0], below[1] = l[1], below[2] = -l[2];
                ltc_brdf_eval_d(&bm, v, below, 1.0, dv, sv);
                CHECK(dv[0] == 0.0 && sv[0] == 0.0);
                ltc_brdf_eval_d(&bm, below, v, 1.0, dv, sv);
                CHECK(dv[1] == 0.0 && sv[1] == 0.0);
            }
        }
}

/* the dielectric Fresnel of index 1.5, written out */
static double fresnel15(double c)
{
    double n = 1.5, s = sqrt(n * n - 1.0 + c * c);
    double rs = (c - s) / (c + s), rp = (n * n * c - s) / (n * n * c + s);
    return 0.5 * (rs * rs + rp * rp);
}

static void t_values(void)
{
    const ltc_surface gold = {{0.85f, 0.75f, 0.45f}, 0.35f, 0.6f};
    ltc_brdf_material_d bg, bp;
    double v[3], l[3], d[3], s[3], h[3], alpha = (double)gold.roughness * (double)gold.roughness;
    double kd = (1.0 - (double)gold.metallic) * (double)gold.base_color[0];
    double f0 = 0.04 * (1.0 - (double)gold.metallic) + (double)gold.base_color[0] * (double)gold.metallic;
    ltc_brdf_material_d_init(&bg, LTC_BRDF_GLTF, &gold);
    ltc_brdf_material_d_init(&bp, LTC_BRDF_PRINCIPLED, &gold);
    CHECK_NEAR(bg.kd[0], kd, 1e-15, 0);
    CHECK_NEAR(bg.f0[0], f0, 1e-15, 0);
    CHECK_NEAR(bg.alpha, alpha, 1e-12, 0);
    unit(0.6, 0.1, 0.5, v);
    unit(-0.4, 0.3, 0.7, l);
    unit(v[0] + l[0], v[1] + l[1], v[2] + l[2], h);
    {
        /* glTF: Lambert, Schlick, height-correlated Smith */
        double vh = v[0] * h[0] + v[1] * h[1] + v[2] * h[2], F = f0 + (1.0 - f0) * pow(1.0 - vh, 5.0);
        double D = alpha * alpha / (3.141592653589793 * pow(h[2] * h[2] * (alpha * alpha - 1.0) + 1.0, 2.0));
        double lv = 0.5 * (sqrt(1.0 + alpha * alpha * (1.0 - v[2] * v[2]) / (v[2] * v[2])) - 1.0);
        double ll = 0.5 * (sqrt(1.0 + alpha * alpha * (1.0 - l[2] * l[2]) / (l[2] * l[2])) - 1.0);
        ltc_brdf_eval_d(&bg, v, l, 1.0, d, s);
        CHECK_NEAR(d[0], kd / 3.141592653589793 * l[2], 1e-14, 0);
        CHECK_NEAR(s[0], F * D / (1.0 + lv + ll) / (4.0 * v[2]), 1e-12 * s[0], 0);
        /* Principled: Burley with retro-reflection, separable Smith, F0 blended with the normalised dielectric */
        {
            double FL = pow(1.0 - l[2], 5.0), FV = pow(1.0 - v[2], 5.0);
            double RR = (double)gold.roughness * (1.0 + v[0] * l[0] + v[1] * l[1] + v[2] * l[2]);
            double burley = (1.0 - 0.5 * FV) * (1.0 - 0.5 * FL) + RR * (FL + FV + FL * FV * (RR - 1.0));
            double G1v = 2.0 / (1.0 + sqrt(1.0 + alpha * alpha * (1.0 - v[2] * v[2]) / (v[2] * v[2])));
            double G1l = 2.0 / (1.0 + sqrt(1.0 + alpha * alpha * (1.0 - l[2] * l[2]) / (l[2] * l[2])));
            double FH = (fresnel15(vh) - 0.04) / 0.96, Fp = f0 * (1.0 - FH) + FH;
            ltc_brdf_eval_d(&bp, v, l, 2.0, d, s); /* the scale multiplies */
            CHECK_NEAR(d[0], 2.0 * kd / 3.141592653589793 * l[2] * burley, 1e-14, 0);
            CHECK_NEAR(s[0], 2.0 * Fp * D * G1v * G1l / (4.0 * v[2]), 1e-12 * s[0], 0);
        }
    }
}

/* Principled's Fresnel: F0 at normal incidence (v = l = n), towards 1 at grazing; glTF's Schlick likewise */
static void t_principled_fresnel(void)
{
    const ltc_surface red = {{0.8f, 0.15f, 0.1f}, 0.5f, 0.0f};
    ltc_brdf_material_d bp, bg;
    double n[3] = {0.0, 0.0, 1.0}, d[3], s[3], sg[3], fs;
    ltc_brdf_material_d_init(&bp, LTC_BRDF_PRINCIPLED, &red);
    ltc_brdf_material_d_init(&bg, LTC_BRDF_GLTF, &red);
    ltc_brdf_eval_d(&bp, n, n, 1.0, d, s);
    fs = ltc_ggx_ndf_d(bp.alpha, 1.0) / 4.0; /* D G1 G1 / (4 cos_v) with G1(n) = 1 */
    CHECK_NEAR(s[0] / fs, 0.04, 1e-12, 0);
    ltc_brdf_eval_d(&bg, n, n, 1.0, d, sg);
    CHECK_NEAR(sg[0] / fs, 0.04, 1e-12, 0);
    {
        /* v and l at 89 degrees from the normal, mirror images: v.h = cos(89 deg) */
        double v[3], l[3], c = cos(89.0 * 3.141592653589793 / 180.0), si = sin(89.0 * 3.141592653589793 / 180.0);
        double Fp, Fg;
        v[0] = si, v[1] = 0.0, v[2] = c;
        l[0] = -si, l[1] = 0.0, l[2] = c;
        Fp = (fresnel15(c) - 0.04) / 0.96;
        Fp = 0.04 * (1.0 - Fp) + Fp;
        Fg = 0.04 + 0.96 * pow(1.0 - c, 5.0);
        double a2 = bp.alpha * bp.alpha, t2 = (1.0 - c * c) / (c * c), g1 = 2.0 / (1.0 + sqrt(1.0 + a2 * t2));
        double lam = 0.5 * (sqrt(1.0 + a2 * t2) - 1.0), D = ltc_ggx_ndf_d(bp.alpha, 1.0); /* h = n */
        CHECK(Fp > 0.9 && Fg > 0.9);
        ltc_brdf_eval_d(&bp, v, l, 1.0, d, s);
        ltc_brdf_eval_d(&bg, v, l, 1.0, d, sg);
        CHECK_NEAR(s[0] * 4.0 * c / (D * g1 * g1), Fp, 1e-9, 0);               /* separable Smith */
        CHECK_NEAR(sg[0] * 4.0 * c * (1.0 + 2.0 * lam) / D, Fg, 1e-9, 0);      /* height-correlated */
    }
}

LTC_TEST_MAIN({"model_names", t_model_names}, {"reciprocity", t_reciprocity}, {"values", t_values},
              {"principled_fresnel", t_principled_fresnel})
