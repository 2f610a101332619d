"""json.dumps for the records the commands print, without importing json
where it can: json imports re, which is most of what `--json` added to a
small command's start-up.

dumps() writes dicts, lists, tuples, ints, bools, None, finite floats and
printable ASCII strings itself, exactly as json.dumps does with its
defaults; anything else (NaN, a non-ASCII or escaped character, another
type) goes to json.dumps.  tests/test_cli_fast.py compares the two.
"""


class _Unusual(Exception):
    """A value this writer leaves to json.dumps."""


def _plain(text):
    return text.isascii() and text.isprintable() and '"' not in text and "\\" not in text


def _write(value, parts):
    if value is None or isinstance(value, bool):
        parts.append({None: "null", True: "true", False: "false"}[value])
    elif isinstance(value, int):
        parts.append(int.__repr__(value))
    elif isinstance(value, float):
        if value != value or value in (float("inf"), float("-inf")):
            raise _Unusual
        parts.append(float.__repr__(value))
    elif isinstance(value, str):
        if not _plain(value):
            raise _Unusual
        parts.append(f'"{value}"')
    elif isinstance(value, (list, tuple)):
        parts.append("[")
        for i, item in enumerate(value):
            if i:
                parts.append(", ")
            _write(item, parts)
        parts.append("]")
    elif isinstance(value, dict):
        parts.append("{")
        for i, (key, item) in enumerate(value.items()):
            if not isinstance(key, str) or not _plain(key):
                raise _Unusual
            parts.append(f'{", " if i else ""}"{key}": ')
            _write(item, parts)
        parts.append("}")
    else:
        raise _Unusual


def dumps(value):
    """json.dumps(value)."""
    parts = []
    try:
        _write(value, parts)
    except _Unusual:
        import json
        return json.dumps(value)
    return "".join(parts)
