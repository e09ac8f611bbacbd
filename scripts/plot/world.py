"""Top view of a canopy world or occupancy map (3D: projection along z).

Usage: python3 world.py DATA.json OUT.png   (data written by `canopy world plot`)
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402
from matplotlib.patches import Circle, Rectangle  # noqa: E402


def main(data_path, out_path):
    with open(data_path) as f:
        d = json.load(f)
    lo, hi = d["origin"], d["upper"]
    w, h = hi[0] - lo[0], hi[1] - lo[1]
    width = 11.0
    height = min(max(width * h / w + 1.2, 3.0), 11.0)
    fig, ax = plt.subplots(figsize=(width, height))
    extent = [lo[0], hi[0], lo[1], hi[1]]
    # free white, unknown light grey, occupied black; the inflated margin in pale red below.
    if "inflated" in d:
        cells = np.array(d["inflated"]["cells"])
        ax.imshow(np.where(cells == 2, 1.0, np.nan), origin="lower", extent=extent, cmap=ListedColormap(["#f4b6b6"]),
                  vmin=0, vmax=1, interpolation="nearest")
    if "image" in d:
        cells = np.array(d["image"]["cells"], dtype=float)
        rgba = np.zeros(cells.shape + (4,))
        rgba[cells == 2] = (0.1, 0.1, 0.1, 1.0)
        rgba[cells == 1] = (0.75, 0.75, 0.75, 1.0)
        ax.imshow(rgba, origin="lower", extent=extent, interpolation="nearest")
    if "world" in d:
        world = d["world"]
        for x, y, r in world["trees"]:
            ax.add_patch(Circle((x, y), r, facecolor="#2e6b30", edgecolor="#173d18", linewidth=0.4))
        for x, y, r in world.get("spheres", []):
            ax.add_patch(Circle((x, y), r, facecolor="#7fbf7b", edgecolor="#2e6b30", linewidth=0.4, alpha=0.45))
        for x0, y0, x1, y1 in world["boxes"]:
            ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, facecolor="#555555", edgecolor="black", linewidth=0.4))
        ax.add_patch(Rectangle((world["lower"][0], world["lower"][1]), world["upper"][0] - world["lower"][0],
                               world["upper"][1] - world["lower"][1], fill=False, edgecolor="black", linewidth=1.0))
    for r in d.get("regions", []):
        s = r["stats"]
        if r["x_min"] > lo[0] + 1e-9:
            ax.axvline(r["x_min"], color="#1f77b4", linestyle="--", linewidth=1.0)
        cw = s["corridor_width_m"]
        label = "%d trees, %.3g /m$^2$" % (s["trees"], s["trees_per_m2"])
        if cw is not None:
            label += "\ncorridor %.2f m" % cw
        ax.text(0.5 * (r["x_min"] + r["x_max"]), hi[1] + 0.01 * h, label, ha="center", va="bottom", fontsize=8,
                color="#1f77b4")
    if d.get("start"):
        ax.plot(d["start"][0], d["start"][1], "o", color="#1a9641", markersize=9, markeredgecolor="black", label="start")
    if d.get("goal"):
        ax.plot(d["goal"][0], d["goal"][1], "*", color="#d7191c", markersize=14, markeredgecolor="black", label="goal")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    sub = "%s, %s, %s cells at %g m, occupied %.1f%%" % (
        d["kind"], "%dD" % d["dim"], " x ".join(str(n) for n in d["size"][: d["dim"]]), d["resolution"],
        100 * d["occupied_fraction"])
    if d["dim"] == 3:
        sub += " (projection along z)"
    if "inflate_radius" in d:
        sub += ", inflated by %g m (red)" % d["inflate_radius"]
    ax.set_title("%s\n%s" % (d["title"], sub), fontsize=10, pad=30 if d.get("regions") else 6)
    if d.get("start") or d.get("goal"):
        ax.legend(loc="lower right", fontsize=8, framealpha=0.8)
    fig.tight_layout()
    fig.savefig(out_path, dpi=130)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
