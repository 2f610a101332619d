"""The footprint of a pixel on the plane it sees, from ray differentials.

A sample at image offset u inside the pixel (pixels, y up) lands on the
plane, in the checker texture's coordinates, near tex(c) + J·(u - ½): J is
the 3 x 2 Jacobian d tex / d(sx, sy) at the pixel centre c.  Distances
between samples on the plane are thus, to first order, measured by the
quadratic form M = JᵀJ on the image plane.  M's eigenvectors are the
footprint's axes on the image plane, sqrt of its eigenvalues their lengths:
the larger one's direction is where the pixel is stretched most on the
plane, and their quotient is the footprint's axis ratio (1: a circle).

J comes from the transfer of ray differentials onto a plane (Igehy 1999):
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
    """d(texture x, y, z) / d(sx, sy) at image positions (sx, sy): shape (..., 3, 2)."""
    point, normal, local_from_world = plane_geometry(plane)
    texture = (np.array(plane.texture_matrix, dtype=np.float64) @ local_from_world)[:3, :3] * plane.scale
    origins, directions = view.rays(sx, sy)
    size_x, size_y = view.pixel_size()
    axes = (view.rotation[:, 0] * size_x, view.rotation[:, 1] * size_y)
    n_d = directions @ normal
    t = ((point - origins) @ normal) / n_d
    columns = []
    for axis in axes:
        d_origin, d_direction = (axis, np.zeros(3)) if view.orthographic else (np.zeros(3), axis)
        change = (d_origin @ normal + t * (d_direction @ normal)) / n_d
        d_hit = d_origin + t[..., None] * d_direction - directions * change[..., None]
        columns.append(d_hit @ texture.T)
    return np.stack(columns, axis=-1)


def footprint_form(jacobian):
    """M = JᵀJ for Jacobians (..., 3, 2)."""
    return np.einsum("...ki,...kj->...ij", jacobian, jacobian)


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
    sy, sx = np.mgrid[0:height, 0:width] + 0.5
    jacobian = np.full((height, width, 3, 2), np.nan)
    for index, plane in enumerate(planes):
        hit = plane_index == index
        if hit.any():
            jacobian[hit] = texture_jacobian(view, plane, sx[hit], sy[hit])
    form = footprint_form(jacobian)
    major, ratio = axes_of(form)
    return Footprints(form, major, ratio, jacobian)


def scene_footprints(scene):
    """Footprints of every pixel of `scene` (for checks and reports)."""
    from .projection import PlaneMap
    view = View.of(scene)
    _, plane_index, _ = centre_hits(view, [PlaneMap.of(view, plane) for plane in scene.planes])
    return pixel_footprints(view, scene.planes, plane_index)
