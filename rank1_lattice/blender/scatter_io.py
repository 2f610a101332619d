"""Between Blender and rank1_lattice.scatter: a mesh object's evaluated
surface as numpy arrays, and the scattered points as a new object.

Reading uses the evaluated mesh (modifiers applied), so face_index refers to
its polygons.  Writing makes a point cloud where this Blender can size one
from Python (PointCloud.resize, Blender 5.1+), else a mesh of loose
vertices; both carry the same point attributes and the source's transform,
so the points sit on the surface.  All arrays go through foreach_get/set.
"""
import numpy as np

import bpy

from ..errors import ParameterError
from ..scatter import surface_from_arrays

POINT_ATTRIBUTES = (            # name, Blender type, components
    ("index", 'INT', 1), ("rank", 'FLOAT', 1), ("uv", 'FLOAT2', 2),
    ("normal", 'FLOAT_VECTOR', 3), ("face_index", 'INT', 1),
)


def check_mesh_object(obj, parameter="object"):
    if obj is None:
        raise ParameterError(f"{parameter}: no object given; select a mesh object")
    if obj.type != 'MESH':
        kind = obj.type.lower().replace("_", " ")
        article = "an" if kind[0] in "aeiou" else "a"
        raise ParameterError(f"{parameter}: {obj.name!r} is {article} {kind} object, not a mesh")
    return obj


def uv_map_name(mesh, wanted, parameter="uv map"):
    """The UV map to use: `wanted`, or the active render one when empty."""
    names = [layer.name for layer in mesh.uv_layers]
    if wanted:
        if wanted not in names:
            have = ", ".join(repr(n) for n in names) or "none"
            raise ParameterError(f"{parameter}: the mesh has no UV map {wanted!r} (it has {have})")
        return wanted
    for layer in mesh.uv_layers:
        if layer.active_render:
            return layer.name
    if not names:
        raise ParameterError(f"{parameter}: the mesh has no UV map; unwrap it or use the Area placement")
    return names[0]


def _get(collection, key, count, dtype, width=1):
    values = np.empty(count * width, dtype=dtype)
    collection.foreach_get(key, values)
    return values.reshape(count, width) if width > 1 else values


# Plain arrays where this Blender has them: a loop triangle's own fields are computed one
# triangle at a time by foreach_get (about 0.1 s for 200,000 triangles), an attribute is copied.
def _corner_vertices(mesh):
    layer = mesh.attributes.get(".corner_vert")
    if layer is not None:
        return _get(layer.data, "value", len(mesh.loops), np.int32)
    return _get(mesh.loops, "vertex_index", len(mesh.loops), np.int32)


def _triangle_polygons(mesh, tris, count):
    polygons = getattr(mesh, "loop_triangle_polygons", None)
    if polygons is not None:
        return _get(polygons, "value", count, np.int32)
    return _get(tris, "polygon_index", count, np.int32)


def read_surface(obj, depsgraph, uv_map=None, use_uv=True, smooth_normals=False):
    """(Surface, uv map name or None) of the evaluated mesh of `obj`, in object space."""
    check_mesh_object(obj)
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        if len(mesh.polygons) == 0:
            raise ParameterError(f"object: {obj.name!r} has no faces (a scatter needs faces with area)")
        mesh.calc_loop_triangles()
        tris = mesh.loop_triangles
        count = len(tris)
        vertices = _get(mesh.vertices, "co", len(mesh.vertices), np.float32, 3)
        loops = _get(tris, "loops", count, np.int32, 3)
        triangles = _corner_vertices(mesh)[loops]
        faces = _triangle_polygons(mesh, tris, count)
        name = uv = None
        if use_uv:
            name = uv_map_name(mesh, uv_map)
            corner_uv = _get(mesh.uv_layers[name].uv, "vector", len(mesh.loops), np.float32, 2)
            uv = corner_uv[loops]
        normals = None
        if smooth_normals:
            corner = _get(mesh.corner_normals, "vector", len(mesh.loops), np.float32, 3)
            normals = corner[loops]
        return surface_from_arrays(vertices, triangles, faces, uv, normals), name
    finally:
        evaluated.to_mesh_clear()


def point_clouds_available():
    cloud = getattr(bpy.types, "PointCloud", None)
    return cloud is not None and "resize" in cloud.bl_rna.functions


def _attribute_values(points):
    return {"index": points.index.astype(np.int32), "rank": points.rank.astype(np.float32),
            "uv": points.uv.astype(np.float32), "normal": points.normals.astype(np.float32),
            "face_index": points.face_index.astype(np.int32)}


def _write_attributes(data, points):
    for (name, kind, width), values in zip(POINT_ATTRIBUTES, _attribute_values(points).values()):
        layer = data.attributes.get(name) or data.attributes.new(name, kind, 'POINT')
        layer.data.foreach_set("vector" if width > 1 else "value", values.ravel())


def new_points_data(name, points, radius):
    """A PointCloud (or loose-vertex Mesh) holding the points and their attributes."""
    positions = points.positions.astype(np.float32).ravel()
    if point_clouds_available():
        data = bpy.data.pointclouds.new(name)
        try:
            data.resize(points.count)
            data.attributes["position"].data.foreach_set("vector", positions)
            radii = data.attributes.get("radius") or data.attributes.new("radius", 'FLOAT', 'POINT')
            radii.data.foreach_set("value", np.full(points.count, radius, np.float32))
            _write_attributes(data, points)
        except BaseException:
            bpy.data.pointclouds.remove(data)
            raise
        return data
    data = bpy.data.meshes.new(name)
    try:
        data.vertices.add(points.count)
        data.attributes["position"].data.foreach_set("vector", positions)
        _write_attributes(data, points)
        data.update()
    except BaseException:
        bpy.data.meshes.remove(data)
        raise
    return data


def add_points_object(context, source, data, name):
    """An object for `data` in the source's collections, with its transform."""
    obj = bpy.data.objects.new(name, data)
    collections = list(source.users_collection) or [context.scene.collection]
    for collection in collections:
        collection.objects.link(obj)
    obj.matrix_world = source.matrix_world
    return obj
