"""How well a point set in the pixel integrates the checker's edges there.

The checker is a product of square waves in the texture's x, y and z: its
edges are the lines where a texture coordinate (times the scale) crosses an
integer.  Inside one pixel they are, to first order, straight lines whose
normal on the image is the gradient a_i = ∇tex_i, row i of the footprint's
Jacobian J (footprint.py); about |a_i| of them cross the pixel per unit of
its width along a_i.  A point set measures the area on either side of such
an edge exactly when its projections onto a_i are spread as the pixel's
area is: the projection of the unit square onto a unit direction (p, q) is
the sum of two uniform variables on [0, |p|] and [0, |q|], a trapezoid with
CDF F.  With F_N the projections' empirical CDF, an edge at offset c makes
the error F_N(c) - F(c).  Two scores follow, by how many edges can cross:

- at most one edge of each family (tex_i changes by |a_ix| + |a_iy| <= 1
  across the pixel): the edge's offset is uniform over the projected span,
  and it is there with probability |a_i| per unit of offset, so the
  expected squared error is 4·|a_i|·∫(F_N - F)² exactly, to first order.
  The score is Σ_i |a_i|·L_i, L_i = ∫(F_N - F)² (the 4 is common to every
  candidate);
- more edges: their errors add up with alternating signs and the checker's
  families multiply into corners, which the one-edge average no longer
  describes; the score is the bound Σ_i |a_i|·D_i², D_i the star
  discrepancy sup |F_N - F| (each edge's error is at most D_i).

Scaling J keeps which point set scores lower among pixels of one kind.
L_i and D_i depend on the direction of a_i alone, so each point set has one
profile of each over EDGE_ANGLE_BINS directions (DiscrepancyProfiles),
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


def _projections(points, normals):
    """Sorted projections (n, K) of points onto the unit normals, reflected into [0, |p| + |q|],
    and the unit normals (K, 2)."""
    unit = normals / np.linalg.norm(normals, axis=-1, keepdims=True)
    # reflect the axes with negative components, so every projection lies in [0, |p| + |q|]
    projections = points @ unit.T - np.minimum(unit[:, 0], 0.0) - np.minimum(unit[:, 1], 0.0)
    projections.sort(axis=0)
    return projections, unit


def projection_discrepancy(points, normals):
    """Star discrepancy of points (n, 2) in [0, 1)² projected onto each of normals (K, 2) (nonzero),
    against the projected area of the unit square: (K,)."""
    projections, unit = _projections(points, normals)
    cdf = trapezoid_cdf(projections, np.abs(unit[:, 0]), np.abs(unit[:, 1]))
    n = len(points)
    rank = np.arange(1, n + 1, dtype=np.float64)[:, None]
    return np.maximum(rank / n - cdf, cdf - (rank - 1) / n).max(axis=0)


# 3-point Gauss-Legendre on [-1, 1]: exact for the degree-4 pieces of (F_N - F)².
_GAUSS_NODES = np.array([-np.sqrt(0.6), 0.0, np.sqrt(0.6)])
_GAUSS_WEIGHTS = np.array([5.0, 8.0, 5.0]) / 9.0


def projection_l2(points, normals):
    """∫ (F_N - F)² dc over the projected span [0, |p| + |q|] of points (n, 2) projected onto each of
    normals (K, 2) (nonzero), F the projected area of the unit square: (K,).  Exact up to rounding:
    between the projections and the trapezoid's corners F_N is constant and F a polynomial of degree
    at most 2, so each piece is integrated exactly by three Gauss-Legendre nodes."""
    projections, unit = _projections(points, normals)
    p, q = np.abs(unit[:, 0]), np.abs(unit[:, 1])
    n, k = projections.shape
    corners = np.stack([np.zeros(k), np.minimum(p, q), np.maximum(p, q), p + q])
    knots = np.concatenate([projections, corners])                                 # (n + 4, K)
    order = np.argsort(knots, axis=0, kind="stable")
    knots = np.take_along_axis(knots, order, axis=0)
    below = np.cumsum(order < n, axis=0)[:-1] / n          # F_N on each piece: projections at or left of it
    half = 0.5 * (knots[1:] - knots[:-1])
    middle = 0.5 * (knots[1:] + knots[:-1])
    total = np.zeros(k)
    for node, weight in zip(_GAUSS_NODES, _GAUSS_WEIGHTS):
        error = below - trapezoid_cdf(middle + node * half, p, q)
        total += weight * (half * error * error).sum(axis=0)
    return total


def edge_rows(gradients, bins=EDGE_ANGLE_BINS):
    """The edge families that cross some pixel (a ground plane has no z edges), from gradients
    (3, 2, P) (rows a_i of J as planes): weights |a_i| (F, P) and the direction bin of each
    normal a_i over 180 degrees (F, P), see direction_bins; and whether at most one edge of each
    family crosses the pixel (P,): tex_i changes by |a_ix| + |a_iy| across it."""
    x, y = gradients[:, 0], gradients[:, 1]
    weights = np.sqrt(x * x + y * y)
    families = np.flatnonzero((weights > 0).any(axis=1))
    x, y = x[families], y[families]
    return weights[families], direction_bins(x, y, bins), (np.abs(x) + np.abs(y) <= 1.0).all(axis=0)


def direction_bins(x, y, bins=EDGE_ANGLE_BINS):
    """Bins of the directions (x, y) over 180 degrees (opposite directions share one), uniform
    in the diamond angle q = 1 - x/(|x| + y) for y >= 0 (q in [0, 2], 0 along +x, 1 along +y):
    monotone in the angle like arctan2, a few multiply-adds instead (the widest bin is 0.25
    degrees, the narrowest 0.13, for 1024 bins)."""
    x = np.where(y < 0, -x, x)                     # (x, y) and (-x, -y) score alike: y >= 0
    q = np.abs(x)
    q += np.abs(y)
    with np.errstate(divide="ignore", invalid="ignore"):
        np.divide(x, q, out=q)
    np.subtract(1.0, q, out=q)                     # in place: a pixel-sized temporary less per step
    q *= bins / 2.0
    q += 0.5
    index = q.astype(np.int64)                     # q >= 0: the cast rounds
    return np.remainder(index, bins, out=index)    # 2 wraps to 0


def bin_normals(direction_bins, bins=EDGE_ANGLE_BINS):
    """Unit normals (K, 2) at the centres of direction bins (K,): the inverse of the diamond angle."""
    q = np.asarray(direction_bins, dtype=np.float64) * (2.0 / bins)
    normals = np.stack([1.0 - q, np.where(q <= 1.0, q, 2.0 - q)], axis=-1)
    return normals / np.linalg.norm(normals, axis=-1, keepdims=True)


class DiscrepancyProfiles:
    """D(θ) and L(θ) of point sets at every angle bin, computed where first asked and kept.

    A point set's discrepancy and L2 error against an edge depend on the
    edge's normal direction only, and are the same for θ and θ + 180
    degrees (the trapezoid is symmetric), so one profile of each per point
    set serves every pixel and every image: it is a property of the
    lattice, cached like its search.  Keys name the point set (the caller's
    (n, g, centred)).
    """
    MEASURES = {"star": projection_discrepancy, "l2": projection_l2}

    def __init__(self, bins=EDGE_ANGLE_BINS):
        self.bins = bins
        self._profiles = {}

    def table(self, point_sets, needed, measure="star"):
        """(E, bins) profiles ("star": D, "l2": L) of point_sets [(key, points or a callable giving
        them)], with at least the bins marked in needed (E, bins) computed (others may be nan)."""
        function = self.MEASURES[measure]
        out = np.empty((len(point_sets), self.bins))
        for row, (key, points) in enumerate(point_sets):
            profile = self._profiles.setdefault((measure, key), np.full(self.bins, np.nan))
            missing = np.flatnonzero(needed[row] & np.isnan(profile))
            if len(missing):
                points = points() if callable(points) else points
                profile[missing] = function(points, bin_normals(missing, self.bins))
            out[row] = profile
        return out

    def scores(self, point_sets, candidates, weights, angle_bins, single_edge):
        """Each pixel's candidates' scores (C, P): Σ_i |a_i|·L_i where single_edge (P,), else
        Σ_i |a_i|·D_i²; candidates (C, P) rows of point_sets, weights, angle_bins (F, P) and
        single_edge from edge_rows."""
        sets = len(point_sets)
        # one look-up table: the D² profiles, then the L profiles; a pixel reads the half its kind needs
        flat = candidates[None] * self.bins + (angle_bins + np.where(single_edge, sets * self.bins, 0))[:, None]
        needed = (np.bincount(flat.ravel(), minlength=2 * sets * self.bins) > 0).reshape(2, sets, self.bins)
        star = self.table(point_sets, needed[0], "star")
        table = np.concatenate([star * star, self.table(point_sets, needed[1], "l2")])
        return np.einsum("fcp,fp->cp", np.take(table, flat), weights)
