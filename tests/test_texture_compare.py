"""The Figure 13/14 comparison on a small image: files, numbers, and the hook for `reproduce`."""
import json
import os

import numpy as np
import pytest

from texture_helpers import stripes

from rank1_lattice.texture import compare, image_io


def test_comparison_writes_tables_plots_and_consistent_numbers(tmp_path):
    source = tmp_path / "stripes.exr"
    image_io.write_exr(source, stripes(128, 64, 30.0, period=8), ("R", "G", "B"))
    summary = compare.run(tmp_path / "out", samples=[("stripes", str(source))], ns=(512, 2048), sheet_n=2048)
    with open(tmp_path / "out" / "texture.json") as handle:
        data = json.load(handle)
    rows = data["results"]["stripes"]["rows"]
    assert [row["n"] for row in rows] == [512, 2048]
    image = image_io.read_image(source)
    for row in rows:
        # regular grid, nearest: box means replicated, recomputed here independently (2:1 image)
        w, h = row["grid"]
        fx, fy = 128 // w, 64 // h
        assert w * fx == 128 and h * fy == 64
        means = image.pixels.reshape(h, fy, w, fx, 3).mean(axis=(1, 3))
        replicated = np.repeat(np.repeat(means, fy, axis=0), fx, axis=1)
        assert row["mse"]["nearest"]["regular"] == pytest.approx(np.mean((replicated - image.pixels) ** 2), rel=1e-5)
        # fit has MMD among its candidates and scores at full resolution here
        assert row["mse"]["nearest"]["fit"] <= row["mse"]["nearest"]["mmd"] * (1 + 1e-9)
        assert set(row["modes"]) == {"paper", "tensor", "fit"}
    for name in ("texture.md", os.path.join(compare.FIGURES, "stripes_mse.png"),
                 os.path.join(compare.FIGURES, "stripes_crops.png")):
        assert (tmp_path / "out" / name).is_file(), name
    text = (tmp_path / "out" / "texture.md").read_text()
    assert "| 2048 |" in text and "stripes_crops.png" in text
    assert summary["paper_claim"] is None       # the wood grain was not among the samples


def test_reproduce_hook_exists_and_uses_the_bundled_samples():
    assert callable(compare.reproduce)
    for name, path in compare.sample_paths():
        assert os.path.isfile(path), path
