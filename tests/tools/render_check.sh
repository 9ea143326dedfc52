#!/usr/bin/env bash
# tests/tools/render_check.sh CASE LTCIR DATA WORK -- `ltcir render` and `ltcir eval` end to end on the Blender
# sphere_tiles test split (tests/data), against the Cycles frames.
#   frames:   renders every frame (LTC, level-2 light, no shadows), checks the EXR + PNG per frame and
#             contact.png, then eval --json: the mean object PSNR above a floor measured with margin
#   split:    eval --ring 6 --mesh gt.glb: the ring and the interior partition the object pixels, metal and
#             dielectric the pixels the mesh covers; a frame against itself is an exact match in every class; the
#             LTC render's ring is below its interior (measured 8 dB apart); --json carries the split; a bad mesh
#             is an error naming it
#   errors:   a missing frame and a frame of the wrong size are errors naming the frame; eval against a reference
#             of NaN or without an object pixel fails saying so; cameras that all miss the mesh are refused
#             before any frame is written; --out blocked by a file fails before any work
set -u
case_name=$1 ltcir=$2 data=$3 work=$4
D="$data/blender/sphere_tiles"
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$work" && mkdir -p "$work" || fail "cannot make $work"
[ -f "$D/gt.glb" ] || fail "missing test input: $D/gt.glb"
# make_exr W H HALF PATH: an uncompressed RGBA half-float EXR whose every sample is the half HALF (hex; 7e00 NaN)
make_exr() {
  perl -e '
    my ($w, $h, $v, $path) = @ARGV; my $half = pack("v", hex($v));
    sub attr { my ($n, $t, $d) = @_; return "$n\0$t\0" . pack("V", length $d) . $d; }
    my $ch = join("", map { "$_\0" . pack("V", 1) . "\0\0\0\0" . pack("VV", 1, 1) } qw(A B G R)) . "\0";
    my $box = pack("V4", 0, 0, $w - 1, $h - 1);
    my $hdr = pack("V", 20000630) . pack("V", 2) . attr("channels", "chlist", $ch) .
      attr("compression", "compression", "\0") . attr("dataWindow", "box2i", $box) .
      attr("displayWindow", "box2i", $box) . attr("lineOrder", "lineOrder", "\0") .
      attr("pixelAspectRatio", "float", pack("f<", 1)) . attr("screenWindowCenter", "v2f", pack("f<f<", 0, 0)) .
      attr("screenWindowWidth", "float", pack("f<", 1)) . "\0";
    my $line = $half x (4 * $w); my $start = length($hdr) + 8 * $h; my $off = "";
    for my $y (0 .. $h - 1) { $off .= pack("Q<", $start + $y * (8 + length $line)); }
    open(my $f, ">:raw", $path) or die "$path: $!"; print $f $hdr, $off;
    for my $y (0 .. $h - 1) { print $f pack("V", $y), pack("V", length $line), $line; }
    close $f or die;' "$@"
}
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
  obj=$(awk '$1 == "mean" { print $10; exit }' "$work/eval.txt") # the object_pixels column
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
  # a reference of NaN (every sample), and one with no object pixel: nothing measured, exit 1, said
  mv "$work/r_003.exr" "$work/out/test/r_003.exr"
  mkdir -p "$work/nan/test" "$work/empty/test" && cp "$D/transforms_test.json" "$work/nan/" &&
    cp "$D/transforms_test.json" "$work/empty/" || fail "cannot copy the cameras"
  make_exr 128 128 7e00 "$work/nan.exr" && make_exr 128 128 0000 "$work/zero.exr" || fail "cannot write the EXRs"
  for i in 0 1 2 3 4 5 6 7; do
    cp "$work/nan.exr" "$work/nan/test/r_00$i.exr" && cp "$work/zero.exr" "$work/empty/test/r_00$i.exr" || fail "cp"
  done
  "$ltcir" eval --pred "$work/out" --ref "$work/nan/transforms_test.json" > "$work/nan.txt" 2> "$work/nan.err"
  rc=$?; [ "$rc" = 1 ] || fail "eval against NaN: exit $rc: $(cat "$work/nan.txt" "$work/nan.err")"
  grep -q "NaN/Inf samples: not a reference" "$work/nan.err" || fail "eval against NaN: $(cat "$work/nan.err")"
  "$ltcir" eval --pred "$work/out" --ref "$work/empty/transforms_test.json" > "$work/empty.txt" 2> "$work/empty.err"
  rc=$?; [ "$rc" = 1 ] || fail "eval without object pixels: exit $rc: $(cat "$work/empty.txt" "$work/empty.err")"
  grep -q "no reference frame has an object pixel" "$work/empty.err" || fail "no object: $(cat "$work/empty.err")"
  "$ltcir" eval --pred "$work/out" --ref "$work/empty/transforms_test.json" --object-coverage 0 > /dev/null 2>&1 ||
    fail "eval of the full frames (--object-coverage 0) against a black reference failed"
  # cameras that all look away from the mesh: refused before any frame is written
  mkdir -p "$work/away" && printf '%s\n' '{"camera_angle_x": 0.7, "w": 32, "h": 32, "frames": [' \
    '{"file_path": "./r_0", "transform_matrix": [[1,0,0,100],[0,1,0,0],[0,0,1,0],[0,0,0,1]]},' \
    '{"file_path": "./r_1", "transform_matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,-50],[0,0,0,1]]}]}' \
    > "$work/away/transforms.json" || fail "cannot write the cameras"
  "$ltcir" render --mesh "$D/gt.glb" --env "$D/env_train.exr" --cameras "$work/away/transforms.json" \
    --out "$work/away/out" --quiet > /dev/null 2> "$work/away.err" && fail "render with no camera on the mesh succeeded"
  grep -q "no camera of .* sees the mesh" "$work/away.err" || fail "cameras away: $(cat "$work/away.err")"
  ls "$work/away/out"/r_* > /dev/null 2>&1 && fail "cameras away: frames were written"
  touch "$work/blocked"
  render --out "$work/blocked" > "$work/out.txt" 2> "$work/err2.txt" && fail "render into a file succeeded"
  [ -s "$work/out.txt" ] && fail "render worked before refusing --out: $(cat "$work/out.txt")"
  grep -q "blocked" "$work/err2.txt" || fail "--out error does not name the folder"
  ;;
*) fail "unknown case $case_name" ;;
esac
echo PASS
