"""A Control drawn as one progress line on stderr, for the command line.

    rank1: search n=2305843009213693952  42%  3.1M/s  ETA 12s

The line is drawn only where stderr is a terminal and --quiet was not given
(cli.main calls configure()), at most ten times a second, and erased when
the work ends, so redirected stderr and --json stdout stay clean.  Rate and
time left come from the Control's done/total; with no total yet the line
shows the elapsed time only.
"""
import sys
import time

_quiet = False
MIN_INTERVAL = 0.1      # seconds between redraws
DELAY = 0.5             # work shorter than this draws nothing


def configure(quiet=False):
    global _quiet
    _quiet = bool(quiet)


def enabled(stream=None):
    stream = stream or sys.stderr
    if _quiet:
        return False
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False


def _count(value):
    for unit, scale in (("G", 1e9), ("M", 1e6), ("k", 1e3)):
        if value >= scale:
            return f"{value / scale:.1f}{unit}"
    return f"{value:.0f}"


def _duration(seconds):
    seconds = int(seconds + 0.5)
    if seconds >= 3600:
        return f"{seconds // 3600}h{seconds % 3600 // 60:02d}m"
    if seconds >= 60:
        return f"{seconds // 60}m{seconds % 60:02d}s"
    return f"{seconds}s"


def describe(control, elapsed, stage_elapsed=None):
    """The text of the line: what, fraction, rate and time left (the rate
    over the current stage: the core restarts `done` for each shell or n)."""
    stage_elapsed = elapsed if stage_elapsed is None else stage_elapsed
    parts = [f"rank1: {control.what or 'working'}"]
    done, total = control.done, control.total
    if total > 0:
        fraction = min(1.0, done / total)
        parts.append(f"{100 * fraction:3.0f}%")
        if stage_elapsed > 0 and done > 0:
            rate = done / stage_elapsed
            parts.append(f"{_count(rate)}/s")
            parts.append(f"ETA {_duration(max(0, total - done) / rate)}")
    parts.append(f"{_duration(elapsed)} elapsed")
    return "  ".join(parts)


class Line:
    """Draws one Control on a terminal; does nothing when disabled."""

    def __init__(self, control, stream=None, active=None):
        self.control = control
        self.stream = stream or sys.stderr
        self.active = enabled(self.stream) if active is None else active
        self.start = self.stage_start = time.monotonic()
        self.last = 0.0
        self.width = 0
        self.last_done = (None, None)

    def update(self, force=False):
        if not self.active:
            return
        now = time.monotonic()
        if not force and (now - self.start < DELAY or now - self.last < MIN_INTERVAL):
            return
        done = (self.control.done, self.control.total)
        if done[0] < (self.last_done[0] or 0) or done[1] != self.last_done[1]:
            self.stage_start = now      # a new stage began
        self.last_done = done
        self.last = now
        text = describe(self.control, now - self.start, now - self.stage_start)
        self.stream.write("\r" + text.ljust(self.width))
        self.stream.flush()
        self.width = len(text)

    def close(self):
        """Erase the line (the result or the error follows on a clean line)."""
        if self.active and self.width:
            self.stream.write("\r" + " " * self.width + "\r")
            self.stream.flush()
            self.width = 0


def line_for(control):
    return Line(control)


def drawn(control):
    """`with drawn(control):` draws the Control from a second thread while
    the body works on this one, where Ctrl-C raises at once: for work that
    has no cancel check for a worker to reach (run_interruptible's way)."""
    return _Drawn(control)


class _Drawn:
    def __init__(self, control):
        self.line = line_for(control)

    def __enter__(self):
        if self.line.active:
            import threading    # here only: the lattice commands start without it
            self.stop = threading.Event()
            self.drawer = threading.Thread(target=self._draw, daemon=True)
            self.drawer.start()
        return self.line.control

    def _draw(self):
        while not self.stop.wait(MIN_INTERVAL / 2):
            self.line.update()

    def __exit__(self, *exc):
        if self.line.active:
            self.stop.set()
            self.drawer.join()
            self.line.close()
        return False
