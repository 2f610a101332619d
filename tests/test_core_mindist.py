"""min_dist: the exact λ1² and reduced basis of one lattice, against the oracle."""
import math
import random

import pytest

import rank1_lattice as r1
import oracle
from core_checks import assert_consistent

ASPECTS = [(1, 1), (2, 1), (1, 3), (4, 1), (5, 7)]


@pytest.mark.parametrize("aspect", ASPECTS, ids=lambda a: f"{a[0]}x{a[1]}")
def test_every_generator_of_small_n(aspect):
    for n in range(1, 25):
        for g1 in range(n):
            for g2 in range(n):
                if math.gcd(g1, g2, n) != 1:
                    continue
                result = r1.min_dist(n, (g1, g2), aspect)
                assert_consistent(result)
                assert result.min_dist_sq == oracle.torus_min_dist_sq(n, (g1, g2), aspect)


@pytest.mark.parametrize("aspect", ASPECTS + [(1, 10**4), (10**4, 1), (1 << 20, 1)],
                         ids=lambda a: f"{a[0]}x{a[1]}")
def test_random_generators_up_to_1e7(aspect):
    rng = random.Random(hash(aspect) & 0xFFFF)
    for _ in range(300):
        n = rng.randrange(1, 10**7)
        g = (rng.randrange(n), rng.randrange(n))
        if math.gcd(g[0], g[1], n) != 1:
            continue
        assert_consistent(r1.min_dist(n, g, aspect))


def test_generators_outside_0_n_give_the_same_lattice():
    rng = random.Random(3)
    for _ in range(200):
        n = rng.randrange(2, 10**6)
        g = (rng.randrange(n), rng.randrange(n))
        if math.gcd(g[0], g[1], n) != 1:
            continue
        want = r1.min_dist(n, g).min_dist_sq
        s, t = rng.randrange(-5, 6), rng.randrange(-5, 6)
        for other in [(g[0] + s * n, g[1] + t * n), (-g[0], -g[1]), (g[0] - n, g[1])]:
            result = r1.min_dist(n, other)
            assert_consistent(result)
            assert result.min_dist_sq == want


def test_min_dist_float_is_on_the_unit_torus():
    result = r1.min_dist(56, (4, 7))
    assert result.min_dist_sq == 64 and result.min_dist == pytest.approx(8 / 56, rel=1e-15)
