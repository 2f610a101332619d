/* Points placed on a surface by area: the direct Area placement's map
 * (rank1_lattice/scatter/placement.py documents it and keeps numpy's
 * version as the reference).  Floats: the points are output coordinates.
 * Every step is the one numpy computes, operation for operation (no fused
 * multiply-adds), so the answers are the same bit for bit. */
#include <math.h>
#include <stdlib.h>

#include "r1.h"

#define BLOCK 64
#if defined(__GNUC__) || defined(__clang__)
#define PREFETCH(address) __builtin_prefetch(address)
#else
#define PREFETCH(address) ((void)(address))
#endif

/* the first k in low..high - 1 with cumulative[k] > target, else high
 * (numpy's searchsorted, side right, on a range known to hold the answer) */
static size_t first_above(const double *cumulative, size_t low, size_t high, double target)
{
    while (low < high) {
        size_t middle = low + (high - low) / 2;
        if (cumulative[middle] > target)
            high = middle;
        else
            low = middle + 1;
    }
    return low;
}

/* A guide to the search: edge j = j·(total / buckets), guide[j] = the answer
 * for target edge j.  The answer only grows with the target, so a target in
 * [edge j, edge j + 1) has its answer in guide[j] .. guide[j + 1]; a binary
 * search over the whole table missed the cache at every step. */
typedef struct {
    size_t *guide, buckets;
    double width;
} area_guide;

static double edge(const area_guide *g, size_t j)
{
    return (double)j * g->width;
}

static bool guide_init(area_guide *g, const double *cumulative, size_t triangles)
{
    g->buckets = triangles;
    g->width = cumulative[triangles - 1] / (double)triangles;
    g->guide = malloc((g->buckets + 2) * sizeof *g->guide);
    if (!g->guide)
        return false;
    size_t k = 0;
    for (size_t j = 0; j <= g->buckets + 1; j++) {
        double e = edge(g, j);
        while (k < triangles && !(cumulative[k] > e))
            k++;
        g->guide[j] = k;
    }
    return true;
}

static size_t guided_first_above(const area_guide *g, const double *cumulative, size_t triangles, double target)
{
    if (!(target >= 0.0 && g->width > 0.0))          /* not reached for x in [0, 1) */
        return first_above(cumulative, 0, triangles, target);
    double guess = target / g->width;
    size_t j = guess < (double)g->buckets ? (size_t)guess : g->buckets;
    while (j > 0 && edge(g, j) > target)             /* the division's rounding */
        j--;
    while (j < g->buckets && !(edge(g, j + 1) > target))
        j++;
    if (!(edge(g, j + 1) > target))                   /* past the last edge: search the rest */
        return first_above(cumulative, g->guide[j], triangles, target);
    size_t high = g->guide[j + 1] < triangles ? g->guide[j + 1] + 1 : triangles;
    return first_above(cumulative, g->guide[j], high, target);
}

r1_status r1_area_place(size_t triangles, const double *cumulative, const double *area, const r1_i64 *order,
                        size_t last, const double *corners, size_t count, const double *points,
                        r1_i64 *triangle, double *bary, double *xyz)
{
    if (triangles == 0 || last >= triangles || !(area[last] > 0))
        return R1_EINVAL;
    for (size_t k = 0; k < triangles; k++)
        if (order[k] < 0 || (size_t)order[k] >= triangles)
            return R1_EINVAL;
    const double total = cumulative[triangles - 1];
    const double below_one = nextafter(1.0, 0.0);
    area_guide guide;
    if (!guide_init(&guide, cumulative, triangles))
        return R1_ENOMEM;
    /* In blocks: each point's triangle first, its data fetched ahead, then the
     * map; the points land in random triangles, so one at a time waited on
     * memory for every triangle. */
    size_t found[BLOCK];
    for (size_t first = 0; first < count; first += BLOCK) {
        size_t block = count - first < BLOCK ? count - first : BLOCK;
        for (size_t b = 0; b < block; b++) {
            double guess = points[2 * (first + b)] * total / guide.width;
            if (guess >= 0.0 && guess < (double)guide.buckets)
                PREFETCH(guide.guide + (size_t)guess);
        }
        for (size_t b = 0; b < block; b++) {
            size_t k = guided_first_above(&guide, cumulative, triangles, points[2 * (first + b)] * total);
            k = k < last ? k : last;
            found[b] = k;
            PREFETCH(corners + 9 * k);
            PREFETCH(corners + 9 * k + 8);
            PREFETCH(area + k);
            PREFETCH(order + k);
        }
        for (size_t b = 0; b < block; b++) {
            size_t i = first + b, k = found[b];
            double x = points[2 * i], y = points[2 * i + 1];
            double target = x * total;
            double below = k > 0 ? cumulative[k - 1] : 0.0;
            double u = (target - below) / area[k];
            u = u < 0.0 ? 0.0 : u;                  /* numpy's clip: max, then min */
            u = u > below_one ? below_one : u;
            bool upper = y > u;
            double b0 = upper ? 0.5 * u : u - 0.5 * y;
            double b1 = upper ? y - 0.5 * u : 0.5 * y;
            double b2 = 1.0 - b0 - b1;
            triangle[i] = order[k];
            bary[3 * i] = b0;
            bary[3 * i + 1] = b1;
            bary[3 * i + 2] = b2;
            if (xyz) {
                const double *c = corners + 9 * k;
                for (int a = 0; a < 3; a++)
                    xyz[3 * i + a] = b0 * c[a] + b1 * c[3 + a] + b2 * c[6 + a];
            }
        }
    }
    free(guide.guide);
    return R1_OK;
}
