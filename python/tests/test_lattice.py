"""Lattice.build / load / info against `canopy lattice build` and `canopy lattice info`."""
import json

import numpy as np
import pytest

import canopy


def test_build_gives_the_commands_file(lattice_file, test_config, work):
    lat = canopy.Lattice.build(test_config)
    out = work / "python_test2d.lattice"
    lat.save(out)
    assert out.read_bytes() == lattice_file.read_bytes()


def test_build_from_a_dict_equals_the_file(test_config, lattice_file):
    config = {"dim": 2, "order": 3, "vmax": 3, "amax": 3, "rho": 10, "max_duration": 20, "pmax": 2, "tiled": True,
              "dispersion": "both_ways", "samples": 1000, "seed": 7, "edge_factor": 2, "max_vertices": 64,
              "family": [8, 16, 32, 64]}
    a = canopy.Lattice.build(config).info()
    b = canopy.Lattice.load(lattice_file).info()
    assert a["dispersion_list"] == b["dispersion_list"]
    assert a["edges"] == b["edges"]


def test_info_is_the_commands(cli, lattice_file):
    ref = json.loads(cli("lattice", "info", lattice_file, "--json", check=0).stdout)
    lat = canopy.Lattice.load(lattice_file)
    assert lat.info() == ref
    assert len(lat) == ref["vertices"] == 64
    assert lat.family == [8, 16, 32, 64]
    assert lat.default_member == ref["default_member"]
    assert lat.dispersion(16) == ref["family"][1]["dispersion"]
    assert lat.vertices_for_dispersion(lat.dispersion(16)) == 16
    assert lat.vertices_for_dispersion(1e-9) is None
    v = lat.vertices
    assert v.shape == (64, 3, 2) and v.flags.c_contiguous
    assert not v[0].any()  # vertex 0 is the zero state
    assert lat.dim == 2 and lat.order == 3 and lat.limits["vmax"] == 3


def test_load_errors_are_the_commands(cli, work):
    missing = work / "missing.lattice"
    with pytest.raises(canopy.FormatError) as e:
        canopy.Lattice.load(missing)
    assert str(e.value) == cli.error("lattice", "info", missing)
    assert e.value.file == str(missing) and e.value.problem == "cannot open file"
    junk = work / "junk.lattice"
    junk.write_text("this is not a lattice file\n")
    with pytest.raises(ValueError) as e:
        canopy.Lattice.load(junk)
    assert str(e.value) == cli.error("lattice", "info", junk)


def test_build_errors_are_the_commands(cli, work):
    bad = work / "bad_config.yaml"
    bad.write_text("dim: 4\norder: 3\nvmax: 3\namax: 3\nrho: 10\npmax: 1\nsamples: 100\nmax_vertices: 4\n")
    with pytest.raises(canopy.FormatError) as e:
        canopy.Lattice.build(bad)
    assert str(e.value) == cli.error("lattice", "build", bad, "-o", work / "x.lattice")
    assert e.value.field == "dim"
    with pytest.raises(canopy.FormatError, match="^<dict>: "):
        canopy.Lattice.build({"speed": 3})


def test_member_out_of_range(lattice_file):
    lat = canopy.Lattice.load(lattice_file)
    with pytest.raises(canopy.InvalidArgument, match="vertices 0 is outside 1..64"):
        lat.dispersion(0)
