"""The direct Area map as numpy computed it before the core did (scatter/placement.py):
the reference tests/test_core_placement.py compares core.area_place with."""
import numpy as np


def square_to_triangle(u, v):
    """Heitz's area-preserving map of the unit square onto barycentrics (b0, b1, b2)."""
    upper = v > u
    b0 = np.where(upper, 0.5 * u, u - 0.5 * v)
    b1 = np.where(upper, v - 0.5 * u, 0.5 * v)
    return np.stack([b0, b1, 1.0 - b0 - b1], axis=1)


def area_place(area_by_index, order, corners, points):
    """(triangle, bary, positions) of unit-square points: triangles taken in `order`."""
    area = area_by_index[order]
    cumulative = np.cumsum(area)
    target = points[:, 0] * cumulative[-1]
    last = int(np.flatnonzero(area > 0)[-1])
    k = np.minimum(np.searchsorted(cumulative, target, side="right"), last)
    below = np.where(k > 0, cumulative[k - 1], 0.0)
    u = np.clip((target - below) / area[k], 0.0, np.nextafter(1.0, 0.0))
    bary = square_to_triangle(u, points[:, 1])
    triangle = order[k]
    c = corners.take(triangle, axis=0)
    positions = bary[:, :1] * c[:, 0]
    positions += bary[:, 1:2] * c[:, 1]
    positions += bary[:, 2:] * c[:, 2]
    return triangle, bary, positions
