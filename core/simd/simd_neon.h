/* core/simd/simd_neon.h -- AArch64 Advanced SIMD back end, 4 lanes. Included by simd.h only. */
#ifndef LTC_CORE_SIMD_NEON_H
#define LTC_CORE_SIMD_NEON_H
#include <arm_neon.h>

#define LTC_VW 4
#define LTC_SIMD_BACKEND_ID LTC_SIMD_NEON
typedef float32x4_t ltc_vf;
typedef uint32x4_t ltc_vm;

static inline ltc_vf ltc_v_set1(float x) { return vdupq_n_f32(x); }
static inline ltc_vf ltc_v_zero(void) { return vdupq_n_f32(0.0f); }
static inline ltc_vf ltc_v_load_a(const float *p) { return vld1q_f32(p); }
static inline ltc_vf ltc_v_load_u(const float *p) { return vld1q_f32(p); }
static inline void ltc_v_store_a(float *p, ltc_vf x) { vst1q_f32(p, x); }
static inline void ltc_v_store_u(float *p, ltc_vf x) { vst1q_f32(p, x); }
static inline ltc_vf ltc_v_add(ltc_vf a, ltc_vf b) { return vaddq_f32(a, b); }
static inline ltc_vf ltc_v_sub(ltc_vf a, ltc_vf b) { return vsubq_f32(a, b); }
static inline ltc_vf ltc_v_mul(ltc_vf a, ltc_vf b) { return vmulq_f32(a, b); }
static inline ltc_vf ltc_v_div(ltc_vf a, ltc_vf b) { return vdivq_f32(a, b); }
static inline ltc_vf ltc_v_fma(ltc_vf a, ltc_vf b, ltc_vf c) { return vfmaq_f32(c, a, b); }
static inline ltc_vf ltc_v_neg(ltc_vf a) { return vnegq_f32(a); }
/* Same NaN rule as the scalar back end and SSE: a NaN in either operand gives the second operand. */
static inline ltc_vf ltc_v_min(ltc_vf a, ltc_vf b) { return vbslq_f32(vcltq_f32(a, b), a, b); }
static inline ltc_vf ltc_v_max(ltc_vf a, ltc_vf b) { return vbslq_f32(vcgtq_f32(a, b), a, b); }
static inline ltc_vf ltc_v_sqrt(ltc_vf a) { return vsqrtq_f32(a); }
static inline ltc_vm ltc_v_lt(ltc_vf a, ltc_vf b) { return vcltq_f32(a, b); }
static inline ltc_vm ltc_v_le(ltc_vf a, ltc_vf b) { return vcleq_f32(a, b); }
static inline ltc_vm ltc_v_gt(ltc_vf a, ltc_vf b) { return vcgtq_f32(a, b); }
static inline ltc_vm ltc_v_ge(ltc_vf a, ltc_vf b) { return vcgeq_f32(a, b); }
static inline ltc_vm ltc_v_eq(ltc_vf a, ltc_vf b) { return vceqq_f32(a, b); }
static inline ltc_vm ltc_m_and(ltc_vm a, ltc_vm b) { return vandq_u32(a, b); }
static inline ltc_vm ltc_m_or(ltc_vm a, ltc_vm b) { return vorrq_u32(a, b); }
static inline ltc_vm ltc_m_not(ltc_vm a) { return vmvnq_u32(a); }
static inline int ltc_m_any(ltc_vm a) { return vmaxvq_u32(a) != 0; }
static inline int ltc_m_all(ltc_vm a) { return vminvq_u32(a) != 0; }
static inline ltc_vf ltc_v_select(ltc_vm m, ltc_vf a, ltc_vf b) { return vbslq_f32(m, a, b); }
static inline float ltc_v_lane(ltc_vf x, int i)
{
    float t[4];
    vst1q_f32(t, x);
    return t[i & 3];
}
static inline float ltc_v_hsum(ltc_vf x)
{
    float t[4];
    vst1q_f32(t, x);
    return (t[0] + t[1]) + (t[2] + t[3]);
}
#endif
