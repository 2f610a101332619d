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
