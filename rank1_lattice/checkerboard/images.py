"""Image files: OpenEXR linear float for data, PNG (sRGB) for viewing."""
import numpy as np
from ..oiio import lazy as oiio

from ..fileio import atomic_output
from ..plot import write_png


def write_exr(image, path, overwrite=False, parameter="--out"):
    """Write a (height, width, 3) linear float image, top row first."""
    data = np.ascontiguousarray(image, dtype=np.float32)
    with atomic_output(path, overwrite, parameter, suffix=".exr") as tmp:
        spec = oiio.ImageSpec(data.shape[1], data.shape[0], data.shape[2], oiio.FLOAT)
        spec.attribute("compression", "zip")
        out = oiio.ImageOutput.create(tmp)
        if out is None or not out.open(tmp, spec) or not out.write_image(data):
            raise OSError(f"cannot write {path}: {oiio.geterror()}")
        out.close()
    return str(path)


def read_exr(path):
    """The RGB channels of an image file as (height, width, 3) float32."""
    source = oiio.ImageInput.open(str(path))
    if source is None:
        raise OSError(f"cannot read {path}: {oiio.geterror()}")
    try:
        data = source.read_image(0, 0, 0, 3, oiio.FLOAT)
    finally:
        source.close()
    if data is None:
        raise OSError(f"cannot read {path}")
    return np.asarray(data, dtype=np.float32).reshape(data.shape[0], data.shape[1], -1)[..., :3]


def to_display(image):
    """Linear RGB to sRGB-encoded values in 0..1 (Blender's 'Standard' view)."""
    x = np.clip(image, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055).astype(np.float32)


def write_display_png(pixels, path, overwrite=False, parameter="--out"):
    with atomic_output(path, overwrite, parameter, suffix=".png") as tmp:
        write_png(pixels, tmp)
    return str(path)
