#!/usr/bin/env bash
# tests/tools/capture_check.sh CASE LTCIR MAKE_LDR DATA WORK -- the capture inputs of `ltcir invert / render / eval`
# end to end on the sphere_tiles test split (tests/data; small settings).
#   colmap:  the COLMAP model of tests/data/colmap/sphere_tiles inverts to the same result.glb, byte for byte, as its
#            transforms_jpeg.json, and the same final loss within 1e-5; render --cameras and eval --ref take the model (frames named r_NNN.jpg.exr),
#            eval prints the Stanford-ORB columns and its JSON their block
#   memory:  --memory a bound that binds: the plan samples (every view keeps points), the arena is exact and within
#            the inversion's bound; a bound below what the tool holds is refused before any work; --dry-run writes
#            nothing
#   ldr:     JPEG photographs with unknown exposures of up to a stop (MAKE_LDR, tests/tools/make_ldr_data.c): the
#            plan counts the saturated pixels, every view's exposure is solved as one gain (the same in each
#            channel) and written into report.json; --exposure given solves none
set -u
case_name=$1 ltcir=$2 make_ldr=$3 data=$4 work=$5
D="$data/blender/sphere_tiles" C="$data/colmap/sphere_tiles"
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$work" && mkdir -p "$work" || fail "cannot make $work"
[ -f "$D/mesh.glb" ] && [ -d "$C/sparse/0" ] || fail "missing test input: $D/mesh.glb or $C/sparse/0"
inv() { "$ltcir" invert --mesh "$D/mesh.glb" --light-level 1 --light-budget 0 --tex-res 16 --outer 2 --steps 8 \
          --light-rows 256 --shadows off --threads 2 --quiet "$@"; }
case "$case_name" in
colmap)
  inv --data "$C/sparse/0" --out "$work/a" > "$work/a.txt" 2> "$work/a.err" || fail "invert COLMAP: $(cat "$work/a.err")"
  inv --data "$C/transforms_jpeg.json" --out "$work/b" > "$work/b.txt" 2> "$work/b.err" \
    || fail "invert transforms: $(cat "$work/b.err")"
  cmp -s "$work/a/result.glb" "$work/b/result.glb" || fail "COLMAP and transforms_jpeg.json give different result.glb"
  # the light: the cameras agree to 1e-5 (a quaternion against a matrix), the losses to 1e-5 relative (measured 1.4e-6)
  la=$(awk '$1 == "final_loss" { print $2 }' "$work/a.txt"); lb=$(awk '$1 == "final_loss" { print $2 }' "$work/b.txt")
  awk -v a="$la" -v b="$lb" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(a > 0 && d <= 1e-5 * a) }' \
    || fail "final losses $la (COLMAP) and $lb (transforms)"
  "$ltcir" render --mesh "$D/gt.glb" --env "$D/env_train.exr" --cameras "$C/sparse/0" --light-level 2 --shadows off \
    --supersample 1 --threads 2 --quiet --out "$work/r" > /dev/null 2> "$work/r.err" || fail "render: $(cat "$work/r.err")"
  for i in 0 7; do [ -s "$work/r/r_00$i.jpg.exr" ] || fail "render wrote no r_00$i.jpg.exr"; done
  "$ltcir" eval --pred "$work/r" --ref "$C/sparse/0" > "$work/e.txt" 2> "$work/e.err" || fail "eval: $(cat "$work/e.err")"
  [ "$(awk '$1 == "mean" { print NF }' "$work/e.txt")" = 18 ] || fail "eval's mean line: $(tail -1 "$work/e.txt")"
  # the Stanford-ORB PSNR-L and SSIM of Cycles' own scene under its LTC render: well above chance (measured 35.5 dB)
  awk '$1 == "mean" { exit !($13 > 30 && $14 > 0.9 && $14 <= 1) }' "$work/e.txt" || fail "ORB metrics: $(tail -1 "$work/e.txt")"
  "$ltcir" eval --pred "$work/r" --ref "$C/sparse/0" --json > "$work/e.json" || fail "eval --json"
  [ "$(grep -c '"psnr_h_aligned"' "$work/e.json")" = 9 ] || fail "eval --json lacks the ORB block"
  ;;
memory)
  inv --data "$D/transforms_test.json" --out "$work/m" --memory 80M > "$work/m.txt" 2> "$work/m.err" \
    || fail "--memory 80M: $(cat "$work/m.err")"
  grep -q "^sample: [0-9]* of [0-9]* object points" "$work/m.txt" || fail "no sample: $(grep '^sample' "$work/m.txt")"
  a=$(awk '$1 == "arena_bytes" { print $2 }' "$work/m.txt"); p=$(awk '$1 == "arena_peak" { print $2 }' "$work/m.txt")
  b=$(sed -n 's/^memory: .*the inversion.s bound \([0-9]*\)$/\1/p' "$work/m.txt")
  [ -n "$a" ] && [ "$a" = "$p" ] || fail "arena bytes $a, peak $p"
  [ -n "$b" ] && [ "$a" -le "$b" ] || fail "arena $a bytes for a bound of $b"
  grep -Eq '"sampled":[[:space:]]*true' "$work/m/report.json" || fail "report.json: not sampled"
  inv --data "$D/transforms_test.json" --out "$work/m2" --memory 40M > /dev/null 2> "$work/m2.err" && fail "--memory 40M ran"
  grep -q "alone take" "$work/m2.err" || fail "--memory 40M: $(cat "$work/m2.err")"
  [ -z "$(ls "$work/m2" 2> /dev/null)" ] || fail "a refused bound wrote into $work/m2: $(ls "$work/m2")"
  inv --data "$D/transforms_test.json" --out "$work/m3" --memory 1G --dry-run > "$work/m3.txt" 2>&1 || fail "dry run"
  grep -q "^sample: none" "$work/m3.txt" || fail "--memory 1G sampled: $(grep '^sample' "$work/m3.txt")"
  [ ! -e "$work/m3" ] || fail "the dry run wrote $work/m3"
  inv --data "$D/transforms_test.json" --out "$work/m4" --memory 12Q > /dev/null 2>&1; [ $? = 2 ] || fail "--memory 12Q: not a usage error"
  ;;
ldr)
  "$make_ldr" "$D/transforms_test.json" "$work/ldr" --stops 1 > /dev/null 2> "$work/mk.err" || fail "make_ldr_data: $(cat "$work/mk.err")"
  [ -s "$work/ldr/images/r_007.jpg" ] && [ -s "$work/ldr/exposures.json" ] || fail "make_ldr_data wrote no photographs"
  inv --data "$work/ldr/transforms.json" --out "$work/l" > "$work/l.txt" 2> "$work/l.err" || fail "invert: $(cat "$work/l.err")"
  grep -q "^exposure: 8 views' exposures are unknowns of the light step (one gain each)" "$work/l.txt" \
    || fail "exposures not unknowns: $(cat "$work/l.txt")"
  grep -Eq '"exposures_solved":[[:space:]]*8' "$work/l/report.json" || fail "report.json: exposures not solved"
  awk '/^plan: / { for (i = 1; i < NF; i++) if ($(i + 1) == "saturated,") s = $i } END { exit !(s > 0) }' "$work/l.txt" \
    || fail "no saturated pixel counted: $(grep '^plan' "$work/l.txt")"
  # one gain a view: R = G = B in every view's triple
  grep -E '"exposures":[[:space:]]' "$work/l/report.json" | grep -o '\[[0-9.e+-]*, [0-9.e+-]*, [0-9.e+-]*\]' | tr -d '[]' |
    awk -F', ' '{ n++; if ($1 != $2 || $2 != $3 || !($1 > 0)) bad++ } END { exit !(n == 8 && !bad) }' \
    || fail "gains: $(grep '"exposures"' "$work/l/report.json")"
  inv --data "$work/ldr/transforms.json" --out "$work/g" --exposure given > "$work/g.txt" 2>&1 || fail "--exposure given"
  ! grep -q "^exposure: " "$work/g.txt" || fail "--exposure given solved exposures"
  grep -Eq '"exposures_solved":[[:space:]]*0' "$work/g/report.json" || fail "--exposure given: report.json"
  ;;
*) fail "unknown case $case_name" ;;
esac
echo "ok $case_name"
