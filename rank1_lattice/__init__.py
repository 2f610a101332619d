"""rank1-lattice: exact search for two-dimensional rank-1 lattices.

Importing this package needs only the compiled core (numpy is imported by
the functions that return arrays); the Blender layer (rank1_lattice.blender)
is imported by register() alone.
"""
from .control import Control
from .core import (AnisotropicResult, Rank1Lattice, SearchColumns, SearchResult, SequenceResult,
                   anisotropic_search, hexagonal_bound_sq, min_dist, min_dist_many, points,
                   search, search_many, sequence_points, sequence_search)
from .errors import BudgetError, Cancelled, ParameterError

__all__ = [
    "AnisotropicResult", "BudgetError", "Cancelled", "Control", "ParameterError",
    "Rank1Lattice", "SearchColumns", "SearchResult", "SequenceResult", "anisotropic_search",
    "hexagonal_bound_sq", "min_dist", "min_dist_many", "points", "search", "search_many",
    "sequence_points",
    "sequence_search", "register", "unregister",
]


def register():
    from . import blender
    blender.register()


def unregister():
    from . import blender
    blender.unregister()
