/* ltcir/ltc.h -- the Linearly Transformed Cosine lobe (Heitz, Dupuy, Hill, Neubelt 2016).
 *
 * A lobe is a 3x3 matrix M acting on the clamped cosine D0(w0) = max(0, w0.z)/pi:
 *
 *     D(w) = D0(w0) * |det M^-1| / |M^-1 w|^3,   w0 = M^-1 w / |M^-1 w|      (w a unit direction)
 *
 * and the lobe value is amplitude * D(w). D integrates to 1 over the sphere for every invertible M, so
 * the integral of amplitude * D over the sphere is the amplitude.
 *
 * Frame: every lobe lives in the shading frame of docs/conventions.md: normal +z, view V = (sin theta, 0, cos theta),
 * so a specular lobe leans toward -x. Matrices are float[9], row-major: m[3*row + col], and act on column
 * vectors (w' = M w).
 *
 * Two constructions:
 *   - ltc_lobe_from_params: the mapper's parameters (theta_t, amplitude, m11, m22, m31), docs/conventions.md:
 *         S = [[m11, 0, 0], [0, m22, 0], [m31, 0, 1]],
 *         R(theta_t) = [[cos t, 0, -sin t], [0, 1, 0], [sin t, 0, cos t]]   (a rotation about +y by -t),
 *         M = R * S.
 *     R maps +z to (-sin t, 0, cos t): for theta_t > 0 the lobe's axis M z = R z leans toward -x, the side
 *     the specular reflection of V = (sin theta, 0, cos theta) is on (so theta_t ~ theta for a mirror-like
 *     lobe). tests/integrate checks that the maximum of D lies at negative x for such states.
 *   - ltc_lobe_from_lut: the classic LUT's packed inverse (Heitz et al.'s ltc_code, texture "ltc_1": the
 *     fit stores invM[0][0], invM[0][2], invM[2][0], invM[2][2] of a column-major glm::mat3 normalised by
 *     invM[1][1], and the shader rebuilds it as mat3(vec3(a,0,b), vec3(0,1,0), vec3(c,0,d)), which lists
 *     COLUMNS). In this library's row-major layout that is
 *         M^-1 = [[a, 0, c], [0, 1, 0], [b, 0, d]]       for packed = {a, b, c, d} = {t1.x, t1.y, t1.z, t1.w}.
 *     The LUT's frame is the same shading frame (V in the +x half, lobe toward -x).
 *
 * All functions are pure float code, no allocation; ltc_lobe is a plain value type (copy it freely).
 */
#ifndef LTCIR_LTC_H
#define LTCIR_LTC_H

#include "status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ltc_lobe {
    float m[9];        /* M, row-major */
    float minv[9];     /* M^-1, row-major */
    float det_minv;    /* |det M^-1| (> 0) */
    float amplitude;   /* the lobe is amplitude * D */
} ltc_lobe;

/* The plain clamped cosine: M = M^-1 = identity, |det| = 1, amplitude 1. */
void ltc_lobe_identity(ltc_lobe *lobe);

/* From M (row-major). M^-1 is computed in float by the adjugate (cofactors over the determinant).
 * LTC_ERR_INVALID_ARG for NULL lobe/m; LTC_ERR_NOT_FINITE for a NaN/Inf entry or amplitude;
 * LTC_ERR_DEGENERATE when |det M| < 1e-12 * (max |m_ij|)^3 (numerically singular). On failure *lobe is left
 * unchanged. */
ltc_status ltc_lobe_from_matrix(ltc_lobe *lobe, const float m[9], float amplitude, ltc_error *err);

/* From M^-1 (row-major), as ltc_lobe_from_matrix with the roles swapped. */
ltc_status ltc_lobe_from_inverse(ltc_lobe *lobe, const float minv[9], float amplitude, ltc_error *err);

/* M = R(theta_t) S of the mapper's parameters (header comment), row-major into m: the one construction the
 * lobe and the mapper (ltc_lobe_params_matrix) share. */
void ltc_lobe_rs_matrix(float theta_t, float m11, float m22, float m31, float m[9]);

/* The mapper's parameterisation, M = R(theta_t) * S as in the header comment (theta_t in radians).
 * Fails like ltc_lobe_from_matrix (m11 = 0 or m22 = 0 is LTC_ERR_DEGENERATE). */
ltc_status ltc_lobe_from_params(ltc_lobe *lobe, float theta_t, float amplitude, float m11, float m22,
                                float m31, ltc_error *err);

/* A lobe and its derivative along one parameter t, for params (theta_t, amplitude, m11, m22, m31) moving at
 * rates (d_theta_t, ..., d_m31): *lobe is ltc_lobe_from_params's, and *dlobe holds the derivatives of its fields,
 *     dlobe->m = dM/dt = R'(theta_t) S d_theta_t + R dS,   dlobe->minv = d(S^-1) R^T + S^-1 R'(theta_t)^T d_theta_t
 *     (= -M^-1 dM M^-1),   dlobe->det_minv = -|det M^-1| (d_m11/m11 + d_m22/m22),   dlobe->amplitude = d_amplitude
 * (closed forms in float, free of the cancellation of the matrix products). The parameters' derivatives come from the mapper
 * (ltc_mapper_eval's d_droughness, ltcir/mapper.h). Fails like ltc_lobe_from_params, plus LTC_ERR_INVALID_ARG
 * for a NULL dlobe and LTC_ERR_NOT_FINITE for a non-finite derivative; on failure neither lobe is written.
 * Such a tangent lobe is the dlobe of ltc_integrate_moments_tangent (ltcir/integrate.h). */
ltc_status ltc_lobe_from_params_tangent(ltc_lobe *lobe, ltc_lobe *dlobe, float theta_t, float amplitude, float m11,
                                        float m22, float m31, float d_theta_t, float d_amplitude, float d_m11,
                                        float d_m22, float d_m31, ltc_error *err);

/* The classic LUT's packed inverse {a, b, c, d}: M^-1 = [[a,0,c],[0,1,0],[b,0,d]] (row-major). */
ltc_status ltc_lobe_from_lut(ltc_lobe *lobe, const float packed[4], float amplitude, ltc_error *err);

/* D(w) without the amplitude, per steradian, for a direction w = (x, y, z) that need not be unit length
 * (only its direction matters). 0 below the transformed horizon, for a zero or non-finite w. */
float ltc_lobe_d(const ltc_lobe *lobe, float x, float y, float z);

/* amplitude * D(w). */
float ltc_lobe_eval(const ltc_lobe *lobe, float x, float y, float z);

/* Sample a direction with density D (the amplitude does not enter): w0 is cosine-distributed from
 * (u1, u2) in [0,1)^2 (r = sqrt(u1), phi = 2 pi u2), w = M w0 / |M w0|. Writes the unit direction to w[3]
 * and returns its density D(w) per steradian (> 0 except for u1 = 1 exactly, the horizon, where it is 0). */
float ltc_lobe_sample(const ltc_lobe *lobe, float u1, float u2, float w[3]);

/* The shading frame (docs/conventions.md) for a unit normal n and view direction v (world space, pointing away from
 * the surface): rows T1 = normalize(v - n (v.n)), T2 = n x T1, N = n of `frame` (row-major), so that
 * frame * w is w in the shading frame and frame * v = (sin theta, 0, cos theta) with sin theta >= 0. At normal
 * incidence (v parallel to n) T1 is a fixed perpendicular of n. n is normalised here; LTC_ERR_DEGENERATE for a
 * zero or non-finite n or v. */
ltc_status ltc_shading_frame(const float n[3], const float v[3], float frame[9], ltc_error *err);

/* The lobe expressed in world space: D_world(w) = D(frame * w), i.e. M^-1 -> M^-1 frame, M -> frame^T M
 * (frame orthonormal, as ltc_shading_frame makes it; |det| and amplitude unchanged). Integrate world-space
 * light triangles against the result directly. `out` may be `lobe`. The map is linear in (M^-1, M) and leaves
 * det_minv and amplitude as they are, so it also takes a tangent lobe (the derivatives of a lobe's fields,
 * ltc_lobe_from_params_tangent) to the world-space lobe's tangent: call it on dlobe with the same frame. */
void ltc_lobe_to_world(const ltc_lobe *lobe, const float frame[9], ltc_lobe *out);

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_LTC_H */
