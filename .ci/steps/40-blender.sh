#!/usr/bin/env bash
# Blender's glTF importer (Debian's Blender 3.4, installed by scripts/setup-debian.sh --all) reads the .glb files
# that the plugin round-trip test wrote in the default build, and sees what it sees in their sources.
set -euo pipefail
command -v blender >/dev/null || { echo "40-blender: blender is not installed"; exit 1; }
tests/blender/check_glb.sh build tests/data
