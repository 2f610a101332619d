"""An independent pure-Python exact oracle for 2D rank-1 lattices.

It never imports rank1_lattice_core: every quantity is recomputed here from
the definitions (the paper and the design notes in docs/), with
Python's unbounded integers, so it is exact for any n.  It favours being
obviously correct over being fast; results that the tests reuse are cached.

Conventions (the same as the core's contract):
- Λ(n, g) = Z·g + n·Z², the n-scaled lattice; norm ‖(p, q)‖² = X²p² + Y²q².
- A lattice is named by its Hermite normal form (a, b): basis (a, b), (0, n/a).
"""
import decimal
import functools
import math
from fractions import Fraction

SQRT3 = math.sqrt(3.0)


# ----------------------------------------------------------------- basics
def norm2(v, aspect=(1, 1)):
    x, y = aspect
    return x * x * v[0] * v[0] + y * y * v[1] * v[1]


def dot(u, v, aspect=(1, 1)):
    x, y = aspect
    return x * x * u[0] * v[0] + y * y * u[1] * v[1]


def det(u, v):
    return u[0] * v[1] - u[1] * v[0]


def is_generator(n, v):
    """v generates an n-point rank-1 lattice iff gcd(v1, v2, n) = 1."""
    return math.gcd(v[0], v[1], n) == 1


def hexagonal_bound_sq(n, aspect=(1, 1)):
    """Largest integer N with 3·N² <= 4·n²X²Y² (floor of 2nXY/√3)."""
    x, y = aspect
    return math.isqrt(4 * n * n * x * x * y * y // 3)


def fold(v, aspect=(1, 1)):
    """Map v to the search region: the octant 0 <= v2 <= v1 (X == Y), else the quadrant."""
    a, b = abs(v[0]), abs(v[1])
    if aspect[0] == aspect[1]:
        return (max(a, b), min(a, b))
    return (a, b)


def key(v, aspect=(1, 1)):
    return (norm2(v, aspect), v[0], v[1])


# ----------------------------------------------------------------- one lattice
def hnf(n, g):
    """Hermite normal form (a, b) of Λ(n, g): basis (a, b), (0, n/a), 0 <= b < n/a."""
    if not is_generator(n, g):
        raise ValueError(f"gcd(g1, g2, n) != 1 for n={n}, g={g}")
    a, u = _gcd_with_cofactor(g[0] % n, n)
    c = n // a
    return a, (u * g[1]) % c


def _gcd_with_cofactor(x, n):
    """(gcd(x, n), u) with u·x ≡ gcd(x, n) (mod n), by the extended Euclid algorithm."""
    r0, r1, u0, u1 = n, x, 0, 1
    while r1:
        q = r0 // r1
        r0, r1 = r1, r0 - q * r1
        u0, u1 = u1, u0 - q * u1
    return r0, u0


def contains(n, lattice, v):
    """v ∈ Λ for the lattice with HNF (a, b)."""
    a, b = lattice
    c = n // a
    return v[0] % a == 0 and (v[1] - (v[0] // a) * b) % c == 0


def reduce_basis(b1, b2, aspect=(1, 1)):
    """Lagrange–Gauss reduction in the weighted norm.

    Returns (b1, b2) with ‖b1‖ <= ‖b2‖ and |2<b1,b2>| <= ‖b1‖², so b1 is a
    shortest vector.  Each step subtracts the nearest multiple of b1.
    """
    x2, y2 = aspect[0] ** 2, aspect[1] ** 2
    p1, q1 = b1
    p2, q2 = b2
    n1 = x2 * p1 * p1 + y2 * q1 * q1
    n2 = x2 * p2 * p2 + y2 * q2 * q2
    if n1 > n2:
        p1, q1, n1, p2, q2, n2 = p2, q2, n2, p1, q1, n1
    while True:
        m = (2 * (x2 * p1 * p2 + y2 * q1 * q2) + n1) // (2 * n1)  # nearest integer
        if m:
            p2 -= m * p1
            q2 -= m * q1
            n2 = x2 * p2 * p2 + y2 * q2 * q2
        if n2 >= n1:
            return (p1, q1), (p2, q2)
        p1, q1, n1, p2, q2, n2 = p2, q2, n2, p1, q1, n1


def reduced_basis(n, g, aspect=(1, 1)):
    a, b = hnf(n, g)
    return reduce_basis((a, b), (0, n // a), aspect)


def reduced_basis_of(n, lattice, aspect=(1, 1)):
    a, b = lattice
    return reduce_basis((a, b), (0, n // a), aspect)


def min_dist_sq(n, g, aspect=(1, 1)):
    """λ1² of Λ(n, g) by basis reduction."""
    return norm2(reduced_basis(n, g, aspect)[0], aspect)


def torus_min_dist_sq(n, g, aspect=(1, 1)):
    """λ1² by brute force: min over i of the folded point (i·g mod n) (O(n), small n only)."""
    if n == 1:
        return min(aspect[0], aspect[1]) ** 2
    best = None
    for i in range(1, n):
        p, q = (i * g[0]) % n, (i * g[1]) % n
        d = norm2((min(p, n - p), min(q, n - q)), aspect)
        best = d if best is None else min(best, d)
    # Vectors of n·Z² itself (i = 0) are never shorter than min(X, Y)²·n²; include them.
    return min(best, min(aspect[0], aspect[1]) ** 2 * n * n)


def is_reduced(b1, b2, aspect=(1, 1)):
    n1, n2 = norm2(b1, aspect), norm2(b2, aspect)
    return 0 < n1 <= n2 and 2 * abs(dot(b1, b2, aspect)) <= n1


def same_lattice(n, basis, g):
    """The integer basis spans exactly Λ(n, g)."""
    b1, b2 = basis
    lattice = hnf(n, g)
    return abs(det(b1, b2)) == n and contains(n, lattice, b1) and contains(n, lattice, b2)


# ----------------------------------------------------------------- all lattices
def divisors(n):
    small = [d for d in range(1, math.isqrt(n) + 1) if n % d == 0]
    return sorted(set(small + [n // d for d in small]))


def hnf_lattices(n):
    """Every distinct n-point rank-1 lattice exactly once (docs/lattices.md#every-distinct-lattice-once)."""
    return [(a, b) for a in divisors(n) for b in range(n // a) if math.gcd(a, b, n // a) == 1]


def psi(n):
    """Dedekind psi: n·∏(1 + 1/p), the number of distinct lattices."""
    result, m, p = n, n, 2
    while p * p <= m:
        if m % p == 0:
            result = result // p * (p + 1)
            while m % p == 0:
                m //= p
        p += 1
    if m > 1:
        result = result // m * (m + 1)
    return result


@functools.lru_cache(maxsize=16)
def lattice_table(n, aspect=(1, 1)):
    """{HNF (a, b): λ1²} over all distinct lattices."""
    return {lat: norm2(reduced_basis_of(n, lat, aspect)[0], aspect) for lat in hnf_lattices(n)}


def lattice_min_dist_sq(n, v, aspect=(1, 1)):
    return lattice_table(n, aspect)[hnf(n, v)]


def vectors_by_key(aspect, region, low, high):
    """Integer vectors of the region with low <= ‖v‖² <= high, sorted by key.

    Regions: "octant" 0 <= v2 <= v1, "quadrant" v1, v2 >= 0, "halfplane"
    v1 > 0 or v1 = 0 < v2.
    """
    x2, y2 = aspect[0] ** 2, aspect[1] ** 2
    found = []
    for v1 in range(0, math.isqrt(high // x2) + 1):
        rest_high, rest_low = high - x2 * v1 * v1, low - x2 * v1 * v1
        top = math.isqrt(rest_high // y2)
        bottom = 0 if rest_low <= 0 else math.isqrt(-(-rest_low // y2) - 1) + 1
        if region == "octant":
            v2s = range(bottom, min(top, v1) + 1)
        elif region == "quadrant":
            v2s = range(bottom, top + 1)
        elif v1 > 0:
            v2s = list(range(-top, -bottom + 1)) + list(range(max(bottom, 1), top + 1))
        else:
            v2s = range(max(bottom, 1), top + 1)
        found.extend((v1, v2) for v2 in v2s if low <= x2 * v1 * v1 + y2 * v2 * v2 <= high)
    found.sort(key=lambda v: key(v, aspect))
    return found


def shortest_generator(n, accept, aspect=(1, 1), region=None, low=0):
    """The smallest-key v in the region with gcd(v1, v2, n) = 1 and accept(v).

    Scans vectors by key in windows of norm [lo, hi] that grow (simple and
    independent of any clever enumeration).  `low` is a known lower bound
    on ‖v‖².
    """
    region = region or ("octant" if aspect[0] == aspect[1] else "quadrant")
    lo, width = low, 4 * math.isqrt(low) + 64
    while True:
        for v in vectors_by_key(aspect, region, lo, lo + width):
            if is_generator(n, v) and accept(v):
                return v
        lo, width = lo + width + 1, width * 2


# ----------------------------------------------------------------- searches
def exhaustive(n, aspect=(1, 1)):
    """(g, λ1²): the MMD over every distinct lattice; g the smallest folded generator key."""
    table = lattice_table(n, aspect)
    best = max(table.values())
    optimal = {lat for lat, sq in table.items() if sq == best}
    # Every nonzero generator is at least as long as λ1; for n = 1, (0, 0) generates Z².
    g = shortest_generator(n, lambda v: hnf(n, v) in optimal, aspect, low=best if n > 1 else 0)
    return g, best


def optimal_lattices(n, aspect=(1, 1)):
    table = lattice_table(n, aspect)
    best = max(table.values())
    return {lat for lat, sq in table.items() if sq == best}


def korobov(n, aspect=(1, 1)):
    """(g, λ1²) for the best g = (1, a), a in 0..n//2, ties by smallest a."""
    table = lattice_table(n, aspect)
    best_a = max(range(n // 2 + 1), key=lambda a: (table[(1, a % n)], -a))
    return (1, best_a), table[(1, best_a % n)]


def ring_bounds(n, k, aspect=(1, 1)):
    """Integer norm bounds (lo, hi) of the ring (nl - k/2)² <= ‖v‖² <= (nl + k/2)².

    nl = sqrt(2nXY/√3) is irrational, so no integer norm lies on a radius;
    60 decimal digits settle every comparison for n < 2^63.
    """
    with decimal.localcontext() as context:
        context.prec = 60
        x, y = aspect
        radius = (decimal.Decimal(2 * n * x * y) / decimal.Decimal(3).sqrt()).sqrt()
        inner = max(decimal.Decimal(0), radius - decimal.Decimal(k) / 2)
        outer = radius + decimal.Decimal(k) / 2
        return int((inner * inner).to_integral_value(decimal.ROUND_CEILING)), \
            int((outer * outer).to_integral_value(decimal.ROUND_FLOOR))


def ring_candidates(n, k, aspect=(1, 1), region=None):
    """The paper's ring (Section 2.1) in the folded region."""
    region = region or ("octant" if aspect[0] == aspect[1] else "quadrant")
    lo, hi = ring_bounds(n, k, aspect)
    return [v for v in vectors_by_key(aspect, region, lo, hi)
            if (v != (0, 0) or n == 1) and is_generator(n, v)]


def ring(n, k=6, aspect=(1, 1)):
    """(g, λ1²): best ring candidate, ties by smallest key; ValueError if the ring is empty."""
    candidates = ring_candidates(n, k, aspect)
    if not candidates:
        raise ValueError(f"ring of width k={k} holds no generator for n={n}")
    table = lattice_table(n, aspect)
    scored = [(-table[hnf(n, v)], key(v, aspect), v) for v in candidates]
    best = min(scored)
    return best[2], -best[0]


RING_WIDTHS = (6, 3)


@functools.lru_cache(maxsize=None)
def searches(n, aspect=(1, 1)):
    """{method: (g, λ1²)} for exhaustive, korobov and the rings of RING_WIDTHS.

    One lattice table per (n, aspect) serves every method; the small answers
    are kept so that several tests can share them.
    """
    answers = {"exhaustive": exhaustive(n, aspect), "korobov": korobov(n, aspect)}
    for k in RING_WIDTHS:
        try:
            answers[f"ring{k}"] = ring(n, k, aspect)
        except ValueError:
            answers[f"ring{k}"] = None
    return answers


# ----------------------------------------------------------------- sequences
@functools.lru_cache(maxsize=1 << 20)
def _seq_min_dist_sq(n, g1, g2):
    return min_dist_sq(n, (g1, g2))


def sequence_d(base, g, m_min, m_max):
    """[λ1²(Λ(b^m, g mod b^m)) for m = m_min..m_max] (Euclidean)."""
    return [_seq_min_dist_sq(base ** m, g[0] % base ** m, g[1] % base ** m)
            for m in range(m_min, m_max + 1)]


def sequence_objective(base, d, m_min, m_max):
    """Σ d_m / b^m, exact."""
    return sum(Fraction(dm, base ** m) for m, dm in zip(range(m_min, m_max + 1), d))


def best_sequence(base, candidates, m_min, m_max):
    """(g, d): the largest objective, ties by smallest (‖g‖², g1, g2)."""
    best = None
    for g in candidates:
        if math.gcd(g[0], g[1], base) != 1:
            continue
        d = sequence_d(base, g, m_min, m_max)
        rank = (-sequence_objective(base, d, m_min, m_max), key(g))
        if best is None or rank < best[0]:
            best = (rank, g, d)
    return best[1], best[2]


def sequence_initial(base, m_min, m_max, initial=None):
    """First approach: g_ij = g0 + (i, j)·b^m_min with the paper's bounds."""
    g0 = initial if initial is not None else exhaustive(base ** m_min)[0]
    step, top = base ** m_min, base ** m_max
    candidates = []
    for i in range((top - g0[0]) // step + 1):
        for j in range(min((top - g0[1]) // step, base ** (m_max - m_min) - i) + 1):
            candidates.append((g0[0] + i * step, g0[1] + j * step))
    return best_sequence(base, candidates, m_min, m_max)


def sequence_restricted(base, m_min, m_max, k=6):
    """Second approach: the union of the k-rings for n = b^m, max(m_min, 2) <= m <= m_max."""
    candidates = set()
    for m in range(max(m_min, 2), m_max + 1):
        candidates.update(ring_candidates(base ** m, k))
    return best_sequence(base, sorted(candidates), m_min, m_max)


def sequence_exhaustive(base, m_min, m_max):
    """Every g with 0 <= g2 <= g1 <= b^m_max // 2 (tiny b^m_max only)."""
    half = base ** m_max // 2
    return best_sequence(base, [(g1, g2) for g1 in range(half + 1) for g2 in range(g1 + 1)],
                         m_min, m_max)


# ----------------------------------------------------------------- anisotropic
def all_reduced_bases(b1, b2, aspect=(1, 1)):
    """Every reduced basis of the lattice spanned by the reduced basis (b1, b2).

    The reduced basis is unique only up to signs, and up to more when
    ‖b1‖ = ‖b2‖ or |2<b1,b2>| = ‖b1‖²; all reduced bases use coefficients in
    -2..2 of any one of them, so a small search finds them all.
    """
    n = abs(det(b1, b2))
    small = [(i * b1[0] + j * b2[0], i * b1[1] + j * b2[1])
             for i in range(-2, 3) for j in range(-2, 3) if (i, j) != (0, 0)]
    lam = norm2(b1, aspect)
    firsts = [u for u in small if norm2(u, aspect) == lam]
    return [(u, v) for u in firsts for v in small
            if abs(det(u, v)) == n and is_reduced(u, v, aspect)]


def omega(b1, b2, aspect=(1, 1)):
    """Eq. (7) in domain coordinates: rot90(2·B2 ± B1) for the domain basis B = (X·p, Y·q)."""
    x, y = aspect
    big1, big2 = (x * b1[0], y * b1[1]), (x * b2[0], y * b2[1])
    sign = 1 if big1[0] * big2[0] + big1[1] * big2[1] < 0 else -1
    w = (2 * big2[0] + sign * big1[0], 2 * big2[1] + sign * big1[1])
    return (-w[1], w[0])


def similarity(direction, w):
    """|cos| between the direction and the integer orientation w."""
    dx, dy = direction
    return abs(dx * w[0] + dy * w[1]) / (math.hypot(dx, dy) * math.hypot(w[0], w[1]))


def width_of(n, sq, aspect=(1, 1)):
    """w_L = λ1 / (n·l) (Eq. 8 with the dual of docs/anisotropic.md#the-dual-in-two-dimensions)."""
    x, y = aspect
    return math.sqrt(sq / (2.0 * n * x * y / SQRT3))


def similarities(n, lattice, direction, aspect=(1, 1)):
    """Every similarity that some reduced basis of the lattice gives (a set of floats)."""
    b1, b2 = reduced_basis_of(n, lattice, aspect)
    return {similarity(direction, omega(u, v, aspect)) for u, v in all_reduced_bases(b1, b2, aspect)}


def signed_shortest_generator(n, lattice, aspect=(1, 1)):
    """The lattice's shortest generator up to sign (v1 > 0 or v1 = 0 < v2), by key."""
    low = lattice_table(n, aspect)[lattice]
    return shortest_generator(n, lambda v: contains(n, lattice, v), aspect, "halfplane", low)


def anisotropic(n, width, direction, aspect=(1, 1)):
    """The paper's criterion over every distinct lattice (Section 3).

    Returns (best_sq, group) where group maps each lattice of the closest
    width to its set of possible similarities; the caller checks an answer
    against it (the reduced basis, hence ω, is not always unique).
    """
    table = lattice_table(n, aspect)
    best_sq = min(set(table.values()), key=lambda sq: (abs(width_of(n, sq, aspect) - width), sq))
    group = {lat: similarities(n, lat, direction, aspect) for lat, sq in table.items() if sq == best_sq}
    return best_sq, group


# ----------------------------------------------------------------- points
def lattice_points(n, g):
    """[(Fraction, Fraction)] of x_i = (i·g mod n)/n."""
    return [(Fraction(i * g[0] % n, n), Fraction(i * g[1] % n, n)) for i in range(n)]


def radical_inverse(i, base):
    """Φ_b(i) as an exact Fraction (Eq. 3)."""
    value, scale = Fraction(0), Fraction(1, base)
    while i:
        i, digit = divmod(i, base)
        value += digit * scale
        scale /= base
    return value


def sequence_points(count, base, g):
    """[(Fraction, Fraction)] of x_i = Φ_b(i)·g mod 1."""
    out = []
    for i in range(count):
        phi = radical_inverse(i, base)
        out.append(((phi * g[0]) % 1, (phi * g[1]) % 1))
    return out
