"""Build a .blend with an MMD lattice point set and a lattice sequence with
Voronoi cells, and optionally render it.

    blender --background --python sample_scenes/build_point_sets.py -- --out sets.blend --render sets.png
    python sample_scenes/build_point_sets.py -- --out sets.blend      (a Python with the bpy module)

Uses the installed Rank-1 Lattice extension when it is enabled, otherwise
the add-on from this source tree (rank1_addon.py).  Cells are coloured by the
index i of their point, so the order of the sequence shows: its first
points are spread over the whole square.
"""
import argparse
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rank1_addon  # noqa: E402  (beside this script)

SCRIPT = "build_point_sets.py"


def script_args(argv):
    parser = argparse.ArgumentParser(prog="build_point_sets.py", description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", required=True, help="the .blend file to write")
    parser.add_argument("--render", help="also render the scene to this PNG file")
    parser.add_argument("--n", type=int, default=377, help="points of the MMD lattice (default 377)")
    parser.add_argument("--base", type=int, default=3, help="base of the sequence (default 3)")
    parser.add_argument("--m", type=int, default=5, help="show the first base^m sequence points (default 5)")
    parser.add_argument("--samples", type=int, default=16, help="Cycles samples (default 16)")
    parser.add_argument("--overwrite", action="store_true", help="replace existing output files")
    return parser.parse_args(rank1_addon.script_argv(argv))


def emission_material(name, colour=None, index_count=None):
    """Flat colour, or a hue that runs with the point attribute `index`."""
    material = bpy.data.materials.new(name)
    material.use_nodes = True
    nodes, links = material.node_tree.nodes, material.node_tree.links
    nodes.clear()
    emission = nodes.new("ShaderNodeEmission")
    output = nodes.new("ShaderNodeOutputMaterial")
    links.new(emission.outputs["Emission"], output.inputs["Surface"])
    if index_count is None:
        emission.inputs["Color"].default_value = colour
        return material
    attribute = nodes.new("ShaderNodeAttribute")
    attribute.attribute_name = "index"
    hue = nodes.new("ShaderNodeMath")
    hue.operation = 'DIVIDE'
    hue.inputs[1].default_value = index_count * 1.15      # stop short of red again
    combine = nodes.new("ShaderNodeCombineColor")
    combine.mode = 'HSV'
    combine.inputs[1].default_value = 0.55
    combine.inputs[2].default_value = 0.95
    links.new(attribute.outputs["Fac"], hue.inputs[0])
    links.new(hue.outputs["Value"], combine.inputs[0])
    links.new(combine.outputs["Color"], emission.inputs["Color"])
    return material


def points_as_spheres(obj, radius, material):
    """Geometry Nodes: the mesh's vertices as a point cloud of small spheres."""
    group = bpy.data.node_groups.new("Rank-1 Points", 'GeometryNodeTree')
    group.interface.new_socket("Geometry", in_out='INPUT', socket_type='NodeSocketGeometry')
    group.interface.new_socket("Geometry", in_out='OUTPUT', socket_type='NodeSocketGeometry')
    nodes, links = group.nodes, group.links
    source, sink = nodes.new("NodeGroupInput"), nodes.new("NodeGroupOutput")
    to_points = nodes.new("GeometryNodeMeshToPoints")
    to_points.inputs["Radius"].default_value = radius
    set_material = nodes.new("GeometryNodeSetMaterial")
    set_material.inputs["Material"].default_value = material
    links.new(source.outputs[0], to_points.inputs["Mesh"])
    links.new(to_points.outputs["Points"], set_material.inputs["Geometry"])
    links.new(set_material.outputs["Geometry"], sink.inputs[0])
    obj.modifiers.new("Points", 'NODES').node_group = group


def added_object(operator, **props):
    before = set(bpy.data.objects)
    rank1_addon.run(operator, SCRIPT, **props)
    (obj,) = set(bpy.data.objects) - before
    return obj


def build(args):
    scene = bpy.context.scene
    for obj in list(scene.objects):
        bpy.data.objects.remove(obj)
    dark = emission_material("Rank-1 Dots", colour=(0.02, 0.02, 0.02, 1.0))

    # Left: search the MMD lattice with the sidebar's operator, then add it.
    settings = scene.rank1
    settings.search_kind, settings.n, settings.method, settings.aspect_source = 'LATTICE', args.n, 'exact', 'SQUARE'
    rank1_addon.run(bpy.ops.rank1.search, SCRIPT)
    g = tuple(int(v) for v in settings.result_g.split(","))
    mmd = added_object(bpy.ops.rank1.add_point_set, kind='LATTICE', generator='CUSTOM', n=args.n, g=g,
                       width=2.0, location=(-1.15, 0.0, 0.0))
    points_as_spheres(mmd, 0.025, dark)

    # Right: search a lattice sequence, add its first base^m points with cells.
    settings.search_kind, settings.base, settings.m_min, settings.m_max = 'SEQUENCE', args.base, 1, args.m
    settings.sequence_method, settings.k = 'restricted', 6
    rank1_addon.run(bpy.ops.rank1.search, SCRIPT)
    g = tuple(int(v) for v in settings.result_g.split(","))
    count = args.base ** args.m
    cells = added_object(bpy.ops.rank1.add_point_set, kind='SEQUENCE', count=count, base=args.base, g=g,
                         width=2.0, cells=True, location=(1.15, 0.0, 0.0))
    cells.data.materials.append(emission_material("Rank-1 Cells", index_count=count))
    dots = added_object(bpy.ops.rank1.add_point_set, kind='SEQUENCE', count=count, base=args.base, g=g,
                        width=2.0, location=(1.15, 0.0, 0.01))
    points_as_spheres(dots, 0.02, dark)

    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    camera.data.type, camera.data.ortho_scale = 'ORTHO', 4.8
    camera.location = (0.0, 0.0, 5.0)
    scene.camera = camera
    scene.world = bpy.data.worlds.new("White")
    if scene.world.node_tree is None:        # Blender < 5 makes world nodes on request
        scene.world.use_nodes = True
    background = next(node for node in scene.world.node_tree.nodes if node.type == 'BACKGROUND')
    background.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    scene.render.engine = 'CYCLES'
    scene.cycles.device, scene.cycles.samples = 'CPU', args.samples
    scene.cycles.use_denoising = False
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = 960, 480, 100
    scene.view_settings.view_transform = 'Standard'
    return settings.result_g, count


def main():
    args = script_args(sys.argv)
    rank1_addon.ensure_addon()
    fileio = rank1_addon.check_outputs(SCRIPT, args.overwrite, out=args.out, render=args.render)
    sequence_g, count = build(args)
    with fileio.atomic_output(args.out, args.overwrite, parameter="--out") as tmp:
        os.remove(tmp)        # else Blender keeps the empty placeholder as a .blend1 backup
        bpy.ops.wm.save_as_mainfile(filepath=tmp, copy=True)
    print(f"wrote {args.out}: MMD lattice n = {args.n}, sequence base {args.base} g = ({sequence_g}), {count} cells")
    if args.render:
        scene = bpy.context.scene
        with fileio.atomic_output(args.render, args.overwrite, parameter="--render") as tmp:
            scene.render.filepath = tmp
            scene.render.image_settings.file_format = 'PNG'
            bpy.ops.render.render(write_still=True)
        print(f"wrote {args.render}")


if __name__ == "__main__":
    main()
