/* core/simd/kernels.h -- internal: per-back-end entry points of core's SIMD kernels and their dispatch.
 * Each kernel `k` exists as k_scalar (always) and k_sse2 / k_avx2 / k_neon where built. Tests and the
 * benchmarks call the per-back-end forms; library code calls the dispatching form. */
#ifndef LTC_CORE_SIMD_KERNELS_H
#define LTC_CORE_SIMD_KERNELS_H

#include <stddef.h>
#include "ltcir/simd.h"

#define LTC__DECLARE_KERNEL(ret, name, params) \
    ret name##_scalar params;                  \
    ret name##_sse2 params;                    \
    ret name##_avx2 params;                    \
    ret name##_neon params

/* Normalise n SoA 3-vectors in place and write their lengths (len may be NULL). A vector whose length is
 * zero, subnormal-small (< 1e-30) or not finite becomes (0, 0, 0) with length 0. Any n; any alignment. */
LTC__DECLARE_KERNEL(void, ltc__normalize3, (size_t n, float *x, float *y, float *z, float *len));

/* Dispatch to `backend`; 0 if it is not built. The caller must have checked ltc_simd_supported() once
 * (it runs CPUID, which costs microseconds under a hypervisor): dispatch itself never queries the CPU. */
int ltc__normalize3_on(ltc_simd_backend backend, size_t n, float *x, float *y, float *z, float *len);

#endif
