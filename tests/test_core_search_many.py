"""The batch exact search's shared table (core_c/src/batch_exact.c,
docs/speed.md#the-batch-search): search_many equals search item by item
(and the oracle on small n), the table's test equals the plain code's
decision vector by vector, the table answers the batches it is built for,
and the per-n search takes over above it."""
import array
import copy
import pickle
import random

import pytest

import rank1_lattice as r1
import rank1_lattice_core as core
from rank1_lattice import Control

import oracle

ASPECTS = [(1, 1), (2, 1), (1, 3), (3, 2), (1, 7)]


def _fields(result):
    return (result.n, result.g, result.min_dist_sq, result.basis, result.aspect, result.method, result.k)


def _assert_equals_search(ns, aspect=(1, 1), threads=1):
    many = r1.search_many(ns, aspect=aspect, threads=threads)
    assert len(many) == len(ns)
    for n, got in zip(ns, many):
        assert type(got) is r1.SearchResult
        assert _fields(got) == _fields(r1.search(n, aspect=aspect, threads=1)), (n, aspect)
        assert got.seconds >= 0.0


def _table_check(ns, depth, aspect=(1, 1), checks=None):
    """The table of batch ns; its first `checks` n (all by default) checked."""
    items = array.array("q", ns)
    return core._exact_table_check(items, len(items), len(items) if checks is None else checks, depth, *aspect)


def test_every_n_up_to_5000_equals_search():
    _assert_equals_search(list(range(1, 5001)))


@pytest.mark.parametrize("aspect", ASPECTS[1:])
def test_weighted_aspects_equal_search(aspect):
    _assert_equals_search(list(range(1, 1501)), aspect)


def test_equal_aspect_sides_fold_into_the_octant():
    _assert_equals_search(list(range(1, 800)), (2, 2))


def test_small_n_equal_the_oracle():
    for got in r1.search_many(range(4, 200)):
        assert (got.g, got.min_dist_sq) == oracle.exhaustive(got.n), got.n
    for got in r1.search_many(range(4, 60), aspect=(3, 2)):
        assert (got.g, got.min_dist_sq) == oracle.exhaustive(got.n, (3, 2)), got.n


@pytest.mark.parametrize("aspect", ASPECTS)
def test_the_table_answers_its_batch_and_its_test_is_the_plain_codes(aspect):
    """Every vector a walk can meet (the first 250 below each bound), the
    table's test against r1_lattices_with_shortest: no disagreement, and
    the table answered every n (so the equality tests above ran on it)."""
    ns = list(range(1, 2500))
    entries, answered, checked, accepted, wrong = _table_check(ns, 250, aspect)
    assert entries > 0 and answered == len(ns)
    assert wrong == 0 and 0 < accepted < checked


def test_the_test_holds_deep_below_the_bound_too():
    """Down to the bottom of the table, where most vectors are accepted and
    non-primitive vectors with h | n are common."""
    deep = [720, 840, 1260, 2310, 2520, 4096, 5040, 4999]
    entries, answered, checked, accepted, wrong = _table_check(deep + list(range(1, 5041)), 1 << 30,
                                                                checks=len(deep))
    assert wrong == 0 and checked > 10000 and accepted > checked // 4


def test_random_n_up_to_the_table_limit():
    """Enough n up to 2^22 that the table (about 1.9 million vectors) pays."""
    rng = random.Random(13)
    ns = [rng.randrange(4, 1 << 22) for _ in range(8000)]
    entries, answered, checked, accepted, wrong = _table_check(ns, 120, checks=800)
    assert entries > 10**6 and answered == 800 and wrong == 0 and accepted > 0
    many = r1.search_many(ns, threads=2)
    assert [got.n for got in many] == ns
    for got in many[:200] + many[-50:]:
        assert _fields(got) == _fields(r1.search(got.n, threads=1)), got.n


def test_a_range_high_up_uses_a_thin_table():
    ns = list(range(10**6, 10**6 + 1000))
    entries, answered, _, _, wrong = _table_check(ns, 200)
    assert 0 < entries < 10**5 and answered == len(ns) and wrong == 0
    _assert_equals_search(ns)


@pytest.mark.parametrize("aspect", [(1, 1), (3, 2)])
def test_threads_do_not_change_the_batch(aspect):
    ns = list(range(3, 3000, 2))
    one = r1.search_many(ns, aspect=aspect, threads=1)
    two = r1.search_many(ns, aspect=aspect, threads=2)
    assert [_fields(r) for r in one] == [_fields(r) for r in two]


def test_mixed_batches_search_n_above_the_table_per_n():
    """n whose bound is above 2^32 are not in the table: the per-n search
    answers them in place, in the batch's order."""
    big = [2**33 + 1, 10**12 + 39, 2**40]
    ns = [5, big[0], 6, 7, big[1], *range(100, 400), big[2], 8]
    many = r1.search_many(ns, threads=2)
    assert [r.n for r in many] == ns
    for n, got in zip(ns, many):
        assert _fields(got) == _fields(r1.search(n, threads=1)), n


def test_a_batch_too_small_for_a_table_is_searched_per_n():
    assert _table_check([10**6], 10) == (0, 0, 0, 0, 0)
    assert _table_check([4, 4_000_000], 10) == (0, 0, 0, 0, 0)
    _assert_equals_search([10**6, 4, 4_000_000])


def test_repeated_and_unsorted_n():
    ns = [97, 4, 97, 1, 2, 3, 4000, 97, 5]
    _assert_equals_search(ns)


def test_empty_batch():
    assert r1.search_many([]) == []
    assert r1.search_many(range(0)) == []


def test_results_are_frozen_records():
    got = r1.search_many([56])[0]
    assert repr(got).startswith("SearchResult(n=56, g=")
    with pytest.raises(AttributeError):
        got.n = 57
    want = r1.search(56)
    assert got.min_dist == want.min_dist and got.bound_ratio == want.bound_ratio


def test_batch_records_copy_pickle_and_hash_like_the_per_call_ones():
    """The records are slotted (no __dict__); the C core sets the slots
    through their descriptors, copy and pickle rebuild through __init__."""
    got, want = r1.search_many([56, 101]), [r1.search(56), r1.search(101)]
    for record, plain in zip(got, want):
        assert not hasattr(record, "__dict__")
        for name in ("n", "g", "min_dist_sq", "basis", "aspect", "method", "k"):
            assert getattr(record, name) == getattr(plain, name)
        assert copy.copy(record) == record and copy.deepcopy(record) == record
        assert pickle.loads(pickle.dumps(record)) == record
        assert hash(copy.copy(record)) == hash(record)
        with pytest.raises(AttributeError):
            record.extra = 1


def test_cancel_stops_the_batch_and_progress_counts_items():
    control = Control()
    control.cancel()
    with pytest.raises(r1.Cancelled):
        r1.search_many(range(4, 50000), control=control)
    control = Control()
    r1.search_many(range(4, 5000), control=control, threads=2)
    assert control.total == 4996 and control.done == 4996


@pytest.mark.parametrize("ns, message", [
    ([5, 0, 7], r"ns\[1\] must be an integer in 1\.\."),
    ([5, -3], r"ns\[1\] must be an integer in 1\.\."),
    ([5, 2**63], r"ns\[1\] must be an integer in 1\.\."),
    ([5, 7.0], r"ns\[1\] must be an integer"),
    ([True, 5], r"ns\[0\] must be an integer"),
    (["9"], r"ns\[0\] must be an integer"),
    (range(3, -2, -1), r"ns\[3\] must be an integer in 1\.\."),
    (range(2**63 - 2, 2**63 + 1), r"ns\[2\] must be an integer in 1\.\."),
])
def test_bad_n_is_named_by_its_index(ns, message):
    with pytest.raises(r1.ParameterError, match=message):
        r1.search_many(ns)


@pytest.mark.parametrize("kwargs, message", [
    (dict(method="fast"), r"method must be one of"),
    (dict(aspect=(0, 1)), r"aspect\[0\] must be an integer in 1\.\."),
    (dict(threads=0), r"threads must be an integer in 1\.\."),
])
def test_bad_options_are_named(kwargs, message):
    with pytest.raises(r1.ParameterError, match=message):
        r1.search_many([5, 6], **kwargs)


@pytest.mark.parametrize("ns", [range(4, 700), range(700, 4, -3), range(10**12, 10**12 + 40, 7),
                                range(9, 10), range(5, 5)])
def test_a_range_is_taken_as_its_items(ns):
    """A range goes to the C core as it is (the core writes its items): the same
    results as the list of its items, as records and as columns."""
    want = [_fields(r) for r in r1.search_many(list(ns))]
    assert [_fields(r) for r in r1.search_many(ns, threads=2)] == want
    columns = r1.search_many(ns, columns=True)
    assert columns.n.tolist() == list(ns)
    assert [_fields(columns[i]) for i in range(len(columns))] == want


def test_the_core_refuses_a_range_it_cannot_hold():
    names = ("n", "g", "min_dist_sq", "basis", "aspect", "method", "k", "seconds")
    out = (r1.SearchResult, names, (1, 1), "exact", None)
    with pytest.raises(OverflowError, match=r"n\[1\] does not fit in 64 bits"):
        core.search_many(range(2**62, 2**64, 2**62), 3, "exact", 0, 1, 1, 1, None, out)
    with pytest.raises(TypeError, match="n must be a range of 4 items, got 5"):
        core.search_many(range(5), 4, "exact", 0, 1, 1, 1, None, out)
    with pytest.raises(ValueError, match=r"n\[0\] must be in 1\.\."):
        core.search_many(range(-5, 0), 5, "exact", 0, 1, 1, 1, None, out)


def test_a_record_that_cannot_be_made_stops_the_batch_threads():
    """When the records cannot be made (a MemoryError, here a setter that
    raises), the error comes back and the search threads stop after their
    current chunks instead of searching every remaining n first."""
    made = []

    class Failing:
        def _set_n(self, value):
            made.append(value)
            if len(made) > 1500:
                raise MemoryError("no room for another record")
        n = property(None, _set_n)

    names = ("n", "g", "min_dist_sq", "basis", "aspect", "method", "k", "seconds")
    control = Control()
    ns = range(4, 400004)
    with pytest.raises(MemoryError, match="no room"):
        core.search_many(ns, len(ns), "exact", 0, 1, 1, 2, control.array, (Failing, names, (1, 1), "exact", None))
    assert len(made) == 1501
    assert control.done < len(ns) // 4     # searched: the chunks taken before the stop, not all 400000


def test_numpy_integers_and_generators_are_taken():
    np = pytest.importorskip("numpy")
    ns = np.arange(10, 40)
    assert [_fields(r) for r in r1.search_many(ns)] == [_fields(r1.search(int(n))) for n in ns]
    assert [r.n for r in r1.search_many(n for n in range(5, 9))] == [5, 6, 7, 8]


# ----------------------------------------------------------------- columns
@pytest.mark.parametrize("aspect, threads", [((1, 1), 1), ((1, 1), 2), ((3, 2), 2)])
def test_columns_hold_the_same_results(aspect, threads):
    np = pytest.importorskip("numpy")
    ns = list(range(1, 1200)) + [2**33 + 1]
    columns = r1.search_many(ns, aspect=aspect, threads=threads, columns=True)
    results = r1.search_many(ns, aspect=aspect, threads=1)
    assert len(columns) == len(ns) and columns.n.tolist() == ns
    assert columns.g.dtype == np.int64 and columns.g.shape == (len(ns), 2)
    assert columns.basis.shape == (len(ns), 2, 2) and columns.min_dist_sq.dtype == np.int64
    assert columns.seconds.dtype == np.float64 and (columns.seconds >= 0).all()
    for i, want in enumerate(results):
        assert _fields(columns[i]) == _fields(want), ns[i]
    assert columns.min_dist_sq.tolist() == [r.min_dist_sq for r in results]


def test_columns_go_to_python_ints_beyond_int64():
    ns = [2**44, 2**44 + 1]
    columns = r1.search_many(ns, "ring", aspect=(4096, 4096), columns=True)
    assert columns.min_dist_sq.dtype == object
    assert list(columns.min_dist_sq) == [r1.search(n, "ring", aspect=(4096, 4096)).min_dist_sq for n in ns]
    assert min(columns.min_dist_sq) > 2**63


def test_columns_of_an_empty_batch_and_other_methods():
    columns = r1.search_many([], columns=True)
    assert len(columns) == 0 and columns.g.shape == (0, 2)
    columns = r1.search_many(range(5, 60), "korobov", columns=True)
    assert [_fields(columns[i]) for i in range(len(columns))] == \
           [_fields(r1.search(n, "korobov")) for n in range(5, 60)]


def test_the_cpu_count_is_read_once():
    """os.cpu_count() reads /sys: search(n) with threads=None must not pay it per call."""
    import os
    from unittest import mock
    threads = r1.core.check_threads(None)
    with mock.patch.object(os, "cpu_count", side_effect=AssertionError("read again")):
        assert r1.core.check_threads(None) == threads
        r1.search(56)
    assert 1 <= threads <= r1.core.MAX_THREADS


def test_the_progress_count_ends_at_the_total_on_two_threads():
    """The threads report done items under one lock: the last report is the total."""
    np = pytest.importorskip("numpy")
    for _ in range(150):
        control = Control()
        r1.search_many(range(4, 3000), control=control, threads=2)
        assert (control.total, control.done) == (2996, 2996)
        control = Control()
        r1.min_dist_many(56, np.ones((3000, 2), dtype=np.int64), control=control, threads=2)
        assert (control.total, control.done) == (3000, 3000)
