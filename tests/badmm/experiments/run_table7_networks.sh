#!/usr/bin/env bash
# Table VII (run_table7.sh) for every network of a run trained with `gpsplace train
# --keep-networks`: OUT_DIR/iteration_<ii>/ per network pair of RUN_DIR/networks/, and
# OUT_DIR/networks.csv with one row per iteration and format: the successes at the 4 training
# vertices and at the 5 test points (5 runs each) and their mean placement errors (cm). Which
# network a selection rule deploys can then be judged against every network the run had.
# With INSIDE_TARGETS (a --targets file for `gpsplace eval`), each network also runs once without
# noise at those targets (OUT_DIR/iteration_<ii>/inside_<quant>.json; columns inside_*): targets
# inside the square other than the test points, for judging a selection rule that uses them
# (cnn.selection_targets). selection_rules.py OUT_DIR... prints what each rule would deploy.
# Usage: run_table7_networks.sh BUILD_BIN_DIR CONFIG RUN_DIR OUT_DIR [INSIDE_TARGETS]
set -euo pipefail
bin=$1 config=$2 run=$3 out=$4 inside=${5:-}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
echo "iteration,quant,train_successes,train_runs,train_mean_error_cm,test_successes,test_runs,test_mean_error_cm,inside_successes,inside_runs,inside_mean_error_cm" \
    > "$out/networks.csv"
found=0
for float_blob in "$run"/networks/iteration_[0-9][0-9].blob; do
  [ -e "$float_blob" ] || continue
  found=1
  name=$(basename "$float_blob" .blob)
  int8_blob="$run/networks/${name}_int8.blob"
  "$here/run_table7.sh" "$bin" "$config" "$run" "$out/$name" "$float_blob" "$int8_blob" > /dev/null
  if [ -n "$inside" ]; then
    "$bin/gpsplace" eval --blob "$float_blob" --config "$config" --policy cnn --quant float --targets "$inside" \
        --json > "$out/$name/inside_float.json"
    "$bin/gpsplace" eval --blob "$int8_blob" --config "$config" --policy cnn --quant int8 --targets "$inside" \
        --json > "$out/$name/inside_int8.json"
  fi
  python3 - "$out/$name" "${name#iteration_}" >> "$out/networks.csv" <<'PY'
import csv, json, os, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/table7.csv")))
for quant in ("float", "int8"):
    cells = [str(int(sys.argv[2]))]
    for name in ("train", "test"):
        rs = [r for r in rows if r["quant"] == quant and r["set"] == name]
        runs = sum(int(r["runs"]) for r in rs)
        cells += [str(sum(int(r["successes"]) for r in rs)), str(runs),
                  "%.3f" % (sum(float(r["mean_error_cm"]) * int(r["runs"]) for r in rs) / runs)]
    inside = "%s/inside_%s.json" % (sys.argv[1], quant)
    if os.path.exists(inside):
        runs = json.load(open(inside))["runs"]
        cells += [str(sum(r["success"] for r in runs)), str(len(runs)),
                  "%.3f" % (sum(r["placement_error_cm"] for r in runs) / len(runs))]
    else:
        cells += ["", "0", ""]
    print(",".join([cells[0], quant] + cells[1:]))
PY
done
if [ "$found" = 0 ]; then
  echo "run_table7_networks.sh: no $run/networks/iteration_<ii>.blob (train with --keep-networks)" >&2
  exit 2
fi
cat "$out/networks.csv"
