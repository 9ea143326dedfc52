#!/usr/bin/env bash
# tests/tools/invert_check.sh CASE LTCIR DATA WORK -- `ltcir invert` and `ltcir relight` end to end on the Blender
# sphere_tiles frames in tests/data (its 8 test views stand in for training photographs; small settings).
#   run:     every output is written (result.glb readable by the glTF plugin, env.exr, textures, report.json,
#            contact.png, checkpoint.bin), the arena is exact, --truth reports, relight renders every frame
#   vertex:  --material vertex (what a mesh without uvs gets): result.glb carries per-vertex COLOR_0 / _ROUGHNESS /
#            _METALLIC and no textures, the two stages hand the material over, relight renders it
#   resume:  --stop-after then --resume gives the uninterrupted run's result.glb and env.exr byte for byte; a resume
#            after a training photograph was replaced, and from a FIFO named checkpoint.bin, are refused
#   errors:  a dry run writes nothing; textures on a mesh without uvs, a missing frame, a frame of another size, a corrupt
#            checkpoint and bad options fail with a message naming the problem
set -u
case_name=$1 ltcir=$2 data=$3 work=$4
D="$data/blender/sphere_tiles"
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$work" && mkdir -p "$work" || fail "cannot make $work"
[ -f "$D/mesh.glb" ] || fail "missing test input: $D/mesh.glb"
inv() { "$ltcir" invert --mesh "$D/mesh.glb" --data "$D/transforms_test.json" --light-level 1 --light-budget 0 \
          --tex-res 16 --outer 2 --steps 8 --light-rows 256 --shadows off --threads 2 --quiet "$@"; }
case "$case_name" in
run)
  inv --out "$work/out" --truth "$D/gt.glb" > "$work/inv.txt" 2> "$work/inv.err" || fail "invert: $(cat "$work/inv.err")"
  for f in result.glb env.exr env.png base_color.png metallic_roughness.png report.json contact.png checkpoint.bin; do
    [ -s "$work/out/$f" ] || fail "no $f"
  done
  grep -q "^arena_peak [0-9]" "$work/inv.txt" || fail "no arena_peak line"
  a=$(awk '$1 == "arena_bytes" { print $2 }' "$work/inv.txt"); p=$(awk '$1 == "arena_peak" { print $2 }' "$work/inv.txt")
  [ -n "$a" ] && [ "$a" = "$p" ] || fail "arena bytes $a, peak $p"
  grep -q "^material vs .* base colour within 0.03" "$work/inv.txt" || fail "no material comparison"
  for k in '"settings"' '"plan"' '"memory"' '"timings"' '"material_error"' '"curve"' '"stage": 1, "step": 8'; do
    grep -q "$k" "$work/out/report.json" || fail "report.json lacks $k"
  done
  "$ltcir" info "$work/out/result.glb" > "$work/info.txt" || fail "result.glb does not load"
  grep -q "^textures 2" "$work/info.txt" && grep -q "^has_uv 1" "$work/info.txt" || fail "result.glb: $(cat "$work/info.txt")"
  "$ltcir" relight "$work/out" --env "$D/env_relight.exr" --cameras "$D/transforms_relight.json" --out "$work/relit" \
    --light-level 2 --shadows off --supersample 1 --quiet > /dev/null 2> "$work/relight.err" || fail "relight: $(cat "$work/relight.err")"
  for i in 0 7; do [ -s "$work/relit/relight/r_00$i.exr" ] || fail "no relight/r_00$i.exr"; done
  ;;
vertex)
  inv --out "$work/out" --material vertex --light-budget 40 --truth "$D/gt.glb" > "$work/inv.txt" 2> "$work/inv.err" \
    || fail "invert: $(cat "$work/inv.err")"
  for f in result.glb env.exr env.png report.json contact.png checkpoint.bin; do [ -s "$work/out/$f" ] || fail "no $f"; done
  [ ! -e "$work/out/base_color.png" ] || fail "textures written in the vertex domain"
  grep -q "^unknowns: .*material per mesh vertex" "$work/inv.txt" || fail "no vertex unknowns: $(cat "$work/inv.txt")"
  grep -q "^stage 2: " "$work/inv.txt" || fail "no second stage"
  grep -q "^material vs .* seen vertices: base colour within 0.03" "$work/inv.txt" || fail "no material comparison"
  grep -q '"material": "vertex"' "$work/out/report.json" || fail "report.json lacks the domain"
  a=$(awk '$1 == "arena_bytes" { print $2 }' "$work/inv.txt" | tail -1); p=$(awk '$1 == "arena_peak" { print $2 }' "$work/inv.txt")
  [ -n "$a" ] && [ "$a" = "$p" ] || fail "arena bytes $a, peak $p"
  "$ltcir" info "$work/out/result.glb" > "$work/info.txt" || fail "result.glb does not load"
  grep -q "^textures 0" "$work/info.txt" && grep -q "^has_colors 1" "$work/info.txt" &&
    grep -q "^has_roughness_metallic 1" "$work/info.txt" || fail "result.glb: $(cat "$work/info.txt")"
  # the per-vertex object under its recovered light, from the photographs' cameras, scores what the solver fitted
  "$ltcir" relight "$work/out" --env "$work/out/env.exr" --cameras "$D/transforms_test.json" --out "$work/relit" \
    --light-level 3 --shadows off --supersample 1 --quiet > /dev/null 2> "$work/relight.err" || fail "relight: $(cat "$work/relight.err")"
  "$ltcir" eval --pred "$work/relit" --ref "$D/transforms_test.json" > "$work/eval.txt" || fail "eval failed"
  psnr=$(tail -1 "$work/eval.txt" | awk '{print $2}'); fit=$(awk '$1 == "final_psnr" { print $2 }' "$work/inv.txt")
  awk -v p="$psnr" -v f="$fit" 'BEGIN { exit !(p > f - 1) }' || fail "rendered at $psnr dB, the solver fitted $fit dB"
  ;;
resume)
  inv --out "$work/a" > /dev/null 2>&1 || fail "the uninterrupted run failed"
  inv --out "$work/b" --stop-after 3 --checkpoint-every 2 > "$work/b1.txt" 2>&1 || fail "--stop-after: $(cat "$work/b1.txt")"
  grep -q "stopped after step 3" "$work/b1.txt" || fail "--stop-after did not stop: $(cat "$work/b1.txt")"
  [ -s "$work/b/checkpoint.bin" ] && [ ! -e "$work/b/result.glb" ] || fail "stopped run: checkpoint or outputs wrong"
  inv --out "$work/b" --resume > "$work/b2.txt" 2>&1 || fail "--resume: $(cat "$work/b2.txt")"
  grep -q "resumed at step 3" "$work/b2.txt" || fail "did not resume: $(cat "$work/b2.txt")"
  for f in result.glb env.exr; do cmp -s "$work/a/$f" "$work/b/$f" || fail "resumed $f differs from the uninterrupted run's"; done
  # a training photograph replaced since the checkpoint (same size, same counts): refused by the pixels' digest
  mkdir -p "$work/ds" && cp "$D/transforms_test.json" "$work/ds/" && cp -r "$D/test" "$work/ds/" || fail "cannot copy"
  invd() { "$ltcir" invert --mesh "$D/mesh.glb" --data "$work/ds/transforms_test.json" --light-level 1 --light-budget 0 \
             --tex-res 16 --outer 2 --steps 8 --light-rows 256 --shadows off --threads 2 --quiet "$@"; }
  invd --out "$work/d" --stop-after 3 > /dev/null 2> "$work/d1.err" || fail "--stop-after: $(cat "$work/d1.err")"
  cp "$D/test/r_004.exr" "$work/ds/test/r_003.exr"
  invd --out "$work/d" --resume > "$work/d2.txt" 2> "$work/d2.err" && fail "resumed on another photograph"
  grep -q "other photographs" "$work/d2.err" || fail "replaced photograph: $(cat "$work/d2.err")"
  # a FIFO named checkpoint.bin: refused at once, not waited on
  rm -f "$work/d/checkpoint.bin" && mkfifo "$work/d/checkpoint.bin" || fail "mkfifo"
  timeout 60 "$ltcir" invert --mesh "$D/mesh.glb" --data "$D/transforms_test.json" --light-level 1 --light-budget 0 \
    --tex-res 16 --outer 2 --steps 8 --shadows off --quiet --out "$work/d" --resume > /dev/null 2> "$work/fifo.err"
  rc=$?; [ "$rc" = 1 ] || fail "--resume from a FIFO: exit $rc (124: it blocked): $(cat "$work/fifo.err")"
  grep -q "not a regular file" "$work/fifo.err" || fail "FIFO: $(cat "$work/fifo.err")"
  ;;
errors)
  inv --out "$work/dry" --dry-run > "$work/dry.txt" 2>&1 || fail "dry run failed: $(cat "$work/dry.txt")"
  grep -q "^arena_bytes [0-9]" "$work/dry.txt" || fail "dry run printed no arena bytes"
  [ ! -e "$work/dry" ] || fail "the dry run wrote $work/dry"
  # textures asked of a mesh without uvs (Khronos' Box has normals only); an unknown domain
  nouv="$data/gltf/Box/glTF-Binary/Box.glb"
  [ -f "$nouv" ] || fail "missing test input: $nouv"
  "$ltcir" invert --mesh "$nouv" --material texture --data "$D/transforms_test.json" --out "$work/nouv" --quiet \
    > /dev/null 2> "$work/nouv.err" && fail "textures on a mesh without uvs were accepted"
  grep -q "texture coordinates" "$work/nouv.err" || fail "no uvs: $(cat "$work/nouv.err")"
  "$ltcir" invert --mesh "$D/mesh.glb" --material uv --data "$D/transforms_test.json" --out "$work/o0" --quiet \
    > /dev/null 2> "$work/dom.err" && fail "--material uv was accepted"
  grep -q "expected auto, texture or vertex" "$work/dom.err" || fail "--material uv: $(cat "$work/dom.err")"
  # a missing frame
  mkdir -p "$work/ds/test" && cp "$D/transforms_test.json" "$work/ds/" && cp "$D"/test/r_00[0-6].exr "$work/ds/test/"
  "$ltcir" invert --mesh "$D/mesh.glb" --data "$work/ds/transforms_test.json" --out "$work/o1" --quiet > /dev/null \
    2> "$work/miss.err" && fail "a missing frame was accepted"
  grep -q "r_007" "$work/miss.err" || fail "missing frame not named: $(cat "$work/miss.err")"
  # a corrupt checkpoint
  inv --out "$work/c" --stop-after 2 > /dev/null 2>&1 || fail "--stop-after failed"
  printf 'garbage' | dd of="$work/c/checkpoint.bin" bs=1 seek=100 conv=notrunc status=none
  inv --out "$work/c" --resume > /dev/null 2> "$work/corrupt.err" && fail "a corrupt checkpoint was accepted"
  grep -q "checksum" "$work/corrupt.err" || fail "corrupt checkpoint: $(cat "$work/corrupt.err")"
  # options
  inv --out "$work/o2" --optimizer sgd > /dev/null 2> "$work/opt.err"; [ $? = 2 ] || fail "--optimizer sgd: not a usage error"
  inv --out "$work/o3" --light-budget 5 > /dev/null 2> "$work/opt2.err"; [ $? = 2 ] || fail "--light-budget 5: not a usage error"
  "$ltcir" relight "$work/nothing" --env "$D/env_relight.exr" --cameras "$D/transforms_relight.json" --out "$work/o4" \
    > /dev/null 2> "$work/rel.err" && fail "relight of a folder without result.glb succeeded"
  grep -q "no result.glb" "$work/rel.err" || fail "relight: $(cat "$work/rel.err")"
  ;;
*) fail "unknown case $case_name" ;;
esac
echo "ok $case_name"
