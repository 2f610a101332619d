"""The core's UV lookup (core.uv_locate, core_c/src/uv_locate.c) against the numpy lookup
it replaced (tests/uv_grid_reference.py): the same answers bit for bit, and its refusals.
A core test, so the ASan/UBSan build, wine and qemu run it too."""
import numpy as np
import pytest

from rank1_lattice import core
from rank1_lattice.errors import ParameterError
from test_scatter import plane_surface


@pytest.mark.parametrize("case", ["overlapping islands", "warped grid", "slivers and edges", "outside"])
def test_the_core_uv_lookup_equals_the_numpy_one(case):
    """scatter/uv_grid.py's lookup runs in the core (core.uv_locate); the numpy lookup it
    replaced (tests/uv_grid_reference.py) gives the same points, triangles and
    barycentrics, bit for bit: overlapping islands (the lowest triangle wins), points on
    shared edges and corners, thin triangles, and queries outside the rectangle."""
    import uv_grid_reference
    from rank1_lattice.scatter.uv_grid import UVGrid
    rng = np.random.default_rng(["overlapping islands", "warped grid", "slivers and edges", "outside"].index(case))
    lo, hi = np.zeros(2), np.ones(2)
    if case == "warped grid":
        surface = plane_surface(40, warp=0.3)
        uv = surface.uv + 0.01 * np.sin(7 * surface.uv[..., ::-1])
    else:
        count = 400
        centre = rng.uniform(0, 1, (count, 1, 2))
        uv = centre + rng.uniform(-1, 1, (count, 3, 2)) * rng.choice([0.01, 0.05, 0.3], (count, 1, 1))
        if case == "slivers and edges":
            uv[::3, 2] = 0.5 * (uv[::3, 0] + uv[::3, 1]) + 1e-9         # nearly flat triangles
            uv[1::3] = np.round(uv[1::3] * 64) / 64                      # corners on a 1/64 grid
        if case == "outside":
            lo, hi = np.array([0.2, 0.1]), np.array([0.7, 0.95])
    usable = rng.uniform(size=len(uv)) > 0.1
    queries = np.concatenate([core.points(4099, (1, 1580)), np.round(rng.uniform(-0.1, 1.1, (3000, 2)) * 64) / 64,
                              uv[:, 0], 0.5 * (uv[:, 0] + uv[:, 1]),         # grid points, corners, edge midpoints
                              0.5 * (uv[:, 0] + uv[:, 1]) * (1 + 3e-8) - 3e-8 * uv[:, 2]])   # just outside an edge
    with np.errstate(invalid="ignore", divide="ignore"):   # flat triangles: both tests see NaN alike
        got = UVGrid(uv, usable, lo, hi).locate(queries)
        want = uv_grid_reference.UVGrid(uv, usable, lo, hi).locate(queries)
    assert all(np.array_equal(a, b) for a, b in zip(got, want))
    assert 0 < len(got[0]) < len(queries)


def test_the_core_uv_lookup_refuses_a_bad_grid():
    params, cells, frame = np.zeros((2, 6)), np.array([[0, 0, 1, 1], [1, 0, 0, 1]]), np.array([0, 0, 2.0, 2.0])
    with pytest.raises(ParameterError, match="every triangle's cells inside it and in order"):
        core.uv_locate(params, cells, (2, 2), frame, np.zeros((3, 2)), 1e-9)      # the second is reversed
    with pytest.raises(ParameterError, match="1..2\\^26 cells"):
        core.uv_locate(params, np.zeros((2, 4), np.int64), (0, 2), frame, np.zeros((3, 2)), 1e-9)
    with pytest.raises(ParameterError, match="shapes"):
        core.uv_locate(params[:1], cells, (2, 2), frame, np.zeros((3, 2)), 1e-9)
    found, _ = core.uv_locate(params, np.zeros((2, 4), np.int64), (2, 2), frame, np.full((3, 2), 9.0), 1e-9)
    assert found.tolist() == [-1] * 3                                                 # outside the grid
