"""Rank-1 scatter against Blender's Distribute Points on Faces (Random, Poisson Disk).

    python bench/scatter_bench.py --out bench/results [--count 4096] [--big-count 1000000]

Needs the bpy module (or `blender -b --python bench/scatter_bench.py -- ...`).
Four meshes: a plane, a UV sphere, a box with the cube's UV cross stretched
2 × 1 × 0.5 (seams, stretched UVs), and Suzanne without UVs (Area placement).
At the same count, in 3D on the surface: minimum and nearest-neighbour
distances (relative to the hexagonal spacing sqrt(2A / (√3 N))), density
uniformity over patches of about 16 expected points (coefficient of
variation of count / expected, and the share of empty patches), and how
many points move when the density goes from 1 to 0.5.  Then the time of
1,000,000 points on a 100,000-face mesh, against Blender's Random at the
same count in the same run, and a Cycles picture of the three on one mesh.
Writes scatter.md, scatter.json and scatter.png into --out.
"""
import argparse
import json
import math
import os
import sys
import time

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from rank1_lattice import scatter  # noqa: E402
from rank1_lattice.blender import scatter_io, scatter_ops  # noqa: E402

PATCH_POINTS = 16


# ------------------------------------------------------------------ scenes
def make_meshes():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    meshes = {}
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=33, y_subdivisions=33, size=2)
    meshes["plane"] = (bpy.context.active_object, "UV")
    bpy.ops.mesh.primitive_uv_sphere_add(segments=64, ring_count=32, radius=1, location=(4, 0, 0))
    meshes["uv sphere"] = (bpy.context.active_object, "UV")
    bpy.ops.mesh.primitive_cube_add(size=1, location=(8, 0, 0))
    box = bpy.context.active_object
    box.scale = (2.0, 1.0, 0.5)
    bpy.ops.object.transform_apply(scale=True)
    subdivide(box, 4)
    meshes["stretched box"] = (box, "UV")
    bpy.ops.mesh.primitive_monkey_add(location=(12, 0, 0))
    monkey = bpy.context.active_object
    while monkey.data.uv_layers:
        monkey.data.uv_layers.remove(monkey.data.uv_layers[0])
    subdivide(monkey, 1)
    meshes["suzanne (no UVs)"] = (monkey, "AREA")
    return meshes


def subdivide(obj, cuts):
    modifier = obj.modifiers.new("subdivide", 'SUBSURF')
    modifier.subdivision_type, modifier.levels = 'SIMPLE', cuts
    bpy.context.view_layer.objects.active = obj
    bpy.ops.object.modifier_apply(modifier=modifier.name)


def triangles(obj):
    surface, _ = scatter_io.read_surface(obj, bpy.context.evaluated_depsgraph_get(), use_uv=False)
    return surface


def blender_points(obj, mode, count_or_density, distance=0.0, density_factor=1.0, seed=0):
    """Evaluate Distribute Points on Faces on a copy of obj; (N, 3) object-space positions."""
    tree = bpy.data.node_groups.new("distribute", 'GeometryNodeTree')
    tree.interface.new_socket(name="Geometry", in_out='INPUT', socket_type='NodeSocketGeometry')
    tree.interface.new_socket(name="Geometry", in_out='OUTPUT', socket_type='NodeSocketGeometry')
    given, out = tree.nodes.new('NodeGroupInput'), tree.nodes.new('NodeGroupOutput')
    node = tree.nodes.new('GeometryNodeDistributePointsOnFaces')
    node.distribute_method = mode
    tree.links.new(given.outputs[0], node.inputs["Mesh"])
    tree.links.new(node.outputs["Points"], out.inputs[0])
    if mode == 'RANDOM':
        node.inputs["Density"].default_value = count_or_density
    else:
        node.inputs["Density Max"].default_value = count_or_density
        node.inputs["Distance Min"].default_value = distance
        node.inputs["Density Factor"].default_value = density_factor
    node.inputs["Seed"].default_value = seed
    holder = bpy.data.objects.new("distribute", obj.data)
    bpy.context.scene.collection.objects.link(holder)
    modifier = holder.modifiers.new("distribute", 'NODES')
    modifier.node_group = tree
    try:
        start = time.perf_counter()
        geometry = holder.evaluated_get(bpy.context.evaluated_depsgraph_get()).evaluated_geometry()
        cloud = geometry.pointcloud
        count = len(cloud.points) if cloud is not None else 0
        positions = np.empty(count * 3, np.float32)
        if count:
            cloud.attributes["position"].data.foreach_get("vector", positions)
        seconds = time.perf_counter() - start
    finally:
        bpy.data.objects.remove(holder)
        bpy.data.node_groups.remove(tree)
    return positions.reshape(-1, 3).astype(np.float64), seconds


def poisson_points(obj, count, area, density_factor=1.0):
    """Poisson Disk with Distance Min chosen (bisection) so that about `count` points come out."""
    low, high = 0.0, 2.0 * math.sqrt(2 * area / (math.sqrt(3) * count))
    density_max = 20.0 * count / area
    best = None
    for _ in range(14):
        distance = 0.5 * (low + high)
        points, _ = blender_points(obj, 'POISSON', density_max, distance)
        best = (distance, points) if best is None or abs(len(points) - count) < abs(len(best[1]) - count) else best
        if abs(len(points) - count) <= 0.01 * count:
            break
        low, high = (distance, high) if len(points) > count else (low, distance)
    distance = best[0]
    if density_factor != 1.0:
        return blender_points(obj, 'POISSON', density_max, distance, density_factor)[0], distance
    return best[1], distance


# ------------------------------------------------------------------ metrics
def nearest_distances(points):
    """Distance of each point to its nearest other point (chunked brute force)."""
    best = np.empty(len(points))
    squared = np.einsum("ij,ij->i", points, points)
    for start in range(0, len(points), 1024):
        block = points[start:start + 1024]
        d = squared[start:start + 1024, None] + squared[None, :] - 2 * block @ points.T
        d[np.arange(len(block)), np.arange(start, start + len(block))] = np.inf
        best[start:start + 1024] = np.sqrt(np.maximum(d.min(axis=1), 0))
    return best


def patches(surface, count):
    """Patch id of each triangle (voxels of the centroids, ~PATCH_POINTS expected points each) and patch areas."""
    unit, area = surface.face_normals()
    centroid = surface.corners.mean(axis=1)
    side = math.sqrt(area.sum() * PATCH_POINTS / count)
    cell = np.floor((centroid - centroid.min(axis=0)) / side).astype(np.int64)
    _, patch = np.unique(cell, axis=0, return_inverse=True)
    patch = patch.ravel()
    return patch, np.bincount(patch, weights=area)


def nearest_triangle(surface, points):
    """Index of the triangle nearest to each point (by centroid, then exact in a small neighbourhood)."""
    centroid = surface.corners.mean(axis=1)
    found = np.empty(len(points), np.int64)
    squared = np.einsum("ij,ij->i", centroid, centroid)
    for start in range(0, len(points), 512):
        block = points[start:start + 512]
        d = squared[None, :] - 2 * block @ centroid.T
        found[start:start + 512] = d.argmin(axis=1)
    return found


def quality(surface, points, count_expected):
    _, area = surface.face_normals()
    total_area = area.sum()
    spacing = math.sqrt(2 * total_area / (math.sqrt(3) * len(points)))
    nn = nearest_distances(points) / spacing
    patch, patch_area = patches(surface, len(points))
    tri = nearest_triangle(surface, points)
    counts = np.bincount(patch[tri], minlength=len(patch_area))
    expected = len(points) * patch_area / total_area
    big = expected >= 0.5 * PATCH_POINTS
    ratio = counts[big] / expected[big]
    return {"points": int(len(points)), "min_nn": float(nn.min()), "nn_p05": float(np.percentile(nn, 5)),
            "nn_mean": float(nn.mean()), "nn_cv": float(nn.std() / nn.mean()),
            "density_cv": float(ratio.std()), "empty_patches": float(np.mean(counts[big] == 0)),
            "patches": int(big.sum())}


def moved(full, half):
    """Points of the half-density set that are not (within 1e-6) points of the full set."""
    if len(half) == 0:
        return 0
    grid = {tuple(np.round(p * 1e5).astype(np.int64)) for p in full}
    return int(sum(tuple(np.round(p * 1e5).astype(np.int64)) not in grid for p in half))


# ------------------------------------------------------------------ runs
def rank1_points(obj, count, placement, sequence=False, detail=False):
    obj_out, lattice, result = scatter_ops.scatter_object(
        bpy.context, obj, count, placement, "SEQUENCE" if sequence else "LATTICE", base=2)
    positions = result.positions.copy()
    rank = result.rank.copy() if not detail else result
    data = obj_out.data
    bpy.data.objects.remove(obj_out)
    (bpy.data.pointclouds if isinstance(data, bpy.types.PointCloud) else bpy.data.meshes).remove(data)
    return positions, rank, lattice


def matched_count(obj, count, placement):
    """The lattice size whose kept points are about `count` (UV drops points outside the islands)."""
    if placement != "UV":
        return count
    _, result, _ = rank1_points(obj, count, placement, detail=True)
    return max(1, round(count * count / max(result.count, 1)))


def compare_meshes(count):
    rows = []
    for name, (obj, placement) in make_meshes().items():
        surface = triangles(obj)
        area = float(surface.face_normals()[1].sum())
        entry = {"mesh": name, "faces": len(obj.data.polygons), "area": area, "count": count}
        sets = {}
        for where in ((placement, "AREA") if placement == "UV" else ("AREA",)):
            n = matched_count(obj, count, where)
            lattice_pos, _, lattice = rank1_points(obj, n, where)
            seq_pos, seq_rank, _ = rank1_points(obj, n, where, sequence=True)
            label = "UV" if where == "UV" else "area"
            entry[f"lattice {label}"] = {"n": n, "g": list(lattice.g), "aspect": list(lattice.aspect)}
            sets[f"rank-1 lattice, {label}"] = (lattice_pos, None)
            sets[f"rank-1 sequence, {label}"] = (seq_pos, seq_pos[seq_rank < 0.5])
        random_pos, _ = blender_points(obj, 'RANDOM', count / area)
        random_half, _ = blender_points(obj, 'RANDOM', 0.5 * count / area)
        poisson_pos, distance = poisson_points(obj, count, area)
        poisson_half, _ = poisson_points(obj, count, area, density_factor=0.5)
        sets["Blender Random"] = (random_pos, random_half)
        sets["Blender Poisson Disk"] = (poisson_pos, poisson_half)
        entry["poisson_distance_min"] = distance
        # Control for the moved count: another seed moves (nearly) every point.
        entry["control_moved_other_seed"] = moved(random_pos, blender_points(obj, 'RANDOM', 0.5 * count / area, seed=1)[0])
        entry["methods"] = {}
        for method, (points, half) in sets.items():
            metrics = quality(surface, points, count)
            if half is not None:
                metrics["half"] = quality(surface, half, count // 2)
                metrics["moved_at_half"] = moved(points, half)
            entry["methods"][method] = metrics
        rows.append(entry)
        print(f"{name}: done", flush=True)
    return rows


def time_big(big_count, repeats):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.mesh.primitive_uv_sphere_add(segments=400, ring_count=250, radius=1)
    obj = bpy.context.active_object
    faces = len(obj.data.polygons)
    area = float(triangles(obj).face_normals()[1].sum())
    result = {"faces": faces, "count": big_count, "blender": bpy.app.version_string, "cpu_count": os.cpu_count(),
              "load_average_start": os.getloadavg()[0]}
    for placement in ("UV", "AREA"):
        times, cpu = [], []
        for _ in range(repeats):
            start, start_cpu = time.perf_counter(), time.process_time()
            made, lattice, points = scatter_ops.scatter_object(bpy.context, obj, big_count, placement)
            times.append(time.perf_counter() - start)
            cpu.append(time.process_time() - start_cpu)
            result[f"{placement}_points"] = points.count
            data = made.data
            bpy.data.objects.remove(made)
            (bpy.data.pointclouds if isinstance(data, bpy.types.PointCloud) else bpy.data.meshes).remove(data)
        result[f"{placement}_seconds"] = sorted(times)[len(times) // 2]
        result[f"{placement}_cpu_seconds"] = sorted(cpu)[len(cpu) // 2]
        result[f"{placement}_cpu_seconds_min"] = min(cpu)
    result["load_average"] = os.getloadavg()[0]
    # Where the time goes (UV), each part on its own: the median of `repeats` runs (CPU seconds).
    runs = []
    for _ in range(repeats):
        clock = [time.process_time()]
        surface, _ = scatter_io.read_surface(obj, bpy.context.evaluated_depsgraph_get())
        clock.append(time.process_time())
        lo, hi = scatter.uv_domain(surface, "UNIT")
        lattice = scatter.choose_lattice("LATTICE", big_count, aspect=scatter.uv_aspect(surface, lo, hi))
        clock.append(time.process_time())
        unit = lattice.points()
        clock.append(time.process_time())
        placed = scatter.scatter_uv(surface, unit)
        clock.append(time.process_time())
        data = scatter_io.new_points_data("timing", placed, 0.001)
        clock.append(time.process_time())
        (bpy.data.pointclouds if isinstance(data, bpy.types.PointCloud) else bpy.data.meshes).remove(data)
        runs.append(np.diff(clock))
    names = ("read mesh", "exact MMD search + aspect", "lattice points", "UV placement", "write object")
    parts = dict(zip(names, (float(v) for v in np.median(runs, axis=0))))
    result["UV_parts"] = parts
    random_times = [blender_points(obj, 'RANDOM', big_count / area)[1] for _ in range(repeats)]
    start_cpu = time.process_time()
    blender_points(obj, 'RANDOM', big_count / area)
    result["blender_random_cpu_seconds"] = time.process_time() - start_cpu   # includes the tree set-up, all threads
    result["blender_random_seconds"] = sorted(random_times)[len(random_times) // 2]
    return result


def render_picture(path, count):
    """The three distributions side by side (Cycles, CPU): a plane facing the camera on top,
    a UV sphere below, each at the same density of `count` points per sphere."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    dot = bpy.data.meshes.new("dot")
    import bmesh
    shape = bmesh.new()
    bmesh.ops.create_icosphere(shape, subdivisions=1, radius=1.0)
    shape.to_mesh(dot)
    shape.free()
    white = bpy.data.materials.new("white")
    dark = bpy.data.materials.new("dark")
    if dark.node_tree is None:
        dark.use_nodes = True          # Blender before 5.0 starts without nodes
    dark.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (0.9, 0.35, 0.05, 1)
    dot.materials.append(dark)
    density = count / (4 * math.pi)
    for row, (shape_name, z) in enumerate((("plane", 1.3), ("sphere", -1.3))):
        for k, method in enumerate(("rank-1", "Random", "Poisson Disk")):
            location = (2.4 * k, 0, z)
            if shape_name == "plane":
                bpy.ops.mesh.primitive_grid_add(x_subdivisions=16, y_subdivisions=16, size=2, location=location,
                                                rotation=(math.pi / 2, 0, 0))
                area = 4.0
            else:
                bpy.ops.mesh.primitive_uv_sphere_add(segments=64, ring_count=32, radius=1, location=location)
                bpy.ops.object.shade_smooth()
                area = 4 * math.pi
            surface_obj = bpy.context.active_object
            surface_obj.data.materials.append(white)
            n = round(density * area)
            if k == 0:
                points, _, _ = rank1_points(surface_obj, n, "UV")
            elif k == 1:
                points, _ = blender_points(surface_obj, 'RANDOM', density)
            else:
                points, _ = poisson_points(surface_obj, n, area)
            # Object-space points to world space (the source's transform).
            matrix = np.array(surface_obj.matrix_world)
            world = points @ matrix[:3, :3].T + matrix[:3, 3]
            mesh = bpy.data.meshes.new(f"{method} {shape_name}")
            mesh.vertices.add(len(world))
            mesh.vertices.foreach_set("co", world.astype(np.float32).ravel())
            holder = bpy.data.objects.new(mesh.name, mesh)
            scene.collection.objects.link(holder)
            holder.instance_type = 'VERTS'
            marker = bpy.data.objects.new(f"dot {mesh.name}", dot)
            marker.scale = (0.22 * math.sqrt(2 / (math.sqrt(3) * density)),) * 3
            marker.parent = holder
            scene.collection.objects.link(marker)
    camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    camera.data.type = 'ORTHO'
    camera.data.ortho_scale = 7.4
    camera.location = (2.4, -10, 0)
    camera.rotation_euler = (math.pi / 2, 0, 0)
    scene.collection.objects.link(camera)
    scene.camera = camera
    sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", 'SUN'))
    sun.rotation_euler = (math.radians(60), math.radians(15), math.radians(-25))
    scene.collection.objects.link(sun)
    scene.world = bpy.data.worlds.new("world")
    scene.world.color = (0.6, 0.6, 0.65)
    scene.render.engine = 'CYCLES'
    scene.cycles.device = 'CPU'
    scene.cycles.samples = 16
    scene.cycles.use_denoising = False
    scene.render.resolution_x, scene.render.resolution_y = 960, 700
    scene.render.filepath = path
    scene.render.image_settings.file_format = 'PNG'
    bpy.ops.render.render(write_still=True)


# ------------------------------------------------------------------ report
def markdown(rows, timing, count, picture):
    lines = [f"# Rank-1 scatter against Blender's Distribute Points on Faces", "",
             f"Blender {bpy.app.version_string} (bpy module), {os.cpu_count()} CPUs; produced by "
             f"`bench/scatter_bench.py` (`make bench`). Count {count} on every mesh; Random and Poisson Disk "
             "are Distribute Points on Faces evaluated in a Geometry Nodes tree (Poisson's Distance Min "
             "bisected to give the same count, Density Max 20× the mean density).", "",
             "Distances are in 3D and relative to the hexagonal spacing sqrt(2A/(√3N)) (1.0 is a perfect "
             "hexagonal packing). min NN: the smallest nearest-neighbour distance; NN p05/mean/CV: its 5th "
             "percentile, mean and coefficient of variation. density CV: spread of count/expected over "
             f"patches of about {PATCH_POINTS} expected points (voxels of the face centroids); empty: share "
             "of patches with no point. At density 0.5: the half-density set (rank < 0.5 for rank-1, "
             "Density × 0.5 for Random, Density Factor × 0.5 for Poisson Disk): its size, how many of its points are "
             "not points of the full set (moved), and its min NN and NN CV relative to its own spacing. "
             "UV placements use the lattice size whose kept points match the count.", ""]
    for row in rows:
        lattices = "; ".join(f"{key}: n = {v['n']}, g = {tuple(v['g'])}, aspect {v['aspect'][0]}:{v['aspect'][1]}"
                             for key, v in row.items() if key.startswith("lattice "))
        lines += [f"## {row['mesh']} ({row['faces']} faces, area {row['area']:.3g})", "", lattices + ".", "",
                  "| method | points | min NN | NN p05 | NN mean | NN CV | density CV | empty | "
                  "at density 0.5: points, moved, min NN, NN CV |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for method, m in row["methods"].items():
            half = m.get("half")
            at_half = (f"{half['points']}, {m['moved_at_half']} moved, {half['min_nn']:.3f}, {half['nn_cv']:.3f}"
                       if half else "—")
            lines.append(f"| {method} | {m['points']} | {m['min_nn']:.3f} | {m['nn_p05']:.3f} | {m['nn_mean']:.3f} | "
                         f"{m['nn_cv']:.3f} | {m['density_cv']:.3f} | {m['empty_patches']:.3f} | {at_half} |")
        lines += ["", f"Control for 'moved': Blender Random at half density with another seed moves "
                      f"{row['control_moved_other_seed']} points.", ""]
    t = timing
    lines += ["## Time: 1,000,000 points on a 100,000-face mesh", "",
              f"UV sphere with {t['faces']} faces; median of the runs; `scatter_object` end to end "
              "(read the evaluated mesh, exact MMD search for the count and aspect, place, write the object "
              "with its five attributes). Baseline measured in the same run: Blender's Random at the same "
              "count on the same mesh (evaluation only).", "",
              f"Load average (1 minute) at the start and after the runs: {t['load_average_start']:.1f} and "
              f"{t['load_average']:.1f} on {t['cpu_count']} CPUs (a shared machine: "
              "wall times include waiting; CPU seconds are this process's own, all threads).", "",
              "| what | wall seconds (median) | CPU seconds (median, min) | wall vs Blender Random |", "|---|---|---|---|",
              f"| Rank-1 Scatter, UV ({t['UV_points']} points kept) | {t['UV_seconds']:.3f} | "
              f"{t['UV_cpu_seconds']:.3f}, {t['UV_cpu_seconds_min']:.3f} | {t['UV_seconds'] / t['blender_random_seconds']:.2f}× |",
              f"| Rank-1 Scatter, Area ({t['AREA_points']} points) | {t['AREA_seconds']:.3f} | "
              f"{t['AREA_cpu_seconds']:.3f}, {t['AREA_cpu_seconds_min']:.3f} | {t['AREA_seconds'] / t['blender_random_seconds']:.2f}× |",
              f"| Blender Random ({t['count']} expected) | {t['blender_random_seconds']:.3f} | "
              f"{t['blender_random_cpu_seconds']:.3f} | 1.00× |", "",
              "UV run by part (CPU seconds, median of the runs): "
              + ", ".join(f"{k} {v:.3f} s" for k, v in t["UV_parts"].items()) + ".", ""]
    if picture:
        lines += ["## Picture", "", f"![rank-1, Random, Poisson Disk]({os.path.basename(picture)})", "",
                  "Left to right: rank-1 lattice (UV placement, exact MMD lattice), Blender Random, Blender "
                  "Poisson Disk, at the same density on a plane (top) and a UV sphere (bottom; its UV map "
                  "crowds the poles, so the UV placement does too). Cycles, 16 samples.", ""]
    return "\n".join(lines)


def main(argv):
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", required=True)
    parser.add_argument("--count", type=int, default=4096)
    parser.add_argument("--big-count", type=int, default=1_000_000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--picture-count", type=int, default=1500)
    parser.add_argument("--no-picture", action="store_true")
    args = parser.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    rows = compare_meshes(args.count)
    timing = time_big(args.big_count, args.repeats)
    print("timing done", flush=True)
    picture = None
    if not args.no_picture:
        picture = os.path.join(os.path.abspath(args.out), "scatter.png")
        render_picture(picture, args.picture_count)
    with open(os.path.join(args.out, "scatter.json"), "w") as stream:
        json.dump({"count": args.count, "meshes": rows, "timing": timing}, stream, indent=1)
    with open(os.path.join(args.out, "scatter.md"), "w") as stream:
        stream.write(markdown(rows, timing, args.count, picture))
    print(f"wrote {os.path.join(args.out, 'scatter.md')}")


if __name__ == "__main__":
    main(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:])
