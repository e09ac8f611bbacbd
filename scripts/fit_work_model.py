#!/usr/bin/python3
"""Fit canopy's work model to measured plan times.

Reads the log.csv of one or more `canopy fly -o DIR` runs (work timing: every row holds the
work counts of one plan and the measured wall time of the plan call), fits

    wall_ms ~ c0 + c_check * collision_checks + c_bvp * online_bvps + c_gen * generated
              + c_bound * bound_tests + c_field * field_cells

by least squares (non-negative: a coefficient that would come out negative is dropped and the
rest refitted), and prints the fit as weights in collision-check equivalents (the form of
WorkModel in include/canopy/search/planner.hpp), its R^2, and per run group (the directory
name up to its last '-') the median ratio of charged planning time (the planning_ms column,
i.e. the work model in force) to measured wall time.

Usage: scripts/fit_work_model.py DIR [DIR ...] [--markdown]
"""
import csv
import statistics
import sys

import numpy as np

TERMS = ["collision_checks", "online_bvps", "generated", "bound_tests", "field_cells"]


def read_rows(directory):
    rows = []
    with open(f"{directory}/log.csv") as f:
        for r in csv.DictReader(f):
            if r["status"] == "not_planned":
                continue
            wall = float(r["wall_ms"])
            if not np.isfinite(wall):
                continue
            rows.append(r)
    return rows


def nnls_fit(x, y):
    """Least squares with the coefficients of dropped columns fixed at 0 until all are >= 0."""
    active = list(range(x.shape[1]))
    while True:
        coef, *_ = np.linalg.lstsq(x[:, active], y, rcond=None)
        if (coef >= 0).all() or len(active) == 1:
            full = np.zeros(x.shape[1])
            full[active] = np.maximum(coef, 0)
            return full
        active.pop(int(np.argmin(coef)))


def main(argv):
    markdown = "--markdown" in argv
    dirs = [a for a in argv if not a.startswith("--")]
    if not dirs:
        sys.exit(__doc__)
    groups = {}
    all_rows = []
    for d in dirs:
        rows = read_rows(d)
        name = d.rstrip("/").split("/")[-1]
        group = name.rsplit("-", 1)[0] if "-" in name else name
        groups.setdefault(group, []).extend(rows)
        all_rows.extend(rows)
    y = np.array([float(r["wall_ms"]) for r in all_rows])
    x = np.array([[1.0] + [float(r[t]) for t in TERMS] for r in all_rows])
    coef = nnls_fit(x, y)
    pred = x @ coef
    r2 = 1 - np.sum((y - pred) ** 2) / np.sum((y - y.mean()) ** 2)
    per_check = coef[1]
    print(f"{len(all_rows)} plans from {len(dirs)} runs; R^2 = {r2:.3f}")
    print(f"intercept {coef[0]:.4f} ms per plan; {per_check * 1e3:.3f} us per collision check")
    if per_check > 0:
        for t, c in zip(TERMS[1:], coef[2:]):
            print(f"  {t}: {c * 1e3:.3f} us = {c / per_check:.2f} checks")
    sep = "|" if markdown else " "
    print()
    print(f"{sep} group {sep} plans {sep} median charged/wall {sep} median fitted/wall {sep} wall ms total {sep} charged ms total {sep}")
    if markdown:
        print("|---|---|---|---|---|---|")
    for g, rows in sorted(groups.items()):
        w = np.array([float(r["wall_ms"]) for r in rows])
        c = np.array([float(r["planning_ms"]) for r in rows])
        f = np.array([[1.0] + [float(r[t]) for t in TERMS] for r in rows]) @ coef
        ok = w > 0
        ratio = statistics.median(c[ok] / w[ok]) if ok.any() else float("nan")
        fratio = statistics.median(f[ok] / w[ok]) if ok.any() else float("nan")
        print(f"{sep} {g} {sep} {len(rows)} {sep} {ratio:.2f} {sep} {fratio:.2f} {sep} {w.sum():.1f} {sep} {c.sum():.1f} {sep}")


if __name__ == "__main__":
    main(sys.argv[1:])
