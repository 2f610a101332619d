/* rank1-lattice core: exact integer arithmetic for 2D rank-1 lattices.
 *
 * Everything works in the n-scaled lattice  Λ = Z·g + n·Z²  ⊂ Z²  and in the
 * weighted norm ‖(p,q)‖² = X²p² + Y²q² of an X:Y domain (X = Y = 1 is the
 * Euclidean case).  Coordinates fit int64; squared norms and inner products
 * use 128-bit integers with overflow checks, so every n < 2^63 is exact and
 * anything that would overflow is reported as R1_EOVERFLOW, never wrapped.
 *
 * Pure functions: no globals, no I/O, no Python.  Long loops poll an
 * optional control block so a caller in another thread can cancel.
 */
#ifndef R1_H
#define R1_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/* Parameter bounds: the module exports them, and Python, the CLI and
 * Blender's property ranges read them from there (one source per limit). */
#define R1_MAX_ASPECT (1 << 20)         /* each side of an aspect X:Y */
#define R1_MAX_K (1 << 20)              /* ring width */
#define R1_MAX_M 62                     /* sequence exponent m_max */
#define R1_FLOAT32_MAX_POINTS (1 << 24) /* float32 keeps at most 2^24 coordinates distinct */
#define R1_MAX_THREADS 64               /* threads of one batch or exact search */
#define R1_MAX_TILE_STEPS 1e9           /* lattice rows, or steps of a row, across one triangle */
/* n and a sequence base go up to INT64_MAX (a base also needs base^m_max <= INT64_MAX). */

typedef int64_t r1_i64;
typedef __int128 r1_i128;
typedef unsigned __int128 r1_u128;

typedef enum {
    R1_OK = 0,
    R1_EINVAL,      /* an argument is out of range (the caller names it) */
    R1_EGCD,        /* gcd(g1, g2, n) != 1: not an n-point rank-1 lattice */
    R1_EOVERFLOW,   /* a squared norm would not fit 127 bits */
    R1_ECANCELLED,  /* control->cancel was set */
    R1_ENOMEM,
    R1_EEMPTY       /* the search region holds no valid generator */
} r1_status;

/* Shared with another thread: [0] cancel flag (read), [1] done, [2] total
 * (written).  NULL means no control. */
typedef volatile r1_i64 *r1_control;

typedef struct { r1_i64 p, q; } r1_vec;

/* The norm of an X:Y domain. */
typedef struct {
    r1_i64 x, y;
    r1_i128 x2, y2;
} r1_norm;

typedef struct {
    r1_vec b1, b2;      /* reduced: ‖b1‖ <= ‖b2‖, |<b1,b2>| <= ‖b1‖²/2 */
    r1_i128 norm1;      /* ‖b1‖² = λ1² */
} r1_basis;

typedef struct {
    r1_vec g;           /* reported generator */
    r1_i128 min_dist_sq;
    r1_basis basis;     /* reduced basis of Λ(n, g) */
} r1_result;

typedef enum { R1_EXACT, R1_RING, R1_KOROBOV, R1_EXHAUSTIVE } r1_method;
typedef enum { R1_SEQ_INITIAL, R1_SEQ_RESTRICTED, R1_SEQ_EXHAUSTIVE } r1_seq_method;

/* ---- double_double.c: ~106-bit estimates, the same on every platform ---- */
typedef struct { double hi, lo; } r1_dd;           /* hi + lo, |lo| <= half an ulp of hi */
r1_dd r1_dd_from_i128(r1_i128 v);                  /* exact for |v| < 2^106 */
r1_dd r1_dd_add(r1_dd x, r1_dd y);
r1_dd r1_dd_mul(r1_dd x, r1_dd y);
r1_dd r1_dd_div(r1_dd x, r1_dd y);
r1_dd r1_dd_sqrt(r1_dd x);                         /* 0 for x <= 0 */
r1_i128 r1_dd_floor(r1_dd x);                      /* |x| < 2^126 */
r1_i128 r1_dd_ceil(r1_dd x);

/* ---- arithmetic.c ---- */
r1_i64 r1_gcd(r1_i64 a, r1_i64 b);                 /* >= 0, of |a|, |b| */
r1_i64 r1_bezout(r1_i64 a, r1_i64 b, r1_i64 *u, r1_i64 *v);  /* u·a + v·b = gcd >= 0 */
r1_i64 r1_mod(r1_i64 a, r1_i64 n);                 /* in [0, n) */
r1_i128 r1_round_ratio(r1_i128 dot, r1_i128 den);  /* floor(dot/den + 1/2), den > 0 */
uint64_t r1_isqrt(r1_u128 v);                      /* floor(sqrt(v)) */
bool r1_norm_init(r1_norm *w, r1_i64 x, r1_i64 y);   /* false unless 1 <= x, y <= R1_MAX_ASPECT */
bool r1_norm_sq(const r1_norm *w, r1_vec v, r1_i128 *out);
bool r1_dot(const r1_norm *w, r1_vec a, r1_vec b, r1_i128 *out);
r1_i128 r1_hexagonal_bound_sq(r1_i64 n, r1_i64 x, r1_i64 y);  /* floor(2nXY/√3) */
bool r1_poll(r1_control c, r1_i64 done);           /* true: cancelled */
void r1_mul_wide(r1_u128 a, r1_u128 b, r1_u128 *hi, r1_u128 *lo);  /* 256-bit a·b */

/* ---- reduce.c ---- */
bool r1_is_generator(r1_vec v, r1_i64 n);
r1_status r1_hnf(r1_i64 n, r1_vec g, r1_vec *b1, r1_vec *b2);
r1_status r1_reduce(const r1_norm *w, r1_vec b1, r1_vec b2, r1_basis *out);
bool r1_sub_multiple(r1_vec *v, r1_i128 mu, r1_vec b);   /* v -= mu·b; false on overflow */
r1_status r1_min_dist(const r1_norm *w, r1_i64 n, r1_vec g, r1_basis *out);

/* Tie-break key of a lattice: its shortest generator in the norm, folded
 * (fold = 2: swap and signs, the octant 0 <= q <= p; 1: signs, the quadrant;
 * 0: sign of the whole vector only, so p > 0 or p = 0 < q). */
typedef struct { r1_i128 norm; r1_vec v; } r1_key;
bool r1_key_less(const r1_key *a, const r1_key *b);
r1_vec r1_fold(r1_vec v, int fold);
r1_status r1_shortest_generator(const r1_norm *w, r1_i64 n, const r1_basis *basis,
                                int fold, r1_key *out);
int r1_fold_for(const r1_norm *w);                 /* 2 if X == Y else 1 */

/* ---- shells.c: integer vectors by norm ---- */
/* Calls visit(ctx, v, ‖v‖²) for every v != 0 with lo <= ‖v‖² <= hi in the
 * region of `fold` (2: octant 0 <= q <= p; 1: quadrant p, q >= 0; 0: the
 * half-plane p > 0 or p = 0 < q), row by row; `row` (or NULL) is called
 * with each row's index before its points, for progress over rows that hold
 * none.  Stops at the first non-OK status. */
typedef r1_status (*r1_point_visitor)(void *ctx, r1_vec v, r1_i128 norm);
typedef r1_status (*r1_row_visitor)(void *ctx, r1_i64 row);
r1_status r1_visit_region(const r1_norm *w, r1_i128 lo, r1_i128 hi, int fold,
                          r1_row_visitor row, r1_point_visitor visit, void *ctx);
/* About how many visits r1_visit_region makes: a progress total for the
 * searches that count their visits (counting them exactly costs a visit). */
r1_i64 r1_region_size_estimate(const r1_norm *w, r1_i128 lo, r1_i128 hi, int fold);
r1_i128 r1_max_min_dist_sq(const r1_norm *w, r1_i64 n);   /* min(bound, X²n², Y²n²) */

/* Lattices of determinant n that have b1 as a shortest vector (docs/exact-search.md#lattices-with-a-given-shortest-vector):
 * calls visit(ctx, basis) with each one's reduced basis (b1 first). */
typedef r1_status (*r1_lattice_visitor)(void *ctx, const r1_basis *basis);
r1_status r1_lattices_with_shortest(const r1_norm *w, r1_i64 n, r1_vec b1, r1_i128 norm1,
                                    r1_lattice_visitor visit, void *ctx);

/* ---- search.c ---- */
/* Squared-norm range of the paper's ring nl ± k/2, nl = sqrt(2nXY/√3). */
void r1_ring_bounds(const r1_norm *w, r1_i64 n, r1_i64 k, r1_i128 *lo, r1_i128 *hi);
r1_status r1_search(r1_method method, r1_i64 n, r1_i64 k, const r1_norm *w,
                    r1_control c, r1_result *out);
/* r1_search with options: `threads` for the exact search's shells (the
 * result does not depend on it); `reference` keeps the exact search on the
 * plain single-threaded scan (the independent path the tests compare with). */
r1_status r1_search_ex(r1_method method, r1_i64 n, r1_i64 k, const r1_norm *w, int threads,
                       bool reference, r1_control c, r1_result *out);

/* The exact search's answer for n when its optimum λ1² is `norm`: vs holds
 * every vector of that norm in the search's region (the batch search). */
r1_status r1_exact_at_norm(const r1_norm *w, r1_i64 n, r1_i128 norm, const r1_vec *vs, size_t count,
                           r1_result *out);

/* ---- exact_fast.c: the Euclidean exact search's shells, fast (docs/speed.md) ---- */
bool r1_fast_exact_applies(const r1_norm *w, r1_i64 n);
/* Best lattice (largest λ1², then smallest key) with a shortest vector of
 * norm in [lo, hi]; the same answer as the plain scan of that shell. */
r1_status r1_exact_shell_fast(const r1_norm *w, r1_i64 n, r1_i128 lo, r1_i128 hi, int threads,
                              r1_control c, bool *found, r1_i128 *best, r1_key *key);
/* Tests: candidates in [lo, hi] on rows p_first.., those the fast test passes, those the plain
 * code accepts, and accepted ones the test rejected (must be 0). */
r1_status r1_exact_shell_check(r1_i64 n, r1_i128 lo, r1_i128 hi, uint64_t p_first, uint64_t p_count,
                               r1_i64 *candidates, r1_i64 *passed, r1_i64 *accepted, r1_i64 *missed);
/* search.c: one shell of the exact search, fast or by the plain scan. */
r1_status r1_exact_shell(const r1_norm *w, r1_i64 n, r1_i128 lo, r1_i128 hi, int threads, bool reference,
                         r1_control c, bool *found, r1_i128 *best, r1_key *key);

/* ---- batch.c: many calls in one (the GIL released once), on threads ---- */
/* Item i: n[i] (or n[0] when n_count == 1) and g[i]; on failure *failed is
 * the first failing index.  sq_hi/sq_lo: λ1² as two 64-bit halves. */
r1_status r1_min_dist_many(const r1_norm *w, const r1_i64 *n, size_t n_count, const r1_i64 *g,
                           size_t count, int threads, r1_control c, r1_i64 *sq_hi, uint64_t *sq_lo,
                           r1_i64 *basis, size_t *failed);
/* Many searches, taken as they come: start runs the items on background threads,
 * wait blocks until the first `upto` items are done (or the batch stopped)
 * and returns how many leading items are done, finish joins, frees and
 * gives the batch's status. */
typedef struct batch_job r1_batch;
r1_status r1_search_many_start(r1_method method, const r1_i64 *n, size_t count, r1_i64 k, const r1_norm *w,
                               int threads, r1_control c, r1_i64 *g, r1_i64 *sq_hi, uint64_t *sq_lo,
                               r1_i64 *basis, double *seconds, r1_batch **out);
size_t r1_batch_wait(r1_batch *b, size_t upto);
void r1_batch_stop(r1_batch *b);
r1_status r1_batch_finish(r1_batch *b, size_t *failed);

/* ---- batch_exact.c: the exact search for a batch of n from one shared table ---- */
typedef struct r1_exact_table r1_exact_table;
/* *out stays NULL where a table does not pay or does not fit (then search per n). */
r1_status r1_exact_table_make(const r1_norm *w, const r1_i64 *n, size_t count, r1_control c,
                              r1_exact_table **out);
/* The exact search's result for n (equal to r1_search's), or *answered = false
 * where the table cannot decide it (then run r1_search). */
r1_status r1_exact_table_search(const r1_exact_table *t, r1_i64 n, bool *answered, r1_result *out);
void r1_exact_table_free(r1_exact_table *t);
/* Tests: the table's test beside the plain code on the first `depth` vectors
 * below the bound of each of the first `checks` n; wrong (must be 0) counts
 * disagreements. */
r1_status r1_exact_table_check(const r1_norm *w, const r1_i64 *n, size_t count, size_t checks,
                               size_t depth, r1_i64 *entries, r1_i64 *answered, r1_i64 *checked,
                               r1_i64 *accepted, r1_i64 *wrong);

/* ---- sequence.c ---- */
/* d_out holds λ1²(L(base^m, g)) for m = m_min..m_max. */
r1_status r1_sequence_search(r1_seq_method method, r1_i64 base, int m_min, int m_max,
                             r1_i64 k, const r1_vec *initial, r1_control c,
                             r1_vec *g_out, r1_i128 *d_out);
r1_status r1_sequence_d(r1_i64 base, int m_min, int m_max, r1_vec g, r1_i128 *d_out);

/* ---- anisotropic.c ---- */
typedef struct {
    r1_result lattice;
    r1_i128 omega_p, omega_q;   /* orientation in domain coordinates (Eq. 7) */
    double w_l, similarity;
} r1_aniso_result;
r1_status r1_anisotropic_search(bool exhaustive, r1_i64 n, double dx, double dy, double width,
                                const r1_norm *w, r1_control c, r1_aniso_result *out);

/* ---- points.c ---- */
/* Rows first .. first + count - 1 (a block of the whole set: progress and
 * cancel between blocks are the caller's). */
r1_status r1_fill_points_f64(r1_i64 n, r1_vec g, r1_i64 first, r1_i64 count, double *out);
r1_status r1_fill_points_f32(r1_i64 n, r1_vec g, r1_i64 first, r1_i64 count, float *out);
r1_status r1_fill_sequence_points(r1_i64 base, r1_vec g, r1_i64 first, r1_i64 count, double *out64, float *out32);

/* ---- darts.c: dart throwing in 3D (floats: output coordinates) ---- */
/* taken[i] = 1 for the darts kept: every dart with first[i] set (first may be
 * NULL), then the darts visit[0], visit[1], ... in that order, each taken
 * unless a taken dart lies closer than radius.  Darts not visited are not
 * taken.  xyz: count × 3 coordinates.  R1_EINVAL: a visit out of 0..count-1,
 * count or the darts met (first ones and visits) >= 2^31 - 1, a radius not
 * finite and > 0, a coordinate of a dart met not finite, or an extent of
 * more than 2^25 - 4 radii across them. */
r1_status r1_dart_throw(size_t count, const double *xyz, const r1_i64 *visit, size_t visits,
                        const uint8_t *first, double radius, r1_control c, uint8_t *taken);

/* ---- uv_locate.c: which UV triangle holds a UV point (floats: output coordinates) ---- */
/* found[i]: the first triangle t (in order) listed in the grid cell of point
 * i whose barycentrics b1 = p2·du + p3·dv, b2 = p4·du + p5·dv (du, dv from
 * its origin p0, p1; p = params + 6t) are >= -tolerance with b1 + b2 <=
 * 1 + tolerance; -1 for none or a point outside the grid.  bary[3i ..]:
 * then (b0, b1, b2) clipped at 0 and divided by their sum (else untouched).  The grid:
 * side_u × side_v cells, point (u, v) in cell floor((u - frame[0])·frame[2]),
 * floor((v - frame[1])·frame[3]); triangle t lists itself in the cells
 * cells[4t] .. cells[4t + 2] (u) by cells[4t + 1] .. cells[4t + 3] (v).
 * R1_EINVAL: 2^31 - 1 triangles or more, sides < 1 or over 2^26 cells, a
 * triangle's cells outside the grid or reversed, a tolerance not finite >= 0. */
r1_status r1_uv_locate(size_t triangles, const double *params, const r1_i64 *cells, r1_i64 side_u,
                       r1_i64 side_v, const double frame[4], size_t queries, const double *uv,
                       double tolerance, r1_i64 *found, double *bary);

/* ---- spatial_order.c: points along a Z-order curve (floats: output coordinates) ---- */
/* order: the indices 0..count-1 of the points xyz (count × 3) along a Z-order
 * curve over their bounding box, ties by index: point i's cell on axis a is
 * floor(((p - lo) / (hi - lo)) · (2^bits - 1)) (an extent of 0 counts as 1),
 * its code the cells' bits interleaved (bit b of axis a at bit 3b + a).
 * R1_EINVAL: bits outside 1..21, a coordinate or an axis's extent hi - lo
 * not finite. */
r1_status r1_spatial_order(size_t count, const double *xyz, int bits, r1_i64 *order);

/* ---- area_place.c: points placed by area (floats: output coordinates) ---- */
/* Point i = (x, y) of points (count × 2) goes to triangle order[k], k the
 * first with cumulative[k] > x·cumulative[T - 1] (at most last), at the
 * barycentrics of Heitz's square-to-triangle map of (u, y), u = (x·C - C[k-1])
 * / area[k] clipped to [0, 1): triangle[i], bary[3i ..] and, unless xyz is
 * NULL, xyz[3i ..] = b0·c0 + b1·c1 + b2·c2 from corners (9 per triangle).
 * cumulative, area and corners are in the curve's order: entry k is triangle
 * order[k].
 * R1_EINVAL: no triangles, last out of range or with no area, an order
 * entry out of 0..T-1. */
r1_status r1_area_place(size_t triangles, const double *cumulative, const double *area, const r1_i64 *order,
                        size_t last, const double *corners, size_t count, const double *points,
                        r1_i64 *triangle, double *bary, double *xyz);

/* ---- tile_place.c: plane-lattice points inside triangles (floats: output coordinates) ---- */
/* Triangle t (corners: 9 per triangle) is projected onto chart[t]'s plane
 * (frames: 6 per chart, the plane's unit axes e1 and e2) and into lattice
 * coefficients by inverse (2 × 2, row-major); every integer point (a, b)
 * whose barycentrics in the projected triangle are all >= -tolerance is a
 * point of t; a projected triangle with |det| <= 1e-9 · (its largest edge
 * coordinate)² (a sliver, or a triangle edge-on to the plane) has none.
 * With counts, counts[t] is the number of points of t.
 * Without (NULL), the points are written in triangle order, then a before b
 * rows: triangle[i] = first + t, bary[3i ..] (clipped to >= 0 and
 * normalised) and xyz[3i ..] = b0·c0 + b1·c1 + b2·c2; capacity must be
 * exactly the number of points.
 * R1_EINVAL: a chart outside 0..charts-1, a tolerance outside [0, 1), a
 * coordinate or inverse entry not finite, a triangle more than
 * R1_MAX_TILE_STEPS rows or steps across, or capacity not the count. */
r1_status r1_tile_place(size_t triangles, const double *corners, const r1_i64 *chart, size_t charts,
                        const double *frames, const double *inverse, double tolerance, r1_i64 first,
                        r1_i64 *counts, size_t capacity, r1_i64 *triangle, double *bary, double *xyz);

#endif
