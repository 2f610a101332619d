"""What a shader needs to look a lattice texture up from UV, checked for float32 exactness (no bpy).

Blender's shader math is float32.  The node group (blender/texture_nodes.py)
wraps UV to [0, 1), scales it onto the lattice's torus (domain.py), computes
the basis coordinates s = u s_u + v s_v, t = u t_u + v t_v of it (acute
reduced basis b1, b2), the cell corner (floor s, floor t),
and for each tap (k1, k2) of the kernel (kernels.py) the lattice point
    P = (floor s + k1) b1 + (floor t + k2) b2        (n-scaled integers)
reduced mod n to (x, y), then its place in the file, L = x + floor(y / d)
with d = n / gcd(g1, n) (lattice_texture.py), and the texel (L mod width,
L div width).  No sample index is formed: i1 * (floor s) would reach about
n^1.5.  Every integer the group forms is below
    bound = max over c in {x, y} of (|b2x| + |b2y| + 1) |b1c| + (|b1x| + |b1y| + 1) |b2c|
(|floor s + k1| <= |s_u| + |s_v| + 1 = |b2x| + |b2y| + 1, likewise for t),
or below n, and float32 holds every integer below 2^24 exactly, so the lookup
is exact while bound and n stay below 2^24; otherwise it is refused.  For a
reduced basis, bound is about 2 to 4 n, so lattices up to about 4 million
texels qualify.  A float32 quotient may floor one off; the group corrects
every modulo and division by one step (blender/texture_nodes.py, _Builder.modulo).
"""
import math

from ..errors import ParameterError
from .kernels import METHODS
from .lattice_texture import sample_layout

FLOAT32_EXACT = 1 << 24        # float32 integers are exact below this


def lookup_bound(geometry):
    """The largest integer magnitude the shader forms for this lattice (see above)."""
    (b1x, b1y), (b2x, b2y) = geometry.acute_basis
    reach_s, reach_t = abs(b2x) + abs(b2y) + 1, abs(b1x) + abs(b1y) + 1
    return max(reach_s * abs(b1x) + reach_t * abs(b2x), reach_s * abs(b1y) + reach_t * abs(b2y), geometry.n)


def lookup_constants(geometry, method, uv_scale=(1.0, 1.0)):
    """The shader's constants for a LatticeGeometry, or ParameterError past the 2^24 limit.

    uv_scale: texture coordinates -> the lattice's torus (domain.uv_scale; 1, 1 when tileable)."""
    if method not in METHODS:
        raise ParameterError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    n = geometry.n
    bound = lookup_bound(geometry)
    if bound >= FLOAT32_EXACT:
        raise ParameterError(
            f"Lattice Material: the shader's float32 lookup is exact only for integers below 2^24 = "
            f"{FLOAT32_EXACT}; this lattice (n={n}, g={tuple(geometry.g)}) needs {bound}. "
            f"Use fewer points (about 4 million at most) or the reconstructed image")
    (b1x, b1y), (b2x, b2y) = geometry.acute_basis
    sign = 1 if b1x * b2y - b1y * b2x > 0 else -1
    g11, g12, g22 = (float(geometry.dot(a, b)) for a, b in (((b1x, b1y), (b1x, b1y)), ((b1x, b1y), (b2x, b2y)),
                                                            ((b2x, b2y), (b2x, b2y))))
    rows, width = sample_layout(n)
    return {"method": method, "n": n, "uv_scale": tuple(float(v) for v in uv_scale), "bound": bound, "b1": (b1x, b1y), "b2": (b2x, b2y),
            "s": (sign * b2y, -sign * b2x), "t": (-sign * b1y, sign * b1x),
            "d": n // math.gcd(geometry.g[0], n), "width": width, "rows": rows, "rectangular": g12 == 0.0,
            "g11": 1.0, "g12": g12 / g11, "g22": g22 / g11}      # costs are only compared: any scale
