"""The lattice commands of the CLI: JSON equal to the API, clean errors, no bpy."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import rank1_lattice as r1
from rank1_lattice.cli import main

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(*args):
    return subprocess.run([sys.executable, "-m", "rank1_lattice", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)


def json_lines(*args):
    done = run(*args, "--json")
    assert done.returncode == 0, done.stderr
    return [json.loads(line) for line in done.stdout.splitlines() if line.strip()]


def test_search_prints_the_api_answer():
    (line,) = json_lines("search", "--n", "56")
    want = r1.search(56)
    assert {"n", "g", "min_dist_sq", "min_dist", "bound_ratio", "method", "seconds"} <= set(line)
    assert (line["n"], line["g"], line["min_dist_sq"], line["method"]) == (56, list(want.g), want.min_dist_sq, "exact")
    assert (line["min_dist"], line["bound_ratio"]) == (want.min_dist, want.bound_ratio)
    assert isinstance(line["min_dist_sq"], int) and line["seconds"] >= 0


@pytest.mark.parametrize("method,extra", [("ring", ["--k", "4"]), ("korobov", []), ("exhaustive", [])])
def test_search_methods_and_aspect(method, extra):
    (line,) = json_lines("search", "--n", "1000", "--method", method, *extra, "--aspect", "2:1")
    want = r1.search(1000, method, k=4, aspect=(2, 1))
    assert (line["g"], line["min_dist_sq"], line["method"]) == (list(want.g), want.min_dist_sq, method)
    assert line["bound_ratio"] == want.bound_ratio


def test_search_range_prints_one_line_per_n():
    lines = json_lines("search", "--n", "10-20", "--method", "ring")
    assert [line["n"] for line in lines] == list(range(10, 21))
    for line in lines:
        want = r1.search(line["n"], "ring")
        assert (line["g"], line["min_dist_sq"]) == (list(want.g), want.min_dist_sq)


def test_mindist():
    (line,) = json_lines("mindist", "--n", "56", "--g", "4,7", "--aspect", "1:3")
    want = r1.min_dist(56, (4, 7), (1, 3))
    assert line["min_dist_sq"] == want.min_dist_sq and line["min_dist"] == want.min_dist
    assert [list(v) for v in line["basis"]] == [list(v) for v in want.basis]


def test_sequence_reproduces_table_1():
    (line,) = json_lines("sequence", "--base", "3", "--m-max", "7", "--m-min", "2",
                         "--method", "initial", "--initial", "1,3")
    assert line["g"] == [82, 129] and line["d"] == [9, 25, 34, 229, 745, 1033]
    want = r1.sequence_search(3, 7, m_min=2, method="initial", initial=(1, 3))
    assert line["objective"] == want.objective
    (line,) = json_lines("sequence", "--base", "3", "--m-max", "7", "--method", "restricted")
    assert line["g"] == [47, 19] and line["d"][1:] == [5, 26, 65, 113, 701, 2117]


def test_anisotropic():
    (line,) = json_lines("anisotropic", "--n", "56", "--angle", "303", "--width", "0.4", "--aspect", "2:1")
    want = r1.anisotropic_search(56, 0.4, angle=303, aspect=(2, 1))
    assert (line["g"], line["omega"]) == (list(want.g), list(want.omega))
    assert (line["w_L"], line["similarity"]) == (want.w_L, want.similarity)


def test_points_writes_the_api_array_and_never_overwrites(tmp_path):
    out = tmp_path / "points.npy"
    done = run("points", "--n", "56", "--g", "4,7", "--out", str(out))
    assert done.returncode == 0, done.stderr
    assert np.array_equal(np.load(out), r1.points(56, (4, 7)))
    before = out.read_bytes()
    again = run("points", "--n", "57", "--g", "1,7", "--out", str(out))
    assert again.returncode == 2 and out.read_bytes() == before


@pytest.mark.parametrize("args,name", [
    (["search", "--n", "0"], "n"),
    (["search", "--n", "abc"], "n"),
    (["search", "--n", "9223372036854775808"], "n"),
    (["search", "--n", "20-10"], "n"),
    (["search", "--n", "56", "--method", "best"], "method"),
    (["search", "--n", "56", "--method", "ring", "--k", "0"], "k"),
    (["search", "--n", "56", "--aspect", "0:1"], "aspect"),
    (["search", "--n", "56", "--aspect", "2x1"], "aspect"),
    (["mindist", "--n", "12", "--g", "2,4"], "g"),
    (["mindist", "--n", "12", "--g", "2"], "g"),
    (["sequence", "--base", "1", "--m-max", "3", "--method", "restricted"], "base"),
    (["sequence", "--base", "3", "--m-max", "50", "--method", "restricted"], "m"),
    (["anisotropic", "--n", "56", "--angle", "30", "--width", "2"], "width"),
    (["anisotropic", "--n", "56", "--angle", "nan", "--width", "0.5"], "angle"),
    (["search"], "n"),
])
def test_bad_arguments_exit_2_with_one_line_naming_the_parameter(args, name, capsys):
    # In-process main() (the function `python -m rank1_lattice` runs) keeps this fast.
    for json_flag in ([], ["--json"]):
        assert main([*args, *json_flag]) == 2, args
        out, err = capsys.readouterr()
        lines = err.strip().splitlines()
        assert len(lines) == 1 and name in lines[0], err
        assert "Traceback" not in err + out
        if json_flag:
            assert "error" in json.loads(out.strip().splitlines()[-1])


def test_bad_arguments_through_the_module_exit_2():
    done = run("search", "--n", "0", "--json")
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and "--n" in done.stderr
    assert "error" in json.loads(done.stdout)


def test_the_lattice_commands_never_import_bpy():
    # nor OpenImageIO or matplotlib: plain Python with numpy and the core is enough
    script = ("import sys\nfrom rank1_lattice.cli import main\n"
              "assert main(['search', '--n', '56', '--json']) == 0\n"
              "assert main(['mindist', '--n', '56', '--g', '4,7', '--json']) == 0\n"
              "heavy = {m.split('.')[0] for m in sys.modules} & {'bpy', 'OpenImageIO', 'matplotlib'}\n"
              "assert not heavy, heavy\n")
    done = subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    timed = subprocess.run([sys.executable, "-X", "importtime", "-m", "rank1_lattice", "search", "--n", "56"],
                           cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert timed.returncode == 0
    assert not any(line.rsplit("|", 1)[-1].strip().split(".")[0] == "bpy" for line in timed.stderr.splitlines())
