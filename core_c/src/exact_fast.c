/* The exact search's shells in the Euclidean norm, fast and on several
 * threads (docs/speed.md#the-exact-search-at-the-top).
 *
 * The plain scan (search.c, exact_point) builds, for every candidate
 * shortest vector v, the lattices of determinant n that contain it and
 * size-reduces their second vector with 128-bit divisions.  Almost every
 * candidate fails, and the Lagrange identity tells which without building
 * anything: for v = h·v' (v' primitive, |v'|² = M, |v|² = N1 = h²M) and a
 * second basis vector b2 with det(v, b2) = n,
 *     |b2|²·N1 = <v, b2>² + n²,
 * so the reduced b2 is at least as long as v iff c² + n² >= N1², where c is
 * <v, b2> centred modulo N1.  The h lattices (b2 + t·v', t < h) give
 * c ≡ h·(N·ι + t·M) (mod N1), N = n/h, ι = <v', w'> for a unimodular
 * completion w' of v' (one extended gcd, on 32-bit words), so the best t is
 * known in closed form.  A candidate that passes this exact test goes
 * through the plain code (r1_lattices_with_shortest), so every lattice
 * offered, and the answer, are the plain scan's: the test only skips
 * candidates that the plain scan would reject.
 *
 * Rows are handed out in blocks to the threads; each keeps its own best
 * (largest λ1², then the smallest key) and the bests are merged the same
 * way, so the result does not depend on the number of threads or on their
 * timing. */
#include <math.h>
#include <pthread.h>

#include "r1.h"

#define LANES 8             /* extended gcds interleaved (independent divisions overlap) */
#define BLOCK_ROWS 512      /* rows per work item: cancel and progress between items */
#define THREAD_MIN_ROWS (1 << 15)   /* fewer rows: one thread (start-up costs more) */

typedef struct {
    r1_i64 n;
    r1_i128 lo, hi;
    uint64_t umin, umax;
    r1_control control;
    r1_i64 blocks;
    r1_i64 next_block;      /* atomic */
    r1_i64 rows_done;       /* atomic */
    int stop;               /* atomic: cancelled or failed */
} shell_job;

typedef struct {
    shell_job *job;
    const r1_norm *w;
    bool found;
    r1_i128 best;
    r1_key key;
    r1_status status;
    uint32_t p[LANES], q[LANES];
    int lanes;
} shell_worker;

bool r1_fast_exact_applies(const r1_norm *w, r1_i64 n)
{
    return w->x == 1 && w->y == 1 && n >= 1;
}

static uint64_t isqrt64(uint64_t v)
{
    uint64_t r = (uint64_t)sqrt((double)v);
    while (r > 0 && (r1_u128)r * r > v)
        r--;
    while ((r1_u128)(r + 1) * (r + 1) <= v)
        r++;
    return r;
}

static uint64_t ceil_sqrt64(r1_i128 m)   /* smallest v >= 0 with v² >= m */
{
    return m <= 0 ? 0 : isqrt64((uint64_t)(m - 1)) + 1;
}

/* a·b mod m for a, b < m < 2^64 (the quotient fits 64 bits). */
static uint64_t mulmod(uint64_t a, uint64_t b, uint64_t m)
{
#if defined(__x86_64__)
    uint64_t quotient, rest;
    r1_u128 x = (r1_u128)a * b;
    __asm__("divq %4" : "=a"(quotient), "=d"(rest) : "a"((uint64_t)x), "d"((uint64_t)(x >> 64)), "rm"(m));
    (void)quotient;
    return rest;
#else
    return (uint64_t)((r1_u128)a * b % m);
#endif
}

/* For each lane: g = gcd(p, q) and t with t·q ≡ g (mod p), by Euclid on
 * 32-bit words, the lanes in lockstep so their divisions overlap. */
static void xgcd_lanes(int lanes, const uint32_t *p, const uint32_t *q, uint32_t *g, r1_i64 *t)
{
    uint32_t r0[LANES], r1[LANES];
    r1_i64 t0[LANES], t1[LANES];
    for (int i = 0; i < lanes; i++) {
        r0[i] = p[i];
        r1[i] = q[i];
        t0[i] = 0;
        t1[i] = 1;
    }
    for (;;) {
        uint32_t live_any = 0;
        for (int i = 0; i < lanes; i++) {
            uint32_t live = r1[i] != 0;
            uint32_t d = r1[i] | !live;          /* a finished lane divides by 1 */
            uint32_t k = r0[i] / d, r = r0[i] - k * d;
            r1_i64 tn = t0[i] - (r1_i64)k * t1[i];
            live_any |= live;
            if (live) {
                r0[i] = r1[i];
                r1[i] = r;
                t0[i] = t1[i];
                t1[i] = tn;
            }
        }
        if (!live_any)
            break;
    }
    for (int i = 0; i < lanes; i++) {
        g[i] = r0[i];
        t[i] = t0[i];
    }
}

/* False only when no lattice of determinant n has v = (p, q) as a shortest
 * vector (the test in the header comment); g = gcd(p, q), t·q ≡ g mod p. */
static bool may_be_shortest(uint64_t n, uint64_t p, uint64_t q, uint64_t g, r1_i64 t)
{
    uint64_t h = g;
    if (n % h != 0)
        return false;
    uint64_t pp = p / h, qq = q / h, m = pp * pp + qq * qq, big_n = n / h;
    r1_u128 n1 = (r1_u128)h * h * m;
    /* a·p + t·q = g, so a·p' + t·q' = 1 and ι = a·q' − t·p', |ι| <= M */
    r1_i64 a = (r1_i64)(((r1_i128)g - (r1_i128)t * (r1_i128)q) / (r1_i128)p);
    r1_i128 iota = (r1_i128)a * (r1_i128)qq - (r1_i128)t * (r1_i128)pp;
    if (iota < 0)
        iota += m;
    uint64_t im = (uint64_t)iota == m ? 0 : (uint64_t)iota;
    uint64_t e = mulmod(big_n % m, im, m);
    /* twice the distance of the best residue from the centre */
    r1_u128 two_d = h % 2 == 0 ? 2 * (r1_u128)(e < m - e ? e : m - e)
                               : (2 * (r1_u128)e > m ? 2 * (r1_u128)e - m : m - 2 * (r1_u128)e);
    r1_u128 two_c = n1 - h * two_d;            /* twice the largest |c| */
    r1_u128 n1_sq = n1 * n1, n_sq = (r1_u128)n * n;
    if (n1_sq <= n_sq)
        return true;
    return ((two_c * two_c) >> 2) >= n1_sq - n_sq;   /* (2c)² >= 4D  <=>  floor((2c)²/4) >= D */
}

static r1_status offer(void *ctx, const r1_basis *basis)
{
    shell_worker *k = ctx;
    if (k->found && basis->norm1 < k->best)
        return R1_OK;
    r1_key key;
    r1_status s = r1_shortest_generator(k->w, k->job->n, basis, 2, &key);
    if (s != R1_OK)
        return s;
    if (!k->found || basis->norm1 > k->best || r1_key_less(&key, &k->key)) {
        k->found = true;
        k->best = basis->norm1;
        k->key = key;
    }
    return R1_OK;
}

static r1_status flush(shell_worker *k)
{
    uint32_t g[LANES];
    r1_i64 t[LANES];
    xgcd_lanes(k->lanes, k->p, k->q, g, t);
    int lanes = k->lanes;
    k->lanes = 0;
    for (int i = 0; i < lanes; i++) {
        uint64_t p = k->p[i], q = k->q[i];
        if (!may_be_shortest((uint64_t)k->job->n, p, q, g[i], t[i]))
            continue;
        r1_i128 norm = (r1_i128)p * p + (r1_i128)q * q;
        if (k->found && norm < k->best)
            continue;
        r1_status s = r1_lattices_with_shortest(k->w, k->job->n, (r1_vec){(r1_i64)p, (r1_i64)q}, norm, offer, k);
        if (s != R1_OK)
            return s;
    }
    return R1_OK;
}

static r1_status scan_rows(shell_worker *k, uint64_t first, uint64_t last)
{
    shell_job *job = k->job;
    for (uint64_t u = first; u <= last; u++) {
        r1_i128 uu = (r1_i128)u * u;
        if (uu > job->hi)
            break;
        uint64_t vmax = isqrt64((uint64_t)(job->hi - uu));
        uint64_t vmin = ceil_sqrt64(job->lo - uu);
        if (vmax > u)
            vmax = u;   /* the octant 0 <= q <= p */
        for (uint64_t v = vmin; v <= vmax; v++) {
            if (k->found && uu + (r1_i128)v * v < k->best)
                continue;   /* below this thread's best: cannot win */
            k->p[k->lanes] = (uint32_t)u;
            k->q[k->lanes] = (uint32_t)v;
            if (++k->lanes == LANES) {
                r1_status s = flush(k);
                if (s != R1_OK)
                    return s;
            }
        }
    }
    return k->lanes ? flush(k) : R1_OK;
}

static void *work(void *arg)
{
    shell_worker *k = arg;
    shell_job *job = k->job;
    for (;;) {
        if (__atomic_load_n(&job->stop, __ATOMIC_RELAXED))
            break;
        r1_i64 block = __atomic_fetch_add(&job->next_block, 1, __ATOMIC_RELAXED);
        if (block >= job->blocks)
            break;
        uint64_t first = job->umin + (uint64_t)block * BLOCK_ROWS;
        uint64_t last = first + BLOCK_ROWS - 1 > job->umax ? job->umax : first + BLOCK_ROWS - 1;
        k->status = scan_rows(k, first, last);
        r1_i64 done = __atomic_add_fetch(&job->rows_done, (r1_i64)(last - first + 1), __ATOMIC_RELAXED);
        if (k->status != R1_OK || r1_poll(job->control, done)) {
            if (k->status == R1_OK)
                k->status = R1_ECANCELLED;
            __atomic_store_n(&job->stop, 1, __ATOMIC_RELAXED);
            break;
        }
    }
    return NULL;
}

r1_status r1_exact_shell_fast(const r1_norm *w, r1_i64 n, r1_i128 lo, r1_i128 hi, int threads,
                              r1_control c, bool *found, r1_i128 *best, r1_key *key)
{
    if (lo < 1)
        lo = 1;
    *found = false;
    if (hi < lo)
        return R1_OK;
    if (hi > (r1_i128)UINT64_MAX)
        return R1_EINVAL;   /* r1_fast_exact_applies: n < 2^63 keeps the bound below 2^64 */
    shell_job job = {.n = n, .lo = lo, .hi = hi, .control = c};
    job.umax = isqrt64((uint64_t)hi);
    job.umin = ceil_sqrt64((lo + 1) / 2);   /* p² >= |v|²/2 >= lo/2 in the octant */
    if (job.umin < 1)
        job.umin = 1;
    if (job.umax < job.umin)
        return R1_OK;
    r1_i64 rows = (r1_i64)(job.umax - job.umin + 1);
    job.blocks = (rows + BLOCK_ROWS - 1) / BLOCK_ROWS;
    if (c)
        c[2] = rows;
    if (threads < 1 || rows < THREAD_MIN_ROWS)
        threads = 1;
    if (threads > R1_MAX_THREADS)
        threads = R1_MAX_THREADS;
    shell_worker workers[R1_MAX_THREADS];
    pthread_t ids[R1_MAX_THREADS];
    bool started[R1_MAX_THREADS] = {false};
    for (int i = 0; i < threads; i++)
        workers[i] = (shell_worker){.job = &job, .w = w, .status = R1_OK};
    for (int i = 1; i < threads; i++)
        started[i] = pthread_create(&ids[i], NULL, work, &workers[i]) == 0;   /* if not: fewer threads */
    work(&workers[0]);
    for (int i = 1; i < threads; i++)
        if (started[i])
            pthread_join(ids[i], NULL);
    r1_status status = R1_OK;
    for (int i = 0; i < threads; i++) {
        shell_worker *k = &workers[i];
        if (k->status != R1_OK && (status == R1_OK || status == R1_ECANCELLED))
            status = k->status;   /* a real error wins over the cancel it caused */
        if (k->found && (!*found || k->best > *best || (k->best == *best && r1_key_less(&k->key, key)))) {
            *found = true;
            *best = k->best;
            *key = k->key;
        }
    }
    return status;
}
