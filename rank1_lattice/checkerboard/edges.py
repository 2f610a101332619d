"""How well a point set in the pixel integrates the checker's edges there.

The checker is a product of square waves in the texture's x, y and z: its
edges are the lines where a texture coordinate (times the scale) crosses an
integer.  Inside one pixel they are, to first order, straight lines whose
normal on the image is the gradient a_i = ∇tex_i, row i of the footprint's
Jacobian J (footprint.py); about |a_i| of them cross the pixel.  A point
set measures the area on either side of such an edge exactly when its
projections onto a_i are spread as the pixel's area is: the projection of
the unit square onto a unit direction (p, q) is the sum of two uniform
variables on [0, |p|] and [0, |q|], a trapezoid.  The error of one edge is
at most the star discrepancy D_i of the projections against that trapezoid,
so the score of a point set is

    Σ_i |a_i| · D_i²,

the expected number of edges of each family times the square of its worst
error.  Scaling J scales every score alike: only J's shape decides which
point set scores lower.
"""
import numpy as np


def trapezoid_cdf(c, p, q):
    """P(p·U + q·V <= c) for U, V uniform on [0, 1] and p, q >= 0 (arrays broadcast)."""
    low, high = np.minimum(p, q), np.maximum(p, q)
    c = np.clip(c, 0.0, low + high)
    flat = low <= 1e-12 * high                           # one side only: uniform on [0, high]
    safe = np.where(flat, 1.0, low)
    rising = c * c / (2.0 * safe * high)
    middle = (c - 0.5 * low) / high
    falling = 1.0 - (low + high - c) ** 2 / (2.0 * safe * high)
    trapezoid = np.where(c < low, rising, np.where(c < high, middle, falling))
    return np.where(flat, c / high, trapezoid)


def projection_discrepancy(points, normals):
    """Star discrepancy of points (n, 2) in [0, 1)² projected onto each of normals (K, 2) (nonzero),
    against the projected area of the unit square: (K,)."""
    unit = normals / np.linalg.norm(normals, axis=-1, keepdims=True)
    # reflect the axes with negative components, so every projection lies in [0, |p| + |q|]
    projections = points @ unit.T - np.minimum(unit[:, 0], 0.0) - np.minimum(unit[:, 1], 0.0)
    projections.sort(axis=0)
    cdf = trapezoid_cdf(projections, np.abs(unit[:, 0]), np.abs(unit[:, 1]))
    n = len(points)
    rank = np.arange(1, n + 1, dtype=np.float64)[:, None]
    return np.maximum(rank / n - cdf, cdf - (rank - 1) / n).max(axis=0)


def edge_score(points, jacobians):
    """Σ_i |a_i| · D_i² for each of jacobians (K, 3, 2) (rows a_i; zero rows are no edges): (K,)."""
    weights = np.linalg.norm(jacobians, axis=-1)                   # (K, 3)
    score = np.zeros(len(jacobians))
    for family in range(jacobians.shape[1]):
        crossing = weights[:, family] > 0
        if crossing.any():
            discrepancy = projection_discrepancy(points, jacobians[crossing, family])
            score[crossing] += weights[crossing, family] * discrepancy ** 2
    return score
