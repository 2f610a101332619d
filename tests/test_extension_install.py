"""Install the extension zip into a throw-away user repository and use it.

`make test-extension` (part of `make test`) builds the zip with Blender's
own tool and runs this in both Blenders with RANK1_EXTENSION_ZIP set; a
plain pytest run without a built zip skips it.
"""
import os

import pytest

from test_extension_source import private_user_env, run_checks

ZIP = os.environ.get("RANK1_EXTENSION_ZIP")


@pytest.mark.skipif(not ZIP, reason="needs the extension zip: run `make test-extension`")
def test_install_enable_use_disable_remove(tmp_path):
    pytest.importorskip("bpy")
    env = private_user_env(tmp_path)
    env.pop("PYTHONPATH", None)          # the add-on must come from the zip, not the tree
    stdout = run_checks(["--zip", os.path.abspath(ZIP)], str(tmp_path), env)
    assert "core imported from the bundled wheel" in stdout
    assert "disabled and removed the extension" in stdout


@pytest.mark.skipif(not ZIP, reason="needs the extension zip: run `make test-extension`")
def test_zip_holds_the_add_on_manifest_and_wheels_only():
    import zipfile
    from test_extension_source import REPO
    names = set(zipfile.ZipFile(ZIP).namelist())
    wheels = {name[len("wheels/"):] for name in names if name.startswith("wheels/")}
    assert {w for w in wheels if w.startswith("rank1_lattice_core-")} == {"rank1_lattice_core-1.0.0-cp311-abi3-linux_x86_64.whl"}
    # matplotlib and its dependencies for both Pythons Blender uses; never numpy (Blender has it).
    for python in ("cp311", "cp313"):
        for package in ("matplotlib", "pillow", "kiwisolver", "contourpy"):
            assert any(w.startswith(package + "-") and f"-{python}-" in w for w in wheels), (package, python)
    assert not any(w.startswith("numpy-") for w in wheels)
    source = os.path.join(REPO, "rank1_lattice")
    tree = {os.path.relpath(os.path.join(folder, name), source)
            for folder, dirs, files in os.walk(source) if "__pycache__" not in folder
            for name in files if not name.endswith((".pyc", ".so"))}
    assert {name for name in names if not name.startswith("wheels/")} == tree | {"blender_manifest.toml"}
    assert "blender/pointset_ops.py" in names and "__init__.py" in names


@pytest.mark.skipif(not ZIP, reason="needs the extension zip: run `make test-extension`")
def test_manifest_lists_every_wheel_in_the_zip():
    import tomllib
    import zipfile
    archive = zipfile.ZipFile(ZIP)
    manifest = tomllib.loads(archive.read("blender_manifest.toml").decode())
    listed = {path.removeprefix("./") for path in manifest["wheels"]}
    assert listed == {name for name in archive.namelist() if name.startswith("wheels/")}
    assert manifest["platforms"] == ["linux-x64"]
