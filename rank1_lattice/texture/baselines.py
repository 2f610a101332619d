"""Baselines at the same pixel count: the regular grid and the isotropic MMD lattice.

Regular grid: w x h pixels with w h <= n as close to n as the image's aspect
allows (within 5 %), the source box-filtered onto it (exact area weights,
also for non-integer ratios), then upsampled by pixel replication (nearest)
or bilinearly (pixel centres aligned, edges clamped).
"""
import math

import numpy as np

from .. import core
from ..errors import ParameterError
from .geometry import LatticeGeometry

ASPECT_TOLERANCE = 0.05


def grid_size(n, width, height):
    """(w, h) of the regular grid with at most n pixels for a W x H image."""
    if n < 1 or n > width * height:
        raise ParameterError(f"n must be an integer in 1..{width * height} for a {width}x{height} image, got {n}")
    target = width / height
    h0 = math.sqrt(n * height / width)
    candidates = []
    for h in range(max(1, math.floor(h0 * 0.9)), min(height, math.ceil(h0 * 1.1)) + 1):
        w = min(width, n // h)
        if w >= 1:
            error = abs(math.log((w / h) / target))
            candidates.append((error > math.log1p(ASPECT_TOLERANCE), -w * h, error, (w, h)))
    return min(candidates)[3]


def _box_axis(values, target, axis):
    """Area-average along axis onto `target` cells: differences of the running integral."""
    size = values.shape[axis]
    values = np.moveaxis(values, axis, 0).astype(np.float64)
    integral = np.concatenate([np.zeros((1,) + values.shape[1:]), np.cumsum(values, axis=0)])
    edges = np.arange(target + 1) * (size / target)
    whole = np.minimum(np.floor(edges).astype(np.int64), size - 1)
    part = (edges - whole).reshape((-1,) + (1,) * (values.ndim - 1))
    at_edges = integral[whole] + part * values[whole]          # integral from 0 to each edge
    return np.moveaxis((at_edges[1:] - at_edges[:-1]) / (size / target), 0, axis)


def box_down(pixels, w, h):
    """Area-average (H, W, C) pixels onto w x h (exact area weights for any ratio)."""
    height, width, channels = pixels.shape
    if height % h == 0 and width % w == 0:
        return pixels.reshape(h, height // h, w, width // w, channels).mean(axis=(1, 3), dtype=np.float64).astype(np.float32)
    return _box_axis(_box_axis(pixels, h, 0), w, 1).astype(np.float32)


def nearest_up(small, width, height):
    h, w, _ = small.shape
    cols = ((np.arange(width) + 0.5) * w / width).astype(np.int64)
    rows = ((np.arange(height) + 0.5) * h / height).astype(np.int64)
    return small[rows[:, None], cols[None, :]]


def _linear_taps(size, target):
    x = np.clip((np.arange(target) + 0.5) * size / target - 0.5, 0.0, size - 1)
    i0 = np.minimum(np.floor(x).astype(np.int64), size - 1)
    i1 = np.minimum(i0 + 1, size - 1)
    return i0, i1, (x - i0).astype(np.float32)


def bilinear_up(small, width, height):
    h, w, _ = small.shape
    r0, r1, fr = _linear_taps(h, height)
    c0, c1, fc = _linear_taps(w, width)
    rows = small[r0] * (1 - fr)[:, None, None] + small[r1] * fr[:, None, None]
    return rows[:, c0] * (1 - fc)[None, :, None] + rows[:, c1] * fc[None, :, None]


def regular_grid(pixels, n, method="nearest"):
    """(reconstruction at the source size, (w, h)) of the regular-grid baseline."""
    height, width, _ = pixels.shape
    w, h = grid_size(n, width, height)
    small = box_down(pixels, w, h)
    up = nearest_up if method == "nearest" else bilinear_up
    return up(small, width, height).astype(np.float32), (w, h)


def geometry_of(result):
    """The LatticeGeometry of a core search result."""
    return LatticeGeometry(result.n, tuple(result.g), tuple(map(tuple, result.basis)), tuple(result.aspect))


def mmd_geometry(n, aspect, control=None):
    """The isotropic MMD lattice with n points for the X:Y rectangle (exact search)."""
    return geometry_of(core.search(n, method="exact", aspect=aspect, control=control))
