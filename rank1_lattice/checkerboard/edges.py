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

D_i depends on the direction of a_i alone, so each point set has one
discrepancy profile over EDGE_ANGLE_BINS directions (DiscrepancyProfiles),
filled where first needed and kept; a pixel's score is then two or three
table look-ups per candidate instead of sorting its projections.
"""
import numpy as np

# Edge normals are quantised to 1024 directions over 180 degrees (0.13 to 0.25 degrees wide).
EDGE_ANGLE_BINS = 1024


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


def edge_rows(gradients, bins=EDGE_ANGLE_BINS):
    """The edge families that cross some pixel (a ground plane has no z edges), from gradients
    (3, 2, P) (rows a_i of J as planes): weights |a_i| (F, P) and the direction bin of each
    normal a_i over 180 degrees (F, P), see direction_bins."""
    x, y = gradients[:, 0], gradients[:, 1]
    weights = np.sqrt(x * x + y * y)
    families = np.flatnonzero((weights > 0).any(axis=1))
    return weights[families], direction_bins(x[families], y[families], bins)


def direction_bins(x, y, bins=EDGE_ANGLE_BINS):
    """Bins of the directions (x, y) over 180 degrees (opposite directions share one), uniform
    in the diamond angle q = 1 - x/(|x| + y) for y >= 0 (q in [0, 2], 0 along +x, 1 along +y):
    monotone in the angle like arctan2, a few multiply-adds instead (the widest bin is 0.25
    degrees, the narrowest 0.13, for 1024 bins)."""
    flip = np.where(y < 0, -1.0, 1.0)              # (x, y) and (-x, -y) score alike
    x, y = x * flip, y * flip
    with np.errstate(divide="ignore", invalid="ignore"):
        q = 1.0 - x / (np.abs(x) + y)
    return (q * (bins / 2.0) + 0.5).astype(np.int64) % bins     # q >= 0: the cast rounds; 2 wraps to 0


def bin_normals(direction_bins, bins=EDGE_ANGLE_BINS):
    """Unit normals (K, 2) at the centres of direction bins (K,): the inverse of the diamond angle."""
    q = np.asarray(direction_bins, dtype=np.float64) * (2.0 / bins)
    normals = np.stack([1.0 - q, np.where(q <= 1.0, q, 2.0 - q)], axis=-1)
    return normals / np.linalg.norm(normals, axis=-1, keepdims=True)


class DiscrepancyProfiles:
    """D(θ) of point sets at every angle bin, computed where first asked and kept.

    A point set's discrepancy against an edge depends on the edge's normal
    direction only, and is the same for θ and θ + 180 degrees (the
    trapezoid is symmetric), so one profile per point set serves every
    pixel and every image: it is a property of the lattice, cached like its
    search.  Keys name the point set (the caller's (n, g, centred)).
    """
    def __init__(self, bins=EDGE_ANGLE_BINS):
        self.bins = bins
        self._profiles = {}

    def table(self, point_sets, needed):
        """(E, bins) profiles of point_sets [(key, points or a callable giving them)], with at
        least the bins marked in needed (E, bins) computed (others may be nan)."""
        out = np.empty((len(point_sets), self.bins))
        for row, (key, points) in enumerate(point_sets):
            profile = self._profiles.setdefault(key, np.full(self.bins, np.nan))
            missing = np.flatnonzero(needed[row] & np.isnan(profile))
            if len(missing):
                points = points() if callable(points) else points
                profile[missing] = projection_discrepancy(points, bin_normals(missing, self.bins))
            out[row] = profile
        return out

    def scores(self, point_sets, candidates, weights, angle_bins):
        """Σ_i |a_i|·D_i² of each pixel's candidates: candidates (C, P) rows of point_sets,
        weights and angle_bins (F, P) from edge_rows; (C, P)."""
        flat = candidates[None] * self.bins + angle_bins[:, None]              # (F, C, P)
        needed = np.bincount(flat.ravel(), minlength=len(point_sets) * self.bins) > 0
        table = self.table(point_sets, needed.reshape(len(point_sets), self.bins))
        discrepancy = np.take(table, flat)
        return np.einsum("fcp,fp->cp", discrepancy * discrepancy, weights)
