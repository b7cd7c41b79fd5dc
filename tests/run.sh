#!/usr/bin/env bash
# The whole test suite, as CI runs it:
#   1. install what is missing, build host and firmware (release);
#   2. the libFuzzer harnesses (blob loader + executor + CNN, loop sensor frames, link decoder),
#      GPSPLACE_FUZZ_SECONDS each (default 20), failing on any finding;
#   3. under AddressSanitizer + UndefinedBehaviorSanitizer (build/asan): every test binary that
#      parses untrusted bytes or runs the runtime and the simulator — runtime, CNN kernels and
#      sections, link codec and controller application, crafted bad inputs and fuzz regressions,
#      GPS maths, simulator. (`bash tests/sanitize.sh` runs the entire ctest suite under the
#      sanitizers, including the libtorch trainer tests; it takes too long for every CI run.)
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

sanitized=(runtime_tests cnn_runtime_tests hil_unit_tests test_badinput gps_tests test_sim)
cmake -S . -B build/asan -DCMAKE_BUILD_TYPE=Release -DGPSPLACE_SANITIZE=ON >/dev/null
cmake --build build/asan -j2 --target "${sanitized[@]}"
export ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
for t in "${sanitized[@]}"; do
  bin=$(find build/asan/tests -type f -name "$t" -perm -u+x | head -n 1)
  [ -n "$bin" ] || { echo "sanitizer test binary $t not found" >&2; exit 1; }
  (cd "$(dirname "$bin")" && "./$t" --gtest_brief=1)
done
elapsed "sanitizer tests done"

ctest --test-dir build/host --output-on-failure -j2 --timeout 1500
elapsed "release tests done"
