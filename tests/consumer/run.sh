#!/usr/bin/env bash
# tests/consumer/run.sh BUILD_DIR WORK_DIR CC CMAKE
# Installs the build into WORK_DIR/prefix, then builds and runs a downstream program against the installed
# package: with find_package(ltcir CONFIG COMPONENTS core port_serial [port_pthread]), again with every package
# the plugins need made impossible to find (a component that looked for one fails the configuration: shown on the
# plugins component), and with `pkg-config --cflags --libs ltcir` (in a double build also a program that uses
# invert.h and metrics.h from the umbrella header, with no -D flags: the installed ltcir/config.h carries them).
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

# 1b. the core and port components need none of the plugins' packages: every one of them (and Threads, for core
# and the serial port) is poisoned -- a config file or find module that stops CMake when it is read
poison=$work/poison
for p in OpenEXR draco nlohmann_json; do
  mkdir -p "$poison/prefix/lib/cmake/$p"
  for f in "${p}Config.cmake" "${p}ConfigVersion.cmake"; do
    echo "message(FATAL_ERROR \"consumer: poisoned: find_package($p) was called\")" >"$poison/prefix/lib/cmake/$p/$f"
  done
done
mkdir -p "$poison/modules" "$poison/modules-threads"
for p in PNG JPEG; do
  echo "message(FATAL_ERROR \"consumer: poisoned: find_package($p) was called\")" >"$poison/modules/Find$p.cmake"
  cp "$poison/modules/Find$p.cmake" "$poison/modules-threads/Find$p.cmake"
done
echo 'message(FATAL_ERROR "consumer: poisoned: find_package(Threads) was called")' >"$poison/modules-threads/FindThreads.cmake"
configure_poisoned() { # NAME COMPONENTS MODULE_DIR
  "$cmake" -S "$src" -B "$work/$1" -DCMAKE_PREFIX_PATH="$poison/prefix;$work/prefix" -DCMAKE_MODULE_PATH="$3" \
    -DCONSUMER_COMPONENTS="$2" -DCMAKE_C_COMPILER="$cc" >"$work/$1.log" 2>&1
}
configure_poisoned core-only "core;port_serial" "$poison/modules-threads" ||
  { cat "$work/core-only.log"; echo "consumer: COMPONENTS core port_serial needed another package" >&2; exit 1; }
"$cmake" --build "$work/core-only" >>"$work/core-only.log"
"$work/core-only/consumer"
if [ -n "$(find "$work/prefix" -name ltcirPortPthreadTargets.cmake)" ]; then
  configure_poisoned core-pthread "core;port_pthread" "$poison/modules" ||
    { cat "$work/core-pthread.log"; echo "consumer: COMPONENTS core port_pthread needed a plugin's package" >&2; exit 1; }
  "$cmake" --build "$work/core-pthread" >>"$work/core-pthread.log"
  "$work/core-pthread/consumer_pthread"
fi
# the poison works: the plugins component does look for those packages
if [ -n "$(find "$work/prefix" -name ltcirPluginsTargets.cmake)" ]; then
  if configure_poisoned plugins "plugins" "$poison/modules"; then
    echo "consumer: COMPONENTS plugins configured with its dependencies poisoned (the check proves nothing)" >&2
    exit 1
  fi
  grep -q "consumer: poisoned: find_package" "$work/plugins.log" ||
    { cat "$work/plugins.log"; echo "consumer: COMPONENTS plugins failed, but not at a poisoned package" >&2; exit 1; }
fi
# a component the installation does not have: not found, and the message says which
if configure_poisoned absent "core;no_such_component" "$poison/modules"; then
  echo "consumer: COMPONENTS no_such_component was found" >&2
  exit 1
fi
grep -q "component no_such_component is not in this installation" "$work/absent.log" ||
  { cat "$work/absent.log"; echo "consumer: no message naming the absent component" >&2; exit 1; }
echo "consumer: find_package(ltcir COMPONENTS core port_serial / port_pthread) needs none of the plugins' packages"

# 2. pkg-config, relocated prefix
pc=$(dirname "$(find "$work/prefix" -name ltcir.pc | head -n 1)")
export PKG_CONFIG_PATH="$pc"
pkg-config --exists ltcir
pkg-config --modversion ltcir
case " $(pkg-config --cflags ltcir) " in
  *" -D"*) echo "consumer: pkg-config's Cflags define macros: $(pkg-config --cflags ltcir)" >&2; exit 1 ;;
esac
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
# a double build: the inversion and the metrics through the umbrella header, with pkg-config's flags alone
if grep -q '^LTC_CORE_DOUBLE:BOOL=ON$' "$build/CMakeCache.txt"; then
  # shellcheck disable=SC2046
  "$cc" -std=c99 -Wall -Wextra -pedantic -Werror "$src/consumer_invert.c" -o consumer_invert \
    $(pkg-config --cflags --libs ltcir)
  ./consumer_invert
elif grep -q '^#define LTC_CORE_DOUBLE' "$work/prefix/include/ltcir/config.h"; then
  echo "consumer: the installed config.h defines LTC_CORE_DOUBLE in a build without it" >&2
  exit 1
fi
if pkg-config --exists ltcir-pthread; then
  # shellcheck disable=SC2046
  "$cc" -std=c99 -Wall -Werror -DCONSUMER_PTHREAD "$src/consumer.c" -o consumer_pthread \
    $(pkg-config --cflags --libs ltcir-pthread)
  ./consumer_pthread
fi
echo "consumer: find_package and pkg-config both OK"
