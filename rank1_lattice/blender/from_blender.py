"""Read a Blender scene into the plain description (checkerboard/scene.py).

This module never imports bpy: it is handed Blender's objects (a scene and
an evaluated depsgraph) and only reads their attributes, so the engine,
the operator and the export subprocess share one reader.  It changes
nothing in the scene.

Supported, exactly as Cycles renders it:
- the scene camera, perspective or orthographic;
- flat meshes (all vertices at local z = 0), taken as infinite planes,
  whose active material output's Surface is an Emission shader (or a
  colour linked straight into Surface, which Cycles turns into emission)
  fed by a Checker Texture with unlinked colours and scale, driven by
  Generated coordinates (the default) or a Texture Coordinate node's
  Generated or Object output;
- the world's Background colour times strength (or the world colour).
Every other object is listed in Scene.unsupported.
"""
import warnings

import numpy as np

from ..checkerboard.scene import Camera, CheckerPlane, Scene

FLAT_TOLERANCE = 1e-6


class Unsupported(Exception):
    """Why an object cannot be rendered by this engine."""


def _uses_nodes(datablock):
    """use_nodes is deprecated (always on) from Blender 5.0; older files may have it off."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        return bool(getattr(datablock, "use_nodes", True)) and getattr(datablock, "node_tree", None) is not None


def _rows(matrix):
    return tuple(tuple(float(v) for v in row) for row in matrix)


def read_camera(camera_object):
    data = camera_object.data
    if data.type not in ("PERSP", "ORTHO"):
        raise Unsupported(f"{data.type.lower()} camera")
    return Camera(
        matrix_world=_rows(camera_object.matrix_world), type=data.type, lens=float(data.lens),
        sensor_width=float(data.sensor_width), sensor_height=float(data.sensor_height),
        sensor_fit=data.sensor_fit, ortho_scale=float(data.ortho_scale),
        shift_x=float(data.shift_x), shift_y=float(data.shift_y),
        clip_start=float(data.clip_start), clip_end=float(data.clip_end), name=camera_object.name)


def read_world(world):
    if world is None:
        return (0.0, 0.0, 0.0)
    if _uses_nodes(world):
        tree = world.node_tree
        outputs = [n for n in tree.nodes if n.type == "OUTPUT_WORLD" and n.is_active_output] or \
                  [n for n in tree.nodes if n.type == "OUTPUT_WORLD"]
        if outputs:
            links = outputs[0].inputs["Surface"].links
            if not links:
                return (0.0, 0.0, 0.0)
            node = links[0].from_node
            if node.type != "BACKGROUND" or node.inputs["Color"].is_linked or node.inputs["Strength"].is_linked:
                raise Unsupported("world: only a Background shader with an unlinked colour and strength is supported")
            strength = float(node.inputs["Strength"].default_value)
            return tuple(float(c) * strength for c in node.inputs["Color"].default_value[:3])
    return tuple(float(c) for c in world.color[:3])


def _is_flat(mesh):
    count = len(mesh.vertices)
    if count < 3:
        return False
    co = np.empty(count * 3, dtype=np.float64)
    mesh.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    extent = max(1.0, float(np.abs(co).max()))
    return float(np.abs(co[:, 2]).max()) <= FLAT_TOLERANCE * extent


def _generated_matrix(mesh):
    """Cycles' Generated coordinates (blender/mesh.cpp, mesh_texture_space):
    co * s - (loc * s - 0.5) with s = 0.5 / size, s = 0 where size is 0."""
    loc = np.array(mesh.texspace_location[:], dtype=np.float64)
    size = np.array(mesh.texspace_size[:], dtype=np.float64)
    s = np.where(size != 0.0, 0.5 / np.where(size != 0.0, size, 1.0), 0.0)
    m = np.eye(4)
    m[:3, :3] = np.diag(s)
    m[:3, 3] = -(loc * s - 0.5)
    return m


def _surface_checker(material):
    """The Checker Texture node feeding the material's surface, and the emission strength."""
    if material is None or not _uses_nodes(material):
        raise Unsupported("no node material")
    tree = material.node_tree
    outputs = [n for n in tree.nodes if n.type == "OUTPUT_MATERIAL" and n.is_active_output and
               n.target in ("ALL", "CYCLES")] or [n for n in tree.nodes if n.type == "OUTPUT_MATERIAL"]
    if not outputs or not outputs[0].inputs["Surface"].links:
        raise Unsupported("material has no surface output")
    link = outputs[0].inputs["Surface"].links[0]
    node, strength = link.from_node, 1.0
    if node.type == "EMISSION":
        if node.inputs["Strength"].is_linked or not node.inputs["Color"].links:
            raise Unsupported("Emission needs a Checker Texture in Color and an unlinked Strength")
        strength = float(node.inputs["Strength"].default_value)
        link = node.inputs["Color"].links[0]
        node = link.from_node
    if node.type != "TEX_CHECKER" or link.from_socket.name != "Color":
        raise Unsupported("surface is not a Checker Texture's Color into an Emission shader")
    for name in ("Color1", "Color2", "Scale"):
        if node.inputs[name].is_linked:
            raise Unsupported(f"Checker Texture input {name} is linked; only constant values are supported")
    return node, strength


def _texture_matrix(node, plane_object, mesh):
    links = node.inputs["Vector"].links
    if not links:
        return "GENERATED", _generated_matrix(mesh)
    source = links[0].from_node
    output = links[0].from_socket.name
    if source.type != "TEX_COORD" or output not in ("Generated", "Object"):
        raise Unsupported("checker Vector must be unlinked or a Texture Coordinate Generated/Object output")
    if output == "Generated":
        return "GENERATED", _generated_matrix(mesh)
    if source.object is None:
        return "OBJECT", np.eye(4)
    other = np.array(source.object.matrix_world, dtype=np.float64)
    return "OBJECT", np.linalg.inv(other) @ np.array(plane_object.matrix_world, dtype=np.float64)


def read_plane(plane_object):
    if plane_object.type != "MESH":
        raise Unsupported(f"{plane_object.type.lower()} object")
    mesh = plane_object.data
    if not _is_flat(mesh):
        raise Unsupported("mesh is not flat in its local z = 0 plane")
    material = plane_object.active_material
    node, strength = _surface_checker(material)
    coordinate, texture = _texture_matrix(node, plane_object, mesh)
    return CheckerPlane(
        matrix_world=_rows(plane_object.matrix_world), texture_matrix=_rows(texture), coordinate=coordinate,
        scale=float(node.inputs["Scale"].default_value),
        color1=tuple(float(c) for c in node.inputs["Color1"].default_value[:3]),
        color2=tuple(float(c) for c in node.inputs["Color2"].default_value[:3]),
        strength=strength, name=plane_object.name)


def read_scene(scene, depsgraph):
    """The Scene description of a Blender scene (evaluated objects from depsgraph)."""
    render = scene.render
    percentage = render.resolution_percentage / 100.0
    resolution = (max(1, int(render.resolution_x * percentage)), max(1, int(render.resolution_y * percentage)))
    camera = None
    unsupported = []
    if scene.camera is not None:
        try:
            camera = read_camera(scene.camera.evaluated_get(depsgraph))
        except Unsupported as why:
            unsupported.append(f"{scene.camera.name} (CAMERA): {why}")
    planes = []
    for obj in depsgraph.objects:
        if obj.type in ("CAMERA", "EMPTY") or getattr(obj, "hide_render", False):
            continue
        try:
            planes.append(read_plane(obj))
        except Unsupported as why:
            unsupported.append(f"{obj.name} ({obj.type}): {why}; not rendered")
    try:
        world = read_world(scene.world)
    except Unsupported as why:
        unsupported.append(str(why) + "; black used")
        world = (0.0, 0.0, 0.0)
    return Scene(camera, tuple(planes), world, resolution,
                 (float(render.pixel_aspect_x), float(render.pixel_aspect_y)), tuple(unsupported))
