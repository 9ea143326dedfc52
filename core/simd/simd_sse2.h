/* core/simd/simd_sse2.h -- x86-64 SSE2 back end, 4 lanes. Included by simd.h only. */
#ifndef LTC_CORE_SIMD_SSE2_H
#define LTC_CORE_SIMD_SSE2_H
#include <emmintrin.h>

#define LTC_VW 4
#define LTC_SIMD_BACKEND_ID LTC_SIMD_SSE2
typedef __m128 ltc_vf;
typedef __m128 ltc_vm; /* all-ones or all-zeros lanes */

static inline ltc_vf ltc_v_set1(float x) { return _mm_set1_ps(x); }
static inline ltc_vf ltc_v_zero(void) { return _mm_setzero_ps(); }
static inline ltc_vf ltc_v_load_a(const float *p) { return _mm_load_ps(p); }
static inline ltc_vf ltc_v_load_u(const float *p) { return _mm_loadu_ps(p); }
static inline void ltc_v_store_a(float *p, ltc_vf x) { _mm_store_ps(p, x); }
static inline void ltc_v_store_u(float *p, ltc_vf x) { _mm_storeu_ps(p, x); }
static inline ltc_vf ltc_v_add(ltc_vf a, ltc_vf b) { return _mm_add_ps(a, b); }
static inline ltc_vf ltc_v_sub(ltc_vf a, ltc_vf b) { return _mm_sub_ps(a, b); }
static inline ltc_vf ltc_v_mul(ltc_vf a, ltc_vf b) { return _mm_mul_ps(a, b); }
static inline ltc_vf ltc_v_div(ltc_vf a, ltc_vf b) { return _mm_div_ps(a, b); }
static inline ltc_vf ltc_v_fma(ltc_vf a, ltc_vf b, ltc_vf c) { return _mm_add_ps(_mm_mul_ps(a, b), c); }
static inline ltc_vf ltc_v_neg(ltc_vf a) { return _mm_xor_ps(a, _mm_set1_ps(-0.0f)); }
static inline ltc_vf ltc_v_min(ltc_vf a, ltc_vf b) { return _mm_min_ps(a, b); }
static inline ltc_vf ltc_v_max(ltc_vf a, ltc_vf b) { return _mm_max_ps(a, b); }
static inline ltc_vf ltc_v_sqrt(ltc_vf a) { return _mm_sqrt_ps(a); }
static inline ltc_vm ltc_v_lt(ltc_vf a, ltc_vf b) { return _mm_cmplt_ps(a, b); }
static inline ltc_vm ltc_v_le(ltc_vf a, ltc_vf b) { return _mm_cmple_ps(a, b); }
static inline ltc_vm ltc_v_gt(ltc_vf a, ltc_vf b) { return _mm_cmpgt_ps(a, b); }
static inline ltc_vm ltc_v_ge(ltc_vf a, ltc_vf b) { return _mm_cmpge_ps(a, b); }
static inline ltc_vm ltc_v_eq(ltc_vf a, ltc_vf b) { return _mm_cmpeq_ps(a, b); }
static inline ltc_vm ltc_m_and(ltc_vm a, ltc_vm b) { return _mm_and_ps(a, b); }
static inline ltc_vm ltc_m_or(ltc_vm a, ltc_vm b) { return _mm_or_ps(a, b); }
static inline ltc_vm ltc_m_not(ltc_vm a) { return _mm_xor_ps(a, _mm_castsi128_ps(_mm_set1_epi32(-1))); }
static inline int ltc_m_any(ltc_vm a) { return _mm_movemask_ps(a) != 0; }
static inline int ltc_m_all(ltc_vm a) { return _mm_movemask_ps(a) == 0xF; }
static inline ltc_vf ltc_v_select(ltc_vm m, ltc_vf a, ltc_vf b)
{
    return _mm_or_ps(_mm_and_ps(m, a), _mm_andnot_ps(m, b));
}
static inline float ltc_v_lane(ltc_vf x, int i)
{
    float t[4];
    _mm_storeu_ps(t, x);
    return t[i & 3];
}
static inline float ltc_v_hsum(ltc_vf x)
{
    float t[4];
    _mm_storeu_ps(t, x);
    return (t[0] + t[1]) + (t[2] + t[3]);
}
#endif
