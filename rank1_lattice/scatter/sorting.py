"""A stable sort of non-negative integer keys that is several times faster than an
argsort: each key is packed with its item's index below it (key << bits | item) and
the packed integers are sorted plainly (the UV lookup's cells and queries, the seams'
edges and corner hashes, the dart throw's edges)."""
import numpy as np


def sort_by_key(keys):
    """(items sorted by key, stable; their keys) for non-negative int64 `keys`; a key
    that would not fit in 63 bits with the index takes the argsort."""
    bits = max(int(len(keys)).bit_length(), 1)
    if len(keys) and int(keys.max()).bit_length() + bits > 62:
        order = np.argsort(keys, kind="stable")
        return order, keys.take(order)
    packed = (keys << bits) | np.arange(len(keys), dtype=np.int64)
    packed.sort()
    return packed & ((1 << bits) - 1), packed >> bits
