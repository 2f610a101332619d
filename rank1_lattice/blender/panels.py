"""The 3D View sidebar tab "Rank-1": search settings and the last result."""
import bpy


class VIEW3D_PT_rank1(bpy.types.Panel):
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
                layout.prop(settings, "initial")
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
                layout.prop(settings, "aspect")
        if settings.searching:
            row = layout.row()
            if hasattr(row, "progress"):
                row.progress(factor=settings.progress, type='BAR', text=f"Searching… {100 * settings.progress:.0f}%")
            else:
                row.label(text=f"Searching… {100 * settings.progress:.0f}%")
            layout.label(text="Press Esc to cancel", icon='INFO')
        else:
            layout.operator("rank1.search", icon='VIEWZOOM')
        layout.operator("rank1.add_point_set", icon='OUTLINER_OB_POINTCLOUD')


class VIEW3D_PT_rank1_result(bpy.types.Panel):
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Rank-1"
    bl_label = "Result"
    bl_parent_id = "VIEW3D_PT_rank1"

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
        col.label(text=f"λ1² = {settings.result_min_dist_sq} (exact, n-scaled)")
        col.label(text=f"d_min = {settings.result_min_dist:.6g}")
        col.label(text=f"Bound ratio = {settings.result_bound_ratio:.6f}")
        col.label(text=f"Time = {settings.result_seconds:.3g} s ({settings.result_method})")
        for line in filter(None, settings.result_detail.split("; ")):
            col.label(text=line)


classes = (VIEW3D_PT_rank1, VIEW3D_PT_rank1_result)
