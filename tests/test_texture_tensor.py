"""Structure tensors and the two closed-form lattice choices (paper, tensor)."""
import math

import numpy as np
import pytest

from texture_helpers import stripes

from rank1_lattice.errors import ParameterError
from rank1_lattice.texture import choose, structure_tensor as st


def test_gradient_of_a_ramp_is_its_slope_with_y_up():
    height, width = 40, 50
    cols = np.arange(width, dtype=np.float32)[None, :]
    rows = np.arange(height, dtype=np.float32)[:, None]
    ramp = (0.3 * cols - 0.2 * rows)[..., None]         # rows run down, so d/dy (y up) = +0.2
    gx, gy = st.gradients(ramp, sigma=1.5)
    inner = (slice(8, -8), slice(8, -8), 0)
    assert np.allclose(gx[inner], 0.3, atol=1e-4)
    assert np.allclose(gy[inner], 0.2, atol=1e-4)


@pytest.mark.parametrize("angle", [0.0, 30.0, 75.0, 90.0, 120.0, 160.0])
def test_dominant_eigenvector_follows_the_stripes(angle):
    pixels = stripes(96, 96, angle, period=12)
    lambda1, lambda2, vx, vy = st.eigen(*st.structure_tensor(pixels))
    inner = (slice(10, -10), slice(10, -10))
    cos = np.abs(vx[inner] * math.cos(math.radians(angle)) + vy[inner] * math.sin(math.radians(angle)))
    assert np.median(cos) > 0.999
    assert np.median(lambda2[inner] / lambda1[inner]) < 1e-3
    d, w, details = choose.tensor_parameters(pixels, st.DEFAULT_SIGMA)
    assert abs(d[0] * math.cos(math.radians(angle)) + d[1] * math.sin(math.radians(angle))) > 0.999
    assert w < 0.3 and details["coherence"] > 0.99


def test_paper_direction_handles_the_sign_ambiguity():
    # stripes at 178 degrees: eigenvectors near (1, 0) and (-1, 0) mean the same axis;
    # a plain average would cancel them, the folded one must not
    pixels = stripes(96, 96, 178.0, period=10)
    d, w, details = choose.paper_parameters(pixels, st.DEFAULT_SIGMA, st.DEFAULT_RHO, 12.0)
    assert abs(d[0] * math.cos(math.radians(178.0)) + d[1] * math.sin(math.radians(178.0))) > 0.999
    assert details["mean_ratio"] > 100          # strongly anisotropic, ratio guarded but large
    assert w == 0.0                             # 1 - ratio / A_max clipped at 0


def test_flat_image_falls_back_to_isotropic():
    flat = np.full((32, 32, 3), 0.5, np.float32)
    assert choose.tensor_parameters(flat, 1.0)[:2] == (None, 1.0)
    assert choose.paper_parameters(flat, 1.0, 2.0, 12.0)[:2] == (None, 1.0)


def test_isotropic_noise_gives_a_wide_tensor_width():
    rng = np.random.default_rng(3)
    noise = rng.random((128, 128, 1)).astype(np.float32)
    _, w, details = choose.tensor_parameters(noise, 1.0)
    assert details["coherence"] < 0.05 and w > 0.95


def test_sigma_range_is_checked():
    with pytest.raises(ParameterError, match="sigma"):
        st.gaussian_kernels(0.0)


def test_doubled_angle_orientation():
    angles = np.radians([170.0, -170.0, 175.0, -175.0])
    axis = choose.dominant_orientation(np.cos(angles), np.sin(angles))
    assert abs(abs(axis[0]) - 1.0) < 1e-12
    assert choose.dominant_orientation(np.array([1.0, 0.0]), np.array([0.0, 1.0])) is None
