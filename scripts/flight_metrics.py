#!/usr/bin/python3
"""Flight-quality measures of `canopy fly -o DIR` runs (docs/results.md, "Flight quality").

For each DIR: outcome, mission time, the sideways swing (max - min of y over the samples more
than 5 m along x from the start; the open-world benchmark flies along x) and the time from the
first sample within 10 m of the goal to the end of the mission.

Usage: scripts/flight_metrics.py DIR [DIR ...]
"""
import csv
import json
import math
import sys


def metrics(d):
    rows = list(csv.DictReader(open(f"{d}/trajectory.csv")))
    s = json.load(open(f"{d}/summary.json"))
    g, st = s["goal"], s["start"]
    ys = [float(x["py"]) for x in rows if float(x["px"]) > st[0] + 5]
    near = [float(x["t"]) for x in rows if math.hypot(float(x["px"]) - g[0], float(x["py"]) - g[1]) <= 10]
    swing = max(ys) - min(ys) if ys else float("nan")
    last10 = s["mission_time_s"] - near[0] if near else float("nan")
    return s["outcome"], s["mission_time_s"], swing, last10


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    print(f"{'run':28} {'outcome':8} {'time s':>7} {'swing m':>8} {'last 10 m s':>11}")
    for d in sys.argv[1:]:
        o, t, sw, l10 = metrics(d)
        print(f"{d:28} {o:8} {t:7.2f} {sw:8.3f} {l10:11.2f}")
