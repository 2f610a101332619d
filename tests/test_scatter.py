"""Rank-1 scatter placement (numpy), checked independently of the code under test.

The lattice numerators come from Python integers (i·g mod n); which UV
triangle holds a point is decided by brute force over every triangle with
exact rational orientation tests; positions are rebuilt from barycentrics
solved per point with numpy.linalg.solve.
"""
import math
from fractions import Fraction

import numpy as np
import pytest

from rank1_lattice import core, limits, scatter
from rank1_lattice.control import Control
from rank1_lattice.errors import BudgetError, Cancelled, ParameterError


def grid(k, warp=0.0, seed=0):
    """A k × k quad grid on [0, 1]², split into triangles, z warped; uv = (x, y)."""
    xs = np.linspace(0.0, 1.0, k + 1)
    x, y = np.meshgrid(xs, xs)
    z = warp * np.sin(3 * x) * np.cos(2 * y)
    vertices = np.stack([x.ravel(), y.ravel(), z.ravel()], 1)
    idx = np.arange((k + 1) ** 2).reshape(k + 1, k + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    triangles = np.stack([np.stack([a, b, c], 1), np.stack([a, c, d], 1)], 1).reshape(-1, 3)
    faces = np.repeat(np.arange(k * k), 2)
    return vertices, triangles, faces


def plane_surface(k=6, warp=0.0):
    vertices, triangles, faces = grid(k, warp)
    return scatter.surface_from_arrays(vertices, triangles, faces, uv=vertices[triangles][:, :, :2])


def numerators(n, g):
    return np.array([[(i * g[0]) % n, (i * g[1]) % n] for i in range(n)], dtype=np.int64)


def orient(a, b, c):
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


def contains(tri, q):
    """Exact: q in the closed triangle (rational arithmetic on the float values)."""
    t = [(Fraction(float(u)), Fraction(float(v))) for u, v in tri]
    q = (Fraction(float(q[0])), Fraction(float(q[1])))
    s = [orient(t[0], t[1], q), orient(t[1], t[2], q), orient(t[2], t[0], q)]
    return all(v >= 0 for v in s) or all(v <= 0 for v in s)


def test_uv_points_are_the_lattice_exactly():
    n, g = 1000, (1, 233)
    surface = plane_surface(5, warp=0.3)
    points = scatter.scatter_uv(surface, core.points(n, g))
    assert points.count == n                      # the grid covers the whole unit square
    assert np.array_equal(points.index, np.arange(n))
    scaled = points.uv * n
    assert np.abs(scaled - np.round(scaled)).max() < 1e-9
    assert np.array_equal(np.round(scaled).astype(np.int64), numerators(n, g))
    assert np.allclose(points.rank, np.arange(n) / n)


def test_uv_placement_matches_brute_force():
    # A warped grid whose UVs are jittered and cover only part of the square: some points drop.
    vertices, triangles, faces = grid(4, warp=0.5)
    rng = np.random.default_rng(3)
    uv_vertices = 0.1 + 0.8 * vertices[:, :2] + rng.uniform(-0.02, 0.02, (len(vertices), 2))
    uv = uv_vertices[triangles]
    surface = scatter.surface_from_arrays(vertices, triangles, faces, uv=uv)
    n, g = 377, (1, 233)
    unit = core.points(n, g)
    points = scatter.scatter_uv(surface, unit)
    placed = dict(zip(points.index.tolist(), range(points.count)))
    for i in range(n):
        holders = [t for t in range(len(triangles)) if contains(uv[t], unit[i])]
        if not holders:
            assert i not in placed
            continue
        j = placed[i]
        assert points.triangle[j] == holders[0]            # the lowest triangle wins on shared edges
        t = holders[0]
        # Barycentrics solved independently from the UV triangle, then the 3D point from them.
        m = np.array([[uv[t, 1, 0] - uv[t, 0, 0], uv[t, 2, 0] - uv[t, 0, 0]],
                      [uv[t, 1, 1] - uv[t, 0, 1], uv[t, 2, 1] - uv[t, 0, 1]]])
        b1, b2 = np.linalg.solve(m, unit[i] - uv[t, 0])
        expected = (1 - b1 - b2) * vertices[triangles[t, 0]] + b1 * vertices[triangles[t, 1]] + b2 * vertices[triangles[t, 2]]
        assert np.allclose(points.positions[j], expected, atol=1e-9)
        assert points.face_index[j] == faces[t]
    assert 0 < points.count < n


def test_uv_lookup_with_overlapping_islands_matches_brute_force():
    # Random UV triangles of many sizes that overlap: cells list several triangles, and
    # the lowest one containing a point must win (the grid sorts packed cell keys).
    rng = np.random.default_rng(11)
    count = 60
    centre = rng.uniform(0, 1, (count, 1, 2))
    uv = centre + rng.uniform(-1, 1, (count, 3, 2)) * rng.choice([0.02, 0.1, 0.4], (count, 1, 1))
    vertices = np.concatenate([uv, rng.uniform(0, 1, (count, 3, 1))], axis=2).reshape(-1, 3)
    surface = scatter.surface_from_arrays(vertices, np.arange(3 * count).reshape(-1, 3), uv=uv)
    n, g = 997, (1, 364)
    unit = core.points(n, g)
    # the lookup itself (the placement then also thins pairs across the 60 islands)
    from rank1_lattice.scatter.uv_grid import UVGrid
    kept, triangle, _ = UVGrid(surface.uv, np.ones(count, bool), np.zeros(2), np.ones(2)).locate(unit)
    placed = dict(zip(kept.tolist(), triangle.tolist()))
    for i in range(n):
        holders = [t for t in range(count) if contains(uv[t], unit[i])]
        assert placed.get(i) == (holders[0] if holders else None), i
    assert 0 < len(kept) < n
    # queries outside the grid's rectangle are left out, the others found as before
    lo, hi = np.array([0.2, 0.3]), np.array([0.8, 0.9])
    kept, triangle, _ = UVGrid(surface.uv, np.ones(count, bool), lo, hi).locate(unit)
    inside = [i for i in range(n) if (lo <= unit[i]).all() and (unit[i] < hi).all()]
    assert dict(zip(kept.tolist(), triangle.tolist())) == {i: t for i, t in placed.items() if i in inside}
    assert 0 < len(kept) < len(inside)


def test_the_uv_aspect_counts_every_triangle_in_any_order():
    """The aspect is the UV-area-weighted RMS of ∂P/∂u and ∂P/∂v over every triangle, so
    the same mesh with its faces in another order gets the same lattice (a strided sample
    of 65,536 triangles did not: Blender's primitives change their face order from run to
    run).  Reference: the Jacobians of every triangle, weighted by hand."""
    vertices, triangles, faces = grid(190, 0.4)                      # 72,200 triangles
    uv = vertices[triangles][:, :, :2] * np.array([1.0, 0.6]) ** vertices[triangles][:, :, 1:2]
    surface = scatter.surface_from_arrays(vertices, triangles, faces, uv=uv)
    jacobian, det = surface.uv_jacobians(np.arange(surface.count))
    weight = np.abs(det)
    su, sv = (math.sqrt(np.sum(weight * np.sum(jacobian[:, :, k] ** 2, axis=1)) / weight.sum()) for k in (0, 1))
    lo, hi = scatter.uv_domain(surface, "BOUNDS")
    ratio = Fraction(su * float(hi[0] - lo[0]) / (sv * float(hi[1] - lo[1]))).limit_denominator(64)
    assert scatter.uv_aspect(surface, lo, hi) == (ratio.numerator, ratio.denominator) != (1, 1)
    for seed in range(3):
        order = np.random.default_rng(seed).permutation(len(triangles))
        shuffled = scatter.surface_from_arrays(vertices, triangles[order], faces[order], uv=uv[order])
        assert scatter.uv_aspect(shuffled, lo, hi) == (ratio.numerator, ratio.denominator)


def test_work_in_parts_on_threads_is_the_same(monkeypatch):
    from rank1_lattice.scatter import threads, uv_grid
    surface = plane_surface(7, warp=0.3)
    grid = uv_grid.UVGrid(surface.uv, np.ones(surface.count, bool), np.zeros(2), np.ones(2))
    queries = np.random.default_rng(5).uniform(-0.1, 1.1, (5000, 2))
    unit = core.points(5003, (1, 1476))
    alone, placed = grid.locate(queries), scatter.scatter_uv(surface, unit)
    monkeypatch.setattr(threads, "ITEMS_PER_THREAD", 700)
    for count in (2, 3, 7):
        assert all(np.array_equal(a, b) for a, b in zip(alone, grid.locate(queries, threads=count))), count
    parted = scatter.scatter_uv(surface, unit)                  # the lookup and the positions in parts
    assert np.array_equal(parted.positions, placed.positions) and np.array_equal(parted.index, placed.index)
    assert 0 < len(alone[0]) < len(queries)
    assert [len(p) for p in threads.in_parts(lambda a, b: range(a, b), 2100, threads=3)] == [700, 700, 700]


def test_sort_by_key_is_a_stable_sort():
    # The packed-key sort, and the argsort it falls back to when a key would overflow.
    from rank1_lattice.scatter.sorting import sort_by_key
    cells = np.random.default_rng(5).integers(0, 300, 4000)
    expected = np.argsort(cells, kind="stable")
    for values in (cells, cells + (1 << 56)):
        order, sorted_cells = sort_by_key(values)
        assert np.array_equal(order, expected) and np.array_equal(sorted_cells, values[expected])


def test_points_lie_on_their_triangle_with_unit_face_normals():
    surface = plane_surface(7, warp=0.8)
    for points in (scatter.scatter_uv(surface, core.points(2000, (1, 1364))),
                   scatter.scatter_area(surface, core.points(2000, (1, 1364)))):
        p = surface.corners[points.triangle]
        normal = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        distance = np.einsum("nj,nj->n", points.positions - p[:, 0], normal)
        assert np.abs(distance).max() < 1e-12               # in the triangle's plane
        assert points.barycentric.min() >= 0 and np.allclose(points.barycentric.sum(1), 1)
        assert np.allclose(points.normals, normal)


def test_overlapping_islands_lowest_face_wins():
    # Two faces with the same UV triangle, the second listed first in space.
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 5], [1, 0, 5], [0, 1, 5]], float)
    triangles = np.array([[0, 1, 2], [3, 4, 5]])
    uv = np.array([[[0, 0], [1, 0], [0, 1]]] * 2, float)
    surface = scatter.surface_from_arrays(vertices, triangles, [7, 3], uv=uv)
    points = scatter.scatter_uv(surface, core.points(64, (1, 19)))
    assert set(points.triangle.tolist()) == {0} and set(points.face_index.tolist()) == {7}
    assert np.all(points.positions[:, 2] == 0)


def test_area_placement_counts_are_proportional_to_area():
    # The lattice's x coordinates are exactly k/n (gcd(g1, n) = 1), so every triangle's
    # share of the cumulative area table holds n·A_t/A points, give or take one.
    vertices, triangles, faces = grid(3, warp=0.7)
    surface = scatter.surface_from_arrays(vertices, triangles, faces)
    n, g = 4096, (1, 1053)
    points = scatter.scatter_area(surface, core.points(n, g))
    p = surface.corners
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    counts = np.bincount(points.triangle, minlength=len(area))
    assert np.abs(counts - n * area / area.sum()).max() <= 1.0 + 1e-9
    assert points.count == n and np.array_equal(points.index, np.arange(n))


def test_square_to_triangle_is_area_preserving():
    # Heitz's map (in the core's area_place): equal areas in the square map to equal areas: a fine grid of cells lands uniformly.
    u, v = (a.ravel() for a in np.meshgrid((np.arange(200) + 0.5) / 200, (np.arange(200) + 0.5) / 200))
    corners = np.eye(3)[None]            # one triangle whose corners make a position its barycentrics
    _, b, xyz = core.area_place(np.ones(1), np.ones(1), np.zeros(1, np.int64), 0, corners, np.stack([u, v], 1))
    assert np.array_equal(b, xyz)
    assert b.min() >= 0 and np.allclose(b.sum(1), 1)
    histogram = np.histogram2d(b[:, 0], b[:, 1], bins=4, range=[[0, 1], [0, 1]])[0]
    inside = histogram[np.add.outer(np.arange(4), np.arange(4)) < 3]   # cells wholly inside the triangle
    assert np.allclose(inside / inside.mean(), 1, atol=0.02)


def test_sequence_is_progressive_points_that_stay_do_not_move():
    surface = plane_surface(6, warp=0.4)
    base, g = 2, (1, 182667)
    full = core.sequence_points(1024, base, g)
    for place in (lambda pts: scatter.scatter_uv(surface, pts), lambda pts: scatter.scatter_area(surface, pts)):
        everything, half = place(full), place(full[:512])
        kept = everything.rank < 0.5           # density 1 -> 0.5 by comparing rank
        assert np.array_equal(everything.index[kept], half.index)
        assert np.array_equal(everything.positions[kept], half.positions)


def test_repeat_tiles_the_lattice_and_keeps_rank_progressive():
    surface = plane_surface(4)
    n, g, r = 89, (1, 55), 3
    points = scatter.scatter_uv(surface, core.points(n, g), repeat=r)
    assert points.total == n * r * r and points.count == n * r * r
    scaled = np.round(points.uv * r * n).astype(np.int64) % n     # each copy is the lattice again
    i = points.index // (r * r)
    assert np.array_equal(scaled, numerators(n, g)[i])
    assert np.all((points.rank * n > i - 1e-9) & (points.rank * n < i + 1))   # rank ≈ i / n


def test_bounds_domain_and_deterministic():
    surface = plane_surface(4)
    shifted = scatter.surface_from_arrays(surface.corners.reshape(-1, 3), np.arange(surface.count * 3).reshape(-1, 3),
                                          uv=surface.uv * 2 + 3)
    a = scatter.scatter(shifted, 500, domain="BOUNDS")[1]
    b = scatter.scatter(shifted, 500, domain="BOUNDS")[1]
    assert a.count == 500 and np.array_equal(a.positions, b.positions)
    assert scatter.scatter(shifted, 500, domain="UNIT")[1].count == 0      # UVs in [3, 5]²: none in the unit square


def test_searched_lattice_uses_the_surface_aspect():
    vertices, triangles, faces = grid(4)
    stretched = vertices * [4.0, 1.0, 1.0]                     # 4 wide, 1 deep, uv still the unit square
    surface = scatter.surface_from_arrays(stretched, triangles, faces, uv=vertices[triangles][:, :, :2])
    lattice, _ = scatter.scatter(surface, 512)
    assert lattice.aspect == (4, 1)
    assert lattice.g == core.search(512, "exact", aspect=(4, 1)).g


def test_zero_area_faces_get_no_points():
    vertices, triangles, faces = grid(2)
    vertices = np.vstack([vertices, [[0.5, 0.5, 0], [0.5, 0.5, 0]]])
    triangles = np.vstack([triangles, [[4, len(vertices) - 2, len(vertices) - 1]]])   # a degenerate sliver
    surface = scatter.surface_from_arrays(vertices, triangles, uv=np.vstack([vertices[triangles[:-1]][:, :, :2], [[[0, 0], [1, 0], [0, 1]]]]))
    for points in (scatter.scatter_uv(surface, core.points(300, (1, 121))), scatter.scatter_area(surface, core.points(300, (1, 121)))):
        assert len(surface.corners) - 1 not in points.triangle
        assert points.skipped_triangles == 1


@pytest.mark.parametrize("make, message", [
    (lambda: scatter.surface_from_arrays(np.zeros((3, 3)), np.zeros((0, 3), int)), "no faces"),
    (lambda: scatter.surface_from_arrays(np.zeros((3, 3)), [[0, 1, 2]]), "zero area"),
    (lambda: scatter.scatter(plane_surface(2), 10, placement="UV").__class__ and
     scatter.scatter_uv(scatter.surface_from_arrays(*grid(2)[:2]), core.points(10, (1, 3))), "no UV map"),
    (lambda: scatter.scatter_uv(scatter.surface_from_arrays(*grid(2)[:2], uv=np.zeros((8, 3, 2))), core.points(10, (1, 3))),
     "zero area in the UV map"),
    (lambda: scatter.scatter_uv(plane_surface(2), core.points(10, (1, 3)), repeat=0), "repeat must be"),
    (lambda: scatter.scatter(plane_surface(2), 10, placement="SPHERE"), "placement must be"),
    (lambda: scatter.scatter(plane_surface(2), 10, kind="SEQUENCE", base=1), "base must be"),
    (lambda: scatter.scatter(plane_surface(2), 10, g=(2, 4)), "g"),
    (lambda: scatter.surface_from_arrays([[np.nan, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]]), "non-finite"),
])
def test_bad_input_is_one_clear_error(make, message):
    with pytest.raises(ParameterError, match=message):
        make()


def test_count_over_the_memory_budget_is_refused_before_work():
    limits.set_budget(1 << 20)
    try:
        with pytest.raises(BudgetError, match="scatter of 100000 points"):
            scatter.scatter(plane_surface(2), 100000)
    finally:
        limits.set_budget(None)


def test_non_manifold_mesh_is_scattered_face_by_face():
    # Three triangles on one edge (non-manifold) and a loose one: every face gets its share.
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [5, 5, 5], [6, 5, 5], [5, 6, 5]], float)
    triangles = np.array([[0, 1, 2], [0, 1, 3], [0, 1, 4], [5, 6, 7]])
    points = scatter.scatter_area(scatter.surface_from_arrays(vertices, triangles), core.points(400, (1, 153)))
    assert np.array_equal(np.bincount(points.triangle), [100, 100, 100, 100])


def triangle_areas(surface):
    p = surface.corners
    return 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)


@pytest.mark.parametrize("n", [1000, 4000, 10000, 1024, 4096, 997, 7919])
def test_direct_area_counts_for_any_n(n):
    # The searched g often shares a factor with n (n = 1000: g = (24, 23)); the Area table
    # then uses the sheared generator whose first coordinate is coprime to n.
    vertices, triangles, faces = grid(6, warp=0.7)
    surface = scatter.surface_from_arrays(vertices, triangles, faces)
    lattice, points = scatter.scatter(surface, n, placement="AREA", spread="DIRECT")
    g1, g2 = lattice.area_g
    assert np.gcd(g1, n) == 1 and g2 == lattice.g[1]
    assert any((lattice.g[0] + t * g2 - g1) % n == 0 for t in range(64))      # a shear of the same g
    area = triangle_areas(surface)
    counts = np.bincount(points.triangle, minlength=len(area))
    assert np.abs(counts - n * area / area.sum()).max() <= 1.0 + 1e-9
    assert points.count == points.requested == n


def test_direct_area_with_a_custom_g_sharing_a_factor():
    surface = scatter.surface_from_arrays(*grid(5, warp=0.3))
    lattice, points = scatter.scatter(surface, 1000, placement="AREA", spread="DIRECT", g=(24, 23))
    assert lattice.g == (24, 23) and lattice.area_g == (47, 23)
    x = (np.arange(1000) * 47) % 1000
    assert len(np.unique(x)) == 1000                  # every first coordinate k/n once
    area = triangle_areas(surface)
    assert np.abs(np.bincount(points.triangle, minlength=len(area)) - 1000 * area / area.sum()).max() <= 1 + 1e-9


def test_direct_area_sequence_prefixes_with_an_even_g1():
    # base 2, g1 even: the first coordinate would take only half the values; sheared, every
    # power-of-two prefix is a lattice whose first coordinate generates Z/2^m.
    surface = scatter.surface_from_arrays(*grid(4, warp=0.5))
    area = triangle_areas(surface)
    lattice, points = scatter.scatter(surface, 4096, placement="AREA", spread="DIRECT", kind="SEQUENCE",
                                      g=(2, 1))
    assert lattice.area_g[0] % 2 == 1
    for m in (8, 10, 12):
        counts = np.bincount(points.triangle[:1 << m], minlength=len(area))
        assert np.abs(counts - (1 << m) * area / area.sum()).max() <= 1 + 1e-9


def nearest(positions):
    d = np.linalg.norm(positions[:, None] - positions[None], axis=2)
    np.fill_diagonal(d, np.inf)
    return d.min(axis=1)


@pytest.mark.parametrize("kind", ["LATTICE", "SEQUENCE"])
def test_even_area_is_exact_on_the_surface_and_spread(kind):
    vertices, triangles, faces = grid(8, warp=0.6)
    surface = scatter.surface_from_arrays(vertices, triangles, faces)
    count = 1000
    _, points = scatter.scatter(surface, count, placement="AREA", kind=kind)
    again = scatter.scatter(surface, count, placement="AREA", kind=kind)[1]
    assert points.count == count and np.array_equal(points.positions, again.positions)
    # on its triangle: in the plane, barycentrics inside
    p = surface.corners[points.triangle]
    normal = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    assert np.abs(np.einsum("nj,nj->n", points.positions - p[:, 0], normal)).max() < 1e-12
    assert points.barycentric.min() >= 0
    area = triangle_areas(surface).sum()
    spacing = np.sqrt(2 * area / (np.sqrt(3) * count))
    nn = nearest(points.positions)
    assert nn.min() > 0.6 * spacing and nn.std() / nn.mean() < 0.15      # Random: ~0.01 and ~0.5
    # uniform by area: the share of x < 0.5 is its share of the area, within 3%
    tri_area = triangle_areas(surface)
    left = surface.corners.mean(axis=1)[:, 0] < 0.5
    expected = count * tri_area[left].sum() / area
    assert abs((points.positions[:, 0] < 0.5).sum() - expected) < 0.03 * count
    if kind == "SEQUENCE":                 # the first half is spread at its own spacing
        half = points.positions[points.rank < 0.5]
        assert len(half) == count // 2
        assert nearest(half).min() > 0.6 * np.sqrt(2 * area / (np.sqrt(3) * len(half)))


class RecordingControl(Control):
    """A Control that keeps every progress report, and cancels itself at `cancel_at` per mille."""

    def __init__(self, cancel_at=None):
        super().__init__()
        self.reports, self.cancel_at = [], cancel_at

    def report(self, done, total=None):
        super().report(done, total)
        self.reports.append((done, total, self.what))
        if self.cancel_at is not None and done >= self.cancel_at:
            self.cancel()


@pytest.mark.parametrize("kind", ["LATTICE", "SEQUENCE"])
def test_even_area_reports_its_progress_and_stops_on_cancel(kind):
    vertices, triangles, faces = grid(8, warp=0.6)
    surface = scatter.surface_from_arrays(vertices, triangles, faces)
    control = RecordingControl()
    _, points = scatter.scatter(surface, 1000, placement="AREA", kind=kind, control=control)
    assert points.count == 1000
    assert np.array_equal(points.positions, scatter.scatter(surface, 1000, placement="AREA", kind=kind)[1].positions)
    spread = [done for done, total, what in control.reports if what == scatter.disks.SPREADING]
    assert all(total == 1000 for done, total, what in control.reports if what == scatter.disks.SPREADING)
    # from 0 to the whole, never back, through every stage's end
    assert spread[0] == 0 and spread[-1] == 1000 and spread == sorted(spread)
    ends = {stage: int(1000 * end) for stage, end in scatter.disks.STAGE_ENDS.items()
            if kind == "SEQUENCE" or stage != "half"}
    assert set(ends.values()) <= set(spread)
    assert len(set(spread) - set(ends.values())) >= 2           # the throws in between
    # a cancel half way: Cancelled, at the next report
    halted = RecordingControl(cancel_at=500)
    with pytest.raises(Cancelled):
        scatter.scatter(surface, 1000, placement="AREA", kind=kind, control=halted)
    assert max(done for done, _, what in halted.reports if what == scatter.disks.SPREADING) < 1000


def reference_trim(positions, taken, optional, surplus, radius):
    """Weighted sample elimination one point at a time over every candidate (the trim as
    first written: an argmax over all candidates and a pass over all pairs per point)."""
    index = np.flatnonzero(taken)
    i, j, d = scatter.pairs.close_pairs(positions[index], 2.0 * radius)
    w = (1.0 - d / (2.0 * radius)) ** 8
    size = len(index)
    weight = np.bincount(i, w, size) + np.bincount(j, w, size)
    alive = np.ones(size, bool)
    removable = optional[index]
    for _ in range(surplus):
        candidate = np.flatnonzero(alive & removable)
        go = candidate[np.argmax(weight[candidate])]
        alive[go] = False
        near = (i == go) | (j == go)
        weight -= np.bincount(np.where(i[near] == go, j[near], i[near]), w[near], size)
    out = taken.copy()
    out[index[~alive]] = False
    return out


def test_trim_by_shortlist_equals_one_argmax_over_every_candidate():
    rng = np.random.default_rng(5)
    for trial in range(40):
        n = int(rng.integers(50, 3000))
        positions = rng.random((n, 3))
        positions[:, 2] *= rng.choice([0.0, 0.1, 1.0])
        if trial % 5 == 0:
            positions = np.round(positions * 8) / 8           # ties in the weights
        taken = rng.random(n) < 0.5
        optional = rng.random(n) < rng.choice([0.3, 1.0])
        surplus = int(min(rng.integers(0, 400), (taken & optional).sum()))
        radius = float(rng.choice([0.02, 0.05, 0.2]))
        assert np.array_equal(scatter.disks._trim(positions, taken, optional, surplus, radius),
                              reference_trim(positions, taken, optional, surplus, radius)), trial


def cube_atlas(cuts=1):
    """A unit cube, each face its own UV island (a 3 x 2 atlas of tiles whose edges are the
    tiles' edges), each face a cuts x cuts grid of quads: the islands meet on the cube's edges."""
    corners = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    vertices, triangles, uv, faces = [], [], [], []
    s = np.linspace(0, 1, cuts + 1)
    for f, q in enumerate(quads):
        o, u, v = corners[q[0]], corners[q[1]] - corners[q[0]], corners[q[3]] - corners[q[0]]
        for a in range(cuts):
            for b in range(cuts):
                square = [(s[a], s[b]), (s[a + 1], s[b]), (s[a + 1], s[b + 1]), (s[a], s[b + 1])]
                for tri in ((0, 1, 2), (0, 2, 3)):
                    triangles.append([len(vertices) + k for k in range(3)])
                    for k in tri:
                        vertices.append(o + square[k][0] * u + square[k][1] * v)
                        uv.append((np.array(square[k]) + [f % 3, f // 3]) / [3, 2])
                    faces.append(f * cuts * cuts + a * cuts + b)
    return scatter.surface_from_arrays(np.array(vertices), np.array(triangles), np.array(faces),
                                       uv=np.array(uv).reshape(-1, 3, 2))


def test_row_ids_group_equal_rows_and_survive_hash_collisions(monkeypatch):
    rng = np.random.default_rng(11)
    rows = rng.integers(0, 40, (3000, 5)).astype(float)
    rows[::7, 2] = -0.0                       # -0.0 and 0.0 are one value
    rows[3::7, 2] = 0.0
    expected = np.unique(rows + 0.0, axis=0, return_inverse=True)[1].ravel()
    ids = scatter.seams._ids(rows)
    # the same partition: equal rows share an id, different rows do not
    assert np.array_equal(ids[:, None] == ids[None, :], expected[:, None] == expected[None, :])
    # every hash made equal (a collision everywhere): the check falls back to sorting the rows
    real = scatter.seams.sort_by_key
    monkeypatch.setattr(scatter.seams, "sort_by_key", lambda keys: real(np.zeros_like(keys)))
    collided = scatter.seams._ids(rows)
    assert np.array_equal(collided[:, None] == collided[None, :], expected[:, None] == expected[None, :])


def test_dart_throw_is_the_first_maximal_independent_set():
    # against one dart at a time, in priority order (duplicate edges included)
    rng = np.random.default_rng(13)
    for _ in range(300):
        n = int(rng.integers(1, 150))
        i, j = rng.integers(0, n, (2, int(rng.integers(0, 400))))
        i, j = i[i != j], j[i != j]
        priority = rng.permutation(n)
        neighbours = [set() for _ in range(n)]
        for a, b in zip(i, j):
            neighbours[a].add(b)
            neighbours[b].add(a)
        taken = np.zeros(n, bool)
        for dart in np.argsort(priority):
            taken[dart] = not any(taken[other] for other in neighbours[dart])
        assert np.array_equal(scatter.disks.throw(i, j, priority, n), taken)


def test_components_match_a_union_find():
    rng = np.random.default_rng(12)
    for _ in range(200):
        n = int(rng.integers(1, 120))
        t1, t2 = rng.integers(0, n, (2, int(rng.integers(0, 200))))
        parent = list(range(n))

        def root(x):
            while parent[x] != x:
                x = parent[x]
            return x
        for a, b in zip(t1, t2):
            ra, rb = root(a), root(b)
            parent[max(ra, rb)] = min(ra, rb)
        assert scatter.seams._components(n, t1, t2).tolist() == [root(x) for x in range(n)]


@pytest.mark.parametrize("cuts, n", [(1, 1000), (1, 4000), (12, 300)])   # 12: triangles far below the spacing
def test_no_close_pairs_across_uv_seams(cuts, n):
    surface = cube_atlas(cuts)
    island, _ = scatter.seams.islands(surface)
    # faces 0 and 3 (and 2 and 5) meet on an edge whose UVs agree in both tiles: one island each
    face = surface.triangle_face // (cuts * cuts)
    assert [set(face[island == k]) for k in np.unique(island)] == [{0, 3}, {1}, {2, 5}, {4}]
    lattice, points = scatter.scatter(surface, n)
    kept_before = points.count + points.losses[scatter.placement.LOST_SEAM]
    area = triangle_areas(surface).sum()
    spacing = np.sqrt(2 * area / (np.sqrt(3) * kept_before))
    d = np.linalg.norm(points.positions[:, None] - points.positions[None], axis=2)
    np.fill_diagonal(d, np.inf)
    across = island[points.triangle][:, None] != island[points.triangle][None, :]
    assert d[across].min() >= 0.5 * spacing and d.min() > 0
    assert points.losses[scatter.placement.LOST_SEAM] > 0       # there were such pairs to drop
    # what stays is the lattice, in order (its uv the exact lattice points)
    scaled = points.uv * n
    assert np.array_equal(np.round(scaled).astype(np.int64), numerators(n, lattice.g)[points.index])


def test_exact_uv_count_finds_the_islands_and_the_grid_once(monkeypatch):
    vertices, triangles, faces = grid(5, warp=0.2)
    uv = (0.15 + 0.7 * vertices[:, :2])[triangles]
    uv[:25, :, 0] += 0.01                               # two islands, so there are seams to test
    surface = scatter.surface_from_arrays(vertices, triangles, faces, uv=uv)
    calls, grids, islands, grid_class = [], [], scatter.seams.islands, scatter.placement.UVGrid
    monkeypatch.setattr(scatter.seams, "islands", lambda s: calls.append(s) or islands(s))
    monkeypatch.setattr(scatter.placement, "UVGrid", lambda *a: grids.append(a) or grid_class(*a))
    lattice, points = scatter.scatter(surface, 1000, exact=True)
    assert points.count == 1000 and lattice.count > 1000     # retried with a larger lattice
    assert calls == [surface] and len(grids) == 1
    assert surface.computed("islands", islands)[0].max() > 0


@pytest.mark.parametrize("kind", ["LATTICE", "SEQUENCE"])
@pytest.mark.parametrize("count", [1000, 4000])
def test_exact_uv_count(kind, count):
    vertices, triangles, faces = grid(5, warp=0.2)
    uv = (0.15 + 0.7 * vertices[:, :2])[triangles]          # the map covers 49% of the square
    surface = scatter.surface_from_arrays(vertices, triangles, faces, uv=uv)
    plain = scatter.scatter(surface, count, kind=kind)[1]
    assert plain.count < 0.6 * count and plain.losses[scatter.placement.LOST_OUTSIDE] == count - plain.count
    lattice, points = scatter.scatter(surface, count, kind=kind, exact=True)
    assert points.count == points.requested == count
    assert lattice.count > count and np.all(np.diff(points.index) > 0)


def test_uv_sequence_search_uses_the_aspect():
    vertices, triangles, faces = grid(4)
    stretched = vertices * [4.0, 1.0, 1.0]
    surface = scatter.surface_from_arrays(stretched, triangles, faces, uv=vertices[triangles][:, :, :2])
    lattice, _ = scatter.scatter(surface, 4096, kind="SEQUENCE")
    assert lattice.aspect == (4, 1)
    square = core.sequence_search(2, 12).g
    for m in (11, 12):
        n = 1 << m
        ratio = lambda g: core.min_dist(n, (g[0] % n, g[1] % n), aspect=(4, 1)).bound_ratio
        assert ratio(lattice.g) > ratio(square)


@pytest.mark.parametrize("arguments, message", [
    ({"count": "1000"}, "count must be an integer in 1.."), ({"count": 0}, "count must be an integer in 1.."),
    ({"count": 2.0}, "count must be an integer"), ({"count": True}, "count must be an integer"),
    ({"count": 10, "placement": 1}, "placement must be one of"), ({"count": 10, "kind": "lattice"}, "kind must be"),
    ({"count": 10, "g": "1,2"}, "g must be a pair"), ({"count": 10, "base": 1}, "base must be an integer in 2.."),
    ({"count": 10, "repeat": 65}, "repeat must be an integer in 1..64"), ({"count": 10, "domain": None}, "domain"),
    ({"count": 10, "normals": "face"}, "normals"), ({"count": 10, "spread": "EVENLY"}, "spread"),
    ({"count": 10, "exact": "yes"}, "exact must be True or False"),
    ({"count": 10, "placement": "AREA", "g": (1, 3)}, "g: a custom lattice generator needs spread DIRECT"),
    ({"count": 200_001, "placement": "AREA", "kind": "SEQUENCE"},
     r"count: the even Area spread's sequence places 1..200000 points, got 200001 \(Type Lattice"),
])
def test_arguments_are_type_checked(arguments, message):
    with pytest.raises(ParameterError, match=message):
        scatter.scatter(plane_surface(2), **arguments)


def test_no_close_pairs_across_a_cut_inside_one_island():
    # A lat-long sphere: one UV island, cut along u = 0 | 1 (the same positions, other UVs).
    k = 16
    th, ph = np.linspace(0, np.pi, k + 1), np.linspace(0, 2 * np.pi, 2 * k + 1)
    t, p = np.meshgrid(th, ph, indexing="ij")
    vertices = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], -1)
    vertices[:, -1] = vertices[:, 0]
    vertices = vertices.reshape(-1, 3)
    uv = np.stack([p.ravel() / (2 * np.pi), t.ravel() / np.pi], 1)
    idx = np.arange(len(vertices)).reshape(k + 1, 2 * k + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    triangles = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    surface = scatter.surface_from_arrays(vertices, triangles, uv=uv[triangles])
    assert len(np.unique(scatter.seams.islands(surface)[0][triangle_areas(surface) > 0])) == 1
    lost = 0
    for n in (1000, 2048, 4000):
        _, points = scatter.scatter(surface, n)
        spacing = np.sqrt(2 * triangle_areas(surface).sum() / (np.sqrt(3) * (points.count + points.losses[
            scatter.placement.LOST_SEAM])))
        d = np.linalg.norm(points.positions[:, None] - points.positions[None], axis=2)
        np.fill_diagonal(d, np.inf)
        across = np.abs(points.uv[:, None, 0] - points.uv[None, :, 0]) > 0.5     # the two sides of the cut
        assert d[across].min() >= 0.5 * spacing and d.min() > 0
        lost += points.losses[scatter.placement.LOST_SEAM]
    assert lost > 0
