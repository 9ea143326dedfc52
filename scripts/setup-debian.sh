#!/usr/bin/env bash
# scripts/setup-debian.sh [--all]
# Installs the Debian 12 packages ltcir needs that are missing (and nothing when all are there).
#   default: compilers, CMake, and the plugins' libraries (OpenEXR, Draco, tinygltf, nlohmann-json, stb,
#            cJSON, libpng, libjpeg-turbo, tinyobjloader)
#   --all:   also clang's sanitizer/fuzzer runtime, the cross toolchains (AArch64, Cortex-M, s390x) and
#            qemu-user / qemu-system-arm to run their tests, Blender (its glTF importer reads the .glb
#            files ltcir writes) and Embree 3 (the speed anchor of `ltcir-bench bvh`, optional) -- what CI uses
set -euo pipefail
pkgs=(build-essential cmake ninja-build pkg-config
      libopenexr-dev libdraco-dev libtinygltf-dev nlohmann-json3-dev libstb-dev libcjson-dev libpng-dev
      libjpeg-dev libtinyobjloader-dev)
if [ "${1:-}" = "--all" ]; then
  pkgs+=(clang libclang-rt-14-dev qemu-user qemu-system-arm
         gcc-aarch64-linux-gnu libc6-dev-arm64-cross
         gcc-arm-none-eabi libnewlib-arm-none-eabi
         gcc-s390x-linux-gnu libc6-dev-s390x-cross
         blender python3-numpy
         libembree-dev)
fi
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup-debian: all ${#pkgs[@]} packages present"
  exit 0
fi
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
echo "setup-debian: installing ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
