/* Integer vectors by norm, and the lattices that have a given vector as
 * their shortest (docs/exact-search.md#lattices-with-a-given-shortest-vector): the building blocks of the exact, ring,
 * sequence and anisotropic searches. */
#include "r1.h"

r1_i128 r1_max_min_dist_sq(const r1_norm *w, r1_i64 n)
{
    /* (n, 0) and (0, n) lie in every lattice, so λ1² <= min(X²n², Y²n²). */
    r1_i128 best = r1_hexagonal_bound_sq(n, w->x, w->y), side;
    if (r1_norm_sq(w, (r1_vec){n, 0}, &side) && side < best)
        best = side;
    if (r1_norm_sq(w, (r1_vec){0, n}, &side) && side < best)
        best = side;
    return best;
}

/* smallest v >= 0 with v² >= m (m may be <= 0) */
static r1_i64 ceil_sqrt(r1_i128 m)
{
    if (m <= 0)
        return 0;
    return (r1_i64)r1_isqrt((r1_u128)(m - 1)) + 1;
}

static r1_i128 ceil_div(r1_i128 a, r1_i128 b)   /* b > 0 */
{
    return a <= 0 ? -((-a) / b) : (a + b - 1) / b;
}

/* Largest v >= 0 with wv·v² <= room (room >= 0), from the row before's,
 * which is no smaller: a step or two down, or a root when it moved far. */
static r1_i64 top_column(r1_i128 room, r1_i128 wv, r1_i64 before)
{
    for (int step = 0; step < 8; step++, before--)
        if (wv * before * before <= room)
            return before;
    return (r1_i64)r1_isqrt((r1_u128)(room / wv));
}

/* Smallest v >= 0 with wv·v² >= need, from the row before's, no smaller. */
static r1_i64 low_column(r1_i128 need, r1_i128 wv, r1_i64 before)
{
    if (need <= 0)
        return 0;
    for (int step = 0; step < 8 && before > 0; step++, before--)
        if (wv * (before - 1) * (before - 1) < need)
            return before;
    return ceil_sqrt(ceil_div(need, wv));
}

/* Rows over the coordinate of the larger weight (fewer rows).  A row's
 * columns run between bounds that only fall as the row grows, so they are
 * stepped from the row before's: no 128-bit division or root per row, which
 * is most of the time where the ring is thin (a single norm: rows, no
 * points). */
r1_status r1_visit_region(const r1_norm *w, r1_i128 lo, r1_i128 hi, int fold,
                          r1_row_visitor row, r1_point_visitor visit, void *ctx)
{
    if (lo < 1)
        lo = 1;
    if (hi < lo)
        return R1_OK;
    bool rows_p = w->x2 >= w->y2;
    r1_i128 wu = rows_p ? w->x2 : w->y2, wv = rows_p ? w->y2 : w->x2;
    r1_i64 umax = (r1_i64)r1_isqrt((r1_u128)(hi / wu));
    /* in the octant p >= q, so p² >= ‖v‖²/2 >= lo/2: skip the empty rows */
    r1_i64 umin = fold == 2 ? ceil_sqrt(ceil_div(lo, 2 * wu)) : 0;
    if (umin > umax)
        return R1_OK;
    r1_i128 first = wu * umin * umin;
    r1_i64 top = (r1_i64)r1_isqrt((r1_u128)((hi - first) / wv));
    r1_i64 low = ceil_sqrt(ceil_div(lo - first, wv));
    for (r1_i64 u = umin; u <= umax; u++) {
        r1_i128 uu = wu * u * u;
        top = top_column(hi - uu, wv, top);
        low = low_column(lo - uu, wv, low);
        if (row) {
            r1_status s = row(ctx, u);
            if (s != R1_OK)
                return s;
        }
        r1_i64 vmax = fold == 2 && top > u ? u : top;  /* octant 0 <= q <= p (fold 2 needs X == Y, so rows_p) */
        for (r1_i64 v = low; v <= vmax; v++) {
            r1_vec pt = rows_p ? (r1_vec){u, v} : (r1_vec){v, u};
            if (pt.p == 0 && pt.q == 0)
                continue;
            r1_i128 norm = uu + wv * v * v;
            r1_status s = visit(ctx, pt, norm);
            if (s == R1_OK && fold == 0 && pt.p > 0 && pt.q > 0)
                s = visit(ctx, (r1_vec){pt.p, -pt.q}, norm);
            if (s != R1_OK)
                return s;
        }
    }
    return R1_OK;
}

/* The region's share of the elliptic ring lo <= X²p² + Y²q² <= hi, whose area
 * is π·(hi − lo)/(XY): a half plane (fold 0), a quadrant (1) or an octant (2);
 * π as 355/113. */
r1_i64 r1_region_size_estimate(const r1_norm *w, r1_i128 lo, r1_i128 hi, int fold)
{
    if (lo < 1)
        lo = 1;
    if (hi < lo)
        return 0;
    r1_i128 area = (hi - lo) / ((r1_i128)w->x * w->y * (fold == 2 ? 8 : fold == 1 ? 4 : 2));
    r1_i128 size = area / 113 * 355 + area % 113 * 355 / 113 + 1;
    return size > INT64_MAX ? INT64_MAX : (r1_i64)size;
}

/* b2 -= round(<b1,b2>/‖b1‖²)·b1 with checked 128-bit arithmetic. */
static r1_status size_reduce(const r1_norm *w, r1_vec b1, r1_i128 norm1, r1_vec *b2, r1_i128 *norm2)
{
    r1_i128 dot;
    if (!r1_dot(w, b1, *b2, &dot) || !r1_sub_multiple(b2, r1_round_ratio(dot, norm1), b1) ||
        !r1_norm_sq(w, *b2, norm2))
        return R1_EOVERFLOW;
    return R1_OK;
}

r1_status r1_lattices_with_shortest(const r1_norm *w, r1_i64 n, r1_vec b1, r1_i128 norm1,
                                    r1_lattice_visitor visit, void *ctx)
{
    r1_i64 h = r1_gcd(b1.p, b1.q);
    if (h == 0 || n % h != 0)
        return R1_OK;
    r1_i64 p = b1.p / h, q = b1.q / h, big_n = n / h;
    /* Solve p·s − q·r = N with a small solution: s ≡ N·p⁻¹ (mod |q|). */
    r1_i64 r0, s0;
    if (q == 0) {               /* then p = ±1 */
        r0 = 0;
        s0 = p * big_n;
    } else {
        r1_i64 m = q < 0 ? -q : q, inv, unused;
        r1_bezout(r1_mod(p, m), m, &inv, &unused);
        uint64_t inv_m = (uint64_t)r1_mod(inv, m), n_m = (uint64_t)(big_n % m);
        s0 = m < (1LL << 32) ? (r1_i64)(n_m * inv_m % (uint64_t)m)
                             : (r1_i64)((r1_u128)n_m * inv_m % (r1_u128)m);
        r1_i64 pa = p < 0 ? -p : p;
        r0 = pa < (1LL << 31) && m < (1LL << 31) ? (p * s0 - big_n) / q
                                               : (r1_i64)(((r1_i128)p * s0 - big_n) / q);
    }
    for (r1_i64 t = 0; t < h; t++) {
        r1_vec b2 = {r0 + t * p, s0 + t * q};
        if (h != 1 && r1_gcd(r1_gcd(h, b2.p), b2.q) != 1)
            continue;           /* the gcd of all entries must be 1: a rank-1 lattice */
        r1_i128 norm2;
        r1_status s = size_reduce(w, b1, norm1, &b2, &norm2);
        if (s != R1_OK)
            return s;
        if (norm2 < norm1)
            continue;           /* b1 is not a shortest vector of this lattice */
        r1_basis basis = {b1, b2, norm1};
        s = visit(ctx, &basis);
        if (s != R1_OK)
            return s;
    }
    return R1_OK;
}
