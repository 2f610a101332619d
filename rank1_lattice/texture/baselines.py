"""Baselines at the same texel count: the regular grid and the isotropic MMD lattice.

Regular grid: w x h texels with w h <= n as close to n as the image's aspect
allows (within 5 %), upsampled by pixel replication (nearest) or bilinearly
(pixel centres aligned, edges clamped: Blender's Linear Image Texture).  Its
texels come from a prefilter:

average  the source box-filtered onto the grid (exact area weights, also for
         non-integer ratios);
lanczos  Lanczos-3 resampling (support 3 texels, weights normalised, edges
         clamped), what an image editor's downscale gives;
fit      least squares for the reconstruction: bilinear upsampling is the
         separable operator U_y B U_x^T, so the samples are exactly
         (U_y^T U_y)^-1 U_y^T B U_x (U_x^T U_x)^-1; for nearest the least
         squares texels are the averages.

plain_texture is the texture a user would make instead: the better of box and
Lanczos-3, upsampled bilinearly (vs_plain in the bake's report).
"""
import math

import numpy as np

from .. import core
from ..errors import ParameterError
from ..limits import check_allocation
from .geometry import LatticeGeometry, aspect_of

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


def grid_geometry(n, width, height):
    """The regular grid as a rank-1 lattice: w x h <= n texels, gcd(w, h) = 1, closest to the aspect.

    With gcd(w, h) = 1, g = (h, w) gives the points ((i mod w)/w, (i mod h)/h),
    i.e. every grid point once; the n-scaled basis is (h, 0), (0, w).
    None if no such grid has at least half of n texels within 5 % of the aspect.
    """
    x, y = aspect_of(width, height)
    target = width / height
    best = None
    h0 = math.sqrt(n * height / width)
    for h in range(max(1, math.floor(h0 * 0.9)), math.ceil(h0 * 1.1) + 1):
        for w in range(n // h, 0, -1):
            if math.gcd(w, h) == 1:
                break
        error = abs(math.log((w / h) / target))
        if error <= math.log1p(ASPECT_TOLERANCE) and 2 * w * h >= n:
            key = (-w * h, error)
            if best is None or key < best[0]:
                best = (key, w, h)
    if best is None:
        return None
    _, w, h = best
    basis = sorted(((h, 0), (0, w)), key=lambda b: x * x * b[0] ** 2 + y * y * b[1] ** 2)
    return LatticeGeometry(w * h, (h, w), tuple(basis), (x, y))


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


def _bilinear_matrix(size, target):
    """(target, size) float64: bilinear upsampling of `size` texels to `target` pixels."""
    i0, i1, f = _linear_taps(size, target)
    matrix = np.zeros((target, size))
    rows = np.arange(target)
    np.add.at(matrix, (rows, i0), 1.0 - f)
    np.add.at(matrix, (rows, i1), f)
    return matrix


def _lanczos_matrix(size, target, lobes=3):
    """(target, size) float64: Lanczos resampling from size to target samples (downscale)."""
    scale = max(1.0, size / target)
    centre = (np.arange(target) + 0.5) * size / target - 0.5
    reach = int(np.ceil(lobes * scale))
    offsets = np.arange(-reach, reach + 1)
    taps = np.floor(centre)[:, None].astype(np.int64) + offsets[None, :]
    x = (taps - centre[:, None]) / scale
    weights = np.sinc(x) * np.sinc(x / lobes) * (np.abs(x) < lobes)
    weights /= weights.sum(axis=1, keepdims=True)
    matrix = np.zeros((target, size))
    np.add.at(matrix, (np.repeat(np.arange(target), len(offsets)), np.clip(taps, 0, size - 1).ravel()),
              weights.ravel())
    return matrix


def _separable(pixels, rows, cols):
    """rows @ P @ cols^T per channel, for (H, W, C) pixels."""
    out = np.tensordot(rows, pixels.astype(np.float64), axes=(1, 0))       # (h, W, C)
    return np.tensordot(out, cols, axes=(1, 1)).transpose(0, 2, 1)         # (h, w, C)


def lanczos_down(pixels, w, h):
    height, width, _ = pixels.shape
    check_allocation(8 * (w * width + h * height + h * width * pixels.shape[2]), f"a {w}x{h} Lanczos-3 downscale")
    return _separable(pixels, _lanczos_matrix(height, h), _lanczos_matrix(width, w)).astype(np.float32)


def fitted_bilinear(pixels, w, h):
    """The w x h texels whose bilinear upsampling is closest (least squares) to the pixels."""
    height, width, channels = pixels.shape
    check_allocation(8 * (w * width + h * height + w * w + h * h + 2 * h * width * channels),
                     f"a {w}x{h} least-squares grid")
    uy, ux = _bilinear_matrix(h, height), _bilinear_matrix(w, width)
    projected = _separable(pixels, uy.T, ux.T)                              # (h, w, C)
    solved = np.linalg.solve(uy.T @ uy, projected.reshape(h, -1)).reshape(h, w, channels)
    solved = np.linalg.solve(ux.T @ ux, solved.transpose(1, 0, 2).reshape(w, -1))
    return solved.reshape(w, h, channels).transpose(1, 0, 2).astype(np.float32)


PREFILTERS = ("average", "lanczos", "fit")


def grid_texels(pixels, w, h, prefilter, method):
    if prefilter == "lanczos":
        return lanczos_down(pixels, w, h)
    if prefilter == "fit" and method == "linear":
        return fitted_bilinear(pixels, w, h)
    return box_down(pixels, w, h)


def regular_grid(pixels, n, method="linear", prefilter="average"):
    """(reconstruction at the source size, (w, h)) of the regular-grid baseline."""
    height, width, _ = pixels.shape
    w, h = grid_size(n, width, height)
    small = grid_texels(pixels, w, h, prefilter, method)
    up = nearest_up if method == "nearest" else bilinear_up
    return up(small, width, height).astype(np.float32), (w, h)


def plain_texture(pixels, n):
    """(MSE, prefilter, (w, h)) of the texture a user would make: box or Lanczos-3, bilinear, the better."""
    results = []
    for prefilter in ("average", "lanczos"):
        recon, grid = regular_grid(pixels, n, "linear", prefilter)
        results.append((mse(recon, pixels), prefilter, grid))
    return min(results)


def mse(a, b):
    return float(np.mean((a.astype(np.float64) - b) ** 2))


def geometry_of(result):
    """The LatticeGeometry of a core search result."""
    return LatticeGeometry(result.n, tuple(result.g), tuple(map(tuple, result.basis)), tuple(result.aspect))


def mmd_geometry(n, aspect, control=None):
    """The isotropic MMD lattice with n points for the X:Y rectangle (exact search)."""
    return geometry_of(core.search(n, method="exact", aspect=aspect, control=control))
