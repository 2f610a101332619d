/* Lattice points inside triangles: the tiled even Area spread's placement
 * (rank1_lattice/scatter/tiled.py documents it).  Each triangle is projected
 * onto its chart's plane, and every point of the plane lattice (the integer
 * combinations of its basis) that lies in the projected triangle is placed at
 * the same barycentrics of the 3D triangle.  Floats: the points are output
 * coordinates; the lattice coefficients a, b are integers. */
#include <math.h>

#include "r1.h"

#define SLIVER 1e-9

/* A triangle's corners in lattice coefficients, c, and the corners of the triangle
 * where every barycentric is at least -tolerance, e: c_k + 3·tolerance·(c_k - centroid)
 * (the corner where w_k = 1 + 2·tolerance and the others -tolerance), whose rows are
 * walked. */
typedef struct {
    double c[3][2], e[3][2], det;
    double a_low, a_high, b_low, b_high;
} projected;

static bool project(const double *corners, const double *frame, const double *inverse, double tolerance,
                    projected *p)
{
    for (int k = 0; k < 3; k++) {
        const double *x = corners + 3 * k;
        double u = x[0] * frame[0] + x[1] * frame[1] + x[2] * frame[2];
        double v = x[0] * frame[3] + x[1] * frame[4] + x[2] * frame[5];
        p->c[k][0] = inverse[0] * u + inverse[1] * v;
        p->c[k][1] = inverse[2] * u + inverse[3] * v;
    }
    for (int j = 0; j < 2; j++) {
        double centre = (p->c[0][j] + p->c[1][j] + p->c[2][j]) / 3.0;
        for (int k = 0; k < 3; k++)
            p->e[k][j] = p->c[k][j] + 3.0 * tolerance * (p->c[k][j] - centre);
    }
    double e1a = p->c[1][0] - p->c[0][0], e1b = p->c[1][1] - p->c[0][1];
    double e2a = p->c[2][0] - p->c[0][0], e2b = p->c[2][1] - p->c[0][1];
    p->det = e1a * e2b - e1b * e2a;
    /* thinner than SLIVER of its extent squared: no area worth a point, and barycentrics
     * that rounding would decide */
    double extent = fmax(fmax(fabs(e1a), fabs(e1b)), fmax(fabs(e2a), fabs(e2b)));
    if (fabs(p->det) <= SLIVER * extent * extent)
        p->det = 0.0;
    double lo_a = fmin(p->e[0][0], fmin(p->e[1][0], p->e[2][0])), hi_a = fmax(p->e[0][0], fmax(p->e[1][0], p->e[2][0]));
    double lo_b = fmin(p->e[0][1], fmin(p->e[1][1], p->e[2][1])), hi_b = fmax(p->e[0][1], fmax(p->e[1][1], p->e[2][1]));
    p->a_low = floor(lo_a), p->a_high = ceil(hi_a);
    p->b_low = floor(lo_b), p->b_high = ceil(hi_b);
    return isfinite(p->det) && isfinite(p->a_low + p->a_high + p->b_low + p->b_high);
}

/* The a-interval of row b: where the row's line meets the edges of e (each x
 * clamped to its edge's span, so a nearly level edge cannot throw it far; a level edge
 * on the row needs no case of its own, as the other two edges meet the row at its
 * ends), or false where the line misses the triangle. */
static bool row_span(const projected *p, double b, double *low, double *high)
{
    bool met = false;
    for (int k = 0; k < 3; k++) {
        const double *s = p->e[k], *e = p->e[(k + 1) % 3];
        double slack = 1e-9 * (1.0 + fabs(b));
        if (!(b >= fmin(s[1], e[1]) - slack && b <= fmax(s[1], e[1]) + slack))
            continue;
        double dy = e[1] - s[1];
        double x = dy != 0.0 ? s[0] + (b - s[1]) * ((e[0] - s[0]) / dy) : s[0];
        x = fmin(fmax(x, fmin(s[0], e[0])), fmax(s[0], e[0]));
        *low = met ? fmin(*low, x) : x;
        *high = met ? fmax(*high, x) : x;
        met = true;
    }
    return met;
}

/* The points of one triangle, counted; the first `room` are written where triangle is
 * not NULL.  Each row's span of e is widened by a step on each side, for rounding, and
 * every point in it tested by its barycentrics, so the test alone decides (a point on
 * an edge that two triangles share goes to both; the spread's throw keeps one). */
static size_t triangle_points(const projected *p, const double *corners, r1_i64 index, double tolerance,
                              size_t room, r1_i64 *triangle, double *bary, double *xyz)
{
    if (p->det == 0.0)
        return 0;
    size_t found = 0;
    double inv = 1.0 / p->det;
    for (double b = p->b_low; b <= p->b_high; b += 1.0) {
        double low, high;
        if (!row_span(p, b, &low, &high))
            continue;
        for (double a = floor(low) - 1.0; a <= ceil(high) + 1.0; a += 1.0) {
            double da = a - p->c[0][0], db = b - p->c[0][1];
            double w1 = (da * (p->c[2][1] - p->c[0][1]) - db * (p->c[2][0] - p->c[0][0])) * inv;
            double w2 = ((p->c[1][0] - p->c[0][0]) * db - (p->c[1][1] - p->c[0][1]) * da) * inv;
            double w0 = 1.0 - w1 - w2;
            if (!(w0 >= -tolerance && w1 >= -tolerance && w2 >= -tolerance))
                continue;
            if (triangle && found < room) {
                /* clipped onto the triangle, so the point lies on the surface */
                w0 = fmax(w0, 0.0), w1 = fmax(w1, 0.0), w2 = fmax(w2, 0.0);
                double sum = w0 + w1 + w2;
                w0 /= sum, w1 /= sum, w2 /= sum;
                triangle[found] = index;
                bary[3 * found] = w0, bary[3 * found + 1] = w1, bary[3 * found + 2] = w2;
                for (int k = 0; k < 3; k++)
                    xyz[3 * found + k] = w0 * corners[k] + w1 * corners[3 + k] + w2 * corners[6 + k];
            }
            found++;
        }
    }
    return found;
}

r1_status r1_tile_place(size_t triangles, const double *corners, const r1_i64 *chart, size_t charts,
                        const double *frames, const double *inverse, double tolerance, r1_i64 first,
                        r1_i64 *counts, size_t capacity, r1_i64 *triangle, double *bary, double *xyz)
{
    if (!(tolerance >= 0.0 && tolerance < 1.0))
        return R1_EINVAL;
    for (int k = 0; k < 4; k++)
        if (!isfinite(inverse[k]))
            return R1_EINVAL;
    size_t placed = 0;
    for (size_t t = 0; t < triangles; t++) {
        if (chart[t] < 0 || (size_t)chart[t] >= charts)
            return R1_EINVAL;
        projected p;
        const double *c = corners + 9 * t;
        if (!project(c, frames + 6 * chart[t], inverse, tolerance, &p))
            return R1_EINVAL;
        /* too many rows, or too wide a row, to walk: a lattice far too fine for the triangle */
        if (p.b_high - p.b_low > R1_MAX_TILE_STEPS || p.a_high - p.a_low > R1_MAX_TILE_STEPS)
            return R1_EINVAL;
        if (counts) {
            counts[t] = (r1_i64)triangle_points(&p, c, 0, tolerance, 0, NULL, NULL, NULL);
            continue;
        }
        size_t here = triangle_points(&p, c, first + (r1_i64)t, tolerance, capacity - placed, triangle + placed,
                                      bary + 3 * placed, xyz + 3 * placed);
        if (here > capacity - placed)
            return R1_EINVAL;
        placed += here;
    }
    if (!counts && placed != capacity)
        return R1_EINVAL;
    return R1_OK;
}
