"""The linux-arm64 zip in Debian's arm64 Blender 4.3, headless under qemu-user
(`make test-arm64`: RANK1_BLENDER is tools/arm64/blender, RANK1_EXTENSION_ZIP
the linux_arm64 zip; without them this skips).

Blender starts in about 1.5 minutes under emulation, so there are two
Blender processes: the install a user types, then tests/arm64/blender_checks.py
with every operator.  Each behaviour is one test, read from the check
script's `RANK1 PASS|FAIL name` lines.
"""
import importlib.util
import os
import re
import tomllib
import zipfile

import pytest

from check_results import assert_check_passed, assert_console_clean

TESTS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BLENDER = os.environ.get("RANK1_BLENDER")
ZIP = os.environ.get("RANK1_EXTENSION_ZIP")
IMAGE = os.path.join(os.path.dirname(TESTS), "sample_scenes", "images", "grace_hopper.jpg")
# Each Blender start takes ~1.5 min emulated on an idle machine, over 10 min on a loaded one.
TIMEOUT = 2400
pytestmark = pytest.mark.skipif(not (BLENDER and ZIP and ZIP.endswith("-linux_arm64.zip")),
                                reason="needs the arm64 Blender and the linux_arm64 zip: run `make test-arm64`")


def load(name, path):
    """A helper module of another test folder, under a name of its own (not `conftest`)."""
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


realblender = load("realblender_conftest", os.path.join(TESTS, "realblender", "conftest.py"))


def check_names(path, pattern):
    with open(path) as source:
        return re.findall(pattern, source.read(), re.M)


SKIPPED_HEADLESS = {"checkerboard_scene_opens", "checkerboard_comparison"}     # Cycles: the comparison below has none
CHECKS = (["blender_runs_on_aarch64"]
          + check_names(os.path.join(TESTS, "blender_scripts", "extension_checks.py"), r"^@check\ndef check_(\w+)")
          + [name for name in check_names(os.path.join(TESTS, "realblender", "headless_checks.py"), r'^    @check\("(\w+)"\)')
             if name not in SKIPPED_HEADLESS]
          + ["scatter_on_a_mesh", "plot_text_from_the_zips_matplotlib", "checkerboard_comparison_without_cycles"])


@pytest.fixture(scope="module")
def user_blender(tmp_path_factory):
    """The arm64 Blender with throw-away user folders, the zip installed as a user does (one process)."""
    blender = realblender.UserBlender(tmp_path_factory.mktemp("arm64"))
    blender.installed = blender.run("--command", "extension", "install-file", "-r", "user_default", "-e",
                                    os.path.abspath(ZIP), timeout=TIMEOUT)
    return blender


@pytest.fixture(scope="module")
def operators(user_blender, tmp_path_factory):
    out = tmp_path_factory.mktemp("operators")
    return user_blender.run("-b", "--python", os.path.join(TESTS, "arm64", "blender_checks.py"), "--", str(out), IMAGE,
                            timeout=TIMEOUT)


def test_zip_holds_the_aarch64_wheels_only():
    archive = zipfile.ZipFile(ZIP)
    # blender_ext.py build --split-platforms writes the zip's own platform and wheels into
    # [build.generated], which Blender reads over the top level
    manifest = tomllib.loads(archive.read("blender_manifest.toml").decode())["build"]["generated"]
    assert manifest["platforms"] == ["linux-arm64"], manifest["platforms"]
    wheels = [name.removeprefix("wheels/") for name in archive.namelist() if name.startswith("wheels/")]
    assert sorted(wheels) == sorted(path.removeprefix("./wheels/") for path in manifest["wheels"])
    binary = [wheel for wheel in wheels if not wheel.endswith("-any.whl")]
    assert "rank1_lattice_core-1.0.0-cp311-abi3-manylinux_2_28_aarch64.whl" in binary, binary
    assert all(wheel[:-4].endswith("_aarch64") for wheel in binary), binary
    for python in ("cp311", "cp313"):
        assert any(wheel.startswith("matplotlib-") and f"-{python}-" in wheel for wheel in binary), (python, binary)


def test_installs_with_the_extension_command(user_blender):
    run = user_blender.installed
    assert run.returncode == 0 and "Installed" in run.output, run.output[-3000:]


@pytest.mark.parametrize("name", CHECKS)
def test_operator(operators, name):
    assert_check_passed(operators.output, name)


def test_console_is_clean(operators):
    assert_console_clean(operators.output)
