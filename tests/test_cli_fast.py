"""The command line's fast path (rank1_lattice.cli_fast) against argparse (docs/speed.md).

The fast path must give the namespace argparse gives wherever it takes an
argument list, and leave everything else to argparse; the output and exit
status of a command are then the same on both paths.  A small command
started with `python -m rank1_lattice` imports neither argparse nor numpy.
"""
import json
import os
import re
import shlex
import subprocess
import sys

import pytest

from rank1_lattice import cli, cli_fast, cli_lattice, json_line

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# (argument list, whether the fast path takes it); {tmp} is a fresh folder.
CASES = [
    ("search --n 101", True),
    ("search --n 4-300 --json", True),
    ("search --json --n 56", True),
    ("search --n 56 --method ring --k 3 --aspect 2:1 --threads 1 --quiet", True),
    ("search --n 56 --n 57", True),                     # the last one wins, as in argparse
    ("search --n ' 56 '", True),                        # int() takes the spaces
    ("search --n ٥٦", True),                            # and other decimal digits
    ("mindist --n 56 --g 4,7", True),
    ("mindist --n 56 --g 4,7 --aspect 3:2 --json", True),
    ("sequence --base 3 --m-max 7", True),
    ("sequence --base 2 --m-max 10 --method initial --initial 1,3", True),
    ("sequence --base 3 --m-max 7 --m-min 0 --k 2 --method exhaustive", True),
    ("anisotropic --n 56 --angle 303 --width 0.3", True),
    ("anisotropic --n 56 --angle -30 --width 0.3", True),    # a negative number is a value
    ("anisotropic --n 56 --angle -.5 --width 1 --method exhaustive", True),
    ("points --n 56 --g 1,17 --out {tmp}/p.npy", True),
    ("points --base 2 --count 10 --g 1,3 --out {tmp}/s.npy --dtype float32 --overwrite --json", True),
    # argparse decides these: help, abbreviations, --opt=value, errors
    ("", False),
    ("bogus --n 5", False),
    ("--json search --n 56", False),
    ("search", False),
    ("search --n", False),
    ("search --n 0", False),
    ("search --n 5-2 --json", False),
    ("search --n 9223372036854775808", False),
    ("search --n=56", False),
    ("search --n 56 --meth ring", False),
    ("search --n 56 --method bogus", False),
    ("search --n 56 --k 0", False),
    ("search --n 56 --threads 999999", False),
    ("search --n 56 extra", False),
    ("search --n 56 --", False),
    ("search --n 56 --json=1", False),
    ("search --n ''", False),
    ("search -h", False),
    ("search --help", False),
    ("mindist --n 56 --g -3,4", False),                 # no negative number: argparse reads an option
    ("mindist --n 56 --g 4,7,1", False),
    ("mindist --n 56", False),
    ("anisotropic --n 56 --angle -1e1 --width 0.3", False),
    ("anisotropic --n 56 --angle '-5\n' --width 0.3", False),  # argparse's $ takes the newline
    ("anisotropic --n 56 --angle nan --width 0.3 --json", False),
    ("sequence --base 1 --m-max 3", False),
    ("sequence --base 3 --m-max 7 --m-min -1", False),
    ("sequence --base 3 --m-max 7 --initial", False),
    ("points --n 56 --g 1,17", False),
    ("points --n 56 --g 1,17 --out {tmp}/p.npy --dtype float16", False),
]


def _argv(text, tmp):
    return [word.replace("{tmp}", str(tmp)) for word in shlex.split(text)]


def cli_fast_taken(argv):
    """Whether cli.parse takes the fast path for argv."""
    described = cli_lattice.COMMANDS.get(argv[0]) if argv else None
    return bool(described) and cli_fast.parse(argv, described[1], cli.COMMON_OPTIONS + described[2]) is not None


def _argparse(argv):
    try:
        return vars(cli.build_parser(argv[0] if argv else None).parse_args(argv))
    except (cli.ParameterError, SystemExit) as error:
        return type(error).__name__


@pytest.mark.parametrize("text, fast", CASES)
def test_fast_path_gives_argparse_namespace(text, fast, tmp_path):
    argv = _argv(text, tmp_path)
    assert cli_fast_taken(argv) == fast
    if fast:
        assert vars(cli.parse(argv)) == _argparse(argv)


def _run_main(argv, capsys, monkeypatch, tmp, fast):
    if not fast:
        monkeypatch.setattr(cli_fast, "parse", lambda *args: None)
    for name in os.listdir(tmp):
        os.remove(os.path.join(tmp, name))
    status = cli.main(argv)
    out, err = capsys.readouterr()
    monkeypatch.undo()
    # a search's own time differs from run to run
    out = re.sub(r'(seconds"?: )[0-9.e-]+', r"\1T", out)
    return status, out, err


@pytest.mark.parametrize("text, fast", CASES)
def test_same_output_and_status_on_both_paths(text, fast, capsys, monkeypatch, tmp_path):
    argv = _argv(text, tmp_path)
    by_fast = _run_main(argv, capsys, monkeypatch, tmp_path, True)
    by_argparse = _run_main(argv, capsys, monkeypatch, tmp_path, False)
    assert by_fast == by_argparse
    assert by_fast[0] == (0 if fast else by_fast[0])


@pytest.mark.parametrize("text", ["", "-", "--", "-5", "-5.", "-.5", "-0.25", "-1e5", "-5\n", "-٥", "-a",
                                  "--n", "- 5", "-5 ", "5", " -5", "-1.2.3", "-."])
def test_a_value_for_the_fast_path_is_a_value_for_argparse(text):
    negative_number = re.compile(r"^-\d+$|^-\d*\.\d+$")     # argparse's own pattern
    if cli_fast._is_value(text):
        assert not text.startswith("-") or negative_number.match(text)


# python -m itself imports runpy (in Python 3.11 with contextlib and collections): not counted
PROBE = """
import runpy, sys
sys.argv, before = ["rank1_lattice", *sys.argv[1:]], set(sys.modules)
try:
    runpy.run_module("rank1_lattice", run_name="__main__", alter_sys=True)
except SystemExit as exit_:
    status = exit_.code
heavy = ("argparse", "re", "enum", "gettext", "locale", "threading", "collections", "fractions", "numpy")
print("IMPORTED", sorted(name for name in heavy if name in set(sys.modules) - before), file=sys.stderr)
sys.exit(status)
"""
SMALL = {
    "search": ["search", "--n", "101"],
    "mindist": ["mindist", "--n", "56", "--g", "4,7"],
    "sequence": ["sequence", "--base", "3", "--m-max", "7"],
    "anisotropic": ["anisotropic", "--n", "56", "--angle", "303", "--width", "0.3"],
}


@pytest.mark.parametrize("name", SMALL)
@pytest.mark.parametrize("json_flag", [[], ["--json"]])
def test_a_small_command_imports_only_what_it_needs(name, json_flag):
    done = subprocess.run([sys.executable, "-c", PROBE, *SMALL[name], *json_flag], cwd=ROOT, capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stderr.splitlines()[-1] == "IMPORTED []", done.stderr


def test_points_imports_numpy_and_no_argparse(tmp_path):
    out = str(tmp_path / "p.npy")
    done = subprocess.run([sys.executable, "-c", PROBE, "points", "--n", "56", "--g", "1,17", "--out", out, "--json"],
                          cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert "'numpy'" in done.stderr and "'argparse'" not in done.stderr, done.stderr
    assert json.loads(done.stdout)["count"] == 56


@pytest.mark.parametrize("value", [
    {"n": 101, "g": [10, 3], "basis": [[-10, -3], [-7, 8]], "min_dist": 0.10336937137535199, "aspect": "1:1",
     "k": None, "ok": True, "no": False, "tuple": (1, 2), "empty": [], "nested": {}, "big": 2**70},
    {"error": "rank1 search: --n must be an integer in 1..9223372036854775807, got '٥'"},  # to json.dumps
    {"x": float("nan")}, {"x": float("inf")}, {"x": -0.0}, {"x": 1e-300}, {"x": 1e22},
    {"s": 'a"b'}, {"s": "a\\b"}, {"s": "tab\t"}, {"s": "\x7f"}, {1: "int key"}, [1, [None, "x"]], "text", 7,
])
def test_json_line_writes_what_json_dumps_writes(value):
    assert json_line.dumps(value) == json.dumps(value)


@pytest.mark.parametrize("base, m_max, m_min", [(3, 7, 1), (2, 12, 0), (5, 6, 3), (7, 3, 1)])
def test_sequence_objective_printed_as_the_fraction_was(base, m_max, m_min):
    """The CLI prints the objective from exact integers, not through fractions."""
    import rank1_lattice as r1
    result = r1.sequence_search(base, m_max, m_min)
    assert cli_lattice._ratio_text(*result.objective_ratio) == str(result.objective_fraction)
    assert result.objective == float(result.objective_fraction)
