"""Structure tensors of an image, in numpy (no scipy).

Gradients are Gaussian derivatives at scale sigma, the tensor
J = sum over channels of grad grad^T is integrated with a Gaussian at scale
rho.  Both filters are separable; borders are mirrored.  Gradients are in
domain coordinates: x to the right, y up (image rows run down), in pixel
units, which are isotropic in the X x Y rectangle the lattice is mapped to.
"""
import math

import numpy as np

from ..errors import ParameterError

DEFAULT_SIGMA = 1.0
DEFAULT_RHO = 2.0


def gaussian_kernels(sigma):
    """(g, dg): the sampled Gaussian and its derivative, radius ceil(3 sigma)."""
    if not (math.isfinite(sigma) and 0.1 <= sigma <= 64.0):
        raise ParameterError(f"sigma must be a number in [0.1, 64], got {sigma!r}")
    radius = max(1, math.ceil(3.0 * sigma))
    x = np.arange(-radius, radius + 1, dtype=np.float64)
    g = np.exp(-0.5 * (x / sigma) ** 2)
    g /= g.sum()
    dg = x * g                      # for correlation (filter_axis), not convolution
    dg /= (x * dg).sum()            # a ramp of slope a gives exactly a
    return g.astype(np.float32), dg.astype(np.float32)


def filter_axis(values, kernel, axis):
    """Correlate along axis with a short odd kernel, mirrored borders ('reflect')."""
    radius = len(kernel) // 2
    size = values.shape[axis]
    index = np.arange(-radius, size + radius)
    period = 2 * size
    index = np.mod(index, period)
    index = np.where(index >= size, period - 1 - index, index)
    padded = np.take(values, index, axis=axis)
    out = np.zeros_like(values, dtype=np.float32)
    for tap, weight in enumerate(kernel):
        if weight != 0.0:
            window = [slice(None)] * values.ndim
            window[axis] = slice(tap, tap + size)
            out += weight * padded[tuple(window)]
    return out


def gradients(pixels, sigma=DEFAULT_SIGMA):
    """(gx, gy) per channel, each (H, W, C): x right, y up."""
    g, dg = gaussian_kernels(sigma)
    smooth_rows = filter_axis(pixels, g, 0)
    gx = filter_axis(smooth_rows, dg, 1)
    smooth_cols = filter_axis(pixels, g, 1)
    gy = -filter_axis(smooth_cols, dg, 0)        # rows run down, y runs up
    return gx, gy


def raw_tensor(pixels, sigma=DEFAULT_SIGMA):
    """(Jxx, Jxy, Jyy), each (H, W): grad grad^T summed over channels, not integrated."""
    pixels = pixels if pixels.ndim == 3 else pixels[..., None]
    gx, gy = gradients(pixels, sigma)
    return ((gx * gx).sum(axis=2), (gx * gy).sum(axis=2), (gy * gy).sum(axis=2))


def structure_tensor(pixels, sigma=DEFAULT_SIGMA, rho=DEFAULT_RHO):
    """(Jxx, Jxy, Jyy) integrated with a Gaussian of scale rho."""
    g, _ = gaussian_kernels(rho)
    return tuple(filter_axis(filter_axis(j, g, 0), g, 1) for j in raw_tensor(pixels, sigma))


def is_flat(pixels, lambda1):
    """No gradient worth the name: lambda1 below 1e-10 of the image's mean square."""
    scale = float(np.mean(np.square(pixels, dtype=np.float64))) * pixels.shape[-1]
    return not float(np.max(lambda1)) > 1e-10 * scale


def eigen(jxx, jxy, jyy):
    """Per pixel: lambda1 >= lambda2 >= 0 and the unit eigenvector (v1x, v1y) of lambda1.

    Closed form for symmetric 2 x 2 matrices; where the tensor is a multiple of
    the identity the eigenvector is (1, 0).
    """
    jxx, jxy, jyy = (np.asarray(j, dtype=np.float64) for j in (jxx, jxy, jyy))
    half_trace = 0.5 * (jxx + jyy)
    root = np.hypot(0.5 * (jxx - jyy), jxy)
    lambda1 = half_trace + root
    lambda2 = np.maximum(half_trace - root, 0.0)
    angle = 0.5 * np.arctan2(2.0 * jxy, jxx - jyy)      # orientation of v1
    return lambda1, lambda2, np.cos(angle), np.sin(angle)
