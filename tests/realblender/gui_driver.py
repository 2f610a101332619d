"""Drive the live Blender UI under Xvfb with timers and real key events.

    DISPLAY=:N blender --python gui_driver.py -- OUT_DIR CHECKERBOARD.blend IMAGE

Started by test_gui.py in a Blender whose user folders hold the installed
extension.  A persistent bpy.app.timers callback steps through scenarios
(generators that yield seconds to wait, or until(predicate)), so modal
operators run for real in the window manager's loop; Esc is a real X key
press (xdotool).  Each behaviour prints `RANK1 PASS name` or
`RANK1 FAIL name: why`; screenshots go to OUT_DIR/*.png; then Blender quits.
"""
import glob
import importlib
import os
import subprocess
import sys
import tempfile
import time
import traceback

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from screenshot import screenshot  # noqa: E402

OUT, SCENE, IMAGE = sys.argv[sys.argv.index("--") + 1:][:3]
ADDON = "bl_ext.user_default.rank1_lattice"
worker = importlib.import_module(ADDON + ".blender.modal_worker")
LONG_SEARCH = dict(search_kind='LATTICE', method='exhaustive', n=10 ** 9)     # about a minute


def result(name, ok, detail=""):
    print(f"RANK1 {'PASS' if ok else 'FAIL'} {name}" + (f": {detail}" if detail else ""), flush=True)


def shot(name):
    try:
        screenshot(os.path.join(OUT, name + ".png"))
    except Exception as error:         # a missing screenshot is reported, not fatal
        result(f"screenshot_{name}", False, repr(error))


class until:
    def __init__(self, predicate, timeout):
        self.predicate, self.deadline = predicate, time.monotonic() + timeout


def window():
    return bpy.context.window_manager.windows[0]


def area(kind):
    areas = [a for a in window().screen.areas if a.type == kind]
    return max(areas, key=lambda a: a.width * a.height) if areas else None


def override(kind):
    target = area(kind)
    region = next(r for r in target.regions if r.type == 'WINDOW')
    return bpy.context.temp_override(window=window(), area=target, region=region)


def main_x_window():
    """The X window id of Blender's main window (not a Render or Preferences window)."""
    ids = subprocess.run(["xdotool", "search", "--onlyvisible", "--name", "Blender"],
                         capture_output=True, text=True).stdout.split()
    names = {i: subprocess.run(["xdotool", "getwindowname", i], capture_output=True, text=True).stdout for i in ids}
    main = [i for i in ids if "Render" not in names[i] and "Preferences" not in names[i]]
    return main[0] if main else None


def press(key):
    """A real key press into the main window (focused: without a window manager, a
    closed window can leave the focus nowhere), the pointer over its largest area."""
    target = max(window().screen.areas, key=lambda a: a.width * a.height)
    x, y = target.x + target.width // 2, window().height - (target.y + target.height // 2)
    focus = ["windowfocus", "--sync", main_x_window()] if main_x_window() else []
    subprocess.run(["xdotool", *focus, "mousemove", str(x), str(y), "key", key], check=True)


def job(idname):
    """The running job of operator `idname` ("rank1.search"); also found under the
    instance's spelling of the id ("RANK1_OT_search"), so the driver sees a job
    even where the add-on keys it that way."""
    module, name = idname.split(".")
    return worker.running(idname) or worker.running(f"{module.upper()}_OT_{name}")


def text_width(text):
    """The width in pixels of `text` in the UI's widget font at this UI scale (what a button draws)."""
    import blf
    preferences = bpy.context.preferences
    points = getattr(preferences.ui_styles[0].widget, "points", 11)
    blf.size(0, points * preferences.system.ui_scale)
    return blf.dimensions(0, text)[0]


def scale():
    return bpy.context.preferences.system.ui_scale


def fits(name, text, room):
    """PASS when `text` is narrower than `room` pixels (so Blender draws it whole, not "mea…")."""
    width = text_width(text)
    result(name, width <= room, f"{text!r}: {width:.0f} px in {room:.0f} px")


def progress_fits(prefix, idname, region):
    """The progress bar's text fits in the panel of `region` (less margins and the Esc key) and
    in the status bar's row (less "Cancel" and its key)."""
    text = worker.progress_text(job(idname))
    fits(f"{prefix}_progress_text_fits_its_panel", text, region.width - 60 * scale())
    fits(f"{prefix}_progress_text_fits_the_status_bar", text, (worker.STATUS_BAR_UNITS * 20 - 90) * scale())


def region_of(kind, region_type):
    return next(r for r in area(kind).regions if r.type == region_type)


def set_props(group, **values):
    for key, value in values.items():
        setattr(group, key, value)


def cancel_with_escape(idname, name, cancel_within=30.0):
    """Press Esc while `idname` runs; PASS when its job ends within `cancel_within` seconds.
    Not a speed limit (a 5 s one failed at 5.3 s on a loaded machine): a job that never
    hears the Esc runs on, and the callers check that nothing was finished (the last
    result kept, no summary written).  The detail gives the seconds it took."""
    if job(idname) is None:
        result(name, False, f"{idname} was not running when Esc was to be pressed")
        return
    press("Escape")
    start = time.monotonic()
    yield until(lambda: job(idname) is None, cancel_within)
    elapsed = time.monotonic() - start
    left = job(idname)             # still running: did the Esc arrive ("Cancelling"), and where was the focus?
    focus = subprocess.run(["xdotool", "getwindowfocus", "getwindowname"], capture_output=True, text=True).stdout
    detail = (f"; still listed, its text {left.text!r}, its worker {'alive' if left.thread.is_alive() else 'ended'}, "
              f"X focus on {focus.strip()!r}") if left else ""
    result(name, elapsed <= cancel_within, f"ended {elapsed:.1f} s after Esc{detail}")


# ----------------------------------------------------------------- scenarios
def software_opengl():
    import gpu
    renderer = gpu.platform.renderer_get()
    result("opengl_is_mesa_llvmpipe", "llvmpipe" in renderer.lower(), f"{renderer}, {gpu.platform.version_get()}")
    yield 0


def settings_without_keyframes():
    scene = bpy.context.scene
    animatable = [f"{group}.{prop.identifier}" for group in ("rank1", "rank1_texture", "rank1_checkerboard")
                  for prop in getattr(scene, group).bl_rna.properties
                  if prop.identifier != "rna_type" and prop.is_animatable]
    result("settings_show_no_keyframe_dots", not animatable, ", ".join(animatable))
    yield 0


def show_rank1_tab(kind):
    """Open the sidebar of the largest `kind` area on its Rank-1 tab; yields while it draws."""
    view = area(kind)
    view.spaces.active.show_region_ui = True
    yield 0.5
    sidebar = next(r for r in view.regions if r.type == 'UI')
    try:
        sidebar.active_panel_category = "Rank-1"
    except (AttributeError, TypeError):                   # read-only in 4.3: click its tab, the 4th
        x = sidebar.x + sidebar.width - 10                # (Item or Image, Tool, View, Rank-1; factory UI scale)
        y = window().height - (sidebar.y + sidebar.height) + 167
        subprocess.run(["xdotool", "mousemove", str(x), str(y), "click", "1"], check=True)
        yield 0.5


def search():
    yield from show_rank1_tab('VIEW_3D')
    sidebar = next(r for r in area('VIEW_3D').regions if r.type == 'UI')
    settings = bpy.context.scene.rank1
    set_props(settings, search_kind='LATTICE', method='exact', n=56)
    with override('VIEW_3D'):
        bpy.ops.rank1.search('INVOKE_DEFAULT')
    yield until(lambda: job("rank1.search") is None, 30)
    result("search_modal_finishes", settings.result_g == "7, 4", f"g = {settings.result_g}")

    set_props(settings, **LONG_SEARCH)
    with override('VIEW_3D'):
        started = bpy.ops.rank1.search('INVOKE_DEFAULT')
    result("search_runs_modal", started == {'RUNNING_MODAL'}, str(started))
    yield until(lambda: job("rank1.search") is not None and job("rank1.search").fraction > 0, 20)
    running = job("rank1.search")
    first = running.fraction if running else 0.0
    yield 1.5
    running = job("rank1.search")
    later = running.fraction if running else 0.0
    result("search_progress_moves", 0 < first < later < 1, f"{first:.3f} -> {later:.3f}")
    yield until(lambda: job("rank1.search") is None or "left" in worker.progress_text(job("rank1.search")), 15)
    text = worker.progress_text(job("rank1.search")) if job("rank1.search") else "ended"
    result("search_progress_says_the_time_left", "left" in text, text)
    if job("rank1.search"):
        progress_fits("search", "rank1.search", sidebar)
    # The sidebar draws its bar from the job it finds under the operator's id.
    shown = worker.running("rank1.search") is not None
    result("search_progress_bar_in_the_sidebar", shown,
           "" if shown else "modal_worker.running('rank1.search') finds no job: the panel shows the button, no bar")
    result("search_button_greyed_while_running", not bpy.ops.rank1.search.poll())
    shot("search_running")
    yield from cancel_with_escape("rank1.search", "search_escape_cancels")
    result("search_cancel_keeps_last_result", settings.result_g == "7, 4", f"g = {settings.result_g}")
    result("search_button_live_after_cancel", bpy.ops.rank1.search.poll())


def disabled_reasons():
    """A greyed-out Scatter button's tooltip says why ("Disabled: ..."): Blender takes it from
    the poll message, which a call from Python raises too."""
    view_layer = bpy.context.view_layer
    kept = view_layer.objects.active
    camera = next((o for o in bpy.data.objects if o.type == 'CAMERA'), None)
    for name, active, expect in (("no_active_object", None, "no active object"),
                                 ("camera_active", camera, "not a mesh")):
        view_layer.objects.active = active
        with override('VIEW_3D'):
            try:
                bpy.ops.rank1.scatter('INVOKE_DEFAULT')
                message = "ran"
            except RuntimeError as error:
                message = str(error)
        result(f"scatter_disabled_reason_{name}", expect in message, message.strip())
    view_layer.objects.active = kept
    yield 0


def node_points_redo_header():
    """The redo panel's header shows the operator's name whole (it was "Rank-1 Lattice Points (No")."""
    with override('VIEW_3D'):
        bpy.ops.rank1.add_lattice_points('INVOKE_DEFAULT', True, n=64, g=(1, 19))
    yield 1.0
    hud = next((r for r in area('VIEW_3D').regions if r.type == 'HUD'), None)
    label = bpy.types.RANK1_OT_add_lattice_points.bl_label
    if hud is None or hud.width <= 1:
        result("node_points_redo_header_fits", False, f"no redo panel ({hud.width if hud else None})")
    else:
        fits("node_points_redo_header_fits", label, hud.width - 40 * scale())
    shot("node_points_redo")
    with override('VIEW_3D'):
        bpy.ops.ed.undo()
    yield 0.5


def point_set_and_redo():
    settings = bpy.context.scene.rank1
    set_props(settings, search_kind='LATTICE', method='exact', n=4096)
    bpy.ops.rank1.search()
    lattice_g = tuple(int(v) for v in settings.result_g.split(","))
    objects = len(bpy.data.objects)
    with override('VIEW_3D'):
        # undo=True: called as from the UI, so it is the last operator and can be redone.
        bpy.ops.rank1.add_point_set('INVOKE_DEFAULT', True)
    yield 0.5
    mesh = bpy.context.active_object.data if bpy.context.active_object else None
    result("point_set_added", len(bpy.data.objects) == objects + 1 and mesh is not None and len(mesh.vertices) == 4096,
           f"{len(bpy.data.objects) - objects} objects, {len(mesh.vertices) if mesh else 0} points")
    last = bpy.context.window_manager.operators[-1]
    result("point_set_is_the_last_operator", last.bl_idname == "RANK1_OT_add_point_set", last.bl_idname)
    # What the Adjust Last Operation panel does: change a property, then undo and redo
    # (undo=True, as the panel calls it: the repeated operator pushes its undo step).
    last.properties.kind = 'SEQUENCE'
    with override('VIEW_3D'):
        bpy.ops.ed.undo_redo('EXEC_DEFAULT', True)
    yield 0.5
    redone = bpy.context.window_manager.operators[-1].properties
    g = tuple(redone.g)
    result("point_set_redo_replaces_the_object", len(bpy.data.objects) == objects + 1,
           f"{len(bpy.data.objects) - objects} objects after redo")
    result("point_set_redo_sequence_does_not_keep_the_lattice_generator", g != lattice_g,
           f"sequence g = {g}, lattice g = {lattice_g}")
    mesh = bpy.context.active_object.data
    result("point_set_redo_makes_the_sequence", len(mesh.vertices) == redone.count,
           f"{len(mesh.vertices)} points, count {redone.count}")
    shot("point_set_redo")


def _source_state(name):
    """What the scatter must leave alone: the source's mesh, modifiers and transform (its
    stored location, rotation and scale: matrix_world is recomputed after an undo only when
    the depsgraph next runs)."""
    obj = bpy.data.objects.get(name)
    if obj is None:
        return None
    mesh = obj.data
    return (len(mesh.vertices), len(mesh.polygons), round(sum(v.co.x + 2 * v.co.y + 3 * v.co.z for v in mesh.vertices), 9),
            len(obj.modifiers), tuple(round(x, 9) for v in (obj.location, obj.rotation_euler, obj.scale) for x in v))


def _scatter_points(name):
    obj = bpy.data.objects.get(name)
    return len(obj.data.attributes["index"].data) if obj is not None and "index" in obj.data.attributes else None


def scatter_and_redo():
    """Rank-1 Scatter's undo and redo panel work like Add > Mesh > Rank-1 Point Set's."""
    with override('VIEW_3D'):
        bpy.ops.mesh.primitive_uv_sphere_add('EXEC_DEFAULT', True, location=(0, 0, 3))
    yield 0.5
    source = bpy.context.active_object.name                     # by name: undo replaces the ID pointers
    before_state, before = _source_state(source), sorted(o.name for o in bpy.data.objects)
    with override('VIEW_3D'):
        bpy.ops.rank1.scatter('INVOKE_DEFAULT', True, count=2000)       # undo=True: as from the menu
    yield 0.5
    made = bpy.context.active_object
    name = made.name if made is not None else ""
    added = sorted(set(o.name for o in bpy.data.objects) - set(before))
    first = _scatter_points(name)
    result("scatter_added_one_object", added == [name] and first is not None and 0 < first <= 2000,
           f"added {added}, {first} points")
    last = bpy.context.window_manager.operators[-1]
    result("scatter_is_the_last_operator", last.bl_idname == "RANK1_OT_scatter", last.bl_idname)
    # The Adjust Last Operation panel: change a property, then undo and redo.  undo=True as
    # the panel does: with False the repeated operator pushes no undo step, and Ctrl-Z then
    # goes back one step too far.
    last.properties.placement, last.properties.count = 'AREA', 1500
    with override('VIEW_3D'):
        bpy.ops.ed.undo_redo('EXEC_DEFAULT', True)
    yield 0.5
    redone = sorted(set(o.name for o in bpy.data.objects) - set(before))
    points = _scatter_points(redone[0]) if len(redone) == 1 else None
    recorded = bpy.data.objects[redone[0]].get("rank1_scatter") if len(redone) == 1 else None
    result("scatter_redo_replaces_the_object", len(redone) == 1, f"new objects after redo: {redone}")
    result("scatter_redo_changes_the_result", points == 1500 and points != first,
           f"{first} UV points -> {points} area points after redo ({recorded})")
    result("scatter_redo_leaves_the_source_untouched", _source_state(source) == before_state,
           f"{before_state} -> {_source_state(source)}")
    shot("scatter_redo")
    press("ctrl+z")                                            # a real Ctrl-Z in the 3D view
    yield 1.0
    now = sorted(o.name for o in bpy.data.objects)
    state = _source_state(source)
    result("scatter_ctrl_z_restores", now == before and state == before_state,
           f"objects {now} (before the scatter {before}), source {state} (before {before_state})")
    press("ctrl+shift+z")
    yield 1.0
    again = sorted(set(o.name for o in bpy.data.objects) - set(before))
    result("scatter_ctrl_shift_z_brings_back_the_redone_result",
           len(again) == 1 and _scatter_points(again[0]) == 1500, f"new objects {again}")
    press("ctrl+z")
    yield 1.0


def scatter_even_in_background():
    """From the menu the even Area spread runs in a worker thread: a progress bar, the
    button greyed, Esc cancels and adds nothing; a finished run adds one object, one undo step."""
    with override('VIEW_3D'):
        bpy.ops.mesh.primitive_uv_sphere_add('EXEC_DEFAULT', True, location=(0, 0, -3))
    yield 0.5
    before = sorted(o.name for o in bpy.data.objects)
    spreading = lambda: job("rank1.scatter") is None or job("rank1.scatter").text == "Spreading"
    with override('VIEW_3D'):
        started = bpy.ops.rank1.scatter('INVOKE_DEFAULT', True, placement='AREA', spread='EVEN', count=200000)
    result("scatter_even_runs_modal", started == {'RUNNING_MODAL'}, str(started))
    # past the pool's placement (disks.STAGE_ENDS), so most of the spread is still ahead for Esc
    yield until(lambda: spreading() and (job("rank1.scatter") is None or job("rank1.scatter").fraction > 0.05), 60)
    running = job("rank1.scatter")
    first = running.fraction if running else 0.0
    yield until(lambda: job("rank1.scatter") is None or job("rank1.scatter").fraction > first, 30)
    running = job("rank1.scatter")
    later = running.fraction if running else 0.0
    result("scatter_even_progress_moves", 0 < first < later < 1, f"{first:.3f} -> {later:.3f}")
    if running:
        progress_fits("scatter", "rank1.scatter", region_of('VIEW_3D', 'UI'))
        with override('VIEW_3D'):
            greyed = not bpy.ops.rank1.scatter.poll()
        result("scatter_button_greyed_while_running", greyed)
        shot("scatter_even_running")
    yield from cancel_with_escape("rank1.scatter", "scatter_escape_cancels")
    added = sorted(set(o.name for o in bpy.data.objects) - set(before))
    result("scatter_cancel_adds_nothing", not added, f"added {added}")

    with override('VIEW_3D'):
        started = bpy.ops.rank1.scatter('INVOKE_DEFAULT', True, placement='AREA', spread='EVEN', count=20000)
    yield until(lambda: job("rank1.scatter") is None, 120)
    yield 0.5
    added = sorted(set(o.name for o in bpy.data.objects) - set(before))
    points = _scatter_points(added[0]) if len(added) == 1 else None
    result("scatter_even_in_background_adds_the_points", started == {'RUNNING_MODAL'} and points == 20000,
           f"{started}: added {added}, {points} points")
    press("ctrl+z")
    yield 1.0
    now = sorted(o.name for o in bpy.data.objects)
    result("scatter_even_ctrl_z_restores", now == before, f"objects {now} (before {before})")


def bake():
    window().workspace = bpy.data.workspaces["UV Editing"]
    yield 1.0
    editor = area('IMAGE_EDITOR')
    yield from show_rank1_tab('IMAGE_EDITOR')             # where the Lattice Texture panel is
    source = bpy.data.images.load(IMAGE, check_existing=True)
    editor.spaces.active.image = source
    settings = bpy.context.scene.rank1_texture
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(OUT, "bake_scene.blend"))     # so paths can be //
    out = os.path.join(OUT, "bake.exr")
    # The Image field empty: the bake reads the image open in this editor.
    set_props(settings, source='IMAGE', image=None, n=4096, mode='fit', out=out, overwrite=True,
              make_material=True)
    with override('IMAGE_EDITOR'):
        started = bpy.ops.rank1.bake_lattice_texture('INVOKE_DEFAULT')
    result("bake_runs_modal", started == {'RUNNING_MODAL'}, str(started))
    result("bake_reads_the_image_open_in_its_editor", started == {'RUNNING_MODAL'}, str(started))
    yield until(lambda: job("rank1.bake_lattice_texture") is None or job("rank1.bake_lattice_texture").fraction > 0.05, 60)
    if job("rank1.bake_lattice_texture"):
        progress_fits("bake", "rank1.bake_lattice_texture", region_of('IMAGE_EDITOR', 'UI'))
        shot("bake_running")
    yield until(lambda: job("rank1.bake_lattice_texture") is None, 180)
    yield 0.5
    shown = area('IMAGE_EDITOR').spaces.active.image
    result("bake_result_shown_in_image_editor", shown is not None and shown != source,
           f"the editor shows {shown.name if shown else None}")
    again = settings.image if settings.image is not None else shown
    result("bake_again_bakes_the_source_not_the_result", again == source,
           f"the next bake would read {again.name if again else None}")
    shot("bake_result")

    # Again with Overwrite: the same datablocks, no "… .001", each file a // path.
    def made():
        return {kind: sorted(b.name for b in getattr(bpy.data, kind)) for kind in ("images", "materials")}
    first = made()
    settings.mode = 'tensor'                  # quicker; the same files, so the same datablocks
    with override('IMAGE_EDITOR'):
        again = bpy.ops.rank1.bake_lattice_texture('EXEC_DEFAULT')
    second = made()
    result("rebake_adds_no_datablocks", again == {'FINISHED'} and first == second, f"{first} -> {second}")
    paths = {os.path.basename(i.filepath): i.filepath for i in bpy.data.images if i.filepath and "bake" in i.filepath}
    result("rebake_images_have_relative_paths", len(paths) >= 1 and all(p.startswith("//") for p in paths.values()),
           str(paths))

    # The UI's errors name UI fields, never command-line flags.
    settings.overwrite = False
    try:
        with override('IMAGE_EDITOR'):
            bpy.ops.rank1.bake_lattice_texture('EXEC_DEFAULT')
        message = ""
    except RuntimeError as error:
        message = str(error)
    result("bake_exists_error_names_the_ui_field", "exists" in message and "--overwrite" not in message, message.strip())
    window().workspace = bpy.data.workspaces["Layout"]
    yield 0.5


def comparison_settings(out, spp, reference, cycles, resolution):
    scene = bpy.context.scene
    scene.render.resolution_x, scene.render.resolution_y = resolution
    scene.render.resolution_percentage = 100
    set_props(scene.rank1_checkerboard, comparison_samples=spp, reference_samples=reference, use_cycles=cycles,
              output=os.path.join(OUT, out), overwrite=True)


def run_comparison():
    with override('PROPERTIES'):
        return bpy.ops.rank1.checkerboard_comparison('INVOKE_DEFAULT')


def phase(text):
    running = job("rank1.checkerboard_comparison")
    return running is not None and text in running.text


def checkerboard():
    # The startup scene has no checker plane: the error is one short line.
    try:
        with override('VIEW_3D'):
            bpy.ops.rank1.checkerboard_comparison('EXEC_DEFAULT')
        message = ""
    except RuntimeError as error:
        message = str(error).strip()
    result("no_checker_plane_error_is_short", "no checker plane" in message, message)
    if message:
        fits("no_checker_plane_error_fits_the_window", message, window().width - 200)
    bpy.ops.wm.open_mainfile(filepath=SCENE)
    yield 2.0
    properties = area('PROPERTIES')
    properties.spaces.active.context = 'RENDER'
    bpy.context.scene.render.engine = "RANK1_CHECKERBOARD"   # its Render Properties hold the comparison panel
    comparison_settings("exists", "4", 64, False, (32, 16))
    folder = bpy.context.scene.rank1_checkerboard.output
    os.makedirs(folder, exist_ok=True)
    open(os.path.join(folder, "comparison.json"), "w").close()
    temporary = set(glob.glob(os.path.join(tempfile.gettempdir(), "rank1-checkerboard-*")))
    bpy.context.scene.rank1_checkerboard.overwrite = False
    try:
        with override('PROPERTIES'):
            bpy.ops.rank1.checkerboard_comparison('EXEC_DEFAULT')
        message = ""
    except RuntimeError as error:
        message = str(error)
    result("comparison_exists_error_names_the_ui_field", "exists" in message and "--overwrite" not in message,
           message.strip())
    left = set(glob.glob(os.path.join(tempfile.gettempdir(), "rank1-checkerboard-*"))) - temporary
    result("comparison_refused_before_saving_a_temporary_blend", not left, ", ".join(sorted(left)))

    # Cancelled in each phase: a reference nobody has cached, then samplers, then Cycles.
    for name, settings, wait_for in (
            ("reference", ("cancel_reference", "4", 65537, True, (256, 128)), "Reference"),
            ("samplers", ("cancel_samplers", "4,16,64,256", 256, True, (512, 256)), "Samplers"),
            ("cycles", ("cancel_cycles", "4,16,64,256", 256, True, (256, 128)), "Cycles")):
        comparison_settings(*settings)
        started = run_comparison()
        if started != {'RUNNING_MODAL'}:
            result(f"comparison_escape_in_{name}", False, f"did not start: {started}")
            continue
        yield until(lambda: phase(wait_for) or job("rank1.checkerboard_comparison") is None, 300)
        if not phase(wait_for):
            result(f"comparison_escape_in_{name}", False, f"never reached the {wait_for} phase")
            continue
        if name == "samplers":
            progress_fits("comparison_samplers", "rank1.checkerboard_comparison", region_of('PROPERTIES', 'WINDOW'))
        if name == "reference":
            yield 1.0
            first = getattr(job("rank1.checkerboard_comparison"), "fraction", 0.0)
            yield 2.0
            later = getattr(job("rank1.checkerboard_comparison"), "fraction", 0.0)
            result("comparison_progress_moves_while_the_reference_renders", 0 < first < later,
                   f"{first:.4f} -> {later:.4f}")
            running = job("rank1.checkerboard_comparison")
            result("comparison_progress_text", running is not None and running.text.startswith("Reference"),
                   running.text if running else "ended")
            shown = worker.running("rank1.checkerboard_comparison") is not None
            result("comparison_progress_bar_in_its_panel", shown,
                   "" if shown else "modal_worker.running('rank1.checkerboard_comparison') finds no job")
            shot("comparison_reference")
        yield from cancel_with_escape("rank1.checkerboard_comparison", f"comparison_escape_in_{name}")
        written = os.path.exists(os.path.join(OUT, settings[0], "comparison.json"))
        result(f"comparison_cancelled_in_{name}_writes_no_summary", not written)

    comparison_settings("full", "4,16", 256, True, (64, 32))
    images_before = set(bpy.data.images)
    run_comparison()
    yield until(lambda: job("rank1.checkerboard_comparison") is None, 300)
    yield 0.3
    result("comparison_button_live_after_run", bpy.ops.rank1.checkerboard_comparison.poll())
    new = [image for image in bpy.data.images if image not in images_before and image.filepath]
    result("comparison_pictures_loaded_with_users", len(new) >= 3 and all(i.users > 0 for i in new),
           ", ".join(f"{i.name} ({i.users})" for i in new))
    editors = [a for w in bpy.context.window_manager.windows for a in w.screen.areas if a.type == 'IMAGE_EDITOR']
    shown = [a.spaces.active.image for a in editors if a.spaces.active.image in new]
    result("comparison_sheet_opens_in_an_image_editor", bool(shown), f"{len(editors)} image editors")
    yield 0.5
    for editor in [a for a in editors if a.spaces.active.image in new][:1]:
        space, region = editor.spaces.active, next(r for r in editor.regions if r.type == 'WINDOW')
        width, height = space.image.size
        shown_w, shown_h = width * space.zoom[0], height * space.zoom[1]
        result("comparison_sheet_opens_fitted", shown_w <= region.width + 1 and shown_h <= region.height + 1,
               f"{width}x{height} at zoom {space.zoom[0]:.3f}: {shown_w:.0f}x{shown_h:.0f} in {region.width}x{region.height}")
    plot = next((i for i in new if "error_vs_spp" in i.filepath), None)
    result("comparison_plot_has_text", plot is not None and _has_text(plot), plot.filepath if plot else "no plot")
    yield 1.0
    shot("comparison_done")
    for extra in bpy.context.window_manager.windows[1:]:      # the render view: Esc must reach the main window
        with bpy.context.temp_override(window=extra):
            bpy.ops.wm.window_close()
    yield 0.5


def _has_text(image):
    """Dark pixels in the title band of a white plot (its text)."""
    import numpy as np
    pixels = np.empty(image.size[0] * image.size[1] * image.channels, np.float32)
    image.pixels.foreach_get(pixels)
    rows = pixels.reshape(image.size[1], image.size[0], image.channels)[::-1]      # row 0 on top
    return int((rows[:40, :, :3].mean(axis=-1) < 0.5).sum()) > 30


def save_and_reopen_mid_run():
    settings = bpy.context.scene.rank1
    set_props(settings, **LONG_SEARCH)
    with override('VIEW_3D'):
        bpy.ops.rank1.search('INVOKE_DEFAULT')
    yield until(lambda: job("rank1.search") is not None, 10)
    path = os.path.join(OUT, "saved_mid_run.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path, copy=True)
    yield from cancel_with_escape("rank1.search", "search_escape_cancels_again")
    bpy.ops.wm.open_mainfile(filepath=path)
    yield 1.0
    scene = bpy.context.scene
    result("reopened_file_shows_the_search_button", job("rank1.search") is None and bpy.ops.rank1.search.poll())
    stored = [f"{group}.{key}" for group in ("rank1", "rank1_texture", "rank1_checkerboard")
              for key in ("searching", "running", "progress", "status")
              if key in getattr(scene, group).bl_rna.properties]
    result("run_state_is_not_scene_data", not stored, ", ".join(stored))
    shot("reopened_mid_run")

    # Opening a file while a search runs stops it (the console is checked for tracebacks).
    set_props(bpy.context.scene.rank1, **LONG_SEARCH)
    with override('VIEW_3D'):
        bpy.ops.rank1.search('INVOKE_DEFAULT')
    yield until(lambda: job("rank1.search") is not None, 10)
    bpy.ops.wm.open_mainfile(filepath=path)
    start = time.monotonic()
    yield until(lambda: job("rank1.search") is None, 30)
    result("opening_a_file_stops_the_running_search", job("rank1.search") is None,
           f"{time.monotonic() - start:.1f} s after the file was opened")
    yield 2.0


SCENARIOS = [software_opengl, settings_without_keyframes, search, disabled_reasons, node_points_redo_header,
             point_set_and_redo, scatter_and_redo, scatter_even_in_background, bake, checkerboard, save_and_reopen_mid_run]
if os.environ.get("RANK1_GUI_ONLY"):          # while debugging one scenario
    SCENARIOS = [f for f in SCENARIOS if f.__name__ in os.environ["RANK1_GUI_ONLY"].split(",")]


# ----------------------------------------------------------------- the timer
class Driver:
    def __init__(self):
        self.scenarios = list(SCENARIOS)
        self.current = None
        self.waiting = None

    def tick(self):
        try:
            return self._tick()
        except Exception:
            traceback.print_exc()
            return None

    def _tick(self):
        if self.waiting is not None:
            if not self.waiting.predicate() and time.monotonic() < self.waiting.deadline:
                return 0.1
            self.waiting = None
        while True:
            if self.current is None:
                if not self.scenarios:
                    print("RANK1 DONE", flush=True)
                    bpy.ops.wm.quit_blender()
                    return None
                function = self.scenarios.pop(0)
                self.name, self.current = function.__name__, function()
            try:
                step = next(self.current)
            except StopIteration:
                self.current = None
                continue
            except Exception as error:
                traceback.print_exc(file=sys.stdout)
                result(f"{self.name}_ran_to_the_end", False, f"{type(error).__name__}: {error}")
                self.current = None
                continue
            if isinstance(step, until):
                self.waiting = step
                return 0.1
            return max(float(step), 0.01)


os.makedirs(OUT, exist_ok=True)
driver = Driver()
bpy.app.timers.register(driver.tick, first_interval=3.0, persistent=True)
