"""The core's plane-lattice points inside triangles (core.tile_count and core.tile_place,
core_c/src/tile_place.c) against an oracle in exact rational arithmetic, and their
refusals.  Core tests, so the ASan/UBSan build, wine and qemu run them too."""
import math
from fractions import Fraction

import numpy as np
import pytest

from rank1_lattice import core
from rank1_lattice.errors import ParameterError

TOLERANCE = 1e-9
UP = np.array([[[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]])           # the plane across +z: u = y, v = -x
SLANTED = np.array([[[0.6, 0.0, 0.8], [0.0, 1.0, 0.0]]])


def projected(corner, frame, inverse):
    """The corner's lattice coefficients, as exact fractions of the doubles the core
    computes them from (its projection and its inverse's products, in floats as written)."""
    u = corner[0] * frame[0][0] + corner[1] * frame[0][1] + corner[2] * frame[0][2]
    v = corner[0] * frame[1][0] + corner[1] * frame[1][1] + corner[2] * frame[1][2]
    return (Fraction(inverse[0][0] * u + inverse[0][1] * v), Fraction(inverse[1][0] * u + inverse[1][1] * v))


def oracle(corners, chart, frames, inverse, margin):
    """{(t, a, b): exact smallest barycentric} of the lattice points whose smallest exact
    barycentric is at least -margin, and the set of those within `margin` of the edge
    (where rounding may decide either way)."""
    inside, doubtful = {}, set()
    for t, triangle in enumerate(corners):
        c = [projected(p, frames[chart[t]], inverse) for p in triangle]
        det = (c[1][0] - c[0][0]) * (c[2][1] - c[0][1]) - (c[1][1] - c[0][1]) * (c[2][0] - c[0][0])
        if det == 0:
            continue
        for b in range(math.floor(min(p[1] for p in c)) - 1, math.ceil(max(p[1] for p in c)) + 2):
            for a in range(math.floor(min(p[0] for p in c)) - 1, math.ceil(max(p[0] for p in c)) + 2):
                da, db = a - c[0][0], b - c[0][1]
                w1 = (da * (c[2][1] - c[0][1]) - db * (c[2][0] - c[0][0])) / det
                w2 = ((c[1][0] - c[0][0]) * db - (c[1][1] - c[0][1]) * da) / det
                smallest = min(1 - w1 - w2, w1, w2)
                if abs(smallest) <= margin:
                    doubtful.add((t, a, b))
                if smallest >= -margin:
                    inside[(t, a, b)] = smallest
    return inside, doubtful


def placed(corners, chart, frames, inverse):
    """{(t, a, b)} the core places, each point's coefficients read back from its position."""
    counts = core.tile_count(corners, chart, frames, inverse, TOLERANCE)
    triangle, bary, xyz = core.tile_place(corners, chart, frames, inverse, TOLERANCE, int(counts.sum()))
    assert np.array_equal(np.bincount(triangle, minlength=len(corners)), counts)
    assert np.all(np.diff(triangle) >= 0)
    assert np.all(bary >= 0) and np.allclose(bary.sum(axis=1), 1.0, rtol=0, atol=1e-15)
    assert np.allclose(xyz, np.einsum("nk,nkj->nj", bary, corners[triangle]), rtol=0, atol=1e-12)
    uv = np.einsum("nj,nkj->nk", xyz, frames[chart[triangle]])
    ab = uv @ np.asarray(inverse).T
    keys = np.rint(ab).astype(np.int64)
    assert np.allclose(ab, keys, rtol=0, atol=1e-6)
    found = [(int(t), int(a), int(b)) for t, (a, b) in zip(triangle, keys)]
    assert len(set(found)) == len(found)          # no point twice in one triangle
    return set(found)


def fan_grid(k):
    """A k × k square of dyadic corners in the plane z = 0, two triangles a cell, the
    diagonals alternating: shared edges on every axis and diagonal."""
    triangles = []
    for i in range(k):
        for j in range(k):
            a, b, c, d = (i, j, 0), (i + 1, j, 0), (i + 1, j + 1, 0), (i, j + 1, 0)
            triangles += [(a, b, c), (a, c, d)] if (i + j) % 2 else [(a, b, d), (b, c, d)]
    return np.array(triangles, np.float64) / 4


def test_dyadic_points_on_edges_and_corners_go_to_every_triangle_that_holds_them():
    """Exact inputs: every lattice point in or on a triangle (on the shared edges and
    corners too) is placed by it, and none outside."""
    corners = fan_grid(6)
    chart = np.zeros(len(corners), np.int64)
    inverse = [[4.0, 0.0], [0.0, 8.0]]             # the lattice (1/4, 0), (0, 1/8): many points on edges
    inside, doubtful = oracle(corners, chart, UP, inverse, 0)
    assert placed(corners, chart, UP, inverse) == set(inside)
    assert doubtful                                  # the case has points exactly on edges
    # each lattice point of the square is placed at least once
    keys = {(a, b) for _, a, b in inside}
    assert keys == {(a, b) for a in range(0, 7) for b in range(-12, 1)}


@pytest.mark.parametrize("seed", range(4))
def test_random_triangles_and_lattices_match_the_exact_oracle(seed):
    """Random triangles and a random (reduced-looking) lattice basis: the points inside by
    more than the tolerance are all placed, the ones outside by more are not."""
    rng = np.random.default_rng(seed)
    corners = rng.normal(0, 3, (60, 3, 3))
    frames = np.concatenate([UP, SLANTED])
    chart = rng.integers(0, 2, len(corners))
    basis = np.array([[1.0, 0.3], [0.2, 0.9]]) * rng.uniform(0.2, 0.6)
    inverse = np.linalg.inv(basis)
    inside, doubtful = oracle(corners, chart, frames, inverse, 1e-7)
    got = placed(corners, chart, frames, inverse)
    sure = {key for key, smallest in inside.items() if smallest > 1e-7}
    assert sure <= got
    assert got <= set(inside)
    assert got - sure <= doubtful


def test_slivers_and_degenerate_triangles():
    sliver = np.array([[[0, 0, 0], [40, 0.001, 0], [40.0, 0.0011, 0]]])          # thin and long
    collinear = np.array([[[0, 0, 0], [1, 1, 0], [2, 2, 0]]], np.float64)
    point = np.zeros((1, 3, 3))
    corners = np.concatenate([sliver, collinear, point]).astype(np.float64)
    chart = np.zeros(3, np.int64)
    inverse = [[1.0, 0.0], [0.0, 1.0]]
    inside, _ = oracle(corners, chart, UP, inverse, 0)
    assert placed(corners, chart, UP, inverse) == set(inside)
    counts = core.tile_count(corners, chart, UP, inverse, TOLERANCE)
    assert counts[1] == counts[2] == 0


def test_first_offsets_the_triangle_index_and_parts_equal_one_call():
    corners = fan_grid(8)
    chart = np.zeros(len(corners), np.int64)
    inverse = np.array([[5.3, 1.1], [-0.7, 6.2]])
    whole = core.tile_place(corners, chart, UP, inverse, TOLERANCE, int(core.tile_count(corners, chart, UP, inverse, TOLERANCE).sum()))
    parts = []
    for start, stop in ((0, 37), (37, len(corners))):
        total = int(core.tile_count(corners[start:stop], chart[start:stop], UP, inverse, TOLERANCE).sum())
        parts.append(core.tile_place(corners[start:stop], chart[start:stop], UP, inverse, TOLERANCE, total, start))
    for k in range(3):
        assert np.array_equal(whole[k], np.concatenate([p[k] for p in parts]))


def test_the_core_tiles_refuse_bad_input():
    corners = fan_grid(2)
    chart = np.zeros(len(corners), np.int64)
    inverse = [[4.0, 0.0], [0.0, 4.0]]
    total = int(core.tile_count(corners, chart, UP, inverse, TOLERANCE).sum())
    with pytest.raises(ParameterError, match="exactly as long as the points"):
        core.tile_place(corners, chart, UP, inverse, TOLERANCE, total - 1)
    with pytest.raises(ParameterError, match="exactly as long as the points"):
        core.tile_place(corners, chart, UP, inverse, TOLERANCE, total + 1)
    with pytest.raises(ParameterError, match=r"every chart item must be in 0\.\.0"):
        core.tile_count(corners, chart + 1, UP, inverse, TOLERANCE)
    with pytest.raises(ParameterError, match=r"the tolerance in \[0, 1\)"):
        core.tile_count(corners, chart, UP, inverse, 1.0)
    with pytest.raises(ParameterError, match="finite"):
        core.tile_count(corners, chart, UP, [[np.nan, 0], [0, 1]], TOLERANCE)
    bad = corners.copy()
    bad[0, 0, 0] = np.inf
    with pytest.raises(ParameterError, match="finite"):
        core.tile_count(bad, chart, UP, inverse, TOLERANCE)
    with pytest.raises(ParameterError, match="1e9 lattice rows"):
        core.tile_count(corners, chart, UP, [[1e10, 0], [0, 1e10]], TOLERANCE)
    with pytest.raises(ParameterError, match=r"shapes \(T, 3, 3\), \(T,\)"):
        core.tile_count(corners[:1], chart, UP, inverse, TOLERANCE)
