"""A plain invocation of a command described as data, parsed without argparse.

Importing argparse (with re, enum, gettext and locale) is most of what a
small `rank1 search --n 101` spends starting up.  parse() accepts only what
it fully understands: the command, then its options spelled out in full,
each with a valid value where it takes one, every required option present.
It returns the namespace argparse would return; for anything else (help,
an error, an abbreviation, --opt=value, a value that starts with a dash and
is no negative number) it returns None and cli hands the list to argparse,
so help and error messages are argparse's own.  tests/test_cli_fast.py checks
both paths against each other on a table of argument lists.
"""
import types

# The add_argument keys this parser follows; an option with any other key
# (nargs, dest, another action...) leaves its command to argparse.
KNOWN_KEYS = {"type", "required", "default", "choices", "action", "help", "metavar"}


def _is_value(text):
    """Whether argparse reads text as an option's value rather than as an option:
    it does not start with a dash, or it is a negative number (argparse's
    pattern ^-\\d+$|^-\\d*\\.\\d+$, for a parser with no option like -1).  A
    newline is left to argparse ($ matches before one)."""
    if not text.startswith("-"):
        return True
    if "\n" in text:
        return False
    whole, dot, fraction = text[1:].partition(".")
    if dot:
        return (whole == "" or whole.isdecimal()) and fraction.isdecimal()
    return whole.isdecimal()


def _default(spec):
    if spec.get("action") == "store_true":
        return spec.get("default", False)
    default = spec.get("default")
    if isinstance(default, str) and "type" in spec:    # argparse converts a text default
        default = spec["type"](default)
    return default


def parse(argv, handler, options):
    """The namespace argparse would give for argv (argv[0] the command, with
    this handler and these options, every command's included), or None where
    argparse must decide."""
    actions, values = {}, {"command": argv[0]}
    for flag, spec in options:
        if (not flag.startswith("--") or not spec.keys() <= KNOWN_KEYS
                or spec.get("action", "store_true") != "store_true"):
            return None
        dest = flag[2:].replace("-", "_")   # argparse's dest for a long option
        actions[flag] = dest, spec
        values[dest] = _default(spec)
    values["handler"] = handler     # the subparser's set_defaults
    seen = set()
    tokens = iter(argv[1:])
    for token in tokens:
        if token not in actions:
            return None
        dest, spec = actions[token]
        seen.add(token)
        if "action" in spec:
            values[dest] = True
            continue
        text = next(tokens, None)
        if text is None or not _is_value(text):
            return None
        try:
            value = spec["type"](text) if "type" in spec else text
        except Exception:       # argparse reports it, in its own words
            return None
        if "choices" in spec and value not in spec["choices"]:
            return None
        values[dest] = value
    if any(spec.get("required") and flag not in seen for flag, spec in options):
        return None
    return types.SimpleNamespace(**values)
