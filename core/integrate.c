/* core/integrate.c -- spherical-polygon primitives, axial moments, gradation lights, and the per-item and
 * batch entry points of the LTC integrals (see include/ltcir/integrate.h). The per-item LTC integrals run the
 * scalar back end of core/kernels/integrate.c, so they are the reference the SIMD back ends are held to. */
#include <math.h>

#include "ltcir/integrate.h"
#include "simd/kernels.h"
#include "internal.h"


static int finite3(const float a[3])
{
    return a[0] - a[0] == 0.0f && a[1] - a[1] == 0.0f && a[2] - a[2] == 0.0f;
}

static float dot3(const float a[3], const float b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static float len3(const float a[3])
{
    return sqrtf(dot3(a, a));
}

static void cross3(const float a[3], const float b[3], float c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* a x b as a x (b - a) (accurate for nearby unit vectors) */
static void cross_edge(const float a[3], const float b[3], float c[3])
{
    float d[3];
    d[0] = b[0] - a[0], d[1] = b[1] - a[1], d[2] = b[2] - a[2];
    cross3(a, d, c);
}

/* b = a times a power of two that brings its largest component into [2^-32, 2^32] (a itself when it is there
 * already, or zero): two steps reach that from any finite float. The direction is kept exactly (components
 * more than 2^90 below the largest may lose bits as subnormals), and the squared length can then neither
 * overflow nor underflow. The SIMD kernels do the same (core/kernels/integrate.c, lv3_unit3). */
static void prescale3(const float a[3], float b[3])
{
    float s = fabsf(a[0]), f;
    int k, step;
    if (fabsf(a[1]) > s)
        s = fabsf(a[1]);
    if (fabsf(a[2]) > s)
        s = fabsf(a[2]);
    b[0] = a[0], b[1] = a[1], b[2] = a[2];
    for (step = 0; step < 2; step++) {
        f = s > 0x1p32f ? 0x1p-64f : s < 0x1p-32f && s > 0.0f ? 0x1p64f : 1.0f;
        for (k = 0; k < 3; k++)
            b[k] *= f;
        s *= f;
    }
}

/* 1 and unit u on success; 0 for a zero or non-finite vector (any finite non-zero length is fine) */
static int unit3(const float a_in[3], float u[3])
{
    float l2, inv, a[3];
    if (!finite3(a_in))
        return 0;
    prescale3(a_in, a);
    l2 = dot3(a, a);
    if (!(l2 > 1e-30f) || !(l2 < 3.0e38f))
        return 0;
    inv = 1.0f / sqrtf(l2);
    u[0] = a[0] * inv, u[1] = a[1] * inv, u[2] = a[2] * inv;
    return 1;
}

float ltc_sph_edge_length(const float a[3], const float b[3])
{
    float ua[3], ub[3], c[3];
    if (!unit3(a, ua) || !unit3(b, ub))
        return 0.0f;
    cross_edge(ua, ub, c);
    return atan2f(len3(c), dot3(ua, ub));
}

int ltc_sph_edge_normal(const float a[3], const float b[3], float n[3])
{
    float ua[3], ub[3], c[3];
    n[0] = n[1] = n[2] = 0.0f;
    if (!unit3(a, ua) || !unit3(b, ub))
        return 0;
    cross_edge(ua, ub, c);
    return unit3(c, n);
}

float ltc_sph_solid_angle_signed(const float a[3], const float b[3], const float c[3])
{
    float ua[3], ub[3], uc[3], bc[3], num, den;
    if (!unit3(a, ua) || !unit3(b, ub) || !unit3(c, uc))
        return 0.0f;
    /* a.(b x c) = a.((b - a) x (c - a)) */
    {
        float e1[3], e2[3];
        e1[0] = ub[0] - ua[0], e1[1] = ub[1] - ua[1], e1[2] = ub[2] - ua[2];
        e2[0] = uc[0] - ua[0], e2[1] = uc[1] - ua[1], e2[2] = uc[2] - ua[2];
        cross3(e1, e2, bc);
    }
    num = dot3(ua, bc);
    den = 1.0f + dot3(ua, ub) + dot3(ub, uc) + dot3(uc, ua);
    return 2.0f * atan2f(num, den);
}

float ltc_sph_solid_angle(const float a[3], const float b[3], const float c[3])
{
    return fabsf(ltc_sph_solid_angle_signed(a, b, c));
}

static int clip_poly(const float (*v)[3], int n, float (*out)[3])
{
    float u[5][3];
    int k, m = 0;
    for (k = 0; k < n; k++)
        if (!unit3(v[k], u[k]))
            return 0;
    for (k = 0; k < n; k++) {
        const float *p = u[k], *q = u[(k + 1) % n];
        int pu = p[2] >= 0.0f, qu = q[2] >= 0.0f;
        if (pu) {
            out[m][0] = p[0], out[m][1] = p[1], out[m][2] = p[2];
            m++;
        }
        if (pu != qu) {
            float x[3], wp = fabsf(q[2]), wq = fabsf(p[2]);
            x[0] = wq * q[0] + wp * p[0];
            x[1] = wq * q[1] + wp * p[1];
            x[2] = 0.0f;
            if (unit3(x, out[m]))
                m++;
        }
    }
    return m >= 3 ? m : 0;
}

int ltc_sph_clip_triangle(const float v[3][3], float out[4][3])
{
    return clip_poly(v, 3, out);
}

int ltc_sph_clip_quad(const float v[4][3], float out[5][3])
{
    return clip_poly(v, 4, out);
}

/* sum_e l_e (c_e . w)/|c_e| */
static float edge_sum(const float (*v)[3], int n, const float w[3])
{
    float s = 0.0f;
    int k;
    for (k = 0; k < n; k++) {
        float a[3], b[3], c[3], cl;
        if (!unit3(v[k], a) || !unit3(v[(k + 1) % n], b))
            return 0.0f;
        cross_edge(a, b, c);
        cl = len3(c);
        if (cl > 1e-30f)
            s += atan2f(cl, dot3(a, b)) * dot3(c, w) / cl;
    }
    return s;
}

float ltc_sph_polygon_cosine(const float (*v)[3], int n)
{
    static const float z[3] = {0.0f, 0.0f, 1.0f};
    if (!v || n < 3)
        return 0.0f;
    return edge_sum(v, n, z) / (2.0f * LTC__PI_F);
}

/* tau1 and tau11 are per-item primitives (not the shading loop): they accumulate in double, which keeps the
 * cancellation between the Omega term and the edge terms of large triangles below 1e-7 absolute. Without
 * core's double paths (LTC_CORE_DOUBLE off, single-precision FPUs) they accumulate in float, and that bound
 * becomes about 6e-7 (measured before the switch to double, see docs/integrate.md). */
#ifdef LTC_CORE_DOUBLE
typedef double acc_t;
#  define ACC(x) x
#  define ACC_SQRT sqrt
#  define ACC_ATAN2 atan2
#  define ACC_TINY 1e-300
#else
typedef float acc_t;
#  define ACC(x) x##f
#  define ACC_SQRT sqrtf
#  define ACC_ATAN2 atan2f
#  define ACC_TINY 1e-36f
#endif
static int unit3d(const float a_in[3], acc_t u[3])
{
    acc_t l;
    float a[3];
    if (!finite3(a_in))
        return 0;
    prescale3(a_in, a); /* for the float accumulator; in double an exact no-op on the result */
    u[0] = (acc_t)a[0], u[1] = (acc_t)a[1], u[2] = (acc_t)a[2];
    l = ACC_SQRT(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    if (!(l > ACC(1e-15)) || !(l < ACC(1e38)))
        return 0;
    u[0] /= l, u[1] /= l, u[2] /= l;
    return 1;
}

static acc_t dot3d(const acc_t a[3], const acc_t b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross3d(const acc_t a[3], const acc_t b[3], acc_t c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

float ltc_tau1(const float (*v)[3], int n, const float w[3])
{
    acc_t wd[3], s = ACC(0.0);
    int k;
    if (!v || !w || n < 3 || !finite3(w))
        return 0.0f;
    wd[0] = (acc_t)w[0], wd[1] = (acc_t)w[1], wd[2] = (acc_t)w[2];
    for (k = 0; k < n; k++) {
        acc_t a[3], b[3], c[3], cl;
        if (!unit3d(v[k], a) || !unit3d(v[(k + 1) % n], b))
            return 0.0f;
        cross3d(a, b, c);
        cl = ACC_SQRT(dot3d(c, c));
        if (cl > ACC_TINY)
            s += ACC_ATAN2(cl, dot3d(a, b)) * dot3d(c, wd) / cl;
    }
    return (float)(ACC(0.5) * s);
}

float ltc_tau11(const float (*v)[3], int n, const float w[3], const float u[3])
{
    acc_t om = ACC(0.0), s = ACC(0.0), r, wd[3], ud[3], p[6][3];
    int k;
    if (!v || !w || !u || n < 3 || n > 6 || !finite3(w) || !finite3(u))
        return 0.0f;
    for (k = 0; k < 3; k++)
        wd[k] = (acc_t)w[k], ud[k] = (acc_t)u[k];
    for (k = 0; k < n; k++)
        if (!unit3d(v[k], p[k]))
            return 0.0f;
    for (k = 1; k + 1 < n; k++) { /* signed Van Oosterom-Strackee fan from p[0] */
        acc_t c[3];
        cross3d(p[k], p[k + 1], c);
        om += ACC(2.0) * ACC_ATAN2(dot3d(p[0], c), ACC(1.0) + dot3d(p[0], p[k]) + dot3d(p[k], p[k + 1]) + dot3d(p[k + 1], p[0]));
    }
    for (k = 0; k < n; k++) { /* (u . n)(w . I_e), I_e = (b - a) x n */
        const acc_t *a = p[k], *b = p[(k + 1) % n];
        acc_t c[3], dba[3], t[3], c2;
        cross3d(a, b, c);
        dba[0] = b[0] - a[0], dba[1] = b[1] - a[1], dba[2] = b[2] - a[2];
        cross3d(dba, c, t);
        c2 = dot3d(c, c);
        if (c2 > ACC_TINY)
            s += dot3d(ud, c) * dot3d(wd, t) / c2;
    }
    r = (dot3d(wd, ud) * om + s) / ACC(3.0);
    return r - r == ACC(0.0) ? (float)r : 0.0f;
}

static float sided(float e, unsigned flags)
{
    if (!(e - e == 0.0f))
        return 0.0f;
    if (flags & LTC_INT_TWO_SIDED)
        return fabsf(e);
    return e > 0.0f ? e : 0.0f;
}

float ltc_clipped_cosine_tri(const float v[3][3], unsigned flags)
{
    float p[4][3];
    int n = v ? ltc_sph_clip_triangle(v, p) : 0;
    return n ? sided(ltc_sph_polygon_cosine((const float(*)[3])p, n), flags) : 0.0f;
}

float ltc_clipped_cosine_quad(const float v[4][3], unsigned flags)
{
    float p[5][3];
    int n = v ? ltc_sph_clip_quad(v, p) : 0;
    return n ? sided(ltc_sph_polygon_cosine((const float(*)[3])p, n), flags) : 0.0f;
}

/* ---- gradation ---- */

ltc_status ltc_gradation_fit(const float v[3][3], const float rad[3], ltc_gradation_model model, ltc_gradation *out,
                        ltc_error *err)
{
    float u[3][3], e1[3], e2[3], nrm[3], t1[3], t2[3], d1, d2, n2;
    int k;
    if (!v || !rad || !out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_gradation_fit: NULL argument");
    if (model != LTC_GRADATION_LINEAR && model != LTC_GRADATION_AFFINE)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_gradation_fit: unknown model %d", (int)model);
    for (k = 0; k < 3; k++) {
        if (!finite3(v[k]) || !(rad[k] - rad[k] == 0.0f))
            return ltc_error_set(err, LTC_ERR_NOT_FINITE, "ltc_gradation_fit: vertex %d not finite", k);
        if (!unit3(v[k], u[k]))
            return ltc_error_set(err, LTC_ERR_DEGENERATE, "ltc_gradation_fit: vertex %d has zero length", k);
    }
    for (k = 0; k < 3; k++) {
        e1[k] = u[1][k] - u[0][k];
        e2[k] = u[2][k] - u[0][k];
    }
    cross3(e1, e2, nrm); /* normal of the vertices' plane; u0 . nrm = det[u0 u1 u2] */
    n2 = dot3(nrm, nrm);
    if (!(n2 > 1e-30f))
        return ltc_error_set(err, LTC_ERR_DEGENERATE, "ltc_gradation_fit: collinear vertices");
    /* the affine model: g in the plane, from edge differences (well conditioned) */
    d1 = rad[1] - rad[0];
    d2 = rad[2] - rad[0];
    cross3(e2, nrm, t1);
    cross3(nrm, e1, t2);
    for (k = 0; k < 3; k++)
        out->slope[k] = (d1 * t1[k] + d2 * t2[k]) / n2;
    out->constant = rad[0] - dot3(out->slope, u[0]);
    if (model == LTC_GRADATION_LINEAR) {
        /* g_lin = g_aff + lambda nrm with g_lin . u0 = rad0: lambda = c_aff / (nrm . u0), nrm . u0 = det V */
        float det = dot3(u[0], nrm), lam;
        if (!(fabsf(det) > 1e-12f))
            return ltc_error_set(err, LTC_ERR_DEGENERATE, "ltc_gradation_fit: vertices coplanar with the origin");
        lam = out->constant / det;
        for (k = 0; k < 3; k++)
            out->slope[k] += lam * nrm[k];
        out->constant = 0.0f;
    }
    if (!finite3(out->slope) || !(out->constant - out->constant == 0.0f))
        return ltc_error_set(err, LTC_ERR_DEGENERATE, "ltc_gradation_fit: ill-conditioned triangle");
    return LTC_OK;
}

float ltc_gradation_radiance(const ltc_gradation *L, const float u[3])
{
    float w[3];
    if (!L || !u || !unit3(u, w))
        return 0.0f;
    return L->constant + dot3(L->slope, w);
}

/* ---- LTC integrals (scalar back end of the batch kernel) ---- */

static void tri_soa_of(const float v[3][3], float flat[9])
{
    int k, c;
    for (k = 0; k < 3; k++)
        for (c = 0; c < 3; c++)
            flat[3 * k + c] = v[k][c];
}

float ltc_integrate_const(const ltc_lobe *lobe, const float v[3][3], unsigned flags)
{
    float flat[9], e = 0.0f;
    const float *ptr[9];
    int k;
    if (!lobe || !v)
        return 0.0f;
    tri_soa_of(v, flat);
    for (k = 0; k < 9; k++)
        ptr[k] = flat + k;
    ltc__int_tris_scalar(lobe->minv, lobe->m, lobe->amplitude, (int)(flags & LTC_INT_TWO_SIDED), 1, ptr, &e, NULL,
                         NULL, NULL);
    return e;
}

void ltc_integrate_moments(const ltc_lobe *lobe, const float v[3][3], unsigned flags, ltc_moments *out)
{
    float flat[9];
    const float *ptr[9];
    int k;
    if (!out)
        return;
    out->e = out->phi[0] = out->phi[1] = out->phi[2] = 0.0f;
    if (!lobe || !v)
        return;
    tri_soa_of(v, flat);
    for (k = 0; k < 9; k++)
        ptr[k] = flat + k;
    ltc__int_tris_scalar(lobe->minv, lobe->m, lobe->amplitude, (int)(flags & LTC_INT_TWO_SIDED), 1, ptr, &out->e,
                         &out->phi[0], &out->phi[1], &out->phi[2]);
}

float ltc_gradation_apply(const ltc_gradation *L, const ltc_moments *mom)
{
    float r;
    if (!L || !mom)
        return 0.0f;
    r = L->constant * mom->e + dot3(L->slope, mom->phi);
    return r - r == 0.0f ? r : 0.0f;
}

float ltc_integrate_gradation(const ltc_lobe *lobe, const float v[3][3], const ltc_gradation *L, unsigned flags)
{
    ltc_moments m;
    ltc_integrate_moments(lobe, v, flags, &m);
    return ltc_gradation_apply(L, &m);
}

float ltc_gradation_diffuse(const float v[3][3], const ltc_gradation *L, unsigned flags)
{
    ltc_lobe id;
    ltc_lobe_identity(&id);
    return ltc_integrate_gradation(&id, v, L, flags);
}

/* ---- batches ---- */

ltc_status ltc_integrate_batch(ltc_simd_backend backend, const ltc_lobe *lobe, const ltc_tri_soa *tris, size_t n,
                               unsigned flags, float *e, float *phi_x, float *phi_y, float *phi_z, ltc_error *err)
{
    int k, nphi = (phi_x != NULL) + (phi_y != NULL) + (phi_z != NULL);
    if (!lobe || !tris)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_integrate_batch: NULL %s", lobe ? "tris" : "lobe");
    if (nphi != 0 && nphi != 3)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_integrate_batch: give all of phi_x/y/z or none");
    if (!e && nphi == 0)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_integrate_batch: no output");
    if (n == 0)
        return LTC_OK;
    for (k = 0; k < 9; k++)
        if (!tris->v[k])
            return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_integrate_batch: tris->v[%d] is NULL", k);
    if (!ltc__int_tris_on(backend, lobe->minv, lobe->m, lobe->amplitude, (int)(flags & LTC_INT_TWO_SIDED), n,
                          tris->v, e, phi_x, phi_y, phi_z))
        return ltc_error_set(err, LTC_ERR_UNSUPPORTED, "ltc_integrate_batch: back end %s not built",
                             ltc_simd_name(backend));
    return LTC_OK;
}

ltc_status ltc_integrate_lobes_batch(ltc_simd_backend backend, const ltc_lobe_soa *lobes, size_t n,
                                     const float v[3][3], unsigned flags, float *e, float *phi_x, float *phi_y,
                                     float *phi_z, ltc_error *err)
{
    int k, nphi = (phi_x != NULL) + (phi_y != NULL) + (phi_z != NULL);
    float flat[9];
    if (!lobes || !v)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_integrate_lobes_batch: NULL %s", lobes ? "v" : "lobes");
    if (nphi != 0 && nphi != 3)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_integrate_lobes_batch: give all of phi_x/y/z or none");
    if (!e && nphi == 0)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_integrate_lobes_batch: no output");
    if (n == 0)
        return LTC_OK;
    if (!lobes->amplitude)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_integrate_lobes_batch: lobes->amplitude is NULL");
    for (k = 0; k < 9; k++)
        if (!lobes->minv[k] || (nphi && !lobes->m[k]))
            return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_integrate_lobes_batch: lobes->%s[%d] is NULL",
                                 lobes->minv[k] ? "m" : "minv", k);
    tri_soa_of(v, flat);
    if (!ltc__int_lobes_on(backend, lobes->minv, lobes->m, lobes->amplitude, (int)(flags & LTC_INT_TWO_SIDED), n,
                           flat, e, phi_x, phi_y, phi_z))
        return ltc_error_set(err, LTC_ERR_UNSUPPORTED, "ltc_integrate_lobes_batch: back end %s not built",
                             ltc_simd_name(backend));
    return LTC_OK;
}
