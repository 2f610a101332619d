"""The sample scenes as .blend files, built from their scripts by the Blender
a test runs in (sample_scenes/build_*.py), so each Blender reads a file in its
own format.  Cached in build/sample_scenes/<which Blender>/; `make` builds the
bpy 5.3 ones the same way (mk/sample_scenes.mk)."""
import hashlib
import os
import subprocess
import sys

from blender_run import blender_argv

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCRIPTS = {"checkerboard": "build_checkerboard_scene.py"}


def blender_key():
    """bpy53 for .venv/bpy53 (the bpy module), blender-<hash> for a RANK1_BLENDER binary."""
    binary = os.environ.get("RANK1_BLENDER")
    if binary:
        return "blender-" + hashlib.sha1(os.path.realpath(binary).encode()).hexdigest()[:8]
    return os.path.basename(sys.prefix)


def scene_path(name="checkerboard"):
    """The path of sample scene `name` for this Blender, built on first use."""
    path = os.path.join(REPO, "build", "sample_scenes", blender_key(), f"{name}.blend")
    script = os.path.join(REPO, "sample_scenes", SCRIPTS[name])
    if not os.path.isfile(path) or os.path.getmtime(path) < os.path.getmtime(script):
        os.makedirs(os.path.dirname(path), exist_ok=True)
        partial = path[:-len(".blend")] + f".partial{os.getpid()}.blend"
        env = dict(os.environ, PYTHONPATH=os.pathsep.join([REPO, os.environ.get("PYTHONPATH", "")]))
        built = subprocess.run(blender_argv(script, partial), capture_output=True, text=True, env=env, timeout=300)
        if built.returncode != 0 or not os.path.isfile(partial):
            raise RuntimeError(f"building {name}.blend failed:\n{built.stdout}{built.stderr}")
        os.replace(partial, path)
    return path
