"""Checkerboard renderer speed (issue 5), as ratios against a baseline run here.

    python bench/checkerboard_bench.py [--out bench/results]

Baseline: the plainest vectorised numpy renderer of the same image, one
thread: per sample a float64 camera ray, its intersection with the plane,
the hit taken into local coordinates and Cycles' checker function
(checker.py), 16 jittered samples per pixel.  Measured against it, in the
same run: the engine's sampling and shading at 512 x 256 and 16 spp for
each sampler, Cycles rendering the same image (time of bpy.ops.render.render,
scene sync included), and the reference at 4096 spp.  The issue's targets
(0.2 s and 30 s) are reported as measured, never asserted.
"""
import argparse
import json
import os
import platform
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from rank1_lattice.blender import bpy_process  # noqa: E402
from rank1_lattice.checkerboard import samplers  # noqa: E402
from rank1_lattice.checkerboard.checker import checker_factor  # noqa: E402
from rank1_lattice.checkerboard.projection import View  # noqa: E402
from rank1_lattice.checkerboard.reference import reference  # noqa: E402
from rank1_lattice.checkerboard.render import Prepared, render  # noqa: E402
from rank1_lattice.checkerboard.scene import plane_geometry, scene_from_dict  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENE = os.path.join(ROOT, "sample_scenes", "checkerboard.blend")
RESOLUTION = (512, 256)
SPP = 16
REFERENCE_SPP = 4096


def baseline_render(scene, n, seed=0):
    """Direct per-sample ray tracing in float64, row by row, one thread."""
    view = View.of(scene)
    plane = scene.planes[0]
    point, normal, local_from_world = plane_geometry(plane)
    texture = np.array(plane.texture_matrix) @ local_from_world
    colours = np.array([plane.color1, plane.color2]) * plane.strength
    width, height = scene.resolution
    jittered = samplers.Jittered(n, seed)
    image = np.empty((height, width, 3))
    for row in range(height):
        ox, oy = jittered.offsets(row * width, (row + 1) * width).astype(np.float64)
        sx, sy = np.arange(width)[:, None] + ox, row + oy
        origins, directions = view.rays(sx, sy)
        t = ((point - origins) @ normal) / (directions @ normal)
        hit = (t >= view.clip[0]) & (t <= view.clip[1])
        tex = (origins + t[..., None] * directions) @ texture[:3, :3].T + texture[:3, 3]
        colour1 = checker_factor(tex[..., 0], tex[..., 1], tex[..., 2], plane.scale)
        shade = np.where(colour1[..., None], colours[0], colours[1])
        shade = np.where(hit[..., None], shade, scene.world)
        image[height - 1 - row] = shade.mean(axis=1)
    return image.astype(np.float32)


def best_of(repeats, function):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=os.path.join(ROOT, "bench", "results"))
    parser.add_argument("--no-cycles", action="store_true")
    args = parser.parse_args()
    scene = scene_from_dict(bpy_process.export_scene(SCENE)).with_resolution(RESOLUTION)
    prepared = Prepared(scene)
    samples = RESOLUTION[0] * RESOLUTION[1] * SPP
    baseline = best_of(2, lambda: baseline_render(scene, SPP))
    rows = []
    for name in ("jittered", "mmd", "anisotropic", "random", "mmd-shift"):
        pattern = samplers.make(name, SPP, 0, prepared.centre, 4.0)
        seconds = best_of(3, lambda: render(prepared, pattern))
        rows.append({"what": f"engine {name}, {SPP} spp", "seconds": seconds, "samples_per_second": samples / seconds,
                     "speedup_over_baseline": baseline / seconds})
    if not args.no_cycles:
        with tempfile.TemporaryDirectory() as folder:
            cycles = bpy_process.render_cycles(SCENE, folder, RESOLUTION, [SPP, SPP])["results"]
        seconds = min(item["seconds"] for item in cycles)     # the second run has Cycles' kernels loaded
        rows.append({"what": f"Cycles CPU, {SPP} spp", "seconds": seconds, "samples_per_second": samples / seconds,
                     "speedup_over_baseline": baseline / seconds})
    with tempfile.TemporaryDirectory() as cache:
        start = time.perf_counter()
        reference(prepared, REFERENCE_SPP, cache_dir=cache)
        ref_seconds = time.perf_counter() - start
    rows.append({"what": f"reference, jittered {REFERENCE_SPP} spp", "seconds": ref_seconds,
                 "samples_per_second": samples / SPP * REFERENCE_SPP / ref_seconds,
                 "speedup_over_baseline": baseline / SPP * REFERENCE_SPP / ref_seconds})
    engine16 = next(r for r in rows if r["what"].startswith("engine anisotropic"))
    result = {
        "resolution": list(RESOLUTION), "spp": SPP, "cpus": os.cpu_count(), "machine": platform.machine(),
        "python": platform.python_version(),
        "baseline": {"what": "plain numpy ray tracing, float64, one thread, jittered 16 spp", "seconds": baseline,
                     "samples_per_second": samples / baseline},
        "rows": rows,
        "targets": {"engine_16spp_seconds": 0.2, "engine_16spp_measured": engine16["seconds"],
                    "reference_4096spp_seconds": 30.0, "reference_4096spp_measured": ref_seconds},
    }
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "checkerboard.json"), "w") as stream:
        json.dump(result, stream, indent=1)
    lines = [f"# Checkerboard renderer ({RESOLUTION[0]} x {RESOLUTION[1]}, sample scene)", "",
             f"Baseline (same run): {result['baseline']['what']}: {baseline:.3f} s "
             f"({samples / baseline / 1e6:.1f} M samples/s). {os.cpu_count()} CPUs, Python {platform.python_version()}.",
             "", "| what | seconds | M samples/s | speed-up over baseline |", "|---|---:|---:|---:|"]
    for row in rows:
        lines.append(f"| {row['what']} | {row['seconds']:.3f} | {row['samples_per_second'] / 1e6:.1f} | "
                     f"{row['speedup_over_baseline']:.1f}x |")
    lines += ["", f"Targets of issue 5: {SPP} spp within 0.2 s (measured {engine16['seconds']:.3f} s for the "
                  f"anisotropic sampler); reference at {REFERENCE_SPP} spp within 30 s (measured {ref_seconds:.1f} s)."]
    with open(os.path.join(args.out, "checkerboard.md"), "w") as stream:
        stream.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
