"""The Windows zip in the Windows bpy 5.3.0 module under wine (`make test-windows-zip`).

The checks run in Windows CPython 3.13 under wine (tools/windows/python with
the bpy module of the cache tools/windows/setup.sh makes), with the Blender
user folders in a temporary folder; each test here asserts one named
behaviour.  They are the Linux checks, unchanged:
tests/blender_scripts/extension_checks.py --zip (every operator, the way
test_extension_install.py runs it), and tests/windows/zip_operators.py
(extension_features_checks.py, realblender/headless_checks.py, scatter and
the comparison without Cycles).  Without RANK1_WINDOWS_ZIP this module skips.
"""
import os
import re
import subprocess
import sys

import pytest

TESTS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REPO = os.path.dirname(TESTS)
sys.path[:0] = [TESTS, os.path.join(TESTS, "realblender")]

from blender_run import CheckRun  # noqa: E402
from test_extension_install import FEATURE_CHECKS  # noqa: E402
from test_extension_source import CHECKS as EXTENSION_CHECKS, NAMES, check_output  # noqa: E402
from test_headless import OPERATOR_CHECKS  # noqa: E402
from check_results import assert_check_passed, assert_console_clean  # noqa: E402

ZIP = os.environ.get("RANK1_WINDOWS_ZIP")
WINDOWS_PYTHON = os.path.join(REPO, "tools", "windows", "python")
OPERATORS = os.path.join(TESTS, "windows", "zip_operators.py")
IMAGE = os.path.join(REPO, "sample_scenes", "images", "grace_hopper.jpg")
# extension_checks.py --zip: the add-on checks, between install and removal.
ZIP_CHECKS = ["installed", "preferences_set_the_default_method", *(name for name in NAMES if name != "nothing_left"),
              "disabled_leaves_nothing", "enabled_again", "removed"]
ZIP_OPERATOR_CHECKS = ["checkerboard_scene_builds", *FEATURE_CHECKS, *OPERATOR_CHECKS,
                       "scatter_on_a_mesh", "checkerboard_comparison_without_cycles"]

pytestmark = pytest.mark.skipif(not ZIP, reason="needs the Windows zip and wine: run `make test-windows-zip`")


def windows_path(path):
    """A Unix path as the Windows process sees it (wine maps / to drive Z:)."""
    return "Z:" + os.path.abspath(path).replace("/", "\\")


def run_in_windows_bpy(script, args, tmp_path):
    """`script args` in the Windows bpy, the user folders in tmp_path; a CheckRun with .output."""
    (tmp_path / "home").mkdir(exist_ok=True)
    env = {key: value for key, value in os.environ.items() if key != "PYTHONPATH"}   # the add-on is the zip's
    env.update(RANK1_WINDOWS_BPY="1", BLENDER_USER_RESOURCES=windows_path(tmp_path / "blender_user"),
               HOME=str(tmp_path / "home"))
    result = subprocess.run([WINDOWS_PYTHON, script, *args], capture_output=True, text=True, env=env,
                            cwd=tmp_path, timeout=900)
    run = CheckRun(result)
    run.output = (result.stdout + result.stderr).replace("\r\n", "\n")
    run.stdout = run.stdout.replace("\r\n", "\n")
    return run


@pytest.fixture(scope="module")
def extension_checks(tmp_path_factory):
    return run_in_windows_bpy(EXTENSION_CHECKS, ["--zip", windows_path(ZIP)], tmp_path_factory.mktemp("checks"))


@pytest.fixture(scope="module")
def zip_operators(tmp_path_factory):
    tmp_path = tmp_path_factory.mktemp("operators")
    run = run_in_windows_bpy(OPERATORS, [windows_path(ZIP), windows_path(tmp_path / "out"), windows_path(IMAGE)],
                             tmp_path)
    for name, value in re.findall(r"^RANK1 MEASURED (\w+) (\S+)$", run.output, re.M):
        print(f"{name} = {value}")
    return run


@pytest.mark.parametrize("name", ZIP_CHECKS)
def test_extension_check(extension_checks, name):
    extension_checks.assert_passed(name)


def test_extension_checks_install_use_and_remove_the_zip(extension_checks):
    check_output(extension_checks)
    assert "core imported from the bundled wheel" in extension_checks.stdout
    assert "disabled and removed the extension" in extension_checks.stdout
    assert "ALL CHECKS PASSED" in extension_checks.stdout


@pytest.mark.parametrize("name", ZIP_OPERATOR_CHECKS)
def test_zip_operator(zip_operators, name):
    assert_check_passed(zip_operators.output, name)


def test_zip_operators_console_is_clean(zip_operators):
    assert_console_clean(zip_operators.output)
