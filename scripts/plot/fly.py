"""Figures of a `canopy fly` mission: python3 fly.py DATA.json OUT.png.

DATA["figure"] selects the figure:
  top      -- top view of the world (trees, boxes), the flown trajectory coloured by speed;
  timing   -- planning time per replan with the budget, and the dispersion of the graph used;
  distance -- distance to the goal over time.
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.patches import Circle, Rectangle  # noqa: E402
import numpy as np  # noqa: E402


def top(data, out):
    lo, hi = data["lower"], data["upper"]
    width = hi[0] - lo[0]
    height = hi[1] - lo[1]
    fig, ax = plt.subplots(figsize=(min(16, 2 + width / 6), min(10, 1.5 + height / 6 * 1.1)))
    for x, y, r in data["trees"]:
        ax.add_patch(Circle((x, y), r, color="tab:green", alpha=0.8, lw=0))
    for x0, y0, x1, y1 in data["boxes"]:
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, color="dimgray", alpha=0.8, lw=0))
    t = data["traj"]
    x, y, s = np.array(t["x"]), np.array(t["y"]), np.array(t["speed"])
    if len(x) > 1:
        pts = np.stack([x, y], axis=1).reshape(-1, 1, 2)
        segs = np.concatenate([pts[:-1], pts[1:]], axis=1)
        lc = LineCollection(segs, cmap="viridis", linewidths=2.0)
        lc.set_array(0.5 * (s[:-1] + s[1:]))
        ax.add_collection(lc)
        cb = fig.colorbar(lc, ax=ax, fraction=0.03, pad=0.01)
        cb.set_label("speed [m/s]")
    ax.plot(*data["start"], marker="o", color="black", ms=7, label="start")
    ax.plot(*data["goal"], marker="*", color="red", ms=12, label="goal")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{data['planner']}: {data['outcome']}, {len(data['trees'])} trees")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


def timing(data, out):
    log = data["log"]
    t = np.array(log["time"])
    pm = np.array(log["planning_ms"])
    bm = np.array(log["budget_ms"])
    committed = np.array(log["committed"])
    fig, ax = plt.subplots(figsize=(11, 4.5))
    ax.plot(t, pm, color="tab:blue", lw=1, label="planning time")
    ax.step(t, bm, where="post", color="tab:red", lw=1, ls="--", label="budget")
    fb = committed == 0
    if fb.any():
        ax.scatter(t[fb], pm[fb], s=12, color="tab:orange", zorder=3, label="no commit (braking)")
    ax.set_xlabel("mission time [s]")
    ax.set_ylabel("planning time [ms]")
    disp = [d if d is not None else np.nan for d in log["dispersion"]]
    if not all(np.isnan(disp)):
        bx = ax.twinx()
        bx.step(t, disp, where="post", color="tab:green", lw=1.2, label="dispersion")
        bx.set_ylabel("dispersion of the graph (cost units)", color="tab:green")
        lines, labels = ax.get_legend_handles_labels()
        l2, lab2 = bx.get_legend_handles_labels()
        ax.legend(lines + l2, labels + lab2, loc="upper left", fontsize=8)
    else:
        ax.legend(loc="upper left", fontsize=8)
    ax.set_title(f"{data['planner']}: planning time, budget and dispersion")
    fig.tight_layout()
    fig.savefig(out, dpi=110)


def distance(data, out):
    log = data["log"]
    fig, ax = plt.subplots(figsize=(11, 4))
    ax.plot(log["time"], log["distance"], color="tab:purple", lw=1.5)
    ax.set_xlabel("mission time [s]")
    ax.set_ylabel("distance to goal [m]")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.set_title(f"{data['planner']}: distance to goal ({data['outcome']})")
    fig.tight_layout()
    fig.savefig(out, dpi=110)


def main(data_path, out_path):
    with open(data_path) as f:
        data = json.load(f)
    {"top": top, "timing": timing, "distance": distance}[data["figure"]](data, out_path)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
