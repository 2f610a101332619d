"""Integer aspect ratios for the sidebar's aspect sources (no bpy needed)."""
import pytest

from rank1_lattice.blender import aspect
from rank1_lattice.core import MAX_ASPECT
from rank1_lattice.errors import ParameterError


def test_render_resolutions_reduce_to_lowest_terms():
    assert aspect.from_resolution(1920, 1080) == (16, 9)
    assert aspect.from_resolution(1024, 1024) == (1, 1)
    assert aspect.from_resolution(1, 7) == (1, 7)


def test_object_dimensions_round_to_a_small_ratio():
    assert aspect.from_dimensions(3.0, 2.0) == (3, 2)
    assert aspect.from_dimensions(2.0, 2.0) == (1, 1)
    # 1/3 is not a binary float; the bounded denominator recovers it.
    assert aspect.from_dimensions(1.0, 3.0) == (1, 3)
    x, y = aspect.from_dimensions(3.14159265, 1.0)
    assert y <= aspect.MAX_DENOMINATOR and abs(x / y - 3.14159265) < 1e-6


@pytest.mark.parametrize("width, depth", [(0.0, 1.0), (1.0, 0.0), (-1.0, 2.0), (float("nan"), 1.0)])
def test_flat_objects_are_refused_by_name(width, depth):
    with pytest.raises(ParameterError, match="active object"):
        aspect.from_dimensions(width, depth)


def test_aspect_components_are_bounded():
    assert aspect.reduced(4, 6) == (2, 3)
    with pytest.raises(ParameterError, match=f"aspect X must be an integer in 1..{MAX_ASPECT}"):
        aspect.reduced(MAX_ASPECT + 1, 1)
    with pytest.raises(ParameterError, match="render resolution"):
        aspect.from_resolution(0, 1080)


def test_importing_the_blender_package_does_not_need_bpy():
    import subprocess
    import sys
    code = "import sys, rank1_lattice.blender.aspect; print('bpy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
