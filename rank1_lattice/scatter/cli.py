"""`rank1 scatter SCENE.blend --object NAME --count N ... --out OUT.blend`.

Reading and writing .blend files needs Blender, so this command (plain
Python, no bpy) checks its arguments, then runs blender/scatter_job.py in a
child Blender (child_blender.py, cancelled by Ctrl-C).  The job writes a
temporary .blend that is renamed onto OUT only when everything succeeded,
never over an existing file without --overwrite.
"""
import os

from .. import child_blender, fileio, progress
from ..cli import int_pair, positive_int
from ..control import Control
from ..errors import ParameterError
from . import MAX_DISK_COUNT, SPREADS
from .placement import DOMAINS, MAX_REPEAT, NORMALS


def add_commands(subparsers, common):
    parser = subparsers.add_parser(
        "scatter", parents=[common], help="scatter rank-1 lattice points on a mesh in a .blend file",
        description="Place the points of the exact MMD lattice (or a lattice sequence) on a mesh object, "
                    "through its UV map or by area, and save the scene with the new point object.")
    parser.add_argument("scene", metavar="SCENE", help="a .blend file")
    parser.add_argument("--object", required=True, help="name of the mesh object")
    parser.add_argument("--count", required=True, type=positive_int("--count", 1, (1 << 31) - 1),
                        help="lattice points n (or sequence points with --sequence)")
    parser.add_argument("--sequence", action="store_true", help="the first COUNT points of a lattice sequence")
    parser.add_argument("--base", type=positive_int("--base", 2, 1 << 31), default=2,
                        help="base of the lattice sequence (default 2)")
    parser.add_argument("--g", type=int_pair("--g", low=0), help="custom generator G1,G2 (default: searched)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--uv-map", default="", help="UV map to place through (default: the active render one)")
    where.add_argument("--area", action="store_true", help="place uniformly by surface area instead of by UV")
    parser.add_argument("--domain", choices=DOMAINS, default="UNIT",
                        help="UV domain: the unit square or the UV bounds (default UNIT)")
    parser.add_argument("--repeat", type=positive_int("--repeat", 1, MAX_REPEAT), default=1,
                        help="tile repeat x repeat copies over the UV domain")
    parser.add_argument("--spread", choices=SPREADS, default="EVEN",
                        help=f"Area: EVEN (Poisson-disk sets from a sequence pool, default; above {MAX_DISK_COUNT} "
                             "points a lattice tiled over planar charts) or DIRECT (fast)")
    parser.add_argument("--exact", action="store_true",
                        help="UV: scale the lattice to the covered UV area so that exactly COUNT points land")
    parser.add_argument("--normals", choices=NORMALS, default="FACE", help="face or smooth normals")
    parser.add_argument("--instances", action="store_true", help="add the Rank-1 Instances modifier")
    parser.add_argument("--out", required=True, help="the .blend file to write")
    parser.add_argument("--overwrite", action="store_true", help="replace OUT if it exists")
    parser.set_defaults(handler=run)


def run(args):
    if not os.path.isfile(args.scene):
        raise ParameterError(f"SCENE: {args.scene} is not a file")
    spec = {"scene": os.path.abspath(args.scene), "object": args.object, "count": args.count,
            "placement": "AREA" if args.area else "UV", "kind": "SEQUENCE" if args.sequence else "LATTICE",
            "g": list(args.g) if args.g else None, "base": args.base, "uv_map": args.uv_map,
            "domain": args.domain, "repeat": args.repeat, "normals": args.normals, "instances": args.instances,
            "spread": args.spread, "exact": args.exact}
    # the child reports nothing back while it works: the line says what and for how long
    control = Control(f"scatter: {args.count} points on {args.object} in a child Blender")
    with fileio.atomic_output(args.out, args.overwrite, "--out", suffix=".blend") as temporary, \
            progress.drawn(control):
        spec["out"] = temporary
        answer = child_blender.scatter(spec, control)
    answer["out"] = os.path.abspath(args.out)
    yield answer
