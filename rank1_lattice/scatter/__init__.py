"""Rank-1 scatter: lattice or lattice-sequence points on a mesh surface
(numpy only, no bpy).

    from rank1_lattice import scatter
    surface = scatter.surface_from_arrays(vertices, triangles, uv=corner_uvs)
    lattice, points = scatter.scatter(surface, 4096, placement="UV")

`scatter()` picks the lattice (the exact MMD search for the count in the
placement's aspect, a custom g, or a lattice sequence) and places it;
surface.py, lattice.py and placement.py say how.
"""
from ..control import Control
from .lattice import KINDS, ScatterLattice, choose_lattice, uv_aspect
from .placement import DOMAINS, NORMALS, Scatter, check_budget, scatter_area, scatter_uv, uv_domain
from .surface import Surface, surface_from_arrays

PLACEMENTS = ("UV", "AREA")


def scatter(surface, count, placement="UV", kind="LATTICE", g=None, base=2, domain="UNIT", repeat=1,
            normals="FACE", control=None):
    """(ScatterLattice, Scatter): `count` lattice or sequence points on `surface`."""
    if placement not in PLACEMENTS:
        from ..errors import ParameterError
        raise ParameterError(f"placement must be one of {', '.join(PLACEMENTS)}, got {placement!r}")
    check_budget(count * (repeat * repeat if placement == "UV" else 1))
    if placement == "UV":
        lo, hi = uv_domain(surface, domain)
        aspect = uv_aspect(surface, lo, hi)
        lattice = choose_lattice(kind, count, g, base, aspect, control)
        return lattice, scatter_uv(surface, lattice.points(), domain, repeat, normals)
    lattice = choose_lattice(kind, count, g, base, (1, 1), control)
    return lattice, scatter_area(surface, lattice.points(), normals)


__all__ = ["Control", "DOMAINS", "KINDS", "NORMALS", "PLACEMENTS", "Scatter", "ScatterLattice", "Surface",
           "choose_lattice", "scatter", "scatter_area", "scatter_uv", "surface_from_arrays", "uv_aspect"]
