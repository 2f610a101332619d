"""Reconstruction kernels on a lattice: which samples a pixel mixes, with which weights.

A point P has basis coordinates (s, t) in the acute reduced basis (b1, b2):
P = (floor s + fs) b1 + (floor t + ft) b2, fs, ft in [0, 1).  A kernel gives
taps (k1, k2, weight): the sample at corner + k1 b1 + k2 b2 enters with that
weight; the weights sum to 1.

nearest  1 tap, the nearest corner: the Voronoi cell (the lattice pixel look).
linear   3 taps, barycentric over the Delaunay triangle: the acute cell split
         along b1 - b2 into (0, b1, b2) and (b1 + b2, b1, b2).  Where the
         reduced cell is a rectangle (b1 . b2 = 0, e.g. the regular grid as a
         rank-1 lattice) its four corners are cocircular, the Delaunay split is
         arbitrary, and linear is bilinear over the rectangle: 4 taps, the
         Linear filter of an ordinary image texture.

A separable cubic B-spline in (s, t) (16 taps, least-squares fitted) was
measured and left out: at 16384 texels it was no better than fitted linear
(wood 2.61e-4 vs 2.52e-4, grace_hopper 3.47e-3 vs 3.48e-3, courtyard
0.228 vs 0.238), at 30 times the fitting time and 16 lookups in the shader.

The same taps drive reconstruct(), the least-squares fit (fit.py) and the
shader's node group, so the three agree by construction.
"""
import numpy as np

METHODS = ("nearest", "linear")
DEFAULT_METHOD = "linear"
REACH = {"nearest": (0, 1), "linear": (0, 1)}   # smallest and largest k a tap uses


def taps(cells, method):
    """[(k1, k2, weight)] for every pixel of a geometry.CellCoordinates (k, weight: arrays or scalars)."""
    if method == "nearest":
        k1, k2 = cells.nearest_corner()
        return [(k1, k2, 1.0)]
    s, t = cells.frac_s, cells.frac_t
    if cells.gram[1] == 0.0:           # a rectangular cell (the regular grid): bilinear over it
        return [(0, 0, (1.0 - s) * (1.0 - t)), (1, 0, s * (1.0 - t)), (0, 1, (1.0 - s) * t), (1, 1, s * t)]
    upper = (s + t >= 1.0).astype(np.int64)
    return [(upper, upper, np.where(upper, s + t - 1.0, 1.0 - s - t)),
            (1, 0, np.where(upper, 1.0 - t, s)),
            (0, 1, np.where(upper, 1.0 - s, t))]
