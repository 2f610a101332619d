"""The oracle checked on its own, against brute force and the paper.

These tests need no compiled core: they validate the oracle (and through
Table 1 the semantics) before it is used to judge the core.
"""
import math

import pytest

import oracle

ASPECTS = [(1, 1), (2, 1), (1, 3), (3, 2)]


@pytest.mark.parametrize("aspect", ASPECTS)
def test_reduction_equals_brute_force_torus_minimum(aspect):
    for n in range(1, 28):
        for g1 in range(n):
            for g2 in range(n):
                if math.gcd(g1, g2, n) != 1:
                    continue
                b1, b2 = oracle.reduced_basis(n, (g1, g2), aspect)
                assert oracle.is_reduced(b1, b2, aspect)
                assert oracle.same_lattice(n, (b1, b2), (g1, g2))
                assert oracle.norm2(b1, aspect) == oracle.torus_min_dist_sq(n, (g1, g2), aspect), (n, g1, g2)


def test_hnf_enumeration_lists_every_lattice_once():
    for n in range(1, 64):
        seen = {oracle.hnf(n, (g1, g2)) for g1 in range(n) for g2 in range(n)
                if math.gcd(g1, g2, n) == 1}
        listed = oracle.hnf_lattices(n)
        assert len(listed) == len(set(listed)) == oracle.psi(n)
        assert seen == set(listed)


def test_hexagonal_bound_is_the_exact_floor():
    for n in list(range(1, 200)) + [2**31 - 1, 2**61 - 1, 2**63 - 1]:
        for x, y in [(1, 1), (4, 1), (1, 10**4)]:
            bound = oracle.hexagonal_bound_sq(n, (x, y))
            assert 3 * bound**2 <= 4 * (n * x * y) ** 2 < 3 * (bound + 1) ** 2


def test_exhaustive_never_beats_the_bound_and_matches_brute_force_for_small_n():
    for n in range(1, 40):
        g, best = oracle.exhaustive(n)
        every = max(oracle.torus_min_dist_sq(n, (a, b)) for a in range(n) for b in range(n)
                    if math.gcd(a, b, n) == 1)
        assert best == every <= oracle.hexagonal_bound_sq(n)
        assert 0 <= g[1] <= g[0] and oracle.min_dist_sq(n, g) == best


def test_paper_section_2_examples():
    # n = 56: the MMD lattice (4, 7) is not of Korobov form.
    g, best = oracle.exhaustive(56)
    assert oracle.min_dist_sq(56, (4, 7)) == best
    assert oracle.korobov(56)[1] < best
    assert g == (7, 4)  # (4, 7) folded into the octant 0 <= g2 <= g1
    # Figure 3: (a) n = 127, g = (12, 1) is found by the ring and is optimal;
    # (b) n = 134 the ring is optimal; (c) n = 210 the ring misses the optimum.
    assert oracle.ring(127) == ((12, 1), oracle.exhaustive(127)[1])
    assert oracle.ring(134)[1] == oracle.exhaustive(134)[1]
    assert oracle.min_dist_sq(134, (12, 5)) == oracle.exhaustive(134)[1]
    assert oracle.ring(210)[1] < oracle.exhaustive(210)[1]
    # Figure 10: L(512, (4, 45)) is the MMD lattice of the 4:1 domain.
    assert oracle.exhaustive(512, (4, 1)) == ((4, 45), oracle.min_dist_sq(512, (4, 45), (4, 1)))


def test_table_1_from_the_oracle_alone():
    g, d = oracle.sequence_initial(3, 2, 7, initial=(1, 3))
    assert g == (82, 129) and d == [9, 25, 34, 229, 745, 1033]
    g, d = oracle.sequence_restricted(3, 1, 7)
    assert g == (47, 19) and d[1:] == [5, 26, 65, 113, 701, 2117]
    assert sum(d[1:]) == 3027


def test_radical_inverse_and_sequence_prefixes_are_lattices():
    assert oracle.radical_inverse(6, 2) == oracle.Fraction(3, 8)  # 110 -> 0.011
    for base, m, g in [(2, 5, (1, 3)), (3, 4, (47, 19))]:
        prefix = set(oracle.sequence_points(base**m, base, g))
        assert prefix == set(oracle.lattice_points(base**m, g))


def test_all_reduced_bases_are_reduced_and_span_the_lattice():
    for n, g in [(56, (4, 7)), (7, (1, 2)), (16, (1, 4)), (3, (1, 1)), (12, (1, 5))]:
        b1, b2 = oracle.reduced_basis(n, g)
        bases = oracle.all_reduced_bases(b1, b2)
        assert (b1, b2) in bases and ((-b1[0], -b1[1]), b2) in bases
        for u, v in bases:
            assert oracle.is_reduced(u, v) and oracle.same_lattice(n, (u, v), g)


@pytest.mark.parametrize("region", ["octant", "quadrant", "halfplane"])
def test_vectors_by_key_lists_the_region_in_key_order(region):
    inside = {"octant": lambda p, q: 0 <= q <= p, "quadrant": lambda p, q: p >= 0 and q >= 0,
              "halfplane": lambda p, q: p > 0 or (p == 0 and q > 0)}[region]
    for aspect in [(1, 1), (2, 1), (1, 3)]:
        for low, high in [(0, 50), (7, 90), (30, 31), (0, 0)]:
            want = sorted(((p, q) for p in range(-20, 21) for q in range(-20, 21)
                           if inside(p, q) and low <= oracle.norm2((p, q), aspect) <= high),
                          key=lambda v: oracle.key(v, aspect))
            assert oracle.vectors_by_key(aspect, region, low, high) == want
