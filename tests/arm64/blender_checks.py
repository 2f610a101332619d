"""Every operator of the installed linux-arm64 zip in one Blender process
(start-up under qemu takes minutes), with the check functions the other
Blender targets run:

    blender -b --python tests/arm64/blender_checks.py -- OUT_DIR IMAGE

The extension must already be installed and enabled in the user folders
(`blender --command extension install-file -r user_default -e ZIP`).  Runs
tests/blender_scripts/extension_checks.py's add-on checks (searches, point
sets, sequences, panels, the CLI command), tests/realblender/headless_checks.py
(the bake included; not its Cycles comparison), tests/scatter_blender_checks.py
(scatter on a mesh) and checkerboard_blender_checks.py's comparison without
Cycles, all against the installed package.  Prints one `RANK1 PASS name` or
`RANK1 FAIL name: why` line per behaviour, then `RANK1 DONE`.
"""
import importlib
import os
import platform
import runpy
import sys

TESTS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REPO = os.path.dirname(TESTS)
sys.path[:0] = [TESTS, os.path.join(TESTS, "realblender"), os.path.join(TESTS, "blender_scripts")]

import bpy  # noqa: E402

import headless_checks  # noqa: E402
from headless_checks import ADDON, check  # noqa: E402

ELF_MACHINE_AARCH64 = 183


def installed_as_rank1_lattice(*submodules):
    """Point `import rank1_lattice` (what the source-tree check scripts import)
    at the installed extension, so they test the zip, not this checkout."""
    for name in submodules:
        importlib.import_module(f"{ADDON}.{name}")
    for name, module in list(sys.modules.items()):
        if name == ADDON or name.startswith(ADDON + "."):
            sys.modules["rank1_lattice" + name[len(ADDON):]] = module


def main(out_dir, image_path):
    os.makedirs(out_dir, exist_ok=True)

    @check("blender_runs_on_aarch64")
    def _():
        assert platform.machine() == "aarch64", platform.machine()
        core = sys.modules["rank1_lattice_core"].__file__
        with open(core, "rb") as library:
            header = library.read(20)
        assert header[:4] == b"\x7fELF" and int.from_bytes(header[18:20], "little") == ELF_MACHINE_AARCH64, core
        return f"Blender {bpy.app.version_string}, core {os.path.basename(core)} (ELF aarch64)"

    # The add-on checks of the installed-zip test (tests/test_extension_install.py), on this install.
    import extension_checks
    extension_checks.load_modules(ADDON)
    for name in extension_checks.ADDON_CHECKS:
        check(name)(extension_checks.CHECKS[name])

    # The real-Blender operator checks; the comparison runs below, without Cycles.
    headless_checks.SKIP.update({"checkerboard_scene_opens", "checkerboard_comparison"})
    headless_checks.main(os.path.join(out_dir, "headless"), "", image_path)

    installed_as_rank1_lattice("errors", "blender.geometry_nodes", "blender.scatter_io", "blender.scatter_ops",
                               "blender.from_blender", "checkerboard.samplers", "checkerboard.images",
                               "checkerboard.render")

    @check("scatter_on_a_mesh")
    def _():
        scatter = importlib.import_module("scatter_blender_checks")   # imported here: it checks the zip's package
        scatter.main()                              # raises at its first failed check; leaves the add-on registered

    @check("plot_text_from_the_zips_matplotlib")
    def _():
        import matplotlib
        site = os.path.join(bpy.utils.user_resource('EXTENSIONS'), ".local")
        assert matplotlib.__file__.startswith(site), matplotlib.__file__
        plot = importlib.import_module(ADDON + ".plot")
        canvas = plot.line_plot([("a", [4, 16, 64], [0.1, 0.03, 0.01])], title="L2 error against samples per pixel", size=(500, 300))
        blank = plot.line_plot([("a", [4, 16, 64], [0.1, 0.03, 0.01])], title="", size=(500, 300))
        dark = lambda pixels: int((pixels[:40].mean(axis=-1) < 0.5).sum())
        assert dark(canvas) > dark(blank) + 100, (dark(blank), dark(canvas))
        return f"matplotlib {matplotlib.__version__} from {os.path.dirname(matplotlib.__file__)}"

    scene_path = os.path.join(out_dir, "checkerboard.blend")

    @check("checkerboard_comparison_without_cycles")
    def _():
        build = runpy.run_path(os.path.join(REPO, "sample_scenes", "build_checkerboard_scene.py"))["build"]
        build(scene_path)                                  # empties the scene, keeps the preferences
        sys.argv = [sys.argv[0], "--", scene_path, os.path.join(out_dir, "checkerboard")]
        checks = importlib.import_module("checkerboard_blender_checks")
        checks.check_operator_comparison()


if __name__ == "__main__":
    main(*sys.argv[sys.argv.index("--") + 1:])
    print("RANK1 DONE", flush=True)
