"""Each strategy reads its own checkpoints on resume (`registry.check_checkpoint`): a checkpoint
of another version is refused with one line naming the strategy, nothing written; a strategy
whose own version changed resumes, as do the others, bit for bit. Parametrised over the
registry: a strategy that comes with evorobo and has no small config here fails
`test_every_registered_strategy_is_tested`."""

from __future__ import annotations

import hashlib
import json
import shutil

import pytest

from evorobo.cli import main
from evorobo.evolve.strategies import base, registry
from evorobo.runs.store import Store
from tests.runs.helpers import assert_same_results, run_interrupted

pytest.importorskip("cma")
pytest.importorskip("ribs")

TASKS = "tests.evolve.strategies.tasks"
RAW = {
    "ga": {"experiment": {"name": "v-ga", "seed": 3, "runs": 2},
           "task": {"kind": f"{TASKS}:sphere"},
           "evolution": {"population": 10, "generations": 5}},
    "cmaes": {"experiment": {"name": "v-cmaes", "seed": 3, "runs": 2},
              "task": {"kind": f"{TASKS}:sphere"},
              "evolution": {"strategy": "cmaes", "generations": 5, "stop_at_success": False}},
    "map-elites": {"experiment": {"name": "v-me", "seed": 3, "runs": 2},
                   "task": {"kind": f"{TASKS}:described"},
                   "evolution": {"strategy": "map-elites", "population": 8,
                                 "generations": 5},
                   "strategy": {"descriptors": ["d0", "d1"], "bins": [4, 4], "low": [0, 0],
                                "high": [1, 1], "emitter": "cma-me", "emitters": 1}},
    "nsga2": {"experiment": {"name": "v-nsga2", "seed": 3, "runs": 2},
              "task": {"kind": f"{TASKS}:two"},
              "evolution": {"strategy": "nsga2", "population": 8, "generations": 5},
              "strategy": {"objectives": ["fitness", "f2"], "senses": ["min", "min"]}},
}
NAMES = list(registry.BUILTIN)  # every strategy of the registry


def toml(name) -> str:
    lines = []
    for section, table in RAW[name].items():
        lines.append(f"[{section}]")
        lines += [f"{k} = {json.dumps(v)}" for k, v in table.items()]
    return "\n".join(lines) + "\n"


def run(db, name, interrupt=False, monkeypatch=None):
    """Experiment `name` through `evorobo run` (segments of 2 generations); with `interrupt`,
    stopped as by Ctrl-C just after its first commit."""
    if not interrupt:
        path = db.parent / f"{name}.toml"
        path.write_text(toml(name))
        return main(["run", str(path), "--db", str(db), "--quiet", "--segment", "2"])
    run_interrupted(_resolved(name), db, monkeypatch, 2)
    return None


def _resolved(name):
    from evorobo.tasks.resolve import resolve_config

    return resolve_config(json.loads(json.dumps(RAW[name])))


def bump(monkeypatch, name, by=1):
    """Strategy `name` now writes and reads checkpoints of another version (its class's)."""
    cls = registry.get(name)
    monkeypatch.setattr(cls, "VERSION", cls.VERSION + by)


def digest(path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    db = tmp_path_factory.mktemp("ref") / "ref.db"
    for name in NAMES:
        assert run(db, name) == 0
    return db


@pytest.fixture(scope="module")
def interrupted(tmp_path_factory):
    """Every strategy's experiment stopped after its first segment (checkpoints of today's
    versions)."""
    db = tmp_path_factory.mktemp("int") / "int.db"
    mp = pytest.MonkeyPatch()
    try:
        for name in NAMES:
            run(db, name, interrupt=True, monkeypatch=mp)
    finally:
        mp.undo()
    with Store(db, readonly=True) as s:
        assert s.con.execute("SELECT COUNT(*) FROM checkpoints").fetchone()[0] == len(NAMES)
    return db


def test_every_registered_strategy_is_tested():
    assert set(RAW) == set(registry.BUILTIN)


def test_each_strategy_has_its_own_checkpoint_version(monkeypatch):
    from evorobo.evolve import loop

    assert registry.get("ga").VERSION == loop.CHECKPOINT_VERSION
    for name in NAMES:
        cls = registry.get(name)
        assert cls.name == name and registry.checkpoint_version(name) == cls.VERSION
        bump(monkeypatch, name, by=3)
        assert registry.checkpoint_version(name) == cls.VERSION
        assert all(registry.checkpoint_version(n) == registry.get(n).VERSION for n in NAMES)


def _each_table(db):
    with Store(db, readonly=True) as s:
        return [getattr(s, t)().reset_index(drop=True)
                for t in ("metrics", "archive", "front", "layouts")]


@pytest.mark.parametrize("name", NAMES)
def test_a_checkpoint_of_another_version_is_refused_naming_its_strategy(
        name, interrupted, reference, tmp_path, monkeypatch, capsys):
    db = tmp_path / "v.db"
    shutil.copy(interrupted, db)
    bump(monkeypatch, name)  # this strategy now reads (and writes) another version
    base.clear_live()
    before = digest(db)
    capsys.readouterr()
    assert run(db, name) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("evorobo: error: "), err
    assert f"strategy {name!r} reads version" in err[0] and "table checkpoints" in err[0]
    assert digest(db) == before  # nothing written
    for other in NAMES:  # the other strategies resume their runs, bit for bit
        if other != name:
            assert run(db, other) == 0, capsys.readouterr().err
    _same_except(reference, db, RAW[name]["experiment"]["name"])


def _same_except(ref, db, skipped):
    from evorobo.runs.store import Store as S

    with S(ref, readonly=True) as r, S(db, readonly=True) as d:
        for table in ("runs", "generations", "elites", "metrics", "archive", "front"):
            x = getattr(r, table)()
            y = getattr(d, table)()
            x = x[x["experiment"] != skipped].reset_index(drop=True)
            y = y[y["experiment"] != skipped].reset_index(drop=True)
            drop = [c for c in ("seconds", "cpu_seconds", "started", "finished", "claims",
                                "heartbeat") if c in x]
            assert x.drop(columns=drop).equals(y.drop(columns=drop)), table


@pytest.mark.parametrize("name", NAMES)
def test_a_strategy_whose_version_changed_resumes_its_own_checkpoints(
        name, reference, tmp_path, monkeypatch):
    """With one strategy's version changed (writer and reader), every strategy's interrupted
    runs resume to the uninterrupted results (a GA reader would refuse the changed one)."""
    bump(monkeypatch, name, by=6)
    db = tmp_path / "r.db"
    for other in NAMES:
        run(db, other, interrupt=True, monkeypatch=monkeypatch)
    base.clear_live()  # resume by replay, as a new process would
    with Store(db, readonly=True) as s:
        versions = {json.loads(m)["version"] for (m,) in s.con.execute(
            "SELECT meta FROM checkpoints")}
    assert registry.checkpoint_version(name) in versions
    for other in NAMES:
        assert run(db, other) == 0
    assert_same_results(reference, db)
    for x, y in zip(_each_table(reference), _each_table(db)):
        assert x.equals(y)


def test_checking_a_checkpoint_leaves_the_live_object_for_the_resume(tmp_path, monkeypatch):
    db = tmp_path / "l.db"
    base.clear_live()
    run(db, "cmaes", interrupt=True, monkeypatch=monkeypatch)
    kept = dict(base._LIVE)
    assert kept
    config = _resolved("cmaes")
    from evorobo.tasks.resolve import build_problem

    with Store(db, readonly=True) as s:
        exp = s.con.execute("SELECT id FROM experiments").fetchone()[0]
        ckpt = s.load_checkpoint(exp, 0)
    registry.check_checkpoint(config, build_problem(config), ckpt)
    assert base._LIVE == kept and all(h.obj is not None for h in base._LIVE.values())
