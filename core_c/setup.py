"""One abi3 wheel (Limited API, Python >= 3.11) for every Blender from 4.2 on."""
import glob
import os

from setuptools import Extension, setup

here = os.path.dirname(os.path.abspath(__file__))
sources = sorted(os.path.relpath(p, here) for p in glob.glob(os.path.join(here, "src", "*.c")))
extra = os.environ.get("RANK1_CFLAGS", "").split()

setup(
    ext_modules=[
        Extension(
            "rank1_lattice_core",
            sources=sources,
            define_macros=[("Py_LIMITED_API", "0x030B0000")],
            py_limited_api=True,
            extra_compile_args=["-std=c11", "-O2", "-Wall", "-Wextra", "-Werror=implicit-function-declaration", "-pthread"] + extra,
            extra_link_args=["-pthread"] + extra,   # batch calls and the exact search use threads
        )
    ],
    options={"bdist_wheel": {"py_limited_api": "cp311"}},
)
