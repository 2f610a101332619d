"""rank1.bake_lattice_texture inside Blender, in a fresh subprocess per run."""
import os
import subprocess
import sys

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_bake_operator_in_blender(tmp_path):
    pytest.importorskip("bpy")
    env = dict(os.environ, PYTHONPATH=REPO, HOME=str(tmp_path),
               BLENDER_USER_RESOURCES=str(tmp_path / "blender_user"))
    work = tmp_path / "work"
    work.mkdir()
    result = subprocess.run([sys.executable, os.path.join(REPO, "tests", "texture_blender_checks.py"), str(work)],
                            cwd=REPO, env=env, capture_output=True, text=True, timeout=300)
    output = result.stdout + result.stderr
    assert result.returncode == 0, output
    assert "ALL TEXTURE CHECKS PASSED" in result.stdout, output
    assert "Traceback" not in output, output
