"""Invariants that hold whatever the answer: determinant, symmetry, units, scaling."""
import math
import random

import rank1_lattice as r1
import oracle
from core_checks import assert_consistent


def _random_lattices(seed, count, n_max):
    rng = random.Random(seed)
    while count:
        n = rng.randrange(2, n_max)
        g = (rng.randrange(n), rng.randrange(n))
        if math.gcd(g[0], g[1], n) == 1:
            count -= 1
            yield n, g


def _square_symmetries(g):
    g1, g2 = g
    return [(g1, g2), (-g1, g2), (g1, -g2), (-g1, -g2), (g2, g1), (-g2, g1), (g2, -g1), (-g2, -g1)]


def test_the_eight_square_symmetries_keep_the_euclidean_minimum():
    for n, g in _random_lattices(1, 200, 10**9):
        values = {r1.min_dist(n, h).min_dist_sq for h in _square_symmetries(g)}
        assert len(values) == 1, (n, g, values)


def test_weighted_norms_keep_only_the_sign_changes():
    for n, g in _random_lattices(2, 200, 10**9):
        aspect = (3, 1)
        want = r1.min_dist(n, g, aspect).min_dist_sq
        for h in _square_symmetries(g)[:4]:
            assert r1.min_dist(n, h, aspect).min_dist_sq == want
        # A swap of the coordinates is the same lattice in the swapped domain.
        assert r1.min_dist(n, (g[1], g[0]), (1, 3)).min_dist_sq == want


def test_a_swap_is_not_a_symmetry_of_a_weighted_norm():
    # Guards the test above: with X != Y swapping g changes λ1² for some lattice.
    assert any(r1.min_dist(n, g, (3, 1)).min_dist_sq != r1.min_dist(n, (g[1], g[0]), (3, 1)).min_dist_sq
               for n, g in _random_lattices(3, 50, 1000))


def test_multiples_by_units_give_the_same_lattice():
    rng = random.Random(4)
    for n, g in _random_lattices(5, 150, 10**8):
        u = rng.randrange(1, n)
        while math.gcd(u, n) != 1:
            u = rng.randrange(1, n)
        h = (g[0] * u % n, g[1] * u % n)
        a, b = r1.min_dist(n, g), r1.min_dist(n, h)
        assert a.min_dist_sq == b.min_dist_sq
        assert oracle.hnf(n, g) == oracle.hnf(n, h)
        assert oracle.same_lattice(n, b.basis, g)


def test_search_results_are_valid_lattices_with_determinant_n():
    for n in [4, 97, 360, 1024, 99991, 720720]:
        for method in ["exact", "ring"]:
            for aspect in [(1, 1), (4, 1), (2, 3)]:
                assert_consistent(r1.search(n, method, aspect=aspect))


def test_mirrored_domains_have_the_same_optimum():
    for n in [50, 256, 1000, 4097, 65521]:
        for x, y in [(2, 1), (4, 1), (3, 7)]:
            assert r1.search(n, aspect=(x, y)).min_dist_sq == r1.search(n, aspect=(y, x)).min_dist_sq


def test_scaling_both_sides_of_the_domain_scales_lambda1():
    for n in [10, 56, 977, 10**5]:
        base = r1.search(n)
        for c in [2, 5]:
            scaled = r1.search(n, aspect=(c, c))
            assert scaled.min_dist_sq == c * c * base.min_dist_sq and scaled.g == base.g
            assert abs(scaled.bound_ratio - base.bound_ratio) < 1e-15
