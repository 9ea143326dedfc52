#!/usr/bin/env bash
# tests/tools/install_check.sh CMAKE BUILD_DIR WORK_DIR BINDIR -- `cmake --install` puts ltcir and ltcir-bench in
# PREFIX/BINDIR, and the installed programs run.
set -eu
cmake=$1 build=$2 work=$3 bindir=$4
rm -rf "$work"
mkdir -p "$work"
"$cmake" --install "$build" --prefix "$work/prefix" >"$work/install.log"
for p in ltcir ltcir-bench; do
  test -x "$work/prefix/$bindir/$p" || { echo "FAIL: $bindir/$p not installed"; exit 1; }
  "$work/prefix/$bindir/$p" --help >/dev/null
done
"$work/prefix/$bindir/ltcir" --version
echo "ok: ltcir and ltcir-bench installed in $bindir"
