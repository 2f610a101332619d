"""Exceptions shared by every part of rank1_lattice (no bpy)."""


class ParameterError(ValueError):
    """A user-supplied parameter is out of its allowed range.

    The message always names the parameter and the allowed range, e.g.
    ``n must be an integer in 1..9223372036854775807, got 0``.
    """


class BudgetError(ParameterError):
    """A request would allocate more memory than the configured budget."""


class Cancelled(Exception):
    """A long computation was cancelled through its Control."""
