#!/usr/bin/env python3
"""Where the peg goes at each training vertex: the blob's controllers against its float CNN.

    object_paths.py BIN CONFIG RUN_DIR [OUT_DIR]

Runs `gpsplace eval --object-trace` once per condition for `--policy lg` and `--policy cnn`
(noise-free, so one run is the run) and prints, per condition and policy:
  - the step at which the peg first comes within 5.5 cm of the hole's bottom (the block's top is
    at the hole's depth, 5 cm: from there on the peg is on the block or in the hole), and the
    reference points' lateral offset from their targets there (cm);
  - where the run ends: lateral offset, height above the bottom and distance (cm).
OUT_DIR (default RUN_DIR/object_paths) keeps the CSV traces.
"""
import os
import subprocess
import sys

import numpy as np

LANDING_HEIGHT_CM = 5.5  # the hole is 5 cm deep


def trace(binary, config, blob, policy, condition, path):
    subprocess.run([os.path.join(binary, "gpsplace"), "eval", "--blob", blob, "--config", config, "--policy",
                    policy, "--condition", str(condition), "--runs", "1", "--json", "--object-trace", path],
                   check=True, capture_output=True)
    rows = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return rows[:, 3:7]  # dx, dy, dz, distance (cm) per state


def describe(path_cm):
    lateral = np.hypot(path_cm[:, 0], path_cm[:, 1])
    height = path_cm[:, 2]
    low = np.nonzero(height <= LANDING_HEIGHT_CM)[0]
    landing = f"lands t={low[0]:2d} lat {lateral[low[0]]:4.1f}" if low.size else "never lands      "
    return f"{landing} | end lat {lateral[-1]:4.2f} dz {height[-1]:4.2f} d {path_cm[-1, 3]:4.2f}"


def main():
    if len(sys.argv) not in (4, 5):
        sys.exit(__doc__)
    binary, config, run = sys.argv[1:4]
    out = sys.argv[4] if len(sys.argv) == 5 else os.path.join(run, "object_paths")
    os.makedirs(out, exist_ok=True)
    blob = os.path.join(run, "policy.blob")
    for condition in range(4):
        parts = []
        for policy in ("lg", "cnn"):
            path = trace(binary, config, blob, policy, condition, os.path.join(out, f"c{condition}_{policy}.csv"))
            parts.append(f"{policy:3s} {describe(path)}")
        print(f"condition {condition}: " + " || ".join(parts))


if __name__ == "__main__":
    main()
