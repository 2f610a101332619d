"""The 3D View sidebar tab "Rank-1": search settings and the last result."""
import textwrap

import bpy

from . import modal_worker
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
    scale = context.preferences.system.ui_scale if getattr(context, "preferences", None) else 1.0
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


classes = (RANK1_PT_search, RANK1_PT_search_result)
