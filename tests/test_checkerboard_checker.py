"""Blender's Checker Texture as Cycles evaluates it (kernel/svm/checker.h)."""
import numpy as np

from rank1_lattice.checkerboard.checker import checker_factor
from rank1_lattice.checkerboard.projection import PlaneMap, View
from rank1_lattice.checkerboard.render import Prepared, _counts
from checkerboard_helpers import ground_scene


def cycles_reference(x, y, z, scale):
    """Scalar transcription of svm_checker in float32, one value at a time."""
    f32 = np.float32
    parities = []
    for v in (x, y, z):
        p = (f32(v) * f32(scale) + f32(0.000001)) * f32(0.999999)
        parities.append(abs(int(np.floor(p))) % 2)
    xi, yi, zi = parities
    return (xi == yi) == (zi == 1)


def test_cells_alternate_and_z_flips_the_pattern():
    # Cell (0, 0, 0): parities equal, z parity 0 -> factor 0 (Color2).
    assert not checker_factor(0.5, 0.5, 0.5)
    assert checker_factor(1.5, 0.5, 0.5) and checker_factor(0.5, 1.5, 0.5)
    assert not checker_factor(1.5, 1.5, 0.5)
    assert checker_factor(0.5, 0.5, 1.5)                     # odd z cell inverts the board
    assert checker_factor(-0.5, 0.5, 0.5)                    # floor(-0.5) = -1, odd


def test_nudge_moves_integer_coordinates_into_the_cell_below():
    # float32(1 + 1e-6) * float32(0.999999) = 0.99999994 < 1: x = 1 stays in cell 0,
    # so (1, 0.5, 0) has equal parities (factor 0), unlike x = 1.001.
    assert float((np.float32(1) + np.float32(1e-6)) * np.float32(0.999999)) < 1.0
    assert not checker_factor(1.0, 0.5, 0.0)
    assert checker_factor(1.001, 0.5, 0.0)
    # At 0 the nudge keeps the point in cell 0 rather than -1.
    assert not checker_factor(0.0, 0.5, 0.0)


def test_scale_multiplies_before_the_nudge():
    assert checker_factor(0.3, 0.1, 0.0, scale=5.0) == cycles_reference(0.3, 0.1, 0.0, 5.0)
    assert checker_factor(0.3, 0.1, 0.0, scale=5.0)          # 1.5 -> cell 1 in x


def test_matches_the_scalar_transcription_on_random_points():
    rng = np.random.default_rng(3)
    points = rng.uniform(-50, 50, (2000, 3))
    points[:200] = np.round(points[:200])                     # exactly on cell edges too
    scales = rng.uniform(0.1, 20, 2000)
    fast = checker_factor(points[:, 0], points[:, 1], points[:, 2], scales)
    slow = [cycles_reference(*p, s) for p, s in zip(points, scales)]
    assert list(fast) == slow


def test_renderer_folds_the_same_checker_into_its_homography():
    """The renderer's per-sample classes agree with checker_factor at the hit points,
    except within a float32 rounding of a cell edge."""
    scene = ground_scene((32, 16), pitch=20.0, yaw=25.0)
    prepared = Prepared(scene)
    rng = np.random.default_rng(5)
    n = 64
    offsets = rng.random((2, 32 * 16, n), dtype=np.float32)
    pixels = np.arange(32 * 16)
    py, px = np.divmod(pixels, 32)
    counts = _counts(prepared, px.astype(float), py.astype(float), offsets)
    plane_map = PlaneMap.of(View.of(scene), scene.planes[0])
    tex, depth = plane_map.evaluate(px[:, None] + offsets[0], py[:, None] + offsets[1])
    visible = (depth > 0.1) & (depth < 1e7)
    colour1 = checker_factor(tex[0], tex[1], tex[2], scene.planes[0].scale) & visible
    near_edge = (np.abs(tex[:2] - np.round(tex[:2])) < 1e-3 * np.maximum(1, np.abs(tex[:2]))).any(axis=0)
    expected1 = colour1.sum(axis=1)
    slack = near_edge.sum(axis=1)
    assert np.all(np.abs(counts[:, 1] - expected1) <= slack)
    assert np.all(counts[:, 0] == (~visible).sum(axis=1))
    assert np.all(counts.sum(axis=1) == n)
