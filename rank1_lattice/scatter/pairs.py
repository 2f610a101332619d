"""Every pair of 3D points closer than a radius, through a uniform grid of
cells as wide as the radius (numpy only).

The points are put in cell order; each occupied cell is paired with itself
and with the 13 neighbour cells that come after it (the other 13 are the
same pairs seen from the other side), and every point pair of two paired
cells is measured.  With about one point per cell that is ~14 distance
tests per point, all in a few vectorised passes.
"""
import numpy as np

from ..limits import check_allocation

# (dx, dy, dz) of the 13 neighbours that come after a cell in (x, y, z) order
HALF_NEIGHBOURS = [(dx, dy, dz) for dx in (-1, 0, 1) for dy in (-1, 0, 1) for dz in (-1, 0, 1)
                   if (dx, dy, dz) > (0, 0, 0)]
PAIR_BLOCK = 1 << 22      # candidate pairs measured per pass


def bounds(points):
    """Per-axis min and max of (N, 3) points, one column at a time (a reduction over
    axis 0 of a narrow array is several times slower)."""
    return (np.array([points[:, k].min() for k in range(3)]),
            np.array([points[:, k].max() for k in range(3)]))


def close_pairs(positions, radius):
    """(i, j, distance) of every pair i < j with |p_i - p_j| < radius."""
    positions = np.asarray(positions, dtype=np.float64)
    empty = (np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0))
    if len(positions) < 2 or not radius > 0:
        return empty
    lo = positions.min(axis=0)
    cell = np.floor((positions - lo) / radius).astype(np.int64)
    side = cell.max(axis=0) + 3                       # a margin of one cell on each side
    cell += 1
    key = (cell[:, 0] * side[1] + cell[:, 1]) * side[2] + cell[:, 2]
    order = np.argsort(key, kind="stable")
    key = key[order]
    cells, start, count = np.unique(key, return_index=True, return_counts=True)
    found = [empty]
    # the coordinates in cell order: the candidates of a cell pair read neighbouring entries
    columns = [positions[:, k].take(order) for k in range(3)]
    for offset in [(0, 0, 0)] + HALF_NEIGHBOURS:
        shift = (offset[0] * side[1] + offset[1]) * side[2] + offset[2]
        where = np.searchsorted(cells, cells + shift)
        where = np.minimum(where, len(cells) - 1)
        hit = np.flatnonzero(cells[where] == cells + shift)
        a, b = hit, where[hit]
        na, nb = count[a], count[b]
        per = na * nb
        total = int(per.sum())
        check_allocation(min(total, PAIR_BLOCK) * 64, f"{total} neighbour candidates")
        # cell pairs in blocks of about PAIR_BLOCK point pairs each
        cut = np.searchsorted(np.cumsum(per), np.arange(PAIR_BLOCK, total, PAIR_BLOCK))
        for block in np.split(np.arange(len(a)), np.unique(cut)):
            if len(block) == 0:
                continue
            p_per = per[block]
            sub = int(p_per.sum())
            local = np.arange(sub, dtype=np.int64) - np.repeat(np.cumsum(p_per) - p_per, p_per)
            rep_nb = np.repeat(nb[block], p_per)
            i = np.repeat(start[a[block]], p_per) + local // rep_nb
            j = np.repeat(start[b[block]], p_per) + local % rep_nb
            if offset == (0, 0, 0):
                keep = i < j
                i, j = i[keep], j[keep]
            d = np.zeros(len(i))
            for axis in columns:
                d += (axis.take(i) - axis.take(j)) ** 2
            np.sqrt(d, out=d)
            near = np.flatnonzero(d < radius)
            i, j, d = order.take(i.take(near)), order.take(j.take(near)), d.take(near)
            found.append((np.minimum(i, j), np.maximum(i, j), d))
    return tuple(np.concatenate(parts) for parts in zip(*found))
