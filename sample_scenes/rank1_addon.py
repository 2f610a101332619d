"""Shared by the sample scripts: find the Rank-1 add-on in headless Blender.

Uses the installed extension when it is enabled (`blender --background`
with the user's preferences), otherwise registers the add-on from this
source tree (a Python with the bpy module).
"""
import importlib
import os
import sys

import bpy

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def script_argv(argv):
    """The arguments after `--` (Blender's own come before it)."""
    return argv[argv.index("--") + 1:] if "--" in argv else []


def ensure_addon():
    """The add-on's package name, registering it from the tree if needed."""
    if not hasattr(bpy.types, "RANK1_OT_add_point_set"):
        sys.path.insert(0, REPO)
        import rank1_lattice
        rank1_lattice.register()
    return bpy.types.RANK1_OT_add_point_set.__module__.rpartition(".blender")[0]


def addon_module(name):
    """One of the add-on's own modules (fileio, errors), wherever it lives."""
    return importlib.import_module(ensure_addon() + "." + name)


def run(operator, script, **props):
    """Call an operator; an error it reports ends the script with that message."""
    try:
        return operator(**props)
    except RuntimeError as error:
        raise SystemExit(f"{script}: {error}") from None


def check_outputs(script, overwrite, **paths):
    """Refuse before any work if an output exists (unless overwrite) or can't be written."""
    fileio, errors = addon_module("fileio"), addon_module("errors")
    try:
        for parameter, path in paths.items():
            if path:
                fileio.check_output_path(path, overwrite, f"--{parameter}")
    except errors.ParameterError as error:
        raise SystemExit(f"{script}: error: {error}") from None
    return fileio
