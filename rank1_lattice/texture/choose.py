"""Choosing the anisotropic lattice for an image: modes paper, tensor and fit.

Directions are unit vectors in domain coordinates (x right, y up, in pixel
units, which are square in the X x Y rectangle); d is the dominant gradient
direction, i.e. the direction in which the spectrum is widest, which the
anisotropic search matches with the orientation of the dual Voronoi cell.
Widths follow the paper: w = 0 most anisotropic, w = 1 isotropic.

paper   d = mean of the per-pixel dominant eigenvectors v1 of the structure
        tensor.  v1 and -v1 are the same orientation, so each v1 is first
        flipped onto the half-plane of a reference axis, the mean of the
        doubled angles (the one sign-free average of orientations), then the
        flipped vectors are averaged.  Pixels with lambda1 <= FLAT * max
        lambda1 have no orientation and are left out of d.  An image whose
        largest lambda1 is below 1e-10 of its mean square is flat.
        w = 1 - mean(lambda1 / lambda2) / A_max over all pixels (flat pixels
        count as ratio 1), the ratio guarded as lambda1 / max(lambda2,
        lambda1 / RATIO_CAP), w clipped to [0, 1].
tensor  d = dominant eigenvector of the mean structure tensor J (mean of
        grad grad^T; Gaussian integration keeps the mean, so it is skipped).
        w = (lambda2 / lambda1)^(1/4) = ((1 - c) / (1 + c))^(1/4) with
        coherence c = (lambda1 - lambda2) / (lambda1 + lambda2): the gradient
        energies are the spectrum's second moments, so the spectrum's aspect
        is sqrt(lambda1 / lambda2), and a dual cell of that aspect has a
        shortest primal vector, relative to the hexagonal bound, of about
        its inverse square root.
fit     measures the error of candidate lattices (coarse-to-fine over w and
        the angle around the tensor direction, cached by generator) and keeps
        the best; the isotropic MMD lattice is a candidate, so fit is never
        worse than MMD on the source it was fitted to.
A flat image (no gradient) falls back to the isotropic MMD lattice (w = 1).
"""
import dataclasses
import math

import numpy as np

from .. import core
from ..errors import ParameterError
from . import structure_tensor as st
from .baselines import geometry_of, mmd_geometry
from .geometry import cell_map

MODES = ("paper", "tensor", "fit")
DEFAULT_A_MAX = 12.0      # chosen on the bundled textures: see bench/results/texture.md
RATIO_CAP = 1000.0
FLAT = 1e-9
FIT_WIDTHS = (1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3, 0.2)
FIT_ANGLES = (-20.0, -10.0, -5.0, 5.0, 10.0, 20.0)
FIT_REFINE = (-0.05, 0.05)


@dataclasses.dataclass
class Choice:
    mode: str
    direction: tuple          # unit (dx, dy), domain coordinates
    width: float              # the w the lattice was searched for
    geometry: object          # LatticeGeometry
    details: dict             # what the mode measured (ratios, coherence, candidates)


def dominant_orientation(vx, vy):
    """Unit axis of the mean doubled angle of unit vectors (sign-free), or None."""
    cos2, sin2 = np.mean(vx * vx - vy * vy), np.mean(2.0 * vx * vy)
    if math.hypot(cos2, sin2) < 1e-12:
        return None
    angle = 0.5 * math.atan2(sin2, cos2)
    return math.cos(angle), math.sin(angle)


def paper_parameters(pixels, sigma, rho, a_max):
    """(d, w, details) by the paper's per-pixel rule."""
    lambda1, lambda2, vx, vy = st.eigen(*st.structure_tensor(pixels, sigma, rho))
    if st.is_flat(pixels, lambda1):
        return None, 1.0, {"flat": True}
    oriented = lambda1 > FLAT * float(lambda1.max())
    ratio = np.ones(lambda1.shape)
    l1, l2 = lambda1[oriented], lambda2[oriented]
    ratio[oriented] = l1 / np.maximum(l2, l1 / RATIO_CAP)
    mean_ratio = float(ratio.mean())
    vx, vy = vx[oriented], vy[oriented]
    axis = dominant_orientation(vx, vy)
    if axis is None:
        return None, 1.0, {"flat": False, "mean_ratio": mean_ratio, "no_axis": True}
    flip = np.where(vx * axis[0] + vy * axis[1] < 0, -1.0, 1.0)
    dx, dy = float(np.mean(vx * flip)), float(np.mean(vy * flip))
    length = math.hypot(dx, dy)
    d = (dx / length, dy / length) if length > 1e-12 else axis
    w = min(1.0, max(0.0, 1.0 - mean_ratio / a_max))
    return d, w, {"mean_ratio": mean_ratio, "a_max": a_max, "oriented_fraction": float(oriented.mean())}


def tensor_parameters(pixels, sigma):
    """(d, w, details) from the mean structure tensor."""
    jxx, jxy, jyy = (float(np.mean(j, dtype=np.float64)) for j in st.raw_tensor(pixels, sigma))
    lambda1, lambda2, vx, vy = (float(v) for v in st.eigen(jxx, jxy, jyy))
    if st.is_flat(pixels, np.array(lambda1)):
        return None, 1.0, {"flat": True}
    coherence = (lambda1 - lambda2) / (lambda1 + lambda2)
    w = (max(lambda2, 0.0) / lambda1) ** 0.25
    return (vx, vy), w, {"coherence": coherence, "mean_tensor": (jxx, jxy, jyy)}


def anisotropic_geometry(n, d, w, aspect, control=None):
    """Geometry of the anisotropic lattice for (d, w); w = 1 without a direction gives MMD."""
    if d is None:
        return mmd_geometry(n, aspect, control)
    result = core.anisotropic_search(n, w, direction=d, aspect=aspect, method="fast", control=control)
    return geometry_of(result)


def nearest_error(pixels, geometry, control=None):
    """MSE of the Voronoi-cell (nearest) reconstruction, without reconstructing:
    sum of squares minus sum over cells of (cell sum)^2 / (cell count)."""
    height, width, count = pixels.shape
    cells = cell_map(geometry, width, height, control).ravel()
    flat = pixels.reshape(-1, count).astype(np.float64)
    population = np.bincount(cells, minlength=geometry.n)
    filled = population > 0
    total = float(np.sum(flat * flat))
    for c in range(count):
        sums = np.bincount(cells, weights=flat[:, c], minlength=geometry.n)
        total -= float(np.sum(sums[filled] ** 2 / population[filled]))
    # cells without a pixel are not in the nearest map, so they add no error
    return max(total, 0.0) / flat.size


def fit_parameters(pixels, n, aspect, sigma, method, control=None, error=None):
    """(d, w, geometry, details): the best measured candidate."""
    from .reconstruct import reconstruct

    def measured(geometry):
        if error is not None:
            return error(geometry)
        if method == "nearest":
            return nearest_error(pixels, geometry, control)
        height, width, _ = pixels.shape
        # samples for the error: the same Voronoi averages a bake stores
        from .image_io import Image
        from .lattice_texture import bake
        samples = bake(Image(pixels, (), ""), geometry, control)
        recon = reconstruct(geometry, samples, width, height, method, control)
        return float(np.mean((recon - pixels) ** 2, dtype=np.float64))

    d0, _, tensor_details = tensor_parameters(pixels, sigma)
    tried, by_g = [], {}

    def evaluate(angle, w):
        d = None if d0 is None else (math.cos(angle), math.sin(angle))
        geometry = anisotropic_geometry(n, d, w, aspect, control) if w < 1.0 else mmd_geometry(n, aspect, control)
        if geometry.g not in by_g:
            by_g[geometry.g] = measured(geometry)
        record = {"angle": math.degrees(angle), "w": w, "g": list(geometry.g), "mse": by_g[geometry.g]}
        tried.append(record)
        return by_g[geometry.g], angle, w, geometry

    base_angle = 0.0 if d0 is None else math.atan2(d0[1], d0[0])
    best = min((evaluate(base_angle, w) for w in FIT_WIDTHS if d0 is not None or w == 1.0),
               key=lambda t: t[0])
    if d0 is not None and best[2] < 1.0:
        for step in FIT_ANGLES:
            best = min(best, evaluate(base_angle + math.radians(step), best[2]), key=lambda t: t[0])
        for step in FIT_REFINE:
            w = round(best[2] + step, 6)
            if 0.0 < w < 1.0:
                best = min(best, evaluate(best[1], w), key=lambda t: t[0])
    mse, angle, w, geometry = best
    d = (1.0, 0.0) if d0 is None else (math.cos(angle), math.sin(angle))
    return d, w, geometry, {"fit_error": mse, "candidates": tried, "tensor": tensor_details}


def choose(pixels, n, aspect, mode="tensor", sigma=st.DEFAULT_SIGMA, rho=st.DEFAULT_RHO,
           a_max=DEFAULT_A_MAX, method="nearest", control=None):
    """The anisotropic lattice for (H, W, C) linear pixels, as a Choice."""
    if mode not in MODES:
        raise ParameterError(f"mode must be one of {', '.join(MODES)}, got {mode!r}")
    if not (math.isfinite(a_max) and a_max >= 1.0):
        raise ParameterError(f"a_max must be a number >= 1, got {a_max!r}")
    if mode == "fit":
        d, w, geometry, details = fit_parameters(pixels, n, aspect, sigma, method, control)
        return Choice(mode, d, w, geometry, details)
    if mode == "paper":
        d, w, details = paper_parameters(pixels, sigma, rho, a_max)
    else:
        d, w, details = tensor_parameters(pixels, sigma)
    geometry = anisotropic_geometry(n, d, w, aspect, control)
    if d is None:
        details["fallback"] = "flat image: isotropic MMD lattice"
    return Choice(mode, d or (1.0, 0.0), w, geometry, details)
