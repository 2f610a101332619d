"""UV islands of a Surface, and the UV points that come too close across them.

Two triangles are in one island when they share an edge whose two corners
have the same 3D position and the same UV on both sides; an edge that no
other triangle of the island shares is an island border (a seam, or the
mesh's own border).  A UV lattice keeps its spacing inside an island, but
across a seam two islands' points are placed independently: they can come
arbitrarily close in 3D, or coincide on the seam edge itself.

A seam inside one island (a cut: the edge's two sides have different UVs)
counts the same way: a pair whose 3D step does not match its UV step
mapped by either point's triangle (off by more than half the step) lies
across a cut, or across islands.  Only points near a seam are tested, so a
fold of the surface away from the seams is left alone.

`too_close` takes the points within about one spacing of an island border
(a point closer than half a spacing to a point of another island is, unless
the surface folds sharply there), finds their pairs closer than
SEAM_SPACING × the spacing in 3D, and drops, of every such pair across two
islands, one point: the later in lattice order, greedily in index order
(dart throwing), so the survivors do not depend on points after them.
"""
import numpy as np

from ..limits import check_allocation
from .disks import throw
from .pairs import bounds, close_pairs
from .sorting import sort_by_key
from .threads import in_parts

SEAM_SPACING = 0.5        # of the in-island spacing: the closest a cross-island pair may be


def _ids(rows):
    """An integer id per distinct row of a float array.  The rows are hashed to one integer
    that leaves room for the row's index below it, so one plain sort groups them (several
    times faster than sorting the rows, or an argsort); a hash shared by two different
    rows, which the check below finds, falls back to sorting the rows."""
    rows = np.ascontiguousarray(rows, dtype=np.float64) + 0.0         # -0.0 and 0.0 alike
    bits = rows.view(np.uint64)
    key = np.zeros(len(rows), np.uint64)
    with np.errstate(over="ignore"):
        for column in bits.T:
            key = (key ^ column) * np.uint64(0x9E3779B97F4A7C15)
            key ^= key >> np.uint64(29)
    room = max(len(rows).bit_length(), 1) + 2
    row, hashed = sort_by_key((key >> np.uint64(room)).astype(np.int64))
    new = np.ones(len(row), bool)
    new[1:] = hashed[1:] != hashed[:-1]
    ids = np.empty(len(row), np.int64)
    ids[row] = np.cumsum(new) - 1
    first = row[new]                    # the lowest row of each hash
    if np.array_equal(rows, rows[first[ids]]):
        return ids
    packed = rows.view(np.dtype((np.void, rows.dtype.itemsize * rows.shape[1]))).ravel()
    return np.unique(packed, return_inverse=True)[1].ravel()


def islands(surface):
    """(island id per triangle, (T, 3) bool: edge k = corners k, k+1 is an island border)."""
    count = surface.count
    corner = _ids(np.concatenate([surface.corners, surface.uv], axis=2).reshape(-1, 5)).reshape(count, 3)
    a, b = corner, np.roll(corner, -1, axis=1)
    key = (np.minimum(a, b) * (3 * count) + np.maximum(a, b)).ravel()
    order, sorted_key = sort_by_key(key)
    same = np.flatnonzero(sorted_key[1:] == sorted_key[:-1])
    shared = np.zeros(3 * count, bool)
    shared[order[same]] = shared[order[same + 1]] = True
    t1, t2 = order[same] // 3, order[same + 1] // 3
    return _components(count, t1, t2), ~shared.reshape(count, 3)


def _components(count, t1, t2):
    """Connected components of the graph with edges (t1, t2): the smallest node of each.
    Hook and compress: every root with an edge to a smaller root points at the smallest
    such root, then every node jumps to its root; the trees merge in a few rounds (a label
    pulled along the edges one step a round took ~200 rounds on a 400 × 250 grid)."""
    parent = np.arange(count)
    while len(t1):
        r1, r2 = parent[t1], parent[t2]           # roots: the parents are compressed
        low, high = np.minimum(r1, r2), np.maximum(r1, r2)
        apart = low != high
        if not apart.any():
            return parent
        t1, t2, low, high = t1[apart], t2[apart], low[apart], high[apart]
        np.minimum.at(parent, high, low)           # a root's new parent is smaller: no cycles
        while True:
            jumped = parent[parent]
            if np.array_equal(jumped, parent):
                break
            parent = jumped
    return parent


def _near_borders(surface, border, positions, spacing):
    """Mask of the points within about one spacing of an island border: the borders are
    sampled every half spacing, and a point is near when its grid cell (one spacing wide)
    touches a cell with a sample."""
    p = surface.corners
    t, k = np.nonzero(border)
    a, b = p[t, k], p[t, (k + 1) % 3]
    steps = np.ceil(np.linalg.norm(b - a, axis=1) / (0.5 * spacing)).astype(np.int64) + 1
    check_allocation(int(steps.sum()) * 48, f"{int(steps.sum())} seam samples")
    at = (np.arange(int(steps.sum())) - np.repeat(np.cumsum(steps) - steps, steps)) / np.repeat(np.maximum(steps - 1, 1), steps)
    samples = np.repeat(a, steps, axis=0) + at[:, None] * np.repeat(b - a, steps, axis=0)
    low, high = bounds(p.reshape(-1, 3))                 # the points lie on the triangles
    lo = low - 2 * spacing
    size = np.floor((high - lo) / spacing).astype(np.int64) + 3

    def keys(q):
        c = np.floor((q - lo) / spacing).astype(np.int64)
        return (c[:, 0] * size[1] + c[:, 1]) * size[2] + c[:, 2]

    near = np.unique(keys(samples))
    offsets = [(dx * size[1] + dy) * size[2] + dz for dx in (-1, 0, 1) for dy in (-1, 0, 1) for dz in (-1, 0, 1)]
    marked = np.unique((near[:, None] + np.array(offsets)[None, :]).ravel())
    return np.concatenate(in_parts(lambda start, stop: _members(keys(positions[start:stop]), marked), len(positions)))


def _members(values, sorted_unique):
    """values in sorted_unique, by binary search (np.isin sorts the values too)."""
    at = np.minimum(np.searchsorted(sorted_unique, values), len(sorted_unique) - 1)
    return sorted_unique.take(at) == values


def too_close(surface, triangle, positions, uv, spacing):
    """Mask of the points (in index order) that go: see the module text."""
    drop = np.zeros(len(positions), bool)
    if len(positions) < 2 or not spacing > 0:
        return drop
    island, border = surface.computed("islands", islands)
    if not border.any():
        return drop
    candidate = np.flatnonzero(_near_borders(surface, border, positions, spacing))
    i, j, _ = close_pairs(positions[candidate], SEAM_SPACING * spacing)
    a, b = candidate[i], candidate[j]
    # Across a seam: another island, or the same island reached through a cut, where the UV
    # step does not match the 3D step (on one side of a seam, P(uv_b) ≈ P_a + J·(uv_b − uv_a)),
    # mapped by either point's triangle.
    # Two points of one triangle match by construction (P is affine there), so only pairs of
    # two triangles of one island are tested (a UV sphere's crowded poles have many pairs).
    ta, tb = triangle[a], triangle[b]
    across = island[ta] != island[tb]
    same = np.flatnonzero(~across & (ta != tb))
    a_same, b_same = a[same], b[same]
    step = positions[b_same] - positions[a_same]
    limit = 0.5 * np.linalg.norm(step, axis=1) + 1e-12 * spacing
    uv_step = uv[b_same] - uv[a_same]
    # one Jacobian per triangle: the pairs near a seam share few triangles
    triangles, which = np.unique(np.concatenate([ta[same], tb[same]]), return_inverse=True)
    jacobian = surface.uv_jacobians(triangles)[0]
    for end in np.split(which.ravel(), 2):
        j_end = jacobian[end]
        predicted = j_end[:, :, 0] * uv_step[:, :1] + j_end[:, :, 1] * uv_step[:, 1:]
        across[same] |= np.linalg.norm(step - predicted, axis=1) > limit
    kept = throw(i[across], j[across], np.arange(len(candidate)), len(candidate))
    drop[candidate[~kept]] = True
    return drop
