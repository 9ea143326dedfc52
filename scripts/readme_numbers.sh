#!/usr/bin/env bash
# scripts/readme_numbers.sh LTCIR DATA OUT [render|invert|all] -- the commands behind the README's numbers for
# rendering against Cycles and inverse rendering, run on the Blender datasets and printed as a table.
#   LTCIR  the ltcir binary (e.g. build/bin/ltcir)
#   DATA   a folder holding the datasets sphere_tiles/ and suzanne_tiles/ (gt.glb, mesh.glb, env_train.exr,
#          env_relight.exr, transforms_{train,test,relight}.json and their frames)
#   OUT    a new folder (or one this script wrote) for every output; nothing is written elsewhere
#   render: the true material (gt.glb) under the training and relighting maps, ltcir's defaults, with each
#           surface model (--brdf gltf, principled), object PSNR against the Cycles frames (ltcir eval)
#   invert: ltcir invert with its defaults from mesh.glb and the training photographs alone, then novel views
#           (test split, the recovered light) and relighting (the relighting map), object PSNR, the material
#           against gt.glb (--truth), the solve's seconds; with each surface model
# Time on the 2-core VM: render about 3 minutes, invert 20-40 minutes (four inversions).
set -euo pipefail
[ $# -ge 3 ] || { sed -n '2,13p' "$0" >&2; exit 2; }
ltcir=$1 data=$2 out=$3 what=${4:-all}
case "$what" in render | invert | all) ;; *) echo "readme_numbers.sh: unknown part '$what'" >&2; exit 2 ;; esac
if [ -e "$out" ] && [ ! -f "$out/.readme_numbers" ]; then
  [ -d "$out" ] && [ -z "$(ls -A "$out")" ] || { echo "readme_numbers.sh: $out exists and was not written by it" >&2; exit 2; }
fi
mkdir -p "$out" && touch "$out/.readme_numbers"
psnr() { "$ltcir" eval --pred "$1" --ref "$2" | awk '$1 == "mean" { print $2 }'; }

if [ "$what" != invert ]; then
  echo "| true material (gt.glb), defaults | BRDF | test dB | relight dB | CPU s (8 test frames) |"
  echo "| --- | --- | --- | --- | --- |"
  for scene in sphere_tiles suzanne_tiles; do
    D=$data/$scene
    for brdf in gltf principled; do
      o=$out/render-$scene-$brdf
      rm -rf "$o-test" "$o-relight"
      /usr/bin/time -f "%U %S" -o "$o.time" "$ltcir" render --mesh "$D/gt.glb" --env "$D/env_train.exr" \
        --cameras "$D/transforms_test.json" --out "$o-test" --brdf $brdf --quiet > /dev/null
      "$ltcir" render --mesh "$D/gt.glb" --env "$D/env_relight.exr" --cameras "$D/transforms_relight.json" \
        --out "$o-relight" --brdf $brdf --quiet > /dev/null
      echo "| $scene | $brdf | $(psnr "$o-test" "$D/transforms_test.json") |" \
        "$(psnr "$o-relight" "$D/transforms_relight.json") | $(awk '{ printf "%.2f", $1 + $2 }' "$o.time") |"
    done
  done
  echo
fi

if [ "$what" != render ]; then
  echo "| ltcir invert, defaults | BRDF | novel dB | relight dB | base colour within 0.03 | roughness within 0.08 | metallic within 0.1 | solve s |"
  echo "| --- | --- | --- | --- | --- | --- | --- | --- |"
  for scene in sphere_tiles suzanne_tiles; do
    D=$data/$scene
    for brdf in gltf principled; do
      o=$out/invert-$scene-$brdf
      rm -rf "$o"
      "$ltcir" invert --mesh "$D/mesh.glb" --data "$D/transforms_train.json" --truth "$D/gt.glb" --brdf $brdf \
        --out "$o/inv" --quiet > "$o.txt"
      "$ltcir" relight "$o/inv" --env "$o/inv/env.exr" --cameras "$D/transforms_test.json" --out "$o/novel" \
        --brdf $brdf --quiet > /dev/null
      "$ltcir" relight "$o/inv" --env "$D/env_relight.exr" --cameras "$D/transforms_relight.json" \
        --out "$o/relit" --brdf $brdf --quiet > /dev/null
      mat=$(grep "^material vs" "$o.txt" | sed -E 's/.*base colour within 0.03 ([0-9.]+ %).*roughness within 0.08 ([0-9.]+ %).*metallic within 0.1 ([0-9.]+ %).*/\1 | \2 | \3/')
      echo "| $scene | $brdf | $(psnr "$o/novel" "$D/transforms_test.json") | $(psnr "$o/relit" "$D/transforms_relight.json") |" \
        "$mat | $(awk '$1 == "solve_seconds" { print $2 }' "$o.txt") |"
    done
  done
fi
