"""Rank-1 scatter: lattice or lattice-sequence points on a mesh surface
(numpy only, no bpy).

    from rank1_lattice import scatter
    surface = scatter.surface_from_arrays(vertices, triangles, uv=corner_uvs)
    lattice, points = scatter.scatter(surface, 4096, placement="UV")

`scatter()` picks the lattice (the exact MMD search for the count in the
placement's aspect, a custom g, or a lattice sequence) and places it;
surface.py, lattice.py and placement.py say how.
"""
import dataclasses

import numpy as np

from .. import core
from ..control import Control
from ..errors import ParameterError
from ..limits import MAX_N
from . import disks
from .lattice import KINDS, ScatterLattice, choose_lattice, uv_aspect
from .placement import (DOMAINS, LOST_SURPLUS, MAX_REPEAT, NORMALS, Scatter, check_budget, scatter_area,
                        scatter_area_even, scatter_area_tiled, scatter_uv, subset, uv_domain)
from .surface import Surface, surface_from_arrays

PLACEMENTS = ("UV", "AREA")
SPREADS = ("EVEN", "DIRECT")
MAX_COUNT = MAX_N
EXACT_TRIES = 6             # scaled lattices tried for an exact UV count
# The even Area spread's disk sets take about 20 µs a point (4-7 s at 200,000 on two
# CPUs, docs/scatter.md) and about 160 bytes a pool dart.  Above this count a lattice is
# tiled over planar charts instead (tiled.py, about 1 µs a point, no pool), and a
# sequence, which only the disk sets give, is refused with the ways out.
MAX_DISK_COUNT = 200_000
TILED_BUDGET = 2            # points held per placed point by the tiled spread, at its peak


def _integer(value, name, low, high):
    """value as an int in low..high, or the one-line error (a bool, float or string included)."""
    index = getattr(type(value), "__index__", None)
    number = None if isinstance(value, bool) or index is None else index(value)
    if number is None or not low <= number <= high:
        raise ParameterError(f"{name} must be an integer in {low}..{high}, got {value!r}")
    return number


def _choice(value, allowed, name):
    if not isinstance(value, str) or value not in allowed:
        raise ParameterError(f"{name} must be one of {', '.join(allowed)}, got {value!r}")
    return value


def _flag(value, name):
    if not isinstance(value, (bool, np.bool_)):
        raise ParameterError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def check_arguments(count, placement="UV", kind="LATTICE", g=None, base=2, domain="UNIT", repeat=1,
                    normals="FACE", spread="EVEN", exact=False):
    """The arguments of scatter(), checked: ParameterError (one line naming the parameter
    and what it may be) for a wrong type or value, before any work."""
    count = _integer(count, "count", 1, MAX_COUNT)
    _choice(placement, PLACEMENTS, "placement")
    _choice(kind, KINDS, "kind")
    if g is not None:
        g = core.check_generator(1, g)      # a pair of integers; checked against n later
    base = _integer(base, "base", 2, 1 << 31)
    _choice(domain, DOMAINS, "domain")
    repeat = _integer(repeat, "repeat", 1, MAX_REPEAT)
    _choice(normals, NORMALS, "normals")
    _choice(spread, SPREADS, "spread")
    exact = _flag(exact, "exact")
    if placement == "AREA" and spread == "EVEN" and kind == "LATTICE" and g is not None:
        raise ParameterError("g: a custom lattice generator needs spread DIRECT (the even Area placement "
                             "thins a searched lattice-sequence pool)")
    tiles = placement == "AREA" and spread == "EVEN" and count > MAX_DISK_COUNT
    if tiles and kind == "SEQUENCE":
        raise ParameterError(f"count: the even Area spread's sequence places 1..{MAX_DISK_COUNT} points, got "
                             f"{count} (Type Lattice, or spread DIRECT, places any count)")
    per_point = TILED_BUDGET if tiles else disks.POOL if spread == "EVEN" else 1
    check_budget(count * (repeat * repeat if placement == "UV" else per_point))
    return count, g, base, repeat, exact


def scatter(surface, count, placement="UV", kind="LATTICE", g=None, base=2, domain="UNIT", repeat=1,
            normals="FACE", control=None, spread="EVEN", exact=False):
    """(ScatterLattice, Scatter): `count` lattice or sequence points on `surface`.

    UV: exact=True scales the lattice to the UV area the points land in, so that exactly
    `count` are placed (a lattice: the searched lattice of the size that gives it, a
    surplus of a few points thinned evenly; a sequence: its first points that land).
    AREA: spread EVEN (nested Poisson-disk sets from a sequence pool, disks.py; above
    MAX_DISK_COUNT a lattice tiled over planar charts, tiled.py) or DIRECT (each point
    from its own coordinates; a fast stratified pattern).
    """
    count, g, base, repeat, exact = check_arguments(count, placement, kind, g, base, domain, repeat,
                                                     normals, spread, exact)
    if placement == "UV":
        lo, hi = uv_domain(surface, domain)
        aspect = uv_aspect(surface, lo, hi)
        if exact:
            return exact_uv(surface, count, kind, g, base, domain, repeat, normals, aspect, control)
        lattice = choose_lattice(kind, count, g, base, aspect, control)
        return lattice, with_requested(scatter_uv(surface, lattice.points(), domain, repeat, normals), count)
    if spread == "DIRECT":
        lattice = choose_lattice(kind, count, g, base, (1, 1), control)
        return lattice, with_requested(scatter_area(surface, lattice.area_points(), normals), count)
    if count > MAX_DISK_COUNT:
        lattice = choose_lattice("LATTICE", count, None, base, (1, 1), control)
        return lattice, with_requested(scatter_area_tiled(surface, lattice, count, normals, control), count)
    pool = choose_lattice("SEQUENCE", disks.POOL * count, g if kind == "SEQUENCE" else None,
                          base if kind == "SEQUENCE" else 2, (1, 1), control)
    return pool, with_requested(scatter_area_even(surface, pool.area_points(), count, kind == "SEQUENCE",
                                                  normals, control), count)


def with_requested(points, count):
    return dataclasses.replace(points, requested=count)


def exact_uv(surface, count, kind, g, base, domain, repeat, normals, aspect, control):
    """The UV placement of exactly `count` points (see scatter)."""
    copies = repeat * repeat
    if kind == "SEQUENCE":
        # a prefix of a sequence is a sequence: place more, keep the first `count` that land
        lattice = choose_lattice(kind, count, g, base, aspect, control)
        total = count
        while True:
            check_budget(total * copies)
            trial = dataclasses.replace(lattice, count=-(-total // copies))
            points = scatter_uv(surface, trial.points(), domain, repeat, normals, spacing_count=count)
            if points.count >= count or total >= MAX_COUNT // 4:
                break
            total = max(total + 1, int(total * count / max(points.count, 1) * 1.02) + 1)
        keep = np.arange(min(count, points.count))
        return dataclasses.replace(lattice, count=trial.count), with_requested(subset(points, keep), count)
    if g is not None:
        raise ParameterError("g: exact count scales the lattice to the UV area, which needs a searched "
                             "generator (Generator: Max-Min-Distance)")
    n, best = -(-count // copies), None
    for _ in range(EXACT_TRIES):
        check_budget(n * copies)
        lattice = choose_lattice(kind, n, None, base, aspect, control)
        points = scatter_uv(surface, lattice.points(), domain, repeat, normals, spacing_count=count)
        if points.count >= count and (best is None or points.count < best[1].count):
            best = (lattice, points)
        if points.count == count:
            break
        n = max(1, round(n * count / max(points.count, 1)) + (1 if points.count < count else 0))
    if best is None:
        raise ParameterError(f"count: the UV map takes too few of the scaled lattice's points "
                             f"({points.count} of {points.total}) to place exactly {count}")
    lattice, points = best
    surplus = points.count - count
    # thin the surplus evenly along the lattice order: every (count/surplus)-th point
    drop = np.floor((np.arange(surplus) + 0.5) * points.count / max(surplus, 1)).astype(np.int64)
    keep = np.setdiff1d(np.arange(points.count), drop)
    thinned = subset(points, keep)
    losses = dict(thinned.losses)
    if surplus:
        losses[LOST_SURPLUS] = surplus
    return lattice, dataclasses.replace(thinned, losses=losses, requested=count)


__all__ = ["Control", "DOMAINS", "KINDS", "NORMALS", "PLACEMENTS", "SPREADS", "check_arguments", "Scatter", "ScatterLattice", "Surface",
           "choose_lattice", "scatter", "scatter_area", "scatter_uv", "surface_from_arrays", "uv_aspect"]
