"""Lattice sequences (Section 2.2): Table 1, the three searches against the oracle, prefixes."""
import pytest

import rank1_lattice as r1
import oracle

CASES = [(2, 1, 6), (2, 3, 8), (3, 1, 5), (3, 2, 5), (4, 1, 4), (5, 1, 3), (7, 2, 3)]


def _check(result, want, base, m_min, m_max):
    g, d = want
    assert (result.g, result.d) == (g, d), (base, m_min, m_max, result.method)
    assert result.objective_fraction == oracle.sequence_objective(base, d, m_min, m_max)
    assert result.d == oracle.sequence_d(base, result.g, m_min, m_max)


def test_table_1_first_approach():
    result = r1.sequence_search(3, 7, m_min=2, method="initial", initial=(1, 3))
    assert result.g == (82, 129)
    assert result.d == [9, 25, 34, 229, 745, 1033] and sum(result.d) == 2075


def test_table_1_second_approach():
    result = r1.sequence_search(3, 7, m_min=1, method="restricted")
    assert result.g == (47, 19)
    assert result.d[1:] == [5, 26, 65, 113, 701, 2117] and sum(result.d[1:]) == 3027


def test_table_1_second_approach_reaches_the_mmd_at_m_3():
    # The paper: "for m = 3 the lattice of L(47,19) achieves the largest possible minimum distance".
    assert oracle.sequence_d(3, (47, 19), 3, 3)[0] == oracle.exhaustive(27)[1]


@pytest.mark.parametrize("base,m_min,m_max", CASES)
def test_initial_equals_oracle(base, m_min, m_max):
    _check(r1.sequence_search(base, m_max, m_min=m_min, method="initial"),
           oracle.sequence_initial(base, m_min, m_max), base, m_min, m_max)


@pytest.mark.parametrize("base,m_min,m_max", CASES)
def test_initial_with_a_given_generator_equals_oracle(base, m_min, m_max):
    _check(r1.sequence_search(base, m_max, m_min=m_min, method="initial", initial=(1, base - 1 or 1)),
           oracle.sequence_initial(base, m_min, m_max, (1, base - 1 or 1)), base, m_min, m_max)


@pytest.mark.parametrize("k", [6, 3])
@pytest.mark.parametrize("base,m_min,m_max", CASES + [(3, 1, 7), (2, 1, 12)])
def test_restricted_equals_oracle(base, m_min, m_max, k):
    _check(r1.sequence_search(base, m_max, m_min=m_min, method="restricted", k=k),
           oracle.sequence_restricted(base, m_min, m_max, k), base, m_min, m_max)


@pytest.mark.parametrize("base,m_min,m_max", [(2, 1, 6), (2, 1, 8), (3, 1, 5), (4, 1, 4), (5, 1, 3), (3, 2, 4)])
def test_exhaustive_equals_oracle(base, m_min, m_max):
    _check(r1.sequence_search(base, m_max, m_min=m_min, method="exhaustive"),
           oracle.sequence_exhaustive(base, m_min, m_max), base, m_min, m_max)


def test_exhaustive_is_never_worse_than_the_restricted_searches():
    for base, m_max in [(2, 7), (3, 5), (4, 4)]:
        best = r1.sequence_search(base, m_max, method="exhaustive").objective_fraction
        for method in ["restricted", "initial"]:
            assert r1.sequence_search(base, m_max, method=method).objective_fraction <= best


@pytest.mark.parametrize("base,m,g", [(2, 6, (1, 3)), (3, 4, (47, 19)), (3, 7, (82, 129)), (5, 3, (7, 11))])
def test_first_b_m_points_are_the_lattice(base, m, g):
    prefix = r1.sequence_points(base**m, base, g)
    lattice = r1.points(base**m, g)
    assert {tuple(p) for p in prefix.tolist()} == {tuple(p) for p in lattice.tolist()}
    assert len({tuple(p) for p in prefix.tolist()}) == base**m


@pytest.mark.parametrize("kwargs,name", [
    ({"base": 1, "m_max": 3}, "base"),
    ({"base": 3, "m_max": 0}, "m_max"),
    ({"base": 3, "m_max": 40}, "base"),       # 3^40 > 2^63 - 1
    ({"base": 3, "m_max": 5, "m_min": 6}, "m_min"),
    ({"base": 3, "m_max": 5, "method": "initial", "initial": (3, 6)}, "initial"),
    ({"base": 3, "m_max": 5, "method": "restricted", "initial": (1, 1)}, "initial"),
    ({"base": 3, "m_max": 5, "method": "ring"}, "method"),
])
def test_bad_sequence_parameters(kwargs, name):
    with pytest.raises(r1.ParameterError, match=name):
        r1.sequence_search(**kwargs)
