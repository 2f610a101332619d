"""Named checks inside Blender: the script registers functions with @check,
run() calls those asked for in order and prints one line each,
"PASS <name>" or "FAIL <name>" and the traceback, and goes on after a
failure.  tests/blender_run.py's run_checks() reads these lines, so each
pytest test asserts one named behaviour."""
import traceback

CHECKS = {}


def check(function):
    """Register function as the check named after it (without "check_")."""
    CHECKS[function.__name__.removeprefix("check_")] = function
    return function


def run(names=None):
    """Run the named checks (all, in order of definition, by default); True if all passed."""
    names = list(CHECKS) if not names else names
    print("CHECKS", " ".join(CHECKS), flush=True)
    passed = True
    for name in names:
        try:
            CHECKS[name]()
        except Exception:                  # report it and go on with the other checks
            print(f"FAIL {name}\n{traceback.format_exc()}", flush=True)
            passed = False
        else:
            print(f"PASS {name}", flush=True)
    return passed
