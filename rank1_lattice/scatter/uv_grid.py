"""Which UV triangle holds a UV point: a uniform grid over the triangles.

Each grid cell lists the triangles whose UV bounding box touches it, in
triangle order.  A point is tested against the triangles of its cell and
takes the first that contains it, so where UV islands overlap the triangle
of the lowest face index wins (the same answer every time); a point in no
triangle is reported as -1.  Points on a shared edge belong to the lower
face too (barycentrics down to -EDGE_TOLERANCE count as inside).
"""
import numpy as np

from ..limits import check_allocation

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
        w = uv[ids]
        self.side = self._sides(w, len(ids))
        self.scale = self.side / (self.hi - self.lo)
        cmin = np.floor((w.min(axis=1) - self.lo) * self.scale).astype(np.int64)
        cmax = np.floor((w.max(axis=1) - self.lo) * self.scale).astype(np.int64)
        side = self.side
        inside = (cmax >= 0).all(axis=1) & (cmin < side).all(axis=1)
        ids, w, cmin, cmax = ids[inside], w[inside], np.clip(cmin[inside], 0, side - 1), np.clip(cmax[inside], 0, side - 1)
        nx = cmax[:, 0] - cmin[:, 0] + 1
        per = nx * (cmax[:, 1] - cmin[:, 1] + 1)
        total = int(per.sum())
        check_allocation(total * 88 + len(ids) * 64, f"a UV lookup grid of {total} cell entries")
        first = np.repeat(np.cumsum(per) - per, per)
        local = np.arange(total, dtype=np.int64) - first
        nx_rep = np.repeat(nx, per)
        cells = (np.repeat(cmin[:, 1], per) + local // nx_rep) * side[0] + np.repeat(cmin[:, 0], per) + local % nx_rep
        order = np.argsort(cells, kind="stable")          # stable: lower triangles first in a cell
        self.cell_triangles = np.repeat(np.arange(len(ids)), per)[order]
        counts = np.bincount(cells, minlength=int(side[0] * side[1]))
        self.cell_start = np.cumsum(counts) - counts
        self.cell_count = counts
        self.triangle_ids = ids                            # grid-local triangle -> surface triangle
        # Barycentric solve per triangle: (b1, b2) = M⁻¹ (q - w0), M = [w1 - w0, w2 - w0].
        e1, e2 = w[:, 1] - w[:, 0], w[:, 2] - w[:, 0]
        det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        # Per grid entry (cell-major, like cell_triangles): its triangle's origin u, v and the
        # inverse's four entries.  Queries sorted by cell then read them almost sequentially.
        per_triangle = (w[:, 0, 0], w[:, 0, 1], e2[:, 1] / det, -e2[:, 0] / det, -e1[:, 1] / det, e1[:, 0] / det)
        self.params = tuple(np.ascontiguousarray(a).take(self.cell_triangles) for a in per_triangle)

    def _sides(self, w, count):
        """Cells per axis: about the median triangle's UV extent on each axis (so a
        triangle touches about four cells), at most CELLS_PER_TRIANGLE cells in all."""
        extent = np.maximum(np.median(w.max(axis=1) - w.min(axis=1), axis=0), 1e-12) if count else np.ones(2)
        sides = np.clip(np.ceil(CELLS_PER_EXTENT * (self.hi - self.lo) / extent), 1, MAX_CELLS_PER_SIDE)
        total = sides[0] * sides[1]
        if total > CELLS_PER_TRIANGLE * max(count, 1):
            sides = np.maximum(1, np.floor(sides * np.sqrt(CELLS_PER_TRIANGLE * max(count, 1) / total)))
        return sides.astype(np.int64)

    def locate(self, queries):
        """(triangle (N,) int64 with -1 for none, barycentrics (N, 3)) of UV points (N, 2)."""
        queries = np.asarray(queries, dtype=np.float64)
        count = len(queries)
        triangle = np.full(count, -1, dtype=np.int64)
        bary = np.zeros((count, 3))
        qu, qv = np.ascontiguousarray(queries[:, 0]), np.ascontiguousarray(queries[:, 1])
        cu = np.floor((qu - self.lo[0]) * self.scale[0]).astype(np.int64)
        cv = np.floor((qv - self.lo[1]) * self.scale[1]).astype(np.int64)
        valid = (cu >= 0) & (cu < self.side[0]) & (cv >= 0) & (cv < self.side[1])
        point = np.flatnonzero(valid)
        cell = cv.take(point) * self.side[0] + cu.take(point)
        by_cell = np.argsort(cell, kind="stable")      # neighbouring queries share triangles: cache-friendly gathers
        cell, point = cell.take(by_cell), point.take(by_cell)
        first, tests = self.cell_start.take(cell), self.cell_count.take(cell)
        keep = np.flatnonzero(tests > 0)
        point, first, tests = point.take(keep), first.take(keep), tests.take(keep)
        # Work in cell order (slot s holds query point[s]) and scatter back once at the end.
        u, v = qu.take(point), qv.take(point)
        found_triangle = np.full(len(point), -1, dtype=np.int64)
        found_b1, found_b2 = np.zeros(len(point)), np.zeros(len(point))
        slot = np.arange(len(point))
        k = 0
        # Round k tests every unresolved point against the k-th triangle of its cell, so the
        # first hit is the lowest triangle; most points resolve in the first rounds.
        while len(slot):
            entry = first + k
            origin_u, origin_v, m00, m01, m10, m11 = (a.take(entry) for a in self.params)
            du, dv = u - origin_u, v - origin_v
            b1 = m00 * du
            b1 += m01 * dv
            b2 = m10 * du
            b2 += m11 * dv
            hit = b1 >= -EDGE_TOLERANCE
            hit &= b2 >= -EDGE_TOLERANCE
            hit &= b1 + b2 <= 1.0 + EDGE_TOLERANCE
            done = slot[hit]
            found_triangle[done], found_b1[done], found_b2[done] = self.cell_triangles.take(entry[hit]), b1[hit], b2[hit]
            k += 1
            more = ~hit
            more &= tests > k
            rest = np.flatnonzero(more)
            slot, first, tests, u, v = (a.take(rest) for a in (slot, first, tests, u, v))
        kept = np.flatnonzero(found_triangle >= 0)
        point = point.take(kept)
        b1, b2 = np.maximum(found_b1.take(kept), 0.0), np.maximum(found_b2.take(kept), 0.0)
        b0 = np.maximum(1.0 - b1 - b2, 0.0)
        total = b0 + b1 + b2                           # 1 unless an edge tolerance was clipped
        triangle[point] = self.triangle_ids.take(found_triangle.take(kept))
        bary[point] = np.stack([b0 / total, b1 / total, b2 / total], axis=1)
        return triangle, bary
