/* core/simd/simd_avx512.h -- x86-64 AVX-512 (F + VL) back end, 16 lanes. Included by simd.h only; its
 * translation units are compiled with -mavx2 -mfma -mavx512f -mavx512vl -ffp-contract=off and reached only
 * after ltc_simd_supported(LTC_SIMD_AVX512) (CPUID leaf 7 AVX512F/AVX512VL, XCR0 opmask/ZMM state).
 *
 * Masks are AVX-512 opmasks (__mmask16, one bit per lane) rather than vectors: compares write a k register,
 * selects are one vblendmps, mask logic is integer logic on 16 bits. Every float operation is the same IEEE
 * operation as in the other back ends (the same compare predicates, minps/maxps NaN rule, sign-bit negation),
 * so kernels written without ltc_v_fma give the scalar reference's bits. ltc_v_fma is a fused multiply-add
 * (one rounding), as on AVX2, so code using it gives AVX2's bits. Only AVX512F instructions are used here
 * (no DQ/BW): the float xor of ltc_v_neg is done in the integer domain. */
#ifndef LTC_CORE_SIMD_AVX512_H
#define LTC_CORE_SIMD_AVX512_H
#include <immintrin.h>

#define LTC_VW 16
#define LTC_SIMD_BACKEND_ID LTC_SIMD_AVX512
#define LTC_SIMD_HAS_PARTIAL 1 /* native ltc_v_load_n / ltc_v_store_n / ltc_m_first (masked moves) */
typedef __m512 ltc_vf;
typedef __mmask16 ltc_vm; /* bit i: lane i */

static inline ltc_vf ltc_v_set1(float x) { return _mm512_set1_ps(x); }
static inline ltc_vf ltc_v_zero(void) { return _mm512_setzero_ps(); }
static inline ltc_vf ltc_v_load_a(const float *p) { return _mm512_load_ps(p); }
static inline ltc_vf ltc_v_load_u(const float *p) { return _mm512_loadu_ps(p); }
static inline void ltc_v_store_a(float *p, ltc_vf x) { _mm512_store_ps(p, x); }
static inline void ltc_v_store_u(float *p, ltc_vf x) { _mm512_storeu_ps(p, x); }
static inline ltc_vf ltc_v_add(ltc_vf a, ltc_vf b) { return _mm512_add_ps(a, b); }
static inline ltc_vf ltc_v_sub(ltc_vf a, ltc_vf b) { return _mm512_sub_ps(a, b); }
static inline ltc_vf ltc_v_mul(ltc_vf a, ltc_vf b) { return _mm512_mul_ps(a, b); }
static inline ltc_vf ltc_v_div(ltc_vf a, ltc_vf b) { return _mm512_div_ps(a, b); }
static inline ltc_vf ltc_v_fma(ltc_vf a, ltc_vf b, ltc_vf c) { return _mm512_fmadd_ps(a, b, c); }
static inline ltc_vf ltc_v_neg(ltc_vf a)
{
    return _mm512_castsi512_ps(_mm512_xor_si512(_mm512_castps_si512(a), _mm512_set1_epi32((int)0x80000000u)));
}
/* vminps/vmaxps: a NaN in either operand (or two zeros) gives the second operand, as in the other back ends */
static inline ltc_vf ltc_v_min(ltc_vf a, ltc_vf b) { return _mm512_min_ps(a, b); }
static inline ltc_vf ltc_v_max(ltc_vf a, ltc_vf b) { return _mm512_max_ps(a, b); }
static inline ltc_vf ltc_v_sqrt(ltc_vf a) { return _mm512_sqrt_ps(a); }
static inline ltc_vm ltc_v_lt(ltc_vf a, ltc_vf b) { return _mm512_cmp_ps_mask(a, b, _CMP_LT_OQ); }
static inline ltc_vm ltc_v_le(ltc_vf a, ltc_vf b) { return _mm512_cmp_ps_mask(a, b, _CMP_LE_OQ); }
static inline ltc_vm ltc_v_gt(ltc_vf a, ltc_vf b) { return _mm512_cmp_ps_mask(a, b, _CMP_GT_OQ); }
static inline ltc_vm ltc_v_ge(ltc_vf a, ltc_vf b) { return _mm512_cmp_ps_mask(a, b, _CMP_GE_OQ); }
static inline ltc_vm ltc_v_eq(ltc_vf a, ltc_vf b) { return _mm512_cmp_ps_mask(a, b, _CMP_EQ_OQ); }
static inline ltc_vm ltc_m_and(ltc_vm a, ltc_vm b) { return (ltc_vm)(a & b); }
static inline ltc_vm ltc_m_or(ltc_vm a, ltc_vm b) { return (ltc_vm)(a | b); }
static inline ltc_vm ltc_m_not(ltc_vm a) { return (ltc_vm)~a; }
static inline int ltc_m_any(ltc_vm a) { return a != 0; }
static inline int ltc_m_all(ltc_vm a) { return a == 0xFFFFu; }
/* m ? a : b, lane by lane (vblendmps takes the second source where the mask bit is set) */
static inline ltc_vf ltc_v_select(ltc_vm m, ltc_vf a, ltc_vf b) { return _mm512_mask_blend_ps(m, b, a); }
/* lanes 0 .. n-1 (n <= 16) */
static inline ltc_vm ltc_m_first(size_t n) { return (ltc_vm)((1u << n) - 1u); }
/* partial vectors: lanes < n from p[0 .. n) (the others 0), and the store of lanes < n; masked moves touch no
 * memory outside p[0 .. n) (no fault, no read or write beyond the end) */
static inline ltc_vf ltc_v_load_n(const float *p, size_t n) { return _mm512_maskz_loadu_ps(ltc_m_first(n), p); }
static inline void ltc_v_store_n(float *p, ltc_vf x, size_t n) { _mm512_mask_storeu_ps(p, ltc_m_first(n), x); }
/* Lane compaction (LTC_SIMD_HAS_COMPRESS; kernels may use it to run only the lanes with work):
 * ltc_m_count: the lanes set; ltc_v_compress: the lanes of x set in m, in order, in lanes 0 .. count-1 (the
 * others 0); ltc_v_expand: lanes 0 .. count-1 of x into the lanes set in m, in order, src in the others.
 * Register forms (vcompressps/vexpandps zmm, zmm): the memory form of vcompressps is microcoded on Zen 4. */
#define LTC_SIMD_HAS_COMPRESS 1
static inline unsigned ltc_m_count(ltc_vm m) { return (unsigned)__builtin_popcount((unsigned)m); }
static inline ltc_vf ltc_v_compress(ltc_vm m, ltc_vf x) { return _mm512_maskz_compress_ps(m, x); }
static inline ltc_vf ltc_v_expand(ltc_vm m, ltc_vf x, ltc_vf src) { return _mm512_mask_expand_ps(src, m, x); }
static inline float ltc_v_lane(ltc_vf x, int i)
{
    float t[16];
    _mm512_storeu_ps(t, x);
    return t[i & 15];
}
static inline float ltc_v_hsum(ltc_vf x)
{
    float t[16];
    _mm512_storeu_ps(t, x);
    return (((t[0] + t[1]) + (t[2] + t[3])) + ((t[4] + t[5]) + (t[6] + t[7]))) +
           (((t[8] + t[9]) + (t[10] + t[11])) + ((t[12] + t[13]) + (t[14] + t[15])));
}
#endif
