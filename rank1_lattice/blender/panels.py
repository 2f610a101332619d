"""Sidebar tabs "Rank-1": the 3D View's search settings and last result, and the
Image Editor's lattice texture bake; and the Rank-1 Checkerboard engine's panels
in Render Properties."""
import textwrap

import bpy

from . import modal_worker, texture_ops
from .checkerboard_engine import ENGINE_ID
from .properties import ANISOTROPIC_METHODS, METHODS, SEQUENCE_METHODS


def vector_prop(layout, data, name, labels):
    """An integer pair as two labelled rows ("Aspect X", "Y"), as Blender draws Location."""
    column = layout.column(align=True)
    for index, label in enumerate(labels):
        column.prop(data, name, index=index, text=label)


def wrapped_labels(layout, context, text):
    """Labels for text wrapped to the region's width (a label is cut, never wrapped)."""
    region = getattr(context, "region", None)
    width = region.width if region is not None else 300
    preferences = getattr(context, "preferences", None)
    scale = (preferences.system.ui_scale if preferences else 0.0) or 1.0     # 0 in background mode
    for line in textwrap.wrap(text, max(16, int(width / (7 * scale))), subsequent_indent="  ") or [""]:
        layout.label(text=line)


def method_label(kind, method):
    """The UI name of a stored method ("restricted" -> "Rings"; "ring, k = 6" -> "Ring, k = 6")."""
    items = {'SEQUENCE': SEQUENCE_METHODS, 'ANISOTROPIC': ANISOTROPIC_METHODS}.get(kind, METHODS)
    key, comma, rest = method.partition(",")
    return {item[0]: item[1] for item in items}.get(key, key) + comma + rest


class RANK1_PT_search(bpy.types.Panel):
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Rank-1"
    bl_label = "Rank-1 Lattice"

    def draw(self, context):
        settings = context.scene.rank1
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        layout.prop(settings, "search_kind")
        kind = settings.search_kind
        if kind == 'SEQUENCE':
            layout.prop(settings, "base")
            col = layout.column(align=True)
            col.prop(settings, "m_min")
            col.prop(settings, "m_max")
            layout.prop(settings, "sequence_method")
            if settings.sequence_method == 'initial':
                vector_prop(layout, settings, "initial", ("Initial Generator g1", "g2"))
            else:
                layout.prop(settings, "k")
        else:
            layout.prop(settings, "n")
            if kind == 'ANISOTROPIC':
                layout.prop(settings, "angle")
                layout.prop(settings, "width")
                layout.prop(settings, "anisotropic_method")
            else:
                layout.prop(settings, "method")
                if settings.method == 'ring':
                    layout.prop(settings, "k")
            layout.prop(settings, "aspect_source")
            if settings.aspect_source == 'CUSTOM':
                vector_prop(layout, settings, "aspect", ("Aspect X", "Y"))
        # While searching, one progress row in place of the button: nothing below moves.
        if not modal_worker.draw_progress(layout, "rank1.search"):
            layout.operator("rank1.search", icon='VIEWZOOM')
        layout.operator("rank1.add_point_set", icon='OUTLINER_OB_POINTCLOUD')
        if not modal_worker.draw_progress(layout, "rank1.scatter"):
            layout.operator("rank1.scatter", icon='OUTLINER_OB_POINTCLOUD')
        layout.operator("rank1.add_lattice_points", icon='NODETREE')


class RANK1_PT_search_result(bpy.types.Panel):
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Rank-1"
    bl_label = "Result"
    bl_parent_id = "RANK1_PT_search"

    def draw(self, context):
        settings = context.scene.rank1
        layout = self.layout
        if settings.result_kind == 'NONE':
            layout.label(text="No search yet")
            return
        col = layout.column(align=True)
        if settings.result_kind == 'SEQUENCE':
            col.label(text=f"Sequence in base {settings.result_base}, up to n = {settings.result_n}")
        else:
            x, y = settings.result_aspect
            col.label(text=f"n = {settings.result_n}, aspect {x}:{y}")
        col.label(text=f"g = ({settings.result_g})")
        wrapped_labels(col, context, f"λ1² = {settings.result_min_dist_sq} (exact, n-scaled)")
        col.label(text=f"d_min = {settings.result_min_dist:.6g}")
        col.label(text=f"Bound ratio = {settings.result_bound_ratio:.6f}")
        col.label(text=f"Time = {settings.result_seconds:.3g} s "
                       f"({method_label(settings.result_kind, settings.result_method)})")
        for line in filter(None, settings.result_detail.split("; ")):
            wrapped_labels(col, context, line)


class RANK1_PT_lattice_texture(bpy.types.Panel):
    """Image Editor sidebar, tab "Rank-1": the lattice texture bake (texture_ops.py)."""
    bl_space_type = 'IMAGE_EDITOR'
    bl_region_type = 'UI'
    bl_category = "Rank-1"
    bl_label = "Lattice Texture"

    def draw(self, context):
        settings = context.scene.rank1_texture
        layout = self.layout
        layout.use_property_split = False          # labels above their fields: nothing cut at the default width
        layout.use_property_decorate = False
        layout.row().prop(settings, "source", expand=True)
        if settings.source == 'FILE':
            layout.prop(settings, "filepath", text="")
        else:
            layout.template_ID(settings, "image", open="image.open")
            shown = texture_ops.source_image(settings, getattr(context, "space_data", None))
            if settings.image is None and shown is not None:        # what Bake reads while the field is empty
                layout.label(text=f"Bakes {shown.name}", icon='IMAGE_DATA')
        layout.prop(settings, "n")
        layout.prop(settings, "tileable")
        for name in ("mode", "method", "prefilter"):
            column = layout.column(align=True)
            column.label(text=settings.bl_rna.properties[name].name)
            column.row().prop(settings, name, expand=True)
        column = layout.column(align=True)
        column.label(text="Output")
        column.prop(settings, "out", text="")
        column = layout.column(align=True)
        column.prop(settings, "overwrite")
        column.prop(settings, "make_material")
        column.prop(settings, "lookup_material")
        if not modal_worker.draw_progress(layout, "rank1.bake_lattice_texture"):
            layout.operator("rank1.bake_lattice_texture", icon='IMAGE_DATA')
        if settings.result_image:
            box = layout.box().column(align=True)
            wrapped_labels(box, context, f"{settings.result_chosen} lattice, n = {settings.result_n}, "
                                         f"g = ({settings.result_g}), w = {settings.result_w:.2f}")
            wrapped_labels(box, context, f"MSE {settings.result_mse:.3e} in {settings.result_seconds:.2f} s")
            wrapped_labels(box, context, f"{settings.result_vs_plain:.2f} x a plain texture's MSE")
            wrapped_labels(box, context, f"{settings.result_vs_same:.2f} x the regular grid's MSE")
            wrapped_labels(box, context, f"Image: {settings.result_image}")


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


classes = (RANK1_PT_search, RANK1_PT_search_result, RANK1_PT_lattice_texture, RANK1_PT_checkerboard,
           RANK1_PT_checkerboard_comparison)
