"""Lattice textures: n samples on a rank-1 lattice, made for one reconstruction kernel.

Samples come from a prefilter: "average" (each the mean of its Voronoi
cell) or "fit" (least squares for the kernel, fit.py; for nearest the two
are the same).

File layout (OpenEXR, float32, zip-compressed, the source's channels):
the n samples row-major in an image of R rows and n/R columns, R the largest
divisor of n not above sqrt(n) (no padding; a prime n gives one row).  The
sample of point i, at (x, y) = (i g1 mod n, i g2 mod n) in the n-scaled
lattice, is at position L = x + floor(y / (n / a)), a = gcd(g1, n): column
L mod (n/R), row L div (n/R) counted from the top.  L is a bijection onto
0..n-1 (x is a multiple of a, and the a points sharing an x have one each of
the a values of floor(y a / n)), and a shader finds it from the point's
coordinates without forming i, whose products would leave float32's exact
integers (shader_lookup.py).  Version 1 files stored sample i at L = i; they
still load.  The lattice is in string attributes (exact decimal integers:
OpenEXR's own integer attributes are 32-bit):
  rank1:n, rank1:g "g1,g2", rank1:aspect "X,Y", rank1:basis "p1,q1,p2,q2",
  rank1:mode, rank1:d "dx,dy" and rank1:w (float repr, round-trip exact),
  rank1:source, rank1:source_size "W,H", rank1:transfer, rank1:layout,
  rank1:method (the kernel the samples are for), rank1:prefilter and
  rank1:pad "px,py" (domain.py; files without them are nearest, average,
  0,0).
Geometry and coordinates: see geometry.py (x right, y up, unit torus).
"""
import dataclasses
import math

import numpy as np

from ..errors import ParameterError
from . import image_io
from .fit import fitted_samples
from .geometry import LatticeGeometry, cell_map, lattice_point_pixels
from .kernels import DEFAULT_METHOD, METHODS

PREFILTERS = ("average", "fit")
DEFAULT_PREFILTER = "fit"
LAYOUT = ("row-major, the sample of the n-scaled point (x, y) at L = x + floor(y / (n / gcd(g1, n))), "
          "(L mod width, L div width), row 0 at the top")
FORMAT_VERSION = "2"


@dataclasses.dataclass
class LatticeTexture:
    geometry: LatticeGeometry
    samples: np.ndarray            # (n, C) float32
    channels: tuple
    mode: str = ""
    direction: tuple = (1.0, 0.0)
    width_param: float = 1.0       # the w the lattice was searched for
    source: str = ""
    source_size: tuple = (0, 0)
    transfer: str = "linear"
    method: str = "nearest"        # the reconstruction kernel the samples are made for
    prefilter: str = "average"
    pad: tuple = (0, 0)            # domain.py: texels beyond the source's right and top edges, in pixels


def bake(image, geometry, control=None):
    """Cell averages of `image` (an image_io.Image) over the lattice's Voronoi cells.

    A cell that holds no pixel centre (n close to the pixel count) takes the
    source bilinearly interpolated, on the torus, at its lattice point.
    """
    pixels = image.pixels
    height, width, count = pixels.shape
    cells = cell_map(geometry, width, height, control).ravel()
    n = geometry.n
    population = np.bincount(cells, minlength=n)
    flat = pixels.reshape(-1, count)
    sums = np.stack([np.bincount(cells, weights=flat[:, c], minlength=n) for c in range(count)], axis=1)
    samples = np.empty((n, count), dtype=np.float32)
    filled = population > 0
    samples[filled] = (sums[filled] / population[filled, None]).astype(np.float32)
    if not filled.all():
        col, row = lattice_point_pixels(geometry, width, height)
        empty = ~filled
        samples[empty] = bilinear_torus(pixels, col[empty], row[empty])
    return samples


def bake_samples(pixels, geometry, method=DEFAULT_METHOD, prefilter=DEFAULT_PREFILTER, control=None,
                 report=None, mask=None):
    """(n, C) samples of (H, W, C) pixels for `method`: cell averages, least-squares fitted if asked.

    report(iteration, fraction) follows the conjugate gradients of the fit.
    """
    if prefilter not in PREFILTERS:
        raise ParameterError(f"prefilter must be one of {', '.join(PREFILTERS)}, got {prefilter!r}")
    averages = bake(image_io.Image(pixels, (), ""), geometry, control)
    if prefilter == "average" or method == "nearest":     # least squares for nearest is the average
        return averages
    return fitted_samples(geometry, pixels, method, averages, control, report, mask)


def bilinear_torus(pixels, col, row):
    """Sample (H, W, C) pixels at float (col, row) positions, wrapping at the borders."""
    height, width, _ = pixels.shape
    c0, r0 = np.floor(col), np.floor(row)
    fc, fr = (col - c0)[:, None], (row - r0)[:, None]
    c0, r0 = c0.astype(np.int64) % width, r0.astype(np.int64) % height
    c1, r1 = (c0 + 1) % width, (r0 + 1) % height
    top = pixels[r0, c0] * (1 - fc) + pixels[r0, c1] * fc
    bottom = pixels[r1, c0] * (1 - fc) + pixels[r1, c1] * fc
    return (top * (1 - fr) + bottom * fr).astype(np.float32)


def sample_layout(n):
    """(rows, width) of the file image holding n samples."""
    rows = max(d for d in range(1, math.isqrt(n) + 1) if n % d == 0)
    return rows, n // rows


def file_positions(geometry):
    """(n,) int64: where each sample (index order) sits in the file, L = x + floor(y / (n / a))."""
    points = geometry.points_int()
    return points[:, 0] + points[:, 1] // (geometry.n // math.gcd(geometry.g[0], geometry.n))


def _pair_text(values):
    return ",".join(str(v) for v in values)


def metadata(texture):
    geometry = texture.geometry
    (p1, q1), (p2, q2) = geometry.basis
    return {
        "rank1:version": FORMAT_VERSION,
        "rank1:n": str(geometry.n),
        "rank1:g": _pair_text(geometry.g),
        "rank1:aspect": _pair_text(geometry.aspect),
        "rank1:basis": _pair_text((p1, q1, p2, q2)),
        "rank1:mode": texture.mode,
        "rank1:d": _pair_text(repr(float(v)) for v in texture.direction),
        "rank1:w": repr(float(texture.width_param)),
        "rank1:source": texture.source,
        "rank1:source_size": _pair_text(texture.source_size),
        "rank1:transfer": texture.transfer,
        "rank1:layout": LAYOUT,
        "rank1:method": texture.method,
        "rank1:prefilter": texture.prefilter,
        "rank1:pad": _pair_text(texture.pad),
    }


def save(texture, path, overwrite=False, parameter="--out"):
    """Write the lattice texture to an OpenEXR file (never replacing one unless overwrite)."""
    n = texture.geometry.n
    rows, width = sample_layout(n)
    ordered = np.empty_like(texture.samples)
    ordered[file_positions(texture.geometry)] = texture.samples
    pixels = ordered.reshape(rows, width, -1)
    return image_io.write_exr(path, pixels, texture.channels, metadata(texture), overwrite, parameter)


def _ints(text, count, key):
    try:
        values = tuple(int(v) for v in text.split(","))
    except ValueError:
        values = ()
    if len(values) != count:
        raise ParameterError(f"lattice texture attribute {key} must hold {count} integers, got {text!r}")
    return values


def load(path, parameter="FILE"):
    """Read a lattice texture written by save(); the samples come back bit-exactly."""
    pixels, channels, meta = image_io.read_exr(path, parameter=parameter)
    missing = [k for k in ("rank1:n", "rank1:g", "rank1:aspect", "rank1:basis") if k not in meta]
    if missing:
        raise ParameterError(f"{parameter}: {path} is not a lattice texture (missing {', '.join(missing)})")
    (n,) = _ints(meta["rank1:n"], 1, "rank1:n")
    g = _ints(meta["rank1:g"], 2, "rank1:g")
    aspect = _ints(meta["rank1:aspect"], 2, "rank1:aspect")
    p1, q1, p2, q2 = _ints(meta["rank1:basis"], 4, "rank1:basis")
    if pixels.shape[0] * pixels.shape[1] != n or pixels.shape[:2] != sample_layout(n):
        raise ParameterError(f"{parameter}: {path} holds {pixels.shape[1]}x{pixels.shape[0]} samples, "
                             f"not the layout of n={n}")
    geometry = LatticeGeometry(n, g, ((p1, q1), (p2, q2)), aspect)
    version = meta.get("rank1:version", "1")
    if version not in ("1", FORMAT_VERSION):
        raise ParameterError(f"{parameter}: {path} is a lattice texture of format {version}; "
                             f"this version reads 1 and {FORMAT_VERSION}")
    samples = pixels.reshape(n, -1)
    if version != "1":
        samples = samples[file_positions(geometry)]
    method, prefilter = meta.get("rank1:method", "nearest"), meta.get("rank1:prefilter", "average")
    if method not in METHODS or prefilter not in PREFILTERS:
        raise ParameterError(f"{parameter}: {path} names an unknown reconstruction {method!r} "
                             f"or prefilter {prefilter!r}")
    direction = tuple(float(v) for v in meta.get("rank1:d", "1.0,0.0").split(","))
    size = _ints(meta.get("rank1:source_size", "0,0"), 2, "rank1:source_size")
    pad = _ints(meta.get("rank1:pad", "0,0"), 2, "rank1:pad")
    return LatticeTexture(geometry, np.ascontiguousarray(samples), channels, meta.get("rank1:mode", ""),
                          direction, float(meta.get("rank1:w", "1.0")), meta.get("rank1:source", ""),
                          size, meta.get("rank1:transfer", "linear"), method, prefilter, pad)
