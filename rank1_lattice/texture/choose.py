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
        its inverse square root.  w is kept >= W_MIN, and the lattice is the
        best-oriented one with width within WIDTH_SLACK of w
        (oriented_geometry); paper mode uses the paper's search as it is.
fit     measures the error of candidate lattices (w from 0.2 to 1 in steps
        of 0.04 at the tensor direction, tensor mode's lattice, then angles
        around the direction for the best few) and keeps the best; the isotropic MMD lattice (w = 1) is a
        candidate, so fit is never worse than MMD on the image it scored
        (see fit_parameters for the scoring resolution).
A flat image (no gradient) falls back to the isotropic MMD lattice (w = 1).

All three look at the source box-filtered by 2 or 4 while that keeps at
least SCORE_PIXELS_PER_POINT pixels per lattice point (scoring_pixels):
detail finer than that is far beyond what n points can hold, and the
choice gets 4 to 16 times cheaper on large sources.
"""
import dataclasses
import math

import numpy as np

from .. import core
from ..errors import ParameterError
from . import structure_tensor as st
from .baselines import box_down, geometry_of, mmd_geometry
from .geometry import cell_map
from .image_io import Image
from .lattice_texture import bake
from .reconstruct import reconstruct

MODES = ("paper", "tensor", "fit")
DEFAULT_A_MAX = 343.0     # fitted on the bundled textures: bench/results/texture.md (A_max fitted ...)
RATIO_CAP = 1000.0
FLAT = 1e-9
FIT_WIDTHS = tuple(round(0.2 + 0.04 * k, 2) for k in range(21))     # 0.20, 0.24, ..., 1.00
FIT_ANGLES = (-10.0, -5.0, 5.0, 10.0)
FIT_KEEP = 3
SCORE_PIXELS_PER_POINT = 16
W_MIN = 0.2               # tensor mode: narrower spectra give nearly degenerate (line-like) lattices
WIDTH_SLACK = 0.05        # tensor mode: widths w +- this are searched for the best orientation
WIDTH_SLACK_STEPS = 5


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
    w = max(W_MIN, (max(lambda2, 0.0) / lambda1) ** 0.25)
    return (vx, vy), w, {"coherence": coherence, "mean_tensor": (jxx, jxy, jyy)}


def oriented_geometry(n, d, w, aspect, control=None):
    """(geometry, similarity): the best-oriented lattice with width within WIDTH_SLACK of w.

    The paper's search takes the closest width first and the orientation
    only among lattices of that exact width, which can be far off (|cos|
    0.6 happens on a 4:3 image); a little slack in w buys the orientation.
    Ties go to the width closest to w.
    """
    best = None
    for k in range(-WIDTH_SLACK_STEPS, WIDTH_SLACK_STEPS + 1):
        width = min(1.0, max(W_MIN, w + k * WIDTH_SLACK / WIDTH_SLACK_STEPS))
        result = core.anisotropic_search(n, width, direction=d, aspect=aspect, method="fast", control=control)
        key = (result.similarity, -abs(result.w_L - w))
        if best is None or key > best[0]:
            best = (key, result)
    return geometry_of(best[1]), best[1].similarity


def anisotropic_geometry(n, d, w, aspect, control=None):
    """Geometry of the anisotropic lattice for (d, w); w = 1 without a direction gives MMD."""
    if d is None:
        return mmd_geometry(n, aspect, control)
    result = core.anisotropic_search(n, w, direction=d, aspect=aspect, method="fast", control=control)
    return geometry_of(result)


class NearestError:
    """MSE of the Voronoi-cell (nearest) reconstruction of fixed pixels, without
    reconstructing: (sum of squares - sum over cells of (cell sum)^2 / count) / size."""

    def __init__(self, pixels):
        self.height, self.width, count = pixels.shape
        self.columns = [np.ascontiguousarray(pixels[..., c], dtype=np.float64).ravel() for c in range(count)]
        self.total = sum(float(np.dot(col, col)) for col in self.columns)
        self.size = self.height * self.width * count

    def __call__(self, geometry, control=None):
        cells = cell_map(geometry, self.width, self.height, control).ravel()
        population = np.bincount(cells, minlength=geometry.n)
        filled = population > 0            # cells without a pixel add no error
        explained = 0.0
        for col in self.columns:
            sums = np.bincount(cells, weights=col, minlength=geometry.n)[filled]
            explained += float(np.dot(sums, sums / population[filled]))
        return max(self.total - explained, 0.0) / self.size


def nearest_error(pixels, geometry, control=None):
    return NearestError(pixels)(geometry, control)


def scoring_pixels(pixels, n):
    """The source box-filtered by 2 or 4 while it keeps >= SCORE_PIXELS_PER_POINT pixels per point."""
    height, width, _ = pixels.shape
    factor = 1
    while (width // (2 * factor)) * (height // (2 * factor)) >= SCORE_PIXELS_PER_POINT * n and factor < 4:
        factor *= 2
    if factor == 1:
        return pixels
    return box_down(pixels, max(1, width // factor), max(1, height // factor))


def fit_parameters(score, n, aspect, sigma, method, control=None):
    """(d, w, geometry, details): the candidate with the smallest measured error.

    Candidates: w = FIT_WIDTHS at the tensor direction, each by the paper's
    search and by oriented_geometry, and tensor mode's own lattice; then
    FIT_ANGLES around the direction for the FIT_KEEP best distinct lattices.  Lattices are scored
    on scoring_pixels (the same X:Y rectangle, fewer pixels) by the nearest
    (Voronoi-average) error, or by the linear reconstruction's error when
    method is linear.  Each generator is scored once.  `score` is the
    image the lattice is chosen on (scoring_pixels of the source).
    """
    height, width, _ = score.shape

    fast_error = NearestError(score)

    def measured(geometry):
        if method == "nearest":
            return fast_error(geometry, control)
        samples = bake(Image(score, (), ""), geometry, control)
        recon = reconstruct(geometry, samples, width, height, method, control)
        return float(np.mean((recon - score) ** 2, dtype=np.float64))

    d0, tensor_w, tensor_details = tensor_parameters(score, sigma)
    base = 0.0 if d0 is None else math.atan2(d0[1], d0[0])
    errors, tried = {}, []

    def evaluate(angle, w, oriented=False):
        d = (math.cos(angle), math.sin(angle))
        if d0 is None or w >= 1.0:
            geometry = mmd_geometry(n, aspect, control)
        elif oriented:
            geometry = oriented_geometry(n, d, w, aspect, control)[0]
        else:
            geometry = anisotropic_geometry(n, d, w, aspect, control)
        if geometry.g not in errors:
            errors[geometry.g] = measured(geometry)
            tried.append({"angle": math.degrees(angle), "w": w, "oriented": oriented,
                          "g": list(geometry.g), "error": errors[geometry.g]})
        return errors[geometry.g], w, angle, geometry

    if d0 is None:
        scored = [evaluate(base, 1.0)]
    else:
        scored = [evaluate(base, w, oriented) for w in FIT_WIDTHS for oriented in (False, True)]
        scored.append(evaluate(base, max(W_MIN, tensor_w), True))        # tensor mode's own lattice
    scored.sort(key=lambda t: t[0])
    best = scored[0]
    if d0 is not None:
        seen = []
        for candidate in scored:
            if candidate[1] >= 1.0 or candidate[3].g in seen:
                continue
            seen.append(candidate[3].g)
            for step in FIT_ANGLES:
                best = min(best, evaluate(base + math.radians(step), candidate[1], True), key=lambda t: t[0])
            if len(seen) == FIT_KEEP:
                break
    error, w, angle, geometry = best
    d = (1.0, 0.0) if d0 is None else (math.cos(angle), math.sin(angle))
    return d, w, geometry, {"fit_error": error, "scored_on": [width, height],
                            "candidates": len(tried), "tried": tried, "tensor": tensor_details}


def choose(pixels, n, aspect, mode="tensor", sigma=st.DEFAULT_SIGMA, rho=st.DEFAULT_RHO,
           a_max=DEFAULT_A_MAX, method="nearest", control=None):
    """The anisotropic lattice for (H, W, C) linear pixels, as a Choice."""
    if mode not in MODES:
        raise ParameterError(f"mode must be one of {', '.join(MODES)}, got {mode!r}")
    if not (math.isfinite(a_max) and a_max >= 1.0):
        raise ParameterError(f"a_max must be a number >= 1, got {a_max!r}")
    score = scoring_pixels(pixels, n)
    if mode == "fit":
        d, w, geometry, details = fit_parameters(score, n, aspect, sigma, method, control)
        return Choice(mode, d, w, geometry, details)
    if mode == "paper":
        d, w, details = paper_parameters(score, sigma, rho, a_max)
        geometry = anisotropic_geometry(n, d, w, aspect, control)
    else:
        d, w, details = tensor_parameters(score, sigma)
        if d is None:
            geometry = anisotropic_geometry(n, d, w, aspect, control)
        else:
            geometry, details["similarity"] = oriented_geometry(n, d, w, aspect, control)
    if d is None:
        details["fallback"] = "flat image: isotropic MMD lattice"
    return Choice(mode, d or (1.0, 0.0), w, geometry, details)
