#!/usr/bin/env bash
# cmake/cortex-m/run-qemu.sh MACHINE ELF [ARGS...]
# Runs a bare-metal ltcir program on QEMU's model of an Arm MPS2 board with semihosting: the program's
# stdout/stderr go to ours, its argv comes from ARGS, and its exit status becomes ours (faults exit with 3).
set -euo pipefail
machine=$1 elf=$2
shift 2
cfg="enable=on,target=native,arg=$(basename "$elf")"
for a in "$@"; do cfg="$cfg,arg=${a//,/,,}"; done
exec timeout 600 qemu-system-arm -M "$machine" -nographic -monitor none -serial none \
  -semihosting-config "$cfg" -kernel "$elf"
