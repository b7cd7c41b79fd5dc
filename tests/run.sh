#!/usr/bin/env bash
# The whole test suite, as CI runs it:
#   1. install what is missing, build host and firmware (release), run ctest: host unit tests,
#      golden vectors, the Cortex-M4F suite and bit-identity checks in QEMU, SIL and HIL
#      episodes, bad-input contract, the reduced reproduction protocol;
#   2. the libFuzzer harnesses (blob loader + executor + CNN, loop sensor frames, link decoder),
#      GPSPLACE_FUZZ_SECONDS each (default 20);
#   3. the host suite again under AddressSanitizer + UndefinedBehaviorSanitizer (build/asan),
#      without the reduced reproduction run (dozens of training processes; its code paths are
#      covered by the other tests).
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
bash toolchain/install-deps.sh
cmake -S . -B build/host -DCMAKE_BUILD_TYPE=Release
cmake --build build/host -j2
echo "release build: $(( $(date +%s) - start )) s"
ctest --test-dir build/host --output-on-failure -j2 --timeout 1500
echo "release tests done: $(( $(date +%s) - start )) s"
bash tests/fuzz/run_fuzzers.sh "${GPSPLACE_FUZZ_SECONDS:-20}"
echo "fuzzing done: $(( $(date +%s) - start )) s"
bash tests/sanitize.sh -E 'host\.reproduce_quick'
echo "sanitizer suite done: $(( $(date +%s) - start )) s"
