/* core/simd/dispatch.c -- which back ends are built (LTC_HAVE_* from CMake) and which this CPU runs. */
#include "ltcir/simd.h"

#if (defined(LTC_HAVE_AVX2) || defined(LTC_HAVE_AVX512)) && (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(__i386__))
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
    case LTC_SIMD_AVX512: return "avx512";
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
    case LTC_SIMD_AVX512: return 16;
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
#ifdef LTC_HAVE_AVX512
    case LTC_SIMD_AVX512: return 1;
#endif
    default: return 0;
    }
}

#ifdef LTC__X86_CPUID
/* What this CPU and OS run beyond the SSE2 baseline: 0 nothing, 1 AVX2 + FMA, 2 that and AVX-512 F + VL.
 * AVX2: CPUID.1 OSXSAVE, AVX, FMA; XCR0 bits 1-2 (XMM, YMM state); CPUID.7.0 EBX bit 5.
 * AVX-512: also CPUID.7.0 EBX bits 16 (AVX512F) and 31 (AVX512VL; the AVX-512 translation units are
 * compiled with -mavx512vl, so the compiler may use EVEX-encoded 128/256-bit instructions), and XCR0 bits
 * 5-7 (opmask, ZMM_Hi256, Hi16_ZMM) enabled by the OS.
 * Computed on every call: core keeps no mutable globals. CPUID traps to the hypervisor in a VM
 * (microseconds): callers query once per context, never per batch. */
static int x86_level(void)
{
    unsigned a, b, c, d;
    unsigned xcr0_lo, xcr0_hi;
    if (!__get_cpuid(1, &a, &b, &c, &d))
        return 0;
    if (!(c & (1u << 27)) || !(c & (1u << 12)) || !(c & (1u << 28))) /* OSXSAVE, FMA, AVX */
        return 0;
    __asm__ volatile("xgetbv" : "=a"(xcr0_lo), "=d"(xcr0_hi) : "c"(0));
    (void)xcr0_hi;
    if ((xcr0_lo & 0x6u) != 0x6u) /* XMM and YMM state */
        return 0;
    if (!__get_cpuid_count(7, 0, &a, &b, &c, &d))
        return 0;
    if (!(b & (1u << 5))) /* AVX2 */
        return 0;
    if ((b & (1u << 16)) && (b & (1u << 31)) && (xcr0_lo & 0xE0u) == 0xE0u) /* AVX512F, AVX512VL; opmask, ZMM */
        return 2;
    return 1;
}
#endif

static int supported_at(ltc_simd_backend backend, int level)
{
    if (!ltc_simd_built(backend))
        return 0;
    if (backend == LTC_SIMD_AVX2) /* level stays 0 where CPUID cannot be asked */
        return level >= 1;
    if (backend == LTC_SIMD_AVX512)
        return level >= 2;
    return 1; /* SSE2 is baseline on x86-64, NEON on AArch64 */
}

int ltc_simd_supported(ltc_simd_backend backend)
{
    int level = 0;
    if (!ltc_simd_built(backend))
        return 0;
#ifdef LTC__X86_CPUID
    if (backend == LTC_SIMD_AVX2 || backend == LTC_SIMD_AVX512)
        level = x86_level();
#endif
    return supported_at(backend, level);
}

/* The widest supported back end, with one CPU query. One choice for every kernel: AVX-512 where it runs, as
 * it was the fastest back end on each kernel measured (1.2-2.2x AVX2 on the development VM's Zen 5 host;
 * Zen 4 not measured; docs/integrate.md, "AVX-512"). Callers that know better pass a back end explicitly. */
ltc_simd_backend ltc_simd_best(void)
{
    int level = 0;
#ifdef LTC__X86_CPUID
    level = x86_level();
#endif
    if (supported_at(LTC_SIMD_AVX512, level))
        return LTC_SIMD_AVX512;
    if (supported_at(LTC_SIMD_AVX2, level))
        return LTC_SIMD_AVX2;
    if (supported_at(LTC_SIMD_NEON, level))
        return LTC_SIMD_NEON;
    if (supported_at(LTC_SIMD_SSE2, level))
        return LTC_SIMD_SSE2;
    return LTC_SIMD_SCALAR;
}
