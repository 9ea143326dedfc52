#!/usr/bin/env bash
# tests/consumer/run.sh BUILD_DIR WORK_DIR CC CMAKE
# Installs the build into WORK_DIR/prefix, then builds and runs a downstream program against the installed
# package twice: with find_package(ltcir CONFIG) and with `pkg-config --cflags --libs ltcir`.
set -euo pipefail
build=$1 work=$2 cc=$3 cmake=$4
src=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work"
mkdir -p "$work"
"$cmake" --install "$build" --prefix "$work/prefix" >"$work/install.log"
test -f "$work/prefix/include/ltcir/ltcir.h"
test -f "$work/prefix/share/doc/ltcir/LICENSE"

# 1. CMake package, from a directory outside the source and build trees
"$cmake" -S "$src" -B "$work/cmake-build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_C_COMPILER="$cc" \
  >"$work/configure.log"
"$cmake" --build "$work/cmake-build" >"$work/build.log"
"$work/cmake-build/consumer"
if [ -x "$work/cmake-build/consumer_pthread" ]; then "$work/cmake-build/consumer_pthread"; fi

# 2. pkg-config, relocated prefix
pc=$(dirname "$(find "$work/prefix" -name ltcir.pc | head -n 1)")
export PKG_CONFIG_PATH="$pc"
pkg-config --exists ltcir
pkg-config --modversion ltcir
mkdir -p "$work/pc" && cd "$work/pc"
# shellcheck disable=SC2046
"$cc" -std=c99 -Wall -Werror "$src/consumer.c" -o consumer $(pkg-config --cflags --libs ltcir)
./consumer
# the README's C example, verbatim (install.readme_example_matches checks it is the README's text), and what it
# prints: the README quotes it ("It prints `...`"), and that quote must be what the program says
"$cc" -std=c99 -Wall -Wextra -pedantic -Werror "$src/../../examples/readme.c" -o readme_example $(pkg-config --cflags --libs ltcir)
printed=$(./readme_example)
printf '%s\n' "$printed"
quoted=$(tr '\n' ' ' <"$src/../../README.md" | sed -n 's/.*It prints `\([^`]*\)`.*/\1/p')
if [ -z "$quoted" ]; then
  echo "consumer: README.md has no 'It prints \`...\`' for its C example" >&2
  exit 1
fi
case "$printed" in
  *"$quoted"*) echo "consumer: the README example prints what README.md says: $quoted" ;;
  *) echo "consumer: the README example prints '$printed', README.md says it prints '$quoted'" >&2; exit 1 ;;
esac
if pkg-config --exists ltcir-pthread; then
  # shellcheck disable=SC2046
  "$cc" -std=c99 -Wall -Werror -DCONSUMER_PTHREAD "$src/consumer.c" -o consumer_pthread \
    $(pkg-config --cflags --libs ltcir-pthread)
  ./consumer_pthread
fi
echo "consumer: find_package and pkg-config both OK"
