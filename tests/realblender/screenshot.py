"""A screenshot of the whole X display as PNG: xwd -root, decoded here.

Blender's own screen.screenshot reads a black front buffer under Xvfb with
software OpenGL, so the X server's picture is taken instead.  Needs only
numpy and zlib (no OpenImageIO, no ImageMagick).
"""
import struct
import subprocess
import zlib

import numpy as np


def read_xwd(data):
    """The RGB pixels (height, width, 3) uint8 of a 24/32-bit TrueColor XWD dump."""
    fields = struct.unpack(">25I", data[:100])
    header_size, depth, width, height = fields[0], fields[3], fields[4], fields[5]
    byte_order, bits_per_pixel, bytes_per_line, ncolors = fields[7], fields[11], fields[12], fields[19]
    if bits_per_pixel not in (24, 32) or depth < 24:
        raise ValueError(f"xwd: expected a 24-bit display at 24 or 32 bits per pixel, got {depth}/{bits_per_pixel}")
    start = header_size + 12 * ncolors
    step = bits_per_pixel // 8
    rows = np.frombuffer(data, np.uint8, bytes_per_line * height, start).reshape(height, bytes_per_line)
    pixels = rows[:, :width * step].reshape(height, width, step)
    if byte_order == 0:                       # LSBFirst: B, G, R(, X)
        return pixels[..., [2, 1, 0]]
    return pixels[..., [step - 3, step - 2, step - 1]]


def write_png(pixels, path):
    height, width, _ = pixels.shape
    raw = b"".join(b"\0" + pixels[row].tobytes() for row in range(height))

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))
    with open(path, "wb") as out:
        out.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
                  + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))


def screenshot(path):
    """Save the display ($DISPLAY) to `path`; returns the pixels."""
    dump = subprocess.run(["xwd", "-root", "-silent"], capture_output=True, check=True).stdout
    pixels = np.ascontiguousarray(read_xwd(dump))
    write_png(pixels, path)
    return pixels
