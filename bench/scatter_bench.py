"""Rank-1 scatter against Blender's Distribute Points on Faces (Random, Poisson Disk).

    python bench/scatter_bench.py --out bench/results [--counts 1000,4000,10000] [--big-count 1000000]

Needs the bpy module (or `blender -b --python bench/scatter_bench.py -- ...`).
Two mesh sets.  The tuning set is the four bundled meshes the placements
were developed on (a plane, a UV sphere, a box with the cube's UV cross
stretched 2 × 1 × 0.5, Suzanne without UVs).  The held-out set is six
meshes whose shapes and sizes are drawn from HELD_OUT_SEED, which nobody
tunes on: a Smart-UV head, a torus, a Smart-UV icosphere, a displaced
plane, a default cube and a cylinder without UVs.  For every mesh and
count, each method (rank-1 UV lattice and sequence with Exact Count, rank-1
Area lattice and sequence with the even spread, its first half, the direct
Area lattice, Blender Random and Poisson Disk at the same count) gets, in
3D: min NN / mean NN, NN CV, the per-area chi-square over equal-area bins
(Σ (c − e)² / e over the bins, divided by the bins: 1 for independent
uniform points), the largest distance to the surface, the count and the
seconds.  Then the targets of issue 20 against Poisson Disk; the even
spread above the disk sets' count (the tiled lattice, at --large-count) on
every mesh of both sets against Poisson Disk there; the time of 1,000,000
points on a 100,000-face mesh beside Blender's Random in the same run, with
the even spread's quality there; and a Cycles picture.  Writes scatter.md,
scatter.json and scatter.png.
"""
import argparse
import json
import math
import os
import random
import sys
import time

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from rank1_lattice import core, scatter  # noqa: E402
from rank1_lattice.blender import scatter_io, scatter_ops, startup_data  # noqa: E402
from rank1_lattice.scatter.pairs import close_pairs  # noqa: E402

BIN_POINTS = 20              # expected points per equal-area bin of the chi-square
HELD_OUT_SEED = 730141       # drawn once; never changed to improve a result


# ------------------------------------------------------------------ scenes
def make_meshes():
    startup_data.clear(bpy)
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


def smart_uv(obj, angle):
    bpy.context.view_layer.objects.active = obj
    bpy.ops.object.mode_set(mode='EDIT')
    bpy.ops.mesh.select_all(action='SELECT')
    bpy.ops.uv.smart_project(angle_limit=math.radians(angle), island_margin=0.01)
    bpy.ops.object.mode_set(mode='OBJECT')


def held_out_meshes():
    """Six meshes drawn from HELD_OUT_SEED (see the module text): name -> (object, placement)."""
    draw = random.Random(HELD_OUT_SEED)
    startup_data.clear(bpy)
    meshes = {}
    bpy.ops.mesh.primitive_monkey_add(size=draw.uniform(1, 3))
    head = bpy.context.active_object
    subdivide(head, 1, 'CATMULL_CLARK')
    smart_uv(head, draw.uniform(55, 75))
    meshes["head (Smart UV)"] = (head, "UV")
    bpy.ops.mesh.primitive_torus_add(major_segments=draw.randrange(48, 97), minor_segments=draw.randrange(12, 33),
                                     major_radius=1.0, minor_radius=draw.uniform(0.2, 0.4), location=(4, 0, 0))
    meshes["torus"] = (bpy.context.active_object, "UV")
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=draw.randrange(3, 5), radius=draw.uniform(0.8, 2),
                                          location=(8, 0, 0))
    ico = bpy.context.active_object
    smart_uv(ico, draw.uniform(55, 75))
    meshes["icosphere (Smart UV)"] = (ico, "UV")
    cuts = draw.randrange(40, 81)
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=cuts, y_subdivisions=cuts, size=2, location=(12, 0, 0))
    plane = bpy.context.active_object
    co = np.empty(3 * len(plane.data.vertices))
    plane.data.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    for _ in range(3):                 # a sum of three random waves
        k, phase, height = draw.uniform(1, 4), draw.uniform(0, 6.3), draw.uniform(0.05, 0.25)
        angle = draw.uniform(0, math.pi)
        co[:, 2] += height * np.sin(k * (co[:, 0] * math.cos(angle) + co[:, 1] * math.sin(angle)) + phase)
    plane.data.vertices.foreach_set("co", co.ravel())
    plane.data.update()
    meshes["displaced plane"] = (plane, "UV")
    bpy.ops.mesh.primitive_cube_add(size=draw.uniform(1, 3), location=(16, 0, 0))
    meshes["default cube"] = (bpy.context.active_object, "UV")
    bpy.ops.mesh.primitive_cylinder_add(vertices=draw.randrange(16, 65), depth=draw.uniform(1, 4), location=(20, 0, 0))
    cylinder = bpy.context.active_object
    while cylinder.data.uv_layers:
        cylinder.data.uv_layers.remove(cylinder.data.uv_layers[0])
    meshes["cylinder (no UVs)"] = (cylinder, "AREA")
    return meshes


def subdivide(obj, cuts, kind='SIMPLE'):
    modifier = obj.modifiers.new("subdivide", 'SUBSURF')
    modifier.subdivision_type, modifier.levels = kind, cuts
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


# ------------------------------------------------------------------ metrics (issue 20)
def nn_distances(points, area):
    """Each point's distance to its nearest other point (grid pairs, radius grown until all have one)."""
    radius = 1.5 * math.sqrt(2 * area / (math.sqrt(3) * len(points)))
    while True:
        i, j, d = close_pairs(points, radius)
        best = np.full(len(points), np.inf)
        np.minimum.at(best, i, d)
        np.minimum.at(best, j, d)
        if np.isfinite(best).all():
            return best
        radius *= 2


def refined(corners, longest):
    """The triangles split at their edge midpoints until no edge is longer than `longest`."""
    done = []
    while len(corners):
        edge = np.linalg.norm(corners - np.roll(corners, 1, axis=1), axis=2).max(axis=1)
        done.append(corners[edge <= longest])
        big = corners[edge > longest]
        if len(done) > 14:
            done.append(big)
            break
        a, b, c = big[:, 0], big[:, 1], big[:, 2]
        ab, bc, ca = (a + b) / 2, (b + c) / 2, (c + a) / 2
        corners = np.concatenate([np.stack(t, 1) for t in ((a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca))])
    return np.concatenate(done)


class AreaBins:
    """About count/BIN_POINTS bins of equal surface area: voxels (about four per bin) merged
    along a Z-order curve until each group holds 1/B of the area (areas from the triangles
    refined below half a voxel, by centroid).  A point counts in its voxel's bin."""

    def __init__(self, surface, count):
        self.bins = max(4, count // BIN_POINTS)
        total = float(surface.face_normals()[1].sum())
        self.side = math.sqrt(total / self.bins) / 2
        fine = refined(surface.corners, self.side / 2)
        area = 0.5 * np.linalg.norm(np.cross(fine[:, 1] - fine[:, 0], fine[:, 2] - fine[:, 0]), axis=1)
        self.lo = surface.corners.reshape(-1, 3).min(axis=0) - self.side
        self.voxels, where = np.unique(self._keys(fine.mean(axis=1)), return_inverse=True)
        voxel_area = np.bincount(where.ravel(), area, len(self.voxels))
        centres = np.stack(np.unravel_index(self.voxels, (1 << 20,) * 3), 1).astype(np.float64)
        order = core.spatial_order(centres, 10)
        middle = np.cumsum(voxel_area[order]) - voxel_area[order] / 2
        group = np.empty(len(self.voxels), np.int64)
        group[order] = np.minimum((middle / (total / self.bins)).astype(np.int64), self.bins - 1)
        self.group = group
        self.share = np.bincount(group, voxel_area, self.bins) / total

    def _keys(self, points):
        cell = np.floor((points - self.lo) / self.side).astype(np.int64)
        return np.ravel_multi_index(cell.T, (1 << 20,) * 3)

    def chi_square(self, points):
        where = np.minimum(np.searchsorted(self.voxels, self._keys(points)), len(self.voxels) - 1)
        found = self.voxels[where] == self._keys(points)
        counts = np.bincount(self.group[where[found]], minlength=self.bins)
        expected = len(points) * self.share
        ok = expected > 0
        return float(np.sum((counts[ok] - expected[ok]) ** 2 / expected[ok]) / ok.sum())


def cross_seam_pairs(surface, placed, spacing):
    """(pairs closer than 0.5 × spacing across a UV seam, coincident pairs), in 3D.  Across:
    two islands, or a cut inside one: the UV step mapped by the second point's triangle is
    more than twice the 3D step, and both points lie within 1.5 × their distance of an island
    border (the path between them crosses the cut there; a fold inside an island between
    faces of very different UV density also passes the first test, but not the second)."""
    island, border = scatter.seams.islands(surface)
    i, j, d = close_pairs(placed.positions, 0.5 * spacing)
    step = placed.positions[i] - placed.positions[j]
    jacobian = surface.uv_jacobians(placed.triangle[j])[0]
    predicted = np.einsum("kij,kj->ki", jacobian, placed.uv[i] - placed.uv[j])
    cut = np.flatnonzero(np.linalg.norm(predicted, axis=1) > 2.0 * np.linalg.norm(step, axis=1))
    reach = 1.5 * d[cut] + 1e-9 * spacing      # room for the surface's curvature
    cut = cut[(border_distance(surface, border, placed.positions[i[cut]]) <= reach)
              & (border_distance(surface, border, placed.positions[j[cut]]) <= reach)]
    across = island[placed.triangle[i]] != island[placed.triangle[j]]
    across[cut] = True
    size = float(np.linalg.norm(np.ptp(surface.corners.reshape(-1, 3), axis=0)))
    return int(across.sum()), int((d <= 1e-9 * size).sum())


def border_distance(surface, border, points):
    """3D distance of each point to the nearest island-border edge (brute force)."""
    t, k = np.nonzero(border)
    if len(t) == 0:
        return np.full(len(points), np.inf)
    a, b = surface.corners[t, k], surface.corners[t, (k + 1) % 3]
    edge = b - a
    length = np.maximum(np.einsum("ij,ij->i", edge, edge), 1e-300)
    out = np.full(len(points), np.inf)
    for start in range(0, len(points), 64):
        p = points[start:start + 64, None, :]
        along = np.clip(np.einsum("pej,ej->pe", p - a, edge) / length, 0.0, 1.0)
        gap = p - (a + along[..., None] * edge)
        out[start:start + 64] = np.sqrt(np.einsum("pej,pej->pe", gap, gap).min(axis=1))
    return out


def on_surface(surface, placed):
    """Largest distance of a point to its triangle's plane, relative to the mesh size."""
    p = surface.corners[placed.triangle]
    normal = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    size = float(np.linalg.norm(np.ptp(surface.corners.reshape(-1, 3), axis=0)))
    return float(np.abs(np.einsum("nj,nj->n", placed.positions - p[:, 0], normal)).max() / size)


def measures(surface, points, bins, count, seconds):
    area = float(surface.face_normals()[1].sum())
    nn = nn_distances(points, area)
    return {"points": int(len(points)), "count_error": abs(len(points) - count) / count,
            "min_over_mean": float(nn.min() / nn.mean()), "nn_cv": float(nn.std() / nn.mean()),
            "chi_square": bins.chi_square(points), "seconds": seconds}


def compare(mesh_set, meshes, counts):
    """Every method on every mesh of the set at every count (see the module text)."""
    rows = []
    for name, (obj, placement) in meshes.items():
        surface = triangles(obj)
        area = float(surface.face_normals()[1].sum())
        for count in counts:
            bins, half_bins = AreaBins(surface, count), AreaBins(surface, count // 2)
            entry = {"set": mesh_set, "mesh": name, "faces": len(obj.data.polygons), "triangles": surface.count,
                     "count": count, "methods": {}}
            runs = [("rank-1 Area lattice", "AREA", "LATTICE", "EVEN"),
                    ("rank-1 Area sequence", "AREA", "SEQUENCE", "EVEN"),
                    ("rank-1 Area lattice, direct", "AREA", "LATTICE", "DIRECT")]
            if placement == "UV":
                runs = [("rank-1 UV lattice", "UV", "LATTICE", None), ("rank-1 UV sequence", "UV", "SEQUENCE", None)] + runs
            for method, where, kind, spread in runs:
                start = time.perf_counter()
                made, lattice, placed = scatter_ops.scatter_object(
                    bpy.context, obj, count, where, kind, spread=spread or "EVEN", exact=where == "UV")
                seconds = time.perf_counter() - start
                remove_object(made)
                m = measures(surface, placed.positions, bins, count, seconds)
                m["surface_error"] = on_surface(surface, placed)
                m["lattice"] = lattice.as_dict()
                if where == "UV":
                    spacing = math.sqrt(2 * area / (math.sqrt(3) * placed.count))
                    with_uv, _ = scatter_io.read_surface(obj, bpy.context.evaluated_depsgraph_get())
                    m["cross_seam_pairs"], m["coincident_pairs"] = cross_seam_pairs(with_uv, placed, spacing)
                    m["not_placed"] = {k: v for k, v in placed.losses.items() if v}
                entry["methods"][method] = m
                if kind == "SEQUENCE" and where == "AREA":
                    half = placed.positions[placed.rank < 0.5]
                    entry["methods"][method + ", first half"] = measures(surface, half, half_bins, count // 2, seconds)
            random_pos, seconds = blender_points(obj, 'RANDOM', count / area)
            entry["methods"]["Blender Random"] = measures(surface, random_pos, bins, count, seconds)
            start = time.perf_counter()
            poisson_pos, distance = poisson_points(obj, count, area)
            entry["methods"]["Blender Poisson Disk"] = measures(surface, poisson_pos, bins, count,
                                                                blender_points(obj, 'POISSON', 20.0 * count / area, distance)[1])
            entry["poisson_distance_min"] = distance
            # the sequence's first half is compared with Poisson Disk at its own count, on its bins
            poisson_half, half_distance = poisson_points(obj, count // 2, area)
            entry["methods"]["Blender Poisson Disk, half count"] = measures(
                surface, poisson_half, half_bins, count // 2,
                blender_points(obj, 'POISSON', 20.0 * (count // 2) / area, half_distance)[1])
            rows.append(entry)
            print(f"{mesh_set} {name} {count}: done", flush=True)
    return rows


TARGETS = ("rank-1 Area lattice", "rank-1 Area sequence, first half")
# Poisson Disk to compare with: at the same count, on the same bins (the first half has
# count/2 points); the first half against the full count is kept as its own row, the
# comparison the earlier runs made.
REFERENCE = {"rank-1 Area lattice": "Blender Poisson Disk",
             "rank-1 Area sequence, first half": "Blender Poisson Disk, half count"}
EARLIER_HALF = "rank-1 Area sequence, first half (against Poisson Disk at the full count)"


def targets(rows):
    """Issue 20's targets against Poisson Disk, per row: {method: {target: (value, limit, met)}}."""
    out = []
    for row in rows:
        checks = {}
        for method, reference in list(REFERENCE.items()) + [(EARLIER_HALF, "Blender Poisson Disk")]:
            measured = method.removesuffix(" (against Poisson Disk at the full count)")
            m, pd = row["methods"][measured], row["methods"][reference]
            full = row["methods"][measured.removesuffix(", first half")]
            checks[method] = target_checks(dict(m, surface_error=full["surface_error"]), pd)
        for method in ("rank-1 UV lattice", "rank-1 UV sequence"):
            if method in row["methods"]:
                m = row["methods"][method]
                checks[method] = {"cross-seam pairs < 0.5 spacing": (m["cross_seam_pairs"], 0, m["cross_seam_pairs"] == 0),
                                  "coincident pairs": (m["coincident_pairs"], 0, m["coincident_pairs"] == 0)}
        out.append(checks)
    return out


def large(mesh_set, meshes, count):
    """The even Area spread above the disk sets' count (the tiled lattice) and Poisson Disk at
    the same count, on every mesh of the set, with the targets of issue 20."""
    rows = []
    for name, (obj, _) in meshes.items():
        surface = triangles(obj)
        area = float(surface.face_normals()[1].sum())
        bins = AreaBins(surface, count)
        start = time.perf_counter()
        made, lattice, placed = scatter_ops.scatter_object(bpy.context, obj, count, "AREA")
        seconds = time.perf_counter() - start
        remove_object(made)
        tiled = measures(surface, placed.positions, bins, count, seconds)
        tiled["surface_error"] = on_surface(surface, placed)
        poisson, _ = poisson_points(obj, count, area)
        pd = measures(surface, poisson, bins, count, 0.0)
        rows.append({"set": mesh_set, "mesh": name, "count": count, "tiled": tiled, "poisson": pd,
                     "targets": target_checks(tiled, pd)})
        print(f"large {mesh_set} {name}: done", flush=True)
    return rows


def target_checks(m, pd):
    """Issue 20's quality targets for measures m against Poisson Disk's pd: {target: (value, limit, met)}."""
    return {"min NN / mean NN": (m["min_over_mean"], 0.9 * pd["min_over_mean"], m["min_over_mean"] >= 0.9 * pd["min_over_mean"]),
            "NN CV": (m["nn_cv"], 1.1 * pd["nn_cv"] + 0.01, m["nn_cv"] <= 1.1 * pd["nn_cv"] + 0.01),
            "chi-square": (m["chi_square"], 1.25 * pd["chi_square"] + 0.1, m["chi_square"] <= 1.25 * pd["chi_square"] + 0.1),
            "count": (m["count_error"], 0.02, m["count_error"] <= 0.02),
            "on the surface": (m["surface_error"], 1e-5, m["surface_error"] <= 1e-5)}


def remove_object(made):
    data = made.data
    bpy.data.objects.remove(made)
    (bpy.data.pointclouds if isinstance(data, bpy.types.PointCloud) else bpy.data.meshes).remove(data)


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


def time_big(big_count, repeats, even_count):
    startup_data.clear(bpy)
    bpy.ops.mesh.primitive_uv_sphere_add(segments=400, ring_count=250, radius=1)
    obj = bpy.context.active_object
    faces = len(obj.data.polygons)
    surface = triangles(obj)
    area = float(surface.face_normals()[1].sum())
    result = {"faces": faces, "count": big_count, "blender": bpy.app.version_string, "cpu_count": os.cpu_count(),
              "load_average_start": os.getloadavg()[0]}
    kept = {}
    for label, placement, spread, count, runs in (("UV", "UV", "EVEN", big_count, repeats),
                                                  ("AREA", "AREA", "DIRECT", big_count, repeats),
                                                  ("AREA_EVEN", "AREA", "EVEN", big_count, repeats),
                                                  ("AREA_DISKS", "AREA", "EVEN", even_count, 1)):
        times, cpu = [], []
        for _ in range(runs):
            start, start_cpu = time.perf_counter(), time.process_time()
            made, lattice, points = scatter_ops.scatter_object(bpy.context, obj, count, placement, spread=spread)
            times.append(time.perf_counter() - start)
            cpu.append(time.process_time() - start_cpu)
            result[f"{label}_points"] = points.count
            kept[label] = points
            remove_object(made)
        result[f"{label}_seconds"] = sorted(times)[len(times) // 2]
        result[f"{label}_cpu_seconds"] = sorted(cpu)[len(cpu) // 2]
        result[f"{label}_cpu_seconds_min"] = min(cpu)
    result["AREA_DISKS_count"] = even_count
    result["load_average"] = os.getloadavg()[0]
    # Where the time goes (UV), each part on its own: the median of `repeats` runs (CPU seconds).
    runs = []
    for _ in range(repeats):
        clock = [time.process_time()]
        with_uv, _ = scatter_io.read_surface(obj, bpy.context.evaluated_depsgraph_get())
        clock.append(time.process_time())
        lo, hi = scatter.uv_domain(with_uv, "UNIT")
        lattice = scatter.choose_lattice("LATTICE", big_count, aspect=scatter.uv_aspect(with_uv, lo, hi))
        clock.append(time.process_time())
        unit = lattice.points()
        clock.append(time.process_time())
        placed = scatter.scatter_uv(with_uv, unit)
        clock.append(time.process_time())
        data = scatter_io.new_points_data("timing", placed, 0.001)
        clock.append(time.process_time())
        (bpy.data.pointclouds if isinstance(data, bpy.types.PointCloud) else bpy.data.meshes).remove(data)
        runs.append(np.diff(clock))
    names = ("read mesh", "exact MMD search + aspect", "lattice points", "UV placement and seams", "write object")
    parts = dict(zip(names, (float(v) for v in np.median(runs, axis=0))))
    result["UV_parts"] = parts
    # Blender's own even spread, for the even Area rows: Poisson Disk at both counts, one run each
    poisson = {}
    for label, count in (("poisson", big_count), ("poisson_even", even_count)):
        poisson[label], seconds, cpu = poisson_at(obj, count, area)
        result[f"{label}_points"], result[f"{label}_seconds"], result[f"{label}_cpu_seconds"] = \
            len(poisson[label]), seconds, cpu
    # the even spread at the big count (the tiled lattice) against Poisson Disk there
    bins = AreaBins(surface, big_count)
    tiled = measures(surface, kept["AREA_EVEN"].positions, bins, big_count, result["AREA_EVEN_seconds"])
    tiled["surface_error"] = on_surface(surface, kept["AREA_EVEN"])
    result["quality_big"] = {"rank-1 Area lattice (even, tiled)": tiled,
                             "Blender Poisson Disk": measures(surface, poisson["poisson"], bins, big_count,
                                                              result["poisson_seconds"])}
    random_times = [blender_points(obj, 'RANDOM', big_count / area)[1] for _ in range(repeats)]
    start_cpu = time.process_time()
    blender_points(obj, 'RANDOM', big_count / area)
    result["blender_random_cpu_seconds"] = time.process_time() - start_cpu   # includes the tree set-up, all threads
    result["blender_random_seconds"] = sorted(random_times)[len(random_times) // 2]
    return result


def poisson_at(obj, count, area):
    """Poisson Disk at about `count` points, timed: Distance Min bisected at count/10 (ten times
    cheaper) and scaled by 1/sqrt(10) (spacing goes as 1/sqrt(count)), then once more by the
    count that gave; (positions, wall and CPU seconds of the last run)."""
    _, distance = poisson_points(obj, max(1, count // 10), area)
    distance /= math.sqrt(10)
    placed = len(blender_points(obj, 'POISSON', 20.0 * count / area, distance)[0])
    distance *= math.sqrt(placed / count)
    start_cpu = time.process_time()
    points, seconds = blender_points(obj, 'POISSON', 20.0 * count / area, distance)
    return points, seconds, time.process_time() - start_cpu


def render_picture(path, count):
    """The three distributions side by side (Cycles, CPU): a plane facing the camera on top,
    a UV sphere below, each at the same density of `count` points per sphere."""
    startup_data.clear(bpy)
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
def markdown(rows, checks, timing, counts, picture, large_rows):
    lines = ["# Rank-1 scatter against Blender's Distribute Points on Faces", "",
             f"Blender {bpy.app.version_string} (bpy module), {os.cpu_count()} CPUs shared with other jobs; "
             f"produced by `bench/scatter_bench.py` (`make bench`). Counts {', '.join(map(str, counts))}. "
             "Random and Poisson Disk are Distribute Points on Faces evaluated in a Geometry Nodes tree "
             "(Poisson's Distance Min bisected to give the count, Density Max 20× the mean density). The "
             f"held-out meshes are drawn from seed {HELD_OUT_SEED}, never tuned on; the tuning set is the "
             "four bundled meshes.", "",
             "min/mean: smallest over mean nearest-neighbour distance (3D). CV: NN std / mean. χ²: "
             f"Σ (c − e)²/e over equal-area bins of about {BIN_POINTS} expected points, per bin (1 for "
             "independent uniform points). UV rows use Exact Count; 'first half' is rank < 0.5 of the "
             "sequence, measured at its own count. Seconds: `scatter_object` end to end (rank-1), the "
             "evaluation (Blender).", ""]
    for mesh_set in ("held-out", "tuning"):
        for count in counts:
            lines += [f"## {mesh_set} meshes, {count} points", "",
                      "| mesh | method | points | min/mean | CV | χ² | s | seams (< 0.5, coincident) |",
                      "|---|---|---|---|---|---|---|---|"]
            for row in rows:
                if row["set"] != mesh_set or row["count"] != count:
                    continue
                for method, m in row["methods"].items():
                    seam = f"{m['cross_seam_pairs']}, {m['coincident_pairs']}" if "cross_seam_pairs" in m else ""
                    lines.append(f"| {row['mesh']} | {method} | {m['points']} | {m['min_over_mean']:.3f} | "
                                 f"{m['nn_cv']:.3f} | {m['chi_square']:.2f} | {m['seconds']:.2f} | {seam} |")
            lines.append("")
    lines += ["## Targets (issue 20), met / rows", "", "| set | method | target | met | worst value (limit) |",
              "|---|---|---|---|---|"]
    for mesh_set in ("held-out", "tuning"):
        summary = {}
        for row, check in zip(rows, checks):
            if row["set"] != mesh_set:
                continue
            for method, items in check.items():
                for target, (value, limit, met) in items.items():
                    entry = summary.setdefault((method, target), [0, 0, None])
                    entry[0] += met
                    entry[1] += 1
                    margin = (value - limit) if target in ("min NN / mean NN",) else (limit - value)
                    if entry[2] is None or -margin > -entry[2][0]:
                        entry[2] = (margin, value, limit, row["mesh"], row["count"])
        for (method, target), (met, total, worst) in summary.items():
            lines.append(f"| {mesh_set} | {method} | {target} | {met}/{total} | {worst[1]:.4g} ({worst[2]:.4g}; "
                         f"{worst[3]}, {worst[4]}) |")
    t = timing
    random_s = t["blender_random_seconds"]
    lines += ["", "## Time: 1,000,000 points on a 100,000-face mesh", "",
              f"UV sphere with {t['faces']} faces; median of the runs; `scatter_object` end to end. Baseline in "
              "the same run: Blender's Random at the same count (evaluation only). Load average (1 minute) at "
              f"the start and after: {t['load_average_start']:.1f} and {t['load_average']:.1f} on "
              f"{t['cpu_count']} CPUs (a shared machine: wall times include waiting).", "",
              "| what | wall s (median) | CPU s (median, min) | wall vs Random |", "|---|---|---|---|",
              f"| UV ({t['UV_points']} placed) | {t['UV_seconds']:.3f} | {t['UV_cpu_seconds']:.3f}, "
              f"{t['UV_cpu_seconds_min']:.3f} | {t['UV_seconds'] / random_s:.1f}× |",
              f"| Area, direct ({t['AREA_points']}) | {t['AREA_seconds']:.3f} | {t['AREA_cpu_seconds']:.3f}, "
              f"{t['AREA_cpu_seconds_min']:.3f} | {t['AREA_seconds'] / random_s:.1f}× |",
              f"| Area, even ({t['AREA_EVEN_points']}: the tiled lattice) | {t['AREA_EVEN_seconds']:.3f} | "
              f"{t['AREA_EVEN_cpu_seconds']:.3f}, {t['AREA_EVEN_cpu_seconds_min']:.3f} | "
              f"{t['AREA_EVEN_seconds'] / random_s:.1f}× |",
              f"| Area, even ({t['AREA_DISKS_points']}: the disk sets, one run) | {t['AREA_DISKS_seconds']:.3f} | "
              f"{t['AREA_DISKS_cpu_seconds']:.3f} | — |",
              f"| Blender Poisson Disk ({t['poisson_points']} placed, one run) | {t['poisson_seconds']:.3f} | "
              f"{t['poisson_cpu_seconds']:.3f} | {t['poisson_seconds'] / random_s:.1f}× |",
              f"| Blender Poisson Disk ({t['poisson_even_points']} placed, one run) | {t['poisson_even_seconds']:.3f} | "
              f"{t['poisson_even_cpu_seconds']:.3f} | — |",
              f"| Blender Random ({t['count']} expected) | {random_s:.3f} | {t['blender_random_cpu_seconds']:.3f} | 1× |", "",
              f"The disk sets at {t['AREA_DISKS_count']} points: {t['AREA_DISKS_seconds']:.2f} s, "
              f"{t['AREA_DISKS_seconds'] / t['poisson_even_seconds']:.1f}× Blender's Poisson Disk at the same count "
              "(Distance Min bisected at a tenth of the count, not timed). At 1,000,000 points the even spread "
              f"tiles: {t['AREA_EVEN_seconds']:.2f} s, against Poisson Disk's {t['poisson_seconds']:.2f} s.", "",
              "UV by part (CPU s, median): " + ", ".join(f"{k} {v:.3f}" for k, v in t["UV_parts"].items()) + ".", ""]
    lines += large_markdown(large_rows, t)
    if picture:
        lines += ["## Picture", "", f"![rank-1, Random, Poisson Disk]({os.path.basename(picture)})", "",
                  "Left to right: rank-1 lattice (UV placement), Blender Random, Blender Poisson Disk, at the "
                  "same density on a plane (top) and a UV sphere (bottom). Cycles, 16 samples.", ""]
    return "\n".join(lines)


def large_table(rows):
    """Rows of the tiled even spread at a large count, one per mesh, with the targets met."""
    lines = [f"## Large counts: the even Area spread at {rows[0]['count']} points (the tiled lattice)", "",
             f"Above {scatter.MAX_DISK_COUNT} points the even spread tiles one lattice over planar charts. Each "
             "mesh against Blender's Poisson Disk at the same count, on the same bins; the last column counts the "
             "targets of issue 20 met (min/mean, CV, χ², count, on the surface).", "",
             "| set | mesh | rank-1 even: min/mean, CV, χ² | s | Poisson Disk: min/mean, CV, χ² | targets met |",
             "|---|---|---|---|---|---|"]
    for row in rows:
        m, pd = row["tiled"], row["poisson"]
        met = sum(v[2] for v in row["targets"].values())
        lines.append(f"| {row['set']} | {row['mesh']} | {m['min_over_mean']:.3f}, {m['nn_cv']:.4f}, "
                     f"{m['chi_square']:.3f} | {m['seconds']:.2f} | {pd['min_over_mean']:.3f}, {pd['nn_cv']:.4f}, "
                     f"{pd['chi_square']:.3f} | {met}/{len(row['targets'])} |")
    return lines


def large_markdown(rows, t):
    """The tiled even spread at a large count on both sets, and at the big count, against Poisson Disk."""
    lines = []
    if rows:
        lines += large_table(rows)
    quality = t.get("quality_big")
    if quality:
        lines += ["", f"The even spread (the tiled lattice) at {t['count']} points on the {t['faces']}-face UV sphere "
                  "(the timing's runs):", "",
                  "| method | points | min/mean | CV | χ² |", "|---|---|---|---|---|"]
        for method, m in quality.items():
            lines.append(f"| {method} | {m['points']} | {m['min_over_mean']:.3f} | {m['nn_cv']:.4f} | "
                         f"{m['chi_square']:.3f} |")
        checks = target_checks(quality["rank-1 Area lattice (even, tiled)"], quality["Blender Poisson Disk"])
        lines += ["", "Targets there: " + ", ".join(f"{k} {v[0]:.4g} ({'≥' if k.startswith('min') else '≤'} "
                                                     f"{v[1]:.4g}) {'met' if v[2] else 'missed'}"
                                                     for k, v in checks.items()) + "."]
    return lines + [""]


def main(argv):
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", required=True)
    parser.add_argument("--counts", default="1000,4000,10000")
    parser.add_argument("--big-count", type=int, default=1_000_000)
    parser.add_argument("--even-count", type=int, default=200_000,
                        help="count of the disk sets' timing (at most scatter.MAX_DISK_COUNT)")
    parser.add_argument("--large-count", type=int, default=250_000,
                        help="count of the tiled even spread on every mesh (above scatter.MAX_DISK_COUNT; 0: none)")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--picture-count", type=int, default=1500)
    parser.add_argument("--no-picture", action="store_true")
    parser.add_argument("--no-tuning", action="store_true", help="the held-out set only")
    args = parser.parse_args(argv)
    counts = [int(c) for c in args.counts.split(",")]
    os.makedirs(args.out, exist_ok=True)
    rows = compare("held-out", held_out_meshes(), counts)
    if not args.no_tuning:
        rows += compare("tuning", make_meshes(), counts)
    checks = targets(rows)
    large_rows = []
    if args.large_count:
        large_rows = large("held-out", held_out_meshes(), args.large_count)
        if not args.no_tuning:
            large_rows += large("tuning", make_meshes(), args.large_count)
    timing = time_big(args.big_count, args.repeats, args.even_count)
    print("timing done", flush=True)
    picture = None
    if not args.no_picture:
        picture = os.path.join(os.path.abspath(args.out), "scatter.png")
        render_picture(picture, args.picture_count)
    with open(os.path.join(args.out, "scatter.json"), "w") as stream:
        json.dump({"counts": counts, "held_out_seed": HELD_OUT_SEED, "meshes": rows, "timing": timing,
                   "large": large_rows,
                   "targets": [{m: {k: list(v) for k, v in c.items()} for m, c in check.items()} for check in checks]},
                  stream, indent=1)
    with open(os.path.join(args.out, "scatter.md"), "w") as stream:
        stream.write(markdown(rows, checks, timing, counts, picture, large_rows))
    print(f"wrote {os.path.join(args.out, 'scatter.md')}")


if __name__ == "__main__":
    main(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:])
