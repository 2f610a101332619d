"""The Figure 13/14 comparison on a small image: files, numbers, and the hook for `reproduce`."""
import json
import os

import numpy as np
import pytest

from texture_helpers import stripes

from rank1_lattice.errors import ParameterError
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
        # linear with fitted samples beats cell averages with nearest, for every kind
        for kind in ("regular", "mmd", "fit"):
            assert row["mse"]["linear"][kind] < row["mse"]["nearest"][kind]
        assert row["mse"]["linear"]["fit"] <= row["mse"]["linear"]["mmd"] * 1.05
    for name in ("texture.md", os.path.join(compare.FIGURES, "stripes_mse.png"),
                 os.path.join(compare.FIGURES, "stripes_crops.png")):
        assert (tmp_path / "out" / name).is_file(), name
    text = (tmp_path / "out" / "texture.md").read_text()
    assert "| 2048 |" in text and "stripes_crops.png" in text
    assert summary["paper_claim"] is None       # the wood grain was not among the samples


def test_outputs_are_refused_before_the_work_unless_overwrite(tmp_path):
    out = tmp_path / "out"
    (out / compare.FIGURES).mkdir(parents=True)
    (out / compare.FIGURES / "wood_mse.png").write_bytes(b"mine")
    with pytest.raises(ParameterError, match="exists"):
        compare.run(out, samples=[("wood", "/nonexistent.png")], ns=(1024,))   # would fail on reading
    assert (out / compare.FIGURES / "wood_mse.png").read_bytes() == b"mine"
    assert [os.path.relpath(p, out) for p in compare.outputs(out, ["wood"])] == [
        "texture.json", "texture.md", os.path.join(compare.FIGURES, "wood_crops.png"),
        os.path.join(compare.FIGURES, "wood_mse.png")]


def test_reproduce_refuses_existing_texture_outputs_before_any_work(tmp_path, capsys):
    from rank1_lattice import cli
    (tmp_path / "textures").mkdir()
    (tmp_path / "textures" / "texture.md").write_text("mine")
    assert cli.main(["reproduce", "--out", str(tmp_path)]) == 2
    assert "texture.md exists" in capsys.readouterr().err
    assert (tmp_path / "textures" / "texture.md").read_text() == "mine"
    assert sorted(os.listdir(tmp_path)) == ["textures"]            # nothing else was written
