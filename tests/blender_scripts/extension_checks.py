"""Every operator of the add-on, then a check that nothing is left behind.

Run in a fresh Python with bpy (the tests start it as a subprocess):
  python extension_checks.py --source      register from the source tree
  python extension_checks.py --zip FILE    install FILE into the user
                                           extension repository (the caller
                                           points BLENDER_USER_RESOURCES at
                                           a temporary folder), enable it,
                                           and disable and remove it at the end
Prints "CHECKED <name>" per check and "ALL CHECKS PASSED" at the end; any
failed check raises (non-zero exit status).  Expected values are recomputed
here by brute force from the definitions, or taken from the paper.
"""
import argparse
import contextlib
import importlib
import importlib.machinery
import io
import json
import math
import os
import sys
import time
import types

import bpy
import numpy as np

MODULE_NAMES = ("properties", "preferences", "search_ops", "pointset_ops", "panels", "menus",
                "cli_command", "texture_ops", "checkerboard_engine", "checkerboard_ops")


def checked(name):
    print(f"CHECKED {name}", flush=True)


# ------------------------------------------------------------ brute force
def lambda1_sq(n, g, aspect=(1, 1)):
    """λ1² of Z·g + n·Z² by scanning every lattice vector with |p|, |q| <= n."""
    x, y = aspect
    best = min(x, y) ** 2 * n * n            # (n, 0) and (0, n) are always in the lattice
    for i in range(n):
        p, q = (i * g[0]) % n, (i * g[1]) % n
        for a in (-n, 0):
            for b in (-n, 0):
                if (p + a, q + b) != (0, 0):
                    best = min(best, x * x * (p + a) ** 2 + y * y * (q + b) ** 2)
    return best


def mmd_lambda1_sq(n, generators, aspect=(1, 1)):
    return max(lambda1_sq(n, g, aspect) for g in generators if math.gcd(math.gcd(*g), n) == 1)


def expect_error(operator, fragment, **props):
    """The operator reports an ERROR naming `fragment` (bpy raises it as RuntimeError)."""
    try:
        operator(**props)
    except RuntimeError as error:
        assert fragment in str(error), f"error {error!s} does not name {fragment!r}"
        return str(error)
    raise AssertionError(f"{operator} with {props} did not report an error")


def scene_state():
    """What an operator must leave unchanged when it fails."""
    settings = bpy.context.scene.rank1
    return (len(bpy.data.objects), len(bpy.data.meshes), settings.result_kind, settings.result_g,
            settings.result_n, settings.result_min_dist_sq)


# ------------------------------------------------------------ the checks
def check_registered(pkg, modules):
    assert hasattr(bpy.types.Scene, "rank1")
    for name in ("RANK1_OT_search", "RANK1_OT_add_point_set", "VIEW3D_PT_rank1", "VIEW3D_PT_rank1_result"):
        assert hasattr(bpy.types, name), name
    for module in modules.values():
        for cls in module.classes:
            assert cls.is_registered, cls
    assert modules["menus"].draw_add_mesh in bpy.types.VIEW3D_MT_mesh_add._dyn_ui_initialize()
    assert modules["cli_command"]._handle is not None
    # F3 search finds operators by their label and description.
    for op in (bpy.ops.rank1.search, bpy.ops.rank1.add_point_set):
        rna = op.get_rna_type()
        assert rna.name and rna.description, op
    checked("registered: Scene.rank1, operators, panels, Add > Mesh entry, CLI command, other modules' classes")


def check_searches(pkg):
    settings = bpy.context.scene.rank1
    search = bpy.ops.rank1.search
    n = 56
    everything = [(a, b) for a in range(n) for b in range(n)]
    optimum = mmd_lambda1_sq(n, everything)
    assert optimum == 64     # the paper: the MMD lattice for n = 56 is g = (4, 7), |(8, 0)|² = 64
    settings.search_kind, settings.n, settings.aspect_source = 'LATTICE', n, 'SQUARE'
    for method in ("exact", "exhaustive", "PREFERENCES"):
        settings.method = method
        assert search() == {'FINISHED'}
        g = tuple(int(v) for v in settings.result_g.split(","))
        assert int(settings.result_min_dist_sq) == lambda1_sq(n, g) == optimum, (method, g)
        assert settings.result_n == str(n) and settings.result_kind == 'LATTICE'
        assert math.isclose(settings.result_min_dist, math.sqrt(optimum) / n, rel_tol=1e-6)   # float32 property
        assert math.isclose(settings.result_bound_ratio, math.sqrt(optimum * math.sqrt(3) / (2 * n)), rel_tol=1e-6)
    settings.method, settings.k = 'ring', 2
    assert search() == {'FINISHED'}
    g = tuple(int(v) for v in settings.result_g.split(","))
    assert int(settings.result_min_dist_sq) == lambda1_sq(n, g) <= optimum
    assert settings.result_method == "ring, k = 2"
    settings.method = 'korobov'
    assert search() == {'FINISHED'}
    g = tuple(int(v) for v in settings.result_g.split(","))
    assert g[0] == 1 and int(settings.result_min_dist_sq) == mmd_lambda1_sq(n, [(1, a) for a in range(n)])
    checked("rank1.search: exact, exhaustive, default, ring, korobov against brute force")

    # Aspect from the render resolution, from the active object, typed.
    settings.method, settings.n = 'exact', 40
    scene = bpy.context.scene
    scene.render.resolution_x, scene.render.resolution_y = 1920, 1080
    settings.aspect_source = 'RENDER'
    assert search() == {'FINISHED'} and tuple(settings.result_aspect) == (16, 9)
    g = tuple(int(v) for v in settings.result_g.split(","))
    assert int(settings.result_min_dist_sq) == mmd_lambda1_sq(40, [(a, b) for a in range(40) for b in range(40)], (16, 9))
    cube = bpy.data.objects.new("AspectProbe", bpy.data.meshes.new("AspectProbe"))
    scene.collection.objects.link(cube)
    cube.data.from_pydata([(0, 0, 0), (3, 0, 0), (3, 2, 0), (0, 2, 0)], [], [(0, 1, 2, 3)])
    bpy.context.view_layer.objects.active = cube
    bpy.context.view_layer.update()
    settings.aspect_source = 'OBJECT'
    assert search() == {'FINISHED'} and tuple(settings.result_aspect) == (3, 2)
    settings.aspect_source, settings.aspect = 'CUSTOM', (4, 6)
    assert search() == {'FINISHED'} and tuple(settings.result_aspect) == (2, 3)
    bpy.context.view_layer.objects.active = None
    settings.aspect_source = 'OBJECT'
    before = scene_state()
    expect_error(search, "aspect")
    assert scene_state() == before
    bpy.data.objects.remove(cube)
    settings.aspect_source = 'SQUARE'
    checked("rank1.search: aspect from render resolution 16:9, object 3:2, custom 4:6 -> 2:3; no active object is an error")

    # Anisotropic.
    settings.search_kind, settings.n, settings.angle, settings.width = 'ANISOTROPIC', 64, math.radians(30), 0.7
    for method in ("fast", "exhaustive"):
        settings.anisotropic_method = method
        assert search() == {'FINISHED'} and settings.result_kind == 'ANISOTROPIC'
        g = tuple(int(v) for v in settings.result_g.split(","))
        assert int(settings.result_min_dist_sq) == lambda1_sq(64, g)
        assert "w_L" in settings.result_detail and "ω" in settings.result_detail
    checked("rank1.search: anisotropic fast and exhaustive")

    # Lattice sequences, Table 1 of the paper (base 3).
    settings.search_kind, settings.base, settings.k = 'SEQUENCE', 3, 6
    settings.sequence_method, settings.initial, settings.m_min, settings.m_max = 'initial', (1, 3), 2, 7
    assert search() == {'FINISHED'} and settings.result_g == "82, 129", settings.result_g
    settings.sequence_method, settings.m_min = 'restricted', 1
    assert search() == {'FINISHED'} and settings.result_g == "47, 19", settings.result_g
    d = [lambda1_sq(3 ** m, (47 % 3 ** m, 19 % 3 ** m)) for m in range(1, 8)]
    assert settings.result_detail.startswith(f"λ1² for m = 1..7: {', '.join(map(str, d))}")
    assert settings.result_n == str(3 ** 7) and settings.result_min_dist_sq == str(d[-1])
    settings.sequence_method, settings.m_min, settings.m_max = 'exhaustive', 1, 3
    assert search() == {'FINISHED'}
    checked("rank1.search: sequences initial (82, 129) and rings (47, 19) as in Table 1, exhaustive")

    before = scene_state()
    settings.base, settings.m_max, settings.m_min = 1000, 62, 1
    expect_error(search, "base**m_max")
    assert scene_state() == before
    settings.search_kind, settings.base, settings.m_max = 'LATTICE', 3, 7
    checked("rank1.search: an out-of-range parameter is reported by name; the result is kept")


def check_modal_search(pkg, search_ops):
    """Drive invoke/modal as the window manager would: progress, then Esc."""
    class Timer:
        pass

    class WindowManager:
        windows = ()

        def event_timer_add(self, step, window=None):
            return timer

        def event_timer_remove(self, handle):
            removed.append(handle)

        def modal_handler_add(self, op):
            pass

    real = search_ops.RANK1_OT_search

    class FakeOperator(search_ops.ModalWorker):
        invoke, execute, _settings = real.invoke, real.execute, real._settings
        on_progress, on_finish = real.on_progress, real.on_finish

        def __init__(self):
            self.reports = []

        def report(self, level, message):
            self.reports.append((set(level), message))

    class Workspace:
        def status_text_set(self, text):
            status_texts.append(text)

    # The stand-ins offer only what the real types offer.
    for cls, real in ((WindowManager, bpy.types.WindowManager), (Workspace, bpy.types.WorkSpace)):
        for name in (n for n in vars(cls) if not n.startswith("_")):
            assert name in real.bl_rna.functions or name in real.bl_rna.properties or hasattr(real, name), name
    timer, removed, status_texts = Timer(), [], []
    context = types.SimpleNamespace(scene=bpy.context.scene, window=object(), window_manager=WindowManager(),
                                    workspace=Workspace(), preferences=bpy.context.preferences,
                                    active_object=None)
    # Only what bpy.types.Event offers: type and value.
    tick = types.SimpleNamespace(type='TIMER', value='NOTHING')
    settings = bpy.context.scene.rank1
    settings.search_kind, settings.method, settings.aspect_source = 'LATTICE', 'exhaustive', 'SQUARE'

    # A long exhaustive search: progress grows, Esc cancels, the last result stays.
    settings.n = 2_000_000_011
    before = scene_state()
    op = FakeOperator()
    assert op.invoke(context, None) == {'RUNNING_MODAL'} and settings.searching
    assert search_ops._active is not None and not bpy.ops.rank1.search.poll()
    progress = []
    for _ in range(50):
        assert op.modal(context, tick) == {'RUNNING_MODAL'}
        progress.append(settings.progress)
        if settings.progress > 0:
            break
        time.sleep(0.02)
    assert progress[-1] > 0, "no progress shown"
    assert op.modal(context, types.SimpleNamespace(type='ESC', value='PRESS')) == {'RUNNING_MODAL'}
    for _ in range(500):
        status = op.modal(context, tick)
        if status != {'RUNNING_MODAL'}:
            break
        time.sleep(0.01)
    assert status == {'CANCELLED'}, status
    assert any("cancelled" in message for _, message in op.reports), op.reports
    assert scene_state() == before and not settings.searching and removed == [timer]
    assert any(text and "Esc: cancel" in text for text in status_texts) and status_texts[-1] is None
    assert search_ops._active is None

    # A short one runs to the end and stores its result.
    settings.n = 89
    op = FakeOperator()
    assert op.invoke(context, None) == {'RUNNING_MODAL'}
    for _ in range(500):
        status = op.modal(context, tick)
        if status != {'RUNNING_MODAL'}:
            break
        time.sleep(0.01)
    assert status == {'FINISHED'} and settings.result_n == "89"
    assert int(settings.result_min_dist_sq) == lambda1_sq(89, tuple(int(v) for v in settings.result_g.split(",")))
    checked("rank1.search modal: progress shown, Esc cancels and keeps the last result, a finished search is stored")


def check_point_sets(pkg):
    add = bpy.ops.rank1.add_point_set
    objects = set(bpy.data.objects)

    def new_object():
        (obj,) = set(bpy.data.objects) - objects
        objects.add(obj)
        return obj

    n = 56
    assert add(kind='LATTICE', generator='MMD', n=n, width=2.0, aspect=(1, 1)) == {'FINISHED'}
    obj = new_object()
    mesh = obj.data
    assert len(mesh.vertices) == n and len(mesh.polygons) == 0
    index = np.empty(n, dtype=np.int32)
    mesh.attributes["index"].data.foreach_get("value", index)
    np.testing.assert_array_equal(index, np.arange(n))
    co = np.empty(3 * n, dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    co = co.reshape(n, 3)
    g = tuple(int(v) for v in obj.name.split("g(")[1].rstrip(")").split(","))
    assert lambda1_sq(n, g) == 64
    i = np.arange(n)
    expected = np.stack([(i * g[0] % n) / n - 0.5, (i * g[1] % n) / n - 0.5], axis=1) * 2.0
    np.testing.assert_allclose(co[:, :2], expected, atol=1e-6)
    checked("rank1.add_point_set: MMD lattice points x_i with attribute index = i")

    assert add(kind='LATTICE', generator='CUSTOM', n=89, g=(1, 55), width=3.0, aspect=(3, 2), cells=True) == {'FINISHED'}
    mesh = new_object().data
    check_cells(mesh, 89, (3.0, 2.0))
    checked("rank1.add_point_set: Voronoi cells, one face per point, centred on it, tiling the 3 x 2 rectangle")

    assert add(kind='SEQUENCE', count=27, base=3, g=(47, 19), width=1.0, cells=True) == {'FINISHED'}
    mesh = new_object().data
    check_cells(mesh, 27, (1.0, 1.0))
    assert add(kind='SEQUENCE', count=10, base=2, g=(1, 3), width=1.0) == {'FINISHED'}
    mesh = new_object().data
    assert len(mesh.vertices) == 10 and len(mesh.polygons) == 0
    checked("rank1.add_point_set: sequence points with and without cells")

    before = scene_state()
    expect_error(add, "count must be a power of base 2", kind='SEQUENCE', count=10, base=2, g=(1, 3), cells=True)
    expect_error(add, "gcd", kind='LATTICE', generator='CUSTOM', n=8, g=(2, 4))
    assert scene_state() == before
    checked("rank1.add_point_set: bad input is reported by name and adds nothing")


def check_defaults_from_scene(pointset_ops):
    """What Add > Mesh > Rank-1 Point Set starts from (its invoke)."""
    settings = bpy.context.scene.rank1
    operator = pointset_ops.RANK1_OT_add_point_set

    def defaults(already_set=()):
        props = types.SimpleNamespace(properties=types.SimpleNamespace(is_property_set=lambda p: p in already_set),
                                      kind='LATTICE', generator='MMD', n=1024, g=(47, 19), count=729, base=3,
                                      aspect=(1, 1))
        operator._defaults_from_scene(props, bpy.context)
        return props

    settings.result_kind, settings.n, settings.aspect_source, settings.aspect = 'NONE', 77, 'CUSTOM', (6, 4)
    props = defaults()
    assert (props.kind, props.n, props.generator, tuple(props.aspect)) == ('LATTICE', 77, 'MMD', (3, 2))
    settings.search_kind, settings.n, settings.method, settings.aspect_source = 'LATTICE', 56, 'ring', 'CUSTOM'
    settings.aspect, settings.k = (2, 1), 3
    assert bpy.ops.rank1.search() == {'FINISHED'}
    props = defaults()
    assert (props.n, props.generator, tuple(props.aspect)) == (56, 'CUSTOM', (2, 1))
    assert props.g == tuple(int(v) for v in settings.result_g.split(","))
    settings.method = 'exact'
    assert bpy.ops.rank1.search() == {'FINISHED'} and defaults().generator == 'MMD'
    settings.search_kind, settings.base, settings.m_min, settings.m_max = 'SEQUENCE', 2, 1, 24
    settings.sequence_method = 'restricted'
    assert bpy.ops.rank1.search() == {'FINISHED'}
    props = defaults()
    # 2^24 points would be slow to add by default: the largest power of 2 up to 2^20.
    assert (props.kind, props.base, props.count) == ('SEQUENCE', 2, 1 << 20)
    assert defaults(already_set=("n",)).kind == 'LATTICE'      # what the caller set wins
    settings.search_kind, settings.aspect_source, settings.aspect = 'LATTICE', 'SQUARE', (1, 1)
    checked("Add > Mesh > Rank-1 Point Set starts from the scene's last result")


def check_cells(mesh, count, size):
    assert not mesh.validate(verbose=True), "invalid mesh"
    k = len(mesh.vertices) // count - 1
    assert k in (4, 6) and len(mesh.polygons) == count
    index = np.empty(len(mesh.vertices), dtype=np.int32)
    mesh.attributes["index"].data.foreach_get("value", index)
    co = np.empty(3 * len(mesh.vertices), dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    area = 0.0
    for face in mesh.polygons:
        corners = list(face.vertices)
        assert len(corners) == k and set(index[corners]) == {face.index}
        assert np.allclose(co[corners].mean(axis=0), co[face.index], atol=1e-5)
        area += face.area
    assert math.isclose(area, size[0] * size[1], rel_tol=1e-5), area


class RecordingLayout:
    """Stands in for UILayout in draw(): every prop and operator must exist,
    and every keyword and icon must be one that UILayout takes."""

    def __init__(self, drawn):
        self.drawn = drawn
        self.use_property_split = self.use_property_decorate = False

    @staticmethod
    def _check(function, kwargs):
        parameters = bpy.types.UILayout.bl_rna.functions[function].parameters
        assert set(kwargs) <= set(parameters.keys()), (function, kwargs)
        if "icon" in kwargs:
            assert kwargs["icon"] in parameters["icon"].enum_items.keys(), kwargs["icon"]

    def prop(self, data, name, **kwargs):
        self._check("prop", kwargs)
        assert name in data.bl_rna.properties, f"{type(data).__name__} has no property {name!r}"
        self.drawn.append(name)

    def operator(self, idname, **kwargs):
        self._check("operator", kwargs)
        module, _, name = idname.partition(".")
        getattr(getattr(bpy.ops, module), name).get_rna_type()      # raises if not registered
        self.drawn.append(idname)

    def label(self, **kwargs):
        self._check("label", kwargs)
        self.drawn.append(kwargs.get("text", ""))

    def progress(self, **kwargs):
        self._check("progress", kwargs)
        assert 0.0 <= kwargs["factor"] <= 1.0
        self.drawn.append(kwargs.get("text", ""))

    def column(self, **kwargs):
        self._check("column", kwargs)
        return self

    def row(self, **kwargs):
        self._check("row", kwargs)
        return self

    def separator(self, **kwargs):
        self._check("separator", kwargs)


def check_drawing(modules):
    """Draw the sidebar, the redo panel and the preferences in every state."""
    panels = modules["panels"]
    settings = bpy.context.scene.rank1
    drawn = []
    holder = types.SimpleNamespace(layout=RecordingLayout(drawn))
    for kind in ('LATTICE', 'ANISOTROPIC', 'SEQUENCE'):
        for method in ('PREFERENCES', 'ring'):
            for source in ('SQUARE', 'CUSTOM'):
                for sequence_method in ('initial', 'restricted'):
                    for searching in (False, True):
                        settings.search_kind, settings.method, settings.aspect_source = kind, method, source
                        settings.sequence_method, settings.searching = sequence_method, searching
                        panels.VIEW3D_PT_rank1.draw(holder, bpy.context)
    settings.searching = False
    assert "Searching… 0%" in drawn and "rank1.search" in drawn and "rank1.add_point_set" in drawn
    for name in ("angle", "width", "m_min", "m_max", "initial", "k", "aspect", "base"):
        assert name in drawn, name
    for result_kind in ('NONE', 'LATTICE', 'ANISOTROPIC', 'SEQUENCE'):
        settings.result_kind = result_kind
        panels.VIEW3D_PT_rank1_result.draw(holder, bpy.context)
    assert any(text.startswith("λ1² = ") for text in drawn) and "No search yet" in drawn
    operator = modules["pointset_ops"].RANK1_OT_add_point_set
    operator_rna = bpy.ops.rank1.add_point_set.get_rna_type()
    before = len(drawn)
    for kind, generator in (('LATTICE', 'MMD'), ('LATTICE', 'CUSTOM'), ('SEQUENCE', 'MMD')):
        props = types.SimpleNamespace(kind=kind, generator=generator, layout=holder.layout, bl_rna=operator_rna)
        operator.draw(props, bpy.context)
    assert {"n", "g", "count", "base", "aspect", "width", "cells", "location"} <= set(drawn[before:])
    before = len(drawn)
    modules["menus"].draw_add_mesh(holder, bpy.context)
    assert drawn[before:] == ["rank1.add_point_set", "rank1.search"]
    preferences = modules["preferences"].Rank1Preferences
    before = len(drawn)
    preferences.draw(types.SimpleNamespace(layout=holder.layout, bl_rna=preferences.bl_rna), bpy.context)
    assert drawn[before:] == ["method", "k"]
    checked("sidebar, result panel, redo panel and preferences draw only existing properties and operators")


def check_cli(pkg, cli_command):
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        status = cli_command.execute(["search", "--n", "56", "--json"])
    assert status == 0, out.getvalue()
    record = json.loads(out.getvalue().splitlines()[0])
    assert record["min_dist_sq"] == 64, record
    err = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        assert cli_command.execute(["search", "--n", "0", "--json"]) == 2
    assert "n" in err.getvalue()
    checked("CLI command handler: `rank1 search --n 56 --json` and an error exit")


def check_nothing_left(modules):
    assert not hasattr(bpy.types.Scene, "rank1")
    for name in ("RANK1_OT_search", "RANK1_OT_add_point_set", "VIEW3D_PT_rank1", "VIEW3D_PT_rank1_result"):
        assert not hasattr(bpy.types, name), name
    for module in modules.values():
        for cls in module.classes:
            assert not cls.is_registered, cls
    assert modules["menus"].draw_add_mesh not in bpy.types.VIEW3D_MT_mesh_add._dyn_ui_initialize()
    assert modules["cli_command"]._handle is None
    # The CLI id is free again: registering it now must not warn of a duplicate
    # (the calling test reads stderr for that warning).
    bpy.utils.unregister_cli_command(bpy.utils.register_cli_command("rank1", lambda argv: 0))
    checked("nothing left registered: Scene.rank1, operators, panels, menu entry, classes, CLI command")


def run_checks(pkg, set_preferences=None):
    modules = {name: importlib.import_module(f"{pkg.__name__}.blender.{name}") for name in MODULE_NAMES}
    check_registered(pkg, modules)
    if set_preferences:
        set_preferences()
    check_searches(pkg)
    check_modal_search(pkg, modules["search_ops"])
    check_drawing(modules)
    check_point_sets(pkg)
    check_defaults_from_scene(modules["pointset_ops"])
    check_cli(pkg, modules["cli_command"])
    return modules


def only_bundled_core(site_packages):
    """Import rank1_lattice_core from the extension's own site-packages only,
    so the venv's copy cannot stand in for the wheel in the zip."""
    class Finder:
        @staticmethod
        def find_spec(name, path=None, target=None):
            if name != "rank1_lattice_core":
                return None
            spec = importlib.machinery.PathFinder.find_spec(name, [site_packages])
            if spec is None:
                raise ImportError(f"rank1_lattice_core is not in the extension's site-packages {site_packages}")
            return spec
    sys.meta_path.insert(0, Finder)


def main():
    parser = argparse.ArgumentParser()
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--source", action="store_true")
    group.add_argument("--zip")
    args = parser.parse_args(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else None)
    if args.source:
        import rank1_lattice
        rank1_lattice.register()
        modules = run_checks(rank1_lattice)
        rank1_lattice.unregister()
        check_nothing_left(modules)
    else:
        user = bpy.utils.user_resource('EXTENSIONS')
        assert user.startswith(os.environ["BLENDER_USER_RESOURCES"]), user   # never the real user config
        site = os.path.join(user, ".local", "lib", f"python{sys.version_info[0]}.{sys.version_info[1]}",
                            "site-packages")
        only_bundled_core(site)
        assert bpy.ops.extensions.package_install_files(
            filepath=os.path.abspath(args.zip), repo='user_default', enable_on_install=True) == {'FINISHED'}
        module_name = "bl_ext.user_default.rank1_lattice"
        assert module_name in bpy.context.preferences.addons, "the extension is not enabled"
        pkg = sys.modules[module_name]
        core = sys.modules["rank1_lattice_core"]
        assert core.__file__.startswith(site), core.__file__
        assert pkg.core._core is core
        checked(f"installed and enabled {module_name}; core imported from the bundled wheel at {core.__file__}")

        def prefer_korobov():
            prefs = bpy.context.preferences.addons[module_name].preferences
            assert (prefs.method, prefs.k) == ('exact', 6)
            prefs.method = 'korobov'
            settings = bpy.context.scene.rank1
            settings.search_kind, settings.n, settings.method, settings.aspect_source = 'LATTICE', 56, 'PREFERENCES', 'SQUARE'
            assert bpy.ops.rank1.search() == {'FINISHED'} and settings.result_g.startswith("1,")
            assert settings.result_method == "korobov"
            prefs.method = 'exact'
            checked("add-on preferences: the Default method follows the preferences")

        modules = run_checks(pkg, prefer_korobov)
        assert bpy.ops.preferences.addon_disable(module=module_name) == {'FINISHED'}
        assert module_name not in bpy.context.preferences.addons
        check_nothing_left(modules)
        # Enabling again (Blender re-imports the package) registers everything once more.
        assert bpy.ops.preferences.addon_enable(module=module_name) == {'FINISHED'}
        again = {name: sys.modules[f"{module_name}.blender.{name}"] for name in MODULE_NAMES}
        check_registered(sys.modules[module_name], again)
        assert bpy.ops.rank1.add_point_set(n=13, generator='MMD') == {'FINISHED'}
        assert bpy.ops.preferences.addon_disable(module=module_name) == {'FINISHED'}
        check_nothing_left(again)
        repo_index = [repo.module for repo in bpy.context.preferences.extensions.repos].index('user_default')
        assert bpy.ops.extensions.package_uninstall(repo_index=repo_index, pkg_id="rank1_lattice") == {'FINISHED'}
        assert not os.path.exists(os.path.join(user, "user_default", "rank1_lattice"))
        checked("disabled and removed the extension")
    print("ALL CHECKS PASSED", flush=True)


if __name__ == "__main__":
    main()
