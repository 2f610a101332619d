"""Blender checks for Rank-1 Scatter and its node groups (run by test_scatter_blender.py).

    python tests/scatter_blender_checks.py                    (bpy module)
    blender -b --factory-startup --python tests/scatter_blender_checks.py

Every check reads the result back from Blender (attributes, the evaluated
depsgraph) and compares it with an independent computation: Python-integer
lattice numerators and point-to-triangle distances on the source mesh.
"""
import os
import sys
import types

import bpy
import numpy as np

import rank1_lattice
from rank1_lattice.blender import geometry_nodes, scatter_io, scatter_ops

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_standin as standin  # noqa: E402


def check(condition, what):
    if not condition:
        raise AssertionError(what)
    print("ok:", what)


def attribute(data, name, width=1):
    layer = data.attributes[name]
    count = len(layer.data)
    values = np.empty(count * width, dtype=np.int32 if layer.data_type == 'INT' else np.float32)
    layer.data.foreach_get("vector" if width > 1 else "value", values)
    return values.reshape(count, width) if width > 1 else values


def source_triangles(obj):
    """Corner positions (T, 3, 3) and polygon of each loop triangle of the evaluated mesh."""
    evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    mesh = evaluated.to_mesh()
    mesh.calc_loop_triangles()
    co = np.array([v.co[:] for v in mesh.vertices])
    tris = np.array([t.vertices[:] for t in mesh.loop_triangles])
    faces = np.array([t.polygon_index for t in mesh.loop_triangles])
    evaluated.to_mesh_clear()
    return co[tris], faces


def distance_to_triangles(points, corners):
    """Distance of each point to the nearest of the given triangles (brute force, per point)."""
    best = np.full(len(points), np.inf)
    for a, b, c in corners:
        ab, ac = b - a, c - a
        normal = np.cross(ab, ac)
        normal /= np.linalg.norm(normal)
        d = points - a
        plane = d @ normal
        q = d - plane[:, None] * normal
        # Barycentrics of the projection; inside -> the plane distance, else the edges.
        m = np.array([[ab @ ab, ab @ ac], [ab @ ac, ac @ ac]])
        uv = np.linalg.solve(m, np.stack([q @ ab, q @ ac]))
        inside = (uv[0] >= -1e-6) & (uv[1] >= -1e-6) & (uv.sum(0) <= 1 + 1e-6)
        best = np.where(inside, np.minimum(best, np.abs(plane)), best)
    return best


def check_scatter_on_sphere():
    bpy.ops.mesh.primitive_uv_sphere_add(segments=24, ring_count=12, radius=1.5)
    sphere = bpy.context.active_object
    before = len(bpy.data.objects)
    check(bpy.ops.rank1.scatter(count=2000, placement='UV', normals='SMOOTH') == {'FINISHED'}, "scatter operator runs")
    obj = bpy.context.active_object
    check(len(bpy.data.objects) == before + 1 and obj is not sphere, "one new object, made active")
    data = obj.data
    kind = 'POINTCLOUD' if scatter_io.point_clouds_available() else 'MESH'
    check(obj.type == kind, f"output is a {kind.lower()} (point clouds sizable from Python: {kind == 'POINTCLOUD'})")
    settings = eval(obj["rank1_scatter"])
    n, g = settings["count"], tuple(settings["g"])
    check(settings["searched"] and (n, g) == (2000, rank1_lattice.search(2000, aspect=tuple(settings["aspect"])).g),
          f"the exact MMD lattice for n = 2000 in the UV map's aspect {settings['aspect']}: g = {g}")
    position = attribute(data, "position", 3).astype(np.float64)
    index, rank = attribute(data, "index"), attribute(data, "rank")
    uv, normal, face = attribute(data, "uv", 2), attribute(data, "normal", 3), attribute(data, "face_index")
    check(0 < len(index) <= n and np.all(np.diff(index) > 0), f"{len(index)} of {n} points kept, in lattice order")
    i = index.astype(np.int64)
    expected = np.stack([(i * g[0]) % n, (i * g[1]) % n], 1)
    check(np.array_equal(np.round(uv.astype(np.float64) * n).astype(np.int64), expected),
          "uv is the lattice point (i·g mod n)/n of the index, exactly (integers)")
    check(np.allclose(rank, i / n, atol=1e-6), "rank = index / count")
    check(np.allclose(np.linalg.norm(normal, axis=1), 1, atol=1e-5), "normals are unit")
    corners, faces = source_triangles(sphere)
    check(face.min() >= 0 and face.max() < len(sphere.data.polygons), "face_index names a source polygon")
    worst = 0.0
    for f in np.unique(face):
        sel = face == f
        worst = max(worst, distance_to_triangles(position[sel], corners[faces == f]).max())
    check(worst < 1e-5, f"every point lies on its face (largest distance {worst:.2e})")
    check(np.allclose(np.array(obj.matrix_world), np.array(sphere.matrix_world)), "the object has the source's transform")
    return sphere, obj


def check_area_and_errors():
    bpy.ops.mesh.primitive_plane_add(size=2, location=(5, 0, 0))
    plane = bpy.context.active_object
    plane.data.uv_layers.remove(plane.data.uv_layers[0])
    plane.data.update()
    before = len(bpy.data.objects)
    try:
        bpy.ops.rank1.scatter(count=100, placement='UV')
        failed = ""
    except RuntimeError as error:
        failed = str(error)
    check("no UV map" in failed and len(bpy.data.objects) == before, f"no UV map: one clear error, nothing added ({failed.strip()})")
    bpy.context.view_layer.objects.active = plane
    check(bpy.ops.rank1.scatter(count=729, placement='AREA', kind='SEQUENCE', base=3) == {'FINISHED'}, "area placement of a sequence")
    data = bpy.context.active_object.data
    position = attribute(data, "position", 3)
    check(len(position) == 729 and np.abs(position[:, 2]).max() < 1e-6 and np.abs(position[:, :2]).max() <= 1 + 1e-6,
          "every sequence point on the plane")
    counts = np.histogram2d(position[:, 0], position[:, 1], bins=3, range=[[-1, 1], [-1, 1]])[0]
    check(counts.min() >= 0.7 * 729 / 9, f"area placement covers the plane evenly (cells {counts.min():.0f}..{counts.max():.0f})")
    bpy.ops.object.empty_add()
    try:
        scatter_ops.scatter_object(bpy.context, bpy.context.active_object, 10)
        failed = ""
    except rank1_lattice.errors.ParameterError as error:
        failed = str(error)
    check("not a mesh" in failed, f"not a mesh: {failed}")
    bpy.context.view_layer.objects.active = plane
    before = len(bpy.data.objects)
    for count in (0, -5):
        try:
            bpy.ops.rank1.scatter(count=count, placement='AREA')
            failed = ""
        except RuntimeError as error:
            failed = str(error)
        check(f"Count must be an integer in 1..2147483647, got {count}" in failed and len(bpy.data.objects) == before,
              f"Count {count} is an error naming the range, not a clamp ({failed.strip()})")
    for arguments, name in (({"count": "1000"}, "count"), ({"count": 10, "placement": 3}, "placement"),
                            ({"count": 10, "repeat": 1.5}, "repeat"), ({"count": 10, "g": "1,2"}, "g"),
                            ({"count": 10, "instances": "yes"}, "instances"), ({"count": 10, "exact": 1}, "exact")):
        try:
            scatter_ops.scatter_object(bpy.context, plane, **arguments)
            failed = ""
        except rank1_lattice.errors.ParameterError as error:
            failed = str(error)
        check(failed.startswith(name) and "\n" not in failed and len(bpy.data.objects) == before,
              f"wrong type: one line naming {name} ({failed})")
    # above the disk sets' count the even spread tiles a lattice; a sequence there is refused
    large = rank1_lattice.scatter.MAX_DISK_COUNT + 50_000
    check(bpy.ops.rank1.scatter(count=large, placement='AREA', spread='EVEN') == {'FINISHED'}, "tiled even spread runs")
    position = attribute(bpy.context.active_object.data, "position", 3)
    check(len(position) == large and np.abs(position[:, 2]).max() < 1e-6 and np.abs(position[:, :2]).max() <= 1 + 1e-6,
          f"the tiled even spread places exactly {large} points on the plane")
    bpy.context.view_layer.objects.active = plane
    before = len(bpy.data.objects)
    try:
        bpy.ops.rank1.scatter(count=large, placement='AREA', spread='EVEN', kind='SEQUENCE')
        failed = ""
    except RuntimeError as error:
        failed = str(error)
    check("sequence places 1..200000 points" in failed and "Type Lattice" in failed and len(bpy.data.objects) == before,
          f"an even sequence above 200,000 points: one clear error ({failed.strip()})")
    obj, _, points = scatter_ops.scatter_object(bpy.context, plane, 300, placement="AREA")
    summary = scatter_ops.placed_summary(points)
    check(points.count == points.requested == 300 and summary == "placed 300 of 300 requested", summary)
    check('UNDO' in scatter_ops.RANK1_OT_scatter.bl_options and 'REGISTER' in scatter_ops.RANK1_OT_scatter.bl_options,
          "scatter is one undo step with a redo panel (REGISTER, UNDO)")


def instance_matrices(obj):
    """World matrices (K, 4, 4) of the instances `obj` makes, from the evaluated depsgraph."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    found = [np.array(i.matrix_world) for i in depsgraph.object_instances
             if i.is_instance and i.parent is not None and i.parent.original == obj]
    return np.array(found, dtype=np.float64).reshape(-1, 4, 4)


def instance_positions(obj):
    return instance_matrices(obj)[:, :3, 3].astype(np.float32)


def check_instances(sphere, points_obj):
    bpy.ops.mesh.primitive_cube_add(size=0.05, location=(0, 0, 10))
    cube = bpy.context.active_object
    modifier = geometry_nodes.add_instances_modifier(points_obj, sphere, cube)
    rank = attribute(points_obj.data, "rank")
    position = attribute(points_obj.data, "position", 3)
    seen = {}
    for density in (1.0, 0.5, 0.25):
        geometry_nodes.set_modifier_inputs(modifier, Density=density)
        seen[density] = instance_positions(points_obj)
        check(len(seen[density]) == int((rank < density).sum()), f"density {density}: instances where rank < density ({len(seen[density])})")
    check(np.allclose(seen[0.5], position[rank < 0.5], atol=1e-6) and np.allclose(seen[0.25], position[rank < 0.25], atol=1e-6),
          "thinning keeps the remaining instances exactly where they were")
    # Aligned to the normal: each instance's Z axis is the point's normal (no jitter yet).
    geometry_nodes.set_modifier_inputs(modifier, Density=1.0)
    z_axes = instance_matrices(points_obj)[:, :3, 2]
    z_axes /= np.linalg.norm(z_axes, axis=1, keepdims=True)
    normal = attribute(points_obj.data, "normal", 3)
    check(np.allclose(z_axes, normal, atol=1e-4), "instances are aligned to the normal attribute")
    # Jitter is seeded by index: the instances that stay keep their rotation and scale.
    geometry_nodes.set_modifier_inputs(modifier, **{"Scale Jitter": 0.5, "Rotation Jitter": 3.0, "Seed": 7})
    full = instance_matrices(points_obj)
    geometry_nodes.set_modifier_inputs(modifier, Density=0.5)
    half = instance_matrices(points_obj)
    scales = np.linalg.norm(full[:, :3, 0], axis=1)
    check(scales.std() > 0.01 and np.allclose(half, full[rank < 0.5], atol=1e-6),
          f"scale/rotation jitter varies (scale {scales.min():.3f}..{scales.max():.3f}) and is unchanged by thinning")
    geometry_nodes.set_modifier_inputs(modifier, **{"Scale Jitter": 0.0, "Rotation Jitter": 0.0, "Seed": 0})
    # Density from an image read at the point's uv: black for u < 0.5, white beyond.
    image = bpy.data.images.new("density", 64, 4, float_buffer=True)
    pixels = np.ones((4, 64, 4), np.float32)
    pixels[:, :32, :3] = 0.0
    image.pixels.foreach_set(pixels.ravel())
    image.update()
    geometry_nodes.set_modifier_inputs(modifier, **{"Density": 1.0, "Density Image": image, "Use Density Image": True})
    kept = instance_positions(points_obj)
    u = attribute(points_obj.data, "uv", 2)[:, 0]
    chosen = np.zeros(len(position), dtype=bool)
    chosen[[int(np.argmin(np.abs(position - p).max(axis=1))) for p in kept]] = True
    # Away from the pixels that blend black and white (the middle, and the seam where the image repeats).
    white, black = (u > 0.52) & (u < 0.98), (u > 0.02) & (u < 0.48)
    check(chosen[white].all() and not chosen[black].any(),
          f"image density keeps the white half of the UV square ({chosen.sum()} instances, {white.sum()} clearly white)")
    geometry_nodes.set_modifier_inputs(modifier, **{"Use Density Image": False})
    # Density from a vertex group on the source: weight 1 for z > 0, 0 below.
    group = sphere.vertex_groups.new(name="top")
    group.add([v.index for v in sphere.data.vertices if v.co.z > 1e-6], 1.0, 'REPLACE')
    geometry_nodes.set_modifier_inputs(modifier, Density=1.0, **{"Density Attribute": "top"})
    kept = instance_positions(points_obj)
    check(len(kept) > 0 and kept[:, 2].min() > -0.2 and len(kept) < len(position),
          f"vertex-group density keeps the top ({len(kept)} of {len(position)}, lowest z {kept[:, 2].min():.2f})")


def evaluated_pointcloud(obj):
    """(holder, the point cloud obj's nodes make): Object.evaluated_geometry() where it exists
    (Blender 4.4+), else the depsgraph's instance of that geometry component (4.2)."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    evaluated = obj.evaluated_get(depsgraph)
    if hasattr(evaluated, "evaluated_geometry"):
        geometry = evaluated.evaluated_geometry()
        return geometry, geometry.pointcloud
    for instance in depsgraph.object_instances:
        if instance.object.type == 'POINTCLOUD' and instance.parent is not None and instance.parent.original == obj:
            return depsgraph, instance.object.data
    return depsgraph, None


def check_lattice_points_nodes():
    for n, g in ((1, (0, 0)), (1000, (977, 445)), (4093, (1, 1527)), (65521, (65520, 12345)), (65536, (40503, 1))):
        obj = geometry_nodes.add_lattice_points_object(bpy.context, n, g)
        geometry, cloud = evaluated_pointcloud(obj)     # cloud is valid while `geometry` lives
        i = np.arange(n, dtype=np.int64)
        x, y = attribute(cloud, "lattice_x"), attribute(cloud, "lattice_y")
        exact = np.array_equal(x, (i * g[0]) % n) and np.array_equal(y, (i * g[1]) % n)
        position = attribute(cloud, "position", 3)
        # centred as the Point Set: the core's points less one half, in float32 as the nodes compute
        centred = rank1_lattice.points(n, g).astype(np.float32) - np.float32(0.5)
        same = np.array_equal(position[:, :2], centred)
        check(exact and same, f"Rank-1 Lattice Points nodes n={n} g={g}: numerators exact, positions = core - 1/2 (float32)")
        check(obj.name.split(".")[0] == geometry_nodes.LATTICE_POINTS,
              f"the node object's name states no n (a live input): {obj.name}")
    geometry_nodes.set_modifier_inputs(obj.modifiers[0], n=4, g1=(1 << 24) + 1)
    geometry, cloud = evaluated_pointcloud(obj)
    check(cloud is None or len(cloud.points) == 0, "g beyond 2^24 gives no points (refused)")
    try:
        geometry_nodes.check_node_lattice(70000, (1, 3))
        failed = ""
    except rank1_lattice.errors.ParameterError as error:
        failed = str(error)
    check("1..65536" in failed, f"n beyond 2^16: {failed}")
    before = len(bpy.data.objects)
    for g in ((2, 2), (0, 0)):
        try:
            bpy.ops.rank1.add_lattice_points(n=4, g=g)
            failed = ""
        except RuntimeError as error:
            failed = str(error)
        check("gcd" in failed and len(bpy.data.objects) == before, f"nodes refuse g = {g} for n = 4 ({failed.strip()})")


def modal_scatter(source, count):
    """Rank-1 Scatter as from the menu (invoke in a window): the even Area spread of `count`."""
    op = standin.operator_standin(scatter_ops.RANK1_OT_scatter)()
    settings = dict(placement='AREA', spread='EVEN', kind='LATTICE', count=count, generator='MMD', g=(1, 1),
                    base=2, uv_map="", domain='UNIT', repeat=1, normals='FACE', instances=False, exact=False)
    for name, value in settings.items():
        setattr(op, name, value)
    op.properties = types.SimpleNamespace(is_property_set=lambda name: True)     # as set by the caller
    context = standin.window_context(active_object=source, mode='OBJECT', view_layer=bpy.context.view_layer,
                                     selected_objects=list(bpy.context.selected_objects))
    return op, context


def check_modal_even_spread(sphere):
    """The even Area spread runs in a worker thread under ModalWorker: Esc adds nothing; run
    to the end it adds the points, and its progress only moves forward."""
    before = set(bpy.data.objects)
    op, context = modal_scatter(sphere, 20000)
    check(op.invoke(context, None) == {'RUNNING_MODAL'}, "the even spread runs modal from a window")
    status = standin.run_modal(op, context, cancel_when=lambda op: op.job.fraction >= 0.25)
    check(status == {'CANCELLED'} and set(bpy.data.objects) == before,
          f"Esc while spreading adds nothing ({status}, {op.reports})")
    check(context.window_manager.removed == context.window_manager.timers and not op.is_running(),
          "a cancelled scatter removes its timer and its job")

    op, context = modal_scatter(sphere, 3000)
    check(op.invoke(context, None) == {'RUNNING_MODAL'}, "the even spread starts again")
    status = standin.run_modal(op, context)
    added = set(bpy.data.objects) - before
    points = len(attribute(next(iter(added)).data, "index")) if len(added) == 1 else None
    check(status == {'FINISHED'} and points == 3000, f"run to the end it adds 3000 points ({status}, {points})")
    fractions = [value for value in context.window_manager.progress if isinstance(value, float)]
    check(fractions == sorted(fractions) and fractions[-1] > 0, f"the progress only moves forward: {fractions}")
    texts = [text for text in context.workspace.status_texts if text]
    check(texts and all(text.startswith(("Searching", "Spreading")) for text in texts), f"status bar: {texts[-3:]}")
    bpy.data.objects.remove(next(iter(added)))


def main():
    """Every check, with the add-on registered; it stays registered (a driver that runs
    these among other checks, tests/arm64/blender_checks.py, goes on using it)."""
    rank1_lattice.register()
    sphere, points_obj = check_scatter_on_sphere()
    check_area_and_errors()
    check_instances(sphere, points_obj)
    check_lattice_points_nodes()
    check_modal_even_spread(sphere)


if __name__ == "__main__":
    try:
        main()
    finally:
        # The bpy 4.2.23 module crashes (SIGSEGV) at exit while any Python operator class is
        # still registered (docs/platforms.md): this process exits next, so unregister, also
        # after a failed check (its traceback and exit status 1 then, not a crash).
        rank1_lattice.unregister()
    print("ALL SCATTER CHECKS PASSED")
