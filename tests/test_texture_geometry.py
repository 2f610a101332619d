"""Pixels to lattice cells: nearest point (Voronoi), exact indices, Delaunay triangles.

Checked against brute force over all n points on the torus, with reduced
bases from the independent oracle (no C core needed).
"""
import numpy as np
import pytest

import oracle
from texture_helpers import brute_nearest

from rank1_lattice.errors import ParameterError
from rank1_lattice.texture import kernels
from rank1_lattice.texture.geometry import CellCoordinates, LatticeGeometry, aspect_of, cell_map

CASES = [  # n, g, aspect, W, H (W:H matches the aspect)
    (89, (1, 55), (1, 1), 40, 40),
    (64, (1, 24), (1, 1), 30, 30),
    (100, (10, 3), (2, 1), 60, 30),
    (56, (4, 45), (4, 1), 48, 12),
    (512, (4, 45), (4, 1), 64, 16),
    (97, (1, 30), (5, 3), 50, 30),
    (1024, (7, 93), (1, 1), 33, 33),
]


def geometry(n, g, aspect):
    return LatticeGeometry(n, g, oracle.reduced_basis(n, g, aspect), aspect)


@pytest.mark.parametrize("n, g, aspect, width, height", CASES)
def test_nearest_matches_brute_force(n, g, aspect, width, height):
    cells = cell_map(geometry(n, g, aspect), width, height)
    expected, best, second = brute_nearest(n, g, aspect, width, height)
    differs = cells != expected
    # a different answer is only allowed where the two nearest points are equidistant
    assert np.all(second[differs] - best[differs] < 1e-12)
    assert differs.mean() < 0.05


def test_index_of_is_exact_for_every_point():
    n, g = 360, (12, 7)            # gcd(g1, n) = 12: the non-Korobov branch
    geo = geometry(n, g, (1, 1))
    for i in range(n):
        point = ((i * g[0]) % n + 3 * n, (i * g[1]) % n - 2 * n)
        assert geo.index_of(point) == i
    with pytest.raises(ParameterError):
        geo.index_of((1, 0))


def test_large_n_indices_stay_exact():
    """n near 2^30: the index of each pixel's cell gives a point no lattice neighbour beats."""
    n, g = 2 ** 30 + 3, (1, 519_249_023)
    b1, b2 = oracle.reduced_basis(n, g)
    geo = LatticeGeometry(n, g, (b1, b2))
    size = 48
    cells = cell_map(geo, size, size)
    for r in range(0, size, 5):
        for c in range(0, size, 5):
            i = int(cells[r, c])
            # pixel centre and the found point in n-scaled units, point unwrapped next to the pixel
            px, py = (2 * c + 1) * n / (2 * size), (2 * (size - r) - 1) * n / (2 * size)
            qx, qy = (i * g[0]) % n, (i * g[1]) % n
            qx -= n * round((qx - px) / n)
            qy -= n * round((qy - py) / n)
            best = (qx - px) ** 2 + (qy - py) ** 2
            for k1 in range(-2, 3):
                for k2 in range(-2, 3):
                    ox = qx + k1 * b1[0] + k2 * b2[0] - px
                    oy = qy + k1 * b1[1] + k2 * b2[1] - py
                    assert ox * ox + oy * oy >= best * (1 - 1e-12)


def test_bad_bases_are_refused():
    n, g = 89, (1, 55)
    with pytest.raises(ParameterError, match="not reduced"):
        LatticeGeometry(n, g, ((1, 55), (0, 89)))
    with pytest.raises(ParameterError, match="does not span"):
        LatticeGeometry(n, g, ((1, 55), (2, 110)))


@pytest.mark.parametrize("n, g, aspect, width, height", CASES[:4])
def test_triangles_interpolate_the_pixel_position(n, g, aspect, width, height):
    geo = geometry(n, g, aspect)
    cells = CellCoordinates(geo, width, height, 0, height)
    corners = [(np.broadcast_to(cells.corner(k1, k2), cells.frac_s.shape), np.broadcast_to(w, cells.frac_s.shape))
               for k1, k2, w in kernels.taps(cells, "linear")]
    indices, weights = np.stack([c for c, _ in corners]), np.stack([w for _, w in corners])
    assert np.all(weights >= -1e-12) and np.allclose(weights.sum(axis=0), 1.0)
    pts = geo.points_int() / n
    u = ((np.arange(width) + 0.5) / width)[None, :]
    v = ((height - np.arange(height) - 0.5) / height)[:, None]
    for axis, coord in ((0, u), (1, v)):
        delta = pts[indices, axis] - coord
        delta -= np.round(delta)                       # torus: vertex nearest to the pixel
        assert np.allclose((weights * delta).sum(axis=0), 0.0, atol=1e-12)
    # the nearest lattice point is a vertex of the containing Delaunay triangle
    assert np.mean(np.any(indices == cells.nearest()[None], axis=0)) > 0.97


def test_aspect_is_reduced():
    assert aspect_of(512, 600) == (64, 75)
    assert aspect_of(1024, 512) == (2, 1)
