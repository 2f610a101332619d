"""Rank-1 Scatter in Blender: the operator, its output and the node groups
(tests/scatter_blender_checks.py in a fresh Blender per run), and the
headless `rank1 scatter` command with its one-line errors."""
import json
import os
import subprocess
import sys

import pytest

from blender_run import blender_argv

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENE_SCRIPT = """
import bpy, sys
bpy.data.batch_remove(bpy.data.objects)
bpy.ops.mesh.primitive_uv_sphere_add(); bpy.context.active_object.name = "Sphere"
bpy.ops.mesh.primitive_plane_add(location=(3, 0, 0)); plane = bpy.context.active_object; plane.name = "NoUV"
plane.data.uv_layers.remove(plane.data.uv_layers[0])
bpy.ops.object.empty_add(); bpy.context.active_object.name = "Empty"
bpy.ops.wm.save_as_mainfile(filepath=sys.argv[-1])
"""


def _env(tmp_path):
    return dict(os.environ, PYTHONPATH=os.pathsep.join([REPO, os.environ.get("PYTHONPATH", "")]), HOME=str(tmp_path), BLENDER_USER_RESOURCES=str(tmp_path / "user"))


def test_scatter_in_blender(tmp_path):
    if not os.environ.get("RANK1_BLENDER"):
        pytest.importorskip("bpy")
    result = subprocess.run(blender_argv(os.path.join(REPO, "tests", "scatter_blender_checks.py")),
                            cwd=REPO, env=_env(tmp_path), capture_output=True, text=True, timeout=600)
    output = result.stdout + result.stderr
    assert result.returncode == 0, output
    assert "ALL SCATTER CHECKS PASSED" in result.stdout, output


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    pytest.importorskip("bpy")
    folder = tmp_path_factory.mktemp("scatter_cli")
    path = folder / "scene.blend"
    subprocess.run([sys.executable, "-c", SCENE_SCRIPT, str(path)], check=True, capture_output=True,
                   env=_env(folder), timeout=120)
    return path


def rank1(tmp_path, *args):
    return subprocess.run([sys.executable, "-m", "rank1_lattice", "scatter", *args], cwd=REPO, env=_env(tmp_path),
                          capture_output=True, text=True, timeout=300)


def test_headless_scatter_writes_the_scene(scene, tmp_path):
    out = tmp_path / "out.blend"
    result = rank1(tmp_path, str(scene), "--object", "Sphere", "--count", "3000", "--out", str(out), "--json")
    assert result.returncode == 0, result.stderr
    answer = json.loads(result.stdout.strip().splitlines()[-1])
    assert answer["lattice"]["count"] == 3000 and answer["lattice"]["searched"] and out.exists()
    assert 0 < answer["points"] <= 3000 and answer["points"] + answer["dropped"] == 3000
    # requested and placed counts, and why they differ (the lattice points not placed, by reason)
    assert answer["requested"] == 3000 and answer["placed"] == answer["points"]
    assert sum(answer["not_placed"].values()) == 3000 - answer["placed"]
    assert answer["summary"].startswith(f"placed {answer['placed']} of 3000 requested")
    exact = rank1(tmp_path, str(scene), "--object", "Sphere", "--count", "3000", "--exact",
                  "--out", str(tmp_path / "exact.blend"), "--json")
    assert exact.returncode == 0, exact.stderr
    assert json.loads(exact.stdout.strip().splitlines()[-1])["placed"] == 3000
    check = ("import bpy, sys; bpy.ops.wm.open_mainfile(filepath=sys.argv[-1]); "
             "o = bpy.data.objects['Sphere Rank-1 Scatter']; print(len(o.data.attributes['index'].data))")
    read = subprocess.run([sys.executable, "-c", check, str(out)], capture_output=True, text=True, timeout=120)
    assert read.stdout.strip().splitlines()[-1] == str(answer["points"])
    again = rank1(tmp_path, str(scene), "--object", "Sphere", "--count", "10", "--out", str(out))
    assert again.returncode == 2 and "exists; pass --overwrite" in again.stderr
    sequence = rank1(tmp_path, str(scene), "--object", "NoUV", "--count", "500", "--area", "--sequence",
                     "--base", "3", "--out", str(tmp_path / "seq.blend"), "--json")
    assert sequence.returncode == 0, sequence.stderr
    assert json.loads(sequence.stdout.strip().splitlines()[-1])["points"] == 500
    # the outputs and nothing else: no temporary file, no Blender backup (.blend1)
    assert sorted(p for p in os.listdir(tmp_path) if ".blend" in p) == ["exact.blend", "out.blend", "seq.blend"], \
        os.listdir(tmp_path)


@pytest.mark.parametrize("args, message", [
    (["--object", "Empty", "--count", "10"], "--object: 'Empty' is an empty object, not a mesh"),
    (["--object", "Nope", "--count", "10"], "--object: no object 'Nope' in the scene"),
    (["--object", "NoUV", "--count", "10"], "--uv-map: the mesh has no UV map"),
    (["--object", "Sphere", "--count", "10", "--uv-map", "Other"], "--uv-map: the mesh has no UV map 'Other'"),
    (["--object", "Sphere", "--count", "0"], "--count must be an integer in 1.."),
    (["--object", "Sphere", "--count", "10", "--g", "2,4"], "g"),
    (["--object", "Sphere", "--count", "10", "--g", "3,5", "--exact"], "--g: exact count scales the lattice"),
    (["--object", "NoUV", "--count", "10", "--area", "--g", "3,5"], "--g: a custom lattice generator needs spread DIRECT"),
])
def test_headless_bad_input_is_one_line(scene, tmp_path, args, message):
    out = tmp_path / "bad.blend"
    result = rank1(tmp_path, str(scene), *args, "--out", str(out))
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], result.stderr
    assert not out.exists() and not [p for p in os.listdir(tmp_path) if p.startswith(".rank1-")]


def test_headless_budget_is_checked(scene, tmp_path):
    env_budget = dict(_env(tmp_path), RANK1_MEMORY_BUDGET="1M")
    result = subprocess.run([sys.executable, "-m", "rank1_lattice", "scatter", str(scene), "--object", "Sphere",
                             "--count", "100000", "--out", str(tmp_path / "big.blend")],
                            cwd=REPO, env=env_budget, capture_output=True, text=True, timeout=300)
    assert result.returncode == 2 and "--count" in result.stderr and "memory budget" in result.stderr
