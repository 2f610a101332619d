/* The exact search for a batch of n from one shared table of candidate
 * shortest vectors (docs/speed.md#the-batch-search).
 *
 * For a primitive v = (p, q) with N1 = ‖v‖², take w1 with det(v, w1) = 1
 * and c_v = <v, w1> mod N1.  The only lattice of determinant n through v
 * is Z·v + Z·n·w1 (its basis partners are n·w1 + k·v, all the same lattice,
 * and a rank-1 one: Z²/Λ = Z/n), and <v, n·w1 + k·v> ≡ n·c_v (mod N1).  With
 * u that residue centred modulo N1, the size-reduced partner w has
 * ‖w‖²·N1 = u² + (XYn)² (the Lagrange identity), so v is a shortest vector
 * of its lattice iff u² + (XYn)² >= N1²: the condition the plain code
 * (r1_lattices_with_shortest) decides by size-reducing w.  Everything that
 * depends on v alone is computed once for the whole batch; per n and per
 * vector the test is a few multiplications and a comparison, no division.
 *
 * The table holds every vector of the search's region (r1_visit_region,
 * the same set the plain scan visits) with norm in [lo, hi], sorted by
 * decreasing norm.  Per n the walk starts at the search's bound and stops at
 * the first vector that some lattice of determinant n has as a shortest
 * vector: its norm is the optimum λ1².  Non-primitive vectors (h = gcd > 1,
 * h | n) pass a necessary condition and are then decided by the plain code
 * itself.  The answer is then built by the plain code (r1_exact_at_norm)
 * from every vector of that norm the test accepts (the others have no
 * lattice to give), so the optimal lattices and the tie-break are the plain
 * search's.  An n whose walk leaves the table, or whose bound is outside
 * it, is not answered here: the caller runs the per-n search. */
#include <math.h>
#include <stdlib.h>

#include "r1.h"

#define TABLE_MAX_ENTRIES ((size_t)1 << 21)   /* 20 bytes each: 40 MiB at most */
#define TABLE_MAX_NORM ((r1_i128)UINT32_MAX)   /* norms, c_v and n·c_v fit 32/64-bit words */
#define MAX_AT_NORM 256            /* vectors of the optimal norm handed to the plain code at once */
#define POLL_EVERY 0xFFFF

typedef struct {
    uint32_t norm;      /* N1 */
    uint32_t c;         /* c_v; where h > 1, that of v0 = v/h modulo N0 = ‖v0‖² */
    uint32_t c_shoup;   /* floor(c_v·2^32 / N1); where h > 1, N0 */
    uint16_t p, q;      /* p, q >= 0 (the search's fold 1 or 2) and p², q² <= N1 < 2^32 */
    uint16_t h;         /* gcd(p, q) */
} entry;

struct r1_exact_table {
    r1_norm w;
    r1_i128 lo, hi;
    entry *e;
    size_t count, capacity;
    bool full;          /* the region holds more than TABLE_MAX_ENTRIES vectors */
    r1_control control;
    r1_i64 steps;
};

/* An upper bound of λ1² over the lattices of determinant n, at least
 * r1_max_min_dist_sq: the walk may start anywhere above the optimum (no
 * vector above it is accepted), so doubles do where the bound is below 2^33:
 * 2nXY < 2^34 is exact, the quotient errs by less than 2^-19, +1 covers it. */
static r1_i128 upper_bound(const r1_norm *w, r1_i64 n)
{
    double hex = 2.0 * (double)n * (double)w->x * (double)w->y / sqrt(3.0);
    if (!(hex < 0x1p33))
        return (r1_i128)1 << 100;   /* beyond every table */
    r1_i128 bound = (r1_i128)hex + 1, side;   /* n < 2^33: side norms below 2^106 */
    side = w->x2 * n * n;
    bound = side < bound ? side : bound;
    side = w->y2 * n * n;
    return side < bound ? side : bound;
}

static r1_status add_vector(void *ctx, r1_vec v, r1_i128 norm)
{
    r1_exact_table *t = ctx;
    if ((++t->steps & POLL_EVERY) == 0 && r1_poll(t->control, 0))
        return R1_ECANCELLED;
    if (t->count == t->capacity) {
        size_t cap = t->capacity ? 2 * t->capacity : 1024;
        if (cap > TABLE_MAX_ENTRIES)
            cap = TABLE_MAX_ENTRIES;
        if (t->count == cap) {
            t->full = true;
            return R1_EEMPTY;   /* stops the visit */
        }
        entry *e = realloc(t->e, cap * sizeof *e);
        if (!e)
            return R1_ENOMEM;
        t->e = e;
        t->capacity = cap;
    }
    entry *e = &t->e[t->count++];
    e->norm = (uint32_t)norm;
    e->p = (uint16_t)v.p;
    e->q = (uint16_t)v.q;
    r1_i64 h = r1_gcd(v.p, v.q), p = v.p / h, q = v.q / h;
    r1_i128 norm0 = norm / (h * h);
    /* w1 = (r, s) with p·s − q·r = 1: from u·p + v·q = 1, s = u and r = −v */
    r1_i64 s, r;
    r1_bezout(p, q, &s, &r);
    r = -r;
    r1_i128 c = (t->w.x2 * p * r + t->w.y2 * q * s) % norm0;   /* |.| < 2^40·2^32 before % */
    if (c < 0)
        c += norm0;
    e->h = (uint16_t)h;
    e->c = (uint32_t)c;
    e->c_shoup = h == 1 ? (uint32_t)(((uint64_t)e->c << 32) / e->norm) : (uint32_t)norm0;
    return R1_OK;
}

static int by_norm_descending(const void *a, const void *b)
{
    uint32_t x = ((const entry *)a)->norm, y = ((const entry *)b)->norm;
    return (x < y) - (x > y);
}

void r1_exact_table_free(r1_exact_table *t)
{
    if (t) {
        free(t->e);
        free(t);
    }
}

r1_status r1_exact_table_make(const r1_norm *w, const r1_i64 *n, size_t count, r1_control c,
                              r1_exact_table **out)
{
    *out = NULL;
    /* The norms the walks may need: from each n's bound down to a few radii
     * below it (the optimum lies about one radius below; a walk that needs
     * more leaves the table and its n is searched on its own). */
    r1_i128 lo = TABLE_MAX_NORM, hi = 0;
    size_t eligible = 0;
    for (size_t i = 0; i < count; i++) {
        r1_i128 bound = upper_bound(w, n[i]);
        if (bound > TABLE_MAX_NORM)
            continue;
        r1_i128 bottom = bound - 8 * (r1_i128)r1_isqrt((r1_u128)bound) - 8;
        lo = bottom < lo ? bottom : lo;
        hi = bound > hi ? bound : hi;
        eligible++;
    }
    if (lo < 1)
        lo = 1;
    /* Worth it when the table costs less than the per-n searches: measured,
     * a vector of the table about 230 ns, a per-n search about 50 ns·sqrt(B)
     * (one shell of the fast scan), and the table holds as many vectors per
     * unit of norm as the shells: 3·(hi − lo) <= count·sqrt(hi) keeps a
     * margin on the per-n side. */
    if (eligible < 2 || hi < lo || 3 * (hi - lo) > (r1_i128)eligible * (r1_i128)r1_isqrt((r1_u128)hi))
        return R1_OK;
    r1_exact_table *t = calloc(1, sizeof *t);
    if (!t)
        return R1_ENOMEM;
    *t = (r1_exact_table){.w = *w, .lo = lo, .hi = hi, .control = c};
    r1_status s = r1_visit_region(w, lo, hi, r1_fold_for(w), NULL, add_vector, t);
    bool full = t->full;
    if (s != R1_OK || full) {
        r1_exact_table_free(t);   /* over the budget: every n is searched on its own */
        return full ? R1_OK : s;
    }
    qsort(t->e, t->count, sizeof *t->e, by_norm_descending);
    *out = t;
    return R1_OK;
}

typedef struct { bool any; } any_lattice;

static r1_status note_lattice(void *ctx, const r1_basis *basis)
{
    (void)basis;
    ((any_lattice *)ctx)->any = true;
    return R1_OK;
}

/* A necessary condition for v = h·v0 (h > 1, h | n, N1 > XYn; N0 = ‖v0‖²,
 * big_n = n/h): the lattices of determinant n through v as a primitive
 * vector have partners N·w1 + t·v0 (t = 0..h−1, w1 of v0), and <v, partner>
 * modulo N1 = h²·N0 runs over h·y for y = a + j·N0, j = 0..h−1, with
 * a = big_n·c0 mod N0.  The one with y nearest to M/2 (M = h·N0) has the largest
 * centred value; if even it fails the test, every one does.  (The rank-1
 * condition on t is left to the plain code.) */
static bool may_be_shortest_multiple(const entry *e, uint64_t big_n, uint64_t det)
{
    uint64_t h = e->h, norm = e->norm, norm0 = e->c_shoup, m = h * norm0, half = m / 2;
    uint64_t a = big_n % norm0 * e->c % norm0, best;   /* big_n < 2^32, c0 < norm0 */
    if (a > half) {
        best = m - a;
    } else {
        uint64_t y = a + (half - a) / norm0 * norm0;   /* the last y <= M/2 */
        best = y;
        if (y + norm0 < m && m - (y + norm0) > best)
            best = m - (y + norm0);
    }
    uint64_t u = h * best;
    return u * u >= norm * norm - det * det;
}

/* Some lattice of determinant n has e's vector as a shortest vector;
 * det = XYn, or 2^32 (above every norm of the table) when larger. */
static inline r1_status is_shortest(const r1_exact_table *t, const entry *e, r1_i64 n, uint64_t det,
                                   bool *yes)
{
    uint64_t norm = e->norm;
    *yes = false;
    if (e->h != 1) {
        uint64_t h = e->h;
        if ((uint64_t)n % h != 0)
            return R1_OK;   /* no lattice of determinant n holds v = h·v0 as a primitive vector */
        if (norm > det && !may_be_shortest_multiple(e, (uint64_t)n / h, det))
            return R1_OK;
        any_lattice found = {false};
        r1_status s = r1_lattices_with_shortest(&t->w, n, (r1_vec){e->p, e->q}, norm, note_lattice,
                                                &found);
        *yes = found.any;
        return s;
    }
    if (norm <= det) {   /* (XYn)² >= N1² */
        *yes = true;
        return R1_OK;
    }
    /* n·c_v mod N1 by Shoup's method (n < det < 2^32): the quotient from the
     * precomputed c_v/N1 is exact or one short */
    uint64_t un = (uint64_t)n, x = un * e->c - ((un * e->c_shoup) >> 32) * norm;
    if (x >= norm)
        x -= norm;
    uint64_t u = x <= norm - x ? x : norm - x;
    *yes = u * u >= norm * norm - det * det;
    return R1_OK;
}

r1_status r1_exact_table_search(const r1_exact_table *t, r1_i64 n, bool *answered, r1_result *out)
{
    *answered = false;
    r1_i128 bound = upper_bound(&t->w, n);
    if (bound > t->hi || bound < t->lo)
        return R1_OK;
    r1_u128 xyn = (r1_u128)t->w.x * (r1_u128)t->w.y * (r1_u128)n;
    uint64_t det = xyn > UINT32_MAX ? (uint64_t)1 << 32 : (uint64_t)xyn;
    /* the first entry with norm <= bound (the table is in decreasing order) */
    size_t first = 0, last = t->count;
    while (first < last) {
        size_t mid = first + (last - first) / 2;
        if ((r1_i128)t->e[mid].norm > bound)
            first = mid + 1;
        else
            last = mid;
    }
    size_t i = first;
    for (; i < t->count; i++) {
        bool yes;
        r1_status s = is_shortest(t, &t->e[i], n, det, &yes);
        if (s != R1_OK)
            return s;
        if (yes)
            break;
    }
    if (i == t->count)
        return R1_OK;   /* below the table: the per-n search decides */
    /* the vectors of the optimal norm that are shortest in some lattice (the
     * walk rejected those before i; the others give the plain code nothing) */
    uint32_t best = t->e[i].norm;
    r1_vec vs[MAX_AT_NORM];
    size_t found = 0;
    for (size_t j = i; j < t->count && t->e[j].norm == best; j++) {
        bool yes = j == i;
        r1_status s = yes ? R1_OK : is_shortest(t, &t->e[j], n, det, &yes);
        if (s != R1_OK)
            return s;
        if (yes && found == MAX_AT_NORM)
            return R1_OK;   /* more than MAX_AT_NORM: the per-n search decides */
        if (yes)
            vs[found++] = (r1_vec){t->e[j].p, t->e[j].q};
    }
    r1_status s = r1_exact_at_norm(&t->w, n, best, vs, found, out);
    *answered = s == R1_OK;
    return s;
}

/* Tests: builds the batch's table and, for each of its first `checks` n,
 * puts the table's test beside the plain code on the first `depth` vectors
 * at or below n's bound: `checked` pairs, `accepted` by the plain code (some
 * lattice of determinant n has the vector as a shortest vector), `wrong`
 * where the table's test says otherwise (must be 0); `answered`: the n the
 * table answers. */
r1_status r1_exact_table_check(const r1_norm *w, const r1_i64 *n, size_t count, size_t checks,
                               size_t depth, r1_i64 *entries, r1_i64 *answered, r1_i64 *checked,
                               r1_i64 *accepted, r1_i64 *wrong)
{
    *entries = *answered = *checked = *accepted = *wrong = 0;
    r1_exact_table *t;
    r1_status s = r1_exact_table_make(w, n, count, NULL, &t);
    if (s != R1_OK || !t)
        return s;
    *entries = (r1_i64)t->count;
    for (size_t k = 0; k < count && k < checks && s == R1_OK; k++) {
        bool done;
        r1_result result;
        s = r1_exact_table_search(t, n[k], &done, &result);
        *answered += done;
        r1_i128 bound = upper_bound(w, n[k]);
        r1_u128 xyn = (r1_u128)w->x * (r1_u128)w->y * (r1_u128)n[k];
        uint64_t det = xyn > UINT32_MAX ? (uint64_t)1 << 32 : (uint64_t)xyn;
        size_t seen = 0;
        for (size_t i = 0; i < t->count && seen < depth && s == R1_OK; i++) {
            const entry *e = &t->e[i];
            if ((r1_i128)e->norm > bound)
                continue;
            seen++;
            bool yes;
            any_lattice plain = {false};
            s = is_shortest(t, e, n[k], det, &yes);
            if (s == R1_OK)
                s = r1_lattices_with_shortest(w, n[k], (r1_vec){e->p, e->q}, e->norm, note_lattice, &plain);
            ++*checked;
            *accepted += plain.any;
            *wrong += plain.any != yes;
        }
    }
    r1_exact_table_free(t);
    return s;
}
