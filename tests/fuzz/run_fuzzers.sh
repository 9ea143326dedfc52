#!/usr/bin/env bash
# tests/fuzz/run_fuzzers.sh [--seeds DIR] BUILD_DIR SECONDS LOADER...
# Runs each libFuzzer binary BUILD_DIR/bin/fuzz_<loader> in turn, on one core at low priority, for SECONDS
# each, with a working corpus BUILD_DIR/fuzz/<loader>/corpus (LTC_FUZZ_WORK replaces BUILD_DIR/fuzz) seeded from
# the folders of DIR that hold that loader's inputs (DIR: tests/data, the files CTest replays, unless given; any
# folder with the same layout, e.g. a larger collection of your own) and tests/fuzz/corpus/<loader>/.
# Crash reproducers land in BUILD_DIR/fuzz/<loader>/artifacts/ (copy them to tests/fuzz/crashes/<loader>/).
# The log of each run is BUILD_DIR/fuzz/<loader>/log.txt (executions are in its last "#N DONE" line).
# With LTC_FUZZ_STRICT=1 the script exits 1 when any run left a crash, leak, timeout or out-of-memory
# reproducer (CI); slow units are reported only. LTC_FUZZ_SEED fixes libFuzzer's seed (0: random).
set -euo pipefail
found=0
d=$(cd "$(dirname "$0")" && pwd)
data=$(cd "$d/../data" && pwd)
if [ "${1:-}" = --seeds ]; then data=$2; shift 2; fi
build=$1 secs=$2; shift 2
for l in "$@"; do
  maxlen=
  case $l in
    exr)   seeds=("$data/exr" "$data/envmap" "$data/blender/sphere_tiles/test") ;;
    png)   seeds=("$data/gltf" "$data/gltf-regression" "$data/blender/sphere_tiles") ;;
    draco) seeds=("$data/drc" "$data/gltf/Box/glTF-Draco" "$data/gltf/DracoSparseMesh/glTF-Draco")
           maxlen=16384 ;; # the bunny seeds decode slowly under ASan; smaller inputs fuzz faster
    gltf)  seeds=("$data/gltf" "$data/gltf-regression") ;;
    nerf)  seeds=("$data/blender/sphere_tiles" "$data/blender/suzanne_tiles" "$data/colmap/sphere_tiles") ;;
    jpeg)  seeds=("$data/colmap/sphere_tiles/images") ;;
    colmap) seeds=() ;; # tests/fuzz/corpus/colmap (make_colmap_seeds.sh), added below
    ply|obj) seeds=() ;; # tests/fuzz/corpus/<loader>, added below
    *) echo "unknown loader $l"; exit 2 ;;
  esac
  [ -d "$d/corpus/$l" ] && seeds+=("$d/corpus/$l")
  have=(); for s in "${seeds[@]}"; do [ -e "$s" ] && have+=("$s"); done # a smaller DIR may lack some
  [ ${#have[@]} -gt 0 ] || { echo "no seeds for $l under $data"; exit 2; }
  seeds=("${have[@]}")
  maxlen=${LTC_FUZZ_MAXLEN:-${maxlen:-262144}}
  w="${LTC_FUZZ_WORK:-$build/fuzz}/$l"
  mkdir -p "$w/corpus" "$w/artifacts"
  echo "fuzzing $l for ${secs}s ($(date -u +%H:%M:%S))"
  pin=(); if [ "$(nproc 2>/dev/null || echo 1)" -gt 1 ] && command -v taskset >/dev/null; then pin=(taskset -c 1); fi
  nice -n 10 "${pin[@]}" "$build/bin/fuzz_$l" -max_total_time="$secs" -jobs=1 -workers=1 -max_len="$maxlen" \
    -rss_limit_mb=3072 -timeout=${LTC_FUZZ_TIMEOUT:-60} -seed="${LTC_FUZZ_SEED:-0}" \
    -artifact_prefix="$w/artifacts/" "$w/corpus" "${seeds[@]}" \
    >"$w/log.txt" 2>&1 || true
  [ -f fuzz-0.log ] && mv fuzz-0.log "$w/log.txt"
  cp "$w/log.txt" "$w/log-$(date -u +%H%M%S).txt"
  grep -E "DONE|ERROR|SUMMARY" "$w/log.txt" | tail -3 || true
  ls "$w/artifacts" | head
  # crash-, leak-, timeout- and oom- files are faults; slow-unit- files (inputs over 10 s, such as the
  # documented Draco texture-coordinate loop) are listed above but are not failures
  if ls "$w/artifacts" | grep -qE '^(crash|leak|timeout|oom)-'; then found=1; fi
done
if [ "${LTC_FUZZ_STRICT:-0}" = 1 ] && [ $found = 1 ]; then
  echo "fuzzing left reproducers (see above)"
  exit 1
fi
