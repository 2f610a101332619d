"""One bake, as the CLI, the Blender operator and the comparison run it.

check the input -> choose the lattice -> Voronoi averages -> reconstruction
-> MSE against the source for the regular grid, the MMD lattice and the
anisotropic lattice, all at the same pixel count n and with the same
reconstruction method.
"""
import dataclasses
import time

import numpy as np

from ..errors import Cancelled, ParameterError
from . import baselines, choose as choose_mod, image_io, structure_tensor as st
from .geometry import aspect_of
from .lattice_texture import LatticeTexture, bake
from .reconstruct import METHODS, reconstruct

MIN_N = 4


@dataclasses.dataclass
class BakeResult:
    texture: LatticeTexture
    choice: object                 # choose.Choice
    reconstruction: np.ndarray     # (H, W, C) at the source size, same method as mse
    mse: dict                      # {"regular", "mmd", "anisotropic"}
    seconds: dict                  # {"choose", "bake", "reconstruct", "baselines", "total"}
    grid: tuple                    # (w, h) of the regular grid baseline
    mmd_g: tuple

    def record(self):
        geometry = self.texture.geometry
        return {
            "n": geometry.n, "g": list(geometry.g), "aspect": list(geometry.aspect),
            "basis": [list(b) for b in geometry.basis], "mode": self.choice.mode,
            "d": list(self.choice.direction), "w": self.choice.width,
            "mse": self.mse, "regular_grid": list(self.grid), "mmd_g": list(self.mmd_g),
            "seconds": self.seconds["total"], "timings": self.seconds,
        }


def check_n(n, image):
    pixels = image.width * image.height
    if pixels < MIN_N:
        raise ParameterError(f"IMAGE: {image.source} has {image.width}x{image.height} = {pixels} pixels; "
                             f"a lattice texture needs at least {MIN_N}")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not MIN_N <= n <= pixels:
        raise ParameterError(f"n must be an integer in {MIN_N}..{pixels} (the source's pixel count), got {n!r}")
    return int(n)


def _step(control, report, text, fraction):
    if control is not None and control.cancelled:
        raise Cancelled("cancelled")
    if report is not None:
        report(text, fraction)


def bake_image(image, n, mode="tensor", method="nearest", sigma=st.DEFAULT_SIGMA, rho=st.DEFAULT_RHO,
               a_max=choose_mod.DEFAULT_A_MAX, baselines_too=True, control=None, report=None):
    """Bake an image_io.Image into a lattice texture; see BakeResult."""
    n = check_n(n, image)
    if method not in METHODS:
        raise ParameterError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    image_io.check_finite(image)
    pixels = image.pixels
    height, width, _ = pixels.shape
    aspect = aspect_of(width, height)
    seconds = {}
    start = time.perf_counter()
    _step(control, report, f"choosing the lattice ({mode})", 0.0)
    choice = choose_mod.choose(pixels, n, aspect, mode, sigma, rho, a_max, method, control)
    seconds["choose"] = time.perf_counter() - start
    _step(control, report, "averaging Voronoi cells", 0.4)
    t = time.perf_counter()
    samples = bake(image, choice.geometry, control)
    seconds["bake"] = time.perf_counter() - t
    texture = LatticeTexture(choice.geometry, samples, image.channels, mode, tuple(choice.direction),
                             choice.width, image.source, (width, height), image.transfer)
    _step(control, report, f"reconstructing ({method})", 0.5)
    t = time.perf_counter()
    recon = reconstruct(choice.geometry, samples, width, height, method, control)
    seconds["reconstruct"] = time.perf_counter() - t
    mse = {"anisotropic": _mse(recon, pixels)}
    grid, mmd_g = (0, 0), (0, 0)
    if baselines_too:
        _step(control, report, "regular grid baseline", 0.6)
        t = time.perf_counter()
        regular, grid = baselines.regular_grid(pixels, n, method)
        mse["regular"] = _mse(regular, pixels)
        _step(control, report, "MMD lattice baseline", 0.75)
        mmd = baselines.mmd_geometry(n, aspect, control)
        mmd_samples = bake(image, mmd, control)
        mse["mmd"] = _mse(reconstruct(mmd, mmd_samples, width, height, method, control), pixels)
        mmd_g = mmd.g
        seconds["baselines"] = time.perf_counter() - t
    seconds["total"] = time.perf_counter() - start
    _step(control, report, "done", 1.0)
    return BakeResult(texture, choice, recon, mse, seconds, grid, mmd_g)


def _mse(a, b):
    return float(np.mean((a.astype(np.float64) - b) ** 2))
