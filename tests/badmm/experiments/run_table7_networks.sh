#!/usr/bin/env bash
# Table VII (run_table7.sh) for every network of a run trained with `gpsplace train
# --keep-networks`: OUT_DIR/iteration_<ii>/ per network pair of RUN_DIR/networks/, and
# OUT_DIR/networks.csv with one row per iteration and format: the successes at the 4 training
# vertices and at the 5 test points (5 runs each) and their mean placement errors (cm). Which
# network a selection rule deploys can then be judged against every network the run had.
# Usage: run_table7_networks.sh BUILD_BIN_DIR CONFIG RUN_DIR OUT_DIR
set -euo pipefail
bin=$1 config=$2 run=$3 out=$4
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
echo "iteration,quant,train_successes,train_runs,train_mean_error_cm,test_successes,test_runs,test_mean_error_cm" \
    > "$out/networks.csv"
found=0
for float_blob in "$run"/networks/iteration_[0-9][0-9].blob; do
  [ -e "$float_blob" ] || continue
  found=1
  name=$(basename "$float_blob" .blob)
  int8_blob="$run/networks/${name}_int8.blob"
  "$here/run_table7.sh" "$bin" "$config" "$run" "$out/$name" "$float_blob" "$int8_blob" > /dev/null
  python3 - "$out/$name/table7.csv" "${name#iteration_}" >> "$out/networks.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
for quant in ("float", "int8"):
    cells = [str(int(sys.argv[2]))]
    for name in ("train", "test"):
        rs = [r for r in rows if r["quant"] == quant and r["set"] == name]
        runs = sum(int(r["runs"]) for r in rs)
        cells += [str(sum(int(r["successes"]) for r in rs)), str(runs),
                  "%.3f" % (sum(float(r["mean_error_cm"]) * int(r["runs"]) for r in rs) / runs)]
    print(",".join([cells[0], quant] + cells[1:]))
PY
done
if [ "$found" = 0 ]; then
  echo "run_table7_networks.sh: no $run/networks/iteration_<ii>.blob (train with --keep-networks)" >&2
  exit 2
fi
cat "$out/networks.csv"
