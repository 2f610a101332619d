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
        check_allocation(total * 40 + len(ids) * 64, f"a UV lookup grid of {total} cell entries")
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
        # One row per triangle, gathered at once: origin u, v and the inverse's four entries.
        self.params = np.stack([w[:, 0, 0], w[:, 0, 1], e2[:, 1] / det, -e2[:, 0] / det,
                                -e1[:, 1] / det, e1[:, 0] / det], axis=1)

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
        c = np.floor((queries - self.lo) * self.scale).astype(np.int64)
        valid = (c >= 0).all(axis=1) & (c < self.side).all(axis=1)
        cell = c[valid, 1] * self.side[0] + c[valid, 0]
        point = np.flatnonzero(valid)
        by_cell = np.argsort(cell, kind="stable")      # neighbouring queries share triangles: cache-friendly gathers
        cell, point = cell[by_cell], point[by_cell]
        first, tests = self.cell_start[cell], self.cell_count[cell]
        keep = tests > 0
        point, first, tests = point[keep], first[keep], tests[keep]
        # Work in cell order (slot s holds query point[s]) and scatter back once at the end.
        u, v = queries[point, 0], queries[point, 1]
        found_triangle = np.full(len(point), -1, dtype=np.int64)
        found_b1, found_b2 = np.zeros(len(point)), np.zeros(len(point))
        slot = np.arange(len(point))
        k = 0
        # Round k tests every unresolved point against the k-th triangle of its cell, so the
        # first hit is the lowest triangle; most points resolve in the first rounds.
        while len(slot):
            t = self.cell_triangles[first + k]
            p = self.params[t]
            du, dv = u - p[:, 0], v - p[:, 1]
            b1 = p[:, 2] * du + p[:, 3] * dv
            b2 = p[:, 4] * du + p[:, 5] * dv
            hit = (b1 >= -EDGE_TOLERANCE) & (b2 >= -EDGE_TOLERANCE) & (b1 + b2 <= 1.0 + EDGE_TOLERANCE)
            done = slot[hit]
            found_triangle[done], found_b1[done], found_b2[done] = t[hit], b1[hit], b2[hit]
            k += 1
            more = ~hit & (tests > k)
            slot, first, tests, u, v = slot[more], first[more], tests[more], u[more], v[more]
        kept = found_triangle >= 0
        point, t = point[kept], found_triangle[kept]
        b = np.clip(np.stack([1.0 - found_b1[kept] - found_b2[kept], found_b1[kept], found_b2[kept]], axis=1), 0.0, None)
        triangle[point] = self.triangle_ids[t]
        bary[point] = b / b.sum(axis=1, keepdims=True)
        return triangle, bary
