"""Run inside Blender (bpy) by test_checkerboard_blender.py: one check per argument.

    python tests/checkerboard_blender_checks.py SCENE.blend OUT_DIR CHECK...
Prints "PASS <check>" for each check that passed, "FAIL <check>" and the traceback otherwise.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import bpy  # noqa: E402
import numpy as np  # noqa: E402

import rank1_lattice  # noqa: E402
from rank1_lattice.blender import from_blender  # noqa: E402
from rank1_lattice.checkerboard import samplers  # noqa: E402
from rank1_lattice.checkerboard.images import read_exr  # noqa: E402
from rank1_lattice.checkerboard.render import Prepared, render  # noqa: E402

ARGS = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:]   # blender --python script -- args
BLEND, OUT = ARGS[0], ARGS[1]


def open_scene():
    bpy.ops.wm.open_mainfile(filepath=BLEND)
    scene = bpy.context.scene
    scene.render.resolution_x, scene.render.resolution_y = 48, 24
    return scene


def description(scene):
    return from_blender.read_scene(scene, bpy.context.evaluated_depsgraph_get())


def snapshot(scene):
    """What a failed operation must leave as it was."""
    return ([(o.name, tuple(map(tuple, o.matrix_world)), o.hide_render) for o in scene.objects],
            scene.camera.name if scene.camera else None, scene.render.engine,
            tuple(getattr(scene.rank1_checkerboard, k) for k in ("sampler", "samples", "threshold", "output")))


def check_reader():
    scene = open_scene()
    d = description(scene)
    assert d.camera.name == "Camera" and [p.name for p in d.planes] == ["Checker Plane"], d
    assert d.planes[0].coordinate == "OBJECT" and d.planes[0].scale == 1.0
    assert d.resolution == (48, 24) and d.unsupported == ()
    assert np.allclose(d.world, (0.25, 0.4, 0.7))
    bpy.ops.mesh.primitive_cube_add(location=(0, 5, 0.5))
    bpy.ops.object.light_add(type='POINT', location=(0, 0, 3))
    listed = description(scene).unsupported
    assert any(item.startswith("Cube (MESH)") for item in listed), listed
    assert any(item.startswith("Point (LIGHT)") for item in listed), listed


def check_generated_coordinates():
    """Generated coordinates follow Cycles' mesh_texture_space formula."""
    scene = open_scene()
    plane = scene.objects["Checker Plane"]
    tree = plane.active_material.node_tree
    checker = next(n for n in tree.nodes if n.type == 'TEX_CHECKER')
    tree.links.remove(checker.inputs["Vector"].links[0])
    d = description(scene).planes[0]
    assert d.coordinate == "GENERATED"
    loc, size = np.array(plane.data.texspace_location), np.array(plane.data.texspace_size)
    m = np.array(d.texture_matrix)
    corner = loc + size                                       # the texture space's far corner -> 1
    assert np.allclose((m[:3, :3] @ corner + m[:3, 3])[size != 0], 1.0)


def check_engine_matches_numpy():
    scene = open_scene()
    scene.render.engine = 'RANK1_CHECKERBOARD'
    settings = scene.rank1_checkerboard
    results = {}
    for sampler in ("mmd", "anisotropic", "jittered"):
        settings.sampler, settings.samples, settings.threshold = sampler, 16, 3.0
        bpy.ops.render.render()
        path = os.path.join(OUT, f"engine_{sampler}.exr")
        scene.render.image_settings.file_format = 'OPEN_EXR'
        scene.render.image_settings.color_depth = '32'
        bpy.data.images["Render Result"].save_render(filepath=path, scene=scene)
        prepared = Prepared(description(scene))
        expected = render(prepared, samplers.make(sampler, 16, 0, prepared.centre, 3.0))
        got = read_exr(path)
        assert got.shape == expected.shape and np.array_equal(got, expected), (sampler, np.abs(got - expected).max())
        results[sampler] = got
    assert not np.array_equal(results["mmd"], results["anisotropic"])


def check_engine_reports():
    """F12 warns about what it does not render and refuses a bad scene with an error."""
    scene = open_scene()
    scene.render.engine = 'RANK1_CHECKERBOARD'
    bpy.ops.mesh.primitive_cube_add(location=(0, 5, 0.5))
    bpy.ops.render.render()               # the warning goes to the log the test reads
    print("ENGINE-WARNING-ABOVE", flush=True)
    scene.camera.location = (0, 0, -1)
    bpy.context.view_layer.update()
    before = snapshot(scene)
    try:
        bpy.ops.render.render()
    except RuntimeError as error:
        assert "is below plane 'Checker Plane'" in str(error), str(error)
    else:
        raise AssertionError("a camera below the plane was rendered")
    assert snapshot(scene) == before


def check_operator_refuses_bad_scenes():
    scene = open_scene()
    camera = scene.camera
    for change, message in ((lambda: setattr(camera, "location", (0, 0, -1)), "is below plane"),
                            (lambda: setattr(camera, "location", (0, 0, 0)), "lies inside plane"),
                            (lambda: setattr(scene, "camera", None), "no camera"),
                            (lambda: setattr(scene.objects["Checker Plane"], "hide_render", True),
                             "no checker plane"),
                            (lambda: setattr(scene.rank1_checkerboard, "comparison_samples", "16,0"),
                             "Sample Counts must be an integer in 1..")):
        scene = open_scene()
        camera = scene.camera
        change()
        bpy.context.view_layer.update()
        before = snapshot(scene)
        images = len(bpy.data.images)
        try:
            bpy.ops.rank1.checkerboard_comparison()
        except RuntimeError as error:
            assert message in str(error), (message, str(error))
        else:
            raise AssertionError(f"no error for {message}")
        assert snapshot(scene) == before and len(bpy.data.images) == images


def check_operator_comparison():
    scene = open_scene()
    settings = scene.rank1_checkerboard
    settings.comparison_samples, settings.reference_samples, settings.use_cycles = "4,16", 256, False
    settings.output = os.path.join(OUT, "comparison")
    before = snapshot(scene)
    assert bpy.ops.rank1.checkerboard_comparison() == {'FINISHED'}
    assert snapshot(scene) == before
    names = {image.name for image in bpy.data.images}
    assert {"sheet_16spp.png", "error_vs_spp.png", "error_vs_time.png"} <= names, names
    assert os.path.isfile(os.path.join(OUT, "comparison", "comparison.json"))


class _WindowManager:
    """Just what the modal operator calls, for running it without a window."""
    windows = ()

    def __init__(self):
        self.progress, self.removed = [], []

    def event_timer_add(self, step, window=None):
        return "timer"

    def event_timer_remove(self, timer):
        self.removed.append(timer)

    def modal_handler_add(self, op):
        pass

    def progress_begin(self, low, high):
        self.progress.append(("begin", high))

    def progress_update(self, value):
        self.progress.append(value)

    def progress_end(self):
        self.progress.append("end")


def _run_modal(cancel_after=None):
    import time
    import types
    from rank1_lattice.blender import checkerboard_ops
    from rank1_lattice.blender.modal_worker import ModalWorker
    operator_class = checkerboard_ops.RANK1_OT_checkerboard_comparison

    class Operator(ModalWorker):   # the real operator's methods, without bpy's Operator base
        invoke, on_progress, on_finish, _prepare = (operator_class.invoke, operator_class.on_progress,
                                                    operator_class.on_finish, operator_class._prepare)

        def __init__(self):
            self.reports = []

        def report(self, level, message):
            self.reports.append((set(level), message))

    wm = _WindowManager()
    context = types.SimpleNamespace(scene=bpy.context.scene, window=object(), window_manager=wm, workspace=None,
                                    evaluated_depsgraph_get=bpy.context.evaluated_depsgraph_get)
    op = Operator()
    assert op.invoke(context, None) == {'RUNNING_MODAL'}
    tick = types.SimpleNamespace(type='TIMER', value='NOTHING')     # like bpy.types.Event: no timer id
    for step in range(6000):
        if step == cancel_after:
            esc = types.SimpleNamespace(type='ESC', value='PRESS')
            assert op.modal(context, esc) == {'RUNNING_MODAL'}
        status = op.modal(context, tick)
        if status != {'RUNNING_MODAL'}:
            assert wm.removed == ["timer"] and wm.progress[-1] == "end"
            return status, op.reports, wm.progress
        time.sleep(0.01)
    raise AssertionError("the comparison did not end")


def check_operator_modal():
    """Progress while it runs, Esc cancels leaving the scene as it was, then a full run."""
    scene = open_scene()
    settings = scene.rank1_checkerboard
    # A reference large enough (1.5e8 samples) that Esc always comes first.
    settings.comparison_samples, settings.reference_samples, settings.use_cycles = "4,16", 1 << 17, False
    settings.output = os.path.join(OUT, "modal")
    before, images = snapshot(scene), len(bpy.data.images)
    status, reports, _ = _run_modal(cancel_after=1)
    assert status == {'CANCELLED'} and any("cancelled" in text for _, text in reports), reports
    assert snapshot(scene) == before and len(bpy.data.images) == images
    settings.reference_samples, settings.overwrite = 64, True
    status, reports, progress = _run_modal()
    assert status == {'FINISHED'}, reports
    counts = [p for p in progress if isinstance(p, int)]
    assert counts == sorted(counts) and counts[-1] > 0, progress
    assert os.path.isfile(os.path.join(OUT, "modal", "comparison.json"))


if __name__ == "__main__":
    import traceback
    rank1_lattice.register()
    for name in ARGS[2:]:
        try:
            globals()["check_" + name]()
        except Exception:                    # report it and go on with the other checks
            print("FAIL", name, traceback.format_exc(), flush=True)
        else:
            print("PASS", name, flush=True)
    rank1_lattice.unregister()
