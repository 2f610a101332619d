"""Run blender_job.py in a separate Blender process.

Reading a .blend file needs Blender.  The command line never imports bpy
itself (so `python -m rank1_lattice` stays light and no Blender state
leaks into it); instead it starts a second process:
- inside Blender (bpy imported, bpy.app.binary_path set): that Blender
  binary in background mode, `blender -b --factory-startup --python`;
- otherwise: this same Python, which must have the bpy module
  (pip install bpy) to import it.
The job writes JSON (and images) into files we name; a failure becomes a
ParameterError with the last line of the job's error output.  With a
Control, a cancel terminates the child process (Esc in Blender while
Cycles renders) and raises Cancelled.
"""
import json
import os
import subprocess
import sys
import tempfile

from ..errors import Cancelled, ParameterError

POLL_SECONDS = 0.1

JOB = os.path.join(os.path.dirname(os.path.abspath(__file__)), "blender_job.py")


def blender_command(script, args):
    """The command line that runs `script` (a job that imports bpy) in a child Blender."""
    bpy = sys.modules.get("bpy")
    binary = getattr(getattr(bpy, "app", None), "binary_path", "") if bpy else ""
    if binary:
        # A Python error in the job must be a failed exit status, as with the bpy module.
        return [binary, "-b", "--factory-startup", "--python-exit-code", "1", "--python", script, "--", *args]
    return [sys.executable, script, *args]


def _wait(process, control):
    """(stdout, stderr) of the finished process; terminate it if the control cancels."""
    while True:
        try:
            return process.communicate(timeout=None if control is None else POLL_SECONDS)
        except subprocess.TimeoutExpired:
            if control.cancelled:
                process.terminate()
                try:
                    process.communicate(timeout=5)
                except subprocess.TimeoutExpired:
                    process.kill()
                    process.communicate()
                raise Cancelled("the Blender job was cancelled") from None


def run_job(args, failure="the Blender job failed", control=None):
    # The job imports this package from its folder; our sys.path lets it find the core
    # wheel wherever Blender installed it (an extension's site-packages, say).
    env = dict(os.environ, RANK1_SYS_PATH=os.pathsep.join(p for p in sys.path if p))
    process = subprocess.Popen(blender_command(JOB, args), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    stdout, stderr = _wait(process, control)
    if process.returncode != 0:
        lines = (stderr or stdout).strip().splitlines()[-3:]
        if any("No module named 'bpy'" in line for line in lines):
            raise ParameterError("reading a .blend file needs Blender: install the bpy module "
                                 "(pip install bpy) or run `blender --command rank1 checkerboard ...`")
        # the last line of the job's traceback is the message; the rest is noise here
        raise ParameterError(f"{failure}: {lines[-1] if lines else 'no message'}")
    return stdout, stderr


def _read_json(path, failure, output):
    """The job's JSON result; a job that ended without writing it (a Blender that
    could not open the file says so only on its console) is one line, too."""
    try:
        with open(path) as stream:
            return json.load(stream)
    except FileNotFoundError:
        stdout, stderr = output
        lines = [line for line in (stderr + stdout).splitlines()
                 if "newer version" in line or line.startswith(("Error", "Warning: unable"))]
        raise ParameterError(f"{failure}: {lines[-1].strip() if lines else 'the Blender job wrote no result'}") from None


def check_blend(path, parameter="SCENE"):
    if not os.path.isfile(path):
        raise ParameterError(f"{parameter}: {path} is not a file")
    return os.path.abspath(path)


def export_scene(blend_path):
    """The scene description dict of a .blend file."""
    blend_path = check_blend(blend_path)
    with tempfile.TemporaryDirectory(prefix="rank1-") as folder:
        out = os.path.join(folder, "scene.json")
        failure = f"SCENE: {blend_path} could not be read as a Blender scene"
        return _read_json(out, failure, run_job(["export", blend_path, out], failure=failure))


def render_cycles(blend_path, out_dir, resolution, counts, control=None):
    """Cycles renders at each sample count: {"blender", "results": [{spp, seconds, image}]}.
    A cancel through `control` stops the Blender process."""
    blend_path = check_blend(blend_path)
    with tempfile.TemporaryDirectory(prefix="rank1-") as folder:
        out = os.path.join(folder, "cycles.json")
        output = run_job(["cycles", blend_path, os.path.abspath(out_dir), f"{resolution[0]}x{resolution[1]}",
                          ",".join(str(n) for n in counts), out], control=control)
        return _read_json(out, "the Cycles render failed", output)
