"""Checks shared by the core tests: a result is judged by the oracle alone."""
import oracle


def assert_consistent(result):
    """The result's basis is a reduced basis of Λ(n, g) and λ1² is its first vector's norm.

    The reduced basis is not unique, so the invariants are tested rather
    than the vectors: det = ±n, the basis spans Λ(n, g), it is reduced, and
    λ1² agrees with the oracle's own reduction of g.
    """
    n, g, aspect = result.n, result.g, result.aspect
    b1, b2 = result.basis
    assert oracle.is_generator(n, g), result
    assert abs(oracle.det(b1, b2)) == n, result
    assert oracle.same_lattice(n, (b1, b2), g), result
    assert oracle.is_reduced(b1, b2, aspect), result
    assert result.min_dist_sq == oracle.norm2(b1, aspect) == oracle.min_dist_sq(n, g, aspect), result
    assert result.min_dist_sq <= oracle.hexagonal_bound_sq(n, aspect), result


def describe(n, aspect, method, got, want):
    return f"n={n} aspect={aspect} method={method}: core {got}, oracle {want}"
