"""CLI commands over the exact core: search, mindist, sequence, anisotropic, points."""
import argparse

import numpy as np

from . import core
from .cli import int_pair, positive_int, real
from .control import run_interruptible
from .errors import ParameterError
from .fileio import atomic_output, check_output_path

INT64_MAX = core.INT64_MAX


def n_range(text):
    """N or an inclusive range A-B."""
    first, dash, last = text.partition("-")
    parse = positive_int("--n", 1, INT64_MAX)
    try:
        low = parse(first)
        high = parse(last) if dash else low
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(
            f"--n must be an integer in 1..{INT64_MAX} or a range A-B, got {text!r}") from None
    if high < low:
        raise argparse.ArgumentTypeError(f"--n range A-B needs A <= B, got {text!r}")
    return range(low, high + 1)


ASPECT = int_pair("--aspect", ":", 1, core.MAX_ASPECT)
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


def run_search(args):
    for n in args.n:
        result = run_interruptible(core.search, n, args.method, args.k, args.aspect)
        record = _lattice_record(result)
        record.update(method=result.method, seconds=result.seconds)
        if result.k is not None:
            record["k"] = result.k
        yield record


def run_mindist(args):
    yield _lattice_record(core.min_dist(args.n, args.g, args.aspect))


def run_sequence(args):
    result = run_interruptible(core.sequence_search, args.base, args.m_max, args.m_min,
                               args.method, args.initial, args.k)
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
                               aspect=args.aspect, method=args.method)
    record = _lattice_record(result)
    record.update(w_L=result.w_L, omega=list(result.omega), similarity=result.similarity,
                  angle=args.angle, width=args.width, method=result.method, seconds=result.seconds)
    yield record


def run_points(args):
    if (args.n is None) == (args.base is None):
        raise ParameterError("points needs either --n N (a lattice) or --base B --count N (a sequence)")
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


def add_commands(subparsers, common):
    p = subparsers.add_parser("search", parents=[common], help="search the MMD rank-1 lattice for n points")
    p.add_argument("--n", type=n_range, required=True, help="number of points, or an inclusive range A-B")
    p.add_argument("--method", choices=core.METHODS, default="exact")
    p.add_argument("--k", type=positive_int("--k", 1, 1 << 20), default=6, help="ring width (method ring)")
    p.add_argument("--aspect", type=ASPECT, default=(1, 1), help="domain aspect X:Y (weighted norm)")
    p.set_defaults(handler=run_search)

    p = subparsers.add_parser("mindist", parents=[common], help="exact minimum distance of L(n, g)")
    p.add_argument("--n", type=positive_int("--n", 1, INT64_MAX), required=True)
    p.add_argument("--g", type=GENERATOR, required=True, help="generator G1,G2")
    p.add_argument("--aspect", type=ASPECT, default=(1, 1))
    p.set_defaults(handler=run_mindist)

    p = subparsers.add_parser("sequence", parents=[common], help="MMD rank-1 lattice sequence (Section 2.2)")
    p.add_argument("--base", type=positive_int("--base", 2, 1 << 31), required=True)
    p.add_argument("--m-max", type=positive_int("--m-max", 1, 62), required=True)
    p.add_argument("--m-min", type=positive_int("--m-min", 0, 62), default=1)
    p.add_argument("--method", choices=core.SEQUENCE_METHODS, default="restricted")
    p.add_argument("--initial", type=int_pair("--initial"), help="initial generator G1,G2 (method initial)")
    p.add_argument("--k", type=positive_int("--k", 1, 1 << 20), default=6, help="ring width (method restricted)")
    p.set_defaults(handler=run_sequence)

    p = subparsers.add_parser("anisotropic", parents=[common], help="lattice matching a spectrum (Section 3)")
    p.add_argument("--n", type=positive_int("--n", 1, INT64_MAX), required=True)
    p.add_argument("--angle", type=real("--angle", -360.0, 360.0), required=True, help="direction d in degrees")
    p.add_argument("--width", type=real("--width", 0.0, 1.0), required=True, help="w: 0 most anisotropic, 1 isotropic")
    p.add_argument("--aspect", type=ASPECT, default=(1, 1))
    p.add_argument("--method", choices=core.ANISOTROPIC_METHODS, default="fast")
    p.set_defaults(handler=run_anisotropic)

    p = subparsers.add_parser("points", parents=[common], help="write lattice or sequence points to .npy")
    p.add_argument("--n", type=positive_int("--n", 1, INT64_MAX), help="lattice with n points")
    p.add_argument("--base", type=positive_int("--base", 2, 1 << 31), help="lattice sequence in this base")
    p.add_argument("--count", type=positive_int("--count", 0, INT64_MAX), help="sequence points to write")
    p.add_argument("--g", type=GENERATOR, required=True)
    p.add_argument("--dtype", choices=("float64", "float32"), default="float64")
    p.add_argument("--out", required=True, help="output .npy file")
    p.add_argument("--overwrite", action="store_true", help="replace an existing --out file")
    p.set_defaults(handler=run_points)
