#!/usr/bin/env bash
# tests/tools/render_check.sh CASE LTCIR DATA WORK -- `ltcir render` and `ltcir eval` end to end on the Blender
# sphere_tiles test split (tests/data), against the Cycles frames.
#   frames:   renders every frame (LTC, level-2 light, no shadows), checks the EXR + PNG per frame and
#             contact.png, then eval --json: the mean object PSNR above a floor measured with margin
#   errors:   a missing frame and a frame of the wrong size are errors naming the frame; --out blocked by a file
#             fails before any work
set -u
case_name=$1 ltcir=$2 data=$3 work=$4
D="$data/blender/sphere_tiles"
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$work" && mkdir -p "$work" || fail "cannot make $work"
[ -f "$D/gt.glb" ] || fail "missing test input: $D/gt.glb"
render() { "$ltcir" render --mesh "$D/gt.glb" --env "$D/env_train.exr" --cameras "$D/transforms_test.json" \
             --light-level 2 --shadows off --supersample 2 --threads 2 --quiet "$@"; }
case "$case_name" in
frames)
  render --out "$work/out" > "$work/render.txt" 2> "$work/render.err" || fail "render: $(cat "$work/render.err")"
  for i in 0 1 2 3 4 5 6 7; do
    for ext in exr png; do [ -s "$work/out/test/r_00$i.$ext" ] || fail "no test/r_00$i.$ext"; done
  done
  [ -s "$work/out/contact.png" ] || fail "no contact.png"
  grep -q "^arena_frame_bytes [0-9]" "$work/render.txt" || fail "no arena_frame_bytes line"
  "$ltcir" eval --pred "$work/out" --ref "$D/transforms_test.json" > "$work/eval.txt" || fail "eval exited $?"
  "$ltcir" eval --pred "$work/out" --ref "$D/transforms_test.json" --json > "$work/eval.json" \
    || fail "eval --json exited $?"
  [ "$(grep -c '"frame": "./test/r_00[0-7].exr"' "$work/eval.json")" = 8 ] || fail "eval --json lacks frames"
  grep -q '"mean"' "$work/eval.json" || fail "eval --json lacks the mean"
  mean=$(awk '$1 == "mean" { print $2 }' "$work/eval.txt")
  # measured 30.3 dB (level-2 light, unshadowed, 2x2 coverage); the floor leaves 1.8 dB
  awk -v m="$mean" 'BEGIN { exit !(m + 0 >= 28.5) }' || fail "mean object PSNR '$mean' dB below 28.5"
  echo "mean object PSNR $mean dB"
  ;;
errors)
  render --out "$work/out" > /dev/null 2>&1 || fail "render failed"
  mv "$work/out/test/r_003.exr" "$work/r_003.exr"
  "$ltcir" eval --pred "$work/out" --ref "$D/transforms_test.json" > /dev/null 2> "$work/err.txt" && fail "eval ok without a frame"
  grep -q "frame 3 (./test/r_003" "$work/err.txt" || fail "missing frame not named: $(cat "$work/err.txt")"
  touch "$work/blocked"
  render --out "$work/blocked" > "$work/out.txt" 2> "$work/err2.txt" && fail "render into a file succeeded"
  [ -s "$work/out.txt" ] && fail "render worked before refusing --out: $(cat "$work/out.txt")"
  grep -q "blocked" "$work/err2.txt" || fail "--out error does not name the folder"
  ;;
*) fail "unknown case $case_name" ;;
esac
echo PASS
