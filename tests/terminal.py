"""A command run as a user runs it in a terminal, for the progress-line and
Ctrl-C tests: stderr on a pseudo-terminal (stdout a pipe, so --json output
can be checked on its own), and Ctrl-C as the terminal sends it, SIGINT to
the command's whole process group (a child Blender included)."""
import os
import pty
import select
import signal
import subprocess
import time


def spawn_on_pty(argv, **popen):
    """(process, master): argv started in its own process group, stderr on a
    pseudo-terminal whose master end the caller reads and closes."""
    master, slave = pty.openpty()
    process = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=slave, stdin=subprocess.DEVNULL,
                               start_new_session=True, **popen)
    os.close(slave)
    return process, master


def read_until(master, needles, timeout):
    """What the terminal shows until every one of `needles` (bytes) appeared, or timeout."""
    seen, deadline = b"", time.monotonic() + timeout
    while not all(needle in seen for needle in needles) and time.monotonic() < deadline:
        ready, _, _ = select.select([master], [], [], 0.2)
        if ready:
            try:
                chunk = os.read(master, 4096)
            except OSError:     # the command ended and closed the terminal
                break
            if not chunk:
                break
            seen += chunk
    return seen.decode(errors="replace")


def ctrl_c(process, master, timeout=60):
    """Press Ctrl-C: (stdout, what the terminal showed afterwards)."""
    os.killpg(process.pid, signal.SIGINT)
    out, _ = process.communicate(timeout=timeout)
    return out, read_until(master, [b"interrupted\r\n"], 5)



def drawn_then_ctrl_c(argv, wait, look, **popen):
    """Run argv on a terminal, let it work `wait` seconds, read for `look` more
    seconds what it draws (up to a "%"), then press Ctrl-C: (what it drew before
    the Ctrl-C, what it showed afterwards, its exit status)."""
    process, master = spawn_on_pty(argv, **popen)
    try:
        time.sleep(wait)
        seen = read_until(master, [b"%"], look)
        _, rest = ctrl_c(process, master)
    finally:
        process.kill()
        os.close(master)
    return seen, rest, process.returncode
