"""Memory budget: every request that allocates is checked before allocating.

The budget defaults to 2 GiB and is set with the environment variable
RANK1_MEMORY_BUDGET (bytes, or with a K/M/G suffix) or set_budget().
"""
import os

from .errors import BudgetError, ParameterError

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
