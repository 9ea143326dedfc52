#!/usr/bin/env bash
# tests/plugins/missing_input.sh NODATA LTCIR|- REPLAY PROGRAM... -- the tests with their input files gone. Each
# plugin test PROGRAM (every case, with LTC_TEST_DATA=NODATA in the environment), REPLAY (a fuzz replay driver)
# on a seed folder under NODATA and info_check.sh (with LTCIR, unless -) against NODATA, a folder that does not
# exist, must fail cleanly: exit status 1, not a crash, with "missing test input: NODATA/..." in the output.
set -u
nodata=$1 ltcir=$2 replay=$3
shift 3
here=$(cd "$(dirname "$0")" && pwd)
fail=0
[ ! -e "$nodata" ] || { echo "FAIL: $nodata exists"; exit 1; }
check() { # what, exit status, output
  local n
  n=$(grep -cF "missing test input: $nodata/" <<<"$3")
  if [ "$2" -ne 1 ]; then
    echo "FAIL: $1 exited $2 (1 wanted: a failure, not a crash)"; printf '%s\n' "$3" | tail -n 5; fail=1
  elif [ "$n" -eq 0 ]; then
    echo "FAIL: $1: no 'missing test input: $nodata/...' line"; printf '%s\n' "$3" | tail -n 5; fail=1
  else
    echo "ok: $1 exits 1, naming $n missing inputs ($(grep -cE '^FAIL ' <<<"$3") cases failed)"
  fi
}
for p in "$@"; do
  out=$(LTC_TEST_DATA=$nodata "$p" 2>&1); rc=$?
  check "$(basename "$p")" $rc "$out"
done
out=$("$replay" "$nodata/exr" 2>&1); rc=$?
check "$(basename "$replay") NODATA/exr" $rc "$out"
if [ "$ltcir" != - ]; then
  out=$(bash "$here/info_check.sh" "$ltcir" "$nodata" 2>&1); rc=$?
  check info_check.sh $rc "$out"
fi
exit $fail
