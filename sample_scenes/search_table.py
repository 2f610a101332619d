"""Search a table of n with the Rank-1 add-on's operator and write it as CSV.

    blender --background --python sample_scenes/search_table.py -- --n 16-64 --out mmd.csv
    python sample_scenes/search_table.py -- --n 56,1000,4096 --method ring --k 6 --out ring.csv

Each row is one run of rank1.search, read back from the scene's result:
n, aspect, method, g1, g2, the exact λ1² of the n-scaled lattice, d_min,
the ratio to the hexagonal bound and the seconds the search took.
"""
import argparse
import csv
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rank1_addon  # noqa: E402  (beside this script)

SCRIPT = "search_table.py"
METHODS = ("exact", "ring", "korobov", "exhaustive")
COLUMNS = ("n", "aspect_x", "aspect_y", "method", "g1", "g2", "min_dist_sq", "min_dist", "bound_ratio", "seconds")
MAX_ROWS = 100_000


def n_values(text):
    """'16-64' (a range, both ends included) or '56,1000,4096'."""
    try:
        if "-" in text:
            low, high = (int(part) for part in text.split("-"))
            values = list(range(low, high + 1))
        else:
            values = [int(part) for part in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"--n must be A-B or a comma-separated list of integers, got {text!r}") from None
    if not values or not all(1 <= v <= (1 << 31) - 1 for v in values) or len(values) > MAX_ROWS:
        raise argparse.ArgumentTypeError(
            f"--n must give 1..{MAX_ROWS} values, each in 1..{(1 << 31) - 1}, got {text!r}")
    return values


def script_args(argv):
    parser = argparse.ArgumentParser(prog=SCRIPT, description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=n_values, required=True, help="A-B or a list N1,N2,...")
    parser.add_argument("--method", choices=METHODS, default="exact")
    parser.add_argument("--k", type=int, default=6, help="ring width for --method ring (default 6)")
    parser.add_argument("--aspect", default="1,1", help="aspect X,Y of the domain (default 1,1)")
    parser.add_argument("--out", required=True, help="the CSV file to write")
    parser.add_argument("--overwrite", action="store_true", help="replace an existing file")
    args = parser.parse_args(rank1_addon.script_argv(argv))
    try:
        args.aspect = tuple(int(part) for part in args.aspect.split(","))
        assert len(args.aspect) == 2 and min(args.aspect) >= 1
    except (ValueError, AssertionError):
        parser.error(f"--aspect must be two positive integers X,Y, got {args.aspect!r}")
    return args


def main():
    args = script_args(sys.argv)
    rank1_addon.ensure_addon()
    fileio = rank1_addon.check_outputs(SCRIPT, args.overwrite, out=args.out)
    settings = bpy.context.scene.rank1
    settings.search_kind, settings.method, settings.k = 'LATTICE', args.method, args.k
    settings.aspect_source, settings.aspect = 'CUSTOM', args.aspect
    with fileio.atomic_output(args.out, args.overwrite, parameter="--out") as tmp:
        with open(tmp, "w", newline="") as stream:
            table = csv.writer(stream)
            table.writerow(COLUMNS)
            for n in args.n:
                settings.n = n
                rank1_addon.run(bpy.ops.rank1.search, SCRIPT)
                g1, g2 = (int(v) for v in settings.result_g.split(","))
                x, y = settings.result_aspect
                table.writerow((n, x, y, args.method, g1, g2, settings.result_min_dist_sq,
                                f"{settings.result_min_dist:.7g}", f"{settings.result_bound_ratio:.7g}",
                                f"{settings.result_seconds:.6g}"))
    print(f"wrote {args.out}: {len(args.n)} rows, method {args.method}")


if __name__ == "__main__":
    main()
