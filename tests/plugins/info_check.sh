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
expect colmap/sphere_tiles/images/r_000.jpg "format jpeg" "width 128" "height 128" "channels 3"
expect colmap/sphere_tiles/transforms_jpeg.json "format nerf" "frames 8" "ldr_frames 8" "masked_frames 8"
expect colmap/sphere_tiles/sparse_bin/0/images.bin "format colmap" "frames 8" "binary 1" "camera_models PINHOLE:8" \
  "masked_frames 8" "width 128"
# a COLMAP project folder (the model in sparse/0), cameras only
if have colmap/sphere_tiles/sparse/0/cameras.txt; then
  out=$("$ltcir" info --cameras-only "$data/colmap/sphere_tiles" 2>/dev/null) || { echo "FAIL: colmap folder"; fail=1; }
  for line in "format colmap" "frames 8" "sizes 128x128:8" "cameras 1" "distorted_frames 0"; do
    grep -qxF -- "$line" <<<"$out" || { echo "FAIL: colmap folder: missing '$line' in:"; echo "$out"; fail=1; }
  done
  ! grep -q "^ldr_frames" <<<"$out" || { echo "FAIL: --cameras-only printed frame counts"; fail=1; }
fi
# OBJ and PLY, and a PLY face of 5 vertices: exit 1, one stderr line naming the file and the face
t=$(mktemp -d)
printf 'ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n4 0 1 2 3\n' >"$t/quad.ply"
printf 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n' >"$t/quad.obj"
for f in quad.ply quad.obj; do # Y up as a glTF: (x, y, z) -> (x, -z, y); --mesh-up z: as they are
  if [ $f = quad.ply ]; then ymin="bbox_min 0,-1,0" zmax="bbox_max 1,1,1"; else ymin="bbox_min 0,0,0" zmax="bbox_max 1,1,0"; fi
  out=$("$ltcir" info "$t/$f" 2>/dev/null) || { echo "FAIL: $f exited $?"; fail=1; }
  grep -qx "triangles 2" <<<"$out" && grep -qx "$ymin" <<<"$out" || { echo "FAIL: $f: no '$ymin'"; echo "$out"; fail=1; }
  out=$("$ltcir" info --mesh-up z "$t/$f" 2>/dev/null)
  grep -qx "$zmax" <<<"$out" || { echo "FAIL: $f --mesh-up z: no '$zmax'"; echo "$out"; fail=1; }
done
sed -i 's/^4 0 1 2 3$/5 0 1 2 3 4/' "$t/quad.ply"
err=$("$ltcir" info "$t/quad.ply" 2>&1 >/dev/null); rc=$?
if [ $rc -ne 1 ] || [ "$(printf '%s\n' "$err" | wc -l)" -ne 1 ] || ! grep -qF "$t/quad.ply: face 0 has 5 vertices" <<<"$err"; then
  echo "FAIL: 5-vertex face: rc=$rc: $err"; fail=1
else
  echo "ok: $err"
fi
rm -rf "$t"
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
