"""How a test runs a Blender check script, in the bpy module or in a real Blender.

By default a check runs as ``python script args`` with the bpy module of the
test's own interpreter.  With RANK1_BLENDER set to a Blender binary (or a
wrapper around one) it runs as ``blender -b --factory-startup --python script
-- args``.  Check scripts read their arguments with ``script_args()``.
"""
import os
import sys


def blender_argv(script, *args):
    """The command line that runs `script` with `args` in the selected Blender."""
    binary = os.environ.get("RANK1_BLENDER")
    if binary:
        return [binary, "-b", "--factory-startup", "--python", script, "--", *args]
    return [sys.executable, script, *args]


def script_args(argv=None):
    """A check script's own arguments: those after "--" if present, else argv[1:]."""
    argv = sys.argv if argv is None else argv
    return argv[argv.index("--") + 1:] if "--" in argv else argv[1:]
