"""Figure of `canopy bench density-sweep`: success rate and mean speed against forest density
for the adaptive planner, every fixed family member and the input-sampling baselines.
Usage: python3 bench_density.py SUMMARY.json OUT.png"""
import json
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def arr(v):
    return np.array([np.nan if x is None else x for x in v], dtype=float)


def main(data_path, out_path):
    with open(data_path) as f:
        d = json.load(f)
    s = d["setup"]
    by_density = d.get("axis") == "trees_per_m2"
    corr = np.array(d["targets"] if "targets" in d else d["corridors"], dtype=float)
    fig, axes = plt.subplots(1, 2, figsize=(15, 6))
    lattices = [p for p in d["planners"] if p["kind"] == "lattice"]
    cmap = plt.get_cmap("viridis")
    styles = {}
    for i, p in enumerate(lattices):
        styles[p["name"]] = dict(color=cmap(i / max(1, len(lattices) - 1)), ls="-", marker="o", lw=1.2, ms=4)
    bi = 0
    for p in d["planners"]:
        if p["kind"] == "adaptive":
            # "adaptive": the main family only; "adaptive-families": with slower families.
            slower = p["name"] != "adaptive"
            styles[p["name"]] = dict(color="C1" if slower else "C3", ls="-", marker="P" if slower else "D",
                                     lw=2.8, ms=7 if slower else 6)
        elif p["kind"] == "baseline":
            styles[p["name"]] = dict(color=["k", "0.5"][bi % 2], ls="--", marker="s", lw=1.6, ms=5)
            bi += 1
    for p in d["planners"]:
        label = p["name"]
        if p["kind"] == "lattice":
            label += f" (disp. {p['dispersion']:.3g})"
        axes[0].plot(corr, arr(p["success_rate"]), label=label, **styles[p["name"]])
        axes[1].plot(corr, arr(p["mean_speed_solved_median"]), label=label, **styles[p["name"]])
    for ax in axes:
        ax.set_xscale("log")
        if not by_density:
            ax.invert_xaxis()  # wide corridors (sparse) on the left
        ax.set_xticks(corr)
        ax.set_xticklabels([f"{c:g}" for c in corr])
        ax.minorticks_off()
        if by_density:
            ax.set_xlabel("tree density [trees/m²]  (denser →)")
            # The measured corridor width (mean nearest-neighbour surface gap) under each density.
            mc = d.get("corridor_measured")
            if mc:
                top = ax.twiny()
                top.set_xscale("log")
                top.set_xlim(ax.get_xlim())
                top.set_xticks(corr)
                top.set_xticklabels([f"{c:.2g}" for c in mc], fontsize=8, color="0.35")
                top.minorticks_off()
                top.set_xlabel("mean nearest-neighbour gap between trunks [m] (the generator's corridor width)",
                               fontsize=8, color="0.35")
        else:
            ax.set_xlabel("average corridor width [m]  (denser →)")
        ax.grid(True, alpha=0.3)
    axes[0].set_ylim(-0.03, 1.03)
    axes[0].set_ylabel("success rate")
    axes[0].set_title(f"success rate ({d['seeds']} forests per density)")
    axes[1].set_ylabel("mean speed of successful missions [m/s] (median)")
    axes[1].set_title("mean speed")
    axes[1].legend(fontsize=8, loc="best")
    fig.suptitle(f"density sweep: forests {s['length']}×{s['width']} m, vmax {s['vmax']} m/s, "
                 f"budget {s['budget_ms']} ms per {s['replan_period']} s replan, horizon {s['horizon']} m", fontsize=11)
    fig.tight_layout(rect=[0, 0, 1, 0.95])
    fig.savefig(out_path, dpi=90)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
