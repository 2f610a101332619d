"""Lattice texture benchmark: the Figure 13/14 comparison and bake/reconstruction speed.

    python bench/texture_bench.py [--out bench/results]

Writes OUT/texture.md and OUT/texture.json (plus plots and crop sheets).
Speed: a 1024 x 1024 RGB source (the wood grain upsampled bilinearly) to
16384 points; every time is the median of REPEATS runs, and is also given
as a ratio to the regular-grid baseline measured in the same run (box
filter to 128 x 128, and its upsampling back to 1024 x 1024).
"""
import argparse
import json
import os
import platform
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from rank1_lattice.texture import baselines, choose, compare, image_io  # noqa: E402
from rank1_lattice.texture.geometry import aspect_of  # noqa: E402
from rank1_lattice.texture.lattice_texture import bake  # noqa: E402
from rank1_lattice.texture.reconstruct import reconstruct  # noqa: E402

REPEATS = 5
SIZE = 1024
N = 16384
TARGETS = {"fit": 2.0, "tensor": 0.5, "reconstruct_nearest": 0.2}   # seconds, from the issue


def median_time(function):
    times = []
    for _ in range(REPEATS):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def speed():
    wood = image_io.read_image(compare.sample_paths()[0][1])
    pixels = baselines.bilinear_up(wood.pixels, SIZE, SIZE)
    source = image_io.Image(pixels, wood.channels, "wood 1024")
    aspect = aspect_of(SIZE, SIZE)
    side = int(N ** 0.5)
    timings = {"regular_bake": median_time(lambda: baselines.box_down(pixels, side, side))}
    small = baselines.box_down(pixels, side, side)
    timings["regular_nearest_up"] = median_time(lambda: baselines.nearest_up(small, SIZE, SIZE))
    timings["regular_bilinear_up"] = median_time(lambda: baselines.bilinear_up(small, SIZE, SIZE))
    chosen = {}
    for mode in choose.MODES:
        def run(mode=mode):
            chosen[mode] = choose.choose(pixels, N, aspect, mode)
            return bake(source, chosen[mode].geometry)
        timings[mode] = median_time(run)
    geometry = chosen["tensor"].geometry
    samples = bake(source, geometry)
    for method in ("nearest", "linear"):
        timings[f"reconstruct_{method}"] = median_time(
            lambda method=method: reconstruct(geometry, samples, SIZE, SIZE, method))
    ratios = {key: timings[key] / timings["regular_bake"] for key in choose.MODES}
    ratios["reconstruct_nearest"] = timings["reconstruct_nearest"] / timings["regular_nearest_up"]
    ratios["reconstruct_linear"] = timings["reconstruct_linear"] / timings["regular_bilinear_up"]
    return {"size": SIZE, "n": N, "repeats": REPEATS, "seconds": timings, "ratios": ratios,
            "targets_seconds": TARGETS, "machine": f"{platform.machine()}, {os.cpu_count()} CPUs, "
                                                   f"Python {platform.python_version()}"}


def speed_markdown(result):
    t, r = result["seconds"], result["ratios"]
    rows = [("bake, fit mode (choose + Voronoi averages)", "fit", "regular_bake"),
            ("bake, tensor mode", "tensor", "regular_bake"),
            ("bake, paper mode", "paper", "regular_bake"),
            ("reconstruct 1024 x 1024, nearest", "reconstruct_nearest", "regular_nearest_up"),
            ("reconstruct 1024 x 1024, linear", "reconstruct_linear", "regular_bilinear_up")]
    lines = ["## Speed", "",
             f"{result['size']} x {result['size']} RGB source to {result['n']} points, median of "
             f"{result['repeats']} runs on {result['machine']}. Baseline in the same run: the regular grid "
             f"(box filter to 128 x 128: {t['regular_bake'] * 1e3:.1f} ms; nearest upsampling "
             f"{t['regular_nearest_up'] * 1e3:.1f} ms; bilinear {t['regular_bilinear_up'] * 1e3:.1f} ms).", "",
             "| step | seconds | ratio to the regular-grid step | issue's target |", "|---|---|---|---|"]
    for label, key, _ in rows:
        target = result["targets_seconds"].get(key)
        lines.append(f"| {label} | {t[key]:.3f} | {r[key]:.1f}x | {f'{target} s' if target else '-'} |")
    return "\n".join(lines) + "\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=os.path.join("bench", "results"))
    args = parser.parse_args()
    start = time.perf_counter()
    summary = compare.run(args.out)
    result = speed()
    with open(os.path.join(args.out, "texture.md"), "a") as handle:
        handle.write("\n" + speed_markdown(result))
    path = os.path.join(args.out, "texture.json")
    with open(path) as handle:
        data = json.load(handle)
    data["speed"] = result
    with open(path, "w") as handle:
        json.dump(data, handle, indent=1)
    print(f"texture bench: {os.path.join(args.out, 'texture.md')} ({time.perf_counter() - start:.0f} s); "
          f"paper claim: {compare.claim_text(summary['paper_claim'])}")


if __name__ == "__main__":
    main()
