#!/usr/bin/env bash
# tests/tools/memory_limit.sh LTCIR DATA WORK [KB] -- the tools reserve the memory their job needs, not a fixed
# block: under `ulimit -v KB` (default 1000000, about 977 MiB of address space) `ltcir info` of a mesh, an image
# and a dataset, `ltcir render` of sphere_tiles' 8 test views, `ltcir invert --dry-run` on them and
# `ltcir demo --quick` all succeed. And the limit bites: `ltcir info --arena-mb 2048` (one fixed 2 GiB arena, what
# every tool reserved before its arenas were sized from the job) fails under it. Prints each command's time.
set -u
ltcir=$1 data=$2 work=$3 kb=${4:-1000000}
D="$data/blender/sphere_tiles"
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$work" && mkdir -p "$work" || fail "cannot make $work"
for f in gt.glb env_train.exr transforms_test.json test/r_000.exr; do
  [ -f "$D/$f" ] || fail "missing test input: $D/$f"
done
# limited NAME CMD...: CMD under the limit, its output in WORK/NAME.out and .err; its exit status
limited() {
  local name=$1 t0 ms rc
  shift
  t0=$(date +%s%N)
  (ulimit -v "$kb" && exec "$@") >"$work/$name.out" 2>"$work/$name.err"
  rc=$?
  ms=$((($(date +%s%N) - t0) / 1000000))
  printf '%-12s %6d ms  exit %d  %s\n' "$name" "$ms" "$rc" "$*" | cut -c1-170
  return $rc
}
ok() { # NAME CMD...: must succeed under the limit
  local name=$1
  limited "$@" || fail "$name under ulimit -v $kb: $(tail -n 3 "$work/$name.err")"
}

ok info_mesh "$ltcir" info "$D/gt.glb"
ok info_image "$ltcir" info "$D/env_train.exr"
ok info_dataset "$ltcir" info "$D/transforms_test.json"
for n in info_mesh info_image info_dataset; do
  grep -q '^arena_peak_bytes [1-9]' "$work/$n.out" || fail "$n: no arena_peak_bytes: $(cat "$work/$n.out")"
done
grep -q '^frames 8$' "$work/info_dataset.out" || fail "info of the dataset: $(cat "$work/info_dataset.out")"
ok render "$ltcir" render --mesh "$D/gt.glb" --env "$D/env_train.exr" --cameras "$D/transforms_test.json" \
  --out "$work/render" --light-level 2 --shadows off --supersample 2 --threads 2 --quiet
[ -s "$work/render/test/r_007.exr" ] || fail "render wrote no test/r_007.exr"
ok invert "$ltcir" invert --mesh "$D/gt.glb" --data "$D/transforms_test.json" --out "$work/invert" --dry-run \
  --threads 2 --quiet
grep -q '^arena_bytes [1-9]' "$work/invert.out" || fail "invert --dry-run printed no arena_bytes"
ok demo "$ltcir" demo --quick --quiet --threads 2 --out "$work/demo"
grep -q '^demo ok' "$work/demo.out" || fail "demo --quick did not say 'demo ok'"

# the limit is real: a fixed 2 GiB arena does not fit under it
if limited fixed_2gib "$ltcir" info --arena-mb 2048 "$D/gt.glb"; then
  fail "a 2 GiB arena fits under ulimit -v $kb: the limit proves nothing"
fi
grep -q 'out of memory allocating 2147483648 bytes' "$work/fixed_2gib.err" ||
  fail "the 2 GiB arena failed otherwise: $(cat "$work/fixed_2gib.err")"
echo "ok: every job ran under ulimit -v $kb; a fixed 2 GiB arena does not"
