"""Progress and cancellation for long computations.

A Control is a small shared int64 array [cancel, done, total]: the C core
reads `cancel` and writes `done`/`total` while it runs with the GIL
released, so another thread (a Blender modal timer, a CLI waiting on
Ctrl-C) can watch progress and cancel.  It is a memoryview over 24 bytes,
neither numpy nor the array module (which imports collections): a command
that needs neither starts without them.
"""
import _thread    # not threading: it costs a small command a tenth of its start-up


class Control:
    def __init__(self, what=""):
        self.array = memoryview(bytearray(24)).cast("q")
        self.what = what            # what the work is doing, for progress lines

    def cancel(self):
        self.array[0] = 1

    @property
    def cancelled(self):
        return bool(self.array[0])

    def report(self, done, total=None):
        """Set the work done (and its total) from Python code."""
        self.array[1] = done
        if total is not None:
            self.array[2] = total

    @property
    def done(self):
        return int(self.array[1])

    @property
    def total(self):
        return int(self.array[2])

    @property
    def progress(self):
        """Fraction done in [0, 1], or 0 when the total is not known yet."""
        done, total = int(self.array[1]), int(self.array[2])
        return min(1.0, done / total) if total > 0 else 0.0


def blocks(total, size, control=None, what="cancelled"):
    """The starts of the blocks of `size` items that cover range(total), for work
    done a block at a time: before each block the Control's cancel is checked
    (Cancelled(what)), after each its done count is set."""
    from .errors import Cancelled
    if control is not None:
        control.report(0, total)
    for start in range(0, total, size):
        if control is not None and control.cancelled:
            raise Cancelled(what)
        yield start
        if control is not None:
            control.report(min(total, start + size))


def run_interruptible(function, *args, control=None, what=None, **kwargs):
    """Run function(*args, control=..., **kwargs) in a worker thread.

    The calling thread waits, drawing the Control as a progress line where
    rank1_lattice.progress is enabled (a terminal, no --quiet); a
    KeyboardInterrupt there cancels the work through the Control and is
    re-raised once the worker has stopped.
    """
    from . import progress
    control = control or Control()
    if what:
        control.what = what
    outcome = {}
    finished = _thread.allocate_lock()     # held until the worker ends
    finished.acquire()

    def work():
        try:
            outcome["value"] = function(*args, control=control, **kwargs)
        except BaseException as error:  # handed back to the caller below
            outcome["error"] = error
        finally:
            finished.release()

    line = progress.line_for(control)
    _thread.start_new_thread(work, ())
    try:
        # a timed acquire returns early on a signal, so Ctrl-C is seen at once
        while not finished.acquire(timeout=0.05):
            line.update()
    except KeyboardInterrupt:
        control.cancel()
        finished.acquire()
        raise
    finally:
        line.close()
    if "error" in outcome:
        raise outcome["error"]
    return outcome["value"]
