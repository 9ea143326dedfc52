#!/usr/bin/env bash
# tests/blender/check_glb.sh BUILD_DIR DATA_DIR (the tests' inputs: tests/data)
# Imports each .glb that the plugin round-trip test wrote (BUILD_DIR/tests/plugins/out/roundtrip_N.glb) and
# its source file with Blender's own glTF importer, and requires the same vertex, polygon, UV-layer,
# material and textured-material counts and the same bounding box. Needs `blender` (Debian's 3.4) and
# python3-numpy; exits 0 with a note when Blender is not installed.
set -euo pipefail
build=$1 data=$2
here=$(cd "$(dirname "$0")" && pwd)
if ! command -v blender >/dev/null 2>&1; then
  echo "check_glb: blender not installed, skipped"
  exit 0
fi
sources=(blender/sphere_tiles/gt.glb gltf/BoxTextured/glTF/BoxTextured.gltf
         gltf/Box/glTF-Draco-Binary/Box_Draco.glb gltf/Sphere/glTF/sphere.gltf)
# what Blender reads for comparison: the source itself, except that Debian's Blender 3.4 has no Draco
# decoder, so the Draco box is compared with the same model uncompressed
refs=(blender/sphere_tiles/gt.glb gltf/BoxTextured/glTF/BoxTextured.gltf
      gltf/Box/glTF-Binary/Box.glb gltf/Sphere/glTF/sphere.gltf)
status=0
for i in "${!sources[@]}"; do
  out="$build/tests/plugins/out/roundtrip_$i.glb"
  [ -f "$out" ] || { echo "check_glb: $out missing (run the plugin tests first)"; exit 1; }
  import() { blender -b --factory-startup -noaudio --python "$here/import_glb.py" -- "$1" 2>&1 | grep '^GLB ' || true; }
  want=$(import "$data/${refs[$i]}")
  got=$(import "$out")
  if [ -z "$got" ] || [ "$want" != "$got" ]; then
    echo "check_glb: ${sources[$i]}: Blender reads ${refs[$i]} as '$want' but ltcir's .glb as '$got'"
    status=1
  else
    echo "check_glb: ${sources[$i]} -> roundtrip_$i.glb: $got"
  fi
done
exit $status
