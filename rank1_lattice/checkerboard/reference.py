"""The converged reference: a jittered grid with a large sample count.

It is rendered as the two halves of one jittered grid (every other cell),
each with independent jitter.  Their mean is the full-grid image; half
their RMS difference estimates the reference's own RMS error, which the
comparison checks is at least ten times below the errors it measures.
Cached on disk by the scene's content hash, the sample count and the seed.
"""
import json
import math
import os
import time

import numpy as np

from ..fileio import atomic_output
from . import samplers
from .images import read_exr, write_exr
from .render import render

CACHE_VERSION = 1


def default_cache_dir():
    root = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(root, "rank1-lattice", "checkerboard")


def rmse(a, b):
    return float(np.sqrt(np.mean((np.asarray(a, np.float64) - np.asarray(b, np.float64)) ** 2)))


def reference(prepared, spp, seed=0, cache_dir=None, control=None):
    """(image, info) where info has spp, seconds, estimated_error, path, cached."""
    spp = samplers.check_spp(spp, "reference spp")
    if spp < 2:
        spp = 2
    cache_dir = cache_dir or default_cache_dir()
    key = f"v{CACHE_VERSION}_{prepared.scene.content_hash()}_{spp}_{seed}"
    path = os.path.join(cache_dir, f"reference_{key}.exr")
    meta_path = os.path.join(cache_dir, f"reference_{key}.json")
    if os.path.isfile(path) and os.path.isfile(meta_path):
        with open(meta_path) as stream:
            info = json.load(stream)
        return read_exr(path), {**info, "path": path, "cached": True}
    start = time.perf_counter()
    halves = [samplers.Jittered(spp, seed, part) for part in (0, 1)]
    images = [render(prepared, half, control) for half in halves]
    counts = [half.count for half in halves]
    image = ((counts[0] * images[0].astype(np.float64) + counts[1] * images[1]) / spp).astype(np.float32)
    seconds = time.perf_counter() - start
    estimated = rmse(images[0], images[1]) * math.hypot(*counts) / (spp * math.sqrt(2.0))
    info = {"spp": spp, "seconds": seconds, "estimated_error": estimated, "seed": seed}
    os.makedirs(cache_dir, exist_ok=True)
    write_exr(image, path, overwrite=True, parameter="reference cache")
    with atomic_output(meta_path, overwrite=True, parameter="reference cache") as tmp:
        with open(tmp, "w") as stream:
            json.dump(info, stream)
    return image, {**info, "path": path, "cached": False}
