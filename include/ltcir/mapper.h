/* ltcir/mapper.h -- the LTC mapper: a reflection state (incidence angle theta, glTF roughness) to the LTC lobe
 * that approximates the cosine-weighted GGX lobe f = D G2 / (4 cos theta_v) of ltcir/ggx.h, plus the two
 * Fresnel magnitude terms. Two back ends behind one interface:
 *   - LTC_MAPPER_LUT: the classic 64 x 64 table (Heitz et al. 2016), parameterised by (roughness,
 *     sqrt(1 - cos theta)), fitted by Nelder-Mead per cell (`ltcir fit-lut`), bilinear lookup of the
 *     packed inverse {a, b, c, d} of ltcir/ltc.h, the amplitude and the two Fresnel terms;
 *   - LTC_MAPPER_MLP: a five-layer fully connected network (inputs (theta, roughness), four hidden layers,
 *     an output layer of 7 raw outputs o0..o6) trained by `ltcir fit-mapper` on the lobe difference; the
 *     committed default has hidden width 56 (10 143 parameters, docs/mapper.md gives its accuracy).
 *
 * Lobe (docs/conventions.md, "LTC lobes"; ltcir/ltc.h): M = R(theta_t) S, S = [[m11,0,0],[0,m22,0],[m31,0,1]],
 * R(t) = [[cos t,0,-sin t],[0,1,0],[sin t,0,cos t]], lobe = amplitude * D_M (D_M integrates to 1). Frame:
 * normal +z, V = (sin theta, 0, cos theta); the lobe leans toward -x. Fresnel: with Schlick's F0 the
 * specular energy is F0 * fresnel_a + (1 - F0) * fresnel_b (fresnel_a = directional albedo, fresnel_b = the
 * Fresnel moment, see ltcir/ggx.h). The amplitude is the L2-optimal scale of D_M (close to fresnel_a).
 *
 * Domain: theta is clamped to [0, LTC_MAPPER_THETA_MAX], roughness to [0, 1]; non-finite input gives
 * LTC_ERR_NOT_FINITE (the batch call checks every state first and names the first bad index). The
 * roughness derivatives are those of the unclamped formulas (meaningful for roughness in (0, 1)).
 *
 * MLP output activations (alpha = max(roughness^2, 1e-4), alpha' its derivative, s(x) = 0.5 + 0.5 x /
 * sqrt(1 + x^2), E(x) = (1 + x/256)^256 for x clamped to [-200, 60], a positive exp-like map that SIMD back
 * ends evaluate with the same 8 squarings):
 *     theta_t = theta + alpha sin(theta) o0            amplitude = 1.25 s(o1)
 *     m11 = alpha E(o2)    m22 = m11 E(sin(theta) o3)   m31 = roughness sin(theta) o4 / (cos theta + 0.05)
 *     fresnel_a = g(o5)    fresnel_b = fresnel_a g(o6),   g(x) = E(x) / (1 + E(x)) (a logistic)
 * The sin(theta) factors build in the symmetry of normal incidence, where the GGX lobe is rotationally
 * symmetric about the normal: theta_t = 0, m31 = 0 and m11 = m22 there for any weights (theta_t - theta and
 * m31 are odd in theta, ln(m22/m11) even; format version 2, version 1 files used alpha o0, alpha E(o3) and
 * roughness o4 / (cos theta + 0.05) and are refused).
 * Hidden activation phi(z) = z / sqrt(1 + z^2). Inputs x0 = 2 w(theta) - 1, x1 = 2 roughness - 1, where the
 * monotone warp w(theta) = 0.5 theta / THETA_MAX + 0.5 ln(cos theta) / ln(cos THETA_MAX) resolves grazing
 * incidence (where the lobe changes like ln cos theta) without losing resolution at normal incidence.
 * The MLP's type, shipped weights and weights file are in ltcir/mlp.h, the table's geometry in ltcir/lut.h.
 * Derivatives with respect to roughness are exact for both back ends (forward-mode through the network;
 * the LUT's are those of the bilinear interpolant, constant within a cell, taken from the side of larger
 * roughness at a cell boundary).
 */
#ifndef LTCIR_MAPPER_H
#define LTCIR_MAPPER_H

#include <stddef.h>
#include <stdint.h>

#include "arena.h"
#include "brdf.h"
#include "lut.h"
#include "mlp.h"
#include "simd.h"
#include "status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* 89.5 degrees, in radians */
#define LTC_MAPPER_THETA_MAX 1.5620696805349117f

typedef enum ltc_mapper_kind { LTC_MAPPER_LUT = 1, LTC_MAPPER_MLP = 2 } ltc_mapper_kind;

/* One lobe (or its derivative with respect to roughness). */
typedef struct ltc_lobe_params {
    float theta_t, amplitude, m11, m22, m31, fresnel_a, fresnel_b;
} ltc_lobe_params;

/* Structure-of-arrays outputs of the batch call: 7 arrays of n floats (any alignment). */
typedef struct ltc_lobe_params_soa {
    float *theta_t, *amplitude, *m11, *m22, *m31, *fresnel_a, *fresnel_b;
} ltc_lobe_params_soa;

typedef struct ltc_mapper {
    ltc_mapper_kind kind;
    ltc_simd_backend backend; /* the batch call's back end, chosen once at init */
    const float *lut;         /* LTC_LUT_SIZE^2 * LTC_LUT_CHANNELS floats, [roughness index][u index][ch] */
    ltc_mlp mlp;
    unsigned brdf;            /* the surface model whose lobes it gives (ltcir/brdf.h; init: LTC_BRDF_GLTF) */
    const float *model_lut;   /* LTC_BRDF_PRINCIPLED: its table, laid out as the LUT (core/data/ltc_principled_data.c) */
} ltc_mapper;

/* The LUT back end on the committed table (core/data/ltc_lut_data.c). Queries the CPU's SIMD support once. */
ltc_status ltc_mapper_init_lut(ltc_mapper *mapper, ltc_error *err);
/* The MLP back end on `weights` (NULL: the committed default weights, ltc_mlp_default()); the weights are
 * borrowed and must outlive the mapper. Checks the widths and that every weight is finite. */
ltc_status ltc_mapper_init_mlp(ltc_mapper *mapper, const ltc_mlp *weights, ltc_error *err);
/* As the init functions but with the batch back end given (it must be supported: the caller checked it
 * with ltc_simd_supported; LTC_ERR_UNSUPPORTED if it is not built). */
ltc_status ltc_mapper_set_backend(ltc_mapper *mapper, ltc_simd_backend backend, ltc_error *err);

/* The surface model whose lobes the mapper gives (ltcir/brdf.h; the inits set LTC_BRDF_GLTF):
 *   LTC_BRDF_GLTF        the specular lobe and its Fresnel terms as above; the diffuse lobe the clipped cosine
 *   LTC_BRDF_PRINCIPLED  the same specular lobe shape (the GGX lobe; Principled's separable Smith changes it by
 *                        less than 0.2 points of the lobe metric up to roughness 0.5: docs/mapper.md) with
 *                        Principled's Fresnel terms (separable Smith, the normalised dielectric Fresnel), and an
 *                        LTC fitted to its Burley diffuse lobe; both from a table on the LUT's grid, read
 *                        bilinearly (core/data/ltc_principled_data.c, `ltcir fit-principled`)
 * LTC_ERR_INVALID_ARG for another value. */
ltc_status ltc_mapper_set_brdf(ltc_mapper *mapper, unsigned model, ltc_error *err);

/* The diffuse lobe of a state, in the fields of ltc_lobe_params (theta_t, m11, m22, m31 its LTC; amplitude its
 * albedo: the diffuse energy per unit (1 - metallic) base colour; fresnel_a and fresnel_b 0), and its roughness
 * derivative (may be NULL). glTF's Lambert: the clipped cosine (theta_t 0, m11 = m22 = 1, m31 0, amplitude 1,
 * derivatives 0). Domain as ltc_mapper_eval. */
ltc_status ltc_mapper_eval_diffuse(const ltc_mapper *mapper, float theta, float roughness, ltc_lobe_params *out,
                                   ltc_lobe_params *d_droughness, ltc_error *err);
/* 1 when the diffuse lobe is glTF's clipped cosine for every state (shading then uses ltc_lobe_identity). */
int ltc_mapper_diffuse_is_cosine(const ltc_mapper *mapper);

/* One state. d_droughness may be NULL. */
ltc_status ltc_mapper_eval(const ltc_mapper *mapper, float theta, float roughness, ltc_lobe_params *out,
                           ltc_lobe_params *d_droughness, ltc_error *err);
/* n states from SoA inputs; d_out may be NULL (or have NULL arrays... all 7 must be set when non-NULL).
 * Uses the mapper's back end; the result equals ltc_mapper_eval to a few float ulps (bitwise for the
 * scalar back end). No allocation. */
ltc_status ltc_mapper_eval_batch(const ltc_mapper *mapper, size_t n, const float *theta, const float *roughness,
                                 const ltc_lobe_params_soa *out, const ltc_lobe_params_soa *d_out, ltc_error *err);

/* M = R(theta_t) S of a lobe, row-major. */
void ltc_lobe_params_matrix(const ltc_lobe_params *lobe, float m[9]);

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_MAPPER_H */
