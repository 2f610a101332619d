"""The design notes in docs/ are what the code cites: every citation resolves.

A citation is a path docs/<page>.md, optionally with a GitHub-style #anchor
or followed by a quoted heading ("see docs/<page>.md, 'Some heading'"); links
inside README.md and docs/*.md are checked the same way.  The project
explains itself: nothing may cite a folder outside the repository or the
old unnumbered notes.
"""
import os
import re

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DOCS = os.path.join(ROOT, "docs")
TEXT_SUFFIXES = (".py", ".c", ".h", ".md", ".mk", ".toml", ".txt", ".json", ".ini", ".sh", ".cfg")
TEXT_NAMES = ("Makefile",)
SKIP_DIRS = {"build", "dist", "demo_output", "__pycache__", "node_modules"}
MAX_BYTES = 2 << 20

CITATION = re.compile(r"docs/([\w.-]+\.md)(?:#([\w%-]+))?(?:,? ['\"“‘]([^'\"”’\n]+)['\"”’])?")
MARKDOWN_LINK = re.compile(r"\[[^\]\n]*\]\(([^)\s]+)\)")
README_SECTION = re.compile(r"README(?:\.md)?[,:]? +['\"“‘]([^'\"”’\n]+)['\"”’]")
# Spelled in pieces so that this file does not match itself.
FORBIDDEN = ("../" + "shared", "math" + "-notes", "notes " + "§")


def anchor(heading):
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"[`*_]", "", heading.strip().lower())
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def headings(path):
    """[(text, anchor)] of a markdown file's headings, outside fenced code; repeats get -1, -2, ..."""
    found, seen, fenced = [], {}, False
    with open(path, encoding="utf-8") as stream:
        for line in stream:
            if line.lstrip().startswith("```"):
                fenced = not fenced
                continue
            match = None if fenced else re.match(r"#{1,6} +(.+?) *#* *$", line)
            if match:
                text = match.group(1)
                base = anchor(text)
                count = seen.get(base, 0)
                seen[base] = count + 1
                found.append((text, base if count == 0 else f"{base}-{count}"))
    return found


def text_files():
    for folder, dirs, files in os.walk(ROOT):
        dirs[:] = sorted(d for d in dirs if not d.startswith(".") and d not in SKIP_DIRS
                         and not d.endswith(".egg-info"))
        for name in sorted(files):
            path = os.path.join(folder, name)
            if (name.endswith(TEXT_SUFFIXES) or name in TEXT_NAMES) and os.path.getsize(path) <= MAX_BYTES:
                try:
                    with open(path, encoding="utf-8") as stream:
                        yield os.path.relpath(path, ROOT), stream.read()
                except UnicodeDecodeError:
                    continue


def line_of(text, offset):
    return text.count("\n", 0, offset) + 1


def check_target(doc_path, fragment, heading_text, where):
    """None if docs file, anchor and quoted heading exist, else what is wrong."""
    if not os.path.isfile(doc_path):
        return f"{where}: {os.path.relpath(doc_path, ROOT)} does not exist"
    if not doc_path.endswith(".md"):
        return None
    known = headings(doc_path)
    if fragment and fragment not in {a for _, a in known}:
        return f"{where}: no heading with anchor #{fragment} in {os.path.relpath(doc_path, ROOT)}"
    if heading_text and heading_text.strip().lower() not in {t.strip().lower() for t, _ in known}:
        return f"{where}: no heading {heading_text!r} in {os.path.relpath(doc_path, ROOT)}"
    return None


def test_anchor_follows_github():
    assert anchor("Lattices with a given shortest vector") == "lattices-with-a-given-shortest-vector"
    assert anchor("128-bit arithmetic and overflow") == "128-bit-arithmetic-and-overflow"
    assert anchor("Why the first valid norm is optimal (a proof)") == "why-the-first-valid-norm-is-optimal-a-proof"
    assert anchor("The `exact` search: λ1²") == "the-exact-search-λ1²"


def test_citation_patterns():
    assert CITATION.search("see docs/exact-search.md#tie-breaking.").groups() == (
        "exact-search.md", "tie-breaking", None)
    assert CITATION.search("see docs/lattices.md, 'Hermite normal form'").groups() == (
        "lattices.md", None, "Hermite normal form")
    assert README_SECTION.search('see README "Checkerboard" for how').group(1) == "Checkerboard"
    assert README_SECTION.search("(README: 'What is exact')").group(1) == "What is exact"


def test_headings_number_repeats_and_skip_code(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("# Title\n## Cost\n```\n# not a heading\n```\n## Cost\n")
    assert headings(str(page)) == [("Title", "title"), ("Cost", "cost"), ("Cost", "cost-1")]


def test_docs_exist_and_have_headings():
    pages = [name for name in os.listdir(DOCS) if name.endswith(".md")]
    assert "architecture.md" in pages and len(pages) >= 8
    for name in pages:
        assert headings(os.path.join(DOCS, name)), f"docs/{name} has no heading"


def test_every_docs_citation_resolves():
    problems, count = [], 0
    for rel, text in text_files():
        for match in CITATION.finditer(text):
            name, fragment, heading_text = match.groups()
            count += 1
            problem = check_target(os.path.join(DOCS, name), fragment, heading_text,
                                   f"{rel}:{line_of(text, match.start())}")
            if problem and problem not in problems:
                problems.append(problem)
    assert count >= 20, f"only {count} docs citations found: is the scan looking in the right place?"
    assert not problems, "\n".join(problems)


def test_every_link_in_readme_and_docs_resolves():
    pages = ["README.md"] + [os.path.join("docs", n) for n in sorted(os.listdir(DOCS)) if n.endswith(".md")]
    problems = []
    for rel in pages:
        with open(os.path.join(ROOT, rel), encoding="utf-8") as stream:
            text = stream.read()
        for match in MARKDOWN_LINK.finditer(text):
            target = match.group(1)
            if re.match(r"[a-z]+:", target):          # http:, https:, mailto:
                continue
            path, _, fragment = target.partition("#")
            full = os.path.join(ROOT, rel) if not path else os.path.normpath(
                os.path.join(ROOT, os.path.dirname(rel), path))
            if not os.path.exists(full):
                problems.append(f"{rel}:{line_of(text, match.start())}: {target} does not exist")
            elif full.endswith(".md"):
                problem = check_target(full, fragment, None, f"{rel}:{line_of(text, match.start())}")
                if problem:
                    problems.append(problem)
    assert not problems, "\n".join(problems)


def test_every_readme_section_citation_resolves():
    known = {text.strip().lower() for text, _ in headings(os.path.join(ROOT, "README.md"))}
    problems = [f"{rel}:{line_of(text, m.start())}: README has no heading {m.group(1)!r}"
                for rel, text in text_files() if rel != os.path.join("tests", "test_docs.py")
                for m in README_SECTION.finditer(text) if m.group(1).strip().lower() not in known]
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("forbidden", FORBIDDEN)
def test_nothing_cites_material_outside_the_project(forbidden):
    offenders = [f"{rel}:{line_of(text, text.index(forbidden))}" for rel, text in text_files() if forbidden in text]
    assert not offenders, f"{forbidden!r} cited in: " + ", ".join(offenders)
