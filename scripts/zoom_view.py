#!/usr/bin/python3
"""A close-up of 2D `canopy fly -o DIR` runs through the same world: trunks (solid) grown by the
robot radius (dotted), each run's flown path coloured by speed, and every --every-th replan's
local goal of the first run (crosses) and, with --plans A B, the committed plans of replans A..B
of the first run (its `canopy fly --plans` plans.csv; thin lines, ending in a dot). For looking at one place where two planners differ
(docs/results.md, "2026-12-24").

Usage: scripts/zoom_view.py --x X0 X1 --y Y0 Y1 [--radius R] [--every N] [--plans A B] -o OUT.png DIR [DIR ...]
"""
import argparse
import csv
import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import yaml  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dirs", nargs="+")
    ap.add_argument("--x", nargs=2, type=float, required=True)
    ap.add_argument("--y", nargs=2, type=float, required=True)
    ap.add_argument("--radius", type=float, default=0.25, help="robot radius [m]")
    ap.add_argument("--every", type=int, default=1, help="plot every N-th local goal")
    ap.add_argument("--plans", nargs=2, type=int, help="draw the plans of replans A..B (needs plans.csv)")
    ap.add_argument("-o", "--out", required=True)
    a = ap.parse_args()
    world = yaml.safe_load(open(f"{a.dirs[0]}/world.yaml"))
    fig, ax = plt.subplots(figsize=(10, 10 * (a.y[1] - a.y[0]) / (a.x[1] - a.x[0]) + 1.2))
    for x, y, r in (t[:3] for t in world.get("trees") or []):
        if a.x[0] - 1 < x < a.x[1] + 1 and a.y[0] - 1 < y < a.y[1] + 1:
            ax.add_patch(plt.Circle((x, y), r, color="saddlebrown"))
            ax.add_patch(plt.Circle((x, y), r + a.radius, fill=False, ls=":", color="saddlebrown"))
    sc = None
    for k, d in enumerate(a.dirs):
        rows = list(csv.DictReader(open(f"{d}/trajectory.csv")))
        xs = [float(r["px"]) for r in rows]
        ys = [float(r["py"]) for r in rows]
        sp = [float(r["speed"]) for r in rows]
        summary = json.load(open(f"{d}/summary.json"))
        label = f"{summary['planner']} ({d}): {summary['outcome']} in {summary['mission_time_s']:.2f} s"
        ax.plot(xs, ys, lw=2.5, color=f"C{k}", alpha=0.5, label=label)
        sc = ax.scatter(xs, ys, c=sp, s=4, cmap="viridis", vmin=0)
    log = list(csv.DictReader(open(f"{a.dirs[0]}/log.csv")))
    lg = [(float(r["local_goal_x"]), float(r["local_goal_y"])) for r in log[:: a.every]]
    lg = [p for p in lg if a.x[0] <= p[0] <= a.x[1] and a.y[0] <= p[1] <= a.y[1]]
    if lg:
        ax.plot(*zip(*lg), "x", color="C0", ms=5, label=f"local goals of {a.dirs[0]}")
    if a.plans:
        plans = {}
        for r in csv.DictReader(open(f"{a.dirs[0]}/plans.csv")):
            i = int(r["index"])
            if a.plans[0] <= i <= a.plans[1]:
                plans.setdefault(i, []).append((float(r["x"]), float(r["y"])))
        cmap = plt.get_cmap("autumn")
        for j, (i, pts) in enumerate(sorted(plans.items())):
            c = cmap(j / max(1, len(plans) - 1))
            ax.plot(*zip(*pts), lw=0.8, color=c, label=f"plans {a.plans[0]}..{a.plans[1]}" if j == 0 else None)
            ax.plot(*pts[-1], "o", ms=3, color=c)
    ax.set_title("flown paths (dots: speed), trunks grown by the robot radius (dotted)")
    ax.set_xlim(*a.x)
    ax.set_ylim(*a.y)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(loc="upper left", fontsize=8)
    fig.colorbar(sc, ax=ax, label="speed [m/s]", shrink=0.8)
    fig.tight_layout()
    fig.savefig(a.out, dpi=90)


if __name__ == "__main__":
    main()
