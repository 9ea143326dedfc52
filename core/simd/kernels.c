/* core/simd/kernels.c -- dispatch of core's SIMD kernels to one back end. */
#include "kernels.h"

int ltc__normalize3_on(ltc_simd_backend backend, size_t n, float *x, float *y, float *z, float *len)
{
    switch (backend) {
    case LTC_SIMD_SCALAR: ltc__normalize3_scalar(n, x, y, z, len); return 1;
#ifdef LTC_HAVE_SSE2
    case LTC_SIMD_SSE2: ltc__normalize3_sse2(n, x, y, z, len); return 1;
#endif
#ifdef LTC_HAVE_AVX2
    case LTC_SIMD_AVX2: ltc__normalize3_avx2(n, x, y, z, len); return 1;
#endif
#ifdef LTC_HAVE_AVX512
    case LTC_SIMD_AVX512: ltc__normalize3_avx512(n, x, y, z, len); return 1;
#endif
#ifdef LTC_HAVE_NEON
    case LTC_SIMD_NEON: ltc__normalize3_neon(n, x, y, z, len); return 1;
#endif
    default: return 0;
    }
}

/* ---- integration kernels ---- */
#define LTC__DISPATCH(call_scalar, call_sse2, call_avx2, call_avx512, call_neon) \
    switch (backend) {                                                          \
    case LTC_SIMD_SCALAR: call_scalar; return 1;                                \
    LTC__CASE_SSE2(call_sse2)                                                   \
    LTC__CASE_AVX2(call_avx2)                                                   \
    LTC__CASE_AVX512(call_avx512)                                               \
    LTC__CASE_NEON(call_neon)                                                   \
    default: return 0;                                                          \
    }
#ifdef LTC_HAVE_SSE2
#define LTC__CASE_SSE2(c) case LTC_SIMD_SSE2: c; return 1;
#else
#define LTC__CASE_SSE2(c)
#endif
#ifdef LTC_HAVE_AVX2
#define LTC__CASE_AVX2(c) case LTC_SIMD_AVX2: c; return 1;
#else
#define LTC__CASE_AVX2(c)
#endif
#ifdef LTC_HAVE_AVX512
#define LTC__CASE_AVX512(c) case LTC_SIMD_AVX512: c; return 1;
#else
#define LTC__CASE_AVX512(c)
#endif
#ifdef LTC_HAVE_NEON
#define LTC__CASE_NEON(c) case LTC_SIMD_NEON: c; return 1;
#else
#define LTC__CASE_NEON(c)
#endif

int ltc__int_tris_on(ltc_simd_backend backend, const float *minv, const float *m, float amplitude, int flags,
                     size_t n, const float *const *v, float *e, float *px, float *py, float *pz)
{
#define ARGS (minv, m, amplitude, flags, n, v, e, px, py, pz)
    LTC__DISPATCH(ltc__int_tris_scalar ARGS, ltc__int_tris_sse2 ARGS, ltc__int_tris_avx2 ARGS,
                  ltc__int_tris_avx512 ARGS, ltc__int_tris_neon ARGS)
#undef ARGS
}

int ltc__int_lobes_on(ltc_simd_backend backend, const float *const *minv, const float *const *m, const float *amp,
                      int flags, size_t n, const float *v, float *e, float *px, float *py, float *pz)
{
#define ARGS (minv, m, amp, flags, n, v, e, px, py, pz)
    LTC__DISPATCH(ltc__int_lobes_scalar ARGS, ltc__int_lobes_sse2 ARGS, ltc__int_lobes_avx2 ARGS,
                  ltc__int_lobes_avx512 ARGS, ltc__int_lobes_neon ARGS)
#undef ARGS
}

/* ---- GGX reference, classic LUT, LTC mapper MLP ---- */
int ltc__mlp_batch_on(ltc_simd_backend backend, const struct ltc_mlp *mlp, size_t n, const float *theta,
                      const float *rough, float *const *out, float *const *dout)
{
    switch (backend) {
    case LTC_SIMD_SCALAR: ltc__mlp_batch_scalar(mlp, n, theta, rough, out, dout); return 1;
#ifdef LTC_HAVE_SSE2
    case LTC_SIMD_SSE2: ltc__mlp_batch_sse2(mlp, n, theta, rough, out, dout); return 1;
#endif
#ifdef LTC_HAVE_AVX2
    case LTC_SIMD_AVX2: ltc__mlp_batch_avx2(mlp, n, theta, rough, out, dout); return 1;
#endif
#ifdef LTC_HAVE_AVX512
    case LTC_SIMD_AVX512: ltc__mlp_batch_avx512(mlp, n, theta, rough, out, dout); return 1;
#endif
#ifdef LTC_HAVE_NEON
    case LTC_SIMD_NEON: ltc__mlp_batch_neon(mlp, n, theta, rough, out, dout); return 1;
#endif
    default: return 0;
    }
}
