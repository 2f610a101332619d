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
        self.origin_u, self.origin_v = w[:, 0, 0].copy(), w[:, 0, 1].copy()
        self.m00, self.m01 = e2[:, 1] / det, -e2[:, 0] / det
        self.m10, self.m11 = -e1[:, 1] / det, e1[:, 0] / det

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
        first, tests = self.cell_start[cell], self.cell_count[cell]
        keep = tests > 0
        point, first, tests = point[keep], first[keep], tests[keep]
        u, v = queries[point, 0], queries[point, 1]
        k = 0
        # Round k tests every unresolved point against the k-th triangle of its cell, so the
        # first hit is the lowest triangle; most points resolve in the first rounds.
        while len(point):
            t = self.cell_triangles[first + k]
            du, dv = u - self.origin_u[t], v - self.origin_v[t]
            b1 = self.m00[t] * du + self.m01[t] * dv
            b2 = self.m10[t] * du + self.m11[t] * dv
            b0 = 1.0 - b1 - b2
            hit = (b0 >= -EDGE_TOLERANCE) & (b1 >= -EDGE_TOLERANCE) & (b2 >= -EDGE_TOLERANCE)
            p = point[hit]
            triangle[p] = self.triangle_ids[t[hit]]
            b = np.clip(np.stack([b0[hit], b1[hit], b2[hit]], axis=1), 0.0, None)
            bary[p] = b / b.sum(axis=1, keepdims=True)
            k += 1
            more = ~hit & (tests > k)
            point, first, tests, u, v = point[more], first[more], tests[more], u[more], v[more]
        return triangle, bary
