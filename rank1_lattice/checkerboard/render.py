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
from .checker import NUDGE, SHRINK
from .footprint import pixel_footprints
from .projection import PlaneMap, View, centre_directions, centre_planes
from .samplers import PixelCentres
from .scene import check_resolution, validate

BLOCK_SAMPLES = 1 << 16     # small blocks stay in cache: faster than large ones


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
        self.rows = [_texture_rows(m.rows, plane.scale) for m, plane in zip(self.maps, scene.planes)]
        self.z_parity = [_constant_z_parity(plane) for plane in scene.planes]
        self._centre = None

    @property
    def centre(self):
        """samplers.PixelCentres: distance, image direction of the normal and footprint at
        each pixel centre, rows bottom-up."""
        if self._centre is None:
            # the functions hold what they read, not self: no reference cycle
            # keeps a finished image's arrays alive until the collector runs
            view, maps, planes = self.view, self.maps, self.scene.planes
            depth, plane_index = centre_planes(view, maps)
            self._centre = PixelCentres(lambda: centre_directions(view, maps, depth, plane_index),
                                        lambda: pixel_footprints(view, planes, plane_index))
        return self._centre


def _texture_rows(rows, scale):
    """Fold the node's co * scale and the checker's (p + 1e-6) * 0.999999 into the
    homography, so that floor(row · s / w) is the checker's floor directly.  This
    agrees with checker.py to within a float32 rounding (tests check it)."""
    rows = rows.copy()
    nudge, shrink = float(NUDGE), float(SHRINK)
    rows[:3] = (rows[:3] * scale + nudge * rows[4]) * shrink
    return rows


def _constant_z_parity(plane):
    """Parity of the texture's z on the plane when it is constant there (Object and
    Generated coordinates of an unrotated texture space), else None."""
    texture = np.array(plane.texture_matrix, dtype=np.float64)
    if np.abs(texture[2, :2]).max() > 1e-12 * max(1.0, np.abs(texture[:3, :3]).max()):
        return None
    z = np.float32(texture[2, 3]) * np.float32(plane.scale)
    return int(np.floor((z + NUDGE) * SHRINK)) % 2


def _affine(row, px, py, ox, oy, out):
    """row · (px + ox, py + oy, 1) into out: per-pixel part in float64, offsets in float32."""
    np.multiply(np.float32(row[0]), ox, out=out)
    out += np.float32(row[1]) * oy
    out += (row[0] * px + row[1] * py + row[2]).astype(np.float32)[:, None]
    return out


def _floor_sum(rows, px, py, ox, oy, inverse, scratch, out):
    """floor(tex_x) + floor(tex_y), nudged as the checker does."""
    _affine(rows[0], px, py, ox, oy, out)
    out *= inverse
    np.floor(out, out=out)
    _affine(rows[1], px, py, ox, oy, scratch)
    scratch *= inverse
    np.floor(scratch, out=scratch)
    out += scratch
    return out


def _counts(prepared, px, py, offsets):
    """Per pixel, the number of samples in each class: 0 world, 1 + 2p plane p
    colour 1, 2 + 2p plane p colour 2."""
    ox, oy = offsets[0], offsets[1]
    shape = np.broadcast_shapes((len(px), 1), ox.shape)
    near, far = prepared.view.clip
    inverse, scratch, parity = (np.empty(shape, np.float32) for _ in range(3))
    counts = np.zeros((len(px), len(prepared.colours)), dtype=np.int64)
    single = len(prepared.rows) == 1
    best = None if single else np.full(shape, np.inf, np.float32)
    classes = None if single else np.zeros(shape, np.int8)
    for index, rows in enumerate(prepared.rows):
        _affine(rows[4], px, py, ox, oy, inverse)
        np.divide(np.float32(1.0), inverse, out=inverse)
        depth = _affine(rows[3], px, py, ox, oy, np.empty(shape, np.float32))
        depth *= inverse
        visible = (depth >= near) & (depth <= far)
        _floor_sum(rows, px, py, ox, oy, inverse, scratch, parity)
        parity *= np.float32(0.5)
        odd = parity != np.floor(parity)              # x and y parities differ
        z_parity = prepared.z_parity[index]
        if z_parity is None:
            _affine(rows[2], px, py, ox, oy, scratch)
            scratch *= inverse
            colour1 = odd != ((np.floor(scratch) % 2) == 1)
        else:
            colour1 = ~odd if z_parity else odd       # factor 1 when (x == y parity) == z parity
        if single:
            visible_count = np.count_nonzero(visible, axis=1)
            counts[:, 1] = np.count_nonzero(colour1 & visible, axis=1)
            counts[:, 2] = visible_count - counts[:, 1]
            counts[:, 0] = shape[1] - visible_count
            return counts
        nearer = visible & (depth < best)
        np.copyto(best, depth, where=nearer)
        np.copyto(classes, np.where(colour1, np.int8(1 + 2 * index), np.int8(2 + 2 * index)), where=nearer)
    for k in range(len(prepared.colours)):
        counts[:, k] = np.count_nonzero(classes == k, axis=1)
    return counts


def _shade_block(prepared, pattern, first, last):
    pixels = np.arange(first, last)
    py, px = np.divmod(pixels, prepared.width)
    with np.errstate(divide="ignore", invalid="ignore"):   # w = 0 on the horizon: a miss
        counts = _counts(prepared, px.astype(np.float64), py.astype(np.float64), pattern.offsets(first, last))
    return (counts @ prepared.colours / pattern.count).astype(np.float32)


def render(prepared, pattern, control=None, threads=None, block_samples=BLOCK_SAMPLES, on_progress=None):
    """The image (height, width, 3) float32 linear RGB, top row first.

    on_progress(fraction) is called after each block in the calling thread
    (a Blender engine polls test_break there and cancels the Control).
    """
    total = prepared.width * prepared.height
    step = max(1, block_samples // pattern.count)
    starts = range(0, total, step)
    out = np.empty((total, 3), dtype=np.float32)
    threads = threads or os.cpu_count() or 1
    if control is not None:
        control.report(0, len(starts))
    # A bounded window of queued blocks: Ctrl-C or a cancel then waits for a
    # few blocks, not for the cancellation of every queued one (tens of
    # thousands at a reference's spp).
    window = 2 * threads
    with concurrent.futures.ThreadPoolExecutor(threads) as pool:
        pending = {}

        def submit(index):
            if index < len(starts):
                start = starts[index]
                pending[index] = pool.submit(_shade_block, prepared, pattern, start, min(total, start + step))

        for index in range(window):
            submit(index)
        try:
            for index, start in enumerate(starts):
                if control is not None and control.cancelled:
                    raise Cancelled("render cancelled")
                out[start:start + step] = pending.pop(index).result()
                submit(index + window)
                if control is not None:
                    control.report(index + 1)
                if on_progress is not None:
                    on_progress((index + 1) / len(starts))
        except BaseException:
            for future in pending.values():
                future.cancel()
            raise
    return out.reshape(prepared.height, prepared.width, 3)[::-1].copy()
