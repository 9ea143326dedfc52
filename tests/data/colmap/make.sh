#!/usr/bin/env bash
# tests/data/colmap/make.sh BUILD_DIR -- (re)makes tests/data/colmap/sphere_tiles from the Blender dataset's
# test split with BUILD_DIR/bin/make_colmap_data (tests/plugins/make_colmap_data.c says what it writes).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$here/sphere_tiles"
"$1/bin/make_colmap_data" "$here/.." "$here/sphere_tiles"
