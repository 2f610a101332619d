"""Unit-square points (a lattice or the first points of a lattice sequence,
in index order) placed on a Surface, by UV or by area.

UV: the unit square, or the bounding rectangle of the UV map, holds
repeat × repeat copies of the points; each UV point is looked up in the UV
triangles (uv_grid.UVGrid: the lowest face wins where islands overlap) and
put at the same barycentric position of the 3D triangle.  Points in no
triangle are dropped.  Copy c of point i gets index i·repeat² + c, so
rank = index / (count·repeat²) ≈ i / count and thinning by rank stays
progressive across the copies.

Area: the point's first coordinate x, scaled by the total area, is looked
up in the cumulative table of triangle areas, the triangles taken along a
Z-order (Morton) curve through their centroids so that nearby x lie near
each other on the surface (the face order of a mesh is often not): the triangle
whose interval holds it is chosen, with probability proportional to its
area.  The position of x inside that interval, u, and the second
coordinate y give the barycentrics through Heitz's area-preserving
square-to-triangle map (2019): (b0, b1) = (u − y/2, y/2) if y ≤ u, else
(u/2, y − u/2).  Every point lands on the surface, each depends only on its
own index, so both placements are deterministic and progressive.

The even Area placement (scatter_area_even) places a pool of POOL × count
sequence points that way and keeps `count` of them as nested maximal
Poisson-disk sets (disks.py); at larger counts (scatter_area_tiled) it tiles
one lattice over planar charts and thins it in 3D (tiled.py).  The UV
placement drops, of two points closer than half the in-island spacing
across a UV seam, the later one (seams.py).

Triangles with zero area in 3D (or, for UV, in UV) never get points.
"""
import concurrent.futures
import dataclasses

import numpy as np

from .. import core
from ..errors import ParameterError
from ..limits import check_allocation
from . import disks, seams, tiled
from .threads import in_parts
from .uv_grid import UVGrid

NORMALS = ("FACE", "SMOOTH")
DOMAINS = ("UNIT", "BOUNDS")
MAX_REPEAT = 64
CENTROID_BITS = 10              # Z-order cells per axis for the triangles' centroids: 2^10
BYTES_PER_POINT = 8 * 30        # the float64 and int64 arrays per placed point, at their peak
LOST_OUTSIDE = "outside the UV islands"
LOST_SEAM = "closer than half the spacing to a point across a UV seam"
LOST_SURPLUS = "surplus of the scaled lattice, thinned evenly"


@dataclasses.dataclass(frozen=True)
class Scatter:
    positions: np.ndarray       # (N, 3) float64, on the surface
    normals: np.ndarray         # (N, 3) float64, unit
    uv: np.ndarray              # (N, 2) float64: the surface UV at the point
    face_index: np.ndarray      # (N,) int64: the source polygon
    triangle: np.ndarray        # (N,) int64: the source triangle
    barycentric: np.ndarray     # (N, 3) float64
    index: np.ndarray           # (N,) int64, increasing: the lattice order (with copies, i·repeat² + c)
    total: int                  # points before dropping (the denominator of rank)
    placement: str
    skipped_triangles: int      # degenerate triangles that can get no point
    losses: dict = dataclasses.field(default_factory=dict)   # reason -> lattice points not placed
    requested: int = 0          # the count asked for (0: not known here)

    @property
    def rank(self):
        return self.index / self.total

    @property
    def count(self):
        return len(self.index)


def check_budget(count):
    check_allocation(count * BYTES_PER_POINT, f"a scatter of {count} points")


def _check_choice(value, allowed, name):
    if value not in allowed:
        raise ParameterError(f"{name} must be one of {', '.join(allowed)}, got {value!r}")
    return value


def _positions(surface, triangle, bary):
    def part(start, stop):
        c = surface.corners.take(triangle[start:stop], axis=0)   # one gather of the nine corner coordinates
        b = bary[start:stop]
        positions = b[:, :1] * c[:, 0]
        positions += b[:, 1:2] * c[:, 1]
        positions += b[:, 2:] * c[:, 2]
        return positions
    return np.concatenate(in_parts(part, len(triangle)))


def _finish(surface, triangle, bary, index, total, uv, placement, normals, skipped, losses=None, positions=None):
    if positions is None:
        positions = _positions(surface, triangle, bary)
    face_unit, _ = surface.face_normals()
    normal = face_unit.take(triangle, axis=0)
    if normals == "SMOOTH" and surface.corner_normals is not None:
        smooth = np.einsum("nk,nkj->nj", bary, surface.corner_normals[triangle])
        length = np.linalg.norm(smooth, axis=1, keepdims=True)
        normal = np.where(length > 1e-12, smooth / np.where(length > 0, length, 1), normal)
    return Scatter(positions, normal, uv, surface.triangle_face.take(triangle), triangle, bary,
                   index, total, placement, skipped, dict(losses or {}))


def uv_bounds(surface):
    """The UV rectangle of the triangles points may land on."""
    usable = _uv_usable(surface)
    w = surface.uv[usable]
    return w.reshape(-1, 2).min(axis=0), w.reshape(-1, 2).max(axis=0)


def _uv_usable(surface, parameter="uv map"):
    if surface.uv is None:
        raise ParameterError(f"{parameter}: the mesh has no UV map; use the Area placement")
    usable = (surface.uv_areas() != 0) & (surface.face_normals()[1] > 0)
    if not usable.any():
        raise ParameterError(f"{parameter}: every face has zero area in the UV map (degenerate UVs); "
                             f"unwrap the mesh or use the Area placement")
    return usable


def uv_domain(surface, domain):
    _check_choice(domain, DOMAINS, "domain")
    if domain == "UNIT":
        return np.zeros(2), np.ones(2)
    lo, hi = uv_bounds(surface)
    if not (hi > lo).all():
        raise ParameterError("uv map: the UV bounds have zero width or height")
    return lo, hi


def scatter_uv(surface, unit_points, domain="UNIT", repeat=1, normals="FACE", spacing_count=None):
    """Place (N, 2) unit-square points through the UV map (see the module text).
    spacing_count: the count the in-island spacing is computed for (default: the
    points that fall in a triangle)."""
    _check_choice(normals, NORMALS, "normals")
    if not (isinstance(repeat, (int, np.integer)) and 1 <= repeat <= MAX_REPEAT):
        raise ParameterError(f"repeat must be an integer in 1..{MAX_REPEAT}, got {repeat!r}")
    usable = _uv_usable(surface)
    lo, hi = uv_domain(surface, domain)
    points = np.asarray(unit_points, dtype=np.float64)
    copies = repeat * repeat
    total = len(points) * copies
    check_budget(total)
    # Copy c = a·repeat + b of point i sits at (x + b, y + a) / repeat, index i·repeat² + c.
    if repeat == 1:
        unit = points
    else:
        shift = np.stack(np.meshgrid(np.arange(repeat), np.arange(repeat)), -1).reshape(-1, 2)
        unit = ((points[:, None, :] + shift[None, :, :]) / repeat).reshape(-1, 2)
    queries = unit if domain == "UNIT" else lo + unit * (hi - lo)
    with concurrent.futures.ThreadPoolExecutor(1) as pool:
        # the islands depend on the surface alone: found beside the lookup, on another CPU
        islands = pool.submit(surface.computed, "islands", seams.islands)
        grid = surface.computed(("uv grid", *lo, *hi), lambda s: UVGrid(s.uv, usable, lo, hi))
        kept, triangle, bary = grid.locate(queries)
        islands.result()
    uv = queries.take(kept, axis=0)
    positions = _positions(surface, triangle, bary)
    area = _area_in_domain(surface, usable, lo, hi)
    spacing = disks.hexagonal_spacing(area, max(spacing_count or len(kept), 1))
    close = seams.too_close(surface, triangle, positions, uv, spacing)
    losses = {LOST_OUTSIDE: total - len(kept), LOST_SEAM: int(close.sum())}
    if losses[LOST_SEAM]:
        keep = np.flatnonzero(~close)
        kept, triangle, bary, uv, positions = (a.take(keep, axis=0) for a in (kept, triangle, bary, uv, positions))
    return _finish(surface, triangle, bary, kept, total, uv, "UV", normals, int((~usable).sum()), losses, positions)


def subset(points, keep):
    """The points `keep` (indices into them) of a Scatter, everything else the same."""
    arrays = {f.name: getattr(points, f.name).take(keep, axis=0) for f in dataclasses.fields(Scatter)[:7]}
    return dataclasses.replace(points, **arrays)


def _area_in_domain(surface, usable, lo, hi):
    """3D area of the usable triangles whose UV centroid lies in the domain [lo, hi)."""
    w = surface.uv
    inside = usable.copy()
    for k in range(2):
        centre = (w[:, 0, k] + w[:, 1, k] + w[:, 2, k]) / 3
        inside &= (centre >= lo[k]) & (centre < hi[k])
    return float(surface.face_normals()[1][inside].sum()) or float(surface.face_normals()[1].sum())


def _area_table(surface):
    """(order, area, cumulative, last, corners): the triangles along a Z-order curve through
    their centroids, their areas in that order and the running sums, the last with area,
    and their corners in that order (a point's triangle is then read where its area is)."""
    _, area_by_index = surface.face_normals()
    order = core.spatial_order(surface.corners.mean(axis=1), CENTROID_BITS)
    area = area_by_index[order]
    return order, area, np.cumsum(area), int(np.flatnonzero(area > 0)[-1]), surface.corners.take(order, axis=0)


def _area_points(unit_points, normals):
    """The unit-square points to place by area, checked (the normals' choice, the budget)."""
    _check_choice(normals, NORMALS, "normals")
    points = np.ascontiguousarray(unit_points, dtype=np.float64)
    check_budget(len(points))
    return points


def _area_place(surface, points):
    """(triangle, barycentrics, positions) of unit-square points placed by area (see the
    module text): the C core's map (core.area_place), in parts on several CPUs; the table
    is computed once per surface."""
    order, area, cumulative, last, corners = surface.computed("area table", _area_table)
    triangle, bary, xyz = np.empty(len(points), np.int64), np.empty((len(points), 3)), np.empty((len(points), 3))

    def part(start, stop):
        core.area_place(cumulative, area, order, last, corners, points[start:stop],
                        out=(triangle[start:stop], bary[start:stop], xyz[start:stop]))
    in_parts(part, len(points))
    return triangle, bary, xyz


def _area_scatter(surface, triangle, bary, positions, points, normals):
    """The Scatter of points placed by area, in index order; `points` are their unit-square
    points (the uv where the mesh has no UV map)."""
    uv = points.copy() if surface.uv is None else np.einsum("nk,nkj->nj", bary, surface.uv[triangle])
    return _finish(surface, triangle, bary, np.arange(len(triangle)), len(triangle), uv, "AREA", normals,
                   int((surface.face_normals()[1] <= 0).sum()), positions=positions)


def scatter_area(surface, unit_points, normals="FACE"):
    """Place (N, 2) unit-square points uniformly by surface area (see the module text)."""
    points = _area_points(unit_points, normals)
    return _area_scatter(surface, *_area_place(surface, points), points, normals)


def scatter_area_even(surface, pool_points, count, nested=True, normals="FACE", control=None):
    """`count` of the (POOL·count, 2) sequence points `pool_points`, placed by area, kept as
    nested maximal Poisson-disk sets (disks.py) and put in their progressive order; the
    throws stop on `control`'s cancel, and it sees the progress (disks.Stages).  Only the
    pool's positions are computed; the kept points get their normals and UVs."""
    points = _area_points(pool_points, normals)
    stages = disks.Stages(control)
    triangle, bary, positions = _area_place(surface, points)
    stages.end("placed")
    order = disks.nested_disks(positions, count, float(surface.face_normals()[1].sum()), nested, stages)
    return _area_scatter(surface, triangle.take(order), bary.take(order, axis=0), positions.take(order, axis=0),
                         points.take(order, axis=0), normals)


def scatter_area_tiled(surface, lattice, count, normals="FACE", control=None):
    """Exactly `count` points of the ScatterLattice `lattice` (searched for count), tiled
    over the surface's planar charts and thinned in 3D (tiled.py); the passes stop on
    `control`'s cancel, and it sees their progress."""
    _check_choice(normals, NORMALS, "normals")
    order, area, _, _, corners = surface.computed("area table", _area_table)
    usable = np.flatnonzero(area > 0)          # a triangle without area has no plane to tile
    if len(usable) < len(order):
        order, area, corners = order.take(usable), area.take(usable), corners.take(usable, axis=0)
    triangle, bary, positions, points = tiled.tiled_spread((order, area, corners), surface.face_normals()[0], count,
                                                           lattice, check_budget, control)
    return _area_scatter(surface, order.take(triangle), bary, positions, points, normals)
