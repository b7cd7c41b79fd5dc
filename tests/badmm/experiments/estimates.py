#!/usr/bin/env python3
"""Does the network's target estimate hold as the peg comes over the hole?

    estimates.py RUN_DIR [ITERATION]

Reads RUN_DIR/estimates.csv (written by `gpsplace train` with cnn.pose_regression: the sampling
network's target estimate on every control step's image of each condition's noiseless controller
and CNN runs, RMS per axis in cm, beside the peg's reference points' mean offset from their
targets in that state). For one iteration (default: the last) it prints, per condition and run:
  - the estimate on the first image (the arm far from the target) and on the last;
  - the worst estimate and its step;
  - the mean estimate over the steps with the peg over the hole's mouth (within 2 cm of its axis
    and less than 10 cm above its bottom, where the arm hides most of the block) and over the
    other steps;
  - the peg's lateral offset and height above the hole's bottom (cm) at the last state.
"""
import csv
import math
import sys

OVER_HOLE_LATERAL_CM = 2.0
OVER_HOLE_HEIGHT_CM = 10.0


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    with open(sys.argv[1] + "/estimates.csv") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(sys.argv[1] + "/estimates.csv: no rows")
    iteration = int(sys.argv[2]) if len(sys.argv) == 3 else max(int(r["iteration"]) for r in rows)
    runs = {}
    for r in rows:
        if int(r["iteration"]) == iteration:
            runs.setdefault((int(r["condition"]), r["method"]), []).append(r)
    if not runs:
        sys.exit(f"no rows for iteration {iteration}")
    print(f"iteration {iteration}: estimate RMS per axis (cm); peg over the hole = within "
          f"{OVER_HOLE_LATERAL_CM} cm of its axis, below {OVER_HOLE_HEIGHT_CM} cm")
    print("cond method     first  last  worst(t)    over-hole  elsewhere  | end lateral  dz")
    for (condition, method), steps in sorted(runs.items()):
        steps.sort(key=lambda r: int(r["t"]))
        est = [float(r["estimate_cm"]) for r in steps]
        lateral = [math.hypot(float(r["dx_cm"]), float(r["dy_cm"])) for r in steps]
        height = [float(r["dz_cm"]) for r in steps]
        is_over = [la < OVER_HOLE_LATERAL_CM and h < OVER_HOLE_HEIGHT_CM for la, h in zip(lateral, height)]
        over = [e for e, o in zip(est, is_over) if o]
        other = [e for e, o in zip(est, is_over) if not o]
        worst = max(range(len(est)), key=lambda t: est[t])

        def mean(values):
            return f"{sum(values) / len(values):5.2f} ({len(values):2d})" if values else "   -      "

        print(f"{condition:4d} {method:10s} {est[0]:5.2f} {est[-1]:5.2f} {est[worst]:5.2f}({worst:2d})  "
              f"{mean(over)} {mean(other)} | {lateral[-1]:7.2f} {height[-1]:6.2f}")


if __name__ == "__main__":
    main()
