"""The add-on registered from the source tree: every operator, then nothing left.

The Blender work runs in a fresh subprocess (tests/blender_scripts/
extension_checks.py) so bpy state never leaks between tests.
"""
import os
import subprocess
import sys

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CHECKS = os.path.join(REPO, "tests", "blender_scripts", "extension_checks.py")


def run_checks(args, cwd, env):
    result = subprocess.run([sys.executable, CHECKS, *args], cwd=cwd, env=env,
                            capture_output=True, text=True, timeout=300)
    output = result.stdout + result.stderr
    assert result.returncode == 0, output
    assert "ALL CHECKS PASSED" in result.stdout, output
    # After unregister the command id "rank1" is free: no duplicate warning.
    assert 'duplicate command "rank1"' not in output, output
    assert "Traceback" not in output, output
    return result.stdout


def private_user_env(tmp_path):
    """Blender user folders in tmp_path, so no real user config is touched."""
    env = dict(os.environ)
    env["BLENDER_USER_RESOURCES"] = str(tmp_path / "blender_user")
    env["HOME"] = str(tmp_path / "home")
    (tmp_path / "home").mkdir(exist_ok=True)
    return env


def test_every_operator_from_the_source_tree(tmp_path):
    pytest.importorskip("bpy")
    env = private_user_env(tmp_path)
    env["PYTHONPATH"] = REPO
    stdout = run_checks(["--source"], REPO, env)
    assert stdout.count("CHECKED") >= 10
