/* core/kernels/vec3.c -- SoA 3-vector kernels, compiled once per SIMD back end (see core/simd/simd.h). */
#include "../simd/simd.h"
#include "../simd/kernels.h"

static inline void normalize_lanes(ltc_vf *x, ltc_vf *y, ltc_vf *z, ltc_vf *len)
{
    const ltc_vf tiny = ltc_v_set1(1e-30f), big = ltc_v_set1(3.0e38f), zero = ltc_v_zero();
    ltc_vf l2 = ltc_v_dot3(*x, *y, *z, *x, *y, *z);
    ltc_vf l = ltc_v_sqrt(l2);
    /* ok is false for NaN (ordered compares) and for infinite or tiny lengths */
    ltc_vm ok = ltc_m_and(ltc_v_ge(l, tiny), ltc_v_le(l, big));
    ltc_vf inv = ltc_v_div(ltc_v_set1(1.0f), ltc_v_select(ok, l, ltc_v_set1(1.0f)));
    *x = ltc_v_select(ok, ltc_v_mul(*x, inv), zero);
    *y = ltc_v_select(ok, ltc_v_mul(*y, inv), zero);
    *z = ltc_v_select(ok, ltc_v_mul(*z, inv), zero);
    *len = ltc_v_select(ok, l, zero);
}

void LTC_SIMD_FN(ltc__normalize3)(size_t n, float *x, float *y, float *z, float *len)
{
    size_t i = 0;
    for (; i + LTC_VW <= n; i += LTC_VW) {
        ltc_vf vx = ltc_v_load_u(x + i), vy = ltc_v_load_u(y + i), vz = ltc_v_load_u(z + i), vl;
        normalize_lanes(&vx, &vy, &vz, &vl);
        ltc_v_store_u(x + i, vx);
        ltc_v_store_u(y + i, vy);
        ltc_v_store_u(z + i, vz);
        if (len)
            ltc_v_store_u(len + i, vl);
    }
    if (i < n) { /* the tail goes through the same vector code, zero-padded (masked moves on AVX-512) */
        size_t r = n - i;
        ltc_vf vx = ltc_v_load_n(x + i, r), vy = ltc_v_load_n(y + i, r), vz = ltc_v_load_n(z + i, r), vl;
        normalize_lanes(&vx, &vy, &vz, &vl);
        ltc_v_store_n(x + i, vx, r);
        ltc_v_store_n(y + i, vy, r);
        ltc_v_store_n(z + i, vz, r);
        if (len)
            ltc_v_store_n(len + i, vl, r);
    }
}
