"""The core's Z-order curve (core.spatial_order, core_c/src/spatial_order.c) and direct
Area map (core.area_place, core_c/src/area_place.c) against the numpy code they replaced
(tests/spatial_reference.py, tests/area_reference.py): the same answers bit for bit, and
their refusals.  Core tests, so the ASan/UBSan build, wine and qemu run them too."""
import numpy as np
import pytest

from rank1_lattice import core
from rank1_lattice.errors import ParameterError


def point_sets():
    rng = np.random.default_rng(11)
    yield "random", rng.random((5000, 3))
    yield "ties", np.round(rng.random((3000, 3)) * 4) / 4             # many points share a cell
    flat = rng.random((2000, 3))
    flat[:, 1] = 0.25
    yield "flat", flat                                                   # an extent of 0
    yield "wide", rng.normal(0, 1e6, (2000, 3)) * np.array([1, 1e-9, 1])
    yield "one", np.array([[1.0, 2.0, 3.0]])
    yield "none", np.zeros((0, 3))


@pytest.mark.parametrize("bits", [1, 2, 7, 10, 16, 21])
def test_the_core_z_order_equals_the_numpy_one(bits):
    """The stable argsort of the interleaved cell codes, cells computed as numpy does."""
    import spatial_reference
    for name, points in point_sets():
        want = spatial_reference.spatial_order(points, bits) if len(points) else np.zeros(0, np.int64)
        assert np.array_equal(core.spatial_order(points, bits), want), name


def test_the_reference_moves_bit_b_to_bit_3b():
    import spatial_reference
    values = np.random.default_rng(4).integers(0, 1 << 21, 20000)
    expected = np.zeros_like(values)
    for bit in range(21):
        expected |= ((values >> bit) & 1) << (3 * bit)
    assert np.array_equal(spatial_reference.spread_bits(values), expected)


def test_the_core_z_order_refuses_bad_input():
    with pytest.raises(ParameterError, match="bits must be an integer in 1..21"):
        core.spatial_order(np.zeros((3, 3)), 22)
    with pytest.raises(ParameterError, match="finite"):
        core.spatial_order(np.array([[0, 0, np.nan]]), 10)
    with pytest.raises(ParameterError, match="their extent on each axis"):
        core.spatial_order(np.array([[0, 0, -1e308], [0, 0, 1e308]]), 10)
    with pytest.raises(ParameterError, match=r"shape \(count, 3\)"):
        core.spatial_order(np.zeros((3, 2)), 10)


def tables():
    rng = np.random.default_rng(12)
    for case in ("random", "zero areas", "one triangle", "last with area early", "tiny and huge"):
        count = {"one triangle": 1}.get(case, 3000)
        area = rng.uniform(0.1, 2.0, count)
        if case == "zero areas":
            area[rng.random(count) < 0.3] = 0.0
        if case == "last with area early":
            area[count // 2:] = 0.0
        if case == "tiny and huge":
            area *= 10.0 ** rng.integers(-12, 6, count)
        corners = rng.normal(0, 1, (count, 3, 3))
        yield case, area, rng.permutation(count), corners
    # integer areas summing to 2^13 over 2^11 triangles: targets land exactly on the
    # running sums and on the search guide's edges (queries at their fractions)
    area = rng.integers(0, 8, 2048).astype(float)
    area[-1] += 8192 - area.sum() if area.sum() < 8192 else 0
    while area.sum() > 8192:
        area[int(np.argmax(area))] -= 1
    area[-1] += 8192 - area.sum()
    yield "dyadic", area, rng.permutation(2048), rng.normal(0, 1, (2048, 3, 3))


def exact_queries(area, order, rng):
    """x on every running sum and guide edge, y random: targets exactly on the boundaries."""
    cumulative = np.cumsum(area[order])
    x = np.concatenate([cumulative[:-1] / cumulative[-1], np.arange(len(area)) / len(area)])
    return np.stack([x, rng.random(len(x))], axis=1)


def queries(rng):
    grid = core.points(8192, (1, 3001))
    edges = np.array([[0.0, 0.0], [0.0, 1 - 2 ** -53], [1 - 2 ** -53, 0.5], [0.5, 0.5], [0.25, 0.75]])
    return np.concatenate([grid, rng.random((4000, 2)), edges, np.round(rng.random((2000, 2)) * 64) / 64])


def test_the_core_area_map_equals_the_numpy_one():
    """The triangle, barycentrics and position of every point, bit for bit: zero-area
    triangles never chosen, x at 0 and just below 1, ties on the y = u diagonal, and the
    cumulative table's edges (points at k/64)."""
    import area_reference
    rng = np.random.default_rng(13)
    for case, area, order, corners in tables():
        points = queries(rng)
        if case == "dyadic":
            assert area.sum() == 8192 and area.min() >= 0
            points = np.concatenate([points, exact_queries(area, order, rng)])
        want = area_reference.area_place(area, order, corners, points)
        mine = area[order]
        cumulative = np.cumsum(mine)
        last = int(np.flatnonzero(mine > 0)[-1])
        got = core.area_place(cumulative, mine, order, last, corners.take(order, axis=0), points)
        assert all(np.array_equal(a, b) for a, b in zip(got, want)), case
        assert (area[got[0]] > 0).all(), case
        triangle, bary, _ = core.area_place(cumulative, mine, order, last, corners.take(order, axis=0), points,
                                            positions=False)
        assert np.array_equal(triangle, want[0]) and np.array_equal(bary, want[1]), case


def test_the_core_area_map_refuses_bad_tables():
    area, order, corners, points = np.ones(4), np.arange(4), np.zeros((4, 3, 3)), np.full((2, 2), 0.5)
    cumulative = np.cumsum(area)
    with pytest.raises(ParameterError, match=r"last \(4\) in 0..3 with area > 0"):
        core.area_place(cumulative, area, order, 4, corners, points)
    with pytest.raises(ParameterError, match=r"last \(1\) in 0..3 with area > 0"):
        core.area_place(cumulative, np.array([1.0, 0, 1, 1]), order, 1, corners, points)
    with pytest.raises(ParameterError, match="every order item in 0..3"):
        core.area_place(cumulative, area, np.array([0, 1, 2, 4]), 3, corners, points)
    with pytest.raises(ParameterError, match="area and order must hold 1"):
        core.area_place(cumulative, area[:3], order, 3, corners, points)
    with pytest.raises(ParameterError, match="shapes"):
        core.area_place(cumulative, area, order, 3, corners[:3], points)
