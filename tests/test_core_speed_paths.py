"""The speed work's exact paths: the fast shell scan of the exact search
(its window test, threads), the batch calls, and their equality with the
plain code, the per-call API and the oracle (docs/speed.md)."""
import math
import random

import numpy as np
import pytest

import rank1_lattice as r1
import rank1_lattice_core as core
from rank1_lattice import Control

import oracle

# Optima found by the fast search (2 threads) in development, with the
# vector that is shortest in them: the band tests below put the plain code
# and the fast test side by side on the rows around that vector.
KNOWN_OPTIMA = {
    2**61: (2662558161309339017, (1512187736, 613063139)),
    2**62: (5325116327493822185, (1809080884, 1432599973)),
    (1 << 63) - 1: (10650232653844575761, (2519523856, 2074182295)),
}


def test_fast_exact_equals_the_plain_scan_for_every_small_n():
    for n in range(1, 2001):
        assert core.search(n, "exact", 0, 1, 1, None, 1, False) == core.search(n, "exact", 0, 1, 1, None, 1, True), n


def test_fast_exact_equals_the_oracle_on_small_n():
    for n in range(4, 250):
        result = r1.search(n)
        assert (result.g, result.min_dist_sq) == oracle.exhaustive(n), n


@pytest.mark.parametrize("seed", range(3))
def test_fast_exact_equals_the_plain_scan_for_random_large_n(seed):
    rng = random.Random(seed)
    for n in [rng.randrange(10**6, 10**11) for _ in range(12)]:
        fast = core.search(n, "exact", 0, 1, 1, None, 2, False)
        assert fast == core.search(n, "exact", 0, 1, 1, None, 1, True), n


@pytest.mark.parametrize("n", [2**34 + 1, 10**11 + 3, 3 * 2**35, 2**37 - 1])
def test_threads_do_not_change_the_answer(n):
    """Large enough that the shell is split (>= 2^15 rows per shell)."""
    answers = {core.search(n, "exact", 0, 1, 1, None, threads, False) for threads in (1, 2, 3, 8)}
    assert len(answers) == 1
    assert answers == {core.search(n, "exact", 0, 1, 1, None, 1, True)}


def _band_check(n, norm, vector, half_width, rows):
    hi = min(core.hexagonal_bound_sq(n, 1, 1), norm + half_width)
    return core._exact_shell_check(n, norm - half_width, hi, max(1, vector[0] - rows // 2), rows)


@pytest.mark.parametrize("n", sorted(KNOWN_OPTIMA))
def test_window_test_keeps_the_optimum_at_the_top_of_the_range(n):
    norm, vector = KNOWN_OPTIMA[n]
    candidates, passed, accepted, missed = _band_check(n, norm, vector, 4 * math.isqrt(norm), 4000)
    assert candidates > 1000 and accepted >= 1 and missed == 0
    assert passed < candidates // 100      # and it does skip almost everything


@pytest.mark.parametrize("n", [2**62, 2**62 + 1, (1 << 63) - 1, (1 << 63) - 25, 3 * 2**61 + 7])
def test_window_test_never_rejects_a_lattice_near_2_63(n):
    """Every candidate the plain code accepts passes the fast test, on bands
    at several depths below the bound: near the top (the window test, which
    must reject nearly all) and deep, where lattices are common and wide
    windows go to the plain code."""
    bound = core.hexagonal_bound_sq(n, 1, 1)
    radius = math.isqrt(bound)
    total_accepted = 0
    for depth in (0, 8 * radius, 60 * radius, 10**7 * radius):
        top = bound - depth
        first_row = math.isqrt(top // 2) + radius // 9
        candidates, passed, accepted, missed = core._exact_shell_check(n, top - 2 * radius, top, first_row, 1500)
        assert candidates > 0 and missed == 0, (n, depth)
        total_accepted += accepted
        if depth == 0:
            assert passed <= candidates // 100
    assert total_accepted > 0          # the bands did exercise acceptance


@pytest.mark.parametrize("seed", range(4))
def test_window_test_never_rejects_a_lattice_on_whole_shells(seed):
    rng = random.Random(seed)
    for n in [rng.randrange(4, 10**9) for _ in range(25)]:
        bound = core.hexagonal_bound_sq(n, 1, 1)
        width = 6 * math.isqrt(bound) + 1
        candidates, passed, accepted, missed = core._exact_shell_check(n, max(1, bound - width), bound, 1, 1 << 40)
        assert missed == 0 and accepted <= passed <= candidates, n


def test_one_shell_fast_equals_plain_around_the_known_optimum():
    n = 2**61
    norm, vector = KNOWN_OPTIMA[n]
    lo, hi = norm - 2000, norm + 2000
    fast = core._exact_shell(n, lo, hi, 2, False)
    assert fast == core._exact_shell(n, lo, hi, 1, True)
    assert fast[0] == norm


# ----------------------------------------------------------------- batch
@pytest.mark.parametrize("method", r1.core.METHODS)
def test_search_many_equals_search(method):
    ns = list(range(1, 400)) + [10**6 + 3, 2**31 - 1]
    if method in ("korobov", "exhaustive"):
        ns = ns[:-1]
    many = r1.search_many(ns, method, k=6)
    for n, got in zip(ns, many):
        want = r1.search(n, method, k=6)
        assert (got.n, got.g, got.min_dist_sq, got.basis, got.method, got.k) == \
               (want.n, want.g, want.min_dist_sq, want.basis, want.method, want.k), (method, n)


def test_search_many_equals_the_oracle():
    for got in r1.search_many(range(4, 150), "exact"):
        assert (got.g, got.min_dist_sq) == oracle.exhaustive(got.n), got.n


def test_search_many_threads_and_aspect():
    ns = range(50, 700)
    one = r1.search_many(ns, "exact", aspect=(3, 2), threads=1)
    two = r1.search_many(ns, "exact", aspect=(3, 2), threads=2)
    assert [(r.g, r.min_dist_sq, r.basis) for r in one] == [(r.g, r.min_dist_sq, r.basis) for r in two]
    assert [(r.g, r.min_dist_sq) for r in one] == [(r.g, r.min_dist_sq) for r in (r1.search(n, aspect=(3, 2)) for n in ns)]


def test_min_dist_many_equals_min_dist():
    rng = np.random.default_rng(5)
    n = 1_000_003
    g = rng.integers(1, n, size=(3000, 2))
    squares, bases = r1.min_dist_many(n, g)
    assert squares.dtype == np.int64 and bases.shape == (3000, 2, 2)
    for (g1, g2), sq, basis in zip(g.tolist(), squares.tolist(), bases.tolist()):
        want = r1.min_dist(n, (g1, g2))
        assert sq == want.min_dist_sq and tuple(map(tuple, basis)) == want.basis


def test_min_dist_many_per_item_n_aspect_and_threads():
    rng = np.random.default_rng(6)
    ns = rng.integers(2, 10**12, size=500)
    g = np.stack([np.ones(500, dtype=np.int64), rng.integers(0, 10**12, size=500) % ns], axis=1)
    one = r1.min_dist_many(ns, g, aspect=(2, 5), threads=1)
    two = r1.min_dist_many(ns, g, aspect=(2, 5), threads=2)
    assert (one[0] == two[0]).all() and (one[1] == two[1]).all()
    for i in range(0, 500, 37):
        assert one[0][i] == r1.min_dist(int(ns[i]), tuple(g[i].tolist()), (2, 5)).min_dist_sq


def test_min_dist_many_equals_the_oracle_on_small_n():
    for n in (7, 56, 101, 360):
        g = np.array([(a, b) for a in range(n) for b in range(0, n, 7) if math.gcd(math.gcd(a, b), n) == 1])
        squares, _ = r1.min_dist_many(n, g)
        for (a, b), sq in zip(g.tolist(), squares.tolist()):
            assert sq == oracle.min_dist_sq(n, (a, b)), (n, a, b)


def test_min_dist_many_goes_to_python_ints_beyond_int64():
    n = 2**62 + 1
    squares, _ = r1.min_dist_many(n, [[1, 2**31], [5, 7]], aspect=(2, 2))
    assert squares.dtype == object
    assert list(squares) == [r1.min_dist(n, (1, 2**31), (2, 2)).min_dist_sq, r1.min_dist(n, (5, 7), (2, 2)).min_dist_sq]
    assert squares[0] > 2**63


@pytest.mark.parametrize("bad, message", [
    (dict(n=56, g=[[2, 4], [1, 3]]), r"item 0: gcd"),
    (dict(n=56, g=[[1.5, 2]]), r"g must hold integers"),
    (dict(n=56, g=[1, 2, 3]), r"g must have shape \(k, 2\)"),
    (dict(n=[56, 57, 58], g=[[1, 2], [1, 3]]), r"n must be one value or 2 values"),
    (dict(n=0, g=[[1, 2]]), r"n must be in 1\.\."),
])
def test_min_dist_many_refuses_bad_input(bad, message):
    with pytest.raises(r1.ParameterError, match=message):
        r1.min_dist_many(**bad)


def test_batches_cancel_through_the_control():
    control = Control()
    control.cancel()
    with pytest.raises(r1.Cancelled):
        r1.search_many(range(4, 100000), "exact", control=control)
    control = Control()
    control.cancel()
    with pytest.raises(r1.Cancelled):
        r1.min_dist_many(56, np.ones((100000, 2), dtype=np.int64), control=control)


def test_batch_reports_progress():
    control = Control()
    r1.search_many(range(4, 3000), "exact", control=control)
    assert control.total == 2996 and control.done == 2996 and control.progress == 1.0
