/* MMD rank-1 lattice sequences (Section 2.2, docs/sequences.md).  The objective
 * Σ_m λ1²(L(b^m, g)) / b^m is compared exactly as the integer
 * Σ_m λ1²_m · b^(m_max − m); ties go to the shortest generator, then the
 * lexicographically smallest. */
#include "r1.h"

#define POLL_EVERY 0xFFF

static r1_i64 power(r1_i64 base, int m)
{
    r1_i64 p = 1;
    while (m-- > 0)
        p *= base;
    return p;
}

/* Progress totals as int64, saturated: b^M may be near 2^63. */
static r1_i64 saturate(r1_i128 v)
{
    return v > INT64_MAX ? INT64_MAX : (r1_i64)v;
}

r1_status r1_sequence_d(r1_i64 base, int m_min, int m_max, r1_vec g, r1_i128 *d_out)
{
    r1_norm euclid;
    r1_norm_init(&euclid, 1, 1);
    if (base < 2 || m_min < 0 || m_max < m_min || m_max > 62)
        return R1_EINVAL;
    if (r1_gcd(r1_gcd(g.p, g.q), base) != 1)
        return R1_EGCD;
    for (r1_i128 top = 1, m = 0; m < m_max; m++)
        if ((top *= base) > INT64_MAX)
            return R1_EOVERFLOW;
    for (int m = m_min; m <= m_max; m++) {
        r1_basis basis;
        r1_status s = r1_min_dist(&euclid, power(base, m), g, &basis);
        if (s != R1_OK)
            return s;
        d_out[m - m_min] = basis.norm1;
    }
    return R1_OK;
}

typedef struct {
    r1_i64 base;
    int m_min, m_max;
    r1_control control;
    r1_i64 steps;
    bool found;
    r1_u128 objective;
    r1_key key;
    /* restricted search: every ring's bounds, and how many the visit has reached (the last is the one visited) */
    r1_i128 ring_lo[64], ring_hi[64];
    int rings;
} best_sequence;

static bool tick(best_sequence *b)
{
    return (++b->steps & POLL_EVERY) == 0 && r1_poll(b->control, b->steps);
}

/* g as a candidate (the caller ticks) */
static r1_status consider(best_sequence *b, r1_vec g)
{
    if (r1_gcd(r1_gcd(g.p, g.q), b->base) != 1)
        return R1_OK;
    r1_i128 d[64];
    r1_status s = r1_sequence_d(b->base, b->m_min, b->m_max, g, d);
    if (s != R1_OK)
        return s;
    r1_u128 objective = 0;
    for (int m = b->m_min; m <= b->m_max; m++)
        objective += (r1_u128)d[m - b->m_min] * (r1_u128)power(b->base, b->m_max - m);
    r1_key key = {(r1_i128)g.p * g.p + (r1_i128)g.q * g.q, g};
    if (!b->found || objective > b->objective || (objective == b->objective && r1_key_less(&key, &b->key))) {
        b->found = true;
        b->objective = objective;
        b->key = key;
    }
    return R1_OK;
}

static r1_status offer(best_sequence *b, r1_vec g)
{
    return tick(b) ? R1_ECANCELLED : consider(b, g);
}

/* First approach: candidates g + (i, j)·b^m_min around an initial MMD
 * generator, with the paper's bounds on i and j. */
static r1_status search_initial(best_sequence *b, r1_vec g0)
{
    r1_i64 step = power(b->base, b->m_min), top = power(b->base, b->m_max);
    r1_i64 span = power(b->base, b->m_max - b->m_min);
    if (b->control)
        b->control[2] = saturate((r1_i128)span * span / 2);
    for (r1_i64 i = 0; i <= (top - g0.p) / step; i++) {
        r1_i64 jmax = (top - g0.q) / step;
        if (span - i < jmax)
            jmax = span - i;
        for (r1_i64 j = 0; j <= jmax; j++) {
            r1_status s = offer(b, (r1_vec){g0.p + i * step, g0.q + j * step});
            if (s != R1_OK)
                return s;
        }
    }
    return R1_OK;
}

/* Second approach: the union of the rings of b^m points, max(m_min,2) <= m
 * <= m_max, in the octant 0 <= g2 <= g1, each point once. */
static r1_status ring_point(void *ctx, r1_vec v, r1_i128 norm)
{
    best_sequence *b = ctx;
    if (tick(b))            /* every visit: the progress total counts them all */
        return R1_ECANCELLED;
    for (int r = 0; r + 1 < b->rings; r++)
        if (norm >= b->ring_lo[r] && norm <= b->ring_hi[r])
            return R1_OK;   /* already offered with an earlier ring */
    return consider(b, v);
}

static r1_status search_restricted(best_sequence *b, r1_i64 k)
{
    r1_norm euclid;
    r1_norm_init(&euclid, 1, 1);
    int count = 0;
    r1_i64 total = 0;
    for (int m = b->m_min < 2 ? 2 : b->m_min; m <= b->m_max; m++, count++) {
        r1_ring_bounds(&euclid, power(b->base, m), k, &b->ring_lo[count], &b->ring_hi[count]);
        r1_i64 size = r1_region_size_estimate(&euclid, b->ring_lo[count], b->ring_hi[count], 2);
        total = size > INT64_MAX - total ? INT64_MAX : total + size;
    }
    if (b->control)   /* wide rings (k far above sqrt(base^m)) take long: show how far */
        b->control[2] = total;
    for (int r = 0; r < count; r++) {
        b->rings = r + 1;   /* ring_point skips the vectors of the rings before r */
        r1_status s = r1_visit_region(&euclid, b->ring_lo[r], b->ring_hi[r], 2, NULL, ring_point, b);
        if (s != R1_OK)
            return s;
    }
    return R1_OK;
}

/* Every g in [0, b^M)² is equivalent under the square's symmetries (which
 * keep every λ1²) to one with 0 <= g2 <= g1 <= b^M / 2. */
static r1_status search_exhaustive(best_sequence *b)
{
    r1_i64 half = power(b->base, b->m_max) / 2;
    if (b->control)
        b->control[2] = saturate((r1_i128)half * (half + 1) / 2);
    for (r1_i64 g1 = 0; g1 <= half; g1++)
        for (r1_i64 g2 = 0; g2 <= g1; g2++) {
            r1_status s = offer(b, (r1_vec){g1, g2});
            if (s != R1_OK)
                return s;
        }
    return R1_OK;
}

r1_status r1_sequence_search(r1_seq_method method, r1_i64 base, int m_min, int m_max,
                             r1_i64 k, const r1_vec *initial, r1_control c,
                             r1_vec *g_out, r1_i128 *d_out)
{
    if (base < 2 || m_min < 0 || m_max < m_min || m_max > 62 || k < 1)
        return R1_EINVAL;
    r1_i128 top = 1;
    for (int m = 0; m < m_max; m++)
        if ((top *= base) > INT64_MAX)
            return R1_EOVERFLOW;
    best_sequence b = {.base = base, .m_min = m_min, .m_max = m_max, .control = c};
    r1_status s;
    switch (method) {
    case R1_SEQ_INITIAL: {
        r1_vec g0;
        if (initial) {
            g0 = (r1_vec){r1_mod(initial->p, power(base, m_min)), r1_mod(initial->q, power(base, m_min))};
        } else {
            r1_norm euclid;
            r1_result start;
            r1_norm_init(&euclid, 1, 1);
            if ((s = r1_search(R1_EXACT, power(base, m_min), 0, &euclid, NULL, &start)) != R1_OK)
                return s;
            g0 = start.g;
        }
        s = search_initial(&b, g0);
        break;
    }
    case R1_SEQ_RESTRICTED: s = search_restricted(&b, k); break;
    case R1_SEQ_EXHAUSTIVE: s = search_exhaustive(&b); break;
    default: return R1_EINVAL;
    }
    if (s != R1_OK)
        return s;
    if (!b.found)
        return R1_EEMPTY;
    *g_out = b.key.v;
    return r1_sequence_d(base, m_min, m_max, *g_out, d_out);
}
