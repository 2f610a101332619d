/* Dart throwing over a given set of 3D darts: the even scatter's inner loop.
 *
 * The darts are output coordinates, not lattice quantities, so this is the
 * one file of the core that works in floats.  A dart is taken unless a taken
 * dart lies closer than r; the distance is computed as numpy computes it,
 * sqrt((dx² + dy²) + dz²) without fused multiply-adds (the build passes
 * -ffp-contract=off), so the result equals the vectorised reference in the
 * tests bit for bit.
 *
 * Taken darts are kept in a hash of grid cells a little wider than 2r.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "r1.h"

/* Cells are 2r·(1 + 2^-20) wide, so the darts closer than r to a dart lie
 * in two cells per axis: its own and the nearer neighbour (8 in all).  With
 * at most 2^24 cells per axis, the rounding of (p - lo) / width is below
 * 2^-28 of a cell, far inside the margin of 2^-21 cells that the widening
 * leaves on each side. */
#define CELL_MARGIN (1.0 + 1.0 / (1 << 20))
#define MAX_CELLS_PER_AXIS (1 << 24)
#define POLL_EVERY 65536

typedef struct {
    int32_t x, y, z;
    int32_t head;           /* first taken dart in the cell; -1: the slot is free */
} cell_slot;

typedef struct {
    cell_slot *slots;
    size_t mask, used;      /* capacity - 1 (a power of two); occupied slots */
} cell_table;

static size_t cell_hash(int32_t x, int32_t y, int32_t z)
{
    uint64_t h = (uint64_t)(uint32_t)x * 0x9E3779B97F4A7C15u;
    h ^= (uint64_t)(uint32_t)y * 0xC2B2AE3D27D4EB4Fu;
    h ^= (uint64_t)(uint32_t)z * 0x165667B19E3779F9u;
    return (size_t)(h ^ (h >> 29));
}

static cell_slot *find(const cell_table *t, int32_t x, int32_t y, int32_t z)
{
    size_t i = cell_hash(x, y, z) & t->mask;
    for (;; i = (i + 1) & t->mask) {
        cell_slot *s = &t->slots[i];
        if (s->head < 0 || (s->x == x && s->y == y && s->z == z))
            return s;
    }
}

static bool table_init(cell_table *t, size_t capacity)
{
    t->slots = malloc(capacity * sizeof *t->slots);
    if (!t->slots)
        return false;
    for (size_t i = 0; i < capacity; i++)
        t->slots[i].head = -1;
    t->mask = capacity - 1;
    t->used = 0;
    return true;
}

/* Twice the capacity, the occupied slots moved over. */
static bool table_grow(cell_table *t)
{
    cell_table bigger;
    if (!table_init(&bigger, 2 * (t->mask + 1)))
        return false;
    for (size_t i = 0; i <= t->mask; i++)
        if (t->slots[i].head >= 0) {
            const cell_slot *s = &t->slots[i];
            *find(&bigger, s->x, s->y, s->z) = *s;
        }
    bigger.used = t->used;
    free(t->slots);
    *t = bigger;
    return true;
}

typedef struct {
    const double *xyz;
    double lo[3], width, radius;
    double near_sq, far_sq;  /* r² less and more a margin far wider than their rounding */
    int32_t *next;          /* next taken dart in the same cell, -1 at the end */
    cell_table table;
} throw_state;

/* The dart's cell, and on each axis the step (-1 or 1) to the neighbour
 * that is nearer to it. */
static void cell_of(const throw_state *s, size_t dart, int32_t cell[3], int32_t step[3])
{
    for (int k = 0; k < 3; k++) {
        double t = (s->xyz[3 * dart + k] - s->lo[k]) / s->width, c = floor(t);
        cell[k] = (int32_t)c;
        step[k] = t - c < 0.5 ? -1 : 1;
    }
}

static bool conflicts(const throw_state *s, size_t dart)
{
    int32_t c[3], step[3];
    cell_of(s, dart, c, step);
    const double *p = &s->xyz[3 * dart];
    for (int dx = 0; dx <= 1; dx++)
        for (int dy = 0; dy <= 1; dy++)
            for (int dz = 0; dz <= 1; dz++) {
                const cell_slot *slot = find(&s->table, c[0] + dx * step[0], c[1] + dy * step[1],
                                             c[2] + dz * step[2]);
                for (int32_t q = slot->head; q >= 0; q = s->next[q]) {
                    const double *o = &s->xyz[3 * (size_t)q];
                    double ex = p[0] - o[0], ey = p[1] - o[1], ez = p[2] - o[2];
                    double d = ex * ex;
                    d = d + ey * ey;
                    d = d + ez * ez;
                    /* the square decides, except within rounding of r² where the root does */
                    if (d < s->near_sq || (d < s->far_sq && sqrt(d) < s->radius))
                        return true;
                }
            }
    return false;
}

static bool take(throw_state *s, size_t dart)
{
    if (2 * (s->table.used + 1) > s->table.mask + 1 && !table_grow(&s->table))
        return false;
    int32_t c[3], step[3];
    cell_of(s, dart, c, step);
    cell_slot *slot = find(&s->table, c[0], c[1], c[2]);
    if (slot->head < 0) {
        slot->x = c[0], slot->y = c[1], slot->z = c[2];
        s->table.used++;
    }
    s->next[dart] = slot->head;
    slot->head = (int32_t)dart;
    return true;
}

/* The darts' lower corner, and false unless every coordinate is finite and
 * every axis spans at most MAX_CELLS_PER_AXIS cells. */
static bool bounds(throw_state *s, size_t count)
{
    double hi[3];
    for (int k = 0; k < 3; k++)
        s->lo[k] = hi[k] = s->xyz[k];
    for (size_t i = 0; i < 3 * count; i++) {
        double v = s->xyz[i];
        if (!isfinite(v))
            return false;
        int k = (int)(i % 3);
        s->lo[k] = v < s->lo[k] ? v : s->lo[k];
        hi[k] = v > hi[k] ? v : hi[k];
    }
    for (int k = 0; k < 3; k++)
        if (!((hi[k] - s->lo[k]) / s->width < MAX_CELLS_PER_AXIS - 2))
            return false;
    return true;
}

r1_status r1_dart_throw(size_t count, const double *xyz, const r1_i64 *visit, size_t visits,
                        const uint8_t *first, double radius, r1_control c, uint8_t *taken)
{
    if (count >= INT32_MAX || visits >= INT32_MAX || !(radius > 0) || !isfinite(radius))
        return R1_EINVAL;
    for (size_t i = 0; i < visits; i++)
        if (visit[i] < 0 || (uint64_t)visit[i] >= count)
            return R1_EINVAL;
    size_t firsts = 0;
    /* the first darts are all taken, whatever their distances */
    for (size_t i = 0; i < count; i++) {
        taken[i] = first && first[i];
        firsts += taken[i];
    }
    size_t met = firsts + visits;
    if (met == 0)
        return R1_OK;
    if (met >= INT32_MAX)
        return R1_EINVAL;
    /* The darts as they are met (the first ones, then the visits), copied so
     * that the throw reads them in sequence: the visits follow a spatial
     * curve, the darts' own order does not. */
    double *local = malloc(3 * met * sizeof *local);
    throw_state s = {.xyz = local, .width = 2.0 * radius * CELL_MARGIN, .radius = radius,
                     .near_sq = radius * radius * (1.0 - 1e-9), .far_sq = radius * radius * (1.0 + 1e-9)};
    if (!(radius > 1e-150 && radius < 1e150))      /* r² would lose its digits: the root decides every pair */
        s.near_sq = 0.0, s.far_sq = INFINITY;
    s.next = malloc(met * sizeof *s.next);
    if (!local || !s.next || !table_init(&s.table, 1024)) {
        free(local);
        free(s.next);
        return R1_ENOMEM;
    }
    size_t k = 0;
    for (size_t i = 0; i < count && first; i++)
        if (first[i])
            memcpy(&local[3 * k++], &xyz[3 * i], 3 * sizeof *local);
    for (size_t i = 0; i < visits; i++)
        memcpy(&local[3 * k++], &xyz[3 * (size_t)visit[i]], 3 * sizeof *local);
    r1_status status = bounds(&s, met) ? R1_OK : R1_EINVAL;
    if (c)
        c[2] = (r1_i64)visits;
    for (k = 0; k < firsts && status == R1_OK; k++)
        if (!take(&s, k))
            status = R1_ENOMEM;
    for (size_t i = 0; i < visits && status == R1_OK; i++, k++) {
        size_t dart = (size_t)visit[i];
        if (!taken[dart] && !conflicts(&s, k)) {
            taken[dart] = 1;
            if (!take(&s, k))
                status = R1_ENOMEM;
        }
        if ((i + 1) % POLL_EVERY == 0 && r1_poll(c, (r1_i64)(i + 1)))
            status = R1_ECANCELLED;
    }
    if (status == R1_OK && c)
        c[1] = (r1_i64)visits;
    free(local);
    free(s.next);
    free(s.table.slots);
    return status;
}
