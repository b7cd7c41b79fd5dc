#!/usr/bin/env bash
# Prints the target's numbers: instructions per operation under qemu -icount shift=0
# (tests/runtime/target/bench_main.cpp) and flash/RAM sizes of every image.
#   bash tests/runtime/target/report.sh build/host/firmware/arm/bin
set -euo pipefail
dir="${1:?usage: report.sh IMAGE_DIR}"
command -v qemu-system-arm >/dev/null || { echo "qemu-system-arm not found in PATH" >&2; exit 1; }
echo "== instructions per operation (qemu-system-arm -icount shift=0, mps2-an386)"
timeout 300 qemu-system-arm -machine mps2-an386 -nographic -monitor none -serial none \
  -semihosting-config enable=on,target=native -icount shift=0 \
  -kernel "$dir/gpsplace_bench.elf" 2>&1
echo "== image sizes (arm-none-eabi-size; flash = text + data, RAM = data + bss)"
arm-none-eabi-size "$dir"/gpsplace_replay.elf "$dir"/gpsplace_target_tests.elf "$dir"/gpsplace_bench.elf
