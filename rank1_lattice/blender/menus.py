"""Add > Mesh > Rank-1 Point Set."""
import bpy


def draw_add_mesh(self, context):
    self.layout.operator("rank1.add_point_set", text="Rank-1 Point Set", icon='OUTLINER_OB_POINTCLOUD')


def register():
    bpy.types.VIEW3D_MT_mesh_add.append(draw_add_mesh)


def unregister():
    bpy.types.VIEW3D_MT_mesh_add.remove(draw_add_mesh)


classes = ()
