#!/usr/bin/env python3
"""Learning curve of a CNN training run (Figs. 3 and 9): from RUN/log.csv, per iteration the
trajectories sampled before it and the mean and standard deviation over the training conditions
of the noiseless CNN's final distance (cm; the CNN this iteration sampled), and of the
controllers'. The last row is the final CNN (RUN/summary.json). Usage: learning_curve.py RUN"""
import csv, json, statistics, sys

run = sys.argv[1]
rows = list(csv.DictReader(open(run + "/log.csv")))
conds = sorted({int(k.rsplit("_", 1)[1]) for k in rows[0] if k.startswith("cnn_dist_cm_")})
print("trajectories,cnn_mean_cm,cnn_std_cm,controller_mean_cm,controller_std_cm")
for r in rows:
    cnn = [float(r["cnn_dist_cm_%d" % m]) for m in conds]
    ctl = [float(r["controller_dist_cm_%d" % m]) for m in conds]
    print("%s,%.3f,%.3f,%.3f,%.3f" % (r["trajectories_before"], statistics.mean(cnn), statistics.pstdev(cnn),
                                      statistics.mean(ctl), statistics.pstdev(ctl)))
s = json.load(open(run + "/summary.json"))
final = s["final_cnn_distance_cm"]
print("%s,%.3f,%.3f,," % (rows[-1]["trajectories_after"], statistics.mean(final), statistics.pstdev(final)))
