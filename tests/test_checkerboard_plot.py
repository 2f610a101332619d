"""The numpy + OpenImageIO plotter used for the error plots."""
import numpy as np
import OpenImageIO as oiio

from rank1_lattice.plot import MARGIN, PALETTE, line_plot


def _mask(pixels, colour):
    return np.all(np.abs(pixels - np.float32(colour)) < 0.02, axis=-1)


def test_falling_series_is_drawn_from_upper_left_to_lower_right(tmp_path):
    path = tmp_path / "plot.png"
    pixels = line_plot([("a", [4, 16, 64, 256], [0.1, 0.05, 0.02, 0.005]),
                        ("b", [4, 256], [0.2, 0.01])], path, "t", "N", "error", size=(600, 400))
    assert pixels.shape == (400, 600, 3)
    read = oiio.ImageBuf(str(path))
    assert (read.spec().width, read.spec().height) == (600, 400)
    for colour in PALETTE[:2]:
        ys, xs = np.nonzero(_mask(pixels, colour))
        assert xs.size > 50
        left, right = ys[xs < np.median(xs)].mean(), ys[xs > np.median(xs)].mean()
        assert left < right                                   # image y grows downwards
    left, right, top, bottom = MARGIN
    ys, xs = np.nonzero(_mask(pixels, PALETTE[0]))
    inside = (xs >= left) & (xs <= 600 - right) & (ys >= top) & (ys <= 400 - bottom)
    assert inside.mean() > 0.9                                # the legend swatch is inside too


def test_labels_and_ticks_are_drawn_as_text():
    pixels = line_plot([("series", [1, 10], [1, 10])], None, "", "samples per pixel", "", size=(500, 300))
    dark = np.all(pixels < 0.5, axis=-1)
    bottom_margin = dark[300 - MARGIN[3] + 8:, MARGIN[0]:]
    assert bottom_margin.sum() > 100                          # tick labels and the x label
    blank = line_plot([("series", [1, 10], [1, 10])], None, "", "", "", size=(500, 300))
    assert dark.sum() > np.all(blank < 0.5, axis=-1).sum()


def test_values_a_log_axis_cannot_show_are_skipped():
    pixels = line_plot([("a", [1, 2, 3, 4], [0.5, 0.0, np.nan, 0.1])], None, size=(400, 300))
    assert np.isfinite(pixels).all() and _mask(pixels, PALETTE[0]).any()
