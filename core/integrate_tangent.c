/* core/integrate_tangent.c -- forward-mode (tangent) derivative of the LTC moments of a triangle
 * (ltc_integrate_moments_tangent, include/ltcir/integrate.h).
 *
 * The computation is the one of core/kernels/integrate.c, step for step, on dual numbers (value, tangent):
 * q_k = M^-1 v_k normalised, clipped to z >= 0 (each edge keeps its part above the horizon, plus the horizon
 * arc from the exit to the entry crossing), the edge sums of E, Omega and mu, then |E|, the Jacobian-corrected
 * |Phi| and its clamp, Phi = amplitude |Phi| normalize(M mu). Scalar float; two differences from the kernel's
 * arithmetic, both within float rounding of its values: the edge factor l/|a x b| is atan2(|c|, a.b)/|c| (the
 * kernel's degree-9 polynomial agrees to 1.1e-7), and each vertex is normalised with its own division (the
 * kernel shares one among three). The tangents are exact derivatives of these formulas; where the formulas
 * switch branch (a vertex crossing the horizon, the one-sided cut, the clamp of |Phi|) they are those of the
 * branch taken. Cost per triangle against the forward kernels: docs/integrate.md, "Derivatives".
 */
#include <math.h>

#include "ltcir/integrate.h"

#define INV_2PI 0.159154943092f
#define INV_PI 0.318309886184f

/* ---- dual numbers: value v and derivative d along the caller's parameter ---------------------------- */

typedef struct dual {
    float v, d;
} dual;

typedef struct dual3 {
    dual x, y, z;
} dual3;

static inline dual dn(float v, float d)
{
    dual r;
    r.v = v, r.d = d;
    return r;
}

static inline dual dn_add(dual a, dual b) { return dn(a.v + b.v, a.d + b.d); }
static inline dual dn_sub(dual a, dual b) { return dn(a.v - b.v, a.d - b.d); }
static inline dual dn_mul(dual a, dual b) { return dn(a.v * b.v, a.d * b.v + a.v * b.d); }
static inline dual dn_scale(dual a, float s) { return dn(a.v * s, a.d * s); }
static inline dual dn_abs(dual a) { return a.v < 0.0f ? dn(-a.v, -a.d) : a; }

static inline dual dn_div(dual a, dual b)
{
    float q = a.v / b.v;
    return dn(q, (a.d - q * b.d) / b.v);
}

/* sqrt of a positive value */
static inline dual dn_sqrt(dual a)
{
    float s = sqrtf(a.v);
    return dn(s, a.d / (2.0f * s));
}

/* atan2 of (y, x) not both zero */
static inline dual dn_atan2(dual y, dual x)
{
    float r2 = x.v * x.v + y.v * y.v;
    return dn(atan2f(y.v, x.v), r2 > 0.0f ? (x.v * y.d - y.v * x.d) / r2 : 0.0f);
}

static inline dual3 d3(dual x, dual y, dual z)
{
    dual3 r;
    r.x = x, r.y = y, r.z = z;
    return r;
}

static inline dual3 d3_add(dual3 a, dual3 b) { return d3(dn_add(a.x, b.x), dn_add(a.y, b.y), dn_add(a.z, b.z)); }
static inline dual3 d3_sub(dual3 a, dual3 b) { return d3(dn_sub(a.x, b.x), dn_sub(a.y, b.y), dn_sub(a.z, b.z)); }
static inline dual3 d3_mul(dual3 a, dual s) { return d3(dn_mul(a.x, s), dn_mul(a.y, s), dn_mul(a.z, s)); }

static inline dual d3_dot(dual3 a, dual3 b)
{
    return dn_add(dn_mul(a.x, b.x), dn_add(dn_mul(a.y, b.y), dn_mul(a.z, b.z)));
}

static inline dual3 d3_cross(dual3 a, dual3 b)
{
    return d3(dn_sub(dn_mul(a.y, b.z), dn_mul(a.z, b.y)), dn_sub(dn_mul(a.z, b.x), dn_mul(a.x, b.z)),
              dn_sub(dn_mul(a.x, b.y), dn_mul(a.y, b.x)));
}

/* (A + t dA) w and (A + t dA)^T w for row-major A */
static inline dual mat_row(const float *a, const float *da, int s, dual3 w)
{
    return dn_add(dn_mul(dn(a[0], da[0]), w.x), dn_add(dn_mul(dn(a[s], da[s]), w.y), dn_mul(dn(a[2 * s], da[2 * s]), w.z)));
}

static inline dual3 d3_mat(const float a[9], const float da[9], dual3 w)
{
    return d3(mat_row(a, da, 1, w), mat_row(a + 3, da + 3, 1, w), mat_row(a + 6, da + 6, 1, w));
}

static inline dual3 d3_mat_t(const float a[9], const float da[9], dual3 w)
{
    return d3(mat_row(a, da, 3, w), mat_row(a + 1, da + 1, 3, w), mat_row(a + 2, da + 2, 3, w));
}

static inline int finite_n(const float *a, int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (!(a[i] - a[i] == 0.0f))
            return 0;
    return 1;
}

/* q normalised (value and tangent), as the kernels' lv3_unit3: a vector whose squared length is outside
 * [1e-20, 1e20] is first scaled (value and tangent alike, which leaves the unit vector's tangent as it is) by
 * powers of two until its largest component is in [2^-32, 2^32]. 0 for a zero or non-finite vector. */
static int d3_unit(dual3 q, dual3 *u)
{
    dual l2 = d3_dot(q, q), inv;
    if (!(l2.v >= 1e-20f && l2.v <= 1e20f)) {
        float s = fabsf(q.x.v), f;
        int step;
        if (!finite_n(&q.x.v, 1) || !finite_n(&q.y.v, 1) || !finite_n(&q.z.v, 1))
            return 0;
        if (fabsf(q.y.v) > s)
            s = fabsf(q.y.v);
        if (fabsf(q.z.v) > s)
            s = fabsf(q.z.v);
        for (step = 0; step < 2; step++) {
            f = s > 0x1p32f ? 0x1p-64f : s < 0x1p-32f ? 0x1p64f : 1.0f;
            q.x = dn_scale(q.x, f), q.y = dn_scale(q.y, f), q.z = dn_scale(q.z, f);
            s *= f;
        }
        l2 = d3_dot(q, q);
        if (!(l2.v >= 1e-20f && l2.v <= 1e20f))
            return 0;
    }
    inv = dn_div(dn(1.0f, 0.0f), dn_sqrt(l2));
    *u = d3_mul(q, inv);
    return 1;
}

/* d/dtheta (theta / sin theta) = (sin theta - theta cos theta) / sin^2 theta; its Taylor series below 0.6
 * (6 terms, 2e-8 relative there), where the closed form loses digits to cancellation */
static float theta_over_sin_slope(float theta, float s, float c)
{
    if (theta < 0.6f) {
        float t2 = theta * theta;
        float p = 1414477.0f / 54486432000.0f;
        p = p * t2 + 73.0f / 342144.0f;
        p = p * t2 + 127.0f / 75600.0f;
        p = p * t2 + 31.0f / 2520.0f;
        p = p * t2 + 7.0f / 90.0f;
        p = p * t2 + 1.0f / 3.0f;
        return p * theta;
    }
    return (s - theta * c) / (s * s);
}

typedef struct dual_acc {
    dual e;  /* sum l (n.z) */
    dual om; /* half the apex-z solid angle */
    dual3 m; /* sum (n.z) I_e */
} dual_acc;

/* the arc from a to b (unit vectors; `horizon`: both on z = 0), as the kernels' edge() */
static void d_edge(dual_acc *acc, dual3 a, dual3 b, int horizon)
{
    const dual one = dn(1.0f, 0.0f);
    dual3 dba = d3_sub(b, a), c = d3_cross(a, dba), t;
    dual d = d3_dot(a, b), s2 = d3_dot(c, c), s, theta, f, le, fm;
    if (!(s2.v > 1e-37f))
        return;
    s = dn_sqrt(s2);
    theta = dn_atan2(s, d);
    /* l (n.z) = (theta / sin theta) c.z, the factor and its derivative through theta */
    f = dn(theta.v / s.v, theta_over_sin_slope(theta.v, s.v, d.v) * theta.d);
    le = dn_mul(f, c.z);
    acc->e = dn_add(acc->e, le);
    if (horizon)
        acc->om = dn_add(acc->om, dn_scale(le, 0.5f));
    else
        acc->om = dn_add(acc->om, dn_atan2(c.z, dn_add(dn_add(dn_add(one, d), a.z), b.z)));
    if (d.v >= 0.0f) { /* arcs up to pi/2: tan(l/2)(a + b) = |c| (a + b)/(1 + a.b) */
        fm = dn_div(c.z, dn_add(one, d));
        t = d3_add(a, b);
    } else { /* longer ones: (b - a) x n */
        fm = dn_div(c.z, s2);
        t = d3_cross(dba, c);
    }
    acc->m = d3_add(acc->m, d3_mul(t, fm));
}

/* the horizon crossing of the edge (a, b) whose ends are on opposite sides: |a.z| b + |b.z| a, normalised on
 * z = 0; (1, 0, 0) where that vanishes (as the kernels' crossings()) */
static dual3 d_crossing(dual3 a, dual3 b)
{
    const dual zero = dn(0.0f, 0.0f);
    dual wa = dn_abs(b.z), wb = dn_abs(a.z), l2;
    dual3 x;
    x.x = dn_add(dn_mul(wb, b.x), dn_mul(wa, a.x));
    x.y = dn_add(dn_mul(wb, b.y), dn_mul(wa, a.y));
    x.z = zero; /* |a.z| b.z + |b.z| a.z = 0, and so is its derivative */
    l2 = dn_add(dn_mul(x.x, x.x), dn_mul(x.y, x.y));
    if (!(l2.v > 1e-24f))
        return d3(dn(1.0f, 0.0f), zero, zero);
    return d3_mul(x, dn_div(dn(1.0f, 0.0f), dn_sqrt(l2)));
}

static void moments_zero(ltc_moments *m)
{
    m->e = m->phi[0] = m->phi[1] = m->phi[2] = 0.0f;
}

/* Phi from the edge sums: mu = (1/3)[z Omega + sum (n.z) I_e] oriented by sgn, W = M mu,
 * Phi = amplitude |Phi| W/|W| with |Phi| = |E| - (|E| - |mu|/pi) |J|_F^2 / 2 clamped to [0, |E|],
 * |J|_F^2 = (|M|_F^2 - |M^T W|^2/|W|^2) |mu|^2/|W|^2. Phi stays 0 where mu or W vanishes. */
static void d_phi(const ltc_lobe *lobe, const ltc_lobe *dlobe, const dual_acc *acc, float sgn, dual amp, dual ea,
                  ltc_moments *out, ltc_moments *dout)
{
    dual3 mu, w, mtw;
    dual lm2, lw2, inv_lw, inv_lw2, mf2 = dn(0.0f, 0.0f), j2, pmag, f;
    int k;
    mu.x = dn_scale(acc->m.x, sgn / 3.0f);
    mu.y = dn_scale(acc->m.y, sgn / 3.0f);
    mu.z = dn_scale(dn_add(dn_scale(acc->om, 2.0f), acc->m.z), sgn / 3.0f);
    w = d3_mat(lobe->m, dlobe->m, mu);
    lm2 = d3_dot(mu, mu);
    lw2 = d3_dot(w, w);
    if (!(lm2.v > 1e-30f) || !(lw2.v > 1e-30f))
        return;
    inv_lw = dn_div(dn(1.0f, 0.0f), dn_sqrt(lw2));
    inv_lw2 = dn_mul(inv_lw, inv_lw);
    mtw = d3_mat_t(lobe->m, dlobe->m, w);
    for (k = 0; k < 9; k++) {
        dual mk = dn(lobe->m[k], dlobe->m[k]);
        mf2 = dn_add(mf2, dn_mul(mk, mk));
    }
    j2 = dn_mul(dn_sub(mf2, dn_mul(d3_dot(mtw, mtw), inv_lw2)), dn_mul(lm2, inv_lw2));
    pmag = dn_sub(ea, dn_mul(dn_sub(ea, dn_scale(dn_sqrt(lm2), INV_PI)), dn_scale(j2, 0.5f)));
    if (pmag.v < 0.0f) /* the clamp: the derivative of the bound that holds */
        pmag = dn(0.0f, 0.0f);
    else if (pmag.v > ea.v)
        pmag = ea;
    f = dn_mul(dn_mul(amp, pmag), inv_lw);
    out->phi[0] = f.v * w.x.v, dout->phi[0] = f.d * w.x.v + f.v * w.x.d;
    out->phi[1] = f.v * w.y.v, dout->phi[1] = f.d * w.y.v + f.v * w.y.d;
    out->phi[2] = f.v * w.z.v, dout->phi[2] = f.d * w.z.v + f.v * w.z.d;
}

void ltc_integrate_moments_tangent(const ltc_lobe *lobe, const ltc_lobe *dlobe, const float v[3][3], unsigned flags,
                                   ltc_moments *out, ltc_moments *dout)
{
    const dual zero = dn(0.0f, 0.0f);
    dual3 q[3], x[3], xout, xin;
    dual_acc acc;
    dual e, amp, ea;
    float sgn;
    int up[3], k, exits = 0;
    if (out)
        moments_zero(out);
    if (dout)
        moments_zero(dout);
    if (!lobe || !dlobe || !v || !out || !dout)
        return;
    if (!finite_n(lobe->minv, 9) || !finite_n(lobe->m, 9) || !finite_n(&lobe->amplitude, 1) ||
        !finite_n(dlobe->minv, 9) || !finite_n(dlobe->m, 9) || !finite_n(&dlobe->amplitude, 1))
        return;
    for (k = 0; k < 3; k++) {
        dual3 p;
        if (!finite_n(v[k], 3))
            return;
        p = d3(dn(v[k][0], 0.0f), dn(v[k][1], 0.0f), dn(v[k][2], 0.0f));
        if (!d3_unit(d3_mat(lobe->minv, dlobe->minv, p), &q[k]))
            return;
        up[k] = q[k].z.v >= 0.0f;
    }
    if (!up[0] && !up[1] && !up[2])
        return;
    /* clipping: each edge's part above the horizon, then the horizon arc from the exit to the entry */
    acc.e = acc.om = zero;
    acc.m = d3(zero, zero, zero);
    xout = xin = acc.m;
    for (k = 0; k < 3; k++) {
        int k1 = (k + 1) % 3;
        if (up[k] != up[k1])
            x[k] = d_crossing(q[k], q[k1]);
        if (up[k] && up[k1]) {
            d_edge(&acc, q[k], q[k1], 0);
        } else if (up[k]) { /* exit */
            d_edge(&acc, q[k], x[k], 0);
            xout = x[k], exits = 1;
        } else if (up[k1]) { /* entry */
            d_edge(&acc, x[k], q[k1], 0);
            xin = x[k];
        }
    }
    if (exits)
        d_edge(&acc, xout, xin, 1);
    e = dn_scale(acc.e, INV_2PI);
    if (!(flags & LTC_INT_TWO_SIDED) && e.v < 0.0f) /* one-sided: a clockwise clipped part gives nothing */
        return;
    sgn = e.v < 0.0f ? -1.0f : 1.0f;
    ea = dn_scale(e, sgn);
    amp = dn(lobe->amplitude, dlobe->amplitude);
    out->e = amp.v * ea.v;
    dout->e = amp.d * ea.v + amp.v * ea.d;
    d_phi(lobe, dlobe, &acc, sgn, amp, ea, out, dout);
    if (!finite_n(&out->e, 1) || !finite_n(out->phi, 3) || !finite_n(&dout->e, 1) || !finite_n(dout->phi, 3)) {
        moments_zero(out);
        moments_zero(dout);
    }
}
