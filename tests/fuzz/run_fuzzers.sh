#!/usr/bin/env bash
# Builds the libFuzzer harnesses with clang into build/fuzz and runs each for DURATION seconds
# (default 30) on a corpus seeded from valid inputs (make_seeds), the committed regression
# inputs (tests/fuzz/regressions/<harness>/) and what earlier runs found (build/fuzz/corpus/).
# Prints executions per second and in total per harness; exits non-zero on any finding (crash,
# sanitizer report, leak, timeout, out-of-memory) and leaves the reproducer in
# build/fuzz/artifacts/<harness>/.
#
#   bash tests/fuzz/run_fuzzers.sh [DURATION] [HARNESS...]
set -euo pipefail
cd "$(dirname "$0")/../.."
duration=${1:-30}
shift || true
root=$PWD
build=$root/build/fuzz
jobs=${GPSPLACE_FUZZ_BUILD_JOBS:-2}

cxx=$(command -v clang++-14 || command -v clang++ || true)
cc=$(command -v clang-14 || command -v clang || true)
if [[ -z $cxx || -z $cc ]]; then
  echo "run_fuzzers.sh: clang is not installed (apt-get install clang libclang-rt-14-dev)" >&2
  exit 2
fi

build_start=$(date +%s)
cmake -S tests/fuzz -B "$build" -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_C_COMPILER="$cc" >"$build.configure.log" 2>&1 ||
  { cat "$build.configure.log" >&2; exit 1; }
cmake --build "$build" -j"$jobs" >"$build.build.log" 2>&1 || { tail -n 60 "$build.build.log" >&2; exit 1; }
echo "fuzz build: $(( $(date +%s) - build_start )) s"

seeds=$build/seeds
rm -rf "$seeds"
mkdir -p "$seeds"/{blob,loop,link}
"$build/make_seeds" "$seeds" >"$build/make_seeds.log"

if [[ $# -gt 0 ]]; then
  harnesses=("$@")
else
  mapfile -t harnesses <"$build/harnesses.txt"
fi

# Harness -> seed folder (and regression folder) name.
seed_dir() {
  case $1 in
    fuzz_blob_loader) echo blob ;;
    fuzz_loop_sensor) echo loop ;;
    fuzz_link_decoder) echo link ;;
    *) echo "$1" ;;
  esac
}

status=0
summary=()
for h in "${harnesses[@]}"; do
  [[ -n $h ]] || continue
  kind=$(seed_dir "$h")
  corpus=$build/corpus/$h
  artifacts=$build/artifacts/$h
  rm -rf "$artifacts"
  mkdir -p "$corpus" "$artifacts"
  inputs=("$corpus" "$seeds/$kind")
  [[ -d tests/fuzz/regressions/$kind ]] && inputs+=("$root/tests/fuzz/regressions/$kind")
  log=$build/$h.log
  set +e
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$build/$h" -max_total_time="$duration" -max_len=16384 -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$artifacts/" "${inputs[@]}" >"$log" 2>&1
  rc=$?
  set -e
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -n 1 | cut -d' ' -f2 || true)
  found=$(find "$artifacts" -type f | wc -l)
  line=$(printf '%-20s %6s s  %10s execs  %8s exec/s  cov %6s  corpus %5s  findings %s' "$h" "$duration" \
         "${execs:-?}" "${rate:-?}" "${cov:-?}" "$(find "$corpus" -type f | wc -l)" "$found")
  summary+=("$line")
  if [[ $rc -ne 0 || $found -ne 0 ]]; then
    status=1
    echo "FINDING in $h (exit $rc): reproducer(s) in $artifacts, log $log" >&2
    grep -m 20 -E 'ERROR|invariant failed|runtime error|SUMMARY' "$log" >&2 || tail -n 30 "$log" >&2
  fi
done

echo "harness              duration       total execs     exec/s"
printf '%s\n' "${summary[@]}"
exit $status
