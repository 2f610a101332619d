"""Independent oracles for the texture tests (no rank1_lattice_core needed).

Reduced bases come from tests/oracle.py (pure Python, exact).
"""
import math

import numpy as np


def brute_nearest(n, g, aspect, width, height):
    """(H, W) nearest lattice index of each pixel centre, by checking all n points on the torus."""
    x, y = aspect
    i = np.arange(n)
    px, py = (i * g[0] % n) / n, (i * g[1] % n) / n
    cols = (np.arange(width) + 0.5) / width
    rows = (height - np.arange(height) - 0.5) / height
    out = np.empty((height, width), dtype=np.int64)
    second = np.empty((height, width))
    best_d = np.empty((height, width))
    for r, v in enumerate(rows):
        dx = np.abs(cols[:, None] - px[None, :]); dx = np.minimum(dx, 1 - dx)
        dy = np.abs(v - py[None, :]); dy = np.minimum(dy, 1 - dy)
        d = (x * dx) ** 2 + (y * dy) ** 2
        order = np.argsort(d, axis=1)
        out[r] = order[:, 0]
        best_d[r] = d[np.arange(width), order[:, 0]]
        second[r] = d[np.arange(width), order[:, 1]]
    return out, best_d, second


def stripes(width, height, angle_deg, period, channels=3, seed=0):
    """Sinusoidal stripes varying along angle (degrees from x, y up), values in [0.1, 0.9]."""
    a = math.radians(angle_deg)
    cols = np.arange(width) + 0.5
    rows = height - np.arange(height) - 0.5
    phase = (np.cos(a) * cols[None, :] + np.sin(a) * rows[:, None]) * 2 * math.pi / period
    base = 0.5 + 0.4 * np.sin(phase)
    rng = np.random.default_rng(seed)
    gains = rng.uniform(0.6, 1.0, channels)
    return (base[..., None] * gains[None, None, :]).astype(np.float32)
