"""Speed of the command line and the batch calls, the exact search at the
top of the range, and fpylll beside min_dist (docs/speed.md).

Writes OUT/speed.md and OUT/speed.json.  Every number comes with its
baseline from the same run: `python -c pass` for start-up, the per-call
Python loop for the batch calls, the plain single-threaded scan for the
exact search, min_dist for fpylll's LLL.  Nothing is asserted.

    python bench/speed_bench.py --out bench/results
    python bench/speed_bench.py --section startup    # one section; the others keep their rows
"""
import argparse
import json
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
import rank1_lattice as r1  # noqa: E402
from rank1_lattice.fileio import atomic_output  # noqa: E402
from core_bench import cancelled_after  # noqa: E402  (bench/ is the script's folder)

STARTUP_RUNS = 41
# command: (arguments, target in seconds or None); {tmp} is a scratch folder
STARTUP = {
    "search": (["search", "--n", "56"], 0.025),
    "mindist": (["mindist", "--n", "56", "--g", "4,7"], 0.025),
    "sequence": (["sequence", "--base", "3", "--m-max", "7"], 0.025),
    "anisotropic": (["anisotropic", "--n", "56", "--angle", "303", "--width", "0.3"], 0.025),
    "search --json": (["search", "--n", "56", "--json"], 0.025),
    "points": (["points", "--n", "56", "--g", "1,17", "--out", "{tmp}/p.npy", "--overwrite"], None),  # numpy
}
PYCACHE = os.path.join(ROOT, "build", "bench-pycache")
SECTIONS = ("startup", "batch", "top", "fpylll")
FPYLLL_VENV = os.path.join(ROOT, "build", "fpylll-venv")


def _one_run(argv, env):
    """Wall and CPU (user + system) seconds of one child process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(argv, cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime


def _startup_envs():
    """Two environments: bytecode cached, as an installed package has it (written
    under build/ by a first run), and this package's bytecode missing, as here
    with PYTHONDONTWRITEBYTECODE=1 and no __pycache__ (the standard library's
    cached in both)."""
    cached = dict(os.environ, PYTHONPYCACHEPREFIX=PYCACHE)
    cached.pop("PYTHONDONTWRITEBYTECODE", None)
    for args, _ in STARTUP.values():
        subprocess.run([sys.executable, "-m", "rank1_lattice", *_fill(args)], cwd=ROOT, env=cached,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    subprocess.run([sys.executable, "-c", "pass"], env=cached, check=True)
    uncached_dir = PYCACHE + "-without-rank1_lattice"
    shutil.rmtree(uncached_dir, ignore_errors=True)
    shutil.copytree(PYCACHE, uncached_dir)
    shutil.rmtree(uncached_dir + os.path.join(ROOT, "rank1_lattice"), ignore_errors=True)
    return cached, dict(os.environ, PYTHONPYCACHEPREFIX=uncached_dir, PYTHONDONTWRITEBYTECODE="1")


def _fill(args):
    scratch = os.path.join(ROOT, "build", "bench-startup")
    os.makedirs(scratch, exist_ok=True)
    return [a.replace("{tmp}", scratch) for a in args]


def startup():
    """Each command beside `python -c pass`, the two alternating run by run so
    both see the same load; medians of wall and CPU time."""
    load = round(os.getloadavg()[0], 2)
    cached, uncached = _startup_envs()
    cases = [(name, args, target, cached, True) for name, (args, target) in STARTUP.items()]
    cases.append(("search", STARTUP["search"][0], None, uncached, False))
    rows = []
    for name, args, target, env, bytecode in cases:
        command, base = [], []
        for _ in range(STARTUP_RUNS):
            base.append(_one_run([sys.executable, "-c", "pass"], env))
            command.append(_one_run([sys.executable, "-m", "rank1_lattice", *_fill(args)], env))
        wall, cpu = (statistics.median(t[k] for t in command) for k in (0, 1))
        base_wall, base_cpu = (statistics.median(t[k] for t in base) for k in (0, 1))
        rows.append({"command": name, "argv": args, "bytecode_cached": bytecode, "seconds": wall, "cpu": cpu,
                     "python_c_pass": base_wall, "python_c_pass_cpu": base_cpu, "over_pass": wall - base_wall,
                     # the fastest runs: what the machine gives when the other load leaves it alone
                     "fastest": min(t[0] for t in command), "python_c_pass_fastest": min(t[0] for t in base),
                     "target": target, "runs": STARTUP_RUNS, "load": load})
    return rows


def timed(function, repeats=3):
    best_wall = best_cpu = float("inf")
    value = None
    for _ in range(repeats):
        value = None    # the previous answer is freed before the clock starts, not inside
        wall, cpu = time.perf_counter(), time.process_time()
        value = function()
        best_wall = min(best_wall, time.perf_counter() - wall)
        best_cpu = min(best_cpu, time.process_time() - cpu)
    return best_wall, best_cpu, value


def batch():
    load = round(os.getloadavg()[0], 2)
    rng = np.random.default_rng(1)
    n = 999_983
    g = rng.integers(1, n, size=(100_000, 2))
    pairs = [tuple(v) for v in g.tolist()]
    loop_wall, _, loop = timed(lambda: [r1.min_dist(n, v).min_dist_sq for v in pairs])
    rows = []
    for threads in (1, 2):
        wall, _, (squares, _) = timed(lambda: r1.min_dist_many(n, g, threads=threads))
        rows.append({"call": f"min_dist_many, 10^5 generators, n = {n}, {threads} thread(s)", "seconds": wall,
                     "baseline": "min_dist in a Python loop", "baseline_seconds": loop_wall,
                     "speedup": loop_wall / wall, "equal": squares.tolist() == loop, "target": 10.0})
    # the exact batch: one shared table for the small range; a thin one high up
    def fields(results):
        return [(r.n, r.g, r.min_dist_sq, r.basis) for r in results]
    forms = [(columns, threads) for columns in (False, True) for threads in (1, 2)]
    for ns, name in ((range(4, 20004), "range(4, 20004)"), (range(10**6, 10**6 + 2000), "range(10^6, 10^6 + 2000)")):
        # the loop and each batch form in turn, three rounds: a change in the
        # machine's speed during the section reaches the baseline and the batch alike
        loop_wall, walls, loop, got = float("inf"), {form: float("inf") for form in forms}, None, {}
        for _ in range(3):
            wall, _, loop = timed(lambda: [r1.search(n) for n in ns], repeats=1)
            loop_wall = min(loop_wall, wall)
            for columns, threads in forms:
                wall, _, many = timed(lambda: r1.search_many(ns, threads=threads, columns=columns), repeats=1)
                walls[columns, threads] = min(walls[columns, threads], wall)
                got[columns, threads] = [many[i] for i in range(len(many))] if columns else many
        for columns, threads in forms:
            rows.append({"call": f"search_many({name}{', columns=True' if columns else ''}), exact, "
                                 f"{threads} thread(s)", "seconds": walls[columns, threads],
                         "baseline": "search in a Python loop", "baseline_seconds": loop_wall,
                         "speedup": loop_wall / walls[columns, threads],
                         "equal": fields(got[columns, threads]) == fields(loop), "target": 10.0})
    for row in rows:
        row["load"] = load   # other work on the machine slows the loop and the batch alike
    return rows


def top_of_range(budget):
    rows = []
    for n, name in ((2**50, "2^50"), (2**61, "2^61")):
        plain = cancelled_after(budget, lambda c: r1.search(n, control=c, reference=True))
        for threads in (1, 2):
            if n == 2**61 and threads == 1:
                continue
            wall, cpu, result = cancelled_after(budget, lambda c: r1.search(n, control=c, threads=threads))
            rows.append({"n": name, "threads": threads, "wall": wall, "cpu": cpu,
                         "finished": result is not None,
                         "g": list(result.g) if result else None,
                         "min_dist_sq": result.min_dist_sq if result else None,
                         "plain_wall": plain[0], "plain_finished": plain[2] is not None,
                         "plain_equal": (plain[2].g, plain[2].min_dist_sq) == (result.g, result.min_dist_sq)
                         if plain[2] and result else None,
                         "target": 30.0 if n == 2**61 else None})
    return rows


FPYLLL_SCRIPT = r"""
import json, sys, time
from fpylll import IntegerMatrix, LLL
data = json.load(sys.stdin)
out, start = [], time.perf_counter()
for (p1, q1), (p2, q2) in data:
    m = IntegerMatrix.from_matrix([[p1, q1], [p2, q2]])
    LLL.reduction(m)
    out.append(min(m[0][0] ** 2 + m[0][1] ** 2, m[1][0] ** 2 + m[1][1] ** 2))
print(json.dumps({"seconds": time.perf_counter() - start, "squares": out}))
"""


def fpylll_side_by_side():
    """fpylll's LLL beside min_dist on the same bases; skipped with a reason."""
    python = os.path.join(FPYLLL_VENV, "bin", "python")
    ready = os.path.exists(python) and subprocess.run([python, "-c", "import fpylll"], capture_output=True).returncode == 0
    if not ready:
        made = subprocess.run([sys.executable, "-m", "venv", FPYLLL_VENV], capture_output=True, text=True)
        # the fpylll wheel does not declare cysignals, which it imports
        got = made.returncode == 0 and subprocess.run(
            [python, "-m", "pip", "install", "-q", "--only-binary", ":all:", "fpylll", "cysignals"],
            capture_output=True, text=True, timeout=600)
        if not got or got.returncode != 0:
            reason = (got.stderr if got else made.stderr).strip().splitlines()[-1:] or ["venv failed"]
            return {"skipped": f"fpylll has no wheel for Python {platform.python_version()} here: {reason[0]}"}
    rng = np.random.default_rng(2)
    n = 999_983
    g = rng.integers(1, n, size=(20_000, 2))
    # the basis min_dist starts from: (g1, g2), (0, n) -- for g1 a unit mod n it spans L(n, g)
    g[:, 0] = 1
    hnf = [((1, g2), (0, n)) for _, g2 in g.tolist()]
    run = subprocess.run([python, "-c", FPYLLL_SCRIPT], input=json.dumps(hnf), capture_output=True, text=True)
    if run.returncode != 0:
        return {"skipped": "fpylll did not run: " + (run.stderr.strip().splitlines() or ["?"])[-1]}
    theirs = json.loads(run.stdout)
    pairs = [tuple(v) for v in g.tolist()]
    ours, _, squares = timed(lambda: [r1.min_dist(n, v).min_dist_sq for v in pairs])
    many, _, (many_squares, _) = timed(lambda: r1.min_dist_many(n, g, threads=1))
    return {"bases": len(hnf), "fpylll_seconds": theirs["seconds"], "min_dist_seconds": ours,
            "min_dist_many_seconds": many, "equal": theirs["squares"] == squares == many_squares.tolist(),
            "fpylll_over_min_dist": theirs["seconds"] / ours, "fpylll_over_min_dist_many": theirs["seconds"] / many}


def _t(seconds):
    return f"{seconds * 1e3:.1f} ms" if seconds < 1 else f"{seconds:.2f} s"


def _startup_markdown(rows):
    if not rows:
        return []
    first = rows[0]
    lines = [f"## Start-up, process to process (median of {first.get('runs', 21)} runs, "
             "`python -c pass` run between them)", ""]
    if "load" in first:
        lines += [f"Load average (1 min) when this section started: {first['load']}. Bytecode cached "
                  "(PYTHONPYCACHEPREFIX under build/, as an installed package has it) unless the row says "
                  "otherwise; CPU: the child's user + system time (medians).", ""]
    lines += ["| command | time | `python -c pass` | difference | fastest run, command / pass | "
              "CPU, command / pass | target |", "|---|---|---|---|---|---|---|"]
    for row in rows:
        name = row["command"] + ("" if row.get("bytecode_cached", True) else ", no cached bytecode of rank1_lattice")
        pairs = [f"{_t(row[a])} / {_t(row[b])}" if a in row else "—"
                 for a, b in (("fastest", "python_c_pass_fastest"), ("cpu", "python_c_pass_cpu"))]
        target = "≤ 25 ms" if row.get("target", 0.025) else "—"
        lines.append(f"| `{name}` | {_t(row['seconds'])} | {_t(row['python_c_pass'])} | "
                     f"{_t(row['over_pass'])} | {pairs[0]} | {pairs[1]} | {target} |")
    return lines


def markdown(result):
    meta = result["meta"]
    lines = ["# Speed: start-up, batch calls, the exact search at the top, fpylll", "",
             f"{meta['platform']}; Python {meta['python']}; {meta['cpus']} CPUs; load average at the start "
             f"{meta['load']} (of the last run, sections: {', '.join(meta.get('sections', SECTIONS))}). Wall times, "
             f"each beside its baseline from the same run (a shared machine: compare the ratios).", ""]
    lines += _startup_markdown(result.get("startup") or [])
    batch_load = result["batch"][0].get("load") if result["batch"] else None
    lines += ["", "## Batch calls against the per-call Python loop", ""]
    if batch_load is not None:
        lines += [f"Load average (1 min) when this section started: {batch_load}.", ""]
    lines += ["| call | time | baseline | baseline time | speed-up | equal | target |", "|---|---|---|---|---|---|---|"]
    for row in result["batch"]:
        lines.append(f"| {row['call']} | {_t(row['seconds'])} | {row['baseline']} | {_t(row['baseline_seconds'])} | "
                     f"{row['speedup']:.1f}× | {'yes' if row['equal'] else 'NO'} | ≥ 10× |")
    lines += ["", f"## The exact search at the top (cancelled after {meta['budget']:.0f} s wall)", "",
              "| n | threads | wall | CPU | g | plain scan (1 thread), wall | same answer | target |",
              "|---|---|---|---|---|---|---|---|"]
    for row in result["top"]:
        wall = _t(row["wall"]) if row["finished"] else f"> {_t(row['wall'])} (cancelled)"
        plain = _t(row["plain_wall"]) if row["plain_finished"] else f"> {_t(row['plain_wall'])} (cancelled)"
        same = {True: "yes", False: "NO", None: "—"}[row["plain_equal"]]
        lines.append(f"| {row['n']} | {row['threads']} | {wall} | {_t(row['cpu'])} | {row['g']} | {plain} | {same} | "
                     f"{'≤ 30 s' if row['target'] else '—'} |")
    fp = result["fpylll"]
    lines += ["", "## fpylll's LLL beside min_dist (same HNF bases, n = 999983)", ""]
    if "skipped" in fp:
        lines.append(f"Skipped: {fp['skipped']}")
    else:
        lines += [f"{fp['bases']} bases: fpylll {_t(fp['fpylll_seconds'])}, min_dist in a loop "
                  f"{_t(fp['min_dist_seconds'])} ({fp['fpylll_over_min_dist']:.1f}× faster), min_dist_many "
                  f"{_t(fp['min_dist_many_seconds'])} ({fp['fpylll_over_min_dist_many']:.0f}× faster); "
                  f"same λ1²: {'yes' if fp['equal'] else 'NO'}."]
    return "\n".join(lines) + "\n"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="bench/results")
    parser.add_argument("--budget", type=float, default=120.0, help="wall seconds before a search is cancelled")
    parser.add_argument("--section", action="append", choices=SECTIONS,
                        help="run only this section (repeatable); the others keep their rows from OUT/speed.json")
    args = parser.parse_args(argv)
    sections = [name for name in SECTIONS if name in (args.section or SECTIONS)]
    previous = os.path.join(args.out, "speed.json")
    if args.section and not os.path.exists(previous):
        parser.error(f"--section keeps the other sections' rows from {previous}, which does not exist: "
                     "run every section once first")
    started = time.perf_counter()
    load = " ".join(f"{v:.2f}" for v in os.getloadavg())
    runs = {"startup": startup, "batch": batch, "top": lambda: top_of_range(args.budget),
            "fpylll": fpylll_side_by_side}
    fresh = {name: runs[name]() for name in sections}
    result = {}
    if args.section:    # read only now: another section may have been written meanwhile
        with open(previous, encoding="utf-8") as stream:
            result = json.load(stream)
    result.update(fresh)
    meta = result.get("meta", {})
    meta.update(platform=platform.platform(), python=platform.python_version(), cpus=os.cpu_count(), load=load,
                sections=sections, wall=time.perf_counter() - started)
    if "top" in sections:
        meta["budget"] = args.budget
    result["meta"] = meta
    os.makedirs(args.out, exist_ok=True)
    for name, text in (("speed.json", json.dumps(result, indent=1) + "\n"), ("speed.md", markdown(result))):
        with atomic_output(os.path.join(args.out, name), overwrite=True) as tmp:
            with open(tmp, "w", encoding="utf-8") as stream:
                stream.write(text)
    print(markdown(result))


if __name__ == "__main__":
    main()
