"""Tasks outside the package: a dotted path, the evorobo.tasks entry points; bare names stay
built in; every bad task.kind is one line naming task.kind (exit 2 from the CLI)."""

import importlib.metadata
import sys
import textwrap

import pytest

from evorobo.cli import main
from evorobo.errors import UserError
from evorobo.tasks.registry import load_task
from evorobo.tasks.resolve import resolve_config, run_full

TASK = textwrap.dedent('''
    from dataclasses import dataclass

    import numpy as np

    from evorobo import Evaluation, Problem, VectorSpace, param


    @dataclass(frozen=True)
    class TaskConfig:
        target: float = param(0.5, min=0.0, max=1.0, help="where the optimum is")


    def build(task, genome):
        space = VectorSpace([0.0, 0.0], [1.0, 1.0])

        def evaluate(pop, generation, rng_seed):
            return Evaluation(-np.abs(pop.x - task.target).sum(axis=1))

        return Problem(space=space, evaluate=evaluate, maximize=True, deterministic=True)
''')


@pytest.fixture
def pkg(tmp_path, monkeypatch):
    """A package `mytasks` with a module `mytasks.simple` on sys.path."""
    root = tmp_path / "lib"
    (root / "mytasks").mkdir(parents=True)
    (root / "mytasks" / "__init__.py").write_text("")
    (root / "mytasks" / "simple.py").write_text(TASK)
    (root / "mytasks" / "holder.py").write_text(
        "from mytasks import simple as inner\nOTHER = 1\n")
    (root / "mytasks" / "broken.py").write_text("def (:\n")
    (root / "mytasks" / "needs.py").write_text("import no_such_dependency_xyz\n")
    monkeypatch.syspath_prepend(str(root))
    yield root
    for name in [m for m in sys.modules if m == "mytasks" or m.startswith("mytasks.")]:
        del sys.modules[name]


def config(kind, **task):
    return {"experiment": {"name": "x"}, "task": {"kind": kind, **task},
            "genome": {"kind": "vector", "length": 2},
            "evolution": {"population": 20, "generations": 3}}


def test_dotted_path_task_runs(pkg):
    cfg = resolve_config(config("mytasks.simple", target=0.25))
    assert cfg["task"] == {"kind": "mytasks.simple", "target": 0.25}
    out = run_full(cfg, 0)
    assert len(out["generations"]) == 3 and out["final"]["best_fitness"] <= 0
    with pytest.raises(UserError, match=r"^task\.target: must be <= 1"):
        resolve_config(config("mytasks.simple", target=2.0))


@pytest.mark.parametrize("kind", ["mytasks.holder:inner", "mytasks.holder.inner"])
def test_an_attribute_of_a_module(pkg, kind):
    assert load_task(kind).__name__ == "mytasks.simple"


@pytest.mark.parametrize("kind, message", [
    ("mytasks.nosuch", r"unknown task 'mytasks.nosuch'"),
    ("nosuchpkg_xyz.mod", r"unknown task 'nosuchpkg_xyz.mod'"),
    ("mytasks.holder:nosuch", r"has no attribute 'nosuch'"),
    ("mytasks.holder", r"is not a task \(missing TaskConfig, build"),
    ("mytasks.broken", r"importing 'mytasks.broken' failed: SyntaxError"),
    ("mytasks.needs", r"importing 'mytasks.needs' failed: ModuleNotFoundError"),
    ("my tasks", r"expected a task name"),
    ("a..b", r"expected a task name"),
])
def test_bad_kind_is_one_line_naming_task_kind(pkg, kind, message):
    with pytest.raises(UserError, match=r"^task\.kind: ") as exc:
        resolve_config(config(kind))
    assert "\n" not in str(exc.value)
    assert __import__("re").search(message, str(exc.value)), str(exc.value)


def test_bad_kind_from_the_cli_exits_2(pkg, tmp_path, capsys):
    toml = tmp_path / "c.toml"
    toml.write_text('[task]\nkind = "mytasks.nosuch"\n')
    assert main(["run", str(toml), "--db", str(tmp_path / "r.db"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("evorobo: error: task.kind: unknown task 'mytasks.nosuch'")
    assert err.count("\n") == 1
    assert not (tmp_path / "r.db").exists()


class FakeEntryPoints:
    def __init__(self, eps):
        self.eps = eps

    def __call__(self, group=None, **kw):
        return [ep for ep in self.eps if ep.group == group]


def entry_point(name, value):
    return importlib.metadata.EntryPoint(name=name, value=value, group="evorobo.tasks")


def test_entry_point_group(pkg, monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(importlib.metadata, "entry_points", FakeEntryPoints([
        entry_point("simple", "mytasks.simple"),
        entry_point("viaattr", "mytasks.holder:inner"),
        entry_point("ant", "mytasks.simple"),  # a bare built-in name stays built in
        entry_point("gone", "mytasks.nosuch"),
    ]))
    assert load_task("simple").__name__ == "mytasks.simple"
    assert load_task("viaattr").__name__ == "mytasks.simple"
    assert load_task("ant").__name__ == "evorobo.tasks.ant.task"
    with pytest.raises(UserError, match=r"^task\.kind: entry point 'gone' \(mytasks.nosuch\) "
                                        r"failed to load"):
        load_task("gone")
    with pytest.raises(UserError, match=r"\(known: ant, external, gone, modular, pursuit, simple, "
                                        r"viaattr; a task of your own"):
        load_task("nosuch_task_xyz")
    # and from the CLI
    toml = tmp_path / "c.toml"
    toml.write_text('[task]\nkind = "simple"\n[genome]\nkind = "vector"\nlength = 2\n'
                    '[evolution]\npopulation = 10\ngenerations = 2\n')
    db = tmp_path / "r.db"
    assert main(["run", str(toml), "--db", str(db), "--quiet"]) == 0
    assert main(["status", "--db", str(db), "--json"]) == 0
    assert '"done": 1' in capsys.readouterr().out


def test_bare_names_are_builtin_first(pkg, tmp_path, monkeypatch):
    (pkg / "ant.py").write_text(TASK)  # a top-level module named like a built-in task
    assert load_task("ant").__name__ == "evorobo.tasks.ant.task"
    (pkg / "own_bare_task.py").write_text(TASK)  # a bare name that is not built in: a module
    try:
        assert load_task("own_bare_task").__name__ == "own_bare_task"
    finally:
        sys.modules.pop("own_bare_task", None)


def test_a_module_in_the_current_folder_is_found(tmp_path, monkeypatch):
    here = tmp_path / "here"
    here.mkdir()
    (here / "cwd_task_xyz.py").write_text(TASK)
    monkeypatch.chdir(here)
    monkeypatch.setattr(sys, "path", [p for p in sys.path if p not in ("", str(here))])
    try:
        assert load_task("cwd_task_xyz").__name__ == "cwd_task_xyz"
        assert str(here) in sys.path
    finally:
        sys.modules.pop("cwd_task_xyz", None)
