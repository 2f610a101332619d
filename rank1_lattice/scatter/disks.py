"""Nested maximal Poisson-disk sets chosen from a progressive pool (numpy, and the
core's dart throw).

The pool is a lattice sequence placed by area, in its own order, so every
prefix of it is spread over the whole surface.  Dart throwing with the pool
as its darts, in a fixed order, takes a dart unless a taken one lies closer
than r (3D distance): the core's `dart_throw`, one pass over the darts with
a grid of the taken ones.  That is the lexicographically first maximal
independent set of the "closer than r" graph; `throw` computes the same set
for a graph given by its edges, in rounds (the UV seams' thinning uses it,
and the tests compare the two).  One level (a lattice: no order promised)
throws along a Z-order curve through the darts: the taken points grow as a
front and pack nearly hexagonally.

Levels make the order progressive (a sequence).  The first half, count//2
points, is thrown first and on its own from the whole pool (twice the darts
a point that the whole count has), along the curve, so it packs as closely
as one level does; then the whole count is thrown around it (the half taken
first), along the curve too.  The coarser levels, count//4, count//8, ... 1,
are each a disk set of the level above it, thrown in pool order.  Each
throw's radius is searched to the largest that still gives its count, and
the few points too many go by weighted sample elimination (Yuksel 2015: the
one whose weight Σ (1 − d/2r)^8 over its neighbours is largest goes first;
only the level's own points can go).  The order is coarse levels first, each in pool order,
so the first count/2^k points are a disk set of their own.  Without nesting
(a lattice, no order promised) the whole count is one level.

A Control sees the spread's progress (Stages: its `what` names the spread, its
done/total is a fraction per mille) and can cancel it between throws.
"""
import math

import numpy as np

from .. import core
from ..errors import Cancelled
from .pairs import close_pairs
from .sorting import sort_by_key

POOL = 16                 # darts per point
TRIES = 12               # throws per level while searching the radius
RATIO_LOW, RATIO_HIGH, RATIO_START = 0.5, 1.0, 0.75     # r / hexagonal spacing
SWEEP_BITS = 16           # Z-order cells per axis: 2^16
SURPLUS = 0.003          # the search stops once the throw is at most this much too big


SPREADING = "scatter: spreading"        # a Control's `what` while a spread reports on it
# Where each stage ends, as a share of the spread's time (a 200,000-point sequence on
# two CPUs): the pool's placement, its curve, the first half's throws, the whole
# count's, the coarser levels.
STAGE_ENDS = {"placed": 0.1, "curve": 0.17, "half": 0.45, "all": 0.9, "levels": 1.0}


class Stages:
    """The spread's progress on a Control, as the stages end and the throws go (each
    throw moves half of what is left of its stage: the count of throws is not known
    ahead); a cancel is seen at each report."""

    def __init__(self, control):
        self.control, self.start = control, 0.0
        if control is not None:
            control.what = SPREADING
            control.report(0, 1000)

    def throw(self, stage, throws):
        self._report(self.start + (STAGE_ENDS[stage] - self.start) * (1.0 - 0.5 ** throws))

    def end(self, stage):
        self.start = STAGE_ENDS[stage]
        self._report(self.start)

    def _report(self, fraction):
        if self.control is None:
            return
        if self.control.cancelled:
            raise Cancelled("scatter cancelled")
        self.control.report(int(1000 * fraction), 1000)


def hexagonal_spacing(area, count):
    return math.sqrt(2.0 * area / (math.sqrt(3.0) * count))


def throw(i, j, priority, size):
    """Taken mask: the lexicographically first maximal independent set of the graph
    with edges (i, j), lower `priority` first (every priority distinct)."""
    u, v = _oriented(i, j, priority)
    return _wave(u, v, size)


def _oriented(i, j, priority):
    """The edges as (u, v), u the dart that goes first, sorted by u."""
    swap = priority[i] > priority[j]
    u, v = np.where(swap, j, i), np.where(swap, i, j)
    by_u, u = sort_by_key(u)
    return u, v.take(by_u)


def _wave(u, v, size):
    """throw() over edges (u, v) sorted by u, in rounds, as a wave: a dart is decided once
    every dart before it on an edge is (taken when all of those were refused).  Each
    round touches only the edges out of the darts it decided, so a throw costs about one
    pass over the edges (a pass over all of them in every round made the even spread
    superlinear)."""
    start = np.zeros(size + 1, np.int64)
    np.cumsum(np.bincount(u, minlength=size), out=start[1:])
    waiting = np.bincount(v, minlength=size)                 # undecided darts before it
    state = np.zeros(size, np.int8)                          # 0 undecided, 1 taken, -1 refused
    ready = np.flatnonzero(waiting == 0)

    def later(darts):
        """The later ends of the edges out of `darts`."""
        first = start.take(darts)
        count = start.take(darts + 1) - first
        return v.take(np.repeat(first - (np.cumsum(count) - count), count) + np.arange(int(count.sum())))

    while len(ready):
        state[ready] = 1
        refused = later(ready)
        refused = np.unique(refused[state.take(refused) == 0])
        state[refused] = -1
        after = later(refused)
        after = after[state.take(after) == 0]
        np.subtract.at(waiting, after, 1)
        ready = np.unique(after[waiting.take(after) == 0])
    return state == 1


def _thrower(positions, first, visit, control=None):
    """throw_at(r): the taken mask of a dart throw at r over the darts `positions`, with
    `first` (a mask) taken before the rest, the others in the order `visit` (a
    permutation).  The C core's throw is one pass over the darts with a grid of the taken
    ones; the darts are put in visiting order once here, so each throw reads them in
    sequence (gathering them along the curve in every throw made it a fifth slower)."""
    visit = np.asarray(visit, dtype=np.int64)
    ordered = np.ascontiguousarray(np.asarray(positions, dtype=np.float64).take(visit, axis=0))
    first_ordered = first.take(visit) if first.any() else None
    in_order = np.arange(len(visit), dtype=np.int64)

    def throw_at(r):
        taken = np.empty(len(visit), bool)
        taken[visit] = core.dart_throw(ordered, r, in_order, first_ordered, control)
        return taken
    return throw_at


def _trim(positions, taken, optional, surplus, radius):
    """`taken` without `surplus` of its `optional` points, the heaviest first (weighted
    sample elimination over the taken points, weights from neighbours within 2r)."""
    if surplus <= 0:
        return taken
    index = np.flatnonzero(taken)
    i, j, d = close_pairs(positions[index], 2.0 * radius)
    w = (1.0 - d / (2.0 * radius)) ** 8
    size = len(index)
    weight = (np.bincount(i, w, size) + np.bincount(j, w, size)).astype(np.float64)
    # each point's neighbours and their weights, for the updates
    by_end, ends = sort_by_key(np.concatenate([i, j]))
    neighbour = np.concatenate([j, i]).take(by_end)
    pair_weight = np.concatenate([w, w]).take(by_end)
    start = np.searchsorted(ends, np.arange(size + 1))
    alive = np.ones(size, bool)
    candidates = np.flatnonzero(optional[index])
    removed = 0
    while removed < surplus:
        # A shortlist of the heaviest candidates: weights only fall, so while the heaviest
        # on it is at least the cut, it is the heaviest of all (ties: the lowest index).
        live = candidates[alive.take(candidates)]
        keep = min(len(live), 4 * (surplus - removed) + 64)
        cut = np.partition(weight.take(live), len(live) - keep)[len(live) - keep]
        short = live[weight.take(live) >= cut]
        while removed < surplus:
            heaviest = int(np.argmax(weight.take(short)))
            if weight[short[heaviest]] < cut:
                break
            go = short[heaviest]
            short = np.delete(short, heaviest)
            alive[go] = False
            weight[neighbour[start[go]:start[go + 1]]] -= pair_weight[start[go]:start[go + 1]]
            removed += 1
    out = taken.copy()
    out[index[~alive]] = False
    return out


def _exact_level(positions, count, area, taken, visit, stages, stage=None):
    """Mask of exactly `count` points: `taken` and then a dart throw in the order `visit`
    at the largest radius (searched) that still gives at least `count`, its surplus
    eliminated.  The throws stop on the cancel of `stages`' Control, and each is
    reported as part of `stage` (if given)."""
    spacing = hexagonal_spacing(area, count)
    low, high = RATIO_LOW, RATIO_HIGH
    throw_at = _thrower(positions, taken, visit, stages.control)
    best, ratio = None, RATIO_START
    for tries in range(1, TRIES + 1):
        fine = throw_at(ratio * spacing)
        if stage is not None:
            stages.throw(stage, tries)
        got = int(fine.sum())
        if got >= count:
            best, low = fine, ratio
            if got <= count * (1 + SURPLUS):
                break
        else:
            high = ratio
        # the count goes as 1/r²: aim at the middle of [count, count·(1 + SURPLUS)], inside
        # the bracket and a step away from the last try (else halve the bracket)
        guess = ratio * math.sqrt(got / (count * (1 + 0.5 * SURPLUS)))
        moved = abs(guess - ratio) > 1e-4 * ratio
        ratio = guess if low < guess < high and moved else 0.5 * (low + high)
    if best is None:
        best = throw_at(low * spacing)
    return _trim(positions, best, ~taken, int(best.sum()) - count, spacing)


def nested_disks(positions, count, area, nested=True, stages=None):
    """(pool indices of `count` points, in progressive order): see the module text.
    `positions` are the pool in pool order (at least POOL·count of them); `stages`
    (the caller's Stages of a Control, or None) sees the progress."""
    stages = stages or Stages(None)
    positions = np.ascontiguousarray(positions, dtype=np.float64)
    curve = core.spatial_order(positions, SWEEP_BITS)
    stages.end("curve")
    nothing = np.zeros(len(positions), bool)
    if not nested or count < 2:
        chosen = np.flatnonzero(_exact_level(positions, count, area, nothing, curve, stages, "all"))
        stages.end("all")
        stages.end("levels")
        return chosen
    # the first half, unconstrained, from the whole pool (2·POOL darts a point); then the
    # rest around it; both along the curve
    half = count // 2
    first = _exact_level(positions, half, area, nothing, curve, stages, "half")
    stages.end("half")
    chosen = _exact_level(positions, count, area, first, curve, stages, "all")
    stages.end("all")
    # the coarser levels, each a disk set of the level above it, thrown in pool order
    level = np.where(first, -1, 0)
    members, m = np.flatnonzero(first), half
    while m > 1:
        m //= 2
        members = members[_exact_level(positions[members], m, area, nothing[:len(members)],
                                       np.arange(len(members)), stages)]
        level[members] -= 1
    chosen = np.flatnonzero(chosen)
    stages.end("levels")
    return chosen[np.lexsort((chosen, level[chosen]))]
