"""The renderer: N samples per pixel, box filter, vectorised over blocks.

Each sample is one camera ray; the nearest plane it meets within the
camera's clip range shows its checker colour, a miss shows the world.
Every colour is one of a few constants, so a pixel is the count of samples
in each class times that colour, over N.  Blocks of pixels run on a thread
pool (numpy releases the GIL), in a fixed order, so results do not depend
on the number of threads; between blocks the Control is checked (cancel)
and updated (progress).
"""
import concurrent.futures
import os

import numpy as np

from ..errors import Cancelled
from .checker import _NUDGE, _SHRINK
from .projection import PlaneMap, View, centre_hits
from .scene import check_resolution, validate

BLOCK_SAMPLES = 1 << 18


class Prepared:
    """What every render of one scene shares: view, plane maps, colours, pixel-centre hits."""
    def __init__(self, scene):
        validate(scene)
        self.scene = scene
        self.width, self.height = check_resolution(scene.resolution)
        self.view = View.of(scene)
        self.maps = [PlaneMap.of(self.view, plane) for plane in scene.planes]
        colours = [scene.world]
        for plane in scene.planes:
            colours += [np.multiply(plane.color1, plane.strength), np.multiply(plane.color2, plane.strength)]
        self.colours = np.array(colours, dtype=np.float64)
        # Texture scale folded into the homography (the node's co * scale).
        self.rows = [np.vstack([m.rows[:3] * plane.scale, m.rows[3:]]) for m, plane in zip(self.maps, scene.planes)]
        self.z_parity = [_constant_z_parity(plane) for plane in scene.planes]
        self._centre = None

    @property
    def centre(self):
        """(distance, image direction of the normal) at each pixel centre, rows bottom-up."""
        if self._centre is None:
            distance, _, direction = centre_hits(self.view, self.maps)
            self._centre = (distance, direction)
        return self._centre


def _constant_z_parity(plane):
    """Parity of the texture's z on the plane when it is constant there (Object and
    Generated coordinates of an unrotated texture space), else None."""
    texture = np.array(plane.texture_matrix, dtype=np.float64)
    if np.abs(texture[2, :2]).max() > 1e-12 * max(1.0, np.abs(texture[:3, :3]).max()):
        return None
    z = np.float32(texture[2, 3]) * np.float32(plane.scale)
    return int(_parity(z)) % 2


def _affine(row, px, py, ox, oy):
    base = (row[0] * px + row[1] * py + row[2]).astype(np.float32)[:, None]
    return base + (np.float32(row[0]) * ox + np.float32(row[1]) * oy)


def _parity(value):
    return np.floor((value + _NUDGE) * _SHRINK)


def _classify(prepared, px, py, offsets):
    """Sample classes: 0 world, 1 + 2p plane p colour 1, 2 + 2p colour 2."""
    ox, oy = offsets[..., 0], offsets[..., 1]
    near, far = prepared.view.clip
    best = None
    classes = None
    for index, rows in enumerate(prepared.rows):
        w = _affine(rows[4], px, py, ox, oy)
        inverse = np.float32(1.0) / w
        depth = _affine(rows[3], px, py, ox, oy) * inverse
        visible = (depth >= near) & (depth <= far)
        fx = _parity(_affine(rows[0], px, py, ox, oy) * inverse)
        fy = _parity(_affine(rows[1], px, py, ox, oy) * inverse)
        half = (fx + fy) * np.float32(0.5)
        same = half == np.floor(half)                   # x and y parities equal
        z_parity = prepared.z_parity[index]
        if z_parity is None:
            colour1 = same == ((_parity(_affine(rows[2], px, py, ox, oy) * inverse) % 2) == 1)
        else:
            colour1 = same if z_parity else ~same
        plane_classes = np.where(colour1, np.int8(1 + 2 * index), np.int8(2 + 2 * index))
        if best is None:
            classes = np.where(visible, plane_classes, np.int8(0))
            best = np.where(visible, depth, np.float32(np.inf)) if len(prepared.rows) > 1 else None
        else:
            nearer = visible & (depth < best)
            classes = np.where(nearer, plane_classes, classes)
            best = np.where(nearer, depth, best)
    return classes


def _shade_block(prepared, pattern, n, first, last):
    pixels = np.arange(first, last)
    py, px = np.divmod(pixels, prepared.width)
    offsets = pattern.offsets(first, last)
    classes = _classify(prepared, px.astype(np.float64), py.astype(np.float64), offsets)
    counts = np.stack([np.count_nonzero(classes == k, axis=1) for k in range(len(prepared.colours))], axis=1)
    return (counts @ prepared.colours / n).astype(np.float32)


def render(prepared, pattern, n, control=None, threads=None, block_samples=BLOCK_SAMPLES):
    """The image (height, width, 3) float32 linear RGB, top row first."""
    total = prepared.width * prepared.height
    step = max(1, block_samples // n)
    starts = range(0, total, step)
    out = np.empty((total, 3), dtype=np.float32)
    threads = threads or os.cpu_count() or 1
    if control is not None:
        control.array[1:] = (0, len(starts))
    with concurrent.futures.ThreadPoolExecutor(threads) as pool:
        pending = {}
        for start in starts:
            pending[start] = pool.submit(_shade_block, prepared, pattern, n, start, min(total, start + step))
        try:
            for done, start in enumerate(starts, 1):
                if control is not None and control.cancelled:
                    raise Cancelled("render cancelled")
                out[start:start + step] = pending.pop(start).result()
                if control is not None:
                    control.array[1] = done
        except BaseException:
            for future in pending.values():
                future.cancel()
            raise
    return out.reshape(prepared.height, prepared.width, 3)[::-1].copy()
