"""The docs site (mkdocs.yml: Material for MkDocs, the guides of docs/ and the API reference from
the docstrings by mkdocstrings) builds with `mkdocs build --strict` and no warning at all: a
broken link or anchor (mkdocs.yml's `validation` makes them warnings), a page left out of the
nav, a `::: name` that does not resolve or a docstring griffe cannot parse fails here."""

from __future__ import annotations

import os
import re
import subprocess
import sys
import types
from pathlib import Path

import pytest

import evorobo

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> tuple[Path, str]:
    out = tmp_path_factory.mktemp("site")
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}  # Material's notice on stdout, not a log
    run = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--config-file",
                          str(ROOT / "mkdocs.yml"), "--site-dir", str(out)], cwd=ROOT, env=env,
                         capture_output=True, text=True, timeout=240)
    log = run.stdout + run.stderr
    assert run.returncode == 0, log[-4000:]
    return out, log


def test_the_site_builds_strictly_without_warnings(site):
    out, log = site
    warnings = [line for line in log.splitlines() if re.match(r"\s*(WARNING|ERROR)\b", line)]
    assert warnings == []
    assert (out / "index.html").is_file() and (out / "api" / "index.html").is_file()


def nav_pages() -> list[str]:
    return re.findall(r"^\s*-\s+(?:[^:\n]+:\s+)?(\S+\.md)\s*$",
                      (ROOT / "mkdocs.yml").read_text(), re.M)


def test_every_guide_is_in_the_nav_and_the_tutorial_comes_first():
    nav = nav_pages()
    guides = sorted(p.name for p in (ROOT / "docs").glob("*.md"))
    assert sorted(p for p in nav if "/" not in p) == guides
    assert nav[:3] == ["index.md", "install.md", "tutorial.md"]
    api = sorted(p.relative_to(ROOT / "docs").as_posix()
                 for p in (ROOT / "docs" / "api").glob("*.md"))
    assert sorted(p for p in nav if p.startswith("api/")) == api


def test_the_api_reference_has_every_public_name_of_evorobo(site):
    out, _ = site
    html = "".join(p.read_text() for p in (out / "api").rglob("*.html"))
    ids = set(re.findall(r'id="(evorobo\.[\w.]+)"', html))
    missing = []
    for name in evorobo.__all__:
        if name == "__version__":
            continue
        obj = getattr(evorobo, name)
        if isinstance(obj, types.ModuleType):  # a public subpackage: each of its names
            subs = [(f"evorobo.{name}.{n}", getattr(obj, n)) for n in obj.__all__]
        else:
            subs = [(f"evorobo.{name}", obj)]
        for shown, o in subs:
            if not callable(o):
                continue
            if f"{o.__module__}.{o.__qualname__}" not in ids:
                missing.append(f"{shown} ({o.__module__}.{o.__qualname__})")
    assert missing == []
    # and the pages carry the docstrings, not only headings
    tasks = (out / "api" / "tasks.html").read_text()
    assert "A task from a fitness function" in tasks
    store = (out / "api" / "store.html").read_text()
    assert 'id="evorobo.runs.store.Store.generations"' in store
