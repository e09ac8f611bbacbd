#!/usr/bin/python3
"""Fly the adaptive planner and the input-sampling baseline through the same forest and draw both.

    canopy world generate data/worlds/forest_authors_clutter.yaml --seed 6 -o clutter.yaml
    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/compare_flights.py clutter.yaml -o flights.png

Both fly the default mission (data/missions/default.yaml: the same limits, budget, window,
robot radius and collision checker; the baseline takes its limits and rho from the mission's
first lattice). The figure shows the trunks, both flown paths coloured by speed, and each
planner's outcome and mission time.
"""
import argparse

import numpy as np

import canopy


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("world", nargs="?", default=None, help="canopy world file (default: the default forest of --seed)")
    ap.add_argument("--seed", type=int, default=1, help="seed of the default forest")
    ap.add_argument("--mission", default=None, help="mission file (default: the default mission)")
    ap.add_argument("-o", "--out", default="compare_flights.png", help="PNG to write")
    args = ap.parse_args()

    flights = {}
    for planner in ("adaptive", "input-sampling"):
        flights[planner] = canopy.fly(args.world, seed=args.seed, mission=args.mission, planner=planner)
        f = flights[planner]
        print(f"{planner:15s} {f.outcome:8s} {f.summary['mission_time_s']:7.2f} s, "
              f"path {f.summary['path_length_m']:.1f} m, mean {f.summary['mean_speed_mps']:.2f} m/s")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    first = flights["adaptive"]
    trees = np.asarray(first.trees).reshape(-1, 3)
    hi = np.max(trees[:, :2], axis=0) if len(trees) else np.ones(2)
    fig, axes = plt.subplots(2, 1, figsize=(12, 6.4), sharex=True, constrained_layout=True)
    vmax = max(float(np.max(f.trajectory["speed"])) for f in flights.values())
    for ax, (planner, f) in zip(axes, flights.items()):
        for x, y, r in trees:
            ax.add_patch(plt.Circle((x, y), r, color="0.35", lw=0))
        t = f.trajectory
        pts = np.asarray(t["position"])[:, :2]
        segs = np.stack([pts[:-1], pts[1:]], axis=1)
        lc = LineCollection(segs, cmap="viridis", norm=plt.Normalize(0, vmax), linewidths=2.2)
        lc.set_array(np.asarray(t["speed"][:-1]))
        ax.add_collection(lc)
        s = f.summary
        ax.plot(*s["start"], "ko", ms=7)
        ax.plot(*s["goal"], "r*", ms=12)
        ax.set_title(f"{planner}: {f.outcome}" + (f" in {s['mission_time_s']:.1f} s" if f.outcome == "success" else
                                                  f" after {s['mission_time_s']:.1f} s"))
        ax.set_aspect("equal")
        ax.set_xlim(0, max(hi[0] + 2, s["goal"][0] + 2))
        ax.set_ylim(0, max(hi[1] + 1, s["goal"][1] * 2))
        ax.set_ylabel("y [m]")
    axes[-1].set_xlabel("x [m]")
    fig.colorbar(lc, ax=axes, label="speed [m/s]", shrink=0.8)
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
