#!/usr/bin/env bash
# tests/plugins/info_check.sh LTCIR DATA -- `ltcir info` prints the documented names for a mesh, a Draco
# mesh, an image and a dataset, and a bad file exits 1 with exactly one stderr line naming the file. An input
# that is not under DATA fails the check with "missing test input: PATH".
set -u
ltcir=$1 data=$2
fail=0
have() { [ -f "$data/$1" ] || { echo "missing test input: $data/$1"; fail=1; return 1; }; }
expect() { # file, then expected "name value" lines
  local f=$1; shift
  have "$f" || return
  local out; out=$("$ltcir" info "$data/$f" 2>/dev/null) || { echo "FAIL: $f exited $?"; fail=1; return; }
  for line in "$@"; do
    grep -qxF -- "$line" <<<"$out" || { echo "FAIL: $f: missing '$line' in:"; echo "$out"; fail=1; }
  done
}
expect gltf/Box/glTF/Box.gltf "vertices 24" "triangles 12" "primitives 1" "materials 1" \
  "bbox_min -0.5,-0.5,-0.5" "bbox_max 0.5,0.5,0.5" "has_uv 0" "has_normals 1" "has_colors 0" \
  "has_roughness_metallic 0" "draco 0" "empty 0"
expect gltf/Box/glTF-Draco-Binary/Box_Draco.glb "vertices 24" "triangles 12" "draco 1"
expect gltf/BoxTextured/glTF/BoxTextured.gltf "has_uv 1" "materials 1" "textures 1"
expect drc/google-draco/javascript/example/models/bunny.drc "vertices 34834" "triangles 69451" "draco 1"
expect exr/tinyexr/test/unit/regression/2by2.exr "width 2" "height 2" "channels 4" "min 0" "max 1" "nan_count 0"
expect exr/openexr-images/TestImages/BrightRingsNanInf.exr "width 800" "height 800"
expect blender/sphere_tiles/transforms_test.json "frames 8" "width 128" "height 128" "camera_angle_x 0.69813168"
# the sphere of radius 1 (glTF Y up) in the world frame: z from -1 to 1
if have blender/sphere_tiles/mesh.glb; then
  out=$("$ltcir" info "$data/blender/sphere_tiles/mesh.glb")
  grep -q '^bbox_max 0.99999' <<<"$out" || { echo "FAIL: sphere bbox"; echo "$out"; fail=1; }
fi
# a file without triangles loads (exit 0), says "empty 1", and warns once on stderr
f=gltf-regression/assimp/test/models/glTF2/TestNoRootNode/NoScene.gltf
if have "$f"; then
  out=$("$ltcir" info "$data/$f" 2>/dev/null); rc=$?
  warn=$("$ltcir" info "$data/$f" 2>&1 >/dev/null)
  if [ $rc -ne 0 ] || ! grep -qx "empty 1" <<<"$out" || [ "$(printf '%s\n' "$warn" | wc -l)" -ne 1 ] ||
     ! grep -q "^warning $data/$f: no triangles" <<<"$warn"; then
    echo "FAIL: $f: rc=$rc, stderr: $warn"; echo "$out"; fail=1
  else
    echo "ok: $warn"
  fi
fi
for bad in exr/openexr/src/test/OpenEXRTest/comp_dwab_v2.exr gltf-regression/tinygltf/models/BoundsChecking/invalid-buffer-index.gltf \
           exr/openexr-images/Damaged/heap_overflow_exr SOURCES.md no/such/file.glb; do
  [ "$bad" = no/such/file.glb ] || have "$bad" || continue
  err=$("$ltcir" info "$data/$bad" 2>&1 >/dev/null); rc=$?
  n=$(printf '%s\n' "$err" | wc -l)
  if [ $rc -ne 1 ] || [ "$n" -ne 1 ] || ! grep -qF "$data/$bad" <<<"$err"; then
    echo "FAIL: $bad: rc=$rc, $n stderr lines: $err"; fail=1
  else
    echo "ok: $err"
  fi
done
exit $fail
