"""The real-Blender target: a Blender binary (RANK1_BLENDER, e.g. the Debian
chroot's tools/realblender/blender) with the extension zip (RANK1_EXTENSION_ZIP)
installed the way a user does.  `make test-realblender` sets both; a plain
pytest run skips this folder with that reason."""
import os
import subprocess

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BLENDER = os.environ.get("RANK1_BLENDER")
ZIP = os.environ.get("RANK1_EXTENSION_ZIP")

# Each test module here is marked with this.
needs_real_blender = pytest.mark.skipif(not (BLENDER and ZIP),
                                        reason="needs a real Blender and the zip: run `make test-realblender`")


class UserBlender:
    """Blender with a throw-away home and user folders, the zip installed into them."""

    def __init__(self, root):
        self.root = root
        self.env = {key: value for key, value in os.environ.items() if key != "PYTHONPATH"}
        self.env.update(HOME=str(root / "home"), BLENDER_USER_RESOURCES=str(root / "user"),
                        XDG_CACHE_HOME=str(root / "cache"))
        (root / "home").mkdir(parents=True, exist_ok=True)

    def run(self, *args, timeout=600, env=None, cwd=None):
        result = subprocess.run([BLENDER, *args], capture_output=True, text=True, timeout=timeout,
                                env=dict(self.env, **(env or {})), cwd=cwd or str(self.root))
        result.output = result.stdout + result.stderr
        return result

    def install(self, zip_path):
        # What a user types; -e enables it and saves the preferences.
        install = self.run("--command", "extension", "install-file", "-r", "user_default", "-e", zip_path)
        assert install.returncode == 0 and "Installed" in install.output, install.output
        # No splash screen over the GUI tests' screenshots.
        prefs = self.run("-b", "--python-expr", "import bpy; bpy.context.preferences.view.show_splash = False; "
                         "bpy.ops.wm.save_userpref()")
        assert prefs.returncode == 0, prefs.output
        return install


@pytest.fixture(scope="session")
def user_blender(tmp_path_factory):
    blender = UserBlender(tmp_path_factory.mktemp("realblender"))
    blender.install(os.path.abspath(ZIP))
    return blender
