"""The text in src/ stands alone: no comment, docstring or message points at a path outside the
repository (the project's `shared/` notes, `models.md`) or at an issue number ("issue 10"); it
says the fact itself or names the docs/ page that holds it."""

from __future__ import annotations

import io
import re
import tokenize
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "evorobo"
OUTSIDE = re.compile(r"(?<![\w-])(?:\.\./)*shared/|\bmodels\.md\b|\bissues? ?#?\d+\b", re.I)


def offending(source: str, name: str = "<text>") -> list[str]:
    """`name:line: text` of each comment or string literal (docstrings included) that points
    outside the repository or at an issue number."""
    out = []
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type in (tokenize.COMMENT, tokenize.STRING) or tok.type == getattr(
                tokenize, "FSTRING_MIDDLE", -1):
            for m in OUTSIDE.finditer(tok.string):
                line = tok.start[0] + tok.string[: m.start()].count("\n")
                out.append(f"{name}:{line}: {m.group(0)!r}")
    return out


def test_the_check_finds_what_it_looks_for():
    bad = ('"""Semantics (`shared/notes/models.md`, section 2)."""\n'
           'x = 1  # the model before issue 10\n'
           'y = "see ../shared/seeds"\n'
           'z = f"as issue #24 says {x}"\n')
    found = offending(bad)
    assert len(found) == 5, found  # shared/, models.md, issue 10, ../shared/, issue #24
    assert offending('"""The ant shares its trail; see docs/memory-study.md."""\n'
                     "n = 10  # tissue 10 is no issue\n") == []


def test_src_points_nowhere_outside_the_repository():
    bad = []
    for path in sorted(SRC.rglob("*.py")):
        bad += offending(path.read_text(encoding="utf-8"), str(path.relative_to(SRC.parent)))
    assert bad == [], "\n".join(bad)


def test_tests_point_nowhere_outside_the_repository():
    tests = Path(__file__).resolve().parent
    bad = []
    for path in sorted(tests.rglob("*.py")):
        if path.name == Path(__file__).name:  # its own examples of what is refused
            continue
        bad += offending(path.read_text(encoding="utf-8"), str(path.relative_to(tests.parent)))
    assert bad == [], "\n".join(bad)


def test_public_definitions_are_documented():
    """Every public function and class at the top of a module in src/ says what it is for."""
    import ast

    bare = []
    for path in sorted(SRC.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in tree.body:
            if (isinstance(node, (ast.FunctionDef, ast.ClassDef)) and not node.name.startswith("_")
                    and not ast.get_docstring(node)):
                bare.append(f"{path.relative_to(SRC.parent)}:{node.lineno} {node.name}")
    assert bare == [], "\n".join(bare)
