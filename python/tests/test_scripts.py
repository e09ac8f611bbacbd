"""scripts/paired_runs.py on hand-made runs.csv files: the counts, the paired ratio, the exact
sign and McNemar p-values and the bootstrap interval are what they must be."""
import importlib.util
import math
import os
from pathlib import Path

import pytest

SCRIPT = Path(os.environ.get("CANOPY_SOURCE_DIR", Path(__file__).resolve().parents[2])) / "scripts" / "paired_runs.py"


def load_script():
    spec = importlib.util.spec_from_file_location("paired_runs", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def write_runs(d, rows):
    d.mkdir()
    lines = ["planner,seed,success,outcome,mission_time"]
    for planner, seed, t in rows:  # t None: stuck
        ok = t is not None
        lines.append(f"{planner},{seed},{'true' if ok else 'false'},{'success' if ok else 'stuck'},{t if ok else ''}")
    (d / "runs.csv").write_text("\n".join(lines) + "\n")
    return d


def test_binomial_tails_are_exact():
    m = load_script()
    assert m.binom_two_sided(0, 5) == pytest.approx(2 / 32)
    assert m.binom_two_sided(5, 5) == pytest.approx(2 / 32)
    assert m.binom_two_sided(2, 4) == 1.0
    assert m.binom_two_sided(0, 0) == 1.0
    # 15 of 20: 2 * P(X <= 5) for X ~ B(20, 1/2)
    assert m.binom_two_sided(15, 20) == pytest.approx(2 * sum(math.comb(20, i) for i in range(6)) / 2**20)


def test_pairs_by_forest(tmp_path, capsys):
    m = load_script()
    # Forest 3: only the baseline finishes; forest 4: neither. Paired: forests 1, 2, 5.
    rows = [("adaptive", 1, 10.0), ("base", 1, 20.0), ("adaptive", 2, 30.0), ("base", 2, 20.0),
            ("adaptive", 3, None), ("base", 3, 25.0), ("adaptive", 4, None), ("base", 4, None),
            ("adaptive", 5, 11.0), ("base", 5, 22.0)]
    d = write_runs(tmp_path / "s", rows)
    m.main([str(d)])
    out = capsys.readouterr().out
    assert "adaptive: 3/5 succeed" in out
    assert "base: 4/5 succeed" in out
    # (10 + 30 + 11) / (20 + 20 + 22) = 51 / 62
    assert f"= {51 / 62:.3f}" in out
    assert "over the 3 forests both finish: 17.00 / 20.67 s" in out
    assert "faster on 2 (0 ties), sign test p = 1" in out


def test_bootstrap_interval_holds_the_ratio_and_collapses_for_equal_pairs():
    import random
    m = load_script()
    rng = random.Random(3)
    lo, hi = m.ratio_interval([(1.0, 2.0)] * 10, rng, 500)
    assert lo == pytest.approx(0.5) and hi == pytest.approx(0.5)
    pairs = [(10.0 + i, 12.0 + (i * 7) % 5) for i in range(20)]
    r = sum(a for a, _ in pairs) / sum(b for _, b in pairs)
    lo, hi = m.ratio_interval(pairs, rng, 2000)
    assert lo < r < hi
    assert math.isnan(m.ratio_interval([(1.0, 2.0)], rng, 100)[0])


def test_against_a_base_suite_counts_gains_and_losses(tmp_path, capsys):
    m = load_script()
    base = write_runs(tmp_path / "base", [("adaptive", s, 10.0 if s != 2 else None) for s in range(1, 7)])
    # The change loses 1, 3, 4 and gains 2.
    new = write_runs(tmp_path / "new", [("adaptive", s, 12.0 if s in (2, 5, 6) else None) for s in range(1, 7)])
    m.main(["--against", str(base), str(new)])
    out = capsys.readouterr().out
    assert "adaptive: 3/6 against 5/6; gained [2], lost [1, 3, 4]" in out
    assert f"McNemar p = {m.binom_two_sided(1, 4):.3g}" in out
    assert "time ratio over the 2 both finish 1.200" in out


def test_missing_runs_is_an_error(tmp_path):
    m = load_script()
    with pytest.raises(SystemExit, match="no runs.csv"):
        m.main([str(tmp_path)])


def test_unknown_planner_is_an_error(tmp_path):
    m = load_script()
    d = write_runs(tmp_path / "s", [("adaptive", 1, 10.0), ("base", 1, 11.0)])
    with pytest.raises(SystemExit, match="no planner 'nope'"):
        m.main([str(d), "--b", "nope"])
