#!/usr/bin/env python3
"""What each network-selection rule would deploy, over runs judged by run_table7_networks.sh.

Usage: selection_rules.py OUT_DIR...   (each OUT_DIR holds networks.csv of one run)

Every rule scores each network of a run by some of its noiseless runs, chooses the best earlier
network unless the last scores as well (the trainer's tie rule, host/train/badmm_trainer.cpp),
and is judged by Table VII of the network it chose. Training vertices and inside targets are
what a run may use; the test points' row is the best any rule could do, not a rule. A Table VII
point's five runs repeat one noiseless run, so a point counts as successes // 5.
"""
import csv
import sys


def load(out_dir):
    nets = {}
    for r in csv.DictReader(open(out_dir + "/networks.csv")):
        n = nets.setdefault(int(r["iteration"]), {})
        q = r["quant"]
        for part in ("train", "test", "inside"):
            runs = int(r[part + "_runs"] or 0)
            n[q + "_" + part] = int(r[part + "_successes"]) // (5 if part != "inside" else 1) if runs else 0
            n[q + "_" + part + "_cm"] = float(r[part + "_mean_error_cm"]) if runs else 0.0
            n[q + "_" + part + "_runs"] = runs // (5 if part != "inside" else 1)
    return nets


def record(n, parts):
    """(placements, -mean distance) over the named runs, e.g. ("float_train", "int8_train")."""
    placed = sum(n[p] for p in parts)
    runs = sum(n[p + "_runs"] for p in parts)
    mean = sum(n[p + "_cm"] * n[p + "_runs"] for p in parts) / max(1, runs)
    return (placed, -mean)


def choose(nets, key):
    its = sorted(nets)
    best = None
    for it in its[:-1]:
        if best is None or key(nets[it]) > key(nets[best]):
            best = it
    return best if best is not None and key(nets[best]) > key(nets[its[-1]]) else its[-1]


RULES = [
    ("the last network", None),
    ("float vertex runs (best_training_runs)", ("float_train",)),
    ("float and int8 vertex runs (best_float_and_int8_runs)", ("float_train", "int8_train")),
    ("float vertex and inside runs", ("float_train", "float_inside")),
    ("float and int8 vertex and inside runs", ("float_train", "int8_train", "float_inside", "int8_inside")),
    ("Table VII's own runs (not a rule: the most any rule could place)", ("float_train", "int8_train", "float_test", "int8_test")),
]


def main():
    runs = [(d, load(d)) for d in sys.argv[1:]]
    if not runs:
        sys.exit(__doc__)
    print("| rule | networks chosen | float train / test | int8 train / test | runs meeting the goal in both |")
    print("|---|---|---|---|---|")
    for name, parts in RULES:
        total = [0, 0, 0, 0]
        goal = 0
        chosen = []
        for _, nets in runs:
            it = max(nets) if parts is None else choose(nets, lambda n: record(n, parts))
            n = nets[it]
            chosen.append(str(it))
            v = [n["float_train"], n["float_test"], n["int8_train"], n["int8_test"]]
            total = [a + b for a, b in zip(total, v)]
            goal += v == [4, 5, 4, 5]
        k = len(runs)
        print("| %s | %s | %d/%d, %d/%d | %d/%d, %d/%d | %d of %d |" % (
            name, ", ".join(chosen), 5 * total[0], 20 * k, 5 * total[1], 25 * k, 5 * total[2], 20 * k,
            5 * total[3], 25 * k, goal, k))


if __name__ == "__main__":
    main()
