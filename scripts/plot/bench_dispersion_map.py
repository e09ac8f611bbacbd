"""Example map of `canopy bench dispersion-sweep`: the obstacles of the first map and the plan
of every family member on it. Usage: python3 bench_dispersion_map.py DATA.json OUT.png"""
import json
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.patches import Circle, Rectangle


def main(data_path, out_path):
    with open(data_path) as f:
        d = json.load(f)
    x0, y0, x1, y1 = d["bounds"]
    fig, ax = plt.subplots(figsize=(8.5, 8))
    for b in d["boxes"]:
        ax.add_patch(Rectangle((b[0], b[1]), b[2] - b[0], b[3] - b[1], color="0.4"))
    for t in d["trees"]:
        ax.add_patch(Circle((t[0], t[1]), t[2], color="0.4"))
    cmap = plt.get_cmap("viridis")
    n = len(d["paths"])
    for i, p in enumerate(d["paths"]):
        label = f"{p['vertices']} vertices (disp. {p['dispersion']:.3g}): "
        if p["status"] == "solved":
            label += f"cost {p['cost']:.1f}, {p['duration']:.1f} s, {p['collision_checks']:.2g} checks"
            xs = [q[0] for q in p["path"]]
            ys = [q[1] for q in p["path"]]
            ax.plot(xs, ys, color=cmap(i / max(1, n - 1)), lw=max(1.0, 4.0 - 0.7 * i), alpha=0.85, label=label)
        else:
            ax.plot([], [], color=cmap(i / max(1, n - 1)), lw=1.8, ls=":", label=label + p["status"])
    ax.plot(*d["start"], "go", ms=9, label="start")
    ax.add_patch(Circle(d["goal"], d["goal_tolerance"], fill=False, color="r", lw=1.5))
    ax.plot(*d["goal"], "r*", ms=12, label="goal")
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"dispersion sweep, map seed {d['seed']}: the plan of every family member")
    ax.legend(loc="upper left", fontsize=8, framealpha=0.9)
    fig.tight_layout()
    fig.savefig(out_path, dpi=90)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
