"""CLI commands over the exact core: search, mindist, sequence, anisotropic, points.

Only `points` imports numpy (inside the command), so the others start fast.
Long work runs through run_interruptible: a progress line on a terminal, and
Ctrl-C cancels the core through the Control.
"""
import argparse

from . import core
from .cli import int_pair, integer, positive_int, real
from .control import run_interruptible
from .errors import ParameterError
from .limits import INT64_MAX, MAX_ASPECT, MAX_BASE, MAX_K, MAX_M, MAX_N, MAX_THREADS


def n_range(text):
    """N or an inclusive range A-B."""
    first, dash, last = text.partition("-")
    parse = positive_int("--n", 1, MAX_N)
    try:
        low = parse(first)
        high = parse(last) if dash else low
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(
            f"--n must be an integer in 1..{MAX_N} or a range A-B, got {text!r}") from None
    if high < low:
        raise argparse.ArgumentTypeError(f"--n range A-B needs A <= B, got {text!r}")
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


def run_sequence(args):
    result = run_interruptible(core.sequence_search, args.base, args.m_max, args.m_min,
                               args.method, args.initial, args.k,
                               what=f"{args.method} sequence search, base {args.base}, m <= {args.m_max}")
    yield {
        "g": list(result.g),
        "d": result.d,
        "m": list(range(result.m_min, result.m_max + 1)),
        "objective": result.objective,
        "objective_exact": str(result.objective_fraction),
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


def run_points(args):
    if (args.n is None) == (args.base is None):
        raise ParameterError("points needs either --n N (a lattice) or --base B --count N (a sequence)")
    import numpy as np

    from .fileio import atomic_output, check_output_path
    check_output_path(args.out, args.overwrite, "--out")   # refuse before the work
    if args.base is not None:
        if args.count is None:
            raise ParameterError("--count is required with --base (how many sequence points)")
        array = core.sequence_points(args.count, args.base, args.g, args.dtype)
    else:
        array = core.points(args.n, args.g, args.dtype)
    with atomic_output(args.out, args.overwrite, "--out", suffix=".npy") as tmp:
        with open(tmp, "wb") as stream:
            np.save(stream, array)
    yield {"out": args.out, "count": len(array), "dtype": str(array.dtype), "g": list(args.g)}


def add_commands(subparsers, common, command=None):
    """The lattice commands (only `command`'s, when given: argparse costs start-up)."""
    if command in (None, "search"):
        p = subparsers.add_parser("search", parents=[common], help="search the MMD rank-1 lattice for n points")
        p.add_argument("--n", type=n_range, required=True, help="number of points, or an inclusive range A-B")
        p.add_argument("--method", choices=core.METHODS, default="exact")
        p.add_argument("--k", type=positive_int("--k", 1, MAX_K), default=6, help=f"ring width 1..{MAX_K} (method ring)")
        p.add_argument("--aspect", type=ASPECT, default=(1, 1),
                       help=f"domain aspect X:Y, each 1..{MAX_ASPECT} (weighted norm)")
        p.add_argument("--threads", type=positive_int("--threads", 1, MAX_THREADS), default=None,
                       help=f"threads 1..{MAX_THREADS} (default: every CPU; the result never depends on it)")
        p.set_defaults(handler=run_search)
    if command in (None, "mindist"):
        p = subparsers.add_parser("mindist", parents=[common], help="exact minimum distance of L(n, g)")
        p.add_argument("--n", type=positive_int("--n", 1, MAX_N), required=True, help=f"points, 1..{MAX_N}")
        p.add_argument("--g", type=GENERATOR, required=True, help="generator G1,G2")
        p.add_argument("--aspect", type=ASPECT, default=(1, 1))
        p.set_defaults(handler=run_mindist)
    if command in (None, "sequence"):
        p = subparsers.add_parser("sequence", parents=[common], help="MMD rank-1 lattice sequence (Section 2.2)")
        p.add_argument("--base", type=positive_int("--base", 2, MAX_BASE), required=True,
                       help=f"base b, 2..{MAX_BASE} with b^m_max <= {INT64_MAX}")
        p.add_argument("--m-max", type=positive_int("--m-max", 1, MAX_M), required=True, help=f"1..{MAX_M}")
        p.add_argument("--m-min", type=integer("--m-min", 0, MAX_M), default=1, help="0..m_max")
        p.add_argument("--method", choices=core.SEQUENCE_METHODS, default="restricted")
        p.add_argument("--initial", type=int_pair("--initial"), help="initial generator G1,G2 (method initial)")
        p.add_argument("--k", type=positive_int("--k", 1, MAX_K), default=6,
                       help=f"ring width 1..{MAX_K} (method restricted)")
        p.set_defaults(handler=run_sequence)
    if command in (None, "anisotropic"):
        p = subparsers.add_parser("anisotropic", parents=[common], help="lattice matching a spectrum (Section 3)")
        p.add_argument("--n", type=positive_int("--n", 1, MAX_N), required=True, help=f"points, 1..{MAX_N}")
        p.add_argument("--angle", type=real("--angle", -360.0, 360.0), required=True, help="direction d in degrees")
        p.add_argument("--width", type=real("--width", 0.0, 1.0), required=True, help="w: 0 most anisotropic, 1 isotropic")
        p.add_argument("--aspect", type=ASPECT, default=(1, 1))
        p.add_argument("--method", choices=core.ANISOTROPIC_METHODS, default="fast")
        p.set_defaults(handler=run_anisotropic)
    if command in (None, "points"):
        p = subparsers.add_parser("points", parents=[common], help="write lattice or sequence points to .npy")
        p.add_argument("--n", type=positive_int("--n", 1, MAX_N), help=f"lattice with n points, 1..{MAX_N}")
        p.add_argument("--base", type=positive_int("--base", 2, MAX_BASE), help="lattice sequence in this base")
        p.add_argument("--count", type=integer("--count", 0, INT64_MAX), help="sequence points to write")
        p.add_argument("--g", type=GENERATOR, required=True)
        p.add_argument("--dtype", choices=("float64", "float32"), default="float64")
        p.add_argument("--out", required=True, help="output .npy file")
        p.add_argument("--overwrite", action="store_true", help="replace an existing --out file")
        p.set_defaults(handler=run_points)
