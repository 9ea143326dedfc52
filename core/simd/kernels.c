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
#ifdef LTC_HAVE_NEON
    case LTC_SIMD_NEON: ltc__normalize3_neon(n, x, y, z, len); return 1;
#endif
    default: return 0;
    }
}
