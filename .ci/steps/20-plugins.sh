#!/usr/bin/env bash
# .ci/steps/20-plugins.sh -- what the default and ASan builds of .ci/run do not cover for the plugins: the
# libFuzzer harnesses (clang, -fsanitize=fuzzer) must build, and each runs for a short smoke time from the
# seed corpora with a fixed seed; any crash, leak, timeout or out-of-memory fails the step (slow units are
# only reported). (The replay drivers of the same harnesses already run in every CTest build, under ASan+UBSan in
# step 3.) The harnesses come from LTC_FUZZ_CI_BUILD when it names a build configured with them (.ci/run: its
# ASan + UBSan build, RelWithDebInfo), else from a build of their own, build-fuzz-ci (the same configuration).
# About 4 minutes (20 s per loader, on one core).
set -euo pipefail
cd "$(dirname "$0")/../.."
jobs=$(nproc 2>/dev/null || echo 2)
build=${LTC_FUZZ_CI_BUILD:-build-fuzz-ci}
if ! grep -qs '^LTC_BUILD_FUZZERS:BOOL=ON$' "$build/CMakeCache.txt"; then
  cmake -S . -B "$build" -G Ninja -DLTC_WERROR=ON -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLTC_SANITIZE=address,undefined -DLTC_BUILD_FUZZERS=ON
fi
cmake --build "$build" -j"$jobs" --target fuzz_exr fuzz_png fuzz_draco fuzz_gltf fuzz_nerf fuzz_jpeg fuzz_colmap \
  fuzz_ply fuzz_obj
work="$build/fuzz-smoke"
rm -rf "$work"
# a fixed seed: the smoke run explores the same inputs on every CI run (long random runs are for people)
LTC_FUZZ_WORK="$work" LTC_FUZZ_STRICT=1 LTC_FUZZ_TIMEOUT=60 LTC_FUZZ_SEED=1 \
  tests/fuzz/run_fuzzers.sh "$build" "${LTC_FUZZ_SECONDS:-20}" exr png draco gltf nerf jpeg colmap ply obj
# inputs Draco 1.5.5 is slow on (about 10 s each, release): they must still fail cleanly
if [ -x build/bin/replay_draco ]; then
  time build/bin/replay_draco tests/fuzz/slow/draco
fi
