"""The headless sample scripts, run as `python script.py -- args` with bpy
(the same scripts run under `blender --background --python`)."""
import csv
import os
import subprocess
import sys

import pytest

import oracle
from test_extension_source import REPO, private_user_env

SCRIPTS = os.path.join(REPO, "sample_scenes")
INSPECT = """
import bpy, sys, numpy as np
bpy.ops.wm.open_mainfile(filepath=sys.argv[1])
for obj in sorted(bpy.data.objects, key=lambda o: o.name):
    if obj.type == 'MESH':
        mesh = obj.data
        index = np.empty(len(mesh.vertices), dtype=np.int32)
        mesh.attributes["index"].data.foreach_get("value", index)
        print("MESH", obj.name, len(mesh.vertices), len(mesh.polygons), int(index[0]), int(index.max()))
"""


def run_script(args, tmp_path, check=True):
    pytest.importorskip("bpy")
    env = private_user_env(tmp_path)
    env.pop("PYTHONPATH", None)     # the scripts find the add-on themselves
    result = subprocess.run([sys.executable, *args], cwd=str(tmp_path), env=env,
                            capture_output=True, text=True, timeout=300)
    if check:
        assert result.returncode == 0, result.stdout + result.stderr
    return result


def test_search_table_matches_the_exhaustive_oracle(tmp_path):
    out = tmp_path / "table.csv"
    run_script([os.path.join(SCRIPTS, "search_table.py"), "--", "--n", "2-40", "--out", str(out)], tmp_path)
    rows = list(csv.DictReader(out.open()))
    assert [int(row["n"]) for row in rows] == list(range(2, 41))
    for row in rows:
        n, g = int(row["n"]), (int(row["g1"]), int(row["g2"]))
        best = oracle.exhaustive(n)[1]
        assert int(row["min_dist_sq"]) == oracle.min_dist_sq(n, g) == best, row
    # An existing file is not replaced without --overwrite.
    before = out.read_bytes()
    result = run_script([os.path.join(SCRIPTS, "search_table.py"), "--", "--n", "5", "--out", str(out)],
                        tmp_path, check=False)
    assert result.returncode != 0 and "--overwrite" in result.stderr and out.read_bytes() == before


def test_search_table_rejects_a_bad_range(tmp_path):
    result = run_script([os.path.join(SCRIPTS, "search_table.py"), "--", "--n", "0-3", "--out",
                         str(tmp_path / "t.csv")], tmp_path, check=False)
    assert result.returncode == 2 and "--n must give" in result.stderr
    assert not (tmp_path / "t.csv").exists()


def test_build_point_sets_writes_a_blend_with_both_sets(tmp_path):
    out = tmp_path / "sets.blend"
    run_script([os.path.join(SCRIPTS, "build_point_sets.py"), "--", "--out", str(out), "--n", "144",
                "--base", "2", "--m", "6"], tmp_path)
    assert not [name for name in os.listdir(tmp_path) if name.startswith(".rank1-")], "temporary files left"
    listing = run_script(["-c", INSPECT, str(out)], tmp_path).stdout
    meshes = [line.split() for line in listing.splitlines() if line.startswith("MESH")]
    counts = [(int(m[-4]), int(m[-3]), int(m[-1])) for m in meshes]
    # MMD points (144, no faces), sequence points (64) and sequence cells
    # (64 faces, each point plus its 4 or 6 corners), index running 0..count-1.
    points = sorted(c for c in counts if c[1] == 0)
    (cells,) = [c for c in counts if c[1] > 0]
    assert points == [(64, 0, 63), (144, 0, 143)]
    assert cells[1:] == (64, 63) and cells[0] in (64 * 5, 64 * 7)
