"""Image files: formats, channels, sRGB decoding, bit-exact EXR, refusing bad files."""
import os

import numpy as np
import OpenImageIO as oiio
import pytest

from rank1_lattice.errors import BudgetError, ParameterError
from rank1_lattice.limits import set_budget
from rank1_lattice.texture import image_io


def write(path, pixels, fmt):
    spec = oiio.ImageSpec(pixels.shape[1], pixels.shape[0], pixels.shape[2], fmt)
    spec.attribute("oiio:UnassociatedAlpha", 1)      # store the values as given
    out = oiio.ImageOutput.create(str(path))
    assert out.open(str(path), spec) and out.write_image(np.ascontiguousarray(pixels))
    out.close()


@pytest.mark.parametrize("channels", [1, 3, 4])
@pytest.mark.parametrize("fmt, step", [("uint8", 255), ("uint16", 65535)])
def test_integer_files_decode_srgb_and_keep_alpha(tmp_path, channels, fmt, step):
    rng = np.random.default_rng(channels)
    codes = rng.integers(0, step + 1, size=(5, 7, channels))
    path = tmp_path / f"x{channels}.png"
    write(path, (codes / step).astype(np.float32), fmt)
    image = image_io.read_image(path)
    assert image.pixels.shape == (5, 7, channels) and image.pixels.dtype == np.float32
    encoded = codes / step
    # IEC 61966-2-1 decoding, written out independently of image_io
    linear = np.where(encoded <= 0.04045, encoded / 12.92, ((encoded + 0.055) / 1.055) ** 2.4)
    colour = [c for c in range(channels) if not (channels == 4 and c == 3)]
    assert np.allclose(image.pixels[..., colour], linear[..., colour], atol=1e-6)
    if channels == 4:
        assert image.alpha == 3
        assert np.allclose(image.pixels[..., 3], encoded[..., 3], atol=1e-7)   # alpha stays linear
    assert image.transfer == "srgb"


def test_exr_is_linear_and_bit_exact(tmp_path):
    rng = np.random.default_rng(1)
    pixels = (rng.standard_normal((6, 9, 4)) * 1e3).astype(np.float32)
    pixels[0, 0, 0] = np.float32(1e-40)                 # a subnormal survives too
    path = tmp_path / "a.exr"
    image_io.write_exr(path, pixels, ("R", "G", "B", "A"), {"rank1:x": "12345678901234567890"})
    back, channels, meta = image_io.read_exr(path)
    assert back.tobytes() == pixels.tobytes()
    assert channels == ("R", "G", "B", "A") and meta["rank1:x"] == "12345678901234567890"
    image = image_io.read_image(path)
    assert image.transfer == "linear" and image.pixels.tobytes() == pixels.tobytes()


def test_exr_never_overwrites_unless_asked(tmp_path):
    path = tmp_path / "keep.exr"
    path.write_bytes(b"precious")
    with pytest.raises(ParameterError, match="exists"):
        image_io.write_exr(path, np.zeros((2, 2, 1), np.float32), ("Y",))
    assert path.read_bytes() == b"precious"
    image_io.write_exr(path, np.zeros((2, 2, 1), np.float32), ("Y",), overwrite=True)
    assert image_io.read_exr(path)[0].shape == (2, 2, 1)


def test_bad_files_are_clear_errors(tmp_path):
    with pytest.raises(ParameterError, match="not a readable file"):
        image_io.read_image(tmp_path / "missing.png")
    empty = tmp_path / "empty.png"
    empty.write_bytes(b"")
    with pytest.raises(ParameterError, match="empty"):
        image_io.read_image(empty)
    text = tmp_path / "notes.png"
    text.write_text("not an image at all")
    with pytest.raises(ParameterError, match="cannot read"):
        image_io.read_image(text)
    good = tmp_path / "good.png"
    write(good, np.random.default_rng(0).random((64, 64, 3)).astype(np.float32), "uint8")
    data = good.read_bytes()
    for cut in (len(data) // 2, 60):
        broken = tmp_path / f"cut{cut}.png"
        broken.write_bytes(data[:cut])
        with pytest.raises(ParameterError, match="damaged|truncated|cannot read"):
            image_io.read_image(broken)


def test_non_finite_pixels_are_refused(tmp_path):
    pixels = np.ones((4, 4, 3), np.float32)
    pixels[2, 1, 0] = np.nan
    pixels[3, 3, 2] = np.inf
    path = tmp_path / "nan.exr"
    image_io.write_exr(path, pixels, ("R", "G", "B"))
    image = image_io.read_image(path)
    with pytest.raises(ParameterError, match="2 NaN/Inf pixel values.*column 1, row 2"):
        image_io.check_finite(image)


def test_memory_budget_refuses_before_reading(tmp_path):
    path = tmp_path / "big.exr"
    image_io.write_exr(path, np.zeros((256, 256, 3), np.float32), ("R", "G", "B"))
    set_budget(1 << 20)
    try:
        with pytest.raises(BudgetError, match=r"256x256x3 needs .* MiB"):
            image_io.read_image(path)
    finally:
        set_budget(None)


def test_srgb_round_trip():
    values = np.linspace(0, 1, 1001, dtype=np.float32)
    assert np.allclose(image_io.linear_to_srgb(image_io.srgb_to_linear(values)), values, atol=1e-6)
