#!/usr/bin/env bash
# tests/targets/demo_env_check.sh LTCIR DATA OUT -- `ltcir demo --env` takes a 2:1 EXR and refuses, with exit 1
# and one stderr line naming the file once and the reason, a PNG and an EXR of another aspect (it used to
# shade under either without a word).
set -u
ltcir=$1 data=$2 out=$3
fail=0
mkdir -p "$out"
refuse() { # file, expected text
  local f=$data/$1 err rc
  err=$("$ltcir" demo --render-only --size 8 --subdiv 0 --quiet --env "$f" --out "$out" 2>&1 >/dev/null); rc=$?
  if [ $rc -ne 1 ] || [ "$(printf '%s\n' "$err" | wc -l)" -ne 1 ] || ! grep -qF -- "$2" <<<"$err" ||
     [ "$(grep -o -F -- "$f" <<<"$err" | wc -l)" -ne 1 ]; then
    echo "FAIL: --env $1: rc=$rc: $err"; fail=1
  else
    echo "ok: $err"
  fi
}
refuse gltf/BoxTextured/glTF/CesiumLogoFlat.png "not an EXR"
refuse exr/tinyexr/test/unit/regression/2by2.exr "2x2 is not 2:1"
refuse exr/openexr-images/TestImages/GammaChart.exr "800x800 is not 2:1"
if ! "$ltcir" demo --render-only --size 8 --subdiv 0 --quiet --env "$data/blender/sphere_tiles/env_train.exr" \
     --out "$out" | grep -q "demo ok"; then
  echo "FAIL: the 2:1 EXR env_train.exr was refused"; fail=1
fi
exit $fail
