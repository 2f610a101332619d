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
def test_zip_holds_the_add_on_manifest_and_wheel_only():
    import zipfile
    from test_extension_source import REPO
    names = set(zipfile.ZipFile(ZIP).namelist())
    wheels = {name for name in names if name.startswith("wheels/")}
    assert len(wheels) == 1 and wheels.pop().endswith("-cp311-abi3-linux_x86_64.whl")
    source = os.path.join(REPO, "rank1_lattice")
    tree = {os.path.relpath(os.path.join(folder, name), source)
            for folder, dirs, files in os.walk(source) if "__pycache__" not in folder
            for name in files if not name.endswith((".pyc", ".so"))}
    assert {name for name in names if not name.startswith("wheels/")} == tree | {"blender_manifest.toml"}
    assert "blender/pointset_ops.py" in names and "__init__.py" in names
