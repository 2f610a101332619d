"""The chroot wrapper (tools/realblender/run) on a machine that keeps the
cached chroot between clones: a clone whose folder was deleted and made again
at the same path must still be seen inside the chroot (a CI machine does this;
the bind mount of the old folder showed an empty directory), and a clone inside
a folder the chroot shows already must stay deletable on the host."""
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


def assert_marker_seen(wrapper, marker, context):
    """The wrapper, run in the fake clone, reads the clone's marker as the host has it."""
    seen = subprocess.run([wrapper, "cat", marker], capture_output=True, text=True, timeout=60,
                          cwd=os.path.dirname(marker))
    with open(marker) as f:
        expected = f.read()
    assert seen.returncode == 0 and seen.stdout == expected, (context, seen.stdout, seen.stderr)


def shown_inside(path):
    """Whether the chroot already shows the host's folder at path (through a binding of it
    or of a folder above it)."""
    try:
        inside, host = os.stat(ROOT + path), os.stat(path)
    except FileNotFoundError:
        return False
    return (inside.st_dev, inside.st_ino) == (host.st_dev, host.st_ino)


def unbound_base():
    """A host folder the chroot does not show yet, so that the wrapper must bind the fake
    clone's parent itself (which is what a clone made again at the same path tests)."""
    for base in ("/var/tmp", "/srv", "/opt", "/mnt"):
        if os.path.isdir(base) and not shown_inside(base):
            return base
    pytest.skip("every candidate folder for the fake clone is already bound into the chroot")


def remove_binding(parent):
    inside = ROOT + parent
    subprocess.run(["umount", "-l", inside], capture_output=True)
    if not os.path.ismount(inside) and os.path.isdir(inside) and not os.listdir(inside):
        os.rmdir(inside)


def test_a_clone_made_again_at_the_same_path_is_seen():
    parent = tempfile.mkdtemp(prefix="rank1-wrapper-", dir=unbound_base())
    try:
        for attempt in range(2):
            assert_marker_seen(*make_clone(parent), attempt)
            shutil.rmtree(parent)
            os.makedirs(parent)
    finally:
        remove_binding(parent)
        shutil.rmtree(parent, ignore_errors=True)


def test_a_clone_inside_a_bound_folder_can_still_be_deleted():
    """/tmp is bound as a whole, so a clone under it is seen already; binding its parent
    again would mount that folder onto itself and the host's rmtree would fail (EBUSY)."""
    parent = tempfile.mkdtemp(prefix="rank1-wrapper-", dir="/tmp")
    try:
        assert_marker_seen(*make_clone(parent), "under /tmp")
        assert shown_inside(parent)
        shutil.rmtree(parent)
        assert not os.path.exists(parent)
    finally:
        if os.path.exists(parent):
            remove_binding(parent)
            shutil.rmtree(parent, ignore_errors=True)
