"""Anisotropic search (Section 3): the paper's criterion against the oracle, fast against exhaustive."""
import math
import random

import pytest

import rank1_lattice as r1
import oracle
from core_checks import assert_consistent

TOL = 1e-12


def check_against_oracle(result):
    """The result follows the criterion: closest width group, then the best |cos|.

    ω depends on which reduced basis is used, and a lattice has several when
    ‖b1‖ = ‖b2‖ or |2<b1,b2>| = ‖b1‖² (or <b1,b2> = 0); the oracle lists every
    similarity each lattice can give, and the answer must be consistent with
    them.  Where no lattice of the group is ambiguous the answer is unique.
    """
    n, aspect, d = result.n, result.aspect, result.direction
    assert_consistent(result)
    best_sq, group = oracle.anisotropic(n, result.width, d, aspect)
    assert result.min_dist_sq == best_sq, (n, result.width, d, aspect)
    lattice = oracle.hnf(n, result.g)
    assert lattice in group
    assert any(abs(result.similarity - s) <= TOL for s in group[lattice]), (n, result, group[lattice])
    omegas = {oracle.omega(u, v, aspect) for u, v in
              oracle.all_reduced_bases(*oracle.reduced_basis_of(n, lattice, aspect), aspect)}
    assert tuple(result.omega) in omegas | {(-p, -q) for p, q in omegas}
    assert result.similarity == pytest.approx(oracle.similarity(d, result.omega), abs=TOL)
    assert result.w_L == pytest.approx(oracle.width_of(n, best_sq, aspect), rel=1e-12)
    assert result.similarity >= max(min(s) for s in group.values()) - TOL
    assert result.similarity <= max(max(s) for s in group.values()) + TOL
    if all(len(s) == 1 for s in group.values()):
        top = max(next(iter(s)) for s in group.values())
        winners = [lat for lat, s in group.items() if next(iter(s)) >= top - TOL]
        generators = sorted((oracle.signed_shortest_generator(n, lat, aspect) for lat in winners),
                            key=lambda v: oracle.key(v, aspect))
        if len(winners) == 1 or len({next(iter(group[lat])) for lat in winners}) == 1:
            assert result.g == generators[0], (n, result.width, d, winners)
        else:
            assert result.g in generators


@pytest.mark.parametrize("method", ["exhaustive", "fast"])
def test_paper_figure_9_n_56_direction_303_degrees(method):
    for tenth in range(1, 11):
        check_against_oracle(r1.anisotropic_search(56, tenth / 10, angle=303, method=method))


@pytest.mark.parametrize("aspect", [(1, 1), (2, 1), (1, 3)])
@pytest.mark.parametrize("method", ["exhaustive", "fast"])
def test_small_n_equal_the_oracle(method, aspect):
    rng = random.Random(aspect[1] * 10 + aspect[0])
    for n in range(2, 49):
        for _ in range(3):
            width = rng.choice([0.0, 1.0, rng.random()])
            angle = rng.choice([0, 45, 90, rng.uniform(0, 360)])
            check_against_oracle(r1.anisotropic_search(n, width, angle=angle, aspect=aspect, method=method))


@pytest.mark.parametrize("method", ["exhaustive", "fast"])
def test_random_n_up_to_2000_equal_the_oracle(method):
    rng = random.Random(9)
    for _ in range(100):
        n = rng.randrange(49, 2000)
        aspect = rng.choice([(1, 1), (3, 2), (1, 4)])
        check_against_oracle(r1.anisotropic_search(n, rng.random(), angle=rng.uniform(0, 360),
                                                   aspect=aspect, method=method))


def test_fast_returns_the_lattice_of_the_exhaustive_criterion():
    rng = random.Random(5)
    for _ in range(300):
        n = rng.randrange(2, 3000)
        aspect = rng.choice([(1, 1), (1, 1), (3, 1), (2, 5)])
        width = rng.choice([0.0, 1.0, 0.5, rng.random()])
        direction = (rng.uniform(-1, 1), rng.uniform(-1, 1))
        fast = r1.anisotropic_search(n, width, direction=direction, aspect=aspect, method="fast")
        full = r1.anisotropic_search(n, width, direction=direction, aspect=aspect, method="exhaustive")
        assert (fast.g, fast.min_dist_sq) == (full.g, full.min_dist_sq), (n, width, direction, aspect)
        assert fast.similarity == full.similarity
        assert_consistent(fast)


def test_width_1_picks_the_most_isotropic_group_and_width_0_the_least():
    for n in [16, 56, 100, 1000, 4099]:
        best = r1.search(n, "exact").min_dist_sq
        assert r1.anisotropic_search(n, 1.0, angle=10).min_dist_sq == best
        # (1, 0) generates a lattice with λ1² = 1, the least possible.
        assert r1.anisotropic_search(n, 0.0, angle=10).min_dist_sq == 1


def test_angle_and_direction_agree():
    a = r1.anisotropic_search(200, 0.3, angle=30)
    b = r1.anisotropic_search(200, 0.3, direction=(math.cos(math.radians(30)), math.sin(math.radians(30))))
    assert (a.g, a.similarity) == (b.g, b.similarity)


@pytest.mark.parametrize("kwargs,name", [
    ({"width": 0.5, "direction": (0, 0)}, "direction"),
    ({"width": 0.5, "direction": (0.0, -0.0)}, "direction"),
    ({"width": -0.1, "angle": 0}, "width"),
    ({"width": 1.5, "angle": 0}, "width"),
    ({"width": float("nan"), "angle": 0}, "width"),
    ({"width": 0.5}, "direction"),
    ({"width": 0.5, "angle": 3, "direction": (1, 0)}, "direction"),
    ({"width": 0.5, "angle": float("inf")}, "angle"),
    ({"width": 0.5, "angle": 0, "method": "ring"}, "method"),
])
def test_bad_anisotropic_parameters(kwargs, name):
    with pytest.raises(r1.ParameterError, match=name):
        r1.anisotropic_search(64, **kwargs)
