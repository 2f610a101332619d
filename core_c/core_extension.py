"""The core as a setuptools Extension: one abi3 module (Limited API 3.11),
built by `pip install .` at the top (the rank1_lattice package) and by
core_c/setup.py (the core alone: the sanitizer build, mk/reliability.mk).
The shipped wheels are cross-built with zig instead (tools/cross/)."""
import glob
import os

from setuptools import Extension


def core_extension(src_dir, extra=()):
    """src_dir: the sources' folder, relative to the setup.py that calls this (setuptools' cwd)."""
    return Extension(
        "rank1_lattice_core",
        sources=sorted(glob.glob(os.path.join(src_dir, "*.c"))),
        define_macros=[("Py_LIMITED_API", "0x030B0000")],
        py_limited_api=True,
        extra_compile_args=["-std=c11", "-O2", "-ffp-contract=off", "-Wall", "-Wextra", "-Werror=implicit-function-declaration",
                            "-pthread", *extra],
        extra_link_args=["-pthread", *extra],   # batch calls and the exact search use threads
    )


WHEEL_OPTIONS = {"bdist_wheel": {"py_limited_api": "cp311"}}
