"""A rank-1 lattice laid over a W x H image, and where each pixel falls in it.

Coordinates.  The lattice lives in the unit square (point i at
((i g1 mod n)/n, (i g2 mod n)/n)), mapped onto the image with x to the right
and y UP: pixel (row r from the top, column c) has its centre at
u = (c + 1/2)/W, v = (H - r - 1/2)/H, which is also Blender's UV convention.
The image is an X x Y rectangle (X:Y = W/gcd : H/gcd), so distances use the
weighted norm ||(p, q)||^2 = X^2 p^2 + Y^2 q^2 of the n-scaled integer
lattice (paper Section 4): pixels are square in that metric.

Exactness.  A pixel centre has basis coordinates s = S/D, t = T/D with
S, T, D = 2WH exact int64 integers, so floor(s), floor(t) and hence the lattice
cell and the point index are exact.  Only the choice among the 4 corners of
the basis cell (the Voronoi boundary) compares float64 values computed from
those exact integers: a pixel centre within about 1e-15 (relative) of a cell
boundary, i.e. practically equidistant, may go to either neighbour.
Supported: n < 2^31 and 4 (W H)^2 < 2^62.
"""
import dataclasses
import math

import numpy as np

from ..errors import Cancelled, ParameterError

CHUNK_PIXELS = 1 << 14          # rows in chunks of about this many pixels: temporaries stay in cache


@dataclasses.dataclass(frozen=True)
class LatticeGeometry:
    n: int
    g: tuple
    basis: tuple                 # reduced basis ((p1, q1), (p2, q2)) of Z g + n Z^2, weighted by aspect
    aspect: tuple = (1, 1)

    def __post_init__(self):
        n, (x, y) = self.n, self.aspect
        if not 1 <= n < (1 << 31):
            raise ParameterError(f"n must be an integer in 1..{(1 << 31) - 1}, got {n}")
        (p1, q1), (p2, q2) = self.basis
        if abs(p1 * q2 - q1 * p2) != n:
            raise ParameterError(f"basis {self.basis} does not span an {n}-point lattice")
        for p, q in self.basis:
            self.index_of((p, q))          # raises unless the vector is in Z g + n Z^2
        g11, g12, g22 = self.gram
        if not (2 * abs(g12) <= g11 <= g22):
            raise ParameterError(f"basis {self.basis} is not reduced for aspect {x}:{y}")

    def dot(self, a, b):
        x, y = self.aspect
        return x * x * a[0] * b[0] + y * y * a[1] * b[1]

    @property
    def gram(self):
        b1, b2 = self.basis
        return self.dot(b1, b1), self.dot(b1, b2), self.dot(b2, b2)

    @property
    def acute_basis(self):
        """The reduced basis with b1.b2 >= 0: cells split along b1-b2 into Delaunay triangles."""
        b1, b2 = self.basis
        return (b1, b2) if self.dot(b1, b2) >= 0 else (b1, (-b2[0], -b2[1]))

    def index_of(self, vector):
        """The i in 0..n-1 with i g = vector (mod n), exactly; ParameterError if none."""
        n, (g1, g2) = self.n, self.g
        p, q = vector[0] % n, vector[1] % n
        a, u, _ = _extended_gcd(g1 % n, n)      # a = gcd(g1, n) = u g1 + v n
        if p % a:
            raise ParameterError(f"{vector} is not a point of L({n}, {self.g})")
        step = n // a                           # i = i0 + j step solves i g1 = p
        i0 = (u * (p // a)) % step
        rest = (q - i0 * g2) % n
        if rest % step:
            raise ParameterError(f"{vector} is not a point of L({n}, {self.g})")
        if a == 1:
            return i0
        inverse = pow(g2 % a, -1, a)            # gcd(g2, a) = gcd(g1, g2, n) = 1
        j = (inverse * (rest // step)) % a
        return (i0 + j * step) % n

    def points_int(self):
        """(n, 2) int64: the points (i g1 mod n, i g2 mod n), exact."""
        i = np.arange(self.n, dtype=np.int64)
        return np.stack([(i * (self.g[0] % self.n)) % self.n, (i * (self.g[1] % self.n)) % self.n], axis=1)


def _extended_gcd(a, b):
    """(gcd, u, v) with u a + v b = gcd, gcd >= 0."""
    old_r, r, old_u, u, old_v, v = a, b, 1, 0, 0, 1
    while r:
        q = old_r // r
        old_r, r = r, old_r - q * r
        old_u, u = u, old_u - q * u
        old_v, v = v, old_v - q * v
    return old_r, old_u, old_v


def _check_size(width, height):
    if width < 1 or height < 1:
        raise ParameterError(f"resolution must be at least 1x1, got {width}x{height}")
    if 4 * (width * height) ** 2 >= 1 << 62:
        raise ParameterError(f"resolution {width}x{height} is too large for exact cell lookup")


class CellCoordinates:
    """For rows [r0, r1) of a W x H raster: each pixel centre's basis cell and its place in it.

    s = S / D with S = A[c] + B[r] (and t alike): the two separable parts are
    divided by D exactly, per column and per row, and added with one exact
    carry, so floor(s) and the cell's point index cost no division per pixel.
    """

    def __init__(self, geometry, width, height, r0, r1):
        _check_size(width, height)
        n = geometry.n
        (b1x, b1y), (b2x, b2y) = geometry.acute_basis
        sign = 1 if b1x * b2y - b1y * b2x > 0 else -1
        d = 2 * width * height
        cols = 2 * np.arange(width, dtype=np.int64) + 1                  # 2c + 1
        rows = 2 * (height - np.arange(r0, r1, dtype=np.int64)) - 1      # 2(H - r) - 1
        # s = sign (x b2y - y b2x) / n, t = sign (b1x y - b1y x) / n with x = n(2c+1)/2W, y = n rows/2H
        qcs, rcs = np.divmod(sign * cols * (height * b2y), d)
        qrs, rrs = np.divmod(-sign * rows * (width * b2x), d)
        qct, rct = np.divmod(-sign * cols * (height * b1y), d)
        qrt, rrt = np.divmod(sign * rows * (width * b1x), d)
        self.carry_s = ((rcs[None, :] + rrs[:, None]) >= d).astype(np.int64)   # ints: bool + bool is "or"
        self.carry_t = ((rct[None, :] + rrt[:, None]) >= d).astype(np.int64)
        self.frac_s = (rcs / d)[None, :] + (rrs / d)[:, None] - self.carry_s
        self.frac_t = (rct / d)[None, :] + (rrt / d)[:, None] - self.carry_t
        i1 = geometry.index_of((b1x, b1y))
        i2 = geometry.index_of((b2x, b2y))
        self.i1, self.i2, self.n = i1, i2, n
        # index of corner 0 without the carries, per column and per row (mod n: below 2^62)
        self.col_index = ((qcs % n) * i1 + (qct % n) * i2) % n
        self.row_index = ((qrs % n) * i1 + (qrt % n) * i2) % n
        self.gram = tuple(float(v) for v in (geometry.dot((b1x, b1y), (b1x, b1y)),
                                             geometry.dot((b1x, b1y), (b2x, b2y)),
                                             geometry.dot((b2x, b2y), (b2x, b2y))))

    def corner(self, k1, k2):
        """Index of the point k1 b1 + k2 b2 of each pixel's cell (k in {0, 1}, scalars or arrays)."""
        return (self.col_index[None, :] + self.row_index[:, None]
                + (self.carry_s + k1) * self.i1 + (self.carry_t + k2) * self.i2) % self.n

    def nearest_corner(self):
        """(k1, k2): which corner k1 b1 + k2 b2, k in {0, 1}, of each pixel's cell is nearest.

        Minimise k1 (g11 - 2a) + k2 (g22 - 2b) + 2 k1 k2 g12 with
        a = <P, b1>, b = <P, b2> for the pixel P relative to corner 0.
        """
        g11, g12, g22 = self.gram
        s, t = self.frac_s, self.frac_t
        u = g22 - 2.0 * (g12 * s + g22 * t)               # cost of k2 = 1 when k1 = 0
        cost1 = g11 - 2.0 * (g11 * s + g12 * t)            # cost of k1 = 1, k2 = 0
        v = u + 2.0 * g12                                  # cost of k2 = 1 when k1 = 1
        k1 = cost1 + np.minimum(v, 0.0) < np.minimum(u, 0.0)
        k2 = np.where(k1, v < 0.0, u < 0.0)
        return k1.astype(np.int64), k2.astype(np.int64)

    def nearest(self):
        """Index of the nearest lattice point (its Voronoi cell) for every pixel."""
        return self.corner(*self.nearest_corner())


def row_chunks(width, height):
    """[(r0, r1), ...] covering the rows, about CHUNK_PIXELS pixels each."""
    step = max(1, CHUNK_PIXELS // max(1, width))
    return [(r, min(height, r + step)) for r in range(0, height, step)]


def lattice_point_pixels(geometry, width, height):
    """(col, row-from-top) float64 pixel coordinates of the n lattice points on a W x H raster."""
    points = geometry.points_int().astype(np.float64) / geometry.n
    return points[:, 0] * width - 0.5, height - points[:, 1] * height - 0.5


def cell_map(geometry, width, height, control=None):
    """(H, W) int64: the nearest lattice point of every pixel centre."""
    out = np.empty((height, width), dtype=np.int64)
    for r0, r1 in row_chunks(width, height):
        _check_cancel(control)
        out[r0:r1] = CellCoordinates(geometry, width, height, r0, r1).nearest()
    return out


def _check_cancel(control):
    if control is not None and control.cancelled:
        raise Cancelled("cancelled")


def aspect_of(width, height):
    """The reduced X:Y of a W x H image."""
    common = math.gcd(width, height)
    return width // common, height // common
