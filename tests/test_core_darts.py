"""The core's dart throw (core_c/src/darts.c) against a numpy reference: the first
maximal independent set of the "closer than r" graph (scatter.disks.throw over
scatter.pairs.close_pairs), bit for bit; its edges and its cancel.  A core test, so
the sanitizer build runs it too."""
import re

import numpy as np
import pytest

from rank1_lattice import core, scatter
from rank1_lattice.control import Control
from rank1_lattice.errors import Cancelled, ParameterError


def reference_dart_throw(positions, radius, visit, first):
    """The C dart throw in numpy: the first maximal independent set of the pairs closer
    than radius (the first darts before the others, no edge between two of them)."""
    n = len(positions)
    i, j, d = scatter.pairs.close_pairs(positions, radius)
    rank = 3 * n + np.arange(n)                        # never visited: after everything, dropped below
    rank[visit[::-1]] = n + np.arange(len(visit))[::-1]  # the first visit of a dart counts
    rank[first] = np.arange(int(first.sum()))
    keep = ~(first[i] & first[j])
    taken = scatter.disks.throw(i[keep], j[keep], rank, n) if n else np.zeros(0, bool)
    return taken & (first | np.isin(np.arange(n), visit))


def test_c_dart_throw_equals_the_numpy_reference():
    # random darts in boxes of random shape, radii from a tenth of the dart spacing to
    # several spacings, random first masks and visit orders (some darts never visited,
    # some twice): the same taken mask bit for bit
    rng = np.random.default_rng(21)
    for trial in range(120):
        n = int(rng.integers(0, 2500))
        positions = rng.random((n, 3)) * rng.random(3) * rng.choice([1e-3, 1, 1e4]) - rng.random(3)
        if trial % 4 == 0:
            positions[:, 2] = 0.0                      # flat: the darts on a plane
        spacing = np.prod(np.ptp(positions, axis=0) + 1e-9) ** (1 / 3) / max(n, 1) ** (1 / 3) if n else 1
        radius = float(spacing * rng.choice([0.1, 0.7, 1.5, 4.0]))
        first = rng.random(n) < rng.choice([0.0, 0.05, 0.3])
        visit = rng.permutation(n)
        if trial % 3 == 1:
            visit = np.concatenate([visit[: n // 2], visit[: n // 5]])   # a part, some twice
        expected = reference_dart_throw(positions, radius, visit, first)
        taken = core.dart_throw(positions, radius, visit, first if first.any() else None)
        assert np.array_equal(taken, expected), trial


def test_c_dart_throw_keeps_darts_exactly_at_the_radius_apart():
    # distances exactly r apart are not closer than r: a line of darts one r apart is all taken
    positions = np.zeros((50, 3))
    positions[:, 0] = np.arange(50) * 0.25
    assert core.dart_throw(positions, 0.25, np.arange(50)).all()
    assert core.dart_throw(positions, np.nextafter(0.25, 1), np.arange(50)).sum() == 25


def test_c_dart_throw_errors_name_the_parameter():
    p = np.zeros((4, 3))
    cases = [(lambda: core.dart_throw(p, 0.0, [0]), "radius must be a finite number > 0"),
             (lambda: core.dart_throw(p, float("nan"), [0]), "radius"),
             (lambda: core.dart_throw(p, 1.0, [4]), "visit must hold dart indices in 0..3"),
             (lambda: core.dart_throw(p, 1.0, [-1]), "visit"),
             (lambda: core.dart_throw(p, 1.0, [0], first=[True]), "first must be a mask of 4 items"),
             (lambda: core.dart_throw(np.zeros((4, 2)), 1.0, [0]), "positions must be an array of shape (count, 3)"),
             (lambda: core.dart_throw([[0, 0, float("inf")]] * 2, 1.0, [0, 1]), "positions"),
             (lambda: core.dart_throw([[0, 0, 0], [1e9, 0, 0]], 1.0, [0, 1]), "2^25 - 4 radii")]
    for call, text in cases:
        with pytest.raises(ParameterError, match=re.escape(text)):
            call()


def test_c_dart_throw_stops_on_cancel():
    control = Control()
    control.cancel()
    darts = np.random.default_rng(2).random((200_000, 3))
    with pytest.raises(Cancelled):
        core.dart_throw(darts, 0.01, np.arange(len(darts)), control=control)
    fresh = Control()
    core.dart_throw(darts, 0.01, np.arange(len(darts)), control=fresh)
    assert fresh.done == fresh.total == len(darts)
