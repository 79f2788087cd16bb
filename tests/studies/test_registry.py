"""The study protocol and registry: the built-in studies follow the protocol, and a user's study
from an entry point gets `evorobo study NAME`, `reproduce` and a report page of its own, with
nothing in `report/` or the CLI knowing it by name."""

from __future__ import annotations

import sys
import textwrap
import types

import pytest

from evorobo.cli import main
from evorobo.errors import UserError
from evorobo.studies import protocol, registry

USER_STUDY = '''
"""A user's study: one small ant experiment and a page with its own finding."""
from pathlib import Path

HELP = "my own study: a few FSM ants"
TITLE = "Mine: my own study"
SUMMARY = "A study written outside evorobo."
PREFIXES = ("mine-",)
REPRODUCE = True


def add_arguments(p):
    from evorobo import options

    options.add_db(p)
    options.add_workers(p)
    p.add_argument("--quick", action="store_true")
    options.add_quiet(p)


def run(args):
    import evorobo

    cfg = evorobo.resolve_config({
        "experiment": {"name": "mine-ant", "seed": 4, "runs": 2},
        "task": {"kind": "ant", "trail": "santafe", "steps": 200},
        "genome": {"kind": "fsm", "states": 3},
        "evolution": {"population": 20, "generations": 2, "top_k": 2}})
    evorobo.run_experiment(cfg, args.db, workers=args.workers, quiet=True)
    return 0


def report_page(db, names, data, figdir):
    from evorobo.report.blocks import generic_table

    return {"tables": [generic_table(names, data, "My experiments")],
            "findings": ["MY-FINDING: the ants ate some food"]}
'''


class _EntryPoint:
    def __init__(self, name, module):
        self.name, self.value, self._module = name, module, module

    def load(self):
        import importlib

        return importlib.import_module(self._module)


@pytest.fixture
def user_study(tmp_path, monkeypatch):
    (tmp_path / "mystudy_mod.py").write_text(textwrap.dedent(USER_STUDY))
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(registry, "_entry_points",
                        lambda: {"mine": _EntryPoint("mine", "mystudy_mod")})
    yield tmp_path
    sys.modules.pop("mystudy_mod", None)


def test_builtin_studies_follow_the_protocol():
    found = registry.studies()
    assert [s.slug for s in found][:len(registry.BUILTIN)] == list(registry.BUILTIN)
    for s in found:
        protocol.check_study(s.module, s.slug)
        assert isinstance(s.module, protocol.Study)
    pages = [s.slug for s in found if s.has_page]
    assert pages == ["memory", "symmetry", "modular", "jefferson"]
    assert [s.slug for s in found if s.reproduce] == ["memory", "symmetry", "modular"]
    assert registry.study_of("symmetry-quick-A-noise000-x").slug == "symmetry"
    assert registry.study_of("pursuit-mine").slug == "symmetry"
    assert registry.study_of("my-own") is None


def test_check_study_names_what_is_wrong():
    bad = types.ModuleType("bad")
    with pytest.raises(TypeError, match="missing HELP, add_arguments, run"):
        protocol.check_study(bad, "bad")
    bad.HELP, bad.add_arguments, bad.run = "x", lambda p: None, "not callable"
    with pytest.raises(TypeError, match="run is not callable"):
        protocol.check_study(bad, "bad")
    bad.run, bad.report_page = (lambda a: 0), (lambda *a: {})
    with pytest.raises(TypeError, match="needs a TITLE"):
        protocol.check_study(bad, "bad")
    bad.TITLE, bad.PREFIXES = "t", ["not", "a tuple"]
    with pytest.raises(TypeError, match="PREFIXES"):
        protocol.check_study(bad, "bad")
    old = types.ModuleType("old")  # a study written for the member's former name
    old.HELP, old.add_arguments, old.run = "x", lambda p: None, lambda a: 0
    old.TITLE, old.report_section = "t", lambda *a: {}
    with pytest.raises(TypeError, match="report_section is now called report_page"):
        protocol.check_study(old, "old")


def test_unknown_study_is_a_user_error():
    with pytest.raises(UserError, match="unknown study 'nope'"):
        registry.load_study("nope")


def test_a_users_study_runs_from_the_cli_and_gets_a_report_page(user_study, capsys):
    db, out = user_study / "r.db", user_study / "site"
    assert main(["study", "mine", "--db", str(db)]) == 0
    assert main(["report", "--db", str(db), "--out", str(out)]) == 0
    page = (out / "study-mine.html").read_text()
    assert "Mine: my own study" in page and "MY-FINDING" in page and "mine-ant" in page
    assert 'href="study-mine.html"' in (out / "index.html").read_text()
    # and `reproduce` runs it beside the built-in studies (`--only` keeps this test short)
    assert main(["reproduce", "--only", "mine", "--quick", "--db", str(db), "--out",
                 str(out), "--quiet"]) == 0


def test_a_broken_study_costs_only_itself(user_study, monkeypatch, capsys):
    monkeypatch.setattr(registry, "_entry_points",
                        lambda: {"mine": _EntryPoint("mine", "no_such_module_here")})
    broken: list = []
    assert [s.slug for s in registry.studies(broken)] == list(registry.BUILTIN)
    assert broken and broken[0][0] == "mine"
    with pytest.raises(SystemExit):  # the CLI still works; the broken study is named
        main(["study", "--help"])
    err = capsys.readouterr().err
    assert "study mine is not available" in err
