#!/usr/bin/env bash
# tests/tools/outputs_check.sh CASE LTCIR DATA WORK -- what ltcir writes and what it refuses (tools/common/tool_outputs.h,
# docs/conventions.md "What ltcir writes and what it refuses"), on copies of tests/data's sphere_tiles in WORK.
#   dataset:  render and relight with --out the dataset's own folder: refused (the folder holds files ltcir did not
#             write), and with --force refused naming the frame (a photograph is an input); the photographs unchanged
#   escape:   a file_path of ../../escaped/r_x, one with a control character, a symbolic link in --out that leads out:
#             refused naming the frame, nothing written outside, the control character escaped on the terminal
#   lone:     eval --sheet onto --ref, light-fit --out onto --env and onto a hard link and a symbolic link of it:
#             refused with or without --force; a lone file ltcir did not write needs --force, its own is replaced;
#             a sheet's size (every view enlarged to 256 pixels, the scale's strip below)
#   invert:   invert --mesh D/result.glb --out D refused (result.glb unchanged); invert and render into a folder with
#             a user's env.exr / report.json / notes: refused, allowed with --force; re-running into its own folder works
#   kill:     SIGTERM stops invert at a step with its checkpoint (exit 130, no temporary file); after a SIGKILL the next
#             run removes the dead process's temporary files and no others, and resumes
#   demo:     ltcir demo writes into ltcir-demo/ (created, named at the end), nothing beside it; its sheets' sizes
set -u
case_name=$1 ltcir=$2 data=$3 work=$4
S="$data/blender/sphere_tiles"
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$work" && mkdir -p "$work" || fail "cannot make $work"
[ -f "$S/gt.glb" ] || fail "missing test input: $S/gt.glb"
# a copy of the dataset's test split: D/transforms_test.json, D/test/r_00[0-7].exr
dataset() { mkdir -p "$1" && cp "$S/transforms_test.json" "$1/" && cp -r "$S/test" "$1/" || fail "cannot copy the dataset"; }
render() { "$ltcir" render --mesh "$S/gt.glb" --env "$S/env_train.exr" --light-level 1 --shadows off --supersample 1 \
             --threads 2 --quiet "$@"; }
relight() { "$ltcir" relight "$@" --env "$S/env_relight.exr" --light-level 1 --shadows off --supersample 1 --threads 2 --quiet; }
inv() { "$ltcir" invert --data "$S/transforms_test.json" --light-level 1 --light-budget 0 --tex-res 8 --outer 1 --steps 2 \
          --light-rows 128 --shadows off --threads 2 --quiet "$@"; }
# expect_refused WHAT FILE REGEX: the last command failed (exit 1), wrote nothing on stdout, and said REGEX on stderr
expect_refused() {
  [ "$rc" = 1 ] || fail "$1: exit status $rc, expected 1 (stderr: $(cat "$work/err"))"
  [ ! -s "$work/out" ] || fail "$1: worked before refusing: $(head -3 "$work/out")"
  grep -qE -- "$2" "$work/err" || fail "$1: stderr does not say '$2': $(cat "$work/err")"
}
run() { "$@" > "$work/out" 2> "$work/err"; rc=$?; }
sums() { (cd "$1" && find . -type f ! -name '.ltcir-manifest' -exec md5sum {} + | sort -k 2); }
# lone_rule WHAT CMD NEW USER COPY: `CMD FILE [--force]` writes the lone output FILE: NEW is written and then replaced
# (ltcir's own file), COPY (a copy of USER, a file ltcir did not write) is refused and kept, then replaced with --force
lone_rule() {
  local what=$1 cmd=$2 new=$3 user=$4 copy=$5
  run $cmd "$new"; [ "$rc" = 0 ] || fail "$what a new file: $(cat "$work/err")"
  run $cmd "$new"; [ "$rc" = 0 ] || fail "$what over its own file: $(cat "$work/err")"
  cp "$user" "$copy"
  run $cmd "$copy"
  [ "$rc" = 1 ] && grep -q "$(basename "$copy"): exists and is not a file ltcir wrote.*--force" "$work/err" ||
    fail "$what over a user's file: $rc $(cat "$work/err")"
  cmp -s "$copy" "$user" || fail "$what changed the user's file"
  run $cmd "$copy" --force; [ "$rc" = 0 ] || fail "$what --force over a user's file: $(cat "$work/err")"
}
png_size() { "$ltcir" info "$1" | awk '$1 == "width" { w = $2 } $1 == "height" { h = $2 } END { print w "x" h }'; }

case "$case_name" in
dataset)
  dataset "$work/D"
  before=$(sums "$work/D")
  run render --cameras "$work/D/transforms_test.json" --out "$work/D"
  expect_refused "render --out <the dataset's folder>" "D: holds files ltcir did not write .*--force"
  run render --cameras "$work/D/transforms_test.json" --out "$work/D" --force
  expect_refused "render --out <the dataset's folder> --force" "frame 0 \(\./test/r_000\.exr\): .*r_000\.exr: is an input"
  mkdir -p "$work/R" && cp "$S/gt.glb" "$work/R/result.glb"
  run relight "$work/R" --cameras "$work/D/transforms_test.json" --out "$work/D"
  expect_refused "relight --out <the dataset's folder>" "D: holds files ltcir did not write"
  run relight "$work/R" --cameras "$work/D/transforms_test.json" --out "$work/D" --force
  expect_refused "relight --out <the dataset's folder> --force" "frame 0 .*: is an input"
  [ "$(sums "$work/D")" = "$before" ] || fail "the dataset's files changed"
  [ ! -e "$work/D/.ltcir-manifest" ] && [ ! -e "$work/D/contact.png" ] || fail "wrote into the dataset's folder"
  ;;
escape)
  mkdir -p "$work/ds"
  sed 's|"file_path": "./test/r_000.exr"|"file_path": "../../escaped/r_x"|' "$S/transforms_test.json" > "$work/ds/t.json"
  grep -q escaped "$work/ds/t.json" || fail "no escaping path in the test's JSON"
  run render --cameras "$work/ds/t.json" --out "$work/o/a"
  expect_refused "render of ../../escaped/r_x" "frame 0 \(\.\./\.\./escaped/r_x\): output name .* leaves the output folder"
  mkdir -p "$work/R" && cp "$S/gt.glb" "$work/R/result.glb"
  run relight "$work/R" --cameras "$work/ds/t.json" --out "$work/o/a"
  expect_refused "relight of ../../escaped/r_x" "frame 0 \(\.\./\.\./escaped/r_x\): output name .* leaves"
  [ -z "$(find "$work" -name 'r_x*')" ] || fail "wrote $(find "$work" -name 'r_x*')"
  # a control character (ESC) in a file_path: refused, and shown escaped
  sed 's|"file_path": "./test/r_001.exr"|"file_path": "./test/r_\\u001b[31mred"|' "$S/transforms_test.json" > "$work/ds/c.json"
  run render --cameras "$work/ds/c.json" --out "$work/o/c"
  expect_refused "render of a file_path with ESC" 'frame 1 \(\./test/r_\\x1b\[31mred\): output name .* control characters'
  if LC_ALL=C grep -q $'\x1b' "$work/err"; then fail "a raw ESC reached the terminal"; fi
  # a symbolic link inside --out that leads out of it (the user's, so --force), and one that stays inside
  mkdir -p "$work/o/s" "$work/elsewhere" "$work/o/s/real" && ln -s "$work/elsewhere" "$work/o/s/test"
  run render --cameras "$S/transforms_test.json" --out "$work/o/s" --force
  expect_refused "render through a link out of --out" "s/test: a symbolic link that leads out of the output folder"
  [ -z "$(ls -A "$work/elsewhere")" ] || fail "wrote through the link: $(ls "$work/elsewhere")"
  rm "$work/o/s/test" && ln -s real "$work/o/s/test"
  run render --cameras "$S/transforms_test.json" --out "$work/o/s" --force
  [ "$rc" = 0 ] && [ -s "$work/o/s/real/r_000.exr" ] || fail "a link inside --out was refused: $(cat "$work/err")"
  ;;
lone)
  dataset "$work/D"
  render --cameras "$work/D/transforms_test.json" --out "$work/P" > /dev/null 2>&1 || fail "render failed"
  cp "$work/D/transforms_test.json" "$work/ref.json"
  ev() { "$ltcir" eval --pred "$work/P" --ref "$work/D/transforms_test.json" "$@"; }
  run ev --sheet "$work/D/transforms_test.json"
  [ "$rc" = 1 ] && grep -q "transforms_test.json: is an input of this command" "$work/err" || fail "eval --sheet onto --ref: $rc $(cat "$work/err")"
  run ev --sheet "$work/D/transforms_test.json" --force
  [ "$rc" = 1 ] && grep -q "is an input" "$work/err" || fail "eval --sheet onto --ref --force: $rc $(cat "$work/err")"
  run ev --sheet "$work/P/test/r_003.exr" --force
  [ "$rc" = 1 ] && grep -q "is an input" "$work/err" || fail "eval --sheet onto a prediction: $rc $(cat "$work/err")"
  cmp -s "$work/D/transforms_test.json" "$work/ref.json" || fail "the reference JSON changed"
  sheet_to() { ev --sheet "$@"; }
  lone_rule "eval --sheet" sheet_to "$work/sheet.png" "$S/gt_basecolor.png" "$work/user.png"
  # 8 frames of 128 x 128 in rows of 3 (reference | prediction | error), each enlarged 2 x, and the scale below
  [ "$(png_size "$work/sheet.png")" = "768x2088" ] || fail "sheet size $(png_size "$work/sheet.png"), expected 768x2088"
  # into an ltcir folder: the folder's manifest takes the sheet, so render can write there again
  run ev --sheet "$work/P/sheet.png"
  [ "$rc" = 0 ] && grep -qx "sheet.png" "$work/P/.ltcir-manifest" || fail "eval --sheet into an ltcir folder: $(cat "$work/err")"
  render --cameras "$work/D/transforms_test.json" --out "$work/P" > /dev/null 2> "$work/err" || fail "render after the sheet: $(cat "$work/err")"
  # light-fit --out onto --env: the same file, a hard link, a symbolic link
  cp "$S/env_train.exr" "$work/e.exr" && ln "$work/e.exr" "$work/hard.exr" && ln -s e.exr "$work/soft.exr"
  lf() { "$ltcir" light-fit --env "$work/e.exr" --level 1 --normals 0 --threads 2 "$@"; }
  for o in e.exr hard.exr soft.exr ./e.exr; do
    for force in "" --force; do
      run lf --out "$work/$o" $force
      [ "$rc" = 1 ] && grep -q "is .*an input of this command" "$work/err" || fail "light-fit --out $o $force: $rc $(cat "$work/err")"
    done
  done
  cmp -s "$work/e.exr" "$S/env_train.exr" && [ -L "$work/soft.exr" ] || fail "the environment map changed"
  fit_to() { lf --out "$@"; }
  lone_rule "light-fit --out" fit_to "$work/fit.exr" "$S/env_relight.exr" "$work/user.exr"
  ;;
invert)
  inv --mesh "$S/mesh.glb" --out "$work/D" > /dev/null 2> "$work/err" || fail "invert: $(cat "$work/err")"
  cp "$work/D/result.glb" "$work/result.glb"
  for force in "" --force; do
    run inv --mesh "$work/D/result.glb" --out "$work/D" $force
    expect_refused "invert --mesh D/result.glb --out D $force" "D/result.glb: is an input of this command"
  done
  cmp -s "$work/D/result.glb" "$work/result.glb" || fail "result.glb changed"
  inv --mesh "$S/mesh.glb" --out "$work/D" > /dev/null 2> "$work/err" || fail "invert again into its own folder: $(cat "$work/err")"
  # a user's file in the output folder: refused, kept; --force writes
  for f in env.exr report.json; do
    mkdir -p "$work/U$f" && echo "the user's" > "$work/U$f/$f"
    run inv --mesh "$S/mesh.glb" --out "$work/U$f"
    expect_refused "invert into a folder with a user's $f" "U$f: holds files ltcir did not write \($f;"
    [ "$(cat "$work/U$f/$f")" = "the user's" ] || fail "the user's $f changed"
    run inv --mesh "$S/mesh.glb" --out "$work/U$f" --force
    [ "$rc" = 0 ] && [ -s "$work/U$f/result.glb" ] || fail "invert --force: $(cat "$work/err")"
  done
  mkdir -p "$work/N" && echo notes > "$work/N/notes.txt"
  run render --cameras "$S/transforms_test.json" --out "$work/N"
  expect_refused "render into a folder with a user's file" "N: holds files ltcir did not write \(notes.txt;"
  run render --cameras "$S/transforms_test.json" --out "$work/N" --force
  [ "$rc" = 0 ] && [ -s "$work/N/test/r_000.exr" ] && [ "$(cat "$work/N/notes.txt")" = notes ] || fail "render --force: $(cat "$work/err")"
  # a hard link of an input inside an ltcir folder: the mesh's other name is refused
  rm -f "$work/D/env.exr" && ln "$work/result.glb" "$work/D/env.exr"
  run inv --mesh "$work/result.glb" --out "$work/D"
  expect_refused "invert with a hard link of --mesh as env.exr" "D/env.exr: is the same file as .*result.glb, an input"
  rm "$work/D/env.exr"
  # nested ltcir folders (relight into DIR/relit) keep the outer one ltcir's
  relight "$work/D" --cameras "$S/transforms_test.json" --out "$work/D/relit" > /dev/null 2> "$work/err" || fail "relight: $(cat "$work/err")"
  inv --mesh "$S/mesh.glb" --out "$work/D" > /dev/null 2> "$work/err" || fail "invert beside relit/: $(cat "$work/err")"
  ;;
kill)
  # SIGTERM: the final checkpoint, exit 130, nothing temporary left
  "$ltcir" invert --mesh "$S/mesh.glb" --data "$S/transforms_test.json" --light-level 1 --light-budget 0 --tex-res 8 \
    --outer 1 --steps 100000 --light-rows 128 --shadows off --threads 2 --checkpoint-every 1 --out "$work/K" \
    > "$work/out" 2> "$work/err" &
  pid=$!
  for i in $(seq 600); do [ -s "$work/K/checkpoint.bin" ] && break; sleep 0.1; done
  [ -s "$work/K/checkpoint.bin" ] || { kill -9 $pid; fail "no checkpoint after 60 s"; }
  kill -TERM $pid; wait $pid; rc=$?
  [ "$rc" = 130 ] || fail "SIGTERM: exit status $rc, expected 130: $(cat "$work/err")"
  grep -q "interrupted at step [0-9]*: checkpoint written" "$work/err" || fail "SIGTERM: $(cat "$work/err")"
  [ -z "$(find "$work/K" -name '*.tmp.*')" ] || fail "SIGTERM left $(find "$work/K" -name '*.tmp.*')"
  # SIGKILL of a render: whatever temporary file it left, the next run removes it
  render --cameras "$S/transforms_test.json" --out "$work/R" > /dev/null 2>&1 &
  pid=$!
  for i in $(seq 600); do [ -e "$work/R/.ltcir-manifest" ] && break; sleep 0.05; done
  kill -9 $pid; wait $pid 2> /dev/null
  # and the leftovers of two processes: one gone (a PID that ran and ended), one running (this shell)
  sh -c 'echo $$' > "$work/dead.pid"; dead=$(cat "$work/dead.pid")
  : > "$work/R/.r_000.exr.tmp.$dead.aB3dE9"; mkdir -p "$work/R/test"; : > "$work/R/test/.r_001.exr.tmp.$dead.Zz0000"
  : > "$work/R/.contact.png.tmp.$$.abcdef"
  run render --cameras "$S/transforms_test.json" --out "$work/R"
  [ "$rc" = 0 ] || fail "render after a kill: $(cat "$work/err")"
  grep -q "removed .*\.r_000\.exr\.tmp\.$dead\.aB3dE9, left by an interrupted ltcir run" "$work/err" || fail "no note of the removal: $(cat "$work/err")"
  left=$(find "$work/R" -name '*.tmp.*' | sed "s|$work/R/||")
  [ "$left" = ".contact.png.tmp.$$.abcdef" ] || fail "temporary files after the next run: '$left'"
  # the stopped inversion goes on from its checkpoint
  "$ltcir" invert --mesh "$S/mesh.glb" --data "$S/transforms_test.json" --light-level 1 --light-budget 0 --tex-res 8 \
    --outer 1 --steps 100000 --light-rows 128 --shadows off --threads 2 --checkpoint-every 1 --out "$work/K" --resume \
    --stop-after 1 > "$work/out" 2> "$work/err" || fail "--resume after SIGTERM: $(cat "$work/err")"
  grep -q "resumed at step" "$work/out" || fail "did not resume: $(cat "$work/out")"
  ;;
demo)
  mkdir -p "$work/clone" && cd "$work/clone" || fail "cd"
  run "$ltcir" demo --quick --quiet --threads 2
  [ "$rc" = 0 ] || fail "demo: $(cat "$work/err")"
  [ "$(ls -A)" = "ltcir-demo" ] || fail "the demo wrote beside ltcir-demo/: $(ls -A)"
  for f in demo.exr demo.png result.glb base_color.png metallic_roughness.png env.exr novel_views.png relit_views.png \
           environments.png novel/r_000.exr relit/r_003.png .ltcir-manifest; do
    [ -s "ltcir-demo/$f" ] || fail "no ltcir-demo/$f"
  done
  tail -2 "$work/out" | grep -q "ltcir-demo/" || fail "the folder is not named at the end: $(tail -3 "$work/out")"
  # --quick views are 48 x 48: enlarged 6 x (288 pixels), 3 columns x 4 views, the scale's 40 pixels below
  [ "$(png_size ltcir-demo/novel_views.png)" = "864x1192" ] || fail "novel_views.png is $(png_size ltcir-demo/novel_views.png)"
  # the maps: 256 x 128, enlarged 2 x; no heat map, no scale
  [ "$(png_size ltcir-demo/environments.png)" = "1536x256" ] || fail "environments.png is $(png_size ltcir-demo/environments.png)"
  run "$ltcir" demo --render-only --size 8 --subdiv 0 --quiet
  [ "$rc" = 0 ] || fail "demo --render-only into its own folder: $(cat "$work/err")"
  ;;
*) fail "unknown case $case_name" ;;
esac
echo "ok $case_name"
