/* core/ltc.c -- the LTC lobe type: construction, evaluation, sampling (see include/ltcir/ltc.h). */
#include <math.h>

#include "ltcir/ltc.h"
#include "internal.h"


static int finite9(const float a[9])
{
    int i;
    for (i = 0; i < 9; i++)
        if (!(a[i] - a[i] == 0.0f))
            return 0;
    return 1;
}

/* Inverse by the adjugate; returns det(a), 0 when numerically singular (relative to the entries' scale). */
static float invert3(const float a[9], float out[9])
{
    float c00 = a[4] * a[8] - a[5] * a[7];
    float c01 = a[5] * a[6] - a[3] * a[8];
    float c02 = a[3] * a[7] - a[4] * a[6];
    float det = a[0] * c00 + a[1] * c01 + a[2] * c02;
    float s = 0.0f, inv;
    int i;
    for (i = 0; i < 9; i++)
        s = fabsf(a[i]) > s ? fabsf(a[i]) : s;
    if (!(fabsf(det) >= 1e-12f * s * s * s) || s == 0.0f || !(det - det == 0.0f))
        return 0.0f;
    inv = 1.0f / det;
    out[0] = c00 * inv;
    out[1] = (a[2] * a[7] - a[1] * a[8]) * inv;
    out[2] = (a[1] * a[5] - a[2] * a[4]) * inv;
    out[3] = c01 * inv;
    out[4] = (a[0] * a[8] - a[2] * a[6]) * inv;
    out[5] = (a[2] * a[3] - a[0] * a[5]) * inv;
    out[6] = c02 * inv;
    out[7] = (a[1] * a[6] - a[0] * a[7]) * inv;
    out[8] = (a[0] * a[4] - a[1] * a[3]) * inv;
    return det;
}

void ltc_lobe_identity(ltc_lobe *lobe)
{
    int i;
    if (!lobe)
        return;
    for (i = 0; i < 9; i++)
        lobe->m[i] = lobe->minv[i] = (i % 4 == 0) ? 1.0f : 0.0f;
    lobe->det_minv = 1.0f;
    lobe->amplitude = 1.0f;
}

static ltc_status build(ltc_lobe *lobe, const float a[9], float amplitude, int a_is_inverse, ltc_error *err)
{
    float inv[9], det;
    int i;
    if (!lobe || !a)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_lobe: NULL %s", lobe ? "matrix" : "lobe");
    if (!finite9(a))
        return ltc_error_set(err, LTC_ERR_NOT_FINITE, "ltc_lobe: matrix entry not finite");
    if (!(amplitude - amplitude == 0.0f))
        return ltc_error_set(err, LTC_ERR_NOT_FINITE, "ltc_lobe: amplitude not finite");
    det = invert3(a, inv);
    if (det == 0.0f || !finite9(inv))
        return ltc_error_set(err, LTC_ERR_DEGENERATE, "ltc_lobe: matrix is singular");
    for (i = 0; i < 9; i++) {
        lobe->m[i] = a_is_inverse ? inv[i] : a[i];
        lobe->minv[i] = a_is_inverse ? a[i] : inv[i];
    }
    lobe->det_minv = a_is_inverse ? fabsf(det) : 1.0f / fabsf(det);
    lobe->amplitude = amplitude;
    return LTC_OK;
}

ltc_status ltc_lobe_from_matrix(ltc_lobe *lobe, const float m[9], float amplitude, ltc_error *err)
{
    return build(lobe, m, amplitude, 0, err);
}

ltc_status ltc_lobe_from_inverse(ltc_lobe *lobe, const float minv[9], float amplitude, ltc_error *err)
{
    return build(lobe, minv, amplitude, 1, err);
}

void ltc_lobe_rs_matrix(float theta_t, float m11, float m22, float m31, float m[9])
{
    /* R = [[c,0,-s],[0,1,0],[s,0,c]], S = [[m11,0,0],[0,m22,0],[m31,0,1]], M = R S */
    float c = cosf(theta_t), s = sinf(theta_t);
    m[0] = c * m11 - s * m31;
    m[1] = 0.0f;
    m[2] = -s;
    m[3] = 0.0f;
    m[4] = m22;
    m[5] = 0.0f;
    m[6] = s * m11 + c * m31;
    m[7] = 0.0f;
    m[8] = c;
}

ltc_status ltc_lobe_from_params(ltc_lobe *lobe, float theta_t, float amplitude, float m11, float m22,
                                float m31, ltc_error *err)
{
    float m[9];
    if (!(theta_t - theta_t == 0.0f))
        return ltc_error_set(err, LTC_ERR_NOT_FINITE, "ltc_lobe_from_params: theta_t not finite");
    ltc_lobe_rs_matrix(theta_t, m11, m22, m31, m);
    return build(lobe, m, amplitude, 0, err);
}

/* d/dt of M = R(theta_t) S = dR S + R dS and of M^-1 = S^-1 R^T = d(S^-1) R^T + S^-1 dR^T, with
 * S^-1 = [[1/m11, 0, 0], [0, 1/m22, 0], [-m31/m11, 0, 1]] and dR = R'(theta_t) d_theta_t: closed forms, without
 * the cancellation of -M^-1 dM M^-1 in float for sharp lobes */
static void rs_tangent(float theta_t, float m11, float m22, float m31, float d_theta_t, float d_m11, float d_m22,
                       float d_m31, float dm[9], float dminv[9])
{
    float c = cosf(theta_t), s = sinf(theta_t), dc = -s * d_theta_t, ds = c * d_theta_t;
    float a = 1.0f / m11, e = -m31 / m11, da = -d_m11 / (m11 * m11), de = (m31 * d_m11 - m11 * d_m31) / (m11 * m11);
    int i;
    for (i = 0; i < 9; i++)
        dm[i] = dminv[i] = 0.0f;
    /* M = [[c m11 - s m31, 0, -s], [0, m22, 0], [s m11 + c m31, 0, c]] */
    dm[0] = dc * m11 + c * d_m11 - ds * m31 - s * d_m31;
    dm[2] = -ds;
    dm[4] = d_m22;
    dm[6] = ds * m11 + s * d_m11 + dc * m31 + c * d_m31;
    dm[8] = dc;
    /* M^-1 = [[a c, 0, a s], [0, 1/m22, 0], [e c - s, 0, e s + c]] */
    dminv[0] = da * c + a * dc;
    dminv[2] = da * s + a * ds;
    dminv[4] = -d_m22 / (m22 * m22);
    dminv[6] = de * c + e * dc - ds;
    dminv[8] = de * s + e * ds + dc;
}

ltc_status ltc_lobe_from_params_tangent(ltc_lobe *lobe, ltc_lobe *dlobe, float theta_t, float amplitude, float m11,
                                        float m22, float m31, float d_theta_t, float d_amplitude, float d_m11,
                                        float d_m22, float d_m31, ltc_error *err)
{
    const float d[5] = {d_theta_t, d_amplitude, d_m11, d_m22, d_m31};
    ltc_lobe l, dl;
    ltc_status st;
    int k;
    if (!lobe || !dlobe)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_lobe_from_params_tangent: NULL %s", lobe ? "dlobe" : "lobe");
    for (k = 0; k < 5; k++)
        if (!(d[k] - d[k] == 0.0f))
            return ltc_error_set(err, LTC_ERR_NOT_FINITE, "ltc_lobe_from_params_tangent: derivative %d not finite", k);
    if ((st = ltc_lobe_from_params(&l, theta_t, amplitude, m11, m22, m31, err)) != LTC_OK)
        return st;
    rs_tangent(theta_t, m11, m22, m31, d_theta_t, d_m11, d_m22, d_m31, dl.m, dl.minv);
    /* det M = m11 m22 (det R = 1): d|det M^-1| = -|det M^-1| (d_m11/m11 + d_m22/m22) */
    dl.det_minv = -l.det_minv * (d_m11 / m11 + d_m22 / m22);
    dl.amplitude = d_amplitude;
    if (!finite9(dl.minv) || !finite9(dl.m) || !(dl.det_minv - dl.det_minv == 0.0f))
        return ltc_error_set(err, LTC_ERR_DEGENERATE, "ltc_lobe_from_params_tangent: derivative not finite");
    *lobe = l;
    *dlobe = dl;
    return LTC_OK;
}

ltc_status ltc_lobe_from_lut(ltc_lobe *lobe, const float packed[4], float amplitude, ltc_error *err)
{
    float minv[9];
    if (!packed)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_lobe_from_lut: NULL packed");
    minv[0] = packed[0];
    minv[1] = 0.0f;
    minv[2] = packed[2];
    minv[3] = 0.0f;
    minv[4] = 1.0f;
    minv[5] = 0.0f;
    minv[6] = packed[1];
    minv[7] = 0.0f;
    minv[8] = packed[3];
    return build(lobe, minv, amplitude, 1, err);
}

float ltc_lobe_d(const ltc_lobe *lobe, float x, float y, float z)
{
    const float *a = lobe->minv;
    float wx = a[0] * x + a[1] * y + a[2] * z;
    float wy = a[3] * x + a[4] * y + a[5] * z;
    float wz = a[6] * x + a[7] * y + a[8] * z;
    float l2 = wx * wx + wy * wy + wz * wz, o2 = x * x + y * y + z * z, r;
    if (!(wz > 0.0f) || !(l2 > 0.0f) || !(o2 > 0.0f) || !(o2 - o2 == 0.0f) || !(l2 - l2 == 0.0f))
        return 0.0f;
    /* D = det * wz * |w|^3 / (pi |M^-1 w|^4), w unnormalised */
    r = o2 / l2;
    r = lobe->det_minv * (wz / sqrtf(l2)) * r * sqrtf(r) / LTC__PI_F;
    return r - r == 0.0f ? r : 0.0f;
}

float ltc_lobe_eval(const ltc_lobe *lobe, float x, float y, float z)
{
    return lobe->amplitude * ltc_lobe_d(lobe, x, y, z);
}

float ltc_lobe_sample(const ltc_lobe *lobe, float u1, float u2, float w[3])
{
    const float *m = lobe->m;
    float r = sqrtf(u1 < 0.0f ? 0.0f : (u1 > 1.0f ? 1.0f : u1)), phi = 2.0f * LTC__PI_F * u2;
    float x0 = r * cosf(phi), y0 = r * sinf(phi), z0 = sqrtf(1.0f - r * r > 0.0f ? 1.0f - r * r : 0.0f);
    float x = m[0] * x0 + m[1] * y0 + m[2] * z0;
    float y = m[3] * x0 + m[4] * y0 + m[5] * z0;
    float z = m[6] * x0 + m[7] * y0 + m[8] * z0;
    float l = sqrtf(x * x + y * y + z * z);
    if (!(l > 0.0f)) {
        w[0] = 0.0f, w[1] = 0.0f, w[2] = 1.0f;
        return 0.0f;
    }
    w[0] = x / l, w[1] = y / l, w[2] = z / l;
    return ltc_lobe_d(lobe, w[0], w[1], w[2]);
}

ltc_status ltc_shading_frame(const float n[3], const float v[3], float frame[9], ltc_error *err)
{
    float nn[3], t[3], l, d;
    int k;
    if (!n || !v || !frame)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "ltc_shading_frame: NULL argument");
    for (k = 0; k < 3; k++)
        if (!(n[k] - n[k] == 0.0f) || !(v[k] - v[k] == 0.0f))
            return ltc_error_set(err, LTC_ERR_DEGENERATE, "ltc_shading_frame: %s not finite", n[k] - n[k] == 0.0f ? "v" : "n");
    l = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(l > 1e-20f))
        return ltc_error_set(err, LTC_ERR_DEGENERATE, "ltc_shading_frame: zero normal");
    for (k = 0; k < 3; k++)
        nn[k] = n[k] / l;
    if (!(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] > 1e-30f))
        return ltc_error_set(err, LTC_ERR_DEGENERATE, "ltc_shading_frame: zero view direction");
    d = v[0] * nn[0] + v[1] * nn[1] + v[2] * nn[2];
    for (k = 0; k < 3; k++)
        t[k] = v[k] - nn[k] * d;
    l = sqrtf(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    if (!(l > 1e-6f * sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]))) {
        /* normal incidence: any perpendicular, chosen by the smallest component of n */
        float a[3] = {0.0f, 0.0f, 0.0f};
        int m = fabsf(nn[0]) < fabsf(nn[1]) ? (fabsf(nn[0]) < fabsf(nn[2]) ? 0 : 2) : (fabsf(nn[1]) < fabsf(nn[2]) ? 1 : 2);
        a[m] = 1.0f;
        d = a[0] * nn[0] + a[1] * nn[1] + a[2] * nn[2];
        for (k = 0; k < 3; k++)
            t[k] = a[k] - nn[k] * d;
        l = sqrtf(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    }
    for (k = 0; k < 3; k++) {
        frame[k] = t[k] / l;
        frame[6 + k] = nn[k];
    }
    frame[3] = nn[1] * frame[2] - nn[2] * frame[1];
    frame[4] = nn[2] * frame[0] - nn[0] * frame[2];
    frame[5] = nn[0] * frame[1] - nn[1] * frame[0];
    return LTC_OK;
}

void ltc_lobe_to_world(const ltc_lobe *lobe, const float frame[9], ltc_lobe *out)
{
    float mi[9], m[9];
    int r, c, k;
    if (!lobe || !frame || !out)
        return;
    for (r = 0; r < 3; r++)
        for (c = 0; c < 3; c++) {
            float a = 0.0f, b = 0.0f;
            for (k = 0; k < 3; k++) {
                a += lobe->minv[3 * r + k] * frame[3 * k + c]; /* M^-1 F */
                b += frame[3 * k + r] * lobe->m[3 * k + c];    /* F^T M */
            }
            mi[3 * r + c] = a;
            m[3 * r + c] = b;
        }
    for (k = 0; k < 9; k++) {
        out->minv[k] = mi[k];
        out->m[k] = m[k];
    }
    out->det_minv = lobe->det_minv;
    out->amplitude = lobe->amplitude;
}
