"""Run blender_job.py in a separate Blender process.

Reading a .blend file needs Blender.  The command line never imports bpy
itself (so `python -m rank1_lattice` stays light and no Blender state
leaks into it); instead it starts a second process:
- inside Blender (bpy imported, bpy.app.binary_path set): that Blender
  binary in background mode, `blender -b --factory-startup --python`;
- otherwise: this same Python, which must have the bpy module
  (pip install bpy) to import it.
The job writes JSON (and images) into files we name; a failure becomes a
ParameterError with the last lines of the job's error output.
"""
import json
import os
import subprocess
import sys
import tempfile

from ..errors import ParameterError

JOB = os.path.join(os.path.dirname(os.path.abspath(__file__)), "blender_job.py")


def _command(args):
    bpy = sys.modules.get("bpy")
    binary = getattr(getattr(bpy, "app", None), "binary_path", "") if bpy else ""
    if binary:
        return [binary, "-b", "--factory-startup", "--python", JOB, "--", *args]
    return [sys.executable, JOB, *args]


def run_job(args, timeout=None, failure="the Blender job failed"):
    # The job imports this package from its folder; our sys.path lets it find the core
    # wheel wherever Blender installed it (an extension's site-packages, say).
    env = dict(os.environ, RANK1_SYS_PATH=os.pathsep.join(p for p in sys.path if p))
    result = subprocess.run(_command(args), capture_output=True, text=True, timeout=timeout, env=env)
    if result.returncode != 0:
        lines = (result.stderr or result.stdout).strip().splitlines()[-3:]
        if any("No module named 'bpy'" in line for line in lines):
            raise ParameterError("reading a .blend file needs Blender: install the bpy module "
                                 "(pip install bpy) or run `blender --command rank1 checkerboard ...`")
        # the last line of the job's traceback is the message; the rest is noise here
        raise ParameterError(f"{failure}: {lines[-1] if lines else 'no message'}")
    return result


def check_blend(path, parameter="SCENE"):
    if not os.path.isfile(path):
        raise ParameterError(f"{parameter}: {path} is not a file")
    return os.path.abspath(path)


def export_scene(blend_path):
    """The scene description dict of a .blend file."""
    blend_path = check_blend(blend_path)
    with tempfile.TemporaryDirectory(prefix="rank1-") as folder:
        out = os.path.join(folder, "scene.json")
        run_job(["export", blend_path, out], failure=f"SCENE: {blend_path} could not be read as a Blender scene")
        with open(out) as stream:
            return json.load(stream)


def render_cycles(blend_path, out_dir, resolution, counts):
    """Cycles renders at each sample count: {"blender", "results": [{spp, seconds, image}]}."""
    blend_path = check_blend(blend_path)
    with tempfile.TemporaryDirectory(prefix="rank1-") as folder:
        out = os.path.join(folder, "cycles.json")
        run_job(["cycles", blend_path, os.path.abspath(out_dir), f"{resolution[0]}x{resolution[1]}",
                 ",".join(str(n) for n in counts), out])
        with open(out) as stream:
            return json.load(stream)
