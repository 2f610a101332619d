"""Reconstruct an image of any resolution from lattice samples.

nearest: every pixel takes the sample of its Voronoi cell (the lattice pixel look).
linear:  barycentric interpolation over the lattice's Delaunay triangles, the two
         halves of each reduced-basis cell split along b1 - b2 (basis made acute).
Both are periodic on the unit torus, like the lattice.
"""
import numpy as np

from ..errors import ParameterError
from ..limits import check_allocation
from .geometry import CellCoordinates, _check_cancel, row_chunks

METHODS = ("nearest", "linear")


def reconstruct(geometry, samples, width, height, method="nearest", control=None):
    """(H, W, C) float32 reconstruction at width x height."""
    if method not in METHODS:
        raise ParameterError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    samples = np.asarray(samples, dtype=np.float32)
    if samples.ndim != 2 or samples.shape[0] != geometry.n:
        raise ParameterError(f"samples must be an (n, C) array with n={geometry.n}, got {samples.shape}")
    check_allocation(width * height * (4 * samples.shape[1] * 3 + 8 * 8), f"a {width}x{height} reconstruction")
    out = np.empty((height, width, samples.shape[1]), dtype=np.float32)
    for r0, r1 in row_chunks(width, height):
        _check_cancel(control)
        cells = CellCoordinates(geometry, width, height, r0, r1)
        if method == "nearest":
            out[r0:r1] = samples[cells.nearest()]
        else:
            indices, weights = cells.triangle()
            weights = weights.astype(np.float32)[..., None]
            out[r0:r1] = (samples[indices[0]] * weights[0] + samples[indices[1]] * weights[1]
                          + samples[indices[2]] * weights[2])
    return out
