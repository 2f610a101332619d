"""The numpy UV lookup that scatter/uv_grid.py had before the core took it over, kept
as the reference the core's lookup is tested against (tests/test_core_uv_locate.py).

The grid (its size, each triangle's cells and solve values) is uv_grid.UVGrid's; only
the lookup is numpy's: the grid's entries and the queries put in cell order by sorting
packed integer keys, then rounds over all unresolved points at once, round k testing
each against the k-th triangle of its cell, so the first hit is the lowest triangle."""
import numpy as np

from rank1_lattice.scatter import uv_grid
from rank1_lattice.scatter.sorting import sort_by_key


class UVGrid(uv_grid.UVGrid):
    def __init__(self, uv, usable, lo, hi):
        super().__init__(uv, usable, lo, hi)
        side, (cmin, cmax) = self.side, (self.cells[:, :2], self.cells[:, 2:])
        nx = cmax[:, 0] - cmin[:, 0] + 1
        per = nx * (cmax[:, 1] - cmin[:, 1] + 1)
        first = np.repeat(np.cumsum(per) - per, per)
        local = np.arange(int(per.sum()), dtype=np.int64) - first
        nx_rep = np.repeat(nx, per)
        cells = (np.repeat(cmin[:, 1], per) + local // nx_rep) * side[0] + np.repeat(cmin[:, 0], per) + local % nx_rep
        entry, cells = sort_by_key(cells)        # stable: lower triangles first in a cell
        self.cell_triangles = np.repeat(np.arange(len(self.cells)), per).take(entry)
        counts = np.bincount(cells, minlength=int(side[0] * side[1]))
        self.cell_start, self.cell_count = np.cumsum(counts) - counts, counts
        self.columns = self.params.T
        self.entry_params = self.columns.take(self.cell_triangles, axis=1)

    @staticmethod
    def _barycentric(p, u, v):
        """(b1, b2) of points (u, v) in the triangles whose parameter columns are p (6, N)."""
        du, dv = u - p[0], v - p[1]
        b1 = p[2] * du
        b1 += p[3] * dv
        b2 = p[4] * du
        b2 += p[5] * dv
        return b1, b2

    def _locate(self, queries):
        qu, qv = np.ascontiguousarray(queries[:, 0]), np.ascontiguousarray(queries[:, 1])
        cu = np.floor((qu - self.lo[0]) * self.scale[0]).astype(np.int64)
        cv = np.floor((qv - self.lo[1]) * self.scale[1]).astype(np.int64)
        valid = (cu >= 0) & (cu < self.side[0]) & (cv >= 0) & (cv < self.side[1])
        point = np.flatnonzero(valid)
        cell = cv.take(point) * self.side[0] + cu.take(point)
        by_cell, cell = sort_by_key(cell)   # neighbouring queries share triangles
        point = point.take(by_cell)
        first, tests = self.cell_start.take(cell), self.cell_count.take(cell)
        keep = np.flatnonzero(tests)        # queries in cells without triangles go
        point, first, tests = point.take(keep), first.take(keep), tests.take(keep)
        u, v = qu.take(point), qv.take(point)   # slot s holds query point[s]
        found = np.full(len(point), -1, dtype=np.int64)
        slot = np.arange(len(point))
        entry, end = first, first + tests
        while len(slot):
            b1, b2 = self._barycentric(self.entry_params.take(entry, axis=1), u, v)
            hit = np.minimum(b1, b2) >= -uv_grid.EDGE_TOLERANCE
            b1 += b2
            hit &= b1 <= 1.0 + uv_grid.EDGE_TOLERANCE
            found[slot[hit]] = self.cell_triangles.take(entry[hit])
            entry += 1
            rest = np.flatnonzero((entry < end) > hit)          # more triangles, and no hit yet
            slot, entry, end, u, v = (a.take(rest) for a in (slot, entry, end, u, v))
        by_query = np.full(len(queries), -1, dtype=np.int64)    # back to query order
        by_query[point] = found
        point = np.flatnonzero(by_query >= 0)
        found = by_query.take(point)
        b1, b2 = self._barycentric(self.columns.take(found, axis=1), qu.take(point), qv.take(point))
        np.maximum(b1, 0.0, out=b1)
        np.maximum(b2, 0.0, out=b2)
        b0 = np.maximum(1.0 - b1 - b2, 0.0)
        total = b0 + b1 + b2                           # 1 unless an edge tolerance was clipped
        bary = np.empty((len(point), 3))
        np.divide(b0, total, out=bary[:, 0])
        np.divide(b1, total, out=bary[:, 1])
        np.divide(b2, total, out=bary[:, 2])
        return point, self.triangle_ids.take(found), bary
