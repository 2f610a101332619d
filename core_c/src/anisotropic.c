/* Anisotropic rank-1 lattices (Section 3): the lattice whose spectrum has
 * the width w_L closest to w and, among those, the orientation ω closest to
 * the direction d.  In 2D the dual is Λ turned by 90° (docs/anisotropic.md#the-dual-in-two-dimensions), so ω comes
 * from the reduced basis of Λ itself and w_L from λ1 alone: the fast search
 * scans candidate shortest vectors of norm near w²·bound only. */
#include <math.h>

#include "r1.h"

#define POLL_EVERY 0xFFFF

typedef struct {
    const r1_norm *w;
    r1_i64 n;
    double dx, dy, width;
    r1_control control;
    r1_i64 steps;
    r1_i64 row_min, row;  /* the region being visited: its first row, the row reached */
    bool found, have_key;
    r1_i128 s;
    double similarity;
    r1_basis basis;
    r1_i128 op, oq;
    r1_key key;
} aniso_best;

static double width_of(const aniso_best *a, r1_i128 s)
{
    return sqrt((double)s * sqrt(3.0) / (2.0 * (double)a->n * (double)a->w->x * (double)a->w->y));
}

static double width_gap(const aniso_best *a, r1_i128 s)
{
    return fabs(width_of(a, s) - a->width);
}

/* Group s beats group t: closer width, then the smaller λ1². */
static bool group_better(const aniso_best *a, r1_i128 s, r1_i128 t)
{
    double gs = width_gap(a, s), gt = width_gap(a, t);
    return gs < gt || (gs == gt && s < t);
}

/* ω = rot90(2·B2 ± B1) in domain coordinates (Eq. 7). */
static bool orientation(const r1_norm *w, const r1_basis *b, r1_i128 *op, r1_i128 *oq)
{
    r1_i128 dot;
    if (!r1_dot(w, b->b1, b->b2, &dot))
        return false;
    r1_i128 sign = dot < 0 ? 1 : -1;
    r1_i128 wp = 2 * (r1_i128)w->x * b->b2.p + sign * (r1_i128)w->x * b->b1.p;
    r1_i128 wq = 2 * (r1_i128)w->y * b->b2.q + sign * (r1_i128)w->y * b->b1.q;
    *op = -wq;
    *oq = wp;
    return true;
}

static double similarity(const aniso_best *a, r1_i128 op, r1_i128 oq)
{
    double p = (double)op, q = (double)oq;
    return fabs(a->dx * p + a->dy * q) / (hypot(a->dx, a->dy) * hypot(p, q));
}

static r1_status offer(aniso_best *a, const r1_basis *canonical)
{
    r1_i128 s = canonical->norm1;
    if (a->found && s != a->s && !group_better(a, s, a->s))
        return R1_OK;
    r1_i128 op, oq;
    if (!orientation(a->w, canonical, &op, &oq))
        return R1_EOVERFLOW;
    double sim = similarity(a, op, oq);
    r1_key key;
    bool have_key = false;
    if (a->found && s == a->s) {
        if (sim < a->similarity)
            return R1_OK;
        if (sim == a->similarity) {
            r1_status st;
            if (!a->have_key && (st = r1_shortest_generator(a->w, a->n, &a->basis, 0, &a->key)) != R1_OK)
                return st;
            a->have_key = true;
            if ((st = r1_shortest_generator(a->w, a->n, canonical, 0, &key)) != R1_OK)
                return st;
            have_key = true;
            if (!r1_key_less(&key, &a->key))
                return R1_OK;
        }
    }
    a->found = true;
    a->s = s;
    a->basis = *canonical;
    a->op = op;
    a->oq = oq;
    a->similarity = sim;
    a->have_key = have_key;
    if (have_key)
        a->key = key;
    return R1_OK;
}

/* The canonical reduced basis: reduction started from the HNF, so both
 * searches compute ω from the same basis of the same lattice. */
static r1_status canonical_basis(const r1_norm *w, r1_i64 n, const r1_basis *in, r1_basis *out)
{
    r1_i64 u, v;
    r1_i64 a = r1_bezout(in->b1.p, in->b2.p, &u, &v);
    if (a <= 0 || n % a)
        return R1_EINVAL;
    r1_i64 c = n / a;
    r1_i128 second = ((r1_i128)u * in->b1.q + (r1_i128)v * in->b2.q) % c;
    if (second < 0)
        second += c;
    return r1_reduce(w, (r1_vec){a, (r1_i64)second}, (r1_vec){0, c}, out);
}

/* Progress of a region visit, in rows as r1_visit_region walks them: the
 * total is set before the visit, `done` is the row the visit has reached.
 * Rows and points both count as steps between polls: a thin region's rows
 * hold few points or none. */
static void begin_region(aniso_best *a, r1_i128 lo, r1_i128 hi, int fold)
{
    if (lo < 1)
        lo = 1;
    r1_i128 wu = a->w->x2 >= a->w->y2 ? a->w->x2 : a->w->y2;
    r1_i64 umax = (r1_i64)r1_isqrt((r1_u128)(hi / wu));
    a->row_min = 0;
    if (fold == 2) {      /* the octant's first row, as r1_visit_region skips to it */
        r1_i128 least = (lo + 2 * wu - 1) / (2 * wu);
        a->row_min = least > 0 ? (r1_i64)r1_isqrt((r1_u128)(least - 1)) + 1 : 0;
    }
    a->row = a->row_min;
    if (a->control) {
        a->control[1] = 0;
        a->control[2] = umax >= a->row_min ? umax - a->row_min + 1 : 1;
    }
}

/* Every POLL_EVERY steps: report the row reached and answer "cancelled?". */
static bool region_tick(aniso_best *a)
{
    if ((++a->steps & POLL_EVERY) != 0)
        return false;
    return r1_poll(a->control, a->row - a->row_min);
}

static r1_status region_row(aniso_best *a, r1_i64 row)
{
    a->row = row;
    return region_tick(a) ? R1_ECANCELLED : R1_OK;
}

static r1_status visit_region(aniso_best *a, r1_i128 lo, r1_i128 hi, int fold, r1_row_visitor row,
                              r1_point_visitor visit, void *ctx)
{
    begin_region(a, lo, hi, fold);
    return r1_visit_region(a->w, lo, hi, fold, row, visit, ctx);
}

static r1_status group_lattice(void *ctx, const r1_basis *basis)
{
    aniso_best *a = ctx;
    r1_basis canonical;
    r1_status s = canonical_basis(a->w, a->n, basis, &canonical);
    return s != R1_OK ? s : offer(a, &canonical);
}

static r1_status group_row(void *ctx, r1_i64 row)
{
    return region_row(ctx, row);
}

static r1_status group_point(void *ctx, r1_vec v, r1_i128 norm)
{
    aniso_best *a = ctx;
    if (region_tick(a))
        return R1_ECANCELLED;
    return r1_lattices_with_shortest(a->w, a->n, v, norm, group_lattice, a);
}

/* ---- which λ1² exist: nearest achievable norm below / above a start ---- */
typedef struct {
    aniso_best *a;
    bool descending, found;
    r1_i128 best;
} nearest_norm;

static r1_status note_valid(void *ctx, const r1_basis *basis)
{
    nearest_norm *nn = ctx;
    r1_i128 s = basis->norm1;
    if (!nn->found || (nn->descending ? s > nn->best : s < nn->best)) {
        nn->found = true;
        nn->best = s;
    }
    return R1_OK;
}

static r1_status nearest_row(void *ctx, r1_i64 row)
{
    return region_row(((nearest_norm *)ctx)->a, row);
}

static r1_status nearest_point(void *ctx, r1_vec v, r1_i128 norm)
{
    nearest_norm *nn = ctx;
    aniso_best *a = nn->a;
    if (region_tick(a))
        return R1_ECANCELLED;
    if (nn->found && (nn->descending ? norm <= nn->best : norm >= nn->best))
        return R1_OK;
    return r1_lattices_with_shortest(a->w, a->n, v, norm, note_valid, nn);
}

/* Shells moving away from `start` within [1, limit]; the first shell that
 * holds a valid lattice holds the nearest achievable λ1². */
static r1_status nearest_achievable(aniso_best *a, r1_i128 start, r1_i128 limit, bool descending,
                                    bool *found, r1_i128 *norm)
{
    nearest_norm nn = {.a = a, .descending = descending};
    r1_i128 width = 2 * (r1_i128)r1_isqrt((r1_u128)start) + 1;
    r1_i128 edge = start;
    int fold = r1_fold_for(a->w);
    while (descending ? edge >= 1 : edge <= limit) {
        r1_i128 lo = descending ? edge - width + 1 : edge;
        r1_i128 hi = descending ? edge : edge + width - 1;
        if (lo < 1)
            lo = 1;
        if (hi > limit)
            hi = limit;
        r1_status s = visit_region(a, lo, hi, fold, nearest_row, nearest_point, &nn);
        if (s != R1_OK)
            return s;
        if (nn.found)
            break;
        edge = descending ? lo - 1 : hi + 1;
        width *= 2;
    }
    *found = nn.found;
    *norm = nn.best;
    return R1_OK;
}

static r1_status search_fast(aniso_best *a)
{
    r1_i128 limit = r1_max_min_dist_sq(a->w, a->n);
    r1_i128 smallest = a->w->x2 < a->w->y2 ? a->w->x2 : a->w->y2;
    /* w²·2nXY/√3 in double-double: the same start on every platform */
    r1_dd area = r1_dd_from_i128((r1_i128)2 * a->n * a->w->x * a->w->y);
    r1_dd target = r1_dd_div(r1_dd_mul(r1_dd_mul(area, (r1_dd){a->width, 0.0}), (r1_dd){a->width, 0.0}),
                             r1_dd_sqrt((r1_dd){3.0, 0.0}));
    r1_i128 start = target.hi >= (double)limit ? limit : r1_dd_floor(target);
    if (start < smallest)
        start = smallest;
    bool below, above = false;
    r1_i128 s_below, s_above = 0, chosen;
    r1_status s = nearest_achievable(a, start, limit, true, &below, &s_below);
    if (s == R1_OK && start < limit)
        s = nearest_achievable(a, start + 1, limit, false, &above, &s_above);
    if (s != R1_OK)
        return s;
    if (!below && !above)
        return R1_EEMPTY;
    chosen = !above || (below && !group_better(a, s_above, s_below)) ? s_below : s_above;
    return visit_region(a, chosen, chosen, 0, group_row, group_point, a);
}

/* The exhaustive scan's steps: every b of every divisor pair, c = n / a of
 * them for each divisor a, so σ(n) in all (saturated; σ(n) < 7n here).  One
 * pass over d <= √n, polled, as the scan's own loop over divisors. */
static r1_status set_exhaustive_total(aniso_best *a)
{
    if (!a->control)
        return R1_OK;
    r1_i64 n = a->n;
    r1_i128 sigma = 0;
    for (r1_i64 d = 1; d <= n / d; d++) {
        if ((d & POLL_EVERY) == 0 && r1_poll(a->control, 0))
            return R1_ECANCELLED;
        if (n % d == 0)
            sigma += d == n / d ? d : d + n / d;
    }
    a->control[1] = 0;
    a->control[2] = sigma > INT64_MAX ? INT64_MAX : (r1_i64)sigma;
    return R1_OK;
}

static r1_status search_exhaustive(aniso_best *a)
{
    r1_i64 n = a->n;
    r1_status total = set_exhaustive_total(a);
    if (total != R1_OK)
        return total;
    for (r1_i64 d = 1; d <= n / d; d++) {
        if (n % d)
            continue;
        r1_i64 pair[2] = {d, n / d};
        for (int which = 0; which < (pair[0] == pair[1] ? 1 : 2); which++) {
            r1_i64 first = pair[which], c = n / first, common = r1_gcd(first, c);
            for (r1_i64 h = 0; h < c; h++) {   /* all b: mirror images differ in ω */
                if ((++a->steps & POLL_EVERY) == 0 && r1_poll(a->control, a->steps))
                    return R1_ECANCELLED;
                if (common != 1 && r1_gcd(common, h) != 1)
                    continue;
                r1_basis basis;
                r1_status s = r1_reduce(a->w, (r1_vec){first, h}, (r1_vec){0, c}, &basis);
                if (s == R1_OK)
                    s = offer(a, &basis);
                if (s != R1_OK)
                    return s;
            }
        }
    }
    return R1_OK;
}

r1_status r1_anisotropic_search(bool exhaustive, r1_i64 n, double dx, double dy, double width,
                                const r1_norm *w, r1_control c, r1_aniso_result *out)
{
    if (n < 1 || !(width >= 0.0 && width <= 1.0) || !isfinite(dx) || !isfinite(dy) ||
        (dx == 0.0 && dy == 0.0))
        return R1_EINVAL;
    /* Only d's direction matters: scale it by a power of two (exact, so the
     * similarity of an ordinary d is bit for bit unchanged) to max(|dx|, |dy|)
     * in [1/2, 1), so that a subnormal or huge d cannot make
     * |d·ω|/(|d||ω|) leave [0, 1] or be NaN. */
    int exponent;
    frexp(fmax(fabs(dx), fabs(dy)), &exponent);
    dx = ldexp(dx, -exponent);
    dy = ldexp(dy, -exponent);
    aniso_best a = {.w = w, .n = n, .dx = dx, .dy = dy, .width = width, .control = c};
    r1_status s = exhaustive ? search_exhaustive(&a) : search_fast(&a);
    if (s != R1_OK)
        return s;
    if (!a.found)
        return R1_EEMPTY;
    if (!a.have_key && (s = r1_shortest_generator(w, n, &a.basis, 0, &a.key)) != R1_OK)
        return s;
    out->lattice.g = a.key.v;
    out->lattice.min_dist_sq = a.s;
    out->lattice.basis = a.basis;
    out->omega_p = a.op;
    out->omega_q = a.oq;
    out->w_l = width_of(&a, a.s);
    out->similarity = a.similarity;
    return R1_OK;
}
