#!/usr/bin/python3
"""Plan once through a random forest and draw it (writes a PNG).

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/plan_forest.py -o forest.png

The forest is made here with numpy — trunks as discs rasterised into a bool occupancy array
indexed [j, i] (y, then x: C order is x fastest, canopy's layout) — and handed to canopy as a
Map. The lattice is a build config (built once, then cached) or a lattice file; the default,
the small test family, stops at most of its vertices — `--lattice data/lattices/trees2d.yaml`
(the dense-clutter family, about 10 s to build once) flies through.
"""
import argparse

import numpy as np

import canopy


def forest(width, height, resolution, trees, seed):
    """Occupancy (ny, nx) of `trees` random trunks (radius 0.15-0.4 m) and the trunks themselves."""
    rng = np.random.default_rng(seed)
    xy = rng.uniform([0, 0], [width, height], size=(trees, 2))
    radius = rng.uniform(0.15, 0.4, size=trees)
    keep = (np.hypot(xy[:, 0] - 2, xy[:, 1] - height / 2) > 2.5) & (np.hypot(xy[:, 0] - (width - 2), xy[:, 1] - height / 2) > 2.5)
    xy, radius = xy[keep], radius[keep]
    nx, ny = int(round(width / resolution)), int(round(height / resolution))
    cx = (np.arange(nx) + 0.5) * resolution  # cell centres along x (index i)
    cy = (np.arange(ny) + 0.5) * resolution  # along y (index j)
    X, Y = np.meshgrid(cx, cy)               # shape (ny, nx): [j, i]
    occupied = np.zeros((ny, nx), dtype=bool)
    for (x, y), r in zip(xy, radius):
        # a cell is occupied when the trunk reaches its centre or comes within half a cell diagonal
        occupied |= np.hypot(X - x, Y - y) <= r + resolution * np.sqrt(0.5)
    return occupied, xy, radius


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--out", default="plan_forest.png", help="PNG to write")
    ap.add_argument("--lattice", default=None, help="lattice file or build config (default: data/lattices/test2d.yaml)")
    ap.add_argument("--width", type=float, default=40.0, help="[m]")
    ap.add_argument("--height", type=float, default=16.0, help="[m]")
    ap.add_argument("--trees", type=int, default=60)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--epsilon", type=float, default=1.0, help="weighted A* (>= 1)")
    args = ap.parse_args()

    occupied, xy, radius = forest(args.width, args.height, 0.1, args.trees, args.seed)
    start, goal = (2.0, args.height / 2), (args.width - 2.0, args.height / 2)
    world = canopy.Map(occupied, 0.1, origin=(0, 0), start=start, goal=goal)
    lattice = args.lattice or canopy.data_dir() / "lattices" / "test2d.yaml"

    plan = canopy.plan(world, lattice, robot_radius=0.3, epsilon=args.epsilon, budget_ms=5000, record_visited=True)
    print(plan)
    print(f"  {plan.stats['expansions']} expansions, {plan.stats['collision_checks']} collision checks, "
          f"{plan.stats['time_ms']:.1f} ms; member of {plan.vertices} vertices, dispersion {plan.dispersion:.1f}")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(11, 9 * args.height / args.width + 1))
    # occupancy()[j, i]: rows are y, so origin="lower" puts y up
    ax.imshow(world.occupancy() == 100, origin="lower", cmap="Greys", alpha=0.35,
              extent=(0, args.width, 0, args.height))
    for (x, y), r in zip(xy, radius):
        ax.add_patch(plt.Circle((x, y), r, color="saddlebrown"))
    if len(plan.visited):
        ax.plot(plan.visited[:, 0], plan.visited[:, 1], ".", ms=1, color="tab:blue", alpha=0.3, label="expanded")
    if plan.solved:
        s = plan.sample(0.02)
        speed = np.linalg.norm(s["velocity"], axis=1)
        sc = ax.scatter(s["position"][:, 0], s["position"][:, 1], c=speed, s=4, cmap="viridis")
        fig.colorbar(sc, ax=ax, label="speed [m/s]", shrink=0.7)
    ax.plot(*start, "go", label="start")
    ax.add_patch(plt.Circle(goal, 1.0, fill=False, color="r"))
    ax.plot(*goal, "r*", label="goal")
    ax.set_xlim(0, args.width)
    ax.set_ylim(0, args.height)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    title = f"{plan.planner}: {plan.status}"
    if plan.solved:
        title += f", {plan.duration:.2f} s flight, cost {plan.cost:.1f}"
    ax.set_title(title)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")
    return 0 if plan.solved else 1


if __name__ == "__main__":
    raise SystemExit(main())
