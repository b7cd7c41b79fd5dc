#!/usr/bin/env bash
# The host test suite under AddressSanitizer + UndefinedBehaviorSanitizer: configures build/asan
# with -DGPSPLACE_SANITIZE=ON (every host target compiled with -fsanitize=address,undefined
# -fno-sanitize-recover=all), builds it and runs ctest there. Any sanitizer report fails the
# test that triggered it.
#
# The Cortex-M4F images are built as in the release build (arm-none-eabi-gcc has no
# sanitizers, so they are not instrumented) and their QEMU tests run too: the host side that
# drives QEMU and compares results is instrumented. Nothing is excluded.
#
#   bash tests/sanitize.sh [extra ctest arguments, e.g. -R badinput]
set -euo pipefail
cd "$(dirname "$0")/.."
build=build/asan
jobs=${GPSPLACE_BUILD_JOBS:-2}
start=$(date +%s)
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DGPSPLACE_SANITIZE=ON \
  >"$build.configure.log" 2>&1 ||
  { cat "$build.configure.log" >&2; exit 1; }
cmake --build "$build" -j"$jobs"
built=$(date +%s)
echo "sanitizer build: $((built - start)) s"

# halt_on_error: the first report ends the test (with -fno-sanitize-recover=all for UBSan too).
# Leak checking is on: a leak in a test process is a failure as well.
export ASAN_OPTIONS=${ASAN_OPTIONS:-halt_on_error=1:abort_on_error=0:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
ctest --test-dir "$build" --output-on-failure -j"$jobs" --timeout 1800 "$@"
echo "sanitizer tests: $(($(date +%s) - built)) s"
