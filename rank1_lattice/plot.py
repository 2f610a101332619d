"""A small line plotter (numpy + OpenImageIO) for log-log error plots.

Blender's Python has no matplotlib, so plots that open inside Blender are
drawn here: lines with markers, axes with decade ticks, grid, labels and a
legend, text through OpenImageIO's ImageBufAlgo.render_text (its built-in
font).  line_plot() returns an RGB float image and writes it when given a
path (PNG or any format OpenImageIO writes).
"""
import math

import numpy as np
from .oiio import lazy as oiio

PALETTE = ((0.12, 0.47, 0.71), (1.0, 0.5, 0.05), (0.17, 0.63, 0.17), (0.84, 0.15, 0.16),
           (0.58, 0.4, 0.74), (0.55, 0.34, 0.29), (0.89, 0.47, 0.76), (0.5, 0.5, 0.5))
MARGIN = (90, 30, 40, 70)        # left, right, top, bottom, pixels
FONT = 15


def _ticks(low, high, log):
    """Tick positions and labels covering [low, high] (data units)."""
    if log:
        first, last = math.floor(math.log10(low)), math.ceil(math.log10(high))
        decades = range(first, last + 1)
        steps = (1, 2, 5) if last - first <= 2 else (1,)
        ticks = [m * 10.0 ** d for d in decades for m in steps]
        ticks = [t for t in ticks if low * (1 - 1e-9) <= t <= high * (1 + 1e-9)]
        return ticks, [_format(t) for t in ticks]
    step = 10.0 ** math.floor(math.log10((high - low) / 4 or 1.0))
    while (high - low) / step > 8:
        step *= 2
    start = math.ceil(low / step) * step
    ticks = list(np.arange(start, high + step * 1e-9, step))
    return ticks, [_format(t) for t in ticks]


def _format(value):
    if value == 0:
        return "0"
    if 1e-3 <= abs(value) < 1e5:
        return f"{value:g}"
    return f"{value:.0e}".replace("e-0", "e-").replace("e+0", "e")


def _range(values, log):
    values = np.asarray([v for v in values if np.isfinite(v) and (v > 0 or not log)], float)
    if values.size == 0:
        return (1.0, 10.0) if log else (0.0, 1.0)
    low, high = values.min(), values.max()
    if log:
        low, high = 10.0 ** (math.floor(math.log10(low) * 4) / 4), 10.0 ** (math.ceil(math.log10(high) * 4) / 4)
        return (low, high) if high > low else (low / 2, high * 2)
    pad = (high - low) * 0.05 or 1.0
    return low - pad, high + pad


class _Canvas:
    def __init__(self, width, height):
        self.pixels = np.ones((height, width, 3), dtype=np.float32)

    def disk(self, x, y, radius, colour):
        height, width = self.pixels.shape[:2]
        x0, x1 = max(0, int(x - radius - 1)), min(width, int(x + radius + 2))
        y0, y1 = max(0, int(y - radius - 1)), min(height, int(y + radius + 2))
        if x0 >= x1 or y0 >= y1:
            return
        yy, xx = np.mgrid[y0:y1, x0:x1] + 0.5
        cover = np.clip(radius + 0.5 - np.hypot(xx - x, yy - y), 0.0, 1.0)[..., None]
        patch = self.pixels[y0:y1, x0:x1]
        patch[:] = patch * (1 - cover) + np.asarray(colour, np.float32) * cover

    def line(self, x0, y0, x1, y1, colour, width=1.0):
        steps = max(1, int(math.hypot(x1 - x0, y1 - y0) * 2))
        for t in np.linspace(0.0, 1.0, steps + 1):
            self.disk(x0 + (x1 - x0) * t, y0 + (y1 - y0) * t, width / 2, colour)

    def rect(self, x0, y0, x1, y1, colour):
        self.pixels[int(y0):int(y1), int(x0):int(x1)] = colour


def draw_text(pixels, x, y, text, size=FONT, colour=(0, 0, 0), alignx="left", aligny="baseline"):
    buf = oiio.ImageBuf(np.ascontiguousarray(pixels))
    oiio.ImageBufAlgo.render_text(buf, int(x), int(y), text, size, "", list(colour), alignx, aligny)
    pixels[:] = np.asarray(buf.get_pixels(oiio.FLOAT)).reshape(pixels.shape)


def _vertical_text(pixels, x, y, text, size=FONT):
    """Text read bottom-to-top, centred at (x, y)."""
    width = len(text) * size + 20
    strip = np.ones((size * 2, width, 3), dtype=np.float32)
    draw_text(strip, width // 2, size * 1.4, text, size, alignx="center")
    strip = np.rot90(strip)
    h, w = strip.shape[:2]
    y0, x0 = int(y - h / 2), int(x - w / 2)
    ys, xs = slice(max(0, y0), min(pixels.shape[0], y0 + h)), slice(max(0, x0), min(pixels.shape[1], x0 + w))
    pixels[ys, xs] = np.minimum(pixels[ys, xs], strip[ys.start - y0:ys.stop - y0, xs.start - x0:xs.stop - x0])


def line_plot(series, path=None, title="", xlabel="", ylabel="", log_x=True, log_y=True, size=(820, 560),
              legend="lower left"):
    """Plot series = [(label, xs, ys), ...]; returns the image (height, width, 3).

    legend: "lower left" (empty for falling error curves), "upper right", ...
    """
    width, height = size
    left, right, top, bottom = MARGIN
    plot_w, plot_h = width - left - right, height - top - bottom
    xr = _range([x for _, xs, _ in series for x in xs], log_x)
    yr = _range([y for _, _, ys in series for y in ys], log_y)

    def to_px(value, span, log, length):
        low, high = span
        if log:
            value, low, high = np.log10(value), math.log10(low), math.log10(high)
        return (value - low) / (high - low) * length

    def point(x, y):
        return left + to_px(x, xr, log_x, plot_w), top + plot_h - to_px(y, yr, log_y, plot_h)

    canvas = _Canvas(width, height)
    xticks, xlabels = _ticks(*xr, log_x)
    yticks, ylabels = _ticks(*yr, log_y)
    grey = (0.88, 0.88, 0.88)
    for t in xticks:
        x = point(t, yr[0])[0]
        canvas.rect(x, top, x + 1, top + plot_h, grey)
    for t in yticks:
        y = point(xr[0], t)[1]
        canvas.rect(left, y, left + plot_w, y + 1, grey)
    canvas.rect(left, top + plot_h, left + plot_w + 1, top + plot_h + 1.5, (0, 0, 0))
    canvas.rect(left - 1, top, left, top + plot_h + 1, (0, 0, 0))
    for index, (_, xs, ys) in enumerate(series):
        colour = PALETTE[index % len(PALETTE)]
        keep = [(x, y) for x, y in zip(xs, ys)
                if np.isfinite(x) and np.isfinite(y) and (x > 0 or not log_x) and (y > 0 or not log_y)]
        points = [point(x, y) for x, y in keep]
        for (x0, y0), (x1, y1) in zip(points, points[1:]):
            canvas.line(x0, y0, x1, y1, colour, 2.0)
        for x, y in points:
            canvas.disk(x, y, 3.5, colour)
    pixels = canvas.pixels
    for t, label in zip(xticks, xlabels):
        x = point(t, yr[0])[0]
        pixels[top + plot_h: top + plot_h + 6, int(x)] = 0
        draw_text(pixels, x, top + plot_h + 22, label, alignx="center")
    for t, label in zip(yticks, ylabels):
        y = point(xr[0], t)[1]
        pixels[int(y), left - 6:left] = 0
        draw_text(pixels, left - 10, y + 5, label, alignx="right")
    draw_text(pixels, left + plot_w / 2, height - 18, xlabel, alignx="center")
    draw_text(pixels, left + plot_w / 2, top - 14, title, FONT + 2, alignx="center")
    _vertical_text(pixels, 18, top + plot_h / 2, ylabel)
    # Legend, inside the axes.
    entry = FONT + 6
    box_w = max((len(label) for label, _, _ in series), default=0) * 9 + 44
    box_h = entry * len(series) + 8
    x0 = left + 8 if "left" in legend else left + plot_w - box_w - 8
    y0 = top + plot_h - box_h - 8 if "lower" in legend else top + 8
    canvas.rect(x0, y0, x0 + box_w, y0 + box_h, (1, 1, 1))
    for index, (label, _, _) in enumerate(series):
        colour = PALETTE[index % len(PALETTE)]
        y = y0 + 4 + entry * index + entry / 2
        canvas.line(x0 + 8, y, x0 + 30, y, colour, 2.0)
        draw_text(pixels, x0 + 36, y + 5, label)
    if path is not None:
        write_png(pixels, path)
    return pixels


def write_png(pixels, path):
    """Write display-ready pixels (already in 0..1, no colour transform) to `path`."""
    data = (np.clip(pixels, 0.0, 1.0) * 255 + 0.5).astype(np.uint8)
    out = oiio.ImageOutput.create(str(path))
    if out is None:
        raise OSError(f"cannot write {path}: {oiio.geterror()}")
    spec = oiio.ImageSpec(data.shape[1], data.shape[0], data.shape[2], oiio.UINT8)
    if not out.open(str(path), spec) or not out.write_image(data):
        error = out.geterror()
        out.close()
        raise OSError(f"cannot write {path}: {error}")
    out.close()
