/* Hermite normal form, Lagrange–Gauss reduction (64-bit fast path, checked
 * 128-bit otherwise) and the shortest generator used to break ties. */
#include "r1.h"

bool r1_is_generator(r1_vec v, r1_i64 n)
{
    return r1_gcd(r1_gcd(v.p, v.q), n) == 1;
}

r1_status r1_hnf(r1_i64 n, r1_vec g, r1_vec *b1, r1_vec *b2)
{
    if (n < 1)
        return R1_EINVAL;
    r1_i64 g1 = r1_mod(g.p, n), g2 = r1_mod(g.q, n);
    if (r1_gcd(r1_gcd(g1, g2), n) != 1)
        return R1_EGCD;
    r1_i64 u, unused;
    r1_i64 a = r1_bezout(g1, n, &u, &unused);   /* u·g1 ≡ a (mod n) */
    r1_i64 c = n / a;
    r1_i64 b = (r1_i64)(((r1_i128)r1_mod(u, c) * g2) % c);
    *b1 = (r1_vec){a, b};
    *b2 = (r1_vec){0, c};
    return R1_OK;
}

/* All norms stay below 2^60 here, so every product fits int64. */
static void reduce64(r1_i64 x2, r1_i64 y2, r1_vec b1, r1_vec b2, r1_basis *out)
{
    r1_i64 n1 = x2 * b1.p * b1.p + y2 * b1.q * b1.q;
    r1_i64 n2 = x2 * b2.p * b2.p + y2 * b2.q * b2.q;
    if (n1 > n2) {
        r1_vec t = b1; b1 = b2; b2 = t;
        r1_i64 tn = n1; n1 = n2; n2 = tn;
    }
    for (;;) {
        r1_i64 dot = x2 * b1.p * b2.p + y2 * b1.q * b2.q;
        r1_i64 num = 2 * dot + n1, den = 2 * n1;
        r1_i64 mu = num / den - ((num % den) < 0);
        if (mu) {
            b2.p -= mu * b1.p;
            b2.q -= mu * b1.q;
            n2 = x2 * b2.p * b2.p + y2 * b2.q * b2.q;
        }
        if (n2 >= n1)
            break;
        r1_vec t = b1; b1 = b2; b2 = t;
        r1_i64 tn = n1; n1 = n2; n2 = tn;
    }
    out->b1 = b1;
    out->b2 = b2;
    out->norm1 = n1;
}

bool r1_sub_multiple(r1_vec *v, r1_i128 mu, r1_vec b)
{
    r1_i128 p, q;
    if (__builtin_mul_overflow(mu, (r1_i128)b.p, &p) || __builtin_mul_overflow(mu, (r1_i128)b.q, &q))
        return false;
    p = v->p - p;
    q = v->q - q;
    if (p > INT64_MAX || p < -INT64_MAX || q > INT64_MAX || q < -INT64_MAX)
        return false;
    v->p = (r1_i64)p;
    v->q = (r1_i64)q;
    return true;
}

r1_status r1_reduce(const r1_norm *w, r1_vec b1, r1_vec b2, r1_basis *out)
{
    r1_i128 n1, n2, dot;
    if (!r1_norm_sq(w, b1, &n1) || !r1_norm_sq(w, b2, &n2))
        return R1_EOVERFLOW;
    if (n1 == 0 || n2 == 0)
        return R1_EINVAL;
    /* dependent vectors reduce to a zero vector: no lattice basis */
    if ((r1_i128)b1.p * b2.q == (r1_i128)b1.q * b2.p)
        return R1_EINVAL;
    const r1_i128 fast_limit = (r1_i128)1 << 60;
    if (n1 < fast_limit && n2 < fast_limit) {
        reduce64((r1_i64)w->x2, (r1_i64)w->y2, b1, b2, out);
        return R1_OK;
    }
    if (n1 > n2) {
        r1_vec t = b1; b1 = b2; b2 = t;
        r1_i128 tn = n1; n1 = n2; n2 = tn;
    }
    for (;;) {
        if (!r1_dot(w, b1, b2, &dot))
            return R1_EOVERFLOW;
        r1_i128 mu = r1_round_ratio(dot, n1);
        if (mu) {
            if (!r1_sub_multiple(&b2, mu, b1) || !r1_norm_sq(w, b2, &n2))
                return R1_EOVERFLOW;
        }
        if (n2 >= n1)
            break;
        r1_vec t = b1; b1 = b2; b2 = t;
        r1_i128 tn = n1; n1 = n2; n2 = tn;
    }
    out->b1 = b1;
    out->b2 = b2;
    out->norm1 = n1;
    return R1_OK;
}

r1_status r1_min_dist(const r1_norm *w, r1_i64 n, r1_vec g, r1_basis *out)
{
    r1_vec b1, b2;
    r1_status s = r1_hnf(n, g, &b1, &b2);
    return s != R1_OK ? s : r1_reduce(w, b1, b2, out);
}

int r1_fold_for(const r1_norm *w)
{
    return w->x == w->y ? 2 : 1;
}

r1_vec r1_fold(r1_vec v, int fold)
{
    if (fold == 0) {
        if (v.p < 0 || (v.p == 0 && v.q < 0))
            v = (r1_vec){-v.p, -v.q};
        return v;
    }
    v = (r1_vec){v.p < 0 ? -v.p : v.p, v.q < 0 ? -v.q : v.q};
    if (fold == 2 && v.q > v.p)
        v = (r1_vec){v.q, v.p};
    return v;
}

bool r1_key_less(const r1_key *a, const r1_key *b)
{
    if (a->norm != b->norm)
        return a->norm < b->norm;
    if (a->v.p != b->v.p)
        return a->v.p < b->v.p;
    return a->v.q < b->v.q;
}

/* y²·det² > bound·norm1, i.e. row y of the basis lies entirely beyond
 * `bound` (the height of b2 over b1 is det/‖b1‖). */
static bool row_beyond(r1_u128 det, r1_i64 y, r1_i128 bound, r1_i128 norm1)
{
    r1_u128 yd, h1, l1, h2, l2;
    if (__builtin_mul_overflow((r1_u128)y, det, &yd))
        return true;
    r1_mul_wide(yd, yd, &h1, &l1);
    r1_mul_wide((r1_u128)bound, (r1_u128)norm1, &h2, &l2);
    return h1 > h2 || (h1 == h2 && l1 > l2);
}

/* Visit row y·b2 + x·b1 outward from its point nearest the origin (the
 * norm is convex in x) until the norm passes the best key found. */
static r1_status scan_row(const r1_norm *w, r1_i64 n, const r1_basis *bs, r1_i64 y,
                          int fold, r1_key *best, bool *found)
{
    r1_i128 dot, ydot;
    if (!r1_dot(w, bs->b1, bs->b2, &dot) || __builtin_mul_overflow((r1_i128)y, dot, &ydot))
        return R1_EOVERFLOW;
    r1_vec base = {0, 0};
    if (!r1_sub_multiple(&base, -(r1_i128)y, bs->b2) ||
        !r1_sub_multiple(&base, r1_round_ratio(ydot, bs->norm1), bs->b1))
        return R1_EOVERFLOW;
    const r1_i64 max_blind = 1 << 12;   /* steps per side before any generator is known */
    for (int side = 0; side < 2; side++) {
        for (r1_i64 j = side; ; j++) {
            r1_vec v = base;
            r1_key k;
            if (!r1_sub_multiple(&v, side ? j : -j, bs->b1) || !r1_norm_sq(w, v, &k.norm))
                return R1_EOVERFLOW;
            if (*found ? k.norm > best->norm : j > max_blind)
                break;
            if ((v.p != 0 || v.q != 0 || n == 1) && r1_is_generator(v, n)) {
                k.v = r1_fold(v, fold);
                if (!*found || r1_key_less(&k, best)) {
                    *best = k;
                    *found = true;
                }
            }
        }
    }
    return R1_OK;
}

r1_status r1_shortest_generator(const r1_norm *w, r1_i64 n, const r1_basis *bs,
                                int fold, r1_key *out)
{
    /* Rows y·b2 + Z·b1, y >= 0 (row -y is row y negated, and the key
     * ignores the sign).  A row hopeless modulo g0 = gcd(b1, n) is skipped. */
    r1_i64 g0 = r1_gcd(r1_gcd(bs->b1.p, bs->b1.q), n);
    r1_u128 det = (r1_u128)n * (r1_u128)w->x * (r1_u128)w->y;
    bool found = false;
    for (r1_i64 y = 0; y < (1 << 20); y++) {
        if (found && row_beyond(det, y, out->norm, bs->norm1))
            return R1_OK;
        r1_vec yb2 = {0, 0};
        if (!r1_sub_multiple(&yb2, -(r1_i128)y, bs->b2))
            return R1_EOVERFLOW;
        if (r1_gcd(r1_gcd(yb2.p, yb2.q), g0) != 1)
            continue;
        r1_status s = scan_row(w, n, bs, y, fold, out, &found);
        if (s != R1_OK)
            return s;
    }
    return found ? R1_OK : R1_EEMPTY;
}
