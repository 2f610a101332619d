"""Large array work split into consecutive parts, one thread each (numpy lets go of the
GIL inside its loops, so the parts run on several CPUs).  A part's answer is the same as
it would be alone, so the result does not depend on how many threads there are."""
import concurrent.futures
import os

import numpy as np

ITEMS_PER_THREAD = 250_000      # smaller work runs in the calling thread


def in_parts(work, count, threads=None):
    """[work(start, stop), ...] over consecutive parts covering range(count), in order."""
    parts = min(threads or os.cpu_count() or 1, count // ITEMS_PER_THREAD)
    if parts <= 1:
        return [work(0, count)]
    bounds = np.linspace(0, count, parts + 1).astype(np.int64).tolist()
    with concurrent.futures.ThreadPoolExecutor(parts) as pool:
        return list(pool.map(work, bounds[:-1], bounds[1:]))
