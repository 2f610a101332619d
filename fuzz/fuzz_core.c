/* libFuzzer harness over every entry point of the C core (core_c/src/r1.h).
 *
 * The first input byte picks an entry point; the rest become its arguments
 * through take_i64(), which favours the edges of the integer range (0, ±1,
 * 2^31 ± 1, 2^62, 2^63 − 1, INT64_MIN, ...).  Work per input is bounded:
 * the O(n) searches get n clamped small, so one input runs in milliseconds.
 *
 * Two sizes.  Most inputs are small: sizes are clamped so that an input
 * runs in microseconds, with every brute-force check.  One input in
 * LARGE_ONE_IN (chosen by a hash of its bytes, so a mutation of a large
 * input is most often small again, and a replay decides the same way) is
 * large: the sizes up to the limits below, the brute force where it fits.
 * Without this split the fuzzer spent most of its time on a few large
 * batches and point fills (about 1,200 executions a second).  A seed kept
 * from a crash is padded with zero bytes until it is large (the
 * harness reads zeros past the end anyway): fuzz/large_seed.py.
 *
 * Survival is not enough: every answer returned must satisfy the
 * invariants, checked here independently of the core (its own membership
 * test, determinant, reduction conditions, and for small n a brute force
 * over all n lattice points).  A violated invariant aborts (a crash).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "r1.h"

/* ------------------------------------------------------------ input bytes */
typedef struct { const uint8_t *p; size_t left; } input;

static uint64_t take_bytes(input *in, int count)
{
    uint64_t v = 0;
    for (int i = 0; i < count; i++) {
        v = (v << 8) | (in->left ? *in->p : 0);
        if (in->left) {
            in->p++;
            in->left--;
        }
    }
    return v;
}

static const r1_i64 EDGES[] = {
    0, 1, -1, 2, 3, 4, 6, 7,
    INT32_MAX, (r1_i64)INT32_MAX + 1, (r1_i64)INT32_MAX + 2, INT32_MIN,
    (r1_i64)1 << 62, ((r1_i64)1 << 62) + 1, INT64_MAX, INT64_MAX - 1,
    INT64_MIN, INT64_MIN + 1, (r1_i64)1 << 32, ((r1_i64)1 << 32) - 1,
    1 << 20, 1 << 24, (r1_i64)4052555153018976267LL /* 3^39 */, 3486784401LL /* 3^20 */,
};
#define EDGE_COUNT ((int)(sizeof EDGES / sizeof EDGES[0]))

/* Edge values, small values, or any 64-bit value. */
static r1_i64 take_i64(input *in)
{
    int sel = (int)take_bytes(in, 1);
    if (sel < 96)
        return EDGES[sel % EDGE_COUNT];
    if (sel < 192)
        return (r1_i64)(int16_t)take_bytes(in, 2);
    return (r1_i64)take_bytes(in, 8);
}

static r1_i64 take_range(input *in, r1_i64 lo, r1_i64 hi)   /* lo <= hi, hi - lo < 2^62 */
{
    uint64_t span = (uint64_t)(hi - lo) + 1;
    return lo + (r1_i64)(take_bytes(in, 8) % span);
}

static double take_double(input *in)
{
    static const double special[] = {0.0, -0.0, 1.0, -1.0, 0.5, 1e-300, 1e300, NAN, INFINITY, -INFINITY,
                                     2.0, 1e-9, 4.9e-324, 0.9999999999999999};
    int sel = (int)take_bytes(in, 1);
    if (sel < 112)
        return special[sel % (int)(sizeof special / sizeof special[0])];
    uint64_t bits = take_bytes(in, 8);
    double d;
    memcpy(&d, &bits, sizeof d);
    return d;
}

#define LARGE_ONE_IN 16
static bool large;   /* this input is large (set per input from its hash) */

static bool input_is_large(const uint8_t *data, size_t size)
{
    uint32_t h = 2166136261u;   /* FNV-1a, then murmur3's finaliser: every bit mixed */
    for (size_t i = 0; i < size; i++)
        h = (h ^ data[i]) * 16777619u;
    h ^= h >> 16;
    h *= 0x85ebca6bu;
    h ^= h >> 13;
    h *= 0xc2b2ae35u;
    h ^= h >> 16;
    return h % LARGE_ONE_IN == 0;
}

/* the size limit: `big` for a large input, `small` otherwise */
static r1_i64 size_cap(r1_i64 big, r1_i64 small) { return large ? big : small; }

/* ------------------------------------------------------------ invariants */
/* FUZZ_TRACE=1 prints the decoded arguments (to replay a crash by hand). */
#define TRACE(...) do { if (getenv("FUZZ_TRACE")) { fprintf(stderr, __VA_ARGS__); fputc('\n', stderr); } } while (0)
#define CHECK(cond) do { if (!(cond)) fail(#cond, __LINE__); } while (0)

__attribute__((noreturn)) static void fail(const char *what, int line)
{
    fprintf(stderr, "fuzz_core: invariant violated at line %d: %s\n", line, what);
    abort();
}

/* The reference code below runs in loops over every lattice point: coverage
 * feedback from it would only guide the fuzzer into the harness (and cost
 * most of an execution's time in comparison tracing). */
#define REFERENCE __attribute__((no_sanitize("coverage")))

static r1_i128 i128_abs(r1_i128 v) { return v < 0 ? -v : v; }
static uint64_t mag(r1_i64 v) { return v < 0 ? 0 - (uint64_t)v : (uint64_t)v; }

REFERENCE static r1_i64 gcd64(r1_i64 a, r1_i64 b)   /* the harness's own, on magnitudes */
{
    uint64_t x = a < 0 ? 0 - (uint64_t)a : (uint64_t)a, y = b < 0 ? 0 - (uint64_t)b : (uint64_t)b;
    while (y) {
        uint64_t t = x % y;
        x = y;
        y = t;
    }
    return (r1_i64)x;   /* only compared with 1 / small values */
}

REFERENCE static r1_i64 mod64(r1_i64 a, r1_i64 n)
{
    r1_i64 r = a % n;
    return r < 0 ? r + n : r;
}

/* Weighted squared norm and inner product in 256-bit-safe form: returns
 * false when the value would not fit int128 (only the core may refuse). */
REFERENCE static bool norm_of(r1_i64 x, r1_i64 y, r1_vec v, r1_i128 *out)
{
    r1_i128 a = (r1_i128)v.p * v.p, b = (r1_i128)v.q * v.q;
    return !__builtin_mul_overflow(a, (r1_i128)x * x, &a) && !__builtin_mul_overflow(b, (r1_i128)y * y, &b) &&
           !__builtin_add_overflow(a, b, out);
}

REFERENCE static bool dot_of(r1_i64 x, r1_i64 y, r1_vec u, r1_vec v, r1_i128 *out)
{
    r1_i128 a = (r1_i128)u.p * v.p, b = (r1_i128)u.q * v.q;
    return !__builtin_mul_overflow(a, (r1_i128)x * x, &a) && !__builtin_mul_overflow(b, (r1_i128)y * y, &b) &&
           !__builtin_add_overflow(a, b, out);
}

/* v ∈ Λ(n, g) iff g1·v2 − g2·v1 ≡ 0 (mod n) when gcd(g1, g2, n) = 1: the
 * functional det(g, ·) maps Z² onto Z/n with kernel exactly Λ. */
REFERENCE static bool in_lattice(r1_i64 n, r1_vec g, r1_vec v)
{
    r1_i128 g1 = mod64(g.p, n), g2 = mod64(g.q, n), v1 = mod64(v.p, n), v2 = mod64(v.q, n);
    r1_i128 d = (g1 * v2 - g2 * v1) % n;
    return d == 0;
}

/* The torus minimum over all n points: O(n), independent of any reduction. */
REFERENCE static r1_i128 brute_min_dist_sq(r1_i64 n, r1_vec g, r1_i64 x, r1_i64 y)
{
    r1_i128 x2 = (r1_i128)x * x, y2 = (r1_i128)y * y, nn = (r1_i128)n * n;
    r1_i128 best = x2 * nn < y2 * nn ? x2 * nn : y2 * nn;
    r1_i64 g1 = mod64(g.p, n), g2 = mod64(g.q, n), a = 0, b = 0;
    for (r1_i64 i = 1; i < n; i++) {
        a += g1; if (a >= n) a -= n;
        b += g2; if (b >= n) b -= n;
        r1_i128 da = a < n - a ? a : n - a, db = b < n - b ? b : n - b;
        r1_i128 v = x2 * da * da + y2 * db * db;
        if (v < best)
            best = v;
    }
    return best;
}

#define BRUTE_N 512   /* brute force λ1² below this n */

/* A reduced basis of Λ(n, g): both vectors in the lattice, |det| = n,
 * ‖b1‖ <= ‖b2‖, |2<b1,b2>| <= ‖b1‖², norm1 = ‖b1‖² (= brute λ1² if small). */
static void check_basis(r1_i64 n, r1_vec g, r1_i64 x, r1_i64 y, const r1_basis *b)
{
    r1_i128 n1, n2, d;
    CHECK(norm_of(x, y, b->b1, &n1) && norm_of(x, y, b->b2, &n2) && dot_of(x, y, b->b1, b->b2, &d));
    CHECK(n1 == b->norm1);
    CHECK(n1 > 0 && n1 <= n2);
    CHECK(2 * i128_abs(d) <= n1);
    CHECK(i128_abs((r1_i128)b->b1.p * b->b2.q - (r1_i128)b->b1.q * b->b2.p) == n);
    CHECK(in_lattice(n, g, b->b1) && in_lattice(n, g, b->b2));
    CHECK(n1 <= r1_hexagonal_bound_sq(n, x, y));
    if (n <= BRUTE_N)
        CHECK(n1 == brute_min_dist_sq(n, g, x, y));
}

REFERENCE static bool generates(r1_i64 n, r1_vec g)
{
    return gcd64(gcd64(g.p, g.q), n) == 1;
}

static void check_result(r1_i64 n, r1_i64 x, r1_i64 y, const r1_result *r)
{
    CHECK(generates(n, r->g));
    CHECK(r->min_dist_sq == r->basis.norm1);
    check_basis(n, r->g, x, y, &r->basis);
}

/* 3·N² <= K² with 32-bit limbs: the harness's own 256-bit arithmetic. */
REFERENCE static void mul_u128(r1_u128 a, r1_u128 b, uint32_t out[8])
{
    uint32_t x[4], z[4];
    uint64_t acc[8] = {0};
    for (int i = 0; i < 4; i++) {
        x[i] = (uint32_t)(a >> (32 * i));
        z[i] = (uint32_t)(b >> (32 * i));
    }
    for (int i = 0; i < 4; i++) {
        uint64_t carry = 0;
        for (int j = 0; j < 4; j++) {
            uint64_t t = acc[i + j] + (uint64_t)x[i] * z[j] + carry;
            acc[i + j] = t & 0xFFFFFFFFu;
            carry = t >> 32;
        }
        acc[i + 4] += carry;
    }
    for (int i = 0; i < 8; i++)
        out[i] = (uint32_t)acc[i];
}

REFERENCE static int cmp256(const uint32_t a[8], const uint32_t b[8])
{
    for (int i = 7; i >= 0; i--)
        if (a[i] != b[i])
            return a[i] < b[i] ? -1 : 1;
    return 0;
}

REFERENCE static bool three_sq_le_ref(r1_u128 nv, r1_u128 k)
{
    uint32_t a[8], b[8];
    mul_u128(nv, nv, a);
    uint64_t carry = 0;
    for (int i = 0; i < 8; i++) {
        uint64_t t = (uint64_t)a[i] * 3 + carry;
        a[i] = (uint32_t)t;
        carry = t >> 32;
    }
    mul_u128(k, k, b);
    return cmp256(a, b) <= 0;
}

/* ------------------------------------------------------------ brute searches (small n) */
#define SEARCH_BRUTE_N 40

static int fold_of(r1_i64 x, r1_i64 y) { return x == y ? 2 : 1; }

/* max λ1² over every generator with coordinates in [0, n), and the
 * smallest key (‖v‖², v1, v2) over folded generators of optimal lattices. */
REFERENCE static void brute_optimum(r1_i64 n, r1_i64 x, r1_i64 y, r1_i128 *best, r1_vec *key_vec)
{
    *best = -1;
    for (r1_i64 a = 0; a < n; a++)
        for (r1_i64 b = 0; b < n; b++)
            if (generates(n, (r1_vec){a, b})) {
                r1_i128 s = brute_min_dist_sq(n, (r1_vec){a, b}, x, y);
                if (s > *best)
                    *best = s;
            }
    /* minimal-norm generators of any lattice have |v_i| <= n/2 */
    bool found = false;
    r1_i128 key_norm = 0;
    for (r1_i64 a = 0; a <= n / 2; a++)
        for (r1_i64 b = 0; b <= (fold_of(x, y) == 2 ? a : n / 2); b++) {
            r1_vec v = {a, b};
            if (!(a || b || n == 1) || !generates(n, v) || brute_min_dist_sq(n, v, x, y) != *best)
                continue;
            r1_i128 nv;
            norm_of(x, y, v, &nv);
            if (!found || nv < key_norm || (nv == key_norm && (a < key_vec->p || (a == key_vec->p && b < key_vec->q)))) {
                found = true;
                key_norm = nv;
                *key_vec = v;
            }
        }
    CHECK(found);
}

/* ------------------------------------------------------------ entry points */
static bool take_norm(input *in, r1_norm *w, bool small)
{
    r1_i64 x = small ? take_range(in, 1, 4) : take_i64(in);
    r1_i64 y = small ? take_range(in, 1, 4) : take_i64(in);
    if (!small && take_bytes(in, 1) < 128) {   /* mostly valid aspects */
        x = 1 + mod64(x, 1 << 20);
        y = 1 + mod64(y, 1 << 20);
    }
    bool ok = r1_norm_init(w, x, y);
    CHECK(ok == (x >= 1 && y >= 1 && x <= (1 << 20) && y <= (1 << 20)));
    return ok;
}

static void fuzz_arithmetic(input *in)
{
    r1_i64 a = take_i64(in), b = take_i64(in);
    TRACE("arithmetic a=%lld b=%lld", (long long)a, (long long)b);
    r1_i64 g = r1_gcd(a, b);
    if (a != INT64_MIN && b != INT64_MIN) {   /* gcd(2^63, ·) does not fit int64 */
        CHECK(g >= 0 && g == gcd64(a, b));
        if (g)
            CHECK(a % g == 0 && b % g == 0);
        r1_i64 u, v;
        r1_i64 d = r1_bezout(a, b, &u, &v);
        CHECK(d == g);
        CHECK((r1_i128)u * a + (r1_i128)v * b == d);
    }
    if (b > 0) {
        r1_i64 m = r1_mod(a, b);
        CHECK(m >= 0 && m < b && ((r1_i128)a - m) % b == 0);
    }
    /* floor(dot/den + 1/2) for den > 0 */
    r1_i128 dot = (r1_i128)take_i64(in) * ((r1_i128)1 << (take_bytes(in, 1) % 62)), den = take_i64(in);
    if (den > 0) {
        r1_i128 r = r1_round_ratio(dot, den);
        /* r = floor((2·dot + den) / (2·den)):  2·den·r <= 2·dot + den < 2·den·(r + 1) */
        r1_i128 lhs = 2 * den * r, rhs = 2 * dot + den;
        CHECK(lhs <= rhs && rhs < lhs + 2 * den);
    }
    r1_u128 v = ((r1_u128)(uint64_t)take_i64(in) << 64 | (uint64_t)take_i64(in)) >> (take_bytes(in, 1) % 128);
    TRACE("isqrt v=%016llx%016llx", (unsigned long long)(v >> 64), (unsigned long long)v);
    uint64_t s = r1_isqrt(v);
    CHECK((r1_u128)s * s <= v);
    CHECK(s == UINT64_MAX || (r1_u128)(s + 1) * (s + 1) > v);
    r1_u128 p = (r1_u128)(uint64_t)take_i64(in) * (uint64_t)take_i64(in), q = (r1_u128)(uint64_t)take_i64(in) << 60;
    r1_u128 hi, lo;
    uint32_t want[8];
    r1_mul_wide(p, q, &hi, &lo);
    mul_u128(p, q, want);
    for (int i = 0; i < 4; i++) {
        CHECK((uint32_t)(lo >> (32 * i)) == want[i]);
        CHECK((uint32_t)(hi >> (32 * i)) == want[i + 4]);
    }
}

/* r1_norm_sq / r1_dot (refuse exactly when int128 overflows) and the ring's
 * squared-radius bounds. */
static void fuzz_norms(input *in)
{
    r1_norm w;
    r1_vec u = {take_i64(in), take_i64(in)}, v = {take_i64(in), take_i64(in)};
    if (!take_norm(in, &w, false))
        return;
    r1_i128 got, want;
    bool ok = r1_norm_sq(&w, u, &got);
    CHECK(ok == norm_of(w.x, w.y, u, &want) && (!ok || got == want));
    ok = r1_dot(&w, u, v, &got);
    CHECK(ok == dot_of(w.x, w.y, u, v, &want) && (!ok || got == want));
    r1_i64 n = take_range(in, 1, INT64_MAX - 1), k = take_range(in, 1, 1 << 20);
    r1_i128 lo, hi;
    r1_ring_bounds(&w, n, k, &lo, &hi);
    CHECK(lo >= 0 && lo <= hi);
    long double nl = sqrtl(2.0L * n * w.x * w.y / sqrtl(3.0L));
    CHECK(fabsl(sqrtl((long double)hi) - (nl + k / 2.0L)) <= 1 + 1e-15L * nl);
}

static void fuzz_hexagonal(input *in)
{
    r1_norm w;
    r1_i64 n = take_i64(in);
    if (!take_norm(in, &w, false) || n < 1)
        return;
    r1_i128 h = r1_hexagonal_bound_sq(n, w.x, w.y);
    r1_u128 k = (r1_u128)2 * (r1_u128)n * (r1_u128)w.x * (r1_u128)w.y;
    CHECK(h >= 0 && three_sq_le_ref((r1_u128)h, k) && !three_sq_le_ref((r1_u128)h + 1, k));
    r1_i128 m = r1_max_min_dist_sq(&w, n);
    CHECK(m <= h && m >= 1);
}

static void fuzz_min_dist(input *in)
{
    r1_norm w;
    r1_i64 n = take_i64(in);
    r1_vec g = {take_i64(in), take_i64(in)};
    if (take_bytes(in, 1) < 64 && n > 0)
        n = 1 + n % BRUTE_N;   /* often small enough for the brute force */
    if (!take_norm(in, &w, take_bytes(in, 1) < 128))
        return;
    r1_vec h1, h2;
    r1_status hs = r1_hnf(n, g, &h1, &h2);
    r1_basis b;
    r1_status s = r1_min_dist(&w, n, g, &b);
    if (n < 1) {
        CHECK(s == R1_EINVAL && hs == R1_EINVAL);
        return;
    }
    if (!generates(n, (r1_vec){mod64(g.p, n), mod64(g.q, n)})) {
        CHECK(s == R1_EGCD && hs == R1_EGCD);
        return;
    }
    CHECK(hs == R1_OK);
    /* HNF: (a, b), (0, c) with a·c = n, 0 <= b < c, spanning Λ(n, g) */
    CHECK(h1.p >= 1 && h2.p == 0 && (r1_i128)h1.p * h2.q == n && h1.q >= 0 && h1.q < h2.q);
    CHECK(in_lattice(n, g, h1) && in_lattice(n, g, h2));
    CHECK(s == R1_OK || s == R1_EOVERFLOW);
    if (s == R1_OK)
        check_basis(n, g, w.x, w.y, &b);
    else
        CHECK(w.x > 1 || w.y > 1);   /* with X = Y = 1 every n < 2^63 fits */
    /* reducing another basis of the same lattice gives the same λ1² */
    r1_i64 t = take_range(in, -1000, 1000);
    r1_vec c2;
    if (s == R1_OK && !__builtin_mul_overflow(t, h1.p, &c2.p) && !__builtin_mul_overflow(t, h1.q, &c2.q) &&
        !__builtin_add_overflow(c2.q, h2.q, &c2.q)) {
        r1_basis b2;
        r1_status s2 = r1_reduce(&w, c2, h1, &b2);
        CHECK(s2 == R1_OK || s2 == R1_EOVERFLOW);
        if (s2 == R1_OK) {
            check_basis(n, g, w.x, w.y, &b2);
            CHECK(b2.norm1 == b.norm1);
        }
    }
}

static void fuzz_reduce(input *in)
{
    r1_norm w;
    r1_vec b1 = {take_i64(in), take_i64(in)}, b2 = {take_i64(in), take_i64(in)};
    if (!take_norm(in, &w, take_bytes(in, 1) < 128))
        return;
    r1_basis out;
    r1_status s = r1_reduce(&w, b1, b2, &out);
    r1_i128 det;
    bool det_ok = !__builtin_sub_overflow((r1_i128)b1.p * b2.q, (r1_i128)b1.q * b2.p, &det);
    if (s != R1_OK) {
        CHECK(s == R1_EOVERFLOW || s == R1_EINVAL);
        if (s == R1_EINVAL)   /* only for a zero vector or dependent vectors */
            CHECK((b1.p == 0 && b1.q == 0) || (b2.p == 0 && b2.q == 0) || (det_ok && det == 0));
        return;
    }
    CHECK(det_ok && det != 0);
    /* the same lattice: equal |det|, and the new vectors are integer combinations */
    r1_i128 d2;
    CHECK(!__builtin_sub_overflow((r1_i128)out.b1.p * out.b2.q, (r1_i128)out.b1.q * out.b2.p, &d2));
    CHECK(i128_abs(d2) == i128_abs(det));
    r1_i128 n1, n2, d;
    CHECK(norm_of(w.x, w.y, out.b1, &n1) && norm_of(w.x, w.y, out.b2, &n2) && dot_of(w.x, w.y, out.b1, out.b2, &d));
    CHECK(n1 == out.norm1 && n1 <= n2 && 2 * i128_abs(d) <= n1);
    const uint64_t small = (uint64_t)1 << 61;
    if (mag(b2.p) < small && mag(b2.q) < small && mag(b1.p) < small && mag(b1.q) < small) {
        for (int i = 0; i < 2; i++) {   /* Cramer: out.bi = α·b1 + β·b2 with integer α, β */
            r1_vec o = i ? out.b2 : out.b1;
            r1_i128 al = (r1_i128)o.p * b2.q - (r1_i128)o.q * b2.p;
            r1_i128 be = (r1_i128)b1.p * o.q - (r1_i128)b1.q * o.p;
            CHECK(al % det == 0 && be % det == 0);
        }
    }
}

/* lattices_with_shortest: every reported basis has det n, b1 first, is
 * reduced and rank-1; for small n the count matches the HNF enumeration. */
typedef struct { r1_i64 n, x, y; r1_vec b1; int count; } lws_ctx;

static r1_status lws_visit(void *ctx, const r1_basis *b)
{
    lws_ctx *c = ctx;
    CHECK(b->b1.p == c->b1.p && b->b1.q == c->b1.q);
    CHECK(i128_abs((r1_i128)b->b1.p * b->b2.q - (r1_i128)b->b1.q * b->b2.p) == c->n);
    CHECK(gcd64(gcd64(b->b1.p, b->b1.q), gcd64(b->b2.p, b->b2.q)) == 1);   /* Z²/L cyclic */
    r1_i128 n1, n2, d;
    CHECK(norm_of(c->x, c->y, b->b1, &n1) && norm_of(c->x, c->y, b->b2, &n2) && dot_of(c->x, c->y, b->b1, b->b2, &d));
    CHECK(n1 == b->norm1 && n1 <= n2 && 2 * i128_abs(d) <= n1);
    c->count++;
    return R1_OK;
}

static void fuzz_lattices_with_shortest(input *in)
{
    r1_norm w;
    r1_i64 n = take_range(in, 1, take_bytes(in, 1) < 128 ? SEARCH_BRUTE_N : INT32_MAX);
    if (!take_norm(in, &w, true))
        return;
    r1_i128 limit = r1_max_min_dist_sq(&w, n);
    /* a candidate shortest vector below the bound, as the searches pass */
    r1_i64 r = (r1_i64)r1_isqrt((r1_u128)limit);
    r1_vec b1 = {take_range(in, -r, r), take_range(in, -r, r)};
    r1_i128 norm1;
    if (!norm_of(w.x, w.y, b1, &norm1) || norm1 == 0 || norm1 > limit)
        return;
    lws_ctx c = {n, w.x, w.y, b1, 0};
    CHECK(r1_lattices_with_shortest(&w, n, b1, norm1, lws_visit, &c) == R1_OK);
    if (n > SEARCH_BRUTE_N)
        return;
    /* every HNF lattice containing b1 with λ1² = ‖b1‖² */
    int want = 0;
    for (r1_i64 a = 1; a <= n; a++) {
        if (n % a)
            continue;
        r1_i64 cc = n / a;
        for (r1_i64 b = 0; b < cc; b++) {
            if (gcd64(gcd64(a, b), cc) != 1)
                continue;
            if (mod64(b1.p, a) != 0 || mod64(b1.q - (b1.p / a) * b, cc) != 0)
                continue;
            /* a generator of this lattice: L = Λ(n, g) for g a combination of (a,b), (0,c) */
            r1_vec g = {0, 0};
            bool ok = false;
            for (r1_i64 i = 0; i < cc && !ok; i++)
                for (r1_i64 j = 0; j < a && !ok; j++) {
                    g = (r1_vec){i * a, i * b + j * cc};
                    ok = generates(n, g);
                }
            CHECK(ok);
            if (brute_min_dist_sq(n, g, w.x, w.y) == norm1)
                want++;
        }
    }
    CHECK(c.count == want);
}

static void fuzz_shortest_generator(input *in)
{
    r1_norm w;
    r1_i64 n = take_range(in, 1, take_bytes(in, 1) < 128 ? SEARCH_BRUTE_N : ((r1_i64)1 << 40));
    r1_vec g = {take_i64(in), take_i64(in)};
    int fold = (int)take_range(in, 0, 2);
    if (!take_norm(in, &w, true))
        return;
    if (fold == 2 && w.x != w.y)
        fold = 1;
    r1_basis b;
    if (r1_min_dist(&w, n, g, &b) != R1_OK)
        return;
    r1_key k;
    r1_status s = r1_shortest_generator(&w, n, &b, fold, &k);
    CHECK(s == R1_OK);
    r1_vec v = k.v;
    r1_i128 nv;
    CHECK(norm_of(w.x, w.y, v, &nv) && nv == k.norm);
    CHECK(generates(n, v));
    /* v generates the same lattice: v ∈ Λ and gcd(v, n) = 1 */
    if (fold == 0)
        CHECK(in_lattice(n, g, v) && (v.p > 0 || (v.p == 0 && v.q >= 0)));
    else
        CHECK(v.p >= 0 && v.q >= 0 && (fold == 1 || v.q <= v.p));
    if (n <= SEARCH_BRUTE_N && fold == 0) {
        /* no generator of Λ(n, g) with |v_i| <= n is shorter */
        for (r1_i64 a = -n; a <= n; a++)
            for (r1_i64 c = -n; c <= n; c++) {
                r1_vec u = {a, c};
                r1_i128 nu;
                if ((a || c || n == 1) && in_lattice(n, g, u) && generates(n, u) && norm_of(w.x, w.y, u, &nu))
                    CHECK(nu >= k.norm);
            }
    }
}

/* r1_visit_region: every visited vector lies in the region and the shell,
 * rows come one after another, and each vector lies in the row just announced. */
typedef struct { r1_i64 x, y; r1_i128 lo, hi; int fold, count; r1_i64 row; bool rows_p; } region_ctx;

static r1_status region_row(void *ctx, r1_i64 row)
{
    region_ctx *c = ctx;
    CHECK(row >= 0 && (c->row < 0 || row == c->row + 1));
    c->row = row;
    return R1_OK;
}

static r1_status region_visit(void *ctx, r1_vec v, r1_i128 norm)
{
    region_ctx *c = ctx;
    r1_i64 row = c->rows_p ? v.p : v.q;
    CHECK(c->row >= 0 && (row < 0 ? -row : row) == c->row);
    r1_i128 nv;
    CHECK(norm_of(c->x, c->y, v, &nv) && nv == norm && norm >= c->lo && norm <= c->hi && norm >= 1);
    if (c->fold == 2)
        CHECK(v.q >= 0 && v.q <= v.p);
    else if (c->fold == 1)
        CHECK(v.p >= 0 && v.q >= 0);
    else
        CHECK(v.p > 0 || (v.p == 0 && v.q > 0));
    c->count++;
    return R1_OK;
}

static void fuzz_region(input *in)
{
    r1_norm w;
    if (!take_norm(in, &w, true))
        return;
    int fold = (int)take_range(in, 0, 2);
    if (fold == 2 && w.x != w.y)
        fold = 1;
    r1_i64 span = size_cap(3000, 300);   /* the brute force is O(hi) */
    r1_i128 lo = take_range(in, -10, span), hi = lo + take_range(in, -5, span);
    region_ctx c = {w.x, w.y, lo, hi, fold, 0, -1, w.x2 >= w.y2};
    CHECK(r1_visit_region(&w, lo, hi, fold, region_row, region_visit, &c) == R1_OK);
    /* count by brute force over the box */
    int want = 0;
    r1_i64 r = (r1_i64)sqrt((double)(hi > 0 ? hi : 0)) + 1;
    for (r1_i64 p = -r; p <= r; p++)
        for (r1_i64 q = -r; q <= r; q++) {
            r1_i128 nv = (r1_i128)w.x2 * p * p + (r1_i128)w.y2 * q * q;
            if (nv < lo || nv > hi || nv < 1)
                continue;
            bool in_region = fold == 2 ? (q >= 0 && q <= p) : fold == 1 ? (p >= 0 && q >= 0) : (p > 0 || (p == 0 && q > 0));
            want += in_region;
        }
    CHECK(c.count == want);
}

static r1_i64 *control_for(input *in, r1_i64 block[3])
{
    int sel = (int)take_bytes(in, 1);
    block[0] = sel >= 240;   /* now and then: cancelled before the start */
    block[1] = block[2] = 0;
    return sel >= 128 ? block : NULL;
}

static void fuzz_search(input *in)
{
    r1_method method = (r1_method)take_range(in, 0, 4);   /* 4: invalid */
    r1_i64 n = take_i64(in), k = take_i64(in);
    bool small = take_bytes(in, 1) < 160;
    r1_norm w;
    if (!take_norm(in, &w, small))
        return;
    /* bound the work: exact ~ sqrt(n), the others O(n) */
    if (n > 0) {
        r1_i64 cap = method == R1_EXACT ? size_cap(1 << 22, 1 << 12)
                     : method == R1_RING ? size_cap(1 << 24, 1 << 10) : size_cap(1 << 12, 1 << 8);
        if (small || take_bytes(in, 1) < 128)
            cap = SEARCH_BRUTE_N;
        else if (!large)   /* a wide aspect: the search's rows grow with it */
            cap = cap < 256 ? cap : 256;
        if (n > cap)
            n = 1 + n % cap;
    }
    if (method == R1_RING && k > 64)
        k = 1 + k % 64;
    r1_i64 block[3];
    r1_control c = control_for(in, block);
    r1_result r;
    r1_status s = r1_search(method, n, k, &w, c, &r);
    if (n < 1 || method > R1_EXHAUSTIVE || (method == R1_RING && k < 1)) {
        CHECK(s == R1_EINVAL);
        return;
    }
    if (s == R1_ECANCELLED) {
        CHECK(c && c[0]);
        return;
    }
    if (s == R1_EEMPTY) {
        CHECK(method == R1_RING);
        return;
    }
    CHECK(s == R1_OK || s == R1_EOVERFLOW);
    if (s != R1_OK)
        return;
    check_result(n, w.x, w.y, &r);
    if (method == R1_KOROBOV)
        CHECK(r.g.p == 1 && r.g.q >= 0 && r.g.q <= n / 2);
    /* exact and exhaustive agree (the contract), checked on the same input */
    if (method == R1_EXACT && n <= SEARCH_BRUTE_N) {
        r1_result e;
        CHECK(r1_search(R1_EXHAUSTIVE, n, 0, &w, NULL, &e) == R1_OK);
        CHECK(e.min_dist_sq == r.min_dist_sq && e.g.p == r.g.p && e.g.q == r.g.q);
    }
    if (n > size_cap(SEARCH_BRUTE_N, 24))   /* the brute force is O(n³) */
        return;
    r1_i128 best;
    r1_vec key_vec;
    brute_optimum(n, w.x, w.y, &best, &key_vec);
    if (method == R1_EXACT || method == R1_EXHAUSTIVE) {
        CHECK(r.min_dist_sq == best);
        CHECK(r.g.p == key_vec.p && r.g.q == key_vec.q);
    } else if (method == R1_KOROBOV) {
        r1_i128 kbest = -1;
        r1_i64 ka = 0;
        for (r1_i64 a = 0; a <= n / 2; a++) {
            r1_i128 v = brute_min_dist_sq(n, (r1_vec){1, a}, w.x, w.y);
            if (v > kbest) {
                kbest = v;
                ka = a;
            }
        }
        CHECK(r.min_dist_sq == kbest && r.g.q == ka);
    } else {
        /* ring: at most the optimum; g is the scanned point itself, in the
         * folded region and (with a float margin) inside the ring nl ± k/2 */
        CHECK(r.min_dist_sq <= best);
        CHECK(r.g.p >= 0 && r.g.q >= 0 && (w.x != w.y || r.g.q <= r.g.p));
        long double nl = sqrtl(2.0L * n * w.x * w.y / sqrtl(3.0L)), inner = nl - k / 2.0L, outer = nl + k / 2.0L;
        long double norm = (long double)w.x2 * r.g.p * r.g.p + (long double)w.y2 * r.g.q * r.g.q;
        CHECK(norm <= outer * outer + 1 && (inner <= 0 || norm >= inner * inner - 1));
    }
}

static void fuzz_anisotropic(input *in)
{
    bool exhaustive = take_bytes(in, 1) & 1;
    r1_i64 n = take_i64(in);
    double dx = take_double(in), dy = take_double(in), width = take_double(in);
    bool small = take_bytes(in, 1) < 160;
    r1_norm w;
    if (!take_norm(in, &w, small))
        return;
    if (take_bytes(in, 1) < 160 && isfinite(width))
        width = fabs(fmod(width, 1.0));
    if (n > 0) {
        r1_i64 cap = exhaustive ? size_cap(1 << 11, 1 << 7) : size_cap(1 << 20, 1 << 10);
        if (small)
            cap = SEARCH_BRUTE_N;
        else if (!large)   /* a wide aspect: the search's rows grow with it */
            cap = cap < 256 ? cap : 256;
        if (n > cap)
            n = 1 + n % cap;
    }
    r1_i64 block[3];
    r1_control c = control_for(in, block);
    r1_aniso_result r;
    TRACE("anisotropic exhaustive=%d n=%lld d=(%.17g, %.17g) width=%.17g aspect=%lld:%lld", exhaustive,
          (long long)n, dx, dy, width, (long long)w.x, (long long)w.y);
    r1_status s = r1_anisotropic_search(exhaustive, n, dx, dy, width, &w, c, &r);
    TRACE("-> status %d similarity %.17g", s, s == R1_OK ? r.similarity : 0.0);
    if (n < 1 || !(width >= 0 && width <= 1) || !isfinite(dx) || !isfinite(dy) || (dx == 0 && dy == 0)) {
        CHECK(s == R1_EINVAL);
        return;
    }
    if (s == R1_ECANCELLED) {
        CHECK(c && c[0]);
        return;
    }
    CHECK(s == R1_OK || s == R1_EOVERFLOW);
    if (s != R1_OK)
        return;
    check_result(n, w.x, w.y, &r.lattice);
    double wl = sqrt((double)r.lattice.min_dist_sq * sqrt(3.0) / (2.0 * (double)n * w.x * w.y));
    CHECK(fabs(wl - r.w_l) <= 1e-12 * (1 + wl));
    CHECK(r.similarity >= 0.0 && r.similarity <= 1.0 + 1e-12);
    CHECK(r.omega_p != 0 || r.omega_q != 0);
    if (n <= size_cap(1 << 9, 1 << 7) && !(c && c[0])) {
        /* fast and exhaustive: the same lattice group and similarity */
        r1_aniso_result other;
        CHECK(r1_anisotropic_search(!exhaustive, n, dx, dy, width, &w, NULL, &other) == R1_OK);
        CHECK(other.lattice.min_dist_sq == r.lattice.min_dist_sq);
        CHECK(fabs(other.similarity - r.similarity) <= 1e-12);
    }
}

/* base^m for base >= 2, saturated at 2^64 (beyond int64 anyway) */
REFERENCE static r1_i128 power128(r1_i64 base, int m)
{
    r1_i128 p = 1;
    const r1_i128 cap = (r1_i128)1 << 64;
    while (m-- > 0 && p < cap)
        p *= base;
    return p < cap ? p : cap;
}

static void fuzz_sequence(input *in)
{
    r1_seq_method method = (r1_seq_method)take_range(in, 0, 3);   /* 3: invalid */
    r1_i64 base = take_i64(in), k = take_i64(in);
    int m_min = (int)take_range(in, -2, 64), m_max = (int)take_range(in, -2, 64);
    bool has_initial = take_bytes(in, 1) & 1;
    r1_vec initial = {take_i64(in), take_i64(in)};
    if (take_bytes(in, 1) < 192 && base > 1) {
        /* bound the work: b^m_max small for exhaustive / initial */
        base = 2 + base % 7;
        r1_i64 budget = method == R1_SEQ_EXHAUSTIVE ? size_cap(81, 16)
                        : method == R1_SEQ_INITIAL ? size_cap(4096, 256) : size_cap(1 << 16, 1 << 10);
        if (m_max < 1)
            m_max = 1;
        while (m_max > 1 && power128(base, m_max) > budget)
            m_max--;
        if (m_min > m_max)
            m_min = m_max;
        if (method == R1_SEQ_INITIAL && m_min >= 0) {
            while (m_max - m_min > 0 && power128(base, m_max - m_min) > 32)
                m_min++;
        }
        if (k > 16 || k < -4)
            k = 1 + mod64(k, 16);
    } else if (base > 1 && m_max > 0 && power128(base, m_max) > 64 && power128(base, m_max) <= INT64_MAX) {
        /* any base, but only the argument checks can run: the search would be long */
        if (!(m_min < 0 || m_max < m_min || m_max > 62 || k < 1))
            m_max = 63;   /* still refused: out of range */
    } else if (k > 64) {
        /* a small search runs, but the ring's work grows as k²: k = 23435 at b^m = 8
         * took 75 s (fuzz/seeds/sequence_wide_ring) */
        k = 1 + k % 64;
    }
    r1_i64 block[3];
    r1_control c = control_for(in, block);
    r1_vec g;
    r1_i128 d[64];
    TRACE("sequence method=%d base=%lld m=%d..%d k=%lld initial=%d (%lld,%lld)", method, (long long)base, m_min, m_max,
          (long long)k, has_initial, (long long)initial.p, (long long)initial.q);
    r1_status s = r1_sequence_search(method, base, m_min, m_max, k, has_initial ? &initial : NULL, c, &g, d);
    TRACE("-> status %d", s);
    if (base < 2 || m_min < 0 || m_max < m_min || m_max > 62 || k < 1) {
        CHECK(s == R1_EINVAL);
        return;
    }
    if (method > R1_SEQ_EXHAUSTIVE) {   /* refused, after or before the overflow check */
        CHECK(s == R1_EINVAL || (s == R1_EOVERFLOW && power128(base, m_max) > INT64_MAX));
        return;
    }
    if (power128(base, m_max) > INT64_MAX) {
        CHECK(s == R1_EOVERFLOW);
        return;
    }
    if (s == R1_ECANCELLED) {
        CHECK(c && c[0]);
        return;
    }
    CHECK(s == R1_OK || s == R1_EEMPTY || s == R1_EGCD);
    if (s != R1_OK)
        return;
    CHECK(gcd64(gcd64(g.p, g.q), base) == 1);
    for (int m = m_min; m <= m_max; m++) {
        r1_i64 nm = (r1_i64)power128(base, m);
        if (nm <= (1 << 12))
            CHECK(d[m - m_min] == brute_min_dist_sq(nm, g, 1, 1));
        r1_basis b;
        CHECK(r1_min_dist(&(r1_norm){1, 1, 1, 1}, nm, g, &b) == R1_OK && b.norm1 == d[m - m_min]);
    }
    if (method == R1_SEQ_EXHAUSTIVE) {
        /* no generator in [0, b^M)² has a larger objective */
        r1_i64 top = (r1_i64)power128(base, m_max);
        r1_u128 obj = 0;
        for (int m = m_min; m <= m_max; m++)
            obj += (r1_u128)d[m - m_min] * (r1_u128)power128(base, m_max - m);
        for (r1_i64 a = 0; a < top; a++)
            for (r1_i64 b = 0; b < top; b++) {
                if (gcd64(gcd64(a, b), base) != 1)
                    continue;
                r1_u128 o = 0;
                for (int m = m_min; m <= m_max; m++)
                    o += (r1_u128)brute_min_dist_sq((r1_i64)power128(base, m), (r1_vec){a, b}, 1, 1) *
                         (r1_u128)power128(base, m_max - m);
                CHECK(o <= obj);
            }
    }
    r1_i128 d2[64];
    CHECK(r1_sequence_d(base, m_min, m_max, g, d2) == R1_OK);
    for (int m = m_min; m <= m_max; m++)
        CHECK(d2[m - m_min] == d[m - m_min]);
}

/* x / s correctly rounded to double (0 <= x < s < 2^63), decided exactly:
 * of the doubles next to the quotient, the one with the least |m·2^e·s − x|
 * (computed in int128 as |m·s − x·2^−e|), ties to an even mantissa. */
REFERENCE static double exact_ratio(r1_i64 x, r1_i64 s)
{
    if (x == 0)
        return 0.0;
    /* both exact as doubles: IEEE division rounds correctly, ties to even */
    if (s <= ((r1_i64)1 << 53))
        return (double)x / (double)s;
    /* a start within one ulp: long double holds x and s exactly (doubles
     * would round both beyond 2^53 and could start several ulps away) */
    double d = (double)((long double)x / (long double)s), best = d;
    double cands[3] = {nextafter(d, 0.0), d, nextafter(d, 2.0)};
    r1_i64 m[3];
    int sh[3], top = 0;
    for (int i = 0; i < 3; i++) {
        int e;
        m[i] = (r1_i64)ldexp(frexp(cands[i], &e), 53);
        sh[i] = 53 - e;   /* cands[i] = m / 2^sh */
        top = sh[i] > top ? sh[i] : top;
    }
    r1_i128 best_err = -1;
    for (int i = 0; i < 3; i++) {
        /* |cands[i]·s − x|·2^top: one scale for all, across a binade edge too */
        r1_i128 err = ((r1_i128)m[i] * s << (top - sh[i])) - ((r1_i128)x << top);
        err = err < 0 ? -err : err;
        if (best_err < 0 || err < best_err || (err == best_err && (m[i] & 1) == 0)) {
            best_err = err;
            best = cands[i];
        }
    }
    return best;
}

/* A block of rows first .. first + rows - 1 equals the same rows of the
 * whole fill; a block past n is refused. */
static void check_point_block(r1_i64 n, r1_vec g, bool f32, const void *whole, r1_i64 first, input *in)
{
    r1_i64 rows = take_range(in, 0, n - first);
    size_t size = f32 ? sizeof(float) : sizeof(double);
    void *block = malloc((size_t)(rows ? rows : 1) * 2 * size);   /* exactly rows: ASan sees overruns */
    r1_status s = f32 ? r1_fill_points_f32(n, g, first, rows, block) : r1_fill_points_f64(n, g, first, rows, block);
    CHECK(s == R1_OK && memcmp(block, (const char *)whole + (size_t)first * 2 * size, (size_t)rows * 2 * size) == 0);
    CHECK((f32 ? r1_fill_points_f32(n, g, first, n - first + 1, block)
               : r1_fill_points_f64(n, g, first, n - first + 1, block)) == R1_EINVAL);
    free(block);
}

static void fuzz_points(input *in)
{
    r1_i64 n = take_i64(in);
    r1_vec g = {take_i64(in), take_i64(in)};
    bool f32 = take_bytes(in, 1) & 1;
    r1_i64 cap = size_cap(1 << 14, 1 << 9);
    if (n > cap)
        n = 1 + n % cap;
    if (n < 1) {
        CHECK(r1_fill_points_f64(n, g, 0, n, NULL) == R1_EINVAL);
        return;
    }
    /* exactly n rows, so ASan sees any write past the end */
    void *buf = malloc((size_t)n * 2 * (f32 ? sizeof(float) : sizeof(double)));
    r1_status s = f32 ? r1_fill_points_f32(n, g, 0, n, buf) : r1_fill_points_f64(n, g, 0, n, buf);
    r1_vec gm = {mod64(g.p, n), mod64(g.q, n)};
    if (!generates(n, gm)) {
        CHECK(s == R1_EGCD);
    } else {
        CHECK(s == R1_OK);
        for (r1_i64 i = 0, xi = 0, yi = 0; i < n; i++, xi = (xi + gm.p) % n, yi = (yi + gm.q) % n) {
            if (f32) {
                const float *f = buf;
                CHECK(f[2 * i] == (float)xi / (float)n && f[2 * i + 1] == (float)yi / (float)n);
            } else {
                const double *f = buf;
                CHECK(f[2 * i] == exact_ratio(xi, n) && f[2 * i + 1] == exact_ratio(yi, n));
            }
        }
        check_point_block(n, g, f32, buf, take_range(in, 0, n), in);
    }
    free(buf);
}

/* Every coordinate is the correctly rounded x / b^M, above 2^53 too. */
static bool close_ratio(double got, r1_i64 x, r1_i128 scale)
{
    return got == exact_ratio(x, (r1_i64)scale);
}

static void fuzz_sequence_points(input *in)
{
    r1_i64 base = take_i64(in), count = take_i64(in);
    r1_vec g = {take_i64(in), take_i64(in)};
    bool f32 = take_bytes(in, 1) & 1;
    r1_i64 cap = size_cap(1 << 13, 1 << 8);
    if (count > cap)
        count = count % cap;
    if (base < 2 || count < 0) {
        CHECK(r1_fill_sequence_points(base, g, 0, count, NULL, NULL) == R1_EINVAL);
        return;
    }
    TRACE("sequence_points base=%lld count=%lld g=(%lld,%lld) f32=%d", (long long)base, (long long)count,
          (long long)g.p, (long long)g.q, f32);
    size_t items = (size_t)(count ? count : 1) * 2;
    double *b64 = f32 ? NULL : malloc(items * sizeof(double));
    float *b32 = f32 ? malloc(items * sizeof(float)) : NULL;
    r1_status s = r1_fill_sequence_points(base, g, 0, count, b64, b32);
    /* M digits: the smallest M >= 1 with b^M >= count */
    r1_i128 scale = base;
    int digits = 1;
    while (scale < count) {
        scale *= base;
        digits++;
    }
    if (scale > INT64_MAX) {
        CHECK(s == R1_EOVERFLOW);
    } else if (f32 && scale > (1 << 24)) {
        CHECK(s == R1_EINVAL);
    } else if (gcd64(gcd64(g.p, g.q), base) != 1) {
        CHECK(s == R1_EGCD);
    } else {
        CHECK(s == R1_OK);
        r1_i64 gp = mod64(g.p, (r1_i64)scale), gq = mod64(g.q, (r1_i64)scale);
        for (r1_i64 i = 0; i < count; i++) {
            r1_i128 rev = 0, rest = i;   /* rev_M(i): the M digits of i reversed */
            for (int j = 0; j < digits; j++) {
                rev = rev * base + rest % base;
                rest /= base;
            }
            r1_i64 x = (r1_i64)((rev * gp) % scale), y = (r1_i64)((rev * gq) % scale);
            if (f32)
                CHECK(b32[2 * i] == (float)x / (float)scale && b32[2 * i + 1] == (float)y / (float)scale);
            else
                CHECK(close_ratio(b64[2 * i], x, scale) && close_ratio(b64[2 * i + 1], y, scale));
        }
        /* a block, with its own (smaller) M where first + rows < count: the same rows */
        r1_i64 first = take_range(in, 0, count), rows = take_range(in, 0, count - first);
        size_t size = f32 ? sizeof(float) : sizeof(double);
        void *block = malloc((size_t)(rows ? rows : 1) * 2 * size);
        s = r1_fill_sequence_points(base, g, first, rows, f32 ? NULL : block, f32 ? block : NULL);
        const void *whole = f32 ? (const void *)b32 : (const void *)b64;
        CHECK(s == R1_OK && memcmp(block, (const char *)whole + (size_t)first * 2 * size, (size_t)rows * 2 * size) == 0);
        free(block);
    }
    free(b64);
    free(b32);
}

static void fuzz_sequence_d(input *in)
{
    r1_i64 base = take_i64(in);
    int m_min = (int)take_range(in, 0, 62), m_max = (int)take_range(in, 0, 62);
    r1_vec g = {take_i64(in), take_i64(in)};
    if (m_max < m_min || base < 2)
        return;
    r1_i128 d[64];
    r1_status s = r1_sequence_d(base, m_min, m_max, g, d);
    if (gcd64(gcd64(g.p, g.q), base) != 1) {
        CHECK(s == R1_EGCD);
        return;
    }
    if (power128(base, m_max) > INT64_MAX) {
        CHECK(s == R1_EOVERFLOW);
        return;
    }
    CHECK(s == R1_OK);
    for (int m = m_min; m <= m_max; m++) {
        r1_i64 nm = (r1_i64)power128(base, m);
        if (nm <= (1 << 12))
            CHECK(d[m - m_min] == brute_min_dist_sq(nm, g, 1, 1));
    }
}

/* The dart throw against a replay one dart at a time over every taken dart
 * (brute force), and its refusals against the rules in r1.h.  Coordinates on
 * a quarter grid put darts exactly r apart. */
static double dart_distance(const double *a, const double *b)
{
    double ex = a[0] - b[0], ey = a[1] - b[1], ez = a[2] - b[2];
    double d = ex * ex;
    d = d + ey * ey;
    d = d + ez * ez;
    return sqrt(d);
}

static void fuzz_darts(input *in)
{
    size_t count = (size_t)take_range(in, 0, size_cap(1024, 48));
    size_t visits = (size_t)take_range(in, 0, 2 * (r1_i64)count + 1);
    bool with_first = take_bytes(in, 1) & 1, on_grid = take_bytes(in, 1) & 1;
    double radius = on_grid ? 0.25 * (double)take_range(in, -1, 12) : take_double(in);
    double *xyz = malloc((3 * count + 1) * sizeof *xyz);
    r1_i64 *visit = malloc((visits + 1) * sizeof *visit);
    uint8_t *first = malloc(count + 1), *taken = malloc(count + 1), *expect = calloc(count + 1, 1);
    for (size_t i = 0; i < 3 * count; i++)
        xyz[i] = on_grid ? 0.25 * (double)take_range(in, -8, 8) : take_double(in);
    bool bad_visit = false;
    for (size_t i = 0; i < visits; i++) {
        visit[i] = (take_bytes(in, 1) & 31) == 0 ? take_i64(in)
                   : take_range(in, 0, count ? (r1_i64)count - 1 : 0);
        bad_visit |= visit[i] < 0 || (uint64_t)visit[i] >= count;
    }
    bool *met = calloc(count + 1, 1);
    for (size_t i = 0; i < count; i++) {
        first[i] = with_first && (take_bytes(in, 1) & 3) == 0;
        met[i] = first[i];
    }
    for (size_t i = 0; i < visits && !bad_visit; i++)
        met[visit[i]] = true;
    r1_status s = r1_dart_throw(count, xyz, visit, visits, with_first ? first : NULL, radius, NULL, taken);
    if (bad_visit || !(radius > 0) || !isfinite(radius)) {
        CHECK(s == R1_EINVAL);
        goto done;
    }
    /* refused exactly when a dart met is not finite or spans too many cells */
    double width = 2.0 * radius * (1.0 + 1.0 / (1 << 20)), lo[3], hi[3];
    bool any = false, refuse = false;
    for (size_t i = 0; i < count; i++)
        if (met[i])
            for (int k = 0; k < 3; k++) {
                double v = xyz[3 * i + k];
                refuse |= !isfinite(v);
                lo[k] = any && lo[k] < v ? lo[k] : v;
                hi[k] = any && hi[k] > v ? hi[k] : v;
                any |= k == 2;
            }
    for (int k = 0; k < 3 && any; k++)
        refuse |= !((hi[k] - lo[k]) / width < (1 << 24) - 2);
    CHECK(s == (refuse ? R1_EINVAL : R1_OK));
    if (refuse)
        goto done;
    for (size_t i = 0; i < count; i++)
        expect[i] = with_first && first[i];
    for (size_t i = 0; i < visits; i++) {
        size_t v = (size_t)visit[i];
        if (expect[v])
            continue;
        bool free_here = true;
        for (size_t j = 0; j < count && free_here; j++)
            free_here = !expect[j] || !(dart_distance(&xyz[3 * v], &xyz[3 * j]) < radius);
        expect[v] = free_here;
    }
    CHECK(memcmp(expect, taken, count) == 0);
done:
    free(met);
    free(xyz);
    free(visit);
    free(first);
    free(taken);
    free(expect);
}

/* The UV lookup against brute force: for each query, the first triangle in
 * order whose cell range holds the query's cell and whose barycentric test
 * passes (the test written out again), its barycentrics clipped; and the
 * refusals against the rules in r1.h.  UVs on a 1/8 grid put queries on
 * corners and edges. */
static void fuzz_uv_locate(input *in)
{
    size_t triangles = (size_t)take_range(in, 0, size_cap(300, 24));
    size_t queries = (size_t)take_range(in, 0, size_cap(600, 48));
    r1_i64 side_u = take_range(in, 0, 9), side_v = take_range(in, 0, 9);    /* 0: refused */
    bool on_grid = take_bytes(in, 1) & 1;
    double tolerance = (take_bytes(in, 1) & 7) == 0 ? take_double(in) : 1e-9;
    double frame[4] = {-0.1, -0.1, (double)(side_u > 0 ? side_u : 1) / 1.2, (double)(side_v > 0 ? side_v : 1) / 1.2};
    double *params = malloc((6 * triangles + 1) * sizeof *params), *uv = malloc((2 * queries + 1) * sizeof *uv);
    double *bary = malloc((3 * queries + 1) * sizeof *bary);
    r1_i64 *cells = malloc((4 * triangles + 1) * sizeof *cells), *found = malloc((queries + 1) * sizeof *found);
    bool bad_cells = false;
    for (size_t t = 0; t < triangles; t++) {
        for (int k = 0; k < 6; k++)
            params[6 * t + k] = on_grid ? 0.125 * (double)take_range(in, -16, 16) : take_double(in);
        r1_i64 *c = cells + 4 * t, su = side_u > 0 ? side_u : 1, sv = side_v > 0 ? side_v : 1;
        if ((take_bytes(in, 1) & 31) == 0) {     /* now and then a range that may leave the grid */
            c[0] = take_range(in, -1, 9), c[1] = take_range(in, -1, 9);
            c[2] = c[0] + take_range(in, -1, 3), c[3] = c[1] + take_range(in, -1, 3);
        } else {
            c[0] = take_range(in, 0, su - 1), c[1] = take_range(in, 0, sv - 1);
            c[2] = c[0] + take_range(in, 0, su - 1 - c[0]), c[3] = c[1] + take_range(in, 0, sv - 1 - c[1]);
        }
        bad_cells |= c[0] < 0 || c[1] < 0 || c[0] > c[2] || c[1] > c[3] || c[2] >= side_u || c[3] >= side_v;
    }
    for (size_t i = 0; i < 2 * queries; i++)
        uv[i] = on_grid ? 0.125 * (double)take_range(in, -2, 10) : take_double(in);
    r1_status s = r1_uv_locate(triangles, params, cells, side_u, side_v, frame, queries, uv, tolerance, found, bary);
    if (side_u < 1 || side_v < 1 || bad_cells || !(tolerance >= 0) || !isfinite(tolerance)) {
        CHECK(s == R1_EINVAL);
        goto done;
    }
    CHECK(s == R1_OK);
    for (size_t i = 0; i < queries; i++) {
        double u = uv[2 * i], v = uv[2 * i + 1];
        double cu = floor((u - frame[0]) * frame[2]), cv = floor((v - frame[1]) * frame[3]);
        r1_i64 want = -1;
        double b1 = 0, b2 = 0;
        bool in_grid = cu >= 0 && cu < (double)side_u && cv >= 0 && cv < (double)side_v;
        for (size_t t = 0; t < triangles && in_grid && want < 0; t++) {
            const r1_i64 *c = cells + 4 * t;
            if (!(c[0] <= cu && cu <= c[2] && c[1] <= cv && cv <= c[3]))
                continue;
            const double *p = params + 6 * t;
            double du = u - p[0], dv = v - p[1];
            double x = p[2] * du, y = p[4] * du;
            x = x + p[3] * dv;
            y = y + p[5] * dv;
            if (x >= -tolerance && y >= -tolerance && x + y <= 1.0 + tolerance)
                want = (r1_i64)t, b1 = x, b2 = y;
        }
        CHECK(found[i] == want);
        if (want >= 0) {
            b1 = b1 < 0 ? 0 : b1;
            b2 = b2 < 0 ? 0 : b2;
            double b0 = 1.0 - b1 - b2;
            b0 = b0 < 0 ? 0 : b0;
            double total = b0 + b1 + b2;
            CHECK(bary[3 * i] == b0 / total && bary[3 * i + 1] == b1 / total && bary[3 * i + 2] == b2 / total);
        }
    }
done:
    free(params);
    free(uv);
    free(bary);
    free(cells);
    free(found);
}

/* The Z-order curve against its definition: a permutation, codes built bit by
 * bit (not by the shifts of spatial_order.c) non-decreasing along it, ties by
 * index; and its refusals. */
static void fuzz_spatial_order(input *in)
{
    size_t count = (size_t)take_range(in, 0, size_cap(500, 40));
    int bits = (int)take_range(in, 0, 22);                  /* 0 and 22: refused */
    bool on_grid = take_bytes(in, 1) & 1;
    double *xyz = malloc((3 * count + 1) * sizeof *xyz);
    r1_i64 *order = malloc((count + 1) * sizeof *order);
    uint64_t *code = malloc((count + 1) * sizeof *code);
    bool *seen = calloc(count + 1, 1);
    bool finite = true;
    for (size_t i = 0; i < 3 * count; i++) {
        xyz[i] = on_grid ? 0.125 * (double)take_range(in, -8, 8) : take_double(in);
        finite &= isfinite(xyz[i]) != 0;
    }
    double lo[3], hi[3];
    for (int a = 0; a < 3; a++) {
        lo[a] = INFINITY, hi[a] = -INFINITY;
        for (size_t i = 0; i < count; i++) {
            lo[a] = fmin(lo[a], xyz[3 * i + a]);
            hi[a] = fmax(hi[a], xyz[3 * i + a]);
        }
        finite &= count == 0 || isfinite(hi[a] - lo[a]) != 0;
    }
    r1_status s = r1_spatial_order(count, xyz, bits, order);
    if (bits < 1 || bits > 21 || !finite) {
        CHECK(s == R1_EINVAL);
        goto done;
    }
    CHECK(s == R1_OK);
    for (size_t i = 0; i < count; i++) {
        code[i] = 0;
        for (int a = 0; a < 3; a++) {
            double extent = hi[a] > lo[a] ? hi[a] - lo[a] : 1.0;
            uint64_t cell = (uint64_t)floor((xyz[3 * i + a] - lo[a]) / extent * (double)((1 << bits) - 1));
            CHECK(cell < ((uint64_t)1 << bits));
            for (int b = 0; b < bits; b++)
                code[i] |= ((cell >> b) & 1) << (3 * b + a);
        }
    }
    for (size_t k = 0; k < count; k++) {
        CHECK(order[k] >= 0 && (size_t)order[k] < count && !seen[order[k]]);
        seen[order[k]] = true;
        if (k > 0) {
            uint64_t before = code[order[k - 1]], now = code[order[k]];
            CHECK(before < now || (before == now && order[k - 1] < order[k]));
        }
    }
done:
    free(xyz);
    free(order);
    free(code);
    free(seen);
}

/* The direct Area map against a linear scan of the running areas and the
 * map's formulas; and its refusals. */
static void fuzz_area_place(input *in)
{
    size_t triangles = (size_t)(take_bytes(in, 1) % (size_cap(200, 24) + 1));      /* 0: refused */
    size_t count = (size_t)(take_bytes(in, 1) % (size_cap(400, 40) + 1));
    bool on_grid = take_bytes(in, 1) & 1;
    double *area = malloc((triangles + 1) * sizeof *area), *cumulative = malloc((triangles + 1) * sizeof *cumulative);
    double *corners = malloc((9 * triangles + 1) * sizeof *corners), *points = malloc((2 * count + 1) * sizeof *points);
    double *bary = malloc((3 * count + 1) * sizeof *bary), *xyz = malloc((3 * count + 1) * sizeof *xyz);
    r1_i64 *order = malloc((triangles + 1) * sizeof *order), *triangle = malloc((count + 1) * sizeof *triangle);
    double sum = 0.0;
    size_t last = triangles;
    bool bad_order = false;
    for (size_t k = 0; k < triangles; k++) {
        area[k] = on_grid ? 0.25 * (double)(take_bytes(in, 1) % 9) : fabs(take_double(in));
        if (!isfinite(area[k]) || area[k] > 1e100)
            area[k] = 1.0;
        sum += area[k];
        cumulative[k] = sum;
        if (area[k] > 0)
            last = k;
        order[k] = (take_bytes(in, 1) & 63) == 0 ? take_range(in, -1, (r1_i64)triangles) : (r1_i64)k;
        bad_order |= order[k] < 0 || (size_t)order[k] >= triangles;
    }
    if ((take_bytes(in, 1) & 15) == 0)
        last = (size_t)take_range(in, 0, (r1_i64)triangles + 1);
    /* one byte a value on the grid, so that short inputs reach the points: areas in
     * quarters and points in 64ths put targets exactly on the running sums */
    for (size_t i = 0; i < 2 * count; i++)
        points[i] = on_grid ? (double)(take_bytes(in, 1) % 64) / 64.0 : (double)take_bytes(in, 4) / 4294967296.0;
    for (size_t i = 0; i < 9 * triangles; i++)
        corners[i] = 0.125 * (double)((int)take_bytes(in, 1) - 128);
    r1_status s = r1_area_place(triangles, cumulative, area, order, last, corners, count, points, triangle, bary, xyz);
    if (triangles == 0 || last >= triangles || !(area[last] > 0) || bad_order) {
        CHECK(s == R1_EINVAL);
        goto done;
    }
    CHECK(s == R1_OK);
    for (size_t i = 0; i < count; i++) {
        double target = points[2 * i] * cumulative[triangles - 1], y = points[2 * i + 1];
        size_t k = 0;
        while (k < triangles && !(cumulative[k] > target))
            k++;
        k = k < last ? k : last;
        CHECK(area[k] > 0 && triangle[i] == order[k]);
        double u = (target - (k > 0 ? cumulative[k - 1] : 0.0)) / area[k];
        u = fmin(fmax(u, 0.0), nextafter(1.0, 0.0));
        double b0 = y > u ? 0.5 * u : u - 0.5 * y, b1 = y > u ? y - 0.5 * u : 0.5 * y, b2 = 1.0 - b0 - b1;
        CHECK(bary[3 * i] == b0 && bary[3 * i + 1] == b1 && bary[3 * i + 2] == b2);
        CHECK(b0 >= 0 && b1 >= 0 && b2 >= -1e-15);
        for (int a = 0; a < 3; a++) {
            const double *c = corners + 9 * k;
            double want = b0 * c[a] + b1 * c[3 + a];
            CHECK(xyz[3 * i + a] == want + b2 * c[6 + a]);
        }
    }
done:
    free(area);
    free(cumulative);
    free(corners);
    free(points);
    free(bary);
    free(xyz);
    free(order);
    free(triangle);
}

static void fuzz_fold_key(input *in)
{
    r1_vec v = {take_i64(in), take_i64(in)};
    int fold = (int)take_range(in, 0, 2);
    if (v.p == INT64_MIN || v.q == INT64_MIN)
        return;   /* |INT64_MIN| has no int64 value: the searches never fold it */
    r1_vec f = r1_fold(v, fold);
    if (fold == 0)
        CHECK((f.p == v.p && f.q == v.q) || (f.p == -v.p && f.q == -v.q));
    else
        CHECK(f.p >= 0 && f.q >= 0 && (fold == 1 || f.q <= f.p));
    r1_key a = {take_i64(in), v}, b = {take_i64(in), f};
    CHECK(!(r1_key_less(&a, &b) && r1_key_less(&b, &a)));
    CHECK(!r1_key_less(&a, &a));
}

/* The exact search's fast shells (exact_fast.c): on a band of rows at any
 * n and depth, every candidate the plain code accepts passes the window
 * test; and the search gives the plain scan's answer for any thread count. */
static void fuzz_exact_fast(input *in)
{
    r1_i64 n = take_range(in, 1, INT64_MAX - 1);
    if (take_bytes(in, 1) < 64)
        n = 1 + n % (1 << 20);
    r1_i128 bound = r1_hexagonal_bound_sq(n, 1, 1);
    r1_i64 radius = (r1_i64)r1_isqrt((r1_u128)bound);
    r1_i128 depth = take_bytes(in, 1) < 128 ? take_range(in, 0, 64) * (r1_i128)radius
                                           : (r1_i128)take_range(in, 0, INT64_MAX / 2) % (bound + 1);
    r1_i128 hi = bound - depth, lo = hi - take_range(in, 0, 4) * (r1_i128)radius;
    if (hi < 1)
        return;
    uint64_t first = (uint64_t)r1_isqrt((r1_u128)(lo > 0 ? lo : 0) / 2);
    first += (uint64_t)take_range(in, 0, radius / 4 + 1);
    r1_i64 candidates, passed, accepted, missed;
    CHECK(r1_exact_shell_check(n, lo, hi, first, 64, &candidates, &passed, &accepted, &missed) == R1_OK);
    CHECK(missed == 0 && accepted <= passed && passed <= candidates);
    if (n <= (1 << 16)) {
        r1_norm w;
        r1_norm_init(&w, 1, 1);
        r1_result fast, plain;
        CHECK(r1_search_ex(R1_EXACT, n, 0, &w, (int)take_range(in, 1, 4), false, NULL, &fast) == R1_OK);
        CHECK(r1_search_ex(R1_EXACT, n, 0, &w, 1, true, NULL, &plain) == R1_OK);
        CHECK(fast.min_dist_sq == plain.min_dist_sq && fast.g.p == plain.g.p && fast.g.q == plain.g.q);
    }
}

/* The batch entry points equal the single calls item by item:
 * search_many taken as it comes (now and then given up part way, as
 * module.c does when a record cannot be made), and min_dist_many with one
 * n or one per item.  Bad n (<= 0) and bad generators come now and then. */
enum { BATCH_ITEMS = 64 };

static bool same_basis(const r1_basis *b, r1_i64 hi, uint64_t lo, const r1_i64 *row)
{
    return (r1_i64)(b->norm1 >> 64) == hi && (uint64_t)b->norm1 == lo && b->b1.p == row[0] &&
           b->b1.q == row[1] && b->b2.p == row[2] && b->b2.q == row[3];
}

static void fuzz_batch(input *in)
{
    static r1_i64 ns[BATCH_ITEMS], g[2 * BATCH_ITEMS], g_out[2 * BATCH_ITEMS], hi[BATCH_ITEMS],
        basis[4 * BATCH_ITEMS];
    static uint64_t lo[BATCH_ITEMS];
    static double seconds[BATCH_ITEMS];
    size_t count = (size_t)take_range(in, 0, size_cap(BATCH_ITEMS, 8));
    r1_method method = (r1_method)take_range(in, 0, 3);
    r1_i64 k = take_range(in, 1, 12);
    int threads = (int)take_range(in, 1, 3);
    r1_norm w;
    bool narrow = take_bytes(in, 1) < 200 || !large;   /* aspects 1..4 */
    if (!take_norm(in, &w, narrow))
        return;
    r1_i64 cap = method == R1_EXACT ? size_cap(1 << 13, 1 << 9) : method == R1_EXHAUSTIVE ? size_cap(1 << 6, 1 << 4)
                                                                 : size_cap(1 << 10, 1 << 7);
    if (!narrow && cap > (1 << 8))
        cap = 1 << 8;   /* a wide aspect: the search's rows grow with it */
    /* the items from a seeded xorshift (an input is at most 128 bytes), one
     * in 64 a bad n, generators sometimes the input's own edge values */
    uint64_t x = take_bytes(in, 8) | 1;
    for (size_t i = 0; i < count; i++) {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        ns[i] = x >> 58 == 0 ? -(r1_i64)(x % 3) : 1 + (r1_i64)(x % (uint64_t)cap);
        bool edge = (x >> 20 & 7) == 0;
        g[2 * i] = edge ? take_i64(in) : (r1_i64)(x >> 32 & 0xffff) - 0x8000;
        g[2 * i + 1] = edge ? take_i64(in) : (r1_i64)(x & 0xffff);
    }
    r1_i64 block[3];
    r1_control c = control_for(in, block);
    bool give_up = take_bytes(in, 1) < 64;
    size_t give_up_at = (size_t)take_range(in, 0, (r1_i64)count);

    /* the single calls: the first failure and its status */
    static r1_result single[BATCH_ITEMS];
    size_t first_bad = count;
    r1_status bad_status = R1_OK;
    for (size_t i = 0; i < count && first_bad == count; i++) {
        r1_status s = r1_search(method, ns[i], k, &w, NULL, &single[i]);
        if (s != R1_OK) {
            first_bad = i;
            bad_status = s;
        }
    }
    r1_batch *b;
    r1_status s = r1_search_many_start(method, ns, count, k, &w, threads, c, g_out, hi, lo, basis, seconds, &b);
    if (s != R1_OK) {
        CHECK(s == R1_ECANCELLED ? c && c[0] : s == R1_EOVERFLOW || s == R1_ENOMEM);
        return;
    }
    size_t ready = r1_batch_wait(b, give_up ? give_up_at : count);
    if (give_up)
        r1_batch_stop(b);
    size_t failed = 0;
    s = r1_batch_finish(b, &failed);
    size_t done = ready;    /* the items known to be done: the prefix waited for ... */
    if (s == R1_ECANCELLED) {
        CHECK(c && c[0]);
    } else if (s != R1_OK) {
        CHECK(s == bad_status && failed == first_bad);   /* ... or every item before the first failure */
        done = failed;
    } else if (!give_up) {
        CHECK(first_bad == count && ready == count);
    }
    for (size_t i = 0; i < done && i < first_bad; i++) {
        const r1_result r = single[i];
        CHECK(r.g.p == g_out[2 * i] && r.g.q == g_out[2 * i + 1] && same_basis(&r.basis, hi[i], lo[i], basis + 4 * i));
        CHECK(seconds[i] >= 0.0);
    }

    /* min_dist_many: one n for every generator, or one n per generator */
    size_t n_count = take_bytes(in, 1) < 128 && count ? 1 : count;
    c = control_for(in, block);
    s = r1_min_dist_many(&w, ns, n_count, g, count, threads, c, hi, lo, basis, &failed);
    if (s == R1_ECANCELLED) {
        CHECK(c && c[0]);
        return;
    }
    size_t want_failed = count;
    r1_status want = R1_OK;
    for (size_t i = 0; i < count; i++) {
        r1_basis one;
        r1_status t = r1_min_dist(&w, ns[n_count == 1 ? 0 : i], (r1_vec){g[2 * i], g[2 * i + 1]}, &one);
        if (t != R1_OK) {
            want_failed = i;
            want = t;
            break;
        }
        CHECK(same_basis(&one, hi[i], lo[i], basis + 4 * i));
    }
    CHECK(s == want && (s == R1_OK || failed == want_failed));
}

/* The tiled spread's points inside triangles (tile_place.c): the count of every
 * triangle equals a scan of its whole coefficient box with the same barycentric test
 * (the row spans never miss a point the test takes), the points written are those,
 * triangle by triangle, on their triangles; refusals for a chart out of range, a bad
 * tolerance, a non-finite input, an output of the wrong length. */
static size_t box_scan(const double *corners, const double *frame, const double *inverse, double tolerance,
                       double *cells)
{
    double c[3][2];
    for (int k = 0; k < 3; k++) {
        const double *x = corners + 3 * k;
        double u = x[0] * frame[0] + x[1] * frame[1] + x[2] * frame[2];
        double v = x[0] * frame[3] + x[1] * frame[4] + x[2] * frame[5];
        c[k][0] = inverse[0] * u + inverse[1] * v;
        c[k][1] = inverse[2] * u + inverse[3] * v;
    }
    double e1a = c[1][0] - c[0][0], e1b = c[1][1] - c[0][1], e2a = c[2][0] - c[0][0], e2b = c[2][1] - c[0][1];
    double det = e1a * e2b - e1b * e2a;
    double extent = fmax(fmax(fabs(e1a), fabs(e1b)), fmax(fabs(e2a), fabs(e2b)));
    if (fabs(det) <= 1e-9 * extent * extent)      /* a sliver, which the contract gives no points */
        return 0;
    double inv = 1.0 / det, box[2][2];
    /* the box of the triangle grown by the tolerance: a barycentric of -t moves a point
     * at most 2t of the triangle's extent past it on each axis */
    for (int j = 0; j < 2; j++) {
        double lo = fmin(c[0][j], fmin(c[1][j], c[2][j])), hi = fmax(c[0][j], fmax(c[1][j], c[2][j]));
        box[j][0] = floor(lo - 2 * tolerance * (hi - lo)) - 2, box[j][1] = ceil(hi + 2 * tolerance * (hi - lo)) + 2;
    }
    double a0 = box[0][0], a1 = box[0][1], b0 = box[1][0], b1 = box[1][1];
    size_t found = 0;
    *cells = (a1 - a0 + 1) * (b1 - b0 + 1);
    if (!(*cells <= 1e6))                /* too many to scan (and to walk, for the core) */
        return 0;
    for (double b = b0; b <= b1; b += 1.0)
        for (double a = a0; a <= a1; a += 1.0) {
            double da = a - c[0][0], db = b - c[0][1];
            double w1 = (da * (c[2][1] - c[0][1]) - db * (c[2][0] - c[0][0])) * inv;
            double w2 = ((c[1][0] - c[0][0]) * db - (c[1][1] - c[0][1]) * da) * inv;
            double w0 = 1.0 - w1 - w2;
            found += w0 >= -tolerance && w1 >= -tolerance && w2 >= -tolerance;
        }
    return found;
}

static void fuzz_tile_place(input *in)
{
    size_t triangles = (size_t)(take_bytes(in, 1) % (size_cap(60, 12) + 1));
    size_t charts = 1 + (size_t)(take_bytes(in, 1) % 3);
    bool on_grid = take_bytes(in, 1) & 1;
    double frames[18], inverse[4];
    for (size_t k = 0; k < 6 * charts; k++)
        frames[k] = on_grid ? 0.5 * (double)((int)(take_bytes(in, 1) % 5) - 2) : take_double(in);
    /* one byte a value on the grid: corners in eighths and a dyadic inverse put points
     * exactly on edges and corners */
    for (int k = 0; k < 4; k++)
        inverse[k] = on_grid ? (double)((int)(take_bytes(in, 1) % 9) - 4) : take_double(in);
    double tolerance = (take_bytes(in, 1) & 31) == 0 ? take_double(in) : 1e-9;
    double *corners = malloc((9 * triangles + 1) * sizeof *corners);
    r1_i64 *chart = malloc((triangles + 1) * sizeof *chart), *counts = malloc((triangles + 1) * sizeof *counts);
    bool bad = !(tolerance >= 0.0 && tolerance < 1.0);
    for (int k = 0; k < 4; k++)
        bad |= !isfinite(inverse[k]);
    for (size_t t = 0; t < triangles; t++) {
        chart[t] = (take_bytes(in, 1) & 63) == 0 ? take_range(in, -1, (r1_i64)charts) : (r1_i64)(t % charts);
        bool in_range = chart[t] >= 0 && (size_t)chart[t] < charts;
        bad |= !in_range;
        for (int k = 0; k < 9; k++) {
            corners[9 * t + k] = 0.125 * (double)((int)take_bytes(in, 1) - 128);
            if (!on_grid && (take_bytes(in, 1) & 127) == 0)
                corners[9 * t + k] = take_double(in);
            bad |= !isfinite(corners[9 * t + k]);
        }
        for (int k = 0; in_range && k < 6; k++)
            bad |= !isfinite(frames[6 * chart[t] + k]);
    }
    /* the lattice points each triangle holds, by a scan of its whole box: inputs whose
     * boxes are too large to scan (a fine lattice on large corners) are not run */
    size_t *want = malloc((triangles + 1) * sizeof *want);
    for (size_t t = 0; t < triangles && !bad; t++) {
        double cells;
        want[t] = box_scan(corners + 9 * t, frames + 6 * chart[t], inverse, tolerance, &cells);
        if (!(cells <= 1e6)) {
            free(want);
            goto done;
        }
    }
    r1_status s = r1_tile_place(triangles, corners, chart, charts, frames, inverse, tolerance, 0, counts, 0, NULL,
                                NULL, NULL);
    if (bad) {
        free(want);
        CHECK(s == R1_EINVAL);
        goto done;
    }
    /* off the grid a projection can overflow, or a triangle span too many lattice steps */
    CHECK(s == R1_OK || (!on_grid && s == R1_EINVAL));
    size_t total = 0;
    for (size_t t = 0; t < triangles && s == R1_OK; t++) {
        CHECK((size_t)counts[t] == want[t]);
        total += (size_t)counts[t];
    }
    free(want);
    if (s != R1_OK)
        goto done;
    r1_i64 *triangle = malloc((total + 1) * sizeof *triangle);
    double *bary = malloc((3 * total + 1) * sizeof *bary), *xyz = malloc((3 * total + 1) * sizeof *xyz);
    r1_i64 first = (r1_i64)(take_bytes(in, 1) % 5);
    CHECK(r1_tile_place(triangles, corners, chart, charts, frames, inverse, tolerance, first, NULL, total + 1,
                        triangle, bary, xyz) == R1_EINVAL);
    if (total > 0)
        CHECK(r1_tile_place(triangles, corners, chart, charts, frames, inverse, tolerance, first, NULL, total - 1,
                            triangle, bary, xyz) == R1_EINVAL);
    CHECK(r1_tile_place(triangles, corners, chart, charts, frames, inverse, tolerance, first, NULL, total, triangle,
                        bary, xyz) == R1_OK);
    size_t i = 0;
    for (size_t t = 0; t < triangles; t++)
        for (r1_i64 k = 0; k < counts[t]; k++, i++) {
            CHECK(triangle[i] == first + (r1_i64)t);
            const double *w = bary + 3 * i, *c = corners + 9 * t;
            CHECK(w[0] >= 0 && w[1] >= 0 && w[2] >= 0 && fabs(w[0] + w[1] + w[2] - 1.0) < 1e-12);
            for (int a = 0; a < 3; a++)
                CHECK(xyz[3 * i + a] == w[0] * c[a] + w[1] * c[3 + a] + w[2] * c[6 + a]);
        }
    free(triangle);
    free(bary);
    free(xyz);
done:
    free(corners);
    free(chart);
    free(counts);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    input in = {data, size};
    large = input_is_large(data, size);
    TRACE("entry %d, %s input", size ? data[0] : 0, large ? "large" : "small");
    uint64_t entry = take_bytes(&in, 1);
    /* bytes 249..255: entries added later, on bytes no older seed uses, so the seeds
     * keep their entry points */
    static void (*const added[])(input *) = {fuzz_tile_place, fuzz_spatial_order, fuzz_area_place, fuzz_uv_locate,
                                             fuzz_darts, fuzz_batch, fuzz_exact_fast};
    if (entry >= 249) {
        added[entry - 249](&in);
        return 0;
    }
    switch (entry % 15) {
    case 0: fuzz_arithmetic(&in); break;
    case 1: fuzz_hexagonal(&in); break;
    case 2: fuzz_min_dist(&in); break;
    case 3: fuzz_reduce(&in); break;
    case 4: fuzz_lattices_with_shortest(&in); break;
    case 5: fuzz_shortest_generator(&in); break;
    case 6: fuzz_region(&in); break;
    case 7: fuzz_search(&in); break;
    case 8: fuzz_anisotropic(&in); break;
    case 9: fuzz_sequence(&in); break;
    case 10: fuzz_points(&in); break;
    case 11: fuzz_sequence_points(&in); break;
    case 12: fuzz_sequence_d(&in); break;
    case 13: fuzz_norms(&in); break;
    default: fuzz_fold_key(&in); break;
    }
    return 0;
}
