"""The shader lookup's arithmetic in float32 (no bpy): it equals reconstruct(), its addressing is exact
below 2^24, and lattices past that limit are refused with the limit named.

emulate() performs the node group's operations (blender/texture_nodes.py)
one by one in numpy float32, as Blender's shader math does.
"""
import math

import numpy as np
import pytest

import oracle

from rank1_lattice import core
from rank1_lattice.errors import ParameterError
from rank1_lattice.texture import baselines, lattice_texture
from rank1_lattice.texture.geometry import LatticeGeometry
from rank1_lattice.texture.reconstruct import reconstruct
from rank1_lattice.texture.shader_lookup import FLOAT32_EXACT, lookup_bound, lookup_constants

F = np.float32


class Float32Shader:
    """The node group's math nodes in float32, recording the largest magnitude formed."""

    def __init__(self):
        self.largest = 0.0

    def _(self, value):
        value = np.asarray(value, dtype=F)
        self.largest = max(self.largest, float(np.max(np.abs(value))))
        return value

    def mul_add(self, a, b, c):
        return self._(self._(F(a) * F(b)) + F(c))

    def floored_modulo(self, a, b):
        return self._(a - self._(np.floor(self._(a / F(b))) * F(b)))

    def modulo(self, value, divisor):
        rest = self.floored_modulo(value, divisor)
        low, high = (rest < 0).astype(F), (rest > F(divisor - 0.5)).astype(F)
        return self.mul_add(low - high, divisor, rest)

    def quotient(self, value, divisor):
        return np.floor(self._(self._(value - self.modulo(value, divisor)) / F(divisor)) + F(0.5))


def emulate(c, file_samples, u, v):
    """(colour per point, shader) for UV arrays, with the file's samples (in file order L)."""
    sh = Float32Shader()
    u = sh._(sh._(u - np.floor(u)) * F(c["uv_scale"][0]))
    v = sh._(sh._(v - np.floor(v)) * F(c["uv_scale"][1]))
    s = sh.mul_add(u, c["s"][0], sh._(v * F(c["s"][1])))
    t = sh.mul_add(u, c["t"][0], sh._(v * F(c["t"][1])))
    fs, ft = np.floor(s), np.floor(t)
    rs, rt = sh._(s - fs), sh._(t - ft)
    if c["method"] == "nearest":
        a = sh.mul_add(rs, c["g11"], sh._(rt * F(c["g12"])))
        b = sh.mul_add(rs, c["g12"], sh._(rt * F(c["g22"])))
        cost_u, cost_1 = sh.mul_add(b, -2.0, c["g22"]), sh.mul_add(a, -2.0, c["g11"])
        cost_v = sh._(cost_u + F(2.0 * c["g12"]))
        k1 = ((cost_1 + np.minimum(cost_v, 0)) < np.minimum(cost_u, 0)).astype(F)
        k2 = k1 * (cost_v < 0) + (1 - k1) * (cost_u < 0)
        taps = [(k1, k2, F(1.0))]
    elif c["rectangular"]:
        us, ut = F(1.0) - rs, F(1.0) - rt
        taps = [(F(0), F(0), sh._(us * ut)), (F(1), F(0), sh._(rs * ut)), (F(0), F(1), sh._(us * rt)),
                (F(1), F(1), sh._(rs * rt))]
    else:
        total = sh._(rs + rt)
        upper = F(1.0) - (total < 1.0).astype(F)
        other = sh._(F(1.0) - total)
        taps = [(upper, upper, np.abs(other)), (F(1), F(0), sh.mul_add(upper, other, rs)),
                (F(0), F(1), sh.mul_add(upper, other, rt))]
    colour = 0.0
    for k1, k2, weight in taps:
        a, b = sh._(fs + k1), sh._(ft + k2)
        x = sh.modulo(sh.mul_add(a, c["b1"][0], sh._(b * F(c["b2"][0]))), c["n"])
        y = sh.modulo(sh.mul_add(a, c["b1"][1], sh._(b * F(c["b2"][1]))), c["n"])
        position = sh._(x + sh.quotient(y, c["d"]))
        col, row = sh.modulo(position, c["width"]), sh.quotient(position, c["width"])
        tx = sh._(sh._(col + F(0.5)) / F(c["width"]))
        ty = sh._(F(1.0) - sh._(sh._(row + F(0.5)) / F(c["rows"])))
        texel_col = np.floor(tx * F(c["width"])).astype(np.int64)         # Closest interpolation
        texel_row = np.floor((F(1.0) - ty) * F(c["rows"])).astype(np.int64)
        colour = colour + weight[..., None] * file_samples[texel_row * c["width"] + texel_col]
    return colour, sh


def geometry_of(result):
    if isinstance(result, LatticeGeometry):
        return result
    return LatticeGeometry(result.n, tuple(result.g), tuple(map(tuple, result.basis)), tuple(result.aspect))


def file_order(geometry, samples):
    ordered = np.empty_like(samples)
    ordered[lattice_texture.file_positions(geometry)] = samples
    return ordered


GRID = baselines.grid_geometry(16384, 96, 64)           # 157 x 104, a rectangular cell: bilinear
LATTICES = [GRID, core.search(1024, "exact"), core.search(16384, "exact"), core.search(4096, "exact", aspect=(2, 1)),
            core.anisotropic_search(16384, 0.3, angle=303), core.search(360, "exact", aspect=(4, 3))]


@pytest.mark.parametrize("result", LATTICES, ids=lambda r: f"n{r.n}_g{r.g[0]}_{r.g[1]}_{r.aspect[0]}x{r.aspect[1]}")
@pytest.mark.parametrize("method", ["linear", "nearest"])
def test_float32_lookup_equals_the_reconstruction(result, method):
    geometry = geometry_of(result)
    width, height = 96 * geometry.aspect[0] // max(geometry.aspect), 96 * geometry.aspect[1] // max(geometry.aspect)
    samples = np.random.default_rng(result.n).random((geometry.n, 3)).astype(np.float32)
    c = lookup_constants(geometry, method)
    u = np.broadcast_to(((np.arange(width) + 0.5) / width)[None, :], (height, width)).astype(np.float32)
    v = np.broadcast_to(((height - np.arange(height) - 0.5) / height)[:, None], (height, width)).astype(np.float32)
    colour, shader = emulate(c, file_order(geometry, samples), u, v)
    expected = reconstruct(geometry, samples, width, height, method)
    # the weights come from float32 s, t of magnitude up to |s_u| + |s_v|: that many ulps of 1
    reach = abs(c["s"][0]) + abs(c["s"][1]) + abs(c["t"][0]) + abs(c["t"][1])
    close = np.all(np.abs(colour - expected) < 4 * reach * 2.0 ** -24 + 1e-6, axis=2)
    if method == "linear":
        assert close.all(), np.abs(colour - expected).max()
    else:
        assert close.mean() > 0.97, close.mean()        # the rest: pixel centres on a Voronoi edge
    assert shader.largest < c["bound"] + 1


def test_addressing_is_exact_up_to_the_limit():
    """A lattice with bound just below 2^24: every point's texel, from float32 corner arithmetic,
    is the int64 one."""
    n = 1 << 21
    geometry = geometry_of(core.search(n, "exact"))
    c = lookup_constants(geometry, "linear")
    assert c["bound"] < FLOAT32_EXACT < 2 * c["bound"] * 4
    rng = np.random.default_rng(5)
    (b1x, b1y), (b2x, b2y) = geometry.acute_basis
    reach_s, reach_t = abs(b2x) + abs(b2y), abs(b1x) + abs(b1y)
    a = rng.integers(-reach_s, reach_s + 2, 200000)
    b = rng.integers(-reach_t, reach_t + 2, 200000)
    sh = Float32Shader()
    x = sh.modulo(sh.mul_add(a.astype(F), b1x, sh._(b.astype(F) * F(b2x))), n)
    y = sh.modulo(sh.mul_add(a.astype(F), b1y, sh._(b.astype(F) * F(b2y))), n)
    position = sh._(x + sh.quotient(y, c["d"]))
    exact_x, exact_y = (a * b1x + b * b2x) % n, (a * b1y + b * b2y) % n
    assert np.array_equal(position.astype(np.int64), exact_x + exact_y // c["d"])
    assert sh.largest < FLOAT32_EXACT


def test_the_bound_is_what_the_shader_can_form():
    geometry = geometry_of(core.search(16384, "exact"))
    (b1x, b1y), (b2x, b2y) = geometry.acute_basis
    assert lookup_bound(geometry) == max((abs(b2x) + abs(b2y) + 1) * abs(b1x) + (abs(b1x) + abs(b1y) + 1) * abs(b2x),
                                         (abs(b2x) + abs(b2y) + 1) * abs(b1y) + (abs(b1x) + abs(b1y) + 1) * abs(b2y),
                                         16384)


@pytest.mark.parametrize("geometry", [
    LatticeGeometry(1 << 24, (1, 3), oracle.reduced_basis(1 << 24, (1, 3)), (1, 1)),       # n itself
    LatticeGeometry((1 << 24) + 7, (1, 3), oracle.reduced_basis((1 << 24) + 7, (1, 3)), (1, 1)),
    geometry_of(core.search(1 << 23, "exact")),                                          # products: 2.3 n
], ids=["n=2^24", "n=2^24+7", "mmd_n=2^23"])
def test_lattices_past_the_limit_are_refused_naming_it(geometry):
    assert lookup_bound(geometry) >= FLOAT32_EXACT
    with pytest.raises(ParameterError, match=r"below 2\^24 = 16777216.*needs \d+"):
        lookup_constants(geometry, "linear")


def test_lattices_below_the_limit_are_accepted():
    for n in (1 << 20, 1 << 22, 6 << 20):
        geometry = geometry_of(core.search(n, "exact"))
        assert lookup_bound(geometry) < FLOAT32_EXACT and lookup_constants(geometry, "nearest")["n"] == n


def test_an_unknown_method_is_refused():
    with pytest.raises(ParameterError, match="method must be one of nearest, linear"):
        lookup_constants(geometry_of(LATTICES[0]), "cubic")
