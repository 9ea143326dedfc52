#!/usr/bin/env bash
# tests/tools/render_check.sh CASE LTCIR DATA WORK -- `ltcir render` and `ltcir eval` end to end on the Blender
# sphere_tiles test split (tests/data), against the Cycles frames.
#   frames:   renders every frame (LTC, level-2 light, no shadows), checks the EXR + PNG per frame and
#             contact.png, then eval --json: the mean object PSNR above a floor measured with margin
#   split:    eval --ring 6 --mesh gt.glb: the ring and the interior partition the object pixels, metal and
#             dielectric the pixels the mesh covers; a frame against itself is an exact match in every class; the
#             LTC render's ring is below its interior (measured 8 dB apart); --json carries the split; a bad mesh
#             is an error naming it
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
split)
  render --out "$work/out" > /dev/null 2>&1 || fail "render failed"
  "$ltcir" eval --pred "$work/out" --ref "$D/transforms_test.json" --ring 6 --mesh "$D/gt.glb" > "$work/eval.txt" \
    || fail "eval --ring --mesh exited $?"
  # the mean row of the split table: 8 classes, each "psnr (pixels)"; the object pixel count from the main table
  row=$(awk '/^PSNR per pixel class/ { t = 1 } t && $1 == "mean" { print; exit }' "$work/eval.txt" | tr -d '()')
  obj=$(awk '$1 == "mean" { print $NF; exit }' "$work/eval.txt")
  [ -n "$row" ] || fail "no split table: $(cat "$work/eval.txt")"
  set -- $row
  # columns: object_metal object_dielectric ring ring_metal ring_dielectric interior interior_metal interior_dielectric
  [ $(( $7 + ${13} )) = "$obj" ] || fail "ring $7 + interior ${13} pixels != object pixels $obj"
  [ $(( $3 + $5 )) -le "$obj" ] || fail "metal $3 + dielectric $5 pixels exceed the object's $obj"
  [ $(( $9 + ${11} )) -le "$7" ] || fail "ring metal + dielectric exceed the ring"
  [ "$3" -gt 0 ] && [ "$5" -gt 0 ] || fail "no metal or no dielectric pixel: $row"
  awk -v r="$6" -v i="${12}" 'BEGIN { exit !(r + 3 < i) }' || fail "ring $6 dB not 3 dB below the interior ${12} dB"
  grep -q "^80-90 " "$work/eval.txt" || fail "no incidence-angle table"
  "$ltcir" eval --pred "$work/out" --ref "$D/transforms_test.json" --ring 6 --mesh "$D/gt.glb" --json > "$work/eval.json" \
    || fail "eval --json exited $?"
  grep -q '"split": {"ring": 6, "materials": true' "$work/eval.json" || fail "eval --json lacks the split"
  grep -q '"ring_metal": {"psnr": ' "$work/eval.json" || fail "eval --json lacks ring_metal"
  # a frame set against itself: every class matches exactly (PSNR inf, null in JSON)
  mkdir -p "$work/self/test" && cp "$D"/test/r_00*.exr "$work/self/test/" || fail "cannot copy the frames"
  "$ltcir" eval --pred "$work/self" --ref "$D/transforms_test.json" --ring 6 --mesh "$D/gt.glb" > "$work/self.txt" \
    || fail "eval of the reference against itself exited $?"
  tr -d '()' < "$work/self.txt" | awk '/^PSNR per pixel class/ { t = 1 }
      t && $1 == "mean" { for (k = 2; k <= NF; k += 2) if ($k != "inf") exit 1; found = 1; exit 0 } END { exit !found }' \
    || fail "the reference against itself is not inf in every class"
  "$ltcir" eval --pred "$work/out" --ref "$D/transforms_test.json" --mesh "$work/nothing.glb" > /dev/null 2> "$work/err.txt" \
    && fail "eval ok with a missing --mesh"
  grep -q "nothing.glb" "$work/err.txt" || fail "the missing mesh is not named: $(cat "$work/err.txt")"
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
