"""Blender's Checker Texture, bit for bit as Cycles evaluates it.

Cycles (intern/cycles/kernel/svm/checker.h, svm_checker) works in float32:
it nudges every coordinate by (p + 1e-6) * 0.999999 so that points lying
exactly on integer coordinates (the usual case for a unit plane) fall
inside a cell instead of flickering between two, then takes the parity of
abs(floor(p)) in each axis and returns 1 when (x parity == y parity)
equals the z parity.  Factor 1 selects Color1, 0 selects Color2.
"""
import numpy as np

NUDGE = np.float32(0.000001)
SHRINK = np.float32(0.999999)


def _parity(coordinate):
    p = (coordinate + NUDGE) * SHRINK          # float32 arithmetic, as in the kernel
    return np.abs(np.floor(p)).astype(np.int64) & 1


def checker_factor(x, y, z, scale=1.0):
    """The texture's Fac output (True = Color1) for coordinates x, y, z.

    The coordinates are multiplied by `scale` in float32 first, as the node
    does (co * scale).  Arrays broadcast; the result is a bool array.
    """
    scale = np.float32(scale)
    xi = _parity(np.asarray(x, dtype=np.float32) * scale)
    yi = _parity(np.asarray(y, dtype=np.float32) * scale)
    zi = _parity(np.asarray(z, dtype=np.float32) * scale)
    return (xi == yi) == (zi == 1)
