/* ltcir/ggx.h -- the GGX (Trowbridge-Reitz) specular reference the LTC mapper is fitted to.
 *
 * Conventions (docs/conventions.md): glTF metallic-roughness, alpha = roughness^2 (roughness is glTF's perceptual
 * roughness), isotropic GGX normal distribution, height-correlated Smith masking-shadowing
 *     D(h)   = alpha^2 / (pi * (cos^2(theta_h) * (alpha^2 - 1) + 1)^2)
 *     L(w)   = (sqrt(1 + alpha^2 tan^2 theta_w) - 1) / 2                 (Smith Lambda)
 *     G1(v)  = 1 / (1 + L(v)),    G2(v, l) = 1 / (1 + L(v) + L(l))       (height-correlated)
 * and the cosine-weighted lobe the LTC fit targets
 *     f(v, l) = D(h) * G2(v, l) / (4 cos theta_v)   for l.z > 0 (and v.z > 0),   0 otherwise,
 * which is the BRDF times cos theta_l (the BRDF itself is f / cos theta_l, symmetric in v and l).
 * Directions are unit 3-vectors in the shading frame: normal +z; the mapper uses V = (sin theta, 0, cos theta).
 *
 * Sampling draws half vectors from the distribution of visible normals (Heitz 2018, "Sampling the GGX
 * Distribution of Visible Normals") and reflects V, so the density of l over the whole sphere is
 *     pdf(l) = G1(v) D(h) / (4 cos theta_v)
 * (it integrates to 1 over the sphere; directions below the horizon have f = 0).
 *
 * Directional albedo and the Fresnel moment (docs/conventions.md, "BRDF"):
 *     fresnel_a = integral of f over the hemisphere                        (the albedo, F = 1)
 *     fresnel_b = integral of f * (1 - v.h)^5                              (the Schlick moment)
 * so that with Schlick's F = F0 + (1 - F0)(1 - v.h)^5 the reflected energy is F0 * a + (1 - F0) * b.
 * ltc_ggx_albedo estimates both with n x n stratified (cell-midpoint) VNDF samples, the radial coordinate
 * substituted as u1 = 1 - (1 - s)^2 (the estimand G2 / G1(v) behaves like sqrt(1 - u1) at the rim of the
 * visible-normal disc): deterministic, and with n = 64 within 1e-3 (2e-4 at roughness 0.3, normal
 * incidence) of a 2D quadrature of f over the hemisphere at the 16 states tests/mapper checks
 * (roughness 0.1 ... 1, theta 0 ... 1.5 rad).
 *
 * Float functions are plain C99 float code; the double versions (suffix _d, compiled with
 * LTC_CORE_DOUBLE) compute the same formulas in double and are the references of the tests and trainers.
 * Degenerate input (v.z <= 0, alpha <= 0, a zero direction) gives 0 (and a zero pdf), never NaN.
 */
#ifndef LTCIR_GGX_H
#define LTCIR_GGX_H

#include "ltcir/config.h" /* LTC_CORE_DOUBLE: the double versions below */

#ifdef __cplusplus
extern "C" {
#endif

/* The smallest alpha the functions use: alpha is clamped to [LTC_GGX_ALPHA_MIN, 1] (roughness 0.01). */
#define LTC_GGX_ALPHA_MIN 1.0e-4f

/* alpha = roughness^2, roughness clamped to [0, 1], alpha clamped to >= LTC_GGX_ALPHA_MIN. */
float ltc_ggx_alpha(float roughness);
/* D(h) per steradian of half vector, from cos theta_h (clamped to [0, 1]). */
float ltc_ggx_ndf(float alpha, float cos_h);
/* Smith Lambda for a direction of cosine cos_w (> 0; 0 gives a huge value, never NaN). */
float ltc_ggx_lambda(float alpha, float cos_w);
/* Height-correlated G2(v, l) from the two cosines; 0 if either is <= 0. */
float ltc_ggx_g2(float alpha, float cos_v, float cos_l);
/* The cosine-weighted lobe f(v, l) above. */
float ltc_ggx_lobe(float alpha, const float v[3], const float l[3]);
/* The VNDF sampling density of l (per steradian) for view v; 0 where l cannot be produced. */
float ltc_ggx_pdf(float alpha, const float v[3], const float l[3]);
/* Sample l from (u1, u2) in [0,1)^2; writes the unit direction to l[3] (it may lie below the horizon) and
 * returns pdf(l). */
float ltc_ggx_sample(float alpha, const float v[3], float u1, float u2, float l[3]);
/* fresnel_a (albedo) and fresnel_b (Fresnel moment) at V = (sin theta, 0, cos theta), cos_theta in
 * (0, 1], with n x n stratified samples (n >= 1). Either output may be NULL. */
void ltc_ggx_albedo(float alpha, float cos_theta, unsigned n, float *fresnel_a, float *fresnel_b);

#if defined(LTC_CORE_DOUBLE)
double ltc_ggx_alpha_d(double roughness);
double ltc_ggx_ndf_d(double alpha, double cos_h);
double ltc_ggx_lambda_d(double alpha, double cos_w);
double ltc_ggx_g2_d(double alpha, double cos_v, double cos_l);
double ltc_ggx_lobe_d(double alpha, const double v[3], const double l[3]);
double ltc_ggx_pdf_d(double alpha, const double v[3], const double l[3]);
double ltc_ggx_sample_d(double alpha, const double v[3], double u1, double u2, double l[3]);
void ltc_ggx_albedo_d(double alpha, double cos_theta, unsigned n, double *fresnel_a, double *fresnel_b);
#endif

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_GGX_H */
