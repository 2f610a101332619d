"""rank1.scatter: rank-1 lattice points on the active mesh (Object > Rank-1
Lattice > Rank-1 Scatter), and rank1.add_lattice_points: the live "Rank-1 Lattice Points"
node group on a new object.

scatter_object() is the Python API behind the operator and the headless
`rank1 scatter`; the placement itself is rank1_lattice.scatter (numpy).
Everything is checked before anything is created, so an error leaves the
scene as it was; the new object is one undo step.  From the menu the even Area
spread (seconds at large counts) runs in a worker thread under ModalWorker: the
panel and the status bar show its progress, Esc cancels it and adds nothing.
"""
import math

import bpy
from bpy.props import BoolProperty, EnumProperty, IntProperty, IntVectorProperty, StringProperty

from .. import scatter
from ..errors import ParameterError
from . import geometry_nodes, scatter_io
from .modal_worker import ModalWorker
from .operator_errors import guarded
from .panels import vector_prop
from .properties import INT32_MAX, int32_values

DEFAULT_COUNT = 4096


def scatter_object(context, source, count, placement="UV", kind="LATTICE", g=None, base=2, uv_map="",
                   domain="UNIT", repeat=1, normals="FACE", instances=False, name=None, spread="EVEN",
                   exact=False):
    """Scatter onto the mesh object `source`: (new object, ScatterLattice, Scatter).

    count: lattice points n (LATTICE) or the first sequence points (SEQUENCE);
    g=None searches it (exact MMD for count in the placement's aspect, or the
    sequence search in `base`).  spread: the Area placement's EVEN (Poisson-disk
    sets from a sequence pool; above scatter.MAX_DISK_COUNT a lattice tiled over planar
    charts) or DIRECT.  exact=True places exactly `count` in UV
    by scaling the lattice.  instances=True adds the "Rank-1 Instances" modifier.
    Raises a USER_ERRORS exception, one line naming the argument, before creating
    anything (a wrong type included).
    """
    prepared = PreparedScatter(context, source, count, placement, kind, g, base, uv_map, domain, repeat, normals,
                               instances, name, spread, exact)
    lattice, points = prepared.work(None)
    return prepared.finish(context, source, lattice, points), lattice, points


class PreparedScatter:
    """A scatter in three steps, so that the operator can run the middle one in a worker
    thread: __init__ checks every argument and reads the surface (bpy), work(control)
    places the points (numpy and the core only), finish() adds the object (bpy)."""

    def __init__(self, context, source, count, placement="UV", kind="LATTICE", g=None, base=2, uv_map="",
                 domain="UNIT", repeat=1, normals="FACE", instances=False, name=None, spread="EVEN",
                 exact=False):
        scatter_io.check_mesh_object(source)
        _check_text(uv_map, "uv_map")
        if name is not None:
            _check_text(name, "name")
        if not isinstance(instances, bool):
            raise ParameterError(f"instances must be True or False, got {instances!r}")
        self.arguments = scatter.check_arguments(count, placement, kind, g, base, domain, repeat, normals,
                                                 spread, exact)
        self.placement, self.kind, self.spread, self.normals = placement, kind, spread, normals
        self.domain, self.instances = domain, instances
        self.label = name or f"{source.name} Rank-1 Scatter"
        self.source_name = source.name
        depsgraph = context.evaluated_depsgraph_get()
        self.surface, self.uv_name = scatter_io.read_surface(source, depsgraph, uv_map or None,
                                                             placement == "UV", normals == "SMOOTH")

    def work(self, control):
        """(ScatterLattice, Scatter); raises Cancelled on the control's cancel."""
        count, g, base, repeat, exact = self.arguments
        lattice, points = scatter.scatter(self.surface, count, self.placement, self.kind, g, base, self.domain,
                                          repeat, self.normals, control, spread=self.spread, exact=exact)
        if points.count == 0:
            raise ParameterError(f"uv map: no point of the {points.total} falls inside a UV triangle of "
                                 f"{self.uv_name!r}; use domain BOUNDS or the Area placement")
        return lattice, points

    def finish(self, context, source, lattice, points):
        """The new points object, next to `source` and with its transform."""
        _, areas = self.surface.face_normals()
        radius = 0.25 * math.sqrt(float(areas.sum()) / max(points.count, 1))
        data = scatter_io.new_points_data(self.label, points, radius)
        obj = scatter_io.add_points_object(context, source, data, self.label)
        obj["rank1_scatter"] = str(lattice.as_dict())
        if self.instances:
            geometry_nodes.add_instances_modifier(obj, source)
        return obj


def scatter_unavailable(obj, mode):
    """Why Rank-1 Scatter cannot run now, or "" when it can."""
    if obj is None:
        return "Select the mesh to scatter on: there is no active object"
    if obj.type != 'MESH':
        return f"The active object {obj.name!r} is a {obj.type.replace('_', ' ').lower()}, not a mesh"
    if mode != 'OBJECT':
        return "Switch to Object Mode"
    return ""


def _check_text(value, name):
    if not isinstance(value, str):
        raise ParameterError(f"{name} must be a string, got {value!r}")


def placed_summary(points):
    """'placed P of R requested' and, where they differ, the reasons with their counts."""
    text = f"placed {points.count} of {points.requested} requested"
    reasons = [f"{count} {reason}" for reason, count in points.losses.items() if count]
    if points.count < points.requested and reasons:
        text += " (" + "; ".join(reasons) + ")"
    if points.count < points.requested and points.placement == "UV":
        text += "; UV: Exact Count places all of them"
    return text


def _int_pair(text):
    values = int32_values(text)
    return values if values is not None and len(values) == 2 else None


def takes_generator(settings):
    """The even Area spread of a lattice thins a searched sequence pool: no g to set
    (the redo panel hides Generator there).  A function of the settings, so that the
    panel also draws from a stand-in with the same fields."""
    return not (settings.placement == 'AREA' and settings.spread == 'EVEN' and settings.kind == 'LATTICE')


def runs_in_background(settings):
    """The even Area spread takes seconds at large counts: from the menu it runs in a worker
    thread, with a progress bar and Esc (the other placements take under a second at 1M)."""
    return settings.placement == 'AREA' and settings.spread == 'EVEN'


class RANK1_OT_scatter(ModalWorker, bpy.types.Operator):
    bl_idname = "rank1.scatter"
    bl_label = "Rank-1 Scatter"
    bl_description = ("Scatter the points of a rank-1 lattice or lattice sequence on the active mesh, "
                      "through its UV map or uniformly by area, as a new point object; the even Area "
                      "spread shows its progress, Esc cancels it")
    bl_options = {'REGISTER', 'UNDO'}
    redraw_areas = {'VIEW_3D', 'STATUSBAR'}

    placement: EnumProperty(name="Placement", default='UV', items=(
        ('UV', "UV Map", "Lattice points in UV space, mapped onto the surface by the UV map"),
        ('AREA', "Area", "Uniform over surface area (for meshes without a usable UV map)")))
    uv_map: StringProperty(name="UV Map", default="", description="UV map to place through; empty: the mesh's "
                                                                  "active render UV map")
    domain: EnumProperty(name="Domain", default='UNIT', items=(
        ('UNIT', "Unit Square", "The lattice fills UV [0, 1)²; it tiles across the square's edges"),
        ('BOUNDS', "UV Bounds", "The lattice fills the bounding rectangle of the UV map")))
    repeat: IntProperty(name="Repeat", min=1, max=scatter.placement.MAX_REPEAT, default=1,
                        description="Tile repeat × repeat copies of the lattice over the domain")
    kind: EnumProperty(name="Type", default='LATTICE', options={'SKIP_SAVE'}, items=(
        ('LATTICE', "Lattice", "The n points of a rank-1 lattice"),
        ('SEQUENCE', "Sequence", "The first points of a rank-1 lattice sequence (progressive)")))
    generator: EnumProperty(name="Generator", default='MMD', options={'SKIP_SAVE'}, items=(
        ('MMD', "Max-Min-Distance", "Searched: exact MMD lattice for the count and the placement's aspect, "
                                    "or the sequence search in the base"),
        ('CUSTOM', "Custom", "The generator typed below")))
    # no hard min: a Count below 1 is refused with its range, not clamped to 1
    count: IntProperty(name="Count", soft_min=1, max=INT32_MAX, default=DEFAULT_COUNT, options={'SKIP_SAVE'},
                       description="Lattice points n, or the first sequence points")
    spread: EnumProperty(name="Spread", default='EVEN', items=(
        ('EVEN', "Even", "Area: nested Poisson-disk sets chosen from a lattice-sequence pool (as even as "
                         f"Poisson Disk, progressive, exact count); above {scatter.MAX_DISK_COUNT:,} points a "
                         "lattice tiled over planar charts, thinned across their seams (a lattice, fast)"),
        ('DIRECT', "Direct", "Area: each point from its own lattice coordinates (fast, stratified)")))
    exact: BoolProperty(name="Exact Count", default=False,
                        description="UV: scale the lattice to the UV area the points land in, "
                                    "so that exactly Count points are placed")
    g: IntVectorProperty(name="g", size=2, min=0, default=(1, 1), options={'SKIP_SAVE'},
                         description="Generator vector g = (g1, g2)")
    base: IntProperty(name="Base", min=2, max=INT32_MAX, default=2, options={'SKIP_SAVE'},
                      description="Base b of the lattice sequence")
    normals: EnumProperty(name="Normals", default='FACE', items=(
        ('FACE', "Face", "The normal of the triangle a point lies on"),
        ('SMOOTH', "Smooth", "The mesh's corner normals interpolated at the point")))
    source_name: StringProperty(options={'HIDDEN', 'SKIP_SAVE'})
    instances: BoolProperty(name="Instances Modifier", default=False,
                            description="Add the Rank-1 Instances node group to the new object")

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        reason = scatter_unavailable(obj, context.mode)
        if reason:
            cls.poll_message_set(reason)       # the greyed button's tooltip: "Disabled: ..."
        return not reason and cls.idle()

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.prop(self, "placement")
        if self.placement == 'UV':
            # After execute the new points are active; the UV maps are the source's.
            source = bpy.data.objects.get(self.source_name)
            if source is not None and source.type == 'MESH':
                layout.prop_search(self, "uv_map", source.data, "uv_layers")
                if not self.uv_map:           # an empty field says what it stands for
                    active = next((uv.name for uv in source.data.uv_layers if uv.active_render), None)
                    hint = layout.split(factor=0.4)
                    hint.label(text="")
                    hint.label(text=f"Empty: {active}, the active render map" if active else "Empty: no UV map",
                               icon='INFO')
            else:
                layout.prop(self, "uv_map")
            layout.prop(self, "domain")
            layout.prop(self, "repeat")
            layout.prop(self, "exact")
        else:
            layout.prop(self, "spread")
        layout.prop(self, "kind")
        layout.prop(self, "count")
        if self.kind == 'SEQUENCE':
            layout.prop(self, "base")
        if takes_generator(self):
            layout.prop(self, "generator")
            if self.generator == 'CUSTOM':
                vector_prop(layout, self, "g", ("Generator g1", "g2"))
        layout.prop(self, "normals")
        layout.prop(self, "instances")

    @guarded
    def invoke(self, context, event):
        self._defaults_from_scene(context)
        if context.window is None or not runs_in_background(self):
            return self.execute(context)
        self._prepared = self._prepare(context)
        if self._prepared is None:
            return {'CANCELLED'}
        return self.start(context, self._prepared.work)

    def _defaults_from_scene(self, context):
        """A sequence's or lattice's last search result, unless set."""
        settings = getattr(context.scene, "rank1", None)
        if settings is None or any(self.properties.is_property_set(p) for p in ("kind", "count", "g")):
            return
        g = _int_pair(settings.result_g)
        if settings.result_kind == 'SEQUENCE' and g:
            self.kind, self.base, self.g, self.generator = 'SEQUENCE', settings.result_base, g, 'CUSTOM'
        elif settings.result_kind in {'LATTICE', 'ANISOTROPIC'} and g and settings.result_n.isdigit():
            self.kind, self.count, self.g, self.generator = 'LATTICE', int(settings.result_n), g, 'CUSTOM'

    def on_progress(self, context):
        control = self._control
        # before the spread, the pool's sequence search: it is quick, and its own
        # done/total would fill the bar before the spread starts
        spreading = control.what == scatter.disks.SPREADING
        self.job.fraction = control.progress if spreading else 0.0
        return "Spreading" if spreading else "Searching"

    def on_finish(self, context, result, error):
        failed = self.failed(error, "nothing was added")
        if failed:
            return failed
        source = bpy.data.objects.get(self._prepared.source_name)
        reason = scatter_unavailable(source, context.mode) if source is not None else "the mesh went away"
        if reason:
            self.report({'WARNING'}, f"Rank-1 Scatter: nothing was added ({reason[0].lower() + reason[1:]})")
            return {'CANCELLED'}
        return self._added(context, self._prepared.finish(context, source, *result), *result)

    def _prepare(self, context):
        """The checked PreparedScatter for the active object, or None (reported)."""
        if self.count < 1:
            self.report({'ERROR'}, f"Count must be an integer in 1..{INT32_MAX}, got {self.count}")
            return None
        g = tuple(self.g) if self.generator == 'CUSTOM' and takes_generator(self) else None
        self.source_name = context.active_object.name if context.active_object else ""
        return PreparedScatter(context, context.active_object, self.count, self.placement, self.kind, g, self.base,
                               self.uv_map, self.domain, self.repeat, self.normals, self.instances,
                               spread=self.spread, exact=self.exact)

    @guarded
    def execute(self, context):
        prepared = self._prepare(context)
        if prepared is None:
            return {'CANCELLED'}
        lattice, points = prepared.work(None)
        return self._added(context, prepared.finish(context, context.active_object, lattice, points), lattice,
                           points)

    def _added(self, context, obj, lattice, points):
        self.g = lattice.g             # shown when the user switches to Custom
        for selected in context.selected_objects:
            selected.select_set(False)
        obj.select_set(True)
        context.view_layer.objects.active = obj
        level = {'WARNING'} if points.count < points.requested else {'INFO'}
        self.report(level, f"{obj.name}: {placed_summary(points)}, g = {lattice.g}")
        return {'FINISHED'}


class RANK1_OT_add_lattice_points(bpy.types.Operator):
    bl_idname = "rank1.add_lattice_points"
    bl_label = "Rank-1 Points (Nodes)"           # short: the redo panel's header shows it whole
    bl_description = ("Add an object whose Geometry Nodes compute the lattice points live from n, g1, g2 "
                      "(keyframable); filled from the last search")
    bl_options = {'REGISTER', 'UNDO'}

    n: IntProperty(name="n", min=1, max=geometry_nodes.MAX_NODE_N, default=1024, options={'SKIP_SAVE'},
                   description=f"Number of points (exact in float32 nodes up to {geometry_nodes.MAX_NODE_N})")
    g: IntVectorProperty(name="g", size=2, min=0, max=geometry_nodes.MAX_NODE_G, default=(47, 19),
                         options={'SKIP_SAVE'}, description="Generator (g1, g2)")

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.prop(self, "n")
        vector_prop(layout, self, "g", ("Generator g1", "g2"))

    @guarded
    def invoke(self, context, event):
        settings = getattr(context.scene, "rank1", None)
        if settings is not None and settings.result_kind in {'LATTICE', 'ANISOTROPIC'}:
            g = _int_pair(settings.result_g)
            n = int(settings.result_n) if settings.result_n.isdigit() else 0
            if g and not self.properties.is_property_set("n"):
                try:
                    geometry_nodes.check_node_lattice(n, g)
                    self.n, self.g = n, g
                except ParameterError as error:
                    self.report({'WARNING'}, str(error))
        return self.execute(context)

    @guarded
    def execute(self, context):
        obj = geometry_nodes.add_lattice_points_object(context, self.n, tuple(self.g))
        for selected in context.selected_objects:
            selected.select_set(False)
        obj.select_set(True)
        context.view_layer.objects.active = obj
        return {'FINISHED'}


classes = (RANK1_OT_scatter, RANK1_OT_add_lattice_points)
