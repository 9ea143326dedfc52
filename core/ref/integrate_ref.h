/* core/ref/integrate_ref.h -- internal: double-precision references for the integration kernels, used by
 * tests/integrate, ltcir integrate --reference and ltcir-bench integrate. Not installed; compiled only with
 * LTC_CORE_DOUBLE (the sources in core/ref/).
 *
 * Everything here is computed without the closed-form edge sums of core/integrate.c: integrals are adaptive
 * quadrature over spherical triangles (a flat triangle mapped radially onto the sphere, dw = |det(a,b,c)| /
 * |p|^3 ds dt, Duffy-collapsed 8x8 Gauss-Legendre, recursive 4-way splits until a triangle's estimate and its
 * children's sum agree to the tolerance), after clipping the triangle in double to the half-space where the
 * integrand is smooth. Except where noted the error is below 1e-12 relative on the cases of the tests
 * (they compare two tolerances). The *_closed functions are double-precision versions of the closed forms,
 * for studying approximations without float error.
 */
#ifndef LTC_CORE_REF_INTEGRATE_REF_H
#define LTC_CORE_REF_INTEGRATE_REF_H

#include "ltcir/ltc.h"

typedef struct ltc__ref_lobe {
    double m[9], minv[9]; /* row-major */
    double amplitude;
} ltc__ref_lobe;

/* The mapper's construction (ltcir/ltc.h) in double. */
void ltc__ref_lobe_params(ltc__ref_lobe *l, double theta_t, double amplitude, double m11, double m22, double m31);
/* A float lobe's M^-1 (exactly: the kernels transform by it) with M recomputed in double. */
void ltc__ref_lobe_of(ltc__ref_lobe *l, const ltc_lobe *f);
/* amplitude * D(w), any w != 0 */
double ltc__ref_lobe_eval(const ltc__ref_lobe *l, const double w[3]);

typedef double (*ltc__ref_fn)(const double u[3], void *ctx);
/* Region integral (positive measure) of f over the spherical triangle abc (directions; any lengths).
 * tol: relative tolerance of the adaptive rule (against the first estimate; splits stop at depth 7). */
double ltc__ref_quad_tri(const double a[3], const double b[3], const double c[3], ltc__ref_fn f, void *ctx,
                         double tol);
/* Clip a convex spherical polygon (n <= 6) to h.u >= 0; returns the vertex count (0 or >= 3), n+1 at most. */
int ltc__ref_clip(const double (*in)[3], int n, const double h[3], double (*out)[3]);
/* sign of det(a, b, c): +1 counter-clockwise seen from outside, -1 clockwise, 0 degenerate */
int ltc__ref_orientation(const double v[3][3]);

/* Region integrals by quadrature: int max(0,z)/pi over T; int (w.u)(v.u) over T (unclipped). */
double ltc__ref_clipped_cosine(const double v[3][3]);
double ltc__ref_tau11(const double v[3][3], const double w[3], const double u[3]);
/* int_T amplitude D(w) (c + g.w) dw, region integral; evaluated in the lobe's cosine space (T0 = M^-1 T,
 * clipped to z >= 0, integrand D0(w0) L(M w0/|M w0|)), where it is smooth; *phi (if not NULL) gets
 * int_T amplitude D(w) w dw. */
double ltc__ref_ltc(const ltc__ref_lobe *l, const double v[3][3], double c, const double g[3], double phi[3]);
/* As ltc__ref_ltc over the part of T in the half-space h.w >= 0 only (h in T's frame, any length): the lobe
 * restricted to the surface's hemisphere (h the normal), by quadrature over T0 clipped to z >= 0 and to
 * (M^T h).w0 >= 0. */
double ltc__ref_ltc_horizon(const ltc__ref_lobe *l, const double v[3][3], const double h[3], double c,
                            const double g[3], double phi[3]);
/* The same integral by quadrature directly over T in the original space (T clipped to the plane
 * (M^-1 w).z >= 0): independent of the change of variables, slower for narrow lobes. */
double ltc__ref_ltc_direct(const ltc__ref_lobe *l, const double v[3][3], double c, const double g[3]);

/* Closed forms in double: E of T0 clipped (exact) and the approximate phi for a choice of m':
 *   LTC__MP_MEAN     m' = mu/|mu| (the library's choice)
 *   LTC__MP_CENTROID m' = normalised sum of the clipped T0's unit vertices
 * Region integrals (orientation-normalised). */
/*   LTC__MP_EFULL    phi = E normalize(M mu) (the resultant length of the lobe-weighted directions taken as 1)
 *   LTC__MP_GEO      phi = sqrt(E |mu|/pi) normalize(M mu) (the geometric mean of the two magnitudes) */
/*   LTC__MP_QUAD     phi = M mu hbar/pi, hbar = 3/4 h(mu/|mu|) + 1/4 mean_k h(p_k), h(w) = 1/|M w|, p_k the
 *                    clipped T0's vertices (the centroid-and-vertices rule for the mean of 1/|M w|) */
/*   LTC__MP_JAC      phi = E R normalize(M mu), R = 1 - (1 - |mu|/(pi E)) |J|_F^2/2 (the resultant length carried
 *                    through the Jacobian of w0 -> M w0/|M w0|; see integrate_ref.c) */
enum { LTC__MP_MEAN = 0, LTC__MP_CENTROID = 1, LTC__MP_EFULL = 2, LTC__MP_GEO = 3, LTC__MP_QUAD = 4, LTC__MP_JAC = 5 };
void ltc__ref_moments_closed(const ltc__ref_lobe *l, const double v[3][3], int mp, double *e, double phi[3]);

/* The magnitude of the terms the closed form sums: amplitude * (perimeter of T0 clipped)/(2 pi). Float
 * results can differ by a few ulps of this (not of the result, which can be much smaller after
 * cancellation); the SIMD agreement tests measure in these units. */
double ltc__ref_sum_scale(const ltc__ref_lobe *l, const double v[3][3]);

#endif
