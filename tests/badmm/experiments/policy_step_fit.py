#!/usr/bin/env python3
"""What a time-invariant network can fit of one BADMM policy step's targets.

Reads a policy-step dump (`gpsplace train --dump DIR`: DIR/itr_<iii>/policy_step, the format of
host/train/policy_step_dump.hpp) and fits the controllers' mean actions (rad, unweighted, as
log.csv's policy_action_rms) from the robot state alone — no images — with:
  - one linear map of the state for every state (time-invariant, as the network is),
  - one linear map per time step shared by the conditions (what a time input could buy),
  - one-hidden-layer ReLU networks of several widths (FC2 of Table I is 20), with and without
    the time step as a one-hot input, trained by Adam with a cosine step size.
The peg's points (x[12:21]) are taken against their target, estimated per condition as the
mean of the noiseless samples' last points (the controllers end 0.1-1 cm from it), as
`cnn.robot_input: target_relative` does with the network's own estimate. For perturbed states
(`cnn.perturbed_states`) it also reports how consistent the controllers' response to the
perturbation is: the action change against the nominal state's, fitted by one linear map of the
state change for all conditions and times, and one per time step.

numpy only. Prints a table; with --csv FILE appends rows (dump or --label, model, residual_rms, target_rms).
  /usr/bin/python3 tests/badmm/experiments/policy_step_fit.py DIR/itr_008/policy_step [--widths 20,64,256]
"""
import argparse
import os

import numpy as np


def load(step_dir):
    d = {k: np.load(os.path.join(step_dir, k + ".npy"))
         for k in ("joint_info", "target_action", "condition", "time_step", "sample", "perturbed")}
    for k in ("condition", "time_step", "sample", "perturbed"):
        d[k] = d[k].astype(int)
    return d


def relative_state(d, point_begin=12, point_end=21):
    x, c, t, p = d["joint_info"].copy(), d["condition"], d["time_step"], d["perturbed"]
    last = t.max()
    for m in np.unique(c):
        nominal_end = (c == m) & (t == last) & (p == 0)
        if nominal_end.any():
            x[c == m, point_begin:point_end] -= x[nominal_end, point_begin:point_end].mean(0)
    return (x - x.mean(0)) / (x.std(0) + 1e-9)


def rms(e):
    return float(np.sqrt(np.mean(e ** 2)))


def linear_residual(features, targets):
    a = np.hstack([features, np.ones((len(features), 1))])
    w, *_ = np.linalg.lstsq(a, targets, rcond=None)
    return a @ w - targets


def grouped_linear_residual(features, targets, groups, ridge=1e-3):
    out = np.zeros_like(targets)
    for g in np.unique(groups):
        sel = groups == g
        a = np.hstack([features[sel], np.ones((sel.sum(), 1))])
        w = np.linalg.solve(a.T @ a + ridge * np.eye(a.shape[1]), a.T @ targets[sel])
        out[sel] = a @ w - targets[sel]
    return out


def mlp_residual(features, targets, hidden, steps=6000, lr=3e-3, batch=64, seed=0):
    rng = np.random.default_rng(seed)
    n, k = features.shape
    params = [rng.normal(0, 1 / np.sqrt(k), (k, hidden)), np.zeros(hidden),
              rng.normal(0, 1 / np.sqrt(hidden), (hidden, targets.shape[1])), np.zeros(targets.shape[1])]
    m1 = [np.zeros_like(q) for q in params]
    m2 = [np.zeros_like(q) for q in params]
    for it in range(steps):
        idx = rng.integers(0, n, batch)
        x, y = features[idx], targets[idx]
        h = np.maximum(x @ params[0] + params[1], 0)
        g = (h @ params[2] + params[3] - y) / batch
        gh = g @ params[2].T * (h > 0)
        grads = [x.T @ gh, gh.sum(0), h.T @ g, g.sum(0)]
        step = lr * (0.01 + 0.5 * (1 + np.cos(np.pi * it / steps)))
        for i, gr in enumerate(grads):
            m1[i] = 0.9 * m1[i] + 0.1 * gr
            m2[i] = 0.999 * m2[i] + 0.001 * gr * gr
            params[i] -= step * (m1[i] / (1 - 0.9 ** (it + 1))) / (np.sqrt(m2[i] / (1 - 0.999 ** (it + 1))) + 1e-8)
    h = np.maximum(features @ params[0] + params[1], 0)
    return h @ params[2] + params[3] - targets


def perturbation_response(d):
    """Action and state changes of each perturbed state against its nominal state."""
    c, s, t, p = d["condition"], d["sample"], d["time_step"], d["perturbed"]
    nominal = {(c[i], s[i], t[i]): i for i in np.where(p == 0)[0]}
    pairs = [(i, nominal[(c[i], s[i], t[i])]) for i in np.where(p == 1)[0] if (c[i], s[i], t[i]) in nominal]
    if not pairs:
        return None
    i, j = np.array(pairs).T
    return (d["joint_info"][i] - d["joint_info"][j], d["target_action"][i] - d["target_action"][j], t[i])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("step_dir")
    ap.add_argument("--widths", default="20,64,256")
    ap.add_argument("--steps", type=int, default=6000)
    ap.add_argument("--csv")
    ap.add_argument("--label", help="the CSV's dump column (default: the directory)")
    args = ap.parse_args()
    d = load(args.step_dir)
    u = d["target_action"]
    x = relative_state(d)
    t = d["time_step"]
    time_one_hot = np.eye(t.max() + 1)[t]
    target = rms(u)
    rows = [("linear, time-invariant", rms(linear_residual(x, u))),
            ("linear per time step", rms(grouped_linear_residual(x, u, t)))]
    for w in [int(v) for v in args.widths.split(",")]:
        rows.append(("ReLU %d" % w, rms(mlp_residual(x, u, w, args.steps))))
        rows.append(("ReLU %d + time one-hot" % w, rms(mlp_residual(np.hstack([x, time_one_hot]), u, w, args.steps))))
    print("%s: %d states (%d perturbed), target RMS %.4f rad" % (args.step_dir, len(u), d["perturbed"].sum(), target))
    for name, r in rows:
        print("  %-32s residual %.4f rad (%3.0f %%)" % (name, r, 100 * r / target))
    response = perturbation_response(d)
    if response is not None:
        dx, du, tp = response
        print("  perturbation response: action change RMS %.4f rad for joint %.4f rad, velocity %.4f rad/s" %
              (rms(du), rms(dx[:, :6]), rms(dx[:, 6:12])))
        print("    one linear map of dx: residual %.4f; one per time step: %.4f" %
              (rms(dx @ np.linalg.lstsq(dx, du, rcond=None)[0] - du),
               rms(grouped_linear_residual(dx, du, tp, ridge=1e-6))))
    if args.csv:
        new = not os.path.exists(args.csv)
        with open(args.csv, "a") as f:
            if new:
                f.write("dump,model,residual_rms,target_rms\n")
            for name, r in rows:
                f.write("%s,%s,%.5f,%.5f\n" % (args.label or args.step_dir, name, r, target))


if __name__ == "__main__":
    main()
