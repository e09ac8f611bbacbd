"""The module itself: version, errors, data directory, the BVP against `canopy bvp`."""
import json
import math

import numpy as np
import pytest

import canopy


def test_version_matches_the_command(cli):
    assert cli("--version", check=0).stdout.strip() == f"canopy {canopy.__version__}"


def test_error_classes():
    assert issubclass(canopy.InvalidArgument, ValueError)
    assert issubclass(canopy.FormatError, ValueError)
    assert issubclass(canopy.InvalidArgument, canopy.Error)
    assert issubclass(canopy.FormatError, canopy.Error)
    assert issubclass(canopy.Error, RuntimeError)


def test_data_dir_holds_the_default_mission():
    assert (canopy.data_dir() / "missions" / "default.yaml").is_file()


def bvp_json(cli, *args):
    return json.loads(cli("bvp", "--json", *args).stdout)


@pytest.mark.parametrize("start,end,opts", [
    ((0, 0), (3, 1, 1, 0), {}),
    ((0, 0, 1, 0, 0, 0.5), (2, -1), {"vmax": 2, "amax": 1.5}),
    ((0, 0, 0), (1, 2, 3), {"dim": 3, "order": 2, "vmax": 4, "amax": 2}),
])
def test_bvp_matches_the_command(cli, start, end, opts):
    args = ["--from", ",".join(map(str, start)), "--to", ",".join(map(str, end))]
    for k, v in opts.items():
        args += [f"--{k.replace('_', '-')}", str(v)]
    ref = bvp_json(cli, *args)
    s = canopy.bvp.solve(start, end, **opts)
    assert s.status == ref["status"] == "ok"
    assert s.cost == pytest.approx(ref["cost"], rel=1e-12)
    assert s.duration == pytest.approx(ref["duration"], rel=1e-12)
    assert s.effort == pytest.approx(ref["effort"], rel=1e-12, abs=1e-12)
    assert s.lower_bound == pytest.approx(ref["lower_bound"], rel=1e-12)
    np.testing.assert_allclose(s.segment.coefficients, np.array(ref["coefficients"]), rtol=1e-12, atol=1e-12)
    # The segment ends in the goal state.
    d = opts.get("dim", 2)
    np.testing.assert_allclose(s.segment.eval(s.duration)[:d], np.array(end[:d], dtype=float), atol=1e-9)


def test_bvp_infeasible_is_a_status_not_an_error():
    s = canopy.bvp.solve((0, 0, 4.9, 0), (0.1, 0), vmax=5, amax=0.1, max_duration=1)
    assert s.status == "infeasible" and not s.ok and s.segment is None and math.isinf(s.cost)


@pytest.mark.parametrize("kwargs,args", [
    (dict(start=(0, 0, 9, 0), end=(1, 1)), ["--from", "0,0,9,0", "--to", "1,1"]),
    (dict(start=(0, 0), end=(1, 1), dim=4), ["--from", "0,0", "--to", "1,1", "--dim", "4"]),
    (dict(start=(0, 0, 1), end=(1, 1)), ["--from", "0,0,1", "--to", "1,1"]),
])
def test_bvp_errors_are_the_commands(cli, kwargs, args):
    with pytest.raises(canopy.InvalidArgument) as e:
        canopy.bvp.solve(**kwargs)
    assert str(e.value) == cli.error("bvp", *args)
