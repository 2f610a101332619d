"""Progress and cancellation for long computations.

A Control is a small shared int64 array [cancel, done, total]: the C core
reads `cancel` and writes `done`/`total` while it runs with the GIL
released, so another thread (a Blender modal timer, a CLI waiting on
Ctrl-C) can watch progress and cancel.
"""
import threading

import numpy as np


class Control:
    def __init__(self):
        self.array = np.zeros(3, dtype=np.int64)

    def cancel(self):
        self.array[0] = 1

    @property
    def cancelled(self):
        return bool(self.array[0])

    @property
    def progress(self):
        """Fraction done in [0, 1], or 0 when the total is not known yet."""
        done, total = int(self.array[1]), int(self.array[2])
        return min(1.0, done / total) if total > 0 else 0.0


def run_interruptible(function, *args, control=None, **kwargs):
    """Run function(*args, control=..., **kwargs) in a worker thread.

    The calling thread waits; a KeyboardInterrupt there cancels the work
    through the Control and is re-raised once the worker has stopped.
    """
    control = control or Control()
    outcome = {}

    def work():
        try:
            outcome["value"] = function(*args, control=control, **kwargs)
        except BaseException as error:  # handed back to the caller below
            outcome["error"] = error

    worker = threading.Thread(target=work, daemon=True)
    worker.start()
    try:
        while worker.is_alive():
            worker.join(0.05)
    except KeyboardInterrupt:
        control.cancel()
        worker.join()
        raise
    if "error" in outcome:
        raise outcome["error"]
    return outcome["value"]
