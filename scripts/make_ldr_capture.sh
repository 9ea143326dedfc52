#!/usr/bin/env bash
# scripts/make_ldr_capture.sh BUILD_DIR DATASET OUT [--stops S] [--seed N] [--quality Q] [--masks] -- LDR photographs of
# an HDR dataset as a camera that does not record its exposure takes them: BUILD_DIR/bin/make_ldr_data
# (tests/tools/make_ldr_data.c) scales each EXR frame of DATASET (a transforms JSON, e.g. a Blender scene's
# transforms_train.json) by an exposure 2^(S (2u - 1)), u uniform from the seed and the view (default: S = 1, one stop
# either way, seed 1), clamps it, sRGB-encodes it and writes OUT/images/r_NNN.jpg (baseline JPEG, quality 90, no
# EXIF), OUT/transforms.json (the same cameras) and OUT/exposures.json (the exposures, to score the ones
# `ltcir invert --exposure auto` recovers; docs/capture.md). The mesh is the scene's own (DATASET's folder/mesh.glb).
set -euo pipefail
[ $# -ge 3 ] || { sed -n '2,8p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 2; }
build=$1 data=$2 out=$3
shift 3
stops=1 seed=1 quality=90 masks=""
while [ $# -gt 0 ]; do
  case "$1" in
    --stops) stops=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --quality) quality=$2; shift 2 ;;
    --masks) masks=--masks; shift ;;
    *) echo "make_ldr_capture.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
[ -x "$build/bin/make_ldr_data" ] || { echo "make_ldr_capture.sh: no $build/bin/make_ldr_data (build the tests)" >&2; exit 1; }
"$build/bin/make_ldr_data" "$data" "$out" --stops "$stops" --seed "$seed" --quality "$quality" $masks
echo "wrote $(ls "$out/images" | wc -l) JPEG photographs, $out/transforms.json and $out/exposures.json"
