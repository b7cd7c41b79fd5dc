#!/usr/bin/env bash
# The main job with the shipped default config, end to end on this machine.
set -euo pipefail
cd "$(dirname "$0")/.."
bash toolchain/install-deps.sh
cmake -S . -B build/host -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build/host -j2
./build/host/bin/gpsplace version
