"""Reconstruct an image of any resolution from lattice samples (kernels.py: nearest, linear, cubic).

Every kernel is periodic on the unit torus, like the lattice.
"""
import numpy as np

from ..errors import ParameterError
from ..limits import check_allocation
from .geometry import CellCoordinates, _check_cancel, row_chunks
from .kernels import DEFAULT_METHOD, METHODS, taps


def check_method(method):
    if method not in METHODS:
        raise ParameterError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    return method


def reconstruct(geometry, samples, width, height, method=DEFAULT_METHOD, control=None, pad=(0, 0)):
    """(H, W, C) float32 reconstruction at width x height.

    pad (px, py): the image fills the bottom-left width x height pixels of a
    (width + px) x (height + py) raster over the torus (domain.py); (0, 0)
    is the whole, tileable torus.
    """
    check_method(method)
    samples = np.asarray(samples, dtype=np.float32)
    if samples.ndim != 2 or samples.shape[0] != geometry.n:
        raise ParameterError(f"samples must be an (n, C) array with n={geometry.n}, got {samples.shape}")
    check_allocation(width * height * (4 * samples.shape[1] * 3 + 8 * 8), f"a {width}x{height} reconstruction")
    out = np.empty((height, width, samples.shape[1]), dtype=np.float32)
    px, py = pad
    for r0, r1 in row_chunks(width + px, height):
        _check_cancel(control)
        cells = CellCoordinates(geometry, width + px, height + py, r0 + py, r1 + py)
        chunk = None
        for k1, k2, weight in taps(cells, method):
            value = samples[cells.corner(k1, k2)[:, :width]]
            if not np.isscalar(weight):
                value = value * weight[:, :width].astype(np.float32)[..., None]
            chunk = value if chunk is None else chunk + value
        out[r0:r1] = chunk
    return out
