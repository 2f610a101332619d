"""Image files in and out through OpenImageIO, as linear float32.

Pixels are (H, W, C) float32 arrays, row 0 at the top of the picture (the
order OpenImageIO and every file format use), all channels kept (grey, RGB,
RGBA, or more).  8/16-bit files whose colour space is sRGB (PNG, JPEG, ...)
are decoded to linear light; alpha, float files (EXR, HDR) and files tagged
linear are taken as they are.  Domain coordinates (see lattice_texture.py)
put y up, so row r of an H-row image is at y = (H - 1 - r + 0.5) / H.
"""
import dataclasses
import os

import numpy as np
from ..oiio import lazy as oiio

from ..errors import ParameterError
from ..fileio import atomic_output
from ..limits import check_allocation

LINEAR_NAMES = ("linear", "lin_rec709", "lin_srgb", "scene_linear", "raw", "acescg",
                "lin_ap1", "lin_ap0", "aces2065-1")


@dataclasses.dataclass
class Image:
    pixels: np.ndarray          # (H, W, C) float32, linear, row 0 at the top
    channels: tuple             # channel names, e.g. ("R", "G", "B", "A")
    source: str                 # file name (or datablock name) it came from
    transfer: str = "linear"    # what was decoded: "srgb" or "linear"
    alpha: int = -1             # index of the alpha channel, -1 if none

    @property
    def height(self):
        return self.pixels.shape[0]

    @property
    def width(self):
        return self.pixels.shape[1]


def srgb_to_linear(values):
    values = np.asarray(values, dtype=np.float32)
    return np.where(values <= 0.04045, values / 12.92,
                    ((values + 0.055) / 1.055) ** 2.4).astype(np.float32)


def linear_to_srgb(values):
    values = np.clip(np.asarray(values, dtype=np.float32), 0.0, 1.0)
    return np.where(values <= 0.0031308, values * 12.92,
                    1.055 * values ** (1.0 / 2.4) - 0.055).astype(np.float32)


def _first_line(message):
    """OpenImageIO's messages can span lines; errors here are one line."""
    lines = (message or "").strip().splitlines()
    return lines[0] if lines else ""


def _is_linear(spec):
    if spec.format.basetype in (oiio.FLOAT, oiio.HALF, oiio.DOUBLE):
        return True
    name = spec.get_string_attribute("oiio:ColorSpace").lower()
    return any(tag in name for tag in LINEAR_NAMES)


def working_set_bytes(width, height, channels):
    """Peak bytes of a bake: float32 pixels and copies, int64 index maps, tensors."""
    return width * height * (4 * channels * 6 + 8 * 6 + 4 * 12)


def _open(path, parameter):
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise ParameterError(f"{parameter}: {path} is not a readable file")
    if os.path.getsize(path) == 0:
        raise ParameterError(f"{parameter}: {path} is empty (0 bytes)")
    config = oiio.ImageSpec()
    config.attribute("oiio:UnassociatedAlpha", 1)     # keep colour as stored, not premultiplied
    handle = oiio.ImageInput.open(path, config)
    if handle is None:
        raise ParameterError(f"{parameter}: cannot read {path}: {_first_line(oiio.geterror()) or 'unknown format'}")
    return handle, handle.spec()


def read_image(path, parameter="IMAGE"):
    """Read an image file as linear float32 (H, W, C), first subimage."""
    handle, spec = _open(path, parameter)
    try:
        if spec.width < 1 or spec.height < 1 or spec.nchannels < 1:
            raise ParameterError(f"{parameter}: {path} has no pixels ({spec.width}x{spec.height})")
        check_allocation(working_set_bytes(spec.width, spec.height, spec.nchannels),
                         f"{parameter}: baking {spec.width}x{spec.height}x{spec.nchannels}")
        pixels = handle.read_image(0, 0, 0, spec.nchannels, "float")
        if pixels is None or handle.has_error:
            raise ParameterError(f"{parameter}: {path} is damaged or truncated: "
                                 f"{_first_line(handle.geterror()) or 'no pixel data'}")
    finally:
        handle.close()
    pixels = np.ascontiguousarray(np.asarray(pixels, dtype=np.float32).reshape(
        spec.height, spec.width, spec.nchannels))
    alpha = spec.alpha_channel
    transfer = "linear"
    if not _is_linear(spec):
        transfer = "srgb"
        colour = [c for c in range(spec.nchannels) if c != alpha]
        pixels[..., colour] = srgb_to_linear(pixels[..., colour])
    names = tuple(spec.channelnames) or tuple(f"C{c}" for c in range(spec.nchannels))
    return Image(pixels, names, os.path.basename(path), transfer, alpha)


def check_finite(image, parameter="IMAGE"):
    """Refuse NaN or Inf pixels: cell averages and errors would be meaningless."""
    bad = ~np.isfinite(image.pixels)
    if bad.any():
        row, col, _ = np.argwhere(bad)[0]
        raise ParameterError(
            f"{parameter}: {image.source} has {int(bad.sum())} NaN/Inf pixel values "
            f"(first at column {col}, row {row} from the top); pixels must be finite")


def write_exr(path, pixels, channels, metadata=None, overwrite=False, parameter="--out"):
    """Write float32 pixels (H, W, C) to OpenEXR, lossless (zip), with string metadata.

    Returns the path.  The file appears only when complete; an existing
    file is kept unless overwrite.
    """
    pixels = np.ascontiguousarray(pixels, dtype=np.float32)
    if pixels.ndim == 2:
        pixels = pixels[..., None]
    height, width, count = pixels.shape
    spec = oiio.ImageSpec(width, height, count, "float")
    spec.channelnames = tuple(channels)
    if "A" in channels:
        spec.alpha_channel = list(channels).index("A")
    spec.attribute("compression", "zip")
    spec.attribute("oiio:ColorSpace", "lin_rec709")
    for key, value in (metadata or {}).items():
        spec.attribute(key, str(value))
    with atomic_output(path, overwrite, parameter, suffix=".exr") as tmp:
        out = oiio.ImageOutput.create(tmp)
        if out is None or not out.open(tmp, spec):
            raise ParameterError(f"{parameter}: cannot write {path}: {_first_line(oiio.geterror())}")
        ok = out.write_image(pixels)
        error = out.geterror()
        out.close()
        if not ok:
            raise ParameterError(f"{parameter}: writing {path} failed: {_first_line(error)}")
    return path


def read_exr(path, prefix="rank1:", parameter="FILE"):
    """(pixels float32 (H, W, C), channel names, {key: str} metadata under prefix), unconverted."""
    handle, spec = _open(path, parameter)
    try:
        pixels = handle.read_image(0, 0, 0, spec.nchannels, "float")
        if pixels is None or handle.has_error:
            raise ParameterError(f"{parameter}: {path} is damaged: {_first_line(handle.geterror())}")
    finally:
        handle.close()
    pixels = np.asarray(pixels, dtype=np.float32).reshape(spec.height, spec.width, spec.nchannels)
    metadata = {a.name: str(a.value) for a in spec.extra_attribs if a.name.startswith(prefix)}
    return pixels, tuple(spec.channelnames), metadata


def write_preview(path, pixels, overwrite=True):
    """An 8-bit sRGB PNG of linear pixels (for pictures in reports)."""
    pixels = np.asarray(pixels, dtype=np.float32)
    if pixels.ndim == 2:
        pixels = pixels[..., None]
    count = min(pixels.shape[2], 3) if pixels.shape[2] != 2 else 1
    rgb = linear_to_srgb(pixels[..., :count])
    spec = oiio.ImageSpec(pixels.shape[1], pixels.shape[0], count, "uint8")
    with atomic_output(path, overwrite, "preview", suffix=".png") as tmp:
        out = oiio.ImageOutput.create(tmp)
        out.open(tmp, spec)
        out.write_image(np.ascontiguousarray(rgb))
        out.close()
    return path
