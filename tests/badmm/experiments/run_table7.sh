#!/usr/bin/env bash
# Table VII protocol on one trained run: the CNN (float and int8) noise-free at the 4 training
# vertices of the 20 cm square and at 5 seeded interior test points, 5 runs each; and the
# blob's controllers at the vertices (rows "controllers").
# Usage: run_table7.sh BUILD_BIN_DIR CONFIG RUN_DIR OUT_DIR [FLOAT_BLOB INT8_BLOB]
# (the blobs default to RUN_DIR/policy.blob and RUN_DIR/policy_int8.blob; `gpsplace train
# --keep-networks` leaves every iteration's pair in RUN_DIR/networks/)
set -euo pipefail
bin=$1 config=$2 run=$3 out=$4
float_blob=${5:-$run/policy.blob} int8_blob=${6:-$run/policy_int8.blob}
mkdir -p "$out"
python3 - "$out/test_points.txt" <<'PY'
import random, sys
random.seed(7)  # the 5 interior points of the square centred at (-0.70, -0.16, 0.17), side 0.20 m
with open(sys.argv[1], "w") as f:
    f.write("# 5 interior points of the 20 cm CNN square (python random.seed(7)), m\n")
    for _ in range(5):
        f.write("%.4f, %.4f, 0.1700\n" % (-0.70 + random.uniform(-0.1, 0.1), -0.16 + random.uniform(-0.1, 0.1)))
PY
echo "quant,set,point,runs,successes,mean_error_cm" > "$out/table7.csv"
for quant in float int8; do
  blob=$float_blob
  [ "$quant" = int8 ] && blob=$int8_blob
  "$bin/gpsplace" eval --blob "$blob" --config "$config" --policy cnn --quant "$quant" --runs 5 --json > "$out/train_$quant.json"
  "$bin/gpsplace" eval --blob "$blob" --config "$config" --policy cnn --quant "$quant" --runs 5 \
      --targets "$out/test_points.txt" --json > "$out/test_$quant.json"
  python3 - "$out" "$quant" >> "$out/table7.csv" <<'PY'
import json, sys
out, quant = sys.argv[1], sys.argv[2]
for name in ("train", "test"):
    runs = json.load(open("%s/%s_%s.json" % (out, name, quant)))["runs"]
    for p in range(len(runs) // 5):
        rs = runs[5 * p:5 * p + 5]
        print("%s,%s,%d,5,%d,%.3f" % (quant, name, p + 1, sum(r["success"] for r in rs),
                                     sum(r["placement_error_cm"] for r in rs) / 5))
PY
done
# The blob's own controllers (the last trajectory step's, which no round sampled) at the same
# vertices: whether a vertex the CNN misses is one its controller misses too.
"$bin/gpsplace" eval --blob "$float_blob" --config "$config" --policy lg --runs 5 --json \
    > "$out/train_controllers.json"
python3 - "$out" >> "$out/table7.csv" <<'PY'
import json, sys
runs = json.load(open("%s/train_controllers.json" % sys.argv[1]))["runs"]
for p in range(len(runs) // 5):
    rs = runs[5 * p:5 * p + 5]
    print("controllers,train,%d,5,%d,%.3f" % (p + 1, sum(r["success"] for r in rs),
                                           sum(r["placement_error_cm"] for r in rs) / 5))
PY
cat "$out/table7.csv"
