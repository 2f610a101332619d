"""Long searches report progress and can be cancelled from another thread."""
import math
import threading
import time

import pytest

import rank1_lattice as r1


def _cancel_later(control, seconds):
    timer = threading.Timer(seconds, control.cancel)
    timer.start()
    return timer


@pytest.mark.parametrize("call", [
    lambda c: r1.search(1 << 50, "exact", control=c),
    lambda c: r1.search(1 << 50, "ring", control=c),
    lambda c: r1.search(10**9, "korobov", control=c),
    lambda c: r1.search(10**9, "exhaustive", control=c),
    lambda c: r1.anisotropic_search(10**9, 0.5, angle=10, method="exhaustive", control=c),
    lambda c: r1.sequence_search(2, 40, method="initial", control=c),
    lambda c: r1.search(8, "ring", k=1 << 20, control=c),
    lambda c: r1.sequence_search(2, 3, k=1 << 20, control=c),
], ids=["exact", "ring", "korobov", "exhaustive", "anisotropic", "sequence", "wide ring", "wide sequence ring"])
def test_a_cancelled_search_raises_cancelled_promptly(call):
    control = r1.Control()
    timer = _cancel_later(control, 0.2)
    start = time.process_time()  # CPU time: a loaded machine does not inflate it
    with pytest.raises(r1.Cancelled):
        call(control)
    timer.cancel()
    # Uncancelled, each of these runs for many seconds (exact at 2^50: about 9 s
    # of CPU); the core polls every 65536 steps, well under a second here.
    assert time.process_time() - start < 4
    assert r1.search(56, control=r1.Control()).g == (7, 4)  # the core is usable afterwards


@pytest.mark.parametrize("method", ["korobov", "exhaustive"])
def test_progress_is_visible_while_the_search_runs(method):
    control = r1.Control()
    seen = []

    def watch():
        while not control.cancelled:
            seen.append(control.progress)
            if seen[-1] > 0:
                control.cancel()
            time.sleep(0.01)

    watcher = threading.Thread(target=watch)
    watcher.start()
    timer = _cancel_later(control, 5.0)  # a safety net if progress never moves
    with pytest.raises(r1.Cancelled):
        r1.search(10**9, method, control=control)
    timer.cancel()
    watcher.join()
    assert 0 < max(seen) <= 1


@pytest.mark.parametrize("call", [
    lambda c: r1.search(10**6, "ring", k=2000, control=c),
    lambda c: r1.search(2**33, "ring", control=c),
    lambda c: r1.sequence_search(2, 10, k=1500, control=c),
    lambda c: r1.sequence_search(3, 7, k=2000, control=c),
], ids=["wide ring", "ring 2^33", "wide sequence ring", "wide sequence ring base 3"])
def test_ring_searches_know_their_total(call):
    """A ring k far above sqrt(n) holds ~k² vectors (hours at k = 2^20): the ring searches
    set a total, the area of their region, so that the progress (and the time left) is
    right.  Done is the count of visits at the last poll (every 65536): at the end it
    is within a few per cent of the total."""
    control = r1.Control()
    result = call(control)
    assert result.g == call(None).g
    assert control.total > 400_000
    assert 0.95 <= control.done / control.total <= 1.01


def test_anisotropic_fast_search_shows_progress_and_cancels_on_rows_without_points():
    """The fast search ends with one visit of a single norm λ1² (an ellipse): about
    sqrt(λ1²) rows (2·10^7 here), almost none of which hold a point.  The visit counts
    its rows, so the bar moves and a cancel is seen there too (it used to be neither)."""
    n, width = 10**16 + 61, 0.2
    rows = math.sqrt(width * width * 2 * n / math.sqrt(3))   # the last visit's rows, about
    control = r1.Control()
    seen = []

    def watch():
        while not control.cancelled and watcher_on:
            if control.total > 0.9 * rows:          # the earlier visits have under a third as many
                if control.done > 0:
                    seen.append(control.done / control.total)
                    control.cancel()
            time.sleep(0.001)

    watcher_on = True
    watcher = threading.Thread(target=watch)
    watcher.start()
    try:
        with pytest.raises(r1.Cancelled):
            r1.anisotropic_search(n, width, direction=(1, 2), control=control)
    finally:
        watcher_on = False
        watcher.join()
    assert seen and 0 < seen[0] < 1
