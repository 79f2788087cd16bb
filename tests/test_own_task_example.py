"""A task of your own, as a user writes it: examples/symreg.py and the tutorial's files, from
Python and from the CLI, on worker processes and on Dask (quick settings, so CI runs them)."""

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import evorobo
from evorobo.tasks import resolve
from tests.helpers_docs import tutorial_files, write_tutorial_files

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
TUTORIAL = ROOT / "docs" / "tutorial.md"
QUICK = ["experiment.runs=2", "evolution.population=40", "evolution.generations=4"]


@pytest.fixture
def clean_modules():
    before = set(sys.modules)
    path = list(sys.path)
    yield
    for name in set(sys.modules) - before:
        if name in ("symreg", "reach", "reach_keys", "reach_full", "run_reach", "reach_study"):
            del sys.modules[name]
    sys.path[:] = path
    resolve._PROBLEMS.clear()


def evorobo_cmd() -> list[str]:
    exe = Path(sys.executable).with_name("evorobo")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "evorobo"]


def test_symreg_example_from_python_into_store_and_report(tmp_path, clean_modules):
    config = evorobo.load_config(EXAMPLES / "symreg.toml", QUICK)  # its folder joins sys.path
    assert config["task"] == {"kind": "symreg"} and config["genome"]["max_depth"] == 8
    db = tmp_path / "r.db"
    evorobo.run_experiment(config, db, workers=1, quiet=True)
    with evorobo.Store(db, readonly=True) as store:
        runs = store.runs("symreg")
    assert list(runs["status"]) == ["done", "done"]
    assert (runs["best_fitness"] >= 0).all()
    evorobo.build_report(db, tmp_path / "report", quiet=True)
    page = (tmp_path / "report" / "exp-symreg.html").read_text()
    assert "lower is better" in page  # the task's direction reached the report


def status(db: Path, cwd: Path) -> dict:
    out = subprocess.run([*evorobo_cmd(), "status", "--db", str(db), "--json"], cwd=cwd,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)["experiments"][0]


def export(db: Path, cwd: Path) -> list:
    out = subprocess.run([*evorobo_cmd(), "export", "--db", str(db), "--format", "json",
                          "--out", "-"], cwd=cwd, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return [(r["index"], r["best_fitness"], r["best_text"]) for r in json.loads(out.stdout)]


@pytest.mark.timeout(300)
def test_cli_workers_and_dask_with_the_module_on_pythonpath(tmp_path):
    lib, work = tmp_path / "lib", tmp_path / "work"
    lib.mkdir()
    work.mkdir()
    shutil.copy(EXAMPLES / "symreg.py", lib / "symreg_user.py")  # neither cwd nor the config's
    cfg = work / "c.toml"
    cfg.write_text('[experiment]\nname = "sr"\nseed = 5\nruns = 3\n[task]\n'
                   'kind = "symreg_user"\n[genome]\nkind = "gp"\n'
                   '[evolution]\npopulation = 40\ngenerations = 4\n')
    env = {**os.environ, "PYTHONPATH": str(lib)}
    results = {}
    for name, extra in [("pool", []), ("dask", ["--executor", "dask"])]:
        if name == "dask":
            pytest.importorskip("distributed")
        db = work / f"{name}.db"
        out = subprocess.run([*evorobo_cmd(), "run", str(cfg), "--workers", "2", "--db",
                              str(db), "--quiet", *extra], cwd=work, env=env,
                             capture_output=True, text=True, timeout=240)
        assert out.returncode == 0, out.stderr
        assert status(db, work)["done"] == 3
        results[name] = export(db, work)
    assert results["pool"] == results["dask"]  # the same runs on any executor
    # without the module on the path: one line naming task.kind, exit 2, no database
    out = subprocess.run([*evorobo_cmd(), "run", str(cfg), "--db", str(work / "x.db")],
                         cwd=work, capture_output=True, text=True, timeout=120,
                         env={k: v for k, v in os.environ.items() if k != "PYTHONPATH"})
    assert out.returncode == 2
    assert re.fullmatch(r"evorobo: error: task\.kind: unknown task 'symreg_user' .*\n",
                        out.stderr)
    assert not (work / "x.db").exists()




def test_tutorial_from_an_empty_folder(tmp_path, monkeypatch, clean_modules):
    files = tutorial_files()
    assert {"reach.py", "reach.toml", "run_reach.py", "reach_keys.py", "reach_full.py"} <= set(
        files)
    write_tutorial_files(files, tmp_path)
    monkeypatch.chdir(tmp_path)
    # the dozen lines of a first task: count them
    code = [ln for ln in files["reach.py"].splitlines() if ln.strip()]
    assert len(code) <= 14
    config = evorobo.load_config("reach.toml", QUICK)
    evorobo.run_experiment(config, tmp_path / "r.db", quiet=True)
    with evorobo.Store(tmp_path / "r.db", readonly=True) as store:
        assert list(store.runs("reach")["status"]) == ["done", "done"]
    # the Python script, as written (four runs, two worker processes, a report)
    out = subprocess.run([sys.executable, "run_reach.py"], cwd=tmp_path, capture_output=True,
                         text=True, timeout=240)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "report-reach" / "index.html").exists()
    assert len(re.findall(r"^\d+\s+\d+", out.stdout, re.M)) == 4
    # own keys, and the whole protocol by hand: the same direction and range checks
    for kind in ("reach_keys", "reach_full"):
        raw = {"experiment": {"name": kind}, "task": {"kind": kind, "goal": 2.0},
               "evolution": {"population": 20, "generations": 3}}
        res = resolve.run_full(evorobo.resolve_config(raw), 0)
        assert res["final"]["best_fitness"] >= 0
        raw["task"]["goal"] = 20.0
        with pytest.raises(evorobo.UserError, match=r"^task\.goal: must be <= 10"):
            evorobo.resolve_config(raw)


@pytest.mark.parametrize("name", sorted(p.name for p in EXAMPLES.glob("*.toml")))
def test_every_example_config_resolves(name, clean_modules):
    cfg = evorobo.load_config(EXAMPLES / name)
    assert cfg["experiment"]["name"] == Path(name).stem


def test_pursuit_example_runs(clean_modules):
    cfg = evorobo.load_config(EXAMPLES / "pursuit-a.toml",
                              ["evolution.population=12", "evolution.generations=2",
                               "task.trials=1", "evolution.elitism=1"])
    assert cfg["task"]["kind"] == "pursuit" and cfg["evolution"]["selection_ratio"] == 0.2
    out = resolve.run_full(cfg, 0)
    assert len(out["generations"]) == 2 and out["final"]["best_fitness"] >= 0
