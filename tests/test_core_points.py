"""Point sets: exact coordinates, dtypes, and refusals that come before any allocation."""
import tracemalloc
from fractions import Fraction

import numpy as np
import pytest

import rank1_lattice as r1
import oracle


@pytest.mark.parametrize("n,g", [(1, (0, 0)), (2, (1, 1)), (56, (4, 7)), (1000, (1, 999)),
                                 (4099, (-3, 10**9)), (65536, (1, 27965))])
def test_lattice_points_are_the_exactly_rounded_fractions(n, g):
    got = r1.points(n, g)
    assert got.dtype == np.float64 and got.shape == (n, 2)
    want = np.array([[float(x), float(y)] for x, y in oracle.lattice_points(n, g)])
    assert np.array_equal(got, want)
    got32 = r1.points(n, g, np.float32)
    assert got32.dtype == np.float32 and np.array_equal(got32, want.astype(np.float32))


def test_points_are_distinct_and_in_the_unit_square():
    for n, g in [(2**20, (1, 386411)), (999983, (1, 2))]:
        got = r1.points(n, g)
        assert got.min() >= 0 and got.max() < 1
        assert len(np.unique(got[:, 0] * n + got[:, 1])) == n  # exact: both coordinates are k/n


def test_float32_up_to_2_24_keeps_points_distinct():
    n = 1 << 24
    got = r1.points(n, (1, 5), np.float32)
    assert np.array_equal(np.sort(got[:, 0]), np.arange(n, dtype=np.float64).astype(np.float32) / np.float32(n))


@pytest.mark.parametrize("n", [(1 << 24) + 1, 1 << 40, (1 << 63) - 1])
def test_float32_above_2_24_is_refused_before_allocating(n):
    tracemalloc.start()
    try:
        with pytest.raises(r1.ParameterError, match="float32") as error:
            r1.points(n, (1, 3), np.float32)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert not isinstance(error.value, r1.BudgetError)
    assert peak < 1 << 20


def test_huge_point_sets_hit_the_memory_budget_not_the_allocator():
    with pytest.raises(r1.BudgetError):
        r1.points((1 << 62) + 1, (1, 3))


@pytest.mark.parametrize("dtype", [np.int64, np.float16, "complex128"])
def test_other_dtypes_are_refused(dtype):
    with pytest.raises(r1.ParameterError, match="dtype"):
        r1.points(16, (1, 3), dtype)


@pytest.mark.parametrize("count,base,g", [(0, 2, (1, 3)), (1, 2, (1, 3)), (100, 2, (1, 3)), (243, 3, (47, 19)),
                                          (500, 3, (82, 129)), (2187, 3, (82, 129)), (6561, 3, (47, 19)),
                                          (126, 5, (7, 11)), (1000, 7, (3, 100)), (5000, 2, (1, 1357))])
def test_sequence_points_are_the_exact_radical_inverse_points(count, base, g):
    got = r1.sequence_points(count, base, g)
    assert got.shape == (count, 2) and got.dtype == np.float64
    want = np.array([[float(x), float(y)] for x, y in oracle.sequence_points(count, base, g)]).reshape(count, 2)
    assert np.array_equal(got, want)


def test_sequence_points_float32_and_refusal():
    assert np.array_equal(r1.sequence_points(81, 3, (47, 19), np.float32),
                          r1.sequence_points(81, 3, (47, 19)).astype(np.float32))
    with pytest.raises(r1.ParameterError, match="float32"):
        r1.sequence_points(3**16, 3, (47, 19), np.float32)  # 3^16 > 2^24


@pytest.mark.parametrize("kwargs,name", [({"count": -1, "base": 2, "g": (1, 3)}, "count"),
                                         ({"count": 10, "base": 1, "g": (1, 3)}, "base"),
                                         ({"count": 10, "base": 3, "g": (3, 6)}, "gcd")])
def test_bad_sequence_point_parameters(kwargs, name):
    with pytest.raises(r1.ParameterError, match=name):
        r1.sequence_points(**kwargs)


@pytest.mark.parametrize("base, g", [(2 ** 62 + 1, (2 ** 62, 1)), (3 ** 39, (5, 7)), (7 ** 22, (3, 1))])
def test_sequence_points_beyond_2_53_are_correctly_rounded(base, g):
    # b^M > 2^53: the core compares the long double quotient's neighbours exactly.
    # The API caps base at 2^31 (so this needs millions of points there); the
    # module itself takes any base, which keeps the test small.
    import rank1_lattice_core
    count = 2000
    got = np.empty((count, 2))
    rank1_lattice_core.fill_sequence_points(base, g[0], g[1], got)
    digits, scale = 1, base
    while scale < count:
        digits, scale = digits + 1, scale * base
    for i in range(count):
        rev, k = 0, i
        for _ in range(digits):
            rev, k = rev * base + k % base, k // base
        want = [float(Fraction(rev * gj % scale, scale)) for gj in g]
        assert list(got[i]) == want, i


# Blocks: the C fills take a first row, so long fills report progress and stop
# between blocks; a block must equal the same rows of one whole fill.
@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_lattice_blocks_equal_the_whole_fill(dtype):
    import rank1_lattice_core as c
    n, g = 10007, (1, 3001)
    whole = np.empty((n, 2), dtype)
    c.fill_points(n, g[0], g[1], whole)
    for first, rows in [(0, 1), (1, 10), (4999, 3000), (n - 1, 1), (n, 0), (123, n - 123)]:
        block = np.empty((rows, 2), dtype)
        c.fill_points(n, g[0], g[1], block, first)
        assert np.array_equal(block, whole[first:first + rows]), (first, rows)


@pytest.mark.parametrize("base, g, dtype", [(2, (1, 3), np.float64), (3, (1, 7), np.float32), (10, (3, 7), np.float64),
                                            (2 ** 40 + 15, (1, 2 ** 39), np.float64)])
def test_sequence_blocks_equal_the_whole_fill(base, g, dtype):
    import rank1_lattice_core as c
    count = 3000
    whole = np.empty((count, 2), dtype)
    c.fill_sequence_points(base, g[0], g[1], whole)
    # a block's own M is smaller than the whole fill's where first + rows is small
    for first, rows in [(0, 5), (1, 1), (7, 20), (base - 1 if base < count else 2, 40), (2187, 813)]:
        block = np.empty((rows, 2), dtype)
        c.fill_sequence_points(base, g[0], g[1], block, first)
        assert np.array_equal(block, whole[first:first + rows]), (first, rows)


def test_sequence_block_far_out_is_the_radical_inverse_point():
    import rank1_lattice_core as c
    base, g, first = 3, (1, 7), 3 ** 30 + 12345
    block = np.empty((3, 2))
    c.fill_sequence_points(base, g[0], g[1], block, first)
    for row, i in enumerate(range(first, first + 3)):
        digits, k, rev = 0, i, 0
        while base ** digits <= i:
            digits += 1
        for _ in range(digits):
            rev, k = rev * base + k % base, k // base
        scale = base ** digits
        assert tuple(block[row]) == (float(Fraction(rev * g[0] % scale, scale)), float(Fraction(rev * g[1] % scale, scale)))


@pytest.mark.parametrize("call", [
    lambda c: c.fill_points(10, 1, 3, np.empty((5, 2)), 6),       # first + rows > n
    lambda c: c.fill_points(10, 1, 3, np.empty((1, 2)), -1 - 1),  # first < 0
    lambda c: c.fill_points(10, 1, 3, np.empty((1, 2)), 11),      # first > n
    lambda c: c.fill_sequence_points(3, 1, 1, np.empty((1, 2)), -5),
    lambda c: c.fill_sequence_points(3, 1, 1, np.empty((2, 2)), 2 ** 63 - 1),
], ids=["past-n", "negative", "beyond-n", "sequence-negative", "sequence-overflow"])
def test_bad_blocks_are_refused(call):
    import rank1_lattice_core as c
    with pytest.raises(ValueError, match="first"):
        call(c)


def test_point_fills_report_progress_and_stop_on_cancel(monkeypatch):
    import rank1_lattice.core as core
    monkeypatch.setattr(core, "POINT_BLOCK", 1000)
    control = r1.Control()
    got = r1.points(10007, (1, 3001), control=control)
    assert (control.done, control.total) == (10007, 10007) and np.array_equal(got, r1.points(10007, (1, 3001)))
    got = r1.sequence_points(2500, 3, (1, 7), control=control)
    assert (control.done, control.total) == (2500, 2500)
    assert np.array_equal(got, r1.sequence_points(2500, 3, (1, 7)))
    control = r1.Control()
    control.cancel()
    with pytest.raises(r1.Cancelled):
        r1.points(10007, (1, 3001), control=control)
