/* An order of 3D points along a Z-order (Morton) curve over their bounding
 * box, ties by index (rank1_lattice/scatter/spatial.py documents the rule
 * and keeps numpy's version as the reference).  Floats: the points are
 * output coordinates.  A point's cell on each axis is
 * floor(((p - lo) / (hi - lo)) · (2^bits - 1)), computed as numpy does
 * (no fused multiply-adds), so the order is numpy's stable argsort of the
 * same codes, exactly.  The codes are sorted by an LSD radix sort on 16-bit
 * digits, which is stable. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "r1.h"

#define DIGIT_BITS 12
#define DIGITS (1 << DIGIT_BITS)

/* bit b of v (below 2^21) moved to bit 3b */
static uint64_t spread_bits(uint64_t v)
{
    v = (v | v << 32) & 0x1F00000000FFFFu;
    v = (v | v << 16) & 0x1F0000FF0000FFu;
    v = (v | v << 8) & 0x100F00F00F00F00Fu;
    v = (v | v << 4) & 0x10C30C30C30C30C3u;
    v = (v | v << 2) & 0x1249249249249249u;
    return v;
}

r1_status r1_spatial_order(size_t count, const double *xyz, int bits, r1_i64 *order)
{
    if (bits < 1 || bits > 21)
        return R1_EINVAL;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < count; i++)
        for (int a = 0; a < 3; a++) {
            double p = xyz[3 * i + a];
            if (!isfinite(p))
                return R1_EINVAL;
            lo[a] = p < lo[a] ? p : lo[a];
            hi[a] = p > hi[a] ? p : hi[a];
        }
    double extent[3];
    for (int a = 0; a < 3; a++) {
        if (count && !isfinite(hi[a] - lo[a]))
            return R1_EINVAL;
        extent[a] = hi[a] > lo[a] ? hi[a] - lo[a] : 1.0;
    }
    uint64_t *code = malloc((count ? count : 1) * 2 * sizeof *code);
    r1_i64 *spare = malloc((count ? count : 1) * sizeof *spare);
    size_t *start = malloc((DIGITS + 1) * sizeof *start);
    if (!code || !spare || !start) {
        free(code);
        free(spare);
        free(start);
        return R1_ENOMEM;
    }
    const double cells = (double)((1 << bits) - 1);
    for (size_t i = 0; i < count; i++) {
        uint64_t c = 0;
        for (int a = 0; a < 3; a++)
            c |= spread_bits((uint64_t)floor((xyz[3 * i + a] - lo[a]) / extent[a] * cells)) << a;
        code[i] = c;
        order[i] = (r1_i64)i;
    }
    /* ping-pong between (code, order) and (code + count, spare), one digit a pass */
    uint64_t *key = code, *key_out = code + count;
    r1_i64 *item = order, *item_out = spare;
    int passes = (3 * bits + DIGIT_BITS - 1) / DIGIT_BITS;
    for (int pass = 0; pass < passes; pass++) {
        int shift = pass * DIGIT_BITS;
        memset(start, 0, (DIGITS + 1) * sizeof *start);
        for (size_t i = 0; i < count; i++)
            start[((key[i] >> shift) & (DIGITS - 1)) + 1]++;
        for (size_t d = 0; d < DIGITS; d++)
            start[d + 1] += start[d];
        for (size_t i = 0; i < count; i++) {
            size_t at = start[(key[i] >> shift) & (DIGITS - 1)]++;
            key_out[at] = key[i];
            item_out[at] = item[i];
        }
        uint64_t *k = key;
        key = key_out;
        key_out = k;
        r1_i64 *t = item;
        item = item_out;
        item_out = t;
    }
    if (item != order)
        memcpy(order, item, count * sizeof *order);
    free(code);
    free(spare);
    free(start);
    return R1_OK;
}
