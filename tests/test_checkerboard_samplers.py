"""Pixel sampling patterns."""
import math

import numpy as np
import pytest

import rank1_lattice as rl
from rank1_lattice import ParameterError
from rank1_lattice.checkerboard import samplers
from rank1_lattice.checkerboard.footprint import Footprints


def pixel_centres(distance, direction, ratio=None, angle=None):
    """PixelCentres for hand-made per-pixel data (gradients unused by these samplers)."""
    shape = distance.shape
    ratio = np.full(shape, np.nan) if ratio is None else ratio
    angle = np.zeros(shape) if angle is None else angle
    return samplers.PixelCentres((distance, direction), Footprints(np.full((3, 2) + shape, np.nan), ratio, angle))


@pytest.mark.parametrize("n", [1, 4, 12, 16, 7])
def test_jittered_puts_one_sample_in_every_stratum(n):
    a, b = samplers.grid_shape(n)
    assert a * b == n and a <= b
    offsets = samplers.Jittered(n, seed=2).offsets(0, 50)
    assert offsets.shape == (2, 50, n)
    cells = np.floor(offsets[0] * a).astype(int) + a * np.floor(offsets[1] * b).astype(int)
    assert all(sorted(row) == list(range(n)) for row in cells)


def test_grid_shapes():
    assert samplers.grid_shape(16) == (4, 4)
    assert samplers.grid_shape(12) == (3, 4)
    assert samplers.grid_shape(7) == (1, 7)


def test_jittered_halves_partition_the_grid():
    full = samplers.Jittered(16, 0)
    halves = [samplers.Jittered(16, 0, part) for part in (0, 1)]
    assert [h.count for h in halves] == [8, 8]
    corners = np.concatenate([h.corner for h in halves], axis=2)
    assert sorted(map(tuple, corners[:, 0].T)) == sorted(map(tuple, full.corner[:, 0].T))


def test_random_and_shifted_lattice_stay_in_the_pixel():
    for pattern in (samplers.Uniform(9, 1), samplers.make("mmd-shift", 9, 1)):
        offsets = pattern.offsets(10, 60)
        assert offsets.shape == (2, 50, 9)
        assert offsets.min() >= 0 and offsets.max() < 1


@pytest.mark.parametrize("n", [4, 9, 16, 25, 64])
def test_mmd_lattice_is_the_exact_search_result_centred(n):
    g = rl.search(n).g
    pattern = samplers.make("mmd", n)
    points = pattern.offsets(0, 5)[:, 0].T
    assert pattern.offsets(0, 5).shape == (2, 1, n)
    raw = rl.points(n, g)
    shift = np.array([math.gcd(g[0], n), math.gcd(g[1], n)]) / (2 * n)
    np.testing.assert_allclose(np.sort(points, axis=0), np.sort((raw + shift) % 1.0, axis=0), atol=1e-7)
    np.testing.assert_allclose(points.mean(axis=0), 0.5, atol=1e-6)   # centroid on the pixel centre
    uncentred = samplers.make("mmd", n, centre=False).offsets(0, 1)[:, 0].T
    np.testing.assert_allclose(uncentred, raw, atol=1e-7)


def test_line_lattice_is_centred_on_the_pixel_midline():
    # g = (0, 1): all x are 0; centring moves them to x = 1/2, the pixel's midline.
    points = samplers.lattice_points(16, (0, 1))
    np.testing.assert_allclose(points[:, 0], 0.5)
    np.testing.assert_allclose(np.sort(points[:, 1]), (np.arange(16) + 0.5) / 16)


def test_anisotropic_uses_mmd_near_and_the_searched_lattice_far():
    height, width, n, bins = 4, 6, 16, 90
    distance = np.full((height, width), 10.0)
    distance[0] = 2.0                                      # near row: MMD
    distance[1, 0] = np.inf                                 # a miss: MMD
    direction = np.zeros((height, width, 2))
    direction[..., 1] = 1.0                                 # straight up: 90 degrees
    direction[3] = (1.0, 1.0)                               # 45 degrees
    pattern = samplers.make("anisotropic", n, 0, pixel_centres(distance, direction), threshold=5.0, bins=bins)
    offsets = pattern.offsets(0, height * width).reshape(2, height, width, n)
    mmd = samplers.make("mmd", n).offsets(0, 1)[:, 0]
    for row, col in [(0, 0), (0, 5), (1, 0)]:
        np.testing.assert_array_equal(offsets[:, row, col], mmd)
    for row, angle in [(1, 90.0), (2, 90.0), (3, 45.0)]:
        expected = samplers.lattice_points(n, rl.anisotropic_search(n, 0.0, angle=angle).g)
        np.testing.assert_allclose(offsets[:, row, 3].T, expected, atol=1e-7)
    assert pattern.used == 2
    assert pattern.anisotropic_fraction == pytest.approx(17 / 24)


def test_lattices_are_searched_once():
    samplers.anisotropic_lattice.cache_clear()
    samplers.anisotropic_lattice(16, 90.0)
    samplers.anisotropic_lattice(16, 90.0)
    info = samplers.anisotropic_lattice.cache_info()
    assert (info.hits, info.misses) == (1, 1)


@pytest.mark.parametrize("value", [0, -3, True, 2.5, (1 << 20) + 1])
def test_bad_sample_counts_are_refused(value):
    with pytest.raises(ParameterError, match=r"spp must be an integer in 1\.\.1048576"):
        samplers.check_spp(value)


@pytest.mark.parametrize("value", [-1.0, float("nan"), "x"])
def test_bad_thresholds_are_refused(value):
    with pytest.raises(ParameterError, match="threshold must be a distance >= 0"):
        samplers.check_threshold(value)


def test_unknown_sampler_is_refused():
    with pytest.raises(ParameterError, match="sampler must be one of footprint, footprint-isotropic, anisotropic, mmd"):
        samplers.make("sobol", 16)


@pytest.mark.parametrize("name", samplers.PER_PIXEL)
def test_per_pixel_samplers_need_the_pixel_centres(name):
    with pytest.raises(ParameterError, match="needs the pixel centres"):
        samplers.make(name, 16)


@pytest.mark.parametrize("value", [0.5, -1.0, float("nan"), "x"])
def test_bad_ratio_bounds_are_refused(value):
    with pytest.raises(ParameterError, match="ratio bound must be an axis ratio >= 1"):
        samplers.check_ratio_bound(value)


def test_the_sampler_list_is_one_source():
    assert samplers.SAMPLERS == tuple(name for name, _, _ in samplers.SAMPLER_INFO)
    assert len(set(samplers.SAMPLERS)) == len(samplers.SAMPLERS)
    assert samplers.LABELS["anisotropic"] == "Anisotropic Lattice (Paper, w = 0)"
    assert set(samplers.PER_PIXEL) <= set(samplers.SAMPLERS)
