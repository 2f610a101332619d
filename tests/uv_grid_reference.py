"""Which UV triangle holds a UV point: a uniform grid over the triangles.

Each grid cell lists the triangles whose UV bounding box touches it, in
triangle order.  A point is tested against the triangles of its cell and
takes the first that contains it, so where UV islands overlap the triangle
of the lowest face index wins (the same answer every time); a point in no
triangle is left out.  Points on a shared edge belong to the lower face too
(barycentrics down to -EDGE_TOLERANCE count as inside).

Speed: the grid's entries and the queries are each put in cell order by
sorting one packed integer key (cell << bits | item) with np.sort, several
times faster than an argsort, and the item in the key keeps the triangle
order inside a cell; the tests then run in rounds over all unresolved points
at once.  Each entry keeps its own copy of its triangle's six solve values,
as six rows, so that a round over queries in cell order reads them nearly in
sequence (a gather of rows from the per-triangle table took 1.7 times as
long, measured on one round at 1M points).
"""
import numpy as np

from rank1_lattice.limits import check_allocation
from rank1_lattice.scatter.sorting import sort_by_key
from rank1_lattice.scatter.threads import in_parts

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
        nx = cmax[:, 0] - cmin[:, 0] + 1
        per = nx * (cmax[:, 1] - cmin[:, 1] + 1)
        total = int(per.sum())
        check_allocation(total * 136 + len(ids) * 200, f"a UV lookup grid of {total} cell entries")  # peak bytes
        first = np.repeat(np.cumsum(per) - per, per)
        local = np.arange(total, dtype=np.int64) - first
        nx_rep = np.repeat(nx, per)
        cells = (np.repeat(cmin[:, 1], per) + local // nx_rep) * side[0] + np.repeat(cmin[:, 0], per) + local % nx_rep
        cell_count = int(side[0] * side[1])
        entry, cells = sort_by_key(cells)        # stable: lower triangles first in a cell
        self.cell_triangles = np.repeat(np.arange(len(ids)), per).take(entry)
        counts = np.bincount(cells, minlength=cell_count)
        self.cell_start = np.cumsum(counts) - counts
        self.cell_count = counts
        self.triangle_ids = ids                            # grid-local triangle -> surface triangle
        # Barycentric solve per triangle: (b1, b2) = M⁻¹ (q - w0), M = [w1 - w0, w2 - w0].
        e1, e2 = w1 - w0, w2 - w0
        det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        # Per triangle its origin u, v and the inverse's four entries; copied per grid entry
        # as six rows, so that queries in cell order read them nearly in sequence.
        self.params = np.stack([w0[:, 0], w0[:, 1], e2[:, 1] / det, -e2[:, 0] / det,
                                -e1[:, 1] / det, e1[:, 0] / det])
        self.entry_params = self.params.take(self.cell_triangles, axis=1)

    def _sides(self, extent, count):
        """Cells per axis: about the median triangle's UV extent on each axis (so a
        triangle touches about four cells), at most CELLS_PER_TRIANGLE cells in all."""
        extent = np.maximum(np.median(extent, axis=0), 1e-12) if count else np.ones(2)
        sides = np.clip(np.ceil(CELLS_PER_EXTENT * (self.hi - self.lo) / extent), 1, MAX_CELLS_PER_SIDE)
        total = sides[0] * sides[1]
        if total > CELLS_PER_TRIANGLE * max(count, 1):
            sides = np.maximum(1, np.floor(sides * np.sqrt(CELLS_PER_TRIANGLE * max(count, 1) / total)))
        return sides.astype(np.int64)

    @staticmethod
    def _barycentric(p, u, v):
        """(b1, b2) of points (u, v) in the triangles whose parameter columns are p (6, N)."""
        du, dv = u - p[0], v - p[1]
        b1 = p[2] * du
        b1 += p[3] * dv
        b2 = p[4] * du
        b2 += p[5] * dv
        return b1, b2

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
        qu, qv = np.ascontiguousarray(queries[:, 0]), np.ascontiguousarray(queries[:, 1])
        cu = np.floor((qu - self.lo[0]) * self.scale[0]).astype(np.int64)
        cv = np.floor((qv - self.lo[1]) * self.scale[1]).astype(np.int64)
        valid = (cu >= 0) & (cu < self.side[0]) & (cv >= 0) & (cv < self.side[1])
        if valid.all():
            point, cell = np.arange(len(queries)), cv * self.side[0] + cu
        else:
            point = np.flatnonzero(valid)
            cell = cv.take(point) * self.side[0] + cu.take(point)
        by_cell, cell = sort_by_key(cell)   # neighbouring queries share triangles
        point = point.take(by_cell)
        first, tests = self.cell_start.take(cell), self.cell_count.take(cell)
        if not tests.all():                     # queries in cells without triangles
            keep = np.flatnonzero(tests)
            point, first, tests = point.take(keep), first.take(keep), tests.take(keep)
        # Work in cell order (slot s holds query point[s]).
        u, v = qu.take(point), qv.take(point)
        found = np.full(len(point), -1, dtype=np.int64)
        slot = np.arange(len(point))
        entry, end = first, first + tests
        # Round k tests every unresolved point against the k-th triangle of its cell, so the
        # first hit is the lowest triangle; most points resolve in the first rounds.  Only
        # the hit is kept: the barycentrics are recomputed once, the same way, at the end.
        while len(slot):
            b1, b2 = self._barycentric(self.entry_params.take(entry, axis=1), u, v)
            hit = np.minimum(b1, b2) >= -EDGE_TOLERANCE
            b1 += b2
            hit &= b1 <= 1.0 + EDGE_TOLERANCE
            found[slot[hit]] = self.cell_triangles.take(entry[hit])
            entry += 1
            rest = np.flatnonzero((entry < end) > hit)          # more triangles, and no hit yet
            slot, entry, end, u, v = (a.take(rest) for a in (slot, entry, end, u, v))
        by_query = np.full(len(queries), -1, dtype=np.int64)    # back to query order
        by_query[point] = found
        point = np.flatnonzero(by_query >= 0)
        found = by_query.take(point)
        b1, b2 = self._barycentric(self.params.take(found, axis=1), qu.take(point), qv.take(point))
        np.maximum(b1, 0.0, out=b1)
        np.maximum(b2, 0.0, out=b2)
        b0 = np.maximum(1.0 - b1 - b2, 0.0)
        total = b0 + b1 + b2                           # 1 unless an edge tolerance was clipped
        bary = np.empty((len(point), 3))
        np.divide(b0, total, out=bary[:, 0])
        np.divide(b1, total, out=bary[:, 1])
        np.divide(b2, total, out=bary[:, 2])
        return point, self.triangle_ids.take(found), bary
