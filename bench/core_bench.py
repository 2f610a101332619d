"""Benchmark of the exact core: speed against error, and the issue's speed targets.

Writes OUT/core.md and OUT/core.json (the same numbers).  Every time is the
best of a few runs on one core (the core is single-threaded); targets are
reported beside the measurement and as ratios to a baseline measured in
the same run, never asserted.

    python bench/core_bench.py --out bench/results
"""
import argparse
import json
import math
import os
import platform
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
import rank1_lattice as r1  # noqa: E402
from rank1_lattice.fileio import atomic_output  # noqa: E402

DECADES = [10**e for e in range(3, 13)]
SLOW_LIMIT = 10**6            # exhaustive and korobov are O(n log n): up to 10^6 only
RING_WIDTHS = (2, 4, 6, 8, 12)
SWEEP = range(4, 10001)
COMPLEXITY = {
    "exact": "O(√n log n): about √n candidates (notes §3)",
    "ring": "O(√n log n) (paper §2.1)",
    "korobov": "O(n log n)",
    "exhaustive": "O(ψ(n) log n) (paper's naive scan: O(n² log n))",
}


def best_time(function, budget=0.3, repeats=7):
    """Best wall time of up to `repeats` calls, stopping once `budget` seconds are spent."""
    times, spent = [], 0.0
    while len(times) < repeats and (not times or spent < budget):
        start = time.perf_counter()
        value = function()
        elapsed = time.perf_counter() - start
        times.append(elapsed)
        spent += elapsed
    return min(times), value


def decade_table():
    rows = []
    for n in DECADES:
        exact_t, exact = best_time(lambda: r1.search(n, "exact"))
        ring_t, _ = best_time(lambda: r1.search(n, "ring", k=6))
        for method in ("exact", "ring", "korobov", "exhaustive"):
            if method in ("korobov", "exhaustive") and n > SLOW_LIMIT:
                continue
            seconds, result = (exact_t, exact) if method == "exact" else best_time(
                lambda: r1.search(n, method, k=6), budget=0.5, repeats=3)
            rows.append({"n": n, "method": method, "seconds": seconds, "g": list(result.g),
                         "min_dist_sq": result.min_dist_sq, "bound_ratio": result.bound_ratio,
                         "optimal": result.min_dist_sq == exact.min_dist_sq,
                         "ratio_to_ring6": seconds / ring_t})
        print(f"n={n}: exact {exact_t * 1e3:.3f} ms, ring {ring_t * 1e3:.3f} ms", file=sys.stderr)
    return rows


def ring_sweep():
    """Ring width k against exact over n = 4..10000: total time and share of optimal answers."""
    start = time.perf_counter()
    exact = {n: r1.search(n, "exact").min_dist_sq for n in SWEEP}
    rows = [{"k": "exact", "seconds": time.perf_counter() - start, "optimal": len(SWEEP),
             "share": 1.0, "empty": 0, "worst_ratio": 1.0}]
    for k in RING_WIDTHS:
        optimal = empty = 0
        worst = 1.0
        start = time.perf_counter()
        for n in SWEEP:
            try:
                sq = r1.search(n, "ring", k=k).min_dist_sq
            except ValueError:  # the ring holds no generator
                empty += 1
                continue
            optimal += sq == exact[n]
            worst = min(worst, math.sqrt(sq / exact[n]))
        rows.append({"k": k, "seconds": time.perf_counter() - start, "optimal": optimal,
                     "share": optimal / len(SWEEP), "empty": empty, "worst_ratio": worst})
    return rows


def target_rows():
    """The issue's "speed to reach" list, each beside a baseline measured now."""
    rows = []

    def add(name, seconds, target, baseline_name, baseline_seconds, complexity):
        rows.append({"item": name, "seconds": seconds, "target": target, "met": seconds <= target,
                     "baseline": baseline_name, "baseline_seconds": baseline_seconds,
                     "ratio": seconds / baseline_seconds, "complexity": complexity})

    for n, target in [(10**6, 1e-3), ((1 << 31) - 1, 20e-3), (1 << 40, 0.5), (1 << 50, None), (1 << 61, None)]:
        seconds, _ = best_time(lambda: r1.search(n, "exact"), budget=1.0, repeats=5)
        ring, _ = best_time(lambda: r1.search(n, "ring", k=6), budget=1.0, repeats=3)
        add(f"exact, n = {_name(n)}", seconds, target if target else math.inf,
            "ring k=6, same n", ring, COMPLEXITY["exact"])
        rows[-1]["exact_not_slower_than_ring"] = seconds <= ring
    n = 10**6
    ring, _ = best_time(lambda: r1.search(n, "ring", k=6))
    for method, target in [("exhaustive", 1.0), ("korobov", 0.3)]:
        seconds, _ = best_time(lambda: r1.search(n, method), budget=1.0, repeats=3)
        add(f"{method}, n = 10^6", seconds, target, "ring k=6, same n", ring, COMPLEXITY[method])

    aniso_full_16k, _ = best_time(lambda: r1.anisotropic_search(16384, 0.3, angle=303, method="exhaustive"))
    seconds, _ = best_time(lambda: r1.anisotropic_search(16384, 0.3, angle=303, method="fast"))
    add("anisotropic fast, n = 16384", seconds, 5e-3, "anisotropic exhaustive, n = 16384", aniso_full_16k,
        "about √n candidate shortest vectors (notes §4)")
    add("anisotropic exhaustive, n = 16384", aniso_full_16k, math.inf, "anisotropic fast, n = 16384", seconds,
        "O(ψ(n) log n) (paper: O(n² log n))")
    seconds, _ = best_time(lambda: r1.anisotropic_search(10**6, 0.3, angle=303, method="exhaustive"),
                           budget=1.0, repeats=2)
    fast, _ = best_time(lambda: r1.anisotropic_search(10**6, 0.3, angle=303, method="fast"))
    add("anisotropic exhaustive, n = 10^6", seconds, 2.0, "anisotropic fast, n = 10^6", fast,
        "O(ψ(n) log n) (paper: O(n² log n))")

    full, _ = best_time(lambda: r1.sequence_search(3, 7, method="exhaustive"), budget=1.0, repeats=2)
    seconds, _ = best_time(lambda: r1.sequence_search(3, 7, method="restricted"))
    add("sequence restricted, b = 3, m_max = 7", seconds, 50e-3, "sequence exhaustive, same b, m_max", full,
        "O(√n_max log n_max) (paper)")
    add("sequence exhaustive, b = 3, m_max = 7", full, 30.0, "sequence restricted, same b, m_max", seconds,
        "O(n_max² log n_max) (paper)")

    n, g = 1 << 24, (1, 6_475_471)
    numpy_t, _ = best_time(lambda: _numpy_points(n, g))
    seconds, _ = best_time(lambda: r1.points(n, g))
    add("points, 16,777,216 float64", seconds, 0.3, "the same points in numpy (int64 ops)", numpy_t, "O(n)")
    return rows


def _numpy_points(n, g):
    i = np.arange(n, dtype=np.int64)
    out = np.empty((n, 2))
    out[:, 0] = (i * g[0] % n) / n
    out[:, 1] = (i * g[1] % n) / n
    return out


def _name(n):
    for base, label in [(2, "2^"), (10, "10^")]:
        e = round(math.log(n, base))
        if base ** e == n:
            return f"{label}{e}"
        if base ** e - 1 == n:
            return f"{label}{e}-1"
    return str(n)


def _ms(seconds):
    return "∞" if seconds == math.inf else f"{seconds * 1e3:.3f} ms" if seconds < 1 else f"{seconds:.3f} s"


def markdown(decades, sweep, targets, meta):
    lines = ["# Exact core benchmark", "",
             f"{meta['machine']}; Python {meta['python']}; best of a few runs, one core. "
             f"Total bench time {meta['seconds']:.1f} s.", "",
             "## Searches by n (quality: bound ratio; optimal = same λ1² as exact)", "",
             "| n | method | time | × ring k=6 | bound ratio | optimal | g |", "|---|---|---|---|---|---|---|"]
    for row in decades:
        lines.append(f"| {_name(row['n'])} | {row['method']} | {_ms(row['seconds'])} | "
                     f"{row['ratio_to_ring6']:.2f} | {row['bound_ratio']:.6f} | "
                     f"{'yes' if row['optimal'] else 'no'} | {tuple(row['g'])} |")
    lines += ["", "Complexities: " + "; ".join(f"{m}: {c}" for m, c in COMPLEXITY.items()) + ".", "",
              "## Ring width k against exact, n = 4..10000 (speed against error)", "",
              "| k | total time | optimal answers | share | worst MMD_r/MMD_e | empty rings |",
              "|---|---|---|---|---|---|"]
    for row in sweep:
        lines.append(f"| {row['k']} | {_ms(row['seconds'])} | {row['optimal']} | {100 * row['share']:.2f}% | "
                     f"{row['worst_ratio']:.4f} | {row['empty']} |")
    lines += ["", "## The issue's speed targets", "",
              "| item | measured | target | met | baseline (same run) | baseline time | ratio | complexity |",
              "|---|---|---|---|---|---|---|---|"]
    for row in targets:
        target = "none (reported)" if row["target"] == math.inf else _ms(row["target"])
        met = "—" if row["target"] == math.inf else "yes" if row["met"] else "**MISSED**"
        lines.append(f"| {row['item']} | {_ms(row['seconds'])} | {target} | {met} | {row['baseline']} | "
                     f"{_ms(row['baseline_seconds'])} | {row['ratio']:.3g} | {row['complexity']} |")
    slower = [row["item"] for row in targets if row.get("exact_not_slower_than_ring") is False]
    slower += [f"exact, n = {_name(r['n'])}" for r in decades if r["method"] == "exact" and r["ratio_to_ring6"] > 1]
    missed = [row["item"] for row in targets if not row["met"] and row["target"] != math.inf]
    lines += ["", "Targets missed: " + (", ".join(missed) if missed else "none") + ".",
              "Exact slower than ring k=6 at: " + (", ".join(sorted(set(slower))) if slower else "nowhere") + ".",
              ""]
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="bench/results", help="output folder (default bench/results)")
    args = parser.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    start = time.perf_counter()
    decades = decade_table()
    sweep = ring_sweep()
    targets = target_rows()
    meta = {"machine": f"{platform.machine()} {platform.processor() or platform.platform()}",
            "python": platform.python_version(), "seconds": time.perf_counter() - start}
    data = {"meta": meta, "decades": decades, "ring_sweep": sweep,
            "targets": [{**row, "target": None if row["target"] == math.inf else row["target"]} for row in targets]}
    for name, text in [("core.json", json.dumps(data, indent=1)), ("core.md", markdown(decades, sweep, targets, meta))]:
        with atomic_output(os.path.join(args.out, name), overwrite=True) as tmp:
            with open(tmp, "w", encoding="utf-8") as stream:
                stream.write(text)
    print(f"wrote {args.out}/core.md and core.json in {meta['seconds']:.1f} s", file=sys.stderr)


if __name__ == "__main__":
    main()
