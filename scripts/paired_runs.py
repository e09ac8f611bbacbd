#!/usr/bin/python3
"""Paired statistics of forest-mission suites (`canopy bench forest-mission -o DIR`, runs.csv).

Mission results are paired by forest: both planners fly the same seeds, so they are compared
seed by seed, not as two independent samples (docs/results.md, "2026-12-24 (evening)").

  scripts/paired_runs.py DIR [DIR ...]
      per suite: each planner's successes; the adaptive planner against the other one (or
      --a NAME --b NAME): mean mission time over the forests both finish, their ratio with a
      95 % bootstrap interval (forests resampled), on how many the first is faster, and the
      two-sided sign-test p-value of that count.
  scripts/paired_runs.py --against BASE DIR [DIR ...]
      a change against a base suite of the same seeds, planner by planner: successes, the
      forests gained and lost, the exact two-sided McNemar p-value of that difference, and the
      mission-time ratio over the forests both suites finish.

p-values are exact binomial tails; the bootstrap uses a fixed seed (--seed), so the output is
reproducible.
"""
import argparse
import csv
import math
import os
import random
import signal
import sys


def load(d):
    """{planner: {seed: (success, mission_time)}} from DIR/runs.csv."""
    out = {}
    if not os.path.isfile(f"{d}/runs.csv"):
        sys.exit(f"{d}: no runs.csv (not a finished `canopy bench forest-mission -o DIR`)")
    with open(f"{d}/runs.csv") as f:
        for r in csv.DictReader(f):
            ok = r["success"].strip().lower() == "true" if "success" in r else r["outcome"] == "success"
            t = float(r["mission_time"]) if r["mission_time"].strip() else float("nan")
            out.setdefault(r["planner"], {})[int(r["seed"])] = (ok, t)
    if not out:
        sys.exit(f"{d}/runs.csv: no runs")
    return out


def binom_two_sided(k, n):
    """Exact two-sided p of k successes in n fair coin flips (the sign and McNemar tests)."""
    if n == 0:
        return 1.0
    m = min(k, n - k)
    tail = sum(math.comb(n, i) for i in range(m + 1)) / 2**n
    return min(1.0, 2 * tail)


def ratio_interval(pairs, rng, resamples):
    """95 % percentile bootstrap interval of sum(a) / sum(b) over resampled pairs."""
    if len(pairs) < 2:
        return float("nan"), float("nan")
    stats = []
    for _ in range(resamples):
        s = [pairs[rng.randrange(len(pairs))] for _ in pairs]
        stats.append(sum(a for a, _ in s) / sum(b for _, b in s))
    stats.sort()
    return stats[int(0.025 * resamples)], stats[int(0.975 * resamples) - 1]


def pick(planners, name, prefix):
    if name:
        if name not in planners:
            sys.exit(f"no planner {name!r} (have {', '.join(sorted(planners))})")
        return name
    for p in sorted(planners):
        if p.startswith(prefix):
            return p
    return None


def pair_report(d, runs, a, b, rng, resamples):
    lines = [f"{d}:"]
    for p in sorted(runs):
        lines.append(f"  {p}: {sum(ok for ok, _ in runs[p].values())}/{len(runs[p])} succeed")
    if not a or not b or a == b:
        return lines
    both = sorted(s for s in runs[a] if s in runs[b] and runs[a][s][0] and runs[b][s][0])
    pairs = [(runs[a][s][1], runs[b][s][1]) for s in both]
    if not pairs:
        lines.append(f"  {a} / {b}: no forest both finish")
        return lines
    ta = sum(x for x, _ in pairs) / len(pairs)
    tb = sum(y for _, y in pairs) / len(pairs)
    lo, hi = ratio_interval(pairs, rng, resamples)
    faster = sum(x < y for x, y in pairs)
    ties = sum(x == y for x, y in pairs)
    p = binom_two_sided(faster, len(pairs) - ties)
    lines.append(
        f"  {a} / {b} over the {len(pairs)} forests both finish: {ta:.2f} / {tb:.2f} s = {ta / tb:.3f} "
        f"(95 % bootstrap {lo:.3f}-{hi:.3f}); faster on {faster} ({ties} ties), sign test p = {p:.3g}"
    )
    return lines


def against_report(base_dir, base, d, runs, rng, resamples):
    lines = [f"{d} against {base_dir}:"]
    for p in sorted(runs):
        if p not in base:
            lines.append(f"  {p}: not in the base suite")
            continue
        seeds = sorted(s for s in runs[p] if s in base[p])
        gained = [s for s in seeds if runs[p][s][0] and not base[p][s][0]]
        lost = [s for s in seeds if base[p][s][0] and not runs[p][s][0]]
        pv = binom_two_sided(len(gained), len(gained) + len(lost))
        ok_new = sum(runs[p][s][0] for s in seeds)
        ok_base = sum(base[p][s][0] for s in seeds)
        line = (f"  {p}: {ok_new}/{len(seeds)} against {ok_base}/{len(seeds)}; gained {gained or '-'}, "
                f"lost {lost or '-'}, McNemar p = {pv:.3g}")
        both = [s for s in seeds if runs[p][s][0] and base[p][s][0]]
        if both:
            pairs = [(runs[p][s][1], base[p][s][1]) for s in both]
            lo, hi = ratio_interval(pairs, rng, resamples)
            r = sum(x for x, _ in pairs) / sum(y for _, y in pairs)
            line += f"; time ratio over the {len(both)} both finish {r:.3f} (95 % bootstrap {lo:.3f}-{hi:.3f})"
        lines.append(line)
    return lines


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dirs", nargs="+", help="suite output directories (with runs.csv)")
    ap.add_argument("--a", help="first planner (default: the one named adaptive*)")
    ap.add_argument("--b", help="second planner (default: the first other one)")
    ap.add_argument("--against", help="base suite directory: compare each DIR with it, planner by planner")
    ap.add_argument("--resamples", type=int, default=10000)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    rng = random.Random(args.seed)
    base = load(args.against) if args.against else None
    out = []
    for d in args.dirs:
        runs = load(d)
        if base is not None:
            out += against_report(args.against, base, d, runs, rng, args.resamples)
            continue
        a = pick(runs, args.a, "adaptive")
        b = args.b or next((p for p in sorted(runs) if p != a), None)
        if b is not None and b not in runs:
            sys.exit(f"no planner {b!r} (have {', '.join(sorted(runs))})")
        out += pair_report(d, runs, a, b, rng, args.resamples)
    print("\n".join(out))


if __name__ == "__main__":
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)  # quiet when piped into head
    main()
