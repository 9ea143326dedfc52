/* core/simd/simd_scalar.h -- the reference back end: one lane, plain C. Included by simd.h only. */
#ifndef LTC_CORE_SIMD_SCALAR_H
#define LTC_CORE_SIMD_SCALAR_H
#include <math.h>

#define LTC_VW 1
#define LTC_SIMD_BACKEND_ID LTC_SIMD_SCALAR
typedef float ltc_vf;
typedef int ltc_vm; /* 0 or 1 */

static inline ltc_vf ltc_v_set1(float x) { return x; }
static inline ltc_vf ltc_v_zero(void) { return 0.0f; }
static inline ltc_vf ltc_v_load_a(const float *p) { return *p; }
static inline ltc_vf ltc_v_load_u(const float *p) { return *p; }
static inline void ltc_v_store_a(float *p, ltc_vf x) { *p = x; }
static inline void ltc_v_store_u(float *p, ltc_vf x) { *p = x; }
static inline ltc_vf ltc_v_add(ltc_vf a, ltc_vf b) { return a + b; }
static inline ltc_vf ltc_v_sub(ltc_vf a, ltc_vf b) { return a - b; }
static inline ltc_vf ltc_v_mul(ltc_vf a, ltc_vf b) { return a * b; }
static inline ltc_vf ltc_v_div(ltc_vf a, ltc_vf b) { return a / b; }
static inline ltc_vf ltc_v_fma(ltc_vf a, ltc_vf b, ltc_vf c) { return a * b + c; }
static inline ltc_vf ltc_v_neg(ltc_vf a) { return -a; }
/* min/max return the second operand when either is NaN, as SSE's minps/maxps do. */
static inline ltc_vf ltc_v_min(ltc_vf a, ltc_vf b) { return a < b ? a : b; }
static inline ltc_vf ltc_v_max(ltc_vf a, ltc_vf b) { return a > b ? a : b; }
static inline ltc_vf ltc_v_sqrt(ltc_vf a) { return sqrtf(a); }
static inline ltc_vm ltc_v_lt(ltc_vf a, ltc_vf b) { return a < b; }
static inline ltc_vm ltc_v_le(ltc_vf a, ltc_vf b) { return a <= b; }
static inline ltc_vm ltc_v_gt(ltc_vf a, ltc_vf b) { return a > b; }
static inline ltc_vm ltc_v_ge(ltc_vf a, ltc_vf b) { return a >= b; }
static inline ltc_vm ltc_v_eq(ltc_vf a, ltc_vf b) { return a == b; }
static inline ltc_vm ltc_m_and(ltc_vm a, ltc_vm b) { return a & b; }
static inline ltc_vm ltc_m_or(ltc_vm a, ltc_vm b) { return a | b; }
static inline ltc_vm ltc_m_not(ltc_vm a) { return !a; }
static inline int ltc_m_any(ltc_vm a) { return a != 0; }
static inline int ltc_m_all(ltc_vm a) { return a != 0; }
/* m ? a : b, lane by lane */
static inline ltc_vf ltc_v_select(ltc_vm m, ltc_vf a, ltc_vf b) { return m ? a : b; }
static inline float ltc_v_lane(ltc_vf x, int i) { (void)i; return x; }
static inline float ltc_v_hsum(ltc_vf x) { return x; }
#endif
