"""Figure of one plan: the map, the states the search expanded (projected to position) and the
plan coloured by speed. Usage: python3 plan.py DATA.json OUT.png (written by `canopy plan`)."""
import json
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import LineCollection


def main(data_path, out_path):
    with open(data_path) as f:
        d = json.load(f)
    m = d["map"]
    nx, ny = m["size"][0], m["size"][1]
    nz = m["size"][2] if len(m["size"]) > 2 else 1
    grid = np.array(m["blocked"], dtype=np.uint8).reshape(nz, ny, nx)
    occ = grid.max(axis=0)  # 3D maps: projected; 2 raw obstacle, 1 inflation
    ox, oy = m["origin"][0], m["origin"][1]
    res = m["resolution"]
    extent = [ox, ox + nx * res, oy, oy + ny * res]
    aspect = (extent[1] - extent[0]) / max(extent[3] - extent[2], 1e-9)
    width = 12.0
    height = max(3.0, min(10.0, width / aspect + 1.5))
    fig, ax = plt.subplots(figsize=(width, height))
    ax.imshow(occ, origin="lower", extent=extent, cmap="Greys", vmin=0, vmax=2.4, interpolation="nearest")
    vis = np.array(d.get("visited", []))
    if len(vis):
        ax.scatter(vis[:, 0], vis[:, 1], s=2, c="tab:orange", alpha=0.35, linewidths=0, label="expanded states")
    path = np.array(d.get("path", []))
    if len(path) > 1:
        pts = path[:, :2].reshape(-1, 1, 2)
        segs = np.concatenate([pts[:-1], pts[1:]], axis=1)
        lc = LineCollection(segs, cmap="viridis", linewidths=2.0)
        lc.set_array(path[:-1, 2])
        ax.add_collection(lc)
        fig.colorbar(lc, ax=ax, label="speed [m/s]", fraction=0.04, pad=0.01)
    s, g = d["start"], d["goal"]
    ax.plot(s[0], s[1], "o", color="tab:green", label="start")
    ax.add_patch(plt.Circle((g[0], g[1]), d.get("goal_tol", 1.0), color="tab:red", fill=False, lw=1.5))
    ax.plot(g[0], g[1], "x", color="tab:red", label="goal")
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(d.get("title", "plan"))
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(out_path, dpi=110)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
