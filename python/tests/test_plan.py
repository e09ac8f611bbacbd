"""canopy.plan against `canopy plan` on the same inputs: the same PLAN.json (but the wall
time), the same statuses, the same error messages; numpy outputs; maps from memory."""
import json
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import canopy
from conftest import block_grid

BUDGET = 60000  # wall ms: the round trips must not depend on the machine's load


def cli_plan(cli, work, map_file, *args, code=0):
    out = work / "cli_plan.json"
    if out.exists():
        out.unlink()
    r = cli("plan", "--map", map_file, "-o", out, *args, check=code)
    return json.loads(out.read_text()), r


def without_time(doc):
    doc = json.loads(json.dumps(doc))
    del doc["stats"]["time_ms"]
    doc["options"].pop("cost_to_go_build_ms", None)  # a wall time, like time_ms
    return doc


# (python keyword arguments, the same as CLI flags, expected exit code)
CASES = [
    ({}, [], 0),
    ({"vertices": 32, "goal_tol": 0.5}, ["--vertices", 32, "--goal-tol", 0.5], 0),
    ({"start": (2, 2, 1, 0)}, ["--start", "2,2,1,0"], 0),
    ({"start": (2, 2, 0.5, 0.5, 0, 0.2), "goal": (9, 3)}, ["--start", "2,2,0.5,0.5,0,0.2", "--goal", "9,3"], 0),
    ({"lazy": True, "epsilon": 2, "heuristic": "distance", "dense_check": True},
     ["--lazy", "--epsilon", 2, "--heuristic", "distance", "--dense-check"], 0),
    ({"planner": "input-sampling"}, ["--planner", "input-sampling"], 0),
    ({"cost_to_go": True}, ["--cost-to-go"], 0),
    ({"planner": "input-sampling", "lazy": True}, ["--planner", "input-sampling", "--lazy"], 0),
    ({"planner": "input-sampling", "control": "acc", "u_max": 1, "levels": 2, "dt": 0.5},
     ["--planner", "input-sampling", "--control", "acc", "--u-max", 1, "--levels", 2, "--dt", 0.5], 0),
    ({"work_budget": 1}, ["--work-budget", 1], 1),
    ({"start": (6, 6)}, ["--start", "6,6"], 1),
    ({"goal": (6, 6)}, ["--goal", "6,6"], 1),
    ({"unknown": "free", "robot_radius": 0.5}, ["--unknown", "free", "--robot-radius", 0.5], 0),
]


@pytest.mark.parametrize("kwargs,args,code", CASES)
def test_plan_json_is_the_commands(cli, work, map_file, lattice_file, kwargs, args, code):
    ref, _ = cli_plan(cli, work, map_file, "--lattice", lattice_file, "--budget-ms", BUDGET, *args, code=code)
    p = canopy.plan(map_file, lattice_file, budget_ms=BUDGET, **kwargs)
    assert p.solved == (code == 0)
    assert without_time(p.to_json()) == without_time(ref)
    assert p.status == ref["status"]
    if p.solved:
        assert p.cost == ref["cost"] and p.duration == ref["duration"]
        assert len(p.segments) == len(ref["segments"])
        np.testing.assert_array_equal(p.segments[0].coefficients, np.array(ref["segments"][0]["coefficients"]))
    assert p.stats["expansions"] == ref["stats"]["expansions"]


def test_baseline_without_a_lattice(cli, work, map_file):
    args = ["--planner", "input-sampling", "--vmax", 2, "--amax", 2, "--rho", 5, "--budget-ms", BUDGET]
    ref, _ = cli_plan(cli, work, map_file, *args)
    p = canopy.plan(map_file, planner="input-sampling", vmax=2, amax=2, rho=5, budget_ms=BUDGET)
    assert without_time(p.to_json()) == without_time(ref)
    assert p.vertices is None and p.rho == 5


def test_dispersion_member(cli, work, map_file, lattice_file):
    lat = canopy.Lattice.load(lattice_file)
    d = lat.dispersion(16)
    ref, _ = cli_plan(cli, work, map_file, "--lattice", lattice_file, "--dispersion", repr(d), "--budget-ms", BUDGET)
    p = canopy.plan(map_file, lat, dispersion=d, budget_ms=BUDGET)
    assert p.vertices == ref["options"]["vertices"] == 16
    assert p.cost == ref["cost"]


def test_a_map_from_numpy_plans_like_its_file(map_file, lattice_file):
    from_file = canopy.plan(map_file, lattice_file, budget_ms=BUDGET)
    m = canopy.Map(block_grid(), 0.2, start=(2, 2), goal=(10, 10))
    from_array = canopy.plan(m, canopy.Lattice.load(lattice_file), budget_ms=BUDGET)
    assert from_array.solved and from_array.cost == from_file.cost
    assert from_array.to_json()["map"] is None and from_array.to_json()["lattice"] is None
    # The block is where the array put it: a start inside it is in collision.
    assert canopy.plan(m, lattice_file, start=(6, 6)).status == "invalid_start"


def test_sample_gives_numpy_arrays(map_file, lattice_file):
    p = canopy.plan(map_file, lattice_file, start=(2, 2, 1, 0), budget_ms=BUDGET)
    s = p.sample(0.1)
    n = len(s["t"])
    assert s["t"][0] == 0 and s["t"][-1] == pytest.approx(p.duration, abs=1e-12)
    steps = np.diff(s["t"])
    assert np.all(steps > 0) and np.all(steps <= 0.1 + 1e-12)
    np.testing.assert_allclose(steps[:-1], 0.1, rtol=1e-9)  # every dt, then the end
    for key in ("position", "velocity", "acceleration"):
        assert s[key].shape == (n, 2) and s[key].dtype == np.float64 and s[key].flags.c_contiguous
    np.testing.assert_allclose(s["position"][0], [2, 2], atol=1e-9)
    np.testing.assert_allclose(s["velocity"][0], [1, 0], atol=1e-9)
    assert np.linalg.norm(s["position"][-1] - [10, 10]) <= 1.0 + 1e-9
    np.testing.assert_array_equal(p.start, [[2, 2], [1, 0], [0, 0]])
    # velocity is the derivative of position
    mid = np.gradient(s["position"][:, 0], s["t"])[1:-1]
    np.testing.assert_allclose(mid, s["velocity"][1:-1, 0], atol=0.05)
    with pytest.raises(canopy.InvalidArgument, match="dt must be positive"):
        p.sample(0)
    failed = canopy.plan(map_file, lattice_file, work_budget=1)
    assert failed.sample(0.1)["position"].shape == (0, 2)


def test_visited_and_notes(cli, work, lattice_file):
    p = canopy.plan(canopy.Map(block_grid(), 0.2, start=(2, 2), goal=(10, 10)), lattice_file, record_visited=True)
    assert p.visited.ndim == 2 and p.visited.shape[1] == 2 and len(p.visited) >= p.stats["expansions"] > 0
    # A map without free cells: "auto" treats its unknown cells as free, and says so.
    g = np.full((60, 60), -1, dtype=np.int8)
    g[28:32, 28:32] = 100
    path = work / "unknown.yaml"
    canopy.Map(g, 0.2, start=(2, 2), goal=(10, 10)).save(path)
    _, r = cli_plan(cli, work, path, "--lattice", lattice_file)
    p = canopy.plan(path, lattice_file)
    assert p.unknown == "free" and p.solved
    assert [f"canopy: note: {n}" for n in p.notes] == [ln for ln in r.stderr.splitlines() if "note:" in ln]


def test_threads_plan_alike(map_file, lattice_file):
    lat = canopy.Lattice.load(lattice_file)
    starts = [(2, 2), (2, 10), (10, 2), (3, 6)]
    alone = [canopy.plan(map_file, lat, start=s, budget_ms=BUDGET).cost for s in starts]
    with ThreadPoolExecutor(2) as pool:
        together = list(pool.map(lambda s: canopy.plan(map_file, lat, start=s, budget_ms=BUDGET).cost, starts))
    assert together == alone


@pytest.fixture(scope="module")
def bad_inputs(work):
    nostart = work / "nostart.yaml"
    nostart.write_text("- origin: [0, 0]\n- dim: [4, 4]\n- resolution: 1\n- data: [" + ", ".join(["0"] * 16) + "]\n")
    map3d = work / "map3d.yaml"
    map3d.write_text("- origin: [0, 0, 0]\n- dim: [2, 2, 2]\n- resolution: 1\n- data: [0, 0, 0, 0, 0, 0, 0, 0]\n")
    return {"nostart": nostart, "map3d": map3d, "missing": work / "missing.yaml",
            "missing_lattice": work / "missing.lattice"}


# (python arguments, CLI flags after --map/-o; "LAT" is the lattice file, names are bad_inputs)
ERRORS = [
    ({"planner": "rrt"}, ["--lattice", "LAT", "--planner", "rrt"]),
    ({"vertices": 4, "dispersion": 10}, ["--lattice", "LAT", "--vertices", 4, "--dispersion", 10]),
    ({"dispersion": 1e-9}, ["--lattice", "LAT", "--dispersion", "1e-9"]),
    ({"vertices": 99}, ["--lattice", "LAT", "--vertices", 99]),
    ({"lattice": None}, []),
    ({"lattice": None, "planner": "input-sampling"}, ["--planner", "input-sampling"]),
    ({"start": (1, 2, 3)}, ["--lattice", "LAT", "--start", "1,2,3"]),
    ({"goal": (1,)}, ["--lattice", "LAT", "--goal", "1"]),
    ({"goal_tol": 0}, ["--lattice", "LAT", "--goal-tol", 0]),
    ({"budget_ms": -1}, ["--lattice", "LAT", "--budget-ms", -1]),
    ({"unknown": "maybe"}, ["--lattice", "LAT", "--unknown", "maybe"]),
    ({"heuristic": "euclid"}, ["--lattice", "LAT", "--heuristic", "euclid"]),
    ({"planner": "input-sampling", "control": "snap"}, ["--lattice", "LAT", "--planner", "input-sampling", "--control", "snap"]),
    ({"epsilon": 0.5}, ["--lattice", "LAT", "--epsilon", 0.5]),
    ({"robot_radius": -1}, ["--lattice", "LAT", "--robot-radius", -1]),
    ({"map": "missing"}, ["--lattice", "LAT"]),
    ({"lattice": "missing_lattice"}, ["--lattice", "missing_lattice"]),
    ({"map": "nostart"}, ["--lattice", "LAT"]),
    ({"map": "nostart", "start": (0.5, 0.5)}, ["--lattice", "LAT", "--start", "0.5,0.5"]),
    ({"map": "map3d", "start": (0.5, 0.5, 0.5), "goal": (1.5, 1.5, 1.5)},
     ["--lattice", "LAT", "--start", "0.5,0.5,0.5", "--goal", "1.5,1.5,1.5"]),
]


@pytest.mark.parametrize("kwargs,args", ERRORS)
def test_errors_are_the_commands(cli, work, map_file, lattice_file, bad_inputs, kwargs, args):
    def resolve(v):
        return bad_inputs.get(v, v) if isinstance(v, str) else v

    kwargs = dict(kwargs)
    the_map = resolve(kwargs.pop("map", map_file))
    the_lattice = resolve(kwargs.pop("lattice", lattice_file))
    args = [lattice_file if a == "LAT" else resolve(a) for a in args]
    expected = cli.error("plan", "--map", the_map, "-o", work / "err.json", *args)
    with pytest.raises(ValueError) as e:
        canopy.plan(the_map, the_lattice, **kwargs)
    assert isinstance(e.value, (canopy.InvalidArgument, canopy.FormatError))
    assert str(e.value) == expected


def test_bad_numbers_raise():
    with pytest.raises(canopy.InvalidArgument):
        canopy.plan("x.yaml", start=(1, "x"))
