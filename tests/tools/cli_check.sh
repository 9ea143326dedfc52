#!/usr/bin/env bash
# tests/tools/cli_check.sh CASE LTCIR LTCIR_BENCH VERSION -- the command-line conventions of ltcir and
# ltcir-bench (tools/common/tool_args.h): usage, --help, --version, exit statuses (0 success, 1 failure,
# 2 usage error), one-line errors that name the option or the file once, clamp notes, output folders checked
# before any work. Each case runs in a fresh empty folder; exit 0 pass, 1 fail, 77 skip (not in this build).
set -u
case_=$1 ltcir=$2 bench=$3 version=$4
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
fail=0
bad() { echo "FAIL: $*"; fail=1; }

# run CMD...: sets rc, out, err (the command's exit status, stdout and stderr)
run() {
  "$@" >"$work/.out" 2>"$work/.err"
  rc=$?
  out=$(cat "$work/.out") err=$(cat "$work/.err")
  rm -f "$work/.out" "$work/.err"
}
lines() { if [ -z "$1" ]; then echo 0; else printf '%s\n' "$1" | wc -l; fi; }
# expect RC WHAT: the last run exited RC
expect_rc() { [ "$rc" -eq "$1" ] || bad "$2: exit status $rc, expected $1 (stderr: $err)"; }
# a usage error: exit 2, nothing on stdout, one stderr line containing each of the other arguments
expect_usage_error() {
  local what=$1; shift
  expect_rc 2 "$what"
  [ -z "$out" ] || bad "$what: printed on stdout: $out"
  [ "$(lines "$err")" -eq 1 ] || bad "$what: $(lines "$err") stderr lines, expected 1: $err"
  local s
  for s in "$@"; do grep -qF -- "$s" <<<"$err" || bad "$what: stderr does not name '$s': $err"; done
}
empty_dir() { [ -z "$(ls -A "$work")" ] || bad "$1: wrote files: $(ls -A "$work")"; }
commands() { "$ltcir" --help | sed -n '/^commands:/,/^$/p' | awk 'NF && $1 != "commands:" {print $1}'; }
benches() { "$bench" --help | sed -n '/^commands:/,/^$/p' | awk 'NF && $1 != "commands:" {print $1}'; }
have_command() { commands | grep -qx -- "$1"; }

# help_matches_parser PROG...: every --option the help text mentions is an option line of the help, and the
# parser takes each option line as printed: a flag is accepted (`PROG --flag --help` prints the help), an
# option with a value needs one (`PROG --opt --help`: "--opt needs a value"). For a dispatcher (ltcir,
# ltcir-bench) only its usage line and option lines are its own (the command list names the commands').
help_matches_parser() {
  local help opts tokens t line
  help=$("$@" --help)
  opts=$(sed -n '/^options:/,/^$/p' <<<"$help" | grep -E '^  -')
  if grep -q '^commands:' <<<"$help"; then
    tokens=$( (sed -n '1,/^$/p' <<<"$help"; printf '%s\n' "$opts") | grep -oE -- '--[a-z][a-z0-9-]*' | sort -u)
  else
    tokens=$(grep -oE -- '--[a-z][a-z0-9-]*' <<<"$help" | sort -u)
  fi
  [ -n "$opts" ] || bad "$*: no options section"
  for t in $tokens; do
    line=$(grep -E -- "^  (-h, )?$t( |$)" <<<"$opts")
    if [ -z "$line" ]; then
      bad "$*: the help mentions $t but does not list it as an option"
      continue
    fi
    run "$@" "$t" --help
    if grep -q "unknown option" <<<"$err"; then
      bad "$* $t: listed in the help but the parser refuses it: $err"
    elif grep -qE -- "^  $t [^ []" <<<"$line"; then # --opt VALUE
      expect_usage_error "$* $t (listed with a value)" "$t needs a value"
    else # a flag, an optional value, or --help itself
      expect_rc 0 "$* $t --help"
      grep -q '^usage: ' <<<"$out" || bad "$* $t --help: no help on stdout: $out"
    fi
  done
}

case $case_ in
no_args) # a usage error: usage on stderr, exit 2, no files written (it used to run the demo here)
  run "$ltcir"
  expect_rc 2 "ltcir (no arguments)"
  [ -z "$out" ] || bad "ltcir (no arguments): stdout: $out"
  grep -q '^usage: ltcir' <<<"$err" || bad "ltcir (no arguments): no usage on stderr: $err"
  empty_dir "ltcir (no arguments)"
  ;;
help) # ltcir --help, -h, help: the same text on stdout, exit 0, nothing on stderr
  run "$ltcir" --help
  expect_rc 0 "ltcir --help"
  [ -n "$out" ] && [ -z "$err" ] || bad "ltcir --help: stdout '$out', stderr '$err'"
  grep -q '^usage: ltcir' <<<"$out" || bad "ltcir --help: no usage line"
  main=$out
  for alt in -h help; do
    run "$ltcir" $alt
    expect_rc 0 "ltcir $alt"
    [ "$out" = "$main" ] && [ -z "$err" ] || bad "ltcir $alt differs from ltcir --help"
  done
  [ "$(commands | wc -l)" -ge 5 ] || bad "ltcir --help lists $(commands | wc -l) commands"
  empty_dir "ltcir --help"
  ;;
command_help) # every command: ltcir help CMD == ltcir CMD --help == ltcir CMD -h, stdout, exit 0
  for c in $(commands); do
    run "$ltcir" "$c" --help
    expect_rc 0 "ltcir $c --help"
    [ -z "$err" ] || bad "ltcir $c --help: stderr: $err"
    grep -q "^usage: ltcir $c" <<<"$out" || bad "ltcir $c --help: no usage line: $out"
    h=$out
    run "$ltcir" "$c" -h
    [ "$rc" -eq 0 ] && [ "$out" = "$h" ] || bad "ltcir $c -h differs from ltcir $c --help"
    run "$ltcir" help "$c"
    [ "$rc" -eq 0 ] && [ "$out" = "$h" ] || bad "ltcir help $c differs from ltcir $c --help"
  done
  run "$ltcir" help no-such-command
  expect_usage_error "ltcir help no-such-command" no-such-command
  empty_dir "ltcir CMD --help"
  ;;
version) # ltcir --version == ltcir version: the project version and the SIMD back ends
  run "$ltcir" --version
  expect_rc 0 "ltcir --version"
  v=$out
  run "$ltcir" version
  expect_rc 0 "ltcir version"
  [ "$out" = "$v" ] || bad "ltcir --version and ltcir version differ: '$v' / '$out'"
  first=$(head -n 1 <<<"$v")
  [ "$first" = "ltcir $version" ] || bad "ltcir --version: first line '$first', expected 'ltcir $version'"
  grep -q '^simd_built scalar' <<<"$v" || bad "ltcir --version: no SIMD back ends: $v"
  ;;
unknown) # unknown options and commands: exit 2, one line naming them, no work
  run "$ltcir" demo --bogus
  expect_usage_error "ltcir demo --bogus" --bogus "ltcir demo --help"
  run "$ltcir" demo --bogus=3
  expect_usage_error "ltcir demo --bogus=3" --bogus
  run "$ltcir" demo --quiet=1
  expect_usage_error "ltcir demo --quiet=1" --quiet
  run "$ltcir" demo stray
  expect_usage_error "ltcir demo stray" stray
  run "$ltcir" --bogus
  expect_usage_error "ltcir --bogus" --bogus
  run "$ltcir" no-such-command
  expect_usage_error "ltcir no-such-command" no-such-command
  empty_dir "unknown options"
  ;;
values) # a missing or bad value: exit 2, one line naming the option (and the value)
  run "$ltcir" demo --size
  expect_usage_error "ltcir demo --size" "--size needs a value"
  run "$ltcir" demo --size --quiet
  expect_usage_error "ltcir demo --size --quiet" "--size needs a value"
  run "$ltcir" demo --size abc
  expect_usage_error "ltcir demo --size abc" --size abc
  run "$ltcir" demo --size=abc
  expect_usage_error "ltcir demo --size=abc" --size abc
  run "$ltcir" demo --size 4
  expect_usage_error "ltcir demo --size 4" --size 4 8..4096
  run "$ltcir" demo --size -8
  expect_usage_error "ltcir demo --size -8" --size
  run "$ltcir" demo --threads 1.5
  expect_usage_error "ltcir demo --threads 1.5" --threads 1.5
  run "$ltcir" integrate --tri 1,2,3
  expect_usage_error "ltcir integrate --tri 1,2,3" --tri 1,2,3
  run "$ltcir" integrate
  expect_usage_error "ltcir integrate (no --tri)" "--tri"
  run "$ltcir" integrate --tri 0,0,1,1,0,1,0,1,1 --w 1,0,0
  expect_usage_error "ltcir integrate --w without --v" --w --v
  empty_dir "bad values"
  ;;
conflict) # mutually exclusive options: exit 2 naming both
  have_command mapper || exit 77
  run "$ltcir" mapper --mlp --lut --theta 30 --roughness 0.5
  expect_usage_error "ltcir mapper --mlp --lut" --mlp --lut
  run "$ltcir" mapper --lut --weights w.ltcmlp --theta 30 --roughness 0.5
  expect_usage_error "ltcir mapper --lut --weights" --lut --weights
  run "$ltcir" mapper --theta 30
  expect_usage_error "ltcir mapper without --roughness" --roughness
  run "$ltcir" mapper --lut --lut --theta 30 --roughness 0.5 # the same flag twice is no conflict
  expect_rc 0 "ltcir mapper --lut --lut"
  ;;
missing_file) # a file that is not there: exit 1, one stderr line naming it once, with the errno text
  if have_command info; then
    run "$ltcir" info /nonexistent.exr
    expect_rc 1 "ltcir info /nonexistent.exr"
    [ "$(lines "$err")" -eq 1 ] || bad "ltcir info /nonexistent.exr: $(lines "$err") stderr lines: $err"
    [ "$(grep -o /nonexistent.exr <<<"$err" | wc -l)" -eq 1 ] || bad "ltcir info: the path is not named once: $err"
    grep -q "No such file" <<<"$err" || bad "ltcir info: no errno text: $err"
    grep -q "^ltcir info: " <<<"$err" || bad "ltcir info: the line does not start with the command: $err"
  fi
  if have_command mapper; then
    run "$ltcir" mapper --theta 30 --roughness 0.5 --weights /nonexistent.ltcmlp
    expect_rc 1 "ltcir mapper --weights /nonexistent.ltcmlp"
    [ "$(lines "$err")" -eq 1 ] || bad "ltcir mapper --weights: $(lines "$err") stderr lines: $err"
    [ "$(grep -o /nonexistent.ltcmlp <<<"$err" | wc -l)" -eq 1 ] || bad "ltcir mapper --weights: path not once: $err"
    grep -q "No such file" <<<"$err" || bad "ltcir mapper --weights: no errno text: $err"
  fi
  run "$bench" integrate --models /nonexistent.exr
  if grep -q "needs" <<<"$err"; then :; else # (a build without LTC_CORE_DOUBLE or the EXR plugin says so)
    expect_rc 1 "ltcir-bench integrate --models /nonexistent.exr"
    [ "$(grep -o /nonexistent.exr <<<"$err" | wc -l)" -eq 1 ] && grep -q "No such file" <<<"$err" ||
      bad "ltcir-bench integrate --models: $err"
  fi
  ;;
out_dir) # --out DIR: created (mkdir -p) before the work, or refused before the work with the reason
  have_command info || exit 77 # the demo writes images only with the plugins
  : >regular
  run "$ltcir" demo --out regular
  expect_rc 1 "ltcir demo --out <a file>"
  [ -z "$out" ] || bad "ltcir demo --out <a file>: did work before refusing: $out"
  [ "$(lines "$err")" -eq 1 ] && grep -q "regular: .*Not a directory" <<<"$err" || bad "ltcir demo --out <a file>: $err"
  run "$ltcir" demo --out regular/sub
  expect_rc 1 "ltcir demo --out <a file>/sub"
  [ -z "$out" ] && grep -q "Not a directory" <<<"$err" || bad "ltcir demo --out <a file>/sub: $out $err"
  run "$ltcir" demo --render-only --size 8 --subdiv 0 --quiet --out a/b/c
  expect_rc 0 "ltcir demo --out a/b/c"
  [ -f a/b/c/demo.exr ] && [ -f a/b/c/demo.png ] || bad "ltcir demo --out a/b/c: no images: $(find . -type f)"
  if have_command fit-mapper; then
    run "$ltcir" fit-mapper --out regular/w.ltcmlp
    expect_rc 1 "ltcir fit-mapper --out <a file>/w.ltcmlp"
    [ -z "$out" ] && grep -q "regular/w.ltcmlp: .*Not a directory" <<<"$err" || bad "ltcir fit-mapper --out: $out $err"
    run "$ltcir" fit-lut --out-c .
    expect_rc 1 "ltcir fit-lut --out-c ."
    [ -z "$out" ] && grep -q "Is a directory" <<<"$err" || bad "ltcir fit-lut --out-c .: $out $err"
  fi
  ;;
clamp_note) # a clamped value says so, once, and the job goes on
  run "$ltcir" demo --render-only --threads 100000 --size 8 --subdiv 0 --quiet --out clamp
  expect_rc 0 "ltcir demo --threads 100000"
  [ "$(grep -c 'note: --threads 100000 clamped to [0-9]' <<<"$err")" -eq 1 ] || bad "ltcir demo --threads 100000: $err"
  run "$ltcir" demo --render-only --threads 1 --size 8 --subdiv 0 --quiet --out clamp
  [ -z "$err" ] || bad "ltcir demo --threads 1: stderr: $err"
  if have_command mapper; then
    run "$ltcir" mapper --theta 90 --roughness 0.5
    expect_rc 0 "ltcir mapper --theta 90"
    [ "$(lines "$err")" -eq 1 ] && grep -q 'note: --theta 90 clamped to 89.5' <<<"$err" ||
      bad "ltcir mapper --theta 90: $err"
    run "$ltcir" mapper --theta 89 --roughness 0.5
    [ -z "$err" ] || bad "ltcir mapper --theta 89: stderr: $err"
  fi
  ;;
help_matches_parser) # each help lists exactly what its parser takes
  help_matches_parser "$ltcir"
  for c in $(commands); do help_matches_parser "$ltcir" "$c"; done
  help_matches_parser "$bench"
  for b in $(benches); do help_matches_parser "$bench" "$b"; done
  empty_dir "help_matches_parser"
  ;;
bench) # ltcir-bench: the same conventions
  run "$bench" --help
  expect_rc 0 "ltcir-bench --help"
  [ -n "$out" ] && [ -z "$err" ] && grep -q '^usage: ltcir-bench' <<<"$out" || bad "ltcir-bench --help: '$out' '$err'"
  [ "$(benches | wc -l)" -ge 3 ] || bad "ltcir-bench --help lists $(benches | wc -l) benchmarks"
  for b in $(benches); do
    run "$bench" "$b" --help
    expect_rc 0 "ltcir-bench $b --help"
    [ -z "$err" ] && grep -q "^usage: ltcir-bench $b" <<<"$out" || bad "ltcir-bench $b --help: '$out' '$err'"
  done
  run "$bench" --bogus
  expect_usage_error "ltcir-bench --bogus" --bogus
  run "$bench" simd --bogus
  expect_usage_error "ltcir-bench simd --bogus" --bogus
  run "$bench" no-such-bench
  expect_usage_error "ltcir-bench no-such-bench" no-such-bench
  run "$bench" integrate --approx 0
  expect_usage_error "ltcir-bench integrate --approx 0" --approx
  run "$bench" integrate --approx --models
  expect_usage_error "ltcir-bench integrate --approx --models" --approx --models
  empty_dir "ltcir-bench"
  ;;
*)
  echo "unknown case $case_"
  exit 1
  ;;
esac
[ $fail -eq 0 ] && echo "ok: $case_"
exit $fail
