#!/usr/bin/env bash
# scripts/invert_report.sh LTCIR DATASET OUT [ltcir invert options...] -- one inversion measured as docs/invert.md
# reports it: `ltcir invert` of DATASET/transforms_train.json (with --truth DATASET/gt.glb when it exists), novel
# views (the recovered light, DATASET/transforms_test.json) and relighting (DATASET/env_relight.exr,
# transforms_relight.json) rendered by `ltcir relight` and scored by `ltcir eval` on object pixels; prints one
# summary line: seconds, training PSNR, novel and relit raw PSNR (scale-aligned in brackets), the material errors.
# Options after OUT go to `ltcir invert` (e.g. --shadows off, --brdf principled); relight uses the same --brdf.
set -eu
ltcir=$1 data=$2 out=$3
shift 3
brdf=gltf
args=("$@")
for ((i = 0; i < ${#args[@]}; i++)); do [ "${args[$i]}" = "--brdf" ] && brdf=${args[$((i + 1))]}; done
truth=()
[ -f "$data/gt.glb" ] && truth=(--truth "$data/gt.glb")
[ -f "$data/env_train.exr" ] && truth+=(--truth-env "$data/env_train.exr")
mkdir -p "$out"
t0=$(date +%s.%N)
"$ltcir" invert --mesh "$data/mesh.glb" --data "$data/transforms_train.json" --out "$out/inv" --quiet --force \
  "${truth[@]}" "$@" > "$out/invert.txt"
t1=$(date +%s.%N)
"$ltcir" relight "$out/inv" --env "$out/inv/env.exr" --cameras "$data/transforms_test.json" --out "$out/novel" \
  --light-level 4 --brdf "$brdf" --quiet --force > /dev/null
"$ltcir" relight "$out/inv" --env "$data/env_relight.exr" --cameras "$data/transforms_relight.json" \
  --out "$out/relit" --light-budget 1280 --brdf "$brdf" --quiet --force > /dev/null
"$ltcir" eval --pred "$out/novel" --ref "$data/transforms_test.json" > "$out/eval_novel.txt"
"$ltcir" eval --pred "$out/relit" --ref "$data/transforms_relight.json" > "$out/eval_relit.txt"
mean() { awk '$1 == "mean" { print $2 " (" $5 ")" }' "$1"; }
mat=$(sed -n 's/^material vs [^:]*: //p' "$out/invert.txt")
light=$(sed -n 's/^light vs [^:]*: //p' "$out/invert.txt")
printf '%s: %.0f s, train %s dB, novel %s dB, relit %s dB; %s%s\n' "$out" "$(echo "$t1 - $t0" | bc)" \
  "$(awk '$1 == "final_psnr" { print $2 }' "$out/invert.txt")" "$(mean "$out/eval_novel.txt")" \
  "$(mean "$out/eval_relit.txt")" "$mat" "${light:+; light: $light}"
