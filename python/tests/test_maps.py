"""Maps from numpy arrays: the layout (indexed [j, i] / [k, j, i], C order = x fastest, as in
MPL files and the grid), the value convention, and bad input."""
import re

import numpy as np
import pytest

import canopy


def mpl_data(path):
    """The data list of an MPL YAML file, in file order (x fastest)."""
    text = path.read_text()
    return [int(v) for v in re.search(r"data: \[([^\]]*)\]", text).group(1).split(",")]


def test_2d_layout_is_x_fastest(work):
    a = np.zeros((3, 5), dtype=np.int8)  # ny = 3, nx = 5
    a[1, 4] = 100                         # cell i = 4 (x), j = 1 (y)
    a[2, 0] = -1
    m = canopy.Map(a, 0.5, origin=(10, 20))
    assert m.size == (5, 3) and m.dim == 2
    assert m.cell_of((10 + 4 * 0.5 + 0.25, 20 + 1 * 0.5 + 0.25)) == (4, 1)
    assert m.blocked((12.25, 20.75))
    assert not m.blocked((10.25, 20.25))
    assert m.blocked((10.25, 21.25))  # unknown counts as blocked
    occ = m.occupancy()
    assert occ.shape == (3, 5) and occ.dtype == np.int8 and occ.flags.c_contiguous
    np.testing.assert_array_equal(occ, a)
    path = work / "layout2d.yaml"
    m.save(path)
    assert mpl_data(path) == a.ravel(order="C").tolist()
    back = canopy.Map.load(path)
    np.testing.assert_array_equal(back.occupancy(), a)
    np.testing.assert_array_equal(back.origin, [10, 20])
    assert back.resolution == 0.5


def test_3d_layout_is_x_fastest(work):
    a = np.zeros((2, 3, 4), dtype=np.int16)  # nz, ny, nx
    a[1, 2, 3] = 100
    m = canopy.Map(a, 1.0)
    assert m.size == (4, 3, 2)
    assert m.cell_of((3.5, 2.5, 1.5)) == (3, 2, 1)
    assert m.blocked((3.5, 2.5, 1.5)) and not m.blocked((2.5, 2.5, 1.5))
    path = work / "layout3d.yaml"
    m.save(path)
    assert mpl_data(path) == a.ravel(order="C").tolist()
    np.testing.assert_array_equal(canopy.Map.load(path).occupancy(), a)


def test_any_memory_layout_is_read_by_index():
    a = np.zeros((4, 6), dtype=bool)
    a[3, 1] = True
    f = np.asfortranarray(a)
    view = np.zeros((6, 4), dtype=bool).T  # a transposed (non-contiguous) view
    view[3, 1] = True
    for arr in (a, f, view):
        m = canopy.Map(arr, 1.0)
        assert m.size == (6, 4)
        np.testing.assert_array_equal(m.occupancy(), np.where(a, 100, 0))


def test_start_goal_and_kind():
    m = canopy.Map(np.zeros((2, 2), dtype=np.uint8), 1.0, start=(0.5, 0.5), goal=[1.5, 1.5])
    np.testing.assert_array_equal(m.start, [0.5, 0.5])
    np.testing.assert_array_equal(m.goal, [1.5, 1.5])
    assert m.kind == "array"
    assert canopy.Map(np.zeros((2, 2), dtype=bool), 1.0).start is None


@pytest.mark.parametrize("arr,kwargs,message", [
    (np.zeros(4, dtype=np.int8), {}, "occupancy: expected a 2D array indexed [y, x] or a 3D one indexed [z, y, x], got 1 dimensions"),
    (np.zeros((2, 2)), {}, "occupancy: expected a bool array (True occupied) or an integer one (0 free, 100 occupied, -1 unknown), got dtype float64"),
    (np.array([[0, 7], [0, 0]]), {}, "occupancy[0, 1]: value 7 is not 0 (free), 100 (occupied) or -1 (unknown)"),
    (np.zeros((2, 2), dtype=bool), {"origin": (0, 0, 0)}, "origin: expected 2 numbers, got 3"),
    (np.zeros((2, 2), dtype=bool), {"start": (0, float("nan"))}, "start: 'nan' is not finite"),
])
def test_bad_arrays_raise(arr, kwargs, message):
    with pytest.raises(canopy.InvalidArgument) as e:
        canopy.Map(arr, 1.0, **kwargs)
    assert str(e.value) == message


def test_bad_resolution_raises():
    with pytest.raises(ValueError):
        canopy.Map(np.zeros((2, 2), dtype=bool), 0.0)
    with pytest.raises(ValueError):
        canopy.Map(np.zeros((0, 2), dtype=bool), 1.0)


def test_file_errors_are_the_commands(cli, work, lattice_file):
    bad = work / "bad_map.yaml"
    bad.write_text("- origin: [0, 0]\n- dim: [2, 2]\n- resolution: 1\n- data: [0, 0, 0]\n")
    with pytest.raises(canopy.FormatError) as e:
        canopy.Map.load(bad)
    assert str(e.value) == cli.error("plan", "--map", bad, "--lattice", lattice_file, "-o", work / "x.json")
    assert e.value.field == "data"
    with pytest.raises(canopy.FormatError, match="cannot open file"):
        canopy.Map.load(work / "missing.yaml")
