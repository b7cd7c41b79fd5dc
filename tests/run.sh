#!/usr/bin/env bash
# The whole test suite, as CI runs it:
#   1. install what is missing, build host and firmware (release);
#   2. the libFuzzer harnesses (blob loader + executor + CNN, loop sensor frames, link decoder),
#      GPSPLACE_FUZZ_SECONDS each (default 20), failing on any finding;
#   3. the host ctest suite under AddressSanitizer + UndefinedBehaviorSanitizer, leak
#      checking on (tests/sanitize.sh: build/asan, the release tree's Cortex-M4F images; only the
#      tests whose work is all inside those images, and the reduced reproduction protocol, are
#      left to step 4);
#   4. ctest on the release build: unit tests, golden vectors, the Cortex-M4F suite and
#      bit-identity checks in QEMU, SIL and HIL episodes, bad-input contract, the reduced
#      reproduction protocol.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
elapsed() { echo "[$(( $(date +%s) - start )) s] $*"; }
bash toolchain/install-deps.sh
cmake -S . -B build/host -DCMAKE_BUILD_TYPE=Release
cmake --build build/host -j2
elapsed "release build done"

bash tests/fuzz/run_fuzzers.sh "${GPSPLACE_FUZZ_SECONDS:-20}"
elapsed "fuzzing done"

bash tests/sanitize.sh
elapsed "sanitizer stage done"

ctest --test-dir build/host --output-on-failure -j2 --timeout 1500
elapsed "release tests done"
