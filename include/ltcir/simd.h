/* ltcir/simd.h -- which SIMD back ends this build of ltcir has, and which one it dispatches to.
 *
 * Kernels with a batch form are compiled once per back end (see core/simd/simd.h and cmake/LtcSimd.cmake):
 * the scalar back end is always built and is the reference the others are tested against. The build's
 * LTC_SIMD option picks the widest back end; at run time ltcir uses the widest built back end the CPU
 * supports (AVX2 and AVX-512 are checked with CPUID and XGETBV).
 */
#ifndef LTCIR_SIMD_H
#define LTCIR_SIMD_H

#ifdef __cplusplus
extern "C" {
#endif

typedef enum ltc_simd_backend {
    LTC_SIMD_SCALAR = 0, /* portable C, one lane */
    LTC_SIMD_SSE2,       /* x86-64, 4 lanes */
    LTC_SIMD_AVX2,       /* x86-64 AVX2 + FMA, 8 lanes */
    LTC_SIMD_NEON,       /* AArch64 Advanced SIMD, 4 lanes */
    LTC_SIMD_AVX512,     /* x86-64 AVX-512 F + VL, 16 lanes (appended: the values above are unchanged) */
    LTC_SIMD_BACKEND_COUNT
} ltc_simd_backend;

/* "scalar", "sse2", "avx2", "neon", "avx512"; "unknown" otherwise. */
const char *ltc_simd_name(ltc_simd_backend backend);
/* Lanes of a back end's float vector (0 for an unknown one). */
unsigned ltc_simd_width(ltc_simd_backend backend);
/* 1 if the back end is compiled into this library. */
int ltc_simd_built(ltc_simd_backend backend);
/* 1 if it is built and this CPU can run it. On x86 this executes CPUID and XGETBV, which trap to the
 * hypervisor in a virtual machine (microseconds): query once, keep the answer in your context object (core
 * has no mutable globals to cache it in), never per item or per batch. */
int ltc_simd_supported(ltc_simd_backend backend);
/* The back end batch functions dispatch to: the widest supported one (AVX-512 before AVX2; one choice for
 * every kernel, see docs/integrate.md "AVX-512"). Runs CPUID like ltc_simd_supported: query once. */
ltc_simd_backend ltc_simd_best(void);

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_SIMD_H */
