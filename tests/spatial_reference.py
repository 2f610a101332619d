"""The Z-order curve as numpy computed it before the core did (core.spatial_order): the
reference tests/test_core_placement.py compares core.spatial_order with."""
import numpy as np

# (shift, mask) steps that move bit b of a 21-bit value to bit 3b
SPREAD_STEPS = ((32, 0x1F00000000FFFF), (16, 0x1F0000FF0000FF), (8, 0x100F00F00F00F00F),
                (4, 0x10C30C30C30C30C3), (2, 0x1249249249249249))


def spread_bits(values):
    """Bit b of each value (int64, below 2^21) moved to bit 3b."""
    values = values.copy()
    for shift, mask in SPREAD_STEPS:
        values |= values << shift
        values &= mask
    return values


def spatial_order(points, bits=10):
    lo, hi = points.min(axis=0), points.max(axis=0)
    cells = np.floor((points - lo) / np.where(hi > lo, hi - lo, 1) * ((1 << bits) - 1)).astype(np.int64)
    code = spread_bits(cells[:, 0])
    for axis in (1, 2):
        code |= spread_bits(cells[:, axis]) << axis
    return np.argsort(code, kind="stable")
