"""The command line's start-up imports, progress line and Ctrl-C (docs/speed.md).

Progress is drawn only on a terminal (a pseudo-terminal here); Ctrl-C is
SIGINT sent to a command in the middle of its work: exit status 130, one
line on stderr, no traceback, no output file."""
import os
import pty
import select
import signal
import subprocess
import sys
import time

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
N61 = str(2**61)
START_UP = 3.0      # seconds before SIGINT: the command is past its imports, in its work

NO_NUMPY = {
    "search": ["search", "--n", "56"],
    "search range": ["search", "--n", "4-300"],
    "mindist": ["mindist", "--n", "56", "--g", "4,7"],
    "sequence": ["sequence", "--base", "3", "--m-max", "7"],
    "anisotropic": ["anisotropic", "--n", "56", "--angle", "303", "--width", "0.3"],
}


@pytest.mark.parametrize("name", NO_NUMPY)
def test_lattice_commands_do_not_import_numpy(name):
    probe = ("import sys; from rank1_lattice.cli import main; status = main(sys.argv[1:]); "
             "print('IMPORTED', sorted(m for m in ('numpy', 'bpy', 'dataclasses', 'OpenImageIO') "
             "if m in sys.modules), file=sys.stderr); sys.exit(status)")
    done = subprocess.run([sys.executable, "-c", probe, *NO_NUMPY[name]], cwd=ROOT,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert "IMPORTED []" in done.stderr


def _spawn_on_pty(args):
    """The command with stderr on a pseudo-terminal (stdout a pipe)."""
    master, slave = pty.openpty()
    process = subprocess.Popen([sys.executable, "-m", "rank1_lattice", *args], cwd=ROOT,
                               stdout=subprocess.PIPE, stderr=slave, stdin=subprocess.DEVNULL)
    os.close(slave)
    return process, master


def _read_until(master, needle, timeout):
    seen, deadline = b"", time.monotonic() + timeout
    while needle not in seen and time.monotonic() < deadline:
        ready, _, _ = select.select([master], [], [], 0.2)
        if ready:
            try:
                seen += os.read(master, 4096)
            except OSError:
                break
    return seen.decode(errors="replace")


@pytest.mark.parametrize("args, expect", [
    (["search", "--n", N61, "--method", "exhaustive"], "ETA"),
    (["search", "--n", N61, "--threads", "1"], "ETA"),
    # the anisotropic scan reports no total: the line shows the time spent
    (["anisotropic", "--n", str(10**12), "--angle", "30", "--width", "0.5", "--method", "exhaustive"], "elapsed"),
])
def test_progress_line_on_a_terminal_then_ctrl_c(args, expect):
    process, master = _spawn_on_pty(args)
    try:
        seen = _read_until(master, expect.encode(), 60)
        assert "rank1: " in seen and expect in seen, seen[-300:]
        if expect == "ETA":
            assert "%" in seen and "/s" in seen, seen[-300:]
        process.send_signal(signal.SIGINT)
        out, _ = process.communicate(timeout=30)
        rest = _read_until(master, b"interrupted", 5)
    finally:
        process.kill()
        os.close(master)
    assert process.returncode == 130
    assert "rank1: interrupted" in rest and "Traceback" not in seen + rest
    assert out == b""


def test_quiet_draws_nothing_on_a_terminal():
    process, master = _spawn_on_pty(["search", "--n", N61, "--method", "exhaustive", "--quiet"])
    try:
        time.sleep(START_UP)
        seen = _read_until(master, b"%", 1.5)
        process.send_signal(signal.SIGINT)
        process.communicate(timeout=30)
        seen += _read_until(master, b"interrupted", 5)
    finally:
        process.kill()
        os.close(master)
    assert "%" not in seen and "rank1: interrupted" in seen and process.returncode == 130


def test_no_progress_when_stderr_is_not_a_terminal():
    done = subprocess.run([sys.executable, "-m", "rank1_lattice", "search", "--n", "4-3000", "--json"], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stderr == ""
    assert len(done.stdout.splitlines()) == 2997 and all(line.startswith("{") for line in done.stdout.splitlines())


LONG_COMMANDS = {
    "search": ["search", "--n", N61, "--method", "exhaustive"],
    "search exact": ["search", "--n", N61],
    "search range": ["search", "--n", f"{2**40}-{2**40 + 100000}", "--json"],
    "sequence": ["sequence", "--base", "2", "--m-max", "60", "--method", "exhaustive"],
    "anisotropic": ["anisotropic", "--n", str(10**12), "--angle", "30", "--width", "0.5", "--method", "exhaustive"],
    "reproduce": ["reproduce", "--out", "{tmp}/paper", "--n-max", "1000000"],
    "bake": ["bake", "sample_scenes/wood/wood.png", "--n", "262144", "--out", "{tmp}/wood.exr"],
}


@pytest.mark.parametrize("name", LONG_COMMANDS)
def test_ctrl_c_exits_130_with_one_line_and_no_file(name, tmp_path):
    args = [a.replace("{tmp}", str(tmp_path)) for a in LONG_COMMANDS[name]]
    process = subprocess.Popen([sys.executable, "-m", "rank1_lattice", *args], cwd=ROOT,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    time.sleep(START_UP)
    assert process.poll() is None, process.communicate()
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=60)
    err = err.decode()
    assert process.returncode == 130, err
    assert err.strip().splitlines() == ["rank1: interrupted"], err
    if "--json" in args:
        lines = out.decode().splitlines()
        assert lines[-1] == '{"error": "interrupted"}' and all(line.startswith("{") for line in lines)
    written = [os.path.join(folder, f) for folder, _, files in os.walk(tmp_path) for f in files]
    assert written == [], written
