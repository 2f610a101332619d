/* MMD rank-1 lattice searches: exact (docs/exact-search.md#shortest-vector-first),
 * the paper's ring rasterization (Section 2.1), Korobov, and exhaustive
 * over every distinct lattice (HNF enumeration, docs/lattices.md#every-distinct-lattice-once). */
#include <math.h>
#include <stdlib.h>

#include "r1.h"

#define POLL_EVERY 0xFFFF

/* The best lattice so far and its tie-break key. */
typedef struct {
    const r1_norm *w;
    r1_i64 n;
    int fold;
    int threads;
    bool reference;
    r1_control control;
    r1_i64 steps;
    bool found;
    r1_i128 best;
    r1_key key;
} best_lattice;

static r1_status offer_lattice(best_lattice *b, const r1_basis *basis)
{
    if (b->found && basis->norm1 < b->best)
        return R1_OK;
    r1_key key;
    r1_status s = r1_shortest_generator(b->w, b->n, basis, b->fold, &key);
    if (s != R1_OK)
        return s;
    if (!b->found || basis->norm1 > b->best || r1_key_less(&key, &b->key)) {
        b->found = true;
        b->best = basis->norm1;
        b->key = key;
    }
    return R1_OK;
}

static bool tick(best_lattice *b)
{
    return (++b->steps & POLL_EVERY) == 0 && r1_poll(b->control, b->steps);
}

static r1_status finish(const best_lattice *b, r1_result *out)
{
    if (!b->found)
        return R1_EEMPTY;
    out->g = b->key.v;
    r1_status s = r1_min_dist(b->w, b->n, out->g, &out->basis);
    out->min_dist_sq = out->basis.norm1;
    return s;
}

/* ---------------------------------------------------------------- exact */
static r1_status exact_lattice(void *ctx, const r1_basis *basis)
{
    return offer_lattice(ctx, basis);
}

static r1_status exact_point(void *ctx, r1_vec v, r1_i128 norm)
{
    best_lattice *b = ctx;
    if (tick(b))
        return R1_ECANCELLED;
    if (b->found && norm < b->best)
        return R1_OK;
    return r1_lattices_with_shortest(b->w, b->n, v, norm, exact_lattice, b);
}

r1_status r1_exact_shell(const r1_norm *w, r1_i64 n, r1_i128 lo, r1_i128 hi, int threads, bool reference,
                         r1_control c, bool *found, r1_i128 *best, r1_key *key)
{
    if (!reference && r1_fast_exact_applies(w, n))
        return r1_exact_shell_fast(w, n, lo, hi, threads, c, found, best, key);
    best_lattice b = {.w = w, .n = n, .fold = r1_fold_for(w), .control = c};
    if (c)
        c[2] = 0;
    r1_status s = r1_visit_region(w, lo, hi, b.fold, NULL, exact_point, &b);
    *found = b.found;
    *best = b.best;
    *key = b.key;
    return s;
}

/* Shells of decreasing norm below the bound; the top shell holding any
 * valid lattice holds the optimum, which lies about one unit of radius
 * below the bound, so the first shell is one unit wide and later ones
 * double. */
static r1_status search_exact(best_lattice *b)
{
    r1_i128 hi = r1_max_min_dist_sq(b->w, b->n);
    r1_i128 width = 2 * (r1_i128)r1_isqrt((r1_u128)hi) + 1;
    while (hi >= 1) {
        r1_i128 lo = hi - width + 1 < 1 ? 1 : hi - width + 1;
        r1_status s = r1_exact_shell(b->w, b->n, lo, hi, b->threads, b->reference, b->control,
                                     &b->found, &b->best, &b->key);
        if (s != R1_OK || b->found)
            return s;
        hi = lo - 1;
        width *= 2;
    }
    return R1_EEMPTY;
}

/* The exact search's answer once its optimum λ1² = norm is known (the
 * batch search finds it): the best lattice having one of vs, every vector of
 * that norm in the search's region, as a shortest vector; plain code only. */
r1_status r1_exact_at_norm(const r1_norm *w, r1_i64 n, r1_i128 norm, const r1_vec *vs, size_t count,
                           r1_result *out)
{
    best_lattice b = {.w = w, .n = n, .fold = r1_fold_for(w)};
    for (size_t i = 0; i < count; i++) {
        r1_status s = r1_lattices_with_shortest(w, n, vs[i], norm, exact_lattice, &b);
        if (s != R1_OK)
            return s;
    }
    if (b.found && b.best != norm)
        return R1_EINVAL;   /* cannot happen: every lattice offered has norm1 = norm */
    return finish(&b, out);
}

/* ---------------------------------------------------------------- ring */
typedef struct {
    best_lattice *b;
    r1_vec g;
    r1_key key;
} ring_best;

static r1_status ring_point(void *ctx, r1_vec v, r1_i128 norm)
{
    ring_best *r = ctx;
    best_lattice *b = r->b;
    if (tick(b))
        return R1_ECANCELLED;
    if (!r1_is_generator(v, b->n))
        return R1_OK;
    r1_basis basis;
    r1_status s = r1_min_dist(b->w, b->n, v, &basis);
    if (s != R1_OK)
        return s;
    r1_key key = {norm, v};
    if (!b->found || basis.norm1 > b->best || (basis.norm1 == b->best && r1_key_less(&key, &r->key))) {
        b->found = true;
        b->best = basis.norm1;
        r->key = key;
    }
    return R1_OK;
}

/* The region between radii nl ± k/2 around the hexagonal radius nl, in
 * double-double (the ring is the paper's heuristic, its members are exact):
 * the same region on every platform, and the oracle's exact one wherever the
 * squared radii are below about 2^95. */
void r1_ring_bounds(const r1_norm *w, r1_i64 n, r1_i64 k, r1_i128 *lo, r1_i128 *hi)
{
    r1_dd area = r1_dd_from_i128((r1_i128)2 * n * w->x * w->y);   /* < 2^104 */
    r1_dd nl = r1_dd_sqrt(r1_dd_div(area, r1_dd_sqrt((r1_dd){3.0, 0.0})));
    r1_dd inner = r1_dd_add(nl, (r1_dd){-k / 2.0, 0.0}), outer = r1_dd_add(nl, (r1_dd){k / 2.0, 0.0});
    *lo = inner.hi <= 0 ? 0 : r1_dd_ceil(r1_dd_mul(inner, inner));
    *hi = r1_dd_floor(r1_dd_mul(outer, outer));
}

static r1_status search_ring(best_lattice *b, r1_i64 k)
{
    r1_i128 lo, hi;
    r1_ring_bounds(b->w, b->n, k, &lo, &hi);
    if (b->control)   /* a wide ring (k far above sqrt(n)) takes long: show how far */
        b->control[2] = r1_region_size_estimate(b->w, lo, hi, b->fold) + 1;
    ring_best r = {.b = b};
    r1_status s = R1_OK;
    if (lo == 0)   /* the zero vector: a generator only of n = 1, which it generates best */
        s = ring_point(&r, (r1_vec){0, 0}, 0);
    if (s == R1_OK)
        s = r1_visit_region(b->w, lo, hi, b->fold, NULL, ring_point, &r);
    if (s != R1_OK)
        return s;
    b->key = r.key;   /* the ring reports the scanned generator itself */
    return R1_OK;
}

/* ---------------------------------------------------------------- korobov */
static r1_status search_korobov(best_lattice *b)
{
    /* a and n - a give mirror images: a <= n/2 suffices. */
    if (b->control)
        b->control[2] = b->n / 2 + 1;
    for (r1_i64 a = 0; a <= b->n / 2; a++) {
        if (tick(b))
            return R1_ECANCELLED;
        r1_basis basis;
        r1_status s = r1_reduce(b->w, (r1_vec){1, a}, (r1_vec){0, b->n}, &basis);
        if (s != R1_OK)
            return s;
        if (!b->found || basis.norm1 > b->best) {
            b->found = true;
            b->best = basis.norm1;
            b->key.v = (r1_vec){1, a};
        }
    }
    return R1_OK;
}

/* ---------------------------------------------------------------- exhaustive */
typedef struct { r1_vec *items; size_t count, capacity; } vec_list;

static bool push(vec_list *l, r1_vec v)
{
    if (l->count == l->capacity) {
        size_t cap = l->capacity ? 2 * l->capacity : 64;
        r1_vec *items = realloc(l->items, cap * sizeof *items);
        if (!items)
            return false;
        l->items = items;
        l->capacity = cap;
    }
    l->items[l->count++] = v;
    return true;
}

/* Every lattice is one HNF basis (a, b), (0, c) with a·c = n, 0 <= b < c,
 * gcd(a, b, c) = 1; (a, b) and (a, c - b) are mirror images, so b <= c/2.
 * Pass one finds the optimum and its HNF pairs; pass two breaks the tie. */
static r1_status search_exhaustive(best_lattice *b)
{
    vec_list ties = {0};
    r1_status s = R1_OK;
    r1_i64 n = b->n;
    if (b->control)
        b->control[2] = n;
    for (r1_i64 d = 1; d <= n / d && s == R1_OK; d++) {
        if (n % d)
            continue;
        r1_i64 pair[2] = {d, n / d};
        for (int which = 0; which < (pair[0] == pair[1] ? 1 : 2) && s == R1_OK; which++) {
            r1_i64 a = pair[which], c = n / a, common = r1_gcd(a, c);
            for (r1_i64 h = 0; h <= c / 2; h++) {
                if (tick(b)) {
                    s = R1_ECANCELLED;
                    break;
                }
                if (common != 1 && r1_gcd(common, h) != 1)
                    continue;
                r1_basis basis;
                s = r1_reduce(b->w, (r1_vec){a, h}, (r1_vec){0, c}, &basis);
                if (s != R1_OK)
                    break;
                if (b->found && basis.norm1 < b->best)
                    continue;
                if (!b->found || basis.norm1 > b->best) {
                    b->found = true;
                    b->best = basis.norm1;
                    ties.count = 0;
                }
                if (!push(&ties, (r1_vec){a, h})) {
                    s = R1_ENOMEM;
                    break;
                }
            }
        }
    }
    r1_i128 best = b->best;
    b->found = false;
    for (size_t i = 0; s == R1_OK && i < ties.count; i++) {
        r1_i64 a = ties.items[i].p, c = n / a;
        r1_basis basis;
        s = r1_reduce(b->w, ties.items[i], (r1_vec){0, c}, &basis);
        if (s == R1_OK)
            s = offer_lattice(b, &basis);
    }
    free(ties.items);
    if (s == R1_OK && b->best != best)
        s = R1_EINVAL;   /* cannot happen: both passes reduce the same bases */
    return s;
}

r1_status r1_search(r1_method method, r1_i64 n, r1_i64 k, const r1_norm *w,
                    r1_control c, r1_result *out)
{
    return r1_search_ex(method, n, k, w, 1, false, c, out);
}

r1_status r1_search_ex(r1_method method, r1_i64 n, r1_i64 k, const r1_norm *w, int threads,
                       bool reference, r1_control c, r1_result *out)
{
    if (n < 1 || (method == R1_RING && k < 1))
        return R1_EINVAL;
    best_lattice b = {.w = w, .n = n, .fold = r1_fold_for(w), .threads = threads,
                      .reference = reference, .control = c};
    r1_status s;
    switch (method) {
    case R1_EXACT: s = search_exact(&b); break;
    case R1_RING: s = search_ring(&b, k); break;
    case R1_KOROBOV: s = search_korobov(&b); break;
    case R1_EXHAUSTIVE: s = search_exhaustive(&b); break;
    default: return R1_EINVAL;
    }
    return s != R1_OK ? s : finish(&b, out);
}
