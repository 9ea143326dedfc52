/* core/simd/dispatch.c -- which back ends are built (LTC_HAVE_* from CMake) and which this CPU runs. */
#include "ltcir/simd.h"

#if defined(LTC_HAVE_AVX2) && (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(__i386__))
#  include <cpuid.h>
#  define LTC__X86_CPUID 1
#endif

const char *ltc_simd_name(ltc_simd_backend backend)
{
    switch (backend) {
    case LTC_SIMD_SCALAR: return "scalar";
    case LTC_SIMD_SSE2: return "sse2";
    case LTC_SIMD_AVX2: return "avx2";
    case LTC_SIMD_NEON: return "neon";
    case LTC_SIMD_BACKEND_COUNT: break;
    }
    return "unknown";
}

unsigned ltc_simd_width(ltc_simd_backend backend)
{
    switch (backend) {
    case LTC_SIMD_SCALAR: return 1;
    case LTC_SIMD_SSE2: return 4;
    case LTC_SIMD_AVX2: return 8;
    case LTC_SIMD_NEON: return 4;
    case LTC_SIMD_BACKEND_COUNT: break;
    }
    return 0;
}

int ltc_simd_built(ltc_simd_backend backend)
{
    switch (backend) {
    case LTC_SIMD_SCALAR: return 1;
#ifdef LTC_HAVE_SSE2
    case LTC_SIMD_SSE2: return 1;
#endif
#ifdef LTC_HAVE_AVX2
    case LTC_SIMD_AVX2: return 1;
#endif
#ifdef LTC_HAVE_NEON
    case LTC_SIMD_NEON: return 1;
#endif
    default: return 0;
    }
}

#ifdef LTC__X86_CPUID
/* AVX2 and FMA reported by CPUID, and YMM state enabled by the OS (XGETBV). Computed on every call: core
 * keeps no mutable globals, and callers query once per batch, not per item. */
static int x86_has_avx2_fma(void)
{
    unsigned a, b, c, d;
    unsigned xcr0_lo, xcr0_hi;
    if (!__get_cpuid(1, &a, &b, &c, &d))
        return 0;
    if (!(c & (1u << 27)) || !(c & (1u << 12)) || !(c & (1u << 28))) /* OSXSAVE, FMA, AVX */
        return 0;
    __asm__ volatile("xgetbv" : "=a"(xcr0_lo), "=d"(xcr0_hi) : "c"(0));
    (void)xcr0_hi;
    if ((xcr0_lo & 6u) != 6u) /* XMM and YMM state */
        return 0;
    if (!__get_cpuid_count(7, 0, &a, &b, &c, &d))
        return 0;
    return (b & (1u << 5)) != 0; /* AVX2 */
}
#endif

int ltc_simd_supported(ltc_simd_backend backend)
{
    if (!ltc_simd_built(backend))
        return 0;
#ifdef LTC__X86_CPUID
    if (backend == LTC_SIMD_AVX2)
        return x86_has_avx2_fma();
#endif
    return 1; /* SSE2 is baseline on x86-64, NEON on AArch64 */
}

ltc_simd_backend ltc_simd_best(void)
{
    if (ltc_simd_supported(LTC_SIMD_AVX2))
        return LTC_SIMD_AVX2;
    if (ltc_simd_supported(LTC_SIMD_NEON))
        return LTC_SIMD_NEON;
    if (ltc_simd_supported(LTC_SIMD_SSE2))
        return LTC_SIMD_SSE2;
    return LTC_SIMD_SCALAR;
}
