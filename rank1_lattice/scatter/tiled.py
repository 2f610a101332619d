"""The even Area spread above the disk sets' count: one MMD lattice tiled over planar
charts, thinned in 3D (numpy, and the core's tile_place and dart_throw).

Charts.  Each triangle takes the one of 26 directions (the cube's faces, edges and
corners) nearest its normal, so it is at most 27.4° from it, and is projected
orthographically onto the plane across that direction.  In every plane lies the same
lattice: the MMD rank-1 lattice L(n, g) searched for the count, scaled by s and tiled
(a rank-1 lattice is periodic on the torus, so its copies meet without a seam): the
points s·(a·v1 + b·v2) of its reduced basis v1, v2, for all integers a, b.  Every
lattice point inside a projected triangle goes to the same barycentrics of the 3D
triangle (core.tile_place), so the points lie on the surface exactly as the triangle's
own do.

Seams.  Triangles of one direction that share an edge share its projection, and the
lattice runs across it unbroken.  Where two directions meet, or two sheets of the
surface come close in 3D (a thin part, a fold), points of two planes can meet at any
distance: a dart throw in 3D at THIN × the lattice's shortest vector, the triangles
along the area table's Z-order curve, drops the later point of every closer pair (from
HALVES_FROM points the curve's two halves at once, then the seam between them: _thin).
Inside one plane no pair is that close (projection only shortens distances, so two
points' 3D distance is at least their plane distance), and the points on an edge that
two triangles share, which both take, go the same way.

Density.  A triangle at angle θ to its direction gets the plane's density × cos θ per
area (at least 0.888 of it).  The plane density starts at (1 + SURPLUS/2) · count /
Σ area·cos θ; a pass that keeps fewer than count, or more than count·(1 + SURPLUS), is
redone at the density scaled by count / kept (the first pass often lands, the second
nearly always), and the few too many are thinned evenly along the order.  The lattice
coefficients a, b are integers (exact in the doubles that walk them); the plane and its
points are output coordinates.

It is a lattice, with no progressive order; it holds no pool, so its cost is that of
the points themselves (docs/scatter.md, Results).
"""
import concurrent.futures
import itertools
import math

import numpy as np

from .. import core
from ..errors import Cancelled, ParameterError
from .disks import SPREADING
from .pairs import bounds
from .threads import in_parts

DIRECTIONS = np.array([d for d in itertools.product((-1, 0, 1), repeat=3) if any(d)], np.float64)
DIRECTIONS /= np.linalg.norm(DIRECTIONS, axis=1, keepdims=True)
THIN = 0.9                # of the lattice's shortest vector: the closest two points may be in 3D
TOLERANCE = 1e-9          # barycentric: a point this far outside a triangle still belongs to it
SURPLUS = 0.02            # a pass stops with at most this much too many
PASSES = 8
HALVES_FROM = 250_000     # points: the throw runs on the two halves of the order at once


def _frames(directions):
    """(C, 2, 3): two unit axes across each direction."""
    helper = np.where(np.abs(directions[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    e1 = np.cross(directions, helper)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    return np.stack([e1, np.cross(directions, e1)], axis=1)


FRAMES = _frames(DIRECTIONS)


def charts(normals):
    """(the direction of each triangle, its cos θ to it) for unit normals (K, 3)."""
    dots = normals @ DIRECTIONS.T
    chart = np.argmax(dots, axis=1)
    return chart, dots[np.arange(len(chart)), chart]


def _tile(corners, chart, inverse, check_budget):
    """(triangle, bary, xyz) of the lattice points inside the triangles, in their order;
    triangle indexes `corners`.  Counted, then placed, in parts on several CPUs."""
    counts = np.concatenate(in_parts(
        lambda start, stop: core.tile_count(corners[start:stop], chart[start:stop], FRAMES, inverse, TOLERANCE),
        len(chart)))
    ends = np.cumsum(counts)
    total = int(ends[-1]) if len(ends) else 0
    check_budget(total)
    triangle, bary, xyz = np.empty(total, np.int64), np.empty((total, 3)), np.empty((total, 3))

    def part(start, stop):
        low, high = (int(ends[start - 1]) if start else 0), int(ends[stop - 1])
        core.tile_place(corners[start:stop], chart[start:stop], FRAMES, inverse, TOLERANCE, high - low, start,
                        out=(triangle[low:high], bary[low:high], xyz[low:high]))
    in_parts(part, len(chart))
    return triangle, bary, xyz


def _thin(xyz, radius, control):
    """The taken mask of the throw at `radius` over the points in their order.  From
    HALVES_FROM points the two halves of the order (two regions of the curve) are thrown
    at once, on two CPUs, and then the second half's taken points closer than `radius` to
    a taken point of the first go: a throw of the two halves' points near each other's
    boxes, the first half's taken first.  That is the split, not the thread count, so the
    answer is the same on one CPU."""
    count = len(xyz)
    if count < HALVES_FROM:
        return core.dart_throw(xyz, radius, np.arange(count), None, control)
    half = count // 2
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        parts = [pool.submit(core.dart_throw, part, radius, np.arange(len(part)), None, control)
                 for part in (xyz[:half], xyz[half:])]
        taken = np.concatenate([part.result() for part in parts])

    def near(points, others):
        """Which of `points` lie within radius of the box of `others` (tested a column at
        a time, as the box is found)."""
        low, high = bounds(others)
        inside = np.ones(len(points), bool)
        for k in range(3):
            inside &= (points[:, k] >= low[k] - radius) & (points[:, k] <= high[k] + radius)
        return inside
    first = np.flatnonzero(taken[:half] & near(xyz[:half], xyz[half:]))
    second = half + np.flatnonzero(taken[half:] & near(xyz[half:], xyz[:half]))
    both = np.concatenate([first, second])
    leading = np.zeros(len(both), bool)
    leading[:len(first)] = True
    kept = core.dart_throw(xyz.take(both, axis=0), radius, np.arange(len(first), len(both)), leading, control)
    taken[second[~kept[len(first):]]] = False
    return taken


def tiled_spread(table, normals, count, lattice, check_budget, control=None):
    """(triangle (in the table's order), bary, xyz, plane uv) of exactly `count` points:
    see the module text.  table: the placement's area table (order, area, corners in
    the curve's order); normals: the triangles' unit normals; lattice: the ScatterLattice
    searched for count (its basis is tiled); check_budget(points) raises for too many."""
    order, area, corners = table
    chart, cosine = charts(normals.take(order, axis=0))
    projected = float(np.dot(area, np.maximum(cosine, 0.0)))
    reduced = core.min_dist(lattice.count, lattice.g)
    basis = np.array(reduced.basis, np.float64).T / lattice.count        # columns v1, v2
    shortest = math.sqrt(reduced.min_dist_sq) / lattice.count
    target, best = count * (1 + 0.5 * SURPLUS), None
    for attempt in range(PASSES):
        if control is not None:
            if control.cancelled:
                raise Cancelled("scatter cancelled")
            control.what = SPREADING
            control.report(attempt, PASSES)
        scale = math.sqrt(lattice.count * projected / target)
        check_budget(int(1.5 * target) + 1000)
        triangle, bary, xyz = _tile(corners, chart, np.linalg.inv(scale * basis), check_budget)
        taken = _thin(xyz, THIN * shortest * scale, control)
        kept = np.flatnonzero(taken)
        if len(kept) >= count and (best is None or len(kept) < len(best[0])):
            best = (kept, triangle, bary, xyz, scale)
        if count <= len(kept) <= count * (1 + SURPLUS):
            break
        target *= count / max(len(kept), 1) * (1 + 0.5 * SURPLUS)
    if control is not None:
        control.report(PASSES, PASSES)
    if best is None:
        raise ParameterError(f"count: the tiled even spread found too few points for {count} on this surface "
                             f"(spread DIRECT places any count)")
    kept, triangle, bary, xyz, scale = best
    surplus = len(kept) - count
    drop = np.floor((np.arange(surplus) + 0.5) * len(kept) / max(surplus, 1)).astype(np.int64)
    kept = np.delete(kept, drop)
    triangle, bary, xyz = triangle.take(kept), bary.take(kept, axis=0), xyz.take(kept, axis=0)
    # the point's place in the tile: its plane coordinates over the scale, modulo 1
    frame = FRAMES[chart.take(triangle)]
    plane = np.einsum("nj,nkj->nk", xyz, frame) / scale
    return triangle, bary, xyz, plane - np.floor(plane)
