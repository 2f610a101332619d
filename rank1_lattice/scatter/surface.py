"""A triangulated surface as flat numpy arrays (what a Blender mesh gives).

Blender's loop triangles keep the order of the polygons they come from, so
triangle t belongs to face triangle_face[t] and triangles of a lower face
come first.  UVs and normals are per triangle corner, which keeps seams and
sharp edges exactly as the mesh has them.
"""
import dataclasses

import numpy as np

from ..errors import ParameterError


@dataclasses.dataclass(frozen=True)
class Surface:
    corners: np.ndarray                   # (T, 3, 3) float64: each triangle's corner positions
    triangle_face: np.ndarray             # (T,) int64: the polygon of each triangle
    uv: np.ndarray = None                 # (T, 3, 2) float64 per-corner UVs, or None
    corner_normals: np.ndarray = None     # (T, 3, 3) per-corner normals, or None (face normals)

    @property
    def count(self):
        return len(self.corners)

    def __post_init__(self):
        # Computed once: every placement needs them.
        p = self.corners
        cross = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        length = np.sqrt(np.einsum("ij,ij->i", cross, cross))
        with np.errstate(invalid="ignore", divide="ignore"):
            unit = np.where(length[:, None] > 0, cross / length[:, None], 0.0)
        object.__setattr__(self, "_normals", (unit, 0.5 * length))

    def computed(self, name, make):
        """make(self), computed once per surface and kept (the UV islands and lookup grid:
        each try of an exact UV count needs them)."""
        kept = self.__dict__.setdefault("_computed", {})
        if name not in kept:
            kept[name] = make(self)
        return kept[name]

    def face_normals(self):
        """Unit normals of the triangles (zero for a degenerate one) and their areas."""
        return self._normals

    def uv_jacobians(self, triangles):
        """(∂P/∂(u, v) of the given triangles (K, 3, 2), their UV edge determinants (K,));
        zero where the determinant is too small to invert."""
        w, p = self.uv[triangles], self.corners[triangles]
        e = np.stack([w[:, 1] - w[:, 0], w[:, 2] - w[:, 0]], axis=2)           # (K, 2, 2) UV edges as columns
        f = np.stack([p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]], axis=2)           # (K, 3, 2)
        det = e[:, 0, 0] * e[:, 1, 1] - e[:, 0, 1] * e[:, 1, 0]
        ok = np.abs(det) > 1e-30
        inverse = np.stack([np.stack([e[:, 1, 1], -e[:, 0, 1]], 1), np.stack([-e[:, 1, 0], e[:, 0, 0]], 1)], 1)
        jacobian = f @ (inverse / np.where(ok, det, 1.0)[:, None, None])
        return np.where(ok[:, None, None], jacobian, 0.0), np.where(ok, det, 0.0)

    def uv_areas(self):
        """Signed UV areas of the triangles (0 for a degenerate one)."""
        w = self.uv
        e1, e2 = w[:, 1] - w[:, 0], w[:, 2] - w[:, 0]
        return 0.5 * (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])


def _float_array(values, shape, name):
    array = np.asarray(values, dtype=np.float64)
    if array.shape[1:] != shape[1:]:
        raise ParameterError(f"{name} must have shape {shape}, got {array.shape}")
    if not np.isfinite(array).all():
        raise ParameterError(f"{name}: the mesh has non-finite (NaN or infinite) values")
    return array


def surface_from_arrays(vertices, triangles, triangle_face=None, uv=None, corner_normals=None):
    """A Surface from vertex positions (V, 3) and triangle vertex indices (T, 3).

    `uv` and `corner_normals` are per triangle corner, (T, 3, 2) and (T, 3, 3).
    Raises ParameterError for an empty mesh or one without any area.
    """
    vertices = _float_array(vertices, (0, 3), "vertices")
    triangles = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    if len(triangles) == 0:
        raise ParameterError("object: the mesh has no faces (a scatter needs at least one face with area)")
    if triangles.min() < 0 or triangles.max() >= len(vertices):
        raise ParameterError(f"triangles must index the {len(vertices)} vertices")
    count = len(triangles)
    face = np.arange(count) if triangle_face is None else np.asarray(triangle_face, dtype=np.int64)
    if face.shape != (count,):
        raise ParameterError(f"triangle_face must have one entry per triangle ({count}), got {face.shape}")
    uv = None if uv is None else _float_array(uv, (count, 3, 2), "uv").reshape(count, 3, 2)
    normals = None if corner_normals is None else _float_array(corner_normals, (count, 3, 3), "corner normals")
    surface = Surface(vertices[triangles], face, uv, normals)
    if not (surface.face_normals()[1] > 0).any():
        raise ParameterError("object: every face of the mesh has zero area (degenerate); nothing to scatter on")
    return surface
