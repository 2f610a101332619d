"""One bake, as the CLI, the Blender operator and the comparison run it.

check the input -> choose the lattice -> samples (prefilter) -> reconstruction
-> MSE against the source, and the same for the baselines at the same texel
count: the plain texture a user would make (box or Lanczos-3 downscale,
bilinear; vs_plain is the lattice's MSE over it), the regular grid with the
bake's own prefilter and reconstruction (vs_same) and the MMD lattice.
"""
import dataclasses
import time

import numpy as np

from ..errors import Cancelled, ParameterError
from . import baselines, choose as choose_mod, domain, image_io, structure_tensor as st
from .geometry import aspect_of
from .kernels import DEFAULT_METHOD
from .lattice_texture import DEFAULT_PREFILTER, PREFILTERS, LatticeTexture, bake_samples
from .reconstruct import check_method, reconstruct

MIN_N = 4
PROGRESS_STEPS = 1000


@dataclasses.dataclass
class BakeResult:
    texture: LatticeTexture
    choice: object                 # choose.Choice
    reconstruction: np.ndarray     # (H, W, C) at the source size, same method as mse
    mse: dict                      # {"lattice"} and with baselines {"plain", "regular", "mmd"}
    seconds: dict                  # {"choose", "samples", "reconstruct", "baselines", "total"}
    grid: tuple                    # (w, h) of the regular grid baselines
    mmd_g: tuple
    plain_prefilter: str = ""      # "average" (box) or "lanczos": the better plain texture

    @property
    def chosen(self):
        """Which kind of lattice the bake uses: anisotropic, mmd or grid."""
        return self.choice.details.get("chosen", "mmd" if "fallback" in self.choice.details else "anisotropic")

    @property
    def ratios(self):
        """vs_plain, vs_same (and vs_mmd): the lattice's MSE over each baseline's."""
        out = {}
        for key, base in (("vs_plain", "plain"), ("vs_same", "regular"), ("vs_mmd", "mmd")):
            if base in self.mse:
                out[key] = self.mse["lattice"] / self.mse[base] if self.mse[base] > 0 else float("inf")
        return out

    def record(self):
        geometry = self.texture.geometry
        return {
            "n": geometry.n, "g": list(geometry.g), "aspect": list(geometry.aspect),
            "basis": [list(b) for b in geometry.basis], "mode": self.choice.mode, "chosen": self.chosen,
            "method": self.texture.method, "prefilter": self.texture.prefilter, "pad": list(self.texture.pad),
            "d": list(self.choice.direction), "w": self.choice.width,
            "mse": self.mse, **self.ratios, "plain_prefilter": self.plain_prefilter,
            "regular_grid": list(self.grid), "mmd_g": list(self.mmd_g),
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
    """Cancel point; the stage's text and overall fraction go to report() and to the Control
    (what the CLI's progress line draws)."""
    if control is not None:
        if control.cancelled:
            raise Cancelled("cancelled")
        control.what = f"bake: {text}"
        control.report(int(PROGRESS_STEPS * fraction), PROGRESS_STEPS)
    if report is not None:
        report(text, fraction)


def bake_image(image, n, mode=choose_mod.DEFAULT_MODE, method=DEFAULT_METHOD, prefilter=DEFAULT_PREFILTER,
               sigma=st.DEFAULT_SIGMA, rho=st.DEFAULT_RHO, a_max=choose_mod.DEFAULT_A_MAX, baselines_too=True,
               control=None, report=None, tileable=False):
    """Bake an image_io.Image into a lattice texture; see BakeResult.

    tileable: the lattice's torus is the image itself (it repeats without a
    seam); otherwise it has a margin (domain.py).
    """
    n = check_n(n, image)
    check_method(method)
    if prefilter not in PREFILTERS:
        raise ParameterError(f"prefilter must be one of {', '.join(PREFILTERS)}, got {prefilter!r}")
    image_io.check_finite(image)
    pixels = image.pixels
    height, width, _ = pixels.shape
    pad = domain.pad_for(n, width, height, tileable)
    extended, mask = domain.padded(pixels, pad)
    aspect = aspect_of(width + pad[0], height + pad[1])
    seconds = {}
    start = time.perf_counter()

    def stage(low, high):
        """report(text, fraction) mapped into [low, high] of the whole bake."""
        return lambda text, fraction: _step(control, report, text, low + (high - low) * fraction)

    _step(control, report, f"choosing the lattice ({mode})", 0.0)
    choice = choose_mod.choose(extended, n, aspect, mode, sigma, rho, a_max, method, prefilter, control,
                               stage(0.0, 0.4), mask)
    seconds["choose"] = time.perf_counter() - start
    _step(control, report, "samples", 0.4)
    t = time.perf_counter()
    fitting = stage(0.4, 0.6)
    samples = bake_samples(extended, choice.geometry, method, prefilter, control,
                           lambda i, f: fitting(f"fitting samples (step {i})", f), mask)
    seconds["samples"] = time.perf_counter() - t
    texture = LatticeTexture(choice.geometry, samples, image.channels, mode, tuple(choice.direction),
                             choice.width, image.source, (width, height), image.transfer, method, prefilter, pad)
    _step(control, report, f"reconstructing ({method})", 0.6)
    t = time.perf_counter()
    recon = reconstruct(choice.geometry, samples, width, height, method, control, pad)
    seconds["reconstruct"] = time.perf_counter() - t
    mse = {"lattice": _mse(recon, pixels)}
    grid, mmd_g, plain_prefilter = (0, 0), (0, 0), ""
    if baselines_too:
        _step(control, report, "baselines: plain texture", 0.65)
        t = time.perf_counter()
        mse["plain"], plain_prefilter, grid = baselines.plain_texture(pixels, n)
        _step(control, report, "baselines: regular grid", 0.75)
        mse["regular"] = _mse(baselines.regular_grid(pixels, n, method, prefilter)[0], pixels)
        _step(control, report, "baselines: MMD lattice", 0.85)
        mmd = baselines.mmd_geometry(n, aspect, control)
        mmd_samples = bake_samples(extended, mmd, method, prefilter, control, mask=mask)
        mse["mmd"] = _mse(reconstruct(mmd, mmd_samples, width, height, method, control, pad), pixels)
        mmd_g = mmd.g
        seconds["baselines"] = time.perf_counter() - t
    seconds["total"] = time.perf_counter() - start
    _step(control, report, "done", 1.0)
    return BakeResult(texture, choice, recon, mse, seconds, grid, mmd_g, plain_prefilter)


def _mse(a, b):
    return float(np.mean((a.astype(np.float64) - b) ** 2))
