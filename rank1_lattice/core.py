"""The Python API over the exact C core (rank1_lattice_core).

Every lattice quantity is an exact integer computed in C; Python only
validates parameters (naming each one and its range), times the call and
wraps the answer in a small frozen record (record.py).  Floats appear only in derived
outputs: min_dist, bound_ratio, w_L, similarity and point coordinates.

Conventions (see docs/exact-search.md#tie-breaking):
- Everything is in the n-scaled integer lattice Λ = Z·g + n·Z².  With an
  aspect X:Y the norm is the weighted one, ‖(p, q)‖² = X²p² + Y²q².
- exact / exhaustive report, among all optimal lattices, the generator that
  is shortest in the search's norm, folded into the paper's octant
  0 <= g2 <= g1 (Euclidean) or the quadrant g1, g2 >= 0 (X != Y), then the
  lexicographically smallest (g1, g2).
- ring reports the best scanned ring point, ties by the same key.
- korobov reports g = (1, a) with the smallest a.
"""
import math
import os
import time

import rank1_lattice_core as _core

from .control import blocks
from .errors import Cancelled, ParameterError
from .limits import (FLOAT32_MAX_POINTS, INT64_MAX, MAX_ASPECT, MAX_BASE, MAX_K, MAX_M,
                     MAX_N, MAX_THREADS, check_allocation)
from .record import REQUIRED, Record

# numpy is imported only by the functions that return arrays (points), so a
# search from the command line starts without it.
METHODS = ("exact", "ring", "korobov", "exhaustive")
SEQUENCE_METHODS = ("initial", "restricted", "exhaustive")
ANISOTROPIC_METHODS = ("fast", "exhaustive")


class Rank1Lattice(Record):
    FIELDS = (
        ("n", REQUIRED),
        ("g", REQUIRED),
        ("min_dist_sq", REQUIRED),   # exact λ1² of the n-scaled lattice (weighted by aspect)
        ("basis", REQUIRED),         # reduced basis ((p1, q1), (p2, q2)) of the n-scaled lattice
        ("aspect", (1, 1)),
    )

    @property
    def min_dist(self):
        """Minimum distance on the torus of the X × Y domain (1 × 1 by default)."""
        return math.sqrt(self.min_dist_sq) / self.n

    @property
    def bound_ratio(self):
        """d_min over the hexagonal bound sqrt(2·n·X·Y/√3) (both n-scaled)."""
        x, y = self.aspect
        return math.sqrt(self.min_dist_sq * math.sqrt(3.0) / (2.0 * self.n * x * y))


class SearchResult(Rank1Lattice):
    FIELDS = (("method", "exact"), ("k", None), ("seconds", 0.0))


class SearchColumns:
    """search_many(..., columns=True): row i of the arrays is search(n[i]).
    n: int64 (count,); g: int64 (count, 2); min_dist_sq: int64, or an object
    array of exact ints where some value exceeds 2^63 - 1; basis: int64
    (count, 2, 2); seconds: float64, each item's own time in C.  Indexing
    gives row i as the SearchResult that search_many returns."""
    __slots__ = tuple(name for name, _ in SearchResult._fields)    # a column per field

    def __init__(self, n, g, min_dist_sq, basis, aspect, method, k, seconds):
        self.n, self.g, self.min_dist_sq, self.basis = n, g, min_dist_sq, basis
        self.aspect, self.method, self.k, self.seconds = aspect, method, k, seconds

    def __len__(self):
        return len(self.n)

    def __getitem__(self, i):
        (p1, q1), (p2, q2) = self.basis[i].tolist()
        return SearchResult(int(self.n[i]), tuple(self.g[i].tolist()), int(self.min_dist_sq[i]),
                            ((p1, q1), (p2, q2)), self.aspect, self.method, self.k, float(self.seconds[i]))

    def __repr__(self):
        return f"SearchColumns({len(self)} results, aspect={self.aspect}, method={self.method!r})"


class AnisotropicResult(Rank1Lattice):
    FIELDS = (
        ("w_L", 0.0),               # λ1 / sqrt(2nXY/√3), the spectrum width (Eq. 8)
        ("omega", (0, 0)),          # integer orientation of the dual Voronoi cell (Eq. 7), domain coordinates
        ("similarity", 0.0),        # |cos| between omega and the requested direction
        ("direction", (1.0, 0.0)),
        ("width", 1.0),
        ("method", "fast"),
        ("seconds", 0.0),
    )


class SequenceResult(Record):
    FIELDS = (
        ("g", REQUIRED),
        ("d", REQUIRED),            # exact λ1²(L(b^m, g)) for m = m_min..m_max (Table 1's integers)
        ("base", REQUIRED),
        ("m_min", REQUIRED),
        ("m_max", REQUIRED),
        ("method", REQUIRED),
        ("seconds", REQUIRED),
    )

    @property
    def objective_ratio(self):
        """Σ λ1²_m / b^m, exact, as (numerator, denominator) in lowest terms."""
        scale = self.base ** self.m_max
        numerator = sum(dm * self.base ** (self.m_max - m) for m, dm in zip(range(self.m_min, self.m_max + 1), self.d))
        common = math.gcd(numerator, scale)
        return numerator // common, scale // common

    @property
    def objective_fraction(self):
        """The objective as a fractions.Fraction (imported here: with decimal and re it
        would cost a command-line sequence search most of its start-up)."""
        from fractions import Fraction
        return Fraction(*self.objective_ratio)

    @property
    def objective(self):
        numerator, denominator = self.objective_ratio
        return numerator / denominator      # exact integers: a correctly rounded float


# ----------------------------------------------------------------- checks
def _integer(value, name, low, high):
    # __index__ (what operator.index calls, without importing operator) takes
    # int and numpy integers, and refuses floats
    try:
        if isinstance(value, bool):
            raise TypeError
        value = type(value).__index__(value)
        if not isinstance(value, int):
            raise TypeError
    except (TypeError, AttributeError):
        raise ParameterError(f"{name} must be an integer in {low}..{high}, got {value!r}") from None
    if not low <= value <= high:
        raise ParameterError(f"{name} must be an integer in {low}..{high}, got {value}")
    return value


def _real(value, name, low=-math.inf, high=math.inf):
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number in [{low}, {high}], got {value!r}") from None
    if not (math.isfinite(value) and low <= value <= high):
        raise ParameterError(f"{name} must be a finite number in [{low}, {high}], got {value!r}")
    return value


def _pair(value, name, low=-INT64_MAX, high=INT64_MAX):
    try:
        a, b = value
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a pair of integers, got {value!r}") from None
    return (_integer(a, f"{name}[0]", low, high), _integer(b, f"{name}[1]", low, high))


def check_n(n, name="n"):
    return _integer(n, name, 1, MAX_N)


def check_aspect(aspect):
    return _pair(aspect, "aspect", 1, MAX_ASPECT)


def check_generator(n, g, name="g"):
    g1, g2 = _pair(g, name)
    if math.gcd(math.gcd(g1, g2), n) != 1:
        raise ParameterError(
            f"{name}=({g1}, {g2}) does not define a rank-1 lattice with n={n} points: "
            f"gcd(g1, g2, n) must be 1, got {math.gcd(math.gcd(g1, g2), n)}")
    return g1, g2


def _method(method, allowed, name="method"):
    if method not in allowed:
        raise ParameterError(f"{name} must be one of {', '.join(allowed)}, got {method!r}")
    return method


def _call(function, *args, **kwargs):
    """Call the C core, turning its cancel signal into Cancelled."""
    try:
        return function(*args, **kwargs)
    except _core.Cancelled:
        raise Cancelled("cancelled") from None


def _basis(flat):
    return ((flat[0], flat[1]), (flat[2], flat[3]))


# ----------------------------------------------------------------- API
def hexagonal_bound_sq(n, aspect=(1, 1)):
    """Exact floor of 2·n·X·Y/√3: the largest N with 3·N² <= 4·n²X²Y²."""
    n = check_n(n)
    x, y = check_aspect(aspect)
    return _core.hexagonal_bound_sq(n, x, y)


def reduce_basis(basis, aspect=(1, 1)):
    """Lagrange–Gauss reduction of any integer basis ((p1, q1), (p2, q2)) in the aspect norm."""
    try:
        b1, b2 = basis
    except (TypeError, ValueError):
        raise ParameterError(f"basis must be two integer vectors, got {basis!r}") from None
    (p1, q1), (p2, q2) = _pair(b1, "basis[0]"), _pair(b2, "basis[1]")
    if p1 * q2 - q1 * p2 == 0:
        raise ParameterError(f"basis must hold two independent vectors, got {basis!r}")
    x, y = check_aspect(aspect)
    return _basis(_core.reduce(p1, q1, p2, q2, x, y)[1])


def min_dist(n, g, aspect=(1, 1)):
    """Exact reduced basis and λ1² of L(n, g) (weighted by aspect)."""
    n = check_n(n)
    g = check_generator(n, g)
    x, y = check_aspect(aspect)
    sq, basis = _core.min_dist(n, g[0], g[1], x, y)
    return Rank1Lattice(n, g, sq, _basis(basis), (x, y))


_cpus = []   # os.cpu_count(), read once: it reads /sys and costs more than a small search


def check_threads(threads):
    """None: every CPU (at most MAX_THREADS); results never depend on it."""
    if threads is None:
        if not _cpus:
            _cpus.append(max(1, min(os.cpu_count() or 1, MAX_THREADS)))
        return _cpus[0]
    return _integer(threads, "threads", 1, MAX_THREADS)


def search(n, method="exact", k=6, aspect=(1, 1), control=None, threads=None, reference=False):
    """Search the MMD rank-1 lattice with n points.

    threads: the exact search splits its large shells over this many
    threads (default: every CPU); the answer is the same for any number.
    reference=True runs the exact search on its plain single-threaded scan,
    the independent path the tests compare the fast one with.
    """
    n = check_n(n)
    method = _method(method, METHODS)
    k = _integer(k, "k", 1, MAX_K) if method == "ring" else None
    x, y = check_aspect(aspect)
    threads = check_threads(threads)
    start = time.perf_counter()
    g1, g2, sq, basis = _call(_core.search, n, method, k or 0, x, y, _control(control), threads,
                              bool(reference))
    seconds = time.perf_counter() - start
    return SearchResult(n, (g1, g2), sq, _basis(basis), (x, y), method, k, seconds)


def _squares(hi, lo):
    """λ1² from its two 64-bit halves, exact Python ints."""
    return [(h << 64) | l for h, l in zip(hi, lo)]


# The order in which the C core fills a batch's SearchResult fields.
_SEARCH_FIELDS = ("n", "g", "min_dist_sq", "basis", "aspect", "method", "k", "seconds")
assert sorted(_SEARCH_FIELDS) == sorted(name for name, _ in SearchResult._fields)


def _batch_ns(ns):
    """The n of a batch as int64 (a range as it is), each one checked (a bad one is named by its index)."""
    if isinstance(ns, range):   # the C core writes its items (an array of it costs a twentieth of a batch)
        if not ns or all(1 <= end <= INT64_MAX for end in (ns[0], ns[-1])):
            return ns
    import array    # only here: it imports collections, a tenth of a small command's start-up
    values = ns if isinstance(ns, (list, tuple, range)) else list(ns)
    if set(map(type, values)) <= {int}:   # the fast path; bools and others are checked one by one
        try:
            items = array.array("q", values)
        except OverflowError:
            items = None
        if items is not None and (not items or min(items) >= 1):
            return items
    return array.array("q", [check_n(n, f"ns[{i}]") for i, n in enumerate(values)])


def search_many(ns, method="exact", k=6, aspect=(1, 1), threads=None, control=None, columns=False):
    """search(n) for every n in ns, in one C call (the GIL released while
    the items are searched, spread over threads).  A list of SearchResult equal to the
    per-call results (seconds: each item's own time in C; the exact
    search's shared table is built before, docs/speed.md#the-batch-search).
    columns=True: the same results as one SearchColumns of numpy arrays,
    without a Python object per item."""
    method = _method(method, METHODS)
    k = _integer(k, "k", 1, MAX_K) if method == "ring" else None
    x, y = check_aspect(aspect)
    threads = check_threads(threads)
    items = _batch_ns(ns)
    count = len(items)
    if not columns:
        return _call(_core.search_many, n=items, count=count, method=method, k=k or 0, x=x, y=y, threads=threads,
                     control=_control(control), out=(SearchResult, _SEARCH_FIELDS, (x, y), method, k))
    import numpy as np
    check_allocation(80 * count, f"search_many of {count} n")
    out = np.zeros(9 * count, dtype=np.int64)
    _call(_core.search_many, n=items, count=count, method=method, k=k or 0, x=x, y=y, threads=threads,
          control=_control(control), out=out)
    n_column = (np.arange(items.start, items.stop, items.step, dtype=np.int64) if isinstance(items, range)
                else np.frombuffer(items, dtype=np.int64).copy())
    return SearchColumns(n_column, out[:2 * count].reshape(count, 2),
                         _squares_array(out[2 * count:3 * count], out[3 * count:4 * count].view(np.uint64)),
                         out[4 * count:8 * count].reshape(count, 2, 2), (x, y), method, k,
                         out[8 * count:].view(np.float64))


def _int64_array(value, name):
    import numpy as np
    array_ = np.asarray(value)
    if array_.dtype.kind not in "iu" and not (array_.dtype == object and all(
            isinstance(v, int) and not isinstance(v, bool) for v in array_.ravel())):
        raise ParameterError(f"{name} must hold integers, got dtype {array_.dtype}")
    if array_.size and (array_.min() < -INT64_MAX or array_.max() > INT64_MAX):
        raise ParameterError(f"{name} entries must be in {-INT64_MAX}..{INT64_MAX}")
    return np.ascontiguousarray(array_, dtype=np.int64)


def min_dist_many(n, g, aspect=(1, 1), threads=None, control=None):
    """min_dist for many generators in one C call.

    n: one n for all, or one per generator; g: shape (k, 2).  Returns
    (min_dist_sq, basis): min_dist_sq is an int64 array of the exact λ1²,
    or, where some λ1² exceeds 2^63 - 1 (weighted norms near the top of the
    range), an object array of the same exact values as Python ints; basis
    is int64 of shape (k, 2, 2), the reduced bases.  Equal to min_dist
    item by item; an invalid item raises naming its index.
    """
    import numpy as np
    g = _int64_array(g, "g")
    if g.ndim != 2 or g.shape[1] != 2:
        raise ParameterError(f"g must have shape (k, 2), got {g.shape}")
    count = g.shape[0]
    ns = _int64_array(n, "n").ravel()
    if ns.size not in (1, count):
        raise ParameterError(f"n must be one value or {count} values (one per generator), got {ns.size}")
    if ns.size and ns.min() < 1:
        raise ParameterError(f"n must be in 1..{MAX_N}, got {int(ns.min())}")
    x, y = check_aspect(aspect)
    threads = check_threads(threads)
    check_allocation(56 * count, f"min_dist_many of {count} generators")
    hi = np.zeros(count, dtype=np.int64)
    lo = np.zeros(count, dtype=np.uint64)
    basis = np.zeros((count, 2, 2), dtype=np.int64)
    if count:
        try:
            _call(_core.min_dist_many, n=ns, n_count=ns.size, g=g, count=count, x=x, y=y, threads=threads,
                  sq_hi=hi, sq_lo=lo, basis=basis, control=_control(control))
        except ValueError as error:     # the core names the failing item
            raise ParameterError(str(error)) from None
    return _squares_array(hi, lo), basis


def _squares_array(hi, lo):
    """λ1² from its int64 high and uint64 low halves: int64, or an object
    array of exact Python ints where some value exceeds 2^63 - 1."""
    import numpy as np
    if not hi.any() and not (lo >> np.uint64(63)).any():
        return lo.astype(np.int64)
    squares = np.empty(hi.size, dtype=object)
    squares[:] = _squares(hi.tolist(), lo.tolist())
    return squares


def direction_from_angle(angle_degrees):
    angle = math.radians(_real(angle_degrees, "angle"))
    return (math.cos(angle), math.sin(angle))


def anisotropic_search(n, width, direction=None, angle=None, aspect=(1, 1),
                       method="fast", control=None):
    """The lattice whose spectrum best matches direction d and width w (Section 3).

    Give the direction either as a vector (dx, dy) in domain coordinates or
    as an angle in degrees from the x axis.
    """
    n = check_n(n)
    width = _real(width, "width", 0.0, 1.0)
    if (direction is None) == (angle is None):
        raise ParameterError("give exactly one of direction=(dx, dy) or angle (degrees)")
    if angle is not None:
        direction = direction_from_angle(angle)
    try:
        dx, dy = direction
    except (TypeError, ValueError):
        raise ParameterError(f"direction must be a pair of numbers, got {direction!r}") from None
    dx, dy = _real(dx, "direction[0]"), _real(dy, "direction[1]")
    if dx == 0.0 and dy == 0.0:
        raise ParameterError("direction must be a nonzero vector, got (0, 0)")
    method = _method(method, ANISOTROPIC_METHODS)
    x, y = check_aspect(aspect)
    start = time.perf_counter()
    g1, g2, sq, basis, omega, w_l, sim = _call(
        _core.anisotropic_search, n, dx, dy, width, x, y, method, _control(control))
    seconds = time.perf_counter() - start
    return AnisotropicResult(n, (g1, g2), sq, _basis(basis), (x, y), w_l, tuple(omega), sim,
                             (dx, dy), width, method, seconds)


def sequence_search(base, m_max, m_min=1, method="restricted", initial=None, k=6, control=None):
    """MMD rank-1 lattice sequence in base b (Section 2.2)."""
    base = _integer(base, "base", 2, MAX_BASE)
    m_max = _integer(m_max, "m_max", 1, MAX_M)
    m_min = _integer(m_min, "m_min", 0, m_max)
    if base ** m_max > INT64_MAX:
        raise ParameterError(
            f"base**m_max must be at most 2^63-1, got {base}**{m_max} = {base ** m_max}")
    method = _method(method, SEQUENCE_METHODS)
    k = _integer(k, "k", 1, MAX_K)
    if initial is not None:
        if method != "initial":
            raise ParameterError("initial is only used with method='initial'")
        initial = check_generator(base, initial, "initial")
    g1, g2 = initial if initial is not None else (0, 0)
    start = time.perf_counter()
    r1, r2, d = _call(_core.sequence_search, base, m_min, m_max, method, k,
                      initial is not None, g1, g2, _control(control))
    seconds = time.perf_counter() - start
    return SequenceResult((r1, r2), list(d), base, m_min, m_max, method, seconds)


def _dtype(dtype, count, name="count"):
    import numpy as np
    dtype = np.dtype(dtype)
    if dtype not in (np.dtype(np.float64), np.dtype(np.float32)):
        raise ParameterError(f"dtype must be float64 or float32, got {dtype}")
    if dtype == np.float32 and count > FLOAT32_MAX_POINTS:
        raise ParameterError(
            f"float32 cannot keep {count} lattice coordinates distinct ({name} > 2^24); use float64")
    return dtype


POINT_BLOCK = 1 << 20    # rows per C fill: progress and cancel between blocks


def _fill_blocks(fill, out, control):
    """fill(block, first) over out in blocks of POINT_BLOCK rows, reporting to
    `control` and stopping on its cancel (Ctrl-C, too, lands between blocks)."""
    for first in blocks(len(out), POINT_BLOCK, control, "points cancelled"):
        fill(out[first:first + POINT_BLOCK], first)
    return out


def points(n, g, dtype="float64", control=None):
    """The n points x_i = ((i·g1 mod n)/n, (i·g2 mod n)/n) as an (n, 2) array."""
    import numpy as np
    n = check_n(n)
    g = check_generator(n, g)
    dtype = _dtype(dtype, n, "n")
    check_allocation(2 * n * dtype.itemsize, f"{n} points")
    out = np.empty((n, 2), dtype=dtype)
    return _fill_blocks(lambda block, first: _core.fill_points(n, g[0], g[1], block, first), out, control)


def sequence_points(count, base, g, dtype="float64", control=None):
    """The first `count` points x_i = Φ_b(i)·g mod 1 of a rank-1 lattice sequence."""
    import numpy as np
    count = _integer(count, "count", 0, INT64_MAX)
    base = _integer(base, "base", 2, MAX_BASE)
    g = check_generator(base, g)
    scale = base
    while scale < count:
        scale *= base
    if scale > INT64_MAX:
        raise ParameterError(f"count must keep base^M <= 2^63-1, got count={count} for base {base}")
    dtype = _dtype(dtype, scale, "base^M")
    check_allocation(2 * count * dtype.itemsize, f"{count} sequence points")
    out = np.empty((count, 2), dtype=dtype)
    return _fill_blocks(lambda block, first: _core.fill_sequence_points(base, g[0], g[1], block, first),
                        out, control)


def dart_throw(positions, radius, visit, first=None, control=None):
    """The taken mask of a dart throw over 3D darts: every `first` dart (a mask), then
    the darts visit[0], visit[1], ... in that order, each taken unless a taken dart lies
    closer than `radius`.  Darts not in `visit` are not taken.  (Floats: the darts are
    output coordinates.)"""
    import numpy as np
    positions = np.ascontiguousarray(positions, dtype=np.float64)
    if positions.ndim != 2 or positions.shape[1] != 3:
        raise ParameterError(f"positions must be an array of shape (count, 3), got {positions.shape}")
    radius = _real(radius, "radius", 0.0)
    if radius == 0:
        raise ParameterError(f"radius must be a finite number > 0, got {radius}")
    visit = np.ascontiguousarray(visit, dtype=np.int64)
    if len(visit) and not (0 <= int(visit.min()) and int(visit.max()) < len(positions)):
        raise ParameterError(f"visit must hold dart indices in 0..{len(positions) - 1}")
    if first is not None:
        first = np.ascontiguousarray(first, dtype=bool)
        if first.shape != (len(positions),):
            raise ParameterError(f"first must be a mask of {len(positions)} items, got shape {first.shape}")
    taken = np.empty(len(positions), bool)
    try:
        _call(_core.dart_throw, positions.reshape(-1), visit, radius, taken, first, _control(control))
    except ValueError as error:        # coordinates not finite, or too many radii across
        raise ParameterError(f"positions: {error}") from None
    return taken


def uv_locate(params, cells, side, frame, queries, tolerance):
    """(found, bary): found[i] is the first triangle listed in UV point i's grid cell that
    holds it, its barycentrics within `tolerance`, or -1 (see scatter/uv_grid.py and
    r1_uv_locate in r1.h); bary[i] (N, 3) are then its barycentrics, clipped to the triangle.
    params: (T, 6) each triangle's origin and inverse edge matrix; cells: (T, 4) its first and
    last cell on each axis; side: cells per axis; frame: the grid's lo and cells per unit.
    (Floats: UV coordinates are output coordinates.)"""
    import numpy as np
    params = np.ascontiguousarray(params, dtype=np.float64)
    cells = np.ascontiguousarray(cells, dtype=np.int64)
    queries = np.ascontiguousarray(queries, dtype=np.float64)
    if params.ndim != 2 or params.shape[1] != 6 or cells.shape != (len(params), 4):
        raise ParameterError(f"params and cells must have shapes (T, 6) and (T, 4), got {params.shape}, {cells.shape}")
    if queries.ndim != 2 or queries.shape[1] != 2:
        raise ParameterError(f"queries must be an array of shape (count, 2), got {queries.shape}")
    found, bary = np.empty(len(queries), np.int64), np.empty((len(queries), 3))
    try:
        _call(_core.uv_locate, params.reshape(-1), cells.reshape(-1), int(side[0]), int(side[1]),
              np.ascontiguousarray(frame, dtype=np.float64), queries.reshape(-1), float(tolerance), found,
              bary.reshape(-1))
    except ValueError as error:
        raise ParameterError(str(error)) from None
    return found, bary


def spatial_order(points, bits):
    """Indices of `points` (N, 3) along a Z-order (Morton) curve over their bounding box,
    ties by index: each axis cut into 2^bits - 1 cells, the cells' bits interleaved (see
    r1_spatial_order in r1.h; bits in 1..21).  Points near each other stay near in the
    order (the Area table's triangles, the even spread's darts).  tests/spatial_reference.py
    keeps the numpy version it equals.  (Floats: the points are output coordinates.)"""
    import numpy as np
    points = np.ascontiguousarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 3:
        raise ParameterError(f"points must be an array of shape (count, 3), got {points.shape}")
    bits = _integer(bits, "bits", 1, 21)
    order = np.empty(len(points), np.int64)
    try:
        _core.spatial_order(points.reshape(-1), bits, order)
    except ValueError:
        raise ParameterError("points: every coordinate must be finite, and so must their extent on each "
                             "axis") from None
    return order


def area_place(cumulative, area, order, last, corners, points, positions=True, out=None):
    """(triangle, bary, xyz or None) of unit-square `points` (N, 2) placed by area: see
    r1_area_place in r1.h and scatter/placement.py.  cumulative, area: (T,) the triangles'
    running and own areas in the curve's `order` (T,); last: the last with area in that
    order; corners (T, 3, 3) in that order too.  out: the three arrays to fill
    ((N,) int64, (N, 3) and (N, 3) or None float64, contiguous), else new ones.  (Floats:
    output coordinates.)"""
    import numpy as np
    cumulative, area = (np.ascontiguousarray(a, dtype=np.float64) for a in (cumulative, area))
    order = np.ascontiguousarray(order, dtype=np.int64)
    corners = np.ascontiguousarray(corners, dtype=np.float64)
    points = np.ascontiguousarray(points, dtype=np.float64)
    if corners.shape != (len(cumulative), 3, 3) or points.ndim != 2 or points.shape[1] != 2:
        raise ParameterError(f"corners and points must have shapes (T, 3, 3) and (count, 2), got {corners.shape}, "
                             f"{points.shape}")
    if out is None:
        out = (np.empty(len(points), np.int64), np.empty((len(points), 3)),
               np.empty((len(points), 3)) if positions else None)
    triangle, bary, xyz = out
    try:
        _core.area_place(cumulative, area, order, int(last), corners.reshape(-1), points.reshape(-1), triangle,
                         bary.reshape(-1), None if xyz is None else xyz.reshape(-1))
    except ValueError as error:
        raise ParameterError(str(error)) from None
    return triangle, bary, xyz


def _tile_arrays(corners, chart, frames, inverse):
    import numpy as np
    corners = np.ascontiguousarray(corners, dtype=np.float64)
    chart = np.ascontiguousarray(chart, dtype=np.int64)
    frames = np.ascontiguousarray(frames, dtype=np.float64)
    inverse = np.ascontiguousarray(inverse, dtype=np.float64)
    if (corners.shape != (len(chart), 3, 3) or frames.ndim != 3 or frames.shape[1:] != (2, 3)
            or inverse.shape != (2, 2)):
        raise ParameterError(f"corners, chart, frames and inverse must have shapes (T, 3, 3), (T,), (C, 2, 3) and "
                             f"(2, 2), got {corners.shape}, {chart.shape}, {frames.shape}, {inverse.shape}")
    return corners.reshape(-1), chart, frames.reshape(-1), inverse.reshape(-1)


def tile_count(corners, chart, frames, inverse, tolerance):
    """(T,) int64: how many points of the plane lattice lie inside each triangle, projected
    onto its chart's plane: see r1_tile_place in r1.h and scatter/tiled.py.  corners
    (T, 3, 3); chart (T,) the chart of each, 0..C-1; frames (C, 2, 3) each chart's plane
    axes; inverse (2, 2) from plane coordinates to lattice coefficients.  (Floats: output
    coordinates.)"""
    import numpy as np
    corners, chart, frames, inverse = _tile_arrays(corners, chart, frames, inverse)
    counts = np.empty(len(chart), np.int64)
    try:
        _core.tile_place(corners, chart, frames, inverse, float(tolerance), 0, counts, None, None, None)
    except ValueError as error:
        raise ParameterError(str(error)) from None
    return counts


def tile_place(corners, chart, frames, inverse, tolerance, total, first=0, out=None):
    """(triangle, bary, xyz) of the `total` points that tile_count counted for the same
    arguments, triangle by triangle; triangle holds first + the triangle's index.  out:
    the three arrays to fill ((total,) int64, (total, 3), (total, 3) float64, contiguous),
    else new ones."""
    import numpy as np
    corners, chart, frames, inverse = _tile_arrays(corners, chart, frames, inverse)
    if out is None:
        out = (np.empty(total, np.int64), np.empty((total, 3)), np.empty((total, 3)))
    triangle, bary, xyz = out
    try:
        _core.tile_place(corners, chart, frames, inverse, float(tolerance), int(first), None, triangle,
                         bary.reshape(-1), xyz.reshape(-1))
    except ValueError as error:
        raise ParameterError(str(error)) from None
    return triangle, bary, xyz


def _control(control):
    return None if control is None else control.array
