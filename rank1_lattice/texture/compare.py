"""The paper's Figures 13 and 14: lattice textures against the baselines at the same texel count.

For each image and n, under two reconstructions (nearest with cell
averages: the paper's setting; linear with least-squares samples: the
default bake), the MSE against the full-resolution source of
  plain     the plain texture a user would make (box or Lanczos-3, bilinear);
  regular   the regular grid with the same samples and reconstruction;
  mmd       the isotropic MMD lattice, likewise;
  paper, tensor, fit   the lattice each mode chooses, likewise;
with the lattices chosen and the bake time of each mode; a log-log plot of
MSE against n per image and a Figure-13-like sheet of magnified crops.
Every lattice covers the image with the default bake's margin (domain.py).
Every file is written through fileio.atomic_output: nothing is replaced
unless overwrite.  reproduce(out_dir) runs it on the bundled samples.
"""
import json
import math
import os
import time

import numpy as np

from .. import plot
from ..fileio import atomic_output, check_output_path
from . import baselines, choose as choose_mod, domain, image_io
from .geometry import aspect_of
from .lattice_texture import bake_samples
from .reconstruct import reconstruct

# The installed extension carries the samples in sample_images/ (tools/stage_extension.py);
# a checkout has them in sample_scenes/.
_PACKAGE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SAMPLES_DIR = next((folder for folder in (os.path.join(_PACKAGE, "sample_images"),
                                          os.path.join(os.path.dirname(_PACKAGE), "sample_scenes"))
                    if os.path.isdir(folder)), os.path.join(os.path.dirname(_PACKAGE), "sample_scenes"))
SAMPLES = (("wood", "wood/wood.png"), ("courtyard", "images/courtyard.exr"),
           ("grace_hopper", "images/grace_hopper.jpg"))
NS = (1024, 4096, 16384, 65536)
MODES = choose_mod.MODES
SETTINGS = {"nearest": "average", "linear": "fit"}     # reconstruction -> its samples
SHEET_N = 16384
FIGURES = "texture_figures"       # plots and crop sheets, beside texture.md
CROP = 64
ZOOM = 4
LABELS = {"plain": "plain texture", "regular": "regular grid", "mmd": "MMD lattice"}


def sample_paths():
    return [(name, os.path.join(SAMPLES_DIR, rel)) for name, rel in SAMPLES]


def _mse(a, b):
    return float(np.mean((a.astype(np.float64) - b) ** 2))


def _lattice(extended, mask, size, pad, geometry, method):
    """The lattice's reconstruction of the image (domain.py: its margin is fitted with no weight)."""
    samples = bake_samples(extended, geometry, method, SETTINGS[method], mask=mask)
    return reconstruct(geometry, samples, size[0], size[1], method, pad=pad)


def compare_image(image, n, modes=MODES, keep=False):
    """One row: {'n', 'grid', 'mmd_g', 'plain_prefilter', 'mse': {method: {kind: value}}, 'modes': {...}}.

    Every lattice covers the image and the default bake's margin (domain.py), as `rank1 bake` does."""
    pixels = image.pixels
    size = (image.width, image.height)
    pad = domain.pad_for(n, *size)
    extended, mask = domain.padded(pixels, pad)
    aspect = aspect_of(size[0] + pad[0], size[1] + pad[1])
    mse = {m: {} for m in SETTINGS}
    pictures = {}
    plain, plain_prefilter, grid = baselines.plain_texture(pixels, n)
    pictures[("plain", "linear")] = baselines.regular_grid(pixels, n, "linear", plain_prefilter)[0]
    mmd = baselines.mmd_geometry(n, aspect)
    for method, prefilter in SETTINGS.items():
        mse[method]["plain"] = plain
        pictures[("regular", method)] = baselines.regular_grid(pixels, n, method, prefilter)[0]
        pictures[("mmd", method)] = _lattice(extended, mask, size, pad, mmd, method)
    chosen = {}
    for mode in modes:
        for method in SETTINGS:
            start = time.perf_counter()
            choice = choose_mod.choose(extended, n, aspect, mode, method=method, prefilter=SETTINGS[method],
                                       mask=mask)
            pictures[(mode, method)] = _lattice(extended, mask, size, pad, choice.geometry, method)
            seconds = time.perf_counter() - start
            entry = {"g": list(choice.geometry.g), "n": choice.geometry.n, "d": list(choice.direction),
                     "w": choice.width, "chosen": choice.details.get("chosen", "anisotropic"),
                     "bake_seconds": seconds}
            if mode == "paper" and "mean_ratio" in choice.details:
                entry["mean_ratio"] = choice.details["mean_ratio"]
            chosen.setdefault(mode, {})[method] = entry
    for (kind, method), picture in pictures.items():
        if kind != "plain":
            mse[method][kind] = _mse(picture, pixels)
    row = {"n": n, "grid": list(grid), "mmd_g": list(mmd.g), "plain_prefilter": plain_prefilter,
           "mse": mse, "modes": chosen}
    return (row, pictures) if keep else row


def estimate_a_max(rows):
    """A_max making paper's w = 1 - R/A_max closest (least squares) to fit's measured w (nearest)."""
    pairs = [(r["modes"]["paper"]["nearest"]["mean_ratio"], r["modes"]["fit"]["nearest"]["w"]) for r in rows
             if "mean_ratio" in r["modes"].get("paper", {}).get("nearest", {}) and "fit" in r["modes"]]
    top = sum(ratio * (1.0 - w) for ratio, w in pairs)
    bottom = sum(ratio * ratio for ratio, _ in pairs)
    return bottom / top if top > 0 else None


# ----------------------------------------------------------------- pictures
def _display(pixels):
    """Linear (H, W, C) to display RGB in 0..1 (grey repeated, alpha dropped, HDR clipped)."""
    rgb = pixels[..., :3] if pixels.shape[2] >= 3 else np.repeat(pixels[..., :1], 3, axis=2)
    return image_io.linear_to_srgb(rgb)


def crop_box(pixels, size=CROP):
    """(row, col) of the size x size window with the largest variance, on a coarse search grid."""
    height, width, _ = pixels.shape
    size = min(size, height, width)
    best, where = -1.0, (0, 0)
    for r in range(0, height - size + 1, max(1, size // 2)):
        for c in range(0, width - size + 1, max(1, size // 2)):
            v = float(pixels[r:r + size, c:c + size].var())
            if v > best:
                best, where = v, (r, c)
    return where, size


def write_png(pixels, path, overwrite):
    with atomic_output(path, overwrite, suffix=".png") as tmp:
        plot.write_png(pixels, tmp)
    return path


def crop_sheet(image, row, pictures, path, method="linear", overwrite=False):
    """Figure 13: the source with the crop marked, then magnified crops of each representation."""
    (r, c), size = crop_box(image.pixels)
    panel = size * ZOOM
    columns = [(LABELS["plain"], pictures[("plain", "linear")], row["mse"][method]["plain"])]
    columns += [(LABELS[k], pictures[(k, method)], row["mse"][method][k]) for k in ("regular", "mmd")]
    columns += [(f"lattice ({m})", pictures[(m, method)], row["mse"][method][m]) for m in MODES
                if (m, method) in pictures]
    columns.append(("reference", image.pixels, None))
    scale = panel / max(image.height, image.width)
    thumb_h, thumb_w = max(1, round(image.height * scale)), max(1, round(image.width * scale))
    thumb = _display(baselines.box_down(image.pixels, thumb_w, thumb_h))
    box = [round(r * scale), round(c * scale), round((r + size) * scale), round((c + size) * scale)]
    thumb[box[0]:box[2], box[1]] = thumb[box[0]:box[2], box[3] - 1] = (1, 0, 0)
    thumb[box[0], box[1]:box[3]] = thumb[box[2] - 1, box[1]:box[3]] = (1, 0, 0)
    title, gap = 44, 8
    sheet = np.ones((title + panel + gap, (panel + gap) * (len(columns) + 1), 3), dtype=np.float32)
    sheet[title:title + thumb_h, :thumb_w] = thumb
    plot.draw_text(sheet, 4, 18, f"{image.source}, n = {row['n']}", 15)
    plot.draw_text(sheet, 4, 36, f"{method} reconstruction", 13)
    for k, (label, picture, mse) in enumerate(columns, start=1):
        x0 = k * (panel + gap)
        crop = _display(picture[r:r + size, c:c + size])
        sheet[title:title + panel, x0:x0 + panel] = np.kron(crop, np.ones((ZOOM, ZOOM, 1), np.float32))
        plot.draw_text(sheet, x0, 18, label, 14)
        if mse is not None:
            plot.draw_text(sheet, x0, 36, f"MSE {mse:.3e}", 13)
    return write_png(sheet, path, overwrite)


def error_plot(name, rows, path, method="linear", overwrite=False):
    """Figure 14: MSE against n, log-log."""
    ns = [row["n"] for row in rows]
    kinds = ["plain", "regular", "mmd"] + [m for m in MODES if m in rows[0]["mse"][method]]
    series = [(LABELS.get(k, f"lattice ({k})"), ns, [row["mse"][method][k] for row in rows]) for k in kinds]
    pixels = plot.line_plot(series, None, title=f"{name}: MSE vs texel count ({method})",
                            xlabel="n (texels / lattice points)", ylabel="MSE (linear)")
    return write_png(pixels, path, overwrite)


# ----------------------------------------------------------------- tables
def markdown(results, a_max=None):
    lines = []
    kinds = ["plain", "regular", "mmd"] + list(MODES)
    for name, entry in results.items():
        lines.append(f"### {name} ({entry['size'][0]}x{entry['size'][1]}, aspect {entry['aspect'][0]}:{entry['aspect'][1]})")
        lines.append("")
        for method, prefilter in SETTINGS.items():
            lines.append(f"MSE, {method} reconstruction with {prefilter} samples; in brackets: ratio to the "
                         f"plain texture (box or Lanczos-3 downscale, bilinear: the better of the two).")
            lines.append("")
            lines.append("| n | " + " | ".join(kinds) + " |")
            lines.append("|---|" + "---|" * len(kinds))
            for row in entry["rows"]:
                ref = row["mse"][method]["plain"]
                cells = [f"{row['mse'][method][k]:.4e} ({row['mse'][method][k] / ref:.2f})" for k in kinds]
                lines.append(f"| {row['n']} | " + " | ".join(cells) + " |")
            lines.append("")
        lines.append("Lattices chosen (linear; kind, g, d, w) and bake seconds (choose + samples):")
        lines.append("")
        lines.append("| n | grid | plain prefilter | MMD g | " + " | ".join(MODES) + " |")
        lines.append("|---|---|---|---|" + "---|" * len(MODES))
        for row in entry["rows"]:
            cells = []
            for mode in MODES:
                m = row["modes"][mode]["linear"]
                angle = math.degrees(math.atan2(m["d"][1], m["d"][0]))
                cells.append(f"{m['chosen']} g=({m['g'][0]},{m['g'][1]}) d={angle:.1f}deg w={m['w']:.2f} "
                             f"{m['bake_seconds']:.2f}s")
            lines.append(f"| {row['n']} | {row['grid'][0]}x{row['grid'][1]} | {row['plain_prefilter']} | "
                         f"({row['mmd_g'][0]},{row['mmd_g'][1]}) | " + " | ".join(cells) + " |")
        lines.append("")
    if a_max is not None:
        lines.append(f"A_max fitted so that paper's w = 1 - mean(lambda1/lambda2)/A_max is closest to fit's w "
                     f"(nearest, least squares over all rows): {a_max:.2f}.")
        lines.append("")
    return "\n".join(lines)


def paper_claim(results, n=SHEET_N, method="nearest"):
    """The paper's Figure 13 statement, measured on the wood grain: lattice MSE / regular and / MMD."""
    rows = [r for r in results.get("wood", {}).get("rows", []) if r["n"] == n]
    if not rows:
        return None
    mse = rows[0]["mse"][method]
    best = min(MODES, key=lambda m: mse[m])
    return {"n": n, "method": method, "best_mode": best,
            "ratio_to_regular": {m: mse[m] / mse["regular"] for m in MODES},
            "ratio_to_mmd": {m: mse[m] / mse["mmd"] for m in MODES},
            "ratio_to_plain": {m: mse[m] / mse["plain"] for m in MODES}}


def claim_text(claim):
    if claim is None:
        return "The wood-grain sample was not measured at n = 16384."
    r, m = claim["ratio_to_regular"], claim["ratio_to_mmd"]
    parts = ", ".join(f"{mode} {r[mode]:.2f} / {m[mode]:.2f}" for mode in MODES)
    best = claim["best_mode"]
    if r[best] <= 0.6 and m[best] <= 0.6:
        verdict = "about half or less, as the paper reports"
    elif r[best] < 1.0 and m[best] < 1.0:
        verdict = "lower than both, but a smaller gain than the paper's 'about half'"
    else:
        verdict = "not lower than both baselines, unlike the paper"
    return (f"Paper (Figure 13): on wood grain at 16384 pixels the anisotropic lattice has about half the MSE "
            f"of the regular grid and the MMD lattice. Measured here ({claim['method']} reconstruction with cell "
            f"averages, the paper's setting), lattice MSE relative to regular / MMD: {parts}. Best mode {best} "
            f"({r[best]:.2f} / {m[best]:.2f}): {verdict}.")


def outputs(out_dir, names):
    """Every file run() writes for these sample names, relative to out_dir."""
    files = ["texture.json", "texture.md"]
    for name in names:
        files += [os.path.join(FIGURES, f"{name}_crops.png"), os.path.join(FIGURES, f"{name}_mse.png")]
    return [os.path.join(out_dir, f) for f in files]


def run(out_dir, samples=None, ns=NS, sheet_n=SHEET_N, overwrite=False, extra_markdown="", control=None):
    """Run the comparison; write texture.json, texture.md, plots and crop sheets into out_dir.

    Every output is checked before the work starts and written atomically;
    existing files are replaced only with overwrite.  Paths in the JSON are
    relative to out_dir.  A Control, if given, is told the (image, n) steps done.
    """
    samples = samples or sample_paths()
    for path in outputs(out_dir, [name for name, _ in samples]):
        if os.path.isdir(os.path.dirname(path)):
            check_output_path(path, overwrite)
    figures = os.path.join(out_dir, FIGURES)
    os.makedirs(figures, exist_ok=True)
    results, files = {}, []
    for index, (name, path) in enumerate(samples):
        image = image_io.read_image(path)
        rows = []
        for step, n in enumerate(ns):
            if control is not None:
                control.report(index * len(ns) + step, len(samples) * len(ns))
            if n > image.width * image.height:
                continue
            row, pictures = compare_image(image, n, keep=True)
            rows.append(row)
            if n == sheet_n:
                files.append(crop_sheet(image, row, pictures, os.path.join(figures, f"{name}_crops.png"),
                                        overwrite=overwrite))
        results[name] = {"size": [image.width, image.height], "aspect": list(aspect_of(image.width, image.height)),
                         "rows": rows}
        if rows:
            files.append(error_plot(name, rows, os.path.join(figures, f"{name}_mse.png"), overwrite=overwrite))
    a_max = estimate_a_max([row for entry in results.values() for row in entry["rows"]])
    claim = paper_claim(results, sheet_n)
    summary = {"results": results, "a_max_fit": a_max, "paper_claim": claim,
               "files": [os.path.relpath(f, out_dir) for f in files]}
    text = ("# Lattice textures against a plain texture, the regular grid and the MMD lattice (Figures 13, 14)\n\n"
            + claim_text(claim) + "\n\n" + extra_markdown + markdown(results, a_max)
            + "".join(f"![{os.path.basename(f)}]({FIGURES}/{os.path.basename(f)})\n\n" for f in files))
    json_path, table = os.path.join(out_dir, "texture.json"), os.path.join(out_dir, "texture.md")
    write_text(json_path, json.dumps(summary, indent=1), overwrite)
    write_text(table, text, overwrite)
    return {"files": files + [json_path, table], "paper_claim": claim, "a_max_fit": a_max, "results": results}


def write_text(path, text, overwrite=False):
    with atomic_output(path, overwrite) as tmp:
        with open(tmp, "w", encoding="utf-8") as handle:
            handle.write(text)
    return path


def reproduce(out_dir, overwrite=False, control=None):
    """Hook for `rank1 reproduce`: the Figure 13/14 comparison into out_dir."""
    return run(out_dir, overwrite=overwrite, control=control)


def demo(out_dir, n=SHEET_N):
    """`make demo`: the wood grain at n points in every mode: crop sheet, MSE table, index.md.

    The bakes themselves come from `rank1 bake` (mk/texture.mk) as
    wood_<mode>.exr / .json beside; their reconstructions get PNG previews.
    """
    name, path = sample_paths()[0]
    image = image_io.read_image(path)
    row, pictures = compare_image(image, n, keep=True)
    sheet = crop_sheet(image, row, pictures, os.path.join(out_dir, "wood_crops.png"), overwrite=True)
    lines = ["# Lattice textures: wood grain", "",
             f"`{name}` ({image.width}x{image.height}) represented by {n} texels: a plain texture, the regular "
             "grid, the MMD rank-1 lattice and the lattice of each mode (paper Figure 13).", "",
             claim_text(paper_claim({name: {"rows": [row]}}, n)), "",
             f"![crops]({os.path.basename(sheet)})", "", markdown({name: {"size": [image.width, image.height],
                                                                          "aspect": list(aspect_of(image.width, image.height)),
                                                                          "rows": [row]}}), ""]
    for mode in MODES:
        record_path = os.path.join(out_dir, f"wood_{mode}.json")
        recon_path = os.path.join(out_dir, f"wood_{mode}_reconstruction.exr")
        if os.path.exists(record_path):
            with open(record_path) as handle:
                record = json.loads(handle.read().splitlines()[-1])
            lines.append(f"- `rank1 bake --mode {mode}`: {record['chosen']} lattice g = {tuple(record['g'])}, "
                         f"w = {record['w']:.3f}, MSE {record['mse']['lattice']:.3e}, vs_plain "
                         f"{record['vs_plain']:.2f}, vs_same {record['vs_same']:.2f}, {record['seconds']:.2f} s "
                         f"([texture](wood_{mode}.exr), [json](wood_{mode}.json))")
        if os.path.exists(recon_path):
            preview = os.path.join(out_dir, f"wood_{mode}_reconstruction.png")
            image_io.write_preview(preview, image_io.read_exr(recon_path)[0])
            lines.append(f"  ![{mode}]({os.path.basename(preview)})")
    return write_text(os.path.join(out_dir, "index.md"), "\n".join(lines) + "\n", overwrite=True)
