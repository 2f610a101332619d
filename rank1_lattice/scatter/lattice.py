"""Which points to scatter: the n points of an MMD or custom lattice, or the
first count points of a lattice sequence, and the aspect they are searched for.

The aspect of a UV placement is the shape of its domain on the surface: the
UV-area-weighted RMS lengths of ∂P/∂u and ∂P/∂v (over every triangle)
times the domain's UV width and height, as a ratio of small integers, so that the lattice is
searched in the norm of the surface and not of the UV square, a lattice
sequence as well (aspect_sequence_generator).  The Area placement's square
has no shape on the surface: 1:1.
"""
import dataclasses
import math
from fractions import Fraction

import numpy as np

from .. import core
from ..errors import ParameterError

MAX_ASPECT_DENOMINATOR = 64
ASPECT_CHUNK = 1 << 18       # triangles at a time: bounded temporaries on large meshes
KINDS = ("LATTICE", "SEQUENCE")
SEQUENCE_BEAM = 256          # generators kept per digit by aspect_sequence_generator
SEQUENCE_SCORE_FROM = 16     # levels with fewer points do not count in its score
MAX_BEAM_BASE = 16           # larger bases: b² choices per digit is too many; the square search


@dataclasses.dataclass(frozen=True)
class ScatterLattice:
    kind: str                  # LATTICE or SEQUENCE
    count: int                 # lattice points n, or sequence points
    g: tuple
    base: int = 0              # SEQUENCE only
    aspect: tuple = (1, 1)
    searched: bool = False     # g came from the exact MMD (or sequence) search

    def points(self, g=None):
        g = self.g if g is None else g
        if self.kind == "LATTICE":
            return core.points(self.count, g)
        return core.sequence_points(self.count, self.base, g)

    @property
    def area_g(self):
        """The generator of the same lattice whose first coordinate generates Z/n (a
        sequence: Z/base^m for every m), which the Area placement's table needs."""
        if self.kind == "LATTICE":
            return first_coordinate_generator(self.count, self.g, reduce=True)
        return first_coordinate_generator(self.base, self.g, reduce=False)

    def area_points(self):
        return self.points(self.area_g)

    def as_dict(self):
        return {"kind": self.kind, "count": self.count, "g": list(self.g), "base": self.base,
                "aspect": list(self.aspect), "searched": self.searched}


def first_coordinate_generator(modulus, g, reduce=True):
    """(g1 + t·g2 (mod modulus when `reduce`), g2) for the smallest t >= 0 that makes the first entry coprime
    to the modulus.  The shear (x, y) -> (x + t·y, y) maps the torus onto itself and the
    lattice L(n, g) onto L(n, g'), point i onto point i, so the order is kept; t exists
    because gcd(g1, g2, modulus) = 1, and it is small: each prime factor p of the modulus
    rules out at most one t mod p."""
    g1, g2 = int(g[0]), int(g[1])
    t = 0
    while math.gcd((g1 + t * g2) % modulus, modulus) != 1:
        t += 1
    first = g1 + t * g2
    return (first % modulus if reduce else first), g2


def uv_aspect(surface, lo, hi):
    """X:Y of the UV domain [lo, hi] measured on the surface (see the module text)."""
    su, sv, weight = _uv_stretch(surface)
    if not weight > 0:
        return 1, 1
    width = math.sqrt(su / weight) * float(hi[0] - lo[0])
    height = math.sqrt(sv / weight) * float(hi[1] - lo[1])
    if not (width > 0 and height > 0 and math.isfinite(width / height)):
        return 1, 1
    ratio = Fraction(width / height).limit_denominator(MAX_ASPECT_DENOMINATOR)
    if ratio == 0:
        ratio = Fraction(1, MAX_ASPECT_DENOMINATOR)
    return ratio.numerator, ratio.denominator


def _uv_stretch(surface):
    """(Σ |det|·|∂P/∂u|², Σ |det|·|∂P/∂v|², Σ |det|) over every triangle whose UV edge
    determinant det can be inverted: the UV-area-weighted mean squares, unnormalised.
    Every triangle counts, so the aspect does not depend on their order (a strided
    sample did: Blender's own primitives come with another face order on each run).
    With P's edges f1, f2 and the UV edges (du1, dv1), (du2, dv2):
    det·∂P/∂u = f1·dv2 − f2·dv1 and det·∂P/∂v = f2·du1 − f1·du2.  Surface.uv_jacobians
    gives the same sums; this closed form takes half its time (0.04–0.055 s against
    0.08–0.12 s on 199,200 triangles, same process), on the UV placement's path."""
    su = sv = weight = 0.0
    for start in range(0, surface.count, ASPECT_CHUNK):
        w, p = surface.uv[start:start + ASPECT_CHUNK], surface.corners[start:start + ASPECT_CHUNK]
        e, f = w[:, 1:] - w[:, :1], p[:, 1:] - p[:, :1]          # (du1, dv1), (du2, dv2); f1, f2
        det = np.abs(e[:, 0, 0] * e[:, 1, 1] - e[:, 1, 0] * e[:, 0, 1])
        usable = det > 1e-30
        inverse = np.divide(1.0, det, out=np.zeros_like(det), where=usable)
        pu = f[:, 0] * e[:, 1, 1:] - f[:, 1] * e[:, 0, 1:]
        pv = f[:, 1] * e[:, 0, :1] - f[:, 0] * e[:, 1, :1]
        su += float(np.einsum("ij,ij,i->", pu, pu, inverse))
        sv += float(np.einsum("ij,ij,i->", pv, pv, inverse))
        weight += float(det[usable].sum())
    return su, sv, weight


def _m_for(count, base):
    m, power = 0, 1
    while power < count:
        power, m = power * base, m + 1
    return max(m, 1)


def choose_lattice(kind, count, g=None, base=2, aspect=(1, 1), control=None):
    """The ScatterLattice for a kind and count; g=None searches it.

    LATTICE: the exact MMD lattice of `count` points in the aspect's norm.
    SEQUENCE: up to base^m >= count, the core's restricted sequence search in
    `base` for the square, or aspect_sequence_generator for another aspect.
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
        m = _m_for(count, base)
        if tuple(aspect) != (1, 1) and base <= MAX_BEAM_BASE:
            return ScatterLattice(kind, count, aspect_sequence_generator(int(base), m, aspect, control),
                                  int(base), aspect, True)
        result = core.sequence_search(int(base), m, control=control)
        return ScatterLattice(kind, count, tuple(result.g), int(base), (1, 1), True)
    return ScatterLattice(kind, count, core.check_generator(base, g), int(base), aspect, False)


def aspect_sequence_generator(base, m_max, aspect, control=None):
    """A lattice-sequence generator for an X:Y domain: beam search over the base-b digits.

    The first b^m points of the sequence are the lattice (b^m, g mod b^m), so g is
    built digit by digit: every generator mod b^(m-1) that is kept is extended by the
    b² choices of its next digits, and the SEQUENCE_BEAM best are kept, by the worst
    d_min / hexagonal bound (in the aspect's norm) over the levels of at least
    SEQUENCE_SCORE_FROM points, then by this level's.
    """
    b = int(base)
    digits = np.stack(np.meshgrid(np.arange(b), np.arange(b)), -1).reshape(-1, 2).astype(np.int64)
    keep = np.gcd(np.gcd(digits[:, 0], digits[:, 1]), b) == 1
    g, worst = digits[keep], np.full(int(keep.sum()), np.inf)
    power = 1
    for m in range(1, m_max + 1):
        if m > 1:
            g = (g[:, None, :] + digits[None, :, :] * power).reshape(-1, 2)
            worst = np.repeat(worst, len(digits))
        power *= b
        square, _ = core.min_dist_many(power, g, aspect=aspect, control=control)
        ratio = np.sqrt(square.astype(np.float64) / core.hexagonal_bound_sq(power, aspect))
        if power >= SEQUENCE_SCORE_FROM:
            worst = np.minimum(worst, ratio)
        best = np.lexsort((-np.arange(len(g)), -ratio, -worst))[:SEQUENCE_BEAM]
        g, worst = g[best], worst[best]
    return int(g[0, 0]), int(g[0, 1])
