#!/usr/bin/env bash
# tests/plugins/consumer/run.sh BUILD_DIR WORK_DIR CMAKE DATA [PTHREAD=ON|OFF] -- install the build, build a program against the
# installed plugin targets with find_package(ltcir CONFIG), and load an EXR, a glb with Draco, a .drc and a
# dataset with it; then build the examples (examples/) against the same install and run them.
set -euo pipefail
build=$1 work=$2 cmake=$3 data=$4 pthread=${5:-ON}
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
# the examples: the README's program, and a glTF shaded through the pthread port
examples=$(cd "$src/../../../examples" && pwd)
"$cmake" -S "$examples" -B "$work/examples" -DCMAKE_PREFIX_PATH="$work/prefix" >"$work/examples-configure.log"
"$cmake" --build "$work/examples" >"$work/examples-build.log"
"$work/examples/readme"
if [ "$pthread" = ON ]; then
  [ -f "$data/blender/sphere_tiles/gt.glb" ] || { echo "missing test input: $data/blender/sphere_tiles/gt.glb"; exit 1; }
  "$work/examples/shade_gltf" "$data/blender/sphere_tiles/gt.glb" 4
fi
