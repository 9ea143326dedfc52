/* ltcir/brdf.h -- the surface model: a material sample, the light integrals its BRDF weighs, how they combine
 * into outgoing radiance with their exact derivatives, and the BRDF itself for references.
 *
 * The BRDF is glTF 2.0's metallic-roughness model (docs/conventions.md, "BRDF"):
 *     f_c(v, l) cos = kd_c max(0, n.l) / pi  +  F_c(v.h) D(h) G2(v, l) / (4 n.v)
 *     kd_c = (1 - metallic) base_c,   F_c = F0_c + (1 - F0_c) (1 - v.h)^5,   F0_c = 0.04 (1 - metallic) + base_c metallic
 * with GGX D, alpha = roughness^2 and height-correlated Smith G2 (ltcir/ggx.h). Every user of the model goes
 * through this header: shading (ltcir/shade.h) and the renderer, the inversion's per-point tables and light
 * rows (ltcir/invert.h), and the double-precision Monte Carlo reference.
 *
 * Under a light the model reduces to four light integrals per point and roughness (ltc_brdf_terms): the
 * diffuse lobe's, the specular LTC lobe's (amplitude 1) and the two Fresnel magnitudes of the specular lobe
 * (fresnel_a, its albedo; fresnel_b, its Schlick moment: ltcir/ggx.h), and the outgoing radiance is
 *     rgb_c = kd_c diffuse_c + ks_c specular_c,   ks_c = F0_c fresnel_a + (1 - F0_c) fresnel_b
 * -- linear in the light (through the integrals), a polynomial in base colour and metallic, and a function of
 * the roughness through the terms alone.
 */
#ifndef LTCIR_BRDF_H
#define LTCIR_BRDF_H

#include "ltcir/config.h" /* LTC_CORE_DOUBLE: the double evaluation below */

#ifdef __cplusplus
extern "C" {
#endif

/* The dielectric specular reflectance at normal incidence (F0 of a non-metal: index of refraction 1.5). */
#define LTC_BRDF_DIELECTRIC_F0 0.04f

/* The material at one shading point: a glTF metallic-roughness sample (ltcir/mesh.h's ltc_material holds the
 * factors and textures these come from). */
typedef struct ltc_surface {
    float base_color[3]; /* linear, [0, 1] */
    float roughness;     /* glTF perceptual roughness, [0, 1] */
    float metallic;      /* [0, 1] */
} ltc_surface;

/* The light integrals at one point before the material weighs them (see the header comment). */
typedef struct ltc_brdf_terms {
    float diffuse[3];             /* of the diffuse lobe max(0, n.l) / pi */
    float specular[3];            /* of the specular LTC lobe, amplitude 1 */
    float fresnel_a, fresnel_b;   /* the specular lobe's albedo and Schlick moment */
} ltc_brdf_terms;

/* The weights of the two integrals for material `mat` and the Fresnel magnitudes (fresnel_a, fresnel_b):
 * kd_c = (1 - m) base_c and ks_c = F0_c fresnel_a + (1 - F0_c) fresnel_b (either output may be NULL). They are
 * what the inversion's light step multiplies the lobes' rows by. */
void ltc_brdf_weights(const ltc_surface *mat, float fresnel_a, float fresnel_b, float kd[3], float ks[3]);

/* rgb_c = kd_c diffuse_c + ks_c specular_c (ltc_brdf_weights of t's Fresnel magnitudes). */
void ltc_brdf_rgb(const ltc_brdf_terms *t, const ltc_surface *mat, float rgb[3]);

/* From a point's terms t and their derivatives with respect to the roughness (dt_droughness): rgb as
 * ltc_brdf_rgb computes it (the same expression, the same bits) and the Jacobian
 *     d_rgb[j][c] = d rgb_c / d p_j,   p = (base_r, base_g, base_b, roughness, metallic):
 *     d rgb_c / d base_j    = [c = j] ((1 - m) diffuse_c + m (fresnel_a - fresnel_b) specular_c)
 *     d rgb_c / d roughness = kd_c d diffuse_c + (F0_c d fresnel_a + (1 - F0_c) d fresnel_b) specular_c
 *                             + ks_c d specular_c
 *     d rgb_c / d metallic  = -base_c diffuse_c + (base_c - 0.04) (fresnel_a - fresnel_b) specular_c
 * (d = d/d roughness). Pure arithmetic; nothing is written when a pointer is NULL. */
void ltc_brdf_rgb_gradient(const ltc_brdf_terms *t, const ltc_brdf_terms *dt_droughness, const ltc_surface *mat,
                           float rgb[3], float d_rgb[5][3]);

/* The surface models. glTF's is the default and the model of every glTF output; Blender's Principled BSDF v1
 * as Cycles 3.x renders it (the synthetic benchmarks of the field are Cycles renders, and Blender is where users
 * open result.glb) is the second:
 *     diffuse_c  = kd_c / pi cos_l [(1 - F_V / 2)(1 - F_L / 2) + R (F_L + F_V + F_L F_V (R - 1))]   (Burley,
 *                  with its retro-reflection R = roughness (1 + v.l); F_X = (1 - cos_X)^5; no (1 - F) factor)
 *     specular_c = F_c(v.h) D(h) G1(v) G1(l) / (4 cos_v)       (GGX, alpha = roughness^2, separable Smith)
 *     F_c        = F0_c + (1 - F0_c) (F_d(v.h) - 0.04) / 0.96   (F_d the dielectric Fresnel of index 1.5:
 *                  Principled's "specular" 0.5, cspec0 = F0 as above)
 * (docs/conventions.md, "BRDF"). */
typedef enum ltc_brdf_model {
    LTC_BRDF_GLTF = 0,      /* glTF 2.0 metallic-roughness (the default) */
    LTC_BRDF_PRINCIPLED = 1 /* Blender's Principled BSDF v1, Cycles 3.x */
} ltc_brdf_model;
#define LTC_BRDF_MODEL_COUNT 2u

/* "gltf" or "principled" (NULL for another value); ltc_brdf_model_parse the inverse (-1 for an unknown name). */
const char *ltc_brdf_model_name(unsigned model);
int ltc_brdf_model_parse(const char *name);

#ifdef LTC_CORE_DOUBLE
/* A material as the double evaluation needs it, computed once per material. */
typedef struct ltc_brdf_material_d {
    unsigned model;       /* ltc_brdf_model */
    double roughness, alpha; /* alpha = ltc_ggx_alpha_d(roughness) */
    double kd[3], f0[3];  /* kd_c = (1 - m) base_c, f0_c = F0_c */
} ltc_brdf_material_d;
void ltc_brdf_material_d_init(ltc_brdf_material_d *m, unsigned model, const ltc_surface *mat);

/* The BRDF times the cosine for one pair of directions, in double (what the references integrate), times
 * `scale` (1 for the value itself; an estimator passes its sample weight, multiplied in first): v and l unit,
 * in a frame with the shading normal +z; diffuse_c and specular_c as the model's formulas above (0 for l.z <= 0
 * or v.z <= 0). */
void ltc_brdf_eval_d(const ltc_brdf_material_d *m, const double v[3], const double l[3], double scale,
                     double diffuse[3], double specular[3]);
#endif

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_BRDF_H */
