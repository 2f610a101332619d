/* Which UV triangle holds each UV point: a uniform grid over the triangles
 * (rank1_lattice/scatter/uv_grid.py sets it up and documents the rules).
 * Floats: UV coordinates are output coordinates.  The barycentric test is
 * the one numpy computed before, operation for operation (no fused
 * multiply-adds: -ffp-contract=off), so the answers are the same. */
#include <math.h>
#include <stdlib.h>

#include "r1.h"

#define MAX_GRID_CELLS ((r1_i64)1 << 26)

/* Each cell's triangles, in triangle order: start[c] .. start[c + 1] of
 * entry.  Two passes, count and fill; the fill goes triangle by triangle,
 * so a cell's list is in increasing order.  Cells are numbered column by
 * column (u, then v): consecutive points of a lattice lie close in u (u
 * moves by g1/n), so consecutive queries stay in a few columns of cells,
 * whose lists lie side by side. */
static r1_status bucket(size_t triangles, const r1_i64 *cells, r1_i64 side_v, r1_i64 cell_count,
                        size_t **start_out, int32_t **entry_out)
{
    size_t *start = calloc((size_t)cell_count + 1, sizeof *start);
    if (!start)
        return R1_ENOMEM;
    size_t total = 0;
    for (size_t t = 0; t < triangles; t++) {
        const r1_i64 *c = cells + 4 * t;
        for (r1_i64 u = c[0]; u <= c[2]; u++)
            for (r1_i64 v = c[1]; v <= c[3]; v++)
                start[u * side_v + v + 1]++;
        total += (size_t)((c[2] - c[0] + 1) * (c[3] - c[1] + 1));
    }
    for (r1_i64 k = 0; k < cell_count; k++)
        start[k + 1] += start[k];
    int32_t *entry = malloc((total ? total : 1) * sizeof *entry);
    size_t *next = malloc((size_t)cell_count * sizeof *next);
    if (!entry || !next) {
        free(start);
        free(entry);
        free(next);
        return R1_ENOMEM;
    }
    for (r1_i64 k = 0; k < cell_count; k++)
        next[k] = start[k];
    for (size_t t = 0; t < triangles; t++) {
        const r1_i64 *c = cells + 4 * t;
        for (r1_i64 u = c[0]; u <= c[2]; u++)
            for (r1_i64 v = c[1]; v <= c[3]; v++)
                entry[next[u * side_v + v]++] = (int32_t)t;
    }
    free(next);
    *start_out = start;
    *entry_out = entry;
    return R1_OK;
}

/* (b0, b1, b2) clipped to the triangle: an edge's tolerance let them stray */
static void clipped(double b1, double b2, double *out)
{
    b1 = b1 < 0.0 ? 0.0 : b1;
    b2 = b2 < 0.0 ? 0.0 : b2;
    double b0 = 1.0 - b1 - b2;
    b0 = b0 < 0.0 ? 0.0 : b0;
    double total = b0 + b1 + b2;     /* 1 unless a tolerance was clipped */
    out[0] = b0 / total;
    out[1] = b1 / total;
    out[2] = b2 / total;
}

r1_status r1_uv_locate(size_t triangles, const double *params, const r1_i64 *cells, r1_i64 side_u,
                       r1_i64 side_v, const double frame[4], size_t queries, const double *uv,
                       double tolerance, r1_i64 *found, double *bary)
{
    if (triangles >= INT32_MAX || side_u < 1 || side_v < 1 || side_u > MAX_GRID_CELLS / side_v ||
        !(tolerance >= 0) || !isfinite(tolerance))
        return R1_EINVAL;
    for (size_t t = 0; t < triangles; t++) {
        const r1_i64 *c = cells + 4 * t;
        if (c[0] < 0 || c[1] < 0 || c[0] > c[2] || c[1] > c[3] || c[2] >= side_u || c[3] >= side_v)
            return R1_EINVAL;
    }
    size_t *start;
    int32_t *entry;
    r1_status s = bucket(triangles, cells, side_v, side_u * side_v, &start, &entry);
    if (s != R1_OK)
        return s;
    const double low = -tolerance, high = 1.0 + tolerance;
    for (size_t i = 0; i < queries; i++) {
        double u = uv[2 * i], v = uv[2 * i + 1];
        double cu = floor((u - frame[0]) * frame[2]), cv = floor((v - frame[1]) * frame[3]);
        found[i] = -1;
        if (!(cu >= 0 && cu < (double)side_u && cv >= 0 && cv < (double)side_v))
            continue;
        r1_i64 cell = (r1_i64)cu * side_v + (r1_i64)cv;
        for (size_t e = start[cell]; e < start[cell + 1]; e++) {
            const double *p = params + 6 * (size_t)entry[e];
            double du = u - p[0], dv = v - p[1];
            double b1 = p[2] * du + p[3] * dv, b2 = p[4] * du + p[5] * dv;
            if (b1 >= low && b2 >= low && b1 + b2 <= high) {
                found[i] = entry[e];
                clipped(b1, b2, bary + 3 * i);
                break;
            }
        }
    }
    free(start);
    free(entry);
    return R1_OK;
}
