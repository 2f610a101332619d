"""Benchmark of the exact core: speed against error, and the issue's speed targets.

Writes OUT/core.md and OUT/core.json (the same numbers).  Every time is the
best of a few runs of the CPU time of this process (the core is
single-threaded, and CPU time is less disturbed than wall time on a shared
machine); targets are reported beside the measurement and as ratios to a
baseline measured in the same run, never asserted.

    python bench/core_bench.py --out bench/results
"""
import argparse
import json
import math
import os
import platform
import sys
import threading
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
    "exact": "O(√n log n): about √n candidates (docs/exact-search.md#cost)",
    "ring": "O(√n log n) (paper §2.1)",
    "korobov": "O(n log n)",
    "exhaustive": "O(ψ(n) log n) (paper's naive scan: O(n² log n))",
}


def best_time(function, budget=0.3, repeats=7):
    """Best CPU time of up to `repeats` calls, stopping once `budget` seconds are spent."""
    times, spent = [], 0.0
    while len(times) < repeats and (not times or spent < budget):
        start = time.process_time()
        value = function()
        elapsed = time.process_time() - start
        times.append(elapsed)
        spent += elapsed
    return min(times), value


def cancelled_after(budget, function):
    """(wall seconds, CPU seconds, value) of function(control), cancelled after `budget`
    wall seconds (value None).

    The core polls the Control with the GIL released, so a timer thread can
    cancel it; the searches at 2^50 and 2^61 take minutes.
    """
    control = r1.Control()
    timer = threading.Timer(budget, control.cancel)
    timer.start()
    wall, cpu = time.perf_counter(), time.process_time()
    try:
        value = function(control)
    except r1.Cancelled:
        value = None
    finally:
        timer.cancel()
    return time.perf_counter() - wall, time.process_time() - cpu, value


def budgeted_time(function, budget):
    """(CPU seconds, value) of function(control), cancelled after `budget` wall seconds (value None)."""
    _, cpu, value = cancelled_after(budget, function)
    return cpu, value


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
    start = time.process_time()
    exact = {n: r1.search(n, "exact").min_dist_sq for n in SWEEP}
    rows = [{"k": "exact", "seconds": time.process_time() - start, "optimal": len(SWEEP),
             "share": 1.0, "empty": 0, "worst_ratio": 1.0}]
    for k in RING_WIDTHS:
        optimal = empty = 0
        worst = 1.0
        start = time.process_time()
        for n in SWEEP:
            try:
                sq = r1.search(n, "ring", k=k).min_dist_sq
            except ValueError:  # the ring holds no generator
                empty += 1
                continue
            optimal += sq == exact[n]
            worst = min(worst, math.sqrt(sq / exact[n]))
        rows.append({"k": k, "seconds": time.process_time() - start, "optimal": optimal,
                     "share": optimal / len(SWEEP), "empty": empty, "worst_ratio": worst})
    return rows


def target_rows(budget):
    """The issue's "speed to reach" list, each beside a baseline measured now.

    Searches longer than `budget` seconds are cancelled and reported as such.
    """
    rows = []

    def add(name, seconds, target, baseline_name, baseline_seconds, complexity,
            cancelled=False, baseline_cancelled=False, **extra):
        rows.append({"item": name, "seconds": seconds, "cancelled": cancelled, "target": target,
                     "met": None if target is None else not cancelled and seconds <= target,
                     "baseline": baseline_name, "baseline_seconds": baseline_seconds,
                     "baseline_cancelled": baseline_cancelled,
                     "ratio": None if cancelled or baseline_cancelled else seconds / baseline_seconds,
                     "complexity": complexity, **extra})

    for n, target in [(10**6, 1e-3), ((1 << 31) - 1, 20e-3), (1 << 40, 0.5), (1 << 50, None), (1 << 61, None)]:
        seconds, exact = budgeted_time(lambda c: r1.search(n, "exact", control=c), budget)
        if exact and seconds < 1.0:
            seconds, exact = best_time(lambda: r1.search(n, "exact"), budget=1.0, repeats=5)
        ring, ring_result = budgeted_time(lambda c: r1.search(n, "ring", k=6, control=c), budget)
        if ring_result and ring < 1.0:
            ring, ring_result = best_time(lambda: r1.search(n, "ring", k=6), budget=1.0, repeats=3)
        add(f"exact, n = {_name(n)}", seconds, target, "ring k=6, same n", ring, COMPLEXITY["exact"],
            cancelled=exact is None, baseline_cancelled=ring_result is None,
            n=n, bound_ratio=exact.bound_ratio if exact else None,
            exact_not_slower_than_ring=(seconds <= ring) if exact else None)
        print(f"exact at {_name(n)}: {seconds:.3f} s{' (cancelled)' if exact is None else ''}", file=sys.stderr)
    n = 10**6
    ring, _ = best_time(lambda: r1.search(n, "ring", k=6))
    for method, target in [("exhaustive", 1.0), ("korobov", 0.3)]:
        seconds, _ = best_time(lambda: r1.search(n, method), budget=1.0, repeats=3)
        add(f"{method}, n = 10^6", seconds, target, "ring k=6, same n", ring, COMPLEXITY[method])

    aniso = "about √n candidate shortest vectors (docs/anisotropic.md#the-fast-search)"
    aniso_full = "O(ψ(n) log n) (paper: O(n² log n))"
    full_16k, _ = best_time(lambda: r1.anisotropic_search(16384, 0.3, angle=303, method="exhaustive"))
    fast_16k, _ = best_time(lambda: r1.anisotropic_search(16384, 0.3, angle=303, method="fast"))
    add("anisotropic fast, n = 16384", fast_16k, 5e-3, "anisotropic exhaustive, n = 16384", full_16k, aniso)
    add("anisotropic exhaustive, n = 16384", full_16k, None, "anisotropic fast, n = 16384", fast_16k, aniso_full)
    full_1m, _ = best_time(lambda: r1.anisotropic_search(10**6, 0.3, angle=303, method="exhaustive"),
                           budget=1.0, repeats=2)
    fast_1m, _ = best_time(lambda: r1.anisotropic_search(10**6, 0.3, angle=303, method="fast"))
    add("anisotropic exhaustive, n = 10^6", full_1m, 2.0, "anisotropic fast, n = 10^6", fast_1m, aniso_full)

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
    return f"{seconds * 1e3:.3f} ms" if seconds < 1 else f"{seconds:.3f} s"


def markdown(decades, sweep, targets, meta):
    lines = ["# Exact core benchmark", "",
             f"{meta['machine']}; Python {meta['python']}; best CPU time of a few runs, one thread. "
             f"Total bench wall time {meta['seconds']:.1f} s; load average at the start "
             f"{meta['load']}.", "",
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
        target = "none (reported)" if row["target"] is None else _ms(row["target"])
        met = "—" if row["met"] is None else "yes" if row["met"] else "**MISSED**"
        measured = f"> {_ms(row['seconds'])} (cancelled)" if row["cancelled"] else _ms(row["seconds"])
        baseline = (f"> {_ms(row['baseline_seconds'])} (cancelled)" if row["baseline_cancelled"]
                    else _ms(row["baseline_seconds"]))
        ratio = f"{row['ratio']:.3g}" if row["ratio"] is not None else (
            f"< {row['seconds'] / row['baseline_seconds']:.3g}" if not row["cancelled"] else "?")
        lines.append(f"| {row['item']} | {measured} | {target} | {met} | {row['baseline']} | "
                     f"{baseline} | {ratio} | {row['complexity']} |")
    slower = [row["item"] for row in targets if row.get("exact_not_slower_than_ring") is False]
    slower += [f"exact, n = {_name(r['n'])}" for r in decades if r["method"] == "exact" and r["ratio_to_ring6"] > 1]
    missed = [row["item"] for row in targets if row["met"] is False]
    lines += ["", f"Searches running past {meta['budget']:.0f} s (wall) are cancelled through their Control."]
    exact = [row for row in targets if "n" in row]
    done = [row for row in exact if not row["cancelled"]]
    for row in exact:
        if row["cancelled"] and done:
            last = done[-1]
            lines.append(f"Projection, not a measurement: {row['item']} by √n scaling from {last['item']} "
                         f"({_ms(last['seconds'])}) ≈ {_ms(last['seconds'] * math.sqrt(row['n'] / last['n']))}.")
    lines += ["Targets missed: " + (", ".join(missed) if missed else "none") + ".",
              "Exact slower than ring k=6 at: " + (", ".join(sorted(set(slower))) if slower else "nowhere") + ".",
              ""]
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="bench/results", help="output folder (default bench/results)")
    parser.add_argument("--budget", type=float, default=40.0,
                        help="seconds after which one search is cancelled (default 40; exact at 2^61 "
                             "needs several minutes: --budget 600 measures it)")
    args = parser.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    start = time.perf_counter()
    decades = decade_table()
    sweep = ring_sweep()
    targets = target_rows(args.budget)
    meta = {"machine": f"{platform.machine()} {platform.processor() or platform.platform()}",
            "python": platform.python_version(), "seconds": time.perf_counter() - start,
            "budget": args.budget, "load": load}
    data = {"meta": meta, "decades": decades, "ring_sweep": sweep, "targets": targets}
    for name, text in [("core.json", json.dumps(data, indent=1)), ("core.md", markdown(decades, sweep, targets, meta))]:
        with atomic_output(os.path.join(args.out, name), overwrite=True) as tmp:
            with open(tmp, "w", encoding="utf-8") as stream:
                stream.write(text)
    print(f"wrote {args.out}/core.md and core.json in {meta['seconds']:.1f} s", file=sys.stderr)


if __name__ == "__main__":
    main()
