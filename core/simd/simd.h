/* core/simd/simd.h -- internal: one set of inline vector operations over five back ends.
 *
 * A kernel source is compiled once per built back end (cmake/LtcSimd.cmake defines exactly one of
 * LTC_SIMD_IMPL_SCALAR / _SSE2 / _AVX2 / _AVX512 / _NEON for each copy). It includes this header and writes
 * its loop with the operations below on `ltc_vf` (LTC_VW float lanes) and `ltc_vm` (a lane mask), and names
 * its entry points LTC_SIMD_FN(name), which becomes name_scalar, name_sse2, name_avx2, name_avx512 or
 * name_neon.
 *
 * ltc_vm is opaque: a vector of all-ones/all-zeros lanes (SSE2, AVX2, NEON), an int (scalar) or an AVX-512
 * opmask (__mmask16). Kernels only make masks with the compares and ltc_m_first, combine them with
 * ltc_m_and/or/not, test them with ltc_m_any/all and use them in ltc_v_select.
 *
 * Semantics are the same in every back end, lane by lane, with one documented difference: ltc_v_fma rounds
 * once on AVX2, AVX-512 and NEON and twice (multiply, then add) on scalar and SSE2. Kernels are tested
 * against the scalar copy with a relative tolerance of a few ulps for that reason (and AVX-512 against AVX2
 * for equality).
 *
 * Loads and stores named *_a need LTC_SIMD_ALIGN-byte alignment; *_u take any address; *_n (partial vectors,
 * lanes 0 .. n-1 for n <= LTC_VW) touch p[0 .. n) only: ltc_v_load_n gives 0 in the other lanes. AVX-512
 * does them with masked moves, the other back ends through a padded copy.
 */
#ifndef LTC_CORE_SIMD_H
#define LTC_CORE_SIMD_H

#include <stddef.h>
#include <stdint.h>

#define LTC_SIMD_ALIGN 64 /* a 512-bit vector */

#if defined(LTC_SIMD_IMPL_AVX512)
#  include "simd_avx512.h"
#  define LTC_SIMD_FN(name) name##_avx512
#elif defined(LTC_SIMD_IMPL_AVX2)
#  include "simd_avx2.h"
#  define LTC_SIMD_FN(name) name##_avx2
#elif defined(LTC_SIMD_IMPL_SSE2)
#  include "simd_sse2.h"
#  define LTC_SIMD_FN(name) name##_sse2
#elif defined(LTC_SIMD_IMPL_NEON)
#  include "simd_neon.h"
#  define LTC_SIMD_FN(name) name##_neon
#elif defined(LTC_SIMD_IMPL_SCALAR)
#  include "simd_scalar.h"
#  define LTC_SIMD_FN(name) name##_scalar
#else
#  error "core/simd/simd.h: compile kernel sources through ltc_add_simd_sources() (one LTC_SIMD_IMPL_* macro)"
#endif

/* The kernels are written as small functions over vector values (edge(), tri_lanes(), ...) and rely on them
 * being inlined into their callers: the vectors then stay in registers and the constant `moments` /
 * `horizon` / `two_sided` arguments fold away. GCC's -O2 heuristics (CMake's RelWithDebInfo) leave the larger
 * ones out of line -- `ltcir demo` ran 1.7x slower than at -O3 -- so kernel helpers are declared
 * LTC_KERNEL_INLINE, which forces it. Not when optimising for size (-Os, the Cortex-M firmware build), where
 * the compiler's choice keeps the code small. */
#if defined(__GNUC__) && defined(__OPTIMIZE__) && !defined(__OPTIMIZE_SIZE__)
#  define LTC_KERNEL_INLINE static inline __attribute__((always_inline))
#else
#  define LTC_KERNEL_INLINE static inline
#endif
/* ... and for a rare path that must stay out of the hot code */
#if defined(__GNUC__)
#  define LTC_KERNEL_NOINLINE static __attribute__((noinline))
#else
#  define LTC_KERNEL_NOINLINE static
#endif
/* The same for the kernels' short fixed-count loops over arrays of vectors (the three vertices, the nine
 * matrix entries): unrolled completely, their arrays become registers. GCC unrolls such loops only at -O3 (at
 * -O2 only where the code does not grow), so at -O2 they went through the stack. LTC_UNROLL before such a
 * `for` asks GCC for it at any optimisation level but -Os (clang unrolls them at -O2 by itself). */
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 8 && defined(__OPTIMIZE__) && !defined(__OPTIMIZE_SIZE__)
#  define LTC_UNROLL _Pragma("GCC unroll 16")
#else
#  define LTC_UNROLL
#endif

/* Operations every back end derives the same way. */
static inline ltc_vf ltc_v_clamp(ltc_vf x, ltc_vf lo, ltc_vf hi) { return ltc_v_min(ltc_v_max(x, lo), hi); }
static inline ltc_vf ltc_v_abs(ltc_vf x) { return ltc_v_max(x, ltc_v_neg(x)); }
#ifndef LTC_SIMD_HAS_PARTIAL
/* lanes 0 .. n-1 (n <= LTC_VW) */
static inline ltc_vm ltc_m_first(size_t n)
{
    float idx[LTC_VW];
    size_t j;
    for (j = 0; j < (size_t)LTC_VW; j++)
        idx[j] = (float)j;
    return ltc_v_lt(ltc_v_load_u(idx), ltc_v_set1((float)n));
}
static inline ltc_vf ltc_v_load_n(const float *p, size_t n)
{
    float b[LTC_VW];
    size_t j;
    for (j = 0; j < (size_t)LTC_VW; j++)
        b[j] = j < n ? p[j] : 0.0f;
    return ltc_v_load_u(b);
}
static inline void ltc_v_store_n(float *p, ltc_vf x, size_t n)
{
    float b[LTC_VW];
    size_t j;
    ltc_v_store_u(b, x);
    for (j = 0; j < n; j++)
        p[j] = b[j];
}
#endif
/* x*y*z dot products of SoA 3-vectors. */
static inline ltc_vf ltc_v_dot3(ltc_vf ax, ltc_vf ay, ltc_vf az, ltc_vf bx, ltc_vf by, ltc_vf bz)
{
    return ltc_v_fma(ax, bx, ltc_v_fma(ay, by, ltc_v_mul(az, bz)));
}

#endif /* LTC_CORE_SIMD_H */
