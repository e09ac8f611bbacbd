#!/usr/bin/python3
"""A small dispersion sweep: plan the same query with every member of one lattice family.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/dispersion_sweep.py [--figure sweep.png]

Denser members (more vertices, lower dispersion) give cheaper plans for more search work; the
budget is deterministic (work units), so the table is the same on every machine but for the
wall times. (`canopy bench dispersion-sweep` is the full suite, over many maps.)
"""
import argparse

import numpy as np

import canopy


def obstacle_map(seed, size=30.0, resolution=0.1, boxes=25):
    """Random square obstacles (side 1-2.5 m) away from the start (2, 2) and the goal."""
    rng = np.random.default_rng(seed)
    n = int(round(size / resolution))
    occ = np.zeros((n, n), dtype=bool)  # [j, i]
    for _ in range(boxes):
        side = rng.uniform(1.0, 2.5)
        x, y = rng.uniform(4, size - 4 - side, size=2)
        i0, j0 = int(x / resolution), int(y / resolution)
        k = int(side / resolution)
        occ[j0:j0 + k, i0:i0 + k] = True
    return canopy.Map(occ, resolution, start=(2, 2), goal=(size - 2, size - 2))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lattice", default=None, help="lattice file or build config (default: data/lattices/test2d.yaml)")
    ap.add_argument("--seed", type=int, default=2)
    ap.add_argument("--work-budget", type=int, default=20_000_000, help="work units per plan")
    ap.add_argument("--figure", default=None, help="also draw cost and work against dispersion (PNG)")
    args = ap.parse_args()

    lattice = canopy.Lattice.load(args.lattice) if args.lattice and args.lattice.endswith(".lattice") else \
        canopy.Lattice.build(args.lattice or canopy.data_dir() / "lattices" / "test2d.yaml")
    world = obstacle_map(args.seed)
    print(f"{'vertices':>8} {'dispersion':>10} {'status':>17} {'cost':>8} {'duration':>8} {'expansions':>10} {'checks':>9} {'ms':>7}")
    rows = []
    for k in lattice.family:
        p = canopy.plan(world, lattice, vertices=k, work_budget=args.work_budget)
        rows.append((k, p.dispersion, p.cost, p.stats["expansions"]))
        print(f"{k:8d} {p.dispersion:10.2f} {p.status:>17} {p.cost:8.2f} {p.duration:8.2f} "
              f"{p.stats['expansions']:10d} {p.stats['collision_checks']:9d} {p.stats['time_ms']:7.1f}")
    if args.figure:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        k, d, cost, exp = map(np.array, zip(*rows))
        fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.5))
        a.plot(d, cost, "o-")
        a.set_xlabel("dispersion [cost units]")
        a.set_ylabel("plan cost [cost units]")
        b.plot(d, exp, "o-")
        b.set_xlabel("dispersion [cost units]")
        b.set_ylabel("expansions")
        for x, y, n in zip(d, cost, k):
            a.annotate(f"{n}", (x, y), textcoords="offset points", xytext=(4, 4), fontsize=8)
        fig.tight_layout()
        fig.savefig(args.figure, dpi=120)
        print(f"wrote {args.figure}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
