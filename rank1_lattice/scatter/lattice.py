"""Which points to scatter: the n points of an MMD or custom lattice, or the
first count points of a lattice sequence, and the aspect they are searched for.

The aspect of a UV placement is the shape of its domain on the surface: the
UV-area-weighted RMS lengths of ∂P/∂u and ∂P/∂v times the domain's UV
width and height (from at most 65,536 evenly strided triangles), as a ratio
of small integers, so that the lattice is
searched in the norm of the surface and not of the UV square.  The Area
placement's square has no shape on the surface: 1:1.
"""
import dataclasses
import math
from fractions import Fraction

import numpy as np

from .. import core
from ..errors import ParameterError

MAX_ASPECT_DENOMINATOR = 64
ASPECT_SAMPLE = 1 << 16
KINDS = ("LATTICE", "SEQUENCE")


@dataclasses.dataclass(frozen=True)
class ScatterLattice:
    kind: str                  # LATTICE or SEQUENCE
    count: int                 # lattice points n, or sequence points
    g: tuple
    base: int = 0              # SEQUENCE only
    aspect: tuple = (1, 1)
    searched: bool = False     # g came from the exact MMD (or sequence) search

    def points(self):
        if self.kind == "LATTICE":
            return core.points(self.count, self.g)
        return core.sequence_points(self.count, self.base, self.g)

    def as_dict(self):
        return {"kind": self.kind, "count": self.count, "g": list(self.g), "base": self.base,
                "aspect": list(self.aspect), "searched": self.searched}


def uv_aspect(surface, lo, hi):
    """X:Y of the UV domain [lo, hi] measured on the surface (see the module text)."""
    # An evenly strided sample of at most ASPECT_SAMPLE triangles estimates it as well (and fast).
    step = max(1, -(-surface.count // ASPECT_SAMPLE))
    w, p = surface.uv[::step], surface.corners[::step]
    e = np.stack([w[:, 1] - w[:, 0], w[:, 2] - w[:, 0]], axis=2)          # (T, 2, 2) UV edges as columns
    f = np.stack([p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]], axis=2)          # (T, 3, 2)
    det = e[:, 0, 0] * e[:, 1, 1] - e[:, 0, 1] * e[:, 1, 0]
    ok = (det != 0) & (np.abs(det) > 1e-30)
    if not ok.any():
        return 1, 1
    e, f, det = e[ok], f[ok], det[ok]
    inverse = np.stack([np.stack([e[:, 1, 1], -e[:, 0, 1]], 1), np.stack([-e[:, 1, 0], e[:, 0, 0]], 1)], 1) / det[:, None, None]
    jacobian = f @ inverse                                                 # (T, 3, 2): ∂P/∂u, ∂P/∂v
    weight = np.abs(det)
    su = math.sqrt(float(np.sum(weight * np.sum(jacobian[:, :, 0] ** 2, axis=1)) / weight.sum()))
    sv = math.sqrt(float(np.sum(weight * np.sum(jacobian[:, :, 1] ** 2, axis=1)) / weight.sum()))
    width, height = su * float(hi[0] - lo[0]), sv * float(hi[1] - lo[1])
    if not (width > 0 and height > 0 and math.isfinite(width / height)):
        return 1, 1
    ratio = Fraction(width / height).limit_denominator(MAX_ASPECT_DENOMINATOR)
    if ratio == 0:
        ratio = Fraction(1, MAX_ASPECT_DENOMINATOR)
    return ratio.numerator, ratio.denominator


def _m_for(count, base):
    m, power = 0, 1
    while power < count:
        power, m = power * base, m + 1
    return max(m, 1)


def choose_lattice(kind, count, g=None, base=2, aspect=(1, 1), control=None):
    """The ScatterLattice for a kind and count; g=None searches it.

    LATTICE: the exact MMD lattice of `count` points in the aspect's norm.
    SEQUENCE: the generator of the restricted sequence search in `base` up to
    base^m >= count (a sequence search is for the square: aspect 1:1).
    """
    if kind not in KINDS:
        raise ParameterError(f"kind must be one of {', '.join(KINDS)}, got {kind!r}")
    count = core.check_n(count, "count")
    aspect = core.check_aspect(aspect)
    if kind == "LATTICE":
        if g is None:
            return ScatterLattice(kind, count, core.search(count, "exact", aspect=aspect, control=control).g,
                                  0, aspect, True)
        return ScatterLattice(kind, count, core.check_generator(count, g), 0, aspect, False)
    if not isinstance(base, (int, np.integer)) or not 2 <= base <= 1 << 31:
        raise ParameterError(f"base must be an integer in 2..{1 << 31}, got {base!r}")
    if g is None:
        result = core.sequence_search(int(base), _m_for(count, base), control=control)
        return ScatterLattice(kind, count, tuple(result.g), int(base), (1, 1), True)
    return ScatterLattice(kind, count, core.check_generator(base, g), int(base), (1, 1), False)
