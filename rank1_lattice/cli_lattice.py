"""CLI commands over the exact core: search, mindist, sequence, anisotropic, points.

Only `points` imports numpy (inside the command), so the others start fast.
Each command is data (COMMANDS: help, handler, options), read by
add_commands for argparse and by cli_fast, which parses a plain invocation
without importing argparse.  Long work runs through run_interruptible: a
progress line on a terminal, and Ctrl-C cancels the core through the Control.
"""
from . import core
from .cli import bad_value, int_pair, integer, positive_int, real
from .control import blocks, run_interruptible
from .errors import ParameterError
from .limits import INT64_MAX, MAX_ASPECT, MAX_BASE, MAX_K, MAX_M, MAX_N, MAX_THREADS


def _count(text):
    """text as an integer in 1..MAX_N, or None."""
    try:
        value = int(text, 10)
    except ValueError:
        return None
    return value if 1 <= value <= MAX_N else None


def n_range(text):
    """N or an inclusive range A-B."""
    first, dash, last = text.partition("-")
    low = _count(first)
    high = _count(last) if dash else low
    if low is None or high is None:
        raise bad_value(f"--n must be an integer in 1..{MAX_N} or a range A-B, got {text!r}")
    if high < low:
        raise bad_value(f"--n range A-B needs A <= B, got {text!r}")
    return range(low, high + 1)


ASPECT = int_pair("--aspect", ":", 1, MAX_ASPECT)
GENERATOR = int_pair("--g")


def _lattice_record(lattice):
    return {
        "n": lattice.n,
        "g": list(lattice.g),
        "min_dist_sq": lattice.min_dist_sq,
        "min_dist": lattice.min_dist,
        "bound_ratio": lattice.bound_ratio,
        "basis": [list(v) for v in lattice.basis],
        "aspect": f"{lattice.aspect[0]}:{lattice.aspect[1]}",
    }


def _span(ns):
    return f"n={ns[0]}" if len(ns) == 1 else f"n={ns[0]}-{ns[-1]}"


RANGE_CHUNK = 4096     # the range form searches this many n per C call, printing as it goes


def _search_results(args):
    ns = args.n
    if len(ns) == 1:
        yield run_interruptible(core.search, ns[0], args.method, args.k, args.aspect,
                                threads=args.threads, what=f"{args.method} search {_span(ns)}")
        return
    for start in range(0, len(ns), RANGE_CHUNK):   # the range form: core.search_many
        chunk = ns[start:start + RANGE_CHUNK]
        yield from run_interruptible(core.search_many, chunk, args.method, args.k, args.aspect,
                                     threads=args.threads,
                                     what=f"{args.method} search {_span(ns)}: {_span(chunk)}")


def run_search(args):
    for result in _search_results(args):
        record = _lattice_record(result)
        record.update(method=result.method, seconds=result.seconds)
        if result.k is not None:
            record["k"] = result.k
        yield record


def run_mindist(args):
    yield _lattice_record(core.min_dist(args.n, args.g, args.aspect))


def _ratio_text(numerator, denominator):
    """As str(Fraction) writes it, without importing fractions."""
    return f"{numerator}/{denominator}" if denominator != 1 else str(numerator)


def run_sequence(args):
    result = run_interruptible(core.sequence_search, args.base, args.m_max, args.m_min,
                               args.method, args.initial, args.k,
                               what=f"{args.method} sequence search, base {args.base}, m <= {args.m_max}")
    yield {
        "g": list(result.g),
        "d": result.d,
        "m": list(range(result.m_min, result.m_max + 1)),
        "objective": result.objective,
        "objective_exact": _ratio_text(*result.objective_ratio),
        "base": result.base,
        "method": result.method,
        "seconds": result.seconds,
    }


def run_anisotropic(args):
    result = run_interruptible(core.anisotropic_search, args.n, args.width, angle=args.angle,
                               aspect=args.aspect, method=args.method,
                               what=f"{args.method} anisotropic search n={args.n}")
    record = _lattice_record(result)
    record.update(w_L=result.w_L, omega=list(result.omega), similarity=result.similarity,
                  angle=args.angle, width=args.width, method=result.method, seconds=result.seconds)
    yield record


SAVE_ROWS = 1 << 20      # the .npy is written this many points at a time, between progress reports


def _save_npy(path, array, control):
    """np.save's bytes (format 1.0, C order), written in blocks that report to
    `control` and stop on its cancel."""
    import numpy as np

    with open(path, "wb") as stream:
        np.lib.format.write_array_header_1_0(stream, np.lib.format.header_data_from_array_1_0(array))
        for start in blocks(len(array), SAVE_ROWS, control, "points cancelled"):
            stream.write(memoryview(array[start:start + SAVE_ROWS]).cast("B"))


def _points_file(args, control):
    from .fileio import atomic_output
    if args.base is not None:
        control.what = f"points: {args.count} points of the base-{args.base} sequence"
        array = core.sequence_points(args.count, args.base, args.g, args.dtype, control=control)
    else:
        control.what = f"points: the {args.n} points of the lattice"
        array = core.points(args.n, args.g, args.dtype, control=control)
    control.what = f"points: writing {args.out}"
    with atomic_output(args.out, args.overwrite, "--out", suffix=".npy") as tmp:
        _save_npy(tmp, array, control)
    return array


def run_points(args):
    if (args.n is None) == (args.base is None):
        raise ParameterError("points needs either --n N (a lattice) or --base B --count N (a sequence)")
    from .fileio import check_output_path
    check_output_path(args.out, args.overwrite, "--out")   # refuse before the work
    if args.base is not None and args.count is None:
        raise ParameterError("--count is required with --base (how many sequence points)")
    array = run_interruptible(_points_file, args)
    yield {"out": args.out, "count": len(array), "dtype": str(array.dtype), "g": list(args.g)}


# Each command: its help, its handler and its options as add_argument(flag, **spec)
# pairs (the keys cli_fast knows: type, required, default, choices, action, help).
COMMANDS = {
    "search": ("search the MMD rank-1 lattice for n points", run_search, (
        ("--n", dict(type=n_range, required=True, help="number of points, or an inclusive range A-B")),
        ("--method", dict(choices=core.METHODS, default="exact")),
        ("--k", dict(type=positive_int("--k", 1, MAX_K), default=6, help=f"ring width 1..{MAX_K} (method ring)")),
        ("--aspect", dict(type=ASPECT, default=(1, 1),
                          help=f"domain aspect X:Y, each 1..{MAX_ASPECT} (weighted norm)")),
        ("--threads", dict(type=positive_int("--threads", 1, MAX_THREADS), default=None,
                           help=f"threads 1..{MAX_THREADS} (default: every CPU; the result never depends on it)")),
    )),
    "mindist": ("exact minimum distance of L(n, g)", run_mindist, (
        ("--n", dict(type=positive_int("--n", 1, MAX_N), required=True, help=f"points, 1..{MAX_N}")),
        ("--g", dict(type=GENERATOR, required=True, help="generator G1,G2")),
        ("--aspect", dict(type=ASPECT, default=(1, 1))),
    )),
    "sequence": ("MMD rank-1 lattice sequence (Section 2.2)", run_sequence, (
        ("--base", dict(type=positive_int("--base", 2, MAX_BASE), required=True,
                        help=f"base b, 2..{MAX_BASE} with b^m_max <= {INT64_MAX}")),
        ("--m-max", dict(type=positive_int("--m-max", 1, MAX_M), required=True, help=f"1..{MAX_M}")),
        ("--m-min", dict(type=integer("--m-min", 0, MAX_M), default=1, help="0..m_max")),
        ("--method", dict(choices=core.SEQUENCE_METHODS, default="restricted")),
        ("--initial", dict(type=int_pair("--initial"), help="initial generator G1,G2 (method initial)")),
        ("--k", dict(type=positive_int("--k", 1, MAX_K), default=6, help=f"ring width 1..{MAX_K} (method restricted)")),
    )),
    "anisotropic": ("lattice matching a spectrum (Section 3)", run_anisotropic, (
        ("--n", dict(type=positive_int("--n", 1, MAX_N), required=True, help=f"points, 1..{MAX_N}")),
        ("--angle", dict(type=real("--angle", -360.0, 360.0), required=True, help="direction d in degrees")),
        ("--width", dict(type=real("--width", 0.0, 1.0), required=True, help="w: 0 most anisotropic, 1 isotropic")),
        ("--aspect", dict(type=ASPECT, default=(1, 1))),
        ("--method", dict(choices=core.ANISOTROPIC_METHODS, default="fast")),
    )),
    "points": ("write lattice or sequence points to .npy", run_points, (
        ("--n", dict(type=positive_int("--n", 1, MAX_N), help=f"lattice with n points, 1..{MAX_N}")),
        ("--base", dict(type=positive_int("--base", 2, MAX_BASE), help="lattice sequence in this base")),
        ("--count", dict(type=integer("--count", 0, INT64_MAX), help="sequence points to write")),
        ("--g", dict(type=GENERATOR, required=True)),
        ("--dtype", dict(choices=("float64", "float32"), default="float64")),
        ("--out", dict(required=True, help="output .npy file")),
        ("--overwrite", dict(action="store_true", help="replace an existing --out file")),
    )),
}


def add_commands(subparsers, common, command=None):
    """The lattice commands (only `command`'s, when given: argparse costs start-up)."""
    for name, (help_text, handler, options) in COMMANDS.items():
        if command in (None, name):
            parser = subparsers.add_parser(name, parents=[common], help=help_text)
            for flag, spec in options:
                parser.add_argument(flag, **spec)
            parser.set_defaults(handler=handler)
