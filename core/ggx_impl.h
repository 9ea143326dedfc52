/* core/ggx_impl.h -- the GGX formulas of include/ltcir/ggx.h written once, instantiated in float (core/ggx.c)
 * and in double (core/ref/ggx_ref.c). The includer defines G_REAL (float or double), G_C(x) (a literal of
 * that type), G_SQRT, G_COS, G_SIN, G_FN(name) (the public name) and G_ALPHA_MIN. */

#define G_PI G_C(3.14159265358979323846)

G_REAL G_FN(ltc_ggx_alpha)(G_REAL roughness)
{
    G_REAL r = roughness > G_C(0.0) ? (roughness < G_C(1.0) ? roughness : G_C(1.0)) : G_C(0.0);
    G_REAL a = r * r;
    return a > G_ALPHA_MIN ? a : G_ALPHA_MIN;
}

G_REAL G_FN(ltc_ggx_ndf)(G_REAL alpha, G_REAL cos_h)
{
    G_REAL a2 = alpha * alpha, c = cos_h > G_C(0.0) ? (cos_h < G_C(1.0) ? cos_h : G_C(1.0)) : G_C(0.0);
    /* c^2 (a^2 - 1) + 1 written as (1 - c)(1 + c) + c^2 a^2: no cancellation near c = 1 (1 - c is exact) */
    G_REAL d = (G_C(1.0) - c) * (G_C(1.0) + c) + c * c * a2;
    if (!(alpha > G_C(0.0)))
        return G_C(0.0);
    return a2 / (G_PI * d * d);
}

G_REAL G_FN(ltc_ggx_lambda)(G_REAL alpha, G_REAL cos_w)
{
    G_REAL c2, t2;
    if (!(cos_w > G_C(1e-12)))
        return G_C(1e12);
    c2 = cos_w * cos_w;
    t2 = (G_C(1.0) - c2) / c2;
    if (t2 < G_C(0.0))
        t2 = G_C(0.0);
    /* (sqrt(1 + a^2 t^2) - 1) / 2 written without cancellation */
    return G_C(0.5) * alpha * alpha * t2 / (G_SQRT(G_C(1.0) + alpha * alpha * t2) + G_C(1.0));
}

G_REAL G_FN(ltc_ggx_g2)(G_REAL alpha, G_REAL cos_v, G_REAL cos_l)
{
    if (!(cos_v > G_C(0.0)) || !(cos_l > G_C(0.0)))
        return G_C(0.0);
    return G_C(1.0) / (G_C(1.0) + G_FN(ltc_ggx_lambda)(alpha, cos_v) + G_FN(ltc_ggx_lambda)(alpha, cos_l));
}

/* unit half vector of v and l; 0 for v = -l */
static int G_FN(ltc__ggx_half)(const G_REAL v[3], const G_REAL l[3], G_REAL h[3])
{
    G_REAL x = v[0] + l[0], y = v[1] + l[1], z = v[2] + l[2], n2 = x * x + y * y + z * z, inv;
    if (!(n2 > G_C(1e-20)))
        return 0;
    inv = G_C(1.0) / G_SQRT(n2);
    h[0] = x * inv;
    h[1] = y * inv;
    h[2] = z * inv;
    return 1;
}

G_REAL G_FN(ltc_ggx_lobe)(G_REAL alpha, const G_REAL v[3], const G_REAL l[3])
{
    G_REAL h[3];
    if (!(v[2] > G_C(0.0)) || !(l[2] > G_C(0.0)) || !G_FN(ltc__ggx_half)(v, l, h))
        return G_C(0.0);
    return G_FN(ltc_ggx_ndf)(alpha, h[2]) * G_FN(ltc_ggx_g2)(alpha, v[2], l[2]) / (G_C(4.0) * v[2]);
}

G_REAL G_FN(ltc_ggx_pdf)(G_REAL alpha, const G_REAL v[3], const G_REAL l[3])
{
    G_REAL h[3], g1;
    if (!(v[2] > G_C(0.0)) || !G_FN(ltc__ggx_half)(v, l, h) || !(h[2] > G_C(0.0)))
        return G_C(0.0);
    if (!(v[0] * h[0] + v[1] * h[1] + v[2] * h[2] > G_C(0.0)))
        return G_C(0.0);
    g1 = G_C(1.0) / (G_C(1.0) + G_FN(ltc_ggx_lambda)(alpha, v[2]));
    return g1 * G_FN(ltc_ggx_ndf)(alpha, h[2]) / (G_C(4.0) * v[2]);
}

G_REAL G_FN(ltc_ggx_sample)(G_REAL alpha, const G_REAL v[3], G_REAL u1, G_REAL u2, G_REAL l[3])
{
    G_REAL vh[3], t1[3], t2[3], nh[3], ne[3], len, lensq, r, phi, p1, p2, s, q, vn;
    if (!(v[2] > G_C(0.0))) {
        l[0] = l[1] = G_C(0.0);
        l[2] = G_C(1.0);
        return G_C(0.0);
    }
    /* stretch the view vector to the hemisphere configuration */
    vh[0] = alpha * v[0];
    vh[1] = alpha * v[1];
    vh[2] = v[2];
    len = G_SQRT(vh[0] * vh[0] + vh[1] * vh[1] + vh[2] * vh[2]);
    vh[0] /= len;
    vh[1] /= len;
    vh[2] /= len;
    lensq = vh[0] * vh[0] + vh[1] * vh[1];
    if (lensq > G_C(0.0)) {
        G_REAL il = G_C(1.0) / G_SQRT(lensq);
        t1[0] = -vh[1] * il;
        t1[1] = vh[0] * il;
    } else {
        t1[0] = G_C(1.0);
        t1[1] = G_C(0.0);
    }
    t1[2] = G_C(0.0);
    t2[0] = vh[1] * t1[2] - vh[2] * t1[1];
    t2[1] = vh[2] * t1[0] - vh[0] * t1[2];
    t2[2] = vh[0] * t1[1] - vh[1] * t1[0];
    r = G_SQRT(u1);
    phi = G_C(2.0) * G_PI * u2;
    p1 = r * G_COS(phi);
    p2 = r * G_SIN(phi);
    s = G_C(0.5) * (G_C(1.0) + vh[2]);
    q = G_C(1.0) - p1 * p1;
    p2 = (G_C(1.0) - s) * G_SQRT(q > G_C(0.0) ? q : G_C(0.0)) + s * p2;
    q = G_C(1.0) - p1 * p1 - p2 * p2;
    q = G_SQRT(q > G_C(0.0) ? q : G_C(0.0));
    nh[0] = p1 * t1[0] + p2 * t2[0] + q * vh[0];
    nh[1] = p1 * t1[1] + p2 * t2[1] + q * vh[1];
    nh[2] = p1 * t1[2] + p2 * t2[2] + q * vh[2];
    ne[0] = alpha * nh[0];
    ne[1] = alpha * nh[1];
    ne[2] = nh[2] > G_C(0.0) ? nh[2] : G_C(0.0);
    len = G_SQRT(ne[0] * ne[0] + ne[1] * ne[1] + ne[2] * ne[2]);
    if (!(len > G_C(0.0))) {
        ne[0] = ne[1] = G_C(0.0);
        ne[2] = G_C(1.0);
    } else {
        ne[0] /= len;
        ne[1] /= len;
        ne[2] /= len;
    }
    vn = v[0] * ne[0] + v[1] * ne[1] + v[2] * ne[2];
    l[0] = G_C(2.0) * vn * ne[0] - v[0];
    l[1] = G_C(2.0) * vn * ne[1] - v[1];
    l[2] = G_C(2.0) * vn * ne[2] - v[2];
    return G_FN(ltc_ggx_pdf)(alpha, v, l);
}

void G_FN(ltc_ggx_albedo)(G_REAL alpha, G_REAL cos_theta, unsigned n, G_REAL *fresnel_a, G_REAL *fresnel_b)
{
    G_REAL v[3], l[3], sa = G_C(0.0), sb = G_C(0.0), c, g1v;
    unsigned i, j;
    c = cos_theta > G_C(1e-6) ? (cos_theta < G_C(1.0) ? cos_theta : G_C(1.0)) : G_C(1e-6);
    if (n == 0)
        n = 1;
    v[0] = G_SQRT(G_C(1.0) - c * c);
    v[1] = G_C(0.0);
    v[2] = c;
    g1v = G_C(1.0) / (G_C(1.0) + G_FN(ltc_ggx_lambda)(alpha, c));
    for (i = 0; i < n; i++) {
        G_REAL ra = G_C(0.0), rb = G_C(0.0);
        /* u1 = 1 - (1 - s)^2 with s at cell midpoints and weight du1/ds = 2 (1 - s): the estimand G2 / G1
         * behaves like sqrt(1 - u1) at the rim of the VNDF disc, smooth in s, so the midpoint rule converges
         * like n^-2 instead of n^-1.5 */
        G_REAL sm = ((G_REAL)i + G_C(0.5)) / (G_REAL)n, wi = G_C(2.0) * (G_C(1.0) - sm);
        for (j = 0; j < n; j++) {
            G_REAL u1 = G_C(1.0) - (G_C(1.0) - sm) * (G_C(1.0) - sm), u2 = ((G_REAL)j + G_C(0.5)) / (G_REAL)n, w, vh, x;
            G_FN(ltc_ggx_sample)(alpha, v, u1, u2, l);
            if (!(l[2] > G_C(0.0)))
                continue;
            /* f / pdf = G2 / G1(v) */
            w = wi * G_FN(ltc_ggx_g2)(alpha, c, l[2]) / g1v;
            vh = v[0] * l[0] + v[1] * l[1] + v[2] * l[2]; /* cos of 2 theta_d */
            vh = G_SQRT(G_C(0.5) * (G_C(1.0) + vh));        /* v.h */
            x = G_C(1.0) - vh;
            x = x > G_C(0.0) ? x : G_C(0.0);
            ra += w;
            rb += w * x * x * x * x * x;
        }
        sa += ra;
        sb += rb;
    }
    if (fresnel_a)
        *fresnel_a = sa / ((G_REAL)n * (G_REAL)n);
    if (fresnel_b)
        *fresnel_b = sb / ((G_REAL)n * (G_REAL)n);
}

#undef G_PI
