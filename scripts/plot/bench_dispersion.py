"""Figure of `canopy bench dispersion-sweep` (the paper's Figure 2): per family member
(dispersion on the x axis) the success rate, the trajectory cost and duration over the
successful runs (mean and standard deviation), expansions, collision checks and planning
time (median and interquartile range). Usage: python3 bench_dispersion.py SUMMARY.json OUT.png"""
import json
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def col(members, key, field):
    return np.array([np.nan if m[key][field] is None else m[key][field] for m in members], dtype=float)


def main(data_path, out_path):
    with open(data_path) as f:
        d = json.load(f)
    ms = d["members"]
    disp = np.array([m["dispersion"] for m in ms])
    verts = [m["vertices"] for m in ms]
    s = d["setup"]
    fig, axes = plt.subplots(2, 3, figsize=(15, 8.5))
    labels = [f"{v}" for v in verts]

    def xaxis(ax):
        ax.set_xlabel("dispersion (cost units)")
        ax.grid(True, alpha=0.3)
        for x, l in zip(disp, labels):
            ax.axvline(x, color="0.85", lw=0.8, zorder=0)

    ax = axes[0, 0]
    ax.plot(disp, [m["success_rate"] for m in ms], "o-", color="C0")
    for x, y, l in zip(disp, [m["success_rate"] for m in ms], labels):
        ax.annotate(f"{l} v.", (x, y), textcoords="offset points", xytext=(4, -12), fontsize=8)
    ax.set_ylim(-0.05, 1.05)
    ax.set_ylabel("success rate")
    ax.set_title(f"success over {d['maps']} maps")
    xaxis(ax)

    for ax, key, ylabel, title in [(axes[0, 1], "cost", "trajectory cost (cost units)", "cost (solved runs)"),
                                   (axes[0, 2], "duration", "trajectory duration [s]", "duration (solved runs)")]:
        mean, std = col(ms, key, "mean"), col(ms, key, "std")
        ax.errorbar(disp, mean, yerr=std, fmt="o-", capsize=4, color="C1", label="mean ± std, solved runs")
        if key == "cost":
            ratio = col(ms, "cost_ratio_common", "mean")
            ref = mean[-1] if np.isfinite(mean[-1]) else np.nan
            if d["common_maps"] > 0 and np.isfinite(ref):
                base = col(ms, "cost", "mean")
                ax2 = ax.twinx()
                ax2.plot(disp, ratio, "s--", color="C2", label=f"cost / densest, {d['common_maps']} common maps")
                ax2.set_ylabel("cost / densest member (common maps)", color="C2")
                ax2.tick_params(axis="y", colors="C2")
                ax2.legend(loc="lower right", fontsize=8)
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.legend(loc="upper left", fontsize=8)
        xaxis(ax)

    for ax, key, ylabel, title in [(axes[1, 0], "expansions", "expansions", "expansions"),
                                   (axes[1, 1], "collision_checks", "collision checks (point queries)", "collision checks"),
                                   (axes[1, 2], "time_ms", "planning time [ms]", "planning time (wall clock)")]:
        med, lo, hi = col(ms, key, "median"), col(ms, key, "q25"), col(ms, key, "q75")
        ax.plot(disp, med, "o-", color="C3", label="median (all runs)")
        ax.fill_between(disp, lo, hi, color="C3", alpha=0.2, label="interquartile range")
        ax.set_yscale("log")
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.legend(fontsize=8)
        xaxis(ax)
    budget = s.get("work_budget")
    if budget:
        axes[1, 1].axhline(budget, color="k", ls=":", lw=1)
        axes[1, 1].annotate("work budget", (disp.min(), budget), textcoords="offset points", xytext=(2, -12), fontsize=8)
    fig.suptitle(
        f"dispersion sweep: {d['maps']} random maps, {s['obstacles']} {s['shape']} of {s['size'][0]}–{s['size'][1]} m, "
        f"spacing ≥ {s['spacing']} m, start {tuple(s['start'])} → goal {tuple(s['goal'])}, "
        f"vmax {s['vmax']} m/s, amax {s['amax']} m/s²", fontsize=11)
    fig.tight_layout(rect=[0, 0, 1, 0.96])
    fig.savefig(out_path, dpi=90)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
