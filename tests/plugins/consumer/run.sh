#!/usr/bin/env bash
# tests/plugins/consumer/run.sh BUILD_DIR WORK_DIR CMAKE DATA -- install the build, build a program against the
# installed plugin targets with find_package(ltcir CONFIG), and load an EXR, a glb with Draco, a .drc and a
# dataset with it.
set -euo pipefail
build=$1 work=$2 cmake=$3 data=$4
src=$(cd "$(dirname "$0")" && pwd)
inputs=("$data/exr/tinyexr/test/unit/regression/2by2.exr" "$data/gltf/Box/glTF-Draco-Binary/Box_Draco.glb"
        "$data/drc/google-draco/testdata/car.drc" "$data/blender/sphere_tiles/transforms_test.json")
for f in "${inputs[@]}"; do [ -f "$f" ] || { echo "missing test input: $f"; exit 1; }; done
rm -rf "$work"
mkdir -p "$work"
"$cmake" --install "$build" --prefix "$work/prefix" >"$work/install.log"
"$cmake" -S "$src" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" >"$work/configure.log"
"$cmake" --build "$work/build" >"$work/build.log"
"$work/build/plugin_consumer" "${inputs[@]}"
