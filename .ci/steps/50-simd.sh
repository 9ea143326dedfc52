#!/usr/bin/env bash
# .ci/steps/50-simd.sh -- the SIMD back ends on x86-64: the default build lists what it built and what this
# CPU runs (AVX-512 where CPUID says AVX512F + AVX512VL), and a build with -DLTC_SIMD=avx2 (no AVX-512 code
# at all) passes the SIMD, integration and mapper tests. Where valgrind is installed (its CPUID hides
# AVX-512), the default build must fall back to AVX2 at run time. A few minutes (one extra core build).
set -euo pipefail
cd "$(dirname "$0")/../.."
case "$(uname -m)" in x86_64|amd64) ;; *) echo "not x86-64: skipped"; exit 0 ;; esac
jobs=$(nproc 2>/dev/null || echo 2)

build/bin/ltcir version
build/bin/test_simd backends
if grep -qw avx512f /proc/cpuinfo && grep -qw avx512vl /proc/cpuinfo &&
   build/bin/ltcir version | grep -q '^simd_built.* avx512'; then
  build/bin/ltcir version | grep -q '^simd_best avx512$'
fi

cmake -S . -B build-simd-avx2 -G Ninja -DLTC_WERROR=ON -DLTC_SIMD=avx2 -DLTC_BUILD_PLUGINS=OFF -DLTC_BUILD_TOOLS=OFF
cmake --build build-simd-avx2 -j"$jobs"
ctest --test-dir build-simd-avx2 --output-on-failure -j"$jobs" -L "simd|integrate|mapper"
if nm build-simd-avx2/core/libltcir_core.a | grep -q '_avx512$'; then
  echo "LTC_SIMD=avx2 built AVX-512 kernels" >&2
  exit 1
fi

if command -v valgrind >/dev/null; then
  valgrind -q build/bin/test_simd backends | tee build/ci-simd-valgrind.txt
  grep -q '^simd_best avx2$' build/ci-simd-valgrind.txt
else
  echo "valgrind not installed: run-time fallback not checked"
fi
