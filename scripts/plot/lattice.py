"""Figure of a canopy lattice: python3 lattice.py DATA.json OUT.png (written by `canopy lattice plot`).

Left: the member's vertex positions with velocity arrows (x-y projection in 3D), the tile box
and the edges out of the origin. Right: dispersion against vertex count, family members marked.
"""
import json
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402


def main(data_path, out_path):
    with open(data_path) as f:
        data = json.load(f)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(13, 6))
    pmax = data["pmax"]
    for e in data["edges"]:
        xs = [p[0] for p in e["points"]]
        ys = [p[1] for p in e["points"]]
        ax.plot(xs, ys, color="tab:orange", lw=0.7, alpha=0.6)
    px = [v["p"][0] for v in data["vertices"]]
    py = [v["p"][1] for v in data["vertices"]]
    vx = [v["v"][0] for v in data["vertices"]]
    vy = [v["v"][1] for v in data["vertices"]]
    ax.quiver(px, py, vx, vy, angles="xy", scale_units="xy", scale=4.0, width=0.003, color="tab:blue", alpha=0.8)
    ax.scatter(px, py, s=8, color="tab:blue", zorder=3, label=f"{len(px)} vertices (arrows: velocity x 0.25 s)")
    ax.scatter([0], [0], s=50, color="black", marker="*", zorder=4, label="origin (vertex 0)")
    box = [-pmax, pmax, pmax, -pmax, -pmax]
    ax.plot(box, [-pmax, -pmax, pmax, pmax, -pmax], color="gray", lw=1, ls="--", label="tile 0")
    ax.plot([], [], color="tab:orange", label=f"{len(data['edges'])} edges out of the origin")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title("vertices" + (" (x-y projection)" if data["dim"] == 3 else ""))

    disp = data["dispersion_list"]
    ks = [k + 1 for k, d in enumerate(disp) if d is not None]
    ds = [d for d in disp if d is not None]
    bx.plot(ks, ds, color="tab:blue", lw=1.2, label="dispersion after k vertices")
    fam = [k for k in data["family"] if 1 <= k <= len(disp) and disp[k - 1] is not None]
    bx.scatter(fam, [disp[k - 1] for k in fam], color="tab:red", zorder=3, label="family members")
    for k in fam:
        bx.annotate(f"{k}: {disp[k - 1]:.3g}", (k, disp[k - 1]), textcoords="offset points", xytext=(5, 5), fontsize=8)
    if ks:
        bx.set_xscale("log")
        bx.set_yscale("log")
        bx.yaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
        bx.yaxis.set_minor_formatter(matplotlib.ticker.ScalarFormatter())
    bx.set_xlabel("vertices k")
    bx.set_ylabel("dispersion [cost units]")
    bx.grid(True, which="both", alpha=0.3)
    bx.legend(fontsize=8)
    bx.set_title("dispersion against vertex count")
    fig.suptitle(data["title"], fontsize=10)
    fig.tight_layout()
    fig.savefig(out_path, dpi=110)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: lattice.py DATA.json OUT.png")
    main(sys.argv[1], sys.argv[2])
