/* core/simd/simd_math.h -- internal: vector transcendental functions built from the ops of simd.h, so that
 * every back end (scalar included) computes them with the same polynomial and the same steps.
 *
 * Include after simd.h (it needs ltc_vf and the ltc_v_* operations of one back end).
 *
 *   ltc_v_atan2(y, x)  atan2 for any signs, result in [-pi, pi]. atan2(0, 0) = 0, atan2(0, -x) = pi.
 *                      Max relative error 1.9e-7 (3.2 units of 2^-24) over 2e6 random and structured
 *                      arguments against double atan2 (tests/integrate, case simd_math, checks < 2.4e-7).
 *   ltc_v_acos(x)      acos for x in [-1, 1] (clamped), via atan2(sqrt((1 - x)(1 + x)), x); max absolute
 *                      error 2.6e-7 rad (near |x| = 1, where float x itself is that coarse; checked < 3e-7).
 *
 * Every step is a plain IEEE operation (add, mul, div, sqrt, compare, select; no FMA), so every back end
 * returns bit-identical results for the same input.
 *
 * The atan polynomial: atan(t) = t + t^3 P(t^2) on |t| <= tan(pi/8), P of degree 4 in t^2, interpolated at
 * Chebyshev nodes (its own fit, max relative error 2.8e-9 in exact arithmetic, ~1 ulp evaluated in
 * float); arguments in (tan(pi/8), 1] are reduced with atan(a) = pi/4 + atan((a - 1)/(a + 1)), and the
 * octant is restored with pi/2 - r, pi - r and the sign of y. One division per call.
 */
#ifndef LTC_CORE_SIMD_MATH_H
#define LTC_CORE_SIMD_MATH_H

/* a * b + c rounded twice on every back end (ltc_v_fma rounds once on AVX2/NEON) */
#define LTC__MAD(a, b, c) ltc_v_add(ltc_v_mul((a), (b)), (c))

#define LTC__ATAN_C1 (-3.333333135e-01f)
#define LTC__ATAN_C2 1.999953985e-01f
#define LTC__ATAN_C3 (-1.426395625e-01f)
#define LTC__ATAN_C4 1.074373126e-01f
#define LTC__ATAN_C5 (-6.451927871e-02f)

static inline ltc_vf ltc_v_atan2(ltc_vf y, ltc_vf x)
{
    const ltc_vf zero = ltc_v_zero(), one = ltc_v_set1(1.0f);
    ltc_vf ax = ltc_v_abs(x), ay = ltc_v_abs(y);
    ltc_vf mx = ltc_v_max(ax, ay), mn = ltc_v_min(ax, ay);
    ltc_vm big = ltc_v_gt(mn, ltc_v_mul(mx, ltc_v_set1(0.41421356237f)));
    ltc_vf num = ltc_v_select(big, ltc_v_sub(mn, mx), mn);
    ltc_vf den = ltc_v_select(big, ltc_v_add(mn, mx), mx);
    ltc_vf t, z, p, r;
    den = ltc_v_select(ltc_v_gt(den, zero), den, one); /* atan2(0, 0): t = 0 */
    t = ltc_v_div(num, den);
    z = ltc_v_mul(t, t);
    p = LTC__MAD(z, ltc_v_set1(LTC__ATAN_C5), ltc_v_set1(LTC__ATAN_C4));
    p = LTC__MAD(z, p, ltc_v_set1(LTC__ATAN_C3));
    p = LTC__MAD(z, p, ltc_v_set1(LTC__ATAN_C2));
    p = LTC__MAD(z, p, ltc_v_set1(LTC__ATAN_C1));
    r = LTC__MAD(ltc_v_mul(t, z), p, t);
    r = ltc_v_add(r, ltc_v_select(big, ltc_v_set1(0.78539816340f), zero));
    r = ltc_v_select(ltc_v_gt(ay, ax), ltc_v_sub(ltc_v_set1(1.57079632679f), r), r);
    r = ltc_v_select(ltc_v_lt(x, zero), ltc_v_sub(ltc_v_set1(3.14159265359f), r), r);
    return ltc_v_select(ltc_v_lt(y, zero), ltc_v_neg(r), r);
}

static inline ltc_vf ltc_v_acos(ltc_vf x)
{
    const ltc_vf one = ltc_v_set1(1.0f);
    ltc_vf c = ltc_v_clamp(x, ltc_v_neg(one), one);
    ltc_vf s = ltc_v_sqrt(ltc_v_max(ltc_v_mul(ltc_v_sub(one, c), ltc_v_add(one, c)), ltc_v_zero()));
    return ltc_v_atan2(s, c);
}

#endif /* LTC_CORE_SIMD_MATH_H */
