/* core/simd/simd_avx2.h -- x86-64 AVX2 + FMA back end, 8 lanes. Included by simd.h only; its translation
 * units are compiled with -mavx2 -mfma and reached only after ltc_simd_supported(LTC_SIMD_AVX2). */
#ifndef LTC_CORE_SIMD_AVX2_H
#define LTC_CORE_SIMD_AVX2_H
#include <immintrin.h>

#define LTC_VW 8
#define LTC_SIMD_BACKEND_ID LTC_SIMD_AVX2
typedef __m256 ltc_vf;
typedef __m256 ltc_vm;

static inline ltc_vf ltc_v_set1(float x) { return _mm256_set1_ps(x); }
static inline ltc_vf ltc_v_zero(void) { return _mm256_setzero_ps(); }
static inline ltc_vf ltc_v_load_a(const float *p) { return _mm256_load_ps(p); }
static inline ltc_vf ltc_v_load_u(const float *p) { return _mm256_loadu_ps(p); }
static inline void ltc_v_store_a(float *p, ltc_vf x) { _mm256_store_ps(p, x); }
static inline void ltc_v_store_u(float *p, ltc_vf x) { _mm256_storeu_ps(p, x); }
static inline ltc_vf ltc_v_add(ltc_vf a, ltc_vf b) { return _mm256_add_ps(a, b); }
static inline ltc_vf ltc_v_sub(ltc_vf a, ltc_vf b) { return _mm256_sub_ps(a, b); }
static inline ltc_vf ltc_v_mul(ltc_vf a, ltc_vf b) { return _mm256_mul_ps(a, b); }
static inline ltc_vf ltc_v_div(ltc_vf a, ltc_vf b) { return _mm256_div_ps(a, b); }
static inline ltc_vf ltc_v_fma(ltc_vf a, ltc_vf b, ltc_vf c) { return _mm256_fmadd_ps(a, b, c); }
static inline ltc_vf ltc_v_neg(ltc_vf a) { return _mm256_xor_ps(a, _mm256_set1_ps(-0.0f)); }
static inline ltc_vf ltc_v_min(ltc_vf a, ltc_vf b) { return _mm256_min_ps(a, b); }
static inline ltc_vf ltc_v_max(ltc_vf a, ltc_vf b) { return _mm256_max_ps(a, b); }
static inline ltc_vf ltc_v_sqrt(ltc_vf a) { return _mm256_sqrt_ps(a); }
static inline ltc_vm ltc_v_lt(ltc_vf a, ltc_vf b) { return _mm256_cmp_ps(a, b, _CMP_LT_OQ); }
static inline ltc_vm ltc_v_le(ltc_vf a, ltc_vf b) { return _mm256_cmp_ps(a, b, _CMP_LE_OQ); }
static inline ltc_vm ltc_v_gt(ltc_vf a, ltc_vf b) { return _mm256_cmp_ps(a, b, _CMP_GT_OQ); }
static inline ltc_vm ltc_v_ge(ltc_vf a, ltc_vf b) { return _mm256_cmp_ps(a, b, _CMP_GE_OQ); }
static inline ltc_vm ltc_v_eq(ltc_vf a, ltc_vf b) { return _mm256_cmp_ps(a, b, _CMP_EQ_OQ); }
static inline ltc_vm ltc_m_and(ltc_vm a, ltc_vm b) { return _mm256_and_ps(a, b); }
static inline ltc_vm ltc_m_or(ltc_vm a, ltc_vm b) { return _mm256_or_ps(a, b); }
static inline ltc_vm ltc_m_not(ltc_vm a) { return _mm256_xor_ps(a, _mm256_castsi256_ps(_mm256_set1_epi32(-1))); }
static inline int ltc_m_any(ltc_vm a) { return _mm256_movemask_ps(a) != 0; }
static inline int ltc_m_all(ltc_vm a) { return _mm256_movemask_ps(a) == 0xFF; }
static inline ltc_vf ltc_v_select(ltc_vm m, ltc_vf a, ltc_vf b) { return _mm256_blendv_ps(b, a, m); }
static inline float ltc_v_lane(ltc_vf x, int i)
{
    float t[8];
    _mm256_storeu_ps(t, x);
    return t[i & 7];
}
static inline float ltc_v_hsum(ltc_vf x)
{
    float t[8];
    _mm256_storeu_ps(t, x);
    return ((t[0] + t[1]) + (t[2] + t[3])) + ((t[4] + t[5]) + (t[6] + t[7]));
}
#endif
