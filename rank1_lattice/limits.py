"""Limits: the core's parameter bounds, and the memory budget.

The bounds are the C module's own constants (one source for the core, the
Python API, the CLI's help and Blender's property ranges):
  MAX_N        n <= 2^63 - 1 (INT64_MAX)
  MAX_ASPECT   each side of an aspect X:Y <= 2^20
  MAX_K        ring width k <= 2^20
  MAX_M        sequence exponent m_max <= 62
  MAX_BASE     sequence base <= 2^63 - 1 (and base^m_max <= 2^63 - 1)
  FLOAT32_MAX_POINTS  float32 keeps at most 2^24 coordinates distinct
  MAX_THREADS  threads a batch call may use

Every request that allocates is checked against the memory budget before
allocating.  The budget defaults to 2 GiB and is set with the environment
variable RANK1_MEMORY_BUDGET (bytes, or with a K/M/G suffix) or set_budget().
"""
import os

from rank1_lattice_core import (FLOAT32_MAX_POINTS, MAX_ASPECT, MAX_BASE, MAX_K, MAX_M, MAX_N,
                                MAX_THREADS)

from .errors import BudgetError, ParameterError

INT64_MAX = (1 << 63) - 1
__all__ = ["FLOAT32_MAX_POINTS", "INT64_MAX", "MAX_ASPECT", "MAX_BASE", "MAX_K", "MAX_M", "MAX_N",
           "MAX_THREADS", "budget", "check_allocation", "set_budget"]

DEFAULT_BUDGET = 2 << 30
_SUFFIXES = {"K": 1 << 10, "M": 1 << 20, "G": 1 << 30}
_budget = None


def _parse(text):
    text = text.strip().upper().removesuffix("B")
    scale = _SUFFIXES.get(text[-1:], 1)
    digits = text[:-1] if scale != 1 else text
    if not digits.isdigit() or int(digits) <= 0:
        raise ParameterError(
            f"RANK1_MEMORY_BUDGET must be a positive byte count such as 512M or 4G, got {text!r}")
    return int(digits) * scale


def budget():
    """The memory budget in bytes."""
    if _budget is not None:
        return _budget
    env = os.environ.get("RANK1_MEMORY_BUDGET")
    return _parse(env) if env else DEFAULT_BUDGET


def set_budget(nbytes):
    """Set the budget in bytes; None restores the environment/default."""
    global _budget
    if nbytes is not None and (not isinstance(nbytes, int) or nbytes <= 0):
        raise ParameterError(f"memory budget must be a positive number of bytes, got {nbytes!r}")
    _budget = nbytes


def check_allocation(nbytes, what):
    """Refuse (BudgetError) before allocating nbytes for `what`."""
    limit = budget()
    if nbytes > limit:
        raise BudgetError(
            f"{what} needs {_human(nbytes)}, more than the memory budget of {_human(limit)} "
            f"(set RANK1_MEMORY_BUDGET to raise it)")


def _human(nbytes):
    for unit, scale in (("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)):
        if nbytes >= scale:
            return f"{nbytes / scale:.1f} {unit}"
    return f"{nbytes} bytes"
