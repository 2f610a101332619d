"""Samples that minimise the reconstruction's squared error against the source.

The reconstruction is R = A x: A is the sparse (pixels x n) interpolation
matrix of a kernel (kernels.py), x the (n, C) samples.  The least-squares
samples solve the normal equations (A^T A) x = A^T b.  A^T A is a band on
the lattice: sample j meets only samples j + k1 i1 + k2 i2 for the small
offsets (k1, k2) its kernel reaches, so it is stored as an (n, S) stencil
and built in one pass over the pixels; conjugate gradients (Jacobi
preconditioned, numpy only: Blender has no scipy) then work on n unknowns.
A sample no pixel touches keeps its start value (the cell average).
"""
import numpy as np

from ..errors import Cancelled
from .geometry import CellCoordinates, _check_cancel, row_chunks
from .kernels import REACH, taps

TOLERANCE = 1e-6          # stop when every channel's residual is below this fraction of its right side
SCORING_TOLERANCE = 1e-3  # enough to rank candidate lattices: the error is quadratic in the residual
MAX_ITERATIONS = 300
RIDGE = 1e-9              # of the mean diagonal: keeps the system definite where pixels are few


class NormalEquations:
    """A^T A as a stencil over lattice offsets, and A^T b, for one geometry, kernel and image."""

    def __init__(self, geometry, pixels, method, control=None, mask=None):
        """mask: optional (H, W) pixel weights (0 leaves a pixel out: the padding of domain.py)."""
        height, width, channels = pixels.shape
        n = geometry.n
        low, high = REACH[method]
        span = high - low
        side = 2 * span + 1                      # offsets dk in -span..span per axis
        self.offsets = [(d1, d2) for d1 in range(-span, span + 1) for d2 in range(-span, span + 1)]
        half = np.zeros(n * side * side)          # H: the pairs of taps a <= b of each pixel
        rhs = np.zeros((n, channels))
        flat = pixels.reshape(-1, channels)
        weight_of = None if mask is None else np.asarray(mask, dtype=np.float64).ravel()
        for r0, r1 in row_chunks(width, height):
            _check_cancel(control)
            cells = CellCoordinates(geometry, width, height, r0, r1)
            values = flat[r0 * width:r1 * width]
            pixel_weight = 1.0 if weight_of is None else weight_of[r0 * width:r1 * width]
            chunk = [(np.broadcast_to(cells.corner(k1, k2), cells.frac_s.shape).ravel(),
                      np.broadcast_to(np.asarray(k1), cells.frac_s.shape).ravel(),
                      np.broadcast_to(np.asarray(k2), cells.frac_s.shape).ravel(),
                      np.broadcast_to(np.asarray(w, dtype=np.float64), cells.frac_s.shape).ravel())
                     for k1, k2, w in taps(cells, method)]
            keys, weights = [], []
            for a, (index_a, k1a, k2a, wa) in enumerate(chunk):
                wa = wa * pixel_weight
                for c in range(channels):
                    rhs[:, c] += np.bincount(index_a, weights=wa * values[:, c], minlength=n)
                for _, k1b, k2b, wb in chunk[a:]:          # one triangle of the symmetric matrix
                    code = (k1b - k1a + span) * side + (k2b - k2a + span)
                    keys.append(index_a * (side * side) + code)
                    weights.append(wa * wb)
            half += np.bincount(np.concatenate(keys), weights=np.concatenate(weights), minlength=n * side * side)
        # A^T A = H + H^T less the diagonal counted twice: entry (j, j + o(d)) = H[j, d] + H[j + o(d), -d]
        half = half.reshape(n, side * side)
        i1 = geometry.index_of(geometry.acute_basis[0])
        i2 = geometry.index_of(geometry.acute_basis[1])
        base = np.arange(n, dtype=np.int64)
        stencil = np.empty_like(half)
        for code, (d1, d2) in enumerate(self.offsets):
            mirror = (-d1 + span) * side + (-d2 + span)
            stencil[:, code] = half[:, code] + (half[(base + d1 * i1 + d2 * i2) % n, mirror] if code != mirror else 0.0)
        used = np.flatnonzero(np.any(stencil != 0.0, axis=0))        # offsets that occur at all
        self.offsets = [self.offsets[k] for k in used]
        self.stencil = stencil[:, used]
        self.neighbours = [(base + d1 * i1 + d2 * i2) % n for d1, d2 in self.offsets]
        self.diagonal = self.stencil[:, self.offsets.index((0, 0))].copy()
        self.rhs = rhs
        squares = np.sum(np.square(flat, dtype=np.float64), axis=1)
        self.total = float(squares.sum() if weight_of is None else np.dot(squares, weight_of))   # b^T b
        self.n, self.channels = n, channels
        self.pixel_count = width * height if weight_of is None else float(weight_of.sum())

    def apply(self, x):
        """(A^T A) x for (n, C) x."""
        out = np.zeros_like(x)
        for k, neighbour in enumerate(self.neighbours):
            out += self.stencil[:, k, None] * x[neighbour]
        return out


    def error(self, x):
        """MSE of the reconstruction A x against the pixels: (x^T M x - 2 x^T A^T b + b^T b) / size."""
        x = np.asarray(x, dtype=np.float64)
        squared = float(np.sum(x * self.apply(x))) - 2.0 * float(np.sum(x * self.rhs)) + self.total
        return max(squared, 0.0) / (self.pixel_count * self.channels)

    def weighted_means(self):
        """Each sample the kernel-weighted mean of the pixels it touches (0 where none): a start.

        A row of A^T A sums to the sample's total weight, since a pixel's weights sum to 1.
        """
        weight = self.stencil.sum(axis=1)
        return np.where(weight[:, None] > 0.0, self.rhs / np.where(weight > 0.0, weight, 1.0)[:, None], 0.0)


def least_squares(equations, start, control=None, report=None, tolerance=TOLERANCE):
    """(n, C) float32 samples minimising ||A x - b||^2, by preconditioned conjugate gradients.

    start: the (n, C) values to begin from and to keep where no pixel
    constrains a sample.  report(iteration, fraction) is called per step.
    """
    x = np.asarray(start, dtype=np.float64).copy()
    diagonal = equations.diagonal
    free = diagonal > 0.0
    ridge = RIDGE * float(diagonal[free].mean()) if free.any() else 1.0
    diag = np.where(free, diagonal + ridge, 1.0)

    def apply(v):
        out = equations.apply(v) + ridge * v
        out[~free] = v[~free]
        return out

    rhs = equations.rhs + ridge * x
    rhs[~free] = x[~free]
    residual = rhs - apply(x)
    z = residual / diag[:, None]
    direction = z.copy()
    rz = np.sum(residual * z, axis=0)
    goal = (tolerance * np.linalg.norm(rhs, axis=0)) ** 2
    for iteration in range(MAX_ITERATIONS):
        if control is not None and control.cancelled:
            raise Cancelled("cancelled")
        norm = np.sum(residual * residual, axis=0)
        if report is not None:
            report(iteration, _fraction(norm, goal, rhs))
        if np.all(norm <= goal):
            break
        q = apply(direction)
        alpha = rz / np.maximum(np.sum(direction * q, axis=0), 1e-300)
        x += alpha * direction
        residual -= alpha * q
        z = residual / diag[:, None]
        rz_next = np.sum(residual * z, axis=0)
        direction = z + (rz_next / np.maximum(rz, 1e-300)) * direction
        rz = rz_next
    return x.astype(np.float32)


def _fraction(norm, goal, rhs):
    """Progress in [0, 1]: how far the worst residual has come, on a log scale, towards the goal."""
    start = np.maximum(np.sum(rhs * rhs, axis=0), 1e-300)
    worst = np.min(np.log(np.maximum(norm, 1e-300) / start) / np.log(np.maximum(goal, 1e-300) / start))
    return float(min(1.0, max(0.0, worst)))


def fitted_samples(geometry, pixels, method, start, control=None, report=None, mask=None):
    """Least-squares samples of `method` for (H, W, C) pixels (see least_squares)."""
    equations = NormalEquations(geometry, pixels, method, control, mask)
    return least_squares(equations, start, control, report)
