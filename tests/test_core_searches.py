"""Every search of the core against the oracle: all n in 4..1000, and random larger n."""
import random

import pytest

import rank1_lattice as r1
import oracle
from core_checks import assert_consistent, describe

N_RANGE = range(4, 1001)
ASPECTS = [(1, 1), (2, 1), (1, 3), (4, 1), (3, 2)]
METHODS = [("exact", None), ("exhaustive", None), ("korobov", None)] + [
    ("ring", k) for k in oracle.RING_WIDTHS]


def _oracle_answer(n, aspect, method, k):
    return oracle.searches(n, aspect)[f"ring{k}" if method == "ring" else
                                      "exhaustive" if method == "exact" else method]


@pytest.mark.parametrize("aspect", ASPECTS, ids=lambda a: f"{a[0]}x{a[1]}")
@pytest.mark.parametrize("method,k", METHODS, ids=lambda m: str(m))
def test_search_equals_oracle_for_every_n_up_to_1000(method, k, aspect):
    mismatches = []
    for n in N_RANGE:
        want = _oracle_answer(n, aspect, method, k)
        if want is None:  # the ring holds no generator: the core must say so, naming k
            with pytest.raises(ValueError, match="k"):
                r1.search(n, method, k=k or 6, aspect=aspect)
            continue
        got = r1.search(n, method, k=k or 6, aspect=aspect)
        assert_consistent(got)
        if (got.g, got.min_dist_sq) != want:
            mismatches.append(describe(n, aspect, f"{method}{k or ''}", (got.g, got.min_dist_sq), want))
    assert not mismatches, f"{len(mismatches)} mismatches, first: " + "; ".join(mismatches[:5])


def test_korobov_reports_the_form_1_a():
    for n in range(4, 300):
        g = r1.search(n, "korobov").g
        assert g[0] == 1 and 0 <= g[1] <= n // 2


@pytest.mark.parametrize("aspect", [(1, 1), (3, 5), (7, 2)])
def test_exact_equals_oracle_exhaustive_for_random_n_up_to_4000(aspect):
    rng = random.Random(20 + aspect[0])
    for n in rng.sample(range(1001, 4001), 8):
        got = r1.search(n, "exact", aspect=aspect)
        assert (got.g, got.min_dist_sq) == oracle.exhaustive(n, aspect), (n, aspect)


@pytest.mark.parametrize("aspect", [(1, 1), (3, 1), (2, 5)], ids=lambda a: f"{a[0]}x{a[1]}")
def test_exact_dominates_the_approximate_searches_for_random_n_up_to_1e7(aspect):
    rng = random.Random(7 + aspect[1])
    for n in [int(10 ** rng.uniform(3, 7)) for _ in range(30)]:  # log-uniform in [10^3, 10^7)
        exact = r1.search(n, "exact", aspect=aspect)
        assert_consistent(exact)
        ring = r1.search(n, "ring", k=6, aspect=aspect)
        assert_consistent(ring)
        assert ring.min_dist_sq <= exact.min_dist_sq <= oracle.hexagonal_bound_sq(n, aspect)
        assert oracle.fold(exact.g, aspect) == exact.g
        if n <= 2 * 10**5:  # korobov and exhaustive scan O(n) lattices
            korobov = r1.search(n, "korobov", aspect=aspect)
            assert_consistent(korobov)
            assert korobov.min_dist_sq <= exact.min_dist_sq
            exhaustive = r1.search(n, "exhaustive", aspect=aspect)
            assert (exhaustive.g, exhaustive.min_dist_sq) == (exact.g, exact.min_dist_sq), n


def test_exact_tie_break_is_the_smallest_generating_vector_of_an_optimal_lattice():
    """Given exact's λ1², no folded vector with a smaller key generates a lattice as good.

    The oracle scans vectors by key from λ1² upward; done only where the
    reported generator is close to λ1² in norm (the scan is in Python).
    """
    rng = random.Random(11)
    checked = 0
    for n in [rng.randrange(10**4, 10**7) for _ in range(60)]:
        exact = r1.search(n, "exact")
        best = exact.min_dist_sq
        if oracle.norm2(exact.g) - best > 20000:
            continue
        first = oracle.shortest_generator(n, lambda v: oracle.min_dist_sq(n, v) == best, low=best)
        assert first == exact.g, n
        checked += 1
    assert checked >= 40


def test_bound_ratio_and_min_dist_follow_from_the_exact_integer():
    for n, aspect in [(56, (1, 1)), (512, (4, 1)), (1000, (1, 3))]:
        got = r1.search(n, aspect=aspect)
        x, y = aspect
        assert got.min_dist == pytest.approx((got.min_dist_sq ** 0.5) / n, rel=1e-15)
        assert got.bound_ratio == pytest.approx((got.min_dist_sq * 3 ** 0.5 / (2 * n * x * y)) ** 0.5, rel=1e-15)
        assert 0 < got.bound_ratio <= 1
        assert r1.hexagonal_bound_sq(n, aspect) == oracle.hexagonal_bound_sq(n, aspect)
