"""Least-squares samples and the new baselines, against dense numpy oracles built column by column."""
import numpy as np
import pytest

import oracle
from texture_helpers import stripes

from rank1_lattice.control import Control
from rank1_lattice.errors import Cancelled
from rank1_lattice.texture import baselines, fit
from rank1_lattice.texture.geometry import LatticeGeometry
from rank1_lattice.texture.lattice_texture import bake_samples
from rank1_lattice.texture.reconstruct import reconstruct

CASES = [(89, (1, 55), (1, 1), 24, 20), (144, (1, 89), (2, 1), 40, 18), (97, (1, 33), (1, 1), 9, 11)]


def geometry(n, g, aspect):
    return LatticeGeometry(n, g, oracle.reduced_basis(n, g, aspect), aspect)


def dense_matrix(geo, width, height, method):
    """A column by column: the reconstruction of each unit sample (an independent route to A)."""
    eye = np.eye(geo.n, dtype=np.float32)
    return np.stack([reconstruct(geo, eye[:, j:j + 1], width, height, method).ravel() for j in range(geo.n)], axis=1)


@pytest.mark.parametrize("n, g, aspect, width, height", CASES)
@pytest.mark.parametrize("method", ["nearest", "linear"])
def test_normal_equations_equal_the_dense_ones(n, g, aspect, width, height, method):
    geo = geometry(n, g, aspect)
    pixels = np.random.default_rng(n).random((height, width, 2)).astype(np.float32)
    a = dense_matrix(geo, width, height, method).astype(np.float64)
    equations = fit.NormalEquations(geo, pixels, method)
    x = np.random.default_rng(1).standard_normal((n, 2))
    assert np.allclose(equations.apply(x), a.T @ (a @ x), atol=1e-9)
    assert np.allclose(equations.rhs, a.T @ pixels.reshape(-1, 2), atol=1e-9)
    direct = np.mean((reconstruct(geo, x.astype(np.float32), width, height, method) - pixels) ** 2, dtype=np.float64)
    assert equations.error(x.astype(np.float32)) == pytest.approx(direct, rel=1e-5)


@pytest.mark.parametrize("n, g, aspect, width, height", CASES[:2])
def test_fitted_samples_are_the_least_squares_solution(n, g, aspect, width, height):
    geo = geometry(n, g, aspect)
    pixels = stripes(width, height, 30.0, 5.0, channels=3)
    a = dense_matrix(geo, width, height, "linear").astype(np.float64)
    best = np.linalg.lstsq(a, pixels.reshape(-1, 3).astype(np.float64), rcond=None)[0]
    samples = bake_samples(pixels, geo, "linear", "fit")
    def error(x):
        return np.mean((a @ x - pixels.reshape(-1, 3)) ** 2)
    assert error(samples) == pytest.approx(error(best), rel=1e-4)
    assert error(samples) < error(bake_samples(pixels, geo, "linear", "average"))


def test_fit_reports_progress_and_cancels():
    geo = geometry(144, (1, 89), (1, 1))
    pixels = stripes(64, 64, 20.0, 4.0)
    steps = []
    fit.fitted_samples(geo, pixels, "linear", np.zeros((144, 3)), report=lambda i, f: steps.append((i, f)))
    assert len(steps) > 1 and all(0.0 <= f <= 1.0 for _, f in steps) and steps[-1][1] == 1.0
    control = Control()
    control.cancel()
    with pytest.raises(Cancelled):
        fit.fitted_samples(geo, pixels, "linear", np.zeros((144, 3)), control=control)


def test_unreached_samples_keep_their_start():
    geo = geometry(89, (1, 55), (1, 1))          # 89 samples, 16 pixels: most touch no pixel
    pixels = np.random.default_rng(2).random((4, 4, 1)).astype(np.float32)
    start = np.full((89, 1), 7.0)
    samples = fit.fitted_samples(geo, pixels, "nearest", start)
    untouched = fit.NormalEquations(geo, pixels, "nearest").diagonal == 0
    assert untouched.sum() >= 70 and np.all(samples[untouched] == 7.0)


def dense_up(size, target):
    return baselines.bilinear_up(np.eye(size, dtype=np.float64).reshape(size, 1, size).transpose(0, 2, 1)
                                 .reshape(size, size, 1), size, target)[..., 0]


def test_fitted_bilinear_grid_is_the_least_squares_grid():
    pixels = stripes(30, 22, 40.0, 4.0, channels=1).astype(np.float64)
    w, h = 7, 5
    # A: columns are the bilinear upsampling of each unit texel, built through bilinear_up itself
    cols = []
    for j in range(w * h):
        unit = np.zeros((h, w, 1), np.float32)
        unit.flat[j] = 1.0
        cols.append(baselines.bilinear_up(unit, 30, 22).ravel())
    a = np.stack(cols, axis=1).astype(np.float64)
    best = np.linalg.lstsq(a, pixels.ravel(), rcond=None)[0]
    got = baselines.fitted_bilinear(pixels.astype(np.float32), w, h).ravel()
    assert np.allclose(got, best, atol=1e-4)


def test_lanczos_keeps_constants_and_beats_nothing_else_blindly():
    flat = np.full((40, 50, 3), 0.3, np.float32)
    assert np.allclose(baselines.lanczos_down(flat, 13, 9), 0.3, atol=1e-6)
    pixels = stripes(128, 128, 10.0, 12.0)
    mse, prefilter, grid = baselines.plain_texture(pixels, 256)
    box = baselines.mse(baselines.regular_grid(pixels, 256, "linear", "average")[0], pixels)
    lanczos = baselines.mse(baselines.regular_grid(pixels, 256, "linear", "lanczos")[0], pixels)
    assert mse == min(box, lanczos) and grid == (16, 16)
    assert prefilter == ("average" if box <= lanczos else "lanczos")


@pytest.mark.parametrize("n, width, height", [(16384, 1024, 1024), (1000, 300, 200), (4096, 1024, 512)])
def test_grid_geometry_is_the_regular_grid(n, width, height):
    geo = baselines.grid_geometry(n, width, height)
    h, w = geo.g
    assert w * h == geo.n <= n and 2 * geo.n >= n
    assert abs(np.log((w / h) / (width / height))) <= np.log1p(baselines.ASPECT_TOLERANCE)
    points = {tuple(p) for p in geo.points_int().tolist()}
    assert points == {(a * h, b * w) for a in range(w) for b in range(h)}     # n-scaled grid points, once each


def test_linear_on_the_grid_lattice_is_periodic_bilinear():
    geo = baselines.grid_geometry(1000, 96, 80)
    h, w = geo.g
    samples = np.random.default_rng(3).random((geo.n, 2)).astype(np.float32)
    table = np.empty((w, h, 2), np.float32)                       # by grid position (a, b)
    points = geo.points_int()
    table[points[:, 0] // h, points[:, 1] // w] = samples
    u = (np.arange(96) + 0.5) / 96
    v = (80 - np.arange(80) - 0.5) / 80
    x, y = u * w, v * h
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    fx, fy = (x - x0)[None, :, None], (y - y0)[:, None, None]
    a0, a1, b0, b1 = x0 % w, (x0 + 1) % w, y0 % h, (y0 + 1) % h
    expected = (table[a0[None, :], b0[:, None]] * (1 - fx) * (1 - fy) + table[a1[None, :], b0[:, None]] * fx * (1 - fy)
                + table[a0[None, :], b1[:, None]] * (1 - fx) * fy + table[a1[None, :], b1[:, None]] * fx * fy)
    assert np.allclose(reconstruct(geo, samples, 96, 80, "linear"), expected, atol=1e-6)


def test_the_margin_repeats_the_edges_and_has_no_weight():
    from rank1_lattice.texture import domain
    pixels = np.arange(12, dtype=np.float32).reshape(3, 4, 1)
    assert domain.pad_for(3, 4, 3) == (4, 4) and domain.pad_for(3, 4, 3, tileable=True) == (0, 0)
    out, mask = domain.padded(pixels, (2, 1))
    assert out.shape == (4, 6, 1) and np.array_equal(out[1:, :4], pixels)       # the image at the bottom left
    assert np.array_equal(out[0, :4], pixels[0]) and np.array_equal(out[1:, 4:, 0], pixels[:, 3:4, 0].repeat(2, 1))
    assert mask.sum() == 12 and np.all(mask[1:, :4] == 1)
    assert domain.padded(pixels, (0, 0)) == (pixels, None)
    assert domain.uv_scale((4, 3), (2, 1)) == (4 / 6, 3 / 4)
