"""`reproduce` on a small range: its statistics equal the oracle's, Table 1 comes out, files are safe."""
import json

import pytest

import oracle
from rank1_lattice import reproduce
from rank1_lattice.errors import ParameterError

N_MAX = 300


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("reproduce")
    records = list(reproduce.reproduce(str(folder), N_MAX, 20))
    return folder, {r.get("section", "out"): r for r in records}


def test_section_2_1_statistics_equal_the_oracle(small_run):
    _, records = small_run
    stats = records["2.1"]
    answers = {n: oracle.searches(n) for n in range(4, N_MAX + 1)}
    assert stats["cases"] == N_MAX - 3
    assert stats["ring_optimal"] == sum(a["ring6"][1] == a["exhaustive"][1] for a in answers.values())
    assert stats["korobov_gt"] * stats["cases"] == pytest.approx(
        sum(a["ring6"][1] > a["korobov"][1] for a in answers.values()))
    assert stats["korobov_eq"] * stats["cases"] == pytest.approx(
        sum(a["ring6"][1] == a["korobov"][1] for a in answers.values()))
    assert stats["optimum_generator_is_shortest"] == sum(
        oracle.norm2(a["exhaustive"][0]) == a["exhaustive"][1] for a in answers.values())
    assert stats["exact_equals_exhaustive"] == stats["cases"]


def test_table_1_and_the_report(small_run):
    folder, records = small_run
    assert records["table 1"]["first"] == {"g": [82, 129], "d": [9, 25, 34, 229, 745, 1033]}
    assert records["table 1"]["second"] == {"g": [47, 19], "d": [5, 26, 65, 113, 701, 2117]}
    text = (folder / "reproduce.md").read_text(encoding="utf-8")
    assert "Table 1 agrees exactly." in text
    for name in ("figure2_nl_minus_g.png", "figure4_korobov_over_ring.png"):
        assert (folder / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and f"({name})" in text


def test_an_earlier_report_is_never_overwritten_unless_asked(small_run):
    folder, _ = small_run
    before = (folder / "reproduce.md").read_bytes()

    class Args:
        out, n_max, figure4_samples, overwrite = str(folder), 10, 0, False
    with pytest.raises(ParameterError, match="exists"):
        list(reproduce.reproduce_command(Args()))
    assert (folder / "reproduce.md").read_bytes() == before


def test_the_command_line_writes_the_report(tmp_path, capsys):
    from rank1_lattice.cli import main
    folder = tmp_path / "paper"
    assert main(["reproduce", "--out", str(folder), "--n-max", "60", "--figure4-samples", "5", "--json"]) == 0
    records = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert records[-1]["out"] == str(folder / "reproduce.md") and (folder / "reproduce.md").exists()
    assert main(["reproduce", "--out", str(folder), "--n-max", "60", "--json"]) == 2  # refuses to overwrite
    assert main(["reproduce", "--out", str(folder), "--n-max", "3"]) == 2           # n_max below 4
    assert main(["reproduce", "--out", str(folder), "--n-max", "60", "--figure4-samples", "0",
                 "--overwrite"]) == 0
