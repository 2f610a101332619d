"""Regular-grid baseline: grid size, exact area averages, upsampling."""
import numpy as np
import pytest

from rank1_lattice.errors import ParameterError
from rank1_lattice.texture import baselines


def overlap_matrix(source, target):
    """Independent oracle: share of source pixel c in target cell j, by interval overlap."""
    m = np.zeros((target, source))
    for j in range(target):
        a, b = j * source / target, (j + 1) * source / target
        for c in range(source):
            m[j, c] = max(0.0, min(b, c + 1) - max(a, c)) / (source / target)
    return m


@pytest.mark.parametrize("w, h", [(7, 5), (13, 11), (20, 10), (1, 1), (39, 29)])
def test_box_down_is_the_exact_area_average(w, h):
    pixels = np.random.default_rng(w).random((30, 40, 2)).astype(np.float32)
    expected = np.einsum("ij,jkc,lk->ilc", overlap_matrix(30, h), pixels.astype(np.float64), overlap_matrix(40, w))
    assert np.allclose(baselines.box_down(pixels, w, h), expected, atol=1e-6)


def test_grid_size_keeps_the_aspect_and_at_most_n_pixels():
    assert baselines.grid_size(16384, 512, 512) == (128, 128)
    for n, width, height in [(16384, 1024, 512), (16384, 512, 600), (1000, 300, 100), (4, 2, 2)]:
        w, h = baselines.grid_size(n, width, height)
        assert w * h <= n and w * h >= 0.9 * n
        assert abs((w / h) / (width / height) - 1) < 0.05
    with pytest.raises(ParameterError, match="n must be"):
        baselines.grid_size(101, 10, 10)


def test_upsampling():
    small = np.arange(6, dtype=np.float32).reshape(2, 3, 1)
    near = baselines.nearest_up(small, 6, 4)
    assert np.array_equal(near[:, :, 0], np.repeat(np.repeat(small[:, :, 0], 2, axis=0), 2, axis=1))
    lin = baselines.bilinear_up(small, 6, 4)
    assert lin.min() >= 0 and lin.max() <= 5
    assert np.allclose(baselines.bilinear_up(np.full((3, 3, 2), 0.5, np.float32), 10, 7), 0.5)
    # a ramp stays a ramp inside (pixel centres aligned)
    ramp = np.arange(8, dtype=np.float32)[None, :, None].repeat(2, axis=0)
    up = baselines.bilinear_up(ramp, 16, 4)[0, 1:-1, 0]
    assert np.allclose(np.diff(up), 0.5)
