"""The "Rank-1 Checkerboard" render engine (paper Section 5.1).

Laid out like Blender's own Hydra Storm add-on: the engine, its settings
on the Scene (scene.rank1_checkerboard) and a panel in Render Properties;
the stock panels that make sense (format, output, camera, ...) are opened
to this engine as well.  F12 reads the scene into the plain description
(from_blender.py), warns listing any object it cannot render,
renders with the chosen pixel sampler in blocks (progress, Esc cancels
through test_break) and writes the result through foreach_set.  It never
changes the scene.
"""
import bpy
import numpy as np

from ..checkerboard import compare, samplers
from . import modal_worker
from .from_blender import read_scene
from .properties import NOT_ANIMATED
from ..checkerboard.render import Prepared, render
from ..control import Control
from ..errors import Cancelled, ParameterError

ENGINE_ID = "RANK1_CHECKERBOARD"
SAMPLER_ITEMS = samplers.SAMPLER_INFO      # (identifier, label, description): one list, in samplers.py


class RANK1_PG_checkerboard(bpy.types.PropertyGroup):
    sampler: bpy.props.EnumProperty(options=NOT_ANIMATED, name="Sampler", items=SAMPLER_ITEMS,
                                    default='footprint')
    samples: bpy.props.IntProperty(options=NOT_ANIMATED, name="Samples", description="Samples per pixel",
                                   default=16, min=1, max=samplers.MAX_SPP, soft_max=4096)
    threshold: bpy.props.FloatProperty(
        options=NOT_ANIMATED, name="Distance Threshold",
        description="Anisotropic lattices are used where the pixel centre's hit is "
        "farther from the camera than this (scene units); the MMD lattice nearer",
        default=compare.DEFAULT_THRESHOLD, min=0.0, soft_max=100.0, subtype='DISTANCE')
    width: bpy.props.FloatProperty(options=NOT_ANIMATED, name="Spectrum Width", default=0.0, min=0.0, max=1.0,
                                   description="Width w of the anisotropic lattice search: 0 is the most "
                                               "anisotropic (the paper's choice), 1 isotropic")
    ratio_bound: bpy.props.FloatProperty(
        options=NOT_ANIMATED, name="Axis Ratio Bound", default=samplers.DEFAULT_RATIO_BOUND, min=1.0,
        soft_max=32.0, description="The footprint samplers use an anisotropic lattice only where the pixel's "
        "footprint on the surface is at least this elongated; the MMD lattice elsewhere")
    centre: bpy.props.BoolProperty(options=NOT_ANIMATED, name="Centre Lattices", default=True,
                                   description="Shift each lattice so its points' centroid is the pixel centre")
    seed: bpy.props.IntProperty(options=NOT_ANIMATED, name="Seed", default=0, min=0)
    comparison_samples: bpy.props.StringProperty(
        options=NOT_ANIMATED, name="Sample Counts",
        description="Comma-separated samples per pixel for the comparison",
        default=",".join(str(n) for n in compare.DEFAULT_SPP))
    reference_samples: bpy.props.IntProperty(
        options=NOT_ANIMATED, name="Reference Samples",
        description="Jittered samples per pixel of the reference (0: 200 x the largest count, at least 4096)",
        default=0, min=0, max=samplers.MAX_SPP)
    use_cycles: bpy.props.BoolProperty(options=NOT_ANIMATED, name="Compare With Cycles", default=True,
                                       description="Render the same scene with Cycles at each count as the peer")
    output: bpy.props.StringProperty(options=NOT_ANIMATED, name="Output Folder", subtype='DIR_PATH',
                                     default="//checkerboard_comparison")
    overwrite: bpy.props.BoolProperty(options=NOT_ANIMATED, name="Overwrite", default=False,
                                      description="Replace files already in the output folder")


class RANK1_CheckerboardEngine(bpy.types.RenderEngine):
    bl_idname = ENGINE_ID
    bl_label = "Rank-1 Checkerboard"
    bl_use_preview = False
    bl_use_postprocess = True

    def render(self, depsgraph):
        scene = depsgraph.scene
        settings = scene.rank1_checkerboard
        width, height = self.resolution_x, self.resolution_y
        try:
            description = read_scene(scene, depsgraph).with_resolution((width, height))
            if description.unsupported:
                self.report({'WARNING'}, "Rank-1 Checkerboard does not render: " + "; ".join(description.unsupported))
            prepared = Prepared(description)
            pattern = samplers.make(settings.sampler, settings.samples, settings.seed, prepared.centre
                                    if settings.sampler in samplers.PER_PIXEL else None,
                                    settings.threshold, centre=settings.centre, width=settings.width,
                                    ratio_bound=settings.ratio_bound)
            control = Control()

            def progress(fraction):
                self.update_progress(fraction)
                if self.test_break():
                    control.cancel()

            image = render(prepared, pattern, control, on_progress=progress)
        except ParameterError as error:
            self.report({'ERROR'}, f"Rank-1 Checkerboard: {error}")
            return
        except Cancelled:
            return
        rgba = np.ones((height, width, 4), dtype=np.float32)
        rgba[..., :3] = image[::-1]                      # render result rows run bottom-up
        result = self.begin_result(0, 0, width, height)
        result.layers[0].passes["Combined"].rect.foreach_set(rgba.ravel())
        self.end_result(result)


class _RenderPanel:
    """Render Properties panels shown only for this engine (as Hydra Storm's ui.Panel)."""
    bl_space_type = 'PROPERTIES'
    bl_region_type = 'WINDOW'
    bl_context = 'render'
    COMPAT_ENGINES = {ENGINE_ID}

    @classmethod
    def poll(cls, context):
        return context.engine in cls.COMPAT_ENGINES


class RANK1_PT_checkerboard(_RenderPanel, bpy.types.Panel):
    bl_label = "Rank-1 Checkerboard"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        settings = context.scene.rank1_checkerboard
        layout.prop(settings, "sampler")
        layout.prop(settings, "samples")
        # Labels inside the fields: split labels are cut at the default editor width.
        column = layout.column()
        column.use_property_split = False
        footprint = column.column()
        footprint.active = settings.sampler.startswith('footprint')
        footprint.prop(settings, "ratio_bound")
        paper = column.column()
        paper.active = settings.sampler == 'anisotropic'
        paper.prop(settings, "threshold")
        paper.prop(settings, "width")
        layout.prop(settings, "centre")
        layout.prop(settings, "seed")


class RANK1_PT_checkerboard_comparison(_RenderPanel, bpy.types.Panel):
    bl_label = "Comparison"
    bl_parent_id = "RANK1_PT_checkerboard"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = False       # labels inside the fields: split labels are cut
        layout.use_property_decorate = False
        settings = context.scene.rank1_checkerboard
        for name in ("comparison_samples", "reference_samples", "use_cycles", "output", "overwrite"):
            if name in ("comparison_samples", "output"):       # text fields: label above, never cut
                layout.label(text=settings.bl_rna.properties[name].name)
                layout.prop(settings, name, text="")
            else:
                layout.prop(settings, name)
        if not modal_worker.draw_progress(layout, "rank1.checkerboard_comparison"):
            layout.operator("rank1.checkerboard_comparison", icon='RENDER_STILL')


classes = (RANK1_PG_checkerboard, RANK1_CheckerboardEngine, RANK1_PT_checkerboard,
           RANK1_PT_checkerboard_comparison)

# Stock panels shown for this engine too (as Hydra Storm and Cycles do).
_SHARED_PANELS = ("RENDER_PT_format", "RENDER_PT_format_presets", "RENDER_PT_frame_range", "RENDER_PT_output",
                  "RENDER_PT_encoding", "RENDER_PT_color_management", "DATA_PT_context_camera", "DATA_PT_lens",
                  "DATA_PT_camera", "DATA_PT_camera_display", "OBJECT_PT_context_object", "OBJECT_PT_transform",
                  "EEVEE_MATERIAL_PT_context_material", "EEVEE_MATERIAL_PT_surface", "EEVEE_WORLD_PT_surface",
                  "WORLD_PT_context_world", "MATERIAL_PT_preview")


def _shared_panels():
    for name in _SHARED_PANELS:
        panel = getattr(bpy.types, name, None)
        if panel is not None and isinstance(getattr(panel, "COMPAT_ENGINES", None), set):
            yield panel


def register():
    bpy.types.Scene.rank1_checkerboard = bpy.props.PointerProperty(type=RANK1_PG_checkerboard)
    for panel in _shared_panels():
        panel.COMPAT_ENGINES.add(ENGINE_ID)


def unregister():
    for panel in _shared_panels():
        panel.COMPAT_ENGINES.discard(ENGINE_ID)
    del bpy.types.Scene.rank1_checkerboard
