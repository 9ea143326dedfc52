/* ltcir/integrate.h -- closed-form integrals over spherical triangles: the clipped cosine, Arvo's axial
 * moments, gradation (linearly varying) light triangles, and their integrals against an LTC lobe, per item
 * and in batches over structure-of-arrays buffers on every SIMD back end.
 *
 * Conventions (docs/conventions.md). Directions are in the shading frame (normal +z); a vertex need not be unit
 * length, only its direction matters. A polygon's vertices are counter-clockwise seen from outside the
 * sphere; for that orientation the edge sums below are positive. An edge from a to b has length
 * l = atan2(|a x b|, a.b) and plane normal n = (a x b)/|a x b|.
 *
 *   clipped cosine   E(P) = int_{P, z>=0} z / pi du = (1/2pi) sum_e l_e (n_e . z) over P clipped to z >= 0
 *   axial moment     tau1(P; w) = int_P (w.u) du = (1/2) sum_e l_e (n_e . w)
 *   double moment    tau11(P; w, v) = int_P (w.u)(v.u) du = (1/3)[(w.v) Omega(P) + sum_e (v.n_e)(w.I_e)],
 *                    I_e = int_e u ds = tan(l/2)(a + b) = (b - a) x n_e   (Arvo 1995; the kernels use the
 *                    first form for arcs up to pi/2 and the second, better conditioned there, for longer ones)
 *   solid angle      Omega = 2 atan2(|a.(b x c)|, |a||b||c| + (a.b)|c| + (b.c)|a| + (c.a)|b|)
 *                    (Van Oosterom-Strackee; robust for tiny triangles)
 * The polygon sums (tau1, tau11, ltc_sph_polygon_cosine) are signed: a clockwise polygon gives the negative.
 * The triangle integrals take `flags`: one-sided (0) gives 0 for a triangle whose clipped part is clockwise
 * (a light seen from its back), LTC_INT_TWO_SIDED gives the integral over the region whatever the
 * orientation.
 *
 * LTC integrals (lobe from ltcir/ltc.h, amplitude included):
 *   constant radiance   int_T amplitude D(w) dw = amplitude E(M^-1 T)                               (exact)
 *   gradation           int_T amplitude D(w) L(w) dw  with L(w) = c + g.w, evaluated as c E + g.Phi, where
 *                       Phi ~ int_T amplitude D(w) w dw (exact: the c part). In the lobe's space the integrand
 *                       of the g part is D0(w0) (M^T g . w0)/|M w0|; freezing |M w0| at m' gives the seed's
 *                       approximation g.Phi = tau11(T0 clipped; z, M^T g) / (pi |M m'|), T0 = M^-1 T normalised,
 *                       i.e. Phi = amplitude M mu / (pi |M m'|) with mu = int_{T0 clipped} u (z.u) du (Arvo's
 *                       tau11 vector, from the same edge sums). This library takes m' = mu/|mu| (the cosine-
 *                       weighted mean direction of T0; the normalised centroid of T0's vertices is worse) for the
 *                       direction, Phi = amplitude |Phi| normalize(M mu), and corrects the size: |mu|/pi is the
 *                       resultant length of T0's directions, which the map w0 -> M w0/|M w0| concentrates; its
 *                       Jacobian J at m' gives
 *                           |Phi| = |E| - (|E| - |mu|/pi) |J|_F^2 / 2,  clamped to [0, |E|],
 *                           |J|_F^2 = (|M|_F^2 - |M^T W|^2/|W|^2) |mu|^2/|W|^2,   W = M mu,
 *                       exact for orthogonal M (so for diffuse, M = identity). Its error against quadrature,
 *                       and against the uncorrected m' and the normalised centroid, is measured in
 *                       docs/integrate.md (ltcir-bench integrate --approx).
 *
 * Accuracy (float, measured by tests/integrate against double-precision adaptive quadrature): clipped
 * cosine, tau11 and the constant LTC integral within max(1e-7 absolute, 1e-5 relative) on random triangles
 * above, below and across the horizon, tiny (1e-6 sr) to large (> 1 sr), near-degenerate, with vertices at
 * the poles (worst absolute errors 4e-8 clipped cosine, 7e-8 tau11, 1.5e-7 LTC at values > 0.01); the exact
 * diffuse gradation integral within the same bounds scaled by |c| + |g|; a closed triangulated sphere gives
 * E = 1 - 5e-8. The kernels evaluate l (n.z) as (theta/sin theta) (a x b).z with a degree-9 polynomial
 * (1.1e-7 relative) and the solid angle with the atan2 of core/simd/simd_math.h (1.9e-7 relative).
 *
 * Inputs: vertices of any finite non-zero length. The kernels (and the primitives) scale a vertex M^-1 v
 * whose squared length is outside [1e-20, 1e20] by powers of two until its largest component is in
 * [2^-32, 2^32] before they normalise it, which keeps its direction exactly (the same steps in every back end,
 * lane by lane); in-range vertices are used as they are. The same triangle scaled by 1e-30 or 1e30 gives the
 * same integrals up to the rounding of its scaled coordinates, scaled by a power of two the same bits. Only
 * M^-1 v itself must be finite: a vertex near FLT_MAX times a lobe entry above 1 overflows to Inf (result 0).
 * Bad input: a NaN/Inf or zero-length vertex (or lobe entry) gives 0 for that item, never a NaN.
 * The LTC per-item functions (ltc_integrate_*, ltc_gradation_diffuse) are the scalar back end's code; batch functions
 * run the same IEEE operations in the same order on `backend` (no FMA), so every back end returns bit-identical
 * results (tested on 10^6 cases per back end). Pass the ltc_simd_best() you queried once: the *_batch functions
 * never query the CPU. The primitives above (ltc_sph_*, ltc_tau*, ltc_clipped_cosine_*) are plain float/libm
 * code, an implementation independent of the kernels.
 */
#ifndef LTCIR_INTEGRATE_H
#define LTCIR_INTEGRATE_H

#include <stddef.h>
#include "status.h"
#include "simd.h"
#include "ltc.h"

#ifdef __cplusplus
extern "C" {
#endif

#define LTC_INT_TWO_SIDED 1u

/* ---- spherical-polygon primitives ------------------------------------------------------------------- */

/* atan2(|a x b|, a.b): the great-circle distance of the directions a and b, in [0, pi]; 0 if either is 0. */
float ltc_sph_edge_length(const float a[3], const float b[3]);
/* n = (a x b)/|a x b|; returns 1, or 0 (n = 0) when a and b are parallel, zero or not finite. */
int ltc_sph_edge_normal(const float a[3], const float b[3], float n[3]);
/* Solid angle of the spherical triangle abc, Van Oosterom-Strackee form above (unsigned, in [0, 2pi]).
 * ltc_sph_solid_angle_signed has the sign of a.(b x c) (positive counter-clockwise). */
float ltc_sph_solid_angle(const float a[3], const float b[3], const float c[3]);
float ltc_sph_solid_angle_signed(const float a[3], const float b[3], const float c[3]);

/* Clip a triangle (quad) to the upper hemisphere z >= 0. Writes the clipped polygon's unit vertices, in the
 * input's order, to out and returns their count: 0, 3 or 4 for a triangle; 0, 3, 4 or 5 for a quad (a
 * convex quad; its vertices in one hemisphere). A crossing on the edge (p, q) is |p.z| q + |q.z| p with
 * z = 0, normalised. Returns 0 for a zero-length or non-finite vertex. */
int ltc_sph_clip_triangle(const float v[3][3], float out[4][3]);
int ltc_sph_clip_quad(const float v[4][3], float out[5][3]);

/* (1/2pi) sum_e l_e (n_e . z) over the polygon as given (no clipping; signed). Equals the clipped cosine
 * when the polygon is already above the horizon. Vertices need not be unit. n >= 3 (else 0). */
float ltc_sph_polygon_cosine(const float (*v)[3], int n);
/* Arvo's tau1(P; w) and tau11(P; w, u) of the polygon as given (no clipping; signed); n >= 3, and n <= 6 for
 * tau11 (else 0).
 * Omega(P) in tau11 is the fan sum of signed Van Oosterom-Strackee triangles from v[0] (P convex). These two
 * per-item primitives accumulate in double internally (the (w.u) Omega term and the edge terms cancel for
 * large triangles); the shading kernels' moments (ltc_integrate_moments) are float throughout. */
float ltc_tau1(const float (*v)[3], int n, const float w[3]);
float ltc_tau11(const float (*v)[3], int n, const float w[3], const float u[3]);

/* The clipped-cosine (form-factor) integral E of a triangle / quad, clipped to z >= 0. */
float ltc_clipped_cosine_tri(const float v[3][3], unsigned flags);
float ltc_clipped_cosine_quad(const float v[4][3], unsigned flags);

/* ---- gradation light triangles ---------------------------------------------------------------------- */

typedef enum ltc_gradation_model {
    /* L(u) = g.u with g = V^-1 L (rows of V: the unit vertices). Continuous across shared edges; above the
     * vertex values inside a triangle when they are equal (docs/conventions.md, "Gradation lights"). */
    LTC_GRADATION_LINEAR = 0,
    /* L(u) = c + g.u, g parallel to the plane of the three unit vertices. Constants are exact; slightly
     * discontinuous across edges. */
    LTC_GRADATION_AFFINE = 1
} ltc_gradation_model;

/* The default model: affine, chosen by measurement (ltcir-bench integrate --models; the numbers are in
 * docs/integrate.md): its exact diffuse integral is closer to quadrature of the true radiance than the linear
 * model's, whose overshoot inside triangles biases the sum up; the per-triangle fit error is the same. */
#define LTC_GRADATION_DEFAULT LTC_GRADATION_AFFINE

/* One channel of a gradation light in the frame of its vertices: L(u) = c + g.u (c = 0 for the linear
 * model). For RGB keep three. */
typedef struct ltc_gradation {
    float constant; /* c */
    float slope[3]; /* g */
} ltc_gradation;

/* Fit the model to radiance rad[k] at vertex v[k] (directions, normalised here): afterwards L(v_k/|v_k|) =
 * rad[k] up to rounding. LTC_ERR_NOT_FINITE for a NaN/Inf input, LTC_ERR_DEGENERATE for a zero vertex or a
 * triangle whose vertices are (numerically) coplanar with the origin (linear) or collinear (affine),
 * LTC_ERR_INVALID_ARG for NULL or an unknown model. */
ltc_status ltc_gradation_fit(const float v[3][3], const float rad[3], ltc_gradation_model model, ltc_gradation *out,
                        ltc_error *err);
/* L(u) at a direction (normalised here). */
float ltc_gradation_radiance(const ltc_gradation *L, const float u[3]);
/* The exact diffuse integral int_T L(u) max(0, z)/pi du = c E(T) + g.mu/pi (mu: Arvo's tau11 vector of T
 * clipped), one- or two-sided. */
float ltc_gradation_diffuse(const float v[3][3], const ltc_gradation *L, unsigned flags);

/* ---- LTC integrals ---------------------------------------------------------------------------------- */

/* e = int_T amplitude D; phi ~ int_T amplitude D(w) w dw (the approximation in the header comment). The
 * integral of a gradation light is c e + g.phi (ltc_gradation_apply), for any number of channels. */
typedef struct ltc_moments {
    float e;
    float phi[3];
} ltc_moments;

float ltc_integrate_const(const ltc_lobe *lobe, const float v[3][3], unsigned flags);
void ltc_integrate_moments(const ltc_lobe *lobe, const float v[3][3], unsigned flags, ltc_moments *out);
float ltc_gradation_apply(const ltc_gradation *L, const ltc_moments *mom);
/* ltc_gradation_apply(L, moments of (lobe, v)). */
float ltc_integrate_gradation(const ltc_lobe *lobe, const float v[3][3], const ltc_gradation *L, unsigned flags);

/* ---- derivatives ------------------------------------------------------------------------------------ */

/* Forward-mode derivative of ltc_integrate_moments along one parameter t of the lobe: `dlobe` holds the
 * derivatives d/dt of the lobe's minv, m and amplitude (ltc_lobe_from_params_tangent makes them from the
 * mapper's parameters; ltc_lobe_to_world carries them to world space like the lobe; det_minv is not used: the
 * integrals of the header comment do not involve it, and minv and m are taken as independent inputs, so a
 * dlobe need not be consistent with M M^-1 = I). *out gets the moments (e, phi) -- the formulas of
 * ltc_integrate_moments: T0 = M^-1 T normalised and clipped to the lobe-space horizon, the one-sided rule,
 * Phi = amplitude |Phi| normalize(M mu) with the Jacobian-corrected |Phi| and its clamp to [0, |E|] -- and
 * *dout their derivatives d e/dt, d phi/dt. The vertices v do not depend on t.
 *
 * It is ltc_integrate_moments' computation on dual numbers (value, derivative), scalar float, one triangle;
 * *out agrees with ltc_integrate_moments to float rounding (the edge factor theta/sin theta is evaluated
 * with atan2 instead of the kernels' polynomial; measured within 2.2e-7 of the terms' scale, tests/shade).
 * Where the formulas switch branch, *dout is the derivative of the branch taken: a vertex of T0 crossing the
 * horizon changes the clipped polygon, but e and mu stay continuously differentiable there (their integrands
 * vanish on the horizon); the one-sided cut at e = 0 (the zero) and the clamp of |Phi| (its bound) are kinks.
 * A NULL or non-finite input (lobe, dlobe or vertex), a degenerate transformed vertex, or a non-finite result
 * gives zeros in both, never a NaN. Agreement with central differences and the cost per triangle:
 * docs/integrate.md, "Derivatives". */
void ltc_integrate_moments_tangent(const ltc_lobe *lobe, const ltc_lobe *dlobe, const float v[3][3], unsigned flags,
                                   ltc_moments *out, ltc_moments *dout);

/* ---- batches over structure-of-arrays --------------------------------------------------------------- */

/* Triangles: v[3*k + c][i] is coordinate c (0 x, 1 y, 2 z) of vertex k of triangle i. */
typedef struct ltc_tri_soa {
    const float *v[9];
} ltc_tri_soa;

/* Lobes: minv[j][i] and m[j][i] are entry j (row-major) of lobe i's M^-1 and M; amplitude[i]. m may hold
 * NULLs when no moments are asked for. */
typedef struct ltc_lobe_soa {
    const float *minv[9];
    const float *m[9];
    const float *amplitude;
} ltc_lobe_soa;

/* Many triangles against one lobe (the shading inner loop): e[i] = ltc_integrate_const(lobe, tri i) and,
 * when phi_x, phi_y, phi_z are all non-NULL, the moments' phi (e may then be NULL). Any n (0 is fine), any
 * alignment. LTC_ERR_INVALID_ARG for NULL lobe/tris/outputs or a partial phi triple, LTC_ERR_UNSUPPORTED
 * for a back end that is not built. The results equal those of the scalar back end bit for bit (no FMA, see above). */
ltc_status ltc_integrate_batch(ltc_simd_backend backend, const ltc_lobe *lobe, const ltc_tri_soa *tris, size_t n,
                               unsigned flags, float *e, float *phi_x, float *phi_y, float *phi_z, ltc_error *err);

/* Many lobes against one triangle: the same integrals for lobe i of `lobes` and the triangle v. */
ltc_status ltc_integrate_lobes_batch(ltc_simd_backend backend, const ltc_lobe_soa *lobes, size_t n,
                                     const float v[3][3], unsigned flags, float *e, float *phi_x, float *phi_y,
                                     float *phi_z, ltc_error *err);

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_INTEGRATE_H */
