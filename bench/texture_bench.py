"""Lattice texture benchmark: the default bake on the tuning and a held-out set, Figures 13/14, speed.

    python bench/texture_bench.py [--out bench/results]

Writes OUT/texture.md and OUT/texture.json (plus plots and crop sheets in
OUT/texture_figures/), replacing the previous run's files.

Quality: the default bake (`rank1 bake IMAGE --n 16384`: fit mode, linear
reconstruction, least-squares samples) of every image, as vs_plain (MSE over
that of the plain texture a user would make: box or Lanczos-3 downscale to the
same texel count, bilinear, the better) and vs_same (over the regular grid
with the same samples and reconstruction).  The defaults were chosen on the
three bundled samples only (the tuning set); the held-out set is generated
here or read from images that ship inside installed packages, and was not
looked at while choosing them.

Speed: a 1024 x 1024 RGB source (the wood grain upsampled bilinearly) to
16384 texels, median of REPEATS runs, with the plain texture's own steps
measured in the same run as the baseline.
"""
import argparse
import importlib.util
import json
import math
import os
import platform
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from rank1_lattice.texture import baselines, compare, image_io, pipeline, structure_tensor  # noqa: E402
from rank1_lattice.texture.reconstruct import reconstruct  # noqa: E402

N = 16384
SIZE = 1024
REPEATS = 3
FIGURE_NS = (1024, 4096, 16384)     # `rank1 reproduce` adds 65536; left out here to keep the bench short
MAX_WIDTH = 1024          # larger held-out photos are box-filtered to this width first (smaller than 4 n pixels: left out)
TARGETS = {"oriented_mean_vs_plain": 0.6, "oriented_each_vs_plain": 0.75, "oriented_vs_same": 1.0,
           "other_each_vs_plain": 1.0, "bake_seconds": 2.0, "reconstruct_seconds": 0.3}


# ----------------------------------------------------------------- the held-out set
def _grid(width, height):
    x = np.arange(width)[None, :] + 0.5
    y = height - np.arange(height)[:, None] - 0.5             # y up, as the lattice's domain
    return x, y


def _smooth_noise(width, height, spacing, rng):
    """Value noise: a random grid every `spacing` pixels, bilinearly interpolated, values in [0, 1]."""
    small = rng.random((int(height / spacing) + 2, int(width / spacing) + 2, 1)).astype(np.float32)
    return baselines.bilinear_up(small, width, height)[..., 0]


def _colour(value, gains):
    return np.clip(value[..., None] * np.asarray(gains, np.float32)[None, None, :], 0.0, None).astype(np.float32)


def grating(angle, period, width=512, height=512, seed=0):
    """An oriented sinusoidal grating whose contrast varies slowly (a fabric or a record groove)."""
    rng = np.random.default_rng(seed)
    x, y = _grid(width, height)
    a = math.radians(angle)
    phase = (math.cos(a) * x + math.sin(a) * y) * 2 * math.pi / period
    contrast = 0.2 + 0.25 * _smooth_noise(width, height, 96, rng)
    return _colour(0.5 + contrast * np.sin(phase), rng.uniform(0.5, 1.0, 3))


def brushed_metal(angle, width=512, height=512, seed=0):
    """Streaks: fine random variation across the direction, slow variation along it."""
    rng = np.random.default_rng(seed)
    x, y = _grid(width, height)
    a = math.radians(angle)
    across = -math.sin(a) * x + math.cos(a) * y
    along = math.cos(a) * x + math.sin(a) * y
    offset = -across.min()
    fine = rng.random(int(across.max() + offset) + 3)
    position = (across + offset) / 1.3
    k = np.floor(position).astype(np.int64)
    f = position - k
    streak = fine[k % len(fine)] * (1 - f) + fine[(k + 1) % len(fine)] * f
    slow = 0.85 + 0.15 * np.sin(along / 57.0 + 2 * np.sin(across / 31.0))
    return _colour(0.35 + 0.3 * streak * slow, (0.92, 0.93, 0.95))


def rings(width=512, height=512, seed=0):
    """Wood of another make: rings around a far-away axis, warped by value noise."""
    rng = np.random.default_rng(seed)
    x, y = _grid(width, height)
    radius = np.hypot(x + 1.7 * width, y - 0.3 * height)
    warp = 6.0 * _smooth_noise(width, height, 64, rng) + 1.5 * _smooth_noise(width, height, 16, rng)
    value = 0.5 + 0.35 * np.sin(2 * math.pi * (radius + warp) / 11.0) ** 3
    return _colour(value, (0.75, 0.5, 0.3))


def isotropic_noise(sigma, width=512, height=512, seed=0):
    """White noise blurred by a Gaussian of sigma pixels, per channel, stretched to [0.1, 0.9]."""
    rng = np.random.default_rng(seed)
    noise = rng.standard_normal((height, width, 3)).astype(np.float32)
    g, _ = structure_tensor.gaussian_kernels(sigma)
    blurred = structure_tensor.filter_axis(structure_tensor.filter_axis(noise, g, 0), g, 1)
    low, high = np.percentile(blurred, (1, 99))
    return np.clip(0.1 + 0.8 * (blurred - low) / (high - low), 0.0, 1.0).astype(np.float32)


def fractal_noise(width=512, height=512, seed=0, spacings=(128, 64, 32, 16, 8)):
    """Isotropic value noise over octaves (clouds, stone).  With the default spacings its knots
    fall on every other texel centre of a 128 x 128 grid, which favours the plain texture."""
    rng = np.random.default_rng(seed)
    value = sum(_smooth_noise(width, height, s, rng) * 0.5 ** k for k, s in enumerate(spacings))
    return _colour(0.1 + 0.8 * (value - value.min()) / (value.max() - value.min()), (0.8, 0.8, 0.75))


def package_images():
    """Photos and HDRs shipped by installed packages (never the bundled samples' own files)."""
    found = []
    bpy_spec = importlib.util.find_spec("bpy")
    if bpy_spec is not None and bpy_spec.origin:
        root = os.path.dirname(bpy_spec.origin)
        for version in sorted(os.listdir(root)):
            world = os.path.join(root, version, "datafiles", "studiolights", "world")
            if os.path.isdir(world):
                found += [(f"bpy {name}", os.path.join(world, name)) for name in ("forest.exr", "city.exr",
                                                                                 "interior.exr", "sunrise.exr")]
                break
        beach = os.path.join(root, "lib", "usd", "hdx", "resources", "textures", "StinsonBeach.hdr")
        if os.path.isfile(beach):
            found.append(("usd StinsonBeach.hdr", beach))
    mpl_spec = importlib.util.find_spec("matplotlib")
    if mpl_spec is not None and mpl_spec.origin:
        pack = os.path.join(os.path.dirname(mpl_spec.origin), "mpl-data", "sample_data",
                            "Minduka_Present_Blue_Pack.png")
        if os.path.isfile(pack):
            found.append(("matplotlib Minduka_Present_Blue_Pack.png", pack))
    return [(name, path) for name, path in found if os.path.isfile(path)]


def held_out():
    """[(name, kind, Image)]: kind "oriented" or "other"."""
    images = [(f"grating {a} deg, period {p} px", "oriented", grating(a, p, seed=k))
              for k, (a, p) in enumerate(((15, 6), (50, 11), (105, 23), (160, 8)))]
    images += [("grating 75 deg, period 5 px, 1024x512", "oriented", grating(75, 5, 1024, 512, seed=9)),
               ("brushed metal 0 deg", "oriented", brushed_metal(0, seed=1)),
               ("brushed metal 35 deg", "oriented", brushed_metal(35, seed=2)),
               ("wood rings", "oriented", rings(seed=3)),
               ("isotropic noise, sigma 1.5 px", "other", isotropic_noise(1.5, seed=4)),
               ("isotropic noise, sigma 4 px", "other", isotropic_noise(4.0, seed=5)),
               ("fractal value noise, grid-aligned knots", "other", fractal_noise(seed=6)),
               ("fractal value noise, knots 97/43/19/9 px", "other", fractal_noise(seed=7, spacings=(97, 43, 19, 9)))]
    out = [(name, kind, image_io.Image(pixels, ("R", "G", "B"), name)) for name, kind, pixels in images]
    for name, path in package_images():
        image = image_io.read_image(path)
        if image.width * image.height < 4 * N:        # a texture of n texels would hold it nearly exactly
            continue
        if image.width > MAX_WIDTH:
            h = max(1, round(image.height * MAX_WIDTH / image.width))
            image = image_io.Image(baselines.box_down(image.pixels, MAX_WIDTH, h), image.channels, name)
        out.append((name, "other", image))
    return out


# ----------------------------------------------------------------- the default bake on each image
def default_bake(name, kind, image):
    result = pipeline.bake_image(image, N)
    record = result.record()
    return {"image": name, "kind": kind, "size": [image.width, image.height], "chosen": record["chosen"],
            "n": record["n"], "g": record["g"], "w": record["w"], "vs_plain": record["vs_plain"],
            "vs_same": record["vs_same"], "vs_mmd": record["vs_mmd"], "plain_prefilter": record["plain_prefilter"],
            "mse": record["mse"], "seconds": record["seconds"]}


def geometric_mean(values):
    return math.exp(sum(math.log(v) for v in values) / len(values)) if values else float("nan")


def summarise(rows):
    out = {}
    for kind in ("oriented", "other"):
        ratios = [r["vs_plain"] for r in rows if r["kind"] == kind]
        same = [r["vs_same"] for r in rows if r["kind"] == kind]
        if ratios:
            out[kind] = {"count": len(ratios), "mean_vs_plain": geometric_mean(ratios), "max_vs_plain": max(ratios),
                         "mean_vs_same": geometric_mean(same), "max_vs_same": max(same)}
    return out


def table(title, rows):
    lines = [f"### {title}", "", "| image | size | kind | chosen | n | g | w | vs_plain | vs_same | vs_mmd | "
             "plain prefilter | seconds |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['image']} | {r['size'][0]}x{r['size'][1]} | {r['kind']} | {r['chosen']} | {r['n']} | "
                     f"({r['g'][0]},{r['g'][1]}) | {r['w']:.2f} | {r['vs_plain']:.3f} | {r['vs_same']:.3f} | "
                     f"{r['vs_mmd']:.3f} | {r['plain_prefilter']} | {r['seconds']:.2f} |")
    lines.append("")
    for kind, s in summarise(rows).items():
        lines.append(f"- {kind} ({s['count']}): vs_plain geometric mean {s['mean_vs_plain']:.3f}, largest "
                     f"{s['max_vs_plain']:.3f}; vs_same geometric mean {s['mean_vs_same']:.3f}, largest "
                     f"{s['max_vs_same']:.3f}")
    return "\n".join(lines) + "\n"


def verdicts(held, speed_result):
    s = summarise(held)
    oriented, other = s.get("oriented", {}), s.get("other", {})
    t = speed_result["seconds"]
    checks = [
        ("held-out oriented: vs_plain geometric mean <= 0.6", oriented.get("mean_vs_plain", math.inf) <= 0.6,
         f"{oriented.get('mean_vs_plain', math.nan):.3f}"),
        ("held-out oriented: vs_plain <= 0.75 on every image", oriented.get("max_vs_plain", math.inf) <= 0.75,
         f"largest {oriented.get('max_vs_plain', math.nan):.3f}"),
        ("held-out oriented: vs_same < 1 on every image", oriented.get("max_vs_same", math.inf) < 1.0,
         f"largest {oriented.get('max_vs_same', math.nan):.3f}"),
        ("held-out non-oriented: vs_plain <= 1 on every image", other.get("max_vs_plain", math.inf) <= 1.0,
         f"largest {other.get('max_vs_plain', math.nan):.3f}"),
        ("default bake 1024x1024 RGB -> 16384 texels <= 2 s", t["bake"] <= 2.0,
         f"{t['bake']:.2f} s wall, {t['bake_cpu']:.2f} s CPU"),
        ("reconstruction at 1024x1024 <= 0.3 s", t["reconstruct_linear"] <= 0.3, f"{t['reconstruct_linear']:.3f} s"),
    ]
    lines = ["### Targets (issue 10)", "", "| target | met | measured |", "|---|---|---|"]
    lines += [f"| {label} | {'yes' if ok else '**no**'} | {value} |" for label, ok, value in checks]
    return "\n".join(lines) + "\n", [{"target": label, "met": ok, "measured": value} for label, ok, value in checks]


# ----------------------------------------------------------------- speed
def median_time(function, cpu=None):
    """Median wall seconds of REPEATS runs; with a dict `cpu`, its "seconds" gets the median CPU
    seconds of this process (close to the wall time of an unloaded machine: numpy here is one thread)."""
    times, cpu_times = [], []
    for _ in range(REPEATS):
        start, start_cpu = time.perf_counter(), time.process_time()
        function()
        times.append(time.perf_counter() - start)
        cpu_times.append(time.process_time() - start_cpu)
    if cpu is not None:
        cpu["seconds"] = statistics.median(cpu_times)
    return statistics.median(times)


def speed():
    load = os.getloadavg()[0]
    wood = image_io.read_image(compare.sample_paths()[0][1])
    pixels = baselines.bilinear_up(wood.pixels, SIZE, SIZE)
    source = image_io.Image(pixels, wood.channels, "wood 1024")
    w, h = baselines.grid_size(N, SIZE, SIZE)
    small = baselines.box_down(pixels, w, h)
    timings = {"plain_box_down": median_time(lambda: baselines.box_down(pixels, w, h)),
               "plain_lanczos_down": median_time(lambda: baselines.lanczos_down(pixels, w, h)),
               "plain_bilinear_up": median_time(lambda: baselines.bilinear_up(small, SIZE, SIZE))}
    kept = {}

    def bake():
        kept["result"] = pipeline.bake_image(source, N, baselines_too=False)
    cpu = {}
    timings["bake"] = median_time(bake, cpu)
    timings["bake_cpu"] = cpu["seconds"]
    timings["bake_with_report"] = median_time(lambda: pipeline.bake_image(source, N))
    result = kept["result"]
    timings["bake_parts"] = {k: v for k, v in result.seconds.items()}
    geometry, samples = result.texture.geometry, result.texture.samples
    for method in ("nearest", "linear"):
        timings[f"reconstruct_{method}"] = median_time(
            lambda method=method: reconstruct(geometry, samples, SIZE, SIZE, method, pad=result.texture.pad), cpu)
        timings[f"reconstruct_{method}_cpu"] = cpu["seconds"]
    ratios = {"bake": timings["bake"] / timings["plain_box_down"],
              "reconstruct_linear": timings["reconstruct_linear"] / timings["plain_bilinear_up"],
              "reconstruct_nearest": timings["reconstruct_nearest"] / timings["plain_bilinear_up"]}
    return {"size": SIZE, "n": N, "repeats": REPEATS, "seconds": timings, "ratios": ratios, "load": load,
            "chosen": result.chosen, "machine": f"{platform.machine()}, {os.cpu_count()} CPUs, "
                                                f"Python {platform.python_version()}"}


def speed_markdown(result):
    t, r = result["seconds"], result["ratios"]
    parts = ", ".join(f"{k} {v:.2f} s" for k, v in t["bake_parts"].items() if k != "total")
    return "\n".join([
        "### Speed", "",
        f"{result['size']} x {result['size']} RGB (the wood grain upsampled) to {result['n']} texels, median of "
        f"{result['repeats']} runs on {result['machine']}, shared with other jobs (load average "
        f"{result['load']:.1f} at the start). Baseline in the same run, the "
        f"plain texture: box downscale {t['plain_box_down'] * 1e3:.0f} ms, Lanczos-3 downscale "
        f"{t['plain_lanczos_down'] * 1e3:.0f} ms, bilinear upscale {t['plain_bilinear_up'] * 1e3:.0f} ms.", "",
        "| step | wall seconds | CPU seconds | ratio to the plain texture's step (wall) |", "|---|---|---|---|",
        f"| default bake (choose by measured error, fitted samples) | {t['bake']:.2f} | {t['bake_cpu']:.2f} | "
        f"{r['bake']:.0f}x box downscale |",
        f"| default bake with the report's baselines (what `rank1 bake` runs) | {t['bake_with_report']:.2f} | - | - |",
        f"| reconstruction 1024 x 1024, linear | {t['reconstruct_linear']:.3f} | {t['reconstruct_linear_cpu']:.3f} | "
        f"{r['reconstruct_linear']:.1f}x bilinear upscale |",
        f"| reconstruction 1024 x 1024, nearest | {t['reconstruct_nearest']:.3f} | {t['reconstruct_nearest_cpu']:.3f} | "
        f"{r['reconstruct_nearest']:.1f}x bilinear upscale |",
        "", f"Parts of one default bake: {parts} (lattice chosen: {result['chosen']}).", ""])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=os.path.join("bench", "results"))
    args = parser.parse_args()
    start = time.perf_counter()
    tuning = [default_bake(name, "tuning", image_io.read_image(path)) for name, path in compare.sample_paths()]
    held = [default_bake(name, kind, image) for name, kind, image in held_out()]
    speed_result = speed()
    target_text, target_rows = verdicts(held, speed_result)
    text = "\n".join([
        "## Default bake (fit mode, linear, least-squares samples) at n = 16384", "",
        "vs_plain: the bake's MSE over the plain texture's (box or Lanczos-3 downscale to the same texel "
        "count, bilinear upscale: what an image editor and Blender's Linear Image Texture give; the better of "
        "the two). vs_same: over the regular grid with the same samples (least squares) and reconstruction "
        "(bilinear). Below 1 is better. chosen: which candidate fit mode measured best (anisotropic lattice, "
        "MMD lattice, or the regular grid as a rank-1 lattice).", "",
        table("Tuning set: the three bundled samples (the defaults were chosen on these)", tuning),
        table("Held-out set (generated here, or shipped by installed packages; not tuned on)", held),
        target_text, speed_markdown(speed_result),
        "## Figures 13 and 14: every mode, both reconstructions, n = 1024 to 16384 (bundled samples)", ""])
    summary = compare.run(args.out, ns=FIGURE_NS, overwrite=True, extra_markdown=text + "\n")
    path = os.path.join(args.out, "texture.json")
    with open(path) as handle:
        data = json.load(handle)
    data.update({"default_bake": {"tuning": tuning, "held_out": held, "summary": summarise(held),
                                  "targets": target_rows}, "speed": speed_result})
    compare.write_text(path, json.dumps(data, indent=1), overwrite=True)
    print(f"texture bench: {os.path.join(args.out, 'texture.md')} ({time.perf_counter() - start:.0f} s)")
    for row in target_rows:
        print(f"  {'met ' if row['met'] else 'MISS'} {row['target']}: {row['measured']}")
    print(f"  {compare.claim_text(summary['paper_claim'])}")


if __name__ == "__main__":
    main()
