"""Integer aspect ratios X:Y from what Blender offers (no bpy here).

The search needs integers (the weighted norm X²p² + Y²q² stays exact);
render resolutions are integers already, object dimensions are floats and
get the nearest ratio with a bounded denominator.
"""
import math
from fractions import Fraction

from ..limits import MAX_ASPECT
from ..errors import ParameterError

MAX_DENOMINATOR = 1000


def reduced(x, y):
    """X:Y in lowest terms, each within 1..MAX_ASPECT."""
    d = math.gcd(x, y)
    x, y = x // d, y // d
    for name, value in (("aspect X", x), ("aspect Y", y)):
        if not 1 <= value <= MAX_ASPECT:
            raise ParameterError(f"{name} must be an integer in 1..{MAX_ASPECT}, got {value}")
    return x, y


def from_resolution(resolution_x, resolution_y):
    if resolution_x < 1 or resolution_y < 1:
        raise ParameterError(f"render resolution must be at least 1 × 1, got {resolution_x} × {resolution_y}")
    return reduced(int(resolution_x), int(resolution_y))


def from_dimensions(width, depth):
    """The ratio width : depth of an object, rounded to a denominator <= 1000."""
    if not (math.isfinite(width) and math.isfinite(depth) and width > 0 and depth > 0):
        raise ParameterError(
            f"aspect from the active object needs a positive width and depth (X, Y dimensions), "
            f"got {width:g} × {depth:g}")
    ratio = Fraction(width / depth).limit_denominator(MAX_DENOMINATOR)
    if ratio == 0:
        raise ParameterError(f"aspect from the active object: width / depth = {width / depth:g} is below 1/{MAX_DENOMINATOR}")
    return reduced(ratio.numerator, ratio.denominator)


def from_settings(settings, context):
    """The aspect chosen by scene.rank1.aspect_source."""
    source = settings.aspect_source
    if source == 'SQUARE':
        return 1, 1
    if source == 'RENDER':
        render = context.scene.render
        return from_resolution(render.resolution_x, render.resolution_y)
    if source == 'OBJECT':
        obj = context.active_object
        if obj is None:
            raise ParameterError("aspect: Active Object needs an active object; select one or pick another source")
        return from_dimensions(obj.dimensions.x, obj.dimensions.y)
    return reduced(*settings.aspect)
