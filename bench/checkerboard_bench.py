"""Checkerboard renderer speed (issue 5) and sampler quality on held-out scenes (issue 14).

    python bench/checkerboard_bench.py [--out bench/results] [--no-cycles] [--no-quality]

Quality (checkerboard_heldout.md/.json): every sampler at N = 4..256 on the
generated held-out scenes (checkerboard/heldout.py) and on the bundled
scene (the only one anything was tuned on), each against its own jittered
reference; the footprint sampler's targets (at most 1.05 x the best other
sampler at every N, the paper's anisotropic rule counted among the others; log-log slope from 64 to 256 at least as steep as the
jittered grid's) are measured and reported, never asserted.  Cycles is not
in this table: it needs a .blend per scene and 10-90x the time.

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
from rank1_lattice.checkerboard.heldout import heldout_scenes  # noqa: E402
from rank1_lattice.checkerboard.reference import rmse  # noqa: E402
from rank1_lattice.fileio import atomic_output  # noqa: E402
from rank1_lattice.checkerboard.checker import checker_factor  # noqa: E402
from rank1_lattice.checkerboard.projection import View  # noqa: E402
from rank1_lattice.checkerboard.reference import reference  # noqa: E402
from rank1_lattice.checkerboard.render import Prepared, render  # noqa: E402
from rank1_lattice.checkerboard.scene import plane_geometry, scene_from_dict  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# Built by `make bench-checkerboard` from sample_scenes/build_checkerboard_scene.py.
SCENE = os.environ.get("RANK1_CHECKERBOARD_SCENE") or os.path.join(ROOT, "build", "sample_scenes", "bpy53", "checkerboard.blend")
RESOLUTION = (512, 256)
SPP = 16
REFERENCE_SPP = 4096
QUALITY_RESOLUTION = (96, 48)
QUALITY_SPP = (4, 9, 16, 25, 36, 64, 100, 144, 256)
QUALITY_REFERENCE_SPP = 300 * 300
TARGET_RATIO = 1.05


def write_text(path, text):
    with atomic_output(path, overwrite=True) as tmp:
        with open(tmp, "w") as stream:
            stream.write(text)


def slope(errors, spp, low=64, high=256):
    return (np.log(errors[spp.index(high)]) - np.log(errors[spp.index(low)])) / (np.log(high) - np.log(low))


def scene_quality(scene):
    """Errors of every sampler at every N (and what the footprint rule chose) on one scene."""
    prepared = Prepared(scene)
    ref, info = reference(prepared, QUALITY_REFERENCE_SPP)
    errors, anisotropic, kinds = {}, {}, []
    for name in samplers.SAMPLERS:
        errors[name] = []
        for n in QUALITY_SPP:
            pattern = samplers.make(name, n, 0, prepared.centre, 4.0)
            errors[name].append(rmse(render(prepared, pattern), ref))
            if name in samplers.PER_PIXEL:
                anisotropic.setdefault(name, []).append(pattern.anisotropic_fraction)
            if name == "footprint":           # which candidate the edge score picked, per pixel
                chosen = {}
                for lattice in pattern.generators:
                    chosen[lattice["kind"]] = chosen.get(lattice["kind"], 0) + lattice["pixels"] / pattern.index.size
                kinds.append(chosen)
    others = [name for name in samplers.SAMPLERS if not name.startswith("footprint")]   # the paper's rule included
    best = [min(errors[name][i] for name in others) for i in range(len(QUALITY_SPP))]
    ratio = [f / b for f, b in zip(errors["footprint"], best)]
    ratios = prepared.centre.footprints.ratio
    hit = ~np.isnan(ratios)
    return {"errors": errors, "best_other": best, "footprint_over_best": ratio,
            "best_other_name": [min(others, key=lambda name: errors[name][i]) for i in range(len(QUALITY_SPP))],
            "slope_64_256": {name: slope(errors[name], list(QUALITY_SPP)) for name in samplers.SAMPLERS},
            "anisotropic_pixels": anisotropic, "footprint_kinds": kinds, "hit_pixels": float(hit.mean()),
            "median_axis_ratio": float(np.median(ratios[hit])) if hit.any() else None,
            "reference_error": info["estimated_error"],
            "reference_below_smallest": min(min(e) for e in errors.values()) / max(info["estimated_error"], 1e-30)}


def quality(bundled_scene, out_dir):
    scenes = [("bundled", "sample_scenes/build_checkerboard_scene.py (tuned on)", bundled_scene.with_resolution(QUALITY_RESOLUTION))]
    scenes += heldout_scenes(resolution=QUALITY_RESOLUTION)
    start = time.perf_counter()
    results = {}
    for name, summary, scene in scenes:
        results[name] = {"summary": summary, **scene_quality(scene)}
        print(f"quality: {name} done ({time.perf_counter() - start:.0f} s)", flush=True)
    held = [r for name, r in results.items() if name != "bundled"]
    median = {name: [float(np.median([r["errors"][name][i] for r in held])) for i in range(len(QUALITY_SPP))]
              for name in samplers.SAMPLERS}
    met_ratio = all(v <= TARGET_RATIO for r in held for v in r["footprint_over_best"])
    met_slope = all(r["slope_64_256"]["footprint"] <= r["slope_64_256"]["jittered"] for r in held)
    data = {"resolution": list(QUALITY_RESOLUTION), "spp": list(QUALITY_SPP), "reference_spp": QUALITY_REFERENCE_SPP,
            "ratio_bound": samplers.DEFAULT_RATIO_BOUND, "threshold": 4.0, "scenes": results, "heldout_median": median,
            "targets": {"footprint_within_1.05_of_best_everywhere": met_ratio,
                        "footprint_slope_at_least_jittered_everywhere": met_slope},
            "seconds": time.perf_counter() - start}
    write_text(os.path.join(out_dir, "checkerboard_heldout.json"), json.dumps(data, indent=1) + "\n")
    write_text(os.path.join(out_dir, "checkerboard_heldout.md"), quality_markdown(data))
    return data


def quality_markdown(data):
    spp = data["spp"]
    head = "| sampler | " + " | ".join(str(n) for n in spp) + " | slope 64→256 |"
    rule = "|---|" + "---:|" * (len(spp) + 1)
    lines = [f"# Checkerboard samplers on held-out scenes ({data['resolution'][0]} x {data['resolution'][1]})", "",
             f"RMSE against a jittered reference of {data['reference_spp']} spp per scene; footprint rule: axis "
             f"ratio >= {data['ratio_bound']:g}; the paper's rule: distance > {data['threshold']:g}, w = 0. "
             "Only the bundled scene was used for choosing settings. Cycles is not in this table "
             "(it needs a .blend per scene). Bold: the lowest error at that N.", ""]

    def table(errors, extra=None):
        out = [head, rule]
        for name in samplers.SAMPLERS:
            cells = []
            for i in range(len(spp)):
                value = errors[name][i]
                low = min(errors[other][i] for other in samplers.SAMPLERS)
                cells.append(f"**{value:.4f}**" if value == low else f"{value:.4f}")
            slope_text = f"{slope(errors[name], spp):.2f}"
            out.append(f"| {samplers.LABELS[name]} | " + " | ".join(cells) + f" | {slope_text} |")
        if extra:
            out.append("| footprint / best other | " + " | ".join(f"{v:.3f}" for v in extra) + " | |")
        return out

    lines += ["## Median over the held-out scenes", ""] + table(data["heldout_median"]) + [""]
    for name, r in data["scenes"].items():
        fraction = r["anisotropic_pixels"]
        chosen = [", ".join(f"{kind} {100 * share:.0f}%" for kind, share in sorted(r["footprint_kinds"][i].items()))
                  or "MMD everywhere" for i in range(len(spp))]
        lines += [f"## {name}: {r['summary']}", "",
                  f"Plane in {100 * r['hit_pixels']:.0f}% of the pixels, median footprint axis ratio "
                  f"{r['median_axis_ratio'] or float('nan'):.2f}. The paper's rule makes "
                  f"{100 * fraction['anisotropic'][0]:.0f}% of the pixels anisotropic; the footprint sampler's edge "
                  f"score picks, of all pixels, at N = {spp[2]}: {chosen[2]}; at N = {spp[-1]}: {chosen[-1]} (the rest "
                  f"MMD). Reference's own error {r['reference_error']:.1e} ({r['reference_below_smallest']:.0f}x "
                  f"below the smallest error).", ""]
        lines += table(r["errors"], r["footprint_over_best"]) + [""]
    targets = data["targets"]
    lines += ["## Targets (measured)", "",
              f"- Footprint sampler within {TARGET_RATIO} x the best other sampler at every N on every held-out scene: "
              f"{'met' if targets['footprint_within_1.05_of_best_everywhere'] else 'NOT met'}.",
              f"- Its log-log slope from 64 to 256 at least as steep as the jittered grid's on every held-out scene: "
              f"{'met' if targets['footprint_slope_at_least_jittered_everywhere'] else 'NOT met'}.", ""]
    return "\n".join(lines)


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
    parser.add_argument("--no-quality", action="store_true", help="speed only, no held-out quality table")
    args = parser.parse_args()
    scene = scene_from_dict(bpy_process.export_scene(SCENE)).with_resolution(RESOLUTION)
    prepared = Prepared(scene)
    samples = RESOLUTION[0] * RESOLUTION[1] * SPP
    baseline = best_of(2, lambda: baseline_render(scene, SPP))
    rows = []
    setup = {}
    start = time.perf_counter()
    centres = prepared.centre                           # hits and normals: every per-pixel sampler
    centre_seconds = time.perf_counter() - start
    start = time.perf_counter()
    centres.footprints                                  # the footprint samplers only
    footprint_seconds = time.perf_counter() - start
    for name in samplers.SAMPLERS:
        start = time.perf_counter()
        pattern = samplers.make(name, SPP, 0, centres, 4.0)
        setup[name] = time.perf_counter() - start        # first call: lattice searches, cached per process
        seconds = best_of(3, lambda: render(prepared, pattern))
        again = best_of(3, lambda: samplers.make(name, SPP, 0, centres, 4.0))   # per image, searches cached
        rows.append({"what": f"engine {name}, {SPP} spp", "seconds": seconds, "samples_per_second": samples / seconds,
                     "speedup_over_baseline": baseline / seconds, "setup_seconds": setup[name],
                     "per_image_setup_seconds": again})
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
    footprint16 = next(r for r in rows if r["what"].startswith("engine footprint,"))

    def per_image(row, extra=0.0):
        return row["seconds"] + row["per_image_setup_seconds"] + centre_seconds + extra
    result = {
        "resolution": list(RESOLUTION), "spp": SPP, "cpus": os.cpu_count(), "machine": platform.machine(),
        "python": platform.python_version(),
        "baseline": {"what": "plain numpy ray tracing, float64, one thread, jittered 16 spp", "seconds": baseline,
                     "samples_per_second": samples / baseline},
        "rows": rows,
        "targets": {"engine_16spp_seconds": 0.2, "engine_16spp_measured": engine16["seconds"],
                    "footprint_over_anisotropic": footprint16["seconds"] / engine16["seconds"],
                    "footprint_over_anisotropic_per_image": per_image(footprint16, footprint_seconds) / per_image(engine16),
                    "pixel_centres_seconds": centre_seconds, "footprints_seconds": footprint_seconds,
                    "footprint_over_anisotropic_target": 1.5,
                    "reference_4096spp_seconds": 30.0, "reference_4096spp_measured": ref_seconds},
    }
    os.makedirs(args.out, exist_ok=True)
    write_text(os.path.join(args.out, "checkerboard.json"), json.dumps(result, indent=1) + "\n")
    lines = [f"# Checkerboard renderer ({RESOLUTION[0]} x {RESOLUTION[1]}, sample scene)", "",
             f"Baseline (same run): {result['baseline']['what']}: {baseline:.3f} s "
             f"({samples / baseline / 1e6:.1f} M samples/s). {os.cpu_count()} CPUs, Python {platform.python_version()}.",
             "", "| what | seconds | M samples/s | speed-up over baseline | sampler set-up s, first / again |",
             "|---|---:|---:|---:|---:|"]
    for row in rows:
        setup_text = f"{row['setup_seconds']:.3f} / {row['per_image_setup_seconds']:.3f}" if "setup_seconds" in row else ""
        lines.append(f"| {row['what']} | {row['seconds']:.3f} | {row['samples_per_second'] / 1e6:.1f} | "
                     f"{row['speedup_over_baseline']:.1f}x | {setup_text} |")
    lines += ["", f"Targets of issue 5: {SPP} spp within 0.2 s (measured {engine16['seconds']:.3f} s for the "
                  f"anisotropic sampler); reference at {REFERENCE_SPP} spp within 30 s (measured {ref_seconds:.1f} s).",
              f"Target of issue 14: the footprint sampler renders within 1.5x of the paper's anisotropic sampler "
              f"(measured: {footprint16['seconds'] / engine16['seconds']:.2f}x for sampling and shading; "
              f"{per_image(footprint16, footprint_seconds) / per_image(engine16):.2f}x per image, counting each "
              f"sampler's set-up with its lattice searches cached, the pixel-centre hits ({centre_seconds:.3f} s, both) "
              f"and the footprints ({footprint_seconds:.3f} s, footprint only); the first image also searches: "
              f"{footprint16['setup_seconds']:.2f} s against {engine16['setup_seconds']:.2f} s)."]
    write_text(os.path.join(args.out, "checkerboard.md"), "\n".join(lines) + "\n")
    print("\n".join(lines))
    if not args.no_quality:
        data = quality(scene, args.out)
        print(json.dumps(data["targets"]))


if __name__ == "__main__":
    main()
