"""The `RANK1 PASS|FAIL name: detail` lines and the console of a Blender check
script that ends with `RANK1 DONE` (tests/realblender/headless_checks.py and
gui_driver.py, the Windows and arm64 drivers built on them), read and asserted
one way for every test of them.

A failure shows the output around its cause: the console up to a FAIL line,
its end when a line is missing, the lines after the first console problem.
"""
import re

RESULT = re.compile(r"^RANK1 (PASS|FAIL) ([\w.-]+)(?:: (.*))?$", re.M)
DONE = "RANK1 DONE"
# Console lines a user must never see.
PROBLEMS = ("Traceback", "OpenImageIO was not compiled", "Could not set default font", "font face",
            "No module named")
TAIL = 3000          # characters of output a failure shows
CONTEXT = 20         # lines shown from the first console problem on (a traceback's frames and error)


def results(output):
    """{behaviour: (passed, detail)} from a check script's `RANK1 PASS|FAIL name: detail` lines."""
    return {name: (verdict == "PASS", detail or "") for verdict, name, detail in RESULT.findall(output)}


def console_problems(output):
    """Lines of a Blender console that a user must never see."""
    return [line for line in output.splitlines() if any(word in line for word in PROBLEMS)]


def assert_check_passed(output, name):
    """The check `name` reported, and its last line says PASS."""
    reported = [match for match in RESULT.finditer(output) if match[2] == name]
    assert reported, f"{name} did not run (no RANK1 PASS|FAIL {name} line); the output ends:\n{output[-TAIL:]}"
    last = reported[-1]
    assert last[1] == "PASS", \
        f"{name}: {last[3] or ''}\nthe output up to its FAIL line:\n{output[max(0, last.end() - TAIL):last.end()]}"


def assert_done(output):
    """The script ran to its end (its `RANK1 DONE` line)."""
    assert DONE in output, f"no {DONE} line: the script stopped early; the output ends:\n{output[-TAIL:]}"


def assert_console_clean(output, done=True):
    """No console line a user must never see; with `done`, also that the script ran to its end."""
    if done:
        assert_done(output)
    problems = console_problems(output)
    assert not problems, f"{len(problems)} console problem line(s): {problems}\n" \
                         f"from the first on:\n{from_first_problem(output, problems[0])}"


def from_first_problem(output, problem):
    """CONTEXT lines of the console from the line `problem` on."""
    lines = output.splitlines()
    first = lines.index(problem)
    return "\n".join(lines[first:first + CONTEXT])
