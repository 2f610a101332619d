"""Cross-build the exact C core for one platform with zig and write its wheel.

    python tools/cross/build_core.py PLATFORM_TAG --include DIR [--libs DIR] --out DIR [--package]

PLATFORM_TAG is one of targets.TARGETS.  The core wheel is
rank1_lattice_core-VERSION-cp311-abi3-PLATFORM_TAG.whl (the extension
module alone); with --package it is the researchers' wheel
rank1_lattice-VERSION-cp311-abi3-PLATFORM_TAG.whl: the same module beside
the rank1_lattice package, with its dependencies, extras and console
script from the top-level pyproject.toml.  Run it with the Python that has
the pinned ziglang (mk/cross.mk: ZIG_VENV).  Warnings are errors on every target.
"""
import argparse
import glob
import os
import subprocess
import sys
import tempfile
import tomllib

from targets import LIMITED_API, PYTHON_TAG, TARGETS
from wheel import write_wheel

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SOURCES = sorted(glob.glob(os.path.join(REPO, "core_c", "src", "*.c")))
CFLAGS = ("-shared", "-O2", "-std=c11", "-ffp-contract=off", "-Wall", "-Wextra", "-Werror", "-s", f"-DPy_LIMITED_API={LIMITED_API}")


def compile_core(tag, include, libs):
    """The extension module's bytes for platform `tag`."""
    target = TARGETS[tag]
    with tempfile.TemporaryDirectory() as tmp:   # zig leaves .pdb and .lib beside a .pyd
        out = os.path.join(tmp, target.filename)
        cmd = [sys.executable, "-m", "ziglang", "cc", "-target", target.zig, *CFLAGS, *target.compile_flags,
               "-I", include, *SOURCES, *(["-L", libs] if libs else []), *target.link_flags, "-o", out]
        subprocess.run(cmd, check=True)
        with open(out, "rb") as stream:
            return stream.read()


def pyproject(path):
    with open(path, "rb") as stream:
        return tomllib.load(stream)["project"]


def package_files():
    """The rank1_lattice package's sources, as pip install . installs them."""
    files = {}
    root = os.path.join(REPO, "rank1_lattice")
    for path in sorted(glob.glob(os.path.join(root, "**", "*.py"), recursive=True)):
        with open(path, "rb") as stream:
            files[os.path.relpath(path, REPO).replace(os.sep, "/")] = stream.read()
    return files


def package_metadata(project):
    lines = [f"Summary: {project['description']}", f"Requires-Python: {project['requires-python']}",
             f"License: {project['license']['text']}"]
    lines += [f"Requires-Dist: {dep}" for dep in project.get("dependencies", ())]
    for extra, deps in project.get("optional-dependencies", {}).items():
        lines.append(f"Provides-Extra: {extra}")
        lines += [f'Requires-Dist: {dep}; extra == "{extra}"' for dep in deps]
    scripts = project.get("scripts", {})
    entry_points = "[console_scripts]\n" + "".join(f"{k} = {v}\n" for k, v in scripts.items()) if scripts else None
    return lines, entry_points


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("tag", choices=sorted(TARGETS))
    parser.add_argument("--include", required=True, help="Python headers (Python.h) for the target")
    parser.add_argument("--libs", help="python3.lib's folder (Windows)")
    parser.add_argument("--out", required=True)
    parser.add_argument("--package", action="store_true", help="the rank1_lattice wheel, not the core's")
    args = parser.parse_args()
    module = compile_core(args.tag, args.include, args.libs)
    tag = f"{PYTHON_TAG}-{args.tag}"
    filename = TARGETS[args.tag].filename
    if args.package:
        project = pyproject(os.path.join(REPO, "pyproject.toml"))
        lines, entry_points = package_metadata(project)
        files = {**package_files(), filename: module}
    else:
        project = pyproject(os.path.join(REPO, "core_c", "pyproject.toml"))
        lines, entry_points = [f"Summary: {project['description']}",
                               f"Requires-Python: {project['requires-python']}"], None
        files = {filename: module}
    print(write_wheel(args.out, project["name"], project["version"], tag, files, lines, entry_points))


if __name__ == "__main__":
    main()
