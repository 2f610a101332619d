"""Benchmark: one million lattice points into a Blender mesh.

    python bench/pointset_bench.py --out bench/results [--overwrite]   (a Python with bpy)

Times rank1.add_point_set (numpy + foreach_set) for 10^6 points, with and
without Voronoi cells, and two baselines measured in the same run on the
same machine: the usual Mesh.from_pydata with a list of 10^6 tuples, and
a plain per-vertex Python loop (vertex.co = ...) on 50 000 points, scaled
to 10^6.  Writes pointset.md and pointset.json; the figures are ratios
against those baselines, never fixed limits.
"""
import argparse
import json
import os
import platform
import statistics
import sys
import time

import bpy

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
import rank1_lattice  # noqa: E402
from rank1_lattice import core, pointset  # noqa: E402
from rank1_lattice.fileio import atomic_output  # noqa: E402

N = 1_000_000
LOOP_N = 50_000
REPEATS = 3


def clear():
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    for mesh in list(bpy.data.meshes):
        bpy.data.meshes.remove(mesh)


def timed(work):
    """Median seconds of REPEATS runs of work(), each from an empty scene."""
    times = []
    for _ in range(REPEATS):
        clear()
        start = time.perf_counter()
        work()
        times.append(time.perf_counter() - start)
    clear()
    return statistics.median(times), times


def add_point_set(g, cells):
    status = bpy.ops.rank1.add_point_set(kind='LATTICE', generator='CUSTOM', n=N, g=g, cells=cells)
    assert status == {'FINISHED'}
    vertices = len(bpy.context.active_object.data.vertices)
    assert vertices in ((5 * N, 7 * N) if cells else (N,)), vertices


def from_pydata(g):
    xy = (core.points(N, g) - 0.5) * 2.0
    mesh = bpy.data.meshes.new("pydata")
    mesh.from_pydata([(x, y, 0.0) for x, y in xy.tolist()], [], [])
    bpy.context.collection.objects.link(bpy.data.objects.new("pydata", mesh))


def python_loop(g):
    xy = (core.points(LOOP_N, g) - 0.5) * 2.0
    mesh = bpy.data.meshes.new("loop")
    mesh.vertices.add(LOOP_N)
    index = mesh.attributes.new("index", 'INT', 'POINT')
    for i, (x, y) in enumerate(xy.tolist()):
        mesh.vertices[i].co = (x, y, 0.0)
        index.data[i].value = i
    bpy.context.collection.objects.link(bpy.data.objects.new("loop", mesh))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", required=True, help="folder for pointset.md and pointset.json")
    parser.add_argument("--overwrite", action="store_true", help="replace earlier results")
    args = parser.parse_args(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:])
    rank1_lattice.register()
    g = core.search(N).g
    g_loop = core.search(LOOP_N).g
    arrays, _ = timed(lambda: pointset.lattice_point_set(N, g, (2.0, 2.0)))
    arrays_cells, _ = timed(lambda: pointset.lattice_point_set(N, g, (2.0, 2.0), cells=True))
    points, points_runs = timed(lambda: add_point_set(g, False))
    cells, cells_runs = timed(lambda: add_point_set(g, True))
    pydata, pydata_runs = timed(lambda: from_pydata(g))
    loop, loop_runs = timed(lambda: python_loop(g_loop))
    loop_scaled = loop * N / LOOP_N
    rank1_lattice.unregister()

    result = {
        "n": N, "generator": list(g), "repeats": REPEATS, "statistic": "median seconds",
        "machine": f"{platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}, "
                   f"Blender {bpy.app.version_string}, load average {os.getloadavg()[0]:.1f} at the end",
        "arrays_only": arrays, "arrays_only_cells": arrays_cells,
        "add_point_set": points, "add_point_set_runs": points_runs,
        "add_point_set_cells": cells, "add_point_set_cells_runs": cells_runs,
        "baseline_from_pydata": pydata, "baseline_from_pydata_runs": pydata_runs,
        "baseline_python_loop_50k": loop, "baseline_python_loop_runs": loop_runs,
        "baseline_python_loop_scaled_to_n": loop_scaled,
        "speedup_vs_from_pydata": pydata / points,
        "speedup_vs_python_loop": loop_scaled / points,
    }
    md = f"""# Point sets: {N:,} lattice points into a mesh

{result['machine']}; median of {REPEATS} runs, each into an empty scene; g = ({g[0]}, {g[1]}).

| what | seconds | ratio |
|---|---:|---:|
| rank1.add_point_set, points only | {points:.3f} | 1 |
| rank1.add_point_set, with Voronoi cells ({N:,} faces) | {cells:.3f} | {cells / points:.1f} × points only |
| the numpy arrays alone (rank1_lattice.pointset), points only | {arrays:.3f} | {arrays / points:.2f} × points only |
| the numpy arrays alone, with cells | {arrays_cells:.3f} | {arrays_cells / points:.1f} × points only |
| baseline: Mesh.from_pydata with a list of tuples | {pydata:.3f} | {pydata / points:.1f} × slower |
| baseline: per-vertex Python loop, {LOOP_N:,} points scaled to {N:,} | {loop_scaled:.3f} | {loop_scaled / points:.0f} × slower |

The operator writes the coordinates and the `index` attribute with
foreach_set on the mesh's attribute layers; with cells it also writes the
corners, edges and faces the same way (no edge recomputation).
"""
    os.makedirs(args.out, exist_ok=True)
    for name, text in (("pointset.md", md), ("pointset.json", json.dumps(result, indent=2) + "\n")):
        path = os.path.join(args.out, name)
        with atomic_output(path, args.overwrite, parameter="--out") as tmp:
            with open(tmp, "w") as stream:
                stream.write(text)
    print(md)


if __name__ == "__main__":
    main()
