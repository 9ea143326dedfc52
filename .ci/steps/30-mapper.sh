#!/usr/bin/env bash
# .ci/steps/30-mapper.sh -- the LTC mapper's command-line paths on the default build: one lobe from
# each back end, the accuracy report in a reduced setting, and a seconds-long training run that writes and
# re-reads a weights file. Seconds in total.
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=build/bin
out=build/ci-mapper
mkdir -p "$out"
"$bin"/ltcir mapper --theta 30 --roughness 0.5 | grep -q '^M_22 '
"$bin"/ltcir mapper --theta 30 --roughness 0.5 --lut | grep -q '^fresnel_b '
"$bin"/ltcir mapper-report --samples 2048 --threads 2 --quiet
"$bin"/ltcir fit-mapper --seed 3 --rows 6 --cols 6 --hidden 8 --distill-epochs 200 --lobe-epochs 20 --lobe-samples 32 \
  --threads 2 --quiet --out "$out/tiny.ltcmlp"
"$bin"/ltcir mapper --theta 45 --roughness 0.3 --weights "$out/tiny.ltcmlp" | grep -q '^theta_t '
"$bin"/ltcir-bench mapper
