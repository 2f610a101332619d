"""`rank1 bake`: the command end to end, and each bad input of the issue (needs the C core)."""
import json
import math
import os
import re
import subprocess
import sys

import numpy as np
import OpenImageIO as oiio
import pytest

import oracle
from texture_helpers import stripes

from rank1_lattice import cli, core
from rank1_lattice.texture import image_io, lattice_texture, pipeline
from rank1_lattice.texture.reconstruct import reconstruct

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WOOD = os.path.join(REPO, "sample_scenes", "wood", "wood.png")


def bake(capsys, *args):
    status = cli.main(["bake", *map(str, args), "--json"])
    captured = capsys.readouterr()
    lines = [json.loads(line) for line in captured.out.splitlines() if line.strip()]
    return status, lines, captured.err


def write(path, pixels, fmt="float"):
    spec = oiio.ImageSpec(pixels.shape[1], pixels.shape[0], pixels.shape[2], fmt)
    out = oiio.ImageOutput.create(str(path))
    assert out.open(str(path), spec) and out.write_image(np.ascontiguousarray(pixels, dtype=np.float32))
    out.close()


def test_bake_writes_the_texture_and_reports_every_error_and_ratio(tmp_path, capsys):
    out, recon = tmp_path / "wood.exr", tmp_path / "wood_recon.exr"
    status, (record,), _ = bake(capsys, WOOD, "--n", 4096, "--mode", "tensor", "--method", "nearest",
                                "--out", out, "--reconstruct", recon)
    assert status == 0
    assert set(record) >= {"g", "d", "w", "mode", "mse", "seconds", "vs_plain", "vs_same", "chosen"}
    assert set(record["mse"]) == {"lattice", "plain", "regular", "mmd"} and record["mode"] == "tensor"
    assert record["vs_plain"] == pytest.approx(record["mse"]["lattice"] / record["mse"]["plain"])
    assert record["vs_same"] == pytest.approx(record["mse"]["lattice"] / record["mse"]["regular"])
    texture = lattice_texture.load(out)
    n, g = texture.geometry.n, texture.geometry.g
    assert n == 4096 and list(g) == record["g"]
    # the stored basis spans L(4096, g) and is reduced (independent oracle)
    assert oracle.same_lattice(n, texture.geometry.basis, g) and oracle.is_reduced(*texture.geometry.basis)
    # the reconstruction file: source size and channels, and its MSE is the reported one
    source = image_io.read_image(WOOD)
    pixels, channels, _ = image_io.read_exr(recon)
    assert pixels.shape == source.pixels.shape and channels == source.channels
    assert np.mean((pixels.astype(np.float64) - source.pixels) ** 2) == pytest.approx(record["mse"]["lattice"])
    # reading the texture back reconstructs the same image, bit for bit
    again = reconstruct(texture.geometry, texture.samples, source.width, source.height, "nearest", pad=texture.pad)
    assert again.tobytes() == pixels.tobytes()
    # the MMD baseline is the exact MMD lattice
    mmd = core.search(4096, "exact")
    assert oracle.norm2(oracle.reduced_basis(4096, tuple(record["mmd_g"]))[0]) == mmd.min_dist_sq


def test_outputs_are_never_overwritten_unless_asked(tmp_path, capsys):
    out = tmp_path / "t.exr"
    out.write_bytes(b"mine")
    status, lines, err = bake(capsys, WOOD, "--n", 1024, "--out", out)
    assert status == 2 and "exists" in err and "error" in lines[0] and out.read_bytes() == b"mine"
    status, _, _ = bake(capsys, WOOD, "--n", 1024, "--out", out, "--overwrite")
    assert status == 0 and lattice_texture.load(out).geometry.n == 1024
    status, _, err = bake(capsys, WOOD, "--n", 1024, "--out", tmp_path / "t.png")
    assert status == 2 and ".exr" in err


def bad_inputs(tmp_path):
    missing = tmp_path / "missing.png"
    empty = tmp_path / "empty.png"
    empty.write_bytes(b"")
    text = tmp_path / "text.jpg"
    text.write_text("hello")
    good = tmp_path / "good.png"
    write(good, np.random.default_rng(0).random((40, 40, 3)), "uint8")
    truncated = tmp_path / "truncated.png"
    truncated.write_bytes(good.read_bytes()[:300])
    tiny = tmp_path / "tiny.exr"
    write(tiny, np.ones((1, 1, 3)))
    nan = tmp_path / "nan.exr"
    pixels = np.ones((8, 8, 3), np.float32)
    pixels[4, 5, 1] = np.nan
    write(nan, pixels)
    return [
        ((missing, "--n", 16), "not a readable file"),
        ((empty, "--n", 16), "empty"),
        ((text, "--n", 16), "cannot read"),
        ((truncated, "--n", 16), "damaged or truncated|cannot read"),
        ((tiny, "--n", 4), "1x1 = 1 pixels"),
        ((nan, "--n", 16), "NaN/Inf"),
        ((good, "--n", 1601), r"n must be an integer in 4\.\.1600"),
        ((good, "--n", 3), r"--n must be an integer in 4\.\."),
        ((good, "--n", 16, "--mode", "best"), "invalid choice"),
    ]


def test_each_bad_input_is_a_clear_error_and_writes_nothing(tmp_path, capsys):
    for args, message in bad_inputs(tmp_path):
        out = tmp_path / "out.exr"
        status, lines, err = bake(capsys, *args, "--out", out)
        assert status == 2, args
        assert len(err.strip().splitlines()) == 1 and re.search(message, err), (args, err)
        assert "error" in lines[0] and not out.exists()
        assert not [f for f in os.listdir(tmp_path) if f.startswith(".rank1-")]   # no temporary left


def test_memory_budget_is_checked_before_allocating(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("RANK1_MEMORY_BUDGET", "1M")
    status, _, err = bake(capsys, WOOD, "--n", 1024, "--out", tmp_path / "o.exr")
    assert status == 2 and "512x512x3 needs" in err and "memory budget of 1.0 MiB" in err


def test_flat_image_falls_back_to_the_mmd_lattice(tmp_path, capsys):
    flat = tmp_path / "flat.exr"
    write(flat, np.full((32, 32, 2), 0.25))
    for mode in ("paper", "tensor", "fit"):
        status, (record,), _ = bake(capsys, flat, "--n", 256, "--mode", mode, "--out", tmp_path / f"{mode}.exr")
        assert status == 0 and record["w"] == 1.0
        assert record["g"] == list(core.search(256, "exact").g)
        assert record["mse"]["lattice"] == pytest.approx(0.0, abs=1e-12)


def test_direction_is_in_y_up_domain_coordinates():
    for angle in (35.0, -35.0, 110.0):
        image = image_io.Image(stripes(128, 96, angle, period=9), ("R", "G", "B"), "s")
        result = pipeline.bake_image(image, 2048, "tensor", baselines_too=False)
        dx, dy = result.choice.direction
        assert abs(dx * math.cos(math.radians(angle)) + dy * math.sin(math.radians(angle))) > 0.99
        # the lattice samples densest along d: its shortest vector, in pixel units, is near d
        x, y = result.texture.geometry.aspect
        p, q = result.texture.geometry.basis[0]
        length = math.hypot(x * p, y * q)
        assert abs(x * p * dx + y * q * dy) / length > 0.9


def test_fit_never_loses_to_mmd_and_wins_on_stripes():
    image = image_io.Image(stripes(128, 128, 25.0, period=6), ("R", "G", "B"), "s")
    result = pipeline.bake_image(image, 1024, "fit")
    assert result.chosen == "anisotropic"
    assert result.mse["lattice"] <= result.mse["mmd"]
    assert result.mse["lattice"] < 0.7 * min(result.mse["mmd"], result.mse["regular"], result.mse["plain"])


def test_linear_reconstruction_beats_nearest_on_smooth_stripes():
    image = image_io.Image(stripes(96, 96, 10.0, period=24), ("R", "G", "B"), "s")
    near = pipeline.bake_image(image, 1024, "tensor", "nearest")
    lin = pipeline.bake_image(image, 1024, "tensor", "linear", "average")
    fitted = pipeline.bake_image(image, 1024, "tensor", "linear", "fit")
    assert fitted.mse["lattice"] < lin.mse["lattice"] < near.mse["lattice"]
    assert fitted.mse["regular"] < lin.mse["regular"] < near.mse["regular"]   # bilinear against replication


def test_defaults_are_fit_linear_least_squares(tmp_path, capsys):
    out = tmp_path / "d.exr"
    status, (record,), _ = bake(capsys, WOOD, "--n", 1024, "--out", out)
    assert status == 0 and (record["mode"], record["method"], record["prefilter"]) == ("fit", "linear", "fit")
    texture = lattice_texture.load(out)
    assert (texture.method, texture.prefilter) == ("linear", "fit")
    assert record["chosen"] in ("anisotropic", "mmd", "grid") and record["vs_plain"] < 1.0
    assert record["pad"] == [32, 32] and texture.pad == (32, 32)      # ceil(2 sqrt(512 * 512 / 1024))
    status, (tiled,), _ = bake(capsys, WOOD, "--n", 1024, "--tileable", "--out", tmp_path / "t.exr")
    assert status == 0 and tiled["pad"] == [0, 0] and lattice_texture.load(tmp_path / "t.exr").pad == (0, 0)


def test_python_dash_m_runs_the_command(tmp_path):
    out = tmp_path / "m.exr"
    result = subprocess.run([sys.executable, "-m", "rank1_lattice", "bake", WOOD, "--n", "1024",
                             "--out", str(out), "--json"], cwd=REPO, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout.splitlines()[-1])["g"] == list(lattice_texture.load(out).geometry.g)


def test_the_margin_removes_the_seam_and_tileable_keeps_the_torus():
    """A smooth ramp does not tile: on the bare torus its two edges blend; the margin keeps them apart."""
    ramp = np.linspace(0.1, 0.9, 96, dtype=np.float32)
    pixels = np.repeat(np.repeat(ramp[None, :, None], 64, axis=0), 3, axis=2)
    image = image_io.Image(pixels, ("R", "G", "B"), "ramp")
    bare = pipeline.bake_image(image, 384, "tensor", tileable=True)
    margin = pipeline.bake_image(image, 384, "tensor")
    assert bare.texture.pad == (0, 0) and margin.texture.pad[0] > 0
    assert margin.mse["lattice"] < 0.1 * bare.mse["lattice"]
    assert margin.mse["lattice"] < margin.mse["plain"]
    # a periodic source keeps its torus: tileable bakes no margin and tiles without a seam
    tiled = pipeline.bake_image(image_io.Image(stripes(96, 64, 0.0, period=12), ("R", "G", "B"), "s"), 384,
                                "tensor", tileable=True)
    assert tiled.texture.pad == (0, 0) and tiled.ratios["vs_plain"] < 1.0


def test_bake_reports_progress_to_the_control_and_cancels():
    from rank1_lattice.control import Control
    from rank1_lattice.errors import Cancelled
    image = image_io.Image(stripes(96, 64, 30.0, period=7), ("R", "G", "B"), "s")
    control, seen = Control(), []
    pipeline.bake_image(image, 1024, control=control, report=lambda text, fraction: seen.append((text, fraction)))
    fractions = [f for _, f in seen]
    assert all(0.0 <= f <= 1.0 for f in fractions) and fractions[-1] == 1.0
    assert any("fitting samples" in text for text, _ in seen) and any("candidate" in text for text, _ in seen)
    assert control.progress == 1.0 and control.what.startswith("bake")
    stopped = Control()
    stopped.cancel()
    with pytest.raises(Cancelled):
        pipeline.bake_image(image, 1024, control=stopped)
