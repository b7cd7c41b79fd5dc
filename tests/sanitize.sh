#!/usr/bin/env bash
# The host test suite under AddressSanitizer + UndefinedBehaviorSanitizer: the sanitizer stage of
# tests/run.sh (which calls this script), and the same thing run on its own.
#
#   bash tests/sanitize.sh [extra ctest arguments, e.g. -R badinput]
#
# Configures build/asan with -DGPSPLACE_SANITIZE=ON (every host target compiled with
# -fsanitize=address,undefined -fno-sanitize-recover=all; see below for the host side's Eigen and
# libtorch code), builds all of it and runs ctest there:
# runtime, CNN kernels and the libtorch golden and trainer tests, BADMM, GPS maths, simulator,
# link codec and controller application, HIL episodes on the host runtime and on QEMU, crafted
# bad inputs and fuzz regressions, the CLI bad-input contract.
# Any sanitizer report, leaks included, fails the test (or the build step) that triggered it.
#
# arm-none-eabi-gcc has no sanitizers: the Cortex-M4F images are taken from the release tree
# build/host (built there first if they are not) instead of being built a second time, and the
# tests whose work is all inside those images or the arm toolchain (ctest label "target", set
# with its reason in tests/*/CMakeLists.txt) are left to the release ctest. Tests that drive the
# images from host code (host-vs-QEMU bit identity, HIL on QEMU) run here. The reduced
# reproduction protocol (label "reproduction", tests/host/CMakeLists.txt) runs in the release
# ctest only. The host side's Eigen and libtorch code is built without UBSan's null and alignment
# checks, the code that runs on the Cortex-M4F with all of them (root CMakeLists.txt).
#
# Reports from uninstrumented Debian libraries that are not ours are suppressed entry by entry in
# tests/sanitizer/*.supp, each entry with its reason.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
release=build/host
build=build/asan
jobs=${GPSPLACE_BUILD_JOBS:-2}
start=$(date +%s)
mkdir -p build

# halt_on_error: the first report ends the process (with -fno-sanitize-recover=all for UBSan
# too). Leak checking is on: a leak in a test process is a failure as well. Set for the build
# too: gtest_discover_tests runs every test binary once while building.
export ASAN_OPTIONS=halt_on_error=1:abort_on_error=0:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=suppressions=$root/tests/sanitizer/lsan.supp:print_suppressions=0

firmware=()
if command -v arm-none-eabi-gcc >/dev/null; then
  if [ ! -f "$release/CMakeCache.txt" ]; then
    cmake -S . -B "$release" -DCMAKE_BUILD_TYPE=Release >"$release.configure.log" 2>&1 ||
      { cat "$release.configure.log" >&2; exit 1; }
  fi
  cmake --build "$release" -j"$jobs" --target gpsplace_firmware >"$build.firmware.log" 2>&1 ||
    { tail -n 60 "$build.firmware.log" >&2; exit 1; }
  firmware=(-DGPSPLACE_FIRMWARE_PREBUILT_DIR="$root/$release/firmware/arm/bin")
fi

# -O1, as the sanitizers' authors recommend: instrumented Eigen code compiles in about half the
# time it takes at -O3, which is most of this stage's build.
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DGPSPLACE_SANITIZE=ON "${firmware[@]}" \
  "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -DNDEBUG" "-DCMAKE_C_FLAGS_RELEASE=-O1 -DNDEBUG" \
  >"$build.configure.log" 2>&1 ||
  { cat "$build.configure.log" >&2; exit 1; }
cmake --build "$build" -j"$jobs"
built=$(date +%s)
echo "sanitizer build: $((built - start)) s"

ctest --test-dir "$build" --output-on-failure -j"$jobs" --timeout 1800 -LE "^(target|reproduction)$" "$@"
echo "sanitizer tests: $(($(date +%s) - built)) s"
