"""The issue's hard cases: tiny n, huge n, worst-case reductions, degenerate and bad input."""
import math
import random

import pytest

import rank1_lattice as r1
import oracle
from core_checks import assert_consistent

INT64_MAX = (1 << 63) - 1
ALL_METHODS = ["exact", "exhaustive", "korobov", "ring"]


def is_prime(n):
    """Deterministic Miller–Rabin for n < 3.3·10^24 (these bases)."""
    if n < 2:
        return False
    bases = (2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41)
    if n in bases:
        return True
    if any(n % p == 0 for p in bases):
        return False
    d, s = n - 1, 0
    while d % 2 == 0:
        d, s = d // 2, s + 1
    for a in bases:
        x = pow(a, d, n)
        if x in (1, n - 1):
            continue
        for _ in range(s - 1):
            x = x * x % n
            if x == n - 1:
                break
        else:
            return False
    return True


def primes_near(center, count):
    found, step = [], 0
    while len(found) < count:
        for n in (center - step, center + step):
            if 1 < n <= INT64_MAX and is_prime(n) and n not in found:
                found.append(n)
        step += 1
    return found


def _random_generators(n, count, seed):
    rng = random.Random(seed)
    while count:
        g = (rng.randrange(n), rng.randrange(n))
        if math.gcd(g[0], g[1], n) == 1:
            count -= 1
            yield g


# ----------------------------------------------------------------- tiny n
@pytest.mark.parametrize("aspect", [(1, 1), (3, 5), (1, 10**4)])
@pytest.mark.parametrize("n", [1, 2, 3])
def test_tiny_n_every_method_equals_oracle(n, aspect):
    answers = oracle.searches(n, aspect)
    for method in ALL_METHODS:
        want = answers["ring6" if method == "ring" else "exhaustive" if method == "exact" else method]
        if want is None:
            with pytest.raises(ValueError, match="k"):
                r1.search(n, method, aspect=aspect)
            continue
        got = r1.search(n, method, aspect=aspect)
        assert_consistent(got)
        assert (got.g, got.min_dist_sq) == want, (n, aspect, method)


def test_n_1_is_the_integer_lattice():
    # Every vector generates Z² (gcd with 1 is 1), (0, 0) included.
    for g in [(0, 0), (5, -3), (1, 0)]:
        result = r1.min_dist(1, g)
        assert result.min_dist_sq == 1 and abs(oracle.det(*result.basis)) == 1
    assert r1.search(1).g == (0, 0)


# ----------------------------------------------------------------- huge n
def may_overflow(n, aspect):
    """An unreduced basis vector's weighted norm, about max(X, Y)²·n², may exceed 127 bits.

    Only then may the core refuse with OverflowError: the Euclidean norm of
    every vector it needs is below 2n² < 2^127 for every n < 2^63.
    """
    return 2 * max(aspect) ** 2 * n * n >= 1 << 127


def exact_or_refused(n, g, aspect):
    try:
        result = r1.min_dist(n, g, aspect)
    except OverflowError as error:
        assert may_overflow(n, aspect), (n, g, aspect, error)
        assert "127 bits" in str(error) or "overflow" in str(error).lower()
        return None
    assert_consistent(result)
    return result


@pytest.mark.parametrize("center", [1 << 31, 1 << 61, INT64_MAX], ids=["2^31", "2^61", "2^63-1"])
def test_min_dist_of_primes_near_powers_of_two(center):
    for n in primes_near(center, 4):
        for aspect in [(1, 1), (3, 1), (1, 1000)]:
            for g in _random_generators(n, 25, n ^ aspect[1]):
                exact_or_refused(n, g, aspect)
        # (1, 1) is a lattice vector and (1, 0), (0, 1) are not: λ1² = 2.
        assert r1.min_dist(n, (1, 1)).min_dist_sq == 2


def test_largest_n_with_every_aspect_is_exact_or_refused_clearly():
    n = primes_near(INT64_MAX, 1)[0]
    for aspect in [(1, 1), (1 << 20, 1), (1 << 20, 1 << 20)]:
        for g in list(_random_generators(n, 10, 9)) + [(1, 12345678901234567)]:
            exact_or_refused(n, g, aspect)


def test_exact_search_at_2_31_minus_1():
    n = (1 << 31) - 1
    exact = r1.search(n)
    assert_consistent(exact)
    assert r1.search(n, "ring").min_dist_sq <= exact.min_dist_sq


def test_powers_of_two():
    for k in range(1, 63):
        n = 1 << k
        for g in _random_generators(n, 5, k):
            assert_consistent(r1.min_dist(n, g))
    for k in range(2, 13):
        n = 1 << k
        assert (r1.search(n).g, r1.search(n).min_dist_sq) == oracle.exhaustive(n)
    for k in range(13, 31):
        exact = r1.search(1 << k)
        assert_consistent(exact)
        assert r1.search(1 << k, "ring").min_dist_sq <= exact.min_dist_sq
        if k <= 18:
            assert r1.search(1 << k, "exhaustive").g == exact.g


def test_highly_composite_720720():
    n = 720720
    exact = r1.search(n)
    assert_consistent(exact)
    exhaustive = r1.search(n, "exhaustive")
    assert (exhaustive.g, exhaustive.min_dist_sq) == (exact.g, exact.min_dist_sq)
    assert r1.search(n, "korobov").min_dist_sq <= exact.min_dist_sq
    assert r1.search(n, "ring").min_dist_sq <= exact.min_dist_sq


def test_consecutive_fibonacci_numbers_take_the_longest_reductions():
    fib = [0, 1]
    while fib[-1] <= INT64_MAX:
        fib.append(fib[-1] + fib[-2])
    for k in range(2, len(fib) - 1):
        n, g = fib[k + 1], (1, fib[k])
        if n > INT64_MAX:
            break
        for aspect in [(1, 1), (2, 1)]:
            assert_consistent(r1.min_dist(n, g, aspect))
    assert k >= 90


# ----------------------------------------------------------------- bad input
@pytest.mark.parametrize("n,g", [(12, (2, 4)), (12, (3, 6)), (9, (0, 3)), (5, (0, 0)), (10**12, (10, 20))])
def test_generators_with_gcd_above_1_are_rejected(n, g):
    with pytest.raises(r1.ParameterError, match="gcd"):
        r1.min_dist(n, g)
    with pytest.raises(r1.ParameterError, match="gcd"):
        r1.points(n, g)


def test_zero_components_are_fine_when_the_gcd_is_1():
    assert r1.min_dist(7, (0, 1)).min_dist_sq == 1
    assert r1.min_dist(100, (0, 1), (1, 10**4)).min_dist_sq == 1 ** 2 * 100 ** 2  # (n, 0) beats (0, 1)·10^4
    assert r1.min_dist(10**6, (0, 1), (1, 10**4)).min_dist_sq == 10**8


@pytest.mark.parametrize("aspect", [(1, 10**4), (10**4, 1), (1, 1000), (10**4, 3)])
def test_extreme_aspect_ratios_equal_the_oracle(aspect):
    for n in list(range(1, 40)) + [97, 128, 210]:
        want = oracle.searches(n, aspect)
        for method in ["exact", "exhaustive", "korobov"]:
            got = r1.search(n, method, aspect=aspect)
            assert_consistent(got)
            assert (got.g, got.min_dist_sq) == want["exhaustive" if method == "exact" else method], (n, method)
        if want["ring6"] is None:
            with pytest.raises(ValueError, match="k"):
                r1.search(n, "ring", aspect=aspect)
        else:
            assert (r1.search(n, "ring", aspect=aspect).g, r1.search(n, "ring", aspect=aspect).min_dist_sq) == want["ring6"]


@pytest.mark.parametrize("bad", [0, -1, INT64_MAX + 1, 1 << 64, 2.0, "5", True, None])
def test_n_outside_the_signed_64_bit_range_is_a_parameter_error(bad):
    for call in [lambda: r1.min_dist(bad, (1, 1)), lambda: r1.search(bad),
                 lambda: r1.points(bad, (1, 1)), lambda: r1.hexagonal_bound_sq(bad)]:
        with pytest.raises(r1.ParameterError, match="n"):
            call()


@pytest.mark.parametrize("g", [(INT64_MAX + 1, 1), (1, -(1 << 64)), (1,), (1, 2, 3), "ab", (1.5, 2)])
def test_generators_that_are_not_two_64_bit_integers_are_rejected(g):
    with pytest.raises(r1.ParameterError, match="g"):
        r1.min_dist(101, g)


@pytest.mark.parametrize("aspect", [(0, 1), (1, -2), (1, (1 << 20) + 1), (1,), (1.0, 2)])
def test_bad_aspects_are_rejected(aspect):
    with pytest.raises(r1.ParameterError, match="aspect"):
        r1.search(100, aspect=aspect)


@pytest.mark.parametrize("kwargs", [{"method": "fast"}, {"method": "ring", "k": 0}, {"method": "ring", "k": -3}])
def test_bad_search_parameters_are_rejected(kwargs):
    with pytest.raises(r1.ParameterError, match="method|k"):
        r1.search(100, **kwargs)
