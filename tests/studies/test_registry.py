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


BOOK = ["memory", "symmetry", "modular", "jefferson", "baseline"]  # the book's, in order
ENTRY_POINTS = registry._entry_points  # the real ones (the book's), before a test adds its own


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
                        lambda: {**ENTRY_POINTS(), "mine": _EntryPoint("mine", "mystudy_mod")})
    yield tmp_path
    sys.modules.pop("mystudy_mod", None)


def test_builtin_studies_follow_the_protocol():
    found = registry.studies()
    assert [s.slug for s in found][:len(BOOK)] == BOOK
    for s in found:
        # the book's studies are `Study` subclasses, each its package's `study.STUDY`
        assert isinstance(s, protocol.Study) and s.order < protocol.DEFAULT_ORDER
        assert type(s) is not protocol.Study and not hasattr(s, "module")
        assert type(s).__module__ == f"evorobo_studies.{s.slug}.study"
        assert sys.modules[f"evorobo_studies.{s.slug}.study"].STUDY is s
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
                        lambda: {**ENTRY_POINTS(),
                                 "mine": _EntryPoint("mine", "no_such_module_here")})
    broken: list = []
    assert [s.slug for s in registry.studies(broken)] == BOOK
    assert broken and broken[0][0] == "mine"
    with pytest.raises(SystemExit):  # the CLI still works; the broken study is named
        main(["study", "--help"])
    err = capsys.readouterr().err
    assert "study mine is not available" in err


class _Tiny(protocol.Study):
    """A study as a subclass: one FSM experiment, a page, its own `pursuit` subcommand."""

    def __init__(self):
        super().__init__("tiny", "a tiny study", title="Tiny: a study as a class",
                         prefixes=("tiny-",), order=5)

    def add_arguments(self, p):
        from evorobo import options

        options.add_db(p)

    def run(self, args):
        print("TINY-RAN")
        return 0

    def report_page(self, db, names, data, figdir):
        return {"findings": ["TINY-FINDING"]}

    def add_commands(self, hooks):
        p = hooks.subcommands("pursuit").add_parser("tiny", help="the tiny study's own")
        p.set_defaults(func=lambda args: print("TINY-PURSUIT") or 0)


class _Loaded:
    def __init__(self, name, obj):
        self.name, self.value, self._obj = name, f"tests:{name}", obj

    def load(self):
        return self._obj


def test_a_study_subclass_is_a_study_of_the_registry(monkeypatch, capsys):
    tiny = _Tiny()
    monkeypatch.setattr(registry, "_entry_points",
                        lambda: {**ENTRY_POINTS(), "tiny": _Loaded("tiny", tiny)})
    found = registry.studies()
    assert found[0] is tiny and [s.slug for s in found[1:]] == BOOK  # order 5: first
    assert tiny.has_page and not tiny.has_scaling and tiny.owns("tiny-x")
    assert tiny.command == "evorobo study tiny" and tiny.summary == "a tiny study"
    assert not protocol.Study("bare", "no page").has_page
    assert main(["study", "tiny"]) == 0 and "TINY-RAN" in capsys.readouterr().out
    assert main(["pursuit", "tiny"]) == 0 and "TINY-PURSUIT" in capsys.readouterr().out
    # an entry point whose study has another slug is refused, naming both
    monkeypatch.setattr(registry, "_entry_points", lambda: {"other": _Loaded("other", tiny)})
    with pytest.raises(TypeError, match="'other'.*names the study 'tiny'"):
        registry.load_study("other")


def test_only_open_commands_take_a_studys_subcommands():
    from evorobo.cli import build_parser
    from evorobo.cli_hooks import CommandHooks

    parser = build_parser()
    commands = next(a for a in parser._actions if a.dest == "command")
    hooks = CommandHooks(commands, None)
    assert hooks.open() == ["pursuit"]
    pursuit = commands.choices["pursuit"]
    sub = next(a for a in pursuit._actions if a.dest == "pursuit")
    # the arena's own, then the symmetry study's, added through the hook
    assert list(sub.choices) == ["table", "eval", "dt-study", "show", "classify", "landscape",
                                 "census"]
    with pytest.raises(TypeError, match="evorobo run: no such command open.*open: pursuit"):
        hooks.subcommands("run")


def test_the_source_trees_pyproject_names_the_book():
    import tomllib
    from pathlib import Path

    import evorobo

    eps = registry.source_tree_entry_points()
    root = Path(evorobo.__file__).resolve().parents[2]
    table = tomllib.loads((root / "pyproject.toml").read_text())["project"]["entry-points"]
    assert sorted(eps) == sorted(BOOK) == sorted(table["evorobo.studies"])
    assert {ep.value for ep in eps.values()} == {f"evorobo_studies.{s}.study:STUDY" for s in BOOK}
    assert set(eps) <= set(registry._entry_points())


def test_the_one_file_study_example_runs_and_gets_a_page(tmp_path, monkeypatch, capsys):
    # examples/own_study.py, the file docs/architecture.md says to copy, as its entry point
    # (`few-states = "mypkg.own_study:STUDY"`) would register it
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "examples" / "own_study.py"
    spec = importlib.util.spec_from_file_location("own_study_example", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    monkeypatch.setattr(registry, "_entry_points",
                        lambda: {**ENTRY_POINTS(), "few-states": _Loaded("few-states", mod.STUDY)})
    db, out = tmp_path / "r.db", tmp_path / "site"
    assert main(["study", "few-states", "--quick", "--db", str(db), "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "2 states: best food" in text and "4 states: best food" in text and "(2 runs)" in text
    assert main(["report", "--db", str(db), "--out", str(out)]) == 0
    page = (out / "study-few-states.html").read_text()
    assert "Few states" in page and "few-states-4" in page
