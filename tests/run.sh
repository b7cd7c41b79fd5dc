#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds host and firmware, runs ctest
# (host unit tests, golden vectors, QEMU target tests, SIL/HIL episodes).
set -euo pipefail
cd "$(dirname "$0")/.."
bash toolchain/install-deps.sh
cmake -S . -B build/host -DCMAKE_BUILD_TYPE=Release
cmake --build build/host -j2
ctest --test-dir build/host --output-on-failure -j2 --timeout 900
