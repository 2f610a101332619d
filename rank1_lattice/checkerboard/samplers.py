"""Sample positions inside each pixel, for N samples per pixel.

A pattern hands out offsets in [0, 1)² for a run of pixels (flattened
row-major, bottom row first): an array (2, P, N) of x and y, or (2, 1, N)
when every pixel uses the same points (x and y apart keep numpy's passes
contiguous).  The box filter is the plain mean over them.

- jittered: one uniform point in each cell of an a x b grid, a·b = N.
- random: N uniform points.
- mmd: the same maximized-minimum-distance rank-1 lattice in every pixel.
- mmd-shift: that lattice with a random toroidal shift per pixel.
- anisotropic: per pixel, the anisotropic lattice of width `width` (the
  paper fixes 0) for the direction of the surface normal projected onto
  the image plane (paper Section 5.1),
  where the centre ray's hit is farther than `threshold`; the MMD lattice
  elsewhere.  Directions are quantized to `direction_bins` angles over 180
  degrees; each lattice is searched once per process and cached.

Lattices are centred by default: every rank-1 lattice contains the origin,
so its points sit on average (d1, d2)/(2n) below and left of the pixel
centre (d_i = gcd(g_i, n)), half a pixel for a line lattice.  Shifting
all points by that amount (modulo 1) puts their centroid on the pixel
centre without changing the lattice; centre=False keeps the paper's
uncentred points.
"""
import functools
import math

import numpy as np

from .. import core
from ..errors import ParameterError

SAMPLERS = ("jittered", "mmd", "anisotropic", "random", "mmd-shift")
DEFAULT_DIRECTION_BINS = 90
MAX_SPP = 1 << 20


def check_spp(spp, parameter="spp"):
    if isinstance(spp, bool) or not isinstance(spp, (int, np.integer)) or not 1 <= spp <= MAX_SPP:
        raise ParameterError(f"{parameter} must be an integer in 1..{MAX_SPP} samples per pixel, got {spp!r}")
    return int(spp)


def check_threshold(threshold, parameter="threshold"):
    try:
        value = float(threshold)
    except (TypeError, ValueError):
        raise ParameterError(f"{parameter} must be a distance >= 0, got {threshold!r}") from None
    if not value >= 0:                      # also refuses NaN; inf means "never anisotropic"
        raise ParameterError(f"{parameter} must be a distance >= 0 (scene units), got {threshold!r}")
    return value


def grid_shape(n):
    """a x b with a·b = n and a <= b as close as possible (a = b for squares)."""
    a = math.isqrt(n)
    while n % a:
        a -= 1
    return a, n // a


class Jittered:
    """Jittered a x b grid; part 0 or 1 keeps every other cell (the two halves of
    one grid, for estimating a reference's own error)."""
    def __init__(self, n, seed=0, part=None):
        self.seed, self.part = seed, part
        a, b = grid_shape(n)
        j, i = np.divmod(np.arange(n), a)
        cells = np.stack([i, j], axis=-1).astype(np.float32)
        self.cells = cells if part is None else cells[part::2]
        self.count = len(self.cells)
        self.corner = (self.cells / np.array([a, b], dtype=np.float32)).T[:, None, :].copy()
        self.cell_size = (1.0 / np.array([a, b], dtype=np.float32))[:, None, None]

    def offsets(self, first, last):
        rng = np.random.default_rng((self.seed, first, 1 if self.part is None else 4 + self.part))
        offsets = rng.random((2, last - first, self.count), dtype=np.float32)
        offsets *= self.cell_size
        offsets += self.corner
        return offsets


class Uniform:
    def __init__(self, n, seed=0):
        self.count, self.seed = n, seed

    def offsets(self, first, last):
        return np.random.default_rng((self.seed, first, 2)).random((2, last - first, self.count), dtype=np.float32)


class SameLattice:
    def __init__(self, points):
        self.points = points.T[:, None, :].astype(np.float32)
        self.count = len(points)

    def offsets(self, first, last):
        return self.points


class ShiftedLattice:
    def __init__(self, points, seed=0):
        self.points, self.seed = points.T[:, None, :].astype(np.float32), seed
        self.count = len(points)

    def offsets(self, first, last):
        shift = np.random.default_rng((self.seed, first, 3)).random((2, last - first, 1), dtype=np.float32)
        shifted = self.points + shift
        return shifted - np.floor(shifted)


class LatticeTable:
    """Per-pixel choice among a few lattices: table (K, N, 2), index per pixel."""
    def __init__(self, table, index, generators=()):
        self.table, self.index = np.moveaxis(table, 2, 0).astype(np.float32), index
        self.generators = list(generators)    # what each anisotropic row is, for reports
        self.count = table.shape[1]
        self.used = table.shape[0] - 1       # anisotropic lattices in use
        self.anisotropic_fraction = float(np.count_nonzero(index)) / max(1, index.size)

    def offsets(self, first, last):
        return self.table[:, self.index[first:last]]


def lattice_points(n, g, centre=True):
    points = core.points(n, g)
    if centre:
        points += [math.gcd(g[0], n) / (2.0 * n), math.gcd(g[1], n) / (2.0 * n)]
        points -= np.floor(points)
    return points


@functools.lru_cache(maxsize=None)
def mmd_lattice(n):
    return core.search(n, method="exact")


@functools.lru_cache(maxsize=None)
def anisotropic_lattice(n, angle_degrees, width=0.0):
    return core.anisotropic_search(n, width, angle=angle_degrees)


def anisotropic_choice(distance, direction, threshold, bins=DEFAULT_DIRECTION_BINS):
    """Direction bin per pixel (0..bins-1), or -1 where the MMD lattice is used."""
    angle = np.degrees(np.arctan2(direction[..., 1], direction[..., 0])) % 180.0
    bin_index = np.rint(angle / (180.0 / bins)).astype(np.int64) % bins
    usable = np.isfinite(distance) & (distance > threshold) & np.any(direction != 0, axis=-1)
    return np.where(usable, bin_index, -1)


def make(name, n, seed=0, pixel_centres=None, threshold=None, bins=DEFAULT_DIRECTION_BINS, centre=True,
         width=0.0):
    """The pattern of sampler `name` for n samples per pixel.

    pixel_centres: (distance, direction) at the pixel centres, for anisotropic.
    centre: centre the lattices in the pixel (see above).
    width: the anisotropic search's spectrum width w in [0, 1] (paper: 0).
    """
    n = check_spp(n)
    if name == "jittered":
        return Jittered(n, seed)
    if name == "random":
        return Uniform(n, seed)
    if name in ("mmd", "mmd-shift", "anisotropic"):
        mmd = lattice_points(n, mmd_lattice(n).g, centre)
        if name == "mmd":
            return SameLattice(mmd)
        if name == "mmd-shift":
            return ShiftedLattice(mmd, seed)
        distance, direction = pixel_centres
        choice = anisotropic_choice(distance, direction, check_threshold(threshold), bins).ravel()
        used = np.unique(choice[choice >= 0])
        lattices = [(float(b) * 180.0 / bins, anisotropic_lattice(n, float(b) * 180.0 / bins, width)) for b in used]
        table = [mmd] + [lattice_points(n, lattice.g, centre) for _, lattice in lattices]
        slot = np.zeros(bins + 1, dtype=np.int64)       # bin -> row of the table; -1 -> row 0
        slot[used] = np.arange(1, len(used) + 1)
        generators = [{"angle": angle, "g": list(lattice.g), "min_dist_sq": lattice.min_dist_sq,
                       "pixels": int(np.count_nonzero(choice == b))} for (angle, lattice), b in zip(lattices, used)]
        return LatticeTable(np.stack(table), np.where(choice >= 0, slot[choice], 0), generators)
    raise ParameterError(f"sampler must be one of {', '.join(SAMPLERS)}, got {name!r}")
