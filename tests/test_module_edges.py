"""The CPython module's own argument checks (module.c), below the Python API.

Whatever a caller passes straight to rank1_lattice_core -- integers past
int64, wrong buffers (dtype, size, read-only, strided), wrong control
blocks, NaN -- is an exception, never a crash or a write out of bounds.
`make sanitize` runs this file under AddressSanitizer too.
"""
import math
import threading

import numpy as np
import pytest

import rank1_lattice_core as c

INT64_MAX = (1 << 63) - 1
ERRORS = (TypeError, ValueError, OverflowError, BufferError)


@pytest.mark.parametrize("n", [0, -1, -(1 << 63), 1 << 63, 1 << 64])
def test_n_out_of_range_everywhere(n):
    for call in (lambda: c.hexagonal_bound_sq(n, 1, 1), lambda: c.min_dist(n, 1, 1, 1, 1),
                 lambda: c.search(n, "exact", 0, 1, 1, None),
                 lambda: c.anisotropic_search(n, 1.0, 0.0, 0.5, 1, 1, "fast", None),
                 lambda: c.fill_points(n, 1, 1, np.empty((1, 2)))):
        with pytest.raises(ERRORS):
            call()


@pytest.mark.parametrize("x, y", [(0, 1), (1, 0), (-1, 1), ((1 << 20) + 1, 1), (1, 1 << 63)])
def test_aspect_out_of_range(x, y):
    with pytest.raises(ERRORS):
        c.min_dist(10, 1, 3, x, y)
    with pytest.raises(ERRORS):
        c.search(10, "exact", 0, x, y, None)


@pytest.mark.parametrize("method", ["", "EXACT", "exact\0", "bogus", None, 1])
def test_unknown_method(method):
    with pytest.raises(ERRORS):
        c.search(10, method, 6, 1, 1, None)


@pytest.mark.parametrize("control", [
    np.zeros(2, np.int64),                 # too short
    np.zeros(3, np.int32),                 # wrong item size
    np.zeros(3, np.float64),               # wrong type
    np.zeros(6, np.int64)[::2],            # strided
    b"\0" * 24,                            # read-only
    "control", 3,
], ids=["short", "int32", "float64", "strided", "readonly", "str", "int"])
def test_bad_control_blocks(control):
    with pytest.raises(ERRORS):
        c.search(1000, "exhaustive", 0, 1, 1, control)


def test_read_only_control_array():
    control = np.zeros(3, np.int64)
    control.flags.writeable = False
    with pytest.raises(ERRORS):
        c.search(1000, "exhaustive", 0, 1, 1, control)


@pytest.mark.parametrize("out", [
    np.empty((9, 2)),                      # rows != n
    np.empty((10, 3)),                     # 30 items: not (n, 2)
    np.empty((10, 2), np.float16),
    np.empty((10, 2), np.int64),
    np.empty((20, 2))[::2],                # strided
    np.empty((2, 10)).T,                   # Fortran order
    b"\0" * 160,                           # read-only bytes
], ids=["rows", "shape", "float16", "int64", "strided", "fortran", "readonly"])
def test_bad_point_buffers(out):
    with pytest.raises(ERRORS):
        c.fill_points(10, 1, 3, out)


def test_point_buffers_are_filled_exactly_to_their_end():
    # a guard element after the buffer must stay untouched
    backing = np.full((11, 2), 7.0)
    c.fill_points(10, 1, 3, backing[:10])
    assert (backing[10] == 7.0).all()
    backing = np.full((6, 2), 7.0)
    c.fill_sequence_points(3, 1, 1, backing[:5])
    assert (backing[5] == 7.0).all()
    c.fill_sequence_points(3, 1, 1, np.empty((0, 2)))     # zero points: nothing to do


@pytest.mark.parametrize("base, g, dtype", [(1, (1, 1), np.float64), (0, (1, 1), np.float64),
                                            (3, (3, 3), np.float64), ((1 << 24) + 1, (1, 1), np.float32),
                                            (1 << 63, (1, 1), np.float64)])
def test_bad_sequence_points(base, g, dtype):
    with pytest.raises(ERRORS):
        c.fill_sequence_points(base, g[0], g[1], np.empty((4, 2), dtype))


def test_float32_points_beyond_2_24_refused_before_any_write():
    out = np.empty(((1 << 24) + 1, 2), np.float32)
    with pytest.raises(ValueError):
        c.fill_points((1 << 24) + 1, 1, 3, out)


@pytest.mark.parametrize("width", [math.nan, math.inf, -0.1, 1.5])
def test_anisotropic_bad_width(width):
    with pytest.raises(ERRORS):
        c.anisotropic_search(10, 1.0, 0.0, width, 1, 1, "fast", None)


@pytest.mark.parametrize("d", [(0.0, 0.0), (math.nan, 1.0), (1.0, math.inf)])
def test_anisotropic_bad_direction(d):
    with pytest.raises(ERRORS):
        c.anisotropic_search(10, d[0], d[1], 0.5, 1, 1, "fast", None)


@pytest.mark.parametrize("d", [(5e-324, 5e-324), (1e308, 1e308), (-1e-310, 3e-320)])
def test_anisotropic_extreme_directions_give_a_similarity_in_0_1(d):
    """Only d's direction matters: subnormal or huge components keep |cos| in [0, 1]."""
    g1, g2, sq, basis, omega, w_l, similarity = c.anisotropic_search(7, d[0], d[1], 0.0, 1, 1, "fast", None)
    assert 0.0 <= similarity <= 1.0
    p, q = omega
    expect = abs(d[0] / max(abs(d[0]), abs(d[1])) * p + d[1] / max(abs(d[0]), abs(d[1])) * q)
    expect /= math.hypot(d[0] / max(abs(d[0]), abs(d[1])), d[1] / max(abs(d[0]), abs(d[1]))) * math.hypot(p, q)
    assert similarity == pytest.approx(expect, abs=1e-12)


@pytest.mark.parametrize("args", [
    (1, 0, 5, "restricted", 6, False, 0, 0),          # base 1
    (3, 0, 0, "restricted", 6, False, 0, 0),          # m_max 0
    (3, 5, 4, "restricted", 6, False, 0, 0),          # m_min > m_max
    (3, 0, 63, "restricted", 6, False, 0, 0),         # m_max 63
    (3, 0, 40, "restricted", 6, False, 0, 0),         # 3^40 > 2^63
    (3, 1, 4, "restricted", 0, False, 0, 0),          # k 0
    (3, 1, 4, "bogus", 6, False, 0, 0),
])
def test_bad_sequence_arguments(args):
    with pytest.raises(ERRORS):
        c.sequence_search(*args, None)


def test_hexagonal_bound_at_the_top_of_the_range_is_exact_and_quick():
    """n = 2^63 - 1 with aspect 2^20:2^20 used to step ~2^40 times (found by the fuzzer)."""
    n, x, y = INT64_MAX, 1 << 20, 1 << 20
    outcome = []
    worker = threading.Thread(target=lambda: outcome.append(c.hexagonal_bound_sq(n, x, y)), daemon=True)
    worker.start()
    worker.join(60)      # a core without the fix would run for hours: fail, don't hang
    assert outcome, "hexagonal_bound_sq(2^63-1, 2^20, 2^20) did not return within 60 s"
    bound = outcome[0]
    k = 2 * n * x * y
    assert 3 * bound * bound <= k * k < 3 * (bound + 1) ** 2


def test_keywords_name_every_argument():
    """The module parses keywords (positional calls stay as they were)."""
    by_position = c.search(100, "exact", 0, 1, 1, None)
    assert c.search(n=100, method="exact", k=0, x=1, y=1, control=None) == by_position
    assert c.min_dist(n=100, g1=1, g2=by_position[1], x=1, y=1) == c.min_dist(100, 1, by_position[1], 1, 1)
    out = np.empty((5, 2))
    c.fill_sequence_points(base=3, g1=1, g2=1, out=out, first=0)
    with pytest.raises(TypeError):
        c.search(100, "exact", 0, 1, 1, None, bogus=1)
    with pytest.raises(TypeError):
        c.search(100, "exact", 0, 1, 1, None, n=100)     # n twice


@pytest.mark.parametrize("call, message", [
    (lambda: c.min_dist(0, 1, 1, 1, 1), r"min_dist: invalid arguments \(n >= 1\)"),
    (lambda: c.search(10, "ring", (1 << 20) + 1, 1, 1, None), r"k must be in 1\.\.1048576"),
    (lambda: c.sequence_search(3, 0, 0, "restricted", 6, False, 0, 0, None), r"m_max must be in 1\.\.62"),
    (lambda: c.min_dist(10, 1, 3, 0, 1), r"aspect x, y must each be in 1\.\.1048576, got 0, 1"),
    (lambda: c.dart_throw(np.zeros(6), np.arange(2), 0.0, np.zeros(2, bool)), r"dart_throw: radius must be finite and > 0"),
    (lambda: c.dart_throw(np.zeros(6), np.array([2]), 1.0, np.zeros(2, bool)), r"every visit in 0\.\.1"),
    (lambda: c.dart_throw(np.zeros(5), np.arange(1), 1.0, np.zeros(1, bool)), r"positions must hold count x 3 coordinates, got 5"),
    (lambda: c.dart_throw(np.zeros(6), np.arange(2), 1.0, np.zeros(3, bool)), r"taken must have count = 2 items, got 3"),
    (lambda: c.uv_locate(np.zeros(6), np.zeros(4, np.int64), 0, 1, np.zeros(4), np.zeros(2), 0.0, np.zeros(1, np.int64),
                         np.zeros(3)), r"uv_locate: the grid must have 1\.\.2\^26 cells \(got 0 x 1\)"),
    (lambda: c.uv_locate(np.zeros(6), np.array([0, 0, 1, 0]), 1, 1, np.zeros(4), np.zeros(2), 0.0, np.zeros(1, np.int64),
                         np.zeros(3)), r"every triangle's cells inside it"),
    (lambda: c.uv_locate(np.zeros(6), np.zeros(4, np.int64), 1, 1, np.zeros(4), np.zeros(2), -1.0, np.zeros(1, np.int64),
                         np.zeros(3)), r"a finite tolerance >= 0"),
    (lambda: c.uv_locate(np.zeros(5), np.zeros(4, np.int64), 1, 1, np.zeros(4), np.zeros(2), 0.0, np.zeros(1, np.int64),
                         np.zeros(3)), r"params must hold 6 and cells 4 items per triangle \(5 and 4 items\)"),
    (lambda: c.uv_locate(np.zeros(6), np.zeros(4, np.int64), 1, 1, np.zeros(4), np.zeros(2), 0.0, np.zeros(1, np.int64),
                         np.zeros(2)), r"queries 2 and bary 3 per found item \(2, 2 and 1\)"),
    (lambda: c.spatial_order(np.zeros(6), 0, np.zeros(2, np.int64)), r"spatial_order: bits must be in 1\.\.21 \(got 0\)"),
    (lambda: c.spatial_order(np.array([0, 0, np.inf]), 4, np.zeros(1, np.int64)), r"every coordinate and each axis.s extent finite"),
    (lambda: c.spatial_order(np.zeros(5), 4, np.zeros(2, np.int64)), r"points must hold 3 coordinates per order item \(5 for 2\)"),
    (lambda: c.area_place(np.ones(2), np.ones(2), np.arange(2), 2, np.zeros(18), np.zeros(2), np.zeros(1, np.int64),
                          np.zeros(3)), r"area_place: there must be a triangle, last \(2\) in 0\.\.1 with area > 0"),
    (lambda: c.area_place(np.ones(2), np.ones(2), np.array([0, 5]), 1, np.zeros(18), np.zeros(2), np.zeros(1, np.int64),
                          np.zeros(3)), r"every order item in 0\.\.1"),
    (lambda: c.area_place(np.ones(2), np.ones(2), np.arange(2), 1, np.zeros(17), np.zeros(2), np.zeros(1, np.int64),
                          np.zeros(3)), r"corners 9 items per cumulative item \(2, 2 and 17 for 2\)"),
    (lambda: c.area_place(np.ones(2), np.ones(2), np.arange(2), 1, np.zeros(18), np.zeros(2), np.zeros(1, np.int64),
                          np.zeros(3), np.zeros(2)), r"points 2, bary 3 and xyz 3 per triangle item \(2, 3 and 2 for 1\)"),
    (lambda: c.tile_place(np.zeros(9), np.array([1]), np.zeros(6), np.eye(2).ravel(), 1e-9, 0, np.zeros(1, np.int64),
                          None, None, None), r"tile_place: every chart item must be in 0\.\.0"),
    (lambda: c.tile_place(np.zeros(9), np.zeros(1, np.int64), np.zeros(6), np.eye(2).ravel(), 1.5, 0,
                          np.zeros(1, np.int64), None, None, None), r"the tolerance in \[0, 1\)"),
    (lambda: c.tile_place(np.zeros(8), np.zeros(1, np.int64), np.zeros(6), np.eye(2).ravel(), 0.0, 0,
                          np.zeros(1, np.int64), None, None, None), r"corners must hold 9 items per chart item \(8 for 1\)"),
    (lambda: c.tile_place(np.zeros(9), np.zeros(1, np.int64), np.zeros(6), np.eye(2).ravel(), 0.0, 0, None,
                          np.zeros(1, np.int64), np.zeros(3), np.zeros(2)), r"bary and xyz 3 per triangle item \(3 and 2 for 1\)"),
    (lambda: c.tile_place(np.zeros(9), np.zeros(1, np.int64), np.zeros(6), np.eye(2).ravel(), 0.0, 0, None,
                          np.zeros(1, np.int64), np.zeros(3), np.zeros(3)), r"the output exactly as long as the points"),
])
def test_direct_callers_are_told_the_rules(call, message):
    """Below the Python API, the library's refusals name the rules."""
    with pytest.raises(ValueError, match=message):
        call()


def test_cancelled_is_the_module_state_exception():
    control = np.zeros(3, np.int64)
    control[0] = 1
    with pytest.raises(c.Cancelled):
        c.search(1 << 22, "korobov", 0, 1, 1, control)
