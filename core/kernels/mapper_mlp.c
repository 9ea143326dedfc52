/* core/kernels/mapper_mlp.c -- the LTC mapper's MLP over a batch of states, one state per SIMD lane,
 * compiled once per back end (see core/simd/simd.h). Same formulas as core/mlp.c's scalar reference
 * (include/ltcir/mapper.h documents them); inputs must be finite (core/mapper.c checks). */
#include "../simd/simd.h"
#include "../simd/kernels.h"
#include "ltcir/mapper.h"
#include "../mlp_internal.h"

static inline ltc_vf v_s(ltc_vf x, ltc_vf *ds)
{
    ltc_vf half = ltc_v_set1(0.5f), one = ltc_v_set1(1.0f);
    ltc_vf r = ltc_v_div(one, ltc_v_sqrt(ltc_v_fma(x, x, one)));
    *ds = ltc_v_mul(half, ltc_v_mul(r, ltc_v_mul(r, r)));
    return ltc_v_fma(ltc_v_mul(half, x), r, half);
}

static inline ltc_vf v_e(ltc_vf x, ltc_vf *de)
{
    ltc_vf c = ltc_v_clamp(x, ltc_v_set1(-200.0f), ltc_v_set1(60.0f));
    ltc_vf t = ltc_v_fma(c, ltc_v_set1(1.0f / 256.0f), ltc_v_set1(1.0f)), e = t;
    int k;
    for (k = 0; k < 8; k++)
        e = ltc_v_mul(e, e);
    *de = ltc_v_select(ltc_v_eq(x, c), ltc_v_div(e, t), ltc_v_zero());
    return e;
}

/* LTC_VW states from tin[0..VW), rin[0..VW) to out[j][at + m] for m < count (count <= LTC_VW) */
static void lanes(const ltc_mlp *mlp, const float *tin, const float *rin, float *const *out,
                  float *const *dout, size_t at, size_t count)
{
    ltc_vf h[LTC_MLP_MAX_WIDTH], dh[LTC_MLP_MAX_WIDTH], z[LTC_MLP_MAX_WIDTH], dz[LTC_MLP_MAX_WIDTH];
    ltc_vf th, r, icos, sn, alpha, dalpha, e, de, s, ds, s6, ds6, res[7], dres[7];
    const ltc_vf one = ltc_v_set1(1.0f);
    unsigned k, i, j;
    {
        /* the input warp, sin theta and cos theta need log/sin/cos: computed per lane in scalar code (a few ns
         * per state, against ~10 000 multiply-adds of the default network) */
        float x0[LTC_VW], cs[LTC_VW], ss[LTC_VW];
        for (i = 0; i < (unsigned)LTC_VW; i++) {
            float t = tin[i] < 0.0f ? 0.0f : (tin[i] > LTC_MAPPER_THETA_MAX ? LTC_MAPPER_THETA_MAX : tin[i]);
            x0[i] = ltc__mlp_input0(t);
            cs[i] = 1.0f / (cosf(t) + 0.05f);
            ss[i] = sinf(t);
        }
        h[0] = ltc_v_load_u(x0);
        icos = ltc_v_load_u(cs);
        sn = ltc_v_load_u(ss);
    }
    th = ltc_v_load_u(tin);
    r = ltc_v_load_u(rin);
    th = ltc_v_clamp(th, ltc_v_zero(), ltc_v_set1(LTC_MAPPER_THETA_MAX));
    r = ltc_v_clamp(r, ltc_v_zero(), one);
    h[1] = ltc_v_sub(ltc_v_mul(ltc_v_set1(2.0f), r), one);
    dh[0] = ltc_v_zero();
    dh[1] = ltc_v_set1(2.0f);
    for (k = 0; k < LTC_MLP_LAYERS; k++) {
        unsigned ni = mlp->width[k], no = mlp->width[k + 1];
        const float *w = mlp->w[k], *b = mlp->b[k];
        if (dout) {
            for (j = 0; j < no; j++) {
                ltc_vf acc = ltc_v_set1(b[j]), dacc = ltc_v_zero();
                for (i = 0; i < ni; i++) {
                    ltc_vf wv = ltc_v_set1(w[j * ni + i]);
                    acc = ltc_v_fma(wv, h[i], acc);
                    dacc = ltc_v_fma(wv, dh[i], dacc);
                }
                z[j] = acc;
                dz[j] = dacc;
            }
        } else { /* values only: half the multiply-adds (the same value arithmetic, so the same results) */
            for (j = 0; j < no; j++) {
                ltc_vf acc = ltc_v_set1(b[j]);
                for (i = 0; i < ni; i++)
                    acc = ltc_v_fma(ltc_v_set1(w[j * ni + i]), h[i], acc);
                z[j] = acc;
                dz[j] = ltc_v_zero();
            }
        }
        if (k + 1 < LTC_MLP_LAYERS) {
            for (j = 0; j < no; j++) {
                ltc_vf q = ltc_v_div(one, ltc_v_sqrt(ltc_v_fma(z[j], z[j], one)));
                h[j] = ltc_v_mul(z[j], q);
                dh[j] = ltc_v_mul(ltc_v_mul(q, ltc_v_mul(q, q)), dz[j]);
            }
        }
    }
    alpha = ltc_v_mul(r, r);
    {
        ltc_vm small = ltc_v_lt(alpha, ltc_v_set1(1e-4f));
        dalpha = ltc_v_select(small, ltc_v_zero(), ltc_v_add(r, r));
        alpha = ltc_v_select(small, ltc_v_set1(1e-4f), alpha);
    }
    res[0] = ltc_v_fma(ltc_v_mul(alpha, sn), z[0], th);
    dres[0] = ltc_v_mul(sn, ltc_v_fma(dalpha, z[0], ltc_v_mul(alpha, dz[0])));
    s = v_s(z[1], &ds);
    res[1] = ltc_v_mul(ltc_v_set1(1.25f), s);
    dres[1] = ltc_v_mul(ltc_v_set1(1.25f), ltc_v_mul(ds, dz[1]));
    e = v_e(z[2], &de);
    res[2] = ltc_v_mul(alpha, e);
    /* products associated as in core/mlp.c, so that the scalar back end gives its bits */
    dres[2] = ltc_v_fma(dalpha, e, ltc_v_mul(ltc_v_mul(alpha, de), dz[2]));
    e = v_e(ltc_v_mul(sn, z[3]), &de);
    res[3] = ltc_v_mul(res[2], e);
    dres[3] = ltc_v_fma(dres[2], e, ltc_v_mul(ltc_v_mul(ltc_v_mul(res[2], de), sn), dz[3]));
    res[4] = ltc_v_mul(ltc_v_mul(ltc_v_mul(r, sn), z[4]), icos);
    dres[4] = ltc_v_mul(ltc_v_mul(sn, ltc_v_fma(r, dz[4], z[4])), icos);
    e = v_e(z[5], &de);
    {
        ltc_vf ip = ltc_v_div(one, ltc_v_add(one, e));
        s = ltc_v_mul(e, ip);
        ds = ltc_v_mul(de, ltc_v_mul(ip, ip));
    }
    res[5] = s;
    dres[5] = ltc_v_mul(ds, dz[5]);
    e = v_e(z[6], &de);
    {
        ltc_vf ip = ltc_v_div(one, ltc_v_add(one, e));
        s6 = ltc_v_mul(e, ip);
        ds6 = ltc_v_mul(de, ltc_v_mul(ip, ip));
    }
    res[6] = ltc_v_mul(s, s6);
    dres[6] = ltc_v_fma(dres[5], s6, ltc_v_mul(s, ltc_v_mul(ds6, dz[6])));
    if (count == (size_t)LTC_VW) {
        for (j = 0; j < 7; j++) {
            ltc_v_store_u(out[j] + at, res[j]);
            if (dout)
                ltc_v_store_u(dout[j] + at, dres[j]);
        }
    } else { /* partial vectors: masked stores on AVX-512, a padded copy elsewhere */
        for (j = 0; j < 7; j++) {
            ltc_v_store_n(out[j] + at, res[j], count);
            if (dout)
                ltc_v_store_n(dout[j] + at, dres[j], count);
        }
    }
}

void LTC_SIMD_FN(ltc__mlp_batch)(const struct ltc_mlp *mlp, size_t n, const float *theta, const float *rough,
                                 float *const *out, float *const *dout)
{
    size_t i = 0;
    for (; i + LTC_VW <= n; i += LTC_VW)
        lanes(mlp, theta + i, rough + i, out, dout, i, (size_t)LTC_VW);
    if (i < n) {
        float tb[LTC_VW], rb[LTC_VW];
        size_t k;
        for (k = 0; k < (size_t)LTC_VW; k++) {
            tb[k] = i + k < n ? theta[i + k] : 0.0f;
            rb[k] = i + k < n ? rough[i + k] : 0.0f;
        }
        lanes(mlp, tb, rb, out, dout, i, n - i);
    }
}
