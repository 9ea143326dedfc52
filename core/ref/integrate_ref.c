/* core/ref/integrate_ref.c -- double-precision references for the integration kernels (see
 * core/ref/integrate_ref.h). Adaptive quadrature; no closed-form edge sums except in *_closed. */
#include <math.h>

#include "integrate_ref.h"
#include "internal.h"


static double d3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void x3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static void mv(const double m[9], const double a[3], double r[3])
{
    r[0] = m[0] * a[0] + m[1] * a[1] + m[2] * a[2];
    r[1] = m[3] * a[0] + m[4] * a[1] + m[5] * a[2];
    r[2] = m[6] * a[0] + m[7] * a[1] + m[8] * a[2];
}

static int unit(const double a[3], double u[3])
{
    double l = sqrt(d3(a, a));
    if (!(l > 0.0) || !(l - l == 0.0))
        return 0;
    u[0] = a[0] / l, u[1] = a[1] / l, u[2] = a[2] / l;
    return 1;
}

static void inv3(const double a[9], double o[9])
{
    double c00 = a[4] * a[8] - a[5] * a[7], c01 = a[5] * a[6] - a[3] * a[8], c02 = a[3] * a[7] - a[4] * a[6];
    double det = a[0] * c00 + a[1] * c01 + a[2] * c02;
    o[0] = c00 / det;
    o[1] = (a[2] * a[7] - a[1] * a[8]) / det;
    o[2] = (a[1] * a[5] - a[2] * a[4]) / det;
    o[3] = c01 / det;
    o[4] = (a[0] * a[8] - a[2] * a[6]) / det;
    o[5] = (a[2] * a[3] - a[0] * a[5]) / det;
    o[6] = c02 / det;
    o[7] = (a[1] * a[6] - a[0] * a[7]) / det;
    o[8] = (a[0] * a[4] - a[1] * a[3]) / det;
}

static double det3(const double a[9])
{
    return a[0] * (a[4] * a[8] - a[5] * a[7]) + a[1] * (a[5] * a[6] - a[3] * a[8]) + a[2] * (a[3] * a[7] - a[4] * a[6]);
}

void ltc__ref_lobe_params(ltc__ref_lobe *l, double theta_t, double amplitude, double m11, double m22, double m31)
{
    double c = cos(theta_t), s = sin(theta_t);
    l->m[0] = c * m11 - s * m31, l->m[1] = 0.0, l->m[2] = -s;
    l->m[3] = 0.0, l->m[4] = m22, l->m[5] = 0.0;
    l->m[6] = s * m11 + c * m31, l->m[7] = 0.0, l->m[8] = c;
    inv3(l->m, l->minv);
    l->amplitude = amplitude;
}

void ltc__ref_lobe_of(ltc__ref_lobe *l, const ltc_lobe *f)
{
    int k;
    for (k = 0; k < 9; k++) /* the kernels transform by the stored M^-1: take it exactly */
        l->minv[k] = (double)f->minv[k];
    inv3(l->minv, l->m);
    l->amplitude = (double)f->amplitude;
}

double ltc__ref_lobe_eval(const ltc__ref_lobe *l, const double w[3])
{
    double u[3], q[3], lq;
    if (!unit(w, u))
        return 0.0;
    mv(l->minv, u, q);
    lq = sqrt(d3(q, q));
    if (!(q[2] > 0.0))
        return 0.0;
    return l->amplitude * fabs(det3(l->minv)) * (q[2] / lq) / (LTC__PI_D * lq * lq * lq);
}

/* ---- adaptive quadrature over a radially projected flat triangle ---- */

#define GL_N 8
typedef struct quad_ctx {
    double x[GL_N], w[GL_N]; /* Gauss-Legendre on [0, 1] */
    ltc__ref_fn f;
    void *ctx;
    double det; /* |det(a, b, c)| of the top triangle: the same plane for every sub-triangle */
} quad_ctx;

static void gl_nodes(quad_ctx *q)
{
    int i, j, it;
    for (i = 0; i < GL_N; i++) {
        double x = cos(LTC__PI_D * (i + 0.75) / (GL_N + 0.5)), dp = 1.0;
        for (it = 0; it < 100; it++) {
            double p0 = 1.0, p1 = x, dx;
            for (j = 2; j <= GL_N; j++) {
                double p2 = ((2.0 * j - 1.0) * x * p1 - (j - 1.0) * p0) / j;
                p0 = p1;
                p1 = p2;
            }
            dp = GL_N * (x * p1 - p0) / (x * x - 1.0);
            dx = p1 / dp;
            x -= dx;
            if (fabs(dx) < 1e-16)
                break;
        }
        q->x[i] = 0.5 * (1.0 - x);
        q->w[i] = 1.0 / ((1.0 - x * x) * dp * dp); /* 2/((1-x^2)P'^2) on [-1,1], halved */
    }
}

/* integral over the flat triangle abc (the sub-triangle), dw = det / |p|^3 dA / (2 area) ... in (s, t):
 * p = a + s (b - a) + t (c - a); the Jacobian to the top triangle's (s, t) is folded into `scale`. */
static double rule(const quad_ctx *q, const double a[3], const double b[3], const double c[3], double scale)
{
    double sum = 0.0;
    int i, j;
    for (i = 0; i < GL_N; i++) {
        double u = q->x[i], wu = q->w[i] * (1.0 - u);
        for (j = 0; j < GL_N; j++) {
            double s = u, t = (1.0 - u) * q->x[j], p[3], r2, r, un[3];
            int k;
            for (k = 0; k < 3; k++)
                p[k] = a[k] + s * (b[k] - a[k]) + t * (c[k] - a[k]);
            r2 = d3(p, p);
            r = sqrt(r2);
            if (!(r > 0.0))
                continue;
            un[0] = p[0] / r, un[1] = p[1] / r, un[2] = p[2] / r;
            sum += wu * q->w[j] * q->f(un, q->ctx) / (r2 * r);
        }
    }
    return sum * q->det * scale;
}

static double adapt(const quad_ctx *q, const double a[3], const double b[3], const double c[3], double scale,
                    double whole, double tol, int depth)
{
    double ab[3], bc[3], ca[3], parts[4], sum;
    int k;
    for (k = 0; k < 3; k++) {
        ab[k] = 0.5 * (a[k] + b[k]);
        bc[k] = 0.5 * (b[k] + c[k]);
        ca[k] = 0.5 * (c[k] + a[k]);
    }
    parts[0] = rule(q, a, ab, ca, scale * 0.25);
    parts[1] = rule(q, ab, b, bc, scale * 0.25);
    parts[2] = rule(q, ca, bc, c, scale * 0.25);
    parts[3] = rule(q, bc, ca, ab, scale * 0.25);
    sum = parts[0] + parts[1] + parts[2] + parts[3];
    if (depth >= 7 || (depth >= 1 && fabs(sum - whole) <= tol))
        return sum;
    return adapt(q, a, ab, ca, scale * 0.25, parts[0], tol * 0.5, depth + 1) +
           adapt(q, ab, b, bc, scale * 0.25, parts[1], tol * 0.5, depth + 1) +
           adapt(q, ca, bc, c, scale * 0.25, parts[2], tol * 0.5, depth + 1) +
           adapt(q, bc, ca, ab, scale * 0.25, parts[3], tol * 0.5, depth + 1);
}

double ltc__ref_quad_tri(const double a[3], const double b[3], const double c[3], ltc__ref_fn f, void *ctx,
                         double tol)
{
    quad_ctx q;
    double bc[3], ua[3], ub[3], uc[3];
    if (!unit(a, ua) || !unit(b, ub) || !unit(c, uc))
        return 0.0;
    gl_nodes(&q);
    q.f = f;
    q.ctx = ctx;
    /* work on the unit vertices' plane: det = |ua . (ub x uc)| */
    x3(ub, uc, bc);
    q.det = fabs(d3(ua, bc));
    if (q.det == 0.0)
        return 0.0;
    {
        double whole = rule(&q, ua, ub, uc, 1.0);
        return adapt(&q, ua, ub, uc, 1.0, whole, tol * fabs(whole) + 1e-300, 0);
    }
}

int ltc__ref_clip(const double (*in)[3], int n, const double h[3], double (*out)[3])
{
    int k, m = 0;
    for (k = 0; k < n; k++) {
        const double *p = in[k], *q = in[(k + 1) % n];
        double hp = d3(h, p), hq = d3(h, q);
        if (hp >= 0.0) {
            out[m][0] = p[0], out[m][1] = p[1], out[m][2] = p[2];
            m++;
        }
        if ((hp >= 0.0) != (hq >= 0.0)) {
            double t = hp / (hp - hq), x[3];
            int j;
            for (j = 0; j < 3; j++)
                x[j] = p[j] + t * (q[j] - p[j]);
            if (unit(x, out[m]))
                m++;
        }
    }
    return m >= 3 ? m : 0;
}

int ltc__ref_orientation(const double v[3][3])
{
    double c[3], d;
    x3(v[1], v[2], c);
    d = d3(v[0], c);
    return d > 0.0 ? 1 : (d < 0.0 ? -1 : 0);
}

/* integral of f over a clipped polygon, fan from vertex 0 */
static double quad_poly(double (*p)[3], int n, ltc__ref_fn f, void *ctx, double tol)
{
    double s = 0.0;
    int k;
    for (k = 1; k + 1 < n; k++)
        s += ltc__ref_quad_tri(p[0], p[k], p[k + 1], f, ctx, tol);
    return s;
}

static double f_cos(const double u[3], void *ctx)
{
    (void)ctx;
    return u[2] > 0.0 ? u[2] / LTC__PI_D : 0.0;
}

double ltc__ref_clipped_cosine(const double v[3][3])
{
    static const double z[3] = {0.0, 0.0, 1.0};
    double u[3][3], p[4][3];
    int k, n;
    for (k = 0; k < 3; k++)
        if (!unit(v[k], u[k]))
            return 0.0;
    n = ltc__ref_clip((const double(*)[3])u, 3, z, p);
    return n ? quad_poly(p, n, f_cos, NULL, 1e-13) : 0.0;
}

typedef struct wv_ctx {
    const double *w, *v;
} wv_ctx;

static double f_wv(const double u[3], void *ctx)
{
    const wv_ctx *c = (const wv_ctx *)ctx;
    return d3(c->w, u) * d3(c->v, u);
}

double ltc__ref_tau11(const double v[3][3], const double w[3], const double u[3])
{
    wv_ctx c;
    c.w = w;
    c.v = u;
    return ltc__ref_quad_tri(v[0], v[1], v[2], f_wv, &c, 1e-13);
}

typedef struct ltc_ctx {
    const ltc__ref_lobe *l;
    double c;
    const double *g;
    int comp; /* -1: D L; 0..2: D w_comp */
} ltc_ctx;

/* in the cosine space: D0(w0) * L(M w0 / |M w0|) */
static double f_ltc0(const double u[3], void *ctx)
{
    const ltc_ctx *c = (const ltc_ctx *)ctx;
    double w[3], lw;
    if (!(u[2] > 0.0))
        return 0.0;
    mv(c->l->m, u, w);
    lw = sqrt(d3(w, w));
    w[0] /= lw, w[1] /= lw, w[2] /= lw;
    if (c->comp >= 0)
        return c->l->amplitude * u[2] / LTC__PI_D * w[c->comp];
    return c->l->amplitude * u[2] / LTC__PI_D * (c->c + (c->g ? d3(c->g, w) : 0.0));
}

/* the triangle v mapped through the lobe's M^-1 onto the unit sphere and clipped to the upper hemisphere
 * (the clamped cosine's domain): the vertex count of p (0..4); 0 also for a vertex M^-1 maps to zero */
static int cosine_polygon(const ltc__ref_lobe *l, const double v[3][3], double p[4][3])
{
    static const double z[3] = {0.0, 0.0, 1.0};
    double q[3][3];
    int k;
    for (k = 0; k < 3; k++) {
        double t[3];
        mv(l->minv, v[k], t);
        if (!unit(t, q[k]))
            return 0;
    }
    return ltc__ref_clip((const double(*)[3])q, 3, z, p);
}

/* int D L over the polygon p (n vertices) of the lobe's cosine space, *phi (if not NULL) int D w */
static double ltc_polygon(const ltc__ref_lobe *l, double (*p)[3], int n, double c, const double g[3], double phi[3])
{
    double r;
    ltc_ctx cx;
    int k;
    cx.l = l;
    cx.c = c;
    cx.g = g;
    cx.comp = -1;
    r = n ? quad_poly(p, n, f_ltc0, &cx, 1e-12) : 0.0;
    if (phi)
        for (k = 0; k < 3; k++) {
            cx.comp = k;
            phi[k] = n ? quad_poly(p, n, f_ltc0, &cx, 1e-12) : 0.0;
        }
    return r;
}

double ltc__ref_ltc(const ltc__ref_lobe *l, const double v[3][3], double c, const double g[3], double phi[3])
{
    double p[4][3];
    int n = cosine_polygon(l, v, p);
    return ltc_polygon(l, p, n, c, g, phi);
}

double ltc__ref_ltc_horizon(const ltc__ref_lobe *l, const double v[3][3], const double h[3], double c,
                            const double g[3], double phi[3])
{
    double p[4][3], p2[5][3], h0[3];
    int k, n = cosine_polygon(l, v, p);
    /* h.(M w0) = (M^T h).w0: the half-space in the cosine space */
    for (k = 0; k < 3; k++)
        h0[k] = l->m[k] * h[0] + l->m[3 + k] * h[1] + l->m[6 + k] * h[2];
    n = n ? ltc__ref_clip((const double(*)[3])p, n, h0, p2) : 0;
    return ltc_polygon(l, p2, n, c, g, phi);
}

static double f_ltc_direct(const double u[3], void *ctx)
{
    const ltc_ctx *c = (const ltc_ctx *)ctx;
    return ltc__ref_lobe_eval(c->l, u) * (c->c + (c->g ? d3(c->g, u) : 0.0));
}

double ltc__ref_ltc_direct(const ltc__ref_lobe *l, const double v[3][3], double c, const double g[3])
{
    double u[3][3], p[4][3], h[3];
    ltc_ctx cx;
    int k, n;
    for (k = 0; k < 3; k++)
        if (!unit(v[k], u[k]))
            return 0.0;
    h[0] = l->minv[6], h[1] = l->minv[7], h[2] = l->minv[8]; /* (M^-1 w).z >= 0 */
    n = ltc__ref_clip((const double(*)[3])u, 3, h, p);
    cx.l = l;
    cx.c = c;
    cx.g = g;
    cx.comp = -1;
    return n ? quad_poly(p, n, f_ltc_direct, &cx, 1e-10) : 0.0;
}

void ltc__ref_moments_closed(const ltc__ref_lobe *l, const double v[3][3], int mp, double *e, double phi[3])
{
    static const double z[3] = {0.0, 0.0, 1.0};
    double q[3][3], p[4][3], es = 0.0, om = 0.0, mu[3] = {0.0, 0.0, 0.0}, cen[3] = {0.0, 0.0, 0.0}, w[3], mm[3];
    double sgn, lm, lw;
    int k, n;
    *e = 0.0;
    phi[0] = phi[1] = phi[2] = 0.0;
    for (k = 0; k < 3; k++) {
        double t[3];
        mv(l->minv, v[k], t);
        if (!unit(t, q[k]))
            return;
    }
    n = ltc__ref_clip((const double(*)[3])q, 3, z, p);
    if (!n)
        return;
    for (k = 0; k < n; k++) {
        const double *a = p[k], *b = p[(k + 1) % n];
        double c[3], s, d = d3(a, b);
        int j;
        x3(a, b, c);
        s = sqrt(d3(c, c));
        if (s > 0.0)
            es += atan2(s, d) * c[2] / s;
        {
            double dba[3], t[3], c2 = d3(c, c);
            dba[0] = b[0] - a[0], dba[1] = b[1] - a[1], dba[2] = b[2] - a[2];
            x3(dba, c, t);
            if (c2 > 0.0)
                for (j = 0; j < 3; j++)
                    mu[j] += c[2] * t[j] / c2;
        }
        for (j = 0; j < 3; j++)
            cen[j] += a[j];
    }
    for (k = 1; k + 1 < n; k++) {
        double c[3];
        x3(p[k], p[k + 1], c);
        om += 2.0 * atan2(d3(p[0], c), 1.0 + d3(p[0], p[k]) + d3(p[k], p[k + 1]) + d3(p[k + 1], p[0]));
    }
    mu[2] += om;
    for (k = 0; k < 3; k++)
        mu[k] /= 3.0;
    es /= 2.0 * LTC__PI_D;
    sgn = es < 0.0 ? -1.0 : 1.0;
    *e = l->amplitude * fabs(es);
    for (k = 0; k < 3; k++)
        mu[k] *= sgn;
    mv(l->m, mu, w);
    if (mp == LTC__MP_CENTROID)
        mv(l->m, cen, mm);
    else
        mm[0] = w[0], mm[1] = w[1], mm[2] = w[2];
    lm = sqrt(d3(mp == LTC__MP_CENTROID ? cen : mu, mp == LTC__MP_CENTROID ? cen : mu));
    lw = sqrt(d3(mm, mm));
    if (!(lm > 0.0) || !(lw > 0.0))
        return;
    if (mp == LTC__MP_JAC) {
        /* |phi| = E R, R = 1 - (1 - R0) |J|_F^2 / 2: the resultant length R0 = |mu|/(pi E) of T0's cosine-weighted
         * directions carried to the original space through the Jacobian J of w0 -> M w0/|M w0| at mu/|mu|,
         * |J|_F^2 = (|M|_F^2 - |M^T w|^2)/|M m'|^2 with w = M m'/|M m'|. Exact for orthogonal M. */
        double mf2 = 0.0, mtw[3], wh[3], r0, j2, rr, mm2 = lw * lw / (lm * lm);
        int j;
        for (j = 0; j < 9; j++)
            mf2 += l->m[j] * l->m[j];
        for (j = 0; j < 3; j++)
            wh[j] = w[j] / lw;
        mtw[0] = l->m[0] * wh[0] + l->m[3] * wh[1] + l->m[6] * wh[2];
        mtw[1] = l->m[1] * wh[0] + l->m[4] * wh[1] + l->m[7] * wh[2];
        mtw[2] = l->m[2] * wh[0] + l->m[5] * wh[1] + l->m[8] * wh[2];
        j2 = (mf2 - d3(mtw, mtw)) / mm2;
        r0 = lm / (LTC__PI_D * fabs(es));
        rr = 1.0 - (1.0 - r0) * 0.5 * j2;
        rr = rr < 0.0 ? 0.0 : rr > 1.0 ? 1.0 : rr;
        for (k = 0; k < 3; k++)
            phi[k] = l->amplitude * fabs(es) * rr * wh[k];
        return;
    }
    if (mp == LTC__MP_QUAD) { /* h = 1/|M w| averaged: 3/4 at mu/|mu|, 1/4 spread over the clipped vertices */
        double hb = 0.75 / lw * lm, hv = 0.0;
        for (k = 0; k < n; k++) {
            double t[3];
            mv(l->m, p[k], t);
            hv += 1.0 / sqrt(d3(t, t));
        }
        hb += 0.25 * hv / n;
        for (k = 0; k < 3; k++)
            phi[k] = l->amplitude * w[k] * hb / LTC__PI_D;
        return;
    }
    if (mp == LTC__MP_EFULL || mp == LTC__MP_GEO) { /* |phi| = E, or sqrt(E |mu|/pi), along M mu */
        double mag = mp == LTC__MP_EFULL ? fabs(es) : sqrt(fabs(es) * lm / LTC__PI_D);
        for (k = 0; k < 3; k++)
            phi[k] = l->amplitude * mag * w[k] / lw;
        return;
    }
    /* phi = amplitude M mu / (pi |M m'|), m' = (mu or centroid)/|.| */
    for (k = 0; k < 3; k++)
        phi[k] = l->amplitude * w[k] * lm / (LTC__PI_D * lw);
}

double ltc__ref_sum_scale(const ltc__ref_lobe *l, const double v[3][3])
{
    double p[4][3], s = 0.0;
    int k, n = cosine_polygon(l, v, p);
    for (k = 0; k < n; k++) {
        double c[3];
        x3(p[k], p[(k + 1) % n], c);
        s += atan2(sqrt(d3(c, c)), d3(p[k], p[(k + 1) % n]));
    }
    return fabs(l->amplitude) * s / (2.0 * LTC__PI_D);
}
