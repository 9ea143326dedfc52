#!/usr/bin/env bash
# tests/fuzz/make_colmap_seeds.sh -- writes the colmap harness's seeds to tests/fuzz/corpus/colmap/ (fuzz_colmap.c: a mode
# byte, the cameras file's length, the cameras file, the images file) from tests/data/colmap/sphere_tiles and
# from a small model of 8 x 8 cameras (two models, three images, points) that matches the harness's photographs.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)/corpus/colmap
data=$here/../../../data/colmap/sphere_tiles
seed() { # out mode cameras images
  local n; n=$(stat -c %s "$3")
  { printf "\\x$(printf %02x "$2")"
    printf "\\x$(printf %02x $((n & 255)))\\x$(printf %02x $(((n >> 8) & 255)))\\x$(printf %02x $(((n >> 16) & 255)))\\x$(printf %02x $(((n >> 24) & 255)))"
    cat "$3" "$4"; } >"$here/$1"
}
seed sphere_tiles_txt 0 "$data/sparse/0/cameras.txt" "$data/sparse/0/images.txt"
seed sphere_tiles_bin 1 "$data/sparse_bin/0/cameras.bin" "$data/sparse_bin/0/images.bin"
seed sphere_tiles_txt_cameras_only 2 "$data/sparse/0/cameras.txt" "$data/sparse/0/images.txt"
t=$(mktemp -d)
cat >"$t/cameras.txt" <<'C'
# two 8 x 8 cameras
1 OPENCV 8 8 7.5 7.4 4 4 -0.1 0.01 0.001 -0.002
2 SIMPLE_RADIAL 8 8 8 4.1 3.9 0.05
3 RADIAL 8 8 8 4 4 0.01 0.02
C
cat >"$t/images.txt" <<'I'
# IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME
1 1 0 0 0 0 0 4 1 a.jpg
1.5 2.5 -1 3.25 4.5 17
2 0.7071067811865476 0.7071067811865476 0 0 0.1 -0.2 5 2 sub/b.jpg

3 0.5 0.5 0.5 0.5 1 2 3 3 c d.jpg
4 4 4 -1
I
seed small_txt 0 "$t/cameras.txt" "$t/images.txt"
seed small_txt_masks_sim 12 "$t/cameras.txt" "$t/images.txt"
seed small_txt_auto_up 48 "$t/cameras.txt" "$t/images.txt"
rm -rf "$t"
