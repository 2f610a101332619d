"""Add > Mesh: Rank-1 Point Set, and the search beside it so that both
are found by F3 menu search (which lists menu entries, not panel buttons)."""
import bpy


def draw_add_mesh(self, context):
    layout = self.layout
    layout.separator()
    layout.operator("rank1.add_point_set", text="Rank-1 Point Set", icon='OUTLINER_OB_POINTCLOUD')
    layout.operator("rank1.search", text="Search Rank-1 Lattice", icon='VIEWZOOM')


def register():
    bpy.types.VIEW3D_MT_mesh_add.append(draw_add_mesh)


def unregister():
    bpy.types.VIEW3D_MT_mesh_add.remove(draw_add_mesh)


classes = ()
