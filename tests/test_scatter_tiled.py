"""The tiled even Area spread (scatter/tiled.py): exact counts, points on the surface, the
3D distance the throw promises across charts and stacked sheets, density by area, its
route from scatter() above the disk sets' count, progress and cancel."""
import math

import numpy as np
import pytest

from rank1_lattice import scatter
from rank1_lattice.control import Control
from rank1_lattice.errors import Cancelled, ParameterError
from rank1_lattice.scatter import disks, tiled
from rank1_lattice.scatter.pairs import close_pairs


def lat_long_sphere(rings=24, segments=48):
    th, ph = np.linspace(0, np.pi, rings + 1), np.linspace(0, 2 * np.pi, segments + 1)
    t, p = np.meshgrid(th, ph, indexing="ij")
    vertices = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], -1).reshape(-1, 3)
    r, s = np.meshgrid(np.arange(rings), np.arange(segments), indexing="ij")
    a, b = r * (segments + 1) + s, r * (segments + 1) + s + 1
    c, d = a + segments + 1, b + segments + 1
    triangles = np.concatenate([np.stack([a, c, d], -1).reshape(-1, 3), np.stack([a, d, b], -1).reshape(-1, 3)])
    return scatter.surface_from_arrays(vertices, triangles)          # the poles' triangles have no area


def squares(heights, size=1.0, tilt=0.0):
    """Squares of two triangles each, one above the other at `heights` (z), tilted about x."""
    vertices, triangles = [], []
    for k, h in enumerate(heights):
        for x, y in ((0, 0), (size, 0), (size, size), (0, size)):
            vertices.append((x, y * math.cos(tilt), h + y * math.sin(tilt)))
        triangles += [(4 * k, 4 * k + 1, 4 * k + 2), (4 * k, 4 * k + 2, 4 * k + 3)]
    return scatter.surface_from_arrays(np.array(vertices, float), np.array(triangles))


def tiled_points(surface, count, control=None):
    lattice = scatter.choose_lattice("LATTICE", count, None, 2, (1, 1))
    return scatter.scatter_area_tiled(surface, lattice, count, control=control)


def nearest(positions, spacing):
    """Each point's distance to its nearest other point (pairs within a radius grown from
    1.5 × spacing until every point has one)."""
    radius = 1.5 * spacing
    while True:
        i, j, d = close_pairs(positions, radius)
        best = np.full(len(positions), np.inf)
        np.minimum.at(best, i, d)
        np.minimum.at(best, j, d)
        if np.isfinite(best).all():
            return best
        radius *= 2


def areas(surface):
    return surface.face_normals()[1]


@pytest.mark.parametrize("count", [500, 3000, 20000])
def test_exact_count_on_the_surface_and_evenly_spread(count):
    surface = lat_long_sphere()
    points = tiled_points(surface, count)
    assert points.count == count
    assert np.array_equal(points.positions, tiled_points(surface, count).positions)       # deterministic
    # on its triangle: at its clipped barycentrics (the poles' slivers, two corners 1e-17
    # apart, have no usable plane to test against)
    assert points.barycentric.min() >= 0 and np.allclose(points.barycentric.sum(axis=1), 1)
    corners = surface.corners[points.triangle]
    assert np.abs(np.einsum("nk,nkj->nj", points.barycentric, corners) - points.positions).max() < 1e-12
    assert areas(surface)[points.triangle].min() > 0                                      # never a pole triangle
    spacing = disks.hexagonal_spacing(float(areas(surface).sum()), count)
    nn = nearest(points.positions, spacing)
    # inside a chart the lattice's spacing; across charts no closer than the throw's radius
    assert nn.min() >= 0.7 * spacing and nn.std() / nn.mean() < 0.08                    # Random: ~0 and ~0.5


def test_density_follows_area_within_the_charts_tilt():
    """On a sphere equal steps of z have equal area: each of 8 bands holds its share
    within 12 % (a chart's tilt costs at most 11 % of its density)."""
    surface = lat_long_sphere(48, 96)
    count = 40000
    z = tiled_points(surface, count).positions[:, 2]
    band = np.minimum(((z + 1) / 2 * 8).astype(int), 7)
    share = np.bincount(band, minlength=8) / (count / 8)
    assert np.all(np.abs(share - 1) < 0.12), share


def test_stacked_sheets_closer_than_the_spacing_keep_the_distance():
    """Two squares facing the same way, 0.3 of the spacing apart: their points share the
    chart's lattice positions, and the throw keeps one of each pair, the one met first
    (the count is made up by a denser lattice, and no two points come closer than the
    radius)."""
    count = 2000
    spacing = disks.hexagonal_spacing(2.0, count)
    surface = squares([0.0, 0.3 * spacing])
    points = tiled_points(surface, count)
    assert points.count == count
    assert nearest(points.positions, spacing).min() >= tiled.THIN * 0.65 * spacing
    xy = np.round(points.positions[:, :2] / spacing * 1e6)
    assert len(np.unique(xy, axis=0)) == count                                  # none above another


def test_points_on_shared_edges_are_placed_once():
    """A flat square of many triangles in one chart: the lattice runs across the edges, the
    points on them (taken by both triangles) are thrown once, and the spread is the
    lattice itself (min NN / mean NN 1)."""
    vertices = np.array([(x, y, 0.0) for y in np.linspace(0, 1, 9) for x in np.linspace(0, 1, 9)])
    idx = np.arange(81).reshape(9, 9)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    surface = scatter.surface_from_arrays(vertices, np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)]))
    points = tiled_points(surface, 4096)
    nn = nearest(points.positions, disks.hexagonal_spacing(1.0, 4096))
    assert points.count == 4096
    assert nn.min() / nn.mean() > 0.99
    i, _, _ = close_pairs(points.positions, 1e-9)
    assert len(i) == 0


def test_a_box_gets_each_face_by_its_area():
    """Within 7 %: the points on an edge between two faces go to the face met first along
    the curve, and the lattice's phase against each face's border moves its count."""
    corners = np.array([(x, y, z) for x in (0, 2.0) for y in (0, 1.0) for z in (0, 0.5)])
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    triangles = np.array([t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))])
    surface = scatter.surface_from_arrays(corners, triangles, np.repeat(np.arange(6), 2))
    count = 6000
    points = tiled_points(surface, count)
    share = np.bincount(points.face_index, minlength=6) / count
    area = np.bincount(np.repeat(np.arange(6), 2), areas(surface)) / areas(surface).sum()
    assert points.count == count and np.all(np.abs(share - area) < 0.07 * area)


def test_scatter_tiles_an_even_lattice_above_the_disk_sets_count():
    surface = squares([0.0])
    count = scatter.MAX_DISK_COUNT + 1
    lattice, points = scatter.scatter(surface, count, placement="AREA")
    assert points.count == points.requested == count and lattice.kind == "LATTICE"
    spacing = disks.hexagonal_spacing(1.0, count)
    assert nearest(points.positions, spacing).min() / spacing > 0.85
    assert points.uv.min() >= 0 and points.uv.max() < 1        # the point's place in the tile


def test_progress_and_cancel():
    surface = lat_long_sphere()
    control = Control()
    points = tiled_points(surface, 3000, control)
    assert points.count == 3000 and control.progress == 1.0
    stopped = Control()
    stopped.cancel()
    with pytest.raises(Cancelled):
        tiled_points(surface, 3000, stopped)


def test_passes_that_never_reach_the_count_are_a_clear_error(monkeypatch):
    """Stacked sheets lose most of the first pass's points to the throw; with one pass
    allowed, the count is not reached."""
    monkeypatch.setattr(tiled, "PASSES", 1)
    spacing = disks.hexagonal_spacing(1.0, 2000)
    with pytest.raises(ParameterError, match="count: the tiled even spread found too few points for 2000"):
        tiled_points(squares([0.0, 0.1 * spacing, 0.2 * spacing]), 2000)


def test_the_throw_in_two_halves_keeps_the_distance(monkeypatch):
    """From HALVES_FROM points the throw runs on the two halves of the order at once, then
    drops the second half's points too close to the first's: no pair closer than the
    radius, and about the points one throw keeps (the seam between the halves may keep a
    few less)."""
    surface = lat_long_sphere(48, 96)
    count = 30000
    whole = tiled_points(surface, count)
    monkeypatch.setattr(tiled, "HALVES_FROM", 1000)
    halves = tiled_points(surface, count)
    assert halves.count == count
    assert np.array_equal(halves.positions, tiled_points(surface, count).positions)
    spacing = disks.hexagonal_spacing(float(areas(surface).sum()), count)
    assert nearest(halves.positions, spacing).min() >= 0.7 * spacing
    assert nearest(halves.positions, spacing).min() >= 0.99 * nearest(whole.positions, spacing).min()


def test_the_two_halves_throw_leaves_no_pair_closer_than_the_radius(monkeypatch):
    rng = np.random.default_rng(5)
    xyz = np.concatenate([rng.random((20000, 3)) * [1, 1, 0.01], rng.random((20000, 3)) * [1, 1, 0.01] + [0.98, 0, 0]])
    radius = 0.01
    from rank1_lattice import core
    full = core.dart_throw(xyz, radius, np.arange(len(xyz)))
    monkeypatch.setattr(tiled, "HALVES_FROM", 1000)
    taken = tiled._thin(xyz, radius, None)
    i, j, _ = close_pairs(xyz[taken], radius)
    assert len(i) == 0
    # the halves overlap in a strip 0.02 wide: only there can the answer differ
    assert np.array_equal(taken[xyz[:, 0] < 0.97], full[xyz[:, 0] < 0.97])
    assert abs(int(taken.sum()) - int(full.sum())) < 0.02 * full.sum()
