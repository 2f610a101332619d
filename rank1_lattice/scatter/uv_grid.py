"""Which UV triangle holds a UV point: a uniform grid over the triangles.

Each grid cell lists the triangles whose UV bounding box touches it, in
triangle order.  A point is tested against the triangles of its cell and
takes the first that contains it, so where UV islands overlap the triangle
of the lowest face index wins (the same answer every time); a point in no
triangle is left out.  Points on a shared edge belong to the lower face too
(barycentrics down to -EDGE_TOLERANCE count as inside).

Speed: the core does the lookup (core.uv_locate, core_c/src/uv_locate.c): it
lists each cell's triangles in two passes (count, fill) and tests each query
against its cell's list, with the barycentric test numpy did before,
operation for operation, so the answers are the same bit for bit (tested
against that numpy lookup, tests/uv_grid_reference.py).  Here numpy finds
the grid's size and each triangle's cells and solve values.  At 1M points
on a 200k-triangle UV sphere the grid and lookup take 0.15 s where numpy took
0.45 s (sorted keys, rounds over all unresolved points).
"""
import numpy as np

from .. import core
from ..limits import check_allocation
from .threads import in_parts

EDGE_TOLERANCE = 1e-9          # barycentric slack, so points on an edge are not lost to rounding
MAX_CELLS_PER_SIDE = 4096
CELLS_PER_TRIANGLE = 4         # at most this many grid cells per triangle
CELLS_PER_EXTENT = 2.0         # cells across the median triangle extent, per axis


class UVGrid:
    def __init__(self, uv, usable, lo, hi):
        """uv: (T, 3, 2) corner UVs; usable: (T,) bool (triangles points may land on);
        lo, hi: the UV rectangle the queries lie in."""
        self.lo = np.asarray(lo, dtype=np.float64)
        self.hi = np.asarray(hi, dtype=np.float64)
        ids = np.flatnonzero(usable)
        w0, w1, w2 = (np.ascontiguousarray(uv[ids, k]) for k in range(3))
        low = np.minimum(np.minimum(w0, w1), w2)
        high = np.maximum(np.maximum(w0, w1), w2)
        self.side = self._sides(high - low, len(ids))
        self.scale = self.side / (self.hi - self.lo)
        side = self.side
        cmin = np.floor((low - self.lo) * self.scale).astype(np.int64)
        cmax = np.floor((high - self.lo) * self.scale).astype(np.int64)
        inside = np.flatnonzero((cmax[:, 0] >= 0) & (cmax[:, 1] >= 0) & (cmin[:, 0] < side[0]) & (cmin[:, 1] < side[1]))
        ids, w0, w1, w2 = ids[inside], w0[inside], w1[inside], w2[inside]
        cmin, cmax = np.clip(cmin[inside], 0, side - 1), np.clip(cmax[inside], 0, side - 1)
        per = (cmax[:, 0] - cmin[:, 0] + 1) * (cmax[:, 1] - cmin[:, 1] + 1)
        cell_count = int(side[0] * side[1])
        check_allocation(int(per.sum()) * 4 + cell_count * 16 + len(ids) * 200, "a UV lookup grid of "
                         f"{int(per.sum())} cell entries")  # peak bytes, in the core and here
        self.cells = np.ascontiguousarray(np.concatenate([cmin, cmax], axis=1))   # (T, 4): u, v first; u, v last
        self.triangle_ids = ids                            # grid-local triangle -> surface triangle
        # Barycentric solve per triangle: (b1, b2) = M⁻¹ (q - w0), M = [w1 - w0, w2 - w0];
        # per triangle its origin u, v and the inverse's four entries.
        e1, e2 = w1 - w0, w2 - w0
        det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        self.params = np.stack([w0[:, 0], w0[:, 1], e2[:, 1] / det, -e2[:, 0] / det,
                                -e1[:, 1] / det, e1[:, 0] / det], axis=1)
        self.frame = np.array([self.lo[0], self.lo[1], self.scale[0], self.scale[1]])

    def _sides(self, extent, count):
        """Cells per axis: about the median triangle's UV extent on each axis (so a
        triangle touches about four cells), at most CELLS_PER_TRIANGLE cells in all."""
        extent = np.maximum(np.median(extent, axis=0), 1e-12) if count else np.ones(2)
        sides = np.clip(np.ceil(CELLS_PER_EXTENT * (self.hi - self.lo) / extent), 1, MAX_CELLS_PER_SIDE)
        total = sides[0] * sides[1]
        if total > CELLS_PER_TRIANGLE * max(count, 1):
            sides = np.maximum(1, np.floor(sides * np.sqrt(CELLS_PER_TRIANGLE * max(count, 1) / total)))
        return sides.astype(np.int64)

    def locate(self, queries, threads=None):
        """(query indices, increasing; their triangles; barycentrics (M, 3)) of the UV points
        (N, 2) that fall in a triangle; the others are left out.  A large lookup runs in
        parts on up to `threads` threads (threads.py), with the same answer."""
        queries = np.asarray(queries, dtype=np.float64)

        def part(start, stop):
            point, triangle, bary = self._locate(queries[start:stop])
            return point + start, triangle, bary
        return tuple(np.concatenate(column) for column in zip(*in_parts(part, len(queries), threads)))

    def _locate(self, queries):
        # The core lists each cell's triangles and tests every query against its cell's,
        # in triangle order: the first that holds it wins (the lowest face).
        found, bary = core.uv_locate(self.params, self.cells, self.side, self.frame, queries, EDGE_TOLERANCE)
        point = np.flatnonzero(found >= 0)
        return point, self.triangle_ids.take(found.take(point)), bary.take(point, axis=0)
