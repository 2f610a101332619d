"""The footprint of a pixel on the plane it sees, from ray differentials.

A sample at image offset u inside the pixel (pixels, y up) lands on the
plane, in the checker texture's coordinates, near tex(c) + J·(u - ½): J is
the 3 x 2 Jacobian d tex / d(sx, sy) at the pixel centre c.  Distances
between samples on the plane are thus, to first order, measured by the
quadratic form M = JᵀJ on the image plane.  M's eigenvectors are the
footprint's axes on the image plane, sqrt of its eigenvalues their lengths:
the larger one's direction is where the pixel is stretched most on the
plane, and their quotient is the footprint's axis ratio (1: a circle).

J comes from the transfer of ray differentials onto a plane:
the ray X(s) = O(s) + t(s)·D(s) meets n·(X - P) = 0 at
t = n·(P - O) / (n·D), so

    dX = dO + t·dD - D·(n·dO + t·n·dD) / (n·D).

A perspective camera has dO = 0 and dD = the camera's x or y axis times the
pixel size; an orthographic one dD = 0 and dO the same.  The texture's
coordinates are affine in the hit point, so J = T·dX with T the plane's
texture matrix (times the checker scale) taken to world space.
"""
import dataclasses

import numpy as np

from .projection import View, centre_hits
from .scene import plane_geometry


@dataclasses.dataclass(frozen=True)
class Footprints:
    """Per pixel centre (rows bottom-up): the form M = JᵀJ (height, width, 2, 2),
    the unit major axis on the image (height, width, 2), the axis ratio
    (>= 1; inf where the plane is edge-on, nan on a miss) and J itself
    (height, width, 3, 2; nan on a miss)."""
    form: np.ndarray
    major: np.ndarray
    ratio: np.ndarray
    jacobian: np.ndarray = None


def texture_jacobian(view, plane, sx, sy):
    """d(texture x, y, z) / d(sx, sy) at image positions (sx, sy): shape (..., 3, 2).

    The rays are affine in s (perspective: D = D0 + sx·dD_x + sy·dD_y from a fixed
    origin; orthographic: O = O0 + sx·dO_x + sy·dO_y along a fixed D), so each term of
    T·dX = T·dO + t·T·dD - T·D·(n·dO + t·n·dD) / (n·D) is a few array operations.
    """
    point, normal, local_from_world = plane_geometry(plane)
    texture = (np.array(plane.texture_matrix, dtype=np.float64) @ local_from_world)[:3, :3] * plane.scale
    sx, sy = np.broadcast_arrays(np.asarray(sx, dtype=np.float64), np.asarray(sy, dtype=np.float64))
    size_x, size_y = view.pixel_size()
    axes = (view.rotation[:, 0] * size_x, view.rotation[:, 1] * size_y)     # d(ray)/d(sx), d(ray)/d(sy)
    origins, directions = view.rays(0.0, 0.0)                                # the ray at s = 0
    columns = []
    if view.orthographic:                 # dD = 0, t·dD = 0: J is the same everywhere
        n_d = directions @ normal
        for axis in axes:
            column = texture @ (axis - directions * (axis @ normal) / n_d)
            columns.append(np.broadcast_to(column, sx.shape + (3,)))
        return np.stack(columns, axis=-1)
    n_d = directions @ normal + sx * (axes[0] @ normal) + sy * (axes[1] @ normal)
    t = ((point - origins) @ normal) / n_d
    texture_d = (texture @ directions + sx[..., None] * (texture @ axes[0])
                 + sy[..., None] * (texture @ axes[1]))                      # T·D at every s
    for axis in axes:                     # dO = 0
        columns.append(t[..., None] * (texture @ axis - texture_d * ((axis @ normal) / n_d)[..., None]))
    return np.stack(columns, axis=-1)


def footprint_form(jacobian):
    """M = JᵀJ for Jacobians (..., 3, 2)."""
    x, y = jacobian[..., 0], jacobian[..., 1]
    a, b, c = (x * x).sum(axis=-1), (x * y).sum(axis=-1), (y * y).sum(axis=-1)
    return np.stack([np.stack([a, b], axis=-1), np.stack([b, c], axis=-1)], axis=-2)


def axes_of(form):
    """(unit major axis (..., 2), axis ratio (...)) of forms (..., 2, 2)."""
    a, b, c = form[..., 0, 0], form[..., 0, 1], form[..., 1, 1]
    half_trace, root = 0.5 * (a + c), np.hypot(0.5 * (a - c), b)
    larger, smaller = half_trace + root, half_trace - root
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.sqrt(larger / np.maximum(smaller, 0.0))
    angle = 0.5 * np.arctan2(2.0 * b, a - c)          # direction of the larger eigenvalue
    return np.stack([np.cos(angle), np.sin(angle)], axis=-1), ratio


def pixel_footprints(view, planes, plane_index):
    """Footprints at every pixel centre, given the plane each centre ray hits (-1: miss)."""
    width, height = view.resolution
    sx, sy = np.arange(width) + 0.5, (np.arange(height) + 0.5)[:, None]
    jacobian = np.full((height, width, 3, 2), np.nan)
    for index, plane in enumerate(planes):
        hit = plane_index == index
        if hit.any():
            with np.errstate(divide="ignore", invalid="ignore"):     # rays parallel to the plane miss it
                jacobian[hit] = texture_jacobian(view, plane, sx, sy)[hit]
    form = footprint_form(jacobian)
    major, ratio = axes_of(form)
    return Footprints(form, major, ratio, jacobian)


def scene_footprints(scene):
    """Footprints of every pixel of `scene` (for checks and reports)."""
    from .projection import PlaneMap
    view = View.of(scene)
    _, plane_index, _ = centre_hits(view, [PlaneMap.of(view, plane) for plane in scene.planes])
    return pixel_footprints(view, scene.planes, plane_index)
