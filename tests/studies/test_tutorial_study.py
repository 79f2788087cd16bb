"""docs/tutorial.md section 9: a new study is three small files on the study driver. The
tutorial's package, registered as its entry point would register it, runs from the CLI (the
driver's options, overrides, resume and files) and gets its own report page."""

import json
import sys

import pytest

from evorobo.cli import main
from evorobo.studies import registry
from tests.helpers_docs import tutorial_files, write_tutorial_files

STUDY_FILES = ("reach_study/__init__.py", "reach_study/plan.py", "reach_study/analysis.py")


@pytest.fixture
def tutorial(tmp_path, monkeypatch):
    """The tutorial's files in an empty folder, on sys.path, with `reach` as an entry point."""
    files = tutorial_files()
    write_tutorial_files(files, tmp_path)
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))

    class EntryPoint:  # what `pip install` of the tutorial's pyproject gives
        name, value = "reach", "reach_study"

        def load(self):
            import importlib

            return importlib.import_module("reach_study")

    book = registry._entry_points()
    monkeypatch.setattr(registry, "_entry_points", lambda: {**book, "reach": EntryPoint()})
    before = set(sys.modules)
    yield files
    for name in set(sys.modules) - before:
        if name.split(".")[0] in ("reach_study", "reach_keys"):
            del sys.modules[name]
    from evorobo.tasks import resolve

    resolve._PROBLEMS.clear()


def test_three_small_files(tutorial):
    assert set(STUDY_FILES) <= set(tutorial)
    for name in STUDY_FILES:
        assert len(tutorial[name].splitlines()) <= 45, name


def test_the_tutorial_study_runs_resumes_and_has_a_page(tutorial, tmp_path, capsys):
    db = tmp_path / "study.db"
    assert main(["study", "reach", "--quick", "--db", str(db), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "goal 1:" in out and "goal 4:" in out and "(2 runs)" in out
    summary = tmp_path / "reach-quick" / "summary.json"
    result = json.loads(summary.read_text())
    assert [r["goal"] for r in result["rows"]] == [1.0, 4.0]
    assert all(r["runs"] == 2 and r["best"] <= r["mean"] for r in result["rows"])
    assert result["workers"] == 1 and result["seconds_running"] >= 0
    # analysing what is stored gives the same rows, and runs nothing
    assert main(["study", "reach", "--quick", "--db", str(db), "--quiet",
                 "--analyse-only"]) == 0
    again = json.loads(summary.read_text())
    assert again["rows"] == result["rows"] and again["seconds_running"] is None
    # an override is a variant of its own, named after it
    assert main(["study", "reach", "--quick", "--db", str(db), "--quiet", "--out", "v",
                 "--set", "evolution.population=10"]) == 0
    import evorobo

    with evorobo.Store(db, readonly=True) as store:
        names = set(store.experiments()["name"])
    assert names == {"reach-quick-goal1", "reach-quick-goal4",
                     "reach-quick-goal1-evolution.population=10",
                     "reach-quick-goal4-evolution.population=10"}
    assert main(["report", "--db", str(db), "--out", "site", "--quiet"]) == 0
    page = (tmp_path / "site" / "study-reach.html").read_text()
    assert "Reach: goals near and far" in page and "2 goals run (quick preset)" in page
    assert "Distance left, by goal (quick preset)" in page


def test_the_tutorial_study_refuses_bad_options(tutorial, tmp_path, capsys):
    db = tmp_path / "bad.db"
    for bad in (["--runs", "1"], ["--workers", "0"], ["--seed", "-1"]):
        assert main(["study", "reach", "--quick", "--db", str(db), *bad]) == 2
        assert capsys.readouterr().err.startswith("evorobo: error: --")
    assert not db.exists()
