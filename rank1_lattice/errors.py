"""Exceptions shared by every part of rank1_lattice (no bpy).

USER_ERRORS is the one list of exception types that the CLI and every
Blender operator show as a single line instead of a traceback.
"""


class UserError(Exception):
    """A problem the user can fix; its message is shown as one line."""


class ParameterError(UserError, ValueError):
    """A user-supplied parameter is out of its allowed range.

    The message always names the parameter and the allowed range, e.g.
    ``n must be an integer in 1..9223372036854775807, got 0``.
    """


class BudgetError(ParameterError):
    """A request would allocate more memory than the configured budget."""


class MissingFeature(UserError):
    """This Blender or Python lacks something a feature needs (e.g. OpenImageIO)."""


class Cancelled(Exception):
    """A long computation was cancelled through its Control."""


# OverflowError: a number too large for the C core; OSError: a file or folder
# the user named cannot be read or written.
USER_ERRORS = (UserError, OverflowError, OSError)
