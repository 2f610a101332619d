"""The lattice texture's domain: the whole torus (tileable) or the image with a margin.

A lattice is periodic, so a reconstruction over the unit torus blends the
image's right edge into its left and its top into its bottom.  That suits a
tileable source; for any other it puts a seam of wrong values one texel
wide along two edges, which on smooth images costs more than everything
else (16 times the plain texture's MSE on smooth value noise).  So by
default the lattice covers the image plus a margin of `pad` pixels beyond
its right and top edges, where the wrap happens out of sight:
the source sits at the bottom-left of a (W + pad) x (H + pad) raster (the
margin filled by repeating the edge pixels, for the cell averages and the
choice of lattice), and the least-squares fit gives the margin's pixels no
weight, so its samples serve the image's edges.  Texture coordinates map
to the torus by u' = u W / (W + pad), v' = v H / (H + pad).
"""
import math

import numpy as np

PAD_SPACINGS = 2.0        # the margin, in lattice spacings: the reach of a linear kernel and one more


def pad_for(n, width, height, tileable=False):
    """(px, py): the margin in pixels, 0 for a tileable texture."""
    if tileable:
        return (0, 0)
    pad = max(1, math.ceil(PAD_SPACINGS * math.sqrt(width * height / n)))
    return (pad, pad)


def padded(pixels, pad):
    """(pixels with the margin, (H', W') weights: 1 on the image, 0 on the margin)."""
    px, py = pad
    if px == py == 0:
        return pixels, None
    height, width, _ = pixels.shape
    out = np.pad(pixels, ((py, 0), (0, px), (0, 0)), mode="edge")
    mask = np.zeros(out.shape[:2], dtype=np.float32)
    mask[py:, :width] = 1.0
    return out, mask


def uv_scale(source_size, pad):
    """(sx, sy): texture coordinates of the image -> the torus."""
    (width, height), (px, py) = source_size, pad
    return width / (width + px), height / (height + py)
