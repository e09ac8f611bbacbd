#!/usr/bin/python3
"""Check canopy's work model against measured plan times.

Reads the log.csv of one or more `canopy fly -o DIR` runs (work timing: every row holds the
work counts of one plan, its charged planning time `planning_ms` = work units x ms_per_check,
and the measured wall time `wall_ms` of the plan call). Runs are grouped by their directory
name up to the last '-' (adaptive-1, adaptive-2 -> adaptive).

Prints, per group: plans, total wall and charged time, the measured cost of one work unit
(total wall / total units, to compare with ms_per_check), and the median per-plan ratio
charged / wall. Equal ratios across planners mean the model charges them fairly relative to
each other, whatever its absolute scale. Then an ordinary least-squares fit of wall_ms on the
counts (with an intercept), for information: on a shared, loaded machine the counts are
correlated (checks with generated states, BVPs with bound tests) and the fit is ill-conditioned,
so its weights are not used as they are (docs/results.md, "Work model").

Usage: scripts/fit_work_model.py [--markdown] DIR [DIR ...]
"""
import csv
import statistics
import sys

import numpy as np

TERMS = ["collision_checks", "online_bvps", "generated", "bound_tests", "field_cells"]
WEIGHTS = {"collision_checks": 1.0, "online_bvps": 70.0, "generated": 6.0, "bound_tests": 1.0, "field_cells": 0.1}


def read_rows(directory):
    with open(f"{directory}/log.csv") as f:
        return [r for r in csv.DictReader(f) if r["status"] != "not_planned" and np.isfinite(float(r["wall_ms"]))]


def main(argv):
    markdown = "--markdown" in argv
    dirs = [a for a in argv if not a.startswith("--")]
    if not dirs:
        sys.exit(__doc__)
    groups = {}
    for d in dirs:
        name = d.rstrip("/").split("/")[-1]
        groups.setdefault(name.rsplit("-", 1)[0] if "-" in name else name, []).extend(read_rows(d))
    sep = "|" if markdown else " "
    header = ["group", "plans", "wall ms total", "charged ms total", "measured us per work unit",
              "median charged/wall per plan", "total charged/wall"]
    print(sep + f" {sep} ".join(header) + sep)
    if markdown:
        print("|" + "---|" * len(header))
    all_rows = []
    for g, rows in sorted(groups.items()):
        all_rows.extend(rows)
        wall = np.array([float(r["wall_ms"]) for r in rows])
        charged = np.array([float(r["planning_ms"]) for r in rows])
        units = np.array([sum(WEIGHTS[t] * float(r[t]) for t in TERMS) for r in rows])
        ok = wall > 0
        median = statistics.median(charged[ok] / wall[ok]) if ok.any() else float("nan")
        cells = [g, str(len(rows)), f"{wall.sum():.1f}", f"{charged.sum():.1f}",
                 f"{wall.sum() / max(units.sum(), 1) * 1e3:.4f}", f"{median:.2f}", f"{charged.sum() / wall.sum():.2f}"]
        print(sep + f" {sep} ".join(cells) + sep)
    y = np.array([float(r["wall_ms"]) for r in all_rows])
    x = np.array([[1.0] + [float(r[t]) for t in TERMS] for r in all_rows])
    coef, *_ = np.linalg.lstsq(x, y, rcond=None)
    pred = x @ coef
    r2 = 1 - np.sum((y - pred) ** 2) / np.sum((y - y.mean()) ** 2)
    print(f"\nOLS over {len(all_rows)} plans (R^2 {r2:.2f}): intercept {coef[0]:.3f} ms; "
          + ", ".join(f"{t} {c * 1e3:.4f} us" for t, c in zip(TERMS, coef[1:])))


if __name__ == "__main__":
    main(sys.argv[1:])
