"""The chroot wrapper (tools/realblender/run) on a machine that keeps the
cached chroot between clones: a clone whose folder was deleted and made again
at the same path must still be seen inside the chroot (a CI machine does this;
the bind mount of the old folder showed an empty directory)."""
import os
import shutil
import subprocess
import tempfile

import pytest

from conftest import REPO, needs_real_blender

pytestmark = [needs_real_blender,
              pytest.mark.skipif(os.geteuid() != 0, reason="the wrapper bind-mounts: needs root")]
WRAPPER = os.path.join(REPO, "tools", "realblender", "run")
ROOT = os.environ.get("RANK1_CHROOT", "/var/cache/rank1-lattice/trixie")


def make_clone(parent):
    """A folder shaped like a clone at parent/main, holding only the wrapper."""
    tools = os.path.join(parent, "main", "tools", "realblender")
    os.makedirs(tools)
    shutil.copy(WRAPPER, tools)
    marker = os.path.join(parent, "main", "marker")
    with open(marker, "w") as f:
        f.write(str(os.stat(tools).st_ino))
    return os.path.join(tools, "run"), marker


def scratch_base():
    """A folder for the fake clone outside everything the wrapper binds as a whole: /tmp,
    and this clone's own parent.  Inside the real clone's parent (a clone at /var/tmp/ci),
    the fake clone's binding would be a folder bound onto itself through that parent's
    binding, and the host could not remove it (EBUSY)."""
    share = os.path.dirname(REPO)
    for base in ("/var/tmp", "/srv", "/opt", "/mnt"):
        if os.path.isdir(base) and os.path.commonpath([base, share]) != share and not base.startswith("/tmp"):
            return base
    pytest.skip(f"no folder outside {share} and /tmp for the fake clone")


def test_a_clone_made_again_at_the_same_path_is_seen():
    parent = tempfile.mkdtemp(prefix="rank1-wrapper-", dir=scratch_base())
    try:
        for attempt in range(2):
            wrapper, marker = make_clone(parent)
            seen = subprocess.run([wrapper, "cat", marker], capture_output=True, text=True, timeout=60,
                                  cwd=os.path.dirname(marker))
            with open(marker) as f:
                expected = f.read()
            assert seen.returncode == 0 and seen.stdout == expected, (attempt, seen.stdout, seen.stderr)
            shutil.rmtree(parent)
            os.makedirs(parent)
    finally:
        inside = ROOT + parent
        subprocess.run(["umount", "-l", inside], capture_output=True)
        if not os.path.ismount(inside) and os.path.isdir(inside) and not os.listdir(inside):
            os.rmdir(inside)
        shutil.rmtree(parent, ignore_errors=True)
