#!/usr/bin/env bash
# The main job with the shipped default config, end to end on this machine:
#   1. install what is missing, configure and build (host tools and the Cortex-M4F firmware);
#   2. train the peg-insertion controllers (host/configs/peg.yaml) → runs/peg/controller.blob;
#   3. evaluate the blob on the simulated arm through the host runtime (SIL);
#   4. run each position through the Cortex-M4F firmware in QEMU against the simulator (HIL):
#      the placement errors equal step 3's, since the setpoints are bit-identical.
set -euo pipefail
cd "$(dirname "$0")/.."
bash toolchain/install-deps.sh
cmake -S . -B build/host -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build/host -j2
bin=build/host/bin/gpsplace
out=${GPSPLACE_RUN_DIR:-runs/peg}

echo "== train: peg insertion, 4 target positions (host/configs/peg.yaml)"
"$bin" train --config host/configs/peg.yaml --out "$out"
"$bin" inspect "$out/controller.blob"

echo "== eval: 5 noise-free runs per position, host runtime against the ODE arm"
"$bin" eval --blob "$out/controller.blob" --config host/configs/peg.yaml --runs 5

echo "== hil: the Cortex-M4F firmware in QEMU controls the simulated arm over the link"
for c in 0 1 2 3; do
  "$bin" hil --blob "$out/controller.blob" --config host/configs/peg.yaml --condition "$c" --runtime qemu --json
done
