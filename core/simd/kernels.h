/* core/simd/kernels.h -- internal: per-back-end entry points of core's SIMD kernels and their dispatch.
 * Each kernel `k` exists as k_scalar (always) and k_sse2 / k_avx2 / k_avx512 / k_neon where built. Tests and the
 * benchmarks call the per-back-end forms; library code calls the dispatching form. */
#ifndef LTC_CORE_SIMD_KERNELS_H
#define LTC_CORE_SIMD_KERNELS_H

#include <stddef.h>
#include "ltcir/simd.h"

#define LTC__DECLARE_KERNEL(ret, name, params) \
    ret name##_scalar params;                  \
    ret name##_sse2 params;                    \
    ret name##_avx2 params;                    \
    ret name##_avx512 params;                  \
    ret name##_neon params

/* Normalise n SoA 3-vectors in place and write their lengths (len may be NULL). A vector whose length is
 * zero, subnormal-small (< 1e-30) or not finite becomes (0, 0, 0) with length 0. Any n; any alignment. */
LTC__DECLARE_KERNEL(void, ltc__normalize3, (size_t n, float *x, float *y, float *z, float *len));

/* Dispatch to `backend`; 0 if it is not built. The caller must have checked ltc_simd_supported() once
 * (it runs CPUID, which costs microseconds under a hypervisor): dispatch itself never queries the CPU. */
int ltc__normalize3_on(ltc_simd_backend backend, size_t n, float *x, float *y, float *z, float *len);

/* ---- integration kernels: LTC integrals of spherical triangles (core/kernels/integrate.c) ----
 * flags bit 0: two-sided. e (may be NULL when px is set) gets amplitude * int_T D (the clipped cosine in the
 * lobe's space); px, py, pz (all NULL, or all set) get Phi ~ int_T D(w) w dw (see ltcir/integrate.h).
 * ltc__int_tris: one lobe (minv, m row-major) against n triangles v[0..8][i] = x0,y0,z0,x1,y1,z1,x2,y2,z2.
 * ltc__int_lobes: n lobes minv[0..8][i], m[0..8][i] (m may be NULL without moments), amp[i] against one
 * triangle v[0..8]. Any n, any alignment; non-finite or zero-length input gives 0 in that item. */
LTC__DECLARE_KERNEL(void, ltc__int_tris, (const float *minv, const float *m, float amplitude, int flags, size_t n,
                                          const float *const *v, float *e, float *px, float *py, float *pz));
LTC__DECLARE_KERNEL(void, ltc__int_lobes, (const float *const *minv, const float *const *m, const float *amp,
                                           int flags, size_t n, const float *v, float *e, float *px, float *py,
                                           float *pz));
int ltc__int_tris_on(ltc_simd_backend backend, const float *minv, const float *m, float amplitude, int flags,
                     size_t n, const float *const *v, float *e, float *px, float *py, float *pz);
int ltc__int_lobes_on(ltc_simd_backend backend, const float *const *minv, const float *const *m, const float *amp,
                      int flags, size_t n, const float *v, float *e, float *px, float *py, float *pz);


/* ---- GGX reference, classic LUT, LTC mapper MLP ---- */
/* The mapper MLP over n states (inputs finite; clamped inside), outputs in ltc_lobe_params order into
 * out[0..7) and their roughness derivatives into dout[0..7) (dout may be NULL). core/kernels/mapper_mlp.c */
struct ltc_mlp;
LTC__DECLARE_KERNEL(void, ltc__mlp_batch, (const struct ltc_mlp *mlp, size_t n, const float *theta,
                                           const float *rough, float *const *out, float *const *dout));
int ltc__mlp_batch_on(ltc_simd_backend backend, const struct ltc_mlp *mlp, size_t n, const float *theta,
                      const float *rough, float *const *out, float *const *dout);

#endif
