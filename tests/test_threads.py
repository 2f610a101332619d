"""The C core under several Python threads.

- Concurrent calls give exactly the serial answers (the core is pure: no
  globals, every call has its own state).
- The long calls release the GIL: the calling thread keeps running Python
  while a search is inside C, and sees the search's progress counter move.
- Control.cancel() stops a search that would otherwise run for years.
"""
import concurrent.futures
import threading

import numpy as np
import pytest

from rank1_lattice import core
from rank1_lattice.control import Control
from rank1_lattice.errors import Cancelled

# (callable, args, kwargs): every entry point of the core, small enough to repeat.
JOBS = (
    [(core.search, (n, method), {}) for n in (1, 2, 97, 1000, 4096, 65521) for method in core.METHODS]
    + [(core.search, (n, "exact"), {"aspect": aspect}) for n in (50, 777) for aspect in ((1, 2), (16, 9))]
    + [(core.min_dist, (2 ** 61 - 1, (1, 2 ** 40)), {}), (core.min_dist, (1000, (3, 7)), {"aspect": (3, 1)})]
    + [(core.anisotropic_search, (n, w), {"angle": a, "method": m})
       for n in (64, 999) for w in (0.0, 0.5, 1.0) for a in (0.0, 37.0) for m in core.ANISOTROPIC_METHODS]
    + [(core.sequence_search, (3, 7), {"method": m}) for m in ("initial", "restricted")]
    + [(core.sequence_search, (2, 8), {"method": "exhaustive"})]
    + [(core.hexagonal_bound_sq, (2 ** 63 - 1,), {"aspect": (1 << 20, 1 << 20)})]
    + [(core.points, (4099, (1, 1234)), {}), (core.sequence_points, (5000, 3, (47, 19)), {})]
)


def _comparable(value):
    """Results without their timings; arrays as bytes."""
    if isinstance(value, np.ndarray):
        return (value.dtype.str, value.shape, value.tobytes())
    if hasattr(value, "seconds"):
        fields = {name: getattr(value, name) for name, _ in value._fields if name != "seconds"}
        return (type(value).__name__, tuple(sorted(fields.items())))
    return value


def _run(job):
    function, args, kwargs = job
    return _comparable(function(*args, **kwargs))


def test_concurrent_calls_equal_serial_calls():
    serial = [_run(job) for job in JOBS]
    jobs = list(JOBS) * 4
    order = np.random.default_rng(7).permutation(len(jobs))  # interleave different entry points
    with concurrent.futures.ThreadPoolExecutor(max_workers=6) as pool:
        futures = {i: pool.submit(_run, jobs[i]) for i in order}
        for i, future in futures.items():
            assert future.result() == serial[i % len(JOBS)], jobs[i]


def _start(function, *args, **kwargs):
    outcome = {}

    def work():
        try:
            outcome["value"] = function(*args, **kwargs)
        except BaseException as error:
            outcome["error"] = error

    thread = threading.Thread(target=work, daemon=True)
    thread.start()
    return thread, outcome


def test_long_search_releases_the_gil():
    # An exhaustive search over ~4·10^7 lattices is one C call of about a
    # second; the core polls (writes done) every 65536 lattices.
    control = Control()
    n = 40_000_003
    thread, outcome = _start(core.search, n, "exhaustive", control=control)
    python_steps, seen = 0, set()
    while thread.is_alive():
        python_steps += 1                   # Python bytecode runs here ...
        done = int(control.array[1])
        if 0 < done:
            seen.add(done)                  # ... while the search, inside C, makes progress
    thread.join()
    assert "error" not in outcome, outcome
    # With the GIL held for the whole call this thread could not run between
    # two of the core's progress writes; it saw several of them.
    assert len(seen) >= 3, (len(seen), python_steps)
    assert outcome["value"].min_dist_sq == core.search(n, "exact").min_dist_sq


@pytest.mark.parametrize("start", [
    lambda c: core.search(10 ** 15 + 37, "exhaustive", control=c),
    lambda c: core.search(10 ** 15 + 37, "korobov", control=c),
    lambda c: core.anisotropic_search(10 ** 15 + 37, 0.5, angle=10.0, method="exhaustive", control=c),
    lambda c: core.sequence_search(2, 40, method="exhaustive", control=c),
], ids=["exhaustive", "korobov", "anisotropic-exhaustive", "sequence-exhaustive"])
def test_cancel_stops_a_search_that_would_take_years(start):
    control = Control()
    thread, outcome = _start(start, control)
    while thread.is_alive() and int(control.array[1]) == 0:
        thread.join(0.005)                  # wait until the search reports progress
    control.cancel()
    thread.join(60)                         # generous: a cancelled search stops at its next poll
    assert not thread.is_alive(), "the search ignored cancel"
    assert isinstance(outcome.get("error"), Cancelled), outcome


def test_cancelled_control_stops_before_work():
    control = Control()
    control.cancel()
    with pytest.raises(Cancelled):
        core.search(10 ** 15 + 37, "exhaustive", control=control)
