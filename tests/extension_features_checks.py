"""What the installed zip brings to a Blender that has nothing beside it.

    python extension_features_checks.py ZIP          (the bpy module)
    blender -b --python extension_features_checks.py -- ZIP

Installs ZIP into the user repository (the caller points
BLENDER_USER_RESOURCES at a temporary folder), then checks that plots have
text from the bundled matplotlib, and that OpenImageIO is found where this
Blender ships it (bpy 4.5+: expose_bundled_modules) or its features say in
one line that it is missing (bpy 4.2).  Prints `RANK1 PASS|FAIL name: detail`
lines and `RANK1 MEASURED name value` lines.
"""
import importlib
import importlib.util
import os
import sys
import time
import traceback

import bpy
import numpy as np

MODULE = "bl_ext.user_default.rank1_lattice"


def check(function):
    try:
        detail = function()
    except Exception as error:
        traceback.print_exc()
        print(f"RANK1 FAIL {function.__name__}: {type(error).__name__}: {error}".replace("\n", " "), flush=True)
    else:
        print(f"RANK1 PASS {function.__name__}" + (f": {detail}" if detail else ""), flush=True)


def main(zip_path):
    site = os.path.join(bpy.utils.user_resource('EXTENSIONS'), ".local", "lib",
                        f"python{sys.version_info[0]}.{sys.version_info[1]}", "site-packages")
    clean = os.environ.get("RANK1_CLEAN") == "1"

    @check
    def nothing_beside_bpy():
        """In a clean environment neither matplotlib nor a PyPI OpenImageIO is importable before installing."""
        if not clean:
            return "not a clean environment: skipped"
        found = [name for name in ("matplotlib", "PIL", "OpenImageIO") if importlib.util.find_spec(name)]
        assert not found, found

    @check
    def installed():
        start = time.perf_counter()
        assert bpy.ops.extensions.package_install_files(
            filepath=os.path.abspath(zip_path), repo='user_default', enable_on_install=True) == {'FINISHED'}
        print(f"RANK1 MEASURED install_seconds {time.perf_counter() - start:.2f}", flush=True)
        assert MODULE in bpy.context.preferences.addons

    @check
    def matplotlib_from_the_extension():
        start = time.perf_counter()
        import matplotlib.pyplot  # noqa: F401  (what a user's script would import)
        seconds = time.perf_counter() - start
        print(f"RANK1 MEASURED import_matplotlib_pyplot_seconds {seconds:.3f}", flush=True)
        import matplotlib
        if clean:       # elsewhere a matplotlib installed beside bpy may come first
            assert matplotlib.__file__.startswith(site), matplotlib.__file__
        return f"matplotlib {matplotlib.__version__}, import matplotlib.pyplot {seconds:.2f} s"

    @check
    def plot_has_text():
        plot = importlib.import_module(MODULE + ".plot")
        def dark_title(title):
            pixels = plot.line_plot([("a", [4, 16, 64], [0.1, 0.03, 0.01])], title=title, size=(500, 300))
            return int((pixels[:40].mean(axis=-1) < 0.5).sum())
        blank, titled = dark_title(""), dark_title("L2 error against samples per pixel")
        assert titled > blank + 100, (blank, titled)
        canvas = np.ones((40, 200, 3), np.float32)
        plot.draw_text(canvas, 5, 30, "mmd, 16 spp")
        assert (canvas.mean(axis=-1) < 0.5).sum() > 30

    @check
    def openimageio_where_blender_ships_it():
        oiio = importlib.import_module(MODULE + ".oiio")
        errors = importlib.import_module(MODULE + ".errors")
        ships = hasattr(bpy.utils, "expose_bundled_modules")          # bpy 4.5 and later
        try:
            module = oiio.load_oiio("Baking a lattice texture")
        except errors.MissingFeature as error:
            assert not ships, f"this bpy bundles OpenImageIO but it was not found: {error}"
            assert "OpenImageIO" in str(error) and "Baking a lattice texture" in str(error), str(error)
            return f"missing, says: {error}"
        if clean:
            bundled = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(bpy.__file__))))   # bpy/VERSION
            assert module.__file__.startswith(bundled), (module.__file__, bundled)
        return f"OpenImageIO from {module.__file__}"

    @check
    def bake_without_openimageio_is_one_line():
        if hasattr(bpy.utils, "expose_bundled_modules"):
            return "this Blender has OpenImageIO: nothing to refuse"
        settings = bpy.context.scene.rank1_texture
        image = bpy.data.images.new("source", 64, 64)
        settings.source, settings.image, settings.n = 'IMAGE', image, 256
        settings.out, settings.overwrite = os.path.join(os.environ["HOME"], "bake.exr"), True
        try:
            bpy.ops.rank1.bake_lattice_texture()
        except RuntimeError as error:
            message = str(error).strip()
            assert "OpenImageIO" in message and "\n" not in message and "Traceback" not in message, message
            return message
        raise AssertionError("the bake ran without OpenImageIO")


if __name__ == "__main__":
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:]
    main(argv[0])
    print("RANK1 DONE", flush=True)
