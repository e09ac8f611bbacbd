#!/usr/bin/python3
"""Flight-quality measures of `canopy fly -o DIR` runs (docs/results.md, "Flight quality").

For each DIR: outcome, mission time, the sideways swing (max - min of y over the samples more
than 5 m along x from the start; the open-world benchmark flies along x) and the time from the
first sample within 10 m of the goal to the end of the mission. With --vmax and --amax also the
kinematic bound and the mission time over it: the least time from rest to the goal ball along
the straight line under per-axis |v| <= vmax, |a| <= amax (a double integrator, no jerk limit,
so a lower bound for the jerk-limited robot): with D = |goal - start| - 1 m (the goal ball),
t = vmax / amax + (D - vmax^2 / (2 amax)) / vmax once the cruise is reached, else sqrt(2 D / amax).

Usage: scripts/flight_metrics.py [--vmax V --amax A] DIR [DIR ...]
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


def kinematic_bound(d, vmax, amax, tolerance=1.0):
    """Least time from rest over d - tolerance metres with |v| <= vmax, |a| <= amax."""
    dist = max(0.0, d - tolerance)
    if dist >= vmax * vmax / (2 * amax):  # accelerate to vmax, then cruise (the ball is passed, not stopped in)
        return vmax / amax + (dist - vmax * vmax / (2 * amax)) / vmax
    return math.sqrt(2 * dist / amax)


if __name__ == "__main__":
    args = sys.argv[1:]
    vmax = amax = None
    for flag in ("--vmax", "--amax"):
        if flag in args:
            i = args.index(flag)
            value = float(args[i + 1])
            del args[i:i + 2]
            vmax, amax = (value, amax) if flag == "--vmax" else (vmax, value)
    if not args or (vmax is None) != (amax is None):
        sys.exit(__doc__)
    bound_cols = f" {'bound s':>8} {'time/bound':>10}" if vmax else ""
    print(f"{'run':28} {'outcome':8} {'time s':>7} {'swing m':>8} {'last 10 m s':>11}" + bound_cols)
    for d in args:
        o, t, sw, l10 = metrics(d)
        line = f"{d:28} {o:8} {t:7.2f} {sw:8.3f} {l10:11.2f}"
        if vmax:
            s = json.load(open(f"{d}/summary.json"))
            b = kinematic_bound(math.dist(s["start"], s["goal"]), vmax, amax)
            line += f" {b:8.2f} {t / b:10.3f}"
        print(line)
